# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Run the benchmarks: every ``bench/bench_<number>_*.py`` module, in number order.

Each module exposes ``main(results_dir) -> dict`` (optionally with a
``quick`` keyword). Its dict is written to ``bench/results/<name>.json``
(name: the module name without ``bench_``), its ``'table'`` entry is printed,
and all of them, with the machine they ran on, go to
``bench/results/summary.json`` (a run with ``--only`` replaces its own
entries there and keeps the others).

Usage::

    python bench/run_all.py [--quick] [--only NAME ...] [--results DIR]
                            [--keep-openblas-coretype]

``--only`` takes a module name with or without the ``bench_`` prefix, its
number or the part after the number (``--only 2``, ``--only sweep``).

One core: the targets are per core, so OPENBLAS_NUM_THREADS, OMP_NUM_THREADS
and MKL_NUM_THREADS are set to 1 here, before numpy is imported. OpenBLAS
kernel: where OPENBLAS_CORETYPE / OPENBLAS_L2_SIZE are set in the
environment (a workaround for old OpenBLAS builds on some processors), they
make the current numpy slower, so this process unsets both together unless
``--keep-openblas-coretype`` is given; summary.json records their values and
the kernel OpenBLAS then runs.
"""

import argparse
import datetime
import importlib
import inspect
import json
import os
from pathlib import Path
import platform
import sys
import time
import traceback

HERE = Path(__file__).resolve().parent
THREAD_VARIABLES = ('OPENBLAS_NUM_THREADS', 'OMP_NUM_THREADS', 'MKL_NUM_THREADS')
CORETYPE_VARIABLES = ('OPENBLAS_CORETYPE', 'OPENBLAS_L2_SIZE')


def _arguments(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--quick', action='store_true', help='fewer repetitions')
    parser.add_argument('--only', action='append', default=[], metavar='NAME',
                        help='run only this benchmark (repeatable)')
    parser.add_argument('--results', type=Path, default=HERE / 'results',
                        help='output directory (default bench/results)')
    parser.add_argument('--keep-openblas-coretype', action='store_true',
                        help='keep OPENBLAS_CORETYPE/OPENBLAS_L2_SIZE if set')
    return parser.parse_args(argv)


def _pin_environment(keep_coretype):
    """Set one thread per BLAS, unset the coretype override; return what was there."""
    before = {name: os.environ.get(name) for name in THREAD_VARIABLES + CORETYPE_VARIABLES}
    for name in THREAD_VARIABLES:
        os.environ[name] = '1'
    if not keep_coretype:
        for name in CORETYPE_VARIABLES:
            os.environ.pop(name, None)
    return before


def _openblas_core():
    """Kernel name and thread count of numpy's OpenBLAS, where it can be asked."""
    import ctypes
    import numpy
    libs = sorted((Path(numpy.__file__).parent.parent / 'numpy.libs').glob('*openblas*'))
    for path in libs:
        try:
            lib = ctypes.CDLL(str(path))
        except OSError:
            continue
        for prefix in ('scipy_openblas_', 'openblas_'):
            for suffix in ('64_', ''):
                core = getattr(lib, f'{prefix}get_corename{suffix}', None)
                threads = getattr(lib, f'{prefix}get_num_threads{suffix}', None)
                if core is not None:
                    core.restype = ctypes.c_char_p
                    return {'library': path.name, 'corename': core().decode(),
                            'threads': threads() if threads is not None else None}
    return {'library': None, 'corename': 'unknown', 'threads': None}


def _machine():
    import numpy
    import scipy
    cpu = platform.processor()
    try:
        with open('/proc/cpuinfo', encoding='utf-8') as info:
            cpu = next(line.split(':', 1)[1].strip() for line in info
                       if line.startswith('model name'))
    except (OSError, StopIteration):
        pass
    return {'cpu': cpu, 'cores': os.cpu_count(), 'machine': platform.machine(),
            'system': platform.platform(), 'python': platform.python_version(),
            'numpy': numpy.__version__, 'scipy': scipy.__version__,
            'openblas': _openblas_core()}


def discover():
    """Return the benchmark module names (``bench_*.py`` beside this file), by number."""
    return sorted((path.stem for path in HERE.glob('bench_*.py')), key=_number)


def _number(module):
    """Return the number of ``bench_12_speed`` (12) for ordering."""
    return int(short_name(module).partition('_')[0])


def short_name(module):
    """Return ``bench_2_sweep`` as ``2_sweep`` (the results file name)."""
    return module[len('bench_'):]


def _selected(module, only):
    if not only:
        return True
    short = short_name(module)
    number, _, rest = short.partition('_')
    keys = {module, short, number, rest} if number.isdigit() else {module, short}
    return any(name in keys for name in only)


def _run(module, results_dir, quick):
    bench = importlib.import_module(module)
    kwargs = {'quick': quick} if 'quick' in inspect.signature(bench.main).parameters else {}
    start = time.perf_counter()
    result = bench.main(results_dir, **kwargs)
    result = dict(result)
    result.setdefault('wall_seconds', time.perf_counter() - start)
    return result


def main(argv=None):
    """Run the selected benchmarks; return the process exit code."""
    args = _arguments(argv)
    environment = _pin_environment(args.keep_openblas_coretype)
    sys.path.insert(0, str(HERE))
    modules = [m for m in discover() if _selected(m, args.only)]
    if not modules:
        print(f'no benchmark matches {args.only}; have {", ".join(discover())}',
              file=sys.stderr)
        return 2
    args.results.mkdir(parents=True, exist_ok=True)
    summary = {
        'date': datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds'),
        'quick': args.quick,
        'environment_before': environment,
        'environment_used': {name: os.environ.get(name)
                             for name in THREAD_VARIABLES + CORETYPE_VARIABLES},
        'machine': _machine(),
        'results': {},
        'failed': [],
    }
    openblas = summary['machine']['openblas']
    print(f'machine: {summary["machine"]["cpu"]}, {summary["machine"]["cores"]} cores, '
          f'numpy {summary["machine"]["numpy"]}, scipy {summary["machine"]["scipy"]}, '
          f'OpenBLAS kernel {openblas["corename"]} ({openblas["threads"]} thread(s))')
    for module in modules:
        name = short_name(module)
        print(f'\n== {name} ==', flush=True)
        try:
            result = _run(module, args.results, args.quick)
        except Exception:  # noqa: B902 - one failing benchmark must not stop the others
            traceback.print_exc()
            summary['failed'].append(name)
            continue
        print(result.get('table') or json.dumps(result, indent=2, default=str), flush=True)
        (args.results / f'{name}.json').write_text(
            json.dumps(result, indent=2, default=str) + '\n', encoding='utf-8')
        summary['results'][name] = result
    path = args.results / 'summary.json'
    if args.only and path.exists():
        # A partial run updates its entries and keeps the other benchmarks' results.
        try:
            previous = json.loads(path.read_text(encoding='utf-8')).get('results', {})
        except (OSError, ValueError):
            previous = {}
        summary['results'] = {**previous, **summary['results']}
    path.write_text(json.dumps(summary, indent=2, default=str) + '\n', encoding='utf-8')
    print(f'\nwrote {args.results}/summary.json and one JSON per benchmark')
    return 1 if summary['failed'] else 0


if __name__ == '__main__':
    sys.exit(main())

# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Benchmark 14 (scale): the sweep on Dask, Parquet against CSV, the tolerance Monte Carlo.

* the same grid of 10⁶ designs (10⁵ with ``--quick``; pin_stiffness ×
  planet_mass, N = 4, 16 modes, chunks of 16 384) swept in this process
  and on a local Dask cluster of 2 worker processes (``sweep --workers 2``),
  in interleaved rounds (medians; a speed-up is the median of the rounds'
  ratios), two ways:

  - to a Parquet dataset (``--out DIR.parquet/``, the issue's output: a
    file per chunk, written where the chunk is solved): the speed-up
    (target >= 1.7x on 2 cores);
  - with every chunk's results brought to this process (what a CSV file
    or a single Parquet file written here needs; no writer): designs per
    second with and without the cluster's start, the peak resident memory
    of each worker, and the CPU seconds here and on the cluster (workers;
    this process's client and scheduler), whose ratio is the speed-up 2
    idle cores would allow (the wall-clock ratio suffers from the load of
    other processes, the CPU seconds much less); 2 plain processes
    (``concurrent.futures``, results not returned) show what the machine's
    cores give at that moment;
* the writers on the same solved chunks, interleaved: rows per second of
  the Parquet writer (zstd) against the CSV writer (target >= 3x);
* the tolerance Monte Carlo: seconds per sample of both models (a full
  modal analysis and the critical speeds per sample), at rest and at speed,
  with one planet mass for all planets (symmetric) and one per planet (the
  general solve);
* a paper estimate of 10⁹ designs on N workers from the rate per core.

A missed target is reported in the table, never raised.
"""

import os
import shutil
import statistics
import tempfile
import time

from planet_gear_ros.core import Parameters
from planet_gear_ros.core.design import distributed, parquet, sweep, tolerance
from planet_gear_ros.core.design.parquet import ParquetWriter
from planet_gear_ros.core.design.sweep_job import SweepJob

import timing

SPEED_UP_TARGET = 1.7
PARQUET_TARGET = 3.0


def _job(designs):
    base = Parameters()
    side = round(designs ** 0.5)
    axes = sweep.parse_axes([f'pin_stiffness=1e9:1e10:log:{side}',
                             f'planet_mass=20:60:lin:{side}'], sweep.sweep_specs(base))
    return SweepJob(tuple(axes), base)


def _peak_rss_mib():
    import resource
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _cpu_seconds():
    import resource
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def _warm():
    import planet_gear_ros.core.modal.batch  # noqa: F401 (the first task pays no import)


def _serial(job):
    start, cpu = time.perf_counter(), time.process_time()
    counts = sweep.write_chunks((job.solve(n) for n in range(job.chunks)), [])
    return counts['rows'] / (time.perf_counter() - start), time.process_time() - cpu


def _dask_run(connection, job):
    """Designs/s of one run, CPU s of the workers and of this process (client, scheduler)."""
    before, cpu = connection.run(_cpu_seconds), time.process_time()
    start = time.perf_counter()
    counts = sweep.write_chunks(distributed.solved_in_order(connection, job), [])
    end = time.perf_counter()
    client_cpu = time.process_time() - cpu
    after = connection.run(_cpu_seconds)
    return counts['rows'] / (end - start), sum(after[w] - before[w] for w in after), client_cpu


def _side_by_side(job, workers, rounds):
    """
    Medians of interleaved rounds: this process, then the cluster of ``workers``.

    Returns the medians of designs/s and CPU s (this process; the workers;
    the client and scheduler), the cluster's start in s and the workers'
    peak RSS.
    """
    start = time.perf_counter()
    with distributed.client(workers) as connection:
        connection.run(_warm)
        started = time.perf_counter() - start
        samples = []
        for _ in range(rounds):
            samples.append(_serial(job) + _dask_run(connection, job))
        peaks = sorted(connection.run(_peak_rss_mib).values())
    medians = [statistics.median(column) for column in zip(*samples)]
    ratios = statistics.median(d / s for s, _, d, _, _ in samples)
    return medians, ratios, started, peaks


def _rows(job, number):
    """Rows of chunk ``number`` and the CPU seconds its solve took."""
    cpu = time.process_time()
    rows = len(job.solve(number)[0])
    return rows, time.process_time() - cpu


def _processes(job, workers):
    """
    Designs/s of plain worker processes (no Dask): what this machine's cores give now.

    And the CPU seconds of their solves alone: two solving at once share the
    caches and the memory, so this is the CPU time a cluster's workers could
    at best spend.
    """
    from concurrent.futures import ProcessPoolExecutor
    with ProcessPoolExecutor(workers) as pool:
        list(pool.map(_rows, [job] * workers, range(workers)))  # started and imported
        start = time.perf_counter()
        done = list(pool.map(_rows, [job] * job.chunks, range(job.chunks)))
        rate = sum(rows for rows, _ in done) / (time.perf_counter() - start)
        return rate, sum(cpu for _, cpu in done)


def _datasets(job, workers, rounds):
    """
    Medians of interleaved rounds, ``--out DIR.parquet/``: written here, then by the workers.

    Returns designs/s here and on the cluster, and the CPU s of this process
    here, of the workers and of this process (client, scheduler) there.
    """
    modes = sweep.mode_count(job.base, job.axes)
    samples = []
    with distributed.client(workers) as connection, tempfile.TemporaryDirectory() as folder:
        connection.run(_warm)
        for k in range(rounds):
            here = parquet.prepare_dataset(os.path.join(folder, f'here{k}.parquet'))
            start, cpu = time.perf_counter(), time.process_time()
            for number in range(job.chunks):
                job.write_parts(number, number + 1, here, modes)
            serial, serial_cpu = job.designs / (time.perf_counter() - start), \
                time.process_time() - cpu
            shutil.rmtree(here)
            there = parquet.prepare_dataset(os.path.join(folder, f'there{k}.parquet'))
            before, cpu = connection.run(_cpu_seconds), time.process_time()
            start = time.perf_counter()
            for _ in distributed.tasks_in_order(connection, job, distributed.write_parts,
                                                (there, modes)):
                pass
            rate = job.designs / (time.perf_counter() - start)
            client_cpu = time.process_time() - cpu
            after = connection.run(_cpu_seconds)
            shutil.rmtree(there)
            samples.append((serial, serial_cpu, rate, sum(after[w] - before[w] for w in after),
                            client_cpu))
    ratio = statistics.median(rate / serial for serial, _, rate, _, _ in samples)
    return [statistics.median(column) for column in zip(*samples)] + [ratio]


def _writers(job, chunks, repeats):
    """Rows per second of CSV and Parquet on the same solved chunks, interleaved."""
    solved = [job.solve(n) for n in range(chunks)]
    rows = sum(len(i) for i, _, _ in solved)
    modes = sweep.mode_count(job.base, job.axes)
    samples = {'csv': [], 'parquet': []}
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, 'sweep.parquet')
        for _ in range(repeats):
            start = time.perf_counter_ns()
            with open(os.path.join(folder, 'sweep.csv'), 'w') as stream:
                sweep.write_chunks(solved, [sweep.CsvWriter(stream, job.axes, modes)])
            samples['csv'].append(time.perf_counter_ns() - start)
            start = time.perf_counter_ns()
            with ParquetWriter(path, job.axes, modes) as writer:
                sweep.write_chunks(solved, [writer])
            samples['parquet'].append(time.perf_counter_ns() - start)
        sizes = {'csv': os.path.getsize(os.path.join(folder, 'sweep.csv')) / rows,
                 'parquet': os.path.getsize(path) / rows}
    medians = {k: timing.statistics(v, 1e-9)['median'] for k, v in samples.items()}
    return {k: rows / medians[k] for k in medians}, sizes


def _tolerance_seconds(model, speed, samples, shared):
    """Seconds a sample: planet_mass drawn once (symmetric) or per planet (general solve)."""
    base = Parameters(model=model)
    option = 'planet_mass=normal:2%' + (':shared' if shared else '')
    job = tolerance.ToleranceJob(base, tolerance.parse_tolerances([option], base),
                                 samples, chunk_size=samples, speed=speed)
    start = time.perf_counter()
    job.solve(0)
    return (time.perf_counter() - start) / samples


def main(results_dir, quick=False):
    """Run the benchmark; return its figures and a printable table."""
    designs = 100_000 if quick else 1_000_000
    job = _job(designs)
    load = os.getloadavg()[0]
    (serial, serial_cpu, dask_run, dask_cpu, client_cpu), speed_up, started, peaks = \
        _side_by_side(job, 2, 3 if quick else 5)
    load = (load, os.getloadavg()[0])
    plain, plain_cpu = _processes(job, 2)
    d_serial, d_serial_cpu, d_rate, d_workers_cpu, d_client_cpu, d_speed_up = _datasets(
        job, 2, 3 if quick else 5)
    d_bound = 2.0 * d_serial_cpu / (d_workers_cpu + d_client_cpu)
    # What 2 idle cores would give: the CPU time of the work, here and on the cluster.
    bound = 2.0 * serial_cpu / (dask_cpu + client_cpu)
    dask_total = job.designs / (started + job.designs / dask_run)
    speed_up_total = dask_total / serial
    rates, sizes = _writers(job, 4 if quick else 8, 3 if quick else 5)
    parquet_ratio = rates['parquet'] / rates['csv']
    mc = {(model, speed, shared): _tolerance_seconds(
        model, speed, 8 if model == 'lin_parker' else 64, shared)
        for model in ('pust_pesek_radolfova', 'lin_parker') for speed in (None, 200.0)
        for shared in (True, False)}
    # 10⁹ designs on N workers at the rate per core measured here (solve only).
    estimate = {n: 1e9 / (serial * n) / 3600.0 for n in (1, 2, 16, 64, 256)}
    result = {
        'designs': job.designs, 'serial_per_s': serial, 'dask_2_per_s': dask_run,
        'dask_2_with_start_per_s': dask_total, 'speed_up': speed_up,
        'speed_up_with_start': speed_up_total, 'speed_up_target': SPEED_UP_TARGET,
        'speed_up_met': d_speed_up >= SPEED_UP_TARGET, 'worker_peak_rss_mib': peaks,
        'two_processes_per_s': plain, 'two_processes_speed_up': plain / serial,
        'two_processes_solve_cpu_s': plain_cpu,
        'dataset_serial_per_s': d_serial, 'dataset_dask_2_per_s': d_rate,
        'dataset_speed_up': d_speed_up, 'dataset_serial_cpu_s': d_serial_cpu,
        'dataset_workers_cpu_s': d_workers_cpu, 'dataset_client_cpu_s': d_client_cpu,
        'dataset_speed_up_idle_bound': d_bound,
        'serial_cpu_s': serial_cpu, 'workers_cpu_s': dask_cpu, 'client_cpu_s': client_cpu,
        'speed_up_idle_bound': bound, 'load_average': load, 'cluster_start_s': started,
        'csv_rows_per_s': rates['csv'], 'parquet_rows_per_s': rates['parquet'],
        'parquet_over_csv': parquet_ratio, 'parquet_target': PARQUET_TARGET,
        'parquet_met': parquet_ratio >= PARQUET_TARGET,
        'bytes_per_design': sizes,
        'tolerance_s_per_sample': {
            f'{m} {"rest" if s is None else f"{s:g} rad/s"}'
            f'{" shared" if shared else " per planet"}': v for (m, s, shared), v in mc.items()},
        'hours_for_1e9_designs': {str(n): h for n, h in estimate.items()},
    }

    def met(flag):
        return 'met' if flag else 'MISSED'
    rows = [('--out DIR.parquet/: this process', d_serial, '1'),
            ('--out DIR.parquet/: Dask, 2 workers', d_rate, f'{d_speed_up:.2f}x'),
            ('results here, no writer: this process', serial, '1'),
            ('results here: Dask, 2 workers (run)', dask_run, f'{speed_up:.2f}x'),
            ('results here: Dask (with start)', dask_total, f'{speed_up_total:.2f}x'),
            ('results here: 2 plain processes', plain, f'{plain / serial:.2f}x')]
    result['table'] = '\n'.join([
        timing.table(['sweep of ' + f'{job.designs:.0e} designs', 'designs/s', 'speed-up'],
                     rows),
        f'speed-up target {SPEED_UP_TARGET}x (the sweep to a Parquet dataset, each chunk '
        f'written where it is solved): {met(d_speed_up >= SPEED_UP_TARGET)}; peak RSS per '
        f'worker {", ".join(f"{p:.0f}" for p in peaks)} MiB',
        'results here: every chunk\'s frequencies travel to this process (what a CSV or a '
        'single Parquet file written here needs), the scheduler runs here too',
        f'medians of interleaved rounds; speed-up the median of the rounds\' ratios; cluster '
        f'start {started:.1f} s; load average {load[0]:.1f} before, {load[1]:.1f} after',
        f'CPU time: this process {serial_cpu:.2f} s, the 2 workers {dask_cpu:.2f} s together '
        f'and the client with the scheduler {client_cpu:.2f} s: on 2 idle cores at most '
        f'{bound:.2f}x; the 2 plain processes\' solves alone {plain_cpu:.2f} s',
        f'CPU time of --out DIR.parquet/: {d_serial_cpu:.2f} s here, {d_workers_cpu:.2f} s '
        f'the workers, {d_client_cpu:.2f} s the client: on 2 idle cores at most {d_bound:.2f}x',
        f'writers: CSV {rates["csv"]:.3g} rows/s ({sizes["csv"]:.0f} B/design), Parquet '
        f'{rates["parquet"]:.3g} rows/s ({sizes["parquet"]:.0f} B/design): '
        f'{parquet_ratio:.1f}x, target {PARQUET_TARGET}x {met(parquet_ratio >= PARQUET_TARGET)}',
        'tolerance Monte Carlo, ms per sample: ' + ', '.join(
            f'{k} {1e3 * v:.1f}' for k, v in result['tolerance_s_per_sample'].items()),
        '10^9 designs at the measured rate per core: ' + ', '.join(
            f'{n} workers {60 * h:.3g} min' for n, h in estimate.items())])
    return result

# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Benchmark 4: Rerun logging of the response against what Rerun itself can take.

Default gearbox, automatic sample rate (20 x f_max, about 118 kHz), all
series and the drawing, to an ``.rrd`` file.

* **Ceiling**: raw ``send_columns`` of the very values the response logs
  (computed before the clock starts: no model inside it), in the same
  entities, shapes and parts (modal, translation and rotation series, one
  transform per body and drawn frame) to a new ``.rrd`` — the faster of
  flushing part by part and flushing once at the end: the best this machine
  and Rerun do. Beside it, for information, the same values through the
  archetypes' ``.columns()`` helpers.
* **Response**: :class:`RerunOutput` as the node runs it, from ``submit``
  to its last part flushed to the file (header, tables and drawing
  included; the file is opened before, as the node opens it once). Both
  clocks stop at the last flush. Ceiling and response alternate in one
  process per duration (a discarded round first), so that both see the
  same machine. The ratio is the median of the per-round ratios, in wall
  time (the target: ≥ 80 %, judged at the longest duration, the rate of
  logging; shorter responses carry more of the per-revision header) and in
  CPU time of all threads (which a busy machine disturbs less).
* **Memory**: peak resident memory of a fresh process logging one response
  of 1 s and of 10 s: it must not grow with the duration.
* **First samples**: in one process, from ``submit`` of a revision to its
  first response samples flushed to the file (``wait_first_samples``), while
  the previous revision is still streaming (submissions come 0-40 ms after
  the previous one's first samples), for responses of 0.05 s to 100 s.
  Target: p50 ≤ 50 ms, p99 ≤ 150 ms for every duration.

* **Modes tab**: with the *Modes* tab (every vibrating mode's animated
  shape and its view) and without it (no vibrating mode drawn), both
  formulations at their defaults, alternating in one process: medians of
  wall and CPU time, the median per-round ratios, and the file sizes, for
  ``record_file`` of the default recording, and for a node's file (as the
  response above: opened by a short first revision, then the default one
  timed from submit to idle, sized once closed) whose second revision
  leaves the modes alone or moves them (sun 10 % heavier: its modes drawn
  anew, and a second blueprint when the file is finalised). Target: within
  10 % (issue 26).

Each process imports rerun and logs a short warm-up response before its
clock starts (imports are benchmark 5's business).
"""

import json
import os
from pathlib import Path
import subprocess
import sys
import tempfile

import numpy as np

TARGET_RATIO = 0.8
TARGET_P50_MS = 50.0
TARGET_P99_MS = 150.0
TARGET_MODES_RATIO = 1.10
MOVED = 'modes moved'

COMMON = r'''
import dataclasses, json, resource, sys, time
import numpy as np
import rerun as rr
from planet_gear_ros.core import Parameters
from planet_gear_ros.core.revision import solve_revision
from planet_gear_ros.rerun_output import RerunOutput, columns, record_file
from planet_gear_ros.rerun_output.revision_entities import RevisionLog
duration, path = float(sys.argv[1]), sys.argv[2]
p = Parameters(response_duration_s=duration)
# The spectrum and the response plan, as the node's revision holds them.
solved = solve_revision(p, 1, simulated=True)
record_file(p.replace(response_duration_s=0.002), path + '.warm.rrd')


def peak_mib():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def cpu_s():
    """CPU time of every thread of this process so far (user + system), s."""
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def response(target):
    """Log the response as the node does; clock: submit to its last part flushed."""
    output = RerunOutput(warn=print)
    # The sink opens (and writes the blueprint) once per node, not per response.
    opening = p.replace(rerun_recording_path=target, response_duration_s=0.001)
    output.submit(dataclasses.replace(solved.with_outputs(opening, simulated=True), number=0))
    assert output.wait_idle(600)
    revision = solved.with_outputs(p.replace(rerun_recording_path=target), simulated=True)
    start, cpu = time.perf_counter(), cpu_s()
    output.submit(revision)
    assert output.wait_idle(3600)
    result = time.perf_counter() - start, cpu_s() - cpu
    assert output.close(600)
    return result


def prepared():
    """The response's parts, computed before any clock starts (about 40 MB per second)."""
    log = RevisionLog(solved)
    return log, list(log.parts())


def send_archetypes(log, stream, part):
    """What ``log.send`` does, through the archetypes' ``.columns()`` helpers instead."""
    times, values, drawn, translation, quaternion = part
    indexes = columns.indexes(rr, times, 1)
    for entity, data in zip(['response/modal'] + [k.entity for k in log.series], values):
        stream.send_columns(entity, indexes=indexes, columns=rr.Scalars.columns(scalars=data))
    frames = columns.indexes(rr, times[drawn], 1)
    for body, entity in enumerate(log.drawing.entities):
        stream.send_columns(entity, indexes=frames, columns=rr.Transform3D.columns(
            translation=translation[body], quaternion=quaternion[body]))


def ceiling(target, flush_each=True, archetypes=False):
    """Send the prepared parts to a new file: no model, nothing but Rerun in the clock."""
    log, parts = prepared()
    send = send_archetypes if archetypes else (lambda log, stream, part: log.send(rr, stream,
                                                                                part))
    stream = rr.RecordingStream('ceiling', recording_id='ceiling')
    stream.save(target)
    start, cpu = time.perf_counter(), cpu_s()
    for part in parts:
        send(log, stream, part)
        if flush_each:
            stream.flush(timeout_sec=3600)
    stream.flush(timeout_sec=3600)
    result = time.perf_counter() - start, cpu_s() - cpu
    stream.disconnect()
    return result
'''

# One warm process per duration: a discarded round, then interleaved rounds.
THROUGHPUT = COMMON + r'''
rounds = int(sys.argv[3])
walls = {'flushed': [], 'unflushed': [], 'response': [], 'archetypes': []}
cpus = {kind: [] for kind in walls}
for number in range(rounds + 1):
    measured = {'flushed': ceiling(path + '.c.rrd'), 'response': response(path + '.r.rrd'),
                'unflushed': ceiling(path + '.u.rrd', flush_each=False),
                'archetypes': ceiling(path + '.a.rrd', archetypes=True)}
    for kind, (wall, cpu) in measured.items():
        if number:
            walls[kind].append(wall)
            cpus[kind].append(cpu)
# The ceiling is the faster way of each round: flushed part by part, or once.
faster = [f <= u for f, u in zip(walls['flushed'], walls['unflushed'])]
for values in (walls, cpus):
    values['ceiling'] = [f if pick else u for f, u, pick in zip(values['flushed'],
                                                                 values['unflushed'], faster)]
print(json.dumps({'walls_s': walls, 'cpus_s': cpus, 'rows': solved.response.sample_count}))
'''

# A fresh process per duration: the response alone, for its peak memory.
MEMORY = COMMON + r'''
wall, _ = response(path + '.m.rrd')
print(json.dumps({'wall_s': wall, 'peak_rss_mib': peak_mib()}))
'''

LATENCY = COMMON + r'''
import random
durations = [float(d) for d in sys.argv[3].split(',')]
count = int(sys.argv[4])
variants = [p.replace(pin_stiffness=k) for k in (5e9, 5.5e9)]
solved = [solve_revision(v, simulated=True) for v in variants]
output = RerunOutput(warn=print)
random.seed(0)
latencies = {}
revision = 0
for duration in durations:
    samples = []
    for i in range(count + 1):
        revision += 1
        which = revision % 2
        parameters = variants[which].replace(response_duration_s=duration,
                                             rerun_recording_path=path)
        job = dataclasses.replace(solved[which].with_outputs(parameters, simulated=True),
                                  number=revision)
        submitted = time.monotonic()
        output.submit(job)
        flushed = output.wait_first_samples(revision, 60)
        assert flushed is not None
        if i:                              # the first one may still pay for imports
            samples.append(flushed - submitted)
        time.sleep(random.uniform(0.0, 0.04))
    latencies[str(duration)] = samples
assert output.close(60)
print(json.dumps({'latencies_s': latencies}))
'''


# The same record_file with and without the Modes tab: without, no mode is
# drawn (mode_shapes.vibrating finds none), so neither entities nor views.
MODES = r'''
import json, os, resource, sys, time
import numpy as np
from planet_gear_ros.core import Parameters
from planet_gear_ros.core.revision import solve_revision
from planet_gear_ros.rerun_output import mode_shapes, record_file, RerunOutput
model, path, rounds = sys.argv[1], sys.argv[2], int(sys.argv[3])
p = Parameters(model=model)
drawn = mode_shapes.vibrating


def cpu_s():
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def record(with_modes):
    mode_shapes.vibrating = drawn if with_modes else (lambda spectrum: [])
    target = f'{path}.{int(with_modes)}.rrd'
    start, cpu = time.perf_counter(), cpu_s()
    record_file(p, target)
    return time.perf_counter() - start, cpu_s() - cpu, os.path.getsize(target)


def node_file(with_modes, moved):
    # As the node records: the file opened by a first revision, then the
    # default one; ``moved``: its sun 10 % heavier, so its modes move (drawn
    # anew, and a second blueprint when the file is finalised).
    mode_shapes.vibrating = drawn if with_modes else (lambda spectrum: [])
    target = f'{path}.node{int(with_modes)}{int(moved)}.rrd'
    output = RerunOutput(warn=print)
    opening = p.replace(rerun_recording_path=target, response_duration_s=0.001)
    output.submit(solve_revision(opening, 0, simulated=True))
    assert output.wait_idle(600)
    second = p.replace(rerun_recording_path=target,
                       sun_mass=p.sun_mass * (1.1 if moved else 1.0))
    revision = solve_revision(second, 1, simulated=True)
    start, cpu = time.perf_counter(), cpu_s()
    output.submit(revision)
    assert output.wait_idle(600)
    result = time.perf_counter() - start, cpu_s() - cpu
    assert output.close(600)
    return result + (os.path.getsize(target),)


CASES = {'record_file': record,
         'node file': lambda with_modes: node_file(with_modes, False),
         'node file, modes moved': lambda with_modes: node_file(with_modes, True)}
rows = {case: {'with': [], 'without': []} for case in CASES}
for _ in range(rounds + 1):                 # the first round warms up
    for case, run in CASES.items():
        rows[case]['with'].append(run(True))
        rows[case]['without'].append(run(False))
print(json.dumps({case: {k: v[1:] for k, v in row.items()} for case, row in rows.items()}))
'''


def _run(code, *arguments):
    done = subprocess.run([sys.executable, '-c', code, *map(str, arguments)],
                          capture_output=True, text=True, timeout=3600)
    if done.returncode:
        raise RuntimeError(done.stderr[-2000:])
    return json.loads(done.stdout.strip().splitlines()[-1])


def _throughput(scratch, durations, rounds):
    rows = []
    for duration in durations:
        measured = _run(THROUGHPUT, duration, Path(scratch) / f't{duration:g}', rounds)
        entry = {'duration_s': duration, 'response_rows': measured['rows']}
        for kind, walls in measured['walls_s'].items():
            wall = float(np.median(walls))
            entry[kind] = {'wall_s': wall, 'real_time_factor': duration / wall,
                           'walls_s': walls}
        for name, key in (('ratio_to_ceiling', 'walls_s'), ('cpu_ratio_to_ceiling', 'cpus_s')):
            ratios = [c / r for c, r in zip(measured[key]['ceiling'], measured[key]['response'])]
            entry[name] = float(np.median(ratios))
            entry[name.replace('ratio', 'ratios')] = ratios
        rows.append(entry)
    return rows


def _memory(scratch, durations):
    """Peak resident memory (MiB) of a fresh process logging one response of each duration."""
    return {duration: _run(MEMORY, duration, Path(scratch) / f'm{duration:g}')['peak_rss_mib']
            for duration in durations}


def _latency(scratch, durations, count):
    result = _run(LATENCY, 0.01, Path(scratch) / 'latency.rrd',
                  ','.join(f'{d:g}' for d in durations), count)
    table = {}
    for duration, samples in result['latencies_s'].items():
        ms = 1e3 * np.asarray(samples)
        table[duration] = {'p50_ms': float(np.percentile(ms, 50)),
                           'p99_ms': float(np.percentile(ms, 99)),
                           'max_ms': float(ms.max()), 'n': len(ms)}
    return table


def _modes(scratch, rounds):
    """Run the cases of MODES with and without the Modes tab, per formulation (medians, ratios)."""
    table = {}
    for model in ('pust_pesek_radolfova', 'lin_parker'):
        for case, rows in _run(MODES, model, Path(scratch) / f'modes-{model}', rounds).items():
            on, off = np.array(rows['with']), np.array(rows['without'])
            entry = {'rounds': rounds}
            for column, name in enumerate(('wall', 'cpu')):
                entry[f'{name}_ms'] = {'with': float(np.median(on[:, column])) * 1e3,
                                       'without': float(np.median(off[:, column])) * 1e3}
                entry[f'{name}_ratio'] = float(np.median(on[:, column] / off[:, column]))
            entry['size_bytes'] = {'with': int(on[0, 2]), 'without': int(off[0, 2])}
            entry['size_ratio'] = float(on[0, 2] / off[0, 2])
            table[f'{model}, {case}'] = entry
    return table


def main(results_dir, quick=False):
    """Run the benchmark; return its figures and a printable table."""
    durations = [1.0, 3.0] if quick else [1.0, 3.0, 10.0]
    repeats = 5 if quick else 7
    latency_durations = [0.05, 1.0, 10.0, 100.0]
    memory_durations = [1.0, 10.0]
    load = [os.getloadavg()[0]]
    with tempfile.TemporaryDirectory() as scratch:
        rows = _throughput(scratch, durations, repeats)
        memory = _memory(scratch, memory_durations)
        latency = _latency(scratch, latency_durations, 20 if quick else 60)
        modes = _modes(scratch, 9 if quick else 21)
    load.append(os.getloadavg()[0])
    growth = memory[memory_durations[-1]] - memory[memory_durations[0]]
    # The rate of logging: the longest response, where the per-revision header
    # (tables, chart, drawing: ~10-30 ms, the latency's business) weighs least.
    ratio = rows[-1]['ratio_to_ceiling']
    worst_p50 = max(v['p50_ms'] for v in latency.values())
    worst_p99 = max(v['p99_ms'] for v in latency.values())
    result = {
        'runs': rows, 'rounds': repeats, 'latency': latency, 'load_average_1min': load,
        'peak_rss_mib': {f'{d:g}': v for d, v in memory.items()},
        'target_ratio_to_ceiling': TARGET_RATIO, 'ratio_to_ceiling': ratio,
        'cpu_ratio_to_ceiling': rows[-1]['cpu_ratio_to_ceiling'],
        'meets_ratio_target': ratio >= TARGET_RATIO,
        'target_first_samples_ms': {'p50': TARGET_P50_MS, 'p99': TARGET_P99_MS},
        'meets_latency_target': worst_p50 <= TARGET_P50_MS and worst_p99 <= TARGET_P99_MS,
        'peak_rss_growth_mib': growth,
        'seconds_per_simulated_second': rows[-1]['response']['wall_s'] / rows[-1]['duration_s'],
        'modes_tab': modes, 'target_modes_ratio': TARGET_MODES_RATIO,
        # The default recording's cases; moved modes are the cost of tuning.
        'meets_modes_target': all(max(m['cpu_ratio'], m['wall_ratio'], m['size_ratio'])
                                  <= TARGET_MODES_RATIO for case, m in modes.items()
                                  if not case.endswith(MOVED)),
    }
    lines = ['response to .rrd (default gearbox, 20 x f_max = 118 kHz), medians of '
             f'{repeats} interleaved rounds in one process per duration; '
             'x = simulated s per wall s',
             f'{"sim s":>6} {"ceiling x":>10} {"response x":>11} {"ratio":>6} '
             f'{"CPU-time ratio":>15} {"ceiling via .columns() x":>25}']
    for r in rows:
        lines.append(f'{r["duration_s"]:6g} {r["ceiling"]["real_time_factor"]:10.1f} '
                     f'{r["response"]["real_time_factor"]:11.1f} '
                     f'{r["ratio_to_ceiling"]:6.2f} {r["cpu_ratio_to_ceiling"]:15.2f} '
                     f'{r["archetypes"]["real_time_factor"]:25.1f}')
    lines.append(f'ratio to the ceiling at {rows[-1]["duration_s"]:g} s: {ratio:.2f} '
                 f'(target ≥ {TARGET_RATIO}); '
                 f'machine load (1 min) {load[0]:.1f} at the start, {load[1]:.1f} at the end')
    lines.append('peak memory of the response, fresh process: '
                 + ', '.join(f'{v:.0f} MiB for {d:g} s' for d, v in memory.items())
                 + f'; growth {growth:.0f} MiB (target: bounded)')
    lines.append('submit -> first samples flushed, while the previous revision streams:')
    for duration, v in latency.items():
        lines.append(f'  T = {float(duration):6g} s: p50 {v["p50_ms"]:6.1f} ms, '
                     f'p99 {v["p99_ms"]:6.1f} ms, max {v["max_ms"]:6.1f} ms (n = {v["n"]})')
    lines.append(f'target p50 ≤ {TARGET_P50_MS:g} ms, p99 ≤ {TARGET_P99_MS:g} ms: '
                 f'{"met" if result["meets_latency_target"] else "NOT met"}')
    lines.append('with / without the Modes tab, medians of '
                 f'{next(iter(modes.values()))["rounds"]} alternating rounds:')
    for model, m in modes.items():
        wall, cpu, size = m['wall_ms'], m['cpu_ms'], m['size_bytes']
        lines.append(f'  {model}: wall {wall["with"]:.1f} / {wall["without"]:.1f} ms '
                     f'(x{m["wall_ratio"]:.3f}), CPU {cpu["with"]:.1f} / {cpu["without"]:.1f} '
                     f'ms (x{m["cpu_ratio"]:.3f}), size {size["with"] / 1e3:.0f} / '
                     f'{size["without"] / 1e3:.0f} kB (x{m["size_ratio"]:.3f})')
    lines.append(f'target ≤ x{TARGET_MODES_RATIO:g} for the default recording: '
                 f'{"met" if result["meets_modes_target"] else "NOT met"} '
                 f'(for information: "{MOVED}")')
    result['table'] = '\n'.join(lines)
    return result

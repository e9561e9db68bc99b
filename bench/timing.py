# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Timing helpers shared by the benchmarks (not a benchmark itself).

Every figure is a distribution of ``time.perf_counter_ns`` samples, reported
as median with p10/p90 and the interquartile range; the garbage collector is
off while sampling. Candidates compared side by side are sampled in
interleaved rounds, so that a drift of the machine (frequency, another
process) affects all of them alike.
"""

import gc
import time

import numpy as np


def statistics(samples_ns, scale=1e-3):
    """
    Summarise samples in ns as median, spread and count.

    Parameters
    ----------
    samples_ns : sequence of float
        One duration per sample, in ns.
    scale : float
        Factor to the reported unit (1e-3: µs).

    Returns
    -------
    dict
        ``median``, ``p10``, ``p25``, ``p75``, ``p90``, ``iqr``, ``min`` and
        ``n``, in the reported unit.

    """
    values = np.asarray(samples_ns, dtype=float) * scale
    p10, p25, median, p75, p90 = np.percentile(values, [10, 25, 50, 75, 90])
    return {'median': float(median), 'p10': float(p10), 'p25': float(p25),
            'p75': float(p75), 'p90': float(p90), 'iqr': float(p75 - p25),
            'min': float(values.min()), 'n': int(len(values))}


def interleaved(candidates, rounds, per_round, number=1, warmup=3):
    """
    Sample several callables in interleaved rounds.

    Parameters
    ----------
    candidates : dict
        Name to a callable without arguments.
    rounds : int
        Rounds; each samples every candidate ``per_round`` times.
    per_round : int
        Samples per candidate and round.
    number : int
        Calls per sample (the sample is their mean), for very short calls.
    warmup : int
        Unrecorded calls of each candidate first.

    Returns
    -------
    dict
        Name to its list of samples in ns (per call).

    """
    samples = {name: [] for name in candidates}
    for fn in candidates.values():
        for _ in range(warmup):
            fn()
    clock = time.perf_counter_ns
    enabled = gc.isenabled()
    gc.disable()
    try:
        for _ in range(rounds):
            for name, fn in candidates.items():
                record = samples[name]
                for _ in range(per_round):
                    start = clock()
                    for _ in range(number):
                        fn()
                    record.append((clock() - start) / number)
    finally:
        if enabled:
            gc.enable()
    return samples


def table(headers, rows):
    """
    Render rows as a fixed-width text table.

    Parameters
    ----------
    headers : sequence of str
        Column titles.
    rows : sequence of sequence
        Cells; floats with 4 significant digits (with thousands separators
        from 10 000 on).

    Returns
    -------
    str

    """
    def cell(value):
        if isinstance(value, float):
            return f'{value:,.0f}' if abs(value) >= 1e4 else f'{value:.4g}'
        return f'{value:,}' if isinstance(value, int) else str(value)

    cells = [[cell(v) for v in row] for row in rows]
    widths = [max(len(h), *(len(r[i]) for r in cells)) for i, h in enumerate(headers)]
    lines = ['  '.join(h.ljust(w) if i == 0 else h.rjust(w)
                       for i, (h, w) in enumerate(zip(headers, widths)))]
    lines.append('  '.join('-' * w for w in widths))
    for row in cells:
        lines.append('  '.join(v.ljust(w) if i == 0 else v.rjust(w)
                               for i, (v, w) in enumerate(zip(row, widths))))
    return '\n'.join(lines)

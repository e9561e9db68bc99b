# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
A tolerance Monte Carlo in Rerun: the distribution of every natural frequency.

Entity layout
-------------
``tolerance/histograms/fNN``
    Static ``BarChart``: counts of the valid samples' frequency NN at rest
    in :data:`BINS` equal bins between its 0.5 % and 99.5 % quantiles
    (``tolerance/histograms/fNN/edges_hz``: the bin edges, a static
    ``TextDocument`` in Hz).
``tolerance/bands/{q5,q50,q95,linear_q5,linear_q95}``
    ``Scalars`` over the sequence timeline ``mode``: the Monte Carlo's and
    the first-order estimate's quantiles in Hz, one point per mode, so the
    gap between the two bands shows where the linear estimate fails.
``tolerance/table``
    Static markdown ``TextDocument``: the tolerances, the probabilities
    with their standard errors and the modes where the linear estimate fails.
"""

import numpy as np

BINS = 40
BANDS = (('q5', 0.05, 'at_rest'), ('q50', 0.5, 'at_rest'), ('q95', 0.95, 'at_rest'),
         ('linear_q5', 0.05, 'linear'), ('linear_q95', 0.95, 'linear'))
TIMELINE = 'mode'


def blueprint():
    """Return the blueprint: the bands over the modes, the histograms, the table."""
    import rerun.blueprint as rrb
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.TimeSeriesView(origin='tolerance/bands',
                                   name='Quantiles / Hz over the mode number (timeline)'),
                rrb.Grid(contents=[rrb.BarChartView(origin='tolerance/histograms',
                                                    name='Histograms of f at rest')]),
                row_shares=[1, 1]),
            rrb.TextDocumentView(origin='tolerance/table', name='Tolerance Monte Carlo'),
            column_shares=[3, 1]),
        rrb.TimePanel(timeline=TIMELINE, state='collapsed'),
        collapse_panels=True)


def histogram(values, bins=BINS):
    """Return ``(counts, edges)`` of ``values`` between their 0.5 % and 99.5 % quantiles."""
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    if values.size == 0:
        return np.zeros(bins, dtype=np.int64), np.zeros(bins + 1)
    low, high = np.quantile(values, [0.005, 0.995])
    width = max(abs(low) * 1e-6, 1e-6)
    if high - low < 1e-3 * width:
        # One value up to rounding (a rigid mode, a mode no tolerance moves): one bar.
        high = low + width
    counts, edges = np.histogram(np.clip(values, low, high), bins=bins, range=(low, high))
    return counts, edges


def markdown(summary, tolerances):
    """Return the table of the recording (markdown)."""
    lines = ['# Tolerance Monte Carlo', '',
             f'{summary.valid} valid of {summary.samples} samples', '', '| tolerance | |',
             '|---|---|']
    lines += [f'| {t.name} | {t.distribution} {t.spread:g}{" relative" if t.relative else ""}'
              f'{", per planet" if t.per_planet else ""} |' for t in tolerances]
    lines += ['', '| probability | p | standard error |', '|---|---|---|']
    lines += [f'| {name} | {p:.4g} | {e:.2g} |' for name, (p, e) in summary.probabilities.items()]
    if summary.linear_fails:
        lines += ['', '## Where the first-order estimate fails', '']
        lines += [f'* {"mode " + str(k) if k else "run"}: {reason}'
                  for k, reason in summary.linear_fails.items()]
    return '\n'.join(lines)


def log_summary(rr, stream, summary, tolerances, frequencies_hz):
    """
    Log a :class:`~planet_gear_ros.core.design.tolerance_summary.Summary`.

    ``frequencies_hz`` (S, n): the valid samples' frequencies at rest.
    """
    for j in range(frequencies_hz.shape[1]):
        counts, edges = histogram(frequencies_hz[:, j])
        entity = f'tolerance/histograms/f{j + 1:02d}'
        stream.log(entity, rr.BarChart(counts), static=True)
        stream.log(f'{entity}/edges_hz', rr.TextDocument(
            ', '.join(f'{x:.6g}' for x in edges)), static=True)
    for name, level, field in BANDS:
        row = getattr(summary, field)[summary.quantiles.index(level)]
        stream.log(f'tolerance/bands/{name}', rr.SeriesLines(names=name), static=True)
        stream.send_columns(f'tolerance/bands/{name}',
                            indexes=[rr.TimeColumn(TIMELINE, sequence=np.arange(1, len(row) + 1))],
                            columns=rr.Scalars.columns(scalars=row))
    stream.log('tolerance/table', rr.TextDocument(markdown(summary, tolerances),
                                                  media_type=rr.MediaType.MARKDOWN), static=True)

# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
A design sweep in Rerun: the natural frequencies over one swept parameter.

Rerun 0.41 plots scalars over a timeline only, so the abscissa is a sequence
timeline named after the plotted parameter and its unit. A log-spaced axis
is plotted over 1000 log10 of the value, so that every decade gets the
same width (``1000 log10(pin_stiffness / (N/m))``); any other in integers
of its SI unit, or of 1e-3, 1e-6, ... of it where that is needed to resolve
1e-6 of the largest value, and the name then says so (``planet_mass [1e-6
kg]``). The bands where no line runs are the resonance-free regions a
designer looks for. Only stable designs are plotted (the CSV has every
design), and no rigid mode (0 Hz whatever the design). The view shows the
whole swept range, without a legend (the names show on hover).

Entity layout
-------------
``sweep/lines/K`` (a grid with at most MAX_LINES combinations of the other swept parameters)
    ``Scalars``, one series per mode (f1, f2, ... in Hz, NaN where a
    design has fewer modes) over the plotted parameter, for combination K
    of the other swept parameters (K in grid order, the first ``--vary``
    slowest). A static ``SeriesLines`` names each series ``f03 (planet_count=4)``
    and gives all series of one combination one colour and one width, the
    first the widest, so that a mode that does not depend on the others
    shows every combination's colour.
``sweep/points`` (random designs, or more combinations)
    The same for every design in one entity, drawn as points
    (``SeriesPoints``): the frequencies of all designs at each value.
``sweep/table``
    Static markdown ``TextDocument``: the swept parameters, the timeline's
    unit, the combinations of the lines and the counts of designs.
"""

import math

import numpy as np

MAX_LINES = 24
PALETTE = ((31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189),
           (140, 86, 75), (227, 119, 194), (127, 127, 127), (188, 189, 34), (23, 190, 207))
RESOLUTION = 1e-6
#: Timeline steps per decade of a log-spaced axis.
LOG_STEPS = 1000
#: Line widths of the first and the last combination: a later one does not hide an earlier one.
WIDTHS = (5.0, 1.5)


def timeline(axis, spec):
    """
    Return the timeline of ``axis``: ``(name, quantum, logarithmic)``.

    A log-spaced axis of positive values is plotted as LOG_STEPS log10(x /
    unit), so that each decade gets the same width:
    ``1000 log10(pin_stiffness / (N/m))``. Any other: value = round(x /
    quantum), the quantum 10^e, e ≤ 0 a multiple of 3, the largest that
    resolves RESOLUTION of the largest |x| of the axis; 1 for integer
    parameters.
    """
    ends = axis.values if axis.kind == 'list' else (axis.low, axis.high)
    unit = spec.unit
    if axis.kind == 'log' and min(float(v) for v in ends) > 0:
        per = f' / ({unit})' if unit else ''
        return f'{LOG_STEPS} log10({axis.name}{per})', None, True
    largest = max(abs(float(v)) for v in ends)
    exponent = 0
    if not axis.integer and largest > 0:
        exponent = min(0, 3 * math.floor(math.log10(RESOLUTION * largest) / 3))
    if exponent:
        unit = f'1e{exponent} {unit}'.strip()
    return (f'{axis.name} [{unit}]' if unit else axis.name), 10.0 ** exponent, False


def blueprint(name):
    """Return the blueprint: the frequencies over timeline ``name``, the table beside."""
    import rerun.blueprint as rrb
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.TimeSeriesView(origin='sweep',
                               name=f'Natural frequencies / Hz over {name} (timeline)',
                               # The series are named on hover; a legend would cover the plot.
                               plot_legend=rrb.PlotLegend(visible=False),
                               # The whole swept range, not a window around the cursor.
                               axis_x=rrb.TimeAxis(view_range=rrb.TimeRange(
                                   start=rrb.TimeRangeBoundary.infinite(),
                                   end=rrb.TimeRangeBoundary.infinite()))),
            rrb.TextDocumentView(origin='sweep/table', name='Sweep'),
            column_shares=[3, 1]),
        rrb.TimePanel(timeline=name, state='collapsed'),
        collapse_panels=True)


class SweepPlot:
    """
    Writer of :func:`planet_gear_ros.core.design.sweep.run`: logs each solved chunk.

    Parameters
    ----------
    rr : module
        ``rerun``.
    stream : rerun.RecordingStream
        An open recording (flushed after each chunk, so memory stays bounded).
    axes : sequence of Axis
        The swept parameters.
    plotted : str
        The one that is the abscissa.
    specs : mapping
        Specs of the swept parameters by name (units).
    modes : int
        Frequency columns (the most modes of any design).
    random : bool
        Random designs (plotted as points) rather than a grid.
    flush_timeout_s : float
        Longest wait for one chunk to be written.

    """

    def __init__(self, rr, stream, axes, plotted, specs, modes, random=False,
                 flush_timeout_s=10.0):
        """Log the series names and styles (static)."""
        names = [axis.name for axis in axes]
        self.rr, self.stream, self.axes, self.modes = rr, stream, axes, modes
        self.position = names.index(plotted)
        self.name, self.quantum, self.logarithmic = timeline(axes[self.position], specs[plotted])
        self.others = [a for a in axes if a.name != plotted]
        self.flush_timeout_s = flush_timeout_s
        self.shape = tuple(len(a) for a in axes) if not random else None
        count = math.prod(len(a) for a in self.others) if not random else None
        self.lines = count is not None and count <= MAX_LINES
        self.labels = []
        series = [f'f{j:02d}' for j in range(1, modes + 1)]
        if self.lines:
            for k, digits in enumerate(np.ndindex(*(len(a) for a in self.others))):
                label = ', '.join(f'{a.name}={a.at(d).item():g}'
                                  for a, d in zip(self.others, digits))
                self.labels.append(label)
                color = PALETTE[k % len(PALETTE)]
                width = WIDTHS[0] + (WIDTHS[1] - WIDTHS[0]) * k / max(count - 1, 1)
                stream.log(f'sweep/lines/{k}', rr.SeriesLines(
                    names=[f'{s} ({label})' if label else s for s in series],
                    colors=[color] * modes, widths=width), static=True)
        else:
            stream.log('sweep/points', rr.SeriesPoints(names=series, markers='circle',
                                                       marker_sizes=1.5), static=True)

    def write(self, indices, columns, result):
        """Log the stable designs of one chunk, then flush."""
        rr = self.rr
        stable = np.flatnonzero(np.asarray(result.stable, dtype=bool))
        if not len(stable):
            return
        x = np.asarray(columns[self.axes[self.position].name], dtype=float)[stable]
        ticks = np.round(LOG_STEPS * np.log10(x) if self.logarithmic
                         else x / self.quantum).astype(np.int64)
        f = np.full((len(stable), self.modes), np.nan)
        solved = np.asarray(result.frequencies_hz, dtype=float)[stable]
        # The rigid modes (0 Hz whatever the design) are no line to keep clear of.
        f[:, :solved.shape[1]] = np.where(solved > 0, solved, np.nan)
        if self.lines:
            digits = list(np.unravel_index(indices[stable], self.shape))
            del digits[self.position]
            combination = (np.ravel_multi_index(digits, [len(a) for a in self.others])
                           if digits else np.zeros(len(stable), dtype=np.int64))
            groups = [(f'sweep/lines/{k}', combination == k) for k in np.unique(combination)]
        else:
            groups = [('sweep/points', slice(None))]
        for entity, rows in groups:
            self.stream.send_columns(entity, indexes=[rr.TimeColumn(self.name,
                                                                    sequence=ticks[rows])],
                                     columns=rr.Scalars.columns(scalars=f[rows]))
        self.stream.flush(timeout_sec=self.flush_timeout_s)

    def finish(self, counts, note=''):
        """Log the table (static): what was swept, the timeline, the counts."""
        lines = ['### Design sweep', '', note, '',
                 f'Abscissa: timeline `{self.name}` = '
                 + (f'round({LOG_STEPS} log10(value)).' if self.logarithmic
                    else f'round(value / {self.quantum:g}).'), '',
                 '| parameter | values |', '|:---|:---|']
        for axis in self.axes:
            if axis.kind == 'list':
                values = ', '.join(f'{v:g}' for v in axis.values)
            else:
                count = '' if axis.count is None else f', {axis.count} values'
                values = f'{axis.low:g} to {axis.high:g} ({axis.kind}{count})'
            lines.append(f'| {axis.name} | {values} |')
        lines += ['', f'{counts["rows"]} designs, {counts["valid"]} valid, '
                      f'{counts["stable"]} stable (plotted).']
        if self.lines and self.labels != ['']:
            lines += ['', '| entity | combination |', '|:---|:---|']
            lines += [f'| sweep/lines/{k} | {label} |' for k, label in enumerate(self.labels)]
        self.stream.log('sweep/table', self.rr.TextDocument(
            '\n'.join(lines) + '\n', media_type=self.rr.MediaType.MARKDOWN), static=True)

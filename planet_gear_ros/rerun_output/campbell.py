# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The Campbell diagram in Rerun: natural frequencies and mesh harmonics over input speed.

Drawn as 2-D geometry (:mod:`.campbell_chart`) in data coordinates (x =
input speed in rpm, y = -frequency in Hz), scaled into a fixed scene by a
transform, so that it shows on every timeline, with axes in rpm and Hz.
Every row is one row per revision at ``sim_time`` 0, on the ``revision``
timeline and at the ``wall_time`` it was logged (:func:`.columns.one_row`).

Entity layout
-------------
``campbell/chart``
    ``Transform3D``: the scale from (rpm, -Hz) to the scene.
``campbell/chart/modes``
    ``LineStrips2D``: a line per distinct natural-frequency curve of the
    vibrating modes (rigid modes, 0 Hz at every speed, are left out), in the
    colour of its class (blue rotational, green translational, orange
    planet, grey mixed). Coinciding modes (a multiple frequency) are
    drawn as nested strokes, one per class, widest first, so every class
    on the line shows; each strip's label (on hover) names the modes,
    frequency and classes, e.g. ``modes 05-08: 1779.4 Hz (rotational, planet, 2
    translational)``; a speed-split line of a turning carrier adds its whirl
    sense at the top speed, ``forward whirl`` or ``backward whirl``.
``campbell/chart/harmonics``
    The mesh harmonics k f_m = k c Ω (dark grey lines, cut at the top of the
    plot), named ``1 x f_m``, ... on hover.
``campbell/chart/critical/excited``
    ``Points2D``: red circles at the excited critical speeds (the meshes
    drive them); the label (on hover) gives rpm, harmonic, mode and
    frequency. Given the predicted dynamic mesh force at each critical speed
    (``amplitudes``), a circle's radius grows with it: MIN_MARKER to
    MAX_MARKER ui points by the square root of its share of the largest
    (its area by the force).
``campbell/chart/critical/suppressed``
    ``LineStrips2D``: dark grey crosses where the meshes do not drive the
    mode (planet phasing, or a mode the mesh deflections do not see);
    labelled the same way.
``campbell/chart/band``
    ``Image`` (2 x 2 pixels of OPERATING_COLOR, behind the lines) and its
    ``Transform3D``: the operating range [min_operating_speed,
    max_input_speed] shaded over the whole height, named in ``labels``.
``campbell/chart/frame``
    The axes and grid lines.
``campbell/chart/labels``
    ``Points2D`` labels: ticks, the titles ``input speed / rpm`` and ``f /
    Hz``, the modes above the plotted band, the mode numbers at the right
    end of each line (pushed apart where lines end close together; ``FW``
    or ``BW`` after a forward or backward whirling one) and the harmonics'
    names near their ends.
``campbell/table``
    Markdown ``TextDocument``: every critical speed (rad/s, rpm, harmonic,
    mode, class, wave number, frequency, phasing), the gearing, the lines.
"""

import numpy as np

from planet_gear_ros.core.modal.at_speed import spectrum_at_speed
from planet_gear_ros.core.modal.speed_problem import UnstableAtSpeedError
from planet_gear_ros.core.modal.whirl import WHIRL_MARKS, whirl_senses
from planet_gear_ros.core.units import RPM_PER_RAD_S
from planet_gear_ros.rerun_output.campbell_chart import BOUNDS, campbell_chart
from planet_gear_ros.rerun_output.chart import AXIS_COLOR, GRID_COLOR
from planet_gear_ros.rerun_output.columns import one_row
from planet_gear_ros.rerun_output.transport.files import recording_file

CHART = 'campbell/chart'
TABLE = 'campbell/table'
VIEW_NAME = 'Campbell diagram: frequency f / Hz over input speed / rpm'
CLASS_COLORS = {'rotational': (40, 90, 200, 255), 'translational': (40, 150, 70, 255),
                'planet': (230, 130, 30, 255), 'mixed': (130, 130, 130, 255)}
HARMONIC_COLOR = (60, 60, 60, 255)
EXCITED_COLOR = (220, 30, 30, 255)
SUPPRESSED_COLOR = (70, 70, 70, 255)
#: Line widths in ui points (independent of the zoom): nested strokes of a multiple line.
STROKE_UI = (1.5, 3.5, 5.5, 7.5)
#: Least vertical distance of two line labels, scene units.
LABEL_SPACING = 0.3
CROSS_HALF = 0.09          # scene units
#: Radii (ui points) of excited critical speeds sized by their mesh force.
MIN_MARKER, MAX_MARKER = 3.0, 9.0
#: The operating range's shade: a light blue on the white of the view.
OPERATING_COLOR = (222, 234, 246, 255)
#: Frequencies of the Campbell's top row and of the spectrum solved there agree to this.
SAME_FREQUENCY = 1e-6


def view(rrb):
    """Return the 2-D view of the diagram, showing the whole of it."""
    # The origin above the chart: its transform is the scale into the scene.
    return rrb.Spatial2DView(origin='campbell', name=VIEW_NAME,
                             visual_bounds=rrb.VisualBounds2D(x_range=BOUNDS[0],
                                                              y_range=BOUNDS[1]))


def blueprint():
    """Return the blueprint: the diagram, the table of critical speeds beside it."""
    import rerun.blueprint as rrb
    return rrb.Blueprint(
        rrb.Horizontal(view(rrb), rrb.TextDocumentView(origin=TABLE, name='Critical speeds'),
                       column_shares=[3, 1]),
        rrb.TimePanel(timeline='sim_time', state='collapsed'),
        collapse_panels=True)


def _span(modes):
    first, last = modes[0] + 1, modes[-1] + 1
    return f'{first}' if first == last else f'{first}-{last}'


def campbell_whirls(parameters, operation):
    """
    Return the whirl sense of every Campbell column at the top speed, or None.

    The modes of the spectrum at the carrier speed of the diagram's highest
    input speed (:func:`~planet_gear_ros.core.gyroscopic.spectrum_at_speed`)
    named by :func:`~planet_gear_ros.core.whirl.whirl_senses`, column by
    column of the top row (both ascending); None for a spectrum that does
    not depend on speed (or unstable at that speed, which the analysis
    found stable). A column whose frequency does not agree to
    SAME_FREQUENCY gets None.
    """
    campbell = operation.campbell
    speed = float(campbell.speeds_rad_s[-1]) * operation.gearing.ratios.carrier
    if not campbell.speed_dependent or speed == 0.0:
        return None
    try:
        spectrum = spectrum_at_speed(parameters, speed)
    except UnstableAtSpeedError:
        return None
    senses = whirl_senses(spectrum, parameters.formulation.bodies(parameters))
    top = np.asarray(campbell.frequencies_hz[-1], dtype=float)
    solved = np.asarray(spectrum.frequencies_hz, dtype=float)
    if len(solved) != len(top):
        return None
    agree = np.abs(solved - top) <= SAME_FREQUENCY * np.abs(top) + 1e-9
    return [s if same else None for s, same in zip(senses, agree)]


def _line_label(line):
    mark = WHIRL_MARKS.get(line.whirl)
    return f'{_span(line.modes)} {mark}' if mark else _span(line.modes)


def _label_positions(chart, sx, sy):
    """Right of each line's end, pushed apart where lines end close together."""
    ends = np.array([-line.points[-1, 1] * sy for line in chart.lines])
    order = np.argsort(ends)
    placed = ends.copy()
    for a, b in zip(order[:-1], order[1:]):
        placed[b] = max(placed[b], placed[a] + LABEL_SPACING)
    return [(chart.top_rpm + 0.3 / sx, -(y - 0.12) / sy) for y in placed]


def _labels(rr, chart):
    """Tick labels, axis titles, the modes above, line, range and harmonic labels: one Points2D."""
    sx, sy = chart.scale
    labels = [(position, text, AXIS_COLOR) for position, text in chart.ticks]
    if chart.above:
        labels.append(((chart.top_rpm / 2, -chart.top_hz - 0.45 / sy),
                       f'above {chart.top_hz:g} Hz: mode '
                       + ', '.join(name.split(':')[0].split()[-1] for name in chart.above)
                       + ' (see the table)', AXIS_COLOR))
    labels += [(position, _line_label(line), CLASS_COLORS.get(line.classes[0],
                                                              CLASS_COLORS['mixed']))
               for position, line in zip(_label_positions(chart, sx, sy), chart.lines)]
    # Inside the plot, above the line near its end: clear of the mode labels.
    if chart.operating is not None:
        # Inside the band, just above the speed axis: below the lowest modes.
        low, high = chart.operating
        labels.append((((low + high) / 2, -0.25 / sy), operating_name(chart), AXIS_COLOR))
    labels += [((0.9 * h[1, 0], 0.9 * h[1, 1] - 0.3 / sy), f'{k} x f_m', HARMONIC_COLOR)
               for k, h in chart.harmonics]
    positions, texts, colors = zip(*labels)
    return rr.Points2D(positions, labels=texts, colors=colors,
                       radii=[rr.Radius.ui_points(0.1)], show_labels=True)


def operating_name(chart):
    """Name of the chart's operating range, e.g. ``operating range 1000-6000 rpm``."""
    low, high = chart.operating
    return f'operating range {low:.0f}-{high:.0f} rpm'


def _operating_note(chart):
    if chart.operating is None:
        return []
    below = (': the critical speeds below it are passed in run-up only'
             if chart.operating[0] > 0 else ', from standstill')
    return [f'{operating_name(chart).capitalize()} (shaded){below}.', '']


def _critical_label(r):
    return (f'{r.speed * RPM_PER_RAD_S:.0f} rpm: {r.harmonic} x f_m meets mode '
            f'{r.mode_number:02d} ({r.mode_class}) at {r.frequency_hz:.1f} Hz, '
            f'{"suppressed by phasing" if r.suppressed else "EXCITED"}')


def critical_markdown(revision, operation, chart):
    """Markdown table of the critical speeds of ``operation`` and the lines of ``chart``."""
    g = operation.gearing
    lines = [f'### Critical speeds (revision {revision})', '',
             f'{g.driven} driven, {g.held} held; f_m = {g.mesh_hz_per_rad_s:.6g} Hz per rad/s; '
             f'teeth sun {g.sun_teeth}, planet {g.planet_teeth}, ring {g.ring_teeth}', '',
             'Diagram: natural frequencies in the colour of their class (blue rotational, '
             'green translational, orange planet, grey mixed; a multiple frequency as nested '
             'strokes, one per class), harmonics k x f_m dark grey, critical speeds red '
             'circles (excited: driven by the meshes; the larger, the larger the mesh force) '
             'and dark grey crosses (not driven), the operating point a black dot; hover for '
             'names and values.', '',
             *_operating_note(chart),
             '| rad/s | rpm | harmonic | mode | class | k | f / Hz | driven |',
             '|---:|---:|---:|---:|:---|---:|---:|:---|']
    for r in operation.critical_speeds:
        lines.append(f'| {r.speed:.2f} | {r.speed * RPM_PER_RAD_S:.0f} | {r.harmonic} | '
                     f'{r.mode_number} | {r.mode_class} | {r.wave_number} | '
                     f'{r.frequency_hz:.2f} | '
                     f'{"no: " + (r.reason or "phasing") if r.suppressed else "EXCITED"} |')
    lines += ['', f'Lines (frequency axis to {chart.top_hz:g} Hz, above what '
                  f'{max(operation.campbell.harmonics)} x f_m reaches at '
                  f'{chart.top_rpm:.0f} rpm):', '']
    lines += [f'* {line.name}' for line in chart.lines]
    lines += [f'* above the plot: {name}' for name in chart.above]
    return '\n'.join(lines) + '\n'


def marker_sizes(amplitudes):
    """Return marker radii for mesh force ``amplitudes`` (N): area by force, largest MAX_MARKER."""
    amplitudes = np.asarray(amplitudes, dtype=float)
    top = amplitudes.max() if amplitudes.size else 0.0
    share = np.sqrt(amplitudes / top) if top > 0 else np.zeros(amplitudes.shape)
    return MIN_MARKER + (MAX_MARKER - MIN_MARKER) * share


def log_campbell(rr, stream, revision, operation, amplitudes=None, parameters=None):
    """
    Log the Campbell diagram of ``operation`` as ``revision`` to ``stream``.

    Parameters
    ----------
    rr : module
        ``rerun``.
    stream : rerun.RecordingStream
        Where to log.
    revision : int
        Revision number (the ``revision`` timeline).
    operation : Operation
        :attr:`Revision.operation <planet_gear_ros.core.revision.Revision>`.
    amplitudes : sequence of float, optional
        Per critical speed the predicted dynamic mesh force in N
        (:meth:`ForcedOperation.critical_amplitudes
        <planet_gear_ros.core.forced.operating.ForcedOperation.critical_amplitudes>`):
        sizes the excited markers.
    parameters : Parameters, optional
        The parameter set of ``operation``: with it, the lines of a
        speed-dependent spectrum are named by their whirl sense
        (:func:`campbell_whirls`) and the operating range is shaded.

    """
    whirls, operating = None, None
    if parameters is not None:
        whirls = campbell_whirls(parameters, operation)
        operating = (parameters.min_operating_speed * RPM_PER_RAD_S,
                     parameters.max_input_speed * RPM_PER_RAD_S)
    chart = campbell_chart(operation.campbell, whirls, operating)
    sx, sy = chart.scale

    def row(entity, archetype, *extra):
        one_row(rr, stream, f'{CHART}/{entity}' if entity else CHART, revision, archetype,
                *extra)

    row('', rr.Transform3D(scale=[sx, sy, 1.0]))
    # Few entities: each row costs Rerun some milliseconds, whatever its size.
    low, high = chart.operating or (0.0, 0.0)
    if high > low:
        # 2 x 2 pixels (Rerun takes a 1 x 1 x 4 array for one channel), stretched.
        shade = np.full((2, 2, 4), OPERATING_COLOR, np.uint8)
        row('band', rr.Image(shade, color_model='RGBA', draw_order=-20.0),
            rr.Transform3D(translation=[low, -chart.top_hz, 0.0],
                           scale=[(high - low) / 2, chart.top_hz / 2, 1.0]))
    row('frame', rr.LineStrips2D(
        chart.grid + chart.axes,
        colors=[GRID_COLOR] * len(chart.grid) + [AXIS_COLOR] * len(chart.axes),
        radii=[rr.Radius.ui_points(0.8)] * len(chart.grid)
        + [rr.Radius.ui_points(1.5)] * len(chart.axes)))
    strips, colors, radii, names = [], [], [], []
    for line in chart.lines:
        kinds = list(dict.fromkeys(line.classes))
        for depth, kind in enumerate(kinds):
            strips.append(line.points)
            colors.append(CLASS_COLORS.get(kind, CLASS_COLORS['mixed']))
            radii.append(rr.Radius.ui_points(STROKE_UI[min(len(kinds) - 1 - depth, 3)]))
            names.append(line.name)
    row('modes', rr.LineStrips2D(strips, colors=colors, radii=radii, labels=names,
                                 show_labels=False))
    row('harmonics', rr.LineStrips2D([h for _, h in chart.harmonics], colors=[HARMONIC_COLOR],
                                     radii=[rr.Radius.ui_points(1.0)],
                                     labels=[f'{k} x f_m' for k, _ in chart.harmonics],
                                     show_labels=False))
    row('labels', _labels(rr, chart))
    chosen = [i for i, r in enumerate(operation.critical_speeds) if not r.suppressed]
    excited = [operation.critical_speeds[i] for i in chosen]
    suppressed = [r for r in operation.critical_speeds if r.suppressed]
    sizes = ([5.0] if amplitudes is None
             else marker_sizes([amplitudes[i] for i in chosen]).tolist())
    row('critical/excited', rr.Points2D(
        [(r.speed * RPM_PER_RAD_S, -r.frequency_hz) for r in excited],
        colors=[EXCITED_COLOR], radii=[rr.Radius.ui_points(s) for s in sizes],
        labels=[_critical_label(r) for r in excited], show_labels=False))
    hx, hy = CROSS_HALF / sx, CROSS_HALF / sy
    crosses, cross_labels = [], []
    for r in suppressed:
        x, y = r.speed * RPM_PER_RAD_S, -r.frequency_hz
        crosses += [np.array([[x - hx, y - hy], [x + hx, y + hy]]),
                    np.array([[x - hx, y + hy], [x + hx, y - hy]])]
        cross_labels += [_critical_label(r)] * 2
    row('critical/suppressed', rr.LineStrips2D(crosses, colors=[SUPPRESSED_COLOR],
                                               radii=[rr.Radius.ui_points(1.3)],
                                               labels=cross_labels, show_labels=False))
    one_row(rr, stream, TABLE, revision,
            rr.TextDocument(critical_markdown(revision, operation, chart),
                            media_type=rr.MediaType.MARKDOWN))


def record_campbell(operation, path, amplitudes=None, parameters=None):
    """
    Write the Campbell diagram of ``operation`` to a new, finalised recording.

    ``amplitudes`` and ``parameters`` as for :func:`log_campbell`.

    Raises
    ------
    ParameterError
        Naming ``--out`` when ``path`` cannot be written.

    """
    with recording_file(path, 'campbell', blueprint) as (rr, stream):
        log_campbell(rr, stream, 0, operation, amplitudes=amplitudes, parameters=parameters)

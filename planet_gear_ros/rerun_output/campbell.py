# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The Campbell diagram in Rerun: natural frequencies and mesh harmonics over input speed.

Rerun 0.41 plots scalars over a timeline only, so the abscissa is the
sequence timeline ``input_speed_rpm``: the driven member's speed rounded
to whole rpm (at most 0.5 rpm off; the exact speeds are in the table).
Every row also carries the ``revision`` timeline, as in :mod:`.layout`.

Entity layout
-------------
``campbell/modes``
    ``Scalars``, one series per vibrating mode (rigid modes, 0 Hz at every
    speed, are left out): its natural frequency in Hz at each grid speed of
    the revision's Campbell data. Named and coloured by a static
    ``SeriesLines``: ``mode 04: 1225.3 Hz (rotational)`` (``mode 04
    (rotational at rest)`` for speed-dependent spectra), blue rotational,
    green translational, orange planet, grey mixed.
``campbell/harmonics``
    ``Scalars``, one series per mesh harmonic k: k f_m = k c Ω in Hz at
    the plotted speed, named ``1 x f_m``, ... (thin dark grey lines).
``campbell/critical/excited``, ``campbell/critical/suppressed``
    ``Scalars``, one row per critical speed at its rpm: the frequency in Hz
    where harmonic and natural frequency meet. A static ``SeriesPoints``
    draws the excited ones (the meshes drive them) as red circles and the
    others as small grey crosses. Given the predicted dynamic mesh force at
    each critical speed (``amplitudes``), an excited circle's size grows
    with it: MIN_MARKER to MAX_MARKER by the square root of its share of the
    largest (its area by the force).
``campbell/table``
    Markdown ``TextDocument``: every critical speed (rad/s, rpm, harmonic,
    mode, class, wave number, frequency, phasing) and the gearing.
"""

import numpy as np

from planet_gear_ros.core.operation.campbell import RPM_PER_RAD_S
from planet_gear_ros.rerun_output.files import recording_file

SPEED_TIMELINE = 'input_speed_rpm'
VIEW_NAME = 'Campbell diagram: frequency / Hz over input speed / rpm'
CLASS_COLORS = {'rotational': (40, 90, 200, 255), 'translational': (40, 150, 70, 255),
                'planet': (230, 130, 30, 255), 'mixed': (130, 130, 130, 255)}
HARMONIC_COLOR = (60, 60, 60, 255)
EXCITED_COLOR = (220, 30, 30, 255)
SUPPRESSED_COLOR = (150, 150, 150, 255)
#: Marker sizes of excited critical speeds sized by their mesh force.
MIN_MARKER, MAX_MARKER = 3.0, 14.0


def blueprint():
    """Return the blueprint: the diagram, the table of critical speeds beside it."""
    import rerun.blueprint as rrb
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.TimeSeriesView(origin='campbell', name=VIEW_NAME,
                               plot_legend=rrb.PlotLegend(corner='LeftTop')),
            rrb.TextDocumentView(origin='campbell/table', name='Critical speeds'),
            column_shares=[3, 1]),
        rrb.TimePanel(timeline=SPEED_TIMELINE, state='collapsed'),
        collapse_panels=True)


def plotted_rpm(speeds_rad_s):
    """Return the abscissa of speeds in rad/s: whole rpm (int64)."""
    return np.round(np.asarray(speeds_rad_s, dtype=float) * RPM_PER_RAD_S).astype(np.int64)


def vibrating(campbell):
    """Return the indices of the modes that are not 0 Hz at every speed."""
    return np.flatnonzero(np.any(campbell.frequencies_hz > 0, axis=0))


def mode_series_names(campbell):
    """Series names of ``campbell/modes``, in the order of :func:`vibrating`."""
    names = []
    for j in vibrating(campbell):
        kind = campbell.classes[0, j]
        if campbell.speed_dependent:
            names.append(f'mode {j + 1:02d} ({kind} at rest)')
        else:
            names.append(f'mode {j + 1:02d}: {campbell.frequencies_hz[0, j]:.1f} Hz ({kind})')
    return names


def critical_markdown(revision, operation):
    """Markdown table of the critical speeds of ``operation``."""
    g = operation.gearing
    lines = [f'### Critical speeds (revision {revision})', '',
             f'{g.driven} driven, {g.held} held; f_m = {g.mesh_hz_per_rad_s:.6g} Hz per rad/s; '
             f'teeth sun {g.sun_teeth}, planet {g.planet_teeth}, ring {g.ring_teeth}', '',
             'Diagram: natural frequencies in the colour of their class (blue rotational, '
             'green translational, orange planet, grey mixed), harmonics k x f_m dark grey, '
             'critical speeds red circles (excited: driven by the meshes) and grey crosses '
             '(not driven), '
             'the operating point a black diamond; a name shows on hover.', '',
             '| rad/s | rpm | harmonic | mode | class | k | f / Hz | driven |',
             '|---:|---:|---:|---:|:---|---:|---:|:---|']
    for r in operation.critical_speeds:
        lines.append(f'| {r.speed:.2f} | {r.speed * RPM_PER_RAD_S:.0f} | {r.harmonic} | '
                     f'{r.mode_number} | {r.mode_class} | {r.wave_number} | '
                     f'{r.frequency_hz:.2f} | '
                     f'{"no: " + (r.reason or "phasing") if r.suppressed else "EXCITED"} |')
    return '\n'.join(lines) + '\n'


def _indexes(rr, rpm, revision):
    return [rr.TimeColumn(SPEED_TIMELINE, sequence=rpm),
            rr.TimeColumn('revision', sequence=np.full(len(rpm), revision, np.int64))]


def marker_sizes(amplitudes):
    """Return marker sizes for mesh force ``amplitudes`` (N): area by force, largest MAX_MARKER."""
    amplitudes = np.asarray(amplitudes, dtype=float)
    top = amplitudes.max() if amplitudes.size else 0.0
    share = np.sqrt(amplitudes / top) if top > 0 else np.zeros(amplitudes.shape)
    return MIN_MARKER + (MAX_MARKER - MIN_MARKER) * share


def log_campbell(rr, stream, revision, operation, table_times=(), amplitudes=None):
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
    table_times : sequence of rerun.TimeColumn
        Further times of the table's row (one value each), so that it also
        shows on those timelines (the node's: ``sim_time`` 0 and the
        ``wall_time`` it was logged at).
    amplitudes : sequence of float, optional
        Per critical speed the predicted dynamic mesh force in N
        (:meth:`ForcedOperation.critical_amplitudes
        <planet_gear_ros.core.forced.operating.ForcedOperation.critical_amplitudes>`):
        sizes the excited markers.

    """
    campbell = operation.campbell
    live = vibrating(campbell)
    rpm = plotted_rpm(campbell.speeds_rad_s)
    colors = [CLASS_COLORS.get(campbell.classes[0, j], CLASS_COLORS['mixed']) for j in live]
    stream.log('campbell/modes', rr.SeriesLines(names=mode_series_names(campbell),
                                                colors=colors, widths=2.0), static=True)
    stream.send_columns('campbell/modes', indexes=_indexes(rr, rpm, revision),
                        columns=rr.Scalars.columns(scalars=campbell.frequencies_hz[:, live]))
    harmonics = np.asarray(campbell.harmonics, dtype=float)
    # On the plotted (rounded) speed, so that each harmonic stays a straight line.
    lines = harmonics[None, :] * campbell.mesh_hz_per_rad_s * (rpm[:, None] / RPM_PER_RAD_S)
    stream.log('campbell/harmonics',
               rr.SeriesLines(names=[f'{k} x f_m' for k in campbell.harmonics],
                              colors=[HARMONIC_COLOR] * len(harmonics), widths=1.0),
               static=True)
    stream.send_columns('campbell/harmonics', indexes=_indexes(rr, rpm, revision),
                        columns=rr.Scalars.columns(scalars=lines))
    styles = {'excited': (EXCITED_COLOR, 'circle', 8.0, 'critical speed, excited'),
              'suppressed': (SUPPRESSED_COLOR, 'cross', 5.0,
                             'critical speed, not driven by the meshes')}
    for kind, (color, marker, size, name) in styles.items():
        chosen = [i for i, r in enumerate(operation.critical_speeds)
                  if r.suppressed == (kind == 'suppressed')]
        records = [operation.critical_speeds[i] for i in chosen]
        entity = f'campbell/critical/{kind}'
        stream.log(entity, rr.SeriesPoints(colors=color, markers=marker, marker_sizes=size,
                                           names=name), static=True)
        if records:
            columns = list(rr.Scalars.columns(scalars=[r.frequency_hz for r in records]))
            if amplitudes is not None and kind == 'excited':
                columns += list(rr.SeriesPoints.columns(marker_sizes=marker_sizes(
                    [amplitudes[i] for i in chosen])))
            stream.send_columns(entity,
                                indexes=_indexes(rr, plotted_rpm([r.speed for r in records]),
                                                 revision),
                                columns=columns)
    stream.send_columns('campbell/table', indexes=_indexes(rr, rpm[:1], revision)
                        + list(table_times),
                        columns=rr.TextDocument.columns(
                            text=[critical_markdown(revision, operation)],
                            media_type=[rr.MediaType.MARKDOWN]))


def record_campbell(operation, path, amplitudes=None):
    """
    Write the Campbell diagram of ``operation`` to a new, finalised recording.

    ``amplitudes`` as for :func:`log_campbell`.

    Raises
    ------
    ParameterError
        Naming ``--out`` when ``path`` cannot be written.

    """
    with recording_file(path, 'campbell', blueprint) as (rr, stream):
        log_campbell(rr, stream, 0, operation, amplitudes=amplitudes)

# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The virtual sensor in Rerun: its time signal and its predicted line spectrum.

Entity layout
-------------
``sensor/signal``
    ``Scalars`` on the duration timeline ``sensor_time`` (s from the first
    sample of the latest prediction; each prediction overwrites the last),
    named by the quantity and unit, e.g. ``radial acceleration / m/s^2 at
    90 deg``.
``sensor/spectrum/lines``
    ``LineStrips2D``: one stem per line from (f, 0) to (f, |A|), f in kHz
    and |A| in the signal's unit; the largest LABELLED_LINES carry a label
    ``l=1 m=-1 (order 24.7)`` (mesh harmonic l, sideband m, order of the
    driven member's speed). Mesh harmonics l z f_c dark grey ticks under
    the axis (``sensor/spectrum/harmonics``), so that a missing harmonic
    shows.
``sensor/lines``
    Markdown ``TextDocument``: the speed, f_c, f_m and every line
    (frequency, amplitude, phase, order, harmonic, sideband).

Every row also carries the ``revision`` timeline and whatever the caller
adds (the node: ``wall_time``).
"""

import numpy as np

from planet_gear_ros.core.units import RPM_PER_RAD_S
from planet_gear_ros.rerun_output.transport.files import recording_file

SIGNAL_TIMELINE = 'sensor_time'
#: Lines labelled in the spectrum view (the largest).
LABELLED_LINES = 12
#: Lines listed in the markdown table (the largest, then by frequency).
LISTED_LINES = 60
LINE_COLOR = (30, 90, 200, 255)
HARMONIC_COLOR = (60, 60, 60, 255)
#: Most samples the node streams per prediction (the start of its signal): 0.16 s at
#: 51.2 kHz, a carrier turn at 1500 rpm; 15 ms of the Rerun worker per prediction.
MAX_STREAMED_SAMPLES = 1 << 13


def view(rrb):
    """Return the sensor's views for the Operation tab: signal, spectrum, table."""
    return rrb.Vertical(
        rrb.TimeSeriesView(origin='sensor/signal',
                           name=f'Virtual sensor signal (timeline {SIGNAL_TIMELINE}; '
                           'unit below)',
                           plot_legend=rrb.PlotLegend(visible=False)),
        rrb.Spatial2DView(origin='sensor/spectrum',
                          name='Predicted line spectrum: |A| over f / kHz'),
        rrb.TextDocumentView(origin='sensor/lines', name='Predicted lines'),
        row_shares=[1, 1, 1])


def blueprint():
    """Return the blueprint of a sensor recording (the CLI's ``sensor --out``)."""
    import rerun.blueprint as rrb
    return rrb.Blueprint(view(rrb), rrb.TimePanel(timeline=SIGNAL_TIMELINE, state='collapsed'),
                         collapse_panels=True)


def signal_name(parameters, lines):
    """Return the series name of the signal: direction, quantity, unit, angle."""
    return (f'{parameters.sensor_direction} {lines.quantity} / {lines.unit} at '
            f'{parameters.sensor_angle_deg:g} deg')


def label(lines, i):
    """Return the label of line ``i``: harmonic, sideband, order."""
    return f'l={lines.harmonic[i]} m={lines.sideband[i]:+d} (order {lines.order[i]:.4g})'


def lines_markdown(revision, parameters, lines, notes=()):
    """Markdown table of the predicted lines (the largest LISTED_LINES)."""
    rows = [f'### Predicted lines (revision {revision})', '',
            f'{parameters.driven_member} at {lines.speed * RPM_PER_RAD_S:.6g} rpm, '
            f'{parameters.held_member} held: f_c = {lines.carrier_hz:.6g} Hz, '
            f'f_m = {lines.mesh_hz:.6g} Hz; transducer {signal_name(parameters, lines)}; '
            f'{len(lines.key)} lines', '']
    rows += [f'warning: {note}' for note in notes]
    rows += ['', '| f / Hz | amplitude | phase / deg | order | harmonic | sideband |',
             '|---:|---:|---:|---:|---:|---:|']
    chosen = np.sort(np.argsort(-lines.magnitude)[:LISTED_LINES])
    for i in chosen:
        rows.append(f'| {lines.frequency_hz[i]:.2f} | {lines.magnitude[i]:.4g} | '
                    f'{lines.phase_deg[i]:.1f} | {lines.order[i]:.4g} | {lines.harmonic[i]} | '
                    f'{lines.sideband[i]:+d} |')
    return '\n'.join(rows) + '\n'


def log_sensor(rr, stream, revision, parameters, lines, signal, sample_rate_hz, notes=(),
               times=()):
    """
    Log one prediction of the virtual sensor to ``stream``.

    Parameters
    ----------
    rr : module
        ``rerun``.
    stream : rerun.RecordingStream
        Where to log.
    revision : int
        The ``revision`` timeline's value.
    parameters : Parameters
        The sensor's parameters (placement, names).
    lines : LineSpectrum
        The predicted lines.
    signal : ndarray
        The synthesised signal (the node's: at most MAX_STREAMED_SAMPLES).
    sample_rate_hz : float
        Its sample rate in Hz.
    notes : sequence of str
        Warnings shown with the table (aliasing).
    times : sequence of rerun.TimeColumn
        Further times (one value each) of the spectrum and the table.

    """
    signal = np.asarray(signal, dtype=float)
    count = len(signal)
    stream.log('sensor/signal', rr.SeriesLines(
        names=signal_name(parameters, lines), colors=LINE_COLOR, widths=1.0,
        aggregation_policy=rr.components.AggregationPolicy.MinMax), static=True)
    if count:
        stream.send_columns('sensor/signal', indexes=[
            rr.TimeColumn(SIGNAL_TIMELINE, duration=np.arange(count) / sample_rate_hz),
            rr.TimeColumn('revision', sequence=np.full(count, revision, np.int64))],
            columns=rr.Scalars.columns(scalars=signal))
    indexes = [rr.TimeColumn('revision', sequence=[revision])] + list(times)
    khz = lines.frequency_hz / 1e3
    size = lines.magnitude
    top = set(np.argsort(-size)[:LABELLED_LINES].tolist())
    strips = [[[f, 0.0], [f, a]] for f, a in zip(khz, size)]
    labels = [label(lines, i) if i in top else '' for i in range(len(khz))]
    if strips:
        # One row of many stems.
        stream.send_columns('sensor/spectrum/lines', indexes=indexes,
                            columns=rr.LineStrips2D.columns(
                                strips=strips, labels=labels,
                                colors=[LINE_COLOR] * len(strips)).partition([len(strips)]))
    tick = 0.02 * (size.max(initial=0.0) or 1.0)
    harmonic_khz = lines.mesh_hz * np.arange(1, parameters.mesh_harmonics + 1) / 1e3
    stream.log('sensor/spectrum/harmonics', rr.LineStrips2D(
        [[[f, 0.0], [f, -tick]] for f in harmonic_khz], colors=HARMONIC_COLOR,
        labels=[f'{k} x f_m' for k in range(1, len(harmonic_khz) + 1)]))
    stream.send_columns('sensor/lines', indexes=indexes, columns=rr.TextDocument.columns(
        text=[lines_markdown(revision, parameters, lines, notes)],
        media_type=[rr.MediaType.MARKDOWN]))


def record_sensor(path, parameters, lines, signal, sample_rate_hz, notes=()):
    """
    Write one prediction to a new, finalised recording (``sensor --out``).

    Raises
    ------
    ParameterError
        Naming ``--out`` when ``path`` cannot be written.

    """
    with recording_file(path, 'sensor', blueprint) as (rr, stream):
        log_sensor(rr, stream, 0, parameters, lines, signal, sample_rate_hz, notes)

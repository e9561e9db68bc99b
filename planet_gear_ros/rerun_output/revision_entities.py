# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
What is logged to Rerun for one revision, entity by entity.

Entity layout
-------------
Application id ``planet_gear_ros``. Every temporal row carries two
timelines: ``sim_time`` (a duration, exact integer nanoseconds of simulated
time, 0 at the start of each response) and ``revision`` (a sequence, the
number of the revision passed to :meth:`RerunOutput.submit`; 0 for
:func:`record_file`). Per-revision data (the header) is logged at
``sim_time`` 0 of its revision and at the ``wall_time`` it was logged
(:func:`.columns.one_row`), so it shows on every timeline of the recording,
and one recording keeps every parameter change apart: select a revision on
the ``revision`` timeline. On ``sim_time`` the responses of all revisions
in a recording overlap (each starts at 0).

``spectrum``
    ``BarChart`` of the natural frequencies in Hz (the data, one row per
    revision; the view draws ``spectrum/chart``).
``spectrum/chart/...``
    The spectrum chart (:mod:`.chart`): ``bars`` (a bar per mode centred on
    its mode number, in the colour of its modal series), ``values``,
    ``axes``, ``grid`` and ``labels`` (mode numbers, frequency ticks, axis
    titles ``mode number`` and ``f / Hz``).
``spectrum/table``
    Markdown: mode number, frequency, multiplicity, class, wave number, and
    what the classes mean.
``parameters``
    Markdown: every parameter (name, value, unit; an automatic 0 shown with
    the value it stands for), the excitation, sampling and drawing gains,
    aliasing warnings and a clamped length.
``response/modal``
    Modal coordinates η_j(t) in kg^½·µm (10⁻⁶ kg^½·m), one ``Scalars``
    entity with n values per row (one series per mode), named through a
    static ``SeriesLines``, e.g. ``mode 05: 1779.4 Hz, rotational (k = 0)``;
    the rigid mode (0 Hz, identically 0) is hidden (``visible_series``).
``response/dof``
    Markdown: which physical coordinate is which series (body, direction,
    unit); the series are its children:
``response/dof/translations``, ``response/dof/rotations``
    Translations in µm and rotations in µrad (the coordinate times its
    ``|rotation_per_unit|``: the angle, in the model's sign convention; a
    kind below 1e-6 of the other at the pitch circles, i.e. rounding, as
    0, see :mod:`.drawing`), one series per coordinate named by its label
    (``y2_1``, ``x2_1``, ..., ``phi1``, ``phi2_1``, ..., ``phi3``), in the
    colour of its body in the drawing (y translations in its darker shade).
``gearbox/ring``, ``gearbox/planets/1`` ... ``/N``, ``gearbox/sun``
    One entity per body (and ``gearbox/carrier`` where the model has one):
    ``LineStrips2D`` of its pitch circle and rotation
    mark (:meth:`.drawing.Drawing.outlines`), planets numbered by a
    ``Points2D`` label, one row per revision; and a ``Transform3D``
    (translation, rotation about z) per drawn frame that moves it by its
    amplified translation and turns it by its amplified rotation. Planets
    that an earlier revision in the same stream drew beyond planet_count
    are cleared.
``campbell/...``, ``sensitivity/...``
    With the header, when the revision's operation analysis and
    sensitivities are given (:mod:`.campbell`, :mod:`.sensitivity`).

Every series (``SeriesLines``) aggregates with ``MinMax``: zoomed out, a
pixel column shows the lowest and the highest sample it covers, so peaks
read true (the default averages them away). Colours are distinct
(:mod:`.palette`); legends are off (28 series do not fit in a legend): the
chart's bars are the key of the modes, the drawing's bodies the key of the
physical coordinates, and every series' name shows on hover.

Response
--------
Free vibration as ``response_excitation`` says, generated chunk by chunk
(``iter_response``, PART_SAMPLES per chunk, with the initial conditions
scaled by 1e6, so that it comes out in the logged units) so memory is
bounded whatever the duration. The first FIRST_ROWS samples are logged
before the header, so that they are on screen at once; the rest follows
part by part (:class:`RevisionLog`).
"""

import dataclasses

import numpy as np

from planet_gear_ros.core.modal.free_response import iter_response
from planet_gear_ros.rerun_output import columns
from planet_gear_ros.rerun_output.campbell import log_campbell
from planet_gear_ros.rerun_output.chart import AXIS_COLOR, GRID_COLOR, spectrum_chart
from planet_gear_ros.rerun_output.columns import one_row
from planet_gear_ros.rerun_output.drawing import Drawing, NEGLIGIBLE
from planet_gear_ros.rerun_output.mode_shapes import log_mode_shapes, ModeShapes
from planet_gear_ros.rerun_output.palette import distinct_colors, shade
from planet_gear_ros.rerun_output.sensitivity import log_sensitivities
from planet_gear_ros.rerun_output.tables import (coordinates_markdown, mode_names,
                                                 parameters_markdown, spectrum_markdown)

FIRST_ROWS = 1024
PART_SAMPLES = 8192
MICRO = 1e6


def drawing_extent(parameters):
    """Largest drawn radius in m (the ring's, for both formulations)."""
    return max(body.radius for body in parameters.formulation.bodies(parameters))


class _Series:
    """Physical coordinates of one kind: columns of q (in µm, µrad), factors on them, names."""

    def __init__(self, entity, indices, factors, names, colors):
        self.entity = entity
        self.indices = np.asarray(indices, dtype=np.intp)
        self.factors = np.asarray(factors, dtype=float)
        self.names = names
        self.colors = colors


def physical_series(labels, drawing):
    """
    Split the physical coordinates (in µm and µrad) into translations and rotations.

    A rotation coordinate is logged as the angle: times ``|rotation_per_unit|``.

    Returns
    -------
    (translations, rotations) : (_Series, _Series)
        In the order of the coordinates; each coordinate in its body's
        colour (a y translation in the darker shade).

    """
    translation, rotation = {}, {}
    for body, color in zip(drawing.bodies, drawing.colors):
        if body.x is not None:
            translation[body.x] = (1.0, color, body)
        if body.y is not None:
            translation[body.y] = (1.0, shade(color), body)
        if body.rotation is not None:
            rotation[body.rotation] = (abs(body.rotation_per_unit), color, body)
    result = []
    for entity, kind in (('response/dof/translations', translation),
                         ('response/dof/rotations', rotation)):
        order = sorted(kind)
        result.append(_Series(entity, order, [kind[i][0] for i in order],
                              [labels[i] for i in order], [kind[i][1] for i in order]))
    return tuple(result)


class RevisionLog:
    """
    Everything logged for one revision: header, then the response part by part.

    Parameters
    ----------
    revision : Revision
        What is logged (:class:`~planet_gear_ros.core.revision.Revision`):
        its ``number`` (the ``revision`` timeline), parameters, spectrum and
        planned ``response``
        (:class:`~planet_gear_ros.core.revision.response_plan.ResponsePlan`,
        with its warnings); its ``operation`` (the Campbell diagram) and
        ``sensitivities`` (the heat map) go with the header where computed.
    chunk_samples : int
        Samples per generated chunk, and per logged part after the first:
        a newer revision waits for at most one part of this one.

    Logging order: :meth:`series_settings` and the first part (flushed at
    once: the first samples on screen), :meth:`header` and
    :meth:`mode_shapes` (files), the other parts.

    """

    def __init__(self, revision, chunk_samples=PART_SAMPLES):
        self.number = revision.number
        self.parameters = parameters = revision.parameters
        self.spectrum = spectrum = revision.spectrum
        self.operation = revision.operation
        self.sensitivities = revision.sensitivities
        self.plan = plan = revision.response
        excitation, self.rate, self.count = plan.excitation, plan.sample_rate_hz, plan.sample_count
        # The response is linear in its initial conditions: scaled by 1e6 it
        # comes out in kg^½·µm, µm and µrad, the logged units, at no cost.
        excitation = dataclasses.replace(excitation, amplitude=excitation.amplitude * MICRO)
        self._chunks = iter_response(spectrum, excitation, parameters.modal_damping_ratio,
                                     self.rate, self.count, chunk_samples)
        self._first = next(self._chunks)
        self._first_count = len(self._first.modal)
        bodies = parameters.formulation.bodies(parameters)
        planet_radius = min((b.radius for b in bodies if b.kind == 'planet'),
                            default=drawing_extent(parameters))
        self.drawing = Drawing(bodies, self._first.physical,
                               float(np.max(spectrum.frequencies_hz)), planet_radius,
                               unit=1 / MICRO)
        self.stride = self.drawing.stride(self.rate)
        self.series = physical_series(spectrum.dof_labels, self.drawing)
        if self.drawing.negligible:
            # Rounding (1e-16 of the motion) would fill an auto-scaled plot
            # as if it were a full swing: log that kind as what it is, 0.
            negligible = ('translations', 'rotations').index(self.drawing.negligible)
            self.series[negligible].factors[:] = 0.0
        self.mode_colors = distinct_colors(len(spectrum.frequencies_hz))
        # At a carrier speed the mode shapes drawn are the complex modes there.
        self.shapes = ModeShapes(bodies, revision.at_speed or spectrum, planet_radius,
                                 self.drawing.line_radius)

    @property
    def warnings(self):
        """List the response's aliasing warnings, also in the ``parameters`` table."""
        return list(self.plan.aliasing)

    def _notes(self):
        p, drawing = self.parameters, self.drawing
        alone = {kind: f' ({kind} below {NEGLIGIBLE:g} of the {other} at the pitch circles, '
                       f'i.e. rounding: amplified as the {other}, logged as 0)'
                 for kind, other in (('rotations', 'translations'),
                                     ('translations', 'rotations'))}
        notes = (
            f'response: free vibration from response_excitation = {p.response_excitation}, '
            f'zeta = {p.modal_damping_ratio:g}, {self.count} samples at {self.rate:.6g} Hz '
            f'({self.count / self.rate:.6g} s)',
            f'drawing: every {self.stride}. sample; translations x '
            f'{drawing.translation_gain:.4g}, rotations x {drawing.rotation_gain:.4g}'
            + alone.get(drawing.negligible, ''),
            f'largest in the first {self._first_count / self.rate * 1e3:.3g} ms: '
            f'translation {drawing.largest_translation * MICRO:.4g} µm, rotation '
            f'{drawing.largest_rotation * MICRO:.4g} µrad',
        ) + tuple(f'warning: {w}' for w in self.plan.aliasing)
        return notes + ((self.plan.clamped,) if self.plan.clamped else ())

    def _effective(self):
        p = self.parameters
        effective = {}
        if p.response_sample_rate_hz == 0:
            effective['response_sample_rate_hz'] = f'{self.rate:.6g} (0: automatic)'
        if p.response_duration_s == 0:
            effective['response_duration_s'] = f'{self.count / self.rate:.6g} (0: automatic)'
        return effective

    def series_settings(self, rr, rec):
        """Log the static names, colours and aggregation of the series (latest revision's)."""
        rigid = np.asarray(self.spectrum.eigenvalues) == 0.0
        rec.log('response/modal', rr.SeriesLines(
            names=mode_names(self.spectrum), colors=self.mode_colors, visible_series=~rigid,
            aggregation_policy=rr.components.AggregationPolicy.MinMax), static=True)
        for kind in self.series:
            rec.log(kind.entity, rr.SeriesLines(
                names=kind.names, colors=kind.colors,
                aggregation_policy=rr.components.AggregationPolicy.MinMax), static=True)

    def header(self, rr, rec, drawn_planets=0):
        """
        Log the revision's header: spectrum, chart, tables, outlines, Campbell, heat map.

        Parameters
        ----------
        rr : module
            ``rerun``.
        rec : RecordingStream
            Where to log.
        drawn_planets : int
            Highest planet number an earlier revision drew in ``rec``; the
            planets beyond this one's planet_count are cleared.

        Returns
        -------
        int
            The highest planet number drawn in ``rec`` from now on.

        """
        spectrum, revision = self.spectrum, self.number
        frequencies = np.asarray(spectrum.frequencies_hz, dtype=np.float64)
        one_row(rr, rec, 'spectrum', revision, rr.BarChart(frequencies))
        self._chart(rr, rec, frequencies)
        labels = spectrum.dof_labels
        for entity, text in (
                ('spectrum/table', spectrum_markdown(revision, spectrum)),
                ('parameters', parameters_markdown(revision, self.parameters, self._notes(),
                                                   self._effective())),
                ('response/dof', coordinates_markdown(revision, labels, self.drawing,
                                                      self.series))):
            one_row(rr, rec, entity, revision,
                    rr.TextDocument(text, media_type=rr.MediaType.MARKDOWN))
        planets = self.parameters.planet_count
        # Planets of an earlier revision with more planets must not linger.
        # (Clearing all of gearbox/planets would also hide this revision's
        # planets at sim_time 0: a Clear wins over data at the same time.)
        for stale in range(planets + 1, drawn_planets + 1):
            one_row(rr, rec, f'gearbox/planets/{stale}', revision, rr.Clear(recursive=True))
        radius = self.drawing.line_radius
        for entity, strips, colors, label in self.drawing.outlines():
            one_row(rr, rec, entity, revision,
                    rr.LineStrips2D(strips, colors=colors, radii=[radius, 2 * radius]))
            if label is not None:
                one_row(rr, rec, entity, revision,
                        rr.Points2D([label[0]], labels=[label[1]], colors=[colors[0]],
                                    radii=[radius]))
        if self.operation is not None:
            log_campbell(rr, rec, revision, self.operation, parameters=self.parameters)
        if self.sensitivities is not None:
            log_sensitivities(rr, rec, revision, self.sensitivities)
        return max(planets, drawn_planets)

    def mode_shapes(self, rr, rec, drawn=None):
        """
        Log the ``modes/`` entities of the *Modes* tab, unless ``rec`` shows them already.

        A revision drawn as the newest one before it was (``draws_as``) logs
        nothing: on every timeline that drawing is what ``rec`` shows for it
        (~75 kB and ~2 ms a revision for the paper's model).

        Parameters
        ----------
        rr : module
            ``rerun``.
        rec : RecordingStream
            Where to log (a sink whose blueprint has the *Modes* tab).
        drawn : (int, ModeShapes) or None
            Number and shapes of the newest revision whose modes ``rec`` holds.

        Returns
        -------
        (int, ModeShapes)
            The same for ``rec`` from now on.

        """
        if drawn is not None and drawn[0] < self.number and self.shapes.draws_as(drawn[1]):
            return drawn
        # An older revision logged late (superseded in the queue) keeps the
        # newest: its outlines at rest (static) and what later ones compare with.
        older = drawn is not None and drawn[0] > self.number
        log_mode_shapes(rr, rec, self.number, self.shapes, rest=not older)
        return drawn if older else (self.number, self.shapes)

    def _chart(self, rr, rec, frequencies):
        chart = spectrum_chart(frequencies, self.mode_colors)
        positions, texts, colors = zip(*chart.labels)
        revision = self.number
        for entity, archetype in (
                ('grid', rr.LineStrips2D(chart.grid, colors=[GRID_COLOR], radii=[0.015])),
                ('axes', rr.LineStrips2D(chart.axes, colors=[AXIS_COLOR], radii=[0.025])),
                ('bars', rr.LineStrips2D(chart.bars, radii=chart.bar_radii,
                                         colors=[self.mode_colors[i] for i in chart.bar_modes])),
                ('values', rr.LineStrips2D(chart.values, colors=[AXIS_COLOR], radii=[0.02])),
                # Rerun hides the labels of more than a few points unless told.
                ('labels', rr.Points2D(positions, labels=texts, colors=colors,
                                       radii=[0.001], show_labels=True))):
            one_row(rr, rec, f'spectrum/chart/{entity}', revision, archetype)

    def parts(self, first_rows=FIRST_ROWS):
        """
        Yield the response as prepared parts, in time order.

        The first part is the first ``first_rows`` samples (for
        :meth:`send` right after the header), then the rest of the first
        chunk, then one part per chunk. A part is computed when it is
        asked for, so a consumer can prepare the next part while Rerun
        encodes the last one.
        """
        first = self._first
        self._first = None
        yield self._part(0, first.modal[:first_rows], first.physical[:first_rows])
        if len(first.modal) > first_rows:
            yield self._part(first_rows, first.modal[first_rows:],
                             first.physical[first_rows:])
        start = len(first.modal)
        for chunk in self._chunks:
            yield self._part(start, chunk.modal, chunk.physical)
            start += len(chunk.modal)

    def _part(self, start, modal, physical):
        size = len(modal)
        drawn = slice(-start % self.stride, size, self.stride)
        # A strided view: BLAS reads it in place, a copy would cost 4x the product.
        translation, quaternion = self.drawing.frames(physical[drawn])
        values = [modal]
        for kind in self.series:
            scaled = physical[:, kind.indices]
            if np.any(kind.factors != 1.0):
                scaled *= kind.factors
            values.append(scaled)
        return (columns.times_ns(start, size, self.rate), values, drawn, translation,
                quaternion)

    def send(self, rr, rec, part):
        """Log one part of :meth:`parts` to ``rec`` (no flush)."""
        times, values, drawn, translation, quaternion = part
        indexes = columns.indexes(rr, times, self.number)
        for entity, data in zip(('response/modal',) + tuple(k.entity for k in self.series),
                                values):
            rec.send_columns(entity, indexes=indexes, columns=columns.scalars(rr, data))
        if not translation.shape[1]:
            return
        frame_indexes = columns.indexes(rr, times[drawn], self.number)
        for body, entity in enumerate(self.drawing.entities):
            rec.send_columns(entity, indexes=frame_indexes,
                             columns=columns.transforms(rr, translation[body],
                                                        quaternion[body]))

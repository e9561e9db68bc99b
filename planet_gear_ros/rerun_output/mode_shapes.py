# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
One mode at a time: every vibrating mode's shape, animated over one period of its own.

A mode φ_k (real at rest, complex at carrier speed) moves the gearbox as
q(θ) = Re(φ_k e^{iθ}) over its phase θ. Each vibrating mode (f > 0) gets
the drawing of :mod:`.drawing` at PHASE_STEP_DEG steps of θ (24 frames a
period) on the timeline MODE_PHASE_TIMELINE (a sequence in degrees), once
per revision that draws them anew (:meth:`ModeShapes.draws_as`), so that
playing or scrubbing that timeline animates every mode, each in its own
view of the *Modes* tab. Each mode is amplified on
its own (the drawing's rule: the largest translation a tenth of the planet
radius, the largest rotation 30°): a mode shape has no absolute size.

The size is bounded by what Rerun charges per entity and per view (a
chunk costs ~3 kB and a view ~5 kB, whatever they hold): a mode is one
entity of one chunk. What moves is the rotation mark of every body (its
radius to the rim, the ring's tick, the carrier's arms), displaced and
turned, over the pitch circles at rest (one shared static entity).

The phase of a mode is arbitrary: θ = 0 is put where the motion is
largest, and the period is drawn from 0° to 360° (the last frame repeats
the first). The same rows carry ``sim_time`` 0, the ``revision`` and the
``wall_time`` they were logged at: on those timelines, where all rows share
one time, the last row (360°, the extreme) is shown, from its revision on,
as the header is (:func:`.columns.one_row`), until a revision draws them
differently.

Entities
--------
``modes/rest``
    Static ``LineStrips2D``: every pitch circle at rest, grey (the newest revision's).
``modes/NN``
    ``LineStrips2D`` of the marks of mode NN (01 = the lowest frequency,
    the rigid mode is not drawn), one row per phase of PHASES_DEG.
"""

import time

import numpy as np

from planet_gear_ros.core.modal.whirl import WHIRL_MARKS, whirl_senses
from planet_gear_ros.rerun_output.columns import WALL_TIMELINE
from planet_gear_ros.rerun_output.drawing import Drawing

MODE_PHASE_TIMELINE = 'mode_phase_deg'
PHASE_STEP_DEG = 15
PHASES_DEG = np.arange(0, 360 + PHASE_STEP_DEG, PHASE_STEP_DEG)
#: Displacements this close to the largest count as equal to it (a real
#: mode's are equal at 0° and 180°): the first of them is the extreme.
EXTREME_TIE = 1e-9
REST_COLOR = (190, 190, 190)


def mode_entity(number):
    """Entity of mode ``number`` (1-based): ``modes/05``."""
    return f'modes/{number:02d}'


def vibrating(spectrum):
    """Return the indices of the modes that vibrate (f > 0; not rigid, not constrained out)."""
    return [i for i, f in enumerate(spectrum.frequencies_hz)
            if f > 0.0 and spectrum.classes[i] != 'rigid']


def mode_title(spectrum, index, whirl=None):
    """
    View name of a mode, e.g. ``mode 05: 1779.4 Hz, planet, k = 2``.

    ``whirl`` (``'forward'``/``'backward'``) is added where it is known, as
    the Campbell diagram marks it (``FW``/``BW``): the longest name,
    ``mode 19: 10417.9 Hz, translational, k = 1, FW``, fits its view in a
    1600 px window (see :func:`.blueprint.blueprint`).
    """
    k = int(spectrum.wave_numbers[index])
    title = f'mode {index + 1:02d}: {spectrum.frequencies_hz[index]:.1f} Hz, ' \
            f'{spectrum.classes[index]}'
    if k >= 0:
        title += f', k = {k}'
    if whirl:
        title += f', {WHIRL_MARKS[whirl]}'
    return title


def mode_views(parameters, spectrum):
    """
    Return (entity, view name) of every vibrating mode of ``spectrum`` (for the blueprint).

    At carrier speed the translational modes are marked forward or backward
    (``FW``/``BW``, :func:`~planet_gear_ros.core.modal.whirl.whirl_senses`).
    """
    whirls = whirl_senses(spectrum, parameters.formulation.bodies(parameters))
    return [(mode_entity(i + 1), mode_title(spectrum, i, whirls[i])) for i in vibrating(spectrum)]


def phase_motion(shape, phases_deg=PHASES_DEG):
    """
    Return q(θ) = Re(φ e^{iθ}) at ``phases_deg``: shape (F, n), or (M, F, n) for M modes.

    Parameters
    ----------
    shape : ndarray, shape (n,) or (n, M)
        The mode φ (or M modes as columns), real or complex.
    phases_deg : array_like
        The phases θ in degrees.

    """
    turn = np.exp(1j * np.radians(np.asarray(phases_deg, dtype=float)))
    return np.real(np.asarray(shape).T[..., None, :] * turn[:, None])


class _Column:
    """A component column converted to Arrow once, for ``send_columns`` as it is."""

    __slots__ = ('descriptor', 'array')

    def __init__(self, descriptor, array):
        self.descriptor, self.array = descriptor, array

    def component_descriptor(self):
        return self.descriptor

    def as_arrow_array(self):
        return self.array


def _strips(points, lengths):
    """
    Return the ``LineStrips2D`` strips column of every mode as Arrow arrays, one per mode.

    Parameters
    ----------
    points : ndarray, shape (M, F, P, 2)
        From :meth:`ModeShapes.marks`.
    lengths : ndarray, shape (S,)
        Points per strip; the strips of a frame hold the P points.

    Returns
    -------
    list of pyarrow.ListArray
        Per mode, a row per frame holding its S strips (what
        ``ComponentColumn(..., lengths)`` of the strips would make).

    """
    import pyarrow as pa
    modes, frames, count = points.shape[:3]
    point = pa.list_(pa.field('item', pa.float32(), nullable=False), 2)
    flat = pa.FixedSizeListArray.from_arrays(
        pa.array(np.ascontiguousarray(points, np.float32).reshape(-1)), type=point)
    offsets = pa.array(np.concatenate([[0], np.cumsum(np.tile(lengths, frames))]
                                      ).astype(np.int32))
    # Rerun's type exactly (non-null items): the viewer rejects another.
    strips = pa.list_(pa.field('item', point, nullable=False))
    per_frame = pa.array(np.arange(frames + 1, dtype=np.int32) * len(lengths))
    return [pa.ListArray.from_arrays(per_frame, pa.ListArray.from_arrays(
        offsets, flat.slice(m * frames * count, frames * count), type=strips))
        for m in range(modes)]


class ModeShapes:
    """
    The animated shapes of every vibrating mode of one spectrum.

    Parameters
    ----------
    bodies : list of Body
        From the formulation.
    spectrum : Spectrum or SpeedSpectrum
        Its modes (columns of ``modes``) are drawn.
    planet_radius : float
        Radius in m: each mode's largest translation is drawn as a tenth of it.
    line_radius : float
        Width of the lines in m (the gearbox drawing's).

    """

    def __init__(self, bodies, spectrum, planet_radius, line_radius):
        self.bodies = list(bodies)
        self.spectrum = spectrum
        self.indices = vibrating(spectrum)
        self.planet_radius = planet_radius
        self.line_radius = line_radius
        still = Drawing(self.bodies, np.zeros((1, len(spectrum.frequencies_hz))), 0.0,
                        planet_radius)
        self._still = still
        self._centres = still.centres
        self._radii = np.array([b.radius for b in self.bodies])
        outlines = [(strips, colors) for _, strips, colors, _ in still.outlines()]
        self.rest = [strips[0] + centre for (strips, _), centre in zip(outlines, self._centres)]
        marks = [(b, strip, color) for b, (strips, colors) in enumerate(outlines)
                 for strip, color in zip(strips[1:], colors[1:])]
        rgb = np.array([c for _, _, c in marks], np.uint32)
        # Packed 0xRRGGBBAA: Rerun takes them without a conversion per colour.
        self.mark_colors = (rgb[:, 0] << 24) | (rgb[:, 1] << 16) | (rgb[:, 2] << 8) | 0xFF
        self.mark_lengths = np.array([len(s) for _, s, _ in marks], np.int32)
        self._owner = np.concatenate([np.full(len(s), b) for b, s, _ in marks])
        self._points = np.concatenate([s for _, s, _ in marks])
        self._marks = None

    def draws_as(self, other):
        """
        Return True if ``other`` (ModeShapes) draws exactly what this one draws.

        The same modes, marks at every phase, pitch circles at rest, colours
        and line width: a revision whose parameters leave the modes alone
        (the response's, the sinks', the sensor's) draws nothing new.
        """
        return (self.indices == other.indices and self.line_radius == other.line_radius
                and np.array_equal(self.mark_colors, other.mark_colors)
                and np.array_equal(self.mark_lengths, other.mark_lengths)
                and len(self.rest) == len(other.rest)
                and all(np.array_equal(a, b) for a, b in zip(self.rest, other.rest))
                and (not self.indices or np.array_equal(self.marks(), other.marks())))

    def marks(self):
        """
        Return the marks of every vibrating mode at every phase of PHASES_DEG.

        The phase origin of each mode is its extreme: the first phase of
        PHASES_DEG where the drawing's displacement (the sum over the bodies
        of |translation| + r |rotation|) is largest (a real mode's is θ = 0).

        Returns
        -------
        ndarray, shape (M, F, P, 2)
            For the modes of ``indices``, the points of every mark (strips
            of ``mark_lengths`` points), in view coordinates, of
            q(θ) = Re(φ e^{iθ}) with that origin (computed once).

        """
        if self._marks is None:
            self._marks = self._drawn_marks()
        return self._marks

    def _drawn_marks(self):
        # One period (360° repeats 0°): moving the origin to the extreme
        # θ_e is a roll of its frames, q(θ) of φ e^{iθ_e} being q(θ + θ_e) of φ.
        period = PHASES_DEG[:-1]
        q = phase_motion(np.asarray(self.spectrum.modes)[:, self.indices], period)  # (M, F, n)
        translation, angle = self._still.each_amplified(q)
        swing = (np.linalg.norm(translation - self._centres, axis=3)
                 + np.abs(angle) * self._radii).sum(axis=2)
        extreme = np.argmax(swing >= swing.max(axis=1, keepdims=True) * (1.0 - EXTREME_TIE),
                            axis=1)
        order = (extreme[:, None] + np.arange(len(PHASES_DEG))) % len(period)
        rows = np.arange(len(order))[:, None]
        translation, angle = translation[rows, order], angle[rows, order]
        cos, sin = np.cos(angle)[..., self._owner], np.sin(angle)[..., self._owner]
        x, y = self._points[:, 0], self._points[:, 1]
        points = np.stack([x * cos - y * sin, x * sin + y * cos], axis=-1)
        points += translation[:, :, self._owner]
        return points


def log_mode_shapes(rr, rec, revision, shapes, rest=True):
    """
    Log the entities of the module docstring for one revision.

    Parameters
    ----------
    rr : module
        ``rerun``.
    rec : RecordingStream
        Where to log.
    revision : int
        Value of the ``revision`` timeline.
    shapes : ModeShapes
        What to draw.
    rest : bool
        Also log ``modes/rest`` (static: the latest logged is shown).

    """
    if not shapes.indices:
        return
    radius = shapes.line_radius
    descriptor = rr.LineStrips2D.descriptor_strips()
    if rest:
        # Static (no index); its strips converted at once, as the modes' are.
        circles = _strips(np.concatenate(shapes.rest)[None, None],
                          [len(s) for s in shapes.rest])[0]
        rec.send_columns('modes/rest', indexes=[], columns=[
            _Column(descriptor, circles),
            rr.ComponentColumn(rr.LineStrips2D.descriptor_colors(),
                               rr.components.ColorBatch([REST_COLOR]), lengths=[1]),
            rr.ComponentColumn(rr.LineStrips2D.descriptor_radii(),
                               rr.components.RadiusBatch([radius]), lengths=[1])])
    frames, strips = len(PHASES_DEG), len(shapes.mark_lengths)
    per_frame = np.full(frames, strips)
    indexes = [rr.TimeColumn(MODE_PHASE_TIMELINE, sequence=PHASES_DEG.astype(np.int64)),
               rr.TimeColumn('sim_time', duration=np.zeros(frames, 'timedelta64[ns]')),
               rr.TimeColumn('revision', sequence=np.full(frames, revision, np.int64)),
               rr.TimeColumn(WALL_TIMELINE, timestamp=np.full(frames, time.time()))]
    # The columns every mode shares converted once; every mode's points
    # computed and converted at once (a mode is too small for numpy and
    # Arrow to pay their per-call costs on it alone).
    shared = [_Column(column.component_descriptor(), column.as_arrow_array()) for column in (
        rr.ComponentColumn(rr.LineStrips2D.descriptor_colors(),
                           rr.components.ColorBatch(np.tile(shapes.mark_colors, frames)),
                           lengths=per_frame),
        rr.ComponentColumn(rr.LineStrips2D.descriptor_radii(),
                           rr.components.RadiusBatch(np.full(frames, 2.0 * radius)),
                           lengths=np.ones(frames, np.int32)))]
    for index, marks in zip(shapes.indices, _strips(shapes.marks(), shapes.mark_lengths)):
        rec.send_columns(mode_entity(index + 1), indexes=indexes,
                         columns=[_Column(descriptor, marks)] + shared)

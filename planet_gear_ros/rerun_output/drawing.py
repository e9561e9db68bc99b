# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Kinematics of the 2-D gearbox drawing, without Rerun: outlines and their motion.

Every body of the formulation (:meth:`Formulation.bodies`) is an outline —
its pitch circle and a rotation mark — moved by its amplified translation
(along its own axes, ``Body.frame_rad``) and turned by its amplified
rotation. Rerun's 2-D view has y pointing down,
so the model's (x, y) is drawn at (x, -y), and a counter-clockwise angle α
of the model becomes a rotation by -α about the view's z axis.

Gains: translations and rotations are compared in one measure, the
displacement they cause, a rotation θ of a body of radius r moving its
pitch circle by r·θ. Translations are amplified so that the largest one in
the first response chunk is TRANSLATION_FRACTION (10 %) of the planet
radius, and rotations so that the largest is ROTATION_MARK_DEG (30°) — but
a kind of motion whose largest displacement is below NEGLIGIBLE (1e-6) of
the other kind's is not amplified on its own: it gets the other kind's
amplification of displacements, so rounding (1e-16 of the motion) stays
invisible instead of being blown up to a full swing. At most
DRAWING_FRAMES_PER_PERIOD (10) frames are drawn per period of the highest
natural frequency.
"""

import copy
import math

import numpy as np

from planet_gear_ros.rerun_output.palette import body_colors, shade

TRANSLATION_FRACTION = 0.10
ROTATION_MARK_DEG = 30.0
NEGLIGIBLE = 1e-6
DRAWING_FRAMES_PER_PERIOD = 10
CIRCLE_POINTS = 65


def entity_path(body):
    """Entity of a body: ``gearbox/ring``, ``gearbox/planets/K``, ``gearbox/sun``, ..."""
    if body.kind == 'planet':
        return f'gearbox/planets/{body.name.split()[-1]}'
    return f'gearbox/{body.kind}'


def gains(translation, rotation_displacement, rotation, planet_radius):
    """
    Return (translation gain, rotation gain) of the drawing.

    Parameters
    ----------
    translation : float
        Largest translation in m.
    rotation_displacement : float
        Largest displacement r·θ in m that a rotation causes at a pitch circle.
    rotation : float
        Largest rotation in rad.
    planet_radius : float
        Radius in m; the largest translation is drawn as a tenth of it.

    Returns
    -------
    (float, float, str or None)
        Factors on translations and on angles (both 1 when nothing moves),
        and which kind, ``'rotations'`` or ``'translations'``, was
        negligible and took the other's factor.

    """
    largest = max(translation, rotation_displacement)
    if largest == 0.0:
        return 1.0, 1.0, None
    if rotation_displacement <= NEGLIGIBLE * largest:
        gain = TRANSLATION_FRACTION * planet_radius / translation
        # An angle gain g multiplies r·θ by g: the same factor as a translation gain g.
        return gain, gain, 'rotations'
    gain = math.radians(ROTATION_MARK_DEG) / rotation
    if translation <= NEGLIGIBLE * largest:
        return gain, gain, 'translations'
    return TRANSLATION_FRACTION * planet_radius / translation, gain, None


class Drawing:
    """
    Bodies of one gearbox for the drawing, in Rerun's 2-D view coordinates.

    Parameters
    ----------
    bodies : list of Body
        From the formulation.
    physical : ndarray, shape (T, n)
        Physical coordinates of the first response chunk (sets the gains).
    highest_hz : float
        Highest natural frequency (sets the frame stride).
    planet_radius : float
        Radius in m that the largest translation is scaled to a tenth of.
    unit : float
        Size of the unit of ``physical`` and of what :meth:`frames` gets, in m
        and rad (1e-6: µm and µrad).

    """

    def __init__(self, bodies, physical, highest_hz, planet_radius, unit=1.0):
        self.bodies = list(bodies)
        self.entities = [entity_path(b) for b in self.bodies]
        self.colors = body_colors([b.kind for b in self.bodies])
        self.centres = np.array([[b.centre[0], -b.centre[1]] for b in self.bodies])
        q = physical
        # own[k] @ q.T: translation along the body's own axes (m), and its
        # counter-clockwise rotation (rad); select: the same in the drawing's
        # x and y (a planet's radial and tangential axes in Lin & Parker's model).
        own = np.zeros((3, len(self.bodies), q.shape[1]))
        select = np.zeros_like(own)
        for b, body in enumerate(self.bodies):
            cos, sin = math.cos(body.frame_rad), math.sin(body.frame_rad)
            for k, index, factor in ((0, body.x, 1.0), (1, body.y, 1.0),
                                     (2, body.rotation, body.rotation_per_unit)):
                if index is not None:
                    own[k, b, index] = factor * unit
            select[0, b] = cos * own[0, b] - sin * own[1, b]
            select[1, b] = sin * own[0, b] + cos * own[1, b]
            select[2, b] = own[2, b]
        self._own, self._select = own, select
        self._radii = np.array([b.radius for b in self.bodies])
        self._planet_radius = planet_radius
        self._amplify(q)
        radius = max(b.radius for b in self.bodies)
        self.extent = radius
        self.line_radius = 0.004 * radius
        self.highest_hz = float(highest_hz)

    def _gains(self, q):
        """
        Return, per motion of ``q`` (M, F, n), its gains and largest motions.

        Rows (translation gain, rotation gain, negligible kind, largest
        translation in m, largest rotation in rad): each motion's own
        (:func:`gains`).
        """
        own = self._own
        translations = np.abs(q @ own[:2].reshape(-1, q.shape[-1]).T)
        angles = np.abs(q @ own[2].T)
        rows = []
        for t, r_theta, theta in zip(translations.max(axis=(1, 2), initial=0.0),
                                     (angles * self._radii).max(axis=(1, 2), initial=0.0),
                                     angles.max(axis=(1, 2), initial=0.0)):
            rows.append(gains(float(t), float(r_theta), float(theta), self._planet_radius)
                        + (float(t), float(theta)))
        return rows

    def _weights(self, translation_gain, rotation_gain):
        """Rows (3 B, n): drawn x, y and rotation of every body from the physical coordinates."""
        # Drawn (view) coordinates: y is negated.
        return (self._select * np.array([translation_gain, -translation_gain,
                                         -rotation_gain])[:, None, None]
                ).reshape(-1, self._select.shape[2])

    def _amplify(self, q):
        ((self.translation_gain, self.rotation_gain, self.negligible, self.largest_translation,
          self.largest_rotation),) = self._gains(q[None])
        # Angles halved for the quaternions.
        self._weights_half = self._weights(self.translation_gain, 0.5 * self.rotation_gain)

    def each_amplified(self, physical):
        """
        Return the drawn motion of M motions, each with the gains it sets alone.

        What :meth:`amplified_for` and :meth:`motion` give one motion at a
        time, for all at once (a mode is too small for numpy's cost per call).

        Parameters
        ----------
        physical : ndarray, shape (M, F, n)
            Physical coordinates of the F frames of each motion.

        Returns
        -------
        translation : ndarray, shape (M, F, B, 2)
            Drawn centre of every body, in view coordinates.
        angle : ndarray, shape (M, F, B)
            Drawn counter-clockwise rotation of every body in rad.

        """
        q = np.asarray(physical, dtype=float)
        weights = np.array([self._weights(gain, turn) for gain, turn, *_ in self._gains(q)])
        x, y, angle = np.moveaxis((weights @ q.transpose(0, 2, 1)).reshape(
            len(q), 3, len(self.bodies), q.shape[1]), 3, 2).transpose(1, 0, 2, 3)
        translation = np.stack([x + self.centres[:, 0], y + self.centres[:, 1]], axis=-1)
        return translation, angle

    def amplified_for(self, physical):
        """
        Return a copy of this drawing with the gains that ``physical`` sets.

        The same bodies and unit; only the gains (and the largest motions)
        follow ``physical``, shape (T, n): the drawing of another motion
        without rebuilding the bodies' axes.
        """
        drawing = copy.copy(self)
        drawing._amplify(physical)
        return drawing

    def stride(self, sample_rate_hz):
        """Draw every ``stride``-th sample: at most 10 frames per period of f_max."""
        if self.highest_hz <= 0:
            return 1
        return max(1, int(math.ceil(sample_rate_hz / (DRAWING_FRAMES_PER_PERIOD
                                                      * self.highest_hz))))

    def outlines(self):
        """
        Entity path, outline strips (body coordinates), colours and label of every body.

        Each outline is the pitch circle and a rotation mark: a radius of each
        planet pointing away from the centre, a radius at 12 o'clock for the
        central bodies (a tick outside the ring, for the ring); the carrier
        is its circle and an arm to every planet. The circle has the body's
        colour, the mark its darker shade. The label (``(position, text)``
        in body coordinates, or None) numbers the planets 1..N, beside their
        centre, off the radial line of the mark and the carrier's arm.
        """
        angles = np.linspace(0.0, 2 * np.pi, CIRCLE_POINTS)
        circle = np.stack([np.cos(angles), np.sin(angles)], axis=1)
        up = np.array([0.0, -1.0])
        planets = self.centres[[b.kind == 'planet' for b in self.bodies]]
        result = []
        for body, centre, color in zip(self.bodies, self.centres, self.colors):
            outline = [body.radius * circle]
            label = None
            if body.kind == 'ring':
                outline.append(np.stack([body.radius * up, 1.12 * body.radius * up]))
            elif body.kind == 'planet':
                outward = centre / max(np.linalg.norm(centre), 1e-300)
                outline.append(np.stack([np.zeros(2), body.radius * outward]))
                # Beside the centre, across the radial line on which the
                # rotation mark and the carrier's arm (Lin & Parker) run.
                aside = np.array([outward[1], -outward[0]])
                label = (0.45 * body.radius * aside, body.name.split()[-1])
            elif body.kind == 'carrier':
                outline += [np.stack([np.zeros(2), arm]) for arm in planets]
            else:
                outline.append(np.stack([np.zeros(2), body.radius * up]))
            mark = color if body.kind == 'carrier' else shade(color)
            result.append((entity_path(body), outline, [color] + [mark] * (len(outline) - 1),
                           label))
        return result

    def motion(self, q):
        """
        Return the translation (F, B, 3) and rotation quaternion (F, B, 4) of every body.

        Parameters
        ----------
        q : ndarray, shape (F, n)
            Physical coordinates of the drawn frames.

        Returns
        -------
        translation, quaternion : ndarray
            Bodies in the order of :meth:`outlines`; quaternions as (x, y, z, w).

        """
        translation, quaternion = self.frames(q, np.float64)
        return translation.transpose(1, 0, 2), quaternion.transpose(1, 0, 2)

    def frames(self, q, dtype=np.float32):
        """
        Return :meth:`motion` body by body, as Rerun takes it.

        Returns
        -------
        translation, quaternion : ndarray, shape (B, F, 3) and (B, F, 4)
            C-contiguous, so that ``translation[b]`` is one body's column;
            ``dtype`` float32 by default, Rerun's type.

        """
        bodies, frames = len(self.bodies), len(q)
        x, y, half_angle = (self._weights_half @ q.T).reshape(3, bodies, frames)
        translation = np.zeros((bodies, frames, 3), dtype)
        np.add(x, self.centres[:, :1], out=translation[:, :, 0], casting='unsafe')
        np.add(y, self.centres[:, 1:], out=translation[:, :, 1], casting='unsafe')
        quaternion = np.zeros((bodies, frames, 4), dtype)
        half_angle = half_angle.astype(dtype)
        np.sin(half_angle, out=quaternion[:, :, 2])
        np.cos(half_angle, out=quaternion[:, :, 3])
        return translation, quaternion

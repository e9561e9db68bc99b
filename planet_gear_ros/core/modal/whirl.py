# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Whirl sense of the translational modes at carrier speed: forward or backward.

A mode q(t) = Re(φ e^{iωt}) (ω > 0) moves a body's centre along an ellipse
(x, y) = Re((a, b) e^{iωt}). Its mean angular momentum about the nominal
centre, per unit mass, is <x ẏ − y ẋ> = ω Im(a b̄): positive for a
counter-clockwise orbit. The sense of a mode is that of the sum over the
central members (carrier, ring, sun) of m Im(a b̄), in the frame that
turns with the carrier (the coordinates' frame). The carrier turns
counter-clockwise for Ω > 0 (doc/model.md, *Rotating frame*), so a
counter-clockwise orbit is **forward** (with the carrier) for Ω > 0 and
**backward** for Ω < 0.

The sense does not depend on the eigenvector's scale or phase (φ → c φ
multiplies a b̄ by |c|²). A mode at rest, a rotational or planet mode, or a
translational mode whose orbits are lines (|Σ m Im(a b̄)| at most
LINEAR_FRACTION of Σ m (|a|² + |b|²) / 2, which a circle reaches) has no
sense: None.
"""

import numpy as np

#: Orbits flatter than this (angular momentum over that of a circle) count as lines.
LINEAR_FRACTION = 1e-3
CENTRAL = ('carrier', 'ring', 'sun')
#: Short marks of the senses (the rotordynamics notation), for labels and names.
WHIRL_MARKS = {'forward': 'FW', 'backward': 'BW'}


def whirl_senses(spectrum, bodies):
    """
    Return ``'forward'``, ``'backward'`` or None for every mode of a spectrum at speed.

    Parameters
    ----------
    spectrum : SpeedSpectrum
        Its ``modes`` (complex), ``classes``, ``mass_diagonal`` and
        ``carrier_speed`` Ω in rad/s.
    bodies : list of Body
        The formulation's bodies (``Formulation.bodies``): which coordinates
        translate a central member.

    Returns
    -------
    list
        One entry per mode; None where :mod:`this module <.whirl>` names no sense.

    """
    central = [b for b in bodies if b.kind in CENTRAL and b.x is not None and b.y is not None]
    speed = float(getattr(spectrum, 'carrier_speed', 0.0))
    modes = np.asarray(spectrum.modes)
    mass = np.asarray(spectrum.mass_diagonal)
    senses = []
    for i, kind in enumerate(spectrum.classes):
        if speed == 0.0 or kind != 'translational' or not central:
            senses.append(None)
            continue
        a = np.array([modes[b.x, i] for b in central])
        b = np.array([modes[body.y, i] for body in central])
        m = np.array([mass[body.x] for body in central])
        momentum = float(np.sum(m * np.imag(a * np.conj(b))))
        circle = float(np.sum(m * (np.abs(a) ** 2 + np.abs(b) ** 2))) / 2.0
        if circle == 0.0 or abs(momentum) <= LINEAR_FRACTION * circle:
            senses.append(None)
        else:
            senses.append('forward' if (momentum > 0) == (speed > 0) else 'backward')
    return senses

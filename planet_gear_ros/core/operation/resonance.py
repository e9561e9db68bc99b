# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Critical speeds and live separation margins of a gearbox in operation.

Generic in the spectrum: natural frequencies are given as a constant (n,)
array (fixed carrier) or per speed of a grid, (S, n) (rotating carrier,
gyroscopic terms), optionally with a callback to the model for exact
roots. Speeds in rad/s of the driven member, frequencies in Hz.

Separation margin SM = 100 |f_n - k f_m| / (k f_m) in %: how far the
natural frequency lies from the excitation frequency, as in API 617 and
API 613 ("at least 10 % above or 10 % below any possible excitation
frequency"). Levels: OK for SM >= warn, WARN for SM >= error, else ERROR.
"""

import bisect
import dataclasses
import functools
import math
import typing

import numpy as np

from planet_gear_ros.core.schema import ParameterError

OK, WARN, ERROR, STALE = 0, 1, 2, 3  # diagnostic_msgs/DiagnosticStatus levels


class SpeedError(ParameterError):
    """
    A speed sample that is refused; ``source`` (= ``name``) names where it came from.

    ``level`` is the least level of the status that reports it: WARN, ERROR
    for a speed at which the model is unstable.
    """

    level = WARN

    @property
    def source(self):
        """Return where the sample came from (a topic, ``--speed``)."""
        return self.name


@dataclasses.dataclass(frozen=True)
class CriticalSpeed:
    """
    An input speed where harmonic ``harmonic`` of f_m meets a natural frequency.

    ``speed`` in rad/s, ``frequency_hz`` the common frequency in Hz,
    ``mode_number`` 1-based as in the spectrum table, ``suppressed`` True
    when the rule (:class:`~planet_gear_ros.core.forced.driven.DrivenPairs`
    in a revision: the meshes do not drive the mode; a bare ``Phasing``:
    phasing cancels the harmonic) says the pair is not excited;
    ``participation`` its share (NaN from a bare phasing rule) and
    ``reason`` why it is not driven (``'phasing'``, ``'mesh'``; ``''``
    when driven).
    """

    speed: float
    harmonic: int
    mode_number: int
    mode_class: str
    wave_number: int
    frequency_hz: float
    suppressed: bool
    participation: float = math.nan
    reason: str = ''


def _speed_grid(speeds):
    speeds = np.asarray(speeds, dtype=float)
    if speeds.ndim != 1 or speeds.size < 1 or not np.all(np.isfinite(speeds)):
        raise ValueError('speeds: must be a non-empty 1-D array of finite rad/s')
    if speeds[0] < 0 or np.any(np.diff(speeds) <= 0):
        raise ValueError('speeds: must be >= 0 and strictly increasing')
    return speeds


def _per_speed(values, rows, n, name):
    array = np.asarray(values)
    if array.shape == (n,):
        return np.broadcast_to(array, (rows, n))
    if array.shape != (rows, n):
        raise ValueError(f'{name}: must have shape ({n},) or ({rows}, {n}), not {array.shape}')
    return array


class _Spectra:
    """Natural frequencies over the speed grid: constant (1 row) or PCHIP in speed."""

    def __init__(self, speeds, frequencies_hz, classes, wave_numbers):
        self.speeds = _speed_grid(speeds)
        freqs = np.asarray(frequencies_hz, dtype=float)
        self.constant = freqs.ndim == 1 or freqs.shape[0] == 1
        freqs = np.atleast_2d(freqs)
        rows = 1 if self.constant else len(self.speeds)
        if freqs.shape[0] != rows or not np.all(np.isfinite(freqs)) or np.any(freqs < 0):
            raise ValueError(f'frequencies_hz: must be (n,) or ({len(self.speeds)}, n) finite '
                             'values >= 0 Hz')
        self.frequencies = freqs
        self.classes = _per_speed(classes, rows, freqs.shape[1], 'classes')
        self.wave_numbers = _per_speed(wave_numbers, rows, freqs.shape[1], 'wave_numbers')
        #: Modes that are not rigid (0 Hz) everywhere.
        self.live = np.any(freqs > 0, axis=0)
        if not self.constant:
            # Coefficients per interval (S-1, 4, n), evaluated by hand: a scipy
            # call per speed sample costs more than the rest of a margin.
            # scipy.interpolate costs ~0.3 s to import: only speed-dependent spectra need it.
            from scipy.interpolate import PchipInterpolator
            pchip = PchipInterpolator(self.speeds, freqs, axis=0)
            self.coefficients = np.ascontiguousarray(np.moveaxis(pchip.c, 0, 1))
            self._table = self.coefficients.transpose(0, 2, 1).tolist()  # (S-1, n, 4)
            self._x = self.speeds.tolist()
            self._middles = (0.5 * (self.speeds[:-1] + self.speeds[1:])).tolist()

    def locate(self, speed):
        """Return (interval, offset in rad/s, nearest grid row) of ``speed``."""
        if self.constant:
            return 0, 0.0, 0
        i = min(max(bisect.bisect_right(self._x, speed) - 1, 0), len(self._x) - 2)
        return i, speed - self._x[i], i if speed < self._middles[i] else i + 1

    def frequency(self, interval, offset, mode):
        """Return f in Hz of one sorted branch, ``offset`` rad/s into a grid interval."""
        a0, a1, a2, a3 = self._table[interval][mode]
        return ((a0 * offset + a1) * offset + a2) * offset + a3

    def branch(self, mode):
        """Return f(speed) in Hz of one sorted branch, on Python floats."""
        def frequency(speed):
            i, t, _ = self.locate(speed)
            return self.frequency(i, t, mode)
        return frequency

    def excited(self, phasing, harmonics):
        """Return bool (K, rows, n): phasing lets harmonic k excite the mode."""
        return np.stack([phasing.excited(k, self.wave_numbers) for k in harmonics])


def _roots_on_grid(spectra, c, harmonic, frequencies_at):
    """(speed, mode) pairs in the grid's span where harmonic · c · Ω = f_mode(Ω)."""
    speeds = spectra.speeds
    g = harmonic * c * speeds[:, None] - spectra.frequencies
    rows, modes = np.nonzero((g == 0) & (speeds[:, None] > 0) & spectra.live)
    roots = [(speeds[i], j) for i, j in zip(rows, modes)]
    for i, j in zip(*np.nonzero((g[:-1] * g[1:] < 0) & spectra.live)):
        a, b = speeds[i], speeds[i + 1]
        frequency = spectra.branch(j)
        if frequencies_at is not None:
            def exact(w, j=j):
                return float(frequencies_at(w)[j])
            # The model refines the root unless it disagrees with the grid's bracket.
            if (harmonic * c * a - exact(a)) * (harmonic * c * b - exact(b)) < 0:
                frequency = exact
        from scipy.optimize import brentq
        root = brentq(lambda w: harmonic * c * w - frequency(w), a, b, xtol=1e-12 * max(b, 1.0))
        roots.append((root, j))
    return roots


def critical_speeds(speeds, frequencies_hz, mesh_hz_per_rad_s, harmonics, classes,
                    wave_numbers, phasing, frequencies_at=None):
    """
    Every input speed in [speeds[0], speeds[-1]] where k · f_m meets a natural frequency.

    Parameters
    ----------
    speeds : array_like, shape (S,)
        Ascending input speeds in rad/s; for a constant spectrum only the
        span [speeds[0], speeds[-1]] is used.
    frequencies_hz : array_like, shape (n,) or (S, n)
        Natural frequencies in Hz, constant or per speed (sorted per row;
        crossing branches are fine). 0 Hz (rigid) modes are skipped.
    mesh_hz_per_rad_s : float
        c of :attr:`Gearing.mesh_hz_per_rad_s`: f_m = c Ω.
    harmonics : iterable of int
        Harmonics k of the mesh frequency.
    classes, wave_numbers : array_like, shape (n,) or (S, n)
        Class name and cyclic wave number (-1 unknown) of each mode.
    phasing : Phasing or DrivenPairs
        Decides which (harmonic, mode) pairs are suppressed (a revision
        gives :class:`~planet_gear_ros.core.forced.driven.DrivenPairs`).
    frequencies_at : callable, optional
        ``frequencies_at(speed) -> (n,)`` Hz of the model itself; refines
        speed-dependent roots exactly (else: on the PCHIP interpolant).

    Returns
    -------
    tuple of CriticalSpeed
        Sorted by speed. Constant spectra: Ω = f / (k c) exactly.
        Speed-dependent: sign changes on the grid refined by Brent's method
        (a curve that only touches a harmonic line between two grid speeds
        is not found).

    """
    spectra = _Spectra(speeds, frequencies_hz, classes, wave_numbers)
    low, high = spectra.speeds[0], spectra.speeds[-1]
    c = float(mesh_hz_per_rad_s)
    harmonics = [int(k) for k in harmonics]
    excited = spectra.excited(phasing, harmonics)
    shares = (np.stack([phasing.participation(k, spectra.wave_numbers) for k in harmonics])
              if hasattr(phasing, 'participation') else np.full(excited.shape, math.nan))
    if frequencies_at is not None:
        # Once per speed: the brackets of several modes and harmonics share
        # grid speeds, and brentq evaluates a bracket's ends again after the
        # check of its sign.
        frequencies_at = functools.cache(frequencies_at)
    found = []
    for ki, k in enumerate(harmonics):
        if spectra.constant:
            omega = spectra.frequencies[0] / (k * c)
            inside = spectra.live & (omega >= low) & (omega <= high * (1 + 1e-12))
            roots = [(omega[j], j) for j in np.flatnonzero(inside)]
        else:
            roots = _roots_on_grid(spectra, c, k, frequencies_at)
        for omega, j in roots:
            row = spectra.locate(omega)[2]
            wave = int(spectra.wave_numbers[row, j])
            driven = bool(excited[ki, row, j])
            reason = '' if driven else (phasing.reason(k, wave) if hasattr(
                phasing, 'reason') else 'phasing')
            found.append(CriticalSpeed(
                float(omega), k, int(j) + 1, str(spectra.classes[row, j]), wave,
                float(k * c * omega), not driven, float(shares[ki, row, j]), reason))
    return tuple(sorted(found, key=lambda r: (r.speed, r.harmonic, r.mode_number)))


# --------------------------------------------------------------------- margins

class Margin(typing.NamedTuple):
    """
    Separation of the nearest excitable (harmonic, mode) pair at one speed.

    ``speed`` rad/s, frequencies Hz, ``margin_percent`` = 100 |f_n - k f_m|
    / (k f_m); ``inf`` with harmonic and mode_number 0 when nothing is
    excited (at rest, or every pair suppressed). A NamedTuple: it is made
    once per speed sample.
    """

    speed: float
    mesh_frequency_hz: float
    harmonic: int
    mode_number: int
    mode_class: str
    wave_number: int
    natural_frequency_hz: float
    excitation_hz: float
    margin_percent: float
    level: int


def margin_level(margin_percent, warn_percent, error_percent, previous=OK,
                 hysteresis_percent=0.0):
    """
    Return OK at or above ``warn_percent``, WARN at or above ``error_percent``, else ERROR.

    A raised ``previous`` level (WARN, ERROR) is kept until the margin
    clears that level's threshold by ``hysteresis_percent`` points, so that a
    speed hovering at a threshold does not make the status chatter (the
    deadband of alarm practice); a rise in severity applies at once.

    Examples
    --------
    >>> margin_level(10.5, 10.0, 5.0)
    0
    >>> margin_level(10.5, 10.0, 5.0, previous=WARN, hysteresis_percent=1.0)
    1
    >>> margin_level(11.5, 10.0, 5.0, previous=WARN, hysteresis_percent=1.0)
    0

    """
    def level(percent):
        if percent >= warn_percent:
            return OK
        return WARN if percent >= error_percent else ERROR
    now = level(margin_percent)
    if previous == STALE or now >= previous:
        return now
    return min(previous, level(margin_percent - hysteresis_percent))


def check_speed(value, max_speed, source='input_speed', unstable=None):
    """
    Return ``value`` as float rad/s, or raise :class:`SpeedError` naming ``source``.

    Refused: non-numbers, NaN and inf, negative speeds and speeds above
    ``max_speed`` (margins are only precomputed on [0, max_speed]). With
    ``unstable`` (the sentence of a stability limit, ``max_speed`` its last
    stable speed) a faster sample is refused at level ERROR: the linear
    model has no natural frequencies there.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise SpeedError(source, 'must be a number of rad/s', value)
    value = float(value)
    if not math.isfinite(value):
        raise SpeedError(source, 'must be finite', value)
    if value < 0:
        raise SpeedError(source, 'must be >= 0 rad/s (speed of the driven member)', value)
    if value > max_speed and unstable is not None:
        error = SpeedError(source, f'is beyond the stable range: {unstable}', value)
        error.level = ERROR
        raise error
    if value > max_speed:
        raise SpeedError(source, f'exceeds max_input_speed = {max_speed:g} rad/s, the end of '
                         'the precomputed curves', value)
    return value


def speed_from_joint_state(names, velocities, joint_name):
    """
    Return the velocity of ``joint_name`` from a JointState's name and velocity lists.

    Raises
    ------
    SpeedError
        Naming joint_states when the joint is absent or has no velocity.

    """
    names = list(names)
    if joint_name not in names:
        shown = ', '.join(names[:8]) + (', ...' if len(names) > 8 else '')
        raise SpeedError('joint_states', f'has no joint named {joint_name!r} '
                         f'(names: {shown or "none"})')
    index = names.index(joint_name)
    if len(velocities) <= index:
        raise SpeedError('joint_states', f'has no velocity for {joint_name!r} (velocity holds '
                         f'{len(velocities)} values for {len(names)} names)')
    return velocities[index]


class MarginTable:
    """
    Live margins from a revision's precomputed spectra, without eigensolves.

    Constant spectra: the excitable critical speeds ρ = f / (k c) of all
    pairs sorted once; since SM = 100 |f - k c Ω| / (k c Ω) = 100 |ρ - Ω| / Ω
    the nearest pair is the nearest ρ, found by bisection (O(log(K n))).
    Speed-dependent spectra: the PCHIP interpolant of :func:`critical_speeds`
    at Ω and one vectorised minimum over the K × n pairs. Parameters as
    for :func:`critical_speeds`; ``max_speed`` defaults to speeds[-1];
    ``unstable``: what :func:`check_speed` says beyond ``max_speed`` when
    that is the end of the stable range.
    """

    def __init__(self, speeds, frequencies_hz, mesh_hz_per_rad_s, harmonics, classes,
                 wave_numbers, phasing, warn_percent=10.0, error_percent=5.0, max_speed=None,
                 hysteresis_percent=0.0, unstable=None):
        self._spectra = spectra = _Spectra(speeds, frequencies_hz, classes, wave_numbers)
        self.c = float(mesh_hz_per_rad_s)
        self.harmonics = [int(k) for k in harmonics]
        self.warn_percent, self.error_percent = float(warn_percent), float(error_percent)
        self.hysteresis_percent = float(hysteresis_percent)
        self.max_speed = float(spectra.speeds[-1] if max_speed is None else max_speed)
        self.unstable = unstable
        # excitable[row][harmonic index, mode], rigid modes never.
        excitable = np.moveaxis(spectra.excited(phasing, self.harmonics) & spectra.live, 1, 0)
        self._classes = spectra.classes.tolist()
        self._waves = spectra.wave_numbers.tolist()
        if spectra.constant:
            f = spectra.frequencies[0].tolist()
            self._pairs = sorted((f[j] / (k * self.c), k, j + 1, self._classes[0][j],
                                  self._waves[0][j], f[j])
                                 for i, k in enumerate(self.harmonics) for j in range(len(f))
                                 if excitable[0, i, j])
            self._rho = [p[0] for p in self._pairs]
        else:
            # f_j / k over interval i and the K x n pairs (harmonic-major), as
            # the Horner coefficients (S-1, 4, K n) of the offset in the
            # interval, twice: with the pairs the interval's lower and upper
            # grid rows excite (the others +inf): a sample's nearest pair is
            # then one product, a difference and an argmin (numpy's cost per
            # call, not the arithmetic, is a margin's price at 1 kHz).
            inverse_k = 1.0 / np.asarray(self.harmonics, dtype=float)
            per_pair = spectra.coefficients[:, :, None, :] * inverse_k[None, None, :, None]
            per_pair = per_pair.reshape(len(per_pair), 4, -1)
            flat = excitable.reshape(len(excitable), -1)
            self._scaled = [self._masked(per_pair, flat[:-1]), self._masked(per_pair, flat[1:])]
            self._inverse_k = inverse_k.tolist()

    @staticmethod
    def _masked(per_pair, excited):
        """Return coefficients (S-1, 4, K n) whose unexcited pairs evaluate to +inf."""
        scaled = per_pair.copy()
        scaled[:, :3][np.broadcast_to(~excited[:, None, :], scaled[:, :3].shape)] = 0.0
        scaled[:, 3][~excited] = np.inf
        return scaled

    def _nothing(self, speed, mesh):
        return Margin(speed, mesh, 0, 0, '', -1, 0.0, 0.0, math.inf, OK)

    def margin(self, speed, source='input_speed', previous=OK):
        """
        Return the :class:`Margin` at ``speed`` rad/s (checked by :func:`check_speed`).

        ``previous`` is the level of the speed before (for the hysteresis of
        :func:`margin_level`); OK for a first or a stale speed.
        """
        speed = check_speed(speed, self.max_speed, source, self.unstable)
        mesh = self.c * speed
        if speed == 0.0:
            return self._nothing(speed, mesh)
        if self._spectra.constant:
            rho = self._rho
            if not rho:
                return self._nothing(speed, mesh)
            i = bisect.bisect_left(rho, speed)
            if i == len(rho) or (i > 0 and speed - rho[i - 1] <= rho[i] - speed):
                i -= 1
            critical, k, number, kind, wave, natural = self._pairs[i]
            percent = 100.0 * abs(critical - speed) / speed
        else:
            i, t, row = self._spectra.locate(speed)
            # SM / 100 = |f / (k f_m) - 1|, least where |f / k - f_m| is.
            scaled = self._scaled[row - i][i]
            distance = np.abs(np.array((t * t * t, t * t, t, 1.0)) @ scaled - mesh)
            flat = int(distance.argmin())
            if distance[flat] == math.inf:
                return self._nothing(speed, mesh)
            ki, j = divmod(flat, len(self._classes[row]))
            natural = self._spectra.frequency(i, t, j)
            percent = 100.0 * abs(natural * (self._inverse_k[ki] / mesh) - 1.0)
            k, number = self.harmonics[ki], j + 1
            kind, wave = self._classes[row][j], self._waves[row][j]
        return Margin(speed, mesh, k, number, kind, wave, natural, k * mesh, percent,
                      margin_level(percent, self.warn_percent, self.error_percent, previous,
                                   self.hysteresis_percent))

# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The gearbox in operation, once per revision: critical speeds, margins, Campbell data.

:func:`analyse` is what :func:`~planet_gear_ros.core.revision.compute_revision`
adds to a revision: the input speeds ``linspace(0, max_input_speed,
campbell_speed_count)`` (rad/s of the driven member), the natural
frequencies over them (:func:`frequencies_at_speed`), the critical speeds of
harmonics 1..``mesh_harmonics``, driven or not (:mod:`~..forced.driven`), the
:class:`~.resonance.MarginTable` that answers live speed samples without an
eigensolve, and the :class:`Campbell` data (CLI ``campbell --json``, Rerun).

Two kinds of spectra, one code path (:mod:`.resonance` takes both):

* **speed-independent** (no gyroscopic or centripetal terms, e.g. the
  paper's fixed carrier): the spectrum at rest holds at every speed, shape
  (n,); harmonic k meets f_j at Ω = f_j / (k c) exactly;
* **speed-dependent** (the carrier turns and the formulation has G or K_Ω):
  frequencies per carrier speed Ω_c = (Ω_c / Ω) Ω of the grid, shape
  (S, n), crossings found on the grid and refined on the model itself.

**Unstable speeds.** Where the range reaches a speed at which the model is
unstable (flutter or divergence, :class:`~.gyroscopic.UnstableAtSpeedError`),
the analysis stops there: the first unstable speed is bracketed on the grid
and bisected (:data:`LIMIT_TOLERANCE`), named with its kind in
:attr:`Operation.stability_limit`, and every result (critical speeds,
margins, Campbell data) covers [0, the last stable speed] only.
"""

import dataclasses

import numpy as np

from planet_gear_ros.core import gyroscopic
from planet_gear_ros.core.forced.driven import driven_pairs
from planet_gear_ros.core.operation.gearing import (Gearing, is_equally_spaced, MODE_CLASSES,
                                                    Phasing, TWO_PI)
from planet_gear_ros.core.operation.resonance import critical_speeds, MarginTable
from planet_gear_ros.core.spectrum import modal_analysis

RPM_PER_RAD_S = 60.0 / TWO_PI
#: Relative width of the bracket in which the first unstable speed is bisected.
LIMIT_TOLERANCE = 1e-6


@dataclasses.dataclass(frozen=True)
class StabilityLimit:
    """
    The first speed of the analysed range at which the gearbox is unstable.

    Attributes
    ----------
    speed : float
        First unstable input speed in rad/s (within :data:`LIMIT_TOLERANCE`).
    stable_speed : float
        The last stable input speed found below it, rad/s: the end of every
        result of the analysis.
    carrier_speed : float
        The carrier speed Ω_c at ``speed``, rad/s.
    kind : str
        ``'divergence'`` (a real eigenvalue λ crosses 0: static buckling) or
        ``'flutter'`` (two modes merge into a complex pair, one growing).
    frequency_hz : float
        |Im λ| / 2π of the fastest growing eigenvalue (0 for divergence).
    dominant_dof : str
        The coordinate that moves most in it.
    message : str
        The core's sentence about it (:class:`~.gyroscopic.UnstableAtSpeedError`).

    """

    speed: float
    stable_speed: float
    carrier_speed: float
    kind: str
    frequency_hz: float
    dominant_dof: str
    message: str

    @property
    def summary(self):
        """One line: where and how the gearbox goes unstable, in rad/s and rpm."""
        return (f'unstable from input speed {self.speed:.6g} rad/s '
                f'({self.speed * RPM_PER_RAD_S:.6g} rpm): {self.kind} '
                f'(carrier speed {self.carrier_speed:.6g} rad/s, mostly {self.dominant_dof})'
                '; results end at the last stable speed '
                f'{self.stable_speed:.6g} rad/s')


@dataclasses.dataclass(frozen=True)
class SpeedSpectra:
    """
    Natural frequencies in Hz with their mode classes and cyclic wave numbers.

    Every array has shape (n,) for a spectrum that does not depend on speed,
    else (S, n), one row per speed, sorted per row; ``classes`` are names of
    :data:`~.gearing.MODE_CLASSES`, ``wave_numbers`` -1 where a mode has none.
    """

    frequencies_hz: np.ndarray
    classes: np.ndarray
    wave_numbers: np.ndarray

    @property
    def speed_dependent(self):
        """Return True for one row per speed."""
        return np.ndim(self.frequencies_hz) == 2


def frequencies_at_speed(parameters, carrier_speeds, spectrum=None):
    """
    Return the :class:`SpeedSpectra` of ``parameters`` at the carrier speeds Ω_c.

    Parameters
    ----------
    parameters : Parameters
        Validated parameter set of any formulation.
    carrier_speeds : array_like, shape (S,)
        Carrier speeds in rad/s (absolute).
    spectrum : Spectrum, optional
        The spectrum at rest of ``parameters``, if already solved.

    Returns
    -------
    SpeedSpectra
        Shape (n,) when the formulation has neither gyroscopic nor
        centripetal terms: the spectrum at rest (``spectrum``, else solved
        here), valid at every speed.

        Shape (S, n) for a formulation whose carrier speed enters the model
        (M q'' + Ω_c G q' + (K - Ω_c² K_Ω) q = 0): one row per speed, from
        :func:`~planet_gear_ros.core.gyroscopic.frequencies_at_speed`, with
        the class and wave number of each frequency's symmetry block (the
        rigid motions constrained out at speed are ``'rigid'``, at 0 Hz;
        merged blocks are ``mixed``). A row is NaN where the gearbox is
        unstable at that speed.

    """
    form = parameters.formulation
    if form.speed_dependent(parameters):
        frequencies, codes, waves = gyroscopic.frequencies_at_speed(
            parameters, carrier_speeds, classes=True)
        names = np.array(MODE_CLASSES + ('rigid',))
        # Codes: 0..2 a class, -2 a rigid motion, -1 or -3 merged/unstable.
        index = np.where(codes >= 0, codes, np.where(codes == -2, len(MODE_CLASSES),
                                                     len(MODE_CLASSES) - 1))
        return SpeedSpectra(frequencies, names[index], waves)
    if spectrum is None:
        spectrum = modal_analysis(parameters)
    return SpeedSpectra(spectrum.frequencies_hz, np.asarray(spectrum.classes),
                        spectrum.wave_numbers)


@dataclasses.dataclass(frozen=True)
class Campbell:
    """
    The Campbell diagram as data: natural frequencies and harmonic lines over speed.

    Attributes
    ----------
    speeds_rad_s : ndarray, shape (S,)
        Input speeds of the driven member in rad/s, ascending from 0.
    frequencies_hz : ndarray, shape (S, n)
        Natural frequencies in Hz per speed (a constant spectrum repeated).
    classes : ndarray of str, shape (S, n)
        Class of each mode at each speed.
    harmonics : tuple of int
        Mesh harmonics k.
    mesh_hz_per_rad_s : float
        c: f_m = c Ω in Hz for Ω in rad/s.
    critical_speeds : tuple of CriticalSpeed
        Where harmonic lines meet natural frequencies (:mod:`.resonance`).
    speed_dependent : bool
        The frequencies come from a spectrum per speed.
    stability_limit : StabilityLimit or None
        Where the range turned unstable (the data end before it).
    rigid_count : int
        Rigid motions constrained out of the spectra at speed (their rows
        are 0 Hz, class ``'rigid'``); 0 for a spectrum at rest.

    """

    speeds_rad_s: np.ndarray
    frequencies_hz: np.ndarray
    classes: np.ndarray
    harmonics: tuple
    mesh_hz_per_rad_s: float
    critical_speeds: tuple
    speed_dependent: bool = False
    stability_limit: StabilityLimit = None
    rigid_count: int = 0

    @property
    def speeds_rpm(self):
        """Input speeds in rpm, shape (S,)."""
        return self.speeds_rad_s * RPM_PER_RAD_S

    @property
    def harmonic_lines_hz(self):
        """Excitation frequencies k c Ω in Hz, shape (K, S)."""
        return (np.asarray(self.harmonics, dtype=float)[:, None] * self.mesh_hz_per_rad_s
                * self.speeds_rad_s[None, :])

    def to_dict(self):
        """JSON-ready dict: the attributes, harmonic_lines_hz, critical speeds as dicts."""
        return {
            'speeds_rad_s': self.speeds_rad_s.tolist(),
            'frequencies_hz': self.frequencies_hz.tolist(),
            'classes': self.classes.tolist(),
            'harmonics': list(self.harmonics),
            'mesh_hz_per_rad_s': self.mesh_hz_per_rad_s,
            'harmonic_lines_hz': self.harmonic_lines_hz.tolist(),
            'critical_speeds': [dataclasses.asdict(r) for r in self.critical_speeds],
            'speed_dependent': self.speed_dependent,
            'stability_limit': (None if self.stability_limit is None
                                else dataclasses.asdict(self.stability_limit)),
            'rigid_modes_removed': self.rigid_count,
        }


def campbell_data(speeds, frequencies_hz, mesh_hz_per_rad_s, harmonics, records,
                  classes=None, stability_limit=None, rigid_count=0):
    """
    Build :class:`Campbell` from arrays (a constant (n,) spectrum is repeated per speed).

    ``classes`` (n,) or (S, n) defaults to ``'mixed'`` everywhere.
    """
    speeds = np.asarray(speeds, dtype=float)
    freqs = np.asarray(frequencies_hz, dtype=float)
    shape = (len(speeds), freqs.shape[-1])
    classes = np.asarray('mixed' if classes is None else classes)
    return Campbell(speeds, np.broadcast_to(freqs, shape), np.broadcast_to(classes, shape),
                    tuple(int(k) for k in harmonics), float(mesh_hz_per_rad_s), tuple(records),
                    freqs.ndim == 2, stability_limit, int(rigid_count))


@dataclasses.dataclass(frozen=True)
class Operation:
    """
    What a revision knows about the gearbox in operation (:func:`analyse`).

    Attributes
    ----------
    gearing : Gearing
        Tooth counts, held and driven member; ``gearing.mesh_hz_per_rad_s``.
    phasing : Phasing
        Which wave numbers each mesh harmonic excites.
    critical_speeds : tuple of CriticalSpeed
        Sorted by speed, excited and suppressed ones.
    margins : MarginTable
        ``margins.margin(speed_rad_s, source)`` for every speed sample:
        returns a :class:`~.resonance.Margin`, raises
        :class:`~.resonance.SpeedError` for a refused sample.
    campbell : Campbell
        The Campbell data.
    stability_limit : StabilityLimit or None
        The first unstable speed of [0, max_input_speed], None if there is
        none; every other field covers [0, ``stability_limit.stable_speed``].
    driven : DrivenPairs
        Which pairs the meshes drive (:mod:`~planet_gear_ros.core.forced.driven`):
        what ``critical_speeds`` and ``margins`` call excited.

    """

    gearing: Gearing
    phasing: Phasing
    critical_speeds: tuple
    margins: MarginTable
    campbell: Campbell
    stability_limit: StabilityLimit = None
    driven: object = None


def analyse(parameters, spectrum, solver=frequencies_at_speed, rule=driven_pairs):
    """
    Compute the :class:`Operation` of ``parameters``, whose spectrum at rest is ``spectrum``.

    Parameters
    ----------
    parameters : Parameters
        Validated parameter set (``operation`` group and the gearbox).
    spectrum : Spectrum
        Its spectrum at rest (reused, not solved again, when it holds at
        every speed).
    solver : callable
        ``solver(parameters, carrier_speeds, spectrum) -> SpeedSpectra``,
        :func:`frequencies_at_speed` unless a test gives its own.
    rule : callable
        ``rule(parameters, spectrum, phasing, carrier_speeds or None)``: what
        decides which pairs are excited, :func:`~..forced.driven.driven_pairs`
        unless a test of a toy solver gives its own.

    Returns
    -------
    Operation

    """
    v = parameters
    gearing = Gearing.from_values(v)
    c = gearing.mesh_hz_per_rad_s
    speeds = np.linspace(0.0, v.max_input_speed, v.campbell_speed_count)
    harmonics = tuple(range(1, v.mesh_harmonics + 1))
    carrier_ratio = gearing.ratios.carrier
    spectra = solver(v, carrier_ratio * speeds, spectrum)
    limit = None
    if spectra.speed_dependent:
        unstable = np.flatnonzero(np.isnan(spectra.frequencies_hz).any(axis=1))
        if len(unstable):
            limit = stability_limit(v, speeds[unstable[0] - 1], speeds[unstable[0]],
                                    carrier_ratio)
            speeds, spectra = _stable_part(v, speeds[:unstable[0]], limit.stable_speed,
                                           spectra, unstable[0], carrier_ratio, solver,
                                           spectrum)

    def exact(speed):
        return solver(v, np.array([carrier_ratio * speed]), spectrum).frequencies_hz[0]
    phasing = Phasing(v.sun_teeth, v.ring_teeth, v.planet_count,
                      is_equally_spaced(v.formulation.angles_rad(v)))
    # Excited = driven by the meshes (the one definition), phasing its explanation.
    driven = rule(v, spectrum, phasing, carrier_ratio * speeds
                  if spectra.speed_dependent else None)
    arguments = (speeds, spectra.frequencies_hz, c, harmonics, spectra.classes,
                 spectra.wave_numbers, driven)
    # Speed-dependent roots are refined on the model itself, not its interpolant.
    records = critical_speeds(*arguments,
                              frequencies_at=exact if spectra.speed_dependent else None)
    margins = MarginTable(*arguments, warn_percent=v.margin_warn_percent,
                          error_percent=v.margin_error_percent,
                          max_speed=v.max_input_speed if limit is None else limit.stable_speed,
                          hysteresis_percent=v.margin_hysteresis_percent,
                          unstable=None if limit is None else limit.summary)
    rigid = int(np.sum(spectra.classes == 'rigid') // max(len(speeds), 1)
                if spectra.speed_dependent else 0)
    return Operation(gearing, phasing, records, margins,
                     campbell_data(speeds, spectra.frequencies_hz, c, harmonics, records,
                                   spectra.classes, limit, rigid), limit, driven)


def stability_limit(parameters, stable, unstable, carrier_ratio):
    """
    Bisect the first unstable input speed between a stable and an unstable one (rad/s).

    Returns
    -------
    StabilityLimit
        Its kind and eigenvalue from the model at the unstable end of the
        final bracket (width :data:`LIMIT_TOLERANCE` relative).

    """
    problem = gyroscopic.speed_problem(parameters)

    def error_at(speed):
        try:
            problem.solve(carrier_ratio * speed, modes=False)
        except gyroscopic.UnstableAtSpeedError as error:
            return error
        return None
    error = error_at(unstable)
    while unstable - stable > LIMIT_TOLERANCE * unstable:
        middle = 0.5 * (stable + unstable)
        found = error_at(middle)
        if found is None:
            stable = middle
        else:
            unstable, error = middle, found
    worst = error.eigenvalues[0]
    return StabilityLimit(float(unstable), float(stable), float(carrier_ratio * unstable),
                          error.kind, 0.0 if error.kind == 'divergence' else
                          float(abs(worst.imag) / TWO_PI), error.dominant_dofs[0], str(error))


def _stable_part(parameters, speeds, stable_speed, spectra, count, carrier_ratio, solver,
                 spectrum):
    """Return the grid rows below the first unstable one, the last stable speed appended."""
    end = solver(parameters, np.array([carrier_ratio * stable_speed]), spectrum)
    rows = [getattr(spectra, name)[:count] for name in ('frequencies_hz', 'classes',
                                                        'wave_numbers')]
    if stable_speed <= speeds[-1]:
        return speeds, SpeedSpectra(*rows)
    ends = (end.frequencies_hz, end.classes, end.wave_numbers)
    return (np.append(speeds, stable_speed),
            SpeedSpectra(*[np.concatenate([row, last]) for row, last in zip(rows, ends)]))

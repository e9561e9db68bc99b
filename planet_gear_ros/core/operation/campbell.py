# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The Campbell diagram as data: natural frequencies over speed, harmonic lines.

:func:`speed_spectra` gives the natural frequencies of a parameter set at
the carrier speeds of a grid, with the class and cyclic wave number of each;
:class:`Campbell` holds them beside the mesh harmonic lines and the critical
speeds (CLI ``campbell --json``, Rerun). The analysis of one revision that
builds them is :func:`~planet_gear_ros.core.revision.operation.analyse`.

Two kinds of spectra, one code path (:mod:`.resonance` takes both):

* **speed-independent** (no gyroscopic or centripetal terms, e.g. the
  paper's fixed carrier): the spectrum at rest holds at every speed, shape
  (n,); harmonic k meets f_j at Ω = f_j / (k c) exactly;
* **speed-dependent** (the carrier turns and the formulation has G or K_Ω):
  frequencies per carrier speed Ω_c = (Ω_c / Ω) Ω of the grid, shape
  (S, n), crossings found on the grid and refined on the model itself.
"""

import dataclasses

import numpy as np

from planet_gear_ros.core.modal import at_speed
from planet_gear_ros.core.modal.spectrum import modal_analysis
from planet_gear_ros.core.operation.gearing import MODE_CLASSES
from planet_gear_ros.core.units import RPM_PER_RAD_S


@dataclasses.dataclass(frozen=True)
class StabilityLimit:
    """
    The first speed of the analysed range at which the gearbox is unstable.

    Attributes
    ----------
    speed : float
        First unstable input speed in rad/s (within
        :data:`~planet_gear_ros.core.revision.operation.LIMIT_TOLERANCE`).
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
        The core's sentence about it (:class:`~.speed_problem.UnstableAtSpeedError`).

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
    ``problem`` is the :class:`~planet_gear_ros.core.modal.speed_problem.SpeedProblem`
    the rows were solved on (speed-dependent spectra; else None): more speeds
    of the same parameters are solved on it without preparing it again.
    """

    frequencies_hz: np.ndarray
    classes: np.ndarray
    wave_numbers: np.ndarray
    problem: object = dataclasses.field(default=None, compare=False, repr=False)

    @property
    def speed_dependent(self):
        """Return True for one row per speed."""
        return np.ndim(self.frequencies_hz) == 2


def speed_spectra(parameters, carrier_speeds, spectrum=None, problem=None):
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
    problem : SpeedProblem, optional
        The prepared problem of ``parameters``
        (:func:`~planet_gear_ros.core.modal.at_speed.speed_problem`), if
        already built (e.g. the ``problem`` of an earlier result).

    Returns
    -------
    SpeedSpectra
        Shape (n,) when the formulation has neither gyroscopic nor
        centripetal terms: the spectrum at rest (``spectrum``, else solved
        here), valid at every speed.

        Shape (S, n) for a formulation whose carrier speed enters the model
        (M q'' + Ω_c G q' + (K - Ω_c² K_Ω) q = 0): one row per speed, from
        :func:`~planet_gear_ros.core.modal.at_speed.frequencies_at_speed`, with
        the class and wave number of each frequency's symmetry block (the
        rigid motions constrained out at speed are ``'rigid'``, at 0 Hz;
        merged blocks are ``mixed``). A row is NaN where the gearbox is
        unstable at that speed. Its ``problem`` is the one they were solved on.

    """
    form = parameters.formulation
    if form.speed_dependent(parameters):
        problem = problem or at_speed.speed_problem(parameters)
        frequencies, codes, waves = at_speed.frequencies_at_speed(
            parameters, carrier_speeds, classes=True, problem=problem)
        names = np.array(MODE_CLASSES + ('rigid',))
        # Codes: 0..2 a class, -2 a rigid motion, -1 or -3 merged/unstable.
        index = np.where(codes >= 0, codes, np.where(codes == -2, len(MODE_CLASSES),
                                                     len(MODE_CLASSES) - 1))
        return SpeedSpectra(frequencies, names[index], waves, problem)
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

# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The gearbox in operation, once per revision: critical speeds, margins, Campbell data.

:func:`analyse` is what :func:`~planet_gear_ros.core.revision.compute_revision`
adds to a revision: the input speeds ``linspace(0, max_input_speed,
campbell_speed_count)`` (rad/s of the driven member), the natural
frequencies over them (:func:`speed_spectra`), the critical speeds of
harmonics 1..``mesh_harmonics``, driven or not (:mod:`~..forced.driven`), the
:class:`~.resonance.MarginTable` that answers live speed samples without an
eigensolve, and the :class:`Campbell` data (CLI ``campbell --json``, Rerun).

The spectra are speed-independent or speed-dependent, one code path
for both (:mod:`planet_gear_ros.core.operation.campbell`).

**Unstable speeds.** Where the range reaches a speed at which the model is
unstable (flutter or divergence, :class:`~.speed_problem.UnstableAtSpeedError`),
the analysis stops there: the first unstable speed is bracketed on the grid
and bisected (:data:`LIMIT_TOLERANCE`), named with its kind in
:attr:`Operation.stability_limit`, and every result (critical speeds,
margins, Campbell data) covers [0, the last stable speed] only.
"""

import dataclasses

import numpy as np

from planet_gear_ros.core.forced.driven import driven_pairs
from planet_gear_ros.core.modal import at_speed
from planet_gear_ros.core.modal.speed_problem import UnstableAtSpeedError
from planet_gear_ros.core.operation.campbell import (Campbell, campbell_data, speed_spectra,
                                                     SpeedSpectra, StabilityLimit)
from planet_gear_ros.core.operation.gearing import Gearing, is_equally_spaced, Phasing
from planet_gear_ros.core.operation.resonance import critical_speeds, MarginTable
from planet_gear_ros.core.units import TWO_PI

#: Relative width of the bracket in which the first unstable speed is bisected.
LIMIT_TOLERANCE = 1e-6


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


def analyse(parameters, spectrum, solver=speed_spectra, rule=driven_pairs):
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
        :func:`speed_spectra` unless a test gives its own.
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
                                    carrier_ratio, spectra.problem)
            speeds, spectra = _stable_part(v, speeds[:unstable[0]], limit.stable_speed,
                                           spectra, unstable[0], carrier_ratio, solver,
                                           spectrum)

    def exact(speed):
        if spectra.problem is not None:
            # The grid's problem: preparing it again per root evaluation cost ~80 % of a
            # Lin & Parker tolerance sample.
            return spectra.problem.frequencies_hz(carrier_ratio * speed)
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


def stability_limit(parameters, stable, unstable, carrier_ratio, problem=None):
    """
    Bisect the first unstable input speed between a stable and an unstable one (rad/s).

    ``problem`` is the prepared speed problem of ``parameters``, if built.

    Returns
    -------
    StabilityLimit
        Its kind and eigenvalue from the model at the unstable end of the
        final bracket (width :data:`LIMIT_TOLERANCE` relative).

    """
    problem = problem or at_speed.speed_problem(parameters)

    def error_at(speed):
        try:
            problem.solve(carrier_ratio * speed, modes=False)
        except UnstableAtSpeedError as error:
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
        return speeds, SpeedSpectra(*rows, spectra.problem)
    ends = (end.frequencies_hz, end.classes, end.wave_numbers)
    return (np.append(speeds, stable_speed),
            SpeedSpectra(*[np.concatenate([row, last]) for row, last in zip(rows, ends)],
                         spectra.problem))

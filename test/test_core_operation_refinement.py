# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Critical speeds refined on the grid's prepared speed problem, against a fresh one per evaluation.

The operation analysis solves the Campbell grid on one
:class:`~planet_gear_ros.core.modal.speed_problem.SpeedProblem` and refines
every root on that same problem; a solver that hands back no problem makes
:func:`~planet_gear_ros.core.revision.operation.analyse` solve each speed
from the parameters alone (a new problem each time), as it did before the
reuse. Both must give the same critical speeds, and those must be roots of
the model, not of the grid's interpolant.
"""

import dataclasses
import math

import numpy as np
import pytest

from planet_gear_ros.core import modal_analysis
from planet_gear_ros.core.design.planet_values import PlanetParameters
from planet_gear_ros.core.modal.at_speed import frequencies_at_speed, speed_problem
from planet_gear_ros.core.operation.campbell import speed_spectra
from planet_gear_ros.core.operation.gearing import Phasing
from planet_gear_ros.core.operation.resonance import critical_speeds
from planet_gear_ros.core.revision.operation import analyse
from planet_gear_ros_testing.lin_parker_cases import cooley_parker, CRITICAL_SPEED, lin_parker

TWO_PI = 2 * math.pi

CASES = {
    'symmetric blocks': lin_parker,
    'unequal spacing': lambda **changes: lin_parker(
        planet_angles_deg=[0.0, 91.0, 179.0, 272.0], **changes),
    'own planet masses': lambda **changes: PlanetParameters(
        lin_parker(**changes), {'planet_mass': [0.64, 0.66, 0.69, 0.65]}),
    'unstable range': lambda **changes: cooley_parker(max_input_speed=50000.0, **changes),
}


def fresh_solver(calls):
    """speed_spectra without its problem: analyse then solves every speed anew."""
    def solver(parameters, carrier_speeds, spectrum):
        calls.append(len(carrier_speeds))
        return dataclasses.replace(speed_spectra(parameters, carrier_speeds, spectrum),
                                   problem=None)
    return solver


def key(record):
    return (record.harmonic, record.mode_number, record.mode_class, record.wave_number,
            record.suppressed, record.reason)


@pytest.mark.parametrize('case', CASES)
def test_reused_problem_gives_the_critical_speeds_of_a_fresh_one(case):
    p = CASES[case]()
    spectrum = modal_analysis(p)
    reused = analyse(p, spectrum)
    calls = []
    fresh = analyse(p, spectrum, solver=fresh_solver(calls))
    assert sum(count == 1 for count in calls) > 10      # roots refined on a new problem each
    assert [key(r) for r in reused.critical_speeds] == [key(r) for r in fresh.critical_speeds]
    np.testing.assert_allclose([r.speed for r in reused.critical_speeds],
                               [r.speed for r in fresh.critical_speeds], rtol=1e-12, atol=0)
    np.testing.assert_array_equal(reused.campbell.frequencies_hz, fresh.campbell.frequencies_hz)
    assert reused.stability_limit == fresh.stability_limit
    if case == 'unstable range':
        assert reused.stability_limit is not None


@pytest.mark.parametrize('case', CASES)
def test_refined_roots_are_the_models_not_the_interpolants(case):
    # A coarse grid, where the interpolant's roots are off by more than 1e-8.
    p = CASES[case](campbell_speed_count=6)
    operation = analyse(p, modal_analysis(p))
    campbell = operation.campbell
    ratio = operation.gearing.ratios.carrier
    for record in operation.critical_speeds:
        # k f_m meets the mode's frequency solved afresh at the root's carrier speed.
        natural = frequencies_at_speed(p, [ratio * record.speed])[0][record.mode_number - 1]
        assert record.harmonic * campbell.mesh_hz_per_rad_s * record.speed == pytest.approx(
            natural, rel=1e-9)
        assert record.frequency_hz == pytest.approx(natural, rel=1e-9)
    # The interpolant's roots lie elsewhere: the refinement did move them.
    grid = speed_spectra(p, ratio * campbell.speeds_rad_s)
    np.testing.assert_array_equal(grid.frequencies_hz, campbell.frequencies_hz)
    rough = critical_speeds(campbell.speeds_rad_s, grid.frequencies_hz,
                            campbell.mesh_hz_per_rad_s, campbell.harmonics, grid.classes,
                            grid.wave_numbers, operation.driven)
    assert len(rough) == len(operation.critical_speeds)
    moved = [abs(a.speed - b.speed) / b.speed
             for a, b in zip(rough, operation.critical_speeds)]
    assert max(moved) > 1e-8


def test_speed_spectra_carry_their_problem_and_take_it_back():
    p = lin_parker()
    speeds = np.array([0.0, 120.0, 480.0])
    spectra = speed_spectra(p, speeds)
    assert spectra.problem is not None
    again = speed_spectra(p, speeds, problem=spectra.problem)
    assert again.problem is spectra.problem
    np.testing.assert_array_equal(again.frequencies_hz, spectra.frequencies_hz)
    assert (again.classes == spectra.classes).all()
    # A spectrum that does not depend on speed has no speed problem.
    assert speed_spectra(lin_parker().replace(model='pust_pesek_radolfova'),
                         speeds).problem is None


def test_problem_frequencies_are_the_grids_and_nan_where_unstable():
    values = cooley_parker(planet_count=4)
    problem = speed_problem(values)
    speeds = [0.0, 300.0, 0.9 * CRITICAL_SPEED]     # the last past the translational flutter
    grid = frequencies_at_speed(values, speeds)
    for row, speed in zip(grid, speeds):
        np.testing.assert_array_equal(problem.frequencies_hz(speed), row)
    assert np.isfinite(grid[:2]).all() and np.isnan(grid[2]).all()
    lam = problem.solve(300.0, modes=False)[0]
    np.testing.assert_array_equal(problem.frequencies_hz(300.0), np.abs(lam.imag) / TWO_PI)


def test_each_speed_is_asked_of_the_model_once():
    # |f0 ± w / 2π| seen from a turning frame: many brackets share grid speeds.
    f0, c = 1000.0, 2.0
    speeds = np.linspace(0.0, 1500.0, 31)

    def model(w):
        return np.array([f0 - w / TWO_PI, f0 + w / TWO_PI])
    asked = []

    def counted(w):
        asked.append(float(w))
        return model(w)
    grid = np.stack([model(w) for w in speeds])
    shape = grid.shape
    found = critical_speeds(speeds, grid, c, (1, 2, 3), np.full(shape, 'translational'),
                            np.ones(shape, int), Phasing(17, 51, 4, True), frequencies_at=counted)
    exact = sorted(f0 / (k * c + sign / TWO_PI) for k in (1, 2, 3) for sign in (1, -1)
                   if f0 / (k * c + sign / TWO_PI) <= speeds[-1])
    np.testing.assert_allclose([r.speed for r in found], exact, rtol=1e-12)
    assert len(found) == 6
    assert len(asked) == len(set(asked))
    # Every bracket's two ends were asked (the check of its sign), once.
    assert sum(w in set(speeds.tolist()) for w in asked) >= len(found)

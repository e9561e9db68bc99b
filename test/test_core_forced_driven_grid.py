# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The driven pairs of a speed grid against a loop over the modes, one group at a time.

The reference is the share of :func:`~planet_gear_ros.core.forced.participation.participation`
summed per cluster and wave number in a Python loop (what ``driven_pairs``
did before its groups were summed at once): the two must agree bitwise, for
equal and unequal spacing (modes without a wave number), per-planet values
and the paper's model at rest (a cluster of several wave numbers).
"""

import numpy as np
import pytest

from planet_gear_ros.core import Parameters
from planet_gear_ros.core.design.planet_values import PlanetParameters
from planet_gear_ros.core.forced.driven import driven_pairs, unit_excitation
from planet_gear_ros.core.forced.participation import participation
from planet_gear_ros.core.modal.at_speed import spectrum_at_speed
from planet_gear_ros.core.modal.spectrum import solve
from planet_gear_ros.core.operation.gearing import Phasing

SPEEDS = np.array([0.0, 150.0, 700.0, 2500.0])


def loop_share(spectrum, excitation, gyroscopic=None):
    """Per harmonic and mode: the larger of the sun and ring meshes' share of its group."""
    share = participation(spectrum, excitation, gyroscopic).share
    waves = np.asarray(spectrum.wave_numbers)
    per_mode = np.zeros(share.shape)
    groups = 0
    for cluster in spectrum.clusters:
        indices = np.asarray(cluster.indices)
        members = ([indices[waves[indices] == w] for w in sorted(set(waves[indices]))]
                   if np.all(waves[indices] >= 0) else [indices])
        for group in members:
            groups += 1
            per_mode[:, group] = np.sqrt((share[:, group] ** 2).sum(axis=1))[:, None]
    half = len(per_mode) // 2
    return np.maximum(per_mode[:half], per_mode[half:]), groups


def phasing(parameters):
    """Return a Phasing of the parameters (only handed through by driven_pairs)."""
    return Phasing(parameters.sun_teeth, parameters.ring_teeth, parameters.planet_count)


def per_planet():
    """Return Lin & Parker's example with planet masses and mesh stiffnesses per planet."""
    base = Parameters(model='lin_parker')
    return PlanetParameters(base, {
        'planet_mass': base.planet_mass * np.array([1.0, 1.03, 0.98, 1.01]),
        'sun_mesh_stiffness': base.sun_mesh_stiffness * np.array([1.0, 0.95, 1.02, 1.0])})


@pytest.mark.parametrize('make, paired', [
    (lambda: Parameters(model='lin_parker'), True),
    (lambda: Parameters(model='lin_parker', planet_count=4,
                        planet_angles_deg=(0.0, 80.0, 185.0, 270.0)), False),
    (per_planet, False),
], ids=['equally spaced', 'unequally spaced', 'per planet'])
def test_grid_shares_equal_the_loop_over_groups_at_every_speed(make, paired):
    parameters = make()
    spectrum = solve(parameters.formulation.model(parameters))
    driven = driven_pairs(parameters, spectrum, phasing(parameters), SPEEDS)
    excitation = unit_excitation(parameters)
    gyroscopic = parameters.formulation.gyroscopic(parameters)
    assert driven.share.shape[:2] == (parameters.mesh_harmonics, len(SPEEDS))
    for row, speed in enumerate(SPEEDS):
        expected, groups = loop_share(spectrum_at_speed(parameters, speed), excitation, gyroscopic)
        np.testing.assert_array_equal(driven.share[:, row], expected)
        # Some modes are driven, some not: the comparison is not of zeros alone.
        assert expected.max() > 0.1 and (expected < 1e-6).any()
        # Equal spacing at rest: pairs of one wave number, summed over two modes.
        assert (groups < expected.shape[1]) == (paired and speed == 0.0)


def test_unequal_spacing_is_compared_without_wave_numbers():
    parameters = Parameters(model='lin_parker', planet_count=4,
                            planet_angles_deg=(0.0, 80.0, 185.0, 270.0))
    waves = np.asarray(spectrum_at_speed(parameters, 700.0).wave_numbers)
    assert (waves < 0).any()


def test_paper_cluster_of_several_wave_numbers_is_split_as_the_loop_splits_it():
    parameters = Parameters(model='pust_pesek_radolfova')
    spectrum = solve(parameters.formulation.model(parameters))
    waves = np.asarray(spectrum.wave_numbers)
    mixed = [c for c in spectrum.clusters if len(set(waves[list(c.indices)])) > 1]
    assert mixed, 'the paper has a cluster of modes of several wave numbers'
    driven = driven_pairs(parameters, spectrum, phasing(parameters))
    expected, groups = loop_share(spectrum, unit_excitation(parameters))
    assert groups < expected.shape[1]
    np.testing.assert_array_equal(driven.share[:, 0], expected)

# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""Every registered formulation keeps the contract of the one interface."""

import numpy as np
import pytest

from planet_gear_ros.core import FORMULATIONS, modal_analysis, Parameters
from planet_gear_ros.core.formulations import formulation
from planet_gear_ros.core.schema import ParameterError
from planet_gear_ros.rerun_output.drawing import Drawing

MODELS = sorted(FORMULATIONS)


def _parameters(model, **changes):
    return Parameters(model=model, **changes)


@pytest.mark.parametrize('model', MODELS)
@pytest.mark.parametrize('count', [1, 3, 4, 6])
def test_model_matrices_are_consistent(model, count):
    p = _parameters(model, planet_count=count)
    m = p.formulation.model(p)
    n = p.formulation.dof_count(count)
    assert m.stiffness.shape == (n, n) and len(m.mass_diagonal) == n == len(m.dof_labels)
    assert len(set(m.dof_labels)) == n
    assert np.all(m.mass_diagonal > 0)
    np.testing.assert_array_equal(m.stiffness, m.stiffness.T)
    basis, classes, waves = m.symmetry
    np.testing.assert_allclose(basis.T @ basis, np.eye(n), atol=1e-12)
    assert set(classes.tolist()) <= {0, 1, 2} and len(waves) == n
    if m.rigid_motions.shape[1]:
        scale = np.abs(m.stiffness).max() * np.abs(m.rigid_motions).max()
        assert np.abs(m.stiffness @ m.rigid_motions).max() <= 1e-12 * scale
        gram = m.rigid_motions.T @ (m.mass_diagonal[:, None] * m.rigid_motions)
        np.testing.assert_allclose(gram, np.eye(gram.shape[0]), atol=1e-12)


@pytest.mark.parametrize('model', MODELS)
def test_complex_step_derivatives_equal_central_differences(model):
    p = _parameters(model)
    if 'mesh_force' in p.as_dict():
        # At 0 the paper's model switches from radial_mesh_stiffness to
        # eq. (2): K jumps there, so the derivative is checked under load.
        p = p.replace(mesh_force=1000.0)
    form = p.formulation
    for spec in form.schema:
        if not spec.continuous:
            continue
        value = getattr(p, spec.name)
        step = 1e-6 * max(abs(value), 1e-3 * (spec.high - spec.low) if value == 0 else 0.0)
        dmass, dstiffness = form.derivatives(p, spec.name)
        try:
            up = p.replace(**{spec.name: value + step})
            down = p.replace(**{spec.name: value - step})
        except ParameterError:  # at a bound: one-sided
            up, down = p.replace(**{spec.name: value + 2 * step}), p
        width = getattr(up, spec.name) - getattr(down, spec.name)
        k_up, k_down = form.model(up).stiffness, form.model(down).stiffness
        k_fd = (k_up - k_down) / width
        m_fd = (form.mass_diagonal(up) - form.mass_diagonal(down)) / width
        scale = max(np.abs(k_fd).max(), np.abs(dstiffness).max(), 1e-300)
        # Central differences: truncation ~ step², rounding ~ eps |K| / step.
        rounding = 8 * np.finfo(float).eps * np.abs(k_up).max() / width
        np.testing.assert_allclose(dstiffness, k_fd, atol=1e-6 * scale + rounding,
                                   err_msg=spec.name)
        np.testing.assert_allclose(dmass, m_fd, atol=1e-6 * max(np.abs(m_fd).max(), 1e-300),
                                   err_msg=spec.name)


@pytest.mark.parametrize('model', MODELS)
def test_bodies_point_at_their_own_coordinates(model):
    p = _parameters(model)
    form = p.formulation
    labels = form.dof_labels(p)
    used = []
    for body in form.bodies(p):
        assert body.radius > 0
        for index in (body.x, body.y, body.rotation):
            if index is not None:
                assert 0 <= index < len(labels)
                used.append(index)
    assert len(used) == len(set(used)), 'a coordinate drives two bodies'
    assert len([b for b in form.bodies(p) if b.kind == 'planet']) == p.planet_count


def test_unknown_model_is_refused_with_the_registered_names():
    with pytest.raises(ParameterError, match='model: must be one of'):
        Parameters(model='no_such_model')
    with pytest.raises(ParameterError, match='model: must be one of'):
        formulation('no_such_model')


def test_drawing_moves_each_body_by_its_own_coordinates():
    """Rigid rotation turns every body and moves none; a sun shift moves the sun only."""
    p = Parameters()
    spectrum = modal_analysis(p)
    bodies = p.formulation.bodies(p)
    rigid = p.formulation.rigid_motions(p).T
    drawing = Drawing(bodies, rigid, spectrum.frequencies_hz[-1], p.planet_radius)
    translation, quaternion = drawing.motion(rigid)
    np.testing.assert_allclose(translation[0, :, :2], drawing.centres, atol=1e-15)
    view_angle = 2 * np.arctan2(quaternion[0, :, 2], quaternion[0, :, 3])
    # Ring and planets are clockwise-positive, the sun counter-clockwise-
    # positive: in the rigid rotation ring and planets turn one way (the
    # view's angle is the clockwise one), the sun the other.
    assert np.all(view_angle[:-1] > 0) and view_angle[-1] < 0
    assert np.max(np.abs(view_angle)) == pytest.approx(np.radians(30.0))
    shift = np.zeros((1, len(spectrum.dof_labels)))
    shift[0, spectrum.dof_labels.index('x3')] = 1e-6
    moved, _ = Drawing(bodies, shift, 1.0, p.planet_radius).motion(shift)
    offsets = np.linalg.norm(moved[0, :, :2] - drawing.centres, axis=1)
    assert offsets[-1] == pytest.approx(0.1 * p.planet_radius)
    assert np.all(offsets[:-1] == 0.0)


@pytest.mark.parametrize('model', MODELS)
@pytest.mark.parametrize('count', [3, 4, 5])
def test_mesh_deflections_are_the_mesh_share_of_the_stiffness(model, count):
    # Independent of how they are extracted: K minus K with both mesh
    # stiffnesses set to 0 must be Σ k a aᵀ over the meshes exactly.
    p = _parameters(model, planet_count=count, planet_angles_deg=[10.0 + 70.0 * i
                                                                  for i in range(count)])
    meshes = p.formulation.mesh_deflections(p)
    n = p.formulation.dof_count(count)
    assert meshes.sun.shape == meshes.ring.shape == (count, n)
    unmeshed = p.replace(sun_mesh_stiffness=0.0, ring_mesh_stiffness=0.0)
    share = p.formulation.stiffness(p) - p.formulation.stiffness(unmeshed)
    expected = sum((a.T * k) @ a for a, k in ((meshes.sun, meshes.sun_stiffness),
                                              (meshes.ring, meshes.ring_stiffness)))
    np.testing.assert_allclose(share, expected, atol=1e-6 * np.abs(share).max())
    np.testing.assert_array_equal(meshes.sun_stiffness, p.sun_mesh_stiffness)
    # The gear train's rigid rotation deflects no mesh.
    rigid = p.formulation.model(p).rigid_motions
    if rigid.shape[1]:
        assert np.abs(np.concatenate([meshes.sun, meshes.ring]) @ rigid).max() <= 1e-12 * (
            np.abs(rigid).max())


@pytest.mark.parametrize('model', MODELS)
def test_supports_with_the_meshes_rebuild_a_stiffness_without_radial_mesh_springs(model):
    p = _parameters(model)
    form = p.formulation
    supports, meshes = form.supports(p), form.mesh_deflections(p)
    assert len(supports.labels) == len(supports.directions) == len(supports.stiffness)
    rebuilt = sum((a.T * k) @ a for a, k in (
        (supports.directions, supports.stiffness), (meshes.sun, meshes.sun_stiffness),
        (meshes.ring, meshes.ring_stiffness)))
    extra = {'pust_pesek_radolfova': {'radial_mesh_stiffness': 0.0}}.get(model, {})
    np.testing.assert_allclose(rebuilt, form.stiffness(p.replace(**extra)),
                               atol=1e-6 * np.abs(rebuilt).max())

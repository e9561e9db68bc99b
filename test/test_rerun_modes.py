# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""One mode at a time (the Modes tab) and the whirl sense of the modes at speed."""

import dataclasses
import types

import numpy as np
import pytest

from planet_gear_ros.core import Parameters
from planet_gear_ros.core.formulations.base import Body
from planet_gear_ros.core.modal.at_speed import spectrum_at_speed
from planet_gear_ros.core.modal.whirl import whirl_senses
from planet_gear_ros.core.revision import compute_revision, solve_revision
from planet_gear_ros.rerun_output import record_file, revision_entities
from planet_gear_ros.rerun_output.drawing import Drawing
from planet_gear_ros.rerun_output.mode_shapes import (mode_title, phase_motion, PHASES_DEG,
                                                      vibrating)
from planet_gear_ros.rerun_output.revision_entities import RevisionLog
from planet_gear_ros_testing.rerun_checks import Log, submit
from planet_gear_ros_testing.rrd_reader import blueprint_values, entity_paths, read_rows


def _rotating_body(natural, speed):
    """One body of unit mass on isotropic springs, in a frame turning at ``speed``."""
    # m q'' + Ω G q' + (K - Ω² K_Ω) q = 0, G = 2 m J, K_Ω = m I (doc/model.md).
    g = 2.0 * np.array([[0.0, -1.0], [1.0, 0.0]])
    k = (natural ** 2 - speed ** 2) * np.eye(2)
    system = np.block([[np.zeros((2, 2)), np.eye(2)], [-k, -speed * g]])
    lam, vectors = np.linalg.eig(system)
    keep = lam.imag > 0
    order = np.argsort(lam.imag[keep])
    spectrum = types.SimpleNamespace(
        carrier_speed=speed, frequencies_hz=lam.imag[keep][order] / (2 * np.pi),
        modes=vectors[:2, keep][:, order], classes=('translational', 'translational'),
        mass_diagonal=np.ones(2))
    return spectrum, [Body('sun', 'sun', 0.1, (0.0, 0.0), x=0, y=1)]


@pytest.mark.parametrize('speed', [10.0, -10.0])
def test_whirl_of_one_body_in_the_turning_frame_is_the_closed_form(speed):
    # Seen from a frame turning at Ω, a circular orbit at ω_n with the frame
    # (forward) turns at ω_n - |Ω|, one against it (backward) at ω_n + |Ω|.
    spectrum, bodies = _rotating_body(100.0, speed)
    assert spectrum.frequencies_hz * 2 * np.pi == pytest.approx([90.0, 110.0], rel=1e-9)
    assert whirl_senses(spectrum, bodies) == ['forward', 'backward']


@pytest.fixture(scope='module')
def at_speed():
    """Lin & Parker's example at Ω = ±300 rad/s and its bodies."""
    result = {}
    for speed in (300.0, -300.0):
        p = Parameters(model='lin_parker', carrier_speed=speed)
        result[speed] = (spectrum_at_speed(p), p.formulation.bodies(p))
    return result


def test_split_pairs_whirl_in_opposite_senses_whatever_the_eigenvector_scale(at_speed):
    spectrum, bodies = at_speed[300.0]
    senses = whirl_senses(spectrum, bodies)
    rest = compute_revision(Parameters(model='lin_parker')).spectrum
    pairs = [c.indices for c in rest.clusters
             if c.multiplicity == 2 and rest.classes[c.indices[0]] == 'translational']
    assert len(pairs) == 6
    for first, second in pairs:
        assert {senses[first], senses[second]} == {'forward', 'backward'}
    scaled = dataclasses.replace(spectrum, modes=spectrum.modes * (2.5 * np.exp(0.7j)))
    assert whirl_senses(scaled, bodies) == senses
    # At rest the modes are real: no orbit, no sense.
    assert set(whirl_senses(rest, bodies)) == {None}
    assert all(s is None for s, c in zip(senses, spectrum.classes) if c != 'translational')


def test_reversing_the_carrier_mirrors_the_gearbox_and_keeps_the_names(at_speed):
    (ahead, bodies), (back, _) = at_speed[300.0], at_speed[-300.0]
    assert back.frequencies_hz == pytest.approx(ahead.frequencies_hz, rel=1e-9)
    assert whirl_senses(back, bodies) == whirl_senses(ahead, bodies)


@pytest.fixture(scope='module')
def default_file(tmp_path_factory):
    """Write the default recording of ``record``; return it, its parameters and spectrum."""
    path = tmp_path_factory.mktemp('modes') / 'default.rrd'
    p = Parameters()
    record_file(p, path)
    return path, p, compute_revision(p).spectrum


def test_every_vibrating_mode_has_a_named_view_and_one_entity(default_file):
    path, parameters, spectrum = default_file
    modes = vibrating(spectrum)
    assert len(modes) == len(spectrum.frequencies_hz) - 1        # one rigid mode
    values = blueprint_values(path)
    names = {v[0] for (_, c), v in values.items() if c.endswith(':display_name')}
    for i in modes:
        assert mode_title(spectrum, i) in names
    assert 'mode 01' not in ' '.join(names)                        # the rigid mode has none
    entities = entity_paths(path)
    assert {f'/modes/{i + 1:02d}' for i in modes} | {'/modes/rest'} <= set(entities)
    assert '/modes/01' not in entities


def test_lin_parker_at_speed_names_each_whirl_on_four_columns(tmp_path):
    # Its 20 modes on 4 columns, not 5: the longest name then fits a
    # 1600 px window (seen in the browser, 45 characters; at 5 columns the
    # views cut the class after 10).
    path = tmp_path / 'lp.rrd'
    p = Parameters(model='lin_parker', carrier_speed=200.0, response_duration_s=0.002)
    record_file(p, path)
    values = blueprint_values(path)
    assert [v for (_, c), v in values.items() if c == 'ContainerBlueprint:grid_columns'] == [[4]]
    names = {v[0] for (_, c), v in values.items() if c == 'ViewBlueprint:display_name'}
    spectrum = compute_revision(p).at_speed
    senses = whirl_senses(spectrum, p.formulation.bodies(p))
    titles = [mode_title(spectrum, i, senses[i]) for i in vibrating(spectrum)]
    assert len(titles) == 20 and set(titles) <= names
    marked = [t for t in titles if t.endswith((', FW', ', BW'))]
    assert len(marked) == sum(s is not None for s in senses) > 0
    assert max(len(t) for t in titles) <= 45


def test_a_mode_moves_as_re_phi_e_i_theta_and_shows_its_extreme_on_sim_time(default_file):
    path, parameters, spectrum = default_file
    bodies = parameters.formulation.bodies(parameters)
    index = vibrating(spectrum)[4]
    entity = f'modes/{index + 1:02d}'
    rows = read_rows(path, entity, 'LineStrips2D:strips', 'mode_phase_deg')
    assert [t for t, _ in rows] == list(PHASES_DEG)
    # The marks of the planets and the sun start at their drawn centres:
    # nominal centre + amplified translation of Re(φ e^{iθ}).
    q = phase_motion(spectrum.modes[:, index])
    planet_radius = min(b.radius for b in bodies if b.kind == 'planet')
    drawing = Drawing(bodies, q, 0.0, planet_radius)
    translation, _ = drawing.motion(q)
    centred = [b for b, body in enumerate(bodies) if body.kind in ('planet', 'sun')]
    for frame, (_, strips) in enumerate(rows):
        starts = np.array([s[0] for s in strips], dtype=float)
        for b in centred:
            assert np.min(np.linalg.norm(starts - translation[frame, b, :2], axis=1)) < 1e-6
    # A real mode: q(θ) = φ cos θ, so the centres at 0° and 180° mirror
    # about the nominal centre, and at 90° they are at rest.
    half, quarter = list(PHASES_DEG).index(180), list(PHASES_DEG).index(90)
    for b in centred:
        assert translation[0, b, :2] + translation[half, b, :2] == pytest.approx(
            2 * drawing.centres[b], abs=1e-9)
        assert translation[quarter, b, :2] == pytest.approx(drawing.centres[b], abs=1e-9)
    assert np.ptp(translation[:, centred, :2]) > 1e-3 * planet_radius
    # 360° repeats 0°; on sim_time every row is at 0, and the last (360°,
    # the extreme: θ = 0 of a real mode) is shown.
    assert np.concatenate(rows[-1][1]) == pytest.approx(np.concatenate(rows[0][1]), abs=1e-12)
    on_sim = read_rows(path, entity, 'LineStrips2D:strips', 'sim_time')
    assert [t for t, _ in on_sim] == [0] * len(PHASES_DEG)


def test_lin_parker_campbell_names_the_whirl_of_each_split_line(tmp_path):
    from planet_gear_ros.rerun_output.campbell import record_campbell
    p = Parameters(model='lin_parker')
    operation = compute_revision(p).operation
    path = tmp_path / 'campbell.rrd'
    record_campbell(operation, path, parameters=p)
    ((_, names),) = read_rows(path, 'campbell/chart/modes', 'LineStrips2D:labels', 'revision')
    ((_, texts),) = read_rows(path, 'campbell/chart/labels', 'Points2D:labels', 'revision')
    # The senses the modes have at the diagram's top speed, column by column.
    top = operation.campbell.speeds_rad_s[-1] * operation.gearing.ratios.carrier
    at_top = spectrum_at_speed(p, top)
    senses = whirl_senses(at_top, p.formulation.bodies(p))
    assert at_top.frequencies_hz == pytest.approx(operation.campbell.frequencies_hz[-1],
                                                  rel=1e-9)
    # The lowest split pair: mode 02 forward (707 Hz), mode 03 backward (747 Hz).
    assert senses[1:3] == ['forward', 'backward']
    assert ('mode 02: 727.3 Hz at rest, 707.2 Hz at top speed (translational, forward whirl)'
            in names)
    assert ('mode 03: 727.3 Hz at rest, 747.3 Hz at top speed (translational, backward whirl)'
            in names)
    assert {'2 FW', '3 BW'} <= set(texts)
    named = [n for n in set(names) if 'whirl' in n]
    for name in named:
        number = int(name.split(':')[0].split()[-1])
        assert f'{senses[number - 1]} whirl' in name
    # Every translational line below the top is named, the rotational and planet ones not.
    plotted = [n for n in set(names) if 'translational' in n]
    assert plotted and all('whirl' in n for n in plotted)
    assert not any('whirl' in n for n in names if 'translational' not in n)


def test_a_campbell_at_rest_names_no_whirl(tmp_path):
    from planet_gear_ros.rerun_output.campbell import record_campbell
    p = Parameters()
    path = tmp_path / 'campbell.rrd'
    record_campbell(compute_revision(p).operation, path, parameters=p)
    ((_, names),) = read_rows(path, 'campbell/chart/modes', 'LineStrips2D:labels', 'revision')
    ((_, texts),) = read_rows(path, 'campbell/chart/labels', 'Points2D:labels', 'revision')
    assert not any('whirl' in n for n in names)
    assert not any(t.endswith((' FW', ' BW')) for t in texts)


def test_a_complex_mode_starts_at_its_extreme_and_is_re_phi_e_i_theta(tmp_path):
    # Lin & Parker with the carrier turning: complex modes, whose phase origin
    # is moved to the largest displacement (a roll of one period's frames).
    p = Parameters(model='lin_parker', carrier_speed=300.0, response_duration_s=0.002)
    path = tmp_path / 'speed.rrd'
    record_file(p, path)
    spectrum = compute_revision(p).at_speed
    bodies = p.formulation.bodies(p)
    planet_radius = min(b.radius for b in bodies if b.kind == 'planet')
    centred = [b for b, body in enumerate(bodies) if body.kind in ('planet', 'sun')]
    index = vibrating(spectrum)[0]
    shape = spectrum.modes[:, index]
    assert np.ptp(np.angle(shape[np.abs(shape) > 1e-3 * np.abs(shape).max()])) > 0.1
    rows = read_rows(path, f'modes/{index + 1:02d}', 'LineStrips2D:strips', 'mode_phase_deg')
    assert [t for t, _ in rows] == list(PHASES_DEG)
    starts = np.array([[s[0] for s in strips] for _, strips in rows], dtype=float)
    # Which phase origin θ_e of the grid reproduces the rows as Re(φ e^{i(θ + θ_e)})?
    fits = []
    for origin in PHASES_DEG[:-1]:
        q = phase_motion(shape, PHASES_DEG + origin)
        translation, _ = Drawing(bodies, q, 0.0, planet_radius).motion(q)
        fits.append(max(np.min(np.linalg.norm(starts[f][:, None] - translation[f, centred, :2],
                                              axis=2), axis=0).max()
                        for f in range(len(PHASES_DEG))))
    origin = int(np.argmin(fits))
    assert fits[origin] < 1e-6
    # And that origin is the extreme: the largest sum over the bodies of
    # |translation| + r |rotation| in the drawing.
    q = phase_motion(shape, PHASES_DEG[:-1])
    drawing = Drawing(bodies, q, 0.0, planet_radius)
    translation, quaternion = drawing.motion(q)
    angle = 2 * np.arctan2(quaternion[:, :, 2], quaternion[:, :, 3])
    swing = (np.linalg.norm(translation[:, :, :2] - drawing.centres, axis=2)
             + np.abs(angle) * [b.radius for b in bodies]).sum(axis=1)
    assert swing[origin] == pytest.approx(swing.max(), rel=1e-9)
    assert np.ptp(swing) > 1e-3 * swing.max()              # a travelling, not a standing, wave


@pytest.mark.parametrize('options', [{}, {'model': 'lin_parker', 'carrier_speed': 300.0}])
def test_every_mode_drawn_at_once_is_each_drawn_alone(options):
    # Drawing.each_amplified against amplified_for(q).motion(q) per mode:
    # each mode keeps the gains it sets alone (they differ from mode to mode).
    p = Parameters(**options)
    revision = compute_revision(p)
    spectrum = revision.at_speed or revision.spectrum
    bodies = p.formulation.bodies(p)
    planet_radius = min(b.radius for b in bodies if b.kind == 'planet')
    indices = vibrating(spectrum)
    q = phase_motion(spectrum.modes[:, indices], PHASES_DEG)
    assert q.shape == (len(indices), len(PHASES_DEG), len(spectrum.frequencies_hz))
    still = Drawing(bodies, np.zeros((1, q.shape[2])), 0.0, planet_radius)
    translation, angle = still.each_amplified(q)
    gains = set()
    for m, index in enumerate(indices):
        alone = phase_motion(spectrum.modes[:, index], PHASES_DEG)
        np.testing.assert_array_equal(q[m], alone)
        drawing = still.amplified_for(alone)
        gains.add((round(drawing.translation_gain, 6), round(drawing.rotation_gain, 6)))
        moved, quaternion = drawing.motion(alone)
        scale = np.abs(moved[:, :, :2]).max()
        np.testing.assert_allclose(translation[m], moved[:, :, :2], rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(angle[m], 2 * np.arctan2(quaternion[:, :, 2],
                                                            quaternion[:, :, 3]), atol=1e-12)
    assert len(gains) > 1


def _mode_frames(path, entity):
    """{revision: (frames, points, 2)} of a mode entity's marks, in phase order."""
    frames = {}
    for revision, strips in read_rows(path, entity, 'LineStrips2D:strips', 'revision'):
        frames.setdefault(int(revision), []).append(np.concatenate(strips))
    return {revision: np.array(rows) for revision, rows in frames.items()}


def test_a_revision_that_leaves_the_modes_alone_draws_nothing_new(tmp_path):
    # Revision 2 changes the response only: the file keeps revision 1's
    # drawing, which is exactly revision 2's; revision 3 moves the modes.
    output = Log().output()
    path = tmp_path / 'modes.rrd'
    first = Parameters(rerun_recording_path=str(path), response_duration_s=0.002)
    cases = ((1, first), (2, first.replace(response_duration_s=0.004)),
             (3, first.replace(pin_stiffness=6e9)))
    for number, parameters in cases:
        submit(output, number, parameters)
        assert output.wait_idle(60)
    assert output.close(10.0)
    frames = _mode_frames(path, 'modes/02')
    assert sorted(frames) == [1, 3]
    shapes = {number: RevisionLog(solve_revision(p, number, simulated=True)).shapes
              for number, p in cases}
    first_mode = shapes[1].indices.index(1)
    np.testing.assert_array_equal(frames[1], shapes[2].marks()[first_mode].astype(np.float32))
    np.testing.assert_array_equal(frames[3], shapes[3].marks()[first_mode].astype(np.float32))
    assert shapes[2].draws_as(shapes[1]) and not shapes[3].draws_as(shapes[1])


def test_an_older_revision_logged_late_draws_its_modes_and_keeps_the_newest(monkeypatch):
    # A superseded revision's header is logged after the newest one's: it
    # is drawn (on the revision timeline it shows before the newest), and
    # the newest stays what later revisions are compared with.
    logged = []
    monkeypatch.setattr(revision_entities, 'log_mode_shapes',
                        lambda rr, rec, number, shapes, rest: logged.append((number, rest)))
    p = Parameters(response_duration_s=0.002)
    log = {n: RevisionLog(solve_revision(p, n, simulated=True)) for n in (4, 5, 6)}
    drawn = log[5].mode_shapes(None, None)
    assert log[4].mode_shapes(None, None, drawn) == drawn        # older: drawn, not kept
    assert log[6].mode_shapes(None, None, drawn) == drawn        # newer, the same: skipped
    assert logged == [(5, True), (4, False)]         # the static outlines stay 5's


def test_revisions_queued_together_keep_their_modes_and_the_newest_names(tmp_path):
    # Revision 3, the newest of a queue, is logged first and draws as 1
    # does; 2, superseded, is logged after it and draws otherwise: on the
    # revision timeline 3 must still show its own drawing, and the file
    # keep 3's view names.
    output = Log().output()
    path = tmp_path / 'queued.rrd'
    first = Parameters(rerun_recording_path=str(path), response_duration_s=60.0)
    submit(output, 1, first)
    assert output.wait_first_samples(1, 60) is not None
    moved, back = first.replace(pin_stiffness=6e9), first.replace(response_duration_s=0.01)
    with output._pending.condition:     # queued together, as requests that come fast
        submit(output, 2, moved)
        submit(output, 3, back)
    assert output.wait_idle(60)
    assert output.close(10.0)
    assert output.stats['revisions_superseded'] == 2
    frames = _mode_frames(path, 'modes/02')
    assert sorted(frames) == [1, 2, 3]
    for number, parameters in ((2, moved), (3, back)):
        shapes = RevisionLog(solve_revision(parameters, number, simulated=True)).shapes
        np.testing.assert_array_equal(
            frames[number], shapes.marks()[shapes.indices.index(1)].astype(np.float32))
    # Revision 3's names are those the file opened with: no blueprint of 2's.
    from rerun.chunk import RrdReader
    assert len(RrdReader(str(path)).blueprints()) == 1

# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""modal_node with its Rerun sinks: recordings, failing sinks, shutdown."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

pytest.importorskip('rclpy')  # the node's tests need ROS 2 (test/README.md)

from planet_gear_ros.core import Parameters, modal_analysis  # noqa: E402
from planet_gear_ros_testing.ros_harness import DISCOVERY_TIMEOUT_S, NodeProcess  # noqa: E402
from planet_gear_ros_testing.rrd_reader import (  # noqa: E402
    blueprint_values, entity_paths, read_rows, tensor_values)

pytestmark = pytest.mark.usefixtures('ros')
RERUN = os.path.join(os.path.dirname(sys.executable), 'rerun')


def _verify(path):
    return subprocess.run([RERUN, 'rrd', 'verify', str(path)], capture_output=True, text=True,
                          timeout=120)


def _spectra_by_revision(path):
    rows = read_rows(path, 'spectrum', 'BarChart:values', timeline='revision')
    return {int(revision): tensor_values(value) for revision, value in rows}


def test_recording_holds_every_revision(tmp_path, probe):
    recording = tmp_path / 'modal_node.rrd'
    node = NodeProcess(tmp_path, '-p', f'rerun_recording_dir:={tmp_path}',
                       '-p', f'rerun_recording_path:={recording}')
    try:
        probe.wait_for_services()
        probe.next_frequencies(0)
        assert probe.set(pin_stiffness=6.0e9)[0].successful
        probe.next_frequencies(1)
        node.wait_for_output('revision 1: spectrum')
    finally:
        assert node.stop() == 0
    assert 'Traceback' not in node.output()
    assert _verify(recording).returncode == 0, _verify(recording).stderr
    spectra = _spectra_by_revision(recording)
    assert sorted(spectra) == [0, 1]
    np.testing.assert_allclose(spectra[0], modal_analysis(Parameters()).frequencies_hz, rtol=1e-12)
    np.testing.assert_allclose(spectra[1], modal_analysis(Parameters(pin_stiffness=6e9))
                               .frequencies_hz, rtol=1e-12)
    assert not np.allclose(spectra[0], spectra[1])
    paths = entity_paths(recording)
    assert {'/spectrum', '/parameters', '/response/modal', '/response/dof',
            '/gearbox/ring', '/gearbox/sun'} <= paths
    # The predicted order curves of each revision, once per revision (the node's run-up).
    from planet_gear_ros.core.forced.operating import forced_operation
    from planet_gear_ros.core.revision import compute_revision
    rows = read_rows(recording, 'order_curves/mesh_force/chart/curves', 'LineStrips2D:strips',
                     'revision')
    by_revision = {int(revision): strips for revision, strips in rows}
    assert sorted(by_revision) == [0, 1] and len(rows) == 2
    for number, parameters in ((0, Parameters()), (1, Parameters(pin_stiffness=6e9))):
        run = forced_operation(compute_revision(parameters), print).run
        np.testing.assert_allclose(
            np.array([np.asarray(s, dtype=float)[:, 1] for s in by_revision[number]]).T,
            -run.mesh_force_rms, rtol=1e-6)
    tables = read_rows(recording, 'order_curves/table', 'TextDocument:text', 'revision')
    assert sorted(int(r) for r, _ in tables) == [0, 1]
    # The Modes tab names each view by its mode's frequency: the file opens
    # with the blueprint of revision 1, sent when its frequencies moved.
    from rerun.chunk import RrdReader
    from planet_gear_ros.rerun_output.mode_shapes import mode_views
    assert len(RrdReader(str(recording)).blueprints()) == 2
    names = {value[0] for (_, component), value in blueprint_values(recording).items()
             if component == 'ViewBlueprint:display_name'}
    titles = {p: {title for _, title in mode_views(p, modal_analysis(p))}
              for p in (Parameters(), Parameters(pin_stiffness=6e9))}
    before, after = titles.values()
    assert before != after
    assert after <= names and not (before - after) & names


def test_no_viewer_behind_url_never_blocks_ros(tmp_path, probe):
    node = NodeProcess(tmp_path, '-p', 'rerun_url:=rerun+http://127.0.0.1:9/proxy')
    try:
        probe.wait_for_services()
        probe.next_frequencies(0)
        for i in range(5):
            assert probe.set(pin_stiffness=5.1e9 + i * 1e7)[0].successful
            probe.next_frequencies(1 + i)
        assert probe.get('rerun_url') == ['rerun+http://127.0.0.1:9/proxy']
        node.wait_for_output('rerun_url: cannot stream', timeout_s=DISCOVERY_TIMEOUT_S + 20)
    finally:
        assert node.stop(signal.SIGTERM, timeout_s=60) == 0
    output = node.output()
    assert 'Traceback' not in output
    assert output.count('rerun_url: cannot stream') == 1


def test_a_fifo_that_would_block_the_worker_is_refused_at_startup(tmp_path):
    """A FIFO nobody reads would block the worker on open: the policy refuses it first."""
    fifo = tmp_path / 'blocked.rrd'
    os.mkfifo(fifo)
    node = NodeProcess(tmp_path, '-p', f'rerun_recording_dir:={tmp_path}',
                       '-p', 'rerun_recording_path:=blocked.rrd')
    assert node.wait(timeout_s=60) == 2
    assert 'rerun_recording_path: ' in node.output()
    assert 'exists and is not a regular file' in node.output()
    assert 'Traceback' not in node.output()


def test_bad_recording_paths_warn_once_and_a_later_path_works(tmp_path, probe):
    # A missing subdirectory of the recording directory fails when the file
    # is opened; a full disk is tested on the sink (test_rerun_sink.py): the
    # node refuses /dev/full before it gets there (test_node_security.py).
    missing = tmp_path / 'missing' / 'x.rrd'
    node = NodeProcess(tmp_path, '-p', f'rerun_recording_dir:={tmp_path}',
                       '-p', 'rerun_recording_path:=missing/x.rrd')
    good = tmp_path / 'good.rrd'
    try:
        probe.wait_for_services()
        probe.next_frequencies(0)
        node.wait_for_output('rerun_recording_path')
        assert probe.set(pin_stiffness=6.0e9)[0].successful
        probe.next_frequencies(1)
        # Sink changes publish nothing and keep the revision.
        assert probe.set(rerun_recording_path='good.rrd')[0].successful
        node.wait_for_output(f'rerun_recording_path: writing {good}')
        assert probe.set(sun_mass=26.0)[0].successful
        probe.next_frequencies(2)
        node.wait_for_output('revision 2: spectrum')
    finally:
        assert node.stop() == 0
    output = node.output()
    assert 'Traceback' not in output
    warnings = [line for line in output.splitlines()
                if 'WARN' in line and 'rerun_recording_path' in line]
    assert len([w for w in warnings if str(missing) in w]) == 1, output
    assert not missing.exists()
    assert _verify(good).returncode == 0
    assert sorted(_spectra_by_revision(good)) == [1, 2]
    assert len(probe.frequencies) == 3


def test_a_sink_change_reconfigures_without_a_new_revision(tmp_path, probe):
    first, second = tmp_path / 'first.rrd', tmp_path / 'second.rrd'
    node = NodeProcess(tmp_path, '-p', f'rerun_recording_dir:={tmp_path}',
                       '-p', f'rerun_recording_path:={first}')
    try:
        probe.wait_for_services()
        probe.next_frequencies(0)
        assert probe.set(rerun_recording_path=str(second))[0].successful
        node.wait_for_output(f'rerun_recording_path: writing {second}')
        assert probe.set(pin_stiffness=6.0e9)[0].successful
        np.testing.assert_allclose(probe.next_frequencies(1),
                                   modal_analysis(Parameters(pin_stiffness=6e9)).frequencies_hz,
                                   rtol=1e-12)
        node.wait_for_output('revision 1: spectrum')
        probe.spin_until(lambda: len(probe.modes) == 2, what='two mode_shapes messages')
    finally:
        assert node.stop() == 0
    assert 'revision 2' not in node.output()
    assert (len(probe.frequencies), len(probe.modes)) == (2, 2)
    rows = read_rows(first, 'spectrum', 'BarChart:values', timeline='revision')
    assert [int(revision) for revision, _ in rows] == [0]
    # The newly opened file got the current revision at once, then the next one.
    rows = read_rows(second, 'spectrum', 'BarChart:values', timeline='revision')
    assert [int(revision) for revision, _ in rows] == [0, 1]
    np.testing.assert_allclose(tensor_values(rows[0][1]),
                               modal_analysis(Parameters()).frequencies_hz, rtol=1e-12)


def test_a_clamped_response_length_is_logged_and_recorded(tmp_path, probe):
    recording = tmp_path / 'clamped.rrd'
    node = NodeProcess(tmp_path, '-p', f'rerun_recording_dir:={tmp_path}',
                       '-p', f'rerun_recording_path:={recording}')
    try:
        probe.wait_for_services()
        probe.next_frequencies(0)
        # Planets 1 deg apart: five decay times of the lowest mode are 479 s.
        assert probe.set(planet_angles_deg=[1.0, 2.0, 3.0, 4.0])[0].successful
        probe.next_frequencies(1)
        # Logged just before the revision goes to the recording.
        node.wait_for_output('revision 1: spectrum')
    finally:
        assert node.stop(timeout_s=60) == 0
    spread = Parameters(planet_angles_deg=[1.0, 2.0, 3.0, 4.0])
    rate = 20 * modal_analysis(spread).frequencies_hz[-1]
    assert f'is clamped to {2e7 / rate:.4g} s' in node.output()
    documents = {int(revision): text for revision, (text,) in
                 read_rows(recording, 'parameters', 'TextDocument:text', 'revision')}
    assert sorted(documents) == [0, 1]
    assert 'the automatic length' not in documents[0]
    assert 'response_duration_s: the automatic length, 5 decay times' in documents[1]


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM])
def test_shutdown_during_a_long_stream_finalises_the_recording(tmp_path, signum):
    recording = tmp_path / 'long.rrd'
    node = NodeProcess(tmp_path, '-p', f'rerun_recording_dir:={tmp_path}',
                       '-p', f'rerun_recording_path:={recording}',
                       '-p', 'response_duration_s:=30.0')
    node.wait_for_output('revision 0: spectrum')
    # The 30 s response (3.5 M samples) is still streaming when the signal comes.
    start = time.monotonic()
    while not (recording.exists() and recording.stat().st_size > 1_000_000):
        assert time.monotonic() - start < 60, 'recording does not grow'
        time.sleep(0.05)
    assert node.stop(signum, timeout_s=60) == 0
    assert 'Traceback' not in node.output()
    verified = _verify(recording)
    assert verified.returncode == 0, verified.stderr
    assert sorted(_spectra_by_revision(recording)) == [0]

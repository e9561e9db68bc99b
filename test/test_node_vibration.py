# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Measured vibration on the node: the virtual sensor's own signal fed back on ``vibration``.

The signal is the virtual sensor of a known gearbox over a speed profile
(:func:`~planet_gear_ros.core.measured.synthetic.run_up_signal`), published
in real time beside the speed: the chunks at their end, the speeds every
SPEED_PERIOD_S, as a DAQ and a tachometer would (the node stamps both at
arrival). What comes back is checked against the model that made it.
"""

import json
import math
from pathlib import Path
import re
import signal
import time

import numpy as np
import pytest

pytest.importorskip('rclpy')  # the node's tests need ROS 2 (test/README.md)

from planet_gear_ros.core import modal_analysis, Parameters  # noqa: E402
from planet_gear_ros.core.measured.compare import COLUMNS  # noqa: E402
from planet_gear_ros.core.measured.settings import tracked_lines  # noqa: E402
from planet_gear_ros.core.measured.synthetic import run_up_signal  # noqa: E402
from planet_gear_ros.core.sensor.lines import SensorModel  # noqa: E402
from planet_gear_ros.ros.run_up import IDENTIFIED_COLUMNS  # noqa: E402
from planet_gear_ros_testing.ros_harness import (CONFIG_DIR, LATCHED,  # noqa: E402
                                                 OperationProbe, status_values)
from planet_gear_ros_testing.rrd_reader import read_rows  # noqa: E402
import rclpy  # noqa: E402
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, String  # noqa: E402
import yaml  # noqa: E402

pytestmark = pytest.mark.usefixtures('ros')

LIN_PARKER = CONFIG_DIR / 'lin_parker_1999.yaml'
HOW_TO = Path(__file__).resolve().parents[1] / 'doc' / 'how-to' / 'measured_vibration.md'
FS = 6400.0
CHUNK = 640
SPEED_PERIOD_S = 0.005
STATUS = 'modal_node: vibration vs model'
#: Float64MultiArray has no stamp: chunks and speeds are aligned by their arrival at
#: the node, and the mean delays of the two differ by some milliseconds on a loaded
#: machine. An offset δ reads each block's speed off by δ dΩ/dt, so f_n by f δ Ω'/Ω;
#: the statistical uncertainty the node states does not hold it.
ALIGNMENT_S = 0.02
#: Its jitter from block to block widens the peak: ζ up to 5 % high.
ZETA_ALIGNMENT = 0.05


class VibrationProbe(OperationProbe):
    """The operation probe with a vibration publisher and the vibration results."""

    def __init__(self):
        self.vibration_statuses = []
        super().__init__()
        self.vibration = self.node.create_publisher(Float64MultiArray, 'vibration', 10)
        self.comparisons, self.identified, self.fits = [], [], []
        for topic, kind, store in (('vibration_comparison', Float64MultiArray, self.comparisons),
                                   ('identified_frequencies', Float64MultiArray,
                                    self.identified), ('fit_result', String, self.fits)):
            self.node.create_subscription(kind, topic, store.append, LATCHED)

    def _diagnostics(self, message):
        super()._diagnostics(message)
        self.vibration_statuses += [s for s in message.status if s.name == STATUS]

    def send_chunk(self, samples, labels=('samples',), sizes=None, data=None):
        """Publish one chunk (a ``ros2 topic pub`` of the same message)."""
        samples = np.asarray(samples, dtype=float)
        message = Float64MultiArray()
        sizes = sizes or samples.shape
        stride = int(np.prod(sizes))
        dims = []
        for label, size in zip(labels, sizes):
            dims.append(MultiArrayDimension(label=label, size=int(size), stride=stride))
            stride //= max(int(size), 1)
        message.layout.dim = dims
        message.data = samples.ravel().tolist() if data is None else data
        self.vibration.publish(message)

    def wait_until(self, deadline):
        """Spin until the monotonic time ``deadline``."""
        while (left := deadline - time.monotonic()) > 0:
            rclpy.spin_once(self.node, timeout_sec=min(left, 0.01))


# The probe fixture (test/conftest.py) of these tests.
PROBE = VibrationProbe


def profile_signal(true, speed_of, duration, grid, noise=0.0, seed=0):
    """Return the virtual sensor's signal of ``true`` over Ω(t) = ``speed_of(t)``."""
    t = np.arange(int(round(duration * FS))) / FS
    speed_t = np.arange(0.0, duration + 1.0, SPEED_PERIOD_S)
    x = run_up_signal(SensorModel(true), tracked_lines(true), t, speed_t, speed_of(speed_t),
                      grid)
    if noise:
        x = x + noise * np.abs(x).max() * np.random.default_rng(seed).standard_normal(len(x))
    return x


def play(probe, x, speed_of, after_s=1.5, delays=None):
    """
    Publish ``x`` in chunks at their end and the speed every SPEED_PERIOD_S, in real time.

    ``delays``: {chunk index: s} sent that much later (as a busy executor stamps it).
    """
    chunks = len(x) // CHUNK
    duration = chunks * CHUNK / FS
    delays = delays or {}
    events = [(k * SPEED_PERIOD_S, 'speed', k) for k in
              range(int((duration + after_s) / SPEED_PERIOD_S))]
    events += [(((c + 1) * CHUNK - 1) / FS + delays.get(c, 0.0), 'chunk', c)
               for c in range(chunks)]
    events.sort()
    start = time.monotonic()
    for at, kind, k in events:
        probe.wait_until(start + at)
        if kind == 'speed':
            probe.send_speed(speed_of(at))
        else:
            probe.send_chunk(x[k * CHUNK:(k + 1) * CHUNK])


def rows(message, columns):
    dims = message.layout.dim
    assert [d.label for d in dims][1] == columns
    width = len(columns.split(','))
    return np.asarray(message.data).reshape(dims[0].size, width)


def node_with(start_node, *settings, params_file=None):
    """Start modal_node at the test's sample rate and speed bins, with ``settings``."""
    args = ['-p', f'vibration_sample_rate_hz:={FS}', '-p', 'vibration_speed_bins:=2000']
    for setting in settings:
        args += ['-p', setting]
    options = {} if params_file is None else {'params_file': params_file}
    return start_node(*args, **options)


def ramp(low, high, duration):
    return lambda t: low + (high - low) * np.clip(np.asarray(t, dtype=float) / duration, 0, 1)


def test_paper_run_up_identifies_the_mode_and_the_fit_recovers_the_pin(start_node, probe):
    """Harmonic 3 crosses the paper's 1225 Hz mode; the "true" pins are 5 % stiffer."""
    true = Parameters(pin_stiffness=5.25e9)
    target = modal_analysis(true).frequencies_hz[3]
    duration = 8.0
    speed_of = ramp(121.0, 141.0, duration)
    x = profile_signal(true, speed_of, duration, np.linspace(119.0, 143.0, 600), noise=0.002)
    node = node_with(start_node, 'fit_parameters:=[pin_stiffness]', 'fit_from_runup:=true')
    probe.wait_for_services()
    probe.status_after(lambda: probe.send_speed(121.0), lambda s: True)
    play(probe, x, speed_of)
    probe.spin_until(lambda: probe.fits, what='a fit of the identified frequency')
    modes = rows(probe.identified[-1], IDENTIFIED_COLUMNS)
    near = modes[np.argmin(np.abs(modes[:, 0] - target))]
    f, f_std, zeta, zeta_std, _ = near
    assert 0 < f_std < 0.001 * f
    alignment = target * ALIGNMENT_S * (20.0 / duration) / 131.0
    assert abs(f - target) <= 3.0 * f_std + alignment, (f, f_std, target)
    assert abs(f - target) < 0.005 * target
    assert abs(zeta - true.modal_damping_ratio) <= 3.0 * zeta_std + ZETA_ALIGNMENT * zeta
    fit = json.loads(probe.fits[-1].data)
    value, interval = fit['values']['pin_stiffness'], fit['interval_95']['pin_stiffness']
    # Within its 95 % interval, and what the alignment may add (through df/dp).
    slack = alignment * interval / (1.96 * f_std)
    assert abs(value - true.pin_stiffness) <= interval + slack, (value, interval, slack)
    assert interval < 0.01 * true.pin_stiffness
    # Node on 5e9, the signal from 5.25e9: 2 % apart, at ζ = 0.02 the true
    # resonance is about 1.4 x the model's prediction there, below the factor 3.
    ratios = [float(status_values(s)['largest ratio'])
              for s in probe.vibration_statuses if s.level == b'\x00' and s.values
              and 'largest ratio' in status_values(s)]
    assert 1.2 < max(ratios) < 3.0
    # (A chunk refused on a loaded machine, late or overload, is a WARN of another kind.)
    warned = [s.message for s in probe.vibration_statuses
              if s.level == b'\x01' and 'beyond the factor' in s.message]
    assert not warned, warned
    assert node.stop(signal.SIGINT) == 0


def test_lin_parker_run_up_identifies_the_mode_at_speed(start_node, probe, tmp_path):
    """Line l3+1 crosses the 1089 Hz translational pair (at speed: the gyroscopic split)."""
    true = Parameters(model='lin_parker')
    duration = 14.0
    speed_of = ramp(101.0, 115.0, duration)
    x = profile_signal(true, speed_of, duration, np.linspace(99.0, 117.0, 600))
    folder = tmp_path / 'rec'
    node = node_with(start_node, 'vibration_turns_per_block:=2', f'rerun_recording_dir:={folder}',
                     'rerun_recording_path:=v.rrd', params_file=LIN_PARKER)
    probe.wait_for_services()
    probe.status_after(lambda: probe.send_speed(101.0), lambda s: True)
    play(probe, x, speed_of)
    probe.spin_until(lambda: probe.identified and len(probe.identified[-1].data),
                     what='identified frequencies')
    critical = np.asarray(probe.critical[-1].data).reshape(-1, 9)
    crossing = critical[(critical[:, 1] == 3) & (critical[:, 2] == 4)][0]
    modes = rows(probe.identified[-1], IDENTIFIED_COLUMNS)
    f, f_std, zeta, zeta_std, _ = modes[np.argmin(np.abs(modes[:, 0] - crossing[5]))]
    assert abs(f - crossing[5]) < 0.005 * f
    alignment = crossing[5] * ALIGNMENT_S * (14.0 / duration) / crossing[0]
    assert abs(f - crossing[5]) <= 3.0 * f_std + alignment, (f, f_std, crossing[5])
    assert abs(zeta - true.modal_damping_ratio) <= 3.0 * zeta_std + ZETA_ALIGNMENT * zeta
    # The same gearbox: every line within the factor, the largest near 1.
    ok = [s for s in probe.vibration_statuses if s.level == b'\x00' and 'within' in s.message]
    # (A chunk refused on a loaded machine, late or overload, is a WARN of another kind.)
    warned = [s.message for s in probe.vibration_statuses
              if s.level == b'\x01' and 'beyond the factor' in s.message]
    assert ok and not warned, warned
    table = rows(probe.comparisons[-1], ','.join(COLUMNS))
    top = np.argmax(table[:, 5])
    assert 0.8 < table[top, 6] < 1.25, table[top]
    assert node.stop(signal.SIGINT) == 0
    # The recording: the line's measured curve peaks where the peak is marked, beside
    # the prediction of the same gearbox.
    path = folder / 'v.rrd'
    # (Every identification logged its chart: the last one, at the highest revision.)
    chart = 'measured/order_amplitude/chart'
    strips = read_rows(path, f'{chart}/curves', 'LineStrips2D:strips', 'revision')[-1][1]
    names = read_rows(path, f'{chart}/curves', 'LineStrips2D:labels', 'revision')[-1][1]
    curve = {str(name): np.asarray(strip, dtype=float).reshape(-1, 2)
             for name, strip in zip(names, strips)}
    rpm, measured = curve['l3+1 measured'][:, 0], -curve['l3+1 measured'][:, 1]
    spots = read_rows(path, f'{chart}/peaks', 'Points2D:positions', 'revision')[-1][1]
    spots = np.asarray(spots, dtype=float).reshape(-1, 2)
    peak_rpm, peak = spots[:, 0], -spots[:, 1]
    assert np.isclose(rpm[np.argmax(measured)], peak_rpm, rtol=1e-6).any()
    assert np.isclose(measured.max(), peak.max(), rtol=1e-6)
    predicted_rpm, predicted = curve['l3+1 predicted'][:, 0], -curve['l3+1 predicted'][:, 1]
    assert abs(predicted_rpm[np.argmax(predicted)] - peak_rpm[np.argmax(peak)]) <= 6
    assert np.isclose(predicted.max(), peak.max(), rtol=0.1)


@pytest.mark.parametrize('delays', [{0: 0.04}, {20: 0.07}])
def test_late_chunks_do_not_detune_the_comparison(start_node, probe, delays):
    """
    A chunk stamped late, as a loaded node's executor did, in the Lin & Parker run-up.

    The first 40 ms: the sample clock starts at its arrival. Or chunk 20
    70 ms, beyond vibration_max_jitter_s: a gap; chunk 21 is then refused
    as late, and chunk 22 only seems to continue chunk 20. Tracked on such
    a clock, lines l3 and l3+2 came out 3-8 x the model's prediction.
    """
    true = Parameters(model='lin_parker')
    duration = 6.0
    speed_of = ramp(101.0, 107.0, duration)
    x = profile_signal(true, speed_of, duration, np.linspace(99.0, 109.0, 300))
    node = node_with(start_node, 'vibration_turns_per_block:=2', params_file=LIN_PARKER)
    probe.wait_for_services()
    probe.status_after(lambda: probe.send_speed(101.0), lambda s: True)
    play(probe, x, speed_of, delays=delays)
    probe.spin_until(lambda: len(probe.comparisons) >= 10, what='10 comparisons')
    # Every compared block, not only those the 1 Hz status showed.
    ratios = [rows(m, ','.join(COLUMNS))[:, 6].max() for m in probe.comparisons]
    assert max(ratios) < 3.0, ratios
    warned = [s.message for s in probe.vibration_statuses if 'beyond the factor' in s.message]
    assert not warned, warned
    if 20 in delays:
        last = status_values(probe.vibration_statuses[-1])
        assert int(last['gaps']) >= 2 and int(last['chunks refused (late)']) >= 1, last
    assert node.stop(signal.SIGINT) == 0


@pytest.mark.parametrize('model,speed', [('pust_pesek_radolfova', 89.65),
                                         ('lin_parker', 150.0)])
def test_a_faulty_planet_raises_the_warning_until_the_model_has_it(start_node, probe, model,
                                                                   speed):
    true = Parameters(model=model, planet_te_scale=(1.0, 1.5))
    duration = 3.0
    x = profile_signal(true, lambda t: np.full(np.shape(t), speed), duration,
                       np.array([speed - 1.0, speed, speed + 1.0]), noise=0.001)
    node = node_with(start_node, params_file=LIN_PARKER if model == 'lin_parker' else None)
    probe.wait_for_services()
    probe.status_after(lambda: probe.send_speed(speed), lambda s: True)
    play(probe, x, lambda t: speed, after_s=0.5)
    probe.spin_until(lambda: any(s.level == b'\x01' for s in probe.vibration_statuses),
                     what='the WARN of a faulty planet')
    warn = next(s for s in probe.vibration_statuses if s.level == b'\x01')
    assert 'beyond the factor 3' in warn.message
    values = status_values(warn)
    assert float(values['largest ratio']) > 3.0
    # ros2 param set /modal_node planet_te_scale "[1.0, 1.5]": the model has the fault.
    assert probe.set(planet_te_scale=[1.0, 1.5])[0].successful
    # The revision's line comes once its outputs (the run-up, then the sensors) have it.
    node.wait_for_output('revision 1: ')
    seen = len(probe.vibration_statuses)
    play(probe, x, lambda t: speed, after_s=0.5)
    # (STALE while no chunk came for speed_timeout, between the two plays.)
    later = probe.vibration_statuses[seen:]
    assert any(s.level == b'\x00' and 'within' in s.message for s in later)
    assert all(s.level in (b'\x00', b'\x03') for s in later), \
        [(s.level, s.message) for s in later]
    assert node.stop(signal.SIGINT) == 0


def documented_chunk():
    """Return the message of the how-to's ``ros2 topic pub`` (its YAML, as ros2 reads it)."""
    text = HOW_TO.read_text(encoding='utf-8')
    found = re.search(r'ros2 topic pub --once /vibration std_msgs/msg/Float64MultiArray '
                      r'"([^"]+)"', text)
    fields = yaml.safe_load(found.group(1))
    message = Float64MultiArray()
    message.layout.dim = [MultiArrayDimension(**d) for d in fields['layout']['dim']]
    message.data = [float(v) for v in fields['data']]
    return message


def test_bad_chunks_are_refused_naming_the_rule_and_the_node_goes_on(start_node, probe):
    node = node_with(start_node, 'vibration_max_chunk_samples:=1000')
    probe.wait_for_services()
    # Vibration without any speed.
    probe.spin_until(lambda: probe.vibration.get_subscription_count() > 0,
                     what='the vibration subscription')
    probe.send_chunk(np.zeros(64))
    node.wait_for_output('vibration chunk refused (no_speed): vibration: no speed sample')
    probe.status_after(lambda: probe.send_speed(100.0), lambda s: True)
    probe.send_chunk(np.zeros((8, 2)), labels=('channels', 'samples'))
    node.wait_for_output("refused (layout): vibration: layout must be dims ['samples']")
    probe.send_chunk([1.0, math.nan, 2.0])
    node.wait_for_output('refused (not_finite): vibration: chunk has 1 NaN or inf samples')
    probe.send_chunk(np.zeros(2000))
    node.wait_for_output('refused (too_long): vibration: a message of')
    probe.send_chunk(np.zeros(0))
    node.wait_for_output('refused (empty): vibration: chunk is empty')
    probe.send_chunk(np.zeros(10), sizes=(20,))
    node.wait_for_output('refused (layout): vibration: layout sizes [20]')

    def counted(status):
        values = status_values(status)
        return (values.get('chunks refused') == '6'
                and values.get('chunks refused (layout)') == '2')
    # The resonance status still comes; the vibration status counts every refusal
    # and was WARN while they came.
    assert probe.status_after(lambda: probe.send_speed(100.0), lambda s: True,
                              what='a resonance status') is not None
    probe.spin_until(lambda: any(counted(s) for s in probe.vibration_statuses),
                     what='the refusals counted on /diagnostics')
    assert any(s.level == b'\x01' and s.message.startswith('vibration rejected: vibration:')
               for s in probe.vibration_statuses)
    # Still running, still answering: the how-to's short chunk is accepted.
    probe.vibration.publish(documented_chunk())
    probe.spin_until(lambda: any(
        status_values(s).get('chunks accepted') == '1'
        for s in probe.vibration_statuses), what='an accepted chunk')
    assert probe.set(vibration_sample_rate_hz=0.0)[0].reason.startswith(
        'vibration_sample_rate_hz: must lie in [1, 1e+07] Hz')
    # A new spectrum keeps the run-up; new tracking settings restart it.
    assert probe.set(pin_stiffness=5.5e9)[0].successful
    node.wait_for_output('revision 1: spectrum')
    assert probe.set(vibration_turns_per_block=8)[0].successful
    node.wait_for_output('revision 2: vibration tracking restarted')
    assert node.output().count('vibration tracking restarted') == 1
    assert node.process.poll() is None
    assert node.stop(signal.SIGINT) == 0

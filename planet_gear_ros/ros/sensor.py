# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The live virtual sensor of ``modal_node``: predicted lines at the live speed.

:class:`VirtualSensor` takes the accepted speed samples of
:class:`~planet_gear_ros.ros.operation.OperationMonitor` (``submit_speed``:
two assignments and a comparison per sample, in the executor's thread) and
predicts in its own thread, never in a ROS callback:

* at most ``sensor_update_hz`` times a second while speeds arrive, and at
  once on a new revision or a speed that moved by more than
  ``sensor_speed_change`` (relative) since the last prediction (then at
  most every MIN_INTERVAL_S), it computes
  the transducer's lines (:class:`~planet_gear_ros.core.sensor.lines.SensorModel`,
  built once per revision on the revision's ForcedModel, the one its
  run-up uses) and publishes them, latched, on
  ``predicted_vibration`` (``std_msgs/Float64MultiArray``, one row of 5 per
  line: frequency in Hz, amplitude in the unit of ``sensor_quantity``, order
  of the driven member's speed, mesh harmonic, sideband; dimensions ``line``
  and ``frequency_hz,amplitude,order,harmonic,sideband``);
* hands the Rerun output a log entry (``submit_log``) that synthesises the
  signal (``sensor_sample_rate_hz``, ``sensor_duration_s``, at most
  MAX_STREAMED_SAMPLES) in the Rerun worker's thread, only if a sink is open
  there, and only when the revision or the speed changed.

A revision whose forced model cannot be built (``modal_damping_ratio`` 0)
turns the sensor off until the next one, with one warning.
"""

import math
import time

from planet_gear_ros.core.schema import ParameterError
from planet_gear_ros.core.sensor.lines import SensorModel
from planet_gear_ros.core.sensor.synthesis import aliasing_warnings, synthesize
from planet_gear_ros.ros.messages import array_message, create_output_publisher
from planet_gear_ros.ros.worker_thread import WorkerThread
from std_msgs.msg import Float64MultiArray

TOPIC = 'predicted_vibration'
COLUMNS = 'frequency_hz,amplitude,order,harmonic,sideband'
#: A failing prediction is logged at most this often (s).
WARN_INTERVAL_S = 5.0
#: Shortest time between two predictions a speed change triggers (s): on a run-up the
#: speed changes by more than sensor_speed_change all the time, and each prediction
#: costs the node CPU (about 0.5 ms) that the 1 kHz speed stream leaves little room for.
MIN_INTERVAL_S = 0.2


def lines_message(lines):
    """Return the Float64MultiArray of ``lines``: one row of 5 per line (module docstring)."""
    rows = lines.rows()
    return array_message(rows.ravel(), [('line', len(rows)), (COLUMNS, 5)])


class VirtualSensor:
    """
    The predicted vibration at the live speed; see the module docstring.

    Parameters
    ----------
    node : rclpy.node.Node
        Owner of the publisher and the logger.
    submit_log : callable, optional
        ``RerunOutput.submit_log``.
    clock : callable
        Monotonic seconds.

    Attributes
    ----------
    predictions : int
        Line spectra published.

    """

    def __init__(self, node, submit_log=None, clock=time.monotonic):
        self._node = node
        self._submit_log = submit_log
        self._clock = clock
        self._publisher = create_output_publisher(node, Float64MultiArray, TOPIC)
        self._revision = None      # the revision to predict for
        self._forced = None        # its (ForcedModel or None, reason)
        self._model = None         # (revision number, SensorModel or None)
        self._speed = None         # latest accepted speed, rad/s
        self._due = False          # a prediction is wanted now
        self._interval_s = math.inf
        self._change = 0.0
        # What a speed sample is compared with (set when a prediction starts):
        # before _quiet_s nothing triggers one, before _due_s only a speed
        # outside [_low, _high]. _quiet_s is infinite while one is due or the
        # sensor is off.
        self._quiet_s = math.inf
        self._due_s = math.inf
        self._low, self._high = -math.inf, math.inf
        self._logged = None        # (revision number, speed) last handed to Rerun
        self.predictions = 0
        self._worker = WorkerThread('virtual_sensor', lambda: self._due, self._take, self._work)

    def publish_revision(self, revision, forced, reason=None):
        """
        Predict for ``revision`` from now on; any thread.

        ``forced``: the revision's ForcedModel (shared with its run-up), or
        None and the ``reason`` the sensor is off. The sensor's model is
        built from it in the sensor's thread.
        """
        p = revision.parameters
        with self._worker.hand():
            self._revision = revision
            self._forced = forced, reason
            self._interval_s = 1.0 / p.sensor_update_hz if p.sensor_update_hz > 0 else math.inf
            self._change = p.sensor_speed_change
            self._due = self._speed is not None
            # Off, or due now: no sample triggers; else (no speed yet) the first one does.
            if self._due or self._interval_s == math.inf:
                self._quiet_s = math.inf
            else:
                self._due_s = self._quiet_s = -math.inf

    def submit_speed(self, speed, now_s):
        """Take an accepted speed sample (rad/s) at ``now_s`` (monotonic s); return at once."""
        self._speed = speed
        # Per sample (1 kHz) two comparisons at most, against thresholds set per prediction.
        if now_s < self._quiet_s or (now_s < self._due_s and self._low <= speed <= self._high):
            return
        with self._worker.hand():
            self._due = True
            self._quiet_s = math.inf

    def _arm(self, start_s, speed):
        """
        Set the thresholds after a prediction started at ``start_s`` for ``speed``.

        The next one is due ``1 / sensor_update_hz`` later, or at a speed
        that moved by more than ``sensor_speed_change`` once MIN_INTERVAL_S
        has passed.
        """
        interval = self._interval_s
        band = self._change * abs(speed)
        self._low, self._high = speed - band, speed + band
        self._due_s = start_s + interval
        # Last: it guards the others (the executor's thread reads them meanwhile).
        self._quiet_s = start_s + min(MIN_INTERVAL_S, interval) if interval < math.inf else (
            math.inf)

    def close(self, timeout_s=5.0):
        """Stop the sensor's thread."""
        self._worker.close(timeout_s)

    def _take(self):
        self._due = False
        return self._revision, self._speed, self._forced

    def _work(self, job):
        revision, speed, forced = job
        if revision is None or speed is None or revision.parameters.sensor_update_hz <= 0:
            return
        # When the prediction starts: a slow one must not be followed at once by the next.
        self._arm(self._clock(), speed)
        try:
            self._predict(revision, forced, speed)
        except Exception as error:  # noqa: B902 - the sensor must not end the node
            self._node.get_logger().error(
                f'virtual sensor: internal error {type(error).__name__}: {error}',
                throttle_duration_sec=WARN_INTERVAL_S)

    def _sensor_model(self, revision, forced):
        if self._model is None or self._model[0] != revision.number:
            p = revision.parameters
            forced, reason = forced
            model = None
            if forced is not None:
                try:
                    model = SensorModel(p, forced)
                except (ParameterError, NotImplementedError) as error:
                    reason = str(error)
            if model is None:
                self._node.get_logger().warning(f'revision {revision.number}: virtual sensor '
                                                f'off: {reason}')
            self._model = (revision.number, model)
        return self._model[1]

    def _predict(self, revision, forced, speed):
        model = self._sensor_model(revision, forced)
        if model is None:
            return
        lines = model.lines(speed)
        self._publisher.publish(lines_message(lines))
        self.predictions += 1
        # The same lines again (a steady speed) would only make the Rerun worker busy.
        if self._submit_log is not None and self._logged != (revision.number, speed):
            self._logged = (revision.number, speed)
            self._submit_log(_rerun_entry(revision, lines, time.time()))


def _rerun_entry(revision, lines, wall_time_s):
    """Return ``log(rr, stream)``: synthesise once (in the Rerun thread), log to each sink."""
    p = revision.parameters
    rate = p.sensor_sample_rate_hz
    made = []

    def log(rr, stream):
        from planet_gear_ros.rerun_output.operating_point import WALL_TIMELINE
        from planet_gear_ros.rerun_output.sensor import log_sensor, MAX_STREAMED_SAMPLES
        if not made:
            duration = min(p.sensor_duration_s, MAX_STREAMED_SAMPLES / rate)
            made.append(synthesize(lines, rate, duration))
        log_sensor(rr, stream, revision.number, p, lines, made[0], rate,
                   aliasing_warnings(lines, rate),
                   times=[rr.TimeColumn(WALL_TIMELINE, timestamp=[wall_time_s])])
    return log

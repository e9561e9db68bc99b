# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Measured vibration on ROS: accelerometer chunks in, comparison and resonances out.

:class:`MeasuredVibration` is the part of ``modal_node`` that takes the
accelerometer on ``vibration`` (``std_msgs/Float64MultiArray``: one
dimension ``samples``, optionally a second ``channels``, row-major, at
``vibration_sample_rate_hz``; best effort, depth 5, which also matches
reliable publishers) and the accepted speed samples of
:class:`~planet_gear_ros.ros.operation.OperationMonitor` (``submit_speed``),
and works in its own thread (:mod:`planet_gear_ros.core.measured`):

* the executor's callback only checks the message's size (bytes, before
  rclpy converts it: a message of more than ``vibration_max_chunk_samples``
  values is refused unread) and queues it with its arrival time; a speed
  sample is one append. The chunk ends at its arrival; the rest (layout,
  NaN, alignment, gaps, late chunks) is :class:`~.stream.VibrationStream`'s;
* every completed order block goes to the run-up bins; the last one is
  compared, at most every COMPARE_INTERVAL_S, with the virtual sensor's
  lines at its speed (``sensor_*`` parameters, the current revision):
  ``vibration_comparison`` (latched; one row per tracked line,
  :data:`~planet_gear_ros.core.measured.compare.COLUMNS`) and the status
  '<node name>: vibration vs model' on ``/diagnostics`` (about 1 Hz and at
  once on a level change, from the first chunk on; WARN while a line
  exceeds ``vibration_warn_factor``, or while refused chunks keep coming
  within ``speed_timeout``; STALE after ``speed_timeout`` without a chunk),
  with the stream's counts;
* the run-up bins, at most every ``vibration_identify_period_s`` while
  blocks come, to the identification in a thread of its own
  (:class:`~planet_gear_ros.ros.run_up.RunUpIdentifier`:
  ``identified_frequencies``, Rerun, ``fit_from_runup``).

The stream and its bins go on across revisions while the gearing and the
tracking settings stay (:func:`~planet_gear_ros.core.measured.settings.tracking_key`):
a fit applied with ``fit_apply`` does not forget the run-up it came from.
Memory: at most MAX_QUEUED_CHUNKS chunks (MAX_QUEUED_BYTES)
and MAX_QUEUED_SPEEDS speed samples wait for the thread (beyond, a chunk
is refused as ``overload``), and the stream is bounded by its settings.
"""

import collections
import dataclasses
import math
import time

from planet_gear_ros.core.forced.steady import ForcedModel
from planet_gear_ros.core.measured.compare import (compare, comparison_status,
                                                   COLUMNS, count_values, idle_status,
                                                   refused_status, STATUS_NAME)
from planet_gear_ros.core.measured.identify import RunUpBins
from planet_gear_ros.core.measured.settings import (stream_settings, tracked_lines,
                                                    tracking_key)
from planet_gear_ros.core.measured.stream import (chunk_from_layout, VibrationError,
                                                  VibrationStream)
from planet_gear_ros.core.operation.diagnostics import PublishPolicy, Status
from planet_gear_ros.core.operation.resonance import OK
from planet_gear_ros.core.quoting import reason_kind
from planet_gear_ros.core.schema import ParameterError
from planet_gear_ros.core.sensor.lines import SensorModel
from planet_gear_ros.ros.messages import (array_message, create_input_subscription,
                                          create_output_publisher)
from planet_gear_ros.ros.operation import diagnostic_array, SPEED_QOS
from planet_gear_ros.ros.run_up import RunUpIdentifier
from planet_gear_ros.ros.worker_thread import WorkerThread
from rclpy.serialization import deserialize_message
from std_msgs.msg import Float64MultiArray

TOPIC = 'vibration'
COMPARISON_TOPIC = 'vibration_comparison'
#: The comparison is published at most this often (s).
COMPARE_INTERVAL_S = 0.2
#: Period of the status when nothing changes (s).
PUBLISH_PERIOD_S = 1.0
#: The thread looks at least this often for due statuses and staleness (s).
POLL_S = 0.05
#: A refusal of one kind is logged at most this often (s).
WARN_INTERVAL_S = 5.0
MAX_QUEUED_CHUNKS = 64
#: Most bytes of chunks waiting for the thread (64 chunks of 0.1 s at 51.2 kHz: 2.6 MB).
MAX_QUEUED_BYTES = 32 * 1024 * 1024
MAX_QUEUED_SPEEDS = 100000
#: Bytes of a serialized message beyond its values (header, layout, labels).
LAYOUT_BYTES = 4096


def fan_out(*calls):
    """Return a callable that calls each of ``calls`` with its arguments, in order."""
    def call(*args):
        for each in calls:
            each(*args)
    return call


def comparison_message(comparison):
    """Return the Float64MultiArray of a comparison: one row of 7 per line."""
    rows = comparison.rows()
    return array_message(rows.ravel(), [('line', len(rows)), (','.join(COLUMNS), 7)])


class _RefusalLog:
    """Warn about refused chunks: the first of a rule at once, then every WARN_INTERVAL_S."""

    def __init__(self, warn):
        self._warn = warn
        self._kinds = {}

    def __call__(self, error, now_s):
        # By the rule's words, not its quoted values (bounded: a few rules per kind).
        key = (error.kind, reason_kind(error.rule))
        last = self._kinds.get(key)
        if last is not None and now_s - last[0] < WARN_INTERVAL_S:
            last[1] += 1
            return
        self._kinds[key] = [now_s, 0]
        more = (f' ({last[1]} more refused for this reason in the last '
                f'{now_s - last[0]:.0f} s)' if last is not None and last[1] else '')
        self._warn(f'vibration chunk refused ({error.kind}): {error}{more}')


class MeasuredVibration:
    """
    The ``vibration`` subscription and what follows from it; see the module docstring.

    Parameters
    ----------
    node : ModalNode
        Owner of the subscription, publishers and logger; its ``parameters``
        are read for ``fit_from_runup``.
    diagnostics : Publisher
        The node's ``/diagnostics`` publisher (one per node).
    submit_log : callable, optional
        ``RerunOutput.submit_log``.
    submit_fit : callable, optional
        ``submit_fit(measured, weights, noise)``: the calibration's, called in
        the executor's thread.
    clock : callable
        Monotonic seconds.

    Attributes
    ----------
    stream : VibrationStream or None
        The current stream (its ``counts``).
    comparisons : int
        Messages published on ``vibration_comparison``.
    run_up : RunUpIdentifier
        The identification (its thread, ``identified_frequencies``).

    """

    def __init__(self, node, diagnostics, submit_log=None, submit_fit=None,
                 clock=time.monotonic):
        self._node = node
        self._diagnostics = diagnostics
        self._clock = clock
        self._name = f'{node.get_fully_qualified_name().lstrip("/")}: {STATUS_NAME}'
        self._comparison = create_output_publisher(node, Float64MultiArray, COMPARISON_TOPIC)
        # Raw: an oversized message is refused by its size before rclpy converts it.
        create_input_subscription(node, Float64MultiArray, TOPIC, self._on_vibration, SPEED_QOS,
                                  raw=True)
        self._events = collections.deque()     # ('speed', t, Ω) and ('chunk', t, bytes)
        self._chunks = 0                       # chunks in _events
        self._queued_bytes = 0                 # their bytes
        self._max_bytes = None
        self._revision = None
        self._forced = None, None, None         # (revision, its ForcedModel, why none)
        self._refusals = _RefusalLog(node.get_logger().warning)
        self.stream = None
        self.comparisons = 0
        # Owned by the thread:
        self._key = None
        self._bins = None
        self._model = None                     # (revision number, SensorModel or None)
        self._block = None                     # last completed block not yet compared
        self._compared_s = -math.inf
        self._status = None                    # last status of a comparison
        self._status_revision = None           # the revision it compared with
        self._refusal = None
        self._refusal_s = -math.inf
        self._chunk_s = None                   # arrival of the last chunk
        self._new_blocks = 0
        self._identified_s = -math.inf
        self._generation = 0                   # streams started
        self._policy = PublishPolicy(PUBLISH_PERIOD_S)
        self.run_up = RunUpIdentifier(node, submit_log, submit_fit)
        # A poll: the status is due and goes stale without any chunk.
        self._worker = WorkerThread('measured_vibration',
                                    lambda: self._chunks and self._revision is not None,
                                    self._take_events, self._work, poll_s=POLL_S)

    # -- executor side ------------------------------------------------------

    def publish_revision(self, revision, forced=None, reason=None):
        """
        Use ``revision`` from now on (its predictions, its tracking settings); any thread.

        ``forced``: its ForcedModel (shared with its run-up and the virtual
        sensor), or None: built here, or with a ``reason`` none can be.
        """
        p = revision.parameters
        with self._worker.hand():
            self._revision = revision
            self._forced = revision.number, forced, reason
            self._max_bytes = 8 * p.vibration_max_chunk_samples + LAYOUT_BYTES

    def submit_speed(self, speed, now_s):
        """Take an accepted speed sample (rad/s) at ``now_s`` (monotonic s); return at once."""
        if len(self._events) - self._chunks < MAX_QUEUED_SPEEDS:
            self._events.append(('speed', now_s, speed))

    def _on_vibration(self, serialized):
        now = self._clock()
        with self._worker.hand():
            if self._max_bytes is not None and len(serialized) > self._max_bytes:
                kind, rule = 'too_long', (f'a message of {len(serialized)} bytes holds more '
                                          'than vibration_max_chunk_samples values')
            elif self._chunks >= MAX_QUEUED_CHUNKS or \
                    self._queued_bytes + len(serialized) > MAX_QUEUED_BYTES:
                kind, rule = 'overload', ('the chunks waiting to be tracked fill the queue '
                                          f'({MAX_QUEUED_CHUNKS} chunks, {MAX_QUEUED_BYTES} '
                                          'bytes): dropped (a gap)')
            else:
                self._events.append(('chunk', now, serialized))
                self._chunks += 1
                self._queued_bytes += len(serialized)
                return
            self._events.append(('refused', now, VibrationError(TOPIC, rule, kind=kind)))
            self._chunks += 1

    def close(self, timeout_s=5.0):
        """Stop the thread."""
        self._worker.close(timeout_s)
        self.run_up.close(timeout_s)

    # -- the thread ---------------------------------------------------------

    def _take_events(self):
        revision = self._revision
        if revision is None:
            return None
        # popleft, not clear: submit_speed appends without the lock.
        events = [self._events.popleft() for _ in range(len(self._events))]
        self._chunks = self._queued_bytes = 0
        return revision, events

    def _work(self, job):
        revision, events = job
        try:
            self._follow(revision)
            self._take(events, revision)
            self._report(revision)
        except Exception as error:  # noqa: B902 - the thread must not end the node
            self._node.get_logger().error(
                f'vibration: internal error {type(error).__name__}: {error}',
                throttle_duration_sec=WARN_INTERVAL_S)

    def _follow(self, revision):
        """Start a new stream when the tracking settings of ``revision`` differ."""
        p = revision.parameters
        key = tracking_key(p)
        if key == self._key:
            return
        lines = tracked_lines(p)
        if self._key is not None:
            self._node.get_logger().info(
                f'revision {revision.number}: vibration tracking restarted (gearing or '
                'vibration_* tracking settings changed): the run-up bins start empty')
        self._key = key
        self._bins = RunUpBins(lines, p.max_input_speed, p.vibration_speed_bins)
        self.stream = VibrationStream(lines, p.max_input_speed, stream_settings(p), TOPIC,
                                      'input_speed', self._on_block)
        self._block, self._new_blocks = None, 0
        self._generation += 1

    def _on_block(self, block):
        self._bins.add(block)
        self._block = block
        self._new_blocks += 1

    def _take(self, events, revision):
        stream, rate = self.stream, revision.parameters.vibration_sample_rate_hz
        times, speeds = [], []
        for kind, now, payload in events:
            if kind == 'speed':
                times.append(now)
                speeds.append(payload)
                continue
            if times:
                stream.add_speeds(times, speeds)
                times, speeds = [], []
            self._chunk_s = now
            try:
                if kind == 'refused':
                    stream.counts[payload.kind] += 1
                    raise payload
                message = deserialize_message(payload, Float64MultiArray)
                layout = message.layout
                try:
                    samples = chunk_from_layout(
                        message.data, [d.label for d in layout.dim],
                        [d.size for d in layout.dim], [d.stride for d in layout.dim],
                        layout.data_offset, TOPIC)
                except VibrationError as error:
                    stream.counts[error.kind] += 1
                    raise
                stream.add_chunk(samples, rate, now)
            except VibrationError as error:
                self._refusal, self._refusal_s = error, now
                self._refusals(error, now)
        if times:
            stream.add_speeds(times, speeds)

    # -- results ------------------------------------------------------------

    def _sensor_model(self, revision):
        if self._model is None or self._model[0] != revision.number:
            p = revision.parameters
            number, forced, reason = self._forced
            if number != revision.number:
                forced = reason = None
            try:
                if reason is not None:
                    raise ParameterError('vibration', reason)
                model = SensorModel(p, forced or ForcedModel(p, revision.spectrum))
            except (ParameterError, NotImplementedError) as error:
                self._node.get_logger().warning(f'revision {revision.number}: vibration vs '
                                                f'model off: {error}')
                model = None
            self._model = (revision.number, model)
        return self._model[1]

    def _report(self, revision):
        now = self._clock()
        if self._status_revision != revision.number:
            # A comparison with the last model says nothing about this one.
            self._status, self._status_revision = None, revision.number
        if self._block is not None and now - self._compared_s >= COMPARE_INTERVAL_S:
            block, self._block = self._block, None
            model = self._sensor_model(revision)
            if model is not None:
                p = revision.parameters
                comparison = compare(block, model.lines(block.speed), self.stream.lines,
                                     p.vibration_warn_factor, p.vibration_line_floor)
                self._comparison.publish(comparison_message(comparison))
                self.comparisons += 1
                self._compared_s = now
                self._status = comparison_status(comparison, self._name)
        if self._new_blocks and now - self._identified_s >= \
                revision.parameters.vibration_identify_period_s:
            self._identified_s, self._new_blocks = now, 0
            self.run_up.submit(revision, self._generation, self.stream.lines,
                               self._bins.curves(), self._sensor_model(revision))
        if self._chunk_s is not None:
            status = self._current_status(revision, now)
            if self._policy.due(now, status.level):
                self._diagnostics.publish(diagnostic_array(
                    status, self._node.get_clock().now().to_msg()))

    def _current_status(self, revision, now):
        p = revision.parameters
        timeout = p.speed_timeout
        status = self._status or Status(OK, self._name, 'vibration received, no order block '
                                        'compared yet (blocks of vibration_turns_per_block '
                                        'reference turns)', '', ())
        if now - self._refusal_s <= timeout:
            status = refused_status(self._refusal, status, self._name)
        if now - self._chunk_s > timeout:
            status = idle_status(now - self._chunk_s, timeout, status, self._name)
        return dataclasses.replace(
            status, hardware_id=p.diagnostic_hardware_id or self._node.get_fully_qualified_name(),
            values=status.values + count_values(self.stream.counts))

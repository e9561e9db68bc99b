# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Calibration on ROS: measured frequencies in, fitted parameters out.

:class:`Calibration` is the part of ``modal_node`` that fits the parameters
named in ``fit_parameters`` to the natural frequencies received on
``measured_frequencies`` (``std_msgs/Float64MultiArray``, Hz, any order,
fewer than the modes; reliable, volatile, depth 5) with
:func:`~planet_gear_ros.core.design.fit.fit`, starting from the current
revision. The result goes to the log, to Rerun and, latched, to
``fit_result`` (``std_msgs/String``, one JSON object: :func:`result_json`).
With ``fit_apply`` true the fitted values are then set through the node's
own ``set_parameters`` (validation, parameter events, one new revision).

A fit takes 15–40 ms; it runs in a worker thread so that the parameter
services and the speed stream are answered meanwhile. Ordering: one fit
at a time; a message that arrives during a fit waits (a newer one replaces
it); a fit whose start revision was replaced by a new spectrum before it
finished is done again from the current one, so that a result (and what
``fit_apply`` sets) always belongs to the current parameters.
"""

import json
import threading

from planet_gear_ros.core.modal.spectrum import UnstableError
from planet_gear_ros.core.revision import changed_groups, SOLVING_GROUPS
from planet_gear_ros.core.schema import ParameterError
from planet_gear_ros.ros.messages import create_input_subscription, create_output_publisher
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from std_msgs.msg import Float64MultiArray, String

MEASURED_TOPIC = 'measured_frequencies'
RESULT_TOPIC = 'fit_result'
#: A measurement is an occasional event that must not be lost: reliable.
MEASURED_QOS = QoSProfile(depth=5, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
#: Longest wait for a running fit when the node is destroyed (s).
CLOSE_TIMEOUT_S = 5.0
#: Most frequencies one measurement may hold (a spectrum has at most ~200 modes).
MAX_MEASURED = 1024
#: Range of a measured frequency (Hz): wider than any gearbox's, narrow
#: enough that the fit's squares and ratios stay finite.
MEASURED_RANGE_HZ = (1.0e-6, 1.0e9)
# Serialized size of MAX_MEASURED doubles with room for a layout (bytes).
MAX_MESSAGE_BYTES = 8 * MAX_MEASURED + 4096


def measured_from_message(data):
    """
    Return the measured frequencies (Hz) of a ``measured_frequencies`` message, checked.

    Raises
    ------
    ParameterError
        Naming the topic: too many values (counted before reading any), or
        one that is not a finite frequency in :data:`MEASURED_RANGE_HZ`.

    """
    # scipy.optimize (~0.3 s to import): on the first measurement, not at startup.
    from planet_gear_ros.core.design.fit import checked_measured
    if len(data) > MAX_MEASURED:
        raise ParameterError(MEASURED_TOPIC, f'holds {len(data)} values, more than the '
                             f'{MAX_MEASURED} accepted')
    measured = checked_measured(data, MEASURED_TOPIC)
    low, high = MEASURED_RANGE_HZ
    if measured.min() < low or measured.max() > high:
        raise ParameterError(MEASURED_TOPIC, f'frequencies must lie in [{low:g}, {high:g}] Hz',
                             measured.tolist())
    return measured.tolist()


def result_json(result, revision, applied):
    """
    Return the ``fit_result`` message text: one JSON object.

    Keys: ``revision`` (the revision the fit started from), ``applied``
    (the revision the fitted values became, null when not applied),
    ``parameters`` (the freed names, in ``fit_parameters`` order) and those
    of :meth:`~planet_gear_ros.core.design.fit_result.FitResult.to_dict`:
    ``values``, ``standard_errors``, ``interval_95``, ``start`` (by name,
    SI units, null where unknown), ``measured_hz``, ``model_hz``,
    ``residual_hz`` (model − measured) and ``pairing`` (0-based mode index)
    per measured frequency in the order received, ``rms_relative_residual``,
    ``condition_number``, ``rank``, ``correlated_pairs`` ([a, b,
    correlation]), ``warnings`` (e.g. parameters that cannot be told
    apart), ``success``, ``message``, ``evaluations``.
    """
    document = {'revision': revision, 'applied': applied, 'parameters': list(result.names)}
    document.update(result.to_dict())
    return json.dumps(document, allow_nan=False)


class Calibration:
    """
    ``measured_frequencies`` → fit in a worker thread → ``fit_result`` (and the next revision).

    Parameters
    ----------
    node : ModalNode
        Its ``current`` revision is the start; its ``set_parameters`` applies;
        its ``hand_back`` brings a fit's outcome to the executor's thread.
    submit_log : callable
        ``submit_log(log)`` of the Rerun output
        (:meth:`~planet_gear_ros.rerun_output.RerunOutput.submit_log`).

    Attributes
    ----------
    fits : int
        Fits completed (published on ``fit_result``).

    """

    def __init__(self, node, submit_log):
        self._node = node
        self._submit_log = submit_log
        self._publisher = create_output_publisher(node, String, RESULT_TOPIC)
        # Raw: an oversized message is refused by its size, before rclpy
        # converts it (8 MB of doubles cost the executor ~0.15 s).
        create_input_subscription(node, Float64MultiArray, MEASURED_TOPIC, self._on_measured,
                                  MEASURED_QOS, raw=True)
        self._lock = threading.Lock()
        self._waiting = None
        self._thread = None
        self._outcome = None
        self.fits = 0

    def _on_measured(self, serialized):
        logger = self._node.get_logger()
        try:
            if len(serialized) > MAX_MESSAGE_BYTES:
                raise ParameterError(MEASURED_TOPIC, f'a message of {len(serialized)} bytes '
                                     f'holds more than the {MAX_MEASURED} values accepted')
            message = deserialize_message(serialized, Float64MultiArray)
            measured = measured_from_message(message.data)
        except ParameterError as error:
            logger.warning(f'{error}; ignored, nothing fitted')
            return
        if not self._node.parameters.fit_parameters:
            logger.warning(f'{MEASURED_TOPIC}: received {len(measured)} frequencies, but '
                           'fit_parameters is empty: nothing fitted', throttle_duration_sec=5.0)
            return
        self.submit(measured)

    def submit(self, measured, weights=None, noise=None):
        """
        Fit ``measured`` (Hz, checked) as a message would; call from the executor's thread.

        ``weights`` and ``noise`` are :func:`~planet_gear_ros.core.design.fit.fit`'s
        (the run-up's identified frequencies come with their uncertainties).
        """
        self._waiting = (list(measured), weights, noise)
        if self._thread is None:
            self._start()

    def _start(self):
        job, self._waiting = self._waiting, None
        revision = self._node.current
        names = revision.parameters.fit_parameters
        self._thread = threading.Thread(target=self._run, args=(revision, job, names),
                                        name='fit', daemon=True)
        self._thread.start()

    def _run(self, revision, job, names):
        from planet_gear_ros.core.design.fit import fit
        measured, weights, noise = job
        try:
            outcome = fit(revision.parameters, measured, names, weights=weights, noise=noise)
        except (ParameterError, UnstableError) as error:
            outcome = error
        except Exception as error:  # noqa: B902 - reported in the log, the node goes on
            outcome = RuntimeError(f'internal error {type(error).__name__}: {error}')
        with self._lock:
            self._outcome = (revision, job, names, outcome)
        self._node.hand_back.call(self._finish)

    def _finish(self):
        with self._lock:
            job, self._outcome = self._outcome, None
        if job is None:
            return
        self._thread.join()
        self._thread = None
        revision, inputs, names, outcome = job
        try:
            self._report(revision, inputs, names, outcome)
        except Exception as error:  # noqa: B902 - an exception here would kill the node
            self._node.get_logger().error(f'reporting the fit from revision {revision.number} '
                                          f'failed: {type(error).__name__}: {error}')
        if self._waiting is not None:
            self._start()

    def _report(self, revision, inputs, names, outcome):
        logger = self._node.get_logger()
        current = self._node.current
        measured = inputs[0]
        if changed_groups(revision.parameters, current.parameters) & SOLVING_GROUPS:
            # The spectrum changed during the fit: fit again from it, unless
            # a newer measurement waits.
            if self._waiting is None and current.parameters.fit_parameters:
                self._waiting = inputs
            return
        if isinstance(outcome, Exception):
            logger.warning(f'fit of {", ".join(names)} to {len(measured)} measured '
                           f'frequencies failed: {outcome}; nothing changed')
            return
        applied = None
        if current.parameters.fit_apply:
            applied = self._apply(outcome)
        logger.info(f'fit of {", ".join(names)} from revision {revision.number} to '
                    f'{len(measured)} measured frequencies'
                    + (f', applied as revision {applied}' if applied is not None else '')
                    + f':\n{outcome.summary()}')
        for warning in outcome.warnings:
            logger.warning(f'fit: {warning}')
        self._publisher.publish(String(data=result_json(outcome, revision.number, applied)))
        self.fits += 1
        self._submit_log(_fit_logger(revision.number, outcome, applied))

    def _apply(self, result):
        """Set the fitted values as a client would; return the new revision number or None."""
        values = [Parameter(name, Parameter.Type.DOUBLE, float(value))
                  for name, value in result.values.items()]
        # One atomic request: all values or none, one revision.
        outcome = self._node.set_parameters_atomically(values)
        if not outcome.successful:
            self._node.get_logger().warning(f'fit_apply: the fitted values were refused: '
                                            f'{outcome.reason}')
            return None
        return self._node.current.number

    def close(self):
        """Wait (bounded) for a running fit, so that it does not outlive the node."""
        thread = self._thread
        if thread is not None:
            thread.join(CLOSE_TIMEOUT_S)


def _fit_logger(revision, result, applied):
    def log(rr, stream):
        from planet_gear_ros.rerun_output.fit import log_fit
        log_fit(rr, stream, revision, result, applied)
    return log

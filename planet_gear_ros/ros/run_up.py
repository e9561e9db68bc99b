# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The run-up identification of ``modal_node``: bins in, natural frequencies out.

:class:`RunUpIdentifier` takes a snapshot of the run-up bins from
:class:`~planet_gear_ros.ros.vibration.MeasuredVibration` (``submit``, at
most every ``vibration_identify_period_s`` while blocks complete) and, in a
thread of its own (the tracking must not wait for it; the first one imports
scipy.signal, seconds on a loaded machine), identifies the resonances
(:mod:`planet_gear_ros.core.measured.identify`). When the natural
frequencies changed it publishes them, latched, on ``identified_frequencies``
(``std_msgs/Float64MultiArray``, one row of 5 per mode: natural_hz,
natural_hz_std, zeta, zeta_std, lines; dimensions ``mode`` and
IDENTIFIED_COLUMNS), logs one INFO line, hands Rerun the curves
(:mod:`planet_gear_ros.rerun_output.measured`) and, with ``fit_from_runup``
and ``fit_parameters``, the frequencies weighted by 1/std to the
calibration, in the executor's thread (:mod:`.hand_back`).
"""

import math

from planet_gear_ros.core.measured.identify import identify_resonances, merge_resonances
from planet_gear_ros.ros.messages import array_message, create_output_publisher
from planet_gear_ros.ros.worker_thread import WorkerThread
from std_msgs.msg import Float64MultiArray

TOPIC = 'identified_frequencies'
IDENTIFIED_COLUMNS = 'natural_hz,natural_hz_std,zeta,zeta_std,lines'
#: A failing identification is logged at most this often (s).
WARN_INTERVAL_S = 5.0


def identified_message(modes):
    """Return the Float64MultiArray of identified modes: one row of 5 each (module docstring)."""
    data = []
    for mode in modes:
        data += [mode.natural_hz, mode.natural_hz_std, mode.zeta, mode.zeta_std,
                 float(len(mode.lines))]
    return array_message(data, [('mode', len(modes)), (IDENTIFIED_COLUMNS, 5)])


def fit_inputs(modes):
    """
    Return (measured Hz, weights, noise) of identified modes for the fit.

    With every uncertainty known, the weights w = f / σ make the fit's
    relative residuals w (f_model - f) / f standard scores, so noise = 1
    (its standard errors come from the stated uncertainties); otherwise
    equal weights and the residual scatter.
    """
    measured = [m.natural_hz for m in modes]
    stds = [m.natural_hz_std for m in modes]
    if all(math.isfinite(s) and s > 0 for s in stds):
        return measured, [f / s for f, s in zip(measured, stds)], 1.0
    return measured, None, None


class RunUpIdentifier:
    """
    The identification thread of the measured vibration; see the module docstring.

    Parameters
    ----------
    node : ModalNode
        Owner of the publisher and the logger; its ``parameters`` are read
        for ``fit_from_runup``; its ``hand_back`` runs the fit's hand-over.
    submit_log : callable, optional
        ``RerunOutput.submit_log``.
    submit_fit : callable, optional
        ``submit_fit(measured, weights, noise)``: the calibration's, called in
        the executor's thread.

    Attributes
    ----------
    identifications : int
        Messages published on ``identified_frequencies``.

    """

    def __init__(self, node, submit_log=None, submit_fit=None):
        self._node = node
        self._submit_log = submit_log
        self._submit_fit = submit_fit
        self._identified = create_output_publisher(node, Float64MultiArray, TOPIC)
        self._identify_job = None
        self._modes = None
        self.identifications = 0
        # The calibration is the executor's: a fit is handed over (node.hand_back).
        self._fit_job = None
        # Its own thread: the first one imports scipy.signal, seconds on a loaded machine.
        self._worker = WorkerThread('run_up_identification',
                                    lambda: self._identify_job is not None, self._take,
                                    self._work)

    def submit(self, revision, generation, lines, curves, model):
        """Identify ``curves`` (RunUpCurves) of stream ``generation``; return at once."""
        with self._worker.hand():
            self._identify_job = (revision, generation, lines, curves, model)

    def close(self, timeout_s=5.0):
        """Stop the thread."""
        self._worker.close(timeout_s)

    def _take(self):
        job, self._identify_job = self._identify_job, None
        return job

    def _work(self, job):
        try:
            self._identify(*job)
        except Exception as error:  # noqa: B902 - the thread must not end the node
            self._node.get_logger().error(
                f'vibration run-up: internal error {type(error).__name__}: {error}',
                throttle_duration_sec=WARN_INTERVAL_S)

    def _identify(self, revision, generation, lines, curves, model):
        p = revision.parameters
        resonances = identify_resonances(curves, lines, p.sensor_quantity,
                                         p.vibration_prominence)
        modes = merge_resonances(resonances)
        summary = (generation, [(round(m.natural_hz, 6), round(m.natural_hz_std, 9))
                                for m in modes])
        if summary == self._modes:
            return
        self._modes = summary
        self._identified.publish(identified_message(modes))
        self.identifications += 1
        self._node.get_logger().info(
            f'vibration run-up: {len(modes)} natural frequencies identified from '
            f'{len(resonances)} resonances: ' + (', '.join(
                f'{m.natural_hz:.3f} +- {m.natural_hz_std:.3g} Hz (zeta {m.zeta:.4f})'
                for m in modes) or 'none'))
        if self._submit_log is not None:
            self._submit_log(_rerun_entry(revision.number, lines, curves, resonances, modes,
                                          p.sensor_quantity, model))
        current = self._node.parameters
        if modes and current.fit_from_runup and current.fit_parameters \
                and self._submit_fit is not None:
            self._fit_job = fit_inputs(modes)
            self._node.hand_back.call(self._hand_over_fit)

    def _hand_over_fit(self):
        job, self._fit_job = self._fit_job, None
        if job is not None:
            self._submit_fit(*job)


def _rerun_entry(number, lines, curves, resonances, modes, quantity, model):
    """Return ``log(rr, stream)``: the run-up's curves, its peaks and the predictions."""
    def log(rr, stream):
        from planet_gear_ros.rerun_output.measured import log_run_up
        log_run_up(rr, stream, number, lines, curves, resonances, modes, quantity, model)
    return log

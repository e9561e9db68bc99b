# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The forced response and the spectrum at the live speed, on ROS.

* :class:`ForcedWorker`: the node precomputes a revision's run-up once,
  after it answered the parameter request
  (:func:`~planet_gear_ros.core.forced.operating.forced_operation`), in a
  thread of its own: 0.3 s (the paper's model) to 0.8 s (Lin & Parker)
  during which the executor keeps answering requests and speed samples.
  The revision's one :class:`~planet_gear_ros.core.forced.steady.ForcedModel`
  goes to the virtual sensor first, then serves the run-up; the resonance
  status then reads the run-up per speed (a lookup, no solve).
* :class:`LiveSpectrum`: for a formulation whose spectrum depends on the
  carrier speed (Lin & Parker), the live input speed Ω also drives the
  published spectrum. The carrier turns at Ω_c = (Ω_c / Ω) Ω (Willis; held
  ring, sun driven: Ω_c = Ω z_s / (z_s + z_r)); Ω_c is snapped to the
  nearest carrier speed of the revision's Campbell grid, and the spectrum
  there (one eigensolve) is published on ``eigenfrequencies`` and
  ``mode_shapes`` when the grid speed changes, at most every
  :data:`SPECTRUM_INTERVAL_S`. The ``carrier_speed`` parameter only sets
  the spectrum a revision is published with, before any speed arrives.
"""

import bisect
import math

from planet_gear_ros.core.forced.operating import forced_model, forced_operation
from planet_gear_ros.core.modal.at_speed import spectrum_at_speed, speed_problem
from planet_gear_ros.ros.messages import frequencies_message, modes_message
from planet_gear_ros.ros.worker_thread import WorkerThread

#: The live spectrum is published at most this often (s): 2 Hz.
SPECTRUM_INTERVAL_S = 0.5


class ForcedWorker:
    """
    The forced response of each completed revision, in a thread of its own.

    Parameters
    ----------
    done : callable
        ``done(revision, forced)`` in the worker's thread: ``forced`` the
        revision's :class:`~planet_gear_ros.core.forced.operating.ForcedOperation`,
        or None (no forced response, or the revision was replaced by a
        newer one before its run-up began).
    share : callable
        ``share(revision, model, reason)`` in the worker's thread, before
        the run-up: the revision's ForcedModel, or None and why not.
    warn : callable
        Logger of the reason a revision has no forced response.

    """

    def __init__(self, done, share, warn):
        self._done, self._share, self._warn = done, share, warn
        self._pending = []
        self._worker = WorkerThread('forced_response', lambda: self._pending,
                                    self._take, self._run_up)

    def submit(self, revision):
        """Compute the forced response of ``revision`` (a complete one); return at once."""
        with self._worker.hand():
            self._pending.append(revision)

    def close(self, timeout_s=5.0):
        """Stop the thread (a run-up under way finishes first, up to ``timeout_s``)."""
        self._worker.close(timeout_s)

    def _take(self):
        pending, self._pending = self._pending, []
        return pending

    def _run_up(self, pending):
        *replaced, revision = pending
        # Each revision is published; only the newest is worth a run-up.
        for old in replaced:
            self._done(old, None)
        forced = None
        try:
            model, reason = forced_model(revision)
            self._share(revision, model, reason)
            forced = forced_operation(revision, self._warn, model, reason)
        except Exception as error:  # noqa: B902 - the worker must outlive any revision
            self._warn(f'revision {revision.number}: forced response failed: '
                       f'{type(error).__name__}: {error}')
        self._done(revision, forced)


class LiveSpectrum:
    """
    Publish the spectrum at the live carrier speed (speed-dependent formulations only).

    Parameters
    ----------
    frequencies, modes : Publisher
        The node's ``eigenfrequencies`` and ``mode_shapes`` publishers.

    Attributes
    ----------
    published : int
        Spectra published at a live speed.
    carrier_speed : float or None
        Ω_c in rad/s of the last one.

    """

    def __init__(self, frequencies, modes):
        self._frequencies, self._modes = frequencies, modes
        self._speeds = None
        self.published = 0
        self.carrier_speed = None
        self._last_s = -math.inf

    def revision(self, revision):
        """Follow ``revision``: its grid of speeds, or none (a speed-independent spectrum)."""
        campbell = revision.operation.campbell
        self._speeds = None
        self.carrier_speed = None
        if campbell.speed_dependent:
            self._ratio = revision.operation.gearing.ratios.carrier
            self._speeds = campbell.speeds_rad_s.tolist()
            self._parameters = revision.parameters
            self._problem = speed_problem(revision.parameters)

    def sample(self, speed, now_s):
        """Use an accepted input speed ``speed`` (rad/s) at monotonic ``now_s``."""
        speeds = self._speeds
        if speeds is None or now_s - self._last_s < SPECTRUM_INTERVAL_S:
            return
        i = min(max(bisect.bisect_left(speeds, speed), 1), len(speeds) - 1)
        nearest = speeds[i] if speeds[i] - speed < speed - speeds[i - 1] else speeds[i - 1]
        carrier = self._ratio * nearest
        if carrier == self.carrier_speed:
            return
        spectrum = spectrum_at_speed(self._parameters, carrier, self._problem)
        self._frequencies.publish(frequencies_message(spectrum))
        self._modes.publish(modes_message(spectrum))
        self.carrier_speed, self._last_s = carrier, now_s
        self.published += 1

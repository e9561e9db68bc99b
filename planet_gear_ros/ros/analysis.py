# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The rest of a revision, computed off the executor: sensitivities, operation analysis.

The node answers a parameter request after
:func:`~planet_gear_ros.core.revision.solve_revision` and publishes the
frequencies at once; :func:`~planet_gear_ros.core.revision.complete_revision`
(a few ms: ∂f/∂p of every mode, critical speeds, margins, Campbell data)
runs here, in one worker thread, so that the next request is answered
meanwhile. One slot, the newest revision wins: a revision replaced before
its turn is never analysed, one replaced while analysed is dropped by the
node (its number is no longer the published one).
"""

import threading

from planet_gear_ros.core.revision import complete_revision

CLOSE_TIMEOUT_S = 5.0


class Analysis:
    """
    Worker that completes revisions; ``done(revision, result)`` is called from its thread.

    ``result`` is the complete revision, or the exception that completing
    it raised. ``done`` must only hand the result over (e.g. trigger a
    guard condition): the node publishes on its executor.
    """

    def __init__(self, done):
        self._done = done
        self._ready = threading.Condition()
        self._job = None
        self._closed = False
        self._thread = threading.Thread(target=self._run, name='revision analysis',
                                        daemon=True)
        self._thread.start()

    def submit(self, revision, previous):
        """Complete ``revision`` next, reusing what the complete ``previous`` shares with it."""
        with self._ready:
            self._job = (revision, previous)
            self._ready.notify()

    def _run(self):
        while True:
            with self._ready:
                self._ready.wait_for(lambda: self._job is not None or self._closed)
                if self._closed:
                    return
                (revision, previous), self._job = self._job, None
            try:
                result = complete_revision(revision, previous)
            except Exception as error:  # noqa: B902 - reported by the node, never kills it
                result = error
            self._done(revision, result)

    def close(self):
        """Stop the worker after the revision it is completing (bounded wait)."""
        with self._ready:
            self._closed = True
            self._ready.notify()
        self._thread.join(CLOSE_TIMEOUT_S)

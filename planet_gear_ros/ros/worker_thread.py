# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The thread of each part of ``modal_node`` that works beside the executor.

The forced response, the virtual sensor, the measured vibration and its
run-up identification each take work from the executor's thread and do it
in a thread of their own, so that no ROS callback waits for a solve.
:class:`WorkerThread` is that thread: the owner changes its state under
the thread's condition (:meth:`WorkerThread.hand`), the thread takes its
work from that state and does it outside the lock.
"""

import contextlib
import threading


class WorkerThread:
    """
    A daemon thread doing the work its owner hands it, until closed.

    Parameters
    ----------
    name : str
        The thread's name (logs and tests find the thread by it).
    ready : callable
        ``ready()``, under the condition: True when there is work.
    take : callable
        ``take()``, under the condition, once ``ready()`` (or a poll ended):
        the work, taken from the owner's state, or None (nothing to do).
    work : callable
        ``work(job)`` in the thread, outside the condition, on what ``take``
        returned; an exception it raises ends the thread (the owner reports
        its own).
    poll_s : float, optional
        A poll: the thread waits for work at most ``poll_s`` (s), and any
        notify ends the wait too; then it takes, ready or not (for an owner
        that also acts on time: statuses due, staleness). Without it the
        thread waits until ``ready()``.

    Attributes
    ----------
    condition : threading.Condition
        Guards the owner's state that ``ready`` and ``take`` read.

    """

    def __init__(self, name, ready, take, work, poll_s=None):
        self.condition = threading.Condition()
        self._ready, self._take, self._work = ready, take, work
        self._poll_s = poll_s
        self._closing = False
        # Daemon: a thread stuck in a solve must not keep the process alive at exit.
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    @contextlib.contextmanager
    def hand(self):
        """Change the owner's state inside ``with``, under the condition; then wake the thread."""
        with self.condition:
            yield
            self.condition.notify_all()

    def close(self, timeout_s=5.0):
        """Stop the thread: work under way finishes first, waited for up to ``timeout_s``."""
        with self.hand():
            self._closing = True
        self._thread.join(timeout_s)

    def _run(self):
        while True:
            with self.condition:
                if self._poll_s is None:
                    self.condition.wait_for(lambda: self._closing or self._ready())
                elif not (self._closing or self._ready()):
                    self.condition.wait(self._poll_s)
                # Closing wins over queued work: the node is going away.
                if self._closing:
                    return
                job = self._take()
            if job is not None:
                self._work(job)

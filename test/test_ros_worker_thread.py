# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""The worker thread of the node's parts: work handed over, done once in it; close; the poll."""

import threading
import time

from planet_gear_ros.ros.worker_thread import WorkerThread

#: Upper bound (s) on waits for the thread; never reached when it works.
DEADLINE_S = 10.0


class _Owner:
    """A queue of jobs under the worker's condition; records where and what was done."""

    def __init__(self, name, work=None, poll_s=None):
        self.jobs, self.done, self.takes, self.asked = [], [], 0, 0
        self.took = threading.Event()
        self.finished = threading.Event()
        self._work = work
        self.worker = WorkerThread(name, self._ready, self._take, self._do, poll_s)

    def _ready(self):
        # Called under the condition right before the thread waits (or takes).
        self.asked += 1
        return bool(self.jobs)

    def _take(self):
        self.takes += 1
        self.took.set()
        jobs, self.jobs = self.jobs, []
        return jobs or None

    def _do(self, jobs):
        if self._work is not None:
            self._work(jobs)
        self.done.append((threading.current_thread().name, jobs))
        self.finished.set()

    def submit(self, job):
        with self.worker.hand():
            self.jobs.append(job)


def _alive(name):
    return any(t.name == name for t in threading.enumerate())


def _until(predicate):
    """Wait until ``predicate()``; return it."""
    end = time.monotonic() + DEADLINE_S
    while not predicate() and time.monotonic() < end:
        time.sleep(0.002)
    return predicate()


def _gone(name):
    """Wait until no thread is called ``name``; return True if it went."""
    return _until(lambda: not _alive(name))


def test_work_handed_from_another_thread_is_done_once_in_the_worker_thread():
    owner = _Owner('worker_test_once')
    submitter = threading.Thread(target=owner.submit, args=('job',), name='submitter')
    submitter.start()
    submitter.join(DEADLINE_S)
    assert owner.finished.wait(DEADLINE_S)
    owner.finished.clear()
    # A second job is done separately, the first not again.
    owner.submit('next')
    assert owner.finished.wait(DEADLINE_S)
    owner.worker.close()
    assert owner.done == [('worker_test_once', ['job']), ('worker_test_once', ['next'])]
    assert _gone('worker_test_once')


def test_close_while_idle_returns_and_ends_the_thread():
    owner = _Owner('worker_test_idle')
    assert _until(lambda: owner.asked == 1) and _alive('worker_test_idle')
    owner.worker.close(timeout_s=DEADLINE_S)
    assert not _alive('worker_test_idle')   # joined: gone when close returns
    owner.submit('late')                    # handing work after close is harmless
    assert owner.takes == 0 and owner.done == []


def test_close_while_busy_waits_for_the_work_up_to_its_timeout():
    release = threading.Event()
    owner = _Owner('worker_test_busy', work=lambda jobs: release.wait(DEADLINE_S))
    owner.submit('slow')
    assert owner.took.wait(DEADLINE_S)
    # The work outlives a short timeout: close returns anyway, the thread still works.
    owner.worker.close(timeout_s=0.05)
    assert _alive('worker_test_busy') and owner.done == []
    owner.submit('queued meanwhile')
    release.set()
    assert _gone('worker_test_busy')
    # The job under way finished; the one queued after close was never taken.
    assert owner.done == [('worker_test_busy', ['slow'])] and owner.takes == 1


def test_close_while_busy_with_time_enough_returns_once_the_work_is_done():
    release = threading.Event()
    owner = _Owner('worker_test_finish', work=lambda jobs: release.wait(DEADLINE_S))
    owner.submit('slow')
    assert owner.took.wait(DEADLINE_S)
    threading.Timer(0.05, release.set).start()
    owner.worker.close(timeout_s=DEADLINE_S)
    assert owner.done == [('worker_test_finish', ['slow'])]
    assert not _alive('worker_test_finish')


def test_without_a_poll_the_thread_takes_only_when_ready():
    owner = _Owner('worker_test_ready')
    assert _until(lambda: owner.asked == 1)     # waiting: the condition is free
    with owner.worker.hand():                   # a wake-up without work
        pass
    assert _until(lambda: owner.asked == 2)     # woke, asked again, waits again
    assert owner.takes == 0
    owner.submit('job')
    assert owner.finished.wait(DEADLINE_S) and owner.takes == 1
    owner.worker.close()


def test_a_poll_timeout_wakes_the_loop_without_work_or_notify():
    owner = _Owner('worker_test_poll', poll_s=0.01)
    # Each poll ends in a take of nothing (None: no work), then waits again.
    assert _until(lambda: owner.takes >= 3)
    owner.worker.close()
    assert owner.done == [] and not _alive('worker_test_poll')


def test_a_notify_ends_a_poll_before_its_timeout():
    owner = _Owner('worker_test_notify', poll_s=3600.0)
    assert _until(lambda: owner.asked == 1)     # in its hour-long wait
    assert owner.takes == 0
    with owner.worker.hand():                   # not ready, yet the poll ends
        pass
    assert owner.took.wait(DEADLINE_S) and owner.takes == 1
    owner.worker.close()
    assert owner.done == []

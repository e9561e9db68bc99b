# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
Calls handed to the executor's thread from other threads, through one guard condition.

rclpy's executor walks every entity of the node (guard conditions, timers,
subscriptions, services) on each wake-up, so on every speed message at
1 kHz: ~2.5 µs an entity here. The node's worker threads (the forced
response, the fit, the run-up identification) and its post-set callbacks
share this one guard condition instead of one each.
"""

import threading


class HandBack:
    """
    Run callables in the executor's thread, each once per wake-up.

    Parameters
    ----------
    node : rclpy.node.Node
        Owner of the guard condition.

    """

    def __init__(self, node):
        self._lock = threading.Lock()
        self._pending = {}  # callable -> None: insertion order, each once
        self._guard = node.create_guard_condition(self._run)

    def call(self, callback):
        """
        Have ``callback()`` run in the executor's thread; from any thread, returns at once.

        A callback handed again before it ran runs once (the post-set call of
        every parameter of a ``set_parameters`` request: one publication).
        """
        with self._lock:
            self._pending[callback] = None
        try:
            self._guard.trigger()
        except Exception:  # noqa: B902 - from a worker thread while the node is destroyed
            pass

    def _run(self):
        with self._lock:
            pending, self._pending = list(self._pending), {}
        for callback in pending:
            callback()

# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""The node's one guard condition for calls handed to the executor's thread."""

import threading
import time

import pytest

pytest.importorskip('rclpy')  # ros/ needs ROS 2 (test/README.md)

from planet_gear_ros.ros.hand_back import HandBack  # noqa: E402

TIMEOUT_S = 5.0


def _spin_until(executor, condition):
    deadline = time.monotonic() + TIMEOUT_S
    while not condition():
        assert time.monotonic() < deadline, 'the handed-back calls did not run'
        executor.spin_once(timeout_sec=0.05)


def test_calls_run_in_the_executor_thread_once_each_in_order(ros):
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    node = Node('hand_back_test')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        hand_back = HandBack(node)
        assert len(list(node.guards)) == 1
        ran = []

        def changed():
            ran.append(('changed', threading.get_ident()))

        def fit():
            ran.append(('fit', threading.get_ident()))

        # Three post-set calls of one request, then a worker thread's hand-over.
        for _ in range(3):
            hand_back.call(changed)
        worker = threading.Thread(target=hand_back.call, args=(fit,))
        worker.start()
        worker.join()
        _spin_until(executor, lambda: len(ran) >= 2)
        executor.spin_once(timeout_sec=0.1)  # nothing more is pending
        assert [name for name, _ in ran] == ['changed', 'fit']
        assert {thread for _, thread in ran} == {threading.get_ident()}
        # Handed again after it ran: it runs again.
        hand_back.call(changed)
        _spin_until(executor, lambda: len(ran) == 3)
        assert ran[-1][0] == 'changed'
    finally:
        executor.remove_node(node)
        node.destroy_node()

# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
rclpy's own floor for benchmark 12 (not a benchmark itself): a subscriber that does nothing.

``python bare_subscriber.py COUNT_FILE`` subscribes ``input_speed``
(std_msgs/Float64) with the QoS of modal_node's speed subscription and an
empty callback, and spins (``SingleThreadedExecutor.spin``) until SIGINT;
then it writes the number of messages received to COUNT_FILE.
"""

import sys


def main(count_file):
    """Spin until SIGINT; write the message count."""
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.qos import qos_profile_sensor_data
    from std_msgs.msg import Float64

    rclpy.init()
    node = rclpy.create_node('bare_subscriber')
    count = [0]

    def empty(message):
        count[0] += 1

    node.create_subscription(Float64, 'input_speed', empty, qos_profile_sensor_data)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    with open(count_file, 'w', encoding='utf-8') as out:
        out.write(str(count[0]))
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == '__main__':
    main(sys.argv[1])

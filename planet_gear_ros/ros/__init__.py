# Copyright 2026 planet_gear_ros maintainers
# SPDX-License-Identifier: Apache-2.0
"""
The ROS 2 glue: the ``modal_node`` executable and what it needs of rclpy.

* :mod:`.modal_node` — the node: ROS in, a revision (``solve_revision``, then
  ``complete_revision``), ROS and Rerun out;
* :mod:`.requests` — the ``set_parameters`` service: one revision per request;
* :mod:`.revision_log` — one INFO line per revision, warnings once per cause;
* :mod:`.parameters` — schema entries as ROS parameters (descriptors, values,
  command-line arguments);
* :mod:`.messages` — the published messages and their QoS.
"""

"""The ``diagnostics`` node: live synchronous averaging and condition indicators on ROS topics.

Thin; may import rclpy, :mod:`gearbox_sim.ros` and the pure layers; never a CLI.
"""

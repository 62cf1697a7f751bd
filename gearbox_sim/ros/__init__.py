"""What every node shares: command line, process lifecycle, parameters, the DDS profile.

May import rclpy and every pure layer; never a node or a CLI.
"""

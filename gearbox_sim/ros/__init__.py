"""What every node shares: command line, process lifecycle, parameters, the DDS profile.

Also the ``/diagnostics`` statuses (:mod:`~gearbox_sim.ros.status`) and the topic selection
and QoS matching of recording and replay (:mod:`~gearbox_sim.ros.topics`).

May import rclpy and every pure layer; never a node or a CLI.
"""

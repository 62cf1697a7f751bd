"""rosbag2 bags in MCAP: the format, the writer, the reader and the recovery of killed recordings.

Also the queued writer of a recorder (:mod:`~gearbox_sim.bag.queued`) and the timing of a
playback (:mod:`~gearbox_sim.bag.playback`).

May import :mod:`gearbox_sim.errors` and :mod:`gearbox_sim.interfaces` (for message
definitions); no rclpy but its CDR codec ``rclpy.serialization``, imported on first use.
The public API is re-exported here: ``from gearbox_sim.bag import BagWriter, read_messages``.
"""

from gearbox_sim.bag.format import (METADATA_VERSION, RESERVE_NAME, bag_info, mcap_files,
                                    qos_profile, qos_yaml, write_metadata_yaml)
from gearbox_sim.bag.reader import BagMessage, read_messages, read_metadata
from gearbox_sim.bag.writer import BagWriter

__all__ = ["BagMessage", "BagWriter", "METADATA_VERSION", "RESERVE_NAME", "bag_info",
           "mcap_files", "qos_profile", "qos_yaml", "read_messages", "read_metadata",
           "write_metadata_yaml"]

"""The Fast DDS profile of this project's processes: fast heartbeats of the reliable writers.

Reliable subscribers acknowledge a sample when the writer's heartbeat asks for it; Fast DDS sends
one every 3 s by default. The simulator's flow control (``real_time_factor`` 0 paces itself on
the acknowledgements) needs them within milliseconds, so :func:`configure_dds` points this
process at :data:`FASTDDS_PROFILE` (10 ms) before ``rclpy.init`` (``docs/simulator-node.md``
has the measured difference).
"""

import os
from pathlib import Path

#: Fast DDS profile: reliable writers send a heartbeat every 10 ms while data is unacknowledged
FASTDDS_PROFILE = """\
<?xml version="1.0" encoding="UTF-8"?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_writer profile_name="gearbox_simulator_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod><sec>0</sec><nanosec>10000000</nanosec></heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
"""


def configure_dds(environ=None):
    """Use :data:`FASTDDS_PROFILE` for this process unless the user chose a DDS profile.

    Call before ``rclpy.init`` (the simulator's and bringup's ``main`` do; a process composing
    a ``SimulatorNode`` should too). Does nothing for another RMW than Fast DDS or when
    ``FASTRTPS_DEFAULT_PROFILES_FILE`` / ``FASTDDS_DEFAULT_PROFILES_FILE`` is set.

    Parameters
    ----------
    environ : dict, optional
        Environment to change (default ``os.environ``).

    Returns
    -------
    pathlib.Path or None
        The profile file now in use, or None if nothing was changed.
    """
    env = os.environ if environ is None else environ
    if env.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp") != "rmw_fastrtps_cpp":
        return None
    if env.get("FASTRTPS_DEFAULT_PROFILES_FILE") or env.get("FASTDDS_DEFAULT_PROFILES_FILE"):
        return None
    cache = Path(env.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "gearbox"
    path = cache / "fastdds-simulator.xml"
    try:
        if not path.is_file() or path.read_text() != FASTDDS_PROFILE:
            cache.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(FASTDDS_PROFILE)
            tmp.replace(path)
    except OSError:
        return None               # read-only home: default heartbeats (slower at rtf 0)
    env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(path)
    return path

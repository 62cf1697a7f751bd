"""Test-side tools for the diagnostics node: a chunk publisher and a result collector.

:class:`Feeder` publishes :class:`gearbox_sim.sensors.chunk.SensorChunk` objects (or hand-made,
broken messages) on the three sensor topics, like the simulator does; :class:`Results` collects
what the node publishes (``/gearbox/condition``, ``/diagnostics``) with arrival times.
"""

import time

from gearbox_sim.interfaces import messages

RUN_START_NS = 1_700_000_000 * 10**9


def reliable(depth=200):
    """Return the reliable, keep-last QoS of the sensor topics."""
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST,
                      depth=depth)


class Feeder:
    """Publish sensor chunks on the node's input topics.

    Parameters
    ----------
    node : rclpy.node.Node
        The test's node.
    """

    def __init__(self, node):
        from gearbox.msg import AccelerometerChunk, EncoderChunk, TachometerPulses
        qos = reliable()
        types = {messages.ACCEL_TOPIC: AccelerometerChunk, messages.ENCODER_TOPIC: EncoderChunk,
                 messages.TACH_TOPIC: TachometerPulses}
        self.pubs = {t: node.create_publisher(cls, t, qos) for t, cls in types.items()}
        self.arrivals = {}   # first sample index -> monotonic time the chunk was published
        self.run_start_ns = RUN_START_NS

    def matched(self):
        """Return True when the node subscribes to all three topics."""
        return all(p.get_subscription_count() > 0 for p in self.pubs.values())

    def messages(self, chunk):
        """Return the three (topic, message) pairs of a chunk."""
        return messages.chunk_messages(chunk, self.run_start_ns)

    def publish(self, pairs):
        """Publish (topic, message) pairs; record the time of each chunk's last message."""
        for topic, msg in pairs:
            self.pubs[topic].publish(msg)
            if hasattr(msg, "first_sample_index"):
                self.arrivals[int(msg.first_sample_index)] = time.monotonic()


class Results:
    """Collect the node's outputs.

    Attributes
    ----------
    conditions : list of (float, GearCondition)
        Arrival time and message.
    diagnostics : list of (float, DiagnosticArray)
    """

    def __init__(self, node):
        from diagnostic_msgs.msg import DiagnosticArray
        from gearbox.msg import GearCondition
        self.conditions, self.diagnostics = [], []
        self._subs = [
            node.create_subscription(GearCondition, messages.CONDITION_TOPIC,
                                     lambda m: self.conditions.append((time.monotonic(), m)),
                                     reliable(1000)),
            node.create_subscription(DiagnosticArray, "/diagnostics",
                                     lambda m: self.diagnostics.append((time.monotonic(), m)),
                                     reliable(1000))]

    def gear(self, name, channel=None):
        """Return the GearCondition messages of one gear (and channel)."""
        return [m for _, m in self.conditions
                if m.gear == name and (channel is None or m.channel == channel)]

    def statuses(self, gear):
        """Return (arrival, DiagnosticStatus) of one gear (``gear1``) or ``inputs``, in order."""
        out = []
        for t, arr in self.diagnostics:
            for st in arr.status:
                if (gear == "inputs" and st.name.endswith("input streams")) or \
                        f": {gear} (" in st.name:
                    out.append((t, st))
        return out

    def last_status(self, gear):
        """Return the latest DiagnosticStatus of a gear, or None."""
        s = self.statuses(gear)
        return s[-1][1] if s else None


def level(status):
    """Return the level of a DiagnosticStatus as an int."""
    lv = status.level
    return lv[0] if isinstance(lv, (bytes, bytearray)) else int(lv)


def values(status):
    """Return the key/values of a DiagnosticStatus as a dict."""
    return {kv.key: kv.value for kv in status.values}

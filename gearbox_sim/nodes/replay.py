"""The ``replay`` executable (and ``gearbox play BAG``): publish a bag with its original timing.

:class:`ReplayNode` reads a rosbag2 MCAP bag - ours, or one written by ``ros2 bag record``
or any other rosbag2 writer - and publishes every message on its topic as the serialized
CDR bytes stored in the file (``Publisher.publish`` takes ``bytes``: no deserialize /
serialize round trip). Timing: a steady (wall-clock) timer publishes each message when its
log time, relative to the start, divided by ``rate``, has elapsed since playback began; so a
late tick never accumulates into drift. Options: rate factor, loop, topic selection and
remapping, start offset, ``/clock`` (``rosgraph_msgs/Clock`` at ``clock_frequency`` with the
bag time, for nodes with ``use_sim_time``), and waiting for subscribers before starting.

Each topic's publisher takes the QoS recorded in the bag (``offered_qos_profiles``:
reliability and durability when every recorded publisher agreed, else reliable and
volatile) with a keep-last history of ``qos_depth``. Types are resolved from the installed
interfaces; any selected topic whose type is not installed is an error naming the type.
At the end the node waits (up to 5 s) until every reliable subscriber acknowledged the last
messages before it reports ``done``, so the executable never exits with samples in flight.
"""

import os
import sys
import time

import rclpy
import yaml
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.exceptions import ParameterException, ParameterUninitializedException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.task import Future

from gearbox_sim import bag

from gearbox_sim.ros import lifecycle

from gearbox_sim.interfaces import ros_types
from gearbox_sim.cli.play import add_arguments
from gearbox_sim.errors import BagError, ConfigError, GearboxError
from gearbox_sim.nodes.recorder import init_with_signals, stop_requested

DESCRIPTION = (
    "Replay: publishes a rosbag2 MCAP bag on its topics with the original timing "
    "(rate factor, loop, topic selection and remapping, start offset, /clock)."
)

#: the embedded defaults; config/replay.yaml holds the same values
DEFAULTS = {
    "bag": "",
    "rate": 1.0,
    "loop": False,
    "start_offset": 0.0,
    "clock": False,
    "clock_frequency": 100.0,
    "wait_for_subscribers": 0.0,
    "qos_depth": 100,
    "tick": 0.002,
}


def bag_topics(path):
    """Return the topics of a bag: name -> (type name, list of offered QoS profiles).

    Raises
    ------
    BagError
        If a file has no summary (a killed recording: run ``gearbox rebuild``).
    """
    from mcap.exceptions import McapError
    from mcap.reader import make_reader

    topics = {}
    for fpath in bag.mcap_files(path):
        try:
            with open(fpath, "rb") as f:
                summary = make_reader(f).get_summary()
        except (McapError, OSError, ValueError, EOFError) as exc:
            raise BagError(f"cannot read {fpath}: {exc!r} (a killed recording? run "
                           f"'gearbox rebuild {path}' first)") from exc
        if summary is None:
            raise BagError(f"{fpath} has no summary (a killed recording?): run "
                           f"'gearbox rebuild {path}' first")
        for ch in summary.channels.values():
            schema = summary.schemas.get(ch.schema_id)
            if ch.message_encoding != "cdr":
                continue
            qos = yaml.safe_load(ch.metadata.get("offered_qos_profiles", "") or "[]") or []
            topics.setdefault(ch.topic, (schema.name if schema else "", qos))
    return topics


def _publisher_qos(profiles, depth):
    rel = {p.get("reliability") for p in profiles}
    dur = {p.get("durability") for p in profiles}
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=(ReliabilityPolicy.BEST_EFFORT if rel == {"best_effort"}
                     else ReliabilityPolicy.RELIABLE),
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if dur == {"transient_local"}
                    else DurabilityPolicy.VOLATILE))


def _parse_remaps(items):
    out = {}
    for item in items or ():
        if ":=" not in item:
            raise ConfigError(f"remap {item!r}: expected 'from:=to'")
        src, dst = item.split(":=", 1)
        if not src.startswith("/") or not dst:
            raise ConfigError(f"remap {item!r}: 'from' must be an absolute topic "
                              f"name and 'to' not empty")
        out[src] = dst
    return out


class ReplayNode(Node):
    """Publish a bag on its topics with the original timing (see the module docstring).

    Parameters
    ----------
    node_name : str
        Node name (``replay``).
    **kwargs
        Passed to :class:`rclpy.node.Node` (e.g. ``parameter_overrides``, ``context``).

    Attributes
    ----------
    done : rclpy.task.Future
        Completed with the number of messages published when the playback ends (never
        with ``loop``).
    published : dict of str to int
        Messages published per (output) topic.
    """

    def __init__(self, node_name="replay", **kwargs):
        super().__init__(node_name, **kwargs)
        self._declare()
        p = {name: self.get_parameter(name).value for name in DEFAULTS}
        if not p["bag"]:
            raise ConfigError("no bag given (parameter 'bag' or the BAG argument)")
        self._path = p["bag"]
        self._rate = p["rate"]
        self._loop = p["loop"]
        self._offset_ns = int(round(p["start_offset"] * 1e9))
        self._wait = p["wait_for_subscribers"]
        self._ack_timeout = 5.0
        selection = self._string_array("topics")
        remaps = _parse_remaps(self._string_array("remap"))
        topics = bag_topics(self._path)
        if selection:
            missing = sorted(set(selection) - set(topics))
            if missing:
                raise ConfigError(f"topics {missing} are not in the bag {self._path} "
                                  f"(it has {sorted(topics)})")
            topics = {t: v for t, v in topics.items() if t in selection}
        self._clock_pub = None
        if p["clock"]:
            from rosgraph_msgs.msg import Clock as ClockMsg
            topics.pop("/clock", None)  # replaced by the bag time published here
            self._clock_msg = ClockMsg
            self._clock_pub = self.create_publisher(ClockMsg, "/clock", 10)
        missing = []
        classes = {}
        for topic, (type_name, _) in topics.items():
            try:
                classes[topic] = ros_types.message_class(type_name)
            except GearboxError:
                missing.append(f"{type_name} (topic {topic})")
        if missing:
            raise ros_types.TypeNotFoundError(
                "message types not installed: " + ", ".join(missing)
                + "; install their packages or leave those topics out (parameter topics)")
        self._pubs = {}
        for topic, (type_name, profiles) in topics.items():
            out = remaps.get(topic, topic)
            self._pubs[topic] = self.create_publisher(
                classes[topic], out, _publisher_qos(profiles, p["qos_depth"]))
        self.published = {remaps.get(t, t): 0 for t in topics}
        self._out = {t: remaps.get(t, t) for t in topics}
        self._bag_start = self._first_time()
        self.done = Future()
        self._messages = None
        self._next = None
        self._wall0 = None
        self._waiting_since = time.monotonic()
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._timer = self.create_timer(p["tick"], self._tick, clock=steady)
        if self._clock_pub is not None:
            self.create_timer(1.0 / p["clock_frequency"], self._publish_clock, clock=steady)
        self.add_on_set_parameters_callback(
            lambda params: SetParametersResult(
                successful=False, reason="replay parameters are read-only: restart it"))
        self.get_logger().info(
            f"replaying {self._path} ({len(self._pubs)} topics) at rate {self._rate}"
            + (f" from +{p['start_offset']} s" if self._offset_ns else "")
            + (", looping" if self._loop else ""))

    # -- parameters ------------------------------------------------------------------------
    def _declare(self):
        def desc(text, lo=None, hi=None):
            d = ParameterDescriptor(description=text, read_only=True)
            if lo is not None:
                d.floating_point_range = [FloatingPointRange(from_value=lo, to_value=hi,
                                                             step=0.0)]
            return d

        d = {
            "bag": desc("bag folder or .mcap file"),
            "rate": desc("playback rate factor (2 = twice as fast)", 1e-3, 1e3),
            "loop": desc("start again at the end"),
            "start_offset": desc("s into the bag to start from", 0.0, 1e9),
            "clock": desc("publish /clock with the bag time"),
            "clock_frequency": desc("Hz of /clock", 1.0, 10000.0),
            "wait_for_subscribers": desc("s to wait for a subscriber on every topic before "
                                         "starting (0: start at once)", 0.0, 3600.0),
            "qos_depth": ParameterDescriptor(description="keep-last depth of the publishers",
                                             read_only=True),
            "tick": desc("s between looks at the clock (timing resolution)", 1e-4, 1.0),
        }
        for name, value in DEFAULTS.items():
            self.declare_parameter(name, value, d[name])
        self.declare_parameter("topics", Parameter.Type.STRING_ARRAY,
                               desc("topics to replay (unset: all)"))
        self.declare_parameter("remap", Parameter.Type.STRING_ARRAY,
                               desc("remappings 'from:=to' of bag topics"))

    def _string_array(self, name):
        try:
            return list(self.get_parameter(name).value or [])
        except ParameterUninitializedException:
            return []

    # -- playback --------------------------------------------------------------------------
    def _first_time(self):
        first = None
        for m in bag.read_messages(self._path, list(self._pubs)):
            first = m.log_time_ns
            break
        if first is None:
            raise BagError(f"the bag {self._path} holds no message on the selected "
                           f"topics")
        return first

    def _restart(self):
        start = self._bag_start + self._offset_ns
        self._messages = (m for m in bag.read_messages(self._path, list(self._pubs))
                          if m.log_time_ns >= start)
        self._next = next(self._messages, None)
        self._wall0 = time.monotonic()

    def _bag_time_ns(self, now=None):
        """Bag log time of the playback position, ns."""
        if self._wall0 is None:
            return self._bag_start + self._offset_ns
        now = time.monotonic() if now is None else now
        return self._bag_start + self._offset_ns + int((now - self._wall0) * self._rate * 1e9)

    def _tick(self):
        if self.done.done():
            return
        if self._messages is None:
            waited = time.monotonic() - self._waiting_since
            if self._wait > 0 and waited < self._wait and any(
                    p.get_subscription_count() == 0 for p in self._pubs.values()):
                return
            self._restart()
        now = time.monotonic()
        due_ns = self._bag_time_ns(now)
        while self._next is not None and self._next.log_time_ns <= due_ns:
            m = self._next
            self._pubs[m.topic].publish(m.data)
            self.published[self._out[m.topic]] += 1
            self._next = next(self._messages, None)
        if self._next is None:
            if self._loop:
                self._restart()
            else:
                self._timer.cancel()
                # a process that exits at once takes unacknowledged reliable samples with it
                unacked = [t for t, p in self._pubs.items()
                           if not p.wait_for_all_acked(Duration(seconds=self._ack_timeout))]
                total = sum(self.published.values())
                self.get_logger().info(
                    f"replay finished: {total} messages ({self.published})"
                    + (f"; not acknowledged within {self._ack_timeout:g} s on {unacked}"
                       if unacked else ""))
                self.done.set_result(total)

    def _publish_clock(self):
        if self._messages is None or self.done.done():
            return
        t = self._bag_time_ns()
        msg = self._clock_msg()
        msg.clock.sec, msg.clock.nanosec = t // 10**9, t % 10**9
        self._clock_pub.publish(msg)


def overrides(args):
    """Parameter overrides from the parsed options (only those given)."""
    out = []
    for name, value in (("bag", args.bag), ("rate", args.rate), ("loop", args.loop),
                        ("topics", args.topics), ("remap", args.remap),
                        ("start_offset", args.start_offset), ("clock", args.clock),
                        ("wait_for_subscribers", args.wait_for_subscribers)):
        if value is not None:
            if name == "bag":
                value = os.path.abspath(value)
            out.append(Parameter(name, value=value))
    return out


def play(args, ros_args=(), prog="replay"):
    """Run a ReplayNode until the bag has been played (or interrupted); return the status."""
    node = None
    status = 0
    try:
        init_with_signals(list(ros_args))
        node = ReplayNode(parameter_overrides=overrides(args))
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        executor.spin_until_future_complete(node.done)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (GearboxError, ParameterException) as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        status = 2
    except Exception as exc:
        if not stop_requested(exc):
            raise
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return status


def main(argv=None):
    """Entry point of ``replay``; returns the exit status."""
    args, ros_args = lifecycle.parse("replay", DESCRIPTION, argv, add_arguments)
    return play(args, ros_args)


if __name__ == "__main__":
    sys.exit(main())

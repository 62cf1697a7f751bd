"""The ``recorder`` executable: record topics into a rosbag2 MCAP bag, as ``ros2 bag record``.

:class:`RecorderNode` subscribes to every topic (or a list, or those matching a regex) with
serialized subscriptions (``raw=True``: the CDR bytes go to the file without a
deserialize/serialize round trip), with the QoS the publishers offer (reliable unless one
publisher is best effort; transient local when every publisher is, e.g.
``/gearbox/scenario``, so a late recorder still gets the scenario), and picks up topics that
appear later (``get_topic_names_and_types`` every ``discovery_period``).

Callbacks only put the bytes and the receive time on a bounded queue; one writer thread owns
the :class:`~gearbox_sim.bag.BagWriter` (zstd chunks, split by size or duration), so a slow
disk never stalls the executor. When the queue is full the message is dropped and counted:
drops are logged (throttled), reported on ``/diagnostics``, in the final summary and in
``custom_data`` of ``metadata.yaml`` - never silent. ``/gearbox/scenario`` messages are also
stored as MCAP metadata records ``scenario`` (every field but the config) and ``config``
(the configuration YAML).

Shutdown: SIGINT or SIGTERM close the bag with its summary and ``metadata.yaml``. After a
SIGKILL the chunks already written stay readable; what is lost is the open chunk (at most
``chunk_size`` bytes of data or ``flush_period`` seconds, whichever comes first) plus the
queue; ``gearbox rebuild BAG`` restores the summary and ``metadata.yaml``. A full disk: an
error naming the bag, the bag is finished in place with what was written, and the node stops
(the executable exits with status 1). An unwritable folder: a one-line error at start.
"""

import os
import queue
import re
import signal
import sys
import threading
import time
from collections import Counter

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.exceptions import ParameterException, ParameterUninitializedException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rclpy.task import Future

from gearbox_sim.ros import lifecycle

from gearbox_sim.interfaces import ros_types
from gearbox_sim.bag import BagWriter, qos_profile
from gearbox_sim.errors import BagError, ConfigError, GearboxError
from gearbox_sim.interfaces.messages import SCENARIO_TOPIC, TOPICS

DESCRIPTION = (
    "Recorder: records topics into a rosbag2 MCAP bag (metadata.yaml + .mcap), as "
    "'ros2 bag record -s mcap' does: all topics by default (or -p topics:=[...] / "
    "-p regex:=...), topics appearing later included, zstd chunks, split by size/duration."
)

EPILOG = """parameters (--ros-args -p name:=value, defaults in config/recorder.yaml):
  output            bag folder (default rosbag2_<date>-<time> in the working directory)
  topics            topics to record (default: all)      regex / exclude: name filters
  include_hidden    also hidden topics (a name part starting with '_')
  discovery_period  s between looks for new topics (0 = only at start)
  compression       zstd | lz4 | none     chunk_size: bytes per chunk
  split_size        bytes per .mcap file (0 = no split)   split_duration: s (0 = no split)
  flush_period      s: the longest a written message waits in the open chunk
  queue_size, queue_bytes   bound of the writer queue (messages, bytes)
  qos_depth         history depth of the subscriptions (0 = keep all: lossless)
  status_period     s between recorder statuses on /diagnostics (0 = none)
"""

#: the embedded defaults; config/recorder.yaml holds the same values
DEFAULTS = {
    "output": "",
    "regex": "",
    "exclude": "",
    "include_hidden": False,
    "discovery_period": 0.5,
    "compression": "zstd",
    "chunk_size": 1 << 20,
    "split_size": 0,
    "split_duration": 0.0,
    "flush_period": 1.0,
    "queue_size": 10000,
    "queue_bytes": 256 << 20,
    "qos_depth": 0,
    "status_period": 1.0,
}

_STOP = object()


def _qos_dicts(infos, depth):
    """Offered QoS of each publisher (rosbag2 metadata form) and the matching reader QoS."""
    offered = []
    reliable = transient = bool(infos)
    for info in infos:
        q = info.qos_profile
        rel = q.reliability == ReliabilityPolicy.RELIABLE
        tl = q.durability == DurabilityPolicy.TRANSIENT_LOCAL
        reliable &= rel
        transient &= tl
        hist = {HistoryPolicy.KEEP_LAST: "keep_last",
                HistoryPolicy.KEEP_ALL: "keep_all"}.get(q.history, "unknown")
        offered.append(qos_profile("reliable" if rel else "best_effort",
                                   "transient_local" if tl else "volatile",
                                   depth=q.depth, history=hist))
    qos = QoSProfile(
        history=HistoryPolicy.KEEP_LAST if depth else HistoryPolicy.KEEP_ALL, depth=depth or 1,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if transient
                    else DurabilityPolicy.VOLATILE))
    return offered, qos


def default_output(now=None):
    """Return the default bag folder name, as ``ros2 bag record`` names it."""
    return time.strftime("rosbag2_%Y_%m_%d-%H_%M_%S", time.localtime(now))


class RecorderNode(Node):
    """Record topics into a rosbag2 MCAP bag (see the module docstring).

    Parameters
    ----------
    node_name : str
        Node name (``recorder``).
    **kwargs
        Passed to :class:`rclpy.node.Node` (e.g. ``parameter_overrides``, ``context``).

    Attributes
    ----------
    path : str
        The bag folder.
    done : rclpy.task.Future
        Completed (with the error text) when the writer stopped on an error.
    """

    def __init__(self, node_name="recorder", **kwargs):
        super().__init__(node_name, **kwargs)
        self._declare()
        p = {name: self.get_parameter(name).value for name in DEFAULTS}
        try:
            topics = self.get_parameter("topics").value
        except ParameterUninitializedException:
            topics = None
        self._topics_wanted = set(topics) if topics else None
        try:
            self._regex = re.compile(p["regex"]) if p["regex"] else None
            self._exclude = re.compile(p["exclude"]) if p["exclude"] else None
        except re.error as exc:
            raise ConfigError(f"bad regex/exclude parameter: {exc}") from exc
        self._include_hidden = p["include_hidden"]
        self._depth = p["qos_depth"]
        self._flush_period = p["flush_period"]
        self._queue_bytes_max = p["queue_bytes"]
        self.path = os.path.abspath(p["output"] or default_output())
        self._writer = BagWriter(
            self.path, compression=p["compression"], chunk_size=p["chunk_size"],
            split_size=p["split_size"] or None,
            split_duration=p["split_duration"] or None,
            custom_data={"recorder": "gearbox recorder"})
        self._queue = queue.Queue(maxsize=p["queue_size"])
        self._queued_bytes = 0
        self._lock = threading.Lock()
        self.received = Counter()
        self.written = Counter()
        self.dropped = Counter()
        self.lost = Counter()        # queued but not written because of a write error
        self.bytes_written = 0
        self._error = None
        self._closed = False
        self._subs = {}
        self._skipped = set()
        self._t0 = time.monotonic()
        self.done = Future()
        self._sub_group = MutuallyExclusiveCallbackGroup()
        self._timer_group = MutuallyExclusiveCallbackGroup()
        self._thread = threading.Thread(target=self._write_loop, name="bag-writer",
                                        daemon=True)
        self._thread.start()
        self._status_pub = None
        if p["status_period"] > 0:
            self._status_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
            self.create_timer(p["status_period"], self._publish_status,
                              callback_group=self._timer_group)
        self._discover()
        if p["discovery_period"] > 0:
            self.create_timer(p["discovery_period"], self._discover,
                              callback_group=self._timer_group)
        self.create_timer(0.2, self._watch, callback_group=self._timer_group)
        self.add_on_set_parameters_callback(self._on_set)
        self.get_logger().info(f"recording into {self.path}")

    # -- parameters --------------------------------------------------------------------
    def _declare(self):
        def desc(text, **kw):
            return ParameterDescriptor(description=text, read_only=True, **kw)

        def irange(lo, hi):
            return [IntegerRange(from_value=lo, to_value=hi, step=1)]

        def frange(lo, hi):
            return [FloatingPointRange(from_value=lo, to_value=hi, step=0.0)]

        d = {
            "output": desc("bag folder; empty: rosbag2_<date>-<time> in the working "
                           "directory"),
            "regex": desc("record only topics matching this regex (empty: all)"),
            "exclude": desc("do not record topics matching this regex"),
            "include_hidden": desc("also record hidden topics"),
            "discovery_period": desc("s between looks for new topics (0: only at start)",
                                     floating_point_range=frange(0.0, 60.0)),
            "compression": desc("MCAP chunk compression: zstd, lz4 or none"),
            "chunk_size": desc("uncompressed bytes per MCAP chunk",
                               integer_range=irange(1024, 1 << 30)),
            "split_size": desc("bytes per .mcap file before a split (0: no split)",
                               integer_range=irange(0, 1 << 62)),
            "split_duration": desc("s per .mcap file before a split (0: no split)",
                                   floating_point_range=frange(0.0, 1e9)),
            "flush_period": desc("s: the longest a message waits in the open chunk",
                                 floating_point_range=frange(0.01, 3600.0)),
            "queue_size": desc("messages the writer queue holds before dropping",
                               integer_range=irange(1, 10**7)),
            "queue_bytes": desc("bytes the writer queue holds before dropping",
                                integer_range=irange(1024, 1 << 40)),
            "qos_depth": desc("history depth of the subscriptions (0: keep all, so a "
                              "reliable publisher is never overrun)",
                              integer_range=irange(0, 100000)),
            "status_period": desc("s between statuses on /diagnostics (0: none)",
                                  floating_point_range=frange(0.0, 3600.0)),
        }
        for name, value in DEFAULTS.items():
            self.declare_parameter(name, value, d[name])
        self.declare_parameter("topics", Parameter.Type.STRING_ARRAY,
                               desc("topics to record (unset or empty: all)"))
        comp = self.get_parameter("compression").value
        if comp not in ("zstd", "lz4", "none"):
            raise ConfigError(f"compression {comp!r}: expected zstd, lz4 or "
                              f"none")

    def _on_set(self, params):
        return SetParametersResult(
            successful=False,
            reason="recorder parameters are read-only: restart the recorder to change "
                   "them")

    # -- discovery ---------------------------------------------------------------------
    def _wanted(self, name):
        if self._topics_wanted is not None:
            return name in self._topics_wanted
        if not self._include_hidden and any(part.startswith("_")
                                            for part in name.split("/")):
            return False
        if self._regex is not None and not self._regex.search(name):
            return False
        if self._exclude is not None and self._exclude.search(name):
            return False
        return True

    def _discover(self):
        if self._closed:
            return
        for name, types in self.get_topic_names_and_types():
            if name in self._subs or name in self._skipped or not self._wanted(name):
                continue
            if len(types) != 1:
                self._skip(name, f"it has {len(types)} types {types}")
                continue
            infos = self.get_publishers_info_by_topic(name)
            if not infos:
                continue  # only subscribers so far: nothing to record, look again later
            try:
                cls = ros_types.message_class(types[0])
                type_name = ros_types.normalize(types[0])
                ros_types.message_definition(type_name)
            except GearboxError as exc:
                self._skip(name, str(exc))
                continue
            offered, qos = _qos_dicts(infos, self._depth)
            self._queue.put(("topic", name, type_name, offered))  # never dropped
            self._subs[name] = self.create_subscription(
                cls, name, self._callback(name), qos, raw=True,
                callback_group=self._sub_group)
            self.get_logger().info(
                f"recording {name} [{type_name}] "
                f"({qos.reliability.name.lower()}, {qos.durability.name.lower()})")

    def _skip(self, name, why):
        self._skipped.add(name)
        self.get_logger().error(f"not recording {name}: {why}")

    # -- callbacks and queue -----------------------------------------------------------
    def _callback(self, topic):
        clock = self.get_clock()

        def cb(data):
            self.received[topic] += 1
            self._put(("msg", topic, data, clock.now().nanoseconds), len(data))
        return cb

    def _put(self, item, size):
        with self._lock:
            if self._queued_bytes + size <= self._queue_bytes_max:
                try:
                    self._queue.put_nowait(item)
                    self._queued_bytes += size
                    return True
                except queue.Full:
                    pass
        self.dropped[item[1]] += 1
        self._log_drops()
        return False

    def _log_drops(self):
        total = sum(self.dropped.values())
        self.get_logger().warning(
            f"writer queue full: {total} messages dropped so far "
            f"({dict(self.dropped)}); the disk is slower than the data: raise "
            f"queue_size/queue_bytes or record fewer topics",
            throttle_duration_sec=1.0)

    # -- writer thread -----------------------------------------------------------------
    def _write_loop(self):
        last_flush = time.monotonic()
        while True:
            try:
                item = self._queue.get(timeout=self._flush_period)
            except queue.Empty:
                item = None
            if item is _STOP:
                break
            if item is not None:
                if item[0] == "msg":
                    with self._lock:
                        self._queued_bytes -= len(item[2])
                if self._error is None:
                    try:
                        self._handle(item)
                    except BagError as exc:
                        self._error = exc
                    except Exception as exc:  # never let the writer thread die silently
                        self._error = BagError(f"bag writer failed on {item[1]}: {exc!r}")
                if self._error is not None and item[0] == "msg":
                    self.lost[item[1]] += 1
            now = time.monotonic()
            if self._error is None and now - last_flush >= self._flush_period:
                try:
                    self._writer.flush()
                except BagError as exc:
                    self._error = exc
                last_flush = now
        try:
            self._writer.close()
        except BagError as exc:
            self._error = self._error or exc

    def _handle(self, item):
        kind = item[0]
        if kind == "msg":
            _, topic, data, t_ns = item
            self._writer.write(topic, data, t_ns)
            self.written[topic] += 1
            self.bytes_written += len(data)
            if topic == SCENARIO_TOPIC:
                self._scenario_metadata(data)
        elif kind == "topic":
            _, name, type_name, offered = item
            self._writer.add_topic(name, type_name, offered)

    def _scenario_metadata(self, data):
        type_name = self._writer.topics[SCENARIO_TOPIC][0]
        if type_name != TOPICS[SCENARIO_TOPIC]:
            return  # another type on that name: recorded, but it is no ground truth
        try:
            msg = deserialize_message(data, ros_types.message_class(type_name))
        except Exception:  # a malformed payload: nothing to store
            return
        fields = {}
        for name in msg.get_fields_and_field_types():
            if name in ("header", "config_yaml"):
                continue
            value = getattr(msg, name)
            fields[name] = ",".join(map(str, value)) if name == "changes" else str(value)
        fields["stamp_ns"] = str(msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec)
        self._writer.add_metadata("scenario", fields)
        if getattr(msg, "config_yaml", ""):
            self._writer.add_metadata("config", {"revision": str(msg.revision),
                                                 "yaml": msg.config_yaml})
        self._writer.custom_data["scenario"] = str(msg.name)
        self._writer.custom_data["scenario_revision"] = str(msg.revision)

    # -- status ------------------------------------------------------------------------
    def _watch(self):
        if self._error is not None and not self.done.done():
            self.get_logger().error(f"{self._error}")
            self.close()
            self.done.set_result(str(self._error))

    def _publish_status(self):
        if self._status_pub is None or self._closed:
            return
        st = DiagnosticStatus(name=f"{self.get_name()}: bag",
                              hardware_id=self.path)
        dropped = sum(self.dropped.values())
        if self._error is not None:
            st.level, st.message = DiagnosticStatus.ERROR, str(self._error)
        elif dropped:
            st.level, st.message = DiagnosticStatus.WARN, f"{dropped} messages dropped"
        else:
            st.level, st.message = DiagnosticStatus.OK, "recording"
        values = {"path": self.path, "topics": len(self._subs),
                  "messages_received": sum(self.received.values()),
                  "messages_written": sum(self.written.values()),
                  "bytes_written": self.bytes_written,
                  "queue_messages": self._queue.qsize(),
                  "queue_bytes": self._queued_bytes, "dropped": dropped}
        st.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        arr = DiagnosticArray(status=[st])
        arr.header.stamp = self.get_clock().now().to_msg()
        self._status_pub.publish(arr)

    # -- closing -----------------------------------------------------------------------
    def close(self):
        """Stop recording: drain the queue, finish the bag, log the summary; idempotent.

        Returns
        -------
        list of str
            The summary lines (also logged).
        """
        if self._closed:
            return self.summary()
        self._closed = True
        for sub in self._subs.values():
            self.destroy_subscription(sub)
        # no callback runs any more: the drop count is final; the queue orders this write
        # before the writer thread's close
        self._writer.custom_data["dropped_messages"] = str(sum(self.dropped.values()))
        self._queue.put(_STOP)
        self._thread.join()
        lines = self.summary()
        for line in lines:
            self.get_logger().info(line)
        return lines

    def summary(self):
        """Return the recording summary: path, per-topic counts, drops, errors."""
        elapsed = time.monotonic() - self._t0
        n = sum(self.written.values())
        lines = [f"bag {self.path}: {n} messages, {self.bytes_written / 1e6:.1f} MB in "
                 f"{elapsed:.1f} s on {len(self.written)} topics"]
        for topic in sorted(self.received):
            extra = ""
            if self.dropped[topic]:
                extra += f", {self.dropped[topic]} DROPPED (queue full)"
            if self.lost[topic]:
                extra += f", {self.lost[topic]} not written (write error)"
            lines.append(f"  {topic}: {self.written[topic]} written of "
                         f"{self.received[topic]} received{extra}")
        if self._error is not None:
            lines.append(f"  stopped by an error: {self._error}")
        return lines

    @property
    def error(self):
        """The write error that stopped the recording, or None."""
        return self._error

    def destroy_node(self):
        """Close the bag, then destroy the node."""
        self.close()
        return super().destroy_node()


_STOP_REQUESTED = threading.Event()


def _interrupt(signum, frame):
    _STOP_REQUESTED.set()
    raise KeyboardInterrupt(signal.Signals(signum).name)


def stop_requested(exc):
    """Return True if ``exc`` is how a SIGINT / SIGTERM surfaced.

    The KeyboardInterrupt of :func:`_interrupt` is raised wherever the main thread is; inside
    an rclpy (pybind11) call it comes out as a ``RuntimeError`` instead.
    """
    return isinstance(exc, KeyboardInterrupt) or _STOP_REQUESTED.is_set()


def init_with_signals(ros_args):
    """``rclpy.init`` with SIGINT and SIGTERM raising KeyboardInterrupt in the main thread.

    rclpy's own handlers shut the context down before the node can close its bag (its last
    log lines and statuses would fail); ours leave the context up until ``try_shutdown``.
    The executor must wake up regularly (a timer) for the signal to be seen promptly.
    """
    from rclpy.signals import SignalHandlerOptions

    try:
        rclpy.init(args=ros_args, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as exc:  # bad --ros-args (missing params file, syntax)
        raise ConfigError(str(exc).splitlines()[0]) from None
    signal.signal(signal.SIGINT, _interrupt)
    signal.signal(signal.SIGTERM, _interrupt)


def ignore_signals_while_closing():
    """Ignore further SIGINT / SIGTERM so a second Ctrl-C cannot cut the bag's closing.

    (SIGKILL still stops the process; ``gearbox rebuild`` then restores the bag.)
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


def main(argv=None):
    """Entry point of ``recorder``; returns the exit status."""
    _, ros_args = lifecycle.parse("recorder", DESCRIPTION, argv, epilog=EPILOG)
    node = None
    status = 0
    try:
        init_with_signals(ros_args)
        node = RecorderNode()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        executor.spin_until_future_complete(node.done)
        status = 1 if node.done.done() else 0
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (GearboxError, ParameterException) as exc:
        print(f"recorder: error: {exc}", file=sys.stderr)
        status = 2
    except Exception as exc:
        if not stop_requested(exc):
            raise
    finally:
        ignore_signals_while_closing()
        if node is not None:
            node.destroy_node()
            if node.error is not None:
                status = 1
        rclpy.try_shutdown()
    return status


if __name__ == "__main__":
    sys.exit(main())

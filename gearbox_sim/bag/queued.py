"""A bag written on its own thread from a bounded queue: callers never wait for the disk.

:class:`QueuedWriter` takes messages from any thread (:meth:`~QueuedWriter.put` only queues the
bytes and the receive time) and one writer thread owns the :class:`~gearbox_sim.bag.BagWriter`.
The queue is bounded in messages and in bytes; a message that does not fit is dropped and
counted, never silently. A write error stops the writing: the bag is finished in place with
what was written, and what was still queued is counted as lost.

``/gearbox/scenario`` messages of the project's ``Scenario`` type are also stored as MCAP
metadata records ``scenario`` (every field but the configuration) and ``config`` (the
configuration YAML), and their name and revision in ``custom_data``.
"""

import queue
import threading
import time
from collections import Counter

from gearbox_sim.errors import BagError
from gearbox_sim.interfaces import ros_types
from gearbox_sim.interfaces.messages import SCENARIO_TOPIC, TOPICS

_STOP = object()


class QueuedWriter:
    """Write a bag on a thread of its own, fed through a bounded queue.

    Parameters
    ----------
    writer : BagWriter
        The open bag; from now on used by the writer thread only.
    max_messages : int
        Messages the queue holds before dropping.
    max_bytes : int
        Bytes of message data the queue holds before dropping.
    flush_period : float
        The longest a written message waits in the open chunk, s.

    Attributes
    ----------
    writer : BagWriter
    written, dropped, lost : collections.Counter
        Messages per topic written; dropped because the queue was full; queued but not
        written because of a write error.
    bytes_written : int
        Bytes of message data written.
    """

    def __init__(self, writer, max_messages, max_bytes, flush_period):
        self.writer = writer
        self._flush_period = flush_period
        self._max_bytes = max_bytes
        self._queue = queue.Queue(maxsize=max_messages)
        self._queued_bytes = 0
        self._lock = threading.Lock()
        self.written = Counter()
        self.dropped = Counter()
        self.lost = Counter()
        self.bytes_written = 0
        self._error = None
        self._closed = False
        self._thread = threading.Thread(target=self._write_loop, name="bag-writer",
                                        daemon=True)
        self._thread.start()

    @property
    def error(self):
        """The write error that stopped the writing (a BagError), or None."""
        return self._error

    @property
    def queued_messages(self):
        """Messages waiting in the queue."""
        return self._queue.qsize()

    @property
    def queued_bytes(self):
        """Bytes of message data waiting in the queue."""
        return self._queued_bytes

    def add_topic(self, name, type_name, offered_qos):
        """Queue a new topic (never dropped: waits for room), before its first message."""
        self._queue.put(("topic", name, type_name, offered_qos))

    def put(self, topic, data, log_time_ns):
        """Queue one serialized message; return False if it was dropped (queue full)."""
        with self._lock:
            if self._queued_bytes + len(data) <= self._max_bytes:
                try:
                    self._queue.put_nowait(("msg", topic, data, log_time_ns))
                    self._queued_bytes += len(data)
                    return True
                except queue.Full:
                    pass
        self.dropped[topic] += 1
        return False

    def close(self):
        """Write what is queued, then finish the bag; idempotent.

        Call once no :meth:`put` can come any more: the drop count is then final and goes
        into ``custom_data`` (``dropped_messages``).
        """
        if self._closed:
            return
        self._closed = True
        # the queue orders this write before the writer thread's close
        self.writer.custom_data["dropped_messages"] = str(sum(self.dropped.values()))
        self._queue.put(_STOP)
        self._thread.join()

    def summary(self, received, elapsed):
        """Return the summary lines: per-topic counts, drops, losses and the error.

        Parameters
        ----------
        received : collections.Counter
            Messages per topic handed to :meth:`put`.
        elapsed : float
            Seconds of recording.
        """
        n = sum(self.written.values())
        lines = [f"bag {self.writer.path}: {n} messages, {self.bytes_written / 1e6:.1f} MB in "
                 f"{elapsed:.1f} s on {len(self.written)} topics"]
        for topic in sorted(received):
            extra = ""
            if self.dropped[topic]:
                extra += f", {self.dropped[topic]} DROPPED (queue full)"
            if self.lost[topic]:
                extra += f", {self.lost[topic]} not written (write error)"
            lines.append(f"  {topic}: {self.written[topic]} written of "
                         f"{received[topic]} received{extra}")
        if self._error is not None:
            lines.append(f"  stopped by an error: {self._error}")
        return lines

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
                    self.writer.flush()
                except BagError as exc:
                    self._error = exc
                last_flush = now
        try:
            self.writer.close()
        except BagError as exc:
            self._error = self._error or exc

    def _handle(self, item):
        kind = item[0]
        if kind == "msg":
            _, topic, data, t_ns = item
            self.writer.write(topic, data, t_ns)
            self.written[topic] += 1
            self.bytes_written += len(data)
            if topic == SCENARIO_TOPIC:
                self._scenario_metadata(data)
        elif kind == "topic":
            _, name, type_name, offered = item
            self.writer.add_topic(name, type_name, offered)

    def _scenario_metadata(self, data):
        from rclpy.serialization import deserialize_message

        type_name = self.writer.topics[SCENARIO_TOPIC][0]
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
        self.writer.add_metadata("scenario", fields)
        if getattr(msg, "config_yaml", ""):
            self.writer.add_metadata("config", {"revision": str(msg.revision),
                                                "yaml": msg.config_yaml})
        self.writer.custom_data["scenario"] = str(msg.name)
        self.writer.custom_data["scenario_revision"] = str(msg.revision)

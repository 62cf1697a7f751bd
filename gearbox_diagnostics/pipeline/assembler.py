"""Reassembly of the diagnostics' input chunks from their messages (pure Python, no rclpy).

The three sensor topics arrive as separate messages; :class:`ChunkAssembler` puts the parts of
each chunk back together and releases complete chunks in sample order, holding a bounded
number of them while an earlier one is missing, and recognises duplicates, late parts and a
restart of the source.
"""

from collections import deque

from gearbox_sim.interfaces.messages import MessageError


class ChunkAssembler:
    """Reassemble the messages of each chunk and release complete chunks in sample order.

    Pure Python (no rclpy). A chunk is the set of parts (e.g. ``"accel"``, ``"encoder"``,
    ``"tach"``) sharing a first sample index. Complete chunks are released in index order; one
    that arrives ahead of a missing earlier chunk waits for at most ``reorder_chunks`` complete
    chunks or ``reorder_timeout`` s (then the hole is given up, and the averager sees a gap).
    A part for a chunk already released is a duplicate or late: :meth:`add` raises
    :class:`~gearbox_sim.interfaces.messages.MessageError`.

    Restart of the source: a part at sample 0 after later samples, from another run (its
    ``run_id``, the stamp of sample 0, differs) starts a new run: everything pending is
    dropped. The same part with the same ``run_id`` is a duplicate. As a fallback (a source
    whose run stamp does not change), ``3 x parts`` consecutive late parts with no progress
    also count as a restart.

    Parameters
    ----------
    parts : iterable of str
        Part names a chunk needs.
    reorder_chunks : int
        Complete chunks held back at most while waiting for a missing one.
    reorder_timeout : float
        s a complete chunk waits at most for a missing earlier one.
    max_pending : int
        Incomplete chunks kept at most (the oldest is dropped beyond).

    Attributes
    ----------
    counters : dict of str to int
        ``duplicates``, ``late``, ``reordered`` (completed after a later chunk, still in time),
        ``incomplete`` (dropped with parts missing), ``mismatched`` (parts disagreeing on
        sample count or rate), ``restarts``.
    next_index : int or None
        First sample index of the next chunk expected.
    """

    def __init__(self, parts, reorder_chunks=4, reorder_timeout=0.25, max_pending=64):
        self.parts = frozenset(parts)
        self.reorder_chunks = int(reorder_chunks)
        self.reorder_timeout = float(reorder_timeout)
        self.max_pending = int(max_pending)
        self.counters = dict.fromkeys(("duplicates", "late", "reordered", "incomplete",
                                       "mismatched", "restarts"), 0)
        self.next_index = None
        self.run_id = None
        self._pending = {}   # first -> {"first", "count", "rate", "parts": {}}
        self._ready = {}     # first -> (entry, completion time)
        self._released = deque(maxlen=256)
        self._late_streak = 0

    @property
    def incomplete_held(self):
        """Incomplete chunks held, waiting for their other parts (at most ``max_pending``)."""
        return len(self._pending)

    def add(self, part, first, count, rate, payload, now, run_id=None):
        """Add one part; return what can now be processed, in order.

        Parameters
        ----------
        part : str
            Part name.
        first : int
            First sample index of the chunk.
        count : int
            Samples in the chunk.
        rate : float
            Sample rate, Hz.
        payload : object
            Whatever the caller needs back for this part.
        now : float
            Arrival time, s (monotonic).
        run_id : int, optional
            Identity of the run (e.g. the stamp of its sample 0, ns).

        Returns
        -------
        list of dict
            Released chunks ``{"first", "count", "rate", "parts": {part: payload}}``, in
            order, preceded by ``{"restart": True}`` when this part started a new run.

        Raises
        ------
        MessageError
            Duplicate or late part, or parts of one chunk that disagree (that chunk is
            dropped).
        """
        first, count = int(first), int(count)
        out = []
        behind = self.next_index is not None and first < self.next_index
        new_run = behind and ((first == 0 and run_id != self.run_id)
                              or self._late_streak >= 3 * len(self.parts))
        if new_run:
            self.restart()
            out.append({"restart": True})
            behind = False
        if self.run_id is None or new_run:
            self.run_id = run_id
        if behind:
            self._late_streak += 1
            if first in self._released or first == 0:
                self.counters["duplicates"] += 1
                raise MessageError(f"{part}: chunk at sample {first} already processed "
                                   f"(duplicate)")
            self.counters["late"] += 1
            raise MessageError(f"{part}: chunk at sample {first} arrived after sample "
                               f"{self.next_index} was processed (out of order, too late)")
        if first in self._ready:
            self.counters["duplicates"] += 1
            raise MessageError(f"{part}: duplicate of a part of the chunk at sample {first}")
        entry = self._pending.get(first)
        if entry is None:
            entry = self._pending[first] = {"first": first, "count": count, "rate": rate,
                                            "parts": {}}
        elif entry["count"] != count or entry["rate"] != rate:
            del self._pending[first]
            self.counters["mismatched"] += 1
            raise MessageError(
                f"{part}: the chunk at sample {first} has {count} samples at {rate} Hz, "
                f"its other messages {entry['count']} at {entry['rate']} Hz (chunk dropped)")
        if part in entry["parts"]:
            self.counters["duplicates"] += 1
            raise MessageError(f"{part}: duplicate message for the chunk at sample {first}")
        entry["parts"][part] = payload
        if self.parts <= set(entry["parts"]):
            del self._pending[first]
            if any(k > first for k in self._ready):
                self.counters["reordered"] += 1   # completed after a later chunk
            self._ready[first] = (entry, now)
        while len(self._pending) > self.max_pending:
            del self._pending[min(self._pending)]
            self.counters["incomplete"] += 1
        return out + self._release(now)

    def poll(self, now):
        """Release the chunks whose wait for a missing earlier chunk is over."""
        return self._release(now)

    def flush(self):
        """End of the stream: release every complete chunk held, in order, without waiting.

        The incomplete chunks still pending are dropped and counted as ``incomplete``.

        Returns
        -------
        list of dict
            Released chunks, as :meth:`add` returns them.
        """
        out = self._release(None, wait=False)
        self.counters["incomplete"] += len(self._pending)
        self._pending.clear()
        return out

    def restart(self):
        """Forget everything pending (the source restarted at sample 0)."""
        self.counters["incomplete"] += len(self._pending) + len(self._ready)
        self.counters["restarts"] += 1
        self._pending.clear()
        self._ready.clear()
        self._released.clear()
        self.next_index = None
        self._late_streak = 0

    def _release(self, now, wait=True):
        out = []
        while self._ready:
            first = min(self._ready)
            entry, t_done = self._ready[first]
            if wait and self.next_index is not None and first != self.next_index:
                # a hole before this chunk: give the missing one a little time
                if (len(self._ready) <= self.reorder_chunks
                        and now - t_done < self.reorder_timeout):
                    break
            del self._ready[first]
            stale = [k for k in self._pending if k < first]
            for k in stale:
                del self._pending[k]
            self.counters["incomplete"] += len(stale)
            self.next_index = first + entry["count"]
            self._released.append(first)
            self._late_streak = 0
            out.append(entry)
        return out

"""Health of the diagnostics' input streams: arrivals, rejected messages, problems, latency.

:class:`InputLog` is the bookkeeping behind the node's "input streams" status: when each input
topic last had a message (the stale rules 1-3,
:func:`~gearbox_diagnostics.condition.staleness.input_stale_reason`), the messages rejected per
topic, the recent problems (a WARN while any is less than :data:`PROBLEM_WINDOW` s old) with
throttled warnings (:class:`Throttle`), and the latency from the message that completed a chunk
to its results. Times are monotonic wall-clock seconds given by the caller. Pure Python.
"""

from collections import deque

import numpy as np

from gearbox_diagnostics.condition.staleness import input_stale_reason
from gearbox_diagnostics.condition.thresholds import OK, WARN

#: s a problem keeps the input status at WARN
PROBLEM_WINDOW = 10.0


class Throttle:
    """At most one message per kind every ``period`` s; counts what it suppresses.

    Parameters
    ----------
    period : float
        s between two messages of the same kind.
    """

    def __init__(self, period):
        self.period = float(period)
        self._last = {}
        self._suppressed = {}

    def __call__(self, kind, now):
        """Return None to stay silent, else the number of messages suppressed before.

        Parameters
        ----------
        kind : str
            Kind of message.
        now : float
            Time, s.

        Returns
        -------
        int or None
            None within ``period`` s of the last message of that kind, else how many were
            suppressed since it.
        """
        last = self._last.get(kind)
        if last is not None and now - last < self.period:
            self._suppressed[kind] = self._suppressed.get(kind, 0) + 1
            return None
        self._last[kind] = now
        return self._suppressed.pop(kind, 0)


class InputLog:
    """Arrivals, rejections, problems and result latencies of the input streams.

    Parameters
    ----------
    topics : dict of str to str
        Input part (``"accel"``, ``"encoder"``, ``"tach"``) to topic name.
    parts : iterable of str
        The parts the analysis needs.
    throttle_period : float
        s between two warnings of the same kind (:class:`Throttle`).
    started : float
        Start time, s (the silence of a topic that never had a message counts from it).

    Attributes
    ----------
    rejected : dict of str to int
        Messages rejected per topic.
    problems : deque of (float, str)
        The latest 20 problems with their times.
    latencies : deque of float
        The latest 100 result latencies, s.
    throttle : Throttle
        The warning throttle (its ``period`` may be changed).
    """

    def __init__(self, topics, parts, throttle_period, started):
        self.topics = dict(topics)
        self.parts = frozenset(parts)
        self.throttle = Throttle(throttle_period)
        self.started = float(started)
        self.rejected = {t: 0 for t in self.topics.values()}
        self.problems = deque(maxlen=20)
        self.latencies = deque(maxlen=100)
        self._arrival = {}

    def arrived(self, part, now):
        """Record a message of one part at time ``now``."""
        self._arrival[part] = now

    def silence(self, now):
        """Return s since the last message of each needed part (since the start if none)."""
        return {k: now - self._arrival.get(k, self.started) for k in self.parts}

    def stale_reason(self, now, timeout):
        """Return why the inputs make every gear STALE (stale rules 1-3), or None.

        Parameters
        ----------
        now : float
            Time, s.
        timeout : float
            ``input_timeout``, s of silence.

        Returns
        -------
        str or None
            See :func:`~gearbox_diagnostics.condition.staleness.input_stale_reason`.
        """
        return input_stale_reason(self.silence(now), self.topics, timeout, bool(self._arrival))

    def note(self, text, now):
        """Record a problem that is reported otherwise (no warning to throttle)."""
        self.problems.append((now, text))

    def problem(self, kind, text, now, topic=None):
        """Record a problem; tell whether to warn.

        Parameters
        ----------
        kind : str
            Kind of problem, for the throttle (e.g. ``"gap"``, ``"accel-bad"``).
        text : str
            One line.
        now : float
            Time, s.
        topic : str, optional
            Topic whose message was rejected (counted in :attr:`rejected`).

        Returns
        -------
        str or None
            The warning to log (with how many similar ones were suppressed), None to stay
            silent.
        """
        if topic is not None:
            self.rejected[topic] = self.rejected.get(topic, 0) + 1
        self.problems.append((now, text))
        suppressed = self.throttle(kind, now)
        if suppressed is None:
            return None
        return text + (f" ({suppressed} similar since the last warning)" if suppressed else "")

    def status(self, now, chunks, assembler_counters, shaft_counters):
        """Level, message and key-values of the input-streams status.

        Parameters
        ----------
        now : float
            Time, s.
        chunks : int
            Chunks processed.
        assembler_counters : dict of str to int
            :attr:`~gearbox_diagnostics.pipeline.assembler.ChunkAssembler.counters`.
        shaft_counters : dict of str to dict
            :attr:`~gearbox_diagnostics.pipeline.analysis.Analyzer.counters`.

        Returns
        -------
        level : int
            WARN while a problem is less than :data:`PROBLEM_WINDOW` s old, else OK.
        message : str
            The number of recent problems and the latest, or the chunks processed.
        values : list of (str, object)
            The latest five problems (newest first), rejected messages per topic, chunk
            counters, result latency percentiles (ms), stream counters per shaft.
        """
        recent = [text for t, text in self.problems if now - t < PROBLEM_WINDOW]
        level = WARN if recent else OK
        window = f"in the last {PROBLEM_WINDOW:g} s"
        message = (f"{len(recent)} problem(s) {window}, latest: {recent[-1]}" if recent
                   else f"{chunks} chunks processed, no problem {window}")
        kv = [(f"problem {i + 1}", text) for i, text in enumerate(reversed(recent[-5:]))]
        kv += [(f"rejected {t}", n) for t, n in self.rejected.items()]
        kv += [(f"chunks {k}", v) for k, v in assembler_counters.items()]
        kv.append(("chunks processed", chunks))
        if self.latencies:
            q = np.percentile(np.asarray(self.latencies), [50, 90, 100]) * 1e3
            kv += [("result latency p50 ms", f"{q[0]:.1f}"),
                   ("result latency p90 ms", f"{q[1]:.1f}"),
                   ("result latency max ms", f"{q[2]:.1f}"),
                   ("result latency window", len(self.latencies))]
        for s, c in shaft_counters.items():
            kv += [(f"{s}.gaps", c["gaps"]), (f"{s}.missing_samples", c["missing_samples"]),
                   (f"{s}.restarts", c["restarts"]), (f"{s}.rejected", c["rejected"]),
                   (f"{s}.revolutions", c["revolutions"])]
            kv += [(f"{s}.dropped_{k}", v) for k, v in c["dropped"].items()]
        return level, message, kv

"""Topics of the ROS graph for recording and replay: which ones, with which QoS, under which name.

* :class:`TopicSelection`: the recorder's rules (a list, or a regex and an exclusion regex;
  hidden topics left out unless asked for), as ``ros2 bag record`` has them.
* :func:`subscription_qos`: the QoS a recorder subscribes with, matched to what the publishers
  offer, and those offers in rosbag2's metadata form.
* :func:`publisher_qos`: the QoS a replay publishes with, from the offers recorded in a bag.
* :func:`parse_remaps`: ``from:=to`` topic remappings of a replay.
"""

import re

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from gearbox_sim.bag import qos_profile
from gearbox_sim.errors import ConfigError


class TopicSelection:
    """Which topics of the graph to record.

    Parameters
    ----------
    topics : iterable of str or None
        Exactly these topics (the other rules then do not apply); None or empty: all.
    regex : str
        Only names matching this regular expression (empty: all).
    exclude : str
        Not the names matching this one (empty: none excluded).
    include_hidden : bool
        Also hidden topics (a name part starting with ``_``).

    Raises
    ------
    ConfigError
        If a regular expression does not compile.
    """

    def __init__(self, topics=None, regex="", exclude="", include_hidden=False):
        self._topics = set(topics) if topics else None
        try:
            self._regex = re.compile(regex) if regex else None
            self._exclude = re.compile(exclude) if exclude else None
        except re.error as exc:
            raise ConfigError(f"bad regex/exclude parameter: {exc}") from exc
        self._include_hidden = include_hidden

    def wants(self, name):
        """Return True if topic ``name`` is to be recorded."""
        if self._topics is not None:
            return name in self._topics
        if not self._include_hidden and any(part.startswith("_") for part in name.split("/")):
            return False
        if self._regex is not None and not self._regex.search(name):
            return False
        if self._exclude is not None and self._exclude.search(name):
            return False
        return True


def subscription_qos(infos, depth):
    """Return the offered QoS of each publisher (rosbag2 metadata form) and the reader QoS.

    The reader is reliable unless one publisher is best effort (a reliable reader would not
    match it), transient local only if every publisher is (a late reader still gets their
    history), and keeps ``depth`` messages (0: all, so a reliable publisher is never overrun).

    Parameters
    ----------
    infos : list
        ``TopicEndpointInfo``-like objects (``qos_profile``) of the topic's publishers.
    depth : int
        History depth of the reader, 0 = keep all.

    Returns
    -------
    offered : list of dict
        :func:`gearbox_sim.bag.qos_profile` of each publisher.
    qos : rclpy.qos.QoSProfile
    """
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


def publisher_qos(profiles, depth):
    """Return the QoS to replay a topic with, from its recorded offered profiles.

    Best effort only if every recorded publisher was, transient local only if every one was
    (so no recorded subscriber would have failed to match); keep-last ``depth``.
    """
    rel = {p.get("reliability") for p in profiles}
    dur = {p.get("durability") for p in profiles}
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=(ReliabilityPolicy.BEST_EFFORT if rel == {"best_effort"}
                     else ReliabilityPolicy.RELIABLE),
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if dur == {"transient_local"}
                    else DurabilityPolicy.VOLATILE))


def parse_remaps(items):
    """Return ``{from: to}`` of remappings ``"from:=to"`` (``from`` an absolute topic name).

    Raises
    ------
    ConfigError
        For an item without ``:=``, a relative ``from`` or an empty ``to``.
    """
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

"""The timing of a bag's playback (gearbox_sim.bag.playback), without DDS: a fake steady clock.

The bag: /a at 0, 0.1, ..., 0.9 s and /b at 0.05 and 0.55 s of log time after T0.
"""

import pytest

from gearbox_sim import bag
from gearbox_sim.bag.playback import Playback, bag_topics
from gearbox_sim.errors import BagError

T0 = 1_700_000_000 * 10**9
MS = 1_000_000


@pytest.fixture
def path(tmp_path):
    out = tmp_path / "bag"
    with bag.BagWriter(out) as w:
        events = [("/a", T0 + k * 100 * MS) for k in range(10)]
        events += [("/b", T0 + 50 * MS), ("/b", T0 + 550 * MS)]
        for topic, t in sorted(events, key=lambda e: e[1]):
            w.write(topic, b"\x00\x01\x00\x00" + (t // MS % 1000).to_bytes(4, "little"), t,
                    type_name="std_msgs/msg/Int32")
    return out


def _times(messages):
    return [(m.topic, (m.log_time_ns - T0) // MS) for m in messages]


def test_topics_of_the_bag(path):
    topics = bag_topics(path)
    assert sorted(topics) == ["/a", "/b"]
    assert topics["/a"][0] == "std_msgs/msg/Int32"


def test_messages_are_due_at_their_log_time_over_the_rate(path):
    p = Playback(path, ["/a", "/b"], rate=2.0)
    assert not p.started and p.first_ns == T0
    p.restart(10.0)
    assert _times(p.due(10.0)) == [("/a", 0)]
    assert _times(p.due(10.02)) == []                       # /b at 50 ms is due at 25 ms
    assert _times(p.due(10.025)) == [("/b", 50)]
    assert _times(p.due(10.3)) == [("/a", 100), ("/a", 200), ("/a", 300), ("/a", 400),
                                   ("/a", 500), ("/b", 550), ("/a", 600)]
    assert p.bag_time_ns(10.3) == T0 + 600 * MS
    assert not p.finished
    assert _times(p.due(11.0)) == [("/a", 700), ("/a", 800), ("/a", 900)]
    assert p.finished
    p.restart(20.0)                                         # a loop starts again
    assert not p.finished and _times(p.due(20.0)) == [("/a", 0)]


def test_offset_and_selection(path):
    # the start is the first message on the selected topics (/b at 50 ms) plus the offset
    p = Playback(path, ["/a"], start_offset_ns=450 * MS)
    assert p.first_ns == T0 and p.bag_time_ns(0.0) == T0 + 450 * MS
    p = Playback(path, ["/b"], start_offset_ns=400 * MS)
    assert p.first_ns == T0 + 50 * MS
    p.restart(0.0)
    assert _times(p.due(0.099)) == []
    assert _times(p.due(0.1)) == [("/b", 550)]
    assert p.finished


def test_no_message_on_the_topics(path):
    with pytest.raises(BagError, match="holds no message on the selected topics"):
        Playback(path, ["/nothing"])

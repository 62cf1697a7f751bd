"""The STALE rules of a gear (condition.staleness), each in its turn."""

from types import SimpleNamespace

from gearbox_diagnostics.condition.staleness import (ShaftProgress, StaleLimits,
                                                     gear_stale_reason, input_stale_reason)

TOPICS = {"accel": "/gearbox/accelerometers", "encoder": "/gearbox/encoders",
          "tach": "/gearbox/tachometer"}
LIMITS = StaleLimits(input_timeout=2.0, pulse_timeout=2.0, stale_averages=3.0)


def progress(last_pulse=9.9, pending=4, n_average=50, per_result=50, dropped=0):
    return ShaftProgress("input", last_pulse, pending, n_average, per_result, dropped)


def test_no_message_yet_names_the_needed_topics_sorted():
    silent = {"tach": 5.0, "accel": 5.0}
    assert input_stale_reason(silent, TOPICS, 2.0, any_message=False) == \
        "no sensor data yet on /gearbox/accelerometers, /gearbox/tachometer"


def test_all_topics_silent_gives_the_shortest_silence():
    silent = {"tach": 3.25, "accel": 2.5, "encoder": 7.0}
    assert input_stale_reason(silent, TOPICS, 2.0, True) == "no sensor data for 2.5 s"


def test_one_silent_topic_tachometer_first():
    msg = "for 3.0 s while other sensor chunks arrive: nothing can be averaged"
    silent = {"tach": 3.0, "accel": 3.0, "encoder": 0.1}
    assert input_stale_reason(silent, TOPICS, 2.0, True) == \
        f"no tachometer messages on /gearbox/tachometer {msg}"
    silent = {"tach": 0.1, "accel": 3.0, "encoder": 3.0}
    assert input_stale_reason(silent, TOPICS, 2.0, True) == \
        f"no messages on /gearbox/accelerometers {msg}"
    assert input_stale_reason({"tach": 2.0, "accel": 0.0}, TOPICS, 2.0, True) is None


def test_no_complete_chunk_yet():
    assert gear_stale_reason(progress(), None, None, None, LIMITS) == \
        "waiting for complete chunks"
    assert gear_stale_reason(progress(), None, 0.0, None, LIMITS) == \
        "waiting for complete chunks"


def test_no_pulse_counts_from_the_stream_start_or_the_last_pulse():
    # no pulse at all: 2.5 s of data since the stream started at 1.0 s
    assert gear_stale_reason(progress(last_pulse=None), None, 1.0, 3.5, LIMITS) == \
        "no tachometer pulse of shaft input for 2.5 s of data"
    # a pulse of an earlier run (before the stream start) does not count
    assert gear_stale_reason(progress(last_pulse=0.5), None, 1.0, 3.1, LIMITS) == \
        "no tachometer pulse of shaft input for 2.1 s of data"
    assert gear_stale_reason(progress(last_pulse=0.5), None, 1.0, 2.9, LIMITS) == \
        "waiting for the first average (4 of 50 revolutions)"


def test_no_new_average_for_more_than_stale_averages_periods():
    # 50 revolutions per result at 20 rev/s: one every 2.5 s; STALE beyond 3 x 2.5 = 7.5 s
    latest = SimpleNamespace(t_last=10.0, shaft_speed=20.0)
    assert gear_stale_reason(progress(last_pulse=17.4), latest, 0.0, 17.5, LIMITS) is None
    assert gear_stale_reason(progress(last_pulse=17.6, dropped=12), latest, 0.0, 17.6,
                             LIMITS) == ("no new average for 7.6 s of data (expected every "
                                         "2.5 s; 12 revolutions dropped)")
    # sliding mode: a result every hop (5) revolutions, 0.25 s; STALE beyond 0.75 s
    assert gear_stale_reason(progress(last_pulse=10.8, per_result=5), latest, 0.0, 10.8,
                             LIMITS).startswith("no new average for 0.8 s")

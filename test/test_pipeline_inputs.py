"""Input-stream bookkeeping of the diagnostics (pipeline.inputs): throttle, problems, status."""

from gearbox_diagnostics.condition import thresholds as th
from gearbox_diagnostics.pipeline.inputs import InputLog, Throttle

TOPICS = {"accel": "/gearbox/accelerometers", "encoder": "/gearbox/encoders",
          "tach": "/gearbox/tachometer"}


def test_throttle_one_message_per_kind_and_period_counting_the_rest():
    t = Throttle(5.0)
    assert t("gap", 0.0) == 0
    assert t("gap", 1.0) is None and t("gap", 4.9) is None
    assert t("bad", 2.0) == 0                         # another kind is independent
    assert t("gap", 5.0) == 2                         # two suppressed since the last one
    assert t("gap", 6.0) is None
    t.period = 0.0
    assert t("gap", 6.0) == 1


def test_problem_warns_throttled_and_counts_rejections_per_topic():
    log = InputLog(TOPICS, {"tach", "accel"}, 5.0, started=0.0)
    assert log.problem("accel-bad", "rejected a message: x", 1.0, TOPICS["accel"]) == \
        "rejected a message: x"
    assert log.problem("accel-bad", "rejected a message: y", 2.0, TOPICS["accel"]) is None
    assert log.problem("accel-bad", "rejected a message: z", 6.0, TOPICS["accel"]) == \
        "rejected a message: z (1 similar since the last warning)"
    assert log.rejected == {TOPICS["accel"]: 3, TOPICS["encoder"]: 0, TOPICS["tach"]: 0}
    log.note("source restarted", 7.0)
    assert [text for _, text in log.problems][-1] == "source restarted"


def test_silence_counts_from_the_start_until_a_first_message():
    log = InputLog(TOPICS, {"tach", "accel"}, 5.0, started=10.0)
    assert log.stale_reason(11.0, 2.0) == \
        "no sensor data yet on /gearbox/accelerometers, /gearbox/tachometer"
    log.arrived("encoder", 11.0)                      # not needed: only "a message arrived"
    assert log.silence(13.0) == {"tach": 3.0, "accel": 3.0}
    assert log.stale_reason(13.0, 2.0) == "no sensor data for 3.0 s"
    log.arrived("accel", 13.0)
    assert log.stale_reason(13.5, 2.0).startswith("no tachometer messages on /gearbox/tach")
    log.arrived("tach", 13.5)
    assert log.stale_reason(14.0, 2.0) is None


def test_status_warns_for_ten_seconds_after_a_problem_and_lists_the_counters():
    log = InputLog(TOPICS, {"tach", "accel"}, 0.0, started=0.0)
    counters = ({"duplicates": 1, "late": 0}, {"input": {
        "gaps": 2, "missing_samples": 100, "restarts": 0, "rejected": 1, "revolutions": 40,
        "dropped": {"gap": 2, "pulse": 0}}})
    level, message, kv = log.status(0.0, 7, *counters)
    assert (level, message) == (th.OK, "7 chunks processed, no problem in the last 10 s")
    for i in range(7):
        log.problem("p", f"problem {i}", 1.0 + i)
    log.latencies.extend([0.010, 0.020, 0.030])
    level, message, kv = log.status(10.5, 7, *counters)
    # problems at 1..7 s: those younger than 10 s at 10.5 s are the ones from 1.0 s on
    assert level == th.WARN
    assert message == "7 problem(s) in the last 10 s, latest: problem 6"
    values = dict(kv)
    assert [values[f"problem {k}"] for k in range(1, 6)] == [f"problem {i}"
                                                             for i in (6, 5, 4, 3, 2)]
    assert "problem 6" not in values
    assert values["rejected /gearbox/accelerometers"] == 0
    assert (values["chunks duplicates"], values["chunks processed"]) == (1, 7)
    assert values["result latency p50 ms"] == "20.0"
    assert values["result latency max ms"] == "30.0"
    assert values["result latency window"] == 3
    assert (values["input.gaps"], values["input.missing_samples"]) == (2, 100)
    assert values["input.dropped_gap"] == 2
    assert log.status(11.5, 7, *counters)[1].startswith("6 problem(s)")
    assert log.status(17.0, 7, *counters)[0] == th.OK


def test_problem_window_is_strict():
    log = InputLog(TOPICS, {"tach"}, 0.0, started=0.0)
    log.problem("p", "old", 0.0)
    assert log.status(9.999, 0, {}, {})[0] == th.WARN
    assert log.status(10.0, 0, {}, {})[0] == th.OK

"""Diagnostics node parameters: YAML = embedded defaults, descriptors, validation, errors."""

import os
import subprocess
import sys

import numpy as np
import pytest
import yaml

from gearbox_diagnostics.nodes import diagnostics as dn
from gearbox_sim.config import flatten
from gearbox_sim.errors import ConfigError

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
YAML = os.path.join(ROOT, "config", "diagnostics.yaml")


def test_yaml_file_equals_the_embedded_defaults():
    with open(YAML) as f:
        doc = yaml.safe_load(f)
    assert list(doc) == ["diagnostics"]
    assert flatten(doc["diagnostics"]["ros__parameters"]) == dn.DEFAULTS


def test_every_parameter_has_a_description():
    specs = dn.parameter_specs() + dn.channel_specs(4)
    assert {s.name for s in specs} == set(dn.DEFAULTS)
    for s in specs:
        assert len(s.description) > 10, s.name


@pytest.fixture
def make_node(ros_context):
    from rclpy.parameter import Parameter
    nodes = []

    def make(**overrides):
        params = [Parameter(k, value=v) for k, v in overrides.items()]
        node = dn.DiagnosticsNode(context=ros_context, parameter_overrides=params)
        nodes.append(node)
        return node
    yield make
    for n in nodes:
        n.destroy_node()


def test_node_constructs_in_a_foreign_context_with_overrides(make_node):
    node = make_node(**{"n_average": 20, "channels.gear1": ["b1_x"]})
    assert node.get_parameter("n_average").value == 20
    assert node._analyzer.channels[1] == ("b1_x",)
    assert node._reader.parts == {"accel", "encoder", "tach"}
    d = node.describe_parameter("n_average")
    assert d.read_only and d.integer_range[0].from_value == 1
    assert "revolutions" in d.description


@pytest.mark.parametrize("overrides, match", [
    ({"mode": "rolling"}, "mode must be"),
    ({"channels.gear2": ["b9_z"]}, "channels.gear2: unknown channel"),
    ({"gears.shafts": ["input", "intermediate", "intermediate"]}, "same non-zero length"),
    ({"thresholds.fm4.kind": "sometimes"}, "thresholds.fm4.kind"),
    ({"thresholds.fm4.error": 1.0}, "thresholds.fm4.error"),
    ({"hop": 60}, "hop"),
    ({"n_average": 0}, "n_average"),
    ({"baseline.file": "/no/such/baseline.yaml"}, "no such file"),
])
def test_bad_parameters_are_config_errors_naming_them(make_node, overrides, match):
    with pytest.raises(ConfigError, match=match):
        make_node(**overrides)


def test_live_threshold_change_is_validated(make_node):
    from rclpy.parameter import Parameter
    node = make_node()
    r = node.set_parameters([Parameter("thresholds.fm4.warn", value=20.0)])[0]
    assert not r.successful and "thresholds.fm4.error" in r.reason
    assert node._rules.rules["fm4"].warn == 6.0
    r = node.set_parameters([Parameter("thresholds.fm4.warn", value=5),    # int accepted
                             Parameter("thresholds.fm4.error", value=9.0)])
    assert all(x.successful for x in r)
    assert (node._rules.rules["fm4"].warn, node._rules.rules["fm4"].error) == (5.0, 9.0)
    r = node.set_parameters([Parameter("n_average", value=10)])[0]
    assert not r.successful                                                 # read-only


def test_baseline_saved_then_loaded(make_node, tmp_path):
    import numpy as np
    from diagnostics_fakes import SyntheticGearbox
    from gearbox_diagnostics.pipeline.reader import ChunkInput
    path = str(tmp_path / "baseline.yaml")
    node = make_node(**{"n_average": 5, "baseline.averages": 2, "baseline.save_file": path,
                        "channels.gear1": ["b1_x"], "channels.gear2": ["b3_x"],
                        "channels.gear3": ["b3_x"], "channels.gear4": ["b5_x"]})
    g = SyntheticGearbox(seed=9)
    for _ in range(200):                    # 10 s: >= 3 averages of the slowest shaft
        c = g.advance()
        channels = {n: c.accel[i] for i, n in enumerate(c.accel_channels)}
        pulses = dict(zip(c.shafts, c.tach_times))
        node._process([ChunkInput(c.first_sample_index, c.sample_rate, c.n, channels, pulses)])
    assert os.path.isfile(path)
    node2 = make_node(**{"n_average": 5, "baseline.file": path, "channels.gear1": ["b1_x"],
                         "channels.gear2": ["b3_x"], "channels.gear3": ["b3_x"],
                         "channels.gear4": ["b5_x"]})
    b1 = node._rules.baselines["gear1/b1_x"]
    b2 = node2._rules.baselines["gear1/b1_x"]
    assert b2.loaded and b2.frozen
    for k, v in b1.means().items():
        np.testing.assert_allclose(b2.mean(k), v, rtol=1e-12)   # YAML floats round-trip
    na4_1 = node._analyzer.baselines(1, "b1_x")[0]
    na4_2 = node2._analyzer.baselines(1, "b1_x")[0]
    assert na4_2.frozen
    np.testing.assert_allclose(na4_2.mean_variance, na4_1.mean_variance, rtol=1e-12)


def run(*args):
    env = dict(os.environ)
    env["PYTHONPATH"] = ROOT + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.run([sys.executable, "-m", "gearbox_diagnostics.nodes.diagnostics",
                           *args], capture_output=True, text=True, timeout=60, env=env)


def test_help_lists_topics_and_parameters():
    p = run("--help")
    assert p.returncode == 0
    assert "/gearbox/condition" in p.stdout and "config/diagnostics.yaml" in p.stdout


@pytest.mark.usefixtures("install_prefix")
@pytest.mark.parametrize("args, match", [
    (("-p", "mode:=rolling"), "mode must be"),
    (("-p", "n_average:=2.5"), "n_average"),
    (("-p", "baseline.file:=/no/such.yaml"), "no such file")])
def test_user_mistake_is_one_line_without_traceback(args, match):
    p = run("--ros-args", *args)
    assert p.returncode == 2
    assert "Traceback" not in p.stderr
    err = [line for line in p.stderr.splitlines() if line.startswith("diagnostics: error")]
    assert len(err) == 1 and match in err[0], p.stderr


def feed_in_process(node, chunks):
    """Push chunks through the node's own message path (no DDS); return GearConditions."""
    from gearbox_sim.interfaces.messages import chunk_messages
    out = []
    node._condition_pub.publish = out.append
    parts = {"/gearbox/accelerometers": "accel", "/gearbox/encoders": "encoder",
             "/gearbox/tachometer": "tach"}
    for c in chunks:
        for topic, msg in chunk_messages(c, 0):
            node._on_chunk(parts[topic], msg)
    return out


def test_sliding_mode_emits_every_hop_revolutions(make_node):
    from diagnostics_fakes import SyntheticGearbox
    node = make_node(**{"n_average": 10, "mode": "sliding", "hop": 2,
                        "channels.gear1": ["b1_x"], "channels.gear2": ["b3_x"],
                        "channels.gear3": ["b3_x"], "channels.gear4": ["b5_x"]})
    g = SyntheticGearbox(seed=11)
    chunks = [g.advance() for _ in range(40)]
    pulses = sum(len(c.tach_times[0]) for c in chunks)
    out = [m for m in feed_in_process(node, chunks) if m.gear == "gear1"]
    # usable revolutions: all between two pulses but the first (its interpolation support
    # starts before sample 0) and the last (its angle map needs the pulse after it);
    # the first result after 10 of them, then one every 2
    usable = pulses - 1 - 2
    assert all(m.revolutions_averaged == 10 for m in out)
    assert len(out) == 1 + (usable - 10) // 2
    t = [m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in out]
    np.testing.assert_allclose(np.diff(t), 2 / 20.0, atol=2e-4)  # 2 revolutions, 4 samples


def test_waveforms_published_per_shaft_with_their_layout(make_node):
    from diagnostics_fakes import SyntheticGearbox
    node = make_node(**{"n_average": 10, "waveform_period": 0.0})
    sent = {}
    for shaft, pub in node._tsa_pubs.items():
        pub.publish = (lambda s: (lambda m: sent.setdefault(s, []).append(m)))(shaft)
    g = SyntheticGearbox(seed=12)
    feed_in_process(node, (g.advance() for _ in range(60)))
    node._publish_waveforms(1e9)
    m = sent["input"][-1]
    names = m.layout.dim[0].label.split("=")[1].split(",")
    assert names == ["input_velocity", "b1_x", "b2_x"]
    p = m.layout.dim[1].size
    assert p % 23 == 0 and p >= 1000                       # >= samples per revolution
    data = np.asarray(m.data).reshape(len(names), p)
    # the encoder row is the shaft speed, 2 pi 20 rad/s, to the fake's 2e-3 ripple
    np.testing.assert_allclose(data[0].mean(), 2 * np.pi * 20.0, rtol=1e-3)
    assert set(sent) == {"input", "intermediate", "output"}


def test_sigterm_stops_the_node_cleanly(ros_context):
    import signal

    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rosutil import Collector, spawn, spin_until
    with spawn("diagnostics", stop_signal=signal.SIGTERM, stderr=subprocess.PIPE,
               text=True) as proc:
        # wait until the node is up and publishing, however slow the start; the stop below
        # is what is tested
        node = rclpy.create_node("probe_sigterm", context=ros_context)
        col = Collector(node, {"/diagnostics": DiagnosticArray})
        assert spin_until(ros_context, node, lambda: len(col["/diagnostics"]) > 0, 60)
        node.destroy_node()
        assert proc.poll() is None
    assert proc.returncode == 0
    assert "Traceback" not in proc.stderr.read()


def test_params_file_is_accepted_by_the_node():
    import rclpy
    ctx = rclpy.context.Context()
    rclpy.init(context=ctx, args=["--ros-args", "--params-file", YAML, "-p",
                                  "thresholds.fm4.warn:=7.0"])
    try:
        node = dn.DiagnosticsNode(context=ctx)
        try:
            for name, default in dn.DEFAULTS.items():
                want = 7.0 if name == "thresholds.fm4.warn" else default
                got = node.get_parameter(name).value
                assert (list(got) if isinstance(default, list) else got) == want, name
            assert node._rules.rules["fm4"].warn == 7.0
        finally:
            node.destroy_node()
    finally:
        rclpy.try_shutdown(context=ctx)


def test_causal_angle_map_gives_each_result_one_revolution_sooner(make_node):
    from diagnostics_fakes import SyntheticGearbox
    wait = {}
    for causal in (False, True):
        node = make_node(**{"n_average": 10, "causal": causal, "channels.gear1": ["b1_x"],
                            "channels.gear2": ["b3_x"], "channels.gear3": ["b3_x"],
                            "channels.gear4": ["b5_x"]})
        g = SyntheticGearbox(seed=13)
        wait[causal] = []
        for _ in range(40):
            c = g.advance()
            for m in feed_in_process(node, [c]):
                if m.gear == "gear1":
                    # data time from the last sample used to the end of the completing chunk
                    t_last = m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec
                    wait[causal].append(c.t_end - t_last)
    assert len(wait[False]) >= 3 and len(wait[True]) >= 3
    # the causal map does not wait for the pulse after the last revolution's closing pulse:
    # one revolution (50 ms at 20 rev/s, one chunk here) less; to a sample (50 us)
    np.testing.assert_allclose(np.array(wait[False][:3]) - np.array(wait[True][:3]), 0.05,
                               atol=1e-4)

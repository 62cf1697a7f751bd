"""The ``diagnostics`` node: live synchronous averaging and gear-crack indicators on ROS topics.

:class:`DiagnosticsNode` subscribes to ``/gearbox/accelerometers``, ``/gearbox/encoders`` and
``/gearbox/tachometer`` (reliable), validates every message
(:func:`gearbox_sim.interfaces.messages.check_chunk_message`,
:func:`~gearbox_sim.interfaces.messages.tach_pulses`; a bad one is rejected with a throttled
warning and counted), reassembles the three messages of each chunk (:class:`ChunkAssembler`: in
sample order, duplicates and late copies rejected, a short reorder window for chunks that arrive
out of order, a restart at sample 0 detected), and feeds them to the averaging library
(:class:`gearbox_diagnostics.pipeline.analysis.Analyzer`: one streaming averager per shaft). Every
``n_average`` revolutions of a shaft it publishes, for each gear on that shaft and each of its
channels, a ``gearbox/msg/GearCondition`` on ``/gearbox/condition``, and the status of every gear
as a ``diagnostic_msgs/DiagnosticArray`` on ``/diagnostics`` (one status per gear, plus one for the
input streams). Levels come from :mod:`gearbox_diagnostics.condition.thresholds` (absolute rules
for FM4 / M6A / M8A / kurtosis, whose healthy value is known, so a crack present from the first
revolution is flagged; baseline rules for the trend indicators NA4 / NB4). A gear whose results
stop (no tachometer, no pulses of its shaft, no data) is STALE with the reason. The averaged
waveform of each shaft is published at a low rate on ``/gearbox/tsa/<shaft>``
(``std_msgs/Float64MultiArray``, one row per channel).

The node does its work in the subscription callback of the message that completes a chunk, so a
result is published as soon as the last sample it needs has arrived. All callbacks share one
mutually exclusive callback group: the node is safe in a multi-threaded executor too.

Choices (docs/diagnostics-node.md has the measurements behind them):

* The paper averages the input shaft's angular velocity; here each gear is judged on its shaft's
  encoder velocity and the x accelerations (along the pressure line) of its shaft's bearings.
  Absolute rules judge only the accelerometers (``absolute_channels``): the simulated encoder is
  noise-free, its healthy FM4 is about 10, not the Gaussian 3 the absolute limits assume.
* Baseline (relative) rules are suspended, and the baselines not fed, on the first average
  after every (re)start (start transient) and on averages whose revolution periods spread more
  than ``steady_speed_tolerance`` (a speed ramp makes the averaged velocity a sawtooth).
* NB4 is reported but not judged by default: its ratio to the healthy baseline ranged
  0.04-9.6 on healthy simulated data.
"""

import fnmatch
import math
import sys
import time
from collections import deque

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import SetParametersResult
from rclpy.callback_groups import MutuallyExclusiveCallbackGroup
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.qos_overriding_options import QoSOverridingOptions
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from gearbox_diagnostics.condition import thresholds as th
from gearbox_diagnostics.pipeline.assembler import ChunkAssembler, encoder_channel
from gearbox_diagnostics.pipeline.analysis import DEFAULT_GEARS, Analyzer, GearSpec
from gearbox_diagnostics.dsp.indicators import INDICATORS, TrendBaseline
from gearbox_diagnostics.dsp.tsa import SignalError
from gearbox_sim.interfaces import messages
from gearbox_sim.ros import lifecycle
from gearbox_sim.ros import node_params
from gearbox_sim.errors import ConfigError, GearboxError
from gearbox_sim.interfaces.messages import MessageError

DESCRIPTION = (
    "Diagnostics node: time-synchronous averaging per shaft and gear-crack indicators "
    "on /gearbox/condition and /diagnostics."
)

EPILOG = """\
topics:
  subscribes  /gearbox/accelerometers, /gearbox/encoders, /gearbox/tachometer (reliable)
  publishes   /gearbox/condition (gearbox/msg/GearCondition, one per gear and channel and
              average), /diagnostics (diagnostic_msgs/msg/DiagnosticArray, one status per
              gear), /gearbox/tsa/<shaft> (std_msgs/msg/Float64MultiArray, averaged waveforms)
parameters: see config/diagnostics.yaml (--ros-args --params-file config/diagnostics.yaml)
"""

#: threshold defaults: indicator -> (kind, warn, error); the rest are reported, not judged.
#: Calibrated on the simulator (60 s, 50-revolution averages, docs/diagnostics-node.md):
#: healthy accelerometer FM4 <= 5.0, M6A <= 46, M8A <= 540, NA4 / baseline <= 1.31 (also with
#: 20 um errors); 5 mm crack FM4 36, M6A 2100, M8A 1.4e5, NA4 / healthy baseline 11 (b1_x).
#: NB4 is off: on healthy averages its ratio to the baseline ranged 0.04-9.6 (its denominator,
#: the envelope variance, is nearly zero for a steady mesh), so no limit separates faults.
DEFAULT_RULES = {
    "fm4": ("absolute", 6.0, 12.0),
    "m6a": ("absolute", 60.0, 300.0),
    "m8a": ("absolute", 1000.0, 5000.0),
    "kurtosis": ("absolute", 4.5, 8.0),
    "na4": ("relative", 1.6, 3.0),
    "nb4": ("off", 3.0, 6.0),
}

#: embedded defaults, the same as config/diagnostics.yaml (the node works without the file)
DEFAULTS = {
    "n_average": 50,
    "mode": "block",
    "hop": 0,
    "period_tolerance": 0.25,
    "causal": False,
    "tooth_offset": 0.0,
    "gears.teeth": [23, 45, 25, 47],
    "gears.shafts": ["input", "intermediate", "intermediate", "output"],
    "gears.meshes": [1, 1, 2, 2],
    "gears.tooth_offsets": [round(g.tooth_offset, 6) for g in DEFAULT_GEARS],
    "channels.gear1": ["input_velocity", "b1_x", "b2_x"],
    "channels.gear2": ["intermediate_velocity", "b3_x", "b4_x"],
    "channels.gear3": ["intermediate_velocity", "b3_x", "b4_x"],
    "channels.gear4": ["output_velocity", "b5_x", "b6_x"],
    "absolute_channels": ["b*"],
    "baseline.averages": 5,
    "baseline.skip_averages": 1,
    "baseline.file": "",
    "baseline.save_file": "",
    "steady_speed_tolerance": 0.02,
    "input_timeout": 2.0,
    "pulse_timeout": 2.0,
    "stale_averages": 3.0,
    "diagnostic_period": 1.0,
    "waveform_period": 1.0,
    "reorder.chunks": 4,
    "reorder.timeout": 0.25,
    "warn_throttle": 5.0,
    "hardware_id": "gearbox",
}
for _name in INDICATORS:
    _kind, _warn, _error = DEFAULT_RULES.get(_name, ("off", 1.0, 1.0))
    DEFAULTS[f"thresholds.{_name}.kind"] = _kind
    DEFAULTS[f"thresholds.{_name}.warn"] = _warn
    DEFAULTS[f"thresholds.{_name}.error"] = _error

#: name -> (description, (low, high) or None, read_only)
_DESCRIPTIONS = {
    "n_average": ("revolutions per synchronous average N", (1, 100000), True),
    "mode": ("averaging mode: block (non-overlapping averages) or sliding", None, True),
    "hop": ("sliding mode: revolutions between results (0 = n_average)", (0, 100000), True),
    "period_tolerance": ("relative deviation of a pulse interval from the expected period "
                         "beyond which it counts as a missing / extra pulse", (0.01, 0.99),
                         True),
    "causal": ("angle map from past pulses only: a revolution is resampled as soon as its "
               "closing pulse is in (one revolution sooner, slightly less accurate under "
               "speed changes)", None, True),
    "tooth_offset": ("tooth-numbering offset, tooth pitches (tooth 1 enters mesh at the "
                     "shaft's tachometer pulse)", (-100.0, 100.0), True),
    "gears.teeth": ("tooth count of each gear (gear i+1)", None, True),
    "gears.shafts": ("shaft carrying each gear: input, intermediate or output", None, True),
    "gears.meshes": ("mesh number (1 or 2) of each gear", None, True),
    "gears.tooth_offsets": ("tooth-attribution offset of each gear, pitches: a driving "
                            "pinion's root crack weakens the mesh most in its last pitch of "
                            "contact, so its window is offset by contact ratio - 1 (see "
                            "gearbox_diagnostics.pipeline.analysis.DEFAULT_GEARS)", None, True),
    "absolute_channels": ("channel-name patterns (fnmatch) the absolute rules judge: the "
                          "accelerometers, whose difference signal is noise-like (FM4 about 3 "
                          "when healthy); a noise-free encoder has no such known value",
                          None, True),
    "baseline.skip_averages": ("first averages of each gear after the start and after every "
                               "restart of the stream (the start transient): left out of the "
                               "baselines, not judged by the baseline rules", (0, 1000), True),
    "baseline.averages": ("averages per gear and channel the NA4 / NB4 baselines learn from",
                          (1, 10000), True),
    "baseline.file": ("YAML baseline file to load instead of learning (empty = learn)", None,
                      True),
    "baseline.save_file": ("write the learned baselines to this YAML file once learned "
                           "(empty = do not)", None, True),
    "steady_speed_tolerance": ("relative spread (max - min) / mean of the revolution periods "
                               "of an average beyond which the speed counts as changing: the "
                               "relative rules are then suspended and the baselines not fed",
                               (0.0, 10.0), False),
    "input_timeout": ("s of wall time without messages on an input topic after which the "
                      "gears are STALE", (0.1, 3600.0), False),
    "pulse_timeout": ("s of data without a tachometer pulse of a shaft after which its gears "
                      "are STALE", (0.1, 3600.0), False),
    "stale_averages": ("a gear is STALE when no average came for this many averaging periods "
                       "of data", (1.0, 1000.0), False),
    "diagnostic_period": ("s between /diagnostics publications (also after every result)",
                          (0.05, 60.0), True),
    "waveform_period": ("minimum s between two waveforms of a shaft on /gearbox/tsa/<shaft>",
                        (0.0, 3600.0), False),
    "reorder.chunks": ("complete chunks held while waiting for a missing earlier one",
                       (0, 1000), False),
    "reorder.timeout": ("s a complete chunk waits for a missing earlier one", (0.0, 60.0),
                        False),
    "warn_throttle": ("s between two warnings of the same kind", (0.0, 3600.0), False),
    "hardware_id": ("hardware_id of the diagnostic statuses", None, True),
}


def parameter_specs():
    """Specs of the node's parameters except the per-gear channels (:func:`channel_specs`).

    Returns
    -------
    list of gearbox_sim.ros.node_params.ParameterSpec
        Name, default (:data:`DEFAULTS`), description, range, read-only flag.
    """
    out = []
    for name, default in DEFAULTS.items():
        if name.startswith("channels."):
            continue
        if name.startswith("thresholds."):
            ind, what = name.split(".")[1:]
            desc = {"kind": f"rule of {ind}: off, absolute (limits on the value) or relative "
                            f"(limits on value / learned baseline)",
                    "warn": f"{ind}: WARN at value (or ratio to the baseline) >= this",
                    "error": f"{ind}: ERROR at value (or ratio to the baseline) >= this"}[what]
            rng, ro = ((None, None) if what == "kind" else (0.0, 1e12)), False
        else:
            desc, rng, ro = _DESCRIPTIONS[name]
            rng = rng or (None, None)
        out.append(node_params.ParameterSpec(name, default, desc, rng[0], rng[1], ro))
    return out


def channel_specs(n_gears):
    """Specs of the ``channels.gear<i>`` parameters of ``n_gears`` gears."""
    return [node_params.ParameterSpec(
        f"channels.gear{i}", DEFAULTS.get(f"channels.gear{i}", ["input_velocity"]),
        f"channels averaged for gear {i}: <shaft>_velocity (encoder) or b<k>_x / b<k>_y "
        f"(bearing accelerometers)", read_only=True) for i in range(1, n_gears + 1)]


class _Throttle:
    """At most one message per kind every ``period`` s; counts what it suppresses."""

    def __init__(self, period):
        self.period = float(period)
        self._last = {}
        self._suppressed = {}

    def __call__(self, kind, now):
        """Return None to stay silent, else the number of messages suppressed before."""
        last = self._last.get(kind)
        if last is not None and now - last < self.period:
            self._suppressed[kind] = self._suppressed.get(kind, 0) + 1
            return None
        self._last[kind] = now
        return self._suppressed.pop(kind, 0)


class _GearState:
    """What the node knows of one gear: the latest average per channel and its verdict."""

    def __init__(self, spec, channels):
        self.spec = spec
        self.channels = channels
        self.latest = {}           # channel -> (GearResult, Verdict)
        self.level = th.OK
        self.message = "no average yet"
        self.tooth = 0
        self.confidence = 0.0
        self.severity = 0.0        # worst exceedance: value (or ratio) / its limit
        self.abnormal_since = None  # (t_first, t_last_sample) of the first abnormal average
        self.averages = 0
        self.completed_by = None

    def update(self, items, completed_by):
        self.averages += 1
        self.completed_by = completed_by
        for res, verdict in items:
            self.latest[res.channel] = (res, verdict)
        current = [self.latest[c] for c in self.channels if c in self.latest]
        level = th.worst(v.level for _, v in current)
        bad = [(r, v) for r, v in current if v.level == level and level > th.OK]
        if bad:
            votes = {}
            for r, v in bad:
                if r.suspected_tooth:
                    votes[r.suspected_tooth] = votes.get(r.suspected_tooth, 0.0) + r.confidence
            if votes:
                self.tooth = max(votes, key=votes.get)
                self.confidence = votes[self.tooth] / len(bad)
            else:
                self.tooth, self.confidence = 0, 0.0
            r, v = max(bad, key=lambda rv: rv[1].exceeded[0][1] / rv[1].exceeded[0][2])
            self.severity = v.exceeded[0][1] / v.exceeded[0][2]
            self.message = (f"{r.channel}: {v.message}; suspected tooth {self.tooth or '-'} "
                            f"(confidence {self.confidence:.2f}, {len(bad)} of "
                            f"{len(current)} channels)")
            if self.abnormal_since is None:
                self.abnormal_since = (r.t_first, r.t_last_sample)
        else:
            self.tooth, self.confidence, self.severity = 0, 0.0, 0.0
            learning = any(v.learning for _, v in current)
            self.message = current[0][1].message if learning else "indicators within limits"
            self.message += f" ({len(current)} channels, {self.averages} averages)"
            self.abnormal_since = None
        self.level = level

    def reset(self):
        self.latest.clear()
        self.abnormal_since = None
        self.averages = 0


class DiagnosticsNode(Node):
    """Live synchronous averaging and gear condition indicators (see the module doc).

    Parameters
    ----------
    node_name : str, optional
        Node name (default ``diagnostics``).
    **kwargs
        Passed to :class:`rclpy.node.Node` (e.g. ``parameter_overrides``, ``context``).

    Raises
    ------
    ConfigError
        For a bad parameter value or a baseline file that cannot be read.
    """

    def __init__(self, node_name="diagnostics", **kwargs):
        super().__init__(node_name, **kwargs)
        from gearbox.msg import (AccelerometerChunk, EncoderChunk, GearCondition,
                                 TachometerPulses)

        self._GearCondition = GearCondition
        self.add_pre_set_parameters_callback(node_params.coerce_numbers(self))
        p = self._declare()
        self._build(p)
        self._group = MutuallyExclusiveCallbackGroup()
        # reliable keep-all: a chunk lost in a full reader history breaks averaging; with
        # keep-all the publisher's flow control waits for this node instead (the simulator
        # holds at most 25 chunks unacknowledged), as the recorder does
        reliable = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                              history=HistoryPolicy.KEEP_ALL, depth=1)
        qos_opts = QoSOverridingOptions.with_default_policies()
        self._subs = [
            self.create_subscription(AccelerometerChunk, messages.ACCEL_TOPIC,
                                     lambda m: self._on_chunk("accel", m), reliable,
                                     callback_group=self._group,
                                     qos_overriding_options=qos_opts),
            self.create_subscription(EncoderChunk, messages.ENCODER_TOPIC,
                                     lambda m: self._on_chunk("encoder", m), reliable,
                                     callback_group=self._group,
                                     qos_overriding_options=qos_opts),
            self.create_subscription(TachometerPulses, messages.TACH_TOPIC,
                                     lambda m: self._on_chunk("tach", m), reliable,
                                     callback_group=self._group,
                                     qos_overriding_options=qos_opts)]
        out_qos = QoSProfile(reliability=ReliabilityPolicy.RELIABLE,
                             history=HistoryPolicy.KEEP_LAST, depth=100)
        self._condition_pub = self.create_publisher(
            GearCondition, messages.CONDITION_TOPIC, out_qos,
            qos_overriding_options=qos_opts)
        self._diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._tsa_pubs = {s: self.create_publisher(Float64MultiArray, f"/gearbox/tsa/{s}",
                                                   2)
                          for s in self._analyzer.shafts}
        self.add_on_set_parameters_callback(self._on_set)
        self._timer = self.create_timer(0.05, self._tick, callback_group=self._group)
        self._diag_period = p["diagnostic_period"]
        self.get_logger().info(
            f"averaging {p['n_average']} revolutions ({p['mode']}) for "
            f"{', '.join(g.name for g in self._analyzer.gears)}; needs "
            f"{', '.join(sorted(self._topics[k] for k in self._parts))}")

    # -------------------------------------------------------------- parameters
    def _declare(self):
        specs = parameter_specs()
        values = node_params.declare(self, specs)
        n = len(values["gears.teeth"])
        values.update(node_params.declare(self, channel_specs(n)))
        return values

    def _rules_from(self, p):
        rules = []
        for ind in INDICATORS:
            rules.append(th.Rule(ind, str(p[f"thresholds.{ind}.kind"]),
                                 float(p[f"thresholds.{ind}.warn"]),
                                 float(p[f"thresholds.{ind}.error"])))
        return rules

    def _build(self, p):
        teeth, shafts, meshes, offsets = (
            list(p["gears.teeth"]), list(p["gears.shafts"]), list(p["gears.meshes"]),
            [float(v) for v in p["gears.tooth_offsets"]])
        if not (len(teeth) == len(shafts) == len(meshes) == len(offsets)) or not teeth:
            raise ConfigError(f"gears.teeth ({len(teeth)}), gears.shafts "
                              f"({len(shafts)}), gears.meshes ({len(meshes)}) and "
                              f"gears.tooth_offsets ({len(offsets)}) must have the same "
                              f"non-zero length")
        known_shafts = ("input", "intermediate", "output")
        for s in shafts:
            if s not in known_shafts:
                raise ConfigError(f"gears.shafts: unknown shaft {s!r} (one of "
                                  f"{', '.join(known_shafts)})")
        if p["mode"] not in ("block", "sliding"):
            raise ConfigError(f"mode must be 'block' or 'sliding', got {p['mode']!r}")
        accel_names = {f"b{b}_{a}" for b in range(1, 7) for a in "xy"}
        vel_names = {f"{s}_velocity" for s in known_shafts}
        gears, channels = [], {}
        for i, (z, s, m, off) in enumerate(zip(teeth, shafts, meshes, offsets)):
            try:
                gears.append(GearSpec(i + 1, s, int(z), int(m), off))
            except SignalError as exc:
                raise ConfigError(f"gears: {exc}") from None
            chans = list(p[f"channels.gear{i + 1}"])
            bad = [c for c in chans if c not in accel_names | vel_names]
            if bad or not chans:
                raise ConfigError(f"channels.gear{i + 1}: unknown channel(s) {bad} "
                                  f"(use <shaft>_velocity or b1_x .. b6_y)")
            channels[i + 1] = tuple(chans)
        used = {c for cs in channels.values() for c in cs}
        self._parts = {"tach"}
        if used & accel_names:
            self._parts.add("accel")
        if used & vel_names:
            self._parts.add("encoder")
        self._topics = {"accel": messages.ACCEL_TOPIC, "encoder": messages.ENCODER_TOPIC,
                        "tach": messages.TACH_TOPIC}
        hop = int(p["hop"]) or None
        if hop is not None and hop > p["n_average"]:
            raise ConfigError(f"hop ({hop}) must be <= n_average ({p['n_average']})")
        self._p = dict(p)
        self._analyzer = Analyzer(
            gears=gears, channels=channels, n_average=int(p["n_average"]), mode=p["mode"],
            hop=hop, baseline_records=int(p["baseline.averages"]),
            tooth_offset=float(p["tooth_offset"]),
            period_tolerance=float(p["period_tolerance"]), causal=bool(p["causal"]))
        # the start transient is left out by the node (after every restart too), not here
        self._rules = th.ConditionRules(self._rules_from(p), int(p["baseline.averages"]))
        self._absolute = {c: any(fnmatch.fnmatchcase(c, pat) for pat in p["absolute_channels"])
                          for cs in channels.values() for c in cs}
        self._baseline_saved = False
        if p["baseline.file"]:
            self._load_baseline(p["baseline.file"])
        self._assembler = ChunkAssembler(self._parts, p["reorder.chunks"],
                                         p["reorder.timeout"])
        self._throttle = _Throttle(p["warn_throttle"])
        self._gears = {g.gear: _GearState(g, channels[g.gear]) for g in gears}
        self._rejected = {t: 0 for t in self._topics.values()}
        self._problems = deque(maxlen=20)    # (monotonic time, text)
        self._arrival = {}                   # part -> monotonic time of last message
        self._started = time.monotonic()
        self._run_start_ns = 0
        self._stream_start = None            # data time of the first sample fed, s
        self._latest_sample = None           # data time after the last sample fed, s
        self._waveforms = {}                 # shaft -> (channels, rows, t)
        self._waveform_sent = {}
        self._last_diag = -math.inf
        self._fed = 0
        self._restart_pending = False
        self._arrived = time.monotonic()
        self._latencies = deque(maxlen=100)     # result latencies, s
        self._pulses = {sh: deque(maxlen=2 * int(p["n_average"]) + 8)
                        for sh in self._analyzer.shafts}

    def _load_baseline(self, path):
        loaded, n_avg = th.load_baseline_file(path, int(self._p["baseline.averages"]))
        if n_avg != int(self._p["n_average"]):
            self.get_logger().warning(
                f"baseline file {path} was learned with n_average {n_avg}, this node "
                f"averages {self._p['n_average']}: trend ratios are biased")
        for g in self._analyzer.gears:
            for c in self._analyzer.channels[g.gear]:
                key = f"{g.name}/{c}"
                if key not in loaded:
                    raise ConfigError(f"baseline.file {path!r} has no baseline for {key} "
                                      f"(has {', '.join(sorted(loaded)) or 'none'})")
                tv = loaded[key].trend_variances
                if "na4" in tv and "nb4" in tv:
                    self._analyzer.set_baselines(g.gear, c, TrendBaseline(variance=tv["na4"]),
                                                 TrendBaseline(variance=tv["nb4"]))
        self._rules.baselines.update(loaded)
        self._baseline_saved = True
        self.get_logger().info(f"loaded baselines of {len(loaded)} gear channels from "
                               f"{path}")

    def _maybe_save_baseline(self):
        path = self._p["baseline.save_file"]
        if not path or self._baseline_saved:
            return
        keys = [f"{g.name}/{c}" for g in self._analyzer.gears
                for c in self._analyzer.channels[g.gear]]
        bases = self._rules.baselines
        if not all(k in bases and bases[k].frozen for k in keys):
            return
        variances = {}
        for g in self._analyzer.gears:
            for c in self._analyzer.channels[g.gear]:
                na4, nb4 = self._analyzer.baselines(g.gear, c)
                variances[f"{g.name}/{c}"] = {"na4": na4.mean_variance,
                                              "nb4": nb4.mean_variance}
        self._baseline_saved = True
        try:
            th.save_baseline_file(path, {k: bases[k] for k in keys},
                                  int(self._p["n_average"]), variances)
        except ConfigError as exc:
            self._problem("baseline", str(exc))
            return
        self.get_logger().info(f"baselines learned; written to {path}")

    def _on_set(self, params):
        p = dict(self._p)
        for prm in params:
            p[prm.name] = prm.value
        try:
            rules = self._rules_from(p)
        except ConfigError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        for r in rules:
            self._rules.set_rule(r)
        self._p = p
        self._assembler.reorder_chunks = int(p["reorder.chunks"])
        self._assembler.reorder_timeout = float(p["reorder.timeout"])
        self._throttle.period = float(p["warn_throttle"])
        return SetParametersResult(successful=True)

    # -------------------------------------------------------------- input
    def _problem(self, kind, text, topic=None):
        now = time.monotonic()
        if topic is not None:
            self._rejected[topic] = self._rejected.get(topic, 0) + 1
        self._problems.append((now, text))
        suppressed = self._throttle(kind, now)
        if suppressed is not None:
            more = f" ({suppressed} similar since the last warning)" if suppressed else ""
            self.get_logger().warning(text + more)

    def _on_chunk(self, part, msg):
        try:
            self._take(part, msg)
        except Exception as exc:   # noqa: BLE001 - one bad message must not stop the node
            import traceback
            self._problem("internal", f"internal error on a {self._topics[part]} message "
                                      f"(message dropped): {exc!r}")
            self.get_logger().error(traceback.format_exc(), throttle_duration_sec=60.0)

    def _take(self, part, msg):
        now = self._arrived = time.monotonic()
        topic = self._topics[part]
        self._arrival[part] = now
        if part not in self._parts:
            return
        try:
            if part == "tach":
                payload = messages.tach_pulses(msg, topic)
                if not (math.isfinite(msg.sample_rate) and msg.sample_rate > 0):
                    raise MessageError(f"{topic}: sample_rate {msg.sample_rate} is not a "
                                       f"positive number")
                t0 = msg.first_sample_index / msg.sample_rate
                t1 = (msg.first_sample_index + msg.sample_count) / msg.sample_rate
                for s, pt in payload.items():
                    out = pt[(pt < t0 - 1e-9) | (pt >= t1 + 1e-9)]
                    if out.size:
                        raise MessageError(
                            f"{topic}: pulse of shaft {s} at {out[0]:.6f} s outside the "
                            f"covered interval [{t0:.6f}, {t1:.6f}) s")
            else:
                data = messages.check_chunk_message(msg, topic)
                if part == "accel":
                    payload = dict(zip(msg.channel_names, data))
                else:
                    payload = {encoder_channel(n): row for n, row in
                               zip(msg.channel_names, data) if encoder_channel(n)}
            run_id = (messages.stamp_ns(msg.header)
                      - messages.sample_time_ns(msg.first_sample_index, msg.sample_rate))
            released = self._assembler.add(part, msg.first_sample_index, msg.sample_count,
                                           float(msg.sample_rate), payload, now, run_id)
        except MessageError as exc:
            self._problem(f"{part}-bad", f"rejected a message: {exc}", topic)
            return
        self._run_start_ns = self._assembler.run_id or 0
        self._process(released)

    def _process(self, released):
        for chunk in released:
            if chunk.get("restart"):
                self._on_restart()
                self._restart_pending = True
                continue
            if self._restart_pending and chunk["first"] != 0:
                # a restart seen by the assembler only (same run stamp, the stream resumed
                # after sample 0): the averagers would take the chunk for a late one
                # (NOTE: private call, StreamingTSA has no public restart yet)
                for a in self._analyzer.averagers.values():
                    if a.last_sample_time is not None:
                        a._restart()
            self._restart_pending = False
            self._feed(chunk)

    def _on_restart(self):
        self.get_logger().warning(
            "the sample index went back: the source restarted; averaging starts again "
            "(baselines kept)")
        self._problems.append((time.monotonic(), "source restarted (sample index went back)"))
        for g in self._gears.values():
            g.reset()
        for pulses in self._pulses.values():
            pulses.clear()   # the old run's pulse times would fake a speed change
        self._stream_start = None

    def _feed(self, chunk):
        channels, pulses = {}, None
        for part, payload in chunk["parts"].items():
            if part == "tach":
                pulses = payload
            else:
                channels.update(payload)
        first, fs = chunk["first"], chunk["rate"]
        before = {s: a.counters.gaps for s, a in self._analyzer.averagers.items()}
        try:
            results = self._analyzer.feed_arrays(first, fs, channels, pulses)
        except GearboxError as exc:
            self._problem("chunk-bad", f"rejected the chunk at sample {first}: {exc}")
            return
        self._fed += 1
        for shaft, times in pulses.items():
            if shaft in self._pulses:
                self._pulses[shaft].extend(times.tolist())
        if self._stream_start is None:
            self._stream_start = first / fs
        self._latest_sample = (first + chunk["count"]) / fs
        for s, a in self._analyzer.averagers.items():
            if a.counters.gaps > before[s]:
                c = a.counters
                self._problem("gap", f"gap in the sample indices before sample {first} "
                                     f"(shaft {s}: {c.gaps} gaps, {c.missing_samples} "
                                     f"samples missing, {c.dropped['gap']} revolutions "
                                     f"dropped so far)")
                break
        if results:
            self._handle(results, first)

    def _speed_spread(self, r):
        """Relative spread of the revolution periods of a result's average."""
        p = np.asarray(self._pulses.get(r.gear.shaft, ()))
        p = p[(p >= r.t_first - 1e-9) & (p <= r.t_last + 1e-9)]
        if p.size < 3:
            return 0.0
        d = np.diff(p)
        return float((d.max() - d.min()) / d.mean())

    # -------------------------------------------------------------- output
    def _handle(self, results, completed_by):
        by_gear = {}
        for r in results:
            key = f"{r.gear.name}/{r.channel}"
            spread = self._speed_spread(r)
            steady = spread <= self._p["steady_speed_tolerance"]
            # the first averages after the (re)start hold the start transient
            transient = self._gears[r.gear.gear].averages < self._p["baseline.skip_averages"]
            v = self._rules.evaluate(key, r.indicators, self._absolute[r.channel],
                                     steady and not transient)
            if not steady:
                v.message += (f" (speed changing: periods spread {100 * spread:.1f} %, "
                              f"baseline rules suspended)")
            elif transient:
                v.message += " (start transient: baseline rules suspended)"
            base = self._rules.baselines[key]
            if transient and base.count == 0:
                # leave the start transient out of the NA4 / NB4 denominators too
                k = int(self._p["baseline.averages"])
                self._analyzer.set_baselines(r.gear.gear, r.channel, TrendBaseline(k),
                                             TrendBaseline(k))
            by_gear.setdefault(r.gear.gear, []).append((r, v))
            self._condition_pub.publish(self._condition(r, v))
            rows = self._waveforms.setdefault(r.gear.shaft, {})
            rows[r.channel] = r.tsa
        for g, items in by_gear.items():
            state = self._gears[g]
            prev = state.level
            state.update(items, completed_by)
            if state.level != prev and state.level > th.OK:
                since = state.abnormal_since
                self.get_logger().warning(
                    f"{state.spec.name}: {th.LEVEL_NAMES[state.level]} from the average "
                    f"of {since[0]:.3f}-{since[1]:.3f} s: {state.message}")
            elif state.level != prev and prev in (th.WARN, th.ERROR):
                self.get_logger().info(f"{state.spec.name}: back to OK")
        # time from the arrival of the message that completed the chunk to the results out
        self._latencies.append(time.monotonic() - self._arrived)
        self._maybe_save_baseline()
        self._publish_diagnostics(time.monotonic())

    def _condition(self, r, v):
        m = self._GearCondition()
        ns = self._run_start_ns + int(round(r.t_last_sample * 1e9))
        m.header.stamp.sec, m.header.stamp.nanosec = ns // 10**9, ns % 10**9
        m.header.frame_id = "gearbox"
        m.gear, m.shaft, m.teeth, m.channel = (r.gear.name, r.gear.shaft, r.gear.teeth,
                                               r.channel)
        names = [k for k in INDICATORS if r.indicators.get(k) is not None]
        m.indicator_names = names
        m.indicator_values = [float(r.indicators[k]) for k in names]
        m.revolutions_averaged = int(r.revolutions)
        m.revolutions_dropped = int(r.dropped_total)
        if v.level > th.OK and r.suspected_tooth:
            m.suspected_tooth = int(r.suspected_tooth)
            m.suspected_tooth_confidence = float(r.confidence)
        m.status = int(v.level)
        m.message = v.message
        return m

    def _stale_reason(self, state, now):
        timeout = self._p["input_timeout"]
        if not self._arrival:
            return (f"no sensor data yet on "
                    f"{', '.join(sorted(self._topics[k] for k in self._parts))}")
        silent = {k: now - self._arrival.get(k, self._started) for k in self._parts}
        if all(dt > timeout for dt in silent.values()):
            return f"no sensor data for {min(silent.values()):.1f} s"
        for k in sorted(self._parts, key=lambda k: k != "tach"):
            if silent[k] > timeout:
                what = ("no tachometer messages" if k == "tach" else "no messages")
                return (f"{what} on {self._topics[k]} for {silent[k]:.1f} s while other "
                        f"sensor chunks arrive: nothing can be averaged")
        a = self._analyzer.averagers[state.spec.shaft]
        if self._latest_sample is None or self._stream_start is None:
            return "waiting for complete chunks"
        last_pulse = a.last_pulse_time
        ref = self._stream_start if last_pulse is None else max(last_pulse,
                                                                self._stream_start)
        if self._latest_sample - ref > self._p["pulse_timeout"]:
            return (f"no tachometer pulse of shaft {state.spec.shaft} for "
                    f"{self._latest_sample - ref:.1f} s of data")
        if not state.latest:
            return (f"waiting for the first average ({a.pending} of "
                    f"{a.n_average} revolutions)")
        res = next(iter(state.latest.values()))[0]
        per = (a.hop if a.mode == "sliding" else a.n_average) / max(res.shaft_speed, 1e-9)
        age = self._latest_sample - res.t_last
        if age > self._p["stale_averages"] * per:
            return (f"no new average for {age:.1f} s of data (expected every {per:.1f} s; "
                    f"{a.counters.dropped_total} revolutions dropped)")
        return None

    def _publish_diagnostics(self, now):
        arr = DiagnosticArray()
        arr.header.stamp = self.get_clock().now().to_msg()
        hw = str(self._p["hardware_id"])
        for g, state in self._gears.items():
            st = DiagnosticStatus(name=f"{self.get_name()}: {state.spec.name} "
                                       f"({state.spec.teeth} teeth, {state.spec.shaft} "
                                       f"shaft)", hardware_id=hw)
            reason = self._stale_reason(state, now)
            if reason is not None:
                st.level = bytes([th.STALE])
                st.message = reason
            else:
                st.level = bytes([state.level])
                st.message = state.message
            kv = [("gear", state.spec.name), ("level", th.LEVEL_NAMES[state.level]),
                  ("averages", state.averages), ("suspected_tooth", state.tooth),
                  ("suspected_tooth_confidence", f"{state.confidence:.3f}"),
                  ("severity", f"{state.severity:.4g}")]
            if state.abnormal_since is not None:
                kv += [("abnormal_since_s", f"{state.abnormal_since[0]:.4f}"),
                       ("abnormal_detected_at_s", f"{state.abnormal_since[1]:.4f}")]
            if state.completed_by is not None:
                kv.append(("completed_by_chunk", state.completed_by))
            for c in state.channels:
                if c not in state.latest:
                    continue
                r, v = state.latest[c]
                kv += [(f"{c}.level", th.LEVEL_NAMES[v.level]),
                       (f"{c}.tooth_estimate", r.suspected_tooth or 0),
                       (f"{c}.tooth_confidence", f"{r.confidence:.3f}")]
                kv += [(f"{c}.{k}", "undefined" if r.indicators.get(k) is None
                        else f"{r.indicators[k]:.6g}") for k in INDICATORS]
            if state.latest:
                r = next(iter(state.latest.values()))[0]
                kv += [("revolutions_averaged", r.revolutions),
                       ("revolutions_dropped", r.dropped_total),
                       ("shaft_speed_hz", f"{r.shaft_speed:.4f}"),
                       ("t_first_s", f"{r.t_first:.4f}"),
                       ("t_last_sample_s", f"{r.t_last_sample:.4f}")]
            st.values = [KeyValue(key=k, value=str(v)) for k, v in kv]
            arr.status.append(st)
        arr.status.append(self._input_status(now, hw))
        self._diag_pub.publish(arr)
        self._last_diag = now

    def _input_status(self, now, hw):
        st = DiagnosticStatus(name=f"{self.get_name()}: input streams", hardware_id=hw)
        recent = [text for t, text in self._problems if now - t < 10.0]
        st.level = bytes([th.WARN if recent else th.OK])
        st.message = (f"{len(recent)} problem(s) in the last 10 s, latest: {recent[-1]}"
                      if recent else
                      f"{self._fed} chunks processed, no problem in the last 10 s")
        kv = [(f"problem {i + 1}", text) for i, text in enumerate(reversed(recent[-5:]))]
        kv += [(f"rejected {t}", n) for t, n in self._rejected.items()]
        kv += [(f"chunks {k}", v) for k, v in self._assembler.counters.items()]
        kv.append(("chunks processed", self._fed))
        if self._latencies:
            q = np.percentile(np.asarray(self._latencies), [50, 90, 100]) * 1e3
            kv += [("result latency p50 ms", f"{q[0]:.1f}"),
                   ("result latency p90 ms", f"{q[1]:.1f}"),
                   ("result latency max ms", f"{q[2]:.1f}"),
                   ("result latency window", len(self._latencies))]
        for s, c in self._analyzer.counters.items():
            kv += [(f"{s}.gaps", c["gaps"]), (f"{s}.missing_samples", c["missing_samples"]),
                   (f"{s}.restarts", c["restarts"]), (f"{s}.rejected", c["rejected"]),
                   (f"{s}.revolutions", c["revolutions"])]
            kv += [(f"{s}.dropped_{k}", v) for k, v in c["dropped"].items()]
        st.values = [KeyValue(key=k, value=str(v)) for k, v in kv]
        return st

    def _publish_waveforms(self, now):
        for shaft, rows in self._waveforms.items():
            if not rows:
                continue
            if now - self._waveform_sent.get(shaft, -math.inf) < self._p["waveform_period"]:
                continue
            names = list(rows)
            data = np.vstack([rows[c] for c in names])
            m = Float64MultiArray()
            m.layout.dim = [
                MultiArrayDimension(label="channels=" + ",".join(names), size=len(names),
                                    stride=data.size),
                MultiArrayDimension(label="points_per_revolution", size=data.shape[1],
                                    stride=data.shape[1])]
            m.data = data.ravel()
            self._tsa_pubs[shaft].publish(m)
            self._waveform_sent[shaft] = now
            self._waveforms[shaft] = {}

    def _tick(self):
        now = time.monotonic()
        self._process(self._assembler.poll(now))
        self._publish_waveforms(now)
        if now - self._last_diag >= self._diag_period:
            self._publish_diagnostics(now)


def main(argv=None):
    """Entry point of ``diagnostics``; returns the exit status."""
    _, ros_args = lifecycle.parse("diagnostics", DESCRIPTION, argv, epilog=EPILOG)
    return lifecycle.run_node("diagnostics", DiagnosticsNode, ros_args)


if __name__ == "__main__":
    sys.exit(main())

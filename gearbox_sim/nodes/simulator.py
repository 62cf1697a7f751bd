"""The ``simulator`` node: the gearbox model streamed in real-time-paced chunks.

:class:`SimulatorNode` advances a :class:`~gearbox_sim.simulation.driver.Simulation` one chunk
(``simulation.chunk_duration``, default 50 ms) at a time on a steady wall-clock timer and publishes
each chunk once its last sample is due: chunk ``[i0, i1)`` goes out when ``(i1 / fs)`` simulated
seconds have passed since the start times ``real_time_factor``. Stamps come from the sample indices
(:func:`~gearbox_sim.interfaces.messages.sample_time_ns`), never from the timer, so timer jitter
moves the publication instant, not the data.

Topics (names fixed, :data:`gearbox_sim.interfaces.messages.TOPICS`):

* ``/gearbox/accelerometers``, ``/gearbox/encoders``, ``/gearbox/tachometer``: one message each
  per chunk, reliable (a lost chunk breaks the averaging), depth 50, volatile; the QoS is
  overridable (``qos_overrides./gearbox/accelerometers.publisher.reliability`` etc.).
* ``/gearbox/scenario``: the ground truth, reliable + transient-local (depth 100: a late joiner
  gets every revision, the last being the one in force); revision 0 at the start, then +1 per
  applied change with ``changes = ["name=value", ...]`` and ``effective_sample_index`` = the first
  sample of the chunk from which it holds.
* ``/joint_states`` (``sensor_msgs/JointState``, ``joint_state_rate`` Hz, default 20): angle and
  speed of the input, intermediate and output shafts at the last sample of a chunk, for
  visualisers (the standard topic of robot_state_publisher).
* ``/diagnostics``: every ``diagnostics_period`` s two statuses, ``simulator: pace`` (target and
  achieved real-time factor, lag, late chunks; WARN when behind) and ``simulator: integration``
  (the integrator's health; ERROR after a non-finite state).
* ``/clock`` when ``publish_clock`` is true: the simulated time after each chunk.

Parameters: every configuration value under its dotted name (:mod:`gearbox_sim.ros.node_params`);
``config_file`` and ``scenario`` (read-only) choose the base configuration and a named scenario
applied on top, explicit parameter overrides come last.  Live changes (load torque, speed set
point, crack, errors, friction, sensor chain, chunk length) are validated as a whole
configuration in the on-set callback (an invalid one is refused with the configuration's reason
and nothing changes) and applied together at the next chunk boundary.

Pacing: with ``real_time_factor`` > 0 the timer period is one chunk of wall time; a chunk is
published on the tick nearest its due time.  A node that falls behind keeps every sample (no
index is ever skipped): it publishes the overdue chunks back to back, at most one tick's worth
of work per callback so the parameter services stay responsive, counts each chunk published
more than one chunk late, and reports the lag on ``/diagnostics`` (WARN).
Flow control, at every factor: chunks are published while every reliable subscriber has
acknowledged everything (``wait_for_all_acked``) or fewer than half the history depth are
unacknowledged, so nothing leaves the writer's history before a reliable reader has it; a
subscriber that stops acknowledging holds the stream back (reported) rather than losing chunks.
``real_time_factor`` = 0 runs as fast as that lets chunks out.  Acknowledgements answer the
writer's heartbeats, which Fast DDS sends every 3 s by default: :func:`configure_dds` (called
by :func:`main`) sets 10 ms.
``wait_for_subscribers`` holds sample 0 until that many subscribers are matched.

Stamps: sample ``i`` is stamped ``run_start + i / fs``; ``run_start`` is the system time at start,
or 0 (simulated time) when ``use_sim_time`` or ``publish_clock`` is set.  Pacing always uses the
steady clock (a simulator that publishes ``/clock`` cannot wait on it).

A non-finite state (:class:`~gearbox_sim.errors.IntegrationError`) stops the stream: the
reason is logged, ``/diagnostics`` reports ERROR, and the node stays up for inspection; restart
it to run again.
"""

import os
import sys
import threading
import time
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.qos_overriding_options import QoSOverridingOptions
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import JointState

from gearbox_sim.interfaces import messages

from gearbox_sim.ros import lifecycle

from gearbox_sim.ros import node_params
from gearbox_sim.config import load_config
from gearbox_sim.errors import ConfigError, IntegrationError
from gearbox_sim.interfaces.ros_types import message_class
from gearbox_sim.simulation.driver import (LIVE_PARAMETERS, TABLE_PARAMETERS, Simulation,
                                           changed_parameters)

NODE_NAME = "simulator"
JOINT_STATE_TOPIC = "/joint_states"
DIAGNOSTICS_TOPIC = "/diagnostics"
CLOCK_TOPIC = "/clock"
#: topics carrying one message per chunk (flow-controlled at real_time_factor 0)
CHUNK_TOPICS = (messages.ACCEL_TOPIC, messages.ENCODER_TOPIC, messages.TACH_TOPIC)
#: history depth of the chunk topics (2.5 s of 50 ms chunks)
CHUNK_DEPTH = 50
#: history depth of the transient-local scenario topic (revisions kept for late joiners)
SCENARIO_DEPTH = 100
#: wall-clock budget of one timer callback at real_time_factor 0, s
FAST_BUDGET = 0.02
#: chunks published ahead of the acknowledgements at real_time_factor 0 (half the depth)
FAST_AHEAD = CHUNK_DEPTH // 2
#: timer period at real_time_factor 0, s
FAST_PERIOD = 0.001

#: Fast DDS profile: reliable writers send a heartbeat every 10 ms while data is unacknowledged
#: (default 3 s), so subscribers acknowledge each chunk within milliseconds; real_time_factor 0
#: paces itself on those acknowledgements
FASTDDS_PROFILE = """\
<?xml version="1.0" encoding="UTF-8"?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_writer profile_name="gearbox_simulator_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod><sec>0</sec><nanosec>10000000</nanosec></heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
"""

DESCRIPTION = (
    "Simulator node: integrates the 26-DOF gearbox model in real-time-paced chunks "
    "and publishes /gearbox/accelerometers, /gearbox/encoders, /gearbox/tachometer "
    "and /gearbox/scenario.")
EPILOG = """\
topics: /gearbox/accelerometers /gearbox/encoders /gearbox/tachometer (reliable),
  /gearbox/scenario (transient-local), /joint_states, /diagnostics, /clock (publish_clock)
parameters: every configuration value by its dotted name (e.g. operating.load_torque,
  crack.length; see config/gearbox.yaml), plus scenario, config_file, real_time_factor
  (0 = as fast as the subscribers allow), publish_clock, joint_state_rate, diagnostics_period.
examples:
  simulator --scenario crack
  simulator --ros-args -p real_time_factor:=0.0 -p operating.load_torque:=100.0
  simulator --ros-args --params-file config/gearbox.yaml"""

#: the node's own parameters (besides the configuration's)
NODE_PARAMETERS = (
    node_params.ParameterSpec(
        "config_file", "", "YAML configuration (plain or simulator: ros__parameters: form) "
        "used as the base; empty = the embedded config/gearbox.yaml", read_only=True),
    node_params.ParameterSpec(
        "scenario", "", "named scenario applied on top of config_file (healthy, crack, "
        "crack-10um, crack-20um, healthy-10um, healthy-20um); empty = none", read_only=True),
    node_params.ParameterSpec(
        "real_time_factor", 1.0, "simulated seconds per wall-clock second; 0 = as fast as the "
        "subscribers acknowledge the chunks", 0.0, 1000.0),
    node_params.ParameterSpec(
        "publish_clock", False, "publish the simulated time on /clock (stamps then start at "
        "0)", read_only=True),
    node_params.ParameterSpec(
        "joint_state_rate", 20.0, "rate of /joint_states, Hz of simulated time "
        "(0 = off; at most one per chunk)", 0.0, 1000.0, read_only=True),
    node_params.ParameterSpec(
        "diagnostics_period", 1.0, "period of /diagnostics, s", 0.05, 60.0, read_only=True),
    node_params.ParameterSpec(
        "frame_id", "gearbox", "frame_id of the headers", read_only=True),
    node_params.ParameterSpec(
        "wait_for_subscribers", 0, "hold sample 0 until /gearbox/accelerometers has this many "
        "subscribers (0 = start at once)", 0, 1000, read_only=True),
)


def key_values(values):
    """Return ``diagnostic_msgs/KeyValue`` items of a dict (floats to 6 significant digits)."""
    out = []
    for k, v in values.items():
        text = f"{v:.6g}" if isinstance(v, float) else str(v)
        out.append(KeyValue(key=k, value=text))
    return out


def scenario_truth(config, effective_sample_index):
    """Return the ground truth of a configuration as the fields of a ``Scenario`` message.

    Parameters
    ----------
    config : GearboxConfig
    effective_sample_index : int
        First sample from which the configuration holds.

    Returns
    -------
    dict
        Keys of :func:`gearbox_sim.interfaces.messages.scenario_message` (SI: rad/s, N m, m, rad).
    """
    c = config.crack
    return {
        "name": config.scenario.name, "description": config.scenario.description,
        "effective_sample_index": int(effective_sample_index),
        "sample_rate": config.sensors.sample_rate,
        "input_speed": config.operating.input_speed,
        "load_torque": config.operating.load_torque,
        "crack_gear": c.gear if c.length > 0.0 else 0, "crack_tooth": c.tooth,
        "crack_length": c.length, "crack_angle": c.angle,
        "max_geometric_error": config.errors.max_combined,
        "accelerometer_noise_density": config.sensors.accelerometer.noise_density,
        "random_seed": config.sensors.seed, "config_yaml": config.to_yaml(),
    }


class TablePrefetcher:
    """Mesh tables of a pending configuration, built on a worker thread.

    A crack or error change needs new mesh tables (0.2-0.7 s for the default grid); building
    them on the executor's thread would stall the stream for that long. The node asks for
    them when it accepts the change (:meth:`prefetch`), keeps streaming the old configuration
    until they are :meth:`ready`, and the Simulation's ``mesh_builder`` (this object) then
    returns them at once. Only the newest request is kept.

    Parameters
    ----------
    builder : callable
        ``config -> (MeshTable, MeshTable)``, default ``gearbox_sim.model.mesh.build_mesh_tables``.
    """

    def __init__(self, builder=None):
        if builder is None:
            from gearbox_sim.model.mesh import build_mesh_tables as builder
        self._builder = builder
        self._lock = threading.Lock()
        self._config = None
        self._result = None            # (tables, exception) once built
        self._done = threading.Event()

    def prefetch(self, config):
        """Start building the tables of ``config`` in the background."""
        done = threading.Event()
        with self._lock:
            self._config, self._result, self._done = config, None, done

        def work():
            try:
                result = (self._builder(config), None)
            except Exception as exc:   # re-raised on the executor's thread by __call__
                result = (None, exc)
            with self._lock:
                if self._config is config:
                    self._result = result
            done.set()
        threading.Thread(target=work, name="mesh-tables", daemon=True).start()

    def ready(self, config):
        """Return True unless the tables of ``config`` are still being built."""
        with self._lock:
            return self._config is not config or self._done.is_set()

    def __call__(self, config):
        """Return the tables of ``config``: the prefetched ones, or built now."""
        with self._lock:
            if self._config is config and self._result is not None:
                (tables, exc), self._config, self._result = self._result, None, None
                if exc is not None:
                    raise exc
                return tables
        return self._builder(config)


class SimulatorNode(Node):
    """The gearbox simulator node (see the module docstring).

    Parameters
    ----------
    node_name : str
        Default ``simulator`` (the name of the parameter files' section).
    simulation_factory : callable, optional
        ``config -> Simulation``-like object (``advance``, ``reconfigure``, ``health``,
        ``sample_index``, ``sample_rate``, ``config``); default
        :class:`gearbox_sim.simulation.driver.Simulation`.
    **kwargs
        Passed to ``rclpy.node.Node`` (``parameter_overrides``, ``context``, ...).

    Raises
    ------
    ConfigError
        Invalid configuration, file, scenario or parameter override.
    """

    def __init__(self, node_name=NODE_NAME, *, simulation_factory=None, **kwargs):
        super().__init__(node_name, **kwargs)
        self._ready = False
        self._failed = None
        own = node_params.declare(self, NODE_PARAMETERS)
        self._frame = own["frame_id"]
        base = load_config(own["config_file"] or None, scenario=own["scenario"] or None)
        specs = node_params.config_specs(base)
        self._config_names = {s.name for s in specs}
        values = node_params.declare(self, specs)
        config = base.replace(values)
        self._warn_unknown_overrides()

        self._tables = None
        if simulation_factory is None:
            self._tables = TablePrefetcher()
            self._sim = Simulation(config, mesh_builder=self._tables)
        else:
            self._sim = simulation_factory(config)
        self._pending = None          # accepted configuration not yet applied
        self._revision = 0
        self._rtf = float(own["real_time_factor"])
        self._publish_clock = bool(own["publish_clock"])
        self._js_rate = float(own["joint_state_rate"])
        self._js_next = 0.0
        self._sim_time = bool(self.get_parameter("use_sim_time").value
                              or self._publish_clock)

        self._make_publishers()
        self.add_pre_set_parameters_callback(node_params.coerce_numbers(self))
        self.add_on_set_parameters_callback(self._on_set_parameters)

        # pacing state (steady clock, ns) and statistics
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._chunks = 0
        self._late = 0
        self._max_late = 0.0
        self._waits = 0
        self._compute = 0.0
        self._wait_since = None       # steady ns since when rtf 0 waits for acknowledgements
        self._outstanding = 0         # chunks published since all were last acknowledged
        depths = [p.qos_profile.depth for p in self._chunk_pubs.values()
                  if p.qos_profile.history != HistoryPolicy.KEEP_ALL]
        # never more unacknowledged chunks than the history keeps: none is overwritten unseen
        self._ahead = max(1, min(depths, default=2 * FAST_AHEAD) // 2)
        self._wait_for_subscribers = int(own["wait_for_subscribers"])
        # the run starts on the first tick the executor serves (see _start)
        now = time.monotonic_ns()
        self._started = False
        self._run_start_ns = 0 if self._sim_time else time.time_ns()
        self._anchor_wall, self._anchor_sim = now, 0.0
        self._diag_last = (now, 0.0, 0)
        self._timer = self.create_timer(self._tick_period(), self._on_tick,
                                        clock=self._steady)
        self._catch_up = self.create_guard_condition(self._on_tick)
        self._diag_timer = self.create_timer(own["diagnostics_period"],
                                             self._publish_diagnostics,
                                             clock=self._steady)
        self._ready = True
        self.get_logger().info(
            f"simulating '{config.scenario.name}' at {config.sensors.sample_rate:g} Hz, "
            f"{config.samples_per_chunk} samples per chunk, real_time_factor "
            f"{self._rtf:g}")

    # -- setup -------------------------------------------------------------------------
    def _make_publishers(self):
        self._chunk_pubs = {}
        for topic in CHUNK_TOPICS:
            # one profile each: the QoS overrides are applied to the object in place
            chunk_qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=CHUNK_DEPTH,
                                   reliability=ReliabilityPolicy.RELIABLE,
                                   durability=DurabilityPolicy.VOLATILE)
            self._chunk_pubs[topic] = self.create_publisher(
                message_class(messages.TOPICS[topic]), topic, chunk_qos,
                qos_overriding_options=QoSOverridingOptions.with_default_policies())
        scen_qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=SCENARIO_DEPTH,
                              reliability=ReliabilityPolicy.RELIABLE,
                              durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self._scenario_pub = self.create_publisher(
            message_class(messages.TOPICS[messages.SCENARIO_TOPIC]),
            messages.SCENARIO_TOPIC, scen_qos,
            qos_overriding_options=QoSOverridingOptions.with_default_policies())
        self._js_pub = (self.create_publisher(JointState, JOINT_STATE_TOPIC, 10)
                        if self._js_rate > 0 else None)
        self._diag_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC, 10)
        self._clock_pub = (self.create_publisher(ClockMsg, CLOCK_TOPIC, 10)
                           if self._publish_clock else None)

    def _warn_unknown_overrides(self):
        overrides = getattr(self, "_parameter_overrides", {}) or {}
        unknown = sorted(n for n in overrides if not self.has_parameter(n)
                         and not n.startswith("qos_overrides."))
        if unknown:
            self.get_logger().warning(
                f"ignoring unknown parameter(s) {', '.join(unknown)}; the configuration "
                f"parameters are listed in config/gearbox.yaml")

    # -- parameters --------------------------------------------------------------------
    def _on_set_parameters(self, parameters):
        if not self._ready:
            return SetParametersResult(successful=True)
        changes, rtf = {}, None
        for p in parameters:
            if p.name in self._config_names:
                changes[p.name] = node_params.plain(p.value)
            elif p.name == "real_time_factor":
                rtf = float(p.value)
        if changes:
            base = self._pending or self._sim.config
            try:
                new = base.replace(changes)
            except ConfigError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
            frozen = [k for k in changed_parameters(self._sim.config, new)
                      if not k.startswith(LIVE_PARAMETERS)]
            if frozen:
                return SetParametersResult(
                    successful=False,
                    reason=f"cannot change {', '.join(frozen)} while running")
            if self._tables is not None and any(
                    k.startswith(TABLE_PARAMETERS)
                    for k in changed_parameters(self._sim.config, new)):
                self._tables.prefetch(new)
            self._pending = new
        if rtf is not None:
            self._set_real_time_factor(rtf)
        return SetParametersResult(successful=True)

    def _set_real_time_factor(self, rtf):
        now = time.monotonic_ns()
        published = self._sim.sample_index / self._sim.sample_rate
        if self._rtf > 0 and rtf > 0:
            lag = self._due(now) - published
            chunk = self._chunk_samples() / self._sim.sample_rate
            self._anchor_sim = self._due(now) if lag >= chunk else published
        else:
            self._anchor_sim = published
        self._anchor_wall, self._rtf = now, rtf
        self._timer.timer_period_ns = int(self._tick_period() * 1e9)
        self._timer.reset()
        self.get_logger().info(f"real_time_factor {rtf:g}")

    def _apply_pending(self):
        new, self._pending = self._pending, None
        index = self._sim.sample_index
        try:
            changed = self._sim.reconfigure(new)
        except Exception as exc:      # validated on set: only a model failing on it is left
            self.get_logger().error(f"change not applied, the run goes on unchanged: {exc}")
            return
        if not changed:
            return
        flat = node_params.flatten(self._sim.config.to_dict())
        items = [f"{k}={node_params.format_value(flat[k])}" for k in changed]
        self._revision += 1
        self._publish_scenario(items)
        self.get_logger().info(f"revision {self._revision} from sample {index}: "
                               f"{', '.join(items)}")
        if any(k == "simulation.chunk_duration" for k in changed) and self._rtf > 0:
            self._timer.timer_period_ns = int(self._tick_period() * 1e9)

    def _publish_scenario(self, changes):
        index = self._sim.sample_index
        stamp = self._run_start_ns + messages.sample_time_ns(index, self._sim.sample_rate)
        msg = messages.scenario_message(scenario_truth(self._sim.config, index), stamp,
                                        self._revision, changes, self._frame)
        self._scenario_pub.publish(msg)

    # -- pacing ------------------------------------------------------------------------
    def _applicable(self):
        """Return True if the pending change can be applied at the next boundary."""
        return self._pending is not None and (self._tables is None
                                              or self._tables.ready(self._pending))

    def _chunk_samples(self):
        """Return the length of the next chunk, samples."""
        return (self._pending if self._applicable() else self._sim.config).samples_per_chunk

    def _tick_period(self):
        if self._rtf <= 0:
            return FAST_PERIOD
        return max(1e-3, self._chunk_samples() / self._sim.sample_rate / self._rtf)

    def _due(self, now_ns):
        """Return the simulated time due at steady time ``now_ns``, s."""
        return self._anchor_sim + (now_ns - self._anchor_wall) * 1e-9 * self._rtf

    def _start(self, now):
        """Start the run at steady time ``now``: sample 0 is "now".

        Done on the first tick rather than at construction, so the time the process takes to
        start spinning (or waits for subscribers) does not make the first chunks late. The
        timer's ticks then fall on the chunks' due times. Scenario revision 0 goes out here.
        """
        self._started = True
        self._run_start_ns = 0 if self._sim_time else time.time_ns()
        self._anchor_wall, self._anchor_sim = now, 0.0
        self._diag_last = (now, 0.0, 0)
        self._publish_scenario([])

    def _waiting_for_subscribers(self):
        count = self._chunk_pubs[messages.ACCEL_TOPIC].get_subscription_count()
        return count < self._wait_for_subscribers

    def _acked(self):
        zero = Duration(seconds=0)
        return all(p.wait_for_all_acked(zero) for p in self._chunk_pubs.values())

    def _on_tick(self):
        if self._failed:
            return
        start = time.monotonic_ns()
        if not self._started:
            if not self._waiting_for_subscribers():
                self._start(start)
            return
        fs = self._sim.sample_rate
        if self._rtf <= 0:
            while time.monotonic_ns() - start < FAST_BUDGET * 1e9:
                if not self._may_publish(start) or not self._step():
                    return
            return
        period = self._tick_period()
        while True:
            now = time.monotonic_ns()
            end = (self._sim.sample_index + self._chunk_samples()) / fs
            late = (self._due(now) - end) / self._rtf      # wall s past its due time
            if late < -0.5 * period or not self._may_publish(now):
                return
            if late > self._chunk_samples() / fs / self._rtf:
                self._late += 1
            self._max_late = max(self._max_late, late)
            if not self._step():
                return
            if time.monotonic_ns() - start > period * 1e9:
                # still behind after a tick's worth of work: come back as soon as the
                # executor has served the rest (a timer would idle to its next period)
                self._catch_up.trigger()
                return

    def _may_publish(self, now):
        """Return True unless the reliable subscribers are too far behind (flow control).

        At most half the history depth of chunks may be unacknowledged: beyond that a slow
        reliable subscriber would lose chunks pushed out of the writer's history, so the node
        waits (and falls behind, reported) instead.
        """
        if self._acked():
            self._outstanding = 0
        elif self._outstanding >= self._ahead:
            self._waits += 1
            if self._wait_since is None:
                self._wait_since = now
            return False
        self._wait_since = None
        self._outstanding += 1
        return True

    def _step(self):
        """Apply pending changes, simulate and publish one chunk; False after a failure."""
        if self._applicable():
            self._apply_pending()
        t0 = time.perf_counter()
        try:
            chunk = self._sim.advance()
        except IntegrationError as exc:
            self._fail(str(exc))
            return False
        self._compute += time.perf_counter() - t0
        lines = [self._sim.config.sensors.encoder.lines_per_revolution] * 3
        for topic, msg in messages.chunk_messages(chunk, self._run_start_ns, self._frame,
                                                  lines):
            self._chunk_pubs[topic].publish(msg)
        self._chunks += 1
        end_ns = self._run_start_ns + messages.sample_time_ns(
            chunk.first_sample_index + chunk.n, chunk.sample_rate)
        if self._js_pub is not None and chunk.t_end >= self._js_next:
            self._publish_joint_state(chunk)
            self._js_next = max(self._js_next + 1.0 / self._js_rate, chunk.t_start)
        if self._clock_pub is not None:
            msg = ClockMsg()
            msg.clock.sec, msg.clock.nanosec = divmod(end_ns, 10 ** 9)
            self._clock_pub.publish(msg)
        return True

    def _publish_joint_state(self, chunk):
        msg = JointState()
        last = chunk.first_sample_index + chunk.n - 1
        ns = self._run_start_ns + messages.sample_time_ns(last, chunk.sample_rate)
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 10 ** 9)
        msg.header.frame_id = self._frame
        msg.name = [f"{s}_shaft" for s in chunk.shafts]
        msg.position = [float(v) for v in chunk.encoder_angle[:, -1]]
        msg.velocity = [float(v) for v in chunk.encoder_velocity[:, -1]]
        self._js_pub.publish(msg)

    def _fail(self, reason):
        self._failed = reason
        self._timer.cancel()
        self.get_logger().error(f"simulation stopped, nothing more is published: {reason}")
        self._publish_diagnostics()

    # -- diagnostics -------------------------------------------------------------------
    def pace(self):
        """Pacing statistics since the last diagnostics message.

        Returns
        -------
        dict
            ``target_real_time_factor``, ``achieved_real_time_factor`` (simulated s
            published per wall s over the window), ``lag`` (s of simulated time behind
            the schedule), ``late_chunks`` (published more than one chunk late, total),
            ``max_lateness`` (s, total), ``chunks``, ``sample_index``,
            ``compute_real_time_factor`` (simulated s per s spent integrating),
            ``flow_control_waits`` (ticks that waited for acknowledgements).
        """
        now = time.monotonic_ns()
        published = self._sim.sample_index / self._sim.sample_rate
        w0, s0, _ = self._diag_last
        wall = (now - w0) * 1e-9
        lag = (max(0.0, self._due(now) - published) if self._rtf > 0 and self._started
               else 0.0)
        return {
            "target_real_time_factor": self._rtf,
            "achieved_real_time_factor": (published - s0) / wall if wall > 0 else 0.0,
            "lag": lag, "late_chunks": self._late, "max_lateness": self._max_late,
            "chunks": self._chunks, "sample_index": self._sim.sample_index,
            "compute_real_time_factor": (published / self._compute if self._compute > 0
                                         else float("nan")),
            "flow_control_waits": self._waits,
        }

    def _publish_diagnostics(self):
        p = self.pace()
        now = time.monotonic_ns()
        chunk = self._chunk_samples() / self._sim.sample_rate
        if self._failed:
            level, text = DiagnosticStatus.ERROR, "stopped: integration failed"
        elif not self._started:
            count = self._chunk_pubs[messages.ACCEL_TOPIC].get_subscription_count()
            level = DiagnosticStatus.OK
            text = f"waiting for subscribers: {count} of {self._wait_for_subscribers}"
        elif self._wait_since is not None and now - self._wait_since > 1e9:
            level = DiagnosticStatus.WARN
            text = (f"stalled for {(now - self._wait_since) * 1e-9:.1f} s: a reliable "
                    f"subscriber has not acknowledged {self._outstanding} chunks (no chunk "
                    f"is dropped for it; lag {p['lag']:.3f} s): it is slow or frozen, or "
                    f"the DDS heartbeats are slow (see simulator_node.configure_dds)")
        elif p["lag"] > chunk:
            level = DiagnosticStatus.WARN
            text = (f"behind real time by {p['lag']:.3f} s ({p['lag'] / chunk:.1f} "
                    f"chunks): achieved x{p['achieved_real_time_factor']:.3f} of "
                    f"x{self._rtf:g}, {self._late} chunks late")
        elif self._late > self._diag_last[2]:
            level = DiagnosticStatus.WARN
            text = (f"{self._late - self._diag_last[2]} chunks published more than one "
                    f"chunk late in the last {(now - self._diag_last[0]) * 1e-9:.1f} s "
                    f"(max {self._max_late:.3f} s)")
        else:
            level = DiagnosticStatus.OK
            text = (f"as fast as subscribers allow: x{p['achieved_real_time_factor']:.2f}"
                    if self._rtf <= 0 else
                    f"on time: x{p['achieved_real_time_factor']:.3f} of x{self._rtf:g}")
        pace = DiagnosticStatus(level=level, name=f"{self.get_name()}: pace",
                                message=text, hardware_id="gearbox simulator",
                                values=key_values(p))
        health = self._sim.health()
        ok = health.get("finite", True) and not self._failed
        flat = {}
        for k, v in health.items():
            if isinstance(v, (list, tuple)):
                for i, x in enumerate(v):
                    flat[f"{k}[{i}]"] = x
            else:
                flat[k] = v
        integ = DiagnosticStatus(
            level=DiagnosticStatus.OK if ok else DiagnosticStatus.ERROR,
            name=f"{self.get_name()}: integration",
            message="state finite" if ok else (self._failed or "non-finite state"),
            hardware_id="gearbox simulator", values=key_values(flat))
        msg = DiagnosticArray(status=[pace, integ])
        msg.header.stamp = self.get_clock().now().to_msg()
        self._diag_pub.publish(msg)
        self._diag_last = (now, self._sim.sample_index / self._sim.sample_rate, self._late)


def configure_dds(environ=None):
    """Use :data:`FASTDDS_PROFILE` for this process unless the user chose a DDS profile.

    Call before ``rclpy.init`` (``main`` does; a process composing :class:`SimulatorNode`
    should too). Does nothing for another RMW than Fast DDS or when
    ``FASTRTPS_DEFAULT_PROFILES_FILE`` / ``FASTDDS_DEFAULT_PROFILES_FILE`` is set.

    Parameters
    ----------
    environ : dict, optional
        Environment to change (default ``os.environ``).

    Returns
    -------
    pathlib.Path or None
        The profile file now in use, or None if nothing was changed.
    """
    env = os.environ if environ is None else environ
    if env.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp") != "rmw_fastrtps_cpp":
        return None
    if env.get("FASTRTPS_DEFAULT_PROFILES_FILE") or env.get("FASTDDS_DEFAULT_PROFILES_FILE"):
        return None
    cache = Path(env.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "gearbox"
    path = cache / "fastdds-simulator.xml"
    try:
        if not path.is_file() or path.read_text() != FASTDDS_PROFILE:
            cache.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(FASTDDS_PROFILE)
            tmp.replace(path)
    except OSError:
        return None               # read-only home: default heartbeats (slower at rtf 0)
    env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(path)
    return path


def _add_arguments(parser):
    parser.add_argument("--scenario", metavar="NAME",
                        help="named scenario (sets the scenario parameter)")
    parser.add_argument("--config", metavar="FILE",
                        help="base configuration YAML (sets the config_file parameter)")


def main(argv=None, **node_kwargs):
    """Entry point of ``simulator``; returns the exit status.

    Parameters
    ----------
    argv : list of str, optional
        Arguments without the program name (default ``sys.argv[1:]``).
    **node_kwargs
        Passed to :class:`SimulatorNode` (e.g. ``simulation_factory``).
    """
    args, ros_args = lifecycle.parse(NODE_NAME, DESCRIPTION, argv, _add_arguments, EPILOG)
    overrides = list(node_kwargs.pop("parameter_overrides", []))
    if args.scenario:
        overrides.append(Parameter("scenario", value=args.scenario))
    if args.config:
        overrides.append(Parameter("config_file", value=args.config))
    configure_dds()
    return lifecycle.run_node(
        NODE_NAME, lambda: SimulatorNode(parameter_overrides=overrides, **node_kwargs),
        ros_args)


if __name__ == "__main__":
    sys.exit(main())

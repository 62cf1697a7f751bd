"""Benchmark of the simulator node: CPU at real time, highest real-time factor it sustains.

Runs the ``simulator`` executable as a child process (default scenario, 50 kHz) with a
subscriber to the three chunk topics in this process, and measures:

1. at ``real_time_factor`` 1: the child's CPU time (``/proc/<pid>/stat`` utime + stime) over a
   window after a warm-up, as % of one core (target <= 15 %), and the delivered sample rate;
2. at ``real_time_factor`` 0 (as fast as the subscriber acknowledges): the delivered simulated
   seconds per wall second over the window, i.e. the highest real-time factor sustained with a
   subscriber attached, with the node's and the subscriber's CPU;
3. a confirmation run at 80 % of that factor: paced at that rate, the node must deliver the
   target within 2 % and end less than 1 s behind - the factor is sustained, not a burst;
4. in this process, the cost per chunk of each stage (integration + sensors, the message build,
   the message build with the arrays packed by ``array.frombytes``, serialization).

Every run checks that the received sample indices have no gap.  Run:
``. ./env.sh && python benchmarks/bench_simulator_node.py [--window S] [--quick]``.
"""

import argparse
import os
import resource
import sys
import time

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.join(ROOT, "test"))
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("ROS_DOMAIN_ID", str(5 + os.getpid() % 90))

import rclpy  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from gearbox.msg import AccelerometerChunk, EncoderChunk, TachometerPulses  # noqa: E402

from gearbox_sim.interfaces import messages  # noqa: E402
from rosutil import spawn  # noqa: E402

TICKS = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid):
    """User + system CPU time of a process so far, s (from /proc/<pid>/stat)."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS


def own_cpu():
    """User + system CPU time of this process so far, s."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def measure(ctx, args, warmup, window):
    """Run the simulator with ``args``; return delivery and CPU numbers over ``window`` s."""
    node = rclpy.create_node("bench_probe", context=ctx)
    arrivals, first_idx, counts, diags = [], [], [], []

    def on_accel(msg):
        arrivals.append(time.monotonic())
        first_idx.append(msg.first_sample_index)
        counts.append(msg.sample_count)

    node.create_subscription(AccelerometerChunk, messages.ACCEL_TOPIC, on_accel, 100)
    node.create_subscription(EncoderChunk, messages.ENCODER_TOPIC, lambda m: None, 100)
    node.create_subscription(TachometerPulses, messages.TACH_TOPIC, lambda m: None, 100)
    node.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 10)
    executor = rclpy.executors.SingleThreadedExecutor(context=ctx)
    executor.add_node(node)
    out = {}
    with spawn("simulator", "--ros-args", "-p", "wait_for_subscribers:=1", *args) as proc:
        deadline = time.monotonic() + 60
        while not arrivals and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        t_start = time.monotonic()
        while time.monotonic() - t_start < warmup:
            executor.spin_once(timeout_sec=0.05)
        c0, p0, w0, k0 = cpu_seconds(proc.pid), own_cpu(), time.monotonic(), len(arrivals)
        while time.monotonic() - w0 < window:
            executor.spin_once(timeout_sec=0.05)
        c1, p1, w1, k1 = cpu_seconds(proc.pid), own_cpu(), time.monotonic(), len(arrivals)
    executor.shutdown()
    node.destroy_node()
    fs = 50000.0
    gaps = sum(1 for i in range(1, len(first_idx))
               if first_idx[i] != first_idx[i - 1] + counts[i - 1])
    delivered = (first_idx[k1 - 1] + counts[k1 - 1] - first_idx[k0 - 1] - counts[k0 - 1]) / fs
    wall = arrivals[k1 - 1] - arrivals[k0 - 1]
    out["node_cpu"] = 100.0 * (c1 - c0) / (w1 - w0)
    out["probe_cpu"] = 100.0 * (p1 - p0) / (w1 - w0)
    out["rtf"] = delivered / wall if wall > 0 else float("nan")
    out["samples_per_s"] = out["rtf"] * fs
    out["gaps"] = gaps
    out["chunks"] = k1 - k0
    pace = [s for m in diags[-2:] for s in m.status if s.name.endswith(": pace")]
    if pace:
        vals = {kv.key: kv.value for kv in pace[-1].values}
        out["late_chunks"] = int(vals.get("late_chunks", "0"))
        out["lag"] = float(vals.get("lag", "nan"))
        out["status"] = pace[-1].message
    return out


def breakdown(chunks=40):
    """Per-chunk cost of each stage of the node's work, in this process, ms.

    ``advance`` (integration + sensors), ``chunk_messages`` (the message build as the tree
    has it), the same build with the arrays packed by ``array.frombytes`` (what
    ``messages.chunk_messages`` would cost with that change), and the serialization that
    ``publish`` does.
    """
    import array

    import numpy as np
    from rclpy.serialization import serialize_message

    from gearbox_sim.config import load_config
    from gearbox_sim.simulation.driver import Simulation

    sim = Simulation(load_config())
    chunk = sim.advance()
    built = messages.chunk_messages(chunk, 0)
    for _, m in built:
        serialize_message(m)

    def packed(typecode, values):
        out = array.array(typecode)
        out.frombytes(np.ascontiguousarray(values, dtype=typecode).tobytes())
        return out

    def fast_build(c):
        msgs = messages.chunk_messages(
            type(c)(c.first_sample_index, c.sample_rate, np.zeros((12, 0)), np.zeros((3, 0)),
                    np.zeros((3, 0)), c.tach_times), 0)
        msgs[0][1].data = packed("f", c.accel)
        msgs[1][1].data = packed("d", np.concatenate([c.encoder_angle.ravel(),
                                                      c.encoder_velocity.ravel()]))
        return msgs

    stages = {"advance": lambda: sim.advance(),
              "chunk_messages": lambda: messages.chunk_messages(chunk, 0),
              "packed build": lambda: fast_build(chunk),
              "serialize (publish)": lambda: [serialize_message(m) for _, m in built]}
    out = {}
    for name, fn in stages.items():
        t0 = time.perf_counter()
        for _ in range(chunks):
            fn()
        out[name] = (time.perf_counter() - t0) / chunks * 1e3
    return out, 1e3 * chunk.n / chunk.sample_rate


def main(argv=None):
    """Run the measurements and print them side by side."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--window", type=float, default=10.0, help="measurement window, s")
    parser.add_argument("--warmup", type=float, default=3.0, help="warm-up before it, s")
    parser.add_argument("--quick", action="store_true", help="skip the confirmation run")
    args = parser.parse_args(argv)
    stages, chunk_ms = breakdown()
    ctx = rclpy.context.Context()
    rclpy.init(context=ctx)
    rows = []
    try:
        rt = measure(ctx, ["-p", "real_time_factor:=1.0"], args.warmup, args.window)
        rows.append(("real time (x1)", rt))
        fast = measure(ctx, ["-p", "real_time_factor:=0.0"], args.warmup, args.window)
        rows.append(("as fast as possible (x0)", fast))
        if not args.quick:
            target = max(1.0, round(0.8 * fast["rtf"], 1))
            conf = measure(ctx, ["-p", f"real_time_factor:={target}"], args.warmup,
                           args.window)
            rows.append((f"confirmation (x{target:g})", conf))
    finally:
        rclpy.try_shutdown(context=ctx)
    print(f"{'run':28s} {'rtf':>7s} {'samples/s':>10s} {'node CPU':>9s} {'probe CPU':>10s} "
          f"{'gaps':>5s} {'late':>5s}  status")
    for name, r in rows:
        print(f"{name:28s} {r['rtf']:7.3f} {r['samples_per_s']:10.0f} {r['node_cpu']:8.1f}% "
              f"{r['probe_cpu']:9.1f}% {r['gaps']:5d} {r.get('late_chunks', -1):5d}  "
              f"{r.get('status', '')}")
    print()
    print(f"per-chunk cost in this process (chunk = {chunk_ms:g} ms of signal):")
    for name, ms in stages.items():
        print(f"  {name:22s} {ms:7.3f} ms  {100 * ms / chunk_ms:5.1f} % of one core at x1")
    print(f"  chunk_messages / packed build = "
          f"{stages['chunk_messages'] / stages['packed build']:.0f}x")
    print()
    print(f"CPU at real time: {rt['node_cpu']:.1f} % of one core (target <= 15 %: "
          f"{'met' if rt['node_cpu'] <= 15.0 else 'NOT met'}), ratio to target "
          f"{rt['node_cpu'] / 15.0:.2f}")
    print(f"highest real-time factor with a subscriber attached: x{fast['rtf']:.2f}")
    if not args.quick:
        conf = rows[-1][1]
        # sustained: the paced run delivers its target (2 %) and ends less than 1 s behind
        held = conf["rtf"] >= 0.98 * target and conf.get("lag", 0.0) < 1.0
        print(f"paced at x{target:g}: delivered x{conf['rtf']:.3f}, final lag "
              f"{conf.get('lag', float('nan')):.3f} s: {'sustained' if held else 'NOT sustained'}"
              f" (late = published more than one chunk of wall time, {1e3 * 0.05 / target:.1f}"
              f" ms, after due: {conf.get('late_chunks', -1)})")
    return 0 if all(r["gaps"] == 0 for _, r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())

"""Recorder throughput without loss beside the publishers' rate; bringup executors.

The highest sustained recording rate without loss, side by side with the rate the publishers
can produce, and the comparison of the executors of ``bringup``.

Usage (after ``. ./env.sh``)::

    python benchmarks/bench_recorder.py                 # writer alone + publisher vs recorder
    python benchmarks/bench_recorder.py --bringup 10    # also bringup: single vs multi executor

Parts:

1. **writer alone**: :class:`gearbox_sim.bag.BagWriter` in this process (zstd, chunk 1 MiB),
   the simulator's chunk messages: what the disk + compression side sustains.
2. **publisher -> sink** and **publisher -> recorder**: a publisher process sends N messages
   flat out (reliable, keep-all: it is slowed by its reader, never overruns it) to (a) a sink
   process that only counts raw messages - the rate the publisher can produce to a Python
   subscriber - and (b) the ``recorder`` executable. The recorder's rate counts only if the bag
   then holds every message sent (checked); with keep-all readers that rate is the highest
   sustained rate without loss. Payloads: the simulator's chunk triple (accelerometers 120 kB,
   encoders 120 kB, tachometer) and a small 1 kB string message.
3. ``--bringup S``: ``bringup`` for S seconds with each executor: CPU seconds used, the
   simulator's pace (late chunks, worst lateness from its /diagnostics status recorded in the
   bag) and the recorder's drops.
"""

import argparse
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

#: the data rate of the simulator at real time (50 kHz, 50 ms chunks): messages/s, MB/s
SIM_RATE_NOTE = "simulator at real time, 50 kHz: 60 msg/s (3 per 50 ms chunk), ~4.8 MB/s"


def _chunk_messages(n_chunks, n=2500):
    from gearbox_sim.interfaces import messages
    from gearbox_sim.sensors.chunk import SensorChunk

    rng = np.random.default_rng(0)
    out = []
    for k in range(n_chunks):
        chunk = SensorChunk(
            first_sample_index=k * n, sample_rate=50000.0, accel=rng.normal(size=(12, n)),
            encoder_angle=rng.random((3, n)), encoder_velocity=rng.normal(size=(3, n)),
            tach_times=[np.array([(k * n + 5) / 5e4]), np.array([]), np.array([])])
        out.extend(messages.chunk_messages(chunk, 10**18))
    return out


def _payload(kind, count):
    """[(topic, CDR bytes, type)] of a payload kind."""
    from rclpy.serialization import serialize_message

    from gearbox_sim.interfaces import ros_types

    if kind == "chunks":
        msgs = _chunk_messages(count // 3)
    else:
        from std_msgs.msg import String
        msgs = [("/bench/small", String(data="x" * 1000)) for _ in range(count)]
    return [(t, serialize_message(m), ros_types.type_name_of(m)) for t, m in msgs]


# -- child processes -----------------------------------------------------------------------
def publisher(kind, count, wait):
    """Publish flat out once every topic has a subscriber; print the JSON report."""
    import rclpy
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    from gearbox_sim.interfaces import ros_types

    rclpy.init()
    node = rclpy.create_node("bench_pub")
    data = _payload(kind, count)
    qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
    pubs = {}
    for topic, _, type_name in data:
        if topic not in pubs:
            pubs[topic] = node.create_publisher(ros_types.message_class(type_name), topic, qos)
    deadline = time.monotonic() + wait
    while any(p.get_subscription_count() == 0 for p in pubs.values()):
        if time.monotonic() > deadline:
            print(json.dumps({"error": "no subscriber"}), flush=True)
            return 3
        time.sleep(0.02)
    time.sleep(0.3)
    t0 = time.monotonic()
    nbytes = 0
    blocked = 0
    for topic, raw, _ in data:
        while True:
            try:
                pubs[topic].publish(raw)
                break
            except rclpy._rclpy_pybind11.RCLError:
                # a keep-all writer whose history is full blocks up to its max_blocking_time
                # (100 ms), then fails: the reader is slower; wait and publish again
                blocked += 1
                time.sleep(0.001)
        nbytes += len(raw)
    elapsed = time.monotonic() - t0
    for p in pubs.values():
        p.wait_for_all_acked(rclpy.duration.Duration(seconds=60))
    print(json.dumps({"sent": len(data), "bytes": nbytes, "elapsed": elapsed,
                      "blocked": blocked}), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


def sink(kind, count, timeout):
    """Count raw messages of the payload's topics until ``count`` arrived; print JSON."""
    import rclpy
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    from gearbox_sim.interfaces import ros_types

    rclpy.init()
    node = rclpy.create_node("bench_sink")
    topics = ({"/gearbox/accelerometers": "gearbox/msg/AccelerometerChunk",
               "/gearbox/encoders": "gearbox/msg/EncoderChunk",
               "/gearbox/tachometer": "gearbox/msg/TachometerPulses"} if kind == "chunks"
              else {"/bench/small": "std_msgs/msg/String"})
    qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
    got = [0]
    times = []
    nbytes = [0]

    def cb(data):
        got[0] += 1
        nbytes[0] += len(data)
        times.append(time.monotonic())
    subs = [node.create_subscription(ros_types.message_class(t), name, cb, qos, raw=True)
            for name, t in topics.items()]
    deadline = time.monotonic() + timeout
    while got[0] < count and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    span = times[-1] - times[0] if len(times) > 1 else float("nan")
    print(json.dumps({"received": got[0], "span": span, "bytes": nbytes[0]}), flush=True)
    del subs
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


# -- measurements --------------------------------------------------------------------------
def _env():
    from gearbox_sim.ros.dds import configure_dds

    env = dict(os.environ)
    configure_dds(env)   # 10 ms heartbeats, as the simulator: acknowledgements come quickly
    env["PYTHONPATH"] = ROOT + os.pathsep + env.get("PYTHONPATH", "")
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env.setdefault("ROS_DOMAIN_ID", str(40 + os.getpid() % 50))
    return env


def _run_publisher(kind, count, env):
    out = subprocess.run([sys.executable, __file__, "--child", "publisher", kind, str(count)],
                         capture_output=True, text=True, env=env, timeout=600)
    lines = out.stdout.strip().splitlines()
    if out.returncode != 0 or not lines or "error" in lines[-1]:
        raise RuntimeError(f"publisher failed ({out.returncode}): {out.stdout[-500:]} "
                           f"{out.stderr[-2000:]}")
    return json.loads(lines[-1])


def bench_writer(count):
    """Measure the BagWriter alone: messages/s, MB/s and the compression ratio."""
    from gearbox_sim import bag

    data = _payload("chunks", count)
    tmp = tempfile.mkdtemp(prefix="bench-writer-")
    try:
        t0 = time.perf_counter()
        with bag.BagWriter(os.path.join(tmp, "b")) as w:
            for topic, raw, type_name in data:
                w.write(topic, raw, 10**18, type_name=type_name)
        dt = time.perf_counter() - t0
        size = sum(os.path.getsize(f) for f in bag.mcap_files(os.path.join(tmp, "b")))
    finally:
        shutil.rmtree(tmp)
    nbytes = sum(len(r) for _, r, _ in data)
    return len(data) / dt, nbytes / dt / 1e6, nbytes / size


def bench_pair(kind, count, env):
    """Measure publisher -> sink and publisher -> recorder; count what the bag holds."""
    from gearbox_sim import bag

    sink_p = subprocess.Popen([sys.executable, __file__, "--child", "sink", kind, str(count)],
                              stdout=subprocess.PIPE, text=True, env=env)
    pub = _run_publisher(kind, count, env)
    sink_out = json.loads(sink_p.communicate(timeout=120)[0].strip().splitlines()[-1])
    tmp = tempfile.mkdtemp(prefix="bench-rec-")
    path = os.path.join(tmp, "bag")
    regex = "^/(gearbox|bench)/"
    rec = subprocess.Popen([sys.executable, "-m", "gearbox_sim.nodes.recorder", "--ros-args",
                            "-p", f"output:={path}", "-p", f"regex:={regex}",
                            "-p", "discovery_period:=0.1", "-p", "status_period:=0.0",
                            "--log-level", "warn"], env=env)
    try:
        pub_rec = _run_publisher(kind, count, env)
        time.sleep(1.0)
        rec.send_signal(signal.SIGINT)
        rec.wait(timeout=120)
        log = [(m.log_time_ns, len(m.data)) for m in bag.read_messages(path)]
        recorded = {"received": len(log), "span": (log[-1][0] - log[0][0]) / 1e9,
                    "bytes": sum(n for _, n in log)}
    finally:
        if rec.poll() is None:
            rec.kill()
        shutil.rmtree(tmp, ignore_errors=True)
    return pub, sink_out, pub_rec, recorded


def bench_bringup(seconds, executor, env):
    """Run bringup with one executor: CPU s, wall s, simulator pace, recorder status."""
    from gearbox_sim import bag

    tmp = tempfile.mkdtemp(prefix="bench-bringup-")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    out = subprocess.run([sys.executable, "-m", "gearbox_sim.app.bringup", "--duration",
                          str(seconds), "--runs-dir", tmp, "--no-report", "--executor",
                          executor], capture_output=True, text=True, env=env, timeout=600)
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    try:
        folder = os.path.join(tmp, os.listdir(tmp)[0])
        pace, rec = {}, {}
        for m in bag.read_messages(os.path.join(folder, "bag"), ["/diagnostics"]):
            for st in m.decode().status:
                values = {kv.key: kv.value for kv in st.values}
                if st.name == "simulator: pace":
                    pace = values
                elif st.name.startswith("recorder"):
                    rec = values
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    assert out.returncode == 0, out.stderr[-2000:]
    return cpu, wall, pace, rec


def main(argv=None):
    """Run the benchmark; print the measured numbers side by side."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--messages", type=int, default=600,
                    help="messages per run (default 600: 200 chunk triples, 48 MB)")
    ap.add_argument("--bringup", type=float, default=0.0, metavar="S",
                    help="also run bringup S seconds with each executor")
    ap.add_argument("--child", nargs=3, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.child:
        role, kind, count = a.child
        return (publisher if role == "publisher" else sink)(kind, int(count), 60)
    env = _env()
    print(f"reference: {SIM_RATE_NOTE}")
    rate, mbs, ratio = bench_writer(a.messages)
    print(f"writer alone (BagWriter, zstd, in-process): {rate:8.0f} msg/s  {mbs:7.1f} MB/s "
          f"(compression ratio {ratio:.2f})")
    print("rates at the receiving end, first to last message; 'sent' = the publisher's own "
          "rate while the reader takes it")
    print(f"{'payload':8s} | {'publisher -> sink':>26s} | {'publisher -> recorder':>26s} | "
          f"recorded/sent | recorder/sink")
    for kind, count in (("chunks", a.messages), ("small", 10 * a.messages)):
        pub, sink_out, pub_rec, rec = bench_pair(kind, count, env)

        def rate(r):
            return (r["received"] - 1) / r["span"], r["bytes"] / r["span"] / 1e6
        r1, m1 = rate(sink_out)
        r2, m2 = rate(rec)
        lossless = rec["received"] == pub_rec["sent"] and sink_out["received"] == pub["sent"]
        print(f"{kind:8s} | {r1:9.0f} msg/s {m1:7.1f} MB/s | {r2:9.0f} msg/s {m2:7.1f} MB/s | "
              f"{rec['received']}/{pub_rec['sent']}{'' if lossless else ' LOSS'} | "
              f"{r2 / r1:.2f}")
    if a.bringup:
        print(f"bringup {a.bringup:g} s | CPU s | process wall s | CPU % of wall | achieved rtf "
              f"| late chunks | max lateness s | recorder dropped")
        for ex in ("single", "multi"):
            cpu, wall, pace, rec = bench_bringup(a.bringup, ex, env)
            print(f"{ex:>14s} | {cpu:5.1f} | {wall:5.1f} | {100 * cpu / wall:5.0f} % | "
                  f"{pace.get('achieved_real_time_factor', '?'):>8s} | "
                  f"{pace.get('late_chunks', '?'):>5s} | {pace.get('max_lateness', '?'):>8s} | "
                  f"{rec.get('dropped', '?')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

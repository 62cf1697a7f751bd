"""The Analyzer: SensorChunk stream in, per-gear indicator results out."""

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gearbox_diagnostics.pipeline.analysis import (DEFAULT_GEARS, Analyzer, GearSpec, chunk_arrays,
                                                   default_channels)
from gearbox_diagnostics.dsp.indicators import INDICATORS
from gearbox_diagnostics.dsp.tsa import SignalError
from gearbox_sim.sensors.chunk import SensorChunk

FS = 10000.0
SPEEDS = (20.0, 20.0 * 23 / 45, 20.0 * 23 / 45 * 25 / 47)   # rev/s of the three shafts


def bump(u, tooth, z, width=0.004, offset=DEFAULT_GEARS[0].tooth_offset):
    """A dip centred in tooth ``tooth``'s attribution window (last pitch of its contact)."""
    w = ((u % 1.0) - (tooth - 0.5 + offset) / z + 0.5) % 1.0 - 0.5
    return np.exp(-(w / width) ** 2)


def make_chunks(duration, size, crack_tooth=11, seed=0):
    """A stream like the simulator's: velocities with mesh tones, accelerations, pulses."""
    rng = np.random.default_rng(seed)
    n = int(duration * FS)
    t = np.arange(n) / FS
    revs = [f * t for f in SPEEDS]
    vel = np.vstack([
        2 * np.pi * SPEEDS[0] + 0.1 * np.cos(2 * np.pi * 23 * revs[0])
        - 0.05 * bump(revs[0], crack_tooth, 23),
        2 * np.pi * SPEEDS[1] + 0.1 * np.cos(2 * np.pi * 45 * revs[1])
        + 0.05 * np.cos(2 * np.pi * 25 * revs[1]),
        2 * np.pi * SPEEDS[2] + 0.1 * np.cos(2 * np.pi * 47 * revs[2])])
    vel = vel + 0.005 * rng.standard_normal(vel.shape)
    acc = 0.2 * rng.standard_normal((12, n))
    acc[0:4] += np.cos(2 * np.pi * 23 * revs[0])
    pulses = [np.arange(1, int(f * duration) + 1) / f + 3e-4 for f in SPEEDS]
    chunks = []
    for i in range(0, n, size):
        j = min(i + size, n)
        tach = [p[(p >= i / FS) & (p < j / FS)] for p in pulses]
        chunks.append(SensorChunk(i, FS, acc[:, i:j], np.zeros((3, j - i)), vel[:, i:j], tach))
    return chunks


def test_results_for_every_gear_and_channel():
    an = Analyzer(n_average=5)
    res = list(an.run(make_chunks(2.2, 1000)))
    chans = default_channels()
    seen = {(r.gear.gear, r.channel) for r in res}
    assert seen == {(g.gear, c) for g in DEFAULT_GEARS for c in chans[g.gear]}
    for r in res:
        assert set(r.indicators) == set(INDICATORS)
        assert r.revolutions == 5
        assert r.tsa.size % r.gear.teeth == 0
        d = r.to_dict(waveform=True)
        json.dumps(d, allow_nan=False)         # no NaN: undefined values are None
        assert all(v is not None or k in r.undefined for k, v in r.indicators.items())
    # shaft speeds recovered from the pulses
    for r in res:
        assert_allclose(r.shaft_speed, SPEEDS[("input", "intermediate", "output")
                                              .index(r.gear.shaft)], rtol=1e-9)


def test_crack_located_on_the_input_pinion_velocity():
    an = Analyzer(n_average=10)
    res = [r for r in an.run(make_chunks(1.2, 777))
           if r.gear.gear == 1 and r.channel == "input_velocity"]
    assert res
    for r in res:
        assert r.suspected_tooth == 11
        assert r.confidence > 0.8
        assert r.indicators["fm4"] > 3.0


def test_chunk_size_does_not_change_results():
    a = list(Analyzer(n_average=5).run(make_chunks(1.2, 1000)))
    b = list(Analyzer(n_average=5).run(make_chunks(1.2, 313)))
    assert len(a) == len(b) and a
    for x, y in zip(a, b):
        assert (x.gear, x.channel, x.index) == (y.gear, y.channel, y.index)
        assert_allclose(x.tsa, y.tsa, rtol=0, atol=1e-12)
        for k in INDICATORS:
            if x.indicators[k] is None:
                assert y.indicators[k] is None
            else:
                # identical waveforms to rounding; ratios of moments amplify it a little
                assert_allclose(x.indicators[k], y.indicators[k], rtol=1e-8, err_msg=k)


def test_gap_reported_in_results():
    chunks = make_chunks(2.2, 500)
    del chunks[10]
    an = Analyzer(n_average=5)
    res = list(an.run(chunks))
    c = an.counters["input"]
    assert c["gaps"] == 1 and c["missing_samples"] == 500
    assert c["dropped"]["gap"] >= 1
    assert sum(r.dropped for r in res if r.gear.gear == 1 and r.channel == "b1_x") >= 1


def test_custom_gear_table_and_channels():
    gears = (GearSpec(7, "input", 23, 1),)
    an = Analyzer(gears=gears, channels={7: ("b1_y",)}, n_average=5, points_per_rev=23 * 22)
    res = list(an.run(make_chunks(0.5, 1000)))
    assert res and all(r.gear.gear == 7 and r.channel == "b1_y" for r in res)
    assert all(r.tsa.size == 23 * 22 for r in res)


def test_tooth_offset_shifts_the_attribution():
    # the dip sits contact ratio - 1 (0.66) pitch into tooth 12's slot: offset 0 calls it
    # 12, the default 11
    plain = Analyzer(gears=(GearSpec(1, "input", 23, 1),), channels={1: ("input_velocity",)},
                     n_average=10)
    res = list(plain.run(make_chunks(1.2, 1000)))
    assert res and all(r.suspected_tooth == 12 for r in res)
    shifted = Analyzer(gears=(GearSpec(1, "input", 23, 1),), channels={1: ("input_velocity",)},
                       n_average=10, tooth_offset=DEFAULT_GEARS[0].tooth_offset)
    assert all(r.suspected_tooth == 11 for r in shifted.run(make_chunks(1.2, 1000)))


def test_frozen_baseline():
    an = Analyzer(n_average=3, baseline_records=2)
    res = [r for r in an.run(make_chunks(1.0, 1000))
           if r.gear.gear == 1 and r.channel == "input_velocity"]
    na4, _ = an.baselines(1, "input_velocity")
    assert len(res) >= 3 and na4.frozen and na4.records == 2


def test_bad_chunks_are_clear_errors():
    good = make_chunks(0.2, 1000)[0]
    an = Analyzer(n_average=5)
    ch, pulses = chunk_arrays(good)
    short = dict(ch, b1_x=ch["b1_x"][:-1])
    with pytest.raises(SignalError, match="unequal length"):
        an.feed_arrays(0, FS, short, pulses)
    nan = dict(ch, b2_y=np.where(np.arange(1000) == 5, np.nan, ch["b2_y"]))
    with pytest.raises(SignalError, match="'b2_y' holds NaN"):
        an.feed_arrays(0, FS, nan, pulses)
    with pytest.raises(SignalError, match="'b6_x' is not in the chunk"):
        an.feed_arrays(0, FS, {k: v for k, v in ch.items() if k != "b6_x"}, pulses)
    with pytest.raises(SignalError, match="no pulse times for shaft 'output'"):
        an.feed_arrays(0, FS, ch, {"input": [], "intermediate": []})
    with pytest.raises(SignalError, match="not a sensor chunk"):
        an.feed(object())
    bad = SensorChunk(0, FS, good.accel[:5], good.encoder_angle, good.encoder_velocity,
                      good.tach_times)
    with pytest.raises(SignalError, match="accel must have shape"):
        an.feed(bad)
    # nothing was fed: the stream still starts cleanly
    assert an.feed(good) == [] and an.counters["input"]["chunks"] == 1


def test_no_tachometer_gives_no_results():
    chunks = make_chunks(0.5, 1000)
    for c in chunks:
        c.tach_times = [np.array([]), np.array([]), np.array([])]
    an = Analyzer(n_average=5)
    assert list(an.run(chunks)) == []
    assert an.averagers["input"].last_pulse_time is None


def test_bad_configuration():
    with pytest.raises(SignalError, match="teeth"):
        GearSpec(1, "input", 2, 1)
    with pytest.raises(SignalError, match="tooth_offset"):
        GearSpec(1, "input", 23, 1, float("nan"))
    with pytest.raises(SignalError, match="unique"):
        Analyzer(gears=(GearSpec(1, "input", 23, 1), GearSpec(1, "output", 47, 2)))
    with pytest.raises(SignalError, match="no channels"):
        Analyzer(channels={1: ()})


def test_bad_pulses_of_one_shaft_change_no_shaft():
    good = make_chunks(0.3, 1000)
    an = Analyzer(n_average=5)
    an.feed(good[0])
    ch, pulses = chunk_arrays(good[1])
    pulses = dict(pulses, output=np.array([0.15, 0.12]))
    with pytest.raises(SignalError, match="shaft 'output'.*strictly increasing"):
        an.feed_arrays(1000, FS, ch, pulses)
    assert all(c["chunks"] == 1 for c in an.counters.values())
    an.feed(good[1])
    assert all(c["chunks"] == 2 and c["gaps"] == 0 for c in an.counters.values())


def test_baseline_accessors():
    from gearbox_diagnostics.dsp.indicators import TrendBaseline
    an = Analyzer(n_average=5)
    na4, nb4 = an.baselines(1, "input_velocity")
    assert na4.records == 0 and not na4.frozen
    an.set_baselines(1, "input_velocity", na4=TrendBaseline(variance=2.0))
    new, same = an.baselines(1, "input_velocity")
    assert new.frozen and new.mean_variance == 2.0 and same is nb4
    with pytest.raises(SignalError, match="no baselines"):
        an.baselines(9, "input_velocity")
    with pytest.raises(SignalError, match="TrendBaseline"):
        an.set_baselines(1, "input_velocity", nb4=3.0)


def test_restart_starts_every_shaft_with_data_again():
    chunks = make_chunks(2.2, 1000)
    idle = Analyzer(n_average=5)
    idle.restart()                                     # no data yet: nothing to restart
    assert all(c["restarts"] == 0 for c in idle.counters.values())
    an = Analyzer(n_average=5)
    first = [r for c in chunks[:6] for r in an.feed(c)]
    an.restart()
    assert all(c["restarts"] == 1 for c in an.counters.values())
    # the next chunk (sample 6000, not 0) starts the new streams as a fresh analyzer's first
    second = list(an.run(chunks[6:]))
    ref = list(Analyzer(n_average=5).run(chunks[6:]))
    assert first and second and len(second) == len(ref)
    for x, y in zip(second, ref):
        assert (x.gear, x.channel) == (y.gear, y.channel)
        assert_allclose(x.tsa, y.tsa, rtol=0, atol=0)
    assert all(c["gaps"] == 0 and c["rejected"] == 0 for c in an.counters.values())


def test_gear_layout_is_the_simulated_gearbox():
    """Gears 1..4 on input / intermediate / intermediate / output, meshes 1 1 2 2, bearings."""
    from gearbox_diagnostics.pipeline.analysis import GEAR_MESHES, GEAR_SHAFTS, SHAFT_BEARINGS

    assert GEAR_SHAFTS == ("input", "intermediate", "intermediate", "output")
    assert GEAR_MESHES == (1, 1, 2, 2)
    assert SHAFT_BEARINGS == {"input": (1, 2), "intermediate": (3, 4), "output": (5, 6)}
    assert [g.teeth for g in DEFAULT_GEARS] == [23, 45, 25, 47]

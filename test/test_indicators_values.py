"""Condition indicators against exact and published answers."""

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gearbox_diagnostics.dsp import indicators as ind
from gearbox_diagnostics.dsp import signals
from gearbox_diagnostics.dsp.indicators import TrendBaseline, UndefinedIndicator

TAU = 2 * np.pi


def test_gaussian_moments_fm4_m6a_m8a():
    # Zakrajsek 1993: FM4 ~ 3, M6A ~ 15, M8A ~ 105 for Gaussian noise. The difference
    # signal of Gaussian noise is Gaussian (a linear map). Sampling std of the normalised
    # k-th moment (delta method, unit variance): sqrt(24 / n), sqrt(6120 / n),
    # sqrt(1663200 / n). Tolerance 4 sigma, fixed seed.
    n = 23 * 2000
    x = np.random.default_rng(11).standard_normal(n)
    d = signals.difference(x, 23)
    for fn, ref, var in ((ind.fm4, 3.0, 24.0), (ind.m6a, 15.0, 6120.0),
                         (ind.m8a, 105.0, 1663200.0)):
        assert abs(fn(d) - ref) < 4.0 * np.sqrt(var / n), fn.__name__


def test_moments_of_a_sinusoid_are_exact():
    u = np.arange(1000) / 1000
    s = np.sin(TAU * 7 * u)
    # E sin^4 / (E sin^2)^2 = (3/8)/(1/4); sixth (5/16)/(1/8); eighth (35/128)/(1/16)
    assert_allclose(ind.fm4(s), 1.5, rtol=1e-12)
    assert_allclose(ind.m6a(s), 2.5, rtol=1e-12)
    assert_allclose(ind.m8a(s), 4.375, rtol=1e-12)
    assert_allclose(ind.kurtosis(s + 10.0), 1.5, rtol=1e-10)
    assert_allclose(ind.crest_factor(s), np.sqrt(2.0), rtol=1e-12)
    assert_allclose(ind.rms(5.0 + 2.0 * s), np.sqrt(2.0), rtol=1e-12)
    assert_allclose(ind.peak(5.0 + 2.0 * s), 2.0, rtol=1e-12)


def test_square_wave_kurtosis_is_one():
    x = np.r_[np.ones(50), -np.ones(50)]
    assert_allclose(ind.kurtosis(x), 1.0, rtol=1e-12)


def test_fm0_of_a_pure_mesh_tone_is_two():
    u = np.arange(2300) / 2300
    assert_allclose(ind.fm0(3.0 * np.cos(TAU * 23 * u), 23), 2.0, rtol=1e-12)
    # cos a + 0.5 cos 2a has max 1.5 at a = 0 and min -0.75 at cos a = -1/2: pp 2.25 over
    # the amplitude sum 1.5; the 100-point pitch grid misses the exact minimum by < 1e-3
    x = np.cos(TAU * 23 * u) + 0.5 * np.cos(TAU * 46 * u)
    assert_allclose(ind.fm0(x, 23), 1.5, rtol=1e-3)


def test_energy_ratio_and_sideband_level():
    u = np.arange(2300) / 2300
    b = 0.2
    x = np.cos(TAU * 23 * u) + b * np.cos(TAU * 7 * u)
    d = signals.difference(x, 23)
    reg = signals.regular(x, 23, sidebands=1)
    assert_allclose(ind.energy_ratio(d, reg), b, rtol=1e-12)
    s = 0.1
    y = np.cos(TAU * 23 * u) + s * np.cos(TAU * 22 * u) + s * np.cos(TAU * 24 * u)
    assert_allclose(ind.sideband_level(y, 23), 2 * s / np.sqrt((1 + 2 * s * s) / 2),
                    rtol=1e-12)


def test_na4_running_baseline():
    u = np.arange(1000) / 1000
    r1 = np.sin(TAU * 7 * u)               # variance 1/2, m4 3/8
    r2 = 2.0 * r1                          # variance 2,   m4 6
    base = TrendBaseline()
    assert_allclose(base.value(r1), 1.5, rtol=1e-12)          # one record: kurtosis
    assert_allclose(base.value(r2), 6.0 / 1.25 ** 2, rtol=1e-12)   # mean variance 1.25
    assert base.records == 2
    assert_allclose(base.mean_variance, 1.25, rtol=1e-12)


def test_na4_frozen_and_loaded_baseline():
    u = np.arange(1000) / 1000
    r1 = np.sin(TAU * 7 * u)
    frozen = TrendBaseline(freeze_after=1)
    frozen.value(r1)
    assert frozen.frozen
    # damage doubles the residual: NA4* grows as (2^4 m4) / (1/2)^2 = 16 * 1.5
    assert_allclose(frozen.value(2.0 * r1), 24.0, rtol=1e-12)
    loaded = TrendBaseline(variance=0.5)
    assert_allclose(loaded.value(2.0 * r1), 24.0, rtol=1e-12)
    with pytest.raises(ind.SignalError, match="variance"):
        TrendBaseline(variance=-1.0)
    with pytest.raises(ind.SignalError, match="freeze_after"):
        TrendBaseline(freeze_after=0)


def test_zero_variance_is_undefined_not_nan():
    with pytest.raises(UndefinedIndicator, match="zero variance"):
        ind.fm4(np.zeros(100))
    with pytest.raises(UndefinedIndicator, match="zero variance"):
        ind.kurtosis(np.full(100, 7.0))
    with pytest.raises(UndefinedIndicator, match="zero variance"):
        TrendBaseline().value(np.ones(64))
    # a purely tooth-periodic average: difference and residual vanish to rounding
    u = np.arange(2300) / 2300
    x = 120.0 + np.cos(TAU * 23 * u)
    out = ind.gear_indicators(x, 23)
    for name in ("fm4", "m6a", "m8a", "na4"):
        assert out.values[name] is None
        assert "zero variance" in out.undefined[name]
    assert out.suspected_tooth is None and out.confidence == 0.0
    assert_allclose(out.values["fm0"], 2.0, rtol=1e-12)
    json.dumps(out.values, allow_nan=False)   # no NaN anywhere
    const = ind.gear_indicators(np.full(2300, 3.0), 23)
    assert const.values["rms"] == 0.0 and const.values["peak"] == 0.0
    rest = set(ind.INDICATORS) - {"rms", "peak"}
    assert all(const.values[k] is None for k in rest)
    assert set(const.undefined) == rest | {"suspected_tooth"}


def test_gear_indicators_complete_and_finite():
    rng = np.random.default_rng(5)
    u = np.arange(2300) / 2300
    x = np.cos(TAU * 23 * u) + 0.05 * rng.standard_normal(u.size)
    out = ind.gear_indicators(x, 23)
    assert tuple(out.values) == ind.INDICATORS
    assert all(np.isfinite(v) for v in out.values.values())
    assert 1 <= out.suspected_tooth <= 23 and 0.0 <= out.confidence <= 1.0
    # NA4 with a fresh baseline is the residual kurtosis; NB4 the envelope kurtosis
    assert_allclose(out.values["na4"], ind.kurtosis(out.residual), rtol=1e-12)
    assert_allclose(out.values["nb4"], out.values["envelope_kurtosis"], rtol=1e-12)


def test_suspected_tooth_from_residual_and_phase():
    z, p = 23, 2300
    u = np.arange(p) / p
    for tooth in (1, 11, 23):
        centre = (tooth - 0.5) / z
        w = (u - centre + 0.5) % 1.0 - 0.5
        bump = np.exp(-(w / 0.004) ** 2)
        x = np.cos(TAU * z * u + 0.3 * bump) * (1 - 0.2 * bump)
        out = ind.gear_indicators(x, z)
        assert out.suspected_tooth == tooth
        assert out.confidence > 0.8


def test_tooth_windows():
    z, p = 23, 230
    v = np.zeros(p)
    v[105] = 1.0                              # point 105: x = 10.5 pitches, tooth 11's slot
    assert np.flatnonzero(ind.tooth_windows(v, z)).tolist() == [10]
    # contact windows of 1.6 pitches: teeth 10 (entered at x = 9) and 11 hold it
    assert np.flatnonzero(ind.tooth_windows(v, z, contact_ratio=1.6)).tolist() == [9, 10]
    # offset 0.6: tooth k's window starts 0.6 pitch after its entry
    assert np.flatnonzero(ind.tooth_windows(v, z, offset=0.6)).tolist() == [9]
    assert_allclose(ind.tooth_windows(np.ones(p), z, offset=0.37), 10.0)   # windows tile
    with pytest.raises(ind.SignalError, match="contact_ratio"):
        ind.tooth_windows(v, z, contact_ratio=0.5)


def test_noise_gives_low_confidence():
    rng = np.random.default_rng(2)
    confs = [ind.suspected_tooth(signals.residual(rng.standard_normal(2300), 23), 23)[1]
             for _ in range(20)]
    # largest of 23 chi-square shares against the next largest away from it: ~0.05 typical
    assert max(confs) < 0.4
    assert all(0.0 <= c <= 1.0 for c in confs)


def test_bad_indicator_input():
    with pytest.raises(ind.SignalError, match="non-finite"):
        ind.rms(np.r_[1.0, np.nan, 2.0])
    with pytest.raises(ind.SignalError, match="1-D"):
        ind.kurtosis(np.ones((3, 3)))
    with pytest.raises(UndefinedIndicator, match="FM0"):
        ind.fm0(np.cos(TAU * 5 * np.arange(230) / 230), 23)

"""Profile and pitch errors: stated maximum, periodicity, shapes (eqs. [2], [3], [5])."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gearbox_sim.model import tooth_errors as te
from gearbox_sim.config import load_config
from gearbox_sim.model.mesh import build_mesh_tables


@pytest.mark.parametrize("scenario, peak", [("healthy-10um", 10e-6), ("crack-20um", 20e-6)])
def test_combined_error_has_stated_maximum(scenario, peak):
    cfg = load_config(scenario=scenario)
    for k in range(2):
        period = te.hunting_period(cfg, k)
        theta = np.linspace(0.0, period, 400001)
        e = te.combined_error(cfg, k, theta)
        # a 400k-point grid reaches the refined maximum to well within 1e-4 relative
        assert_allclose(np.abs(e).max(), peak, rtol=1e-4)
        assert np.abs(e).max() <= peak * (1 + 1e-9)


def test_zero_error_is_zero():
    cfg = load_config(scenario="crack")
    assert np.all(te.pitch_error_coefficients(cfg) == 0)
    assert np.all(te.profile_error(cfg, 0, np.linspace(0, 7, 50)) == 0)
    assert all(np.all(t.profile_error == 0) for t in build_mesh_tables(cfg))


def test_periodicity():
    cfg = load_config(scenario="healthy-10um")
    theta = np.linspace(0, 2 * np.pi, 997)
    for k, (a, b) in enumerate(te.MESH_GEARS):
        z1, z2 = cfg.gears.teeth[a], cfg.gears.teeth[b]
        e = te.profile_error(cfg, k, theta)
        # profile error: one period per tooth (rounding of sin at large arguments only)
        assert_allclose(te.profile_error(cfg, k, theta + 2 * np.pi / z1), e, atol=1e-18)
        assert np.abs(te.profile_error(cfg, k, theta + np.pi / z1) - e).max() > 1e-7
        coef = te.pitch_error_coefficients(cfg)
        p = te.pitch_error(coef[a], theta)
        assert_allclose(te.pitch_error(coef[a], theta + 2 * np.pi), p, atol=1e-18)
        assert np.abs(te.pitch_error(coef[a], theta + np.pi) - p).max() > 1e-7
        # combined error: repeats after the hunting period, not after one pinion revolution
        period = te.hunting_period(cfg, k)
        assert_allclose(period, 2 * np.pi * z2, rtol=1e-15)   # 23/45 and 25/47 are coprime
        c = te.combined_error(cfg, k, theta)
        assert_allclose(te.combined_error(cfg, k, theta + period), c, atol=1e-15)
        assert np.abs(te.combined_error(cfg, k, theta + 2 * np.pi) - c).max() > 1e-7


def test_amplitudes_follow_relative_shape():
    cfg = load_config(scenario="healthy-20um")
    coef = te.pitch_error_coefficients(cfg)
    prof = te.profile_error_amplitudes(cfg)
    assert coef.shape == (4, 3) and prof.shape == (4, 3)
    scales = te.mesh_error_scales(cfg)
    rel_p = np.asarray(cfg.errors.pitch_relative)
    rel_f = np.asarray(cfg.errors.profile_relative)
    for g in range(4):
        assert_allclose(coef[g], rel_p[g] * scales[g // 2], rtol=1e-15)
        assert_allclose(prof[g], rel_f[g] * scales[g // 2], rtol=1e-15)
    # twice the maximum, twice the amplitudes
    half = te.pitch_error_coefficients(load_config(scenario="healthy-10um"))
    assert_allclose(coef, 2 * half, rtol=1e-9)


def test_table_profile_error_matches_eq2():
    cfg = load_config(scenario="healthy-10um")
    for k, t in enumerate(build_mesh_tables(cfg)):
        a, b = te.MESH_GEARS[k]
        amp = te.profile_error_amplitudes(cfg)
        z = cfg.gears.teeth[a]
        expect = sum((amp[a, h] + amp[b, h]) * np.sin((h + 1) * z * t.angle) for h in range(3))
        assert_allclose(t.profile_error, expect, rtol=1e-12, atol=1e-20)

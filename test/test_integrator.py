"""Compiled chunked integrator: chunking, convergence order, stability and NaN errors, loader."""

import ctypes
import os

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gearbox_sim.model import dynamics, linear

from gearbox_sim.kernel import integrator
from gearbox_sim.errors import GearboxError, IntegrationError
from test_dynamics_support import synthetic_model


@pytest.fixture(scope="module")
def model():
    """Synthetic model with friction, profile and pitch errors (every kernel branch)."""
    return synthetic_model(mu=0.06, profile=3e-6, pitch=4e-6)


@pytest.mark.parametrize("energy", [False, True])
def test_chunked_run_equals_one_run(model, energy):
    """N chunks of any sizes give the same samples and end state bit for bit."""
    x0 = linear.static_equilibrium(model)
    one = integrator.Integrator(model, x0, 1e-5, 2, energy=energy)
    ref = one.advance(3000)
    many = integrator.Integrator(model, x0, 1e-5, 2, energy=energy)
    parts = [many.advance(n) for n in (1, 0, 499, 7, 1493, 1000)]
    assert np.array_equal(np.hstack([p.state for p in parts]), ref.state)
    assert np.array_equal(np.hstack([p.bearing_accel for p in parts]), ref.bearing_accel)
    assert np.array_equal(many.state, one.state)
    assert many.step_index == one.step_index == 6000
    assert [p.first_sample_index for p in parts] == [0, 1, 1, 500, 507, 2000]
    if energy:
        assert many.work == one.work


def test_sample_accelerations_are_the_rhs(model):
    """The bearing accelerations of each sample are the model's at that sample's state.

    Rows follow chunk.ACCEL_CHANNELS (b1_x, b1_y, b2_x, ...), i.e. integrator.ACCEL_DOF.
    """
    from gearbox_sim.sensors.chunk import ACCEL_CHANNELS
    assert [dynamics.STATE_ORDER[d] for d in integrator.ACCEL_DOF] == [
        c.replace("b", "xb").replace("_x", "") if c.endswith("_x")
        else c.replace("b", "yb").replace("_y", "") for c in ACCEL_CHANNELS]
    x0 = linear.static_equilibrium(model)
    it = integrator.Integrator(model, x0, 2e-5, 1)
    out = it.advance(200)
    for i in (0, 57, 199):
        acc = integrator.kernel_rhs(model, i * 2e-5, out.state[:, i])[26 + np.array(
            integrator.ACCEL_DOF)]
        assert_allclose(out.bearing_accel[:, i], acc, rtol=1e-15, atol=0)   # same code path


def test_rk4_fourth_order_convergence():
    """Halving the step divides the error by ~16 (classical RK4) on a smooth test model.

    The real mesh tables are piecewise linear, whose kinks limit the order; a constant
    stiffness table makes the problem smooth so the order itself is tested.
    """
    m = synthetic_model()
    flat = dynamics.Model(**{**m.__dict__, "table12": np.tile(m.table12.mean(axis=0), (2, 1)),
                             "table34": np.tile(m.table34.mean(axis=0), (2, 1))})
    x0 = linear.static_equilibrium(flat)
    x0[26 + 14] += 0.05                   # kick bearing 1 so every mode is excited
    x0[26 + 1] += 1.0
    ends = {}
    for h, sps in ((4e-5, 1), (2e-5, 2), (1e-5, 4), (2.5e-6, 16)):
        it = integrator.Integrator(flat, x0, h, sps)
        it.advance(500)
        ends[h] = it.state
    ref = ends[2.5e-6]
    e1 = np.max(np.abs(ends[4e-5] - ref)[26:])
    e2 = np.max(np.abs(ends[2e-5] - ref)[26:])
    e3 = np.max(np.abs(ends[1e-5] - ref)[26:])
    # 2^4 = 16 in the asymptotic range; +-40 % for the pre-asymptotic top mode
    assert 10 < e1 / e2 < 24 and 10 < e2 / e3 < 24


def test_too_large_step_is_refused(model):
    """A step above the linearised model's RK4 limit raises IntegrationError with the numbers."""
    x0 = linear.static_equilibrium(model)
    h_max, f_top = linear.max_stable_step(model)
    with pytest.raises(IntegrationError, match=r"stability limit .*Hz"):
        integrator.Integrator(model, x0, 1.05 * h_max, 1)
    integrator.Integrator(model, x0, 0.95 * h_max, 1)          # just below: accepted


def test_non_finite_state_is_an_error(model):
    """An unstable run stops with IntegrationError, keeping the last finite sample."""
    x0 = linear.static_equilibrium(model)
    it = integrator.Integrator(model, x0, 2e-5, 1)
    it.advance(10)
    it.time_step = 3e-4                                        # forced past the stability check
    it.set_model(model, check=False)
    with pytest.raises(IntegrationError, match="stopped being finite after sample"):
        for _ in range(100):
            it.advance(1000)
    assert np.all(np.isfinite(it.state))
    assert it.sample_index >= 10
    assert it.step_index == it.sample_index                   # one step per sample


def test_initial_state_checked(model):
    """A NaN or a wrongly sized start state is refused."""
    x0 = linear.static_equilibrium(model)
    x0[3] = np.nan
    with pytest.raises(IntegrationError):
        integrator.Integrator(model, x0, 2e-5, 1)
    with pytest.raises(IntegrationError):
        integrator.Integrator(model, x0[:50], 2e-5, 1)


def test_compile_cache_and_missing_compiler(tmp_path, monkeypatch):
    """The fallback build caches by source hash; without a compiler the error says so."""
    path = integrator.compile_kernel(cache_dir=tmp_path)
    assert path.is_file() and path.parent.parent == tmp_path
    mtime = path.stat().st_mtime_ns
    assert integrator.compile_kernel(cache_dir=tmp_path) == path
    assert path.stat().st_mtime_ns == mtime                   # reused, not rebuilt
    lib = ctypes.CDLL(str(path))
    assert lib.gk_nparam() == integrator.NPARAM and lib.gk_nout() == integrator.NOUT
    assert lib.gk_version() == integrator.KERNEL_VERSION
    blocked = tmp_path / "file"
    blocked.write_text("")
    with pytest.raises(GearboxError, match="cannot write the kernel cache"):
        integrator.compile_kernel(cache_dir=blocked / "sub")      # a file is in the way
    monkeypatch.setenv("CC", "no-such-compiler-xyz")
    with pytest.raises(GearboxError, match="no C compiler"):
        integrator.compile_kernel(cache_dir=tmp_path / "other")


def test_stale_library_is_skipped(tmp_path, monkeypatch):
    """An installed library of another version is passed over for the source build."""
    src = tmp_path / "old.c"
    src.write_text("int gk_version(void) { return 1; }\n"
                   "int gk_nout(void) { return 64; }\nint gk_nparam(void) { return 49; }\n")
    old = integrator.compile_kernel(source=src, cache_dir=tmp_path / "c")
    prefix = tmp_path / "prefix"
    (prefix / "lib").mkdir(parents=True)
    os.replace(old, prefix / "lib" / integrator.LIB_NAME)
    with pytest.raises(GearboxError, match="version/layout"):
        integrator._bind(prefix / "lib" / integrator.LIB_NAME)
    monkeypatch.setattr(integrator, "_LIB", None)
    monkeypatch.delenv("GEARBOX_KERNEL_LIB", raising=False)
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(prefix))
    lib = integrator.load_kernel()
    assert lib.path != str(prefix / "lib" / integrator.LIB_NAME)
    assert lib.gk_version() == integrator.KERNEL_VERSION


def test_env_library_must_exist(monkeypatch):
    """GEARBOX_KERNEL_LIB naming a missing file is a clear error, not a fallback."""
    monkeypatch.setattr(integrator, "_LIB", None)
    monkeypatch.setenv("GEARBOX_KERNEL_LIB", os.path.join("/nonexistent", "lib.so"))
    with pytest.raises(GearboxError, match="GEARBOX_KERNEL_LIB"):
        integrator.load_kernel()


def test_next_kinks_of_a_rectangular_wave():
    """Kinks are both ends of every jump cell; next[i] is the first one after cell i."""
    from test_dynamics_support import synthetic_table
    table = synthetic_table("mesh12", 23, 45, points_per_tooth=100).kernel_columns()
    nxt = integrator.next_kinks(table)
    k = table[:, 0]
    n = k.size
    jumps = np.nonzero(np.roll(k, -1) != k)[0]             # exact steps of the synthetic table
    assert jumps.size == 2 * 23
    kinks = np.unique(np.concatenate([jumps, (jumps + 1) % n]))
    for i in (0, 1, 37, 59, 60, 61, n - 1):
        later = kinks[kinks > i]
        expect = later[0] if later.size else kinks[0] + n
        assert nxt[i] == expect
    assert np.all((nxt > np.arange(n)) & (nxt <= np.arange(n) + n))
    flat = np.tile(table.mean(axis=0), (50, 1))
    assert np.all(integrator.next_kinks(flat) >= 10 * 50)   # no kinks: never split


def test_splitting_at_kinks_restores_accuracy():
    """On the real tables the split step is several times more accurate than the plain one.

    Reference: the split RK4 at 1/8 of the step (converged to < 1e-3 of these errors; the
    benchmark checks the 20 us step against scipy DOP853 at rtol 1e-10).
    """
    from gearbox_sim.config import load_config
    model = dynamics.model_from_config(load_config())
    x0 = linear.static_equilibrium(model)
    n = 1000                                                    # 20 ms at 50 kHz
    ref = integrator.Integrator(model, x0, 2.5e-6, 8).advance(n).state[27]
    err = {}
    for split in (False, True):
        w = integrator.Integrator(model, x0, 2e-5, 1, split_at_kinks=split).advance(n).state[27]
        err[split] = np.sqrt(np.mean((w - ref) ** 2)) / np.std(ref)
    # measured: 0.47 % -> 0.055 % of the pinion-speed std; at least a factor 4 required
    assert err[True] < err[False] / 4
    assert err[True] < 1e-3

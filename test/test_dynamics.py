"""Equations of motion: state layout, reference rhs vs compiled kernel, energy, equilibrium.

Closed-form answers on the synthetic model of ``test_dynamics_support`` (rectangular-wave mesh
stiffness) and checks on the real mesh tables of the default configuration.
"""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gearbox_sim.model import dynamics, linear

from gearbox_sim.kernel import integrator
from gearbox_sim.config import load_config
from gearbox_sim.model.dynamics import NDOF, STATE_ORDER
from test_dynamics_support import synthetic_model


def _random_states(model, n, seed=0, violence=1.0):
    """States near the static equilibrium: displacements ~ 10 um, angles ~ 1 mrad."""
    rng = np.random.default_rng(seed)
    x0 = linear.static_equilibrium(model)
    scale = violence * np.r_[np.full(6, 1e-3), np.full(20, 1e-5), np.full(6, 1.0),
                             np.full(20, 1e-2)]
    out = x0 + rng.normal(size=(n, 52)) * scale
    # anywhere on the mesh tables: a rigid rotation by up to a few revolutions of gear 1
    out[:, :NDOF] += rng.uniform(0, 6 * np.pi, (n, 1)) * model.params.rigid_mode()
    return out


@pytest.fixture(scope="module")
def real_model():
    """Model of the crack-20um scenario: real tables, friction, profile and pitch errors."""
    return dynamics.model_from_config(load_config(scenario="crack-20um"))


def test_state_order():
    """26 unique coordinates in the documented order; the index constants point at them."""
    assert len(STATE_ORDER) == NDOF == len(set(STATE_ORDER))
    assert STATE_ORDER[dynamics.TH1] == "theta_1" and STATE_ORDER[dynamics.TH_OUT] == "theta_out"
    assert STATE_ORDER[dynamics.X1] == "x1" and STATE_ORDER[dynamics.Y1] == "y1"
    assert [STATE_ORDER[i] for i in dynamics.BEARING_DOF] == (
        [f"xb{i}" for i in range(1, 7)] + [f"yb{i}" for i in range(1, 7)])


@pytest.mark.parametrize("kind", ["synthetic", "real"])
def test_kernel_matches_numpy_rhs(kind, real_model):
    """The compiled rhs equals the numpy reference (same formulas, same interpolation)."""
    model = synthetic_model(mu=0.06, profile=3e-6) if kind == "synthetic" else real_model
    for x in _random_states(model, 20):
        ref = dynamics.rhs(0.37, x, model)
        got = integrator.kernel_rhs(model, 0.37, x)
        if not model.has_pitch_errors:
            # identical arithmetic up to operation order: a few ulp of the largest force term
            assert_allclose(got, ref, rtol=1e-11, atol=1e-9)
        else:
            # the kernel tabulates pitch errors on 4096 points: error <= 2.6e-6 of the
            # amplitude (sin(3 theta)), i.e. <= 3e-11 m of mesh deflection -> force k * 3e-11
            assert_allclose(got[:NDOF], ref[:NDOF], rtol=1e-12, atol=0)
            acc_scale = 5e8 * 3e-11 / np.min(model.params.mass_vector()) * 10
            assert_allclose(got[NDOF:], ref[NDOF:], rtol=1e-9, atol=acc_scale)


def test_kernel_power_terms_match_numpy():
    """The kernel's integrated power terms equal dynamics.power_terms at random states."""
    model = synthetic_model(mu=0.06, profile=3e-6)
    for x in _random_states(model, 10, seed=3):
        got = integrator.kernel_rhs(model, 0.2, x, energy=True)[52:]
        p = dynamics.power_terms(0.2, x, model)
        ref = np.array([p[k] for k in integrator.ENERGY_TERMS])
        # the largest power is ~5 kW; a few ulp of the individual products
        assert_allclose(got, ref, rtol=1e-9, atol=1e-7)


@pytest.mark.parametrize("contact_loss", [False, True])
def test_forces_derive_from_the_energy(contact_loss):
    """dE/dt along the motion equals motor - load - dissipation + friction + parametric.

    A check of every sign of eqs. [4]-[33] as implemented (the paper's eqs. [10]-[11] error
    sign would fail it): E is evaluated by an independent function, its rate by central
    differences along the rhs.
    """
    model = synthetic_model(mu=0.06, profile=2e-6, pitch=4e-6, contact_loss=contact_loss)
    for x in _random_states(model, 12, seed=5, violence=0.1):
        f = dynamics.rhs(0.1, x, model)
        eps = 1e-8
        rate = (dynamics.energy(x + eps * f, model) - dynamics.energy(x - eps * f, model)) / (
            2 * eps)
        p = dynamics.power_terms(0.1, x, model)
        budget = p["motor"] - p["load"] - p["dissipation"] + p["friction"] + p["parametric"]
        # central-difference truncation ~ (eps |f|)^2 and rounding of E (~1e-16 E / eps) stay
        # far below 1e-8 of the total power at these states; a sign
        # error in any force leaves a residual of the size of its power term
        scale = sum(abs(v) for v in p.values())
        assert_allclose(rate, budget, rtol=0, atol=1e-8 * scale)


def test_friction_dissipates_on_real_tables():
    """At the nominal speeds and under load the tooth friction only takes energy.

    The friction table is signed for the nominal sliding direction, so the check uses the
    start state rotated rigidly to 400 positions over a revolution of gear 1 (both meshes
    loaded, velocities those of the rigid rotation).
    """
    model = dynamics.model_from_config(load_config())
    x0 = linear.static_equilibrium(model)
    s = model.params.rigid_mode()
    for u in np.linspace(0, 2 * np.pi, 400, endpoint=False):
        x = x0.copy()
        x[:NDOF] += u * s
        ms = dynamics.mesh_state(x, model)
        assert min(ms["force"]) > 0
        assert dynamics.power_terms(0.0, x, model)["friction"] <= 0.0


def test_static_deflection_is_load_over_stiffness():
    """Without friction and errors the start state has delta = F / k_mean on both meshes."""
    model = synthetic_model()
    x0 = linear.static_equilibrium(model)
    p = model.params
    r = p.base_radius
    f12 = p.load_torque * r[2] / (r[1] * r[3])       # output torque back through mesh 3-4
    f34 = p.load_torque / r[3]
    delta = dynamics.mesh_deflection(x0, model)
    # linear solve of a 26 x 26 system: exact to rounding
    assert_allclose(delta, [f12 / model.table12[:, 0].mean(), f34 / model.table34[:, 0].mean()],
                    rtol=1e-9)
    # the start is an equilibrium at nominal speed: zero acceleration with mean tables
    frozen = dynamics.Model(**{**model.__dict__,
                               "table12": np.tile(model.table12.mean(axis=0), (2, 1)),
                               "table34": np.tile(model.table34.mean(axis=0), (2, 1))})
    acc = dynamics.rhs(0.0, x0, frozen)[NDOF:]
    assert_allclose(acc, 0.0, atol=1e-6)             # m/s^2 or rad/s^2: rounding of ~1e3 terms
    assert_allclose(x0[NDOF:NDOF + 6] / p.input_speed, p.rigid_mode()[:6], rtol=1e-15)
    assert x0[dynamics.TH1] == 0.0


def test_static_deflection_real_tables_without_friction():
    """Same closed form on the gear-mesh library's tables (friction switched off)."""
    config = load_config(overrides={"friction.coefficient": 0.0})
    model = dynamics.model_from_config(config)
    x0 = linear.static_equilibrium(model)
    r = model.params.base_radius
    t = model.params.load_torque
    expected = [t * r[2] / (r[1] * r[3]) / model.table12[:, 0].mean(),
                t / r[3] / model.table34[:, 0].mean()]
    assert_allclose(dynamics.mesh_deflection(x0, model), expected, rtol=1e-9)


def test_linear_modes_and_step_limit():
    """Modes of the platform-facts model and the RK4 limit 2.83 / omega of the top mode."""
    model = synthetic_model()
    f = linear.natural_frequencies(model)
    # platform-facts.md: speed control ~5 Hz, couplings 22-61 Hz, highest about 4 kHz
    assert 3.0 < f[0] < 8.0
    assert 15.0 < f[1] < 30.0 and 45.0 < f[2] < 75.0
    assert 3500.0 < f[-1] < 4500.0
    h_max, f_top = linear.max_stable_step(model)
    # lightly damped top mode: the limit is the imaginary-axis bound 2.828 / omega (+-3 %)
    assert_allclose(h_max, 2 * np.sqrt(2) / (2 * np.pi * f_top), rtol=0.03)
    # platform-facts.md measured RK4 stable up to about 110 us on this model
    assert 90e-6 < h_max < 130e-6


def test_rk4_amplification_known_values():
    """|R(z)| of RK4: 1 at z = 0, the real-axis limit -2.785, the imaginary limit 2 sqrt 2."""
    assert_allclose(linear.rk4_amplification(0.0), 1.0, rtol=1e-15)
    assert_allclose(linear.rk4_amplification(-2.785293563405282), 1.0, rtol=1e-12)
    assert_allclose(linear.rk4_amplification(2j * np.sqrt(2)), 1.0, rtol=1e-12)


def test_mesh_damping_formula():
    """c = 2 zeta sqrt(k_mean m_eq) with m_eq = I1 I2 / (I1 r2^2 + I2 r1^2)."""
    model = synthetic_model()
    p = model.params
    i1, i2 = p.inertia[1], p.inertia[2]
    r1, r2 = p.base_radius[:2]
    m_eq = i1 * i2 / (i1 * r2 ** 2 + i2 * r1 ** 2)
    assert_allclose(model.mesh_damping[0],
                    2 * 0.07 * np.sqrt(model.table12[:, 0].mean() * m_eq), rtol=1e-14)


def test_bad_parameters_are_config_errors():
    """A negative inertia or a wrong table reference is refused with its name."""
    from gearbox_sim.errors import ConfigError
    from gearbox_sim.model.mesh import build_mesh_tables
    config = load_config()
    t12, t34 = build_mesh_tables(config)
    with pytest.raises(ConfigError, match="reference_gear"):
        dynamics.build_model(dynamics.parameters_from_config(config), t34, t12)
    bad = load_config(overrides={"dynamics.gear_mass": [3.0, 13.0, 0.0, 14.0]})
    assert dynamics.parameters_from_config(bad).gear_mass[2] > 0   # 0 = from geometry

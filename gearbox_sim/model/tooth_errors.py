"""Profile and pitch errors of the teeth, eqs. [2], [3] and [5] of the seed paper.

* Profile error of gear ``g`` (eq. [2]; Mark 1979, Randall 1982): three harmonics of the tooth
  meshing angle ``theta_t = Z_g theta_g`` (one period per tooth),
  ``e_pf,g = a1 sin(theta_t) + b1 sin(2 theta_t) + c1 sin(3 theta_t)``. Both gears of a mesh
  have the same meshing angle (``Z1 theta_1 = Z2 theta_2`` when rolling), so the combined profile
  error of the mesh is the sum of the two gears' (the paper's "geometrical sum"), periodic with
  the tooth period: ``e_12(theta_1) = sum_h (a_h,1 + a_h,2) sin(h Z1 theta_1)``.
* Pitch error of gear ``g`` (eq. [3]): three harmonics of its rotation angle,
  ``e_pt,g = a2 sin(theta_g) + b2 sin(2 theta_g) + c2 sin(3 theta_g)`` (once per revolution).
* Combined error of mesh 1-2 (the forcing in eq. [5]): ``e_12 + e_1pt + e_2pt`` with
  ``theta_2 = theta_1 Z1 / Z2``; it repeats after ``Z2 / gcd(Z1, Z2)`` pinion revolutions (the
  hunting period). Same for mesh 3-4 with gears 3 and 4.

Scaling: the config gives relative amplitudes per gear (``errors.profile_relative``,
``errors.pitch_relative``); each mesh's relative amplitudes are multiplied by one factor so that
the maximum of ``|e_12 + e_1pt + e_2pt|`` over the hunting period equals
``errors.max_combined`` (the paper's "maximum geometrical error of 10 um obtained from the combined
pitch and profile deviations"). The maximum is found on a dense grid and refined by a bounded
scalar search.

Departures: the paper's Figures 3-4 (its harmonic amplitudes) are not reproduced, so the default
relative amplitudes are assumptions (falling harmonics); no phases (all sines start at the
tachometer pulse, as eqs. [2]-[3] are written). Gears 2 and 3 share a shaft but have independent
pitch errors.
"""

from math import gcd

import numpy as np
from scipy.optimize import minimize_scalar

#: gear indices (0-based) of (reference pinion, wheel) of mesh 0 (1-2) and mesh 1 (3-4)
MESH_GEARS = ((0, 1), (2, 3))
_HARMONICS = np.arange(1, 4)


def _relative(config):
    return (np.asarray(config.errors.profile_relative, dtype=float),
            np.asarray(config.errors.pitch_relative, dtype=float))


def _combined(theta, z1, z2, profile, pitch1, pitch2):
    """Return the combined error for amplitude rows (3,) at pinion angles theta (n,)."""
    theta = np.asarray(theta, dtype=float)[..., None]
    mesh_angle = z1 * theta
    return (np.sin(_HARMONICS * mesh_angle) @ profile
            + np.sin(_HARMONICS * theta) @ pitch1
            + np.sin(_HARMONICS * theta * (z1 / z2)) @ pitch2)


def hunting_period(config, mesh_index):
    """Pinion rotation after which the combined error of a mesh repeats.

    Parameters
    ----------
    config : GearboxConfig
    mesh_index : int
        0 for mesh 1-2, 1 for mesh 3-4.

    Returns
    -------
    float
        ``2 pi Z2 / gcd(Z1, Z2)``, rad of the mesh's pinion.
    """
    a, b = MESH_GEARS[mesh_index]
    z1, z2 = config.gears.teeth[a], config.gears.teeth[b]
    return 2.0 * np.pi * z2 / gcd(z1, z2)


def _max_abs(func, period, samples):
    theta = np.linspace(0.0, period, samples, endpoint=False)
    values = np.abs(func(theta))
    best = np.argsort(values)[-8:]
    step = period / samples
    result = values.max()
    for i in best:
        r = minimize_scalar(lambda t: -abs(float(func(np.array([t]))[0])),
                            bounds=(theta[i] - step, theta[i] + step), method="bounded",
                            options={"xatol": 1e-12 * max(period, 1.0)})
        result = max(result, -r.fun)
    return float(result)


def max_relative_error(config, mesh_index):
    """Maximum of ``|combined error|`` of a mesh with the *relative* (unscaled) amplitudes.

    Parameters
    ----------
    config : GearboxConfig
    mesh_index : int
        0 for mesh 1-2, 1 for mesh 3-4.

    Returns
    -------
    float
        Relative units (0 when every amplitude of the mesh is 0).
    """
    a, b = MESH_GEARS[mesh_index]
    z1, z2 = config.gears.teeth[a], config.gears.teeth[b]
    profile, pitch = _relative(config)
    prof = profile[a] + profile[b]

    def func(t):
        return _combined(t, z1, z2, prof, pitch[a], pitch[b])
    revolutions = hunting_period(config, mesh_index) / (2.0 * np.pi)
    samples = int(max(4096, 16 * 3 * z1 * revolutions))
    return _max_abs(func, hunting_period(config, mesh_index), samples)


def mesh_error_scales(config):
    """Factors (m per relative unit) that give each mesh its ``errors.max_combined``.

    Parameters
    ----------
    config : GearboxConfig

    Returns
    -------
    ndarray, shape (2,)
        Scale of mesh 1-2 and mesh 3-4, m; 0 when ``max_combined`` is 0.
    """
    target = config.errors.max_combined
    scales = np.zeros(2)
    if target == 0.0:
        return scales
    for k in range(2):
        peak = max_relative_error(config, k)
        scales[k] = target / peak if peak > 0.0 else 0.0
    return scales


def profile_error_amplitudes(config):
    """Profile-error amplitudes ``(a1, b1, c1)`` of eq. [2] of each gear, scaled, m.

    Parameters
    ----------
    config : GearboxConfig

    Returns
    -------
    ndarray, shape (4, 3)
        Amplitudes in m of ``sin(k Z_g theta_g)``, k = 1, 2, 3, for gears 1..4.
    """
    profile, _ = _relative(config)
    scales = mesh_error_scales(config)
    gear_scale = np.array([scales[0], scales[0], scales[1], scales[1]])
    return profile * gear_scale[:, None]


def pitch_error_coefficients(config):
    """Pitch-error amplitudes ``(a2, b2, c2)`` of eq. [3] of each gear, scaled, m.

    The integrator evaluates ``e_pt,g = sum_k C[g, k-1] sin(k theta_g)`` from each gear's own
    angle ``theta_g`` (rad, 0 at its tachometer pulse).

    Parameters
    ----------
    config : GearboxConfig

    Returns
    -------
    ndarray, shape (4, 3)
        Amplitudes in m of ``sin(theta)``, ``sin(2 theta)``, ``sin(3 theta)`` for gears 1..4.
    """
    _, pitch = _relative(config)
    scales = mesh_error_scales(config)
    gear_scale = np.array([scales[0], scales[0], scales[1], scales[1]])
    return pitch * gear_scale[:, None]


def pitch_error(coefficients, theta):
    """Pitch error of one gear, eq. [3].

    Parameters
    ----------
    coefficients : ndarray, shape (3,)
        ``(a2, b2, c2)``, m (a row of :func:`pitch_error_coefficients`).
    theta : ndarray, shape (n,)
        Gear rotation angle, rad.

    Returns
    -------
    ndarray, shape (n,)
        m.
    """
    theta = np.asarray(theta, dtype=float)[..., None]
    return np.sin(_HARMONICS * theta) @ np.asarray(coefficients, dtype=float)


def profile_error(config, mesh_index, theta):
    """Return the combined profile error ``e_12`` (or ``e_34``) of the meshing teeth, eq. [2].

    Parameters
    ----------
    config : GearboxConfig
    mesh_index : int
        0 for mesh 1-2, 1 for mesh 3-4.
    theta : ndarray, shape (n,)
        Rotation angle of the mesh's pinion (gear 1 or 3), rad.

    Returns
    -------
    ndarray, shape (n,)
        m; periodic with the tooth period ``2 pi / Z1``.
    """
    a, b = MESH_GEARS[mesh_index]
    amp = profile_error_amplitudes(config)
    theta = np.asarray(theta, dtype=float)[..., None]
    return np.sin(_HARMONICS * config.gears.teeth[a] * theta) @ (amp[a] + amp[b])


def combined_error(config, mesh_index, theta):
    """Return the combined error ``e_12 + e_1pt + e_2pt`` of eq. [5] (or of mesh 3-4).

    Rolling kinematics: the wheel's angle is the pinion's times ``Z1 / Z2``.

    Parameters
    ----------
    config : GearboxConfig
    mesh_index : int
        0 for mesh 1-2, 1 for mesh 3-4.
    theta : ndarray, shape (n,)
        Rotation angle of the mesh's pinion, rad; the wheel is at ``theta Z1 / Z2``.

    Returns
    -------
    ndarray, shape (n,)
        m.
    """
    a, b = MESH_GEARS[mesh_index]
    z1, z2 = config.gears.teeth[a], config.gears.teeth[b]
    coef = pitch_error_coefficients(config)
    theta = np.asarray(theta, dtype=float)
    return (profile_error(config, mesh_index, theta) + pitch_error(coef[a], theta)
            + pitch_error(coef[b], theta * z1 / z2))

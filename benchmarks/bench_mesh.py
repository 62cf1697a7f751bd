"""Benchmark: building the two mesh tables of the default gearbox (issue 3: "well under 1 s").

Compares, for the default configuration (23/45 and 25/47, 200 points per tooth, 9,600 grid points,
about 16,000 tooth-pair contacts):

* ``build_mesh_tables`` (vectorised 40-point Gauss-Legendre potential-energy integrals, friction,
  errors), median of 5 builds, with the crack scenario;
* the same bending / shear / axial integrals by ``scipy.integrate.quad`` per contact point (the
  textbook loop), timed on 200 contacts and scaled to the table's count;
* the accuracy of the Gauss rule against quad on those contacts, and the change of the mean mesh
  stiffness with the grid density (table convergence).

Run: ``python benchmarks/bench_mesh.py``.
"""

import os
import sys
import time

import numpy as np
from scipy.integrate import quad

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from gearbox_sim.config import load_config  # noqa: E402
from gearbox_sim.model.geometry import meshes_from_config  # noqa: E402
from gearbox_sim.model.mesh import build_mesh_tables  # noqa: E402
from gearbox_sim.model.mesh_stiffness import tooth_compliance  # noqa: E402


def quad_compliance(gear, roll, E, nu):
    """Bending + shear + axial compliance of the involute part by scipy quad (reference)."""
    a2 = gear.base_half_angle
    a1 = roll - a2
    a_root = a2 - gear.root_roll
    L = gear.face_width

    def den(a):
        return np.sin(a) + (a2 - a) * np.cos(a)
    kb = quad(lambda a: 3 * (1 + np.cos(a1) * ((a2 - a) * np.sin(a) - np.cos(a))) ** 2
              * (a2 - a) * np.cos(a) / (2 * E * L * den(a) ** 3), -a1, a_root)[0]
    ks = quad(lambda a: 1.2 * (1 + nu) * (a2 - a) * np.cos(a) * np.cos(a1) ** 2
              / (E * L * den(a)), -a1, a_root)[0]
    ka = quad(lambda a: (a2 - a) * np.cos(a) * np.sin(a1) ** 2 / (2 * E * L * den(a)),
              -a1, a_root)[0]
    return kb + ks + ka


def main():
    """Run the benchmark and print the table."""
    cfg = load_config(scenario="crack")
    build_mesh_tables(cfg)                       # warm caches / imports
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        tables = build_mesh_tables(cfg)
        times.append(time.perf_counter() - t0)
    t_build = float(np.median(times))
    contacts = sum(int((t.pair_tooth > 0).sum()) for t in tables)

    # reference: quad per contact on the wheel of mesh 1-2 (root above base: involute only)
    mesh = meshes_from_config(cfg)[0]
    gear = mesh.wheel
    E, nu = cfg.material.youngs_modulus, cfg.material.poisson_ratio
    s = np.linspace(mesh.s_start, mesh.s_end, 200)
    roll = (mesh.line_length - s) / gear.base_radius
    t0 = time.perf_counter()
    ref = np.array([quad_compliance(gear, r, E, nu) for r in roll])
    t_quad = (time.perf_counter() - t0) / len(s)
    c = tooth_compliance(gear, roll, E, nu)
    gauss = c["bending"] + c["shear"] + c["axial"]
    err = np.max(np.abs(gauss / ref - 1))
    # per contact the table evaluates two teeth; quad would do the same work per tooth
    t_quad_table = t_quad * contacts * 2

    means = {}
    for ppt in (50, 100, 200, 400):
        c2 = load_config(overrides={"simulation.table_points_per_tooth": ppt})
        means[ppt] = [t.stiffness.mean() for t in build_mesh_tables(c2)]

    print(f"{'quantity':<52}{'value':>14}")
    print(f"{'tooth-pair contacts in both tables':<52}{contacts:>14d}")
    print(f"{'build_mesh_tables, median of 5 (s)':<52}{t_build:>14.3f}")
    print(f"{'quad per contact, scaled to the tables (s)':<52}{t_quad_table:>14.1f}")
    print(f"{'speed-up of the vectorised build over quad':<52}{t_quad_table / t_build:>14.0f}x")
    print(f"{'max rel. error, 40-pt Gauss vs quad (b+s+a)':<52}{err:>14.2e}")
    for ppt in (50, 100, 400):
        d = max(abs(a / b - 1) for a, b in zip(means[ppt], means[200]))
        print(f"{f'mean stiffness, {ppt} vs 200 points per tooth':<52}{d:>14.2e}")
    print(f"target: build well under 1 s -> {'met' if t_build < 0.5 else 'NOT met'}")


if __name__ == "__main__":
    main()

"""The ``gearbox stiffness`` and ``gearbox scenarios`` subcommands."""

import csv

import numpy as np
import yaml
from numpy.testing import assert_allclose

from gearbox_sim.app.gearbox import main
from gearbox_sim.config import GearboxConfig, load_config
from gearbox_sim.model.mesh import build_mesh_table


def test_stiffness_writes_figures_and_csv(tmp_path, capsys):
    assert main(["stiffness", "--scenario", "crack-10um", "--out", str(tmp_path)]) == 0
    names = {p.name for p in tmp_path.iterdir()}
    for key, letters, fig in (("mesh12", "ace", 3), ("mesh34", "bdf", 4)):
        assert f"stiffness_{key}.csv" in names
        assert f"fig{fig}_errors_{key}.png" in names
        for letter, what in zip(letters, ("stiffness", "load_share", "friction")):
            path = tmp_path / f"fig5{letter}_{what}_{key}.png"
            assert path.stat().st_size > 10000
            assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    table = build_mesh_table(load_config(scenario="crack-10um"), 0)
    with open(tmp_path / "stiffness_mesh12.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, rows = rows[0], rows[1:]
    assert header[:3] == ["pinion_angle_rad", "pair1_tooth", "pair1_stiffness_N_per_m"]
    assert len(rows) == table.n
    total = np.array([float(r[header.index("total_stiffness_N_per_m")]) for r in rows])
    # 7 significant digits in the file
    assert_allclose(total, table.stiffness, rtol=1e-6)
    assert "contact ratio 1.664" in capsys.readouterr().out


def test_stiffness_reports_config_error(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("gears: {module: 6}\n")
    assert main(["stiffness", "--config", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "gears.module = 6" in capsys.readouterr().err


def test_scenarios_list_and_show(capsys):
    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0].startswith("healthy ")
    assert "crack-20um" in out
    assert main(["scenarios", "--show", "crack-20um"]) == 0
    shown = yaml.safe_load(capsys.readouterr().out)
    assert GearboxConfig.from_dict(shown) == load_config(scenario="crack-20um")
    assert main(["scenarios", "--show", "nope"]) == 2
    assert "known scenarios" in capsys.readouterr().err

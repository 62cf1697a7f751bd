"""Configuration: defaults, round trips, scenarios, and errors that name the parameter."""

import pytest
import yaml

from gearbox_sim.config import GearboxConfig, load_config
from gearbox_sim.errors import ConfigError
from gearbox_sim.config.scenarios import SCENARIOS, get_scenario


def test_embedded_yaml_equals_code_defaults():
    # the commented YAML and the dataclass defaults must not drift apart
    assert load_config() == GearboxConfig()


def test_default_is_the_paper_gearbox():
    cfg = load_config()
    assert cfg.gears.teeth == (23, 45, 25, 47)
    assert cfg.gears.module == 0.006
    assert cfg.operating.input_speed_rpm == 1200.0
    assert cfg.steps_per_sample == 1
    assert cfg.samples_per_chunk == 2500


def test_round_trips(tmp_path):
    cfg = load_config(scenario="crack-10um")
    assert GearboxConfig.from_dict(cfg.to_dict()) == cfg
    text = cfg.to_yaml()
    data = yaml.safe_load(text)
    assert list(data) == ["simulator"] and list(data["simulator"]) == ["ros__parameters"]
    path = tmp_path / "c.yaml"
    path.write_text(text)
    assert load_config(path) == cfg
    # plain form (sections at the top level) is accepted as well
    path.write_text(yaml.safe_dump(cfg.to_dict()))
    assert load_config(path) == cfg


def test_partial_file_and_yaml11_exponent(tmp_path):
    # "5e8" without a dot is a string in YAML 1.1: it must still load as a number
    path = tmp_path / "p.yaml"
    path.write_text("dynamics:\n  bearing_stiffness: 5e8\ncrack: {length: 0.002}\n")
    cfg = load_config(path)
    assert cfg.dynamics.bearing_stiffness == 5e8
    assert cfg.crack.length == 0.002
    assert cfg.gears == GearboxConfig().gears


def test_scenarios():
    assert set(SCENARIOS) == {"healthy", "crack", "crack-10um", "crack-20um", "healthy-10um",
                              "healthy-20um"}
    crack = load_config(scenario="crack")
    assert (crack.crack.gear, crack.crack.tooth, crack.crack.length) == (1, 11, 0.005)
    assert crack.errors.max_combined == 0.0
    assert load_config(scenario="crack-20um").errors.max_combined == 20e-6
    assert load_config(scenario="healthy-10um").crack.length == 0.0
    assert load_config(scenario="healthy-10um").scenario.name == "healthy-10um"
    with pytest.raises(ConfigError, match="known scenarios: healthy, crack"):
        get_scenario("cracked")


def test_overrides_dotted_and_nested():
    a = load_config(overrides={"crack.length": 0.003, "crack.tooth": 5})
    b = load_config(overrides={"crack": {"length": 0.003, "tooth": 5}})
    assert a == b and a.crack.length == 0.003


@pytest.mark.parametrize("overrides, names", [
    ({"gears.teeth": [15, 45, 25, 47]}, ["gears.teeth[0] = 15", "undercut", ">= 18"]),
    ({"gears.module": 0.0}, ["gears.module = 0", "(0.0001, 0.1]"]),
    ({"gears.module": -0.006}, ["gears.module = -0.006"]),
    ({"gears.face_width": 0.0}, ["gears.face_width = 0", "(0, 2]"]),
    ({"gears.face_width": -0.01}, ["gears.face_width = -0.01"]),
    ({"friction.coefficient": 0.35}, ["friction.coefficient = 0.35", "[0, 0.3]"]),
    ({"friction.coefficient": -0.01}, ["friction.coefficient = -0.01"]),
    ({"crack.tooth": 24}, ["crack.tooth = 24", "[1, 23]"]),
    ({"crack.gear": 3, "crack.tooth": 26}, ["crack.tooth = 26", "[1, 25]"]),
    ({"crack.length": 0.008}, ["crack.length = 0.008", "[0, 0.00762"]),
    ({"crack.gear": 4, "crack.length": 0.0095}, ["crack.length = 0.0095", "gear 4"]),
    ({"crack.gear": 5}, ["crack.gear = 5", "[1, 4]"]),
    ({"sensors.sample_rate": 10000.0}, ["sensors.sample_rate = 10000", "[20000"]),
    ({"operating.input_speed_rpm": 15000.0}, ["sensors.sample_rate = 50000", "mesh 1"]),
    ({"simulation.time_step": 3e-5}, ["simulation.time_step = 3e-05", "integer"]),
    ({"simulation.chunk_duration": 0.05001}, ["simulation.chunk_duration"]),
    ({"gears.bogus": 1}, ["gears.bogus", "unknown parameter"]),
    ({"gear.teeth": 1}, ["gear", "unknown section"]),
    ({"material.poisson_ratio": 0.5}, ["material.poisson_ratio = 0.5", "[0, 0.5)"]),
    ({"gears.teeth": [23, 45, 25]}, ["gears.teeth", "4 values"]),
    ({"gears.teeth": [23.5, 45, 25, 47]}, ["gears.teeth[0] = 23.5", "integer"]),
    ({"dynamics.contact_loss": "maybe"}, ["dynamics.contact_loss", "true or false"]),
    ({"errors.max_combined": 10.0}, ["errors.max_combined = 10", "1.0e-5"]),
    ({"errors.pitch_relative.gear1": [1, 2]}, ["errors.pitch_relative.gear1", "3 values"]),
    ({"friction.model": "stribeck"}, ["friction.model = 'stribeck'", "smoothed-coulomb"]),
    ({"gears.bore_diameter": [0.1, 0.04, 0.04, 0.05]}, ["gears.bore_diameter[0] = 0.1"]),
    ({"sensors.accelerometer.anti_alias_cutoff_hz": 30000.0},
     ["sensors.accelerometer.anti_alias_cutoff_hz = 30000"]),
])
def test_errors_name_parameter_value_and_range(overrides, names):
    with pytest.raises(ConfigError) as info:
        load_config(overrides=overrides)
    for text in names:
        assert text in str(info.value)


def test_missing_and_broken_files(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        load_config(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("gears: [unclosed\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_config(bad)


def test_config_is_frozen():
    cfg = load_config()
    with pytest.raises(AttributeError):
        cfg.gears.module = 0.005


def test_partial_harmonics_take_defaults():
    cfg = GearboxConfig.from_dict({"errors": {"pitch_relative": {"gear3": [0.5, 0.0, 0.0]}}})
    assert cfg.errors.pitch_relative[2] == (0.5, 0.0, 0.0)
    assert cfg.errors.pitch_relative[0] == GearboxConfig().errors.pitch_relative[0]
    with pytest.raises(ConfigError, match="gear5"):
        GearboxConfig.from_dict({"errors": {"pitch_relative": {"gear5": [1, 1, 1]}}})

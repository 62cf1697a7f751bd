"""Gearbox configuration: typed, frozen, validated parameters in SI units.

Every parameter of the simulator lives in one :class:`GearboxConfig`, made of one frozen
dataclass per YAML section (``gears``, ``material``, ``crack``, ``friction``, ``errors``,
``dynamics``, ``operating``, ``sensors``, ``simulation``, ``scenario``). Values are checked when
the object is built; every mistake raises :class:`~gearbox_sim.errors.ConfigError` naming the
dotted parameter, the value and the allowed range, e.g.::

    gears.module = 6.0: must be in [0.0001, 0.1] m (SI units: a 6 mm module is 0.006)

The defaults are the seed paper's gearbox (teeth 23/45/25/47, module 6 mm, 20 deg, steel); the
embedded ``config/gearbox.yaml`` repeats them with the source of every value as a comment.

YAML files come in the plain form (sections at the top level) or in the ROS 2 node form
``simulator: {ros__parameters: {...}}``; :meth:`GearboxConfig.to_yaml` writes the ROS form. The
only parameters that are not flat numbers or 1-D lists (the error harmonics, 3 per gear) are
written as ``errors.profile_relative.gear1: [a, b, c]`` so the file is a valid ROS 2 parameter
file.

Examples
--------
>>> from gearbox_sim.config import load_config
>>> cfg = load_config(scenario="crack", overrides={"crack.length": 0.003})
>>> cfg.crack.length
0.003
"""

import dataclasses
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from gearbox_sim.model import geometry
from gearbox_sim.errors import ConfigError

#: name of the node whose ``ros__parameters`` a ROS-form YAML file holds
NODE_NAME = "simulator"
#: friction models implemented by :mod:`gearbox_sim.model.friction`
FRICTION_MODELS = ("smoothed-coulomb", "coulomb")


# ---------------------------------------------------------------------------------------------
# value checks: each raises ConfigError with the dotted name, the value and the allowed range

def _fmt(value):
    if isinstance(value, float):
        return f"{value:.6g}"
    return repr(value)


def _number(path, value):
    """Coerce to float; YAML 1.1 reads ``5e8`` (no dot) as a string, so accept numeric text."""
    if isinstance(value, bool):
        raise ConfigError(f"{path} = {value!r}: must be a number, not a boolean")
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            raise ConfigError(f"{path} = {value!r}: must be a number") from None
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{path} = {value!r}: must be a number") from None
    if not math.isfinite(out):
        raise ConfigError(f"{path} = {value!r}: must be a finite number")
    return out


def _integer(path, value):
    if isinstance(value, bool):
        raise ConfigError(f"{path} = {value!r}: must be an integer, not a boolean")
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            raise ConfigError(f"{path} = {value!r}: must be an integer") from None
    if isinstance(value, float):
        if not value.is_integer():
            raise ConfigError(f"{path} = {value!r}: must be an integer")
        value = int(value)
    if not isinstance(value, (int, np.integer)):
        raise ConfigError(f"{path} = {value!r}: must be an integer")
    return int(value)


def _boolean(path, value):
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, str) and value.lower() in ("true", "false"):
        return value.lower() == "true"
    raise ConfigError(f"{path} = {value!r}: must be true or false")


def _in_range(path, value, lo, hi, unit="", lo_open=False, hi_open=False, hint=""):
    below = value <= lo if lo_open else value < lo
    above = value >= hi if hi_open else value > hi
    if below or above:
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        unit = f" {unit}" if unit else ""
        hint = f" ({hint})" if hint else ""
        raise ConfigError(f"{path} = {_fmt(value)}: must be in {left}{_fmt(lo)}, {_fmt(hi)}{right}"
                          f"{unit}{hint}")
    return value


def _real(path, value, lo, hi, unit="", lo_open=False, hi_open=False, hint=""):
    return _in_range(path, _number(path, value), lo, hi, unit, lo_open, hi_open, hint)


def _int_in(path, value, lo, hi, unit=""):
    return _in_range(path, _integer(path, value), lo, hi, unit)


def _vector(path, value, n, check):
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
        raise ConfigError(f"{path} = {value!r}: must be a list of {n} values")
    if len(value) != n:
        raise ConfigError(f"{path} = {list(value)!r}: must be a list of {n} values, "
                          f"got {len(value)}")
    return tuple(check(f"{path}[{i}]", v) for i, v in enumerate(value))


def _per_gear(path, value, check, default):
    """Check three harmonics per gear: ``{gear1: [a, b, c], ...}`` or ``[[a, b, c], ...]``.

    Gears missing from the mapping take their ``default`` row.
    """
    if isinstance(value, dict):
        keys = {f"gear{i}" for i in range(1, 5)}
        unknown = set(value) - keys
        if unknown:
            raise ConfigError(f"{path}: unknown key(s) {sorted(unknown)}; expected gear1..gear4")
        rows = [value.get(f"gear{i}", default[i - 1]) for i in range(1, 5)]
    else:
        rows = value
        if isinstance(rows, (str, bytes)) or not hasattr(rows, "__len__") or len(rows) != 4:
            raise ConfigError(f"{path} = {value!r}: must map gear1..gear4 to 3 values each")
    return tuple(_vector(f"{path}.gear{i + 1}", row, 3, check) for i, row in enumerate(rows))


def _section(cls):
    """Make ``cls`` a frozen dataclass whose ``_validate`` runs after construction."""
    def __post_init__(self):
        for name, val in self._validate().items():
            object.__setattr__(self, name, val)
    cls.__post_init__ = __post_init__
    return dataclass(frozen=True)(cls)


# ---------------------------------------------------------------------------------------------
# sections

@_section
class GearsConfig:
    """Gear geometry of the four gears (1 input pinion, 2 and 3 intermediate, 4 output wheel).

    Attributes
    ----------
    teeth : tuple of 4 int
        Tooth numbers ``Z``.
    module : float
        Module, m.
    pressure_angle_deg : float
        Reference pressure angle, deg (converted to rad by :attr:`pressure_angle`).
    face_width : float
        Face width, m (all gears).
    addendum_coefficient, dedendum_coefficient, root_fillet_coefficient : float
        Basic rack ``h_a*``, ``h_f*``, ``rho_f*`` (in modules), -.
    bore_diameter : tuple of 4 float
        Bore (shaft) diameters, m.
    profile_shift : tuple of 4 float
        Profile shift coefficients ``x``, -.
    """

    teeth: tuple = (23, 45, 25, 47)
    module: float = 0.006
    pressure_angle_deg: float = 20.0
    face_width: float = 0.030
    addendum_coefficient: float = 1.0
    dedendum_coefficient: float = 1.25
    root_fillet_coefficient: float = 0.38
    bore_diameter: tuple = (0.030, 0.040, 0.040, 0.050)
    profile_shift: tuple = (0.0, 0.0, 0.0, 0.0)

    @property
    def pressure_angle(self):
        """Reference pressure angle, rad."""
        return math.radians(self.pressure_angle_deg)

    def _validate(self):
        p = "gears"
        out = {
            "teeth": _vector(f"{p}.teeth", self.teeth, 4,
                             lambda n, v: _int_in(n, v, 6, 1000)),
            "module": _real(f"{p}.module", self.module, 1e-4, 0.1, "m", lo_open=True,
                            hint="SI units: a 6 mm module is 0.006"),
            "pressure_angle_deg": _real(f"{p}.pressure_angle_deg", self.pressure_angle_deg,
                                        10.0, 35.0, "deg"),
            "face_width": _real(f"{p}.face_width", self.face_width, 0.0, 2.0, "m",
                                lo_open=True, hint="SI units: 30 mm is 0.030"),
            "addendum_coefficient": _real(f"{p}.addendum_coefficient",
                                          self.addendum_coefficient, 0.0, 2.0, lo_open=True),
            "profile_shift": _vector(f"{p}.profile_shift", self.profile_shift, 4,
                                     lambda n, v: _real(n, v, -1.0, 1.0)),
            "bore_diameter": _vector(f"{p}.bore_diameter", self.bore_diameter, 4,
                                     lambda n, v: _real(n, v, 0.0, 10.0, "m", lo_open=True)),
        }
        ha = out["addendum_coefficient"]
        out["dedendum_coefficient"] = _real(
            f"{p}.dedendum_coefficient", self.dedendum_coefficient, ha, 3.0, lo_open=True,
            hint="must exceed the addendum coefficient to leave tip clearance")
        alpha = math.radians(out["pressure_angle_deg"])
        # largest full-radius fillet of the basic rack, rounded up to 0.01 as ISO 53 does (0.38)
        rho_max = math.ceil(100.0 * (out["dedendum_coefficient"] - ha)
                            / (1.0 - math.sin(alpha)) - 1e-9) / 100.0
        out["root_fillet_coefficient"] = _real(
            f"{p}.root_fillet_coefficient", self.root_fillet_coefficient, 0.0, rho_max,
            hint="largest fillet radius that fits the rack's tip clearance, "
                 "(h_f* - h_a*) / (1 - sin alpha), rounded up to 0.01")
        for i, (z, x) in enumerate(zip(out["teeth"], out["profile_shift"])):
            zmin = geometry.undercut_limit(ha, x, alpha)
            if z < zmin:
                raise ConfigError(
                    f"{p}.teeth[{i}] = {z}: below the undercut limit 2 (h_a* - x) / sin^2(alpha)"
                    f" = {zmin:.2f} for h_a* = {ha}, x = {x}, alpha = {out['pressure_angle_deg']}"
                    f" deg; allowed >= {math.ceil(zmin - 1e-9)} teeth (or add profile shift)")
        m = out["module"]
        for i, (z, x, d) in enumerate(zip(out["teeth"], out["profile_shift"],
                                          out["bore_diameter"])):
            rf = m * (z / 2.0 - out["dedendum_coefficient"] + x)
            # Sainsot et al. (2004) fit a rim of r_f / r_bore >= 1.4; thinner rims are not solid
            dmax = 2.0 * rf / 1.4
            if d > dmax:
                raise ConfigError(
                    f"{p}.bore_diameter[{i}] = {_fmt(d)}: must be in (0, {_fmt(dmax)}] m: the "
                    f"fillet-foundation model needs root radius / bore radius >= 1.4 "
                    f"(root radius {_fmt(rf)} m)")
        return out


@_section
class MaterialConfig:
    """Gear material (all four gears).

    Attributes
    ----------
    youngs_modulus : float
        Pa.
    poisson_ratio : float
        -.
    density : float
        kg/m^3.
    """

    youngs_modulus: float = 2.06e11
    poisson_ratio: float = 0.3
    density: float = 7850.0

    def _validate(self):
        p = "material"
        return {
            "youngs_modulus": _real(f"{p}.youngs_modulus", self.youngs_modulus, 1e9, 1e12, "Pa",
                                    hint="SI units: steel is 2.06e11"),
            "poisson_ratio": _real(f"{p}.poisson_ratio", self.poisson_ratio, 0.0, 0.5,
                                   hi_open=True),
            "density": _real(f"{p}.density", self.density, 500.0, 25000.0, "kg/m^3"),
        }


@_section
class CrackConfig:
    """Root (fillet) crack on one tooth (Tian 2004; Wu, Zuo & Parey 2008).

    Attributes
    ----------
    gear : int
        Cracked gear 1..4 (on a wheel, gear 2 or 4, that mesh's table spans one wheel revolution).
    tooth : int
        Cracked tooth 1..Z of that gear.
    length : float
        Crack length ``q``, m (0 = healthy).
    angle_deg : float
        Angle ``nu`` between crack and tooth centre line, deg.
    """

    gear: int = 1
    tooth: int = 11
    length: float = 0.0
    angle_deg: float = 45.0

    @property
    def angle(self):
        """Crack angle ``nu``, rad."""
        return math.radians(self.angle_deg)

    def _validate(self):
        p = "crack"
        return {
            "gear": _int_in(f"{p}.gear", self.gear, 1, 4),
            "tooth": _int_in(f"{p}.tooth", self.tooth, 1, 1000),
            "length": _real(f"{p}.length", self.length, 0.0, 0.1, "m",
                            hint="SI units: 5 mm is 0.005"),
            "angle_deg": _real(f"{p}.angle_deg", self.angle_deg, 0.0, 90.0, "deg",
                               lo_open=True),
        }


@_section
class FrictionConfig:
    """Tooth friction (see :mod:`gearbox_sim.model.friction`).

    Attributes
    ----------
    model : str
        ``"smoothed-coulomb"`` (``mu tanh(v_s / v0)``) or ``"coulomb"`` (``mu sign(v_s)``).
    coefficient : float
        Mean friction coefficient ``mu``, -.
    sliding_velocity_scale : float
        ``v0`` of the smoothed model, m/s.
    """

    model: str = "smoothed-coulomb"
    coefficient: float = 0.06
    sliding_velocity_scale: float = 0.05

    def _validate(self):
        p = "friction"
        if self.model not in FRICTION_MODELS:
            raise ConfigError(f"{p}.model = {self.model!r}: must be one of "
                              f"{', '.join(FRICTION_MODELS)}")
        return {
            "coefficient": _real(f"{p}.coefficient", self.coefficient, 0.0, 0.3),
            "sliding_velocity_scale": _real(f"{p}.sliding_velocity_scale",
                                            self.sliding_velocity_scale, 0.0, 10.0, "m/s",
                                            lo_open=True),
        }


_PROFILE_DEFAULT = ((1.0, 0.5, 0.25), (0.8, 0.4, 0.2), (1.0, 0.5, 0.25), (0.8, 0.4, 0.2))
_PITCH_DEFAULT = ((1.0, 0.3, 0.1), (1.0, 0.3, 0.1), (1.0, 0.3, 0.1), (1.0, 0.3, 0.1))


@_section
class ErrorsConfig:
    """Geometrical tooth errors, eqs. [2]-[3] of the seed paper (see :mod:`tooth_errors`).

    Attributes
    ----------
    max_combined : float
        Maximum of each mesh's combined error ``e_12 + e_1pt + e_2pt`` (eq. [5]), m.
    profile_relative : tuple of 4 tuples of 3 float
        Relative ``(a1, b1, c1)`` of eq. [2] per gear (harmonics of the tooth-meshing angle).
    pitch_relative : tuple of 4 tuples of 3 float
        Relative ``(a2, b2, c2)`` of eq. [3] per gear (harmonics of the gear's rotation angle).
    """

    max_combined: float = 0.0
    profile_relative: tuple = _PROFILE_DEFAULT
    pitch_relative: tuple = _PITCH_DEFAULT

    def _validate(self):
        p = "errors"

        def rel(n, v):
            return _real(n, v, -100.0, 100.0)
        out = {
            "max_combined": _real(f"{p}.max_combined", self.max_combined, 0.0, 1e-3, "m",
                                  hint="SI units: 10 um is 1.0e-5"),
            "profile_relative": _per_gear(f"{p}.profile_relative", self.profile_relative, rel,
                                          _PROFILE_DEFAULT),
            "pitch_relative": _per_gear(f"{p}.pitch_relative", self.pitch_relative, rel,
                                        _PITCH_DEFAULT),
        }
        if out["max_combined"] > 0.0:
            for mesh, (a, b) in (("1-2", (0, 1)), ("3-4", (2, 3))):
                total = sum(abs(v) for g in (a, b) for v in out["profile_relative"][g]
                            + out["pitch_relative"][g])
                if total == 0.0:
                    raise ConfigError(
                        f"{p}.profile_relative / {p}.pitch_relative of gears {mesh}: all zero, "
                        f"cannot scale them to max_combined = {_fmt(out['max_combined'])} m")
        return out


@_section
class DynamicsConfig:
    """Lumped-parameter model constants (used by :mod:`gearbox_sim.model.dynamics`).

    Attributes
    ----------
    motor_inertia, load_inertia : float
        kg m^2.
    gear_mass : tuple of 4 float
        kg; 0 = solid steel disc from the geometry (:func:`geometry.gear_mass_inertia`).
    gear_inertia : tuple of 4 float
        kg m^2; 0 = from the geometry.
    bearing_mass : float
        kg.
    bearing_stiffness, bearing_damping : float
        N/m, N s/m.
    shaft_transverse_stiffness : float
        N/m.
    shaft_torsional_stiffness : float
        N m/rad.
    coupling_stiffness, coupling_damping : float
        N m/rad, N m s/rad.
    mesh_damping_ratio : float
        ``zeta`` of ``c = 2 zeta sqrt(k_mean m_eq)``, -.
    speed_controller_bandwidth_hz : float
        Hz.
    contact_loss : bool
        False: linear mesh (the paper); True: mesh force clamped at zero when teeth separate.
    """

    motor_inertia: float = 0.1
    load_inertia: float = 0.3
    gear_mass: tuple = (0.0, 0.0, 0.0, 0.0)
    gear_inertia: tuple = (0.0, 0.0, 0.0, 0.0)
    bearing_mass: float = 2.0
    bearing_stiffness: float = 5.0e8
    bearing_damping: float = 2.0e3
    shaft_transverse_stiffness: float = 1.0e8
    shaft_torsional_stiffness: float = 5.0e6
    coupling_stiffness: float = 5.0e3
    coupling_damping: float = 2.0
    mesh_damping_ratio: float = 0.07
    speed_controller_bandwidth_hz: float = 5.0
    contact_loss: bool = False

    def _validate(self):
        p = "dynamics"
        return {
            "motor_inertia": _real(f"{p}.motor_inertia", self.motor_inertia, 0.0, 1e4,
                                   "kg m^2", lo_open=True),
            "load_inertia": _real(f"{p}.load_inertia", self.load_inertia, 0.0, 1e4, "kg m^2",
                                  lo_open=True),
            "gear_mass": _vector(f"{p}.gear_mass", self.gear_mass, 4,
                                 lambda n, v: _real(n, v, 0.0, 1e4, "kg",
                                                    hint="0 = from the geometry")),
            "gear_inertia": _vector(f"{p}.gear_inertia", self.gear_inertia, 4,
                                    lambda n, v: _real(n, v, 0.0, 1e3, "kg m^2",
                                                       hint="0 = from the geometry")),
            "bearing_mass": _real(f"{p}.bearing_mass", self.bearing_mass, 0.0, 1e3, "kg",
                                  lo_open=True),
            "bearing_stiffness": _real(f"{p}.bearing_stiffness", self.bearing_stiffness,
                                       0.0, 1e12, "N/m", lo_open=True),
            "bearing_damping": _real(f"{p}.bearing_damping", self.bearing_damping, 0.0, 1e7,
                                     "N s/m"),
            "shaft_transverse_stiffness": _real(f"{p}.shaft_transverse_stiffness",
                                                self.shaft_transverse_stiffness, 0.0, 1e12,
                                                "N/m", lo_open=True),
            "shaft_torsional_stiffness": _real(f"{p}.shaft_torsional_stiffness",
                                               self.shaft_torsional_stiffness, 0.0, 1e10,
                                               "N m/rad", lo_open=True),
            "coupling_stiffness": _real(f"{p}.coupling_stiffness", self.coupling_stiffness,
                                        0.0, 1e10, "N m/rad", lo_open=True),
            "coupling_damping": _real(f"{p}.coupling_damping", self.coupling_damping, 0.0,
                                      1e6, "N m s/rad"),
            "mesh_damping_ratio": _real(f"{p}.mesh_damping_ratio", self.mesh_damping_ratio,
                                        0.0, 1.0),
            "speed_controller_bandwidth_hz": _real(f"{p}.speed_controller_bandwidth_hz",
                                                   self.speed_controller_bandwidth_hz, 0.0,
                                                   100.0, "Hz", lo_open=True),
            "contact_loss": _boolean(f"{p}.contact_loss", self.contact_loss),
        }


@_section
class OperatingConfig:
    """Operating point.

    Attributes
    ----------
    input_speed_rpm : float
        Input shaft speed set point, rev/min (converted by :attr:`input_speed`).
    load_torque : float
        Load torque at the output shaft, N m.
    """

    input_speed_rpm: float = 1200.0
    load_torque: float = 150.0

    @property
    def input_speed(self):
        """Input shaft speed set point, rad/s."""
        return self.input_speed_rpm * 2.0 * math.pi / 60.0

    def _validate(self):
        p = "operating"
        return {
            "input_speed_rpm": _real(f"{p}.input_speed_rpm", self.input_speed_rpm, 0.0,
                                     20000.0, "rev/min", lo_open=True),
            "load_torque": _real(f"{p}.load_torque", self.load_torque, 0.0, 1e5, "N m"),
        }


@_section
class EncoderConfig:
    """Shaft encoders.

    Attributes
    ----------
    lines_per_revolution : int
        0 = ideal angle; else the angle is quantised to ``2 pi / lines``.
    velocity_noise_density : float
        White noise of the measured angular velocity, (rad/s)/sqrt(Hz); 0 = noise-free.
        Without it the velocity channel holds only the integrator's deterministic residue,
        and its indicators (FM4, NA4) have no noise floor.
    """

    lines_per_revolution: int = 0
    velocity_noise_density: float = 5.0e-5

    def _validate(self):
        p = "sensors.encoder"
        return {"lines_per_revolution": _int_in(f"{p}.lines_per_revolution",
                                                self.lines_per_revolution, 0, 10 ** 7),
                "velocity_noise_density": _real(f"{p}.velocity_noise_density",
                                                self.velocity_noise_density, 0.0, 10.0,
                                                "(rad/s)/sqrt(Hz)")}


@_section
class AccelerometerConfig:
    """Bearing accelerometers and their acquisition chain.

    Attributes
    ----------
    sensitivity : float
        V/(m/s^2).
    noise_density : float
        Accelerometer noise spectral density, (m/s^2)/sqrt(Hz).
    adc_bits : int
        ADC resolution, bits; 0 = no quantisation.
    adc_range : float
        ADC full scale, +-V.
    anti_alias : bool
        Apply the anti-alias low-pass filter.
    anti_alias_cutoff_hz : float
        Its cut-off frequency, Hz (below half the sample rate).
    """

    sensitivity: float = 0.0102
    noise_density: float = 2.0e-4
    adc_bits: int = 24
    adc_range: float = 5.0
    anti_alias: bool = True
    anti_alias_cutoff_hz: float = 20000.0

    def _validate(self):
        p = "sensors.accelerometer"
        return {
            "sensitivity": _real(f"{p}.sensitivity", self.sensitivity, 0.0, 10.0, "V/(m/s^2)",
                                 lo_open=True),
            "noise_density": _real(f"{p}.noise_density", self.noise_density, 0.0, 10.0,
                                   "(m/s^2)/sqrt(Hz)"),
            "adc_bits": _int_in(f"{p}.adc_bits", self.adc_bits, 0, 32),
            "adc_range": _real(f"{p}.adc_range", self.adc_range, 0.0, 1000.0, "V",
                               lo_open=True),
            "anti_alias": _boolean(f"{p}.anti_alias", self.anti_alias),
            "anti_alias_cutoff_hz": _real(f"{p}.anti_alias_cutoff_hz",
                                          self.anti_alias_cutoff_hz, 0.0, 1e7, "Hz",
                                          lo_open=True),
        }


@_section
class SensorsConfig:
    """Sensors and acquisition.

    Attributes
    ----------
    sample_rate : float
        Hz.
    seed : int
        Seed of the noise generator.
    encoder : EncoderConfig
    accelerometer : AccelerometerConfig
    """

    sample_rate: float = 50000.0
    seed: int = 0
    encoder: EncoderConfig = field(default_factory=EncoderConfig)
    accelerometer: AccelerometerConfig = field(default_factory=AccelerometerConfig)

    def _validate(self):
        p = "sensors"
        out = {
            "sample_rate": _real(f"{p}.sample_rate", self.sample_rate, 20000.0, 1e7, "Hz"),
            "seed": _int_in(f"{p}.seed", self.seed, 0, 2 ** 63 - 1),
            "encoder": _subsection(f"{p}.encoder", EncoderConfig, self.encoder),
            "accelerometer": _subsection(f"{p}.accelerometer", AccelerometerConfig,
                                         self.accelerometer),
        }
        fc = out["accelerometer"].anti_alias_cutoff_hz
        if fc >= out["sample_rate"] / 2.0:
            raise ConfigError(
                f"{p}.accelerometer.anti_alias_cutoff_hz = {_fmt(fc)}: must be in (0, "
                f"{_fmt(out['sample_rate'] / 2.0)}) Hz, below half the sample rate")
        return out


@_section
class SimulationConfig:
    """Integration settings.

    Attributes
    ----------
    time_step : float
        Fixed integration step, s; ``1 / (sample_rate * time_step)`` must be an integer.
    table_points_per_tooth : int
        Mesh-table grid points per tooth period of the reference gear.
    chunk_duration : float
        Duration of one chunk of samples, s (a whole number of samples).
    """

    time_step: float = 2.0e-5
    table_points_per_tooth: int = 200
    chunk_duration: float = 0.05

    def _validate(self):
        p = "simulation"
        return {
            "time_step": _real(f"{p}.time_step", self.time_step, 0.0, 1e-3, "s", lo_open=True),
            "table_points_per_tooth": _int_in(f"{p}.table_points_per_tooth",
                                              self.table_points_per_tooth, 16, 100000),
            "chunk_duration": _real(f"{p}.chunk_duration", self.chunk_duration, 1e-3, 60.0,
                                    "s"),
        }


@_section
class ScenarioConfig:
    """Name and description of the scenario a config describes.

    Attributes
    ----------
    name : str
    description : str
    """

    name: str = "healthy"
    description: str = "Healthy gearbox, no geometrical errors (the paper's 0 um case)."

    def _validate(self):
        for key in ("name", "description"):
            if not isinstance(getattr(self, key), str):
                raise ConfigError(f"scenario.{key} = {getattr(self, key)!r}: must be a string")
        return {}


def _subsection(path, cls, value):
    if isinstance(value, cls):
        return value
    if isinstance(value, dict):
        return _build(cls, value, path)
    raise ConfigError(f"{path} = {value!r}: must be a mapping of parameters")


#: section name -> dataclass
SECTIONS = {
    "gears": GearsConfig, "material": MaterialConfig, "crack": CrackConfig,
    "friction": FrictionConfig, "errors": ErrorsConfig, "dynamics": DynamicsConfig,
    "operating": OperatingConfig, "sensors": SensorsConfig, "simulation": SimulationConfig,
    "scenario": ScenarioConfig,
}


def _build(cls, data, path):
    if not isinstance(data, dict):
        raise ConfigError(f"{path} = {data!r}: must be a mapping of parameters")
    names = [f.name for f in dataclasses.fields(cls)]
    unknown = sorted(set(data) - set(names))
    if unknown:
        raise ConfigError(f"{path}.{unknown[0]}: unknown parameter; {path} has "
                          f"{', '.join(names)}")
    return cls(**data)


@dataclass(frozen=True)
class GearboxConfig:
    """Complete, validated simulator configuration (SI units).

    Attributes
    ----------
    gears, material, crack, friction, errors, dynamics, operating, sensors, simulation, scenario
        One frozen section each (see the section classes).

    Notes
    -----
    Cross-section checks made here: the crack's tooth exists on its gear and the crack is not
    deeper than the tooth allows; each mesh has a
    contact ratio >= 1 and no tip/root interference; the sample rate resolves five harmonics of
    mesh 1 (``>= 2 * 5 * f_mesh1``); the time step divides the sample interval; a chunk is a whole
    number of samples.
    """

    gears: GearsConfig = field(default_factory=GearsConfig)
    material: MaterialConfig = field(default_factory=MaterialConfig)
    crack: CrackConfig = field(default_factory=CrackConfig)
    friction: FrictionConfig = field(default_factory=FrictionConfig)
    errors: ErrorsConfig = field(default_factory=ErrorsConfig)
    dynamics: DynamicsConfig = field(default_factory=DynamicsConfig)
    operating: OperatingConfig = field(default_factory=OperatingConfig)
    sensors: SensorsConfig = field(default_factory=SensorsConfig)
    simulation: SimulationConfig = field(default_factory=SimulationConfig)
    scenario: ScenarioConfig = field(default_factory=ScenarioConfig)

    def __post_init__(self):
        for name, cls in SECTIONS.items():
            value = getattr(self, name)
            if not isinstance(value, cls):
                object.__setattr__(self, name, _subsection(name, cls, value))
        self._check_geometry()
        self._check_crack()
        self._check_timing()

    # -- cross-section checks ------------------------------------------------------------------
    def _check_geometry(self):
        gears = geometry.gears_from_config(self)
        for i, g in enumerate(gears):
            if g.tip_half_angle <= 0.0:
                raise ConfigError(
                    f"gears.teeth[{i}] = {g.teeth}: the teeth are pointed (tip thickness <= 0) "
                    f"with addendum_coefficient {self.gears.addendum_coefficient} and "
                    f"profile_shift {g.profile_shift}; reduce the shift or the addendum")
        for name, (a, b) in (("1-2", (0, 1)), ("3-4", (2, 3))):
            m = geometry.mesh_geometry(gears[a], gears[b])
            if m.contact_ratio < 1.0:
                raise ConfigError(
                    f"gears: mesh {name} has contact ratio {m.contact_ratio:.3f}, must be >= 1 "
                    f"(teeth {gears[a].teeth}/{gears[b].teeth}, addendum_coefficient "
                    f"{self.gears.addendum_coefficient})")
            # contact must stay on both involutes (no interference with the root / base circle)
            if m.s_start < gears[a].root_roll * gears[a].base_radius - 1e-12:
                raise ConfigError(
                    f"gears.teeth[{b}] = {gears[b].teeth}: its tip interferes with the root of "
                    f"gear {a + 1} (contact would start below gear {a + 1}'s involute)")
            if m.line_length - m.s_end < gears[b].root_roll * gears[b].base_radius - 1e-12:
                raise ConfigError(
                    f"gears.teeth[{a}] = {gears[a].teeth}: its tip interferes with the root of "
                    f"gear {b + 1}")

    def _check_crack(self):
        c = self.crack
        z = self.gears.teeth[c.gear - 1]
        if c.tooth > z:
            raise ConfigError(f"crack.tooth = {c.tooth}: must be in [1, {z}] (gear {c.gear} "
                              f"has {z} teeth)")
        if c.length > 0.0:
            gear = geometry.gears_from_config(self)[c.gear - 1]
            qmax = geometry.max_crack_length(gear, c.angle)
            if c.length >= qmax:
                raise ConfigError(
                    f"crack.length = {_fmt(c.length)}: must be in [0, {_fmt(qmax)}) m for gear "
                    f"{c.gear} at angle_deg {_fmt(c.angle_deg)}: deeper cracks cross the tooth "
                    f"centre line (half root thickness {_fmt(gear.root_half_thickness)} m), "
                    f"beyond the section-reduction model")

    def _check_timing(self):
        fs = self.sensors.sample_rate
        f_mesh1 = self.gears.teeth[0] * self.operating.input_speed_rpm / 60.0
        if fs < 10.0 * f_mesh1:
            raise ConfigError(
                f"sensors.sample_rate = {_fmt(fs)}: must be >= {_fmt(10.0 * f_mesh1)} Hz "
                f"(2 x 5 harmonics of mesh 1 at {_fmt(f_mesh1)} Hz) to resolve the mesh "
                f"harmonics at operating.input_speed_rpm = {_fmt(self.operating.input_speed_rpm)}")
        dt = self.simulation.time_step
        steps = 1.0 / (fs * dt)
        if abs(steps - round(steps)) > 1e-6 * steps or round(steps) < 1:
            raise ConfigError(
                f"simulation.time_step = {_fmt(dt)}: 1 / (sample_rate * time_step) = "
                f"{steps:.6g} must be a positive integer (sample_rate {_fmt(fs)} Hz); e.g. "
                f"{_fmt(1.0 / fs / max(1, round(steps)))} s")
        n = self.simulation.chunk_duration * fs
        if abs(n - round(n)) > 1e-6 * n:
            raise ConfigError(
                f"simulation.chunk_duration = {_fmt(self.simulation.chunk_duration)}: must be a "
                f"whole number of samples at {_fmt(fs)} Hz (got {n:.6g})")

    # -- derived quantities --------------------------------------------------------------------
    @property
    def steps_per_sample(self):
        """Integration steps per output sample, ``1 / (sample_rate * time_step)``."""
        return int(round(1.0 / (self.sensors.sample_rate * self.simulation.time_step)))

    @property
    def samples_per_chunk(self):
        """Output samples per chunk, ``chunk_duration * sample_rate``."""
        return int(round(self.simulation.chunk_duration * self.sensors.sample_rate))

    # -- (de)serialisation ---------------------------------------------------------------------
    def to_dict(self):
        """Nested dict of plain Python values (lists, floats, ints, str, bool).

        The error harmonics are written ``{"gear1": [a, b, c], ...}`` (ROS-parameter friendly).
        """
        def plain(obj):
            if dataclasses.is_dataclass(obj):
                return {f.name: plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
            if isinstance(obj, tuple):
                return [plain(v) for v in obj]
            return obj
        d = plain(self)
        for key in ("profile_relative", "pitch_relative"):
            d["errors"][key] = {f"gear{i + 1}": row for i, row in enumerate(d["errors"][key])}
        return d

    @classmethod
    def from_dict(cls, data):
        """Build from a nested (possibly partial) dict; missing values take the defaults.

        Parameters
        ----------
        data : dict
            ``{section: {parameter: value}}``; the ROS form ``{simulator: {ros__parameters:
            {...}}}`` and dotted keys (``"crack.length": 0.005``) are accepted too.

        Returns
        -------
        GearboxConfig

        Raises
        ------
        ConfigError
            Unknown section or parameter, or a value out of range.
        """
        data = _unwrap_ros(data)
        data = _expand_dotted(data)
        unknown = sorted(set(data) - set(SECTIONS))
        if unknown:
            raise ConfigError(f"{unknown[0]}: unknown section; sections are "
                              f"{', '.join(SECTIONS)}")
        kwargs = {}
        for name, sec in SECTIONS.items():
            if name in data:
                kwargs[name] = _build(sec, data[name] or {}, name)
        return cls(**kwargs)

    def to_yaml(self):
        """YAML text in the ROS 2 node form ``simulator: {ros__parameters: {...}}``."""
        return yaml.safe_dump({NODE_NAME: {"ros__parameters": self.to_dict()}},
                              sort_keys=False, default_flow_style=None, width=99)

    def replace(self, overrides):
        """Return a copy with ``overrides`` (nested or dotted dict) applied on top."""
        return GearboxConfig.from_dict(_merge(self.to_dict(), _expand_dotted(overrides)))


def _unwrap_ros(data):
    if not isinstance(data, dict):
        raise ConfigError(
            f"configuration must be a mapping of sections, got {type(data).__name__}")
    if len(data) == 1:
        (key, inner), = data.items()
        if isinstance(inner, dict) and "ros__parameters" in inner:
            if len(inner) != 1:
                raise ConfigError(f"{key}: a ROS parameter file holds only ros__parameters")
            return inner["ros__parameters"] or {}
    if "/**" in data or any(isinstance(v, dict) and "ros__parameters" in v
                            for v in data.values()):
        raise ConfigError(f"ROS parameter file: expected one node {NODE_NAME!r} with "
                          f"ros__parameters, got {sorted(data)}")
    return data


def _expand_dotted(data):
    """Turn ``{"a.b.c": v}`` into ``{"a": {"b": {"c": v}}}`` (merged with nested keys)."""
    out = {}
    for key, value in (data or {}).items():
        if not isinstance(key, str):
            raise ConfigError(f"{key!r}: parameter names must be strings")
        parts = key.split(".")
        node = out
        for part in parts[:-1]:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ConfigError(f"{key}: {part} is a value, not a section")
        if isinstance(value, dict) and not _is_gear_map(value):
            value = _expand_dotted(value)
        leaf = parts[-1]
        if isinstance(node.get(leaf), dict) and isinstance(value, dict):
            node[leaf] = _merge(node[leaf], value)
        else:
            node[leaf] = value
    return out


def _is_gear_map(value):
    return bool(value) and all(isinstance(k, str) and k.startswith("gear") for k in value)


def _merge(base, over):
    out = dict(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def default_config_path():
    """Path of the embedded default ``config/gearbox.yaml``.

    Looks beside the package (a source checkout: ``<package>/../config/gearbox.yaml``) and in
    ``share/gearbox/config/gearbox.yaml`` under each prefix of ``AMENT_PREFIX_PATH``.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ConfigError
        When neither exists.
    """
    candidates = [Path(__file__).resolve().parents[2] / "config" / "gearbox.yaml"]
    for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        if prefix:
            candidates.append(Path(prefix) / "share" / "gearbox" / "config" / "gearbox.yaml")
    for path in candidates:
        if path.is_file():
            return path
    raise ConfigError("default config gearbox.yaml not found; looked in "
                      + ", ".join(str(p) for p in candidates))


def read_yaml(path):
    """Read a YAML file into a dict, with a ConfigError (not a traceback) on failure.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    dict
    """
    try:
        with open(path, encoding="utf-8") as f:
            data = yaml.safe_load(f)
    except OSError as exc:
        raise ConfigError(f"cannot read config file {path}: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"config file {path} is not valid YAML: {exc}") from None
    return data or {}


def load_config(path=None, scenario=None, overrides=None):
    """Load a configuration: file (default embedded), then a named scenario, then overrides.

    Parameters
    ----------
    path : str or os.PathLike, optional
        YAML file in plain or ROS form; ``None`` = the embedded default
        (:func:`default_config_path`). Missing parameters take the defaults.
    scenario : str, optional
        Name of a scenario of :data:`gearbox_sim.config.scenarios.SCENARIOS`, applied on top.
    overrides : dict, optional
        Nested or dotted parameters applied last, e.g. ``{"crack.length": 0.004}``.

    Returns
    -------
    GearboxConfig

    Raises
    ------
    ConfigError
        Missing/invalid file, unknown scenario or parameter, value out of range.
    """
    data = read_yaml(default_config_path() if path is None else path)
    data = _expand_dotted(_unwrap_ros(data))
    if scenario is not None:
        from gearbox_sim.config.scenarios import get_scenario
        _, scen = get_scenario(scenario)
        data = _merge(data, _expand_dotted(scen))
    if overrides:
        data = _merge(data, _expand_dotted(overrides))
    return GearboxConfig.from_dict(data)


def flatten(mapping, prefix=""):
    """Flatten a nested dict into dotted names.

    Parameters
    ----------
    mapping : dict
        Nested dict (e.g. ``GearboxConfig.to_dict()``).
    prefix : str
        Prefix of every name.

    Returns
    -------
    dict of str to value
    """
    out = {}
    for key, value in mapping.items():
        if isinstance(value, dict):
            out.update(flatten(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out

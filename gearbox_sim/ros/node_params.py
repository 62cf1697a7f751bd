"""ROS parameters of a node built from a configuration: names, descriptors, ranges, live set.

The simulator node declares every value of :class:`~gearbox_sim.config.GearboxConfig` as a
ROS 2 parameter whose name is the dotted configuration path (``operating.load_torque``,
``errors.profile_relative.gear1``), so the node's ``ros__parameters`` are the configuration
file itself (``config/gearbox.yaml`` is a valid ``--params-file``).  This module holds the
mapping and nothing node-specific, so other nodes (diagnostics) reuse the pattern:

* :class:`ParameterSpec` - one parameter: name, default, description with its unit, closed
  range, read-only flag; :func:`descriptor` turns it into a ``ParameterDescriptor``.
* :func:`declare` declares a list of specs on a node and returns the values, turning rclpy's
  type and range exceptions into one-line :class:`~gearbox_sim.errors.ConfigError`.
* :func:`config_specs` builds the specs of a configuration; the ranges here repeat those that
  :mod:`gearbox_sim.config` enforces (a test checks they agree), and which parameters are live
  comes from :data:`gearbox_sim.simulation.driver.LIVE_PARAMETERS` (what the model can change at a
  chunk boundary); everything else (geometry, material, masses, stiffnesses, time grid, seed)
  is read-only.
* :func:`coerce_numbers` is a pre-set callback that accepts an integer for a floating-point
  parameter (``load_torque:=200``), which ROS would otherwise refuse as a type mismatch.

ROS descriptors express only closed ranges ``[from, to]``; where the configuration excludes a
bound (``gears.module`` in ``(0.0001, 0.1]``) the descriptor's description says so and the
configuration check, run in the node's on-set callback, refuses the bound itself.  Array
parameters get no range (rclpy checks ranges of scalars only); their elements are checked by the
configuration.
"""

import array
from dataclasses import dataclass

from gearbox_sim.config import flatten
from gearbox_sim.errors import ConfigError

#: dotted name -> (description with unit, lower bound, upper bound); None = no numeric range.
#: The bounds are those of gearbox_sim.config (test_simulator_node_params checks each one).
CONFIG_PARAMETERS = {
    "gears.teeth": ("tooth numbers Z of gears 1..4 (input pinion, intermediate wheel, "
                    "intermediate pinion, output wheel), each in [6, 1000]", None, None),
    "gears.module": ("module, m, in (0.0001, 0.1] (6 mm is 0.006)", 1e-4, 0.1),
    "gears.pressure_angle_deg": ("reference pressure angle, deg", 10.0, 35.0),
    "gears.face_width": ("face width of all gears, m, in (0, 2]", 0.0, 2.0),
    "gears.addendum_coefficient": ("basic rack addendum h_a*, modules, in (0, 2]", 0.0, 2.0),
    "gears.dedendum_coefficient": ("basic rack dedendum h_f*, modules, in (h_a*, 3]", 0.0, 3.0),
    "gears.root_fillet_coefficient": ("basic rack root fillet radius rho_f*, modules, at most "
                                      "(h_f* - h_a*) / (1 - sin alpha)", 0.0, 3.0),
    "gears.bore_diameter": ("bore (shaft) diameters of gears 1..4, m; root radius / bore "
                            "radius >= 1.4", None, None),
    "gears.profile_shift": ("profile shift coefficients x of gears 1..4, each in [-1, 1]",
                            None, None),
    "material.youngs_modulus": ("Young's modulus of the gears, Pa (steel 2.06e11)", 1e9, 1e12),
    "material.poisson_ratio": ("Poisson ratio of the gears, in [0, 0.5)", 0.0, 0.5),
    "material.density": ("density of the gears, kg/m^3", 500.0, 25000.0),
    "crack.gear": ("cracked gear, 1..4 (1 input pinion, 2 and 3 intermediate, 4 output)",
                   1, 4),
    "crack.tooth": ("cracked tooth, 1..Z of that gear", 1, 1000),
    "crack.length": ("root crack length q, m (0 = healthy; 5 mm is 0.005), below the depth "
                     "that crosses the tooth centre line", 0.0, 0.1),
    "crack.angle_deg": ("angle between crack and tooth centre line nu, deg, in (0, 90]",
                        0.0, 90.0),
    "friction.model": ("tooth friction model: smoothed-coulomb or coulomb", None, None),
    "friction.coefficient": ("mean tooth friction coefficient mu", 0.0, 0.3),
    "friction.sliding_velocity_scale": ("sliding speed v0 of the smoothed model, m/s, "
                                        "in (0, 10]", 0.0, 10.0),
    "errors.max_combined": ("maximum combined pitch + profile error of each mesh, m "
                            "(10 um is 1.0e-5)", 0.0, 1e-3),
    "dynamics.motor_inertia": ("motor rotor inertia, kg m^2, in (0, 1e4]", 0.0, 1e4),
    "dynamics.load_inertia": ("load inertia, kg m^2, in (0, 1e4]", 0.0, 1e4),
    "dynamics.gear_mass": ("masses of gears 1..4, kg (0 = steel disc from the geometry)",
                           None, None),
    "dynamics.gear_inertia": ("inertias of gears 1..4, kg m^2 (0 = from the geometry)",
                              None, None),
    "dynamics.bearing_mass": ("mass of each bearing housing, kg, in (0, 1e3]", 0.0, 1e3),
    "dynamics.bearing_stiffness": ("bearing support stiffness, N/m, in (0, 1e12]", 0.0, 1e12),
    "dynamics.bearing_damping": ("bearing support damping, N s/m", 0.0, 1e7),
    "dynamics.shaft_transverse_stiffness": ("shaft bending stiffness at a gear, N/m, "
                                            "in (0, 1e12]", 0.0, 1e12),
    "dynamics.shaft_torsional_stiffness": ("shaft torsional stiffness, N m/rad, in (0, 1e10]",
                                           0.0, 1e10),
    "dynamics.coupling_stiffness": ("coupling torsional stiffness, N m/rad, in (0, 1e10]",
                                    0.0, 1e10),
    "dynamics.coupling_damping": ("coupling torsional damping, N m s/rad", 0.0, 1e6),
    "dynamics.mesh_damping_ratio": ("mesh damping ratio zeta of c = 2 zeta sqrt(k m)",
                                    0.0, 1.0),
    "dynamics.speed_controller_bandwidth_hz": ("bandwidth of the motor speed controller, Hz, "
                                               "in (0, 100]", 0.0, 100.0),
    "dynamics.contact_loss": ("let the teeth separate (mesh force clamped at 0)", None, None),
    "operating.input_speed_rpm": ("input shaft speed set point, rev/min, in (0, 20000]",
                                  0.0, 20000.0),
    "operating.load_torque": ("load torque at the output shaft, N m", 0.0, 1e5),
    "sensors.sample_rate": ("sample rate of every sensor stream, Hz (>= 10 x mesh-1 "
                            "frequency)", 20000.0, 1e7),
    "sensors.seed": ("seed of the sensor noise (same seed, same data)", 0, 2 ** 63 - 1),
    "sensors.encoder.lines_per_revolution": ("encoder lines per revolution (0 = ideal angle)",
                                             0, 10 ** 7),
    "sensors.encoder.velocity_noise_density": ("encoder angular-velocity noise density, "
                                               "(rad/s)/sqrt(Hz)", 0.0, 10.0),
    "sensors.accelerometer.sensitivity": ("accelerometer sensitivity, V/(m/s^2), in (0, 10]",
                                          0.0, 10.0),
    "sensors.accelerometer.noise_density": ("accelerometer noise density, (m/s^2)/sqrt(Hz)",
                                            0.0, 10.0),
    "sensors.accelerometer.adc_bits": ("ADC resolution, bits (0 = no quantisation)", 0, 32),
    "sensors.accelerometer.adc_range": ("ADC full scale, +-V, in (0, 1000]", 0.0, 1000.0),
    "sensors.accelerometer.anti_alias": ("apply the anti-alias low-pass filter", None, None),
    "sensors.accelerometer.anti_alias_cutoff_hz": ("anti-alias cut-off, Hz, below half the "
                                                   "sample rate", 0.0, 1e7),
    "simulation.time_step": ("integration step, s, in (0, 0.001]; 1 / (sample_rate * "
                             "time_step) must be an integer", 0.0, 1e-3),
    "simulation.table_points_per_tooth": ("mesh-table grid points per tooth period",
                                          16, 100000),
    "simulation.chunk_duration": ("duration of one published chunk, s (a whole number of "
                                  "samples)", 1e-3, 60.0),
    "scenario.name": ("name of the scenario the configuration describes", None, None),
    "scenario.description": ("description of the scenario", None, None),
}
#: prefix -> description of the error-harmonic parameters (one 3-list per gear)
_HARMONICS = {
    "errors.profile_relative.": "relative profile-error harmonics a1, b1, c1 of eq. [2] of",
    "errors.pitch_relative.": "relative pitch-error harmonics a2, b2, c2 of eq. [3] of",
}


@dataclass(frozen=True)
class ParameterSpec:
    """One declared ROS parameter.

    Attributes
    ----------
    name : str
        Parameter name (dotted for nested configuration values).
    default : bool, int, float, str or list
        Default value; its Python type fixes the ROS parameter type.
    description : str
        What the value is, with its unit.
    lower, upper : int, float or None
        Closed range of a scalar number, or None (no range).
    read_only : bool
        True if the value cannot change after the node started.
    """

    name: str
    default: object
    description: str
    lower: object = None
    upper: object = None
    read_only: bool = False


def descriptor(spec):
    """Return the ``rcl_interfaces/ParameterDescriptor`` of a spec.

    Parameters
    ----------
    spec : ParameterSpec

    Returns
    -------
    rcl_interfaces.msg.ParameterDescriptor
        With ``type`` from the default, the description (plus " (read-only)"), and an
        ``IntegerRange`` or ``FloatingPointRange`` for a scalar number with bounds.
    """
    from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
    from rclpy.parameter import Parameter

    desc = ParameterDescriptor(
        name=spec.name, type=Parameter.Type.from_parameter_value(spec.default).value,
        description=spec.description + (" (read-only)" if spec.read_only else ""),
        read_only=spec.read_only)
    if spec.lower is not None and not isinstance(spec.default, bool):
        if isinstance(spec.default, int):
            desc.integer_range = [IntegerRange(from_value=int(spec.lower),
                                               to_value=int(spec.upper), step=0)]
        elif isinstance(spec.default, float):
            desc.floating_point_range = [FloatingPointRange(
                from_value=float(spec.lower), to_value=float(spec.upper), step=0.0)]
    return desc


def plain(value):
    """Return a parameter value as a plain Python value (``array.array`` -> list).

    Parameters
    ----------
    value : object
        ``Parameter.value`` as rclpy returns it.

    Returns
    -------
    bool, int, float, str or list
    """
    if isinstance(value, (array.array, tuple)):
        return list(value)
    if isinstance(value, list):
        return list(value)
    return value


def declare(node, specs):
    """Declare parameters on a node and return their values (overrides applied).

    Parameters
    ----------
    node : rclpy.node.Node
    specs : iterable of ParameterSpec

    Returns
    -------
    dict of str to value
        Name -> plain value in force after the overrides (``--params-file``, ``-p``,
        ``parameter_overrides``).

    Raises
    ------
    ConfigError
        An override of the wrong type or out of range (message names the parameter).
    """
    from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException

    values = {}
    for spec in specs:
        try:
            param = node.declare_parameter(spec.name, spec.default, descriptor(spec))
        except InvalidParameterTypeException as exc:
            kind = type(spec.default).__name__
            hint = " (write it with a decimal point, e.g. 200.0)" if kind == "float" else ""
            raise ConfigError(f"parameter {spec.name}: expected a {kind} value like "
                              f"{spec.default!r}{hint}; {exc}") from None
        except InvalidParameterValueException as exc:
            raise ConfigError(f"parameter {spec.name}: {exc}") from None
        values[spec.name] = plain(param.value)
    return values


def _plain_default(value):
    if isinstance(value, (list, tuple)):
        items = list(value)
        if any(isinstance(v, float) for v in items):
            return [float(v) for v in items]
        return items
    return value


def config_specs(config, live_prefixes=None):
    """Return the parameter specs of every value of a configuration.

    Parameters
    ----------
    config : GearboxConfig
        Supplies the defaults.
    live_prefixes : tuple of str, optional
        Dotted prefixes of the parameters that may change while running; default
        :data:`gearbox_sim.simulation.driver.LIVE_PARAMETERS`. The others are read-only.

    Returns
    -------
    list of ParameterSpec
        In the configuration's order.

    Raises
    ------
    ConfigError
        A configuration value with no entry in :data:`CONFIG_PARAMETERS` (a programming
        error: the table must follow the configuration).
    """
    if live_prefixes is None:
        from gearbox_sim.simulation.driver import LIVE_PARAMETERS
        live_prefixes = LIVE_PARAMETERS
    specs = []
    for name, value in flatten(config.to_dict()).items():
        if name in CONFIG_PARAMETERS:
            text, lo, hi = CONFIG_PARAMETERS[name]
        else:
            prefix = next((p for p in _HARMONICS if name.startswith(p)), None)
            if prefix is None:
                raise ConfigError(f"{name}: configuration value without a parameter "
                                  f"description in gearbox_sim.ros.node_params")
            text, lo, hi = f"{_HARMONICS[prefix]} {name[len(prefix):]}", None, None
        specs.append(ParameterSpec(name, _plain_default(value), text, lo, hi,
                                   read_only=not name.startswith(tuple(live_prefixes))))
    return specs


def coerce_numbers(node):
    """Return a pre-set callback that turns integers into floats for floating-point parameters.

    ROS refuses ``operating.load_torque:=200`` (an integer) for a double parameter; with this
    callback (``node.add_pre_set_parameters_callback(coerce_numbers(node))``) a live update
    accepts it as 200.0. Integer arrays for double-array parameters are converted likewise.

    Parameters
    ----------
    node : rclpy.node.Node

    Returns
    -------
    callable
        ``list of Parameter -> list of Parameter``.
    """
    from rclpy.parameter import Parameter

    def callback(parameters):
        out = []
        for p in parameters:
            if node.has_parameter(p.name):
                want = node.describe_parameter(p.name).type
                if (want == Parameter.Type.DOUBLE.value
                        and p.type_ == Parameter.Type.INTEGER):
                    p = Parameter(p.name, Parameter.Type.DOUBLE, float(p.value))
                elif (want == Parameter.Type.DOUBLE_ARRAY.value
                        and p.type_ == Parameter.Type.INTEGER_ARRAY):
                    p = Parameter(p.name, Parameter.Type.DOUBLE_ARRAY,
                                  [float(v) for v in p.value])
            out.append(p)
        return out
    return callback


def format_value(value):
    """Format a parameter value for a ``name=value`` change record.

    Parameters
    ----------
    value : object

    Returns
    -------
    str
        Floats in their shortest round-trip form, lists as ``[a, b, c]``.
    """
    if isinstance(value, (list, tuple, array.array)):
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value) if isinstance(value, float) else str(value)

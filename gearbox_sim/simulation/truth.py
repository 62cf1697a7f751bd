"""The ground truth of a run: what the ``/gearbox/scenario`` message of a configuration says."""


def scenario_truth(config, effective_sample_index):
    """Return the ground truth of a configuration as the fields of a ``Scenario`` message.

    Parameters
    ----------
    config : GearboxConfig
    effective_sample_index : int
        First sample from which the configuration holds.

    Returns
    -------
    dict
        Keys of :func:`gearbox_sim.interfaces.messages.scenario_message` (SI: rad/s, N m, m, rad).
    """
    c = config.crack
    return {
        "name": config.scenario.name, "description": config.scenario.description,
        "effective_sample_index": int(effective_sample_index),
        "sample_rate": config.sensors.sample_rate,
        "input_speed": config.operating.input_speed,
        "load_torque": config.operating.load_torque,
        "crack_gear": c.gear if c.length > 0.0 else 0, "crack_tooth": c.tooth,
        "crack_length": c.length, "crack_angle": c.angle,
        "max_geometric_error": config.errors.max_combined,
        "accelerometer_noise_density": config.sensors.accelerometer.noise_density,
        "random_seed": config.sensors.seed, "config_yaml": config.to_yaml(),
    }

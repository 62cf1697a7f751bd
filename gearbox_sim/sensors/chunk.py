"""One chunk of simulated sensor data: what the simulator produces and the messages carry.

The simulation (:mod:`gearbox_sim.simulation.driver`) returns a :class:`SensorChunk` per call; the
message layer (:mod:`gearbox_sim.interfaces.messages`) turns it into ROS messages and back. Sample
``i`` of the run is at time ``i / sample_rate`` after the start of the run.
"""

from dataclasses import dataclass, field

import numpy as np

#: accelerometer channels: bearings b1..b6, x (along the pressure line) and y
ACCEL_CHANNELS = tuple(f"b{b}_{axis}" for b in range(1, 7) for axis in ("x", "y"))
#: shafts, in order: input (gear 1), intermediate (gears 2 and 3), output (gear 4)
SHAFTS = ("input", "intermediate", "output")


@dataclass
class SensorChunk:
    """Sensor samples of ``n`` consecutive sample instants.

    Attributes
    ----------
    first_sample_index : int
        Index of the first sample since the start of the run.
    sample_rate : float
        Samples per second, Hz.
    accel : ndarray, shape (12, n)
        Bearing accelerations as measured, m/s^2, rows in :data:`ACCEL_CHANNELS` order.
    encoder_angle : ndarray, shape (3, n)
        Measured (quantised when the encoder has lines) unwrapped shaft angles, rad,
        rows in :data:`SHAFTS` order.
    encoder_velocity : ndarray, shape (3, n)
        Measured shaft angular velocities, rad/s.
    tach_times : list of 3 ndarrays
        Once-per-revolution pulse times per shaft, s since the start of the run, each in
        ``[t_start, t_end)`` of this chunk.
    accel_channels, shafts : tuple of str
        Channel and shaft names.
    """

    first_sample_index: int
    sample_rate: float
    accel: np.ndarray
    encoder_angle: np.ndarray
    encoder_velocity: np.ndarray
    tach_times: list
    accel_channels: tuple = ACCEL_CHANNELS
    shafts: tuple = SHAFTS
    extra: dict = field(default_factory=dict)

    @property
    def n(self):
        """Number of sample instants in the chunk."""
        return int(self.accel.shape[1])

    @property
    def t_start(self):
        """Time of the first sample, s since the start of the run."""
        return self.first_sample_index / self.sample_rate

    @property
    def t_end(self):
        """Time just after the last sample (start of the next chunk), s."""
        return (self.first_sample_index + self.n) / self.sample_rate

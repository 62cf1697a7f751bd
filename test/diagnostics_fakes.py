"""Synthetic gearbox sensor streams for the diagnostics tests (no physics, known answers).

:class:`SyntheticGearbox` produces :class:`gearbox_sim.sensors.chunk.SensorChunk` objects with the
layout of the simulator's: three shafts (input, intermediate 23/45 of it, output 25/47 of that),
exact tachometer pulses, encoder angle and angular velocity, and twelve bearing accelerations made
of mesh harmonics plus Gaussian noise. An optional root crack of one input-pinion tooth adds, once
per input revolution while that tooth is in mesh, a short dip of the angular velocity and a burst
of a 3 kHz resonance in the input bearings' accelerations - the local, once-per-revolution event
the indicators look for. The event is centred where the simulator's is: in the last pitch of
the cracked tooth's contact, ``k - 1 + (contact ratio - 1)`` to ``k + (contact ratio - 1)``
pitches after the pulse, the window the diagnostics attribute to tooth ``k`` of a driving pinion
(:data:`gearbox_diagnostics.pipeline.analysis.DEFAULT_GEARS`).
"""

import numpy as np

from gearbox_diagnostics.pipeline.analysis import DEFAULT_GEARS
from gearbox_sim.sensors.chunk import ACCEL_CHANNELS, SHAFTS, SensorChunk

# the layout is written out here, not taken from the library, so that a wrong mapping there
# is caught by the tests instead of mirrored in their input
#: tooth counts of gears 1..4 (the seed paper's gearbox)
Z1, Z2, Z3, Z4 = 23, 45, 25, 47
#: speed of each shaft over the input shaft's
RATIOS = (1.0, Z1 / Z2, Z1 / Z2 * Z3 / Z4)
#: shaft of each bearing 1..6 (each shaft on its own two bearings)
BEARING_SHAFT = {1: "input", 2: "input", 3: "intermediate", 4: "intermediate", 5: "output",
                 6: "output"}


class SyntheticGearbox:
    """A stateful synthetic sensor stream.

    Parameters
    ----------
    sample_rate : float
        Hz.
    chunk_samples : int
        Samples per chunk.
    speed : float or callable
        Input shaft speed, rev/s, or ``speed(t)`` for a time-varying one (t in s).
    crack_tooth : int
        Cracked input-pinion tooth (0 = healthy).
    crack_from : float
        Time from which the crack is present, s.
    crack_size : float
        Relative severity (1 = clearly visible in one average of 50 revolutions).
    noise : float
        Standard deviation of the accelerometer noise, m/s^2.
    seed : int
        Noise seed.
    """

    def __init__(self, sample_rate=20000.0, chunk_samples=1000, speed=20.0, crack_tooth=0,
                 crack_from=0.0, crack_size=1.0, noise=0.5, seed=0):
        self.fs = float(sample_rate)
        self.n = int(chunk_samples)
        self.speed = speed if callable(speed) else (lambda t, s=float(speed): s + 0.0 * t)
        self.crack_tooth = int(crack_tooth)
        self.crack_from = float(crack_from)
        self.crack_size = float(crack_size)
        self.noise = float(noise)
        self.rng = np.random.default_rng(seed)
        self.index = 0
        self._revs = 0.0          # input shaft revolutions at sample `index`

    def restart(self):
        """Start a new run at sample 0 (the simulator restarted)."""
        self.index = 0
        self._revs = 0.0

    def advance(self, n=None):
        """Return the next chunk of ``n`` samples (default :attr:`n`)."""
        n = self.n if n is None else int(n)
        i = self.index + np.arange(n + 1)
        t = i / self.fs
        f = self.speed(t)
        # input shaft revolutions by the trapezoid rule (exact for piecewise-linear speed)
        revs = self._revs + np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) / self.fs)])
        tt, ff, rr = t[:-1], f[:-1], revs[:-1]
        u = np.mod(rr, 1.0)
        cracked = self.crack_tooth > 0 and tt[-1] >= self.crack_from
        g = np.zeros(n)
        if cracked:
            centre = (self.crack_tooth - 0.5 + DEFAULT_GEARS[0].tooth_offset) / Z1
            d = (u - centre + 0.5) % 1.0 - 0.5
            g = np.exp(-0.5 * (d / (0.15 / Z1)) ** 2) * self.crack_size
            g[tt < self.crack_from] = 0.0
        ang = [2 * np.pi * rr * r for r in RATIOS]
        vel = [2 * np.pi * ff * r for r in RATIOS]
        m1 = Z1 * ang[0]           # mesh 1 phase (gear 1 / gear 2)
        m2 = Z3 * ang[1]           # mesh 2 phase (gear 3 / gear 4)
        # angular velocity: mesh ripple, tiny noise, the crack's dip
        ev = np.vstack([
            vel[0] * (1 + 2e-4 * np.cos(m1) - 2e-3 * g) + 1e-3 * self.rng.standard_normal(n),
            vel[1] * (1 + 2e-4 * np.cos(m1) + 1e-4 * np.cos(m2))
            + 1e-3 * self.rng.standard_normal(n),
            vel[2] * (1 + 1e-4 * np.cos(m2)) + 1e-3 * self.rng.standard_normal(n)])
        ring = g * np.sin(2 * np.pi * 3000.0 * tt)
        shaft_signal = {
            "input": 2.0 * np.sin(m1) + 0.7 * np.sin(2 * m1 + 0.4) + 3.0 * ring,
            "intermediate": 1.5 * np.sin(m1 + 0.3) + 1.5 * np.sin(m2) + 0.5 * np.sin(2 * m2),
            "output": 1.2 * np.sin(m2 + 0.8) + 0.4 * np.sin(2 * m2 + 0.1)}
        acc = np.empty((len(ACCEL_CHANNELS), n))
        for c, name in enumerate(ACCEL_CHANNELS):
            b = int(name[1])
            scale = 1.0 if name.endswith("_x") else 0.6
            acc[c] = (scale * shaft_signal[BEARING_SHAFT[b]]
                      + self.noise * self.rng.standard_normal(n))
        tach = []
        for r in RATIOS:
            # integers k in [a, b); a revolution count within 1e-9 of an integer is that
            # integer (the cumulative sum's rounding must not move a pulse across chunks)
            a, b = (round(v) if abs(v - round(v)) < 1e-9 else v
                    for v in (revs[0] * r, revs[-1] * r))
            ks = np.arange(np.ceil(a), np.ceil(b))
            # pulse k: time at which the shaft completes k revolutions (linear in-sample)
            tach.append(np.interp(ks, revs * r, t))
        chunk = SensorChunk(first_sample_index=self.index, sample_rate=self.fs, accel=acc,
                            encoder_angle=np.vstack(ang), encoder_velocity=ev,
                            tach_times=tach, accel_channels=ACCEL_CHANNELS, shafts=SHAFTS)
        self.index += n
        self._revs = revs[-1]
        return chunk

"""Angle-domain time-synchronous averaging (TSA) from once-per-revolution tachometer pulses.

Each revolution between two consecutive pulses of a shaft is resampled at ``P`` equally spaced
shaft angles (``P`` a multiple of the tooth count of every gear on that shaft) and ``N``
revolutions are averaged (McFadden & Smith 1985; McFadden 1987; Zakrajsek, Townsend & Decker
1993). Components synchronous with the shaft add coherently; noise and non-synchronous
components fall as ``1/sqrt(N)`` (comb filter ``|sin(N pi f T) / (N sin(pi f T))|``).

Angle map (the choice made here)
--------------------------------
Pulse ``k`` marks shaft angle ``2 pi k`` (angle 0 of revolution ``k``). The time at which the
shaft reaches angle ``2 pi (k + u)``, ``0 <= u < 1``, is read off a piecewise-cubic Hermite
interpolant (PCHIP, Fritsch & Carlson 1980) of pulse time against revolution number, not off a
straight line between two pulses. With unit spacing in revolution number the PCHIP slope at an
interior pulse is the harmonic mean of the two adjacent pulse periods; at the first and last
pulse of a run of pulses the one-sided three-point formula of
``scipy.interpolate.PchipInterpolator`` is used (clipped at zero). Hence the time-angle map of
revolution ``k`` depends on pulses ``k-1 .. k+2`` only, it is monotone (time never runs
backwards), exact for constant speed, and follows a speed that changes from one revolution to
the next (ramps, slow oscillation) with a smooth, continuous speed estimate. A causal variant
(:func:`causal_slopes`: backward three-point slopes, past pulses only) lets a stream resample a
revolution as soon as its closing pulse is in, a revolution earlier, at some loss of accuracy
under speed changes. Speed fluctuations faster than once per revolution (e.g. torsional
vibration at the mesh frequency) cannot be seen by a once-per-revolution tachometer;
they remain in the signal, as they do in every tachometer-based TSA.

The signal is then read at those times with Keys' cubic-convolution interpolation (Keys 1981,
``a = -0.5``; four samples per point, third-order accurate) or, optionally, linearly. A
revolution whose four-sample interpolation support is not entirely inside the samples given is
not used (it is counted, never extrapolated).

Tooth numbering
---------------
Tooth 1 is the tooth entering mesh at the shaft's tachometer pulse (angle 0) and teeth are
numbered in the direction of rotation, so TSA point ``j`` of ``P`` belongs to tooth
``floor(j * Z / P) + 1`` (:func:`tooth_of_point`); no offset is applied unless asked for.
"""

from dataclasses import dataclass
from math import gcd

import numpy as np

from gearbox_sim.errors import GearboxError


class SignalError(GearboxError, ValueError):
    """Signal or pulse input that cannot be averaged (shape, NaN, too few pulses...)."""


def _lcm(values):
    out = 1
    for v in values:
        out = out * int(v) // gcd(out, int(v))
    return out


def points_per_revolution(teeth, samples_per_rev, oversample=1.0):
    """Smallest number of points per revolution that fits the teeth and the sampling.

    Parameters
    ----------
    teeth : int or sequence of int
        Tooth counts of the gears on the shaft; the result is a multiple of their least
        common multiple so that every tooth spans a whole number of points.
    samples_per_rev : float
        Samples per shaft revolution (sample rate times revolution period).
    oversample : float, optional
        Ratio of points to samples per revolution to reach at least (default 1: no fewer
        points than samples, so resampling never decimates).

    Returns
    -------
    int
        ``P = L * ceil(oversample * samples_per_rev / L)``, ``L = lcm(teeth)``.
    """
    teeth = np.atleast_1d(teeth)
    if teeth.size == 0 or np.any(teeth < 1) or np.any(teeth != np.round(teeth)):
        raise SignalError(f"teeth must be positive integers, got {teeth.tolist()}")
    if not np.isfinite(samples_per_rev) or samples_per_rev <= 0:
        raise SignalError(f"samples_per_rev must be finite and > 0, got {samples_per_rev}")
    if not np.isfinite(oversample) or oversample <= 0:
        raise SignalError(f"oversample must be finite and > 0, got {oversample}")
    lcm = _lcm(teeth.astype(int))
    return int(lcm * max(1, int(np.ceil(oversample * samples_per_rev / lcm))))


def tooth_of_point(j, points_per_rev, teeth, offset=0.0):
    """Tooth number (1..Z) that TSA point ``j`` belongs to.

    Parameters
    ----------
    j : int or ndarray of int
        Point index in ``0 .. points_per_rev - 1``.
    points_per_rev : int
        Points per revolution ``P``.
    teeth : int
        Tooth count ``Z`` of the gear.
    offset : float, optional
        Angle, in tooth pitches, from the tachometer pulse to the entry in mesh of tooth 1
        (default 0: tooth 1 enters mesh at the pulse).

    Returns
    -------
    int or ndarray of int
        ``(floor(j * Z / P - offset) mod Z) + 1``.
    """
    j = np.asarray(j)
    tooth = (np.floor(j * teeth / points_per_rev - offset).astype(int) % int(teeth)) + 1
    return tooth if tooth.ndim else int(tooth)


def check_pulses(pulse_times, minimum=2, name="pulse_times"):
    """Validate tachometer pulse times and return them as a float array.

    Parameters
    ----------
    pulse_times : array_like, shape (M,)
        Pulse times, s; finite and strictly increasing.
    minimum : int, optional
        Minimum number of pulses required.
    name : str, optional
        Name used in the error message.

    Returns
    -------
    ndarray, shape (M,)
        The pulse times as float64.

    Raises
    ------
    SignalError
        If the array is not 1-D, has fewer than ``minimum`` pulses, holds a non-finite value
        or is not strictly increasing.
    """
    t = np.asarray(pulse_times, dtype=float)
    if t.ndim != 1:
        raise SignalError(f"{name} must be 1-D, got shape {t.shape}")
    if t.size < minimum:
        what = "no tachometer pulses" if t.size == 0 else f"only {t.size} tachometer pulse(s)"
        raise SignalError(f"{name}: {what}; at least {minimum} are needed "
                          f"(a revolution lies between two pulses)")
    if not np.all(np.isfinite(t)):
        raise SignalError(f"{name} holds a non-finite value at index "
                          f"{int(np.flatnonzero(~np.isfinite(t))[0])}")
    if t.size > 1 and np.any(np.diff(t) <= 0):
        i = int(np.flatnonzero(np.diff(t) <= 0)[0])
        raise SignalError(f"{name} must be strictly increasing; t[{i + 1}] = {t[i + 1]!r} "
                          f"<= t[{i}] = {t[i]!r}")
    return t


def node_slopes(periods, closed_start=True, closed_end=True):
    """PCHIP slopes ``dt/dk`` (s per revolution) at the pulses of a run of pulses.

    Parameters
    ----------
    periods : ndarray, shape (M - 1,)
        Consecutive pulse intervals, s, all > 0.
    closed_start, closed_end : bool, optional
        Whether the first / last pulse is the end of the run (one-sided three-point slope,
        as ``scipy.interpolate.PchipInterpolator``); if False, the caller supplies an interval
        beyond it in ``periods`` and no slope is returned for that outer pulse.

    Returns
    -------
    ndarray
        Slopes at the pulses that have both neighbours, plus the closed ends: shape
        ``(M - 2 + closed_start + closed_end,)``.
    """
    p = np.asarray(periods, dtype=float)
    inner = 2.0 / (1.0 / p[:-1] + 1.0 / p[1:])
    parts = []
    if closed_start:
        parts.append([_end_slope(p[0], p[1]) if p.size > 1 else p[0]])
    parts.append(inner)
    if closed_end:
        parts.append([_end_slope(p[-1], p[-2]) if p.size > 1 else p[-1]])
    return np.concatenate(parts)


def causal_slopes(periods):
    """Slopes ``dt/dk`` at the pulses of a run from the preceding intervals only.

    The slope at pulse ``k`` is the backward three-point formula
    ``(3 p[k-1] - p[k-2]) / 2`` (clipped as PCHIP's end slope), and ``p[0]`` at the first two
    pulses, so a revolution can be resampled as soon as its closing pulse is in (no wait for the
    next one). Shared by both revolutions at each pulse: the map stays continuous with a
    continuous speed.

    Parameters
    ----------
    periods : ndarray, shape (M - 1,)
        Consecutive pulse intervals from the first pulse of the run, s.

    Returns
    -------
    ndarray, shape (M,)
        Slope at each pulse, s per revolution.
    """
    p = np.asarray(periods, dtype=float)
    d = np.empty(p.size + 1)
    d[:2] = p[0]
    for k in range(2, p.size + 1):
        d[k] = _end_slope(p[k - 1], p[k - 2])
    return d


def _end_slope(p0, p1):
    # three-point, shape-preserving end slope with unit spacing (scipy _edge_case)
    d = 0.5 * (3.0 * p0 - p1)
    if d <= 0.0:
        return 0.0
    return min(d, 3.0 * p0)


def angle_times(t_start, t_end, d_start, d_end, points_per_rev):
    """Return the times at ``P`` equally spaced angles of each revolution (Hermite map).

    Parameters
    ----------
    t_start, t_end : ndarray, shape (R,)
        Pulse times opening and closing each revolution, s.
    d_start, d_end : ndarray, shape (R,)
        PCHIP slopes ``dt/dk`` at those pulses, s per revolution (:func:`node_slopes`).
    points_per_rev : int
        Points per revolution ``P``.

    Returns
    -------
    ndarray, shape (R, P)
        Time at angle ``2 pi j / P`` of each revolution, s.
    """
    t0, t1 = np.asarray(t_start, float)[:, None], np.asarray(t_end, float)[:, None]
    d0, d1 = np.asarray(d_start, float)[:, None], np.asarray(d_end, float)[:, None]
    # Hermite basis in power form: t0 + u (d0 + u (c2 + u c3)), in place
    c2 = 3.0 * (t1 - t0) - 2.0 * d0 - d1
    c3 = 2.0 * (t0 - t1) + d0 + d1
    u = np.arange(points_per_rev) / points_per_rev
    out = u * c3
    out += c2
    out *= u
    out += d0
    out *= u
    out += t0
    return out


def pulse_map(pulse_times, points_per_rev, causal=False):
    """Angle-to-time map of every revolution of one run of consecutive pulses.

    Parameters
    ----------
    pulse_times : array_like, shape (M,)
        Consecutive once-per-revolution pulse times, s (M >= 2; no pulse missing).
    points_per_rev : int
        Points per revolution ``P``.
    causal : bool, optional
        Use :func:`causal_slopes` (past pulses only) instead of the PCHIP slopes.

    Returns
    -------
    ndarray, shape (M - 1, P)
        Time at angle ``2 pi j / P`` of revolution ``k`` (between pulses ``k`` and ``k + 1``).
    """
    t = check_pulses(pulse_times)
    d = causal_slopes(np.diff(t)) if causal else node_slopes(np.diff(t))
    return angle_times(t[:-1], t[1:], d[:-1], d[1:], points_per_rev)


def interpolation_support(times, fs, first_sample_index, n, kind="cubic"):
    """Which revolutions can be read from ``n`` samples, and the sample positions.

    Parameters
    ----------
    times : ndarray, shape (R, P)
        Times to read, s since the start of the run.
    fs : float
        Sample rate, Hz.
    first_sample_index : int
        Run index of the first of the ``n`` samples.
    n : int
        Number of samples available.
    kind : {"cubic", "linear"}
        Interpolation kernel.

    Returns
    -------
    pos : ndarray, shape (R, P)
        Fractional positions in the sample array.
    ok : ndarray of bool, shape (R,)
        True where the whole interpolation support of the revolution lies in ``0 .. n-1``.
    """
    pos = times * fs - first_sample_index
    lo_pad, hi_pad = (1, 2) if kind == "cubic" else (0, 1)
    lo = np.floor(pos[:, 0]) - lo_pad
    hi = np.floor(pos[:, -1]) + hi_pad
    return pos, (lo >= 0) & (hi <= n - 1)


#: points per block in :func:`read_at` (temporaries stay in cache: ~3x faster than whole arrays)
_BLOCK = 8192


def read_at(x, pos, kind="cubic"):
    """Read samples at fractional positions (Keys cubic convolution or linear).

    Parameters
    ----------
    x : ndarray, shape (C, n)
        Samples of ``C`` channels.
    pos : ndarray, shape (...)
        Fractional positions, each with its whole support inside ``0 .. n-1`` (positions
        >= 1 for the cubic kernel, >= 0 for the linear one; see
        :func:`interpolation_support`).
    kind : {"cubic", "linear"}
        Keys (1981) cubic convolution with ``a = -0.5``, or linear.

    Returns
    -------
    ndarray, shape (C, ...)
        Interpolated values.
    """
    if kind not in ("cubic", "linear"):
        raise SignalError(f"kind must be 'cubic' or 'linear', got {kind!r}")
    flat = np.ascontiguousarray(pos, dtype=float).ravel()
    out = np.empty((x.shape[0], flat.size))
    views = [(x[c], x[c, 1:], x[c, 2:], x[c, 3:]) for c in range(x.shape[0])]
    for s in range(0, flat.size, _BLOCK):
        q = flat[s:s + _BLOCK]
        i = q.astype(np.intp)       # q >= 0: truncation is floor
        f = q - i
        o = out[:, s:s + _BLOCK]
        if kind == "linear":
            g = 1.0 - f
            for c, (x0, x1, _, _) in enumerate(views):
                np.multiply(np.take(x0, i), g, out=o[c])
                o[c] += np.take(x1, i) * f
            continue
        # Keys weights, Horner form, for samples i-1 .. i+2
        f2 = f * f
        w0 = 1.0 - 0.5 * f
        w0 *= f
        w0 -= 0.5
        w0 *= f
        w1 = 1.5 * f
        w1 -= 2.5
        w1 *= f2
        w1 += 1.0
        w2 = -1.5 * f
        w2 += 2.0
        w2 *= f
        w2 += 0.5
        w2 *= f
        w3 = 0.5 * f
        w3 -= 0.5
        w3 *= f2
        i -= 1
        for c, (xm, x0, x1, x2) in enumerate(views):
            np.multiply(np.take(xm, i), w0, out=o[c])
            o[c] += np.take(x0, i) * w1
            o[c] += np.take(x1, i) * w2
            o[c] += np.take(x2, i) * w3
    return out.reshape((x.shape[0],) + np.shape(pos))


def check_samples(x, name="x"):
    """Validate a sample array and return it as float64 of shape (C, n).

    Parameters
    ----------
    x : array_like, shape (n,) or (C, n)
        Samples of one or ``C`` channels.
    name : str, optional
        Name used in error messages.

    Returns
    -------
    ndarray, shape (C, n)
        The samples, float64.

    Raises
    ------
    SignalError
        If ``x`` is not 1-D or 2-D, is empty or holds a non-finite value.
    """
    a = np.asarray(x, dtype=float)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2:
        raise SignalError(f"{name} must have shape (n,) or (channels, n), got {a.shape}")
    if a.shape[1] == 0:
        raise SignalError(f"{name} holds no samples")
    bad = ~np.isfinite(a)
    if bad.any():
        c, i = np.argwhere(bad)[0]
        raise SignalError(f"{name} holds a non-finite value ({a[c, i]}) in channel {c} at "
                          f"sample {i}; NaN/inf cannot be averaged")
    return a


@dataclass
class TSAResult:
    """Synchronous average of one record.

    Attributes
    ----------
    average : ndarray, shape (P,) or (C, P)
        The averaged revolution, in the unit of the input; point ``j`` is at shaft angle
        ``2 pi j / P`` after the pulse. 1-D when the input was 1-D.
    revolutions : int
        Number of revolutions averaged, ``N``.
    skipped : int
        Revolutions between the pulses given that could not be read (interpolation support
        outside the samples).
    t_first, t_last : float
        Start of the first and end of the last revolution averaged, s.
    periods : ndarray, shape (N,)
        Period of each revolution averaged, s.
    rows : ndarray, shape (N, P) or (C, N, P), or None
        The resampled revolutions, if asked for.
    """

    average: np.ndarray
    revolutions: int
    skipped: int
    t_first: float
    t_last: float
    periods: np.ndarray
    rows: np.ndarray = None


def tsa(x, fs, pulse_times, points_per_rev, first_sample_index=0, kind="cubic",
        return_rows=False, causal=False):
    """Time-synchronous average of a record (block form).

    Parameters
    ----------
    x : array_like, shape (n,) or (C, n)
        Samples of one or ``C`` channels; sample ``i`` at time
        ``(first_sample_index + i) / fs``.
    fs : float
        Sample rate, Hz.
    pulse_times : array_like, shape (M,)
        Consecutive once-per-revolution pulse times of the shaft, s, M >= 2; every
        revolution between two consecutive pulses whose samples are present is used.
    points_per_rev : int
        Points per revolution ``P`` (>= 8; use a multiple of the tooth count, see
        :func:`points_per_revolution`).
    first_sample_index : int, optional
        Run index of ``x[..., 0]``.
    kind : {"cubic", "linear"}, optional
        Sample interpolation kernel (default Keys cubic).
    return_rows : bool, optional
        Also return every resampled revolution.
    causal : bool, optional
        Angle map from past pulses only (:func:`causal_slopes`), as the low-latency streaming
        mode uses.

    Returns
    -------
    TSAResult
        The average and its bookkeeping.

    Raises
    ------
    SignalError
        For NaN/inf samples, fewer than two pulses, non-increasing pulses, a bad sample rate
        or point count, or when no revolution lies inside the samples.
    """
    one_d = np.ndim(x) == 1
    a = check_samples(x)
    fs = check_rate(fs)
    p = check_points(points_per_rev)
    t = check_pulses(pulse_times)
    times = pulse_map(t, p, causal)
    pos, ok = interpolation_support(times, fs, first_sample_index, a.shape[1], kind)
    if not ok.any():
        raise SignalError(
            f"no revolution between the {t.size} pulses ({t[0]:.6g} .. {t[-1]:.6g} s) lies "
            f"inside the samples ({first_sample_index / fs:.6g} .. "
            f"{(first_sample_index + a.shape[1] - 1) / fs:.6g} s)")
    rows = read_at(a, pos[ok], kind)
    avg = rows.mean(axis=1)
    used = np.flatnonzero(ok)
    periods = (t[1:] - t[:-1])[used]
    return TSAResult(
        average=avg[0] if one_d else avg, revolutions=int(used.size),
        skipped=int(ok.size - used.size), t_first=float(t[used[0]]),
        t_last=float(t[used[-1] + 1]), periods=periods,
        rows=(rows[0] if one_d else rows) if return_rows else None)


def check_rate(fs):
    """Validate a sample rate.

    Parameters
    ----------
    fs : float
        Sample rate, Hz.

    Returns
    -------
    float
        The rate, Hz.

    Raises
    ------
    SignalError
        If ``fs`` is not a finite number > 0.
    """
    try:
        fs = float(fs)
    except (TypeError, ValueError):
        raise SignalError(f"sample rate must be a number, got {fs!r}") from None
    if not np.isfinite(fs) or fs <= 0:
        raise SignalError(f"sample rate must be finite and > 0 Hz, got {fs}")
    return fs


def check_points(points_per_rev):
    """Validate a number of points per revolution.

    Parameters
    ----------
    points_per_rev : int
        Points per revolution ``P``.

    Returns
    -------
    int
        ``P``.

    Raises
    ------
    SignalError
        If ``P`` is not an integer >= 8.
    """
    if int(points_per_rev) != points_per_rev or points_per_rev < 8:
        raise SignalError(f"points_per_rev must be an integer >= 8, got {points_per_rev!r}")
    return int(points_per_rev)

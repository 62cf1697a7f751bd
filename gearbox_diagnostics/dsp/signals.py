"""Signals derived from a synchronous average: regular, residual, difference, envelope, AM/PM.

A TSA of ``P`` points covers exactly one shaft revolution, so its discrete Fourier transform is
an order spectrum: bin ``k`` is shaft order ``k`` (``k`` cycles per revolution). Every derived
signal here is built by keeping or removing whole orders of that spectrum, which is exact for a
periodic record (no filter transients, no edge effects).

Definitions (sources: Zakrajsek, Townsend & Decker 1993, NASA TM-105950; Lebold, McClintic,
Campbell, Byington & Maynard 2000; McFadden 1986; the MATLAB Predictive Maintenance Toolbox
functions ``tsaregular``, ``tsaresidual``, ``tsadifference``):

* regular signal: the mean, shaft orders ``1 .. shaft_orders`` and every harmonic of every mesh
  on the shaft below the Nyquist order, optionally with ``sidebands`` orders either side of each
  mesh harmonic;
* residual ``r``: TSA minus the regular signal without sidebands (Zakrajsek's residual for NA4:
  shaft and mesh harmonics removed, first-order sidebands kept);
* difference ``d``: TSA minus the regular signal with first-order sidebands (Zakrajsek's
  difference signal for FM4, M6A, M8A and ER).

Choices where the sources are loose: "shaft frequency and harmonics" cannot mean every shaft
order (in a TSA every component is a shaft order), so ``shaft_orders`` defaults to 3, the orders
the project's pitch-error model (seed paper eq. [3]) puts there; "mesh harmonics" means all of
them up to the Nyquist order ``P / 2`` (so a purely tooth-periodic signal has a residual of
zero); the mean is part of the regular signal, so residual and difference have zero mean. On a
shaft with two gears (the intermediate shaft) the harmonics of both meshes are regular.

Narrow-band envelope and demodulation (McFadden 1986): the orders ``c - B .. c + B`` around the
carrier ``c = h Z`` (mesh harmonic ``h``) are kept on the positive side only (doubled), giving
the analytic narrow-band signal ``a(theta)``; its modulus is the amplitude (envelope) and
``unwrap(arg a) - c theta`` (mean removed) is the phase modulation, over one revolution: the
paper's Figure 7. The default half-band ``B`` is the widest that reaches neither the next or
previous harmonic of the same mesh (``floor((Z - 1) / 2)``) nor a harmonic of another mesh on
the same shaft.
"""

from dataclasses import dataclass

import numpy as np

from gearbox_diagnostics.dsp.tsa import SignalError


def _as_tsa(x, name="tsa"):
    a = np.asarray(x, dtype=float)
    if a.ndim != 1 or a.size < 8:
        raise SignalError(f"{name} must be 1-D with at least 8 points, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise SignalError(f"{name} holds a non-finite value")
    return a


def _mesh_list(mesh_orders):
    m = [int(z) for z in np.atleast_1d(mesh_orders)]
    if not m or any(z < 1 for z in m):
        raise SignalError(f"mesh_orders must be positive integers, got {m}")
    return m


def mesh_harmonics(mesh_order, points_per_rev, harmonics=None):
    """Orders of the harmonics of one mesh up to the Nyquist order.

    Parameters
    ----------
    mesh_order : int
        Mesh fundamental in shaft orders (the gear's tooth count ``Z``).
    points_per_rev : int
        TSA length ``P``.
    harmonics : int, optional
        Keep only harmonics ``1 .. harmonics``; default all with order ``<= P / 2``.

    Returns
    -------
    ndarray of int, shape (H,)
        ``h * mesh_order`` for ``h = 1 .. H``.
    """
    top = points_per_rev // 2
    h = np.arange(1, top // int(mesh_order) + 1)
    if harmonics is not None:
        h = h[:int(harmonics)]
    return h * int(mesh_order)


def regular_orders(points_per_rev, mesh_orders, shaft_orders=3, sidebands=0, harmonics=None):
    """Boolean mask of the orders that make up the regular signal.

    Parameters
    ----------
    points_per_rev : int
        TSA length ``P``.
    mesh_orders : int or sequence of int
        Mesh fundamentals on the shaft, in shaft orders.
    shaft_orders : int, optional
        Shaft orders ``1 .. shaft_orders`` are regular (default 3).
    sidebands : int, optional
        Orders ``1 .. sidebands`` either side of each mesh harmonic are regular too.
    harmonics : int, optional
        Number of mesh harmonics, default all up to the Nyquist order.

    Returns
    -------
    ndarray of bool, shape (P // 2 + 1,)
        True for each regular order of the ``rfft`` of the TSA (order 0, the mean, is always
        regular).
    """
    n_bins = points_per_rev // 2 + 1
    keep = np.zeros(n_bins, dtype=bool)
    keep[0] = True
    keep[1:min(int(shaft_orders), n_bins - 1) + 1] = True
    for z in _mesh_list(mesh_orders):
        for c in mesh_harmonics(z, points_per_rev, harmonics):
            lo, hi = max(c - int(sidebands), 0), min(c + int(sidebands), n_bins - 1)
            keep[lo:hi + 1] = True
    return keep


def _keep(x, mask):
    spec = np.fft.rfft(x)
    return np.fft.irfft(np.where(mask, spec, 0.0), n=x.size)


def regular(x, mesh_orders, shaft_orders=3, sidebands=0, harmonics=None):
    """Regular signal: mean, low shaft orders and mesh harmonics (and sidebands) of a TSA.

    Parameters
    ----------
    x : array_like, shape (P,)
        Synchronous average over one revolution.
    mesh_orders : int or sequence of int
        Mesh fundamentals on the shaft, in shaft orders.
    shaft_orders, sidebands, harmonics : int, optional
        See :func:`regular_orders`.

    Returns
    -------
    ndarray, shape (P,)
        The regular part, in the unit of ``x``.
    """
    a = _as_tsa(x)
    return _keep(a, regular_orders(a.size, mesh_orders, shaft_orders, sidebands, harmonics))


def residual(x, mesh_orders, shaft_orders=3, harmonics=None):
    """Residual signal: TSA minus mean, shaft orders and mesh harmonics.

    Parameters
    ----------
    x : array_like, shape (P,)
        Synchronous average over one revolution.
    mesh_orders : int or sequence of int
        Mesh fundamentals on the shaft, in shaft orders.
    shaft_orders, harmonics : int, optional
        See :func:`regular_orders`.

    Returns
    -------
    ndarray, shape (P,)
        Residual, zero mean, unit of ``x``.
    """
    a = _as_tsa(x)
    return _keep(a, ~regular_orders(a.size, mesh_orders, shaft_orders, 0, harmonics))


def difference(x, mesh_orders, shaft_orders=3, sidebands=1, harmonics=None):
    """Difference signal: TSA minus the regular signal with first-order sidebands.

    Parameters
    ----------
    x : array_like, shape (P,)
        Synchronous average over one revolution.
    mesh_orders : int or sequence of int
        Mesh fundamentals on the shaft, in shaft orders.
    shaft_orders, sidebands, harmonics : int, optional
        See :func:`regular_orders` (default one sideband either side).

    Returns
    -------
    ndarray, shape (P,)
        Difference signal, zero mean, unit of ``x``.
    """
    a = _as_tsa(x)
    return _keep(a, ~regular_orders(a.size, mesh_orders, shaft_orders, sidebands, harmonics))


def amplitude_spectrum(x, rms=False):
    """One-sided amplitude spectrum of a TSA against shaft order.

    Parameters
    ----------
    x : array_like, shape (P,)
        Synchronous average over one revolution.
    rms : bool, optional
        Return RMS amplitudes (peak / sqrt(2) for orders > 0, as the paper's Figure 6)
        instead of peak amplitudes.

    Returns
    -------
    orders : ndarray of int, shape (P // 2 + 1,)
        Shaft orders.
    amplitude : ndarray, shape (P // 2 + 1,)
        Amplitude of each order, unit of ``x``: ``A cos(k theta + phi)`` gives ``A`` at
        order ``k`` (``A / sqrt(2)`` if ``rms``); order 0 is the mean.
    """
    a = _as_tsa(x)
    p = a.size
    amp = np.abs(np.fft.rfft(a)) / p
    amp[1:] *= 2.0
    if p % 2 == 0:
        amp[-1] /= 2.0
    if rms:
        amp[1:] /= np.sqrt(2.0)
    return np.arange(amp.size), amp


def default_half_band(carrier, mesh_orders, points_per_rev):
    """Widest half-band around a carrier that excludes every other mesh harmonic.

    Parameters
    ----------
    carrier : int
        Carrier order (``h * Z`` of the gear of interest).
    mesh_orders : int or sequence of int
        Mesh fundamentals on the shaft; the first is the gear of interest.
    points_per_rev : int
        TSA length ``P``.

    Returns
    -------
    int
        Half-band ``B`` in shaft orders, >= 1.
    """
    meshes = _mesh_list(mesh_orders)
    band = (meshes[0] - 1) // 2
    for z in meshes:
        for c in mesh_harmonics(z, points_per_rev):
            if c != carrier:
                band = min(band, abs(c - carrier) - 1)
    top = (points_per_rev - 1) // 2
    band = min(band, carrier - 1, top - carrier)
    if band < 1:
        raise SignalError(f"no room for a band around order {carrier} with meshes {meshes} "
                          f"and P = {points_per_rev}")
    return int(band)


def narrowband(x, carrier, half_band):
    """Analytic narrow-band signal around a carrier order.

    Parameters
    ----------
    x : array_like, shape (P,)
        Synchronous average over one revolution.
    carrier : int
        Carrier order, e.g. the mesh fundamental ``Z``.
    half_band : int
        Orders ``carrier - half_band .. carrier + half_band`` are kept.

    Returns
    -------
    ndarray of complex, shape (P,)
        Analytic signal whose real part is the band-passed TSA.
    """
    a = _as_tsa(x)
    p = a.size
    lo, hi = int(carrier) - int(half_band), int(carrier) + int(half_band)
    if lo < 1 or hi > (p - 1) // 2:
        raise SignalError(f"band {lo}..{hi} must lie within orders 1..{(p - 1) // 2} "
                          f"for P = {p}")
    spec = np.fft.fft(a)
    out = np.zeros(p, dtype=complex)
    out[lo:hi + 1] = 2.0 * spec[lo:hi + 1]
    return np.fft.ifft(out)


def envelope(x, carrier, half_band):
    """Narrow-band envelope (Hilbert amplitude) around a carrier order.

    Parameters
    ----------
    x : array_like, shape (P,)
        Synchronous average over one revolution.
    carrier, half_band : int
        See :func:`narrowband`.

    Returns
    -------
    ndarray, shape (P,)
        Envelope, unit of ``x``.
    """
    return np.abs(narrowband(x, carrier, half_band))


@dataclass
class Demodulation:
    """Amplitude and phase modulation of one mesh harmonic over one revolution.

    Attributes
    ----------
    angle : ndarray, shape (P,)
        Shaft angle of each point, rad.
    amplitude : ndarray, shape (P,)
        Envelope of the band around the carrier, unit of the TSA.
    phase : ndarray, shape (P,)
        Phase modulation, rad: unwrapped phase of the analytic band signal minus the carrier
        phase ``carrier * angle``, mean removed.
    carrier : int
        Carrier order.
    half_band : int
        Half-band, orders.
    """

    angle: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray
    carrier: int
    half_band: int


def demodulate(x, mesh_orders, harmonic=1, half_band=None):
    """Amplitude and phase demodulation of a mesh harmonic (McFadden 1986; paper's Figure 7).

    Parameters
    ----------
    x : array_like, shape (P,)
        Synchronous average over one revolution.
    mesh_orders : int or sequence of int
        Mesh fundamentals on the shaft; the first is the gear demodulated.
    harmonic : int, optional
        Which mesh harmonic is the carrier (default 1, the fundamental).
    half_band : int, optional
        Half-band in orders; default :func:`default_half_band`.

    Returns
    -------
    Demodulation
        Angle, amplitude and phase over the revolution.
    """
    a = _as_tsa(x)
    p = a.size
    carrier = int(harmonic) * _mesh_list(mesh_orders)[0]
    if half_band is None:
        half_band = default_half_band(carrier, mesh_orders, p)
    z = narrowband(a, carrier, half_band)
    angle = 2.0 * np.pi * np.arange(p) / p
    phase = np.unwrap(np.angle(z)) - carrier * angle
    return Demodulation(angle=angle, amplitude=np.abs(z), phase=phase - phase.mean(),
                        carrier=carrier, half_band=int(half_band))

"""Response metrics of periodic, piecewise-smooth signals: harmonics, rms, peak.

This module owns how a periodic signal that is smooth between known breakpoints (the
switching events) is reduced to numbers: its Fourier coefficients, its rms value and
its peak. Both the exact time-domain steady state and the harmonic-balance
reconstruction use it, so their metrics are computed the same way.

All integrals are composite Gauss-Legendre quadrature on each smooth piece, with
sub-intervals short enough for the fastest content asked for, so jumps at the
breakpoints cost no accuracy (no Gibbs ringing, no O(1/N) error of a sampled FFT).

Fourier convention (absolute time ``t``, angular frequency ``omega = 2 pi / T``)::

    x(t) = Re sum_{n=0}^{H} X_n e^{i n omega t},
    X_0 = (1/T) int_T x dt,   X_n = (2/T) int_T x e^{-i n omega t} dt   (n >= 1)

so ``|X_n|`` is the amplitude of harmonic ``n`` and ``x = a_n cos + b_n sin`` with
``a_n = Re X_n``, ``b_n = -Im X_n``.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from . import fourier

_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(20)


def quadrature_grid(breakpoints, t0: float, period: float, omega_max: float):
    """Nodes and weights of a composite Gauss-Legendre rule over ``[t0, t0 + period]``
    that never straddles a breakpoint and resolves frequencies up to ``omega_max``."""
    bps = np.asarray(breakpoints, dtype=float)
    bps = bps[(bps > t0) & (bps < t0 + period)]
    edges = np.concatenate(([t0], np.sort(bps), [t0 + period]))
    # 20-point Gauss-Legendre is exact to degree 39: on a piece where the fastest
    # content turns by at most 3 pi radians its error is below ~1e-16 relative
    lmax = 3.0 * math.pi / max(omega_max, 1e-300)
    nodes, weights = [], []
    for a, b in zip(edges[:-1], edges[1:]):
        L = b - a
        if L <= 0:
            continue
        m = max(1, int(math.ceil(L / lmax)))
        sub = np.linspace(a, b, m + 1)
        half = 0.5 * np.diff(sub)
        mid = 0.5 * (sub[:-1] + sub[1:])
        nodes.append((mid[:, None] + half[:, None] * _GL_NODES[None, :]).ravel())
        weights.append((half[:, None] * _GL_WEIGHTS[None, :]).ravel())
    return np.concatenate(nodes), np.concatenate(weights)


def harmonics_from_samples(values, nodes, weights, omega: float, n_harmonics: int, period: float):
    """Fourier coefficients ``X_0..X_H`` (convention of the module docstring) from
    quadrature samples ``values`` at ``nodes`` with ``weights``.

    ``values`` may be 2-D (one signal per row); the result then has one row per signal.
    """
    n = np.arange(n_harmonics + 1)
    ph = np.multiply.outer(nodes, n * omega)
    vw = np.asarray(values, dtype=float) * weights
    # two real products: numpy's float @ complex matrix product takes a slow path, many
    # times slower than two real products of the same size
    X = (vw @ np.cos(ph) - 1j * (vw @ np.sin(ph))) * (2.0 / period)
    X[..., 0] *= 0.5
    return X


def fourier_coefficients(
    fun: Callable, breakpoints, t0: float, period: float, n_harmonics: int, omega_content: float = 0.0
):
    """Harmonics ``X_0..X_H`` of the periodic signal ``fun(t)``.

    Parameters
    ----------
    fun : callable
        Vectorised ``fun(t) -> x``; smooth between ``breakpoints``.
    breakpoints : array_like
        Times where ``fun`` may jump or kink.
    t0, period : float
        One period ``[t0, t0 + period]`` (s).
    n_harmonics : int
        Highest harmonic ``H``.
    omega_content : float
        Highest angular frequency present in the smooth pieces (rad/s).
    """
    omega = 2.0 * math.pi / period
    nodes, w = quadrature_grid(breakpoints, t0, period, max(omega_content, n_harmonics * omega, omega))
    return harmonics_from_samples(fun(nodes), nodes, w, omega, n_harmonics, period)


def rms(values, weights, period: float) -> float:
    """``sqrt((1/T) int_T x^2 dt)`` from quadrature samples."""
    return float(math.sqrt(max(float(np.dot(weights, values * values)) / period, 0.0)))


def peak_abs(fun: Callable, breakpoints, t0: float, period: float, omega_content: float):
    """``max |fun(t)|`` over one period for one piecewise-smooth signal ``fun``
    (:func:`peaks_abs` for a single signal).

    Returns
    -------
    (peak, t_peak) : tuple of float
    """
    p, tp = peaks_abs(lambda t: np.atleast_2d(fun(t)), breakpoints, t0, period, omega_content)
    return float(p[0]), float(tp[0])


#: amplitude ``|X_n|`` and phase ``arg X_n`` of harmonics (:func:`hbfric.fourier.amplitude_phase`)
amplitude_phase = fourier.amplitude_phase


def peaks_abs(fun: Callable, breakpoints, t0: float, period: float, omega_content: float, rounds: int = 2):
    """``max |x_k(t)|`` over one period for several piecewise-smooth signals at once.

    The peak of ``|x|`` is the largest of the maxima of every smooth piece over the whole
    piece, its ends included: a one-sided limit at a breakpoint (a jump) and a maximum
    inside the first or last sampling cell of a piece (just before a reversal) count
    like any interior maximum.

    Parameters
    ----------
    fun : callable
        ``fun(t) -> array (K, len(t))``: the K signals at the times ``t``.
    breakpoints, t0, period, omega_content
        As in :func:`fourier_coefficients`; every piece must be smooth with content up
        to ``omega_content`` (rad/s).
    rounds : int
        Zoom rounds before the final parabolic step (each round re-samples every
        bracket at 21 points and shrinks it 10x).

    Returns
    -------
    (peaks, t_peaks) : arrays of shape (K,)
        Each peak is ``|fun|`` at the returned time (never an extrapolation).

    Notes
    -----
    Each smooth piece ``[a, b]`` is sampled at spacing ``h <= 2 pi / (32 omega_content)``
    (at least 8 cells), its ends nudged inwards by ``1e-12 max(1, |a|, |b|)`` s so the
    one-sided limits at a jump count. A *candidate* is a sample not below its neighbours
    inside the same piece (an end sample has one neighbour; of a run of equal samples
    only the first), with the bracket of its
    neighbouring samples (one-sided at a piece end, so the zoom never leaves the
    piece). Every candidate within ``delta = max_i |x_{i+1} - 2 x_i + x_{i-1}| / 2`` of
    the best sample is refined (the sample nearest a true maximum is within
    ``|x''| h^2 / 8 <= delta / 4`` of it, so no maximum that could be the peak is
    skipped). A bracket of width ``W`` around the best sample shrinks to ``W/10`` per
    round; after ``R`` rounds the grid spacing is ``s = h 10^-R / 10`` and the vertex of
    the parabola through the best grid sample and its neighbours is evaluated too. With
    ``omega_content s <= 2e-3`` (``R = 2``) the vertex lies within about
    ``omega_content s^2`` of the maximum, a relative error of the peak of about
    ``(omega_content s)^4 / 2 ~ 1e-11`` of the signal's amplitude. Cost: ``R + 2``
    vectorised calls of ``fun``.
    """
    bps = np.asarray(breakpoints, dtype=float)
    bps = np.sort(bps[(bps > t0) & (bps < t0 + period)])
    edges = np.concatenate(([t0], bps, [t0 + period]))
    lstep = 2.0 * math.pi / max(omega_content, 1e-300) / 32.0
    a_, b_ = edges[:-1], edges[1:]
    L = b_ - a_
    keep = np.flatnonzero(L > 0)
    m = np.maximum(8, np.ceil(L[keep] / lstep).astype(int))
    pid = np.repeat(keep, m + 1)
    # position inside each piece: 0..m_j
    start = np.repeat(np.cumsum(np.r_[0, m[:-1] + 1]), m + 1)
    k = np.arange(pid.size) - start
    t = a_[pid] + L[pid] * (k / np.repeat(m, m + 1))
    # nudge the ends inwards by a hair, so the one-sided limits at a jump count
    nudge = 1e-12 * np.maximum(1.0, np.maximum(np.abs(a_[pid]), np.abs(b_[pid])))
    ok = L[pid] > 4 * nudge
    first = (k == 0) & ok
    last = (k == np.repeat(m, m + 1)) & ok
    t = np.where(first, t + nudge, np.where(last, t - nudge, t))
    raw = np.atleast_2d(np.asarray(fun(t), dtype=float))
    vals = np.abs(raw)
    K = vals.shape[0]
    peaks = np.max(vals, axis=1).astype(float)
    tpk = t[np.argmax(vals, axis=1)].astype(float)
    # neighbours inside the same piece
    has_prev = np.r_[False, pid[1:] == pid[:-1]]
    has_next = np.r_[pid[:-1] == pid[1:], False]
    ip = np.maximum(np.arange(t.size) - 1, 0)
    inx = np.minimum(np.arange(t.size) + 1, t.size - 1)
    # second differences of the signal itself (not of |x|, whose kinks at zero are no maxima)
    inner = has_prev & has_next
    d2 = np.where(inner[None, :], np.abs(raw[:, inx] - 2.0 * raw + raw[:, ip]), 0.0)
    delta = 0.5 * np.max(d2, axis=1)
    cand = ((~has_prev[None, :]) | (vals > vals[:, ip])) & ((~has_next[None, :]) | (vals >= vals[:, inx]))
    cand &= vals >= (peaks - delta)[:, None]
    sig, idx = np.nonzero(cand)
    if sig.size == 0:
        return peaks, tpk
    lo = np.where(has_prev[idx], t[ip[idx]], t[idx])
    hi = np.where(has_next[idx], t[inx[idx]], t[idx])
    live = hi > lo
    sig, lo, hi = sig[live], lo[live], hi[live]
    nb = sig.size
    if nb == 0:
        return peaks, tpk
    rows = np.arange(nb)
    n_z = 21
    frac = np.linspace(0.0, 1.0, n_z)

    def take(grid):
        v = np.abs(np.atleast_2d(np.asarray(fun(grid.ravel()), dtype=float)))
        return v.reshape(K, nb, -1)[sig, rows]

    def record(v, g):
        j = np.argmax(v, axis=1)
        per_sig = np.full((K, nb), -np.inf)
        per_sig[sig, rows] = v[rows, j]
        r = np.argmax(per_sig, axis=1)
        bv = per_sig[np.arange(K), r]
        up = bv > peaks
        peaks[up], tpk[up] = bv[up], g[r[up], j[r[up]]]
        return j

    for _ in range(max(int(rounds), 1)):
        g = lo[:, None] + (hi - lo)[:, None] * frac[None, :]
        v = take(g)
        j = np.clip(record(v, g), 1, n_z - 2)
        gl, gc, gh = g[rows, j - 1], g[rows, j], g[rows, j + 1]
        vl, vc, vh = v[rows, j - 1], v[rows, j], v[rows, j + 1]
        lo, hi = gl, gh
    # the vertex of the parabola through the last three samples around the best one
    # (equally spaced), clamped into their bracket
    den = vl - 2.0 * vc + vh
    with np.errstate(divide="ignore", invalid="ignore"):
        off = np.where(den < 0, 0.5 * (vl - vh) / den, 0.0)
    off = np.clip(np.nan_to_num(off), -1.0, 1.0)
    tv = np.clip(gc + off * (gh - gc), gl, gh)
    record(take(tv[:, None]), tv[:, None])
    return peaks, tpk

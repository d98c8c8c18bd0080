"""Reference piecewise friction forces for the kernel tests: random sequences, quadrature."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import strategies as st
from scipy.integrate import quad

TWO_PI = 2 * math.pi


def _force_pieces(bounds, levels, stick, p, alpha, beta):
    """The pieces mapped into [0, 2 pi), each (lo, hi, i), wrapping pieces split."""
    out = []
    for i in range(len(levels)):
        a, b = bounds[i], bounds[i + 1]
        if b - a <= 0:
            continue
        a0 = a - TWO_PI * math.floor(a / TWO_PI)
        b0 = a0 + (b - a)
        if b0 <= TWO_PI:
            out.append((a0, b0, i, 0.0))
        else:
            out.append((a0, TWO_PI, i, 0.0))
            out.append((0.0, b0 - TWO_PI, i, TWO_PI))
    return out


def _piece_fun(i, levels, stick, p, alpha, beta):
    lv, s = levels[i], stick[i]

    def f(t):
        v = lv
        if s:
            for pp, al, be in zip(p, alpha, beta):
                v += pp * pp * (al * math.cos(pp * t) + be * math.sin(pp * t))
        return v

    return f


def _quad_coeffs(n, bounds, levels, stick, p, alpha, beta):
    eps = 1e-16 * _scale(bounds, levels, stick, p, alpha, beta)
    F0 = 0.0
    Fc = np.zeros(len(n))
    Fs = np.zeros(len(n))
    for lo, hi, i, _ in _force_pieces(bounds, levels, stick, p, alpha, beta):
        f = _piece_fun(i, levels, stick, p, alpha, beta)
        kw = dict(epsabs=eps, epsrel=1e-14, limit=400)
        F0 += quad(f, lo, hi, **kw)[0] / TWO_PI
        for j, nn in enumerate(n):
            Fc[j] += quad(lambda t: f(t) * math.cos(nn * t), lo, hi, **kw)[0] / math.pi
            Fs[j] += quad(lambda t: f(t) * math.sin(nn * t), lo, hi, **kw)[0] / math.pi
    return F0, Fc, Fs


def _scale(bounds, levels, stick, p, alpha, beta):
    """Natural size of the coefficients: sum over pieces of max|F| x length / pi.

    With a floor of 1e-4 of the peak force: a zero-length piece contributes rounding
    errors of the size eps x its force, not exactly zero.
    """
    s, peak = 0.0, 0.0
    for i in range(len(levels)):
        amp = abs(levels[i]) + (sum(pp * pp * math.hypot(a, b) for pp, a, b in zip(p, alpha, beta)) if stick[i] else 0)
        s += amp * (bounds[i + 1] - bounds[i]) / math.pi
        peak = max(peak, amp)
    return max(s + 1e-4 * peak, 1e-300)


def _value(top):
    """0, or a magnitude in [0.01, top] with either sign (no denormal-sized forces)."""
    return st.one_of(st.just(0.0), st.floats(0.01, top), st.floats(-top, -0.01))


@st.composite
def sequences(draw, max_pieces=6):
    m = draw(st.integers(1, max_pieces))
    t0 = draw(st.floats(0.0, TWO_PI, exclude_max=True))
    w = [draw(st.one_of(st.just(0.0), st.floats(0.01, 1.0))) for _ in range(m)]
    if sum(w) == 0:
        w[0] = 1.0
    cum = np.concatenate(([0.0], np.cumsum(w) / sum(w) * TWO_PI))
    bounds = [t0 + float(c) for c in cum]
    bounds[-1] = t0 + TWO_PI
    # an optional shift by whole periods: pieces anywhere on the real line
    shift = TWO_PI * draw(st.integers(-2, 2))
    bounds = [b + shift for b in bounds]
    stick = [draw(st.booleans()) for _ in range(m)]
    levels = [draw(_value(2.0)) for _ in range(m)]
    npz = draw(st.integers(0, 2))
    p = draw(st.lists(st.integers(1, 4), min_size=npz, max_size=npz, unique=True))
    alpha = [draw(_value(1.0)) for _ in p]
    beta = [draw(_value(1.0)) for _ in p]
    return bounds, levels, stick, p, alpha, beta

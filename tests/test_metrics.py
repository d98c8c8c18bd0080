"""Tests of :mod:`hbfric.metrics` against closed forms of simple piecewise signals.

Convention (module docstring): ``x = Re sum X_n e^{i n omega t}``,
``X_n = (2/T) int_T x e^{-i n omega t} dt`` (``n >= 1``), ``X_0`` the mean; so a term
``a cos(n w t) + b sin(n w t)`` has ``X_n = a - i b``.

Tolerances: the rules are composite 20-point Gauss-Legendre on smooth pieces that never
straddle a breakpoint, with sub-intervals of at most half a period of the fastest
content; such a rule integrates these (polynomial times trigonometric) pieces to
rounding, so 1e-12 (absolute, signals of unit size) leaves a wide margin over the
~1e-15 seen while still failing for any quadrature or convention error.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hbfric import metrics

T = 0.37  # an arbitrary period (s)
W = 2 * math.pi / T
TOL = 1e-12


def square(t):
    """+1 on [0, T/2), -1 on [T/2, T), periodic."""
    ph = np.mod(t, T)
    return np.where(ph < T / 2, 1.0, -1.0)


def sawtooth(t):
    """t/T - 1/2 on [0, T), periodic (jump of -1 at multiples of T)."""
    return np.mod(t, T) / T - 0.5


def jump_sine(D, t1):
    def f(t):
        return np.sin(W * t) + D * (np.mod(t, T) < t1)

    return f


@pytest.mark.parametrize("t0", [0.0, 0.3 * T, -1.7 * T])
def test_square_wave_harmonics(t0):
    # square = (4/pi) sum_{odd n} sin(n w t)/n: X_n = -4i/(n pi) for odd n, 0 for even
    H = 15
    bps = [k * T / 2 for k in range(-6, 6)]
    X = metrics.fourier_coefficients(square, bps, t0, T, H)
    n = np.arange(H + 1)
    expected = np.where(n % 2 == 1, -4j / (np.pi * np.maximum(n, 1)), 0.0)
    np.testing.assert_allclose(X, expected, rtol=0, atol=TOL)


@pytest.mark.parametrize("t0", [0.0, 0.3 * T])
def test_sawtooth_harmonics_and_rms(t0):
    # t/T - 1/2 = -sum_n sin(n w t)/(n pi): X_n = i/(n pi), X_0 = 0; rms^2 = 1/12
    H = 12
    bps = [0.0, T]
    X = metrics.fourier_coefficients(sawtooth, bps, t0, T, H)
    n = np.arange(1, H + 1)
    assert abs(X[0]) < TOL
    np.testing.assert_allclose(X[1:], 1j / (np.pi * n), rtol=0, atol=TOL)
    nodes, w = metrics.quadrature_grid(bps, t0, T, H * W)
    assert metrics.rms(sawtooth(nodes), w, T) == pytest.approx(math.sqrt(1 / 12), abs=TOL)


def test_sine_with_jump_harmonics_and_rms():
    # x = sin(w t) + D on [0, t1): X_n = (2D/T)(1 - e^{-i n w t1})/(i n w) - i delta_n1,
    # X_0 = D t1/T, rms^2 = 1/2 + (2D/T)(1 - cos(w t1))/w + D^2 t1/T
    D, t1 = 0.5, 0.3 * T
    f = jump_sine(D, t1)
    H = 8
    bps = [0.0, t1, T]
    X = metrics.fourier_coefficients(f, bps, 0.0, T, H)
    n = np.arange(1, H + 1)
    exp = 2 * D / T * (1 - np.exp(-1j * n * W * t1)) / (1j * n * W)
    exp[0] += -1j
    assert X[0] == pytest.approx(D * t1 / T, abs=TOL)
    np.testing.assert_allclose(X[1:], exp, rtol=0, atol=TOL)
    nodes, w = metrics.quadrature_grid(bps, 0.0, T, H * W)
    rms2 = 0.5 + 2 * D / T * (1 - math.cos(W * t1)) / W + D * D * t1 / T
    assert metrics.rms(f(nodes), w, T) == pytest.approx(math.sqrt(rms2), abs=TOL)


def test_quadrature_grid_respects_breakpoints():
    bps = [0.1, 0.05, 0.2]
    nodes, w = metrics.quadrature_grid(bps, 0.0, T, 50 * W)
    assert np.sum(w) == pytest.approx(T, rel=1e-14)  # integrates 1 exactly
    assert np.all((nodes > 0.0) & (nodes < T))
    # no sub-interval straddles a breakpoint: a step at each breakpoint integrates exactly
    for b in bps:
        assert np.dot(w, nodes < b) == pytest.approx(b, rel=1e-13)


def test_peak_abs_interior_maximum():
    # sin + 0.5 on [0, 0.3 T): the maximum 1.5 is interior, at T/4 (inside the raised
    # piece since T/4 < 0.3 T)
    f = jump_sine(0.5, 0.3 * T)
    peak, tp = metrics.peak_abs(f, [0.0, 0.3 * T, T], 0.0, T, W)
    # the bounded scalar search converges to xatol ~1e-14 in t; the value is then
    # exact to O((w dt)^2) ~ 1e-20 and rounding
    assert peak == pytest.approx(1.5, abs=1e-12)
    assert tp == pytest.approx(T / 4, abs=1e-6 * T)  # flat top: t is ~sqrt(eps) conditioned


def test_peak_abs_at_the_jump():
    # sin + 0.5 on [0, 0.2 T): the largest value is the left limit at the jump,
    # sin(0.4 pi) + 0.5 = 1.45106 > 1 (the interior maximum of the unraised part)
    t1 = 0.2 * T
    f = jump_sine(0.5, t1)
    peak, tp = metrics.peak_abs(f, [0.0, t1, T], 0.0, T, W)
    # the end of the piece is sampled 1e-12 s inside: value error <= w * 1e-12 ~ 2e-11
    assert peak == pytest.approx(math.sin(W * t1) + 0.5, abs=1e-10)
    assert tp == pytest.approx(t1, abs=1e-9)


def test_peak_abs_negative_side():
    # |x| counts: a narrow negative spike at 0.6 T dominates the small sine
    def f(t):
        return 0.3 * np.sin(W * t) - 3.0 * np.exp(-(((np.mod(t, T) - 0.6 * T) / (0.01 * T)) ** 2))

    peak, tp = metrics.peak_abs(f, [], 0.0, T, 400 * W)
    # dense sampling (64 per period of the content) plus a bounded search: the reported
    # peak is |f| at the reported time, and at least |f(0.6 T)| = 3 + 0.3 |sin(1.2 pi)|
    # up to the 1e-3 that the spike's top moves because of the sine's slope
    assert peak == pytest.approx(abs(f(np.array([tp]))[0]), rel=1e-15)
    assert peak > 3.0 + 0.3 * abs(math.sin(1.2 * math.pi)) - 1e-3
    assert tp == pytest.approx(0.6 * T, abs=1e-3 * T)


def test_amplitude_phase():
    # 2 cos(3 w t + 0.7): |X_3| = 2, arg X_3 = 0.7
    def f(t):
        return 2.0 * np.cos(3 * W * t + 0.7)

    X = metrics.fourier_coefficients(f, [], 0.0, T, 5)
    amp, ph = metrics.amplitude_phase(X)
    assert amp[3] == pytest.approx(2.0, abs=TOL)
    assert ph[3] == pytest.approx(0.7, abs=TOL)
    assert np.max(np.delete(amp, 3)) < TOL


# -- peaks in the end cells of a piece ----------------------------------------------------
def _random_piecewise(rng, n_signals=3):
    """Random piecewise-smooth periodic signals on [0, T): on each piece a sum of three
    sinusoids (angular frequencies up to W_C) plus a level, with jumps at the random
    breakpoints; one piece's main sinusoid has its crest inside the first or last
    sampling cell of the piece (or just outside it, so the sup is the one-sided limit),
    raised so that it holds the global peak."""
    n_b = int(rng.integers(1, 6))
    bps = np.sort(rng.uniform(0.0, T, n_b))
    edges = np.r_[0.0, bps, T]
    h = 2 * math.pi / W_C / 32  # the sampling step of peaks_abs
    sigs = []
    for _ in range(n_signals):
        pieces = []
        hold = int(rng.integers(0, len(edges) - 1))
        for j, (a, b) in enumerate(zip(edges[:-1], edges[1:])):
            w = rng.uniform(0.2, 1.0, 3) * W_C
            amp = rng.uniform(0.05, 0.3, 3)
            ph = rng.uniform(0, 2 * math.pi, 3)
            level = rng.uniform(-0.5, 0.5)
            if j == hold:
                # crest of a unit sinusoid at a fraction of a cell from one end
                off = rng.uniform(-0.3, 1.0) * min(h, 0.5 * (b - a))
                crest = a + off if rng.random() < 0.5 else b - off
                w[0], amp[0], level = rng.uniform(0.3, 1.0) * W_C, 1.0, 1.0
                ph[0] = -w[0] * crest
                sign = rng.choice([-1.0, 1.0])
                amp *= sign
                level *= sign
            pieces.append((a, b, w, amp, ph, level))
        sigs.append(pieces)

    def one(k):
        def f(t):
            tt = np.mod(np.asarray(t, dtype=float), T)
            out = np.zeros(tt.size)
            for a, b, w, amp, ph, level in sigs[k]:
                sel = (tt >= a) & (tt < b)
                out[sel] = level + np.sum(amp[:, None] * np.cos(np.outer(w, tt[sel]) + ph[:, None]), axis=0)
            return out

        return f

    each = [one(k) for k in range(n_signals)]
    return (lambda t: np.vstack([f(t) for f in each])), each, bps


W_C = 7.0 * W  # the fastest content of the random signals (rad/s)


@pytest.mark.parametrize("seed", range(30))
def test_peaks_abs_end_cell_maximum_random(seed):
    # peaks_abs must find the global maximum of every smooth piece including its ends;
    # reference: the independent dense search of tests/dense_reference.py (5e4 samples
    # per period plus a bounded Brent refinement). The zoom-plus-parabola refinement
    # of peaks_abs is accurate to ~1e-11 of the amplitude (its docstring); 1e-9
    # relative is the stated requirement and leaves that margin.
    from dense_reference import dense_peak_abs

    rng = np.random.default_rng(seed)
    fun, each, bps = _random_piecewise(rng)
    t0 = 0.0
    peaks, tp = metrics.peaks_abs(fun, bps, t0, T, W_C)
    for k in range(peaks.size):
        ref = dense_peak_abs(each[k], bps, t0, T, n_total=50_000)
        assert peaks[k] == pytest.approx(ref, rel=1e-9), (seed, k)
        # the reported value is |x| at the reported time
        assert peaks[k] == pytest.approx(abs(fun(np.array([tp[k]]))[k, 0]), rel=1e-15)


def test_peaks_abs_end_cell_maximum_just_before_the_end():
    # a crest 0.3 sampling cells before a breakpoint (the slip phase just before a
    # reversal): the sample at the end is below the crest and is no interior maximum
    h = 2 * math.pi / W / 32
    crest = 0.5 * T - 0.3 * h

    def f(t):
        tt = np.mod(t, T)
        return np.where(tt < 0.5 * T, np.cos(W * (tt - crest)), 0.2 * np.sin(W * tt))

    peak, tp = metrics.peak_abs(f, [0.5 * T], 0.0, T, W)
    # closed form: the crest value 1 at t = crest
    assert peak == pytest.approx(1.0, abs=1e-12)
    assert tp == pytest.approx(crest, abs=1e-6 * T)

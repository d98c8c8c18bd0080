"""Tests of hbfric.kernels.tails (the analytic tail and the exact response to a piecewise force).

The tails against brute-force summation to 1e6 harmonics, the ODE with H = 0, the odd
and casadi forms; the exact periodic response against the ODE, continuity and a
brute-force tail.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hbfric.errors import ValidationError
from hbfric.kernels import fourier as fo
from hbfric.kernels import tails as ta

ca = pytest.importorskip("casadi")

TWO_PI = 2 * math.pi

from .piecewise import sequences


# --------------------------------------------------------------------------------------
# tails


NMAX = 10**6
_NB = np.arange(1, NMAX + 1, dtype=float)


class _Brute:
    """Brute-force tails sum_{H<n<=NMAX} of the harmonic terms, trig evaluated once per x."""

    def __init__(self, H, M, c, k, omega, odd=False):
        n = _NB[H:]
        if odd:
            n = n[n % 2 == 1]
        self.n = n
        K = k - M * omega**2 * n**2
        C = c * omega * n
        D = K**2 + C**2
        self.K, self.C = K / D, C / D
        self.m2, self.k = M * omega**2, k
        self._x = None
        self._w = {}

    def __call__(self, m, d, x):
        if x != self._x:
            self._x = x
            th = self.n * x
            self._sc = (np.sin(th), np.cos(th))
        s, c_ = self._sc
        q = (d - m) % 4
        # sin(th + q pi/2), cos(th + q pi/2)
        sq, cq = [(s, c_), (c_, -s), (-s, -c_), (-c_, s)][q]
        e = d - m - 1
        if e not in self._w:
            self._w[e] = self.n**e
        w = self._w[e]
        val = np.dot(w, self.K * sq - self.C * cq) / math.pi
        # the terms are bounded by n^(d-m-3)/(pi M omega^2) for large n: remainder beyond NMAX
        p_ = m + 3 - d
        bound = NMAX ** (1 - p_) / ((p_ - 1) * math.pi * self.m2 * (1 - self.k / (self.m2 * NMAX**2))) if p_ > 1 else math.inf
        return val, bound


def _brute(m, d, x, H, M, c, k, omega, odd=False):
    return _Brute(H, M, c, k, omega, odd)(m, d, x)


# (M, c, k, omega) in tau units: the seed wagon non-dimensionalised at 6 Hz and 9 Hz,
# a damped case and a case above the first resonance (nu > 1)
PARAMS = [
    (1.0, 0.0, (18.894 / (2 * math.pi * 6)) ** 2, 1.0),
    (2325.0, 0.0, 830e3, 2 * math.pi * 9),
    (1.0, 0.12, 0.3, 1.0),
    (1.0, 0.05, 2.7, 1.0),
]


@pytest.mark.parametrize("ip, H", [(0, 0), (1, 7), (2, 25), (3, 1)])
def test_tails_match_brute_force_summation(ip, H):
    M, c, k, omega = PARAMS[ip]
    scale = 1.0 / (M * omega**2)
    brute = _Brute(H, M, c, k, omega)
    for x in (0.0, 0.37, 5.9 + 2 * TWO_PI):
        for m in range(ta.ORDERS):
            for d in range(ta.DERIVS):
                if m == 0 and d == 2:
                    continue  # a 1/n series: see the dedicated test below
                got = ta.tail(m, d, x, H, M, c, k, omega)
                ref, bound = brute(m, d, x)
                assert abs(got - ref) <= 2 * bound + 1e-13 * scale * (1 + H), (m, d, x, got, ref, bound)


def test_tail_of_jump_acceleration_away_from_the_jump():
    # T_{0,2} converges like sum cos(n x)/n: brute force reaches ~1/(N |sin(x/2)|)
    M, c, k, omega = PARAMS[2]
    brute = _Brute(5, M, c, k, omega)
    for x in (0.5, 2.0, 4.0):
        got = ta.tail(0, 2, x, 5, M, c, k, omega)
        ref, _ = brute(0, 2, x)
        assert abs(got - ref) < 5 / (NMAX * abs(math.sin(x / 2)))


def test_odd_tails_match_brute_force():
    M, c, k, omega = PARAMS[0]
    for H in (0, 3, 10):
        brute = _Brute(H, M, c, k, omega, odd=True)
        for x in (0.0, 1.0, 4.0):
            for m in range(ta.ORDERS):
                for d in (0, 1):
                    got = ta.tail(m, d, x, H, M, c, k, omega, odd=True)
                    ref, bound = brute(m, d, x)
                    assert abs(got - ref) <= 2 * bound + 1e-13, (m, d, x)


def test_tail_with_H_zero_is_the_periodic_ode_solution():
    # H = 0: the full response to the sawtooth S_0 -- check the ODE and the periodicity
    M, c, k, omega = 1.3, 0.2, 0.8, 1.1
    m2, c1 = M * omega**2, c * omega
    for m in range(ta.ORDERS):
        for x in (0.3, 2.0, 6.0):
            u, v, a = (ta.tail(m, d, x, 0, M, c, k, omega) for d in range(3))
            assert abs(m2 * a + c1 * v + k * u - ta.sawtooth(m, x)) < 1e-13
        for d in (0, 1):
            assert abs(ta.tail(m, d, 0.0, 0, M, c, k, omega) - ta.tail(m, d, TWO_PI - 1e-12, 0, M, c, k, omega)) < 1e-10


def test_full_response_is_the_periodic_ode_solution():
    # the full sum solves M omega^2 u'' + c omega u' + k u = S_m (independent of the
    # tails: the ODE, to rounding 1e-13) and is the H = 0 tail
    M, c, k, omega = 1.3, 0.2, 0.8, 1.1
    for m in range(ta.ORDERS):
        for x in (0.3, 2.0, 6.0, -1.0, 9.0):
            u, v, a = (ta.full_response(m, d, x, M, c, k, omega) for d in range(3))
            assert abs(M * omega**2 * a + c * omega * v + k * u - ta.sawtooth(m, x)) < 1e-13
            for d in range(3):
                assert ta.full_response(m, d, x, M, c, k, omega) == ta.tail(m, d, x, 0, M, c, k, omega)
    with pytest.raises(ValidationError):
        ta.full_response(ta.ORDERS, 0, 0.1, M, c, k, omega)


def test_tails_in_casadi_match_numpy():
    M, c, k, omega = PARAMS[2]
    x = ca.SX.sym("x")
    J = ca.SX.sym("J")
    expr = ca.vertcat(*[ta.jump_tail(x, 9, J, M, c, k, omega, deriv=d) for d in range(3)],
                      *[ta.kink_tail(x, 9, J, M, c, k, omega, deriv=d) for d in range(3)])
    f = ca.Function("f", [x, J], [expr, ca.jacobian(expr, x)])
    for xv in (0.2, 3.3, -1.0):
        val, jac = (np.array(v).ravel() for v in f(xv, 1.7))
        ref = [1.7 * ta.tail(0, d, xv, 9, M, c, k, omega) for d in range(3)]
        ref += [1.7 * ta.tail(1, d, xv, 9, M, c, k, omega) for d in range(3)]
        # the closed form minus the finite sum is O(1/(M omega^2)) minus O(1/(M omega^2)):
        # the two evaluations agree to rounding of that size
        np.testing.assert_allclose(val, ref, rtol=1e-12, atol=1e-14)
        # d/dx T_{m,d} = T_{m,d+1}
        np.testing.assert_allclose(jac[0:2], ref[1:3], rtol=1e-10, atol=1e-14)
        np.testing.assert_allclose(jac[3:5], ref[4:6], rtol=1e-10, atol=1e-14)
    # the linear parameters may be symbols too
    kk = ca.SX.sym("k")
    g = ca.Function("g", [kk], [ta.tail(1, 1, 0.4, 5, M, c, kk, omega)])
    assert abs(float(g(k)) - ta.tail(1, 1, 0.4, 5, M, c, k, omega)) < 1e-15


def _brute_force_tail(tau, H, bounds, levels, stick, p, al, be, M, c, k, omega, deriv, N=10**5):
    n = np.arange(H + 1, N + 1)
    _, Fc, Fs = fo.piecewise_coeffs(n, bounds, levels, stick, p, al, be)
    R = 1.0 / (k - M * omega**2 * n**2 + 1j * c * omega * n)
    # q = -F: u_n = Re[-(Fc - i Fs) R e^{i n tau}] ; derivative: times (i n)^deriv
    return float(np.sum(np.real(-(Fc - 1j * Fs) * R * (1j * n) ** deriv * np.exp(1j * n * tau))))


def test_force_tail_of_slip_force_is_exact():
    M, c, k, omega = PARAMS[0]
    fk = 0.2
    bounds, levels, stick = [0.4, 0.4 + math.pi, 0.4 + TWO_PI], [-fk, fk], [False, False]
    for H in (1, 5, 21):
        for tau in (0.4, 1.0, 3.9):
            for d in (0, 1):
                got = ta.force_tail(tau, H, bounds, levels, stick, M, c, k, omega, orders=1, deriv=d)
                ref = _brute_force_tail(tau, H, bounds, levels, stick, (), (), (), M, c, k, omega, d)
                # brute force to 1e5 harmonics: remainder ~ fk / (M omega^2 N^(2-d))
                assert abs(got - ref) < 4 * fk / (M * omega**2) * 1e-5 ** (2 - d) + 1e-15


def test_force_tail_with_stick_converges_with_orders():
    # a stick piece with a first-harmonic excitation: kinks, curvature jumps, ... at its ends
    M, c, k, omega = PARAMS[2]
    bounds = [0.0, 1.2, math.pi, math.pi + 1.2, TWO_PI]
    al, be = [0.5], [0.3]
    levels, stick = [-0.4, -0.2, 0.4, 0.2], [True, False, True, False]
    H, tau = 15, 2.0
    ref = _brute_force_tail(tau, H, bounds, levels, stick, [1], al, be, M, c, k, omega, 0)
    errs = [abs(ta.force_tail(tau, H, bounds, levels, stick, M, c, k, omega, [1], al, be,
                              orders=o, deriv=0) - ref) for o in range(1, 5)]
    # each further order gains about a factor H (measured: 9.7e-7, 5.6e-8, 3.1e-9, 2.1e-10)
    for e1, e2 in zip(errs, errs[1:]):
        assert e2 < e1 / 8
    assert errs[3] < 1e-3 * errs[0]


def test_classical_sums():
    x = np.array([0.0, 0.5, 2.0, 4.0, 6.0])
    for H in (0, 4):
        n = _NB[H:]
        for m in range(ta.ORDERS):
            got = ta.bernoulli_sum(m, x, H)
            for xi, g in zip(x, got):
                if m == 0 and xi == 0.0:
                    continue  # sin series at its jump: the closed form gives the right limit
                terms = np.sin(n * xi - m * math.pi / 2) / n ** (m + 1)
                tol = 2.0 / NMAX ** m if m else 5.0 / (NMAX * max(abs(math.sin(xi / 2)), 1e-3))
                assert abs(g - terms.sum()) < tol + 1e-13
        for a, odd in ((0.37, False), (2.6, False), (0.5001, True), (1.7, True)):
            got = ta.cos_over_n2_minus_a2(x, a, H, odd=odd)
            nn = n[n % 2 == 1] if odd else n
            ref = [np.sum(np.cos(nn * xi) / (nn**2 - a**2)) for xi in x]
            np.testing.assert_allclose(got, ref, rtol=0, atol=2e-6)


def test_tail_argument_validation():
    with pytest.raises(ValidationError):
        ta.tail(4, 0, 0.1, 3, 1.0, 0.0, 0.3, 1.0)
    with pytest.raises(ValidationError):
        ta.tail(0, 3, 0.1, 3, 1.0, 0.0, 0.3, 1.0)
    with pytest.raises(ValidationError):
        ta.tail(0, 0, 0.1, -1, 1.0, 0.0, 0.3, 1.0)



# exact periodic response to a piecewise force (no remainder)

STICK_CASE = dict(bounds=[0.3, 1.5, 0.3 + math.pi, 1.5 + math.pi, 0.3 + TWO_PI],
                  levels=[-0.4, -0.2, 0.4, 0.2], stick=[True, False, True, False], p=[1, 3],
                  alpha=[0.5, 0.05], beta=[0.3, -0.02])


def _case_args(case):
    return case["bounds"], case["levels"], case["stick"]


@pytest.mark.parametrize("ip", [0, 2, 3])
def test_friction_response_solves_the_ode_and_is_continuous(ip):
    M, c, k, omega = PARAMS[ip]
    cs = STICK_CASE
    b, lv, stk = _case_args(cs)
    args = (M, c, k, omega, cs["p"], cs["alpha"], cs["beta"])
    for tau in (0.5, 2.0, 3.9, 5.0, 6.5):
        u, v, a = (ta.friction_response(tau, None, b, lv, stk, *args, deriv=d) for d in range(3))
        i, t = ta.locate_piece(tau, b)
        F = fo.piece_value(0, t, lv[int(i)], stk[int(i)], cs["p"], cs["alpha"], cs["beta"])
        assert abs(M * omega**2 * a + c * omega * v + k * u + F) < 1e-13 * (1 + abs(F))
    for j in range(1, 4):
        for d in (0, 1):  # u and u' continuous across every bound
            left = ta.friction_response(b[j], j - 1, b, lv, stk, *args, deriv=d)
            right = ta.friction_response(b[j], j, b, lv, stk, *args, deriv=d)
            assert abs(left - right) < 1e-13
    for d in (0, 1):  # and periodic
        a0 = ta.friction_response(b[0], 0, b, lv, stk, *args, deriv=d)
        a1 = ta.friction_response(b[-1], len(lv) - 1, b, lv, stk, *args, deriv=d)
        assert abs(a0 - a1) < 1e-13


def test_friction_response_tail_is_exact_against_brute_force():
    M, c, k, omega = PARAMS[2]
    cs = STICK_CASE
    b, lv, stk = _case_args(cs)
    N = 10**6
    n = np.arange(1, N + 1)
    F0, Fc, Fs = fo.piecewise_coeffs(n, b, lv, stk, cs["p"], cs["alpha"], cs["beta"])
    R = 1.0 / (k - M * omega**2 * n**2 + 1j * c * omega * n)
    Z = -(Fc - 1j * Fs) * R
    for H in (0, 4, 25):
        for tau in (0.3, 1.0, 3.0, 5.5):
            terms = np.real(Z[H:] * np.exp(1j * n[H:] * tau))
            ref = float(np.sum(terms)) + (-F0 / k if H == 0 else 0.0)
            got = ta.friction_response_tail(tau, None, H, b, lv, stk, M, c, k, omega, cs["p"], cs["alpha"],
                                            cs["beta"])
            assert abs(got - ref) < 1e-13, (H, tau, got - ref)
            # the jump-series tail leaves a remainder (excitation order 3 present); the exact one not
            if H == 25:
                approx = ta.force_tail(tau, H, b, lv, stk, M, c, k, omega, cs["p"], cs["alpha"], cs["beta"],
                                       orders=4)
                assert abs(approx - ref) < 1e-8


def test_friction_response_in_casadi():
    M, c, k, omega = PARAMS[0]
    z = ca.SX.sym("z", 3)  # tau_1, tau_3 (stick ends) and alpha_1
    b = [0.3, z[0], 0.3 + math.pi, z[1], 0.3 + TWO_PI]
    lv, stk = [-0.4, -0.2, 0.4, 0.2], [True, False, True, False]
    expr = ca.vertcat(*[ta.friction_response_tail(0.3 + math.pi, 2, 9, b, lv, stk, M, c, k, omega, [1],
                                                  [z[2]], [0.3], deriv=d) for d in range(3)])
    f = ca.Function("f", [z], [expr, ca.jacobian(expr, z)])
    zv = [1.5, 1.5 + math.pi, 0.5]
    val, jac = (np.array(v) for v in f(zv))
    bn = [0.3, 1.5, 0.3 + math.pi, 1.5 + math.pi, 0.3 + TWO_PI]
    ref = [ta.friction_response_tail(0.3 + math.pi, 2, 9, bn, lv, stk, M, c, k, omega, [1], [0.5], [0.3], deriv=d)
           for d in range(3)]
    np.testing.assert_allclose(val.ravel(), ref, rtol=1e-12, atol=1e-15)
    h = 1e-6
    for col in range(3):
        zp, zm = list(zv), list(zv)
        zp[col] += h
        zm[col] -= h
        fd = (np.array(f(zp)[0]) - np.array(f(zm)[0])).ravel() / (2 * h)
        np.testing.assert_allclose(jac[:, col], fd, rtol=1e-6, atol=1e-9)


def test_friction_response_validation():
    with pytest.raises(ValidationError):  # not a full period
        ta.friction_response(0.1, 0, [0.0, 1.0, 5.0], [1.0, -1.0], [False, False], 1.0, 0.0, 0.3, 1.0)
    with pytest.raises(ValidationError):
        ta.friction_response(0.1, 5, [0.0, math.pi, TWO_PI], [1.0, -1.0], [False, False], 1.0, 0.0, 0.3, 1.0)


@pytest.mark.parametrize("n0", [1, 2, 3])
@pytest.mark.parametrize("delta", [1e-4, 1e-6])
def test_tails_stay_accurate_near_an_undamped_harmonic_resonance(n0, delta):
    # nu = omega0/omega close to an integer n0 <= H: the full sum and the finite sum both
    # carry the near-singular harmonic n0; the closed form computes 1 - cos(2 pi nu) and
    # nu - n0 without cancellation, so only about log10(1/delta) digits are lost
    M, c, omega = 1.0, 0.0, 1.0
    nu = n0 * (1 + delta)
    k = nu**2
    brute = _Brute(25, M, c, k, omega)
    for m, d in ((0, 0), (0, 1), (1, 1), (2, 0)):
        got = ta.tail(m, d, 0.7, 25, M, c, k, omega)
        ref, bound = brute(m, d, 0.7)
        assert abs(got - ref) <= 2 * bound + 50e-16 / delta, (m, d, got - ref)


@settings(max_examples=25, deadline=None)
@given(sequences(max_pieces=5), st.sampled_from([0, 2, 3]))
def test_friction_response_on_random_sequences(seq, ip):
    """ODE inside every piece, C^1 across every bound (zero-length and wrapping pieces too)."""
    bounds, levels, stick, p, alpha, beta = seq
    M, c, k, omega = PARAMS[ip]
    args = (M, c, k, omega, p, alpha, beta)
    scale = (sum(abs(v) for v in levels) + sum(q * q * (abs(a) + abs(b)) for q, a, b in zip(p, alpha, beta)) + 1e-3)
    m = len(levels)
    for i in range(m):
        a_, b_ = bounds[i], bounds[i + 1]
        if b_ - a_ > 1e-9:
            t = 0.5 * (a_ + b_)
            u, v, acc = (ta.friction_response(t, i, bounds, levels, stick, *args, deriv=d) for d in range(3))
            F = fo.piece_value(0, t, levels[i], stick[i], p, alpha, beta)
            assert abs(M * omega**2 * acc + c * omega * v + k * u + F) < 1e-11 * scale
        j = (i + 1) % m
        tb = bounds[i + 1] if j else bounds[0]
        for d in (0, 1):
            left = ta.friction_response(bounds[i + 1], i, bounds, levels, stick, *args, deriv=d)
            right = ta.friction_response(tb, j, bounds, levels, stick, *args, deriv=d)
            assert abs(left - right) < 1e-11 * scale / (M * omega**2)

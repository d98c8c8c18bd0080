"""Tests of hbfric.kernels.fourier (the generated Fourier coefficients and their assembly).

Fourier coefficients of piecewise friction forces against adaptive quadrature per
smooth piece (hypothesis: random piece sequences, zero-length and wrapping pieces,
resonant projections), their derivatives against central differences, numpy and
casadi evaluations of the same generated code.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from hbfric.errors import ValidationError
from hbfric.kernels import fourier as fo
from hbfric.kernels import tails as ta

ca = pytest.importorskip("casadi")

TWO_PI = 2 * math.pi

from .piecewise import _quad_coeffs, _scale, sequences


# --------------------------------------------------------------------------------------
# piecewise force: reference by quadrature

N_ORDERS = np.arange(1, 10)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sequences())
def test_piecewise_coeffs_match_adaptive_quadrature(seq):
    bounds, levels, stick, p, alpha, beta = seq
    F0, Fc, Fs = fo.piecewise_coeffs(N_ORDERS, bounds, levels, stick, p, alpha, beta)
    R0, Rc, Rs = _quad_coeffs(N_ORDERS, bounds, levels, stick, p, alpha, beta)
    tol = 1e-12 * _scale(bounds, levels, stick, p, alpha, beta)
    assert abs(F0 - R0) <= tol
    np.testing.assert_allclose(Fc, Rc, rtol=0, atol=tol)
    np.testing.assert_allclose(Fs, Rs, rtol=0, atol=tol)


def test_quadrature_agreement_is_relative_1e12_on_generic_case():
    # a fixed sequence whose coefficients are all O(1): plain relative comparison
    bounds = [5.2, 6.1, 7.4, 8.0, 5.2 + TWO_PI]  # the second piece wraps through 2 pi
    levels, stick = [1.0, -0.4, -1.0, 0.3], [False, True, False, True]
    p, alpha, beta = [1, 3], [0.8, 0.1], [-0.5, 0.2]
    n = np.arange(1, 6)
    F0, Fc, Fs = fo.piecewise_coeffs(n, bounds, levels, stick, p, alpha, beta)
    R0, Rc, Rs = _quad_coeffs(n, bounds, levels, stick, p, alpha, beta)
    np.testing.assert_allclose(np.r_[F0, Fc, Fs], np.r_[R0, Rc, Rs], rtol=1e-12, atol=1e-15)


def test_zero_length_piece_contributes_nothing():
    b1 = [0.3, 1.0, 1.0, 2.5, 0.3 + TWO_PI]
    r1 = fo.piecewise_coeffs(N_ORDERS, b1, [1.0, -7.0, -0.5, -1.0], [False, True, True, False], [1], [0.4], [0.2])
    b2 = [0.3, 1.0, 2.5, 0.3 + TWO_PI]
    r2 = fo.piecewise_coeffs(N_ORDERS, b2, [1.0, -0.5, -1.0], [False, True, False], [1], [0.4], [0.2])
    for x, y in zip(r1, r2):
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-15)


def test_pure_sliding_two_reversals_half_a_period_apart():
    fk = 0.17 * 9126.0
    n = np.arange(1, 40)
    for t0 in (0.0, 0.7, 4.0):
        F0, Fc, Fs = fo.piecewise_coeffs(n, [t0, t0 + math.pi, t0 + TWO_PI], [-fk, fk], [False, False])
        amp = np.hypot(Fc, Fs)
        odd = n % 2 == 1
        np.testing.assert_allclose(amp[odd], 4 * fk / (n[odd] * math.pi), rtol=1e-14)
        np.testing.assert_allclose(amp[~odd], 0.0, atol=1e-12 * fk)
        assert abs(F0) < 1e-12 * fk
    # reversals at 0 and pi: F = -fk sign(sin tau) = -(4 fk/pi) sum_odd sin(n tau)/n
    F0, Fc, Fs = fo.piecewise_coeffs(n, [0.0, math.pi, TWO_PI], [-fk, fk], [False, False])
    np.testing.assert_allclose(Fs[::2], -4 * fk / (n[::2] * math.pi), rtol=1e-14)
    np.testing.assert_allclose(Fc, 0.0, atol=1e-12 * fk)


def test_resonant_projection_matches_quadrature():
    # stick piece with excitation orders that coincide with some n
    bounds = [0.4, 2.9, 0.4 + TWO_PI]
    for p in ([1], [2], [1, 3]):
        al = [0.7] * len(p)
        be = [-0.3] * len(p)
        n = np.array([1, 2, 3, 4])
        got = fo.piecewise_coeffs(n, bounds, [-0.2, 1.0], [True, False], p, al, be)
        ref = _quad_coeffs(n, bounds, [-0.2, 1.0], [True, False], p, al, be)
        for x, y in zip(got, ref):
            np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-14)


def test_bad_sequences_raise():
    with pytest.raises(ValidationError):
        fo.piecewise_coeffs([1], [0.0, 2.0, 1.0], [1.0, -1.0], [False, False])
    with pytest.raises(ValidationError):
        fo.piecewise_coeffs([1], [0.0, 7.0], [1.0], [False])
    with pytest.raises(ValidationError):
        fo.piecewise_coeffs([0], [0.0, TWO_PI], [1.0], [False])
    with pytest.raises(ValidationError):
        fo.piecewise_coeffs([1.5], [0.0, TWO_PI], [1.0], [False])
    with pytest.raises(ValidationError):
        fo.harmonic_piece_coeffs([1], 0.0, 1.0, 0, 1.0, 1.0)


# --------------------------------------------------------------------------------------
# derivatives


def _flat(res):
    F0, Fc, Fs = res
    return np.r_[F0, Fc, Fs]


def _grad_flat(g):
    return np.r_[g[0], g[1], g[2]]


@settings(max_examples=25, deadline=None)
@given(sequences(max_pieces=4))
def test_piecewise_gradient_matches_central_differences(seq):
    bounds, levels, stick, p, alpha, beta = seq
    n = np.arange(1, 7)
    G = fo.piecewise_coeffs_grad(n, bounds, levels, stick, p, alpha, beta)
    h = 1e-6
    scale = _scale(bounds, levels, stick, p, alpha, beta) + 1.0

    def fd(which, i):
        def ev(delta):
            b, lv, al, be = list(bounds), list(levels), list(alpha), list(beta)
            {"bounds": b, "levels": lv, "alpha": al, "beta": be}[which][i] += delta
            return _flat(fo.piecewise_coeffs(n, b, lv, stick, p, al, be, xp="numpy"))

        return (ev(h) - ev(-h)) / (2 * h)

    # interior bounds only (moving bound 0 or m alone changes the period's span), plus
    # bound 0 and bound m moved together (a shift of the whole sequence)
    for i in range(1, len(bounds) - 1):
        if bounds[i + 1] - bounds[i] < 2 * h or bounds[i] - bounds[i - 1] < 2 * h:
            continue  # a zero-length neighbour would become negative
        np.testing.assert_allclose(_grad_flat(G["bounds"][i]), fd("bounds", i), rtol=0, atol=1e-7 * scale)
    for i in range(len(levels)):
        np.testing.assert_allclose(_grad_flat(G["levels"][i]), fd("levels", i), rtol=0, atol=1e-7 * scale)
    for j in range(len(p)):
        np.testing.assert_allclose(_grad_flat(G["alpha"][j]), fd("alpha", j), rtol=0, atol=1e-7 * scale)
        np.testing.assert_allclose(_grad_flat(G["beta"][j]), fd("beta", j), rtol=0, atol=1e-7 * scale)


@pytest.mark.parametrize("n_res", [False, True])
def test_piece_gradients_match_central_differences(n_res):
    n = np.array([1, 2, 3, 5])
    p = 2 if n_res else 4
    ta_, tb_, al, be, s = 0.7, 2.3, 0.9, -0.4, 1.3
    h = 1e-6
    gh = fo.harmonic_piece_coeffs_grad(n, ta_, tb_, p, al, be)
    args = {"ta": ta_, "tb": tb_, "alpha": al, "beta": be}
    for name in args:
        up, dn = dict(args), dict(args)
        up[name] += h
        dn[name] -= h
        cu = np.r_[fo.harmonic_piece_coeffs(n, up["ta"], up["tb"], p, up["alpha"], up["beta"])]
        cd = np.r_[fo.harmonic_piece_coeffs(n, dn["ta"], dn["tb"], p, dn["alpha"], dn["beta"])]
        np.testing.assert_allclose(np.r_[gh[name]], (cu - cd) / (2 * h), atol=1e-8)
        mu = fo.harmonic_piece_mean(up["ta"], up["tb"], p, up["alpha"], up["beta"])
        md = fo.harmonic_piece_mean(dn["ta"], dn["tb"], p, dn["alpha"], dn["beta"])
        assert abs(fo.harmonic_piece_mean_grad(ta_, tb_, p, al, be)[name] - (mu - md) / (2 * h)) < 1e-8
    gc = fo.const_piece_coeffs_grad(n, ta_, tb_, s)
    args = {"ta": ta_, "tb": tb_, "s": s}
    for name in args:
        up, dn = dict(args), dict(args)
        up[name] += h
        dn[name] -= h
        cu = np.r_[fo.const_piece_coeffs(n, up["ta"], up["tb"], up["s"])]
        cd = np.r_[fo.const_piece_coeffs(n, dn["ta"], dn["tb"], dn["s"])]
        np.testing.assert_allclose(np.r_[gc[name]], (cu - cd) / (2 * h), atol=1e-8)
        mu = fo.const_piece_mean(up["ta"], up["tb"], up["s"])
        md = fo.const_piece_mean(dn["ta"], dn["tb"], dn["s"])
        assert abs(fo.const_piece_mean_grad(ta_, tb_, s)[name] - (mu - md) / (2 * h)) < 1e-8


# --------------------------------------------------------------------------------------
# casadi: the same generated code builds symbolic expressions


def test_casadi_expressions_match_numpy_and_their_jacobian_matches_the_generated_gradient():
    n = np.arange(1, 8)
    stick = [False, True, False, True]
    p = [1, 2]
    b = ca.SX.sym("b", 4)  # tau_0 .. tau_3; tau_4 = tau_0 + 2 pi
    lv = ca.SX.sym("lv", 4)
    al = ca.SX.sym("al", 2)
    be = ca.SX.sym("be", 2)
    bounds = [b[0], b[1], b[2], b[3], b[0] + TWO_PI]
    levels = [lv[i] for i in range(4)]
    F0, Fc, Fs = fo.piecewise_coeffs(n, bounds, levels, stick, p, [al[0], al[1]], [be[0], be[1]])
    assert isinstance(Fc, ca.SX) and Fc.shape == (len(n), 1)
    out = ca.vertcat(F0, Fc, Fs)
    x = ca.vertcat(b, lv, al, be)
    f = ca.Function("f", [x], [out, ca.jacobian(out, x)])
    xv = np.array([5.9, 6.8, 8.0, 9.5, 1.0, -0.3, -1.0, 0.2, 0.6, 0.1, -0.2, 0.3])
    val, jac = (np.array(v) for v in f(xv))
    bn = [5.9, 6.8, 8.0, 9.5, 5.9 + TWO_PI]
    ref = _flat(fo.piecewise_coeffs(n, bn, list(xv[4:8]), stick, p, list(xv[8:10]), list(xv[10:12])))
    np.testing.assert_allclose(val.ravel(), ref, rtol=1e-14, atol=1e-14)
    G = fo.piecewise_coeffs_grad(n, bn, list(xv[4:8]), stick, p, list(xv[8:10]), list(xv[10:12]))
    # d/d tau_0 moves bound 0 and bound 4 together
    d0 = _grad_flat(G["bounds"][0]) + _grad_flat(G["bounds"][4])
    np.testing.assert_allclose(jac[:, 0], d0, rtol=1e-12, atol=1e-13)
    for i in (1, 2, 3):
        np.testing.assert_allclose(jac[:, i], _grad_flat(G["bounds"][i]), rtol=1e-12, atol=1e-13)
    for i in range(4):
        np.testing.assert_allclose(jac[:, 4 + i], _grad_flat(G["levels"][i]), rtol=1e-12, atol=1e-13)
    for j in range(2):
        np.testing.assert_allclose(jac[:, 8 + j], _grad_flat(G["alpha"][j]), rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(jac[:, 10 + j], _grad_flat(G["beta"][j]), rtol=1e-12, atol=1e-13)


def test_casadi_mx_symbols_work_in_the_assembled_functions():
    z = ca.MX.sym("z", 2)
    b = [z[0], z[1], z[0] + TWO_PI]
    _, Fc, Fs = fo.piecewise_coeffs(np.arange(1, 4), b, [1.0, -1.0], [False, False])
    e = ta.friction_response_tail(z[0], 0, 5, b, [-1.0, 1.0], [False, False], 1.0, 0.0, 0.25, 1.0, deriv=1)
    f = ca.Function("f", [z], [Fc, Fs, e])
    zv = [0.3, 0.3 + math.pi]
    got = [np.array(v).ravel() for v in f(zv)]
    bn = [0.3, 0.3 + math.pi, 0.3 + TWO_PI]
    ref = fo.piecewise_coeffs(np.arange(1, 4), bn, [1.0, -1.0], [False, False])
    np.testing.assert_allclose(got[0], ref[1], atol=1e-15)
    np.testing.assert_allclose(got[1], ref[2], atol=1e-15)
    r = ta.friction_response_tail(0.3, 0, 5, bn, [-1.0, 1.0], [False, False], 1.0, 0.0, 0.25, 1.0, deriv=1)
    assert abs(got[2][0] - r) < 1e-15


def test_casadi_mx_symbols_work():
    x = ca.MX.sym("x", 2)
    Fc, Fs = fo.harmonic_piece_coeffs(np.arange(1, 5), x[0], x[1], 2, 0.3, -0.1)
    f = ca.Function("f", [x], [Fc, Fs])
    got = [np.array(v).ravel() for v in f([0.2, 1.9])]
    ref = fo.harmonic_piece_coeffs(np.arange(1, 5), 0.2, 1.9, 2, 0.3, -0.1)
    np.testing.assert_allclose(got[0], ref[0], rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(got[1], ref[1], rtol=1e-14, atol=1e-15)


def test_piecewise_jumps():
    bounds = [0.5, 2.0, 3.5, 0.5 + TWO_PI]
    levels, stick, p, al, be = [1.0, -0.3, -1.0], [False, True, False], [1], [0.6], [0.2]
    for order in range(3):
        J = fo.piecewise_jumps(order, bounds, levels, stick, p, al, be)
        for i, t in enumerate(bounds[:-1]):
            # one-sided values of the (order)-th derivative from the pieces
            right = fo.piece_value(order, t, levels[i], stick[i], p, al, be)
            j = i - 1 if i else len(levels) - 1
            left = fo.piece_value(order, t if i else t + TWO_PI, levels[j], stick[j], p, al, be)
            assert abs(J[i] - (right - left)) < 1e-15
    # jumps of a slip-only force: +-2 fk at the reversals
    J = fo.piecewise_jumps(0, [0.0, math.pi, TWO_PI], [-1.0, 1.0], [False, False])
    np.testing.assert_allclose(J, [-2.0, 2.0])



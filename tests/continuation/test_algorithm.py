"""Tests of :mod:`hbfric.continuation.algorithm` (the generic predictor-corrector)
against closed forms: a cubic with two folds, the unit circle, a straight line."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hbfric.continuation.algorithm import (ArclengthOptions, StepControl, correct, follow, locate_fold,
                                           tangent)
from hbfric.errors import ValidationError


class Cubic:
    """``R(z, lambda) = z^3 - 3 z - lambda``: folds at ``(z, lambda) = (-1, 2)`` and ``(1, -2)``."""

    def jacobians(self, z, lam):
        x = float(z[0])
        return np.array([x**3 - 3 * x - lam]), np.array([[3 * x * x - 3]]), np.array([-1.0])

    def scale(self):
        return np.ones(2)

    def tolerance(self, z, lam):
        return 1e-13


class Circle:
    """``R(z, lambda) = z^2 + lambda^2 - rho^2``: folds at ``lambda = +-rho``."""

    def __init__(self, rho=2.0, s_lam=1.0):
        self.rho, self.s_lam = rho, s_lam

    def jacobians(self, z, lam):
        x = float(z[0])
        return np.array([x * x + lam * lam - self.rho**2]), np.array([[2 * x]]), np.array([2 * lam])

    def scale(self):
        return np.array([1.0, self.s_lam])

    def tolerance(self, z, lam):
        return 1e-13


def test_cubic_two_folds_located_at_the_closed_form():
    # from the lower arm (z = -2.1038, lambda = -3) up to lambda = 3: through both folds
    z0 = -2.1038034027355366  # root of z^3 - 3z + 3 < -1
    assert abs(z0**3 - 3 * z0 + 3) < 1e-12
    c = follow(Cubic(), [z0], -3.0, 3.0, ArclengthOptions(step=StepControl(0.05, 1e-8, 0.2)))
    assert c.stop == "end of range"
    assert c.lam[-1] == 3.0
    assert len(c.folds) == 2
    (zf1, lf1), (zf2, lf2) = c.folds
    # bisection in arclength to 1e-10 of the step: z within ~1e-10 of the fold, lambda
    # within O(dz^2) (the curve is quadratic there)
    assert zf1 == pytest.approx(-1.0, abs=1e-8) and lf1 == pytest.approx(2.0, abs=1e-12)
    assert zf2 == pytest.approx(1.0, abs=1e-8) and lf2 == pytest.approx(-2.0, abs=1e-12)
    # every point on the curve, and the last on the upper arm
    for zz, ll in c.points:
        assert abs(zz**3 - 3 * zz - ll) <= 1e-12
    assert c.z[-1, 0] > 1 and c.z[-1, 0] ** 3 - 3 * c.z[-1, 0] == pytest.approx(3.0, abs=1e-12)
    # the parameter goes up, down, up: exactly two sign changes of d lambda
    d = np.sign(np.diff(c.lam))
    assert int(np.sum(d[1:] != d[:-1])) == 2


@pytest.mark.parametrize("s_lam", [1.0, 0.25])
def test_circle_turns_at_both_folds(s_lam):
    """Started at (rho, 0) towards lambda > 0, the curve turns at lambda = rho and at
    -rho; the step control keeps every point on the circle (max_points bounds the loop)."""
    rho = 2.0
    c = follow(Circle(rho, s_lam), [rho], 0.0, 10.0, ArclengthOptions(max_points=200))
    assert c.stop == "max points"
    lams = [f[1] for f in c.folds]
    assert len(lams) >= 2
    assert lams[0] == pytest.approx(rho, abs=1e-12) and lams[1] == pytest.approx(-rho, abs=1e-12)
    for f in c.folds[:2]:
        assert abs(f[0]) < 1e-6
    r = np.hypot(c.z[:, 0], c.lam)
    assert np.max(np.abs(r - rho)) < 1e-12


def test_tangent_of_a_line_and_its_orientation():
    # R = z - 2 lambda: tangent (2, 1)/sqrt(5) in the unscaled norm
    J = np.array([[1.0, -2.0]])
    S = np.ones(2)
    t = tangent(J, S, direction=-1.0)
    assert t == pytest.approx(-np.array([2.0, 1.0]) / math.sqrt(5), abs=1e-15)
    t2 = tangent(J, S, t_prev=t)
    assert t2 == pytest.approx(t, abs=1e-15)
    # scaled: |S t| = 1
    S = np.array([1.0, 10.0])
    t = tangent(J, S)
    assert np.linalg.norm(S * t) == pytest.approx(1.0, rel=1e-15)
    assert t[0] / t[1] == pytest.approx(2.0, rel=1e-14)


def test_corrector_converges_quadratically_and_reports_failure():
    cub = Cubic()

    def jac(y):
        r, Jz, Jl = cub.jacobians(y[:1], y[1])
        return r, np.hstack([Jz, Jl[:, None]])

    t = np.array([0.0, 1.0])  # fix lambda = 0.5 (hyperplane lambda = const)
    y, it, (r, _) = correct(jac, np.array([-1.8, 0.5]), t, np.ones(2), 1e-14, 8)
    assert y is not None and abs(r[0]) <= 1e-14 and y[1] == pytest.approx(0.5, abs=1e-15)
    assert it <= 6
    # no real root on lambda = 10 near z = 0 with one Newton step allowed
    y, it, _ = correct(jac, np.array([0.0, 10.0]), t, np.ones(2), 1e-14, 1)
    assert y is None


def test_locate_fold_on_the_circle_directly():
    circ = Circle(1.0)
    S = np.ones(2)

    def jac(y):
        r, Jz, Jl = circ.jacobians(y[:1], y[1])
        return r, np.hstack([Jz, Jl[:, None]])

    y = np.array([math.cos(0.3), math.sin(0.3)])  # (z, lambda) on the circle, moving up
    t = tangent(jac(y)[1], S, direction=1.0)
    h = 1.0  # past the top (lambda = 1) at arclength ~1.27
    yf = locate_fold(lambda yp, tt: correct(jac, yp, tt, S, 1e-14, 10)[0],
                     lambda yy, tp: tangent(jac(yy)[1], S, tp), y, t, h)
    assert yf[1] == pytest.approx(1.0, abs=1e-12)


def test_step_control_rules_and_validation():
    sc = StepControl(0.1, 0.01, 0.3)
    assert sc.after(0.1, 3) == pytest.approx(0.15)
    assert sc.after(0.25, 2) == 0.3
    assert sc.after(0.1, 4) == 0.1
    assert sc.after(0.015, 7) == 0.01
    with pytest.raises(ValidationError):
        StepControl(0.5, 0.01, 0.3)


def test_corrector_checks_the_last_step_by_the_residual_alone():
    """The same point with the cheap residual check, one Jacobian evaluation fewer."""
    cub = Cubic()
    calls = {"jac": 0, "res": 0}

    def jac(y):
        calls["jac"] += 1
        r, Jz, Jl = cub.jacobians(y[:1], y[1])
        return r, np.hstack([Jz, Jl[:, None]])

    def res(y):
        calls["res"] += 1
        return cub.jacobians(y[:1], y[1])[0]

    t = np.array([0.0, 1.0])
    y_full, it_full, _ = correct(jac, np.array([-1.9, 0.5]), t, np.ones(2), 1e-12, 10)
    n_full = calls["jac"]
    calls.update(jac=0, res=0)
    y_lean, it_lean, _ = correct(jac, np.array([-1.9, 0.5]), t, np.ones(2), 1e-12, 10, residual=res)
    assert y_lean is not None and abs(y_lean[0] ** 3 - 3 * y_lean[0] - 0.5) <= 1e-12
    assert y_lean[0] == pytest.approx(y_full[0], abs=1e-12)
    assert calls["res"] == 1 and calls["jac"] == n_full - 1 and it_lean == it_full

"""Brent's root finder against the closed-form roots and against scipy's brentq."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq as scipy_brentq

from hbfric.brent import brentq

EPS = np.finfo(float).eps

# (f, a, b, exact root)
CASES = [
    (lambda x: x * x - 2.0, 0.0, 2.0, math.sqrt(2.0)),
    (lambda x: math.cos(x) - x, 0.0, 1.0, None),
    (lambda x: (x - 1.0) ** 3, 0.0, 3.0, 1.0),  # triple root: slow convergence, bisection guard
    (lambda x: math.exp(x) - 1e-3, -20.0, 5.0, math.log(1e-3)),
    (lambda x: x ** 9 - 1e-9, 0.0, 4.0, 0.1),  # very flat on one side
    (lambda x: math.atan(1e4 * (x - 0.3)), -1.0, 1.0, 0.3),  # steep
    (lambda x: math.sin(x), 3.0, 4.0, math.pi),
    (lambda x: 1e-300 * (x - 0.5), 0.0, 1.0, 0.5),  # tiny values
    (lambda x: x - 1e8, 0.0, 1e9, 1e8),
    (lambda x: x + 1e-9, -1.0, 1.0, -1e-9),
]


@pytest.mark.parametrize("case", range(len(CASES)))
@pytest.mark.parametrize("tols", [(2e-12, 4 * EPS), (1e-300, 4 * EPS)])
def test_root_within_tolerance_of_the_exact_root(case, tols):
    f, a, b, exact = CASES[case]
    xtol, rtol = tols
    x = brentq(f, a, b, xtol=xtol, rtol=rtol, maxiter=200)
    ref = scipy_brentq(f, a, b, xtol=xtol, rtol=rtol, maxiter=200) if exact is None else exact
    # the stopping rule bounds the distance to the bracketed root by xtol + rtol |x|;
    # an exact root that is not a double is off by half an ulp more
    assert abs(x - ref) <= xtol + rtol * abs(ref) + EPS * abs(ref)
    assert min(a, b) <= x <= max(a, b)


@pytest.mark.parametrize("case", range(len(CASES)))
def test_agrees_with_scipy_and_costs_no_more_evaluations(case):
    f, a, b, _ = CASES[case]
    calls = []

    def counted(x):
        calls.append(x)
        return f(x)

    x = brentq(counted, a, b, xtol=1e-300, rtol=4 * EPS, maxiter=200)
    ours = len(calls)
    calls.clear()
    ref = scipy_brentq(counted, a, b, xtol=1e-300, rtol=4 * EPS, maxiter=200)
    assert abs(x - ref) <= 8 * EPS * abs(ref) + 1e-300
    assert ours <= len(calls) + 2


def test_reversed_bracket_and_roots_at_the_ends():
    assert abs(brentq(lambda x: x * x - 2.0, 2.0, 0.0) - math.sqrt(2.0)) <= 1e-12
    assert brentq(lambda x: x - 1.0, 1.0, 3.0) == 1.0
    assert brentq(lambda x: x - 3.0, 1.0, 3.0) == 3.0


def test_refusals():
    with pytest.raises(ValueError, match="opposite signs"):
        brentq(lambda x: x * x + 1.0, -1.0, 1.0)
    with pytest.raises(ValueError, match="positive"):
        brentq(lambda x: x, -1.0, 1.0, xtol=0.0)
    with pytest.raises(RuntimeError, match="no convergence within 3"):
        brentq(lambda x: (x - 1.0) ** 3, 0.0, 3.0, xtol=1e-300, rtol=4 * EPS, maxiter=3)

"""Brent's bracketed root finder, without importing scipy.

The exact time domain polishes every certified event bracket to machine precision.
``scipy.optimize.brentq`` does that too, but importing ``scipy.optimize`` costs a few
tenths of a second, more than a whole response curve; this module is the same method
(R. P. Brent, *Algorithms for Minimization without Derivatives*, 1973, ch. 4: inverse
quadratic interpolation or the secant, guarded by bisection) with the same stopping rule
and call signature.
"""

from __future__ import annotations

import math


def brentq(f, a: float, b: float, xtol: float = 2e-12, rtol: float = 8.881784197001252e-16,
           maxiter: int = 100) -> float:
    """A zero of ``f`` in the bracket ``[a, b]`` (``f(a)``, ``f(b)`` of opposite signs).

    Each step keeps a bracket ``[b, c]`` with ``f(b) f(c) <= 0`` and ``|f(b)| <= |f(c)|``
    and tries inverse quadratic interpolation through the last three points (the secant
    through two), accepted only when it lands inside the bracket and shrinks the step
    faster than bisection would; otherwise it bisects. It stops when

        |c - b| / 2 <= (xtol + rtol |b|) / 2     or     f(b) = 0,

    and returns ``b``, the end with the smaller ``|f|`` (the rule of
    ``scipy.optimize.brentq``, whose arguments these are).

    Raises
    ------
    ValueError
        ``f(a)`` and ``f(b)`` have the same sign, or a tolerance or ``maxiter`` is not
        positive.
    RuntimeError
        No convergence within ``maxiter`` iterations.
    """
    if not (xtol > 0 and rtol > 0 and maxiter >= 1):
        raise ValueError("xtol, rtol and maxiter must be positive")
    fa, fb = f(a), f(b)
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if (fa > 0.0) == (fb > 0.0):
        raise ValueError("f(a) and f(b) must have opposite signs")
    # b: best estimate; c: the other end of the bracket; a: the previous b
    c, fc = a, fa
    step = prev_step = b - a
    for _ in range(int(maxiter)):
        if (fb > 0.0) == (fc > 0.0):  # the bracket is [a, b]: restart it from a
            c, fc = a, fa
            step = prev_step = b - a
        if abs(fc) < abs(fb):  # keep b the end with the smaller residual
            a, fa = b, fb
            b, fb = c, fc
            c, fc = a, fa
        tol = 0.5 * (xtol + rtol * abs(b))
        half = 0.5 * (c - b)
        if abs(half) <= tol or fb == 0.0:
            return b
        if abs(prev_step) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:  # two distinct points: secant
                p, q = 2.0 * half * s, 1.0 - s
            else:  # three: inverse quadratic interpolation
                qa, r = fa / fc, fb / fc
                p = s * (2.0 * half * qa * (qa - r) - (b - a) * (r - 1.0))
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0.0:
                q = -q
            else:
                p = -p
            # accept the interpolation inside 3/4 of the bracket and when it shrinks
            # faster than half the step before last; else bisect
            if 2.0 * p < 3.0 * half * q - abs(tol * q) and p < abs(0.5 * prev_step * q):
                prev_step, step = step, p / q
            else:
                step = prev_step = half
        else:
            step = prev_step = half
        a, fa = b, fb
        b = b + (step if abs(step) > tol else math.copysign(tol, half))
        fb = f(b)
    raise RuntimeError(f"brentq: no convergence within {maxiter} iterations (bracket [{b!r}, {c!r}])")


__all__ = ["brentq"]

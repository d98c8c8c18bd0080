"""The certified first-zero search of an event function (the phase ends of the switching solver).

A phase lasts while its event function ``q(tau) > 0`` (``tau`` the time since the phase
started); it ends at the first zero. The search runs on a grid of cells of width
``h`` (a fraction of the shortest period) with a *certificate* per cell: from a bound
``B2`` of ``|q''|`` on the cell, ``q >= min(q(a), q(b)) - B2 h^2 / 8``; a cell is passed
only when that is positive, or when ``q'`` has a certified sign (``q`` monotone, from a
bound ``B3`` of ``|q'''|``); other cells are bisected. So no short excursion and no
double zero is missed. A bracketed root is then polished by Brent's method to machine
precision.

The event functions themselves (and their bounds) come from the phase integrator that
has a closed form (:mod:`hbfric.timedomain.closed_form`).
"""

from __future__ import annotations

import math

import numpy as np
from ..brent import brentq

__all__ = ["EventFunction", "first_zero"]

_EPS = np.finfo(float).eps
_ARANGE = np.arange(4097, dtype=float)  # grid offsets (chunk_cells is at most 4096)


class EventFunction:
    """``q(tau)`` with ``q > 0`` inside the phase; the phase ends at its first zero.

    Subclasses give ``q`` and ``q'`` on arrays, ``q`` on one float, the first two
    derivatives at ``tau = 0`` (:meth:`taylor0`) and the bounds of ``|q''|`` and
    ``|q'''|`` over ``[0, tau_max]``.
    """

    def q_dq(self, tau):  # -> (q, dq) arrays
        raise NotImplementedError

    def q_scalar(self, tau: float) -> float:
        return float(self.q_dq(np.array([tau]))[0][0])

    def bound2(self, tau_max: float) -> float:  # bound of |q''|
        raise NotImplementedError

    def bound3(self, tau_max: float) -> float:  # bound of |q'''|
        raise NotImplementedError

    def taylor0(self):  # -> (q'(0), q''(0), None)
        raise NotImplementedError


def _polish(ev: EventFunction, a: float, b: float) -> float:
    fa, fb = ev.q_scalar(a), ev.q_scalar(b)
    if fb == 0.0:
        return b
    if fa * fb > 0.0:  # cannot happen for a certified bracket; be safe
        return b
    return brentq(ev.q_scalar, a, b, xtol=1e-300, rtol=4 * _EPS, maxiter=200)


def _resolve_cell(ev, a, b, qa, qb, dqa, dqb, B2, B3, depth):
    """First zero of ``q`` in ``(a, b]`` given ``qa > 0``, or ``None`` (certified)."""
    h = b - a
    lin = B2 * h * h / 8.0
    mono = dqa * dqb > 0.0 and min(abs(dqa), abs(dqb)) > B3 * h * h / 8.0
    if qb <= 0.0:
        if mono:
            return _polish(ev, a, b)
    else:
        if min(qa, qb) > lin or mono:
            return None
    if depth > 60 or h <= 4.0 * _EPS * max(abs(a), abs(b), 1e-300):
        # machine resolution: a double zero (touch) or a root at b
        return b if qb <= 0.0 else (a + b) / 2.0 if min(qa, qb) <= 0.0 else None
    m = 0.5 * (a + b)
    qm, dqm = (float(x[0]) for x in ev.q_dq(np.array([m])))
    if qm <= 0.0:
        r = _resolve_cell(ev, a, m, qa, qm, dqa, dqm, B2, B3, depth + 1)
        return r if r is not None else _polish(ev, a, m) if qa > 0 else m
    r = _resolve_cell(ev, a, m, qa, qm, dqa, dqm, B2, B3, depth + 1)
    if r is not None:
        return r
    return _resolve_cell(ev, m, b, qm, qb, dqm, dqb, B2, B3, depth + 1)


def _start_offset(ev, h, tau_max):
    """For ``q(0) = 0`` with ``q`` growing: a ``tau_eps > 0`` with ``q > 0`` on ``(0, tau_eps]``."""
    d1, d2, _ = ev.taylor0()
    B2 = ev.bound2(h)
    # a first derivative at rounding level (mu_s == mu_k: the slip starts with zero
    # acceleration) is zero: the second derivative decides
    if abs(d1) <= 64.0 * _EPS * max(B2 * h, abs(d2) * h):
        d1 = 0.0
    if d1 > 0.0:
        return min(h, d1 / B2 if B2 > 0 else h, tau_max)
    if d1 == 0.0 and d2 > 0.0:
        B3 = ev.bound3(h)
        return min(h, 1.5 * d2 / B3 if B3 > 0 else h, tau_max)
    return None  # q does not grow: the phase ends at once


def first_zero(ev: EventFunction, h: float, tau_max: float, q0_is_zero: bool, chunk: int):
    """First zero of ``q`` in ``(0, tau_max]``; ``None`` if there is none (certified)."""
    lo = 0.0
    if q0_is_zero:
        eps0 = _start_offset(ev, h, tau_max)
        if eps0 is None:
            return 0.0
        lo = eps0
        q_lo = ev.q_scalar(lo)
        if q_lo <= 0.0:  # not expected: Taylor bound guarantees q(eps0) > 0
            return _polish(ev, 0.5 * lo, lo) if ev.q_scalar(0.5 * lo) > 0 else lo
    while lo < tau_max:
        hi = min(lo + chunk * h, tau_max)
        n = max(1, int(math.ceil((hi - lo) / h - 1e-9)))
        grid = lo + ((hi - lo) / n) * _ARANGE[: n + 1]
        grid[-1] = hi
        q, dq = ev.q_dq(grid)
        if q[0] <= 0.0:  # only at the very start of a phase entered at its boundary
            return lo
        B2 = ev.bound2(hi)
        B3 = ev.bound3(hi)
        hc = grid[1] - grid[0]
        qa, qb = q[:-1], q[1:]
        dqa, dqb = dq[:-1], dq[1:]
        safe = (qb > 0.0) & (
            (np.minimum(qa, qb) > B2 * hc * hc / 8.0)
            | ((dqa * dqb > 0.0) & (np.minimum(np.abs(dqa), np.abs(dqb)) > B3 * hc * hc / 8.0))
        )
        for i in np.flatnonzero(~safe):
            r = _resolve_cell(ev, grid[i], grid[i + 1], qa[i], qb[i], dqa[i], dqb[i], B2, B3, 0)
            if r is not None:
                return r
        lo = hi
    return None

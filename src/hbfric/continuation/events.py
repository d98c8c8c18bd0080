"""Topology events along a branch: a stick interval vanishing or appearing, two events
merging, an assumption of the topology violated; located, and the switch to the new
topology.

Two monitors per event watch the topology (:meth:`EventHBProblem.monitors`): the length
of each stick interval (zero: the stick vanishes, the event becomes a reversal, or
disappears when the slip keeps its direction) and the hold margin ``|x - g| - 1`` at
each reversal (zero: the reversal starts to stick). A sign change is located to
``|monitor| < 1e-13`` by the secant method on ``lambda`` (:func:`locate_monitor`), and
the branch continues in the new topology (:func:`switch_event`). A slip phase of
negative length (two events merging) or any other violated assumption is located by
bisection (:func:`bisect_consistency`); the branch is then re-seeded beyond it.
"""

from __future__ import annotations

import numpy as np

from ..harmonic_balance import Topology
from ..solution import EventKind

REVERSAL, STICK_EVENT = EventKind.REVERSAL, EventKind.STICK

__all__ = ["bisect_consistency", "locate_monitor", "switch_event"]


def switch_event(topo: Topology, z, index: int, x_at=None):
    """Topology and unknowns after event ``index`` changes kind at a located point.

    A vanishing stick (kind ``stick``) becomes a reversal when the slip reverses
    across it, and disappears when the slip keeps its direction; a reversal that
    starts to stick becomes a zero-length stick at ``x_at`` (lock zones)."""
    events = list(topo.events)
    zl = list(z)
    j = sum(3 if k == STICK_EVENT else 1 for k, _ in events[:index])
    kind, s = events[index]
    if kind == STICK_EVENT:
        before = events[index - 1][1]
        del zl[j + 1:j + 3]
        if s == -before:
            events[index] = (REVERSAL, s)
        else:  # a stick inside a slip of one direction vanishes altogether
            del events[index]
            del zl[j]
    else:
        events[index] = (STICK_EVENT, s)
        zl[j + 1:j + 1] = [zl[j], x_at]
    return Topology(tuple(events)), np.array(zl, float)


def locate_monitor(prob, y0, y1, i: int, max_iter: int = 60):
    """Secant on ``lambda`` for the zero of monitor ``i`` between two branch points
    ``y0``, ``y1`` (``(z, lambda)``), the balance re-solved at each trial. Returns
    ``(lambda, z)`` there, or ``(None, None)`` when a trial does not converge."""
    n = len(y0) - 1
    lam_a, lam_b = y0[n], y1[n]
    ma = prob.monitors(y0[:n], lam_a)[i]
    mb = prob.monitors(y1[:n], lam_b)[i]
    lam_c, zc = lam_b, y1[:n]
    for _ in range(max_iter):
        lam_c = lam_b - mb * (lam_b - lam_a) / (mb - ma) if mb != ma else 0.5 * (lam_a + lam_b)
        lo, hi = min(lam_a, lam_b), max(lam_a, lam_b)
        if not lo < lam_c < hi:
            lam_c = 0.5 * (lam_a + lam_b)
        w = (lam_c - y0[n]) / (y1[n] - y0[n]) if y1[n] != y0[n] else 0.5
        zc, ok = prob.correct(y0[:n] + w * (y1[:n] - y0[:n]), lam_c)
        if not ok:
            return None, None
        mc = prob.monitors(zc, lam_c)[i]
        if abs(mc) < 1e-13 or abs(lam_b - lam_a) < 1e-14 * max(1.0, abs(lam_c)):
            return lam_c, zc
        if np.sign(mc) == np.sign(ma):
            lam_a, ma = lam_c, mc
        else:
            lam_b, mb = lam_c, mc
    return lam_c, zc


def bisect_consistency(prob, lam_ok: float, lam_bad: float, z_bad, max_iter: int = 40) -> float:
    """The first parameter value where the topology's assumptions fail, by bisection
    between a consistent ``lam_ok`` and an inconsistent ``lam_bad`` (to 1e-9 relative)."""
    a, b = lam_ok, lam_bad
    zb = np.array(z_bad)
    for _ in range(max_iter):
        m = 0.5 * (a + b)
        zm, ok = prob.correct(zb, m)
        if not ok:
            b = m
            continue
        if prob.violations(zm, m):
            b, zb = m, zm
        else:
            a = m
        if abs(b - a) <= 1e-9 * max(1.0, abs(a)):
            break
    return b

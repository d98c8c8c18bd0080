"""Stability along a branch: the test functions of the Floquet analysis, their sign
changes located and classified, and the jumps of stability at topology changes.

Between consecutive points of one topology the smooth test functions of
:meth:`hbfric.stability.Floquet.test_functions` are watched; a sign change is located by
the Illinois secant on ``lambda`` with the balance re-solved at each trial (to
``locate_tol`` relative) and classified: ``"fold"`` (``lambda = +1``; at a turning point
of the tangent it is the fold located in arclength), ``"symmetry-breaking"`` (a
symmetric orbit's half-period multiplier ``mu = -1``), ``"period-doubling"``
(``lambda = -1``), ``"neimark-sacker"`` (a complex pair on the unit circle). Where the
stability changes across a topology change the multipliers jump (a non-smooth
bifurcation): noted between the two points, classified the same way
(:func:`mark_stability_jumps`).
"""

from __future__ import annotations

import math
import time

import numpy as np

from .. import stability
from .branch import BIFURCATION_KINDS

__all__ = ["check_crossings", "locate_crossing", "mark_stability_jumps", "sign_changes", "test_values"]

WHAT = {
    stability.Bifurcation.FOLD: "multiplier +1",
    stability.Bifurcation.SYMMETRY_BREAKING: "half-period multiplier -1 (multiplier +1, antisymmetric eigenvector)",
    stability.Bifurcation.PERIOD_DOUBLING: "multiplier -1",
    stability.Bifurcation.NEIMARK_SACKER: "a complex pair of multipliers on the unit circle",
}


def test_values(fl) -> dict:
    """The finite test functions of a Floquet result (none for the neutral locked state)."""
    if fl is None or fl.neutral:
        return {}
    return {k: float(v) for k, v in fl.test_functions().items() if v is not None and math.isfinite(v)}


def sign_changes(fa, fb) -> list:
    """The :class:`~hbfric.stability.Bifurcation` keys whose test function changes sign
    from ``fa`` to ``fb`` (both treated with the same symmetry)."""
    if fa is None or fb is None or fa.symmetric != fb.symmetric:
        return []
    a, b = test_values(fa), test_values(fb)
    return [k for k in a if k in b and (a[k] == 0.0 or a[k] * b[k] < 0)]


def locate_crossing(prob, za, lam_a, zb, lam_b, key, symmetric, locate_tol: float):
    """Zero of the test function ``key`` between two points, by the Illinois secant on
    ``lambda`` with the balance re-solved at each trial (to ``locate_tol`` relative).
    Returns ``(lambda, z, floquet)`` or ``(None, None, None)``."""
    def value(z, lam):
        fl = prob.floquet(z, lam, symmetric=symmetric)
        return test_values(fl).get(key), fl

    fa, _ = value(za, lam_a)
    fb, flb = value(zb, lam_b)
    if fa is None or fb is None:
        return None, None, None
    if fa == 0.0:
        return lam_a, za, prob.floquet(za, lam_a, symmetric=symmetric)
    lam_c, z_c, fl_c = lam_b, zb, flb
    side = 0
    for _ in range(80):
        if abs(lam_b - lam_a) <= locate_tol * max(1.0, abs(lam_a)):
            break
        lam_c = lam_b - fb * (lam_b - lam_a) / (fb - fa) if fb != fa else 0.5 * (lam_a + lam_b)
        lo, hi = min(lam_a, lam_b), max(lam_a, lam_b)
        if not lo < lam_c < hi:
            lam_c = 0.5 * (lam_a + lam_b)
        w = (lam_c - lam_a) / (lam_b - lam_a)
        z_c, ok = prob.correct(za + w * (zb - za), lam_c)
        if not ok:
            return None, None, None
        fc, fl_c = value(z_c, lam_c)
        if fc is None:
            return None, None, None
        if fc == 0.0:
            break
        if fc * fb < 0:
            lam_a, fa, za = lam_b, fb, zb
            side = 0
        else:
            side += 1
            if side >= 2:  # Illinois: halve the retained end's value
                fa *= 0.5
        lam_b, fb, zb = lam_c, fc, z_c
    return lam_c, z_c, fl_c


def check_crossings(eng, prob, za, lam_a, fa, zb, lam_b, fb, turning=False):
    """Locate and note every crossing of the unit circle between two points of one
    topology. A ``FOLD`` sign change at a turning point is the fold already noted; one
    without a turning point is a branch point: on a switched (asymmetric) branch it is
    where the branch rejoins the symmetric one, and the message to stop with is
    returned (else ``None``). Symmetry-breaking and period-doubling points are queued
    on ``eng.switch_requests`` as ``(key, lambda, z, topology, special point)``."""
    out = None
    name = eng.lens.name
    for key in sign_changes(fa, fb):
        if key is stability.Bifurcation.FOLD and turning:
            continue
        t0 = time.perf_counter()
        lam_c, z_c, fl_c = locate_crossing(prob, np.asarray(za, float), lam_a, np.asarray(zb, float), lam_b, key,
                                           eng.symmetric, eng.opts.locate_tol)
        eng.timers.locate += time.perf_counter() - t0
        change = ("loses stability" if fa.stable and not fb.stable else
                  "gains stability" if fb.stable and not fa.stable else
                  "stability unchanged (another multiplier is outside the unit circle)")
        if lam_c is None:
            lam_c, fl_c = lam_b, fb
            how = f" (not located closer than the step from {lam_a:.10g})"
        else:
            how = ""
        topo = prob.topology
        if key is stability.Bifurcation.FOLD:
            detail = f"{WHAT[key]} without a turning point (a branch point) on the {topo.label} branch"
            if eng.branch_switched:
                k = prob.period_multiple
                other = f"the period-{k // 2} orbit" if k > 1 else "the symmetric orbit"
                out = f"branch point at {name} = {lam_c:.10g}: the branch rejoins {other}"
        else:
            detail = f"{WHAT[key]}: the {topo.label} branch {change}"
        eng.note(key.value, lam_c, detail + how, fl_c)
        eng.bif_rows.add(len(eng.rows) - 1)
        if key in (stability.Bifurcation.SYMMETRY_BREAKING, stability.Bifurcation.PERIOD_DOUBLING) \
                and z_c is not None:
            eng.switch_requests.append((key, lam_c, np.array(z_c, float), topo, eng.special[-1]))
    return out


def mark_stability_jumps(eng):
    """A change of ``stable`` between consecutive points with no located crossing
    between them happens at a topology change or a re-seed, where the multipliers jump
    (a non-smooth bifurcation): noted at the midpoint, classified by the test function
    that changes sign, else by the critical multiplier of the unstable side."""
    name = eng.lens.name
    located = [s.parameter for s in eng.special if s.kind in BIFURCATION_KINDS]
    for i, (r0, r1) in enumerate(zip(eng.rows, eng.rows[1:]), start=1):
        if bool(r0["stable"]) == bool(r1["stable"]) or r0["_floquet"] is None or r1["_floquet"] is None:
            continue
        if i in eng.bif_rows:
            continue
        if r1.get("_seeded"):
            continue  # a re-seed may land on another family: no bifurcation between them
        la, lb = r0[name], r1[name]
        lo, hi = min(la, lb), max(la, lb)
        tol = 1e-9 * max(1.0, abs(la))
        if any(lo - tol <= p <= hi + tol for p in located):
            continue
        keys = sign_changes(r0["_floquet"], r1["_floquet"])
        bad = r1["_floquet"] if not r1["stable"] else r0["_floquet"]
        key = keys[0] if keys else bad.critical()
        change = "loses stability" if r0["stable"] else "gains stability"
        eng.note(key.value, 0.5 * (la + lb),
                 f"{WHAT[key]}: stability jumps between {r0['topology']} at {la:.10g} and {r1['topology']} at "
                 f"{lb:.10g} (the branch {change} where the topology changes: the multipliers are not continuous)",
                 bad)

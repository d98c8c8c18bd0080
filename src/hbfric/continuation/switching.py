"""Branch switching at located bifurcations.

At a symmetry-breaking point (a symmetric orbit's half-period multiplier ``-1``)
``dR/dz`` is singular with an antisymmetric null vector ``v`` (the event system is not
symmetry-constrained); the asymmetric branch is entered on the hyperplane
``v . S^2 (z - z_c) = h`` and continued like any other (:func:`switch_symmetry_breaking`).
When the pitchfork is subcritical (the asymmetric orbits born there are unstable or turn
back), the attractor from rest just beyond it is continued as a further branch
(:func:`follow_attractor`). A switched branch stops at a re-seed (the time domain
would return the attractor, not its continuation) and where it rejoins the symmetric
orbit (``"branch point"``).

At a period doubling (multiplier ``-1`` of a period-``k`` orbit) the orbit is written as
a period-``2k`` one (:func:`doubled`: its events repeated a period later, the balance at
``omega / 2k`` with twice the harmonics, so that the doubled orbit solves it as exactly
as the original). Its condensed event system is singular there with a null vector that
alternates between the two copies; the period-``2k`` branch is entered along it
(:func:`switch_period_doubling`) and continued with the multipliers of its ``2k T`` map.
"""

from __future__ import annotations

import math
import time

import numpy as np

from .. import stability
from ..harmonic_balance import Topology
from ..solution import EventKind
from ..validation import MAX_HARMONICS
from .problem import MAX_PERIOD_MULTIPLE
from .tracing import STOP_CORRECTOR, Engine, branch_of, trace

STICK_EVENT = EventKind.STICK

__all__ = ["MAX_SWITCHED", "MAX_SWITCH_DEPTH", "doubled", "switch_period_doubling", "switch_symmetry_breaking"]

#: the most branches switched onto in one continuation, all levels (each is followed to its end)
MAX_SWITCHED = 8

#: branches switched onto from branches that were themselves switched onto (a period
#: doubling on an asymmetric branch, a period-4 branch on a period-2 one), at most
MAX_SWITCH_DEPTH = 3


def _child(parent: Engine, period_multiple=None, harmonics=None) -> Engine:
    return Engine(parent.model, parent.lens, parent.opts, parent.lam_scale, parent.progress,
                  period_multiple or parent.period_multiple, harmonics or parent.hbo.harmonics)


def switch_symmetry_breaking(parent: Engine, request, lam_lo, lam_hi):
    """Follow the asymmetric branch born at a located symmetry-breaking point.

    The null vector ``v`` of ``dR/dz`` at the pitchfork is antisymmetric; the first
    point solves ``R(z, lambda) = 0`` on ``v . S^2 (z - z_c) = h`` (the symmetric branch
    has ``v . (z - z_c) = 0`` and never meets it). Returns ``(engine, stop, message)``."""
    key, lam_c, z_c, topo, sp = request
    eng = _child(parent)
    eng.branch_switched = True
    _, Jz, _ = eng.problem(topo).jacobians(z_c, lam_c)
    v = np.linalg.svd(Jz)[2][-1]
    eng.symmetric = True
    return step_off(eng, topo, z_c, lam_c, v, sp, lam_lo, lam_hi, "asymmetric orbit", "symmetry-breaking point")


def step_off(eng: Engine, topo, z_c, lam_c, v, sp, lam_lo, lam_hi, what: str, where: str):
    """Leave a branch point along the null vector ``v`` and follow the new branch.

    The first point solves ``R(z, lambda) = 0`` on the hyperplane ``v . S^2 (z - z_c) = h``
    (the bordered corrector with the tangent ``(v, 0)``), for the first ``h`` of
    ``1e-2 .. 1e-4`` at which it converges to ordered events; the branch point itself is
    recorded first. Returns ``(engine, stop reason, message)``."""
    prob = eng.problem(topo)
    n = len(z_c)
    S = prob.scale()
    t0 = np.concatenate([v, [0.0]])
    t0 = t0 / np.linalg.norm(t0 * S)
    y_c = np.concatenate([z_c, [lam_c]])
    y1 = None
    for h0 in (1e-2, 3e-3, 1e-3, 3e-4, 1e-4):
        y1, _, _ = eng.corrector(prob, y_c + h0 * t0, t0)
        if y1 is not None and np.all(np.isfinite(y1)) and prob.ordered(y1[:n], y1[n]):
            break
        y1 = None
    eng.record(prob, z_c, lam_c)
    eng.special.append(sp)
    if y1 is None:
        return eng, STOP_CORRECTOR, f"no {what} found next to the {where} at {lam_c:.10g}"
    t1 = eng.tangent(prob, y1[:n], y1[n], t0)
    d = 1.0 if t1[n] >= 0 else -1.0
    lam_to, lam_back = (lam_hi, lam_lo) if d > 0 else (lam_lo, lam_hi)
    stop, message = trace(eng, y1[n], lam_to, d, start=(topo, y1[:n], y1[n], t1), lam_back=lam_back)
    return eng, stop, message


def doubled(topo: Topology, z):
    """The period-1 orbit ``(topo, z)`` written as a period-2 one: its events repeated a
    period ``T`` later, in the base-frequency variable ``tau' = (omega/2) t = tau / 2``
    (so the copies are ``tau/2`` and ``tau/2 + pi``); stuck displacements unchanged.

    Returns ``(topology, z2, alternate)`` with ``alternate`` the ``(2n, n)`` matrix whose
    columns (orthonormal) span the perturbations that alternate between the two copies,
    ``(d, -d)``.
    """
    z = np.asarray(z, float)
    n = len(z)
    is_tau = np.ones(n, bool)
    j = 0
    for kind, _ in topo.events:
        if kind == STICK_EVENT:
            is_tau[j + 2] = False
            j += 3
        else:
            j += 1
    half = np.where(is_tau, 0.5 * z, z)
    z2 = np.concatenate([half, half + np.where(is_tau, math.pi, 0.0)])
    alt = np.zeros((2 * n, n))
    w = np.where(is_tau, 0.5, 1.0)  # d tau' / d tau of each unknown
    for i in range(n):
        alt[i, i] = w[i]
        alt[n + i, i] = -w[i]
    alt /= np.linalg.norm(alt, axis=0)[None, :]
    return Topology(tuple(topo.events) * 2), z2, alt


def switch_period_doubling(parent: Engine, request, lam_lo, lam_hi):
    """Follow the period-``2k`` branch born at a located period doubling (multiplier
    ``-1``) of a period-``k`` orbit.

    The orbit ``(topo, z_c)`` is written as a period-``2k`` one (:func:`doubled`, the
    balance at the base frequency ``omega / 2k``). Its condensed event system
    ``R_2(z_2, lambda) = 0`` is singular there: the ``-1`` multiplier of the ``k T`` map
    is a ``+1`` of the ``2 k T`` map, with a null vector ``v`` that alternates between the
    two copies of the orbit (``v = A w``, ``A`` the alternating basis; ``w`` the null vector
    of ``dR_2/dz_2 A``). The first point of the period-``2k`` branch solves ``R_2 = 0`` on
    ``v . S^2 (z_2 - z_c) = h``, and from there the branch is continued like any other."""
    key, lam_c, z_c, topo, sp = request
    k2 = 2 * parent.period_multiple
    # twice the harmonics: the same content per track period, so that the doubled
    # orbit solves the period-2k balance as exactly as the period-k one (with H kept,
    # the balance at omega / 2k truncates the orbit at half the order, and its own
    # doubling point moves by the truncation error)
    H2 = 2 * parent.hbo.harmonics
    if k2 > MAX_PERIOD_MULTIPLE or H2 > MAX_HARMONICS:
        eng = _child(parent)
        eng.record(eng.problem(topo), z_c, lam_c)
        eng.special.append(sp)
        return eng, STOP_CORRECTOR, (f"the period-{k2} branch at {lam_c:.10g} is not followed: it needs "
                                     f"{H2} harmonics (at most {MAX_HARMONICS}) and a period multiple <= "
                                     f"{MAX_PERIOD_MULTIPLE}")
    eng = _child(parent, k2, H2)
    eng.branch_switched = True
    topo2, z2, alt = doubled(topo, z_c)
    _, Jz, _ = eng.problem(topo2).jacobians(z2, lam_c)
    w = np.linalg.svd(Jz @ alt)[2][-1]
    eng.symmetric = False
    return step_off(eng, topo2, z2, lam_c, alt @ w, sp, lam_lo, lam_hi, f"period-{k2} orbit", "period doubling")


def _switched_meta(eng: Engine, req, name: str, **extra) -> dict:
    return {"name": name, "switched_from": {"kind": req[0].value, "parameter": float(req[1]),
                                            "A": float(eng.lens.A(req[1])), **extra}}


def period_doubling_branch(eng: Engine, req, lo, hi, lam_to, n_pd, budget, depth):
    """The period-``2k`` branch at the located period doubling ``req`` of the branch that
    ``eng`` followed, with the branches switched onto from it in turn."""
    t_child = time.perf_counter()
    child, c_stop, c_msg = switch_period_doubling(eng, req, lo, hi)
    k2 = child.period_multiple
    grand = switched_from(child, lo, hi, lam_to, budget, depth + 1)
    return branch_of(child, c_stop, c_msg, [req[1], lam_to], t_child, grand,
                     extra_meta=_switched_meta(eng, req, f"period{k2}" if n_pd == 1 else f"period{k2}_{n_pd}"))


def switched_from(eng: Engine, lo, hi, lam_to, budget, depth) -> list:
    """The period-doubling branches of a switched branch (``budget``: a one-element list,
    the number of switched branches still allowed in the whole result)."""
    out, n_pd = [], 0
    if depth > MAX_SWITCH_DEPTH:
        return out
    for req in eng.switch_requests:
        if req[0] is not stability.Bifurcation.PERIOD_DOUBLING or budget[0] <= 0:
            continue
        budget[0] -= 1
        n_pd += 1
        out.append(period_doubling_branch(eng, req, lo, hi, lam_to, n_pd, budget, depth))
    return out


def switch_all(eng: Engine, lam_from, lam_to, direction, progress=None) -> list:
    """Every branch switched onto from the branch ``eng`` followed over
    ``[lam_from, lam_to]``: the asymmetric branch at each symmetry-breaking point (and
    the attractor beyond a subcritical one), the period-doubled branch at each period
    doubling, recursively up to :data:`MAX_SWITCH_DEPTH` and :data:`MAX_SWITCHED`."""
    lo, hi = min(lam_from, lam_to), max(lam_from, lam_to)
    name = eng.lens.name
    switched = []
    budget = [MAX_SWITCHED]
    n_pd = n_sb = 0
    for req in eng.switch_requests:
        if budget[0] <= 0:
            break
        budget[0] -= 1
        if req[0] is stability.Bifurcation.PERIOD_DOUBLING:
            n_pd += 1
            switched.append(period_doubling_branch(eng, req, lo, hi, lam_to, n_pd, budget, 1))
            continue
        n_sb += 1
        t_child = time.perf_counter()
        child, c_stop, c_msg = switch_symmetry_breaking(eng, req, lo, hi)
        switched.append(branch_of(child, c_stop, c_msg, [req[1], lam_to], t_child,
                                  switched_from(child, lo, hi, lam_to, budget, 2),
                                  extra_meta=_switched_meta(eng, req, "asym" if n_sb == 1 else f"asym{n_sb}")))
        ahead = [r for r in child.rows[1:4] if r["_floquet"] is not None]
        forward = len(child.rows) > 1 and (child.rows[1][name] - req[1]) * direction > 0
        if forward and ahead and all(r["stable"] for r in ahead):
            continue
        att = follow_attractor(eng, req, lam_from, lam_to, direction, budget, n_sb)
        if att is not None:
            switched.append(att)
    return switched


def follow_attractor(eng: Engine, req, lam_from, lam_to, direction, budget, n_sb):
    """Past a subcritical pitchfork (the asymmetric orbits born there are unstable, or
    turn back) the system settles on the attractor from rest, continued onwards from
    just beyond the point; ``None`` when that lies past the range."""
    lo, hi = min(lam_from, lam_to), max(lam_from, lam_to)
    t_child = time.perf_counter()
    lam_s = req[1] + direction * 1e-3 * abs(hi - lo)
    if (lam_s - lam_to) * direction >= 0:
        return None
    att = Engine(eng.model, eng.lens, eng.opts, lam_to - lam_from, eng.progress)
    a_stop, a_msg = trace(att, lam_s, lam_to, direction)
    return branch_of(att, a_stop, a_msg, [lam_s, lam_to], t_child, switched_from(att, lo, hi, lam_to, budget, 2),
                     extra_meta=_switched_meta(eng, req, "attractor" if n_sb == 1 else f"attractor{n_sb}",
                                               seed="time-domain steady state from rest just beyond the point"))

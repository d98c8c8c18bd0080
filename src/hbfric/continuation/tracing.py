"""Following one branch of the harmonic balance through its topologies.

:func:`trace` follows a branch from a parameter value towards a range end through
locked stretches (exact, no solve), segments of one topology (:func:`segment`: the
pseudo-arclength predictor-corrector of :mod:`~hbfric.continuation.algorithm` on an
:class:`~hbfric.continuation.problem.EventHBProblem`), located topology changes
(:mod:`~hbfric.continuation.events`) and re-seeds from the exact time-domain steady
state. Every point is recorded as a :class:`~hbfric.solution.PeriodicSolution` and
turned into a branch row once; the crossings of the unit circle between points are
located by :mod:`~hbfric.continuation.bifurcations`.

Stop reasons: :data:`STOP_END` ... :data:`STOP_BRANCH_POINT`.
"""

from __future__ import annotations

import enum
import math
import time

import numpy as np

from ..timedomain import steady_state
from ..harmonic_balance import Topology
from ..model import Oscillator
from ..solution import EventKind
from . import algorithm
from .bifurcations import check_crossings, mark_stability_jumps
from .branch import Branch, SpecialPoint, rest_row, row_of
from .events import bisect_consistency, locate_monitor, switch_event
from .lenses import ParameterLens, lock_end
from .options import ContinuationOptions
from .problem import EventHBProblem, Timers, seed_from_steady_state

REVERSAL, STICK_EVENT = EventKind.REVERSAL, EventKind.STICK

STOP_END = "end of range"
STOP_MIN_STEP = "minimum step"
STOP_CORRECTOR = "corrector failure"
STOP_UNBOUNDED = "unbounded"
STOP_TOPOLOGY = "topology change"
STOP_MAX_POINTS = "max points"
STOP_BRANCH_POINT = "branch point"


class Next(enum.Enum):
    """How a segment of one topology hands over to the next."""

    #: a located topology change: continue in the new topology from the located point
    SWITCH = "switch"
    #: a change the monitors do not continue: re-seed from the time domain beyond it
    RESEED = "reseed"


class Engine:
    """The state of one branch being followed: its rows, special points, timers and
    the bifurcations queued for branch switching."""

    def __init__(self, model: Oscillator, lens: ParameterLens, opts: ContinuationOptions, lam_span: float,
                 progress=None, period_multiple: int = 1, harmonics: int | None = None, timers: Timers | None = None):
        self.model, self.lens, self.opts = model, lens, opts
        self.hbo = opts.hb_options(period_multiple, harmonics)
        self.lam_scale = max(abs(lam_span), 1e-12)
        self.timers = timers or Timers()
        self.rows, self.special = [], []
        self.progress = progress
        #: whether the orbits of the current segment are symmetric (None: detect)
        self.symmetric = None
        #: located bifurcations to switch at: (kind, lam, z, topology, special point)
        self.switch_requests = []
        #: this engine follows a branch switched onto at a bifurcation
        self.branch_switched = False
        #: the next recorded point starts a segment seeded from the time domain
        self.seeded_next = False
        #: indices i of the rows such that a crossing between rows i-1 and i was located
        self.bif_rows = set()
        self._problems = {}

    @property
    def period_multiple(self) -> int:
        return self.hbo.period_multiple

    def problem(self, topo: Topology) -> EventHBProblem:
        """The balance of topology ``topo`` (one per topology, so its compiled
        functions are looked up once)."""
        p = self._problems.get(topo)
        if p is None:
            p = self._problems[topo] = EventHBProblem(self.model, self.lens, topo, self.hbo, self.lam_scale,
                                                       self.timers)
        return p

    # -- the path following, on the problem of one topology -----------------------
    def jac(self, prob):
        n = len(prob.scale()) - 1

        def f(y):
            r, Jz, Jl = prob.jacobians(y[:n], y[n])
            return r, np.hstack([Jz.reshape(len(r), n), Jl.reshape(-1, 1)])
        return f

    def tangent(self, prob, z, lam, t_prev=None, direction=1.0, Jy=None):
        if Jy is None:
            Jy = self.jac(prob)(np.concatenate([z, [lam]]))[1]
        return algorithm.tangent(Jy, prob.scale(), t_prev, direction)

    def corrector(self, prob, y_pred, t, tol=None):
        """The bordered corrector from ``y_pred`` (the last Newton step checked by the
        residual alone); returns ``(y, evaluations, last)``. ``tol`` defaults to the
        problem's tolerance at ``y_pred``."""
        t0 = time.perf_counter()
        n = len(y_pred) - 1
        if tol is None:
            tol = prob.tolerance(y_pred[:n], y_pred[n])
        out = algorithm.correct(self.jac(prob), y_pred, t, prob.scale(), tol, self.opts.max_corrector,
                                residual=lambda y: prob.residual(y[:n], y[n]))
        self.timers.corrector += time.perf_counter() - t0
        return out

    # -- points -------------------------------------------------------------------
    def record(self, prob, z, lam, it=0, step=0.0, residual=0.0):
        """Record the point ``(z, lambda)`` of ``prob`` as a row; returns its solution
        (``None`` for the rest state of a flat track)."""
        t0 = time.perf_counter()
        track = self.lens.track(lam)
        if track.is_flat:  # A = 0: no excitation, no motion
            fl = self.problem(Topology(())).floquet([0.0], lam)
            self.rows.append(rest_row(self.lens.base.primary.freq_hz, self.hbo.harmonics, fl, step))
            sol = None
        else:
            sol = prob.record(np.asarray(z, float), lam, it, residual, symmetric=self.symmetric)
            row = row_of(sol, step)
            row["topology"] = prob.topology.label
            self.rows.append(row)
        self.rows[-1]["_seeded"] = self.seeded_next
        self.seeded_next = False
        self.timers.record += time.perf_counter() - t0
        if self.progress:
            self.progress(len(self.rows), lam)
        return sol

    def note(self, kind, lam, detail, fl=None):
        mult = [] if fl is None else [(z.real, z.imag) for z in fl.multipliers]
        self.special.append(SpecialPoint(kind, float(lam), float(self.lens.A(lam)), detail, tuple(mult)))


def trace(eng: Engine, lam, lam_to, direction, start=None, lam_back=None):
    """Follow one branch from ``lam`` towards ``lam_to`` through locked stretches,
    topology changes and re-seeds; returns ``(stop, message)``.

    ``start = (topology, z, lambda, tangent)`` begins on a given orbit (a switched
    branch) instead of the seed at ``lam``; ``lam_back`` is the range end behind it."""
    model, lens, opts = eng.model, eng.lens, eng.opts
    stop, message = STOP_END, ""

    def beyond(lv):
        return (lv - lam_to) * direction >= 0

    segments = 0
    pending = start
    while True:
        segments += 1
        if segments > 200:
            return STOP_TOPOLOGY, "more than 200 topology segments"
        if pending is not None:
            topo, z, lam, t_init = pending
            pending = None
            stop, message, lam_next, topo_next, z_next = segment(eng, topo, z, lam, lam_to, direction, t_init,
                                                                 lam_back, symmetric=False)
        else:
            # ---- seed: locked (exact) or from the time-domain steady state -------
            if lens.holding_ratio(lam) <= 1.0:
                # locked stretch: exact, up to where the hold reaches mu_s N or the range end
                lam_lock = lock_end(lens, lam, lam_to)
                npts = max(2, int(round(opts.locked_points * abs(lam_lock - lam) / eng.lam_scale)) + 1)
                locked = eng.problem(Topology(()))
                for lv in np.linspace(lam, lam_lock, npts):
                    if len(eng.rows) and abs(lv - eng.rows[-1][lens.name]) < 1e-15 * max(1, abs(lv)):
                        continue
                    eng.record(locked, [0.0], lv)
                if beyond(lam_lock) or abs(lam_lock - lam_to) <= 1e-14 * max(1, abs(lam_to)):
                    return STOP_END, ""
                eng.note("breakaway", lam_lock, "the holding force reaches mu_s N: the suspension starts to slip")
                lam = lam_lock * (1 + 1e-9 * direction) if lam_lock != 0 else 1e-9 * direction
                continue
            ss = steady_state(model, lens.track(lam))
            if not ss.success:
                if ss.message.startswith("unbounded"):
                    return STOP_UNBOUNDED, ss.message
                return STOP_CORRECTOR, f"time-domain seed failed at {lens.name} = {lam:.6g}: {ss.message}"
            if int(getattr(ss, "period_multiple", 1)) != 1:
                return STOP_TOPOLOGY, (f"the motion from rest at {lens.name} = {lam:.6g} settles on a period-"
                                       f"{ss.period_multiple} orbit (not continued)")
            topo, z = seed_from_steady_state(ss)
            if topo.locked:
                eng.record(eng.problem(topo), z, lam)
                # locked by initial conditions although |g| > 1 cannot happen from rest
                return STOP_TOPOLOGY, f"time domain locked at {lens.name} = {lam:.6g} with |g| > 1"
            z, ok = eng.problem(topo).correct(z, lam)
            if not ok:
                return STOP_CORRECTOR, f"HB does not converge from the time-domain seed at {lens.name} = {lam:.6g}"
            eng.seeded_next = True
            stop, message, lam_next, topo_next, z_next = segment(eng, topo, z, lam, lam_to, direction,
                                                                 lam_back=lam_back)
        while stop is Next.SWITCH:
            # continue in the new topology from the located point (no re-seed needed)
            topo, z, lam = topo_next, z_next, lam_next
            stop, message, lam_next, topo_next, z_next = segment(eng, topo, z, lam, lam_to, direction,
                                                                 lam_back=lam_back,
                                                                 symmetric=False if eng.branch_switched else None)
        if stop is Next.RESEED:
            if eng.branch_switched:
                # the time domain from rest gives the attractor, not this branch's continuation
                return STOP_TOPOLOGY, (f"the switched branch changes topology at {lens.name} = {lam_next:.10g} "
                                       "in a way the continuation does not follow")
            lam = lam_next
            continue
        return stop, message


def too_big(eng, sol, lam):
    """The stop message when a point's response exceeds the unbounded limit, else ``None``."""
    if sol is None or not math.isfinite(sol.u1_amplitude):
        return None
    if sol.u1_amplitude > eng.opts.unbounded_amplitude * eng.model.lock_zone:
        return (f"|u1| = {sol.u1_amplitude:.3g} m exceeds {eng.opts.unbounded_amplitude:g} lock "
                f"zones at {eng.lens.name} = {lam:.6g}")
    return None


def unbounded_ahead(eng, lam, direction):
    """When the branch cannot go on: the exact time domain's verdict just ahead, if it
    finds no finite steady state there (resonance with too little friction)."""
    for frac in (1e-6, 1e-4, 1e-3):
        lam2 = lam + direction * frac * max(abs(lam), 1e-12)
        try:
            ss = steady_state(eng.model, eng.lens.track(lam2))
        except Exception:  # noqa: BLE001 - a failed probe is no verdict
            continue
        if not ss.success and ss.message.startswith("unbounded"):
            return f"at {eng.lens.name} = {lam2:.6g}: {ss.message}"
    return None


def segment(eng: Engine, topo, z, lam, lam_to, direction, t_init=None, lam_back=None, symmetric=None):
    """Continue in one topology. Returns ``(stop, message, lam, topo_new, z_new)``;
    ``stop`` is a :class:`Next` (a located topology change, a re-seed) or a stop reason.

    ``t_init`` orients the first tangent (else its ``lambda`` component has the sign of
    ``direction``); ``lam_back`` is a second range end behind the start (a switched
    branch may turn back); ``symmetric`` fixes whether the orbits are treated as
    symmetric (``None``: detected at the first point and kept over the segment).
    """
    opts, timers, name = eng.opts, eng.timers, eng.lens.name
    prob = eng.problem(topo)
    sc = opts.step_control()
    n = len(z)
    y = np.concatenate([z, [lam]])
    eng.symmetric = symmetric
    sol = eng.record(prob, z, lam)
    if not eng.rows[-1]["consistent"]:
        return STOP_TOPOLOGY, ("inconsistent at the start of a segment: "
                               + "; ".join(eng.rows[-1]["_violations"])), lam, None, None
    why = too_big(eng, sol, lam)
    if why:
        return STOP_UNBOUNDED, why, lam, None, None
    if symmetric is None and eng.rows[-1]["_floquet"] is not None:
        eng.symmetric = bool(eng.rows[-1]["_floquet"].symmetric)
    t = eng.tangent(prob, z, lam, t_init, direction)
    h = opts.step_init
    mon = prob.monitors(z, lam)
    # the corrector's tolerance from the current point (its rounding scale varies
    # slowly along the branch): computed once per point, not per trial step
    tol = prob.tolerance(z, lam)
    while True:
        if len(eng.rows) >= opts.max_points:
            return STOP_MAX_POINTS, f"{opts.max_points} points", y[n], None, None
        tp = time.perf_counter()
        h_cap = opts.max_parameter_step * eng.lam_scale / max(abs(t[n]), 1e-300)
        h = min(h, max(h_cap, opts.step_min))
        y_pred = y + h * t
        timers.predictor += time.perf_counter() - tp
        y_new, it, last = eng.corrector(prob, y_pred, t, tol)
        if y_new is None:
            h *= 0.5
            if h < opts.step_min:
                why = unbounded_ahead(eng, y[n], direction)
                if why:
                    return STOP_UNBOUNDED, why, y[n], None, None
                return STOP_MIN_STEP, f"corrector fails with the minimum step at {name} = {y[n]:.6g}", \
                    y[n], None, None
            continue
        lam_new = y_new[n]
        fl_prev = eng.rows[-1]["_floquet"]
        # end of range (or the range end behind a switched branch): land exactly on it
        end = None
        if (lam_new - lam_to) * direction > 0:
            end = lam_to
        elif lam_back is not None and (lam_new - lam_back) * direction < 0:
            end = lam_back
        if end is not None:
            frac = (end - y[n]) / (lam_new - y[n])
            zz, ok = prob.correct(y[:n] + frac * (y_new[:n] - y[:n]), end)
            if ok:
                mon_end = prob.monitors(zz, end)
                if np.all(np.sign(mon_end) == np.sign(mon)):
                    sol = eng.record(prob, zz, end, it, h)
                    if eng.rows[-1]["consistent"]:
                        check_crossings(eng, prob, y[:n], y[n], fl_prev, zz, end, eng.rows[-1]["_floquet"])
                        why = too_big(eng, sol, end)
                        if why:
                            return STOP_UNBOUNDED, why, end, None, None
                        return STOP_END, "", end, None, None
                    eng.rows.pop()
            # else fall through to the normal checks with the overshooting point
        if prob.slip_vanishes(y_new[:n]):
            # a slip phase has shrunk to zero (two events merge): a change the monitors do
            # not continue; located like any other violated assumption, then re-seeded
            lam_ok = eng.rows[-1][name]
            lam_x = bisect_consistency(prob, lam_ok, lam_new, y_new[:n])
            eng.note("topology change", lam_x, f"events of the {topo.label} orbit merge (a slip phase vanishes; "
                     "re-seeded from the time domain)")
            return Next.RESEED, "", lam_x + direction * 1e-6 * max(1.0, abs(lam_x)), None, None
        tp = time.perf_counter()
        # the corrector's last evaluation is at the accepted point: its Jacobian gives the tangent
        t_new = eng.tangent(prob, y_new[:n], lam_new, t, Jy=last[1])
        timers.predictor += time.perf_counter() - tp
        # the point is recorded first: its monitors reuse the record's series
        sol = eng.record(prob, y_new[:n], lam_new, it, h)
        mon_new = prob.monitors(y_new[:n], lam_new)
        # -- topology change: a monitor changes sign --------------------------
        flip = np.flatnonzero(np.sign(mon_new) != np.sign(mon))
        if flip.size:
            eng.rows.pop()  # past the change: the located point is recorded instead
            i = int(flip[0])
            lam_c, z_c = locate_monitor(prob, y, y_new, i)
            if lam_c is not None and not prob.ordered(z_c, lam_c):
                lam_c = None  # the secant overshot into negative piece lengths: retry a shorter step
            if lam_c is None:
                h *= 0.5
                if h < opts.step_min:
                    return STOP_TOPOLOGY, "topology change could not be located", y[n], None, None
                continue
            eng.record(prob, z_c, lam_c, 0, 0.0)
            check_crossings(eng, prob, y[:n], y[n], fl_prev, z_c, lam_c, eng.rows[-1]["_floquet"])
            # every event at its threshold here changes together (symmetric orbits)
            m_c = prob.monitors(z_c, lam_c)
            scale_m = max(1.0, float(np.max(np.abs(mon))))
            changing = [j for j in range(len(m_c)) if abs(m_c[j]) <= 1e-7 * scale_m or j == i]
            ev = prob.evaluator(z_c, lam_c)
            topo2, z2 = topo, np.array(z_c, float)
            what = []
            for j in sorted(changing, reverse=True):
                kind_j = topo2.events[j][0]
                x_at = None
                if kind_j == REVERSAL:
                    k0 = sum(3 if k == STICK_EVENT else 1 for k, _ in topo2.events[:j])
                    x_at = prob.x_at(z2, lam_c, z2[k0], evaluator=ev)
                topo2, z2 = switch_event(topo2, z2, j, x_at)
                what.append("stick vanishes" if kind_j == STICK_EVENT else "a reversal starts to stick")
            eng.note("topology change", lam_c, f"{topo.label} -> {topo2.label} ({', '.join(sorted(set(what)))})")
            # step just past the change in the new formulation
            lam2 = lam_c + direction * 1e-9 * max(1.0, abs(lam_c))
            z2c, ok = eng.problem(topo2).correct(z2, lam2)
            if not ok:
                last_sp = eng.special[-1]
                eng.special[-1] = SpecialPoint(last_sp.kind, last_sp.parameter, last_sp.A,
                                               last_sp.detail + "; the new topology does not converge: re-seeded "
                                               "from the time domain")
                return Next.RESEED, "", lam2, None, None
            return Next.SWITCH, "", lam2, topo2, z2c
        # -- fold: the tangent's lambda component changes sign ------------------
        fold_here = t_new[n] * t[n] < 0
        if fold_here:
            lam_f, z_f = locate_fold(eng, prob, y, t, h)
            fl_f = prob.floquet(z_f, lam_f, symmetric=eng.symmetric) if z_f is not None else None
            what = "multiplier +1"
            if fl_f is not None:
                lam1 = fl_f.multipliers[int(np.argmin(np.abs(fl_f.multipliers - 1.0)))]
                if abs(lam1 - 1.0) > 1e-3:
                    # a turning point where the topology ends (a non-smooth fold): no
                    # multiplier passes through +1, they jump with the topology
                    what = f"no multiplier at +1: nearest {lam1.real:.4g}; a non-smooth fold at a topology change"
            eng.note("fold", lam_f, f"turning point of the {topo.label} branch ({what})", fl_f)
            eng.bif_rows.add(len(eng.rows) - 1)
        # -- accept ------------------------------------------------------------------
        y_old = y
        y, t, mon = y_new, t_new, mon_new
        tol = prob.tolerance(y[:n], y[n])
        if not sol.consistent:
            eng.rows.pop()
            lam_bad = y[n]
            # locate the first inconsistent parameter by bisection, then re-seed past it
            lam_ok = eng.rows[-1][name]
            lam_x = bisect_consistency(prob, lam_ok, lam_bad, y[:n])
            eng.note("topology change", lam_x, "; ".join(sol.violations) + " (re-seeded from the time domain)")
            return Next.RESEED, "", lam_x + direction * 1e-6 * max(1.0, abs(lam_x)), None, None
        rejoin = check_crossings(eng, prob, y_old[:n], y_old[n], fl_prev, y[:n], y[n], eng.rows[-1]["_floquet"],
                                 turning=fold_here)
        if rejoin is not None:
            return STOP_BRANCH_POINT, rejoin, y[n], None, None
        why = too_big(eng, sol, y[n])
        if why:
            return STOP_UNBOUNDED, why, y[n], None, None
        h = sc.after(h, it)


def locate_fold(eng, prob, y, t, h):
    """The turning point between ``y`` and a step ``h`` ahead
    (:func:`~hbfric.continuation.algorithm.locate_fold`); returns ``(lambda, z)``
    (``z`` None when no corrector converged)."""
    n = len(y) - 1
    yf = algorithm.locate_fold(lambda yp, tt: eng.corrector(prob, yp, tt)[0],
                               lambda yy, tp: eng.tangent(prob, yy[:n], yy[n], tp), y, t, h)
    if yf is None:
        return float(y[n]), None
    return float(yf[n]), yf[:n]


def branch_of(eng: Engine, stop, message, lam_range, t_start, switched=(), extra_meta=None) -> Branch:
    """The :class:`Branch` of what ``eng`` followed (rows to columns, the sidecar's meta)."""
    from .branch import COLUMNS, named_columns

    lens, opts, model = eng.lens, eng.opts, eng.model
    mark_stability_jumps(eng)
    cols = {k: np.array([r[k] for r in eng.rows], dtype=object if k == "topology" else None) for k in COLUMNS}
    cols.update(named_columns(eng.rows))
    cols["stable"] = np.array([bool(r["stable"]) for r in eng.rows], dtype=bool)
    opt_meta = opts.flat()
    if eng.hbo.harmonics != opts.hb.harmonics:
        opt_meta["harmonics"] = eng.hbo.harmonics
    timing = {"total": time.perf_counter() - t_start}
    timing.update(eng.timers.as_dict())
    meta = {
        "model": model.as_dict(),
        "base_track": lens.base.as_list(),
        "options": opt_meta,
        "range": list(lam_range),
        "timing_s": timing,
        "stability_evaluations": eng.timers.stability_evals,
        # the orbits' period in track periods: event instants and harmonics are in
        # multiples of omega / period_multiple
        "period_multiple": int(eng.period_multiple),
    }
    meta.update(extra_meta or {})
    if stop == STOP_END:
        eng.note("end", eng.rows[-1][lens.name] if eng.rows else lam_range[1], "end of range")
    H = eng.hbo.harmonics
    return Branch(
        parameter=lens.name,
        columns=cols,
        event_tau=tuple(r["_events"] for r in eng.rows),
        event_kind=tuple(r["_kinds"] for r in eng.rows),
        u_harmonics=np.array([r["_uh"] for r in eng.rows]) if eng.rows else np.zeros((0, H + 1)),
        special=tuple(eng.special),
        stop_reason=stop,
        message=message or stop,
        meta=meta,
        floquet_multipliers=np.array([r["_mult"] for r in eng.rows], dtype=complex).reshape(len(eng.rows), 2),
        switched=tuple(switched),
    )

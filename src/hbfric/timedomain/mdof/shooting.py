"""Periodic steady state of an N-DOF structure with friction contacts, by shooting on
the exact event-driven time domain with the exact monodromy.

This module owns the time-domain periodic steady state of a
:class:`~hbfric.structure.Structure` under a periodic track (:func:`steady_state_structure`,
:func:`find_structure_attractors`): the reference the N-DOF harmonic balances are
judged against. It generalises :mod:`hbfric.timedomain.shooting` (the 1-DOF seed) with
the same attractor / subharmonic / coexistence semantics and statuses.

Method. The Poincare section is *stroboscopic*: the state ``z = (x, x')`` at a fixed
time ``t_s``, chosen inside the phase of the run-in's last period that is farthest from
every event among those with the fewest stuck contacts (the section is then a smooth
point of the flow, and in general every contact slips there). The period-``k`` map
``P_k(z) = z(t_s + k T)`` integrates exactly
(:func:`hbfric.timedomain.mdof.switching.simulate_structure`); its Jacobian is the exact
monodromy (:mod:`.monodromy`: the phases' transition matrices and the saltations of
every event). A periodic orbit is a fixed point, found by Newton's method::

    (Phi - I) B dy = -(P_k(z) - z),   z <- z + B dy

in the tangent space ``B`` of the stick manifold at ``t_s`` (``w_j^T dx' = 0`` for the
contacts stuck there; for a least-squares step where a stuck value is neutral). For a
single-harmonic track the system is equivariant under ``(z, t) -> (-z, t + T/2)``
(every load and input is odd in ``eta``); the half-period map ``z -> -P_{1/2}(z)``
(Jacobian ``-Phi_half``) is tried first, and every orbit is verified on its whole
period. Convergence: the scaled residual ``max(|dx| / U, |dx'| / (U omega)) <= tol``
(:data:`RESIDUAL_NORM`; ``U`` the largest ``|x_i|`` or ``|g_j|`` of the run-in's last
period: the tolerance is relative to the response). Distances of a run from an orbit
(whether it settles there) are scaled by the largest lock zone
``mu_s_j N_j (W^T K^-1 W)_jj`` instead, as in the 1-DOF.

What is returned is what the motion *settles on* from the initial state (default:
rest at ``t = 0``), as in the 1-DOF: run-ins doubling in length up to
``max_run_in_periods``; after each, Newton on the period-``T`` map and the period-``k T``
maps of every ``k <= max_period_multiple`` the run's stroboscopic samples repeat with;
an orbit is accepted when it is asymptotically stable (every Floquet multiplier inside
the unit circle) and the run-in is seen to settle on it; an unstable orbit is noted and
the run-in goes on. Statuses: ``CONVERGED``, ``NO_ATTRACTOR`` ("no periodic attractor
within N periods"), ``UNBOUNDED`` ("unbounded response"), ``NOT_CONVERGED``, ``FAILED``
(the switching itself failed). The locked state (every contact stuck over a whole
period) is the periodic response of the stuck structure, neutrally stable (the stuck
values ``g_j*`` are a continuum).

Response. Every signal is piecewise smooth between the events; its harmonics, rms and
peak come from :mod:`hbfric.metrics` (composite 20-point Gauss-Legendre on each phase,
sub-intervals that turn the fastest content, the largest of the structure's natural
frequencies and ``H`` times the base frequency, by at most ``3 pi``: exact to rounding
on the closed-form phases; ``benchmarks/mdof_shooting.py`` measures it against a rule
twice as fine).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ... import metrics
from ...errors import SolverError, ValidationError
from ...model import Track
from ...solution import (ContactResponse, DofResponse, Event, EventKind, Method, PeriodicSolution, Status,
                         StructureResponse, Topology, WheelResponse)
from ...stability import STABILITY_MARGIN, Floquet
from ...structure import Forcing, Structure
from ...validation import check_fields
from .monodromy import MonodromyBuilder
from .phases import forcing_of

__all__ = ["StructureSteadyOptions", "StructureShootingDetail", "steady_state_structure",
           "find_structure_attractors", "same_structure_orbit", "RESIDUAL_NORM"]

#: the residual norm of the stroboscopic map (the convergence test)
RESIDUAL_NORM = ("max(|x' - x| / U, |v' - v| / (U omega)) (scaled stroboscopic-map residual, U the largest "
                 "|x_i| or |g_j| of the run-in's last period)")


@dataclass(frozen=True)
class StructureSteadyOptions:
    """Options of :func:`steady_state_structure` (the 1-DOF :class:`SteadyOptions`' meanings).

    Parameters
    ----------
    n_harmonics : int
        Harmonics ``H`` reported for every signal.
    tol : float
        Convergence tolerance on the scaled residual of the period map (:data:`RESIDUAL_NORM`).
    max_newton : int
        Newton iterations per attempt.
    run_in_periods : int
        Periods simulated from the initial state before Newton starts first (each
        further run-in twice as long as the previous one).
    max_run_in_periods : int
        The budget (periods) within which a periodic attractor must appear.
    symmetric : bool or None
        Try the half-period symmetric map first; ``None``: when the track is one harmonic.
    attractor : bool
        Return what the motion settles on (default); ``False``: the first periodic orbit
        Newton finds from the run-in, stable or not.
    max_period_multiple : int
        Largest ``k`` of a period-``k T`` subharmonic looked for (1..64).
    reach_tol : float
        A stable orbit counts as reached when the run-in's end is within this scaled
        distance of it (and its distance has at least halved over the run).
    solver : object or None
        Options of :func:`~hbfric.timedomain.mdof.switching.simulate_structure` (its
        default when ``None``).
    """

    n_harmonics: int = 25
    tol: float = 1e-11
    max_newton: int = 25
    run_in_periods: int = 2
    max_run_in_periods: int = 1024
    symmetric: bool | None = None
    attractor: bool = True
    max_period_multiple: int = 8
    reach_tol: float = 0.05
    solver: object = None

    def __post_init__(self):
        check_fields(self, harmonics=("n_harmonics",), ints=("max_newton", "run_in_periods", "max_run_in_periods"),
                     positive=("tol",), bools=("attractor",))
        if self.symmetric is not None and not isinstance(self.symmetric, bool):
            raise ValidationError("symmetric", self.symmetric, "must be true, false or None")
        if isinstance(self.max_period_multiple, bool) or int(self.max_period_multiple) != self.max_period_multiple \
                or not 1 <= self.max_period_multiple <= 64:
            raise ValidationError("max_period_multiple", self.max_period_multiple, "must be an integer in 1..64")
        object.__setattr__(self, "max_period_multiple", int(self.max_period_multiple))
        if not (0 < self.reach_tol < 1):
            raise ValidationError("reach_tol", self.reach_tol, "must lie in (0, 1)")


# ----------------------------------------------------------------------------------
# the trajectory, as this module reads it
# ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Seg:
    """One phase of a trajectory: ``mode`` (tuple of int), ``[t0, t1]`` (s) and the state
    at its start."""

    mode: tuple
    t0: float
    t1: float
    x0: np.ndarray
    v0: np.ndarray


class _Run:
    """A simulated motion over ``[t0, t_end]``: its segments, events and dense evaluation."""

    def __init__(self, traj, t0: float, t_end: float):
        self.traj = traj
        self.t0, self.t_end = float(t0), float(t_end)
        self.segs = [_Seg(tuple(int(p) for p in s.mode), float(s.t0), float(s.t1),
                          np.asarray(s.x0, float), np.asarray(s.v0, float)) for s in traj.segments]
        ev = list(traj.events)
        self.ev_t = np.array([float(e.t) for e in ev])
        self.ev_contact = np.array([int(e.contact) for e in ev], dtype=int)
        self.ev_kind = [EventKind(e.kind) for e in ev]
        self.seg_t0 = np.array([s.t0 for s in self.segs])
        self.seg_t1 = np.array([s.t1 for s in self.segs])

    def evaluate(self, t) -> dict:
        """``x, v, a`` (n, N), ``g, gdot, f`` (m, N), ``mode`` (m, N) at times ``t`` (N,)."""
        t = np.clip(np.atleast_1d(np.asarray(t, float)), self.t0, self.t_end)
        e = self.traj.evaluate(t)
        out = {}
        for key in ("x", "v", "a", "g", "gdot", "f", "mode"):
            arr = np.asarray(e[key])
            out[key] = arr.reshape(t.size, -1).T if arr.shape[0] == t.size else arr.reshape(-1, t.size)
        return out

    def state(self, t: float):
        e = self.evaluate([t])
        return e["x"][:, 0], e["v"][:, 0], tuple(int(p) for p in e["mode"][:, 0])

    @property
    def final(self):
        """``(x, v, mode)`` at ``t_end``."""
        tr = self.traj
        return np.asarray(tr.final_x, float), np.asarray(tr.final_v, float), tuple(int(p) for p in tr.final_mode)


# ----------------------------------------------------------------------------------
# the problem
# ----------------------------------------------------------------------------------
@dataclass
class _Problem:
    structure: Structure
    track: Track
    forcing: Forcing
    T: float
    opts: StructureSteadyOptions
    U: float
    builder: MonodromyBuilder
    evaluations: int = 0

    @property
    def omega(self) -> float:
        return 2.0 * math.pi / self.T

    def simulate(self, t0: float, duration: float, x0, v0, mode0=None) -> _Run:
        from .switching import simulate_structure

        traj = simulate_structure(self.structure, self.track, t0 + duration, t0=t0, x0=np.asarray(x0, float),
                                  v0=np.asarray(v0, float), mode0=mode0, options=self.opts.solver)
        return _Run(traj, t0, t0 + duration)

    def scaled(self, dx, dv, U: float | None = None) -> float:
        """``max(|dx| / U, |dv| / (U omega))`` (``U`` default the lock zone)."""
        U = self.U if U is None else U
        return float(max(np.max(np.abs(dx)) / U, np.max(np.abs(dv)) / (U * self.omega)))


def _period_of(track: Track) -> float:
    if not isinstance(track, Track):
        raise ValidationError("track", track, "must be a hbfric.Track")
    if track.is_flat:
        raise ValidationError("track", "flat", "a periodic steady state needs a track irregularity (--freq, --amp)")
    f1 = track.primary.freq_hz
    for c in track.components[1:]:
        ratio = c.freq_hz / f1
        if abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise ValidationError("freq_hz", c.freq_hz, f"must be an integer multiple of the primary frequency "
                                  f"{f1!r} Hz for a periodic steady state")
    return 1.0 / f1


def _lock_zone(structure: Structure) -> float:
    """The largest ``mu_s_j N_j (W^T K^-1 W)_jj`` (m): contact ``j``'s static deflection
    under its static friction, the length scale of the residual."""
    W = np.asarray(structure.W)
    G0 = W.T @ np.linalg.solve(np.asarray(structure.stiffness), W)
    return float(np.max(structure.static_friction * np.diag(G0)))


# ----------------------------------------------------------------------------------
# the section and the map
# ----------------------------------------------------------------------------------
def _section_time(run: _Run, t_lo: float, t_hi: float) -> float:
    """A section time in ``[t_lo, t_hi]``: the midpoint of the longest phase piece among
    those with the fewest stuck contacts."""
    best = None
    for s in run.segs:
        a, b = max(s.t0, t_lo), min(s.t1, t_hi)
        if b <= a:
            continue
        key = (sum(1 for p in s.mode if p == 0), -(b - a))
        if best is None or key < best[0]:
            best = (key, 0.5 * (a + b))
    return 0.5 * (t_lo + t_hi) if best is None else float(best[1])


def _tangent_basis(structure: Structure, mode) -> np.ndarray:
    """Orthonormal basis (2n x r) of the state perturbations that keep the contacts
    stuck in ``mode`` at zero relative velocity (``w_j^T dx' = 0``)."""
    n = structure.n_dofs
    stuck = [j for j, p in enumerate(mode) if p == 0]
    if not stuck:
        return np.eye(2 * n)
    Ws = np.asarray(structure.W)[:, stuck]
    Q, _ = np.linalg.qr(Ws, mode="complete")
    Tv = Q[:, len(stuck):]
    B = np.zeros((2 * n, n + Tv.shape[1]))
    B[:n, :n] = np.eye(n)
    B[n:, n:] = Tv
    return B


class _Map:
    """The stroboscopic map over ``span`` periods from the section time ``ts``, with
    sign ``sym`` (``-1``: the half-period map of a symmetric orbit)."""

    def __init__(self, prob: _Problem, ts: float, mode0, span: float, sym: float, U: float):
        self.prob, self.ts, self.mode0 = prob, float(ts), tuple(mode0)
        self.U = U
        self.span, self.sym = span, sym
        self.t1 = self.ts + span * prob.T
        self.B = _tangent_basis(prob.structure, mode0)

    def __call__(self, x, v, jacobian: bool = False):
        """``(R, Phi, run)``: the residual ``sym z(ts + span T) - z`` (unscaled), the
        Jacobian ``sym Phi`` of the map and the run (``Phi`` None without ``jacobian``)."""
        prob = self.prob
        prob.evaluations += 1
        run = prob.simulate(self.ts, self.span * prob.T, x, v, self.mode0)
        xe, ve, _ = run.final
        R = np.concatenate([self.sym * xe - x, self.sym * ve - v])
        if not jacobian:
            return R, None, run
        Phi = self.sym * prob.builder.product(run.segs, self.ts, self.t1)
        return R, Phi, run


@dataclass(frozen=True)
class _Orbit:
    """A periodic orbit: the section ``(ts, x, v, mode)``, its period multiple, its run
    over one orbit period and its Floquet analysis."""

    ts: float
    x: np.ndarray
    v: np.ndarray
    mode: tuple
    k: int
    residual: float
    iterations: int
    symmetric: bool
    run: _Run
    floquet: Floquet
    locked: bool = False


def _newton(fmap: _Map, x, v, tol: float, max_iter: int):
    """Damped Newton on the scaled map; returns ``(x, v, residual, iterations, converged)``."""
    prob = fmap.prob
    n = prob.structure.n_dofs
    R, Phi, _ = fmap(x, v, jacobian=True)
    res = prob.scaled(R[:n], R[n:], fmap.U)
    for it in range(1, max_iter + 1):
        if res <= tol:
            return x, v, res, it - 1, True
        if not np.all(np.isfinite(Phi)):
            Phi = _fd_jacobian(fmap, x, v, R)
            if Phi is None:
                return x, v, res, it, False
        J = (Phi - np.eye(2 * n)) @ fmap.B
        try:
            dy = np.linalg.lstsq(J, -R, rcond=1e-13)[0]
        except np.linalg.LinAlgError:
            return x, v, res, it, False
        dz = fmap.B @ dy
        lam, accepted = 1.0, False
        for _ in range(12):
            xn, vn = x + lam * dz[:n], v + lam * dz[n:]
            Rn, Phin, _ = fmap(xn, vn, jacobian=True)
            resn = prob.scaled(Rn[:n], Rn[n:], fmap.U)
            if resn < res:
                accepted = True
                break
            lam *= 0.5
        if not accepted:
            return x, v, res, it, False
        x, v, R, Phi, res = xn, vn, Rn, Phin, resn
    return x, v, res, max_iter, res <= tol


def _fd_jacobian(fmap: _Map, x, v, R):
    """Forward differences of the map (where the exact monodromy is not finite: a
    grazing event), in the tangent directions only (the others are left 0)."""
    prob = fmap.prob
    n = prob.structure.n_dofs
    Phi = np.zeros((2 * n, 2 * n))
    scale = np.r_[np.full(n, fmap.U), np.full(n, fmap.U * prob.omega)]
    for c in range(fmap.B.shape[1]):
        d = fmap.B[:, c] * 1e-8 * scale
        Rp, _, _ = fmap(x + d[:n], v + d[n:])
        # R = sym P(z) - z, so d(sym P)/dz d = (Rp - R) + d
        col = (Rp - R + d) / (1e-8)
        Phi += np.outer(col, fmap.B[:, c] / scale)
    return Phi


def _eigs_by_modulus(J) -> np.ndarray:
    """Eigenvalues of ``J`` by decreasing modulus (the order of :attr:`Floquet.multipliers`)."""
    ev = np.linalg.eigvals(np.asarray(J, dtype=float)).astype(complex)
    return ev[np.argsort(-np.abs(ev), kind="stable")]


def _on_manifold(structure: Structure, mode) -> np.ndarray:
    """The projector (2n x 2n) of a state perturbation onto the stick manifold of
    ``mode``: ``dx' -> T T^T dx'`` (``T`` an orthonormal basis of ``w_j^T dx' = 0`` over
    the stuck contacts). A stuck contact's relative velocity is not a state of the
    motion (it is zero by the constraint), so the monodromy of an orbit whose section lies
    in a stick is taken on the manifold: its collapsed directions get multiplier 0, as in
    the 1-DOF analysis."""
    B = _tangent_basis(structure, mode)
    return B @ B.T


def _floquet(prob: _Problem, run: _Run, ts: float, P: float, *, locked: bool, half=None) -> Floquet:
    """The Floquet analysis of the orbit traced by ``run`` over ``[ts, ts + P]``."""
    Mx = prob.builder.product(run.segs, ts, ts + P) @ _on_manifold(prob.structure, _mode_at(run, ts))
    ev = _eigs_by_modulus(Mx) if np.all(np.isfinite(Mx)) else np.full(Mx.shape[0], np.nan + 0j)
    mx = float(np.max(np.abs(ev))) if np.all(np.isfinite(ev)) else math.inf
    if locked:
        # each stuck value g_j* is neutral (multiplier 1, and 0 for its collapsed
        # velocity); the rest is the stuck structure's own decay
        n_stuck = prob.structure.n_contacts
        rest = ev[np.argsort(np.abs(ev - 1.0), kind="stable")[n_stuck:]]
        rest = rest[np.abs(rest) > 0] if rest.size else rest
        stable = bool(np.all(np.abs(rest) < 1.0 - STABILITY_MARGIN))
        return Floquet(ev, Mx, P, mx, stable, True, None)
    return Floquet(ev, Mx, P, mx, bool(mx < 1.0 - STABILITY_MARGIN), False, half)


def _solve_orbit(prob: _Problem, ts: float, x0, v0, mode0, k: int, sym: bool, U: float):
    """Newton on the period-``k`` (``sym``: half-period symmetric) map from the section
    ``(ts, x0, v0, mode0)`` with the residual scale ``U`` (m); the orbit verified over its
    whole period. ``(orbit, why)``."""
    opts, T = prob.opts, prob.T
    span, sgn = (0.5, -1.0) if sym else (float(k), 1.0)
    fmap = _Map(prob, ts, mode0, span, sgn, U)
    x, v, res, it, ok = _newton(fmap, np.asarray(x0, float), np.asarray(v0, float), opts.tol, opts.max_newton)
    if not ok:
        what = "half-period symmetric" if sym else f"period-{k}"
        return None, f"Newton on the {what} map did not converge: residual {res:.3g} after {it} iterations"
    P = k * T
    run = prob.simulate(ts, P, x, v, mode0)
    xe, ve, _ = run.final
    fres = prob.scaled(xe - x, ve - v, U)
    if not fres <= max(opts.tol, 10 * res) * 10:
        return None, f"the symmetric orbit does not close on the full period (residual {fres:.3g})"
    if k > 1 and _minimal_multiple(prob, run, ts, x, v, k, U) < k:
        return None, ""
    half = None
    if sym:
        half = -prob.builder.product(run.segs, ts, ts + 0.5 * T) @ _on_manifold(prob.structure, tuple(mode0))
    fl = _floquet(prob, run, ts, P, locked=False, half=half)
    return _Orbit(ts, x, v, tuple(mode0), k, max(fres, res), it, bool(sym), run, fl), ""


def _minimal_multiple(prob: _Problem, run: _Run, ts, x, v, k, U) -> int:
    """Smallest ``j <= k`` after which the orbit through the section repeats."""
    for j in range(1, k):
        if k % j:
            continue
        xj, vj, _ = run.state(ts + j * prob.T)
        if prob.scaled(xj - x, vj - v, U) < 1e-7:
            return j
    return k


# ----------------------------------------------------------------------------------
# run-in diagnostics
# ----------------------------------------------------------------------------------
def _stroboscopic(prob: _Problem, run: _Run) -> np.ndarray:
    """Scaled states at ``t0 + j T`` (the last up to 65 periods), one row each."""
    T = prob.T
    n = int(math.floor((run.t_end - run.t0) / T * (1 + 1e-12)))
    j = np.arange(max(0, n - 64), n + 1)
    e = run.evaluate(np.minimum(run.t0 + j * T, run.t_end))
    return np.hstack([e["x"].T / prob.U, e["v"].T / (prob.U * prob.omega)])


def _recurrences(prob: _Problem, run: _Run, kmax: int, tol: float = 0.1) -> list:
    """The ``k <= kmax`` with which the run's last stroboscopic samples repeat to ``tol``
    (relative to their size), as in the 1-DOF."""
    xs = _stroboscopic(prob, run)
    if len(xs) < 3:
        return []
    xs = xs / max(1.0, float(np.max(np.abs(xs))))
    found, dk = [], {}
    for k in range(1, kmax + 1):
        if len(xs) < 2 * k + 1:
            break
        d = float(np.max(np.abs(xs[-k:] - xs[-2 * k:-k])))
        dk[k] = d
        if d < tol and all(d < 0.5 * dk[j] for j in found if k % j == 0):
            found.append(k)
    return found


def _period_peaks(prob: _Problem, run: _Run) -> list:
    """Scaled peak ``|x|`` over the phase starts (events) of each whole period of the run."""
    T = prob.T
    n = int(round((run.t_end - run.t0) / T))
    out = []
    for i in range(n):
        lo, hi = run.t0 + i * T, run.t0 + (i + 1) * T
        vals = [float(np.max(np.abs(s.x0))) for s in run.segs if lo <= s.t0 < hi]
        out.append(max(vals) / prob.U if vals else 0.0)
    return out


def _growth(peaks, T: float):
    """A message when the amplitude grows with no sign of levelling off (the 1-DOF rule:
    over at least 16 periods the peak of each of the last two thirds of the periods
    increases monotonically and the last is more than twice the one a third in)."""
    n = len(peaks)
    if n < 16:
        return None
    tail = np.array(peaks[n // 3:])
    if tail.size >= 4 and np.all(np.diff(tail) > 0) and tail[-1] > 2.0 * tail[0] > 0:
        return (f"unbounded response: the peak |x| grows from {tail[0]:.3g} to {tail[-1]:.3g} lock zones over "
                f"{tail.size - 1} periods with no sign of a steady state (at resonance, too little friction to "
                f"bound the motion)")
    return None


def _distances(prob: _Problem, run: _Run, orb: _Orbit, n: int) -> np.ndarray:
    """Scaled distances of the run at ``t_end - j k T`` (``j = 0..n``) from the orbit."""
    P = orb.k * prob.T
    times = run.t_end - P * np.arange(n + 1)
    times = np.maximum(times[times >= run.t0 - 1e-12 * P], run.t0)
    t_rel = orb.ts + ((times - orb.ts) % P)
    eo = orb.run.evaluate(np.minimum(t_rel, orb.run.t_end))
    er = run.evaluate(times)
    return np.maximum(np.max(np.abs(er["x"] - eo["x"]), axis=0) / prob.U,
                      np.max(np.abs(er["v"] - eo["v"]), axis=0) / (prob.U * prob.omega))


def _reached(prob: _Problem, run: _Run, orb: _Orbit, d=None) -> bool:
    """Whether the run settles on the stable orbit (the 1-DOF rule,
    :func:`hbfric.timedomain.shooting._reached`)."""
    J = max(1, int((run.t_end - run.t0) / (orb.k * prob.T) + 1e-9))
    d = _distances(prob, run, orb, J) if d is None else d
    tol = prob.opts.reach_tol
    if d[0] <= 1e-9 or (d[0] <= tol and d[0] <= 0.5 * d[-1]):
        return True
    lam = float(orb.floquet.max_abs)
    if J < 4 or not (0.0 < lam < 1.0) or not d[0] <= 10 * tol or not d[-1] > 0:
        return False
    rate = (d[0] / d[-1]) ** (1.0 / J)
    return bool(rate <= lam**0.8 and np.max(d[: J // 2 + 1]) < d[-1])


def _same_section(prob: _Problem, a: _Orbit, b: _Orbit) -> bool:
    if a.k != b.k:
        return False
    P = a.k * prob.T
    t_rel = b.ts + ((a.ts - b.ts) % P)
    xb, vb, _ = b.run.state(min(t_rel, b.run.t_end))
    return prob.scaled(xb - a.x, vb - a.v) < 1e-7


# ----------------------------------------------------------------------------------
# the search
# ----------------------------------------------------------------------------------
def steady_state_structure(structure: Structure, track: Track, options: StructureSteadyOptions | None = None, *,
                           x0=None, v0=None, t0: float = 0.0) -> PeriodicSolution:
    """The periodic steady state an N-DOF structure settles on under a periodic track.

    Parameters
    ----------
    structure : Structure
    track : Track
        A primary harmonic plus optional components at integer multiples of it.
    options : StructureSteadyOptions, optional
    x0, v0 : sequence of float, optional
        Initial state (m, m/s per DOF); default rest.
    t0 : float
        Initial time (s).

    Returns
    -------
    PeriodicSolution
        Method ``SHOOTING``, ``response`` a :class:`~hbfric.solution.StructureResponse`
        (every DOF, contact, wheel), the 1-DOF fields for the primary members, the
        Floquet analysis from the exact monodromy (state ``(x, x')``), ``detail`` a
        :class:`StructureShootingDetail`. On failure the status says why
        (module docstring) and the metrics are those of the last simulated period.
    """
    opts = StructureSteadyOptions() if options is None else options
    if not isinstance(structure, Structure):
        raise ValidationError("structure", structure, "must be a hbfric.structure.Structure")
    if not isinstance(opts, StructureSteadyOptions):
        raise ValidationError("options", opts, "must be a StructureSteadyOptions")
    T = _period_of(track)
    n = structure.n_dofs
    xs = _initial("x0", x0, n)
    vs = _initial("v0", v0, n)
    if isinstance(t0, bool) or not isinstance(t0, (int, float)) or not math.isfinite(t0):
        raise ValidationError("t0", t0, "must be a finite number")
    forcing = forcing_of(structure, track)
    prob = _Problem(structure, track, forcing, T, opts, _lock_zone(structure), MonodromyBuilder(structure, forcing))
    try:
        return _search(prob, xs, vs, float(t0))
    except SolverError as exc:
        reached = getattr(exc, "reached", None) or {}
        t_fail = reached.get("t", t0)
        try:
            run = prob.simulate(float(t0), T, xs, vs)
        except SolverError:
            raise exc from None
        return _solution(prob, run, float(t0), 1, status=Status.FAILED, residual=math.inf,
                         message=f"the time-domain solver failed at t = {float(t_fail):.6g} s: {exc}")


def _initial(name, value, n) -> np.ndarray:
    if value is None:
        return np.zeros(n)
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ValidationError(name, value, f"must be {n} real numbers (one per DOF)") from None
    if arr.size != n or not np.all(np.isfinite(arr)):
        raise ValidationError(name, value, f"must be {n} finite numbers (one per DOF)")
    return arr


def _search(prob: _Problem, x0, v0, t0: float) -> PeriodicSolution:
    opts, T = prob.opts, prob.T
    use_sym = (len(prob.track.components) == 1) if opts.symmetric is None else bool(opts.symmetric)
    unstable: list[_Orbit] = []
    candidates: list[_Orbit] = []
    t_cur, x_cur, v_cur, mode_cur = t0, x0, v0, None
    n_run, total = opts.run_in_periods, 0
    peaks: list[float] = []
    last_failure = ""
    run = None
    while total < opts.max_run_in_periods:
        n_run = min(n_run, opts.max_run_in_periods - total)
        run = prob.simulate(t_cur, n_run * T, x_cur, v_cur, mode_cur)
        total += n_run
        prob.evaluations += n_run
        if not np.any(run.ev_t > run.t_end - T) and all(p == 0 for p in run.segs[-1].mode):
            locked = _locked(prob, run, total)
            if locked is not None:
                return locked
        peaks += _period_peaks(prob, run)
        growth = _growth(peaks, T)
        if growth is not None:
            return _failure(prob, run, growth, total)
        approaching = False
        for orb in candidates:
            d = _distances(prob, run, orb, max(1, int((run.t_end - run.t0) / (orb.k * T) + 1e-9)))
            if _reached(prob, run, orb, d):
                return _result(prob, orb, _converged_message(orb, total), total)
            approaching = approaching or bool(d[0] < 0.75 * d[-1])
        if run.ev_t.size and not approaching:
            ts = _section_time(run, run.t_end - T, run.t_end)
            xs, vs, ms = run.state(ts)
            ms = _mode_at(run, ts)
            U = _response_scale(prob, run, run.t_end - T, run.t_end)
            ks = _recurrences(prob, run, opts.max_period_multiple)
            if total == n_run:
                ks = [1] + [k for k in ks if k != 1]
            tries = ([(1, True)] if use_sym and 1 in ks else []) + [(k, False) for k in ks]
            stable_k = set()
            for k, sym in tries:
                if k in stable_k:
                    continue  # the symmetric map found a stable period-T orbit, a fixed point of this map too
                orb, why = _solve_orbit(prob, ts, xs, vs, ms, k, sym, U)
                if orb is None:
                    last_failure = why or last_failure
                    continue
                if not opts.attractor:
                    return _result(prob, orb, _converged_message(orb, total), total)
                if not orb.floquet.stable:
                    unstable.append(orb)
                    if sym:
                        use_sym = False
                    continue
                if _reached(prob, run, orb):
                    return _result(prob, orb, _converged_message(orb, total), total)
                stable_k.add(k)
                if not any(_same_section(prob, orb, c) for c in candidates):
                    candidates.append(orb)
        t_cur = run.t_end
        x_cur, v_cur, mode_cur = run.final
        n_run *= 2
    message = f"no periodic attractor within {total} periods"
    if last_failure and not unstable:
        message += f" (not converged: {last_failure})"
    if unstable:
        u = unstable[-1]
        message += (f" (an unstable period-{u.k} orbit exists: max |Floquet multiplier| "
                    f"{u.floquet.max_abs:.4g})")
    return _failure(prob, run, message, total)


def _response_scale(prob: _Problem, run: _Run, t_lo: float, t_hi: float) -> float:
    """The residual scale of an orbit (m): the largest ``|x_i|`` and ``|g_j|`` at the
    phase starts and the stroboscopic samples of ``[t_lo, t_hi]`` (at least ``1e-9``
    lock zones), so the tolerance is relative to the response itself."""
    vals = [float(np.max(np.abs(s.x0))) for s in run.segs if t_lo <= s.t0 <= t_hi]
    e = run.evaluate(np.linspace(t_lo, t_hi, 9))
    vals += [float(np.max(np.abs(e["x"]))), float(np.max(np.abs(e["g"])))]
    return max(max(vals), 1e-9 * prob.U)


def _mode_at(run: _Run, t: float) -> tuple:
    i = int(np.searchsorted(run.seg_t1, t, side="left"))
    i = min(max(i, 0), len(run.segs) - 1)
    return run.segs[i].mode


def _locked(prob: _Problem, run: _Run, total: int):
    """The locked steady state: every contact stuck over the run's last period; the
    stuck structure's periodic response there (Newton on its linear map when its free
    part has not yet settled)."""
    T = prob.T
    ts = run.t_end - T
    x, v, _ = run.state(ts)
    mode = tuple(0 for _ in prob.structure.contacts)
    fmap = _Map(prob, ts, mode, 1.0, 1.0, _response_scale(prob, run, run.t_end - T, run.t_end))
    x, v, res, it, ok = _newton(fmap, x, v, prob.opts.tol, prob.opts.max_newton)
    if not ok:
        return None
    orb_run = prob.simulate(ts, T, x, v, mode)
    if orb_run.ev_t.size:
        return None  # the periodic response of the stuck structure breaks away: not locked
    fl = _floquet(prob, orb_run, ts, T, locked=True)
    return _solution(prob, orb_run, ts, 1, status=Status.CONVERGED, residual=res, iterations=it, locked=True,
                     message="locked: no contact slips (the static friction holds every contact)",
                     floquet=fl, periods_run=total)


def _converged_message(orb: _Orbit, total: int) -> str:
    how = "half-period symmetric map" if orb.symmetric else (
        "full-period map" if orb.k == 1 else f"period-{orb.k} map: a subharmonic")
    return f"converged ({how}); stable, reached from the initial state after {total} periods"


def _result(prob: _Problem, orb: _Orbit, message: str, total: int) -> PeriodicSolution:
    if not prob.opts.attractor:
        message = (f"periodic orbit ({'stable' if orb.floquet.stable else 'UNSTABLE'}, max |Floquet multiplier| "
                   f"{orb.floquet.max_abs:.4g}); attractor search off")
    return _solution(prob, orb.run, orb.ts, orb.k, status=Status.CONVERGED, message=message,
                     residual=orb.residual, iterations=orb.iterations, floquet=orb.floquet,
                     symmetric=orb.symmetric, periods_run=total)


def _failure(prob: _Problem, run: _Run, message: str, total: int) -> PeriodicSolution:
    """The run-in's last period as the (unconverged) answer."""
    T = prob.T
    t_sec = max(run.t_end - T, run.t0)
    x, v, _ = run.state(t_sec)
    last = prob.simulate(t_sec, T, x, v, _mode_at(run, t_sec))
    if message.startswith("unbounded"):
        status = Status.UNBOUNDED
    elif message.startswith("no periodic attractor"):
        status = Status.NO_ATTRACTOR
    else:
        status = Status.NOT_CONVERGED
        message = f"not converged within {total} periods of run-in: {message}"
    return _solution(prob, last, t_sec, 1, status=status, message=message, residual=math.inf, periods_run=total)


# ----------------------------------------------------------------------------------
# the result
# ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class StructureShootingDetail:
    """What only a time-domain N-DOF solution has (:attr:`PeriodicSolution.detail`).

    Attributes
    ----------
    trajectory : object
        The :class:`~hbfric.timedomain.mdof.switching.StructureTrajectory` over one orbit
        period ``[t_section, t_section + period]``.
    t_section, period : float
        Section time and orbit period (s).
    symmetric : bool
        The half-period symmetric map gave the orbit.
    periods_run : int
        Periods of run-in simulated.
    """

    trajectory: object
    t_section: float
    period: float
    symmetric: bool = False
    periods_run: int = 0
    _run: object = field(default=None, repr=False, compare=False)

    def evaluate(self, t) -> dict:
        """The orbit at any times ``t`` (s) by its periodic extension: the 1-DOF keys for
        the primary members (``t, u, v, F, z_acc, dQ, phase``) and the structure's own
        (``x, xdot, xddot`` (n, N), ``g, gdot, f, mode`` (m, N))."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        te = self.t_section + np.mod(t - self.t_section, self.period)
        return self._run.signals(te) | {"t": t}


def _signals(prob: _Problem, run: _Run, t) -> dict:
    """Every signal of the response at times ``t`` (inside the run)."""
    st = prob.structure
    fo = prob.forcing
    e = run.evaluate(t)
    t = np.atleast_1d(np.asarray(t, float))
    eta2 = Forcing.signal(fo.omegas, fo.E, t, 2)
    r = np.zeros(st.n_dofs) if st.inertial is None else np.asarray(st.inertial)
    acc = e["a"] + np.outer(r, eta2)
    dq = []
    for l, wl in enumerate(st.wheels):
        y0 = Forcing.signal(fo.omegas, fo.Y[:, l], t, 0)
        y1 = Forcing.signal(fo.omegas, fo.Y[:, l], t, 1)
        y2 = Forcing.signal(fo.omegas, fo.Y[:, l], t, 2)
        dq.append(wl.m * y2 - (np.asarray(wl.kx) @ e["x"] + np.asarray(wl.cx) @ e["v"] - wl.k_track * y0
                               - wl.c_track * y1 + np.asarray(wl.friction) @ e["f"]))
    dq = np.array(dq).reshape(len(st.wheels), t.size)
    return {"x": e["x"], "xdot": e["v"], "xddot": e["a"], "acc": acc, "g": e["g"], "gdot": e["gdot"],
            "f": e["f"], "mode": e["mode"], "dq": dq}


class _Signals:
    """Dense evaluation of a solution's run (the detail's ``evaluate``)."""

    def __init__(self, prob: _Problem, run: _Run):
        self.prob, self.run = prob, run

    def signals(self, t) -> dict:
        s = _signals(self.prob, self.run, t)
        st = self.prob.structure
        i = st.primary_dof
        return s | {"u": s["g"][0], "v": s["gdot"][0], "F": s["f"][0], "z_acc": s["acc"][i],
                    "dQ": s["dq"][0] if len(st.wheels) else np.full(s["g"].shape[1], np.nan),
                    "phase": s["mode"][0]}


def _contact_pieces(run: _Run, j: int, ts: float, P: float):
    """Phases of contact ``j`` over ``[ts, ts + P]``: ``[(phase, a, b)]`` merged."""
    out = []
    for s in run.segs:
        a, b = max(s.t0, ts), min(s.t1, ts + P)
        if b < a or (b == a and not (s.t0 == s.t1 and ts <= a < ts + P)):
            continue
        p = s.mode[j]
        if out and out[-1][0] == p:
            out[-1] = (p, out[-1][1], b)
        else:
            out.append((p, a, b))
    return out


def _contact_topology(pieces, locked: bool) -> Topology:
    if locked:
        return Topology(())
    try:
        return Topology.from_phases([p for p, a, b in pieces if b > a] or [p for p, _, _ in pieces])
    except ValidationError:
        return Topology(())  # an unconverged run that slips one way only
    

def _solution(prob: _Problem, run: _Run, ts: float, k: int, *, status: Status, message: str, residual: float,
              iterations: int = 0, locked: bool = False, floquet=None, symmetric: bool = False,
              periods_run: int = 0) -> PeriodicSolution:
    """The :class:`PeriodicSolution` of the period ``[ts, ts + k T]`` of ``run``."""
    st = prob.structure
    H = prob.opts.n_harmonics
    P = k * prob.T
    omega_b = 2.0 * math.pi / P
    w_content = max([2.0 * math.pi * float(np.max(st.natural_frequencies_hz))]
                    + [float(w) for w in prob.forcing.omegas])
    breakpoints = np.unique(np.r_[run.seg_t0, run.seg_t1])
    nodes, wts = metrics.quadrature_grid(breakpoints, ts, P, max(w_content, H * omega_b))
    sig = _signals(prob, run, nodes)
    n, m, nw = st.n_dofs, st.n_contacts, len(st.wheels)
    rows = np.vstack([sig["x"], sig["acc"], sig["g"], sig["f"], sig["dq"]])
    X = metrics.harmonics_from_samples(rows, nodes, wts, omega_b, H, P)
    Xx, Xa, Xg, Xf, Xq = X[:n], X[n:2 * n], X[2 * n:2 * n + m], X[2 * n + m:2 * n + 2 * m], X[2 * n + 2 * m:]
    rms_acc = [metrics.rms(sig["acc"][i], wts, P) for i in range(n)]
    rms_dq = [metrics.rms(sig["dq"][l], wts, P) for l in range(nw)]

    def peaks_of(t):
        s = _signals(prob, run, t)
        return np.vstack([s["x"], s["acc"], s["g"], s["dq"]])

    pk, _ = metrics.peaks_abs(peaks_of, breakpoints, ts, P, w_content)
    pk_x, pk_a, pk_g, pk_q = pk[:n], pk[n:2 * n], pk[2 * n:2 * n + m], pk[2 * n + m:]
    dofs = tuple(DofResponse(name, Xx[i], Xa[i], float(abs(Xx[i][k])) if k <= H else math.nan, float(pk_x[i]),
                             rms_acc[i], float(pk_a[i])) for i, name in enumerate(st.dofs))
    contacts = []
    inside = (run.ev_t >= ts) & (run.ev_t < ts + P * (1 - 1e-12))
    for j, c in enumerate(st.contacts):
        pieces = _contact_pieces(run, j, ts, P)
        topo = _contact_topology(pieces, locked)
        evs = tuple(Event(omega_b * t_, kind) for t_, cj, kind, ok in
                    zip(run.ev_t, run.ev_contact, run.ev_kind, inside) if ok and cj == j)
        ints = [(a, b) for p, a, b in pieces if p == 0]
        if locked:
            ints = [(ts, ts + P)]
        elif len(ints) >= 2 and ints[0][0] == ts and ints[-1][1] == ts + P:
            ints = [(ints[-1][0], ints[0][1] + P)] + ints[1:-1]
        ints = [(a, b) for a, b in ints if b > a]
        frac = 1.0 if locked else float(sum(b - a for a, b in ints) / P)
        if len(ints) == 1 and ints[0] == (ts, ts + P) and not locked:
            frac = 1.0
        start = np.array([np.mod(omega_b * a, 2.0 * math.pi) for a, _ in ints])
        phases = np.column_stack([start, start + omega_b * np.array([b - a for a, b in ints])]) if ints \
            else np.zeros((0, 2))
        contacts.append(ContactResponse(c.name, topo, evs, phases, frac, Xg[j], Xf[j], float(pk_g[j])))
    wheels = tuple(WheelResponse(wl.name, Xq[l], rms_dq[l], float(pk_q[l]), float(pk_q[l]) / wl.static_load_N)
                   for l, wl in enumerate(st.wheels))
    resp = StructureResponse(dofs, tuple(contacts), wheels)
    c0, d0 = contacts[0], dofs[st.primary_dof]
    if wheels:
        w0 = wheels[0]
        dqh, rdq, pdq, q0 = w0.dq_harmonics, w0.rms_dq, w0.peak_dq, w0.dq_over_q0
    else:
        dqh, rdq, pdq, q0 = np.full(H + 1, np.nan + 0j), math.nan, math.nan, math.nan
    detail = StructureShootingDetail(run.traj, float(ts), float(P), bool(symmetric), int(periods_run),
                                     _Signals(prob, run))
    return PeriodicSolution(
        model=st, track=prob.track, method=Method.SHOOTING, status=status, message=message,
        period_multiple=int(k), topology=c0.topology, events=c0.events, stick_intervals=c0.stick_intervals,
        stick_fraction=c0.stick_fraction, u_harmonics=c0.g_harmonics, F_harmonics=c0.f_harmonics,
        acc_harmonics=d0.acc_harmonics, dq_harmonics=dqh, u1_amplitude=float(abs(c0.g_harmonics[k])) if k <= H
        else math.nan, peak_u=c0.peak_g, rms_acc=d0.rms_acc, peak_acc=d0.peak_acc, rms_dq=rdq, peak_dq=pdq,
        dq_over_q0=q0, residual=float(residual), residual_norm=RESIDUAL_NORM, iterations=int(iterations),
        evaluations=int(prob.evaluations), floquet=floquet, detail=detail, response=resp)


# ----------------------------------------------------------------------------------
# several starts
# ----------------------------------------------------------------------------------
def find_structure_attractors(structure: Structure, track: Track, initial_states=None,
                              options: StructureSteadyOptions | None = None, *, n_starts: int = 9) -> list:
    """The distinct periodic attractors reached from several initial states.

    Parameters
    ----------
    structure, track, options : as :func:`steady_state_structure`.
    initial_states : sequence of (x0, v0), optional
        Initial DOF displacements (m) and rates (m/s) at ``t = 0``. Default: rest, and
        ``n_starts - 1`` states at rest displaced along the first contact's direction
        ``M^-1 w_1`` so that ``g_1`` spans ``+-3`` times the larger of the largest lock
        zone and the first contact's frictionless response ``|g_lin|`` at the primary
        frequency.
    n_starts : int
        Number of default initial states (1..64).

    Returns
    -------
    list of PeriodicSolution
        One per distinct attractor (:func:`same_structure_orbit`), in the order found;
        then the failed searches, one per distinct message.
    """
    opts = StructureSteadyOptions() if options is None else options
    if not isinstance(structure, Structure):
        raise ValidationError("structure", structure, "must be a hbfric.structure.Structure")
    n = structure.n_dofs
    if initial_states is None:
        if isinstance(n_starts, bool) or int(n_starts) != n_starts or not 1 <= n_starts <= 64:
            raise ValidationError("n_starts", n_starts, "must be an integer in 1..64")
        _period_of(track)
        from ...structure.receptance import Receptance

        fo = forcing_of(structure, track)
        glin = Receptance(structure).contact_linear(float(fo.omegas[0]), fo.P[0], fo.S[0])[0]
        zl = _lock_zone(structure)
        G = 3.0 * max(zl, min(abs(glin), 1e3 * zl))
        d = np.linalg.solve(np.asarray(structure.M), np.asarray(structure.W)[:, 0])
        d = d / float(np.asarray(structure.W)[:, 0] @ d)  # g_1 = w_1^T x moves by 1 per unit
        initial_states = [(np.zeros(n), np.zeros(n))]
        if n_starts > 1:
            initial_states += [(float(a) * d, np.zeros(n)) for a in np.linspace(-G, G, int(n_starts) - 1)]
    found, failed = [], {}
    for i, stt in enumerate(initial_states):
        try:
            x0, v0 = stt
        except (TypeError, ValueError):
            raise ValidationError(f"initial_states[{i}]", stt, "must be a pair (x0 in m, v0 in m/s)") from None
        ss = steady_state_structure(structure, track, opts, x0=x0, v0=v0)
        if not ss.success:
            failed.setdefault(ss.message.split(" (")[0], ss)
            continue
        if not any(same_structure_orbit(ss, o) for o in found):
            found.append(ss)
    return found + list(failed.values())


def same_structure_orbit(a: PeriodicSolution, b: PeriodicSolution, rtol: float = 1e-6) -> bool:
    """Whether two N-DOF periodic solutions are one orbit: the same period multiple and
    locked state, and every DOF's mean and first two excitation harmonics, every
    contact's stick fraction agree (locked states count as one continuum)."""
    if a.period_multiple != b.period_multiple or a.locked != b.locked:
        return False
    if a.locked:
        return True
    k = a.period_multiple
    scale = max(max(d.peak_x for d in a.response.dofs), max(c.peak_g for c in a.response.contacts))
    for da, db in zip(a.response.dofs, b.response.dofs):
        for h in (0, k, 2 * k):
            if h < len(da.x_harmonics) and abs(da.x_harmonics[h] - db.x_harmonics[h]) > 10 * rtol * scale:
                return False
    return all(abs(ca.stick_fraction - cb.stick_fraction) <= 1e-6
               for ca, cb in zip(a.response.contacts, b.response.contacts))

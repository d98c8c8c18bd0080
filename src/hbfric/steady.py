"""Periodic steady state of the exact switching solver (shooting on an event map).

This module owns the time-domain periodic steady state under a periodic track: the
reference every harmonic-balance result is judged against.

Method. The Poincare section is a *slip end* (``u' = 0``), whose state is the pair
``x = (t_e, u_e)``; the map ``P_k`` integrates exactly (:func:`hbfric.timedomain.simulate`)
from ``(t_e, u_e, u' = 0)`` to the slip end nearest to ``t_e + k T``. A periodic orbit
of period ``k T`` is a fixed point ``P_k(x) = x + (k T, 0)``, found by Newton's method
with the exact Jacobian of the map (:meth:`hbfric.stability.LinearPart.variation`: closed-form
phases and saltation matrices; with ``Phi`` the variation from ``t_e+`` to ``t'-``,
``a+`` the acceleration after the start and ``a-`` before the end)::

    dx(t'-) = Phi [du_e, 0]^T - Phi [0, a+]^T dt_e,   dt' = -dx_v / a-,   du' = dx_u.

For a single-harmonic track the half-period map with the symmetry
``u(t + T/2) = -u(t)`` is tried first; every orbit is verified on its whole period.
Convergence: the scaled residual ``|t' - t_e - k T| / T + |u' - u_e| / z_l <= tol``.

What is returned is what the motion *settles on* from the initial state (default:
rest). The motion is run in from it; after each run-in Newton is started from its
last slip end, on the period-``T`` map and on the period-``k T`` map of every ``k <= 8``
that the run-in's stroboscopic samples ``x(t_0 + j T)`` repeat with. An orbit is
accepted when it is asymptotically stable (every Floquet multiplier inside the unit
circle, :mod:`hbfric.stability`) and the run-in has come within ``reach_tol`` of it;
an unstable orbit is noted and the run-in goes on (doubling, up to
``max_run_in_periods``). Every result carries its multipliers. The locked state (no
event over a whole period) is recognised and returned as such (neutrally stable:
multiplier 1). When no periodic attractor appears within the budget the result says
so (status ``NO_ATTRACTOR``, ``"no periodic attractor within N periods"``); an unbounded
response at resonance likewise (``UNBOUNDED``, ``"unbounded response"``). :func:`find_attractors`
starts from several initial states and returns the distinct attractors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import metrics
from . import stability
from .errors import SolverError, ValidationError
from .validation import check_fields
from .model import Oscillator, Track
from .solution import Event, EventKind, Method, PeriodicSolution, Status, Topology
from .stability import Floquet
from .timedomain import EV_BREAKAWAY, EV_REVERSAL, EV_STICK, STICK, SolverOptions, Trajectory, simulate


@dataclass(frozen=True)
class SteadyOptions:
    """Options of :func:`steady_state`.

    Parameters
    ----------
    n_harmonics : int
        Harmonics ``H`` reported for ``u``, ``F``, ``z''`` and ``dQ``.
    tol : float
        Convergence tolerance on the scaled residual of the period map.
    max_newton : int
        Newton iterations per attempt.
    run_in_periods : int
        Periods simulated from the initial state before Newton starts first (each
        further run-in is twice as long as the previous one).
    max_run_in_periods : int
        Upper limit of the whole run-in (periods): the budget within which a periodic
        attractor must appear.
    symmetric : bool or None
        Use the half-period symmetric map first. ``None``: when the track is a single
        harmonic.
    attractor : bool
        Return what the motion settles on (default). ``False``: the first periodic
        orbit Newton finds from the run-in, stable or not (with its multipliers), for
        seeding a continuation on an unstable family.
    max_period_multiple : int
        Largest ``k`` of a period-``k T`` subharmonic looked for (1..64).
    reach_tol : float
        A stable orbit counts as reached when the run-in's end state is within this
        distance of it (``max(|du| / U, |du'| / (U omega))``, ``U`` the orbit's peak
        ``|u|`` or the lock zone, whichever is larger).
    solver : SolverOptions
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
    solver: SolverOptions = field(default_factory=SolverOptions)

    def __post_init__(self):
        check_fields(self, harmonics=("n_harmonics",), ints=("max_newton", "run_in_periods", "max_run_in_periods"), positive=("tol",))  # noqa: E501
        if int(self.n_harmonics) != self.n_harmonics or self.n_harmonics < 1:
            raise ValidationError("n_harmonics", self.n_harmonics, "must be an integer >= 1")
        if not (self.tol > 0 and math.isfinite(self.tol)):
            raise ValidationError("tol", self.tol, "must be a positive finite number")
        for k in ("max_newton", "run_in_periods", "max_run_in_periods"):
            v = getattr(self, k)
            if int(v) != v or v < 1:
                raise ValidationError(k, v, "must be an integer >= 1")
        if int(self.max_period_multiple) != self.max_period_multiple or not 1 <= self.max_period_multiple <= 64:
            raise ValidationError("max_period_multiple", self.max_period_multiple, "must be an integer in 1..64")
        if not (0 < self.reach_tol < 1):
            raise ValidationError("reach_tol", self.reach_tol, "must lie in (0, 1)")


@dataclass(frozen=True)
class ShootingDetail:
    """What only a time-domain solution has (the :attr:`PeriodicSolution.detail` of
    :func:`steady_state` and :func:`hbfric.ivp.steady_state_ivp`).

    Attributes
    ----------
    trajectory : Trajectory or IvpTrajectory
        The motion over one orbit period ``[t_section, t_section + P]``.
    t_section : float
        Start of that period (s): a slip end (or the start of a locked period).
    period : float
        The orbit period ``P = k T`` (s).
    symmetric : bool
        The half-period symmetric map gave the orbit.
    periods_run : int
        Periods of run-in simulated in the search.
    rhs_evaluations : int
        Right-hand-side evaluations of the slip ODE (``solve_ivp`` path only).
    """

    trajectory: object
    t_section: float
    period: float
    symmetric: bool = False
    periods_run: int = 0
    rhs_evaluations: int = 0

    def evaluate(self, t) -> dict:
        """The orbit at any times ``t`` (s), by its periodic extension: the state at
        ``t_section + ((t - t_section) mod P)``.

        Returns
        -------
        dict of ndarray
            ``t, u, v, F, z_acc, dQ, phase`` (SI; ``phase`` 0 stick, +-1 slip).
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        te = self.t_section + np.mod(t - self.t_section, self.period)
        st = self.trajectory.evaluate(np.clip(te, self.trajectory.t0, self.trajectory.t_end))
        return {"t": t, "u": st.u, "v": st.v, "F": st.F, "z_acc": st.z_acc, "dQ": st.dQ, "phase": st.phase}


#: the residual norm of the shooting map (the convergence test of :func:`steady_state`)
RESIDUAL_NORM = "|t' - t_e - k T| / T + |u' - u_e| / z_l (scaled period-map residual)"


class _Counter:
    """Residual evaluations of a search (each map evaluation or run-in period counts one)."""

    __slots__ = ("n",)

    def __init__(self):
        self.n = 0


def _period_of(track: Track) -> float:
    if track.is_flat:
        raise ValidationError("track", "flat", "a periodic steady state needs a track irregularity (--freq, --amp)")
    f1 = track.primary.freq_hz
    for c in track.components[1:]:
        ratio = c.freq_hz / f1
        if abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise ValidationError(
                "freq_hz",
                c.freq_hz,
                f"must be an integer multiple of the primary frequency {f1!r} Hz for a periodic steady state",
            )
    return 1.0 / f1


_SLIP_ENDS = (EV_STICK, EV_REVERSAL)


def _slip_ends(traj: Trajectory):
    ev = traj.events
    keep = np.array([k in _SLIP_ENDS for k in ev.kind], dtype=bool)
    return ev.t[keep], ev.u[keep]


class _Map:
    """The event map ``(t_e, u_e) -> (t', u')`` over ``span`` periods, with sign ``sym``
    (``-1``: the half-period map of a symmetric orbit), and its exact Jacobian."""

    def __init__(self, model, track, T, span, sym, opts, counter: _Counter | None = None):
        self.model, self.track, self.T = model, track, T
        self.counter = counter if counter is not None else _Counter()
        self.span, self.sym, self.opts = span, sym, opts
        self.zl = model.lock_zone
        self.linear = stability.LinearPart(model, track)

    def __call__(self, x, jacobian: bool = False):
        """Scaled residual ``[(t' - t_e - span T) / T, (u' - sym u_e) / z_l]`` and, with
        ``jacobian``, its Jacobian in the scaled unknowns ``(t_e / T, u_e / z_l)``;
        ``(None, None)`` when no slip end follows."""
        te, ue = float(x[0]), float(x[1])
        self.counter.n += 1
        target = te + self.span * self.T
        traj = simulate(self.model, self.track, (self.span + 0.25) * self.T, u0=ue, v0=0.0, t0=te,
                        options=self.opts)
        ts, us = _slip_ends(traj)
        if len(ts) == 0:
            return None, None
        i = int(np.argmin(np.abs(ts - target)))
        r = np.array([(ts[i] - target) / self.T, (us[i] - self.sym * ue) / self.zl])
        if not jacobian:
            return r, None
        return r, self._jacobian(traj, te, ue, float(ts[i]), float(us[i]))

    def _jacobian(self, traj, te, ue, t1, u1):
        segs = stability.segments_of_trajectory(traj, te, t1 - te)
        if not segs:
            return None
        Phi = self.linear.variation(segs)
        a_plus = self.linear.acceleration_at_rest(ue, te, segs[0].phase)
        a_minus = self.linear.acceleration_at_rest(u1, t1, segs[-1].phase)
        if a_minus == 0.0 or not np.all(np.isfinite(Phi)):
            return None  # a grazing slip end: the map is not differentiable here
        dt_du, dt_dt = -Phi[1, 0] / a_minus, Phi[1, 1] * a_plus / a_minus
        du_du, du_dt = Phi[0, 0], -Phi[0, 1] * a_plus
        T, zl = self.T, self.zl
        J = np.array([[(dt_dt - 1.0) / T, dt_du / T], [du_dt / zl, (du_du - self.sym) / zl]])
        return J * np.array([T, zl])  # columns: derivatives in the scaled unknowns


def _fd_jacobian(fmap: _Map, x, r):
    """Forward differences of the scaled map (the fallback where the exact Jacobian
    does not exist, e.g. a slip end grazing ``u'' = 0``)."""
    scale = np.array([fmap.T, fmap.zl])
    J = np.empty((2, 2))
    for j in range(2):
        dx = np.zeros(2)
        dx[j] = 1e-8 * scale[j]
        rp, _ = fmap(x + dx)
        if rp is None:
            return None
        J[:, j] = (rp - r) / 1e-8
    return J


def _newton(fmap: _Map, x0, tol, max_iter):
    """Damped Newton on the scaled event map with its exact Jacobian; returns
    ``(x, residual, iterations, converged)``."""
    x = np.array(x0, dtype=float)
    scale = np.array([fmap.T, fmap.zl])
    r, J = fmap(x, jacobian=True)
    if r is None:
        return x, math.inf, 0, False
    for it in range(1, max_iter + 1):
        nr = float(np.sum(np.abs(r)))
        if nr <= tol:
            return x, nr, it - 1, True
        if J is None:
            J = _fd_jacobian(fmap, x, r)
            if J is None:
                return x, nr, it, False
        try:
            dxs = np.linalg.solve(J, -r)  # scaled step
        except np.linalg.LinAlgError:
            return x, nr, it, False
        lam, accepted = 1.0, False
        for _ in range(12):
            xn = x + lam * dxs * scale
            rn, Jn = fmap(xn, jacobian=True)
            if rn is not None and float(np.sum(np.abs(rn))) < nr:
                accepted = True
                break
            lam *= 0.5
        if not accepted:
            return x, nr, it, False
        x, r, J = xn, rn, Jn
    nr = float(np.sum(np.abs(r)))
    return x, nr, max_iter, nr <= tol


@dataclass(frozen=True)
class _Orbit:
    """A periodic orbit found by Newton: section, period multiple, its trajectory over
    one orbit period and its multipliers."""

    t_section: float
    u_section: float
    k: int
    residual: float
    iterations: int
    symmetric: bool
    trajectory: Trajectory
    floquet: Floquet
    settled: bool = False  # taken from a run-in that repeats itself (no Newton)


def _solve_orbit(x0, model, track, T, k, sym, opts, counter: _Counter | None = None):
    """Newton on the period-``k`` map (``sym``: the half-period symmetric map, k = 1)
    from the section guess ``x0``; the orbit verified over its whole period and its
    multipliers computed. Returns ``(orbit, why)``: ``orbit`` is ``None`` when Newton
    fails or the orbit does not close, and ``why`` then says so."""
    span, sgn = (0.5, -1.0) if sym else (float(k), 1.0)
    fmap = _Map(model, track, T, span, sgn, opts.solver, counter)
    x, res, it, ok = _newton(fmap, x0, opts.tol, opts.max_newton)
    if not ok:
        return None, f"Newton on the period-{k} map did not converge: residual {res:.3g} after {it} iterations"
    P = k * T
    traj = simulate(model, track, P, u0=x[1], v0=0.0, t0=x[0], options=opts.solver)
    fres = abs(traj.final_u - x[1]) / model.lock_zone + abs(traj.final_v) / (2 * math.pi / T * model.lock_zone)
    if not fres <= max(opts.tol, 10 * res) * 10:
        return None, f"the symmetric orbit does not close on the full period (residual {fres:.3g})"
    if k > 1 and _minimal_multiple(traj, x, T, k, model.lock_zone) < k:
        return None, ""  # a shorter orbit traversed k times: found with its own k
    fl = stability.floquet_of_trajectory(traj, x[0], P)
    return _Orbit(float(x[0]), float(x[1]), k, max(fres, res), it, bool(sym), traj, fl), ""


def _minimal_multiple(traj, x, T, k, zl) -> int:
    """Smallest ``j <= k`` after which the orbit through the section ``x`` repeats."""
    st = traj.evaluate(x[0] + T * np.arange(1, k))
    vs = zl * 2 * math.pi / T
    for j in range(1, k):
        if abs(st.u[j - 1] - x[1]) < 1e-7 * zl and abs(st.v[j - 1]) < 1e-7 * vs and k % j == 0:
            return j
    return k


def _stroboscopic(run: Trajectory, T: float):
    """Scaled states ``(u, u')`` of the run at ``t_0 + j T`` (the last up to 65 periods)."""
    n = int(math.floor((run.t_end - run.t0) / T * (1 + 1e-12)))
    j = np.arange(max(0, n - 64), n + 1)
    st = run.evaluate(np.minimum(run.t0 + j * T, run.t_end))
    return np.column_stack([st.u, st.v])


def _recurrences(run: Trajectory, T: float, kmax: int, zl: float, tol: float = 0.1):
    """The ``k = 1..kmax`` with which the run's last stroboscopic samples repeat to
    ``tol`` (relative to their size), smallest first; a multiple of one found only
    where it repeats at least twice as well. A run that repeats with none (a transient far from any orbit, or a motion
    with no periodic attractor) gives none, and Newton is not tried on it."""
    x = _stroboscopic(run, T)
    if len(x) < 3:
        return []
    U = max(float(np.max(np.abs(x[:, 0]))), zl)
    sc = np.array([U, U * 2 * math.pi / T])
    xs = x / sc
    found, dk = [], {}
    for k in range(1, kmax + 1):
        if len(xs) < 2 * k + 1:
            break
        d = float(np.max(np.abs(xs[-k:] - xs[-2 * k:-k])))
        dk[k] = d
        # a multiple of a period found counts only where it repeats much better (near a
        # period doubling the period-2T orbit lies close to the period-T one)
        if d < tol and all(d < 0.5 * dk[j] for j in found if k % j == 0):
            found.append(k)
    return found


def _distances(run: Trajectory, orb: _Orbit, T: float, zl: float, n: int) -> np.ndarray:
    """Scaled distances of the run's states at ``t_end - j k T`` (``j = 0..n``, within the
    run) from the orbit at the same instants, latest first."""
    P = orb.k * T
    times = run.t_end - P * np.arange(n + 1)
    times = times[times >= run.t0 - 1e-12 * P]
    times = np.maximum(times, run.t0)
    t_rel = orb.t_section + ((times - orb.t_section) % P)
    st = orb.trajectory.evaluate(np.minimum(t_rel, orb.trajectory.t_end))
    sr = run.evaluate(times)
    U = max(float(np.max(np.abs(orb.trajectory.seg_u0))), zl)
    w = 2 * math.pi / T
    return np.maximum(np.abs(sr.u - st.u) / U, np.abs(sr.v - st.v) / (U * w))


def _reached(run: Trajectory, orb: _Orbit, T: float, zl: float, reach_tol: float, d=None) -> bool:
    """Whether the run is seen settling on the stable orbit: it is on the orbit to
    1e-9; or its end is within ``reach_tol`` of the orbit and its distance from the orbit
    has at least halved over the run (a run that passes near an orbit on its way
    elsewhere does not halve its distance; one in the orbit's basin does, once the run
    is longer than ``log 2 / -log max|lambda|`` orbit periods); or, for a weakly
    attracting orbit, the run is within ``10 reach_tol`` and its distance has shrunk
    over at least 4 orbit periods at no less than 80 % of the rate ``max |lambda|``
    predicts (the run is in the orbit's linear regime). ``d``: the distances of
    :func:`_distances` over the whole run, when already computed."""
    J = max(1, int((run.t_end - run.t0) / (orb.k * T) + 1e-9))
    d = _distances(run, orb, T, zl, J) if d is None else d
    if d[0] <= 1e-9 or (d[0] <= reach_tol and d[0] <= 0.5 * d[-1]):
        return True
    # the run has followed the orbit's linear contraction for at least 4 orbit periods
    # (a weakly attracting orbit, |lambda| near 1, is seen this way long before the run
    # comes within reach_tol)
    lam = float(orb.floquet.max_abs)
    if J < 4 or not (0.0 < lam < 1.0) or not d[0] <= 10 * reach_tol or not d[-1] > 0:
        return False
    rate = (d[0] / d[-1]) ** (1.0 / J)
    return bool(rate <= lam**0.8 and np.max(d[: J // 2 + 1]) < d[-1])


def _settled(run: Trajectory, T: float, opts, model):
    """The run's last period as an orbit when its last slip end repeats one period
    earlier to ``tol`` (Newton can fail where the map is ill-conditioned, e.g. a
    breakaway grazing the forcing's maximum just above A = 1)."""
    ts, us = _slip_ends(run)
    if not len(ts):
        return None
    prev = np.flatnonzero(np.abs(ts - (ts[-1] - T)) < 0.25 * T)
    if not prev.size:
        return None
    j = int(prev[np.argmin(np.abs(ts[prev] - (ts[-1] - T)))])
    rres = abs(ts[-1] - ts[j] - T) / T + abs(us[-1] - us[j]) / model.lock_zone
    if rres > opts.tol:
        return None
    traj = simulate(model, run.track, T, u0=us[-1], v0=0.0, t0=ts[-1], options=opts.solver)
    fl = stability.floquet_of_trajectory(traj, float(ts[-1]), T)
    return _Orbit(float(ts[-1]), float(us[-1]), 1, rres, 0, False, traj, fl, settled=True)


def steady_state(model: Oscillator, track: Track, options: SteadyOptions | None = None, *,
                 u0: float = 0.0, v0: float = 0.0, t0: float = 0.0) -> PeriodicSolution:
    """The periodic steady state the stick/slip motion settles on under a periodic track.

    Parameters
    ----------
    model : Oscillator
    track : Track
        A primary harmonic plus optional components at integer multiples of it.
    options : SteadyOptions, optional
    u0, v0, t0 : float
        Initial state (m, m/s) and time (s) of the motion; default: rest at ``t = 0``.

    Returns
    -------
    PeriodicSolution
        The attractor reached from the initial state (period ``T`` or a period-``k T``
        subharmonic), with its Floquet multipliers; method ``SHOOTING``, status
        ``CONVERGED`` and ``detail`` a :class:`ShootingDetail`. Otherwise status
        ``NO_ATTRACTOR``, ``UNBOUNDED``, ``NOT_CONVERGED`` or ``FAILED`` (the switching
        itself failed) and ``message`` saying why; its metrics are then those of the
        last simulated period.

    Notes
    -----
    The metrics are exact integrals of the closed-form motion over one orbit period
    ``P = k T`` (see :mod:`hbfric.metrics`)::

        rms_acc = sqrt((1/P) int_P z''^2 dt),   dQ = m eta'' + M z'',
        X_n = (2/P) int_P x e^{-i n (2 pi / P) t} dt.
    """
    opts = options or SteadyOptions()
    if not isinstance(model, Oscillator):
        raise ValidationError("model", model, "must be an hbfric.Oscillator")
    if not isinstance(track, Track):
        raise ValidationError("track", track, "must be an hbfric.Track")
    if not isinstance(opts, SteadyOptions):
        raise ValidationError("options", opts, "must be an hbfric.steady.SteadyOptions")
    for name, val in (("u0", u0), ("v0", v0), ("t0", t0)):
        if isinstance(val, bool) or not isinstance(val, (int, float)) or not math.isfinite(val):
            raise ValidationError(name, val, "must be a finite number")
    T = _period_of(track)
    # the range the search is bounded for (its run-in is counted in periods)
    model.check_excitation(track.primary.freq_hz, amp_m=track.primary.amp_m)
    try:
        return _search(model, track, T, opts, float(u0), float(v0), float(t0))
    except SolverError as exc:
        # the switching itself failed (zeno, event budget): a failed solve, not a crash
        reached = getattr(exc, "reached", None) or {}
        t_fail = float(reached.get("t", t0))
        traj = simulate(model, track, T, u0=u0, v0=v0, t0=t0, options=opts.solver)
        return _reduce(model, track, T, 1, t0, traj, opts, Status.FAILED, math.inf, 0, False,
                       f"the time-domain solver failed at t = {t_fail:.6g} s: {exc}", False, None, 0, 0)


def _search(model, track, T, opts, u0, v0, t0) -> PeriodicSolution:
    use_sym = (len(track.components) == 1) if opts.symmetric is None else bool(opts.symmetric)
    zl = model.lock_zone
    cnt = _Counter()
    unstable: list[_Orbit] = []
    candidates: list[_Orbit] = []
    at_rest = u0 == 0.0 and v0 == 0.0
    x_dh = _den_hartog_section(model, track) if (use_sym and at_rest) else None
    if x_dh is not None:
        # a non-stop orbit exists in closed form: Newton starts on it; it is accepted
        # only once the run-in from the initial state is seen to approach it
        orb, _ = _solve_orbit(x_dh, model, track, T, 1, True, opts, cnt)
        if orb is not None:
            if not opts.attractor:
                return _result(model, track, T, opts, orb, "converged (half-period symmetric map)", 0, cnt)
            (candidates if orb.floquet.stable else unstable).append(orb)
    t_cur, u_cur, v_cur = t0, u0, v0
    n_run, total = opts.run_in_periods, 0
    peaks: list[float] = []  # peak |u| of every simulated period
    last_failure = ""
    run = None
    while total < opts.max_run_in_periods:
        n_run = min(n_run, opts.max_run_in_periods - total)
        run = simulate(model, track, n_run * T, u0=u_cur, v0=v_cur, t0=t_cur, options=opts.solver)
        total += n_run
        cnt.n += n_run
        last = run.events.t > run.t_end - T
        if not np.any(last) and run.seg_phase[-1] == STICK:
            # no event over the last whole period and stuck: the locked steady state
            traj = simulate(model, track, T, u0=run.final_u, v0=0.0, t0=run.t_end - T, options=opts.solver)
            return _reduce(model, track, T, 1, run.t_end - T, traj, opts, Status.CONVERGED, 0.0, 0, False,
                           "locked: the suspension does not slip (A <= 1 or enough static friction)", True,
                           stability.floquet_of_trajectory(traj, run.t_end - T, T), total, cnt.n)
        peaks += _period_peaks(run, T)
        growth = _growth(peaks, T)
        if growth is not None:
            return _failure(model, track, T, opts, run, growth, total, cnt)
        approaching = False
        for orb in candidates:
            d = _distances(run, orb, T, zl, max(1, int((run.t_end - run.t0) / (orb.k * T) + 1e-9)))
            if _reached(run, orb, T, zl, opts.reach_tol, d):
                return _result(model, track, T, opts, orb, _converged_message(orb, total), total, cnt)
            approaching = approaching or bool(d[0] < 0.75 * d[-1])
        ts, us = _slip_ends(run)
        if len(ts) and not approaching:
            # (while the run closes in on a stable orbit already found, Newton would
            # only find it again)
            x0 = (float(ts[-1]), float(us[-1]))
            # the first run-in always tries the period-T maps (most orbits are reached
            # fast); later ones only the periods the run is seen to repeat with
            ks = _recurrences(run, T, opts.max_period_multiple, zl)
            if total == n_run:
                ks = [1] + [k for k in ks if k != 1]
            tries = ([(1, True)] if use_sym and 1 in ks else []) + [(k, False) for k in ks]
            for k, sym in tries:
                orb, why = _solve_orbit(x0, model, track, T, k, sym, opts, cnt)
                if orb is None and k == 1 and not sym:
                    orb = _settled(run, T, opts, model)
                if orb is None:
                    last_failure = why or last_failure
                    continue
                if not opts.attractor:
                    return _result(model, track, T, opts, orb, _converged_message(orb, total), total, cnt)
                if not orb.floquet.stable:
                    unstable.append(orb)
                    if sym:
                        use_sym = False  # the symmetric family is not the attractor here
                    continue
                if _reached(run, orb, T, zl, opts.reach_tol):
                    return _result(model, track, T, opts, orb, _converged_message(orb, total), total, cnt)
                # stable but not (yet) seen reached: watch it over the next run-ins,
                # and look for the orbit the run may be heading to instead
                if not any(_same_section(orb, c, T, zl) for c in candidates):
                    candidates.append(orb)
        t_cur, u_cur, v_cur = run.t_end, run.final_u, run.final_v
        n_run *= 2
    message = f"no periodic attractor within {total} periods"
    if last_failure and not unstable:
        message += f" (not converged: {last_failure})"
    if unstable:
        u = unstable[-1]
        message += (f" (an unstable period-{u.k} orbit exists: max |Floquet multiplier| "
                    f"{u.floquet.max_abs:.4g})")
    return _failure(model, track, T, opts, run, message, total, cnt)


def _same_section(a: _Orbit, b: _Orbit, T: float, zl: float) -> bool:
    """Whether two orbits found by Newton are one (same period multiple, and the
    section of one lies on the other)."""
    if a.k != b.k:
        return False
    P = a.k * T
    t_rel = b.t_section + ((a.t_section - b.t_section) % P)
    st = b.trajectory.evaluate([min(t_rel, b.trajectory.t_end)])
    return abs(float(st.u[0]) - a.u_section) < 1e-7 * zl and abs(float(st.v[0])) < 1e-7 * zl * 2 * math.pi / T


def _converged_message(orb: _Orbit, total: int) -> str:
    how = "half-period symmetric map" if orb.symmetric else (
        "full-period map" if orb.k == 1 else f"period-{orb.k} map: a subharmonic")
    if orb.settled:
        how = f"the run-in settled to {orb.residual:.2g}"
    return f"converged ({how}); stable, reached from the initial state after {total} periods"


def _result(model, track, T, opts, orb: _Orbit, message: str, total: int, cnt: _Counter) -> PeriodicSolution:
    if not opts.attractor:
        message = (f"periodic orbit ({'stable' if orb.floquet.stable else 'UNSTABLE'}, max |Floquet multiplier| "
                   f"{orb.floquet.max_abs:.4g}); attractor search off")
    return _reduce(model, track, T, orb.k, orb.t_section, orb.trajectory, opts, Status.CONVERGED, orb.residual,
                   orb.iterations, orb.symmetric, message, False, orb.floquet, total, cnt.n)


def _failure(model, track, T, opts, run, message, total, cnt: _Counter) -> PeriodicSolution:
    """The run-in's last period as the (unconverged) answer."""
    ts, us = _slip_ends(run)
    t_sec = ts[-1] - T if len(ts) else run.t_end - T
    t_sec = max(t_sec, run.t0)
    e = run.evaluate([t_sec])
    traj = simulate(model, track, T, u0=float(e.u[0]), v0=float(e.v[0]), t0=t_sec, options=opts.solver)
    if message.startswith("unbounded"):
        status = Status.UNBOUNDED
    elif message.startswith("no periodic attractor"):
        status = Status.NO_ATTRACTOR
    else:
        status = Status.NOT_CONVERGED
        message = f"not converged within {total} periods of run-in: {message}"
    return _reduce(model, track, T, 1, t_sec, traj, opts, status, math.inf, 0, False, message, False, None, total,
                   cnt.n)


def find_attractors(model: Oscillator, track: Track, initial_states=None, options: SteadyOptions | None = None,
                    *, n_starts: int = 9) -> list:
    """The distinct periodic attractors reached from several initial states.

    Parameters
    ----------
    model, track, options : as :func:`steady_state`.
    initial_states : sequence of (u0, v0), optional
        Initial deflections (m) and rates (m/s) at ``t = 0``. Default: rest, and
        ``n_starts - 1`` deflections at rest spread over ``+-3`` times the larger of the
        lock zone and the frictionless response ``M omega^2 eta0 / |k - M omega^2|``.
    n_starts : int
        Number of default initial states (1..64).

    Returns
    -------
    list of PeriodicSolution
        One per distinct attractor (two orbits are the same when their period multiple,
        mean, first two excitation harmonics of ``u``, rms ``z''`` and stick fraction
        agree to 1e-6 relative; all locked states count as one, the continuum of stuck
        states; an asymmetric orbit and its mirror image are two attractors,
        :func:`mirror_of` tells them), in the order first found; then the failed
        searches (``success`` False), one per distinct message.
    """
    opts = options or SteadyOptions()
    if initial_states is None:
        if int(n_starts) != n_starts or not 1 <= n_starts <= 64:
            raise ValidationError("n_starts", n_starts, "must be an integer in 1..64")
        h = track.primary
        if h is None:
            raise ValidationError("track", "flat", "a periodic steady state needs a track irregularity")
        w = h.omega
        X = model.M * w * w * h.amp_m / max(abs(model.k - model.M * w * w), 1e-300 * model.k)
        U = 3.0 * max(model.lock_zone, min(X, 1e3 * model.lock_zone))
        initial_states = [(0.0, 0.0)] + [(float(u), 0.0) for u in np.linspace(-U, U, int(n_starts) - 1)] \
            if n_starts > 1 else [(0.0, 0.0)]
    found, failed = [], {}
    for i, st in enumerate(initial_states):
        try:
            u0, v0 = (float(st[0]), float(st[1]))
        except (TypeError, ValueError, IndexError):
            raise ValidationError(f"initial_states[{i}]", st, "must be a pair (u0 in m, v0 in m/s)") from None
        ss = steady_state(model, track, opts, u0=u0, v0=v0)
        if not ss.success:
            failed.setdefault(ss.message.split(" (")[0], ss)
            continue
        if not any(_same_orbit(ss, o) for o in found):
            found.append(ss)
    return found + list(failed.values())


def mirror_of(a: PeriodicSolution, b: PeriodicSolution, rtol: float = 1e-6) -> bool:
    """Whether ``a`` is the mirror image ``-u(t + T/2)`` of ``b`` (a single-harmonic
    track is symmetric, so an asymmetric attractor comes with its mirror image, a second
    attractor of the same metrics): harmonic ``n`` of ``u`` changes by ``(-1)^(n+1)``."""
    if a.period_multiple != 1 or b.period_multiple != 1 or a.locked or b.locked or len(a.track.components) != 1:
        return False
    scale = 10 * rtol * max(a.peak_u, a.model.lock_zone)
    sign = np.array([(-1.0) ** (n + 1) for n in range(min(3, len(a.u_harmonics)))])
    return bool(np.all(np.abs(a.u_harmonics[:3] - sign * b.u_harmonics[:3]) <= scale)
                and not np.all(np.abs(a.u_harmonics[:3] - b.u_harmonics[:3]) <= scale))


def _same_orbit(a: PeriodicSolution, b: PeriodicSolution, rtol: float = 1e-6) -> bool:
    if a.period_multiple != b.period_multiple or a.locked != b.locked:
        return False
    if a.locked:
        return True  # the locked states form one continuum (any stuck u in the lock zone)
    k = a.period_multiple
    scale = max(a.peak_u, a.model.lock_zone)
    for n in (0, k, 2 * k):
        if n < len(a.u_harmonics) and abs(a.u_harmonics[n] - b.u_harmonics[n]) > rtol * scale * 10:
            return False
    return (abs(a.rms_acc - b.rms_acc) <= rtol * max(a.rms_acc, 1e-300) * 10
            and abs(a.stick_fraction - b.stick_fraction) <= 1e-6)


def den_hartog_terms(model: Oscillator, omega: float):
    """``(Omega, d beta tan(pi beta / 2))`` of Den Hartog's (1931) non-stop orbit under
    the forcing ``M omega^2 eta0 sin(omega t)`` (c = 0): ``Omega = omega/omega0``,
    ``beta = 1/Omega``, ``d = mu_k N / k``. The reversal amplitude is then
    ``U^2 = X^2 - (d beta tan(pi beta/2))^2`` with ``X = M omega^2 eta0 / (k (1 - Omega^2))``."""
    Om = omega / model.omega0
    return Om, model.kinetic_offset / Om * math.tan(math.pi / (2.0 * Om))


def _den_hartog_section(model: Oscillator, track: Track):
    """The reversal at the maximum ``(t_r, +U)`` of Den Hartog's closed-form non-stop orbit (c = 0, one
    harmonic, above resonance), as a starting guess for Newton; ``None`` where it does not
    exist, sticks, or lies below resonance.

    With ``P0 = M w^2 eta0``, ``X = P0/(k(1 - Omega^2))``, ``d = mu_k N/k``,
    ``beta = 1/Omega``: ``U^2 = X^2 - (d beta tan(pi beta/2))^2``; the reversal at the
    minimum ``u = -U`` is at ``w t_r = phi`` with ``X sin phi = -U``,
    ``X cos phi = -d beta tan(pi beta/2)``. It is non-stop while ``M w^2 U > mu_s N``.
    (:func:`den_hartog_terms`; ``crosscheck.no_stick_threshold`` inverts it.)"""
    if model.c != 0 or len(track.components) != 1:
        return None
    h = track.primary
    w = h.omega
    Om, tb = den_hartog_terms(model, w)
    if not Om > 1.0 + 1e-6:
        # below resonance other periodic orbits can coexist with the non-stop one: there
        # the run-in from rest picks the orbit, as for every other case
        return None
    X = model.M * w * w * h.amp_m / (model.k * (1.0 - Om * Om))
    U2 = X * X - tb * tb
    if not U2 > 0:
        return None
    U = math.sqrt(U2)
    if not model.M * w * w * U > model.static_friction * (1 + 1e-6):
        return None
    phi = math.atan2(-U / X, -tb / X) - h.phase_rad
    # the section: the reversal at the maximum, half a period after the minimum, two
    # periods in (a generic start time)
    t_r = (phi % (2.0 * math.pi)) / w + 0.5 / h.freq_hz + 2.0 / h.freq_hz
    return (t_r, U)


def _period_peaks(run: Trajectory, T: float) -> list:
    """Peak ``|u|`` over the events of each whole period of the run (m)."""
    n = int(round((run.t_end - run.t0) / T))
    ev = run.events
    out = []
    for i in range(n):
        sel = (ev.t >= run.t0 + i * T) & (ev.t < run.t0 + (i + 1) * T)
        out.append(float(np.max(np.abs(ev.u[sel]))) if np.any(sel) else 0.0)
    return out


def _growth(peaks, T: float):
    """A message when the amplitude grows without sign of levelling off (resonance
    with too little friction: no finite steady state), else ``None``.

    Criterion: over at least 16 periods, the peak ``|u|`` of each of the last two
    thirds of the periods increases monotonically and the last is more than twice the
    one a third of the way in.
    """
    n = len(peaks)
    if n < 16:
        return None
    tail = np.array(peaks[n // 3:])
    if tail.size >= 4 and np.all(np.diff(tail) > 0) and tail[-1] > 2.0 * tail[0] > 0:
        rate = (tail[-1] - tail[0]) / ((tail.size - 1) * T)
        return (f"unbounded response: the peak |u| grows from {tail[0]:.3g} m to {tail[-1]:.3g} m over "
                f"{tail.size - 1} periods ({rate:.3g} m/s) with no sign of a steady state "
                f"(at resonance, too little friction to bound the motion)")
    return None


_KINDS = {EV_STICK: EventKind.STICK, EV_REVERSAL: EventKind.REVERSAL, EV_BREAKAWAY: EventKind.BREAKAWAY}


def _topology_of(traj, t_sec: float, P: float, locked: bool) -> Topology:
    """The stick/slip sequence of the segments over ``[t_sec, t_sec + P]``."""
    if locked:
        return Topology(())
    inside = (traj.seg_t1 > traj.seg_t0) & (traj.seg_t0 < t_sec + P * (1 - 1e-12))
    phases = traj.seg_phase[inside] if np.any(inside) else traj.seg_phase
    try:
        return Topology.from_phases(phases)
    except ValidationError:
        # an unconverged run that slips one way only over its last period has no
        # periodic slip sequence
        return Topology(())


def solution_of_trajectory(model, track, T, k, t_sec, traj, n_harmonics: int, *, status: Status, message: str,
                           residual: float, residual_norm: str = RESIDUAL_NORM, iterations: int = 0,
                           evaluations: int = 0, locked: bool = False, floquet=None, symmetric: bool = False,
                           periods_run: int = 0, rhs_evaluations: int = 0,
                           section_is_event: bool = True) -> PeriodicSolution:
    """The :class:`PeriodicSolution` of one orbit period ``P = k T`` of ``traj`` from ``t_sec``.

    The metrics are exact integrals of the piecewise motion over the period (piecewise
    Gauss-Legendre rules on the segments, :mod:`hbfric.metrics`)::

        rms_acc = sqrt((1/P) int_P z''^2 dt),   dQ = m eta'' + M z'',
        X_n = (2/P) int_P x e^{-i n (2 pi / P) t} dt;

    the events are the slip ends and breakaways of the period (the section itself
    included when ``section_is_event``: a slip end) as phases ``omega_base t mod 2 pi`` of absolute time, and the
    stick intervals ``[start, start + duration]`` in the same phases.
    """
    H = int(n_harmonics)
    P = k * T
    omega_b = 2.0 * math.pi / P  # the orbit's base frequency
    w_content = max([model.omega0] + [c.omega for c in track.components])
    breakpoints = traj.seg_t1[:-1]
    nodes, wts = metrics.quadrature_grid(breakpoints, t_sec, P, max(w_content, H * omega_b))
    st = traj.evaluate(nodes)
    names = ("u", "F", "z_acc", "dQ")
    Xall = metrics.harmonics_from_samples(np.vstack([getattr(st, n) for n in names]), nodes, wts, omega_b, H, P)
    X = dict(zip(names, Xall))
    rms_acc = metrics.rms(st.z_acc, wts, P)
    rms_dq = metrics.rms(st.dQ, wts, P)

    def signals(t):
        e = traj.evaluate(t)
        return np.vstack([e.z_acc, e.dQ, e.u])

    (peak_acc, peak_dq, peak_u), _ = metrics.peaks_abs(signals, breakpoints, t_sec, P, w_content)
    peak_acc, peak_dq, peak_u = float(peak_acc), float(peak_dq), float(peak_u)
    stick = traj.seg_phase == STICK
    lengths = traj.seg_t1 - traj.seg_t0
    stick_fraction = float(np.sum(lengths[stick]) / P)
    ints = np.column_stack([traj.seg_t0[stick], traj.seg_t1[stick]]) if np.any(stick) else np.zeros((0, 2))
    if locked:
        ints = np.array([[t_sec, t_sec + P]])
    elif len(ints) >= 2 and np.isclose(ints[0, 0], t_sec) and np.isclose(ints[-1, 1], t_sec + P):
        # a stick interval cut by the section: count it once
        ints = np.vstack([[ints[-1, 0], ints[0, 1] + P], ints[1:-1]])
    ints = ints[(ints[:, 1] - ints[:, 0]) > 0] if len(ints) else ints
    start = np.mod(omega_b * ints[:, 0], 2.0 * math.pi) if len(ints) else np.zeros(0)
    stick_phases = np.column_stack([start, start + omega_b * (ints[:, 1] - ints[:, 0])]) if len(ints) \
        else np.zeros((0, 2))
    ev = traj.events
    inside = ev.t < t_sec + P * (1 - 1e-9)  # the slip end closing the period is the section itself
    tr_t = list(ev.t[inside])
    tr_k = [k_ for k_, i in zip(ev.kind, inside) if i]
    if section_is_event and not locked:
        # the section itself is a slip end: it opens the list
        tr_t = [t_sec] + tr_t
        tr_k = [EV_STICK if traj.seg_phase[0] == STICK else EV_REVERSAL] + tr_k
    events = tuple(Event(omega_b * t_, _KINDS[k_]) for t_, k_ in zip(tr_t, tr_k))
    return PeriodicSolution(
        model=model,
        track=track,
        method=Method.SHOOTING,
        status=status,
        message=message,
        period_multiple=int(k),
        topology=_topology_of(traj, t_sec, P, locked),
        events=events,
        stick_intervals=stick_phases,
        stick_fraction=1.0 if locked else stick_fraction,
        u_harmonics=X["u"],
        F_harmonics=X["F"],
        acc_harmonics=X["z_acc"],
        dq_harmonics=X["dQ"],
        u1_amplitude=float(abs(X["u"][k])) if k <= H else math.nan,
        peak_u=peak_u,
        rms_acc=rms_acc,
        peak_acc=peak_acc,
        rms_dq=rms_dq,
        peak_dq=peak_dq,
        dq_over_q0=peak_dq / model.Q0,
        residual=float(residual),
        residual_norm=residual_norm,
        iterations=int(iterations),
        evaluations=int(evaluations),
        floquet=floquet,
        detail=ShootingDetail(traj, float(t_sec), float(P), bool(symmetric), int(periods_run),
                              int(rhs_evaluations)),
    )


def _reduce(model, track, T, k, t_sec, traj, opts, status, res, iters, was_sym, message, locked, floquet,
            periods_run, evaluations) -> PeriodicSolution:
    return solution_of_trajectory(model, track, T, k, t_sec, traj, opts.n_harmonics, status=status,
                                  message=message, residual=res, iterations=iters, evaluations=evaluations,
                                  locked=locked, floquet=floquet, symmetric=was_sym, periods_run=periods_run)


__all__ = ["SteadyOptions", "ShootingDetail", "steady_state", "find_attractors", "mirror_of", "SolverError",
           "EV_BREAKAWAY", "solution_of_trajectory"]

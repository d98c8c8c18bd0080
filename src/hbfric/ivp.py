"""The second, independent time-domain path: scipy ``solve_ivp`` with event functions.

This module owns a general-purpose integration of the stick/slip model that shares no
numerics with the closed-form solver of :mod:`hbfric.timedomain`: it serves
excitations without a closed form (any callable ``eta''(t)``) and cross-validates the
closed form in the tests and the benchmark. Same physics, same phase logic:

* **slip** in direction ``s = +-1``: ``M u'' + c u' + k u = -s mu_k N - M eta''(t)``
  is integrated with DOP853 (default ``rtol = 1e-12``, absolute tolerances
  ``rtol * (z_l, z_l omega_max)`` scaled to the lock zone). A terminal event
  ``s u' = 0`` (direction: falling) ends it.
* **stick** at ``u = u_s``: no state changes; a dummy ODE ``y' = 0`` is stepped so that
  ``solve_ivp`` samples the closed-form conditions ``mu_s N -+ (k u_s + M eta''(t))``
  as terminal events (breakaway when either reaches zero).
* At a slip end the next phase is decided exactly as in
  :func:`hbfric.timedomain.initial_phase`: stick if ``|k u + M eta''| < mu_s N``
  (or ``==`` with ``|k u + M eta''|`` decreasing), else slip in the direction of
  ``-(k u + M eta'')``.

The step is capped at a fraction of the shortest period (of ``omega0`` and of every
track component) so the step-wise sign test of the events does not jump over an
excursion longer than a step; unlike the closed-form path there is no certificate.

Public: :func:`simulate_ivp` -> :class:`IvpTrajectory` and :func:`steady_state_ivp`
-> :class:`hbfric.solution.PeriodicSolution` (periodic steady state by plain iteration
of the period map to a stated tolerance).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp

from .solution import PeriodicSolution, Status
from .errors import SolverError, ValidationError
from .model import Oscillator, Track
from .model import _finite as _check_real  # one rule for finite reals
from .timedomain import (
    EV_BREAKAWAY,
    EV_REVERSAL,
    EV_STICK,
    SLIP_NEG,
    SLIP_POS,
    STICK,
    Events,
    TrajectoryState,
)

__all__ = ["IvpTrajectory", "simulate_ivp", "steady_state_ivp"]

#: the residual norm of :func:`steady_state_ivp`
RESIDUAL_NORM_IVP = ("estimated distance to the fixed point of the stroboscopic map, "
                     "|x_n - x_(n-1)| rho / (1 - rho) in the scale (z_l, z_l omega)")


# ----------------------------------------------------------------------------------
# excitation
# ----------------------------------------------------------------------------------
def _track_functions(track: Track):
    """Scalar ``eta''(t)`` and ``eta'''(t)`` of a sum of sinusoids (plain floats: the
    integrator calls them one time at a time)."""
    comps = [(c.amp_m * c.omega**2, c.omega, c.phase_rad) for c in track.components]

    def edd(t):
        acc = 0.0
        for F, w, p in comps:
            acc -= F * math.sin(w * t + p)
        return acc

    def eddd(t):
        acc = 0.0
        for F, w, p in comps:
            acc -= F * w * math.cos(w * t + p)
        return acc

    return edd, eddd


def _decide(hold: float, hold_rate: float, v: float, FmuS: float) -> int:
    """Phase entered with velocity ``v`` and hold force ``h = k u + M eta''``: the rule
    of :func:`hbfric.timedomain.initial_phase`, restated for any excitation."""
    if v > 0:
        return SLIP_POS
    if v < 0:
        return SLIP_NEG
    if abs(hold) < FmuS:
        return STICK
    if abs(hold) == FmuS and hold * hold_rate < 0:
        return STICK  # on the boundary with |h| decreasing
    return SLIP_POS if hold < 0 else SLIP_NEG


# ----------------------------------------------------------------------------------
# the trajectory
# ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class IvpTrajectory:
    """Result of :func:`simulate_ivp`: segments, events and dense evaluation.

    Attributes
    ----------
    model, track : the inputs (with an ``eta_ddot`` override the override, not the
        track, drives the motion; the track then only fills ``eta`` in the output).
    t0, t_end : float
        Time span (s).
    seg_t0, seg_t1, seg_phase, seg_u0, seg_v0 : ndarray
        Segment starts and ends (s), phase labels (``0`` stick, ``+1``/``-1`` slip) and
        the state at each segment's start (m, m/s).
    events : :class:`hbfric.timedomain.Events`
        Event times, kinds (``"stick"``, ``"reversal"``, ``"breakaway"``), ``u`` at
        each event and the phase after it.
    stopped : bool
        The last segment is a stick that provably never ends
        (``k |u_s| + max |M eta''| < mu_s N``; only known for a :class:`Track` or
        when ``eta_ddot_bound`` is given).
    stop_time : float or None
    final_u, final_v : float
        State at ``t_end``.
    n_rhs : int
        Right-hand-side evaluations of the slip ODE (the cost measure).
    """

    model: Oscillator
    track: Track
    t0: float
    t_end: float
    seg_t0: np.ndarray
    seg_t1: np.ndarray
    seg_phase: np.ndarray
    seg_u0: np.ndarray
    seg_v0: np.ndarray
    events: Events
    stopped: bool
    stop_time: float | None
    final_u: float
    final_v: float
    n_rhs: int
    _dense: tuple = field(repr=False, default=())
    _edd: Callable = field(repr=False, default=None)

    @property
    def n_events(self) -> int:
        return len(self.events)

    def evaluate(self, t) -> TrajectoryState:
        """Dense output at the times ``t`` (s), as a
        :class:`hbfric.timedomain.TrajectoryState`.

        ``u, u'`` come from the integrator's dense output (DOP853's 7th-order
        interpolant) of each slip segment; ``u''`` from the equation of motion at that
        state, so ``F`` keeps its true jumps. ``eta`` is filled from the track (zero
        when the motion was driven by an ``eta_ddot`` override).
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        tol = 1e-12 * max(1.0, abs(self.t0), abs(self.t_end))
        if np.any(t < self.t0 - tol) or np.any(t > self.t_end + tol):
            raise ValidationError("t", "outside", f"must lie in [{self.t0}, {self.t_end}] s")
        idx = np.clip(np.searchsorted(self.seg_t1, t, side="left"), 0, len(self.seg_t0) - 1)
        M, k, c = self.model.M, self.model.k, self.model.c
        FmuK = self.model.kinetic_friction
        edd = np.array([self._edd(float(x)) for x in t])
        u = np.empty_like(t)
        v = np.zeros_like(t)
        F = np.empty_like(t)
        for j in np.unique(idx):
            sel = idx == j
            ph = int(self.seg_phase[j])
            if ph == STICK:
                u[sel] = self.seg_u0[j]
                F[sel] = -(k * self.seg_u0[j] + M * edd[sel])
            else:
                y = self._dense[j](t[sel])
                u[sel], v[sel] = y[0], y[1]
                F[sel] = ph * FmuK
        a = np.where(self.seg_phase[idx] == STICK, 0.0, (-F - c * v - k * u) / M - edd)
        z_acc = a + edd
        dQ = self.model.m * edd + M * z_acc
        eta = self.track.eta(t)
        return TrajectoryState(t, u, v, a, z_acc, F, dQ, self.seg_phase[idx].astype(int), eta, edd)




def simulate_ivp(
    model: Oscillator,
    track: Track,
    duration: float,
    *,
    u0: float = 0.0,
    v0: float = 0.0,
    t0: float = 0.0,
    rtol: float = 1e-12,
    max_events: int = 1_000_000,
    max_step_fraction: float = 1.0 / 32.0,
    eta_ddot: Callable[[float], float] | None = None,
    eta_dddot: Callable[[float], float] | None = None,
    eta_ddot_bound: float | None = None,
    omega_max: float | None = None,
) -> IvpTrajectory:
    """Integrate the stick/slip motion with ``solve_ivp`` (DOP853) and event functions.

    Parameters
    ----------
    model : Oscillator
    track : Track
        Track irregularity (flat for free vibration). Ignored for the motion when
        ``eta_ddot`` is given (still used for ``eta`` in the dense output).
    duration : float
        Length of the span (s), > 0.
    u0, v0, t0 : float
        Initial deflection (m), its rate (m/s) and the initial time (s).
    rtol : float
        Relative tolerance of DOP853, in ``[1e-13, 1e-3]``; the absolute tolerances
        are ``rtol * z_l`` on ``u`` and ``rtol * z_l * omega_max`` on ``u'``.
    max_events : int
        Stop with :class:`~hbfric.errors.SolverError` (``"max_events"``) beyond this.
    max_step_fraction : float
        Largest step as a fraction of the shortest period ``2 pi / omega_max``; it
        bounds how short an excursion of an event function may be before the
        step-wise sign test could miss it. In ``(0, 1]``.
    eta_ddot : callable, optional
        Override of the track acceleration: ``eta_ddot(t) -> float`` (m/s^2) for a
        scalar ``t``, any excitation (no closed form needed).
    eta_dddot : callable, optional
        Its derivative, used only to decide a slip end that lands exactly on the
        static-friction boundary; a central difference of ``eta_ddot`` otherwise.
    eta_ddot_bound : float, optional
        An upper bound of ``|eta''|`` for the override, to certify a final stop.
    omega_max : float, optional
        Highest angular frequency of the override (rad/s), for the step cap;
        ``omega0`` and the track's frequencies are always included.

    Returns
    -------
    IvpTrajectory

    Raises
    ------
    ValidationError
        A bad input (the message names it).
    SolverError
        ``"max_events"``, or ``"integration"`` when ``solve_ivp`` fails.
    """
    if not isinstance(model, Oscillator):
        raise ValidationError("model", model, "must be an hbfric.Oscillator")
    if not isinstance(track, Track):
        raise ValidationError("track", track, "must be an hbfric.Track")
    duration = _check_real("duration", duration)
    u0, v0, t0 = _check_real("u0", u0), _check_real("v0", v0), _check_real("t0", t0)
    if not duration > 0:
        raise ValidationError("duration", duration, "must be > 0 s")
    rtol = _check_real("rtol", rtol)
    if not 1e-13 <= rtol <= 1e-3:
        raise ValidationError("rtol", rtol, "must lie in [1e-13, 1e-3]")
    if int(max_events) != max_events or max_events < 1:
        raise ValidationError("max_events", max_events, "must be an integer >= 1")
    max_step_fraction = _check_real("max_step_fraction", max_step_fraction)
    if not 0 < max_step_fraction <= 1:
        raise ValidationError("max_step_fraction", max_step_fraction, "must lie in (0, 1]")
    if eta_ddot is not None and not callable(eta_ddot):
        raise ValidationError("eta_ddot", eta_ddot, "must be a callable eta_ddot(t) -> float")

    M, k, c = model.M, model.k, model.c
    FmuK = model.kinetic_friction
    # the static limit as the closed-form solver's stick decisions apply it (8 ulp above
    # mu_s N, see timedomain._Constants.FmuS_hold)
    FmuS = model.static_friction * (1.0 + 8.0 * np.finfo(float).eps)
    w02, cM = k / M, c / M
    w_list = [model.omega0] + [cc.omega for cc in track.components]
    if eta_ddot is None:
        edd, eddd = _track_functions(track)
        bound = sum(cc.amp_m * cc.omega**2 for cc in track.components)
    else:
        if omega_max is not None:
            w_list.append(_check_real("omega_max", omega_max))
        edd = lambda t: float(eta_ddot(t))  # noqa: E731
        if eta_dddot is not None:
            eddd = lambda t: float(eta_dddot(t))  # noqa: E731
        else:
            dt_fd = 1e-6 / max(w_list)
            eddd = lambda t: (float(eta_ddot(t + dt_fd)) - float(eta_ddot(t - dt_fd))) / (2 * dt_fd)  # noqa: E731
        bound = None if eta_ddot_bound is None else abs(_check_real("eta_ddot_bound", eta_ddot_bound))
    if eta_ddot is None:
        # the decisions use the closed-form solver's hold-force sum, bit for bit, so the
        # two paths take the same branch on a stick/slip boundary
        from .timedomain import _Constants

        _cst = _Constants(model, track)

        def hold(u_, t_):
            return _cst.hold_scalar(u_, t_)
    else:
        def hold(u_, t_):
            return k * u_ + M * edd(t_)
    w_max = max(w_list)
    h_max = 2.0 * math.pi / w_max * max_step_fraction
    zl = model.lock_zone
    atol = [rtol * zl, rtol * zl * w_max]
    t_end = t0 + duration

    def permanent(us):
        return bound is not None and abs(k * us) + M * bound < FmuS * (1.0 - 1e-12)

    seg_t0, seg_t1, seg_ph, seg_u0, seg_v0, dense = [], [], [], [], [], []
    ev_t, ev_kind, ev_u, ev_ph = [], [], [], []
    n_rhs = 0
    t, u, v = t0, u0, v0
    phase = _decide(hold(u, t), M * eddd(t), v, FmuS)
    stopped, stop_time = False, None
    final_u, final_v = u, v
    while True:
        start = t
        seg_t0.append(t)
        seg_ph.append(phase)
        seg_u0.append(u)
        if phase == STICK:
            seg_v0.append(0.0)
            dense.append(None)
            if permanent(u):
                seg_t1.append(t_end)
                stopped, stop_time = True, t
                final_u, final_v = u, 0.0
                break
            us = u
            ku = k * us

            def g_hi(tt, y, _s=start):  # mu_s N - h: reaches 0 when h = +mu_s N
                return FmuS - (ku + M * edd(tt)) if tt > _s else 1.0

            def g_lo(tt, y, _s=start):  # mu_s N + h: reaches 0 when h = -mu_s N
                return FmuS + (ku + M * edd(tt)) if tt > _s else 1.0

            for g in (g_hi, g_lo):
                g.terminal, g.direction = True, -1
            sol = solve_ivp(
                lambda tt, y: (0.0,), (t, t_end), [0.0], method="RK23",
                events=(g_hi, g_lo), max_step=h_max, rtol=1e-3, atol=1.0,
            )
            hits = [(float(te[0]), i) for i, te in enumerate(sol.t_events) if len(te)]
            if not hits:
                seg_t1.append(t_end)
                final_u, final_v = us, 0.0
                break
            t_new, _ = min(hits)
            seg_t1.append(t_new)
            hb = ku + M * edd(t_new)
            phase = SLIP_POS if hb < 0 else SLIP_NEG
            ev_t.append(t_new)
            ev_kind.append(EV_BREAKAWAY)
            ev_u.append(us)
            ev_ph.append(phase)
            t, v = t_new, 0.0
        else:
            s = phase
            seg_v0.append(v)
            r = -s * FmuK / M

            def rhs(tt, y):
                return (y[1], r - cM * y[1] - w02 * y[0] - edd(tt))

            def g_slip(tt, y, _s=start, _sg=s):  # s u' > 0 while slipping
                return _sg * y[1] if tt > _s else 1.0

            g_slip.terminal, g_slip.direction = True, -1
            sol = solve_ivp(
                rhs, (t, t_end), [u, v], method="DOP853", rtol=rtol, atol=atol,
                events=g_slip, dense_output=True, max_step=h_max,
            )
            if sol.status < 0:
                raise SolverError("integration", f"solve_ivp failed at t = {t:.9g} s: {sol.message}")
            n_rhs += int(sol.nfev)
            dense.append(sol.sol)
            if len(sol.t_events[0]) == 0:
                seg_t1.append(t_end)
                final_u, final_v = float(sol.y[0, -1]), float(sol.y[1, -1])
                break
            t_new = float(sol.t_events[0][0])
            u = float(sol.y_events[0][0][0])
            seg_t1.append(t_new)
            new_phase = _decide(hold(u, t_new), M * eddd(t_new), 0.0, FmuS)
            ev_t.append(t_new)
            ev_kind.append(EV_STICK if new_phase == STICK else EV_REVERSAL)
            ev_u.append(u)
            ev_ph.append(new_phase)
            t, v, phase = t_new, 0.0, new_phase
        if len(ev_t) > max_events:
            raise SolverError(
                "max_events",
                f"more than {max_events} events before t = {t:.6g} s (of {t0:.6g}..{t_end:.6g} s)",
                reached={"t": t, "u": u, "n_events": len(ev_t)},
            )
        if t >= t_end:
            final_u, final_v = u, v
            break

    events = Events(
        np.array(ev_t, dtype=float), tuple(ev_kind), np.array(ev_u, dtype=float), np.array(ev_ph, dtype=int)
    )
    return IvpTrajectory(
        model=model,
        track=track,
        t0=t0,
        t_end=t_end,
        seg_t0=np.array(seg_t0),
        seg_t1=np.array(seg_t1),
        seg_phase=np.array(seg_ph, dtype=int),
        seg_u0=np.array(seg_u0),
        seg_v0=np.array(seg_v0),
        events=events,
        stopped=stopped,
        stop_time=stop_time,
        final_u=final_u,
        final_v=final_v,
        n_rhs=n_rhs,
        _dense=tuple(dense),
        _edd=edd,
    )


# ----------------------------------------------------------------------------------
# periodic steady state by iteration
# ----------------------------------------------------------------------------------
def steady_state_ivp(
    model: Oscillator,
    track: Track,
    *,
    tol: float = 1e-10,
    max_periods: int = 2000,
    rtol: float = 1e-12,
    n_harmonics: int = 25,
    u0: float = 0.0,
    v0: float = 0.0,
) -> PeriodicSolution:
    """Periodic steady state by running :func:`simulate_ivp` period after period.

    The stroboscopic state ``x_n = (u, u')(n T)`` is iterated from ``(u0, v0)`` at
    ``t = 0`` until the estimated distance to the fixed point,
    ``|x_n - x_{n-1}| rho / (1 - rho)`` in the scale ``(z_l, z_l omega)``, is
    ``<= tol`` (``rho`` = ratio of successive changes, clipped to ``[0, 0.999]``; an
    exactly repeated state counts as converged). The metrics are then integrated over
    the last period with the piecewise Gauss-Legendre rules of :mod:`hbfric.metrics`.

    Parameters
    ----------
    model : Oscillator
    track : Track
        A primary harmonic plus optional components at integer multiples of it.
    tol : float
        Tolerance on the estimated scaled distance to the fixed point (> 0).
    max_periods : int
        Give up (status ``NOT_CONVERGED``) after this many periods.
    rtol : float
        Passed to :func:`simulate_ivp`.
    n_harmonics : int
        Harmonics ``H`` of ``u`` reported.
    u0, v0 : float
        Initial state at ``t = 0``.

    Returns
    -------
    PeriodicSolution
        Method ``SHOOTING``, status ``CONVERGED`` or ``NOT_CONVERGED``; ``residual`` the
        estimated scaled distance to the fixed point (:data:`RESIDUAL_NORM_IVP`);
        ``evaluations`` the periods simulated; no Floquet analysis (``floquet`` None);
        ``detail`` a :class:`hbfric.steady.ShootingDetail` over the last period, with
        ``rhs_evaluations`` the slip ODE's right-hand-side evaluations of all periods.
    """
    if not isinstance(track, Track) or track.is_flat:
        raise ValidationError("track", track, "a periodic steady state needs a track irregularity")
    tol = _check_real("tol", tol)
    if not tol > 0:
        raise ValidationError("tol", tol, "must be > 0")
    if int(max_periods) != max_periods or max_periods < 1:
        raise ValidationError("max_periods", max_periods, "must be an integer >= 1")
    f1 = track.primary.freq_hz
    for cc in track.components[1:]:
        ratio = cc.freq_hz / f1
        if abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise ValidationError("freq_hz", cc.freq_hz, f"must be an integer multiple of {f1!r} Hz")
    T = 1.0 / f1
    omega = 2.0 * math.pi * f1
    from .steady import solution_of_trajectory  # the metrics of an orbit period, as for the shooting path

    zl = model.lock_zone
    u, v = float(u0), float(v0)
    prev_change = None
    change = math.inf
    err = math.inf
    n_rhs = 0
    converged = False
    traj = None
    n = 0
    for n in range(1, max_periods + 1):
        traj = simulate_ivp(model, track, T, u0=u, v0=v, t0=(n - 1) * T, rtol=rtol)
        n_rhs += traj.n_rhs
        un, vn = traj.final_u, traj.final_v
        change = abs(un - u) / zl + abs(vn - v) / (zl * omega)
        if change == 0.0:
            err = 0.0
        elif prev_change is not None and prev_change > 0:
            rho = min(max(change / prev_change, 0.0), 0.999)
            err = change * rho / (1.0 - rho)
        else:
            err = math.inf
        prev_change = change
        u, v = un, vn
        if err <= tol:
            converged = True
            break
    # ``traj`` is the last period simulated: [(n-1) T, n T]
    msg = (
        f"converged after {n} periods (estimated error {err:.3g} <= {tol:.3g})"
        if converged
        else f"not converged after {n} periods (estimated error {err:.3g} > {tol:.3g})"
    )
    locked = len(traj.events) == 0 and bool(np.all(traj.seg_phase == STICK))
    return solution_of_trajectory(
        model, track, T, 1, traj.t0, traj, n_harmonics,
        status=Status.CONVERGED if converged else Status.NOT_CONVERGED, message=msg, residual=err,
        residual_norm=RESIDUAL_NORM_IVP, iterations=0, evaluations=n, locked=locked, periods_run=n,
        rhs_evaluations=n_rhs, section_is_event=False)

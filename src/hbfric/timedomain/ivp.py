"""The second, independent phase integrator: scipy ``solve_ivp`` with event functions.

This module integrates each phase of the stick/slip model numerically, sharing with
the closed form of :mod:`hbfric.timedomain.closed_form` only the switching rules and the
bookkeeping of the driver (:mod:`hbfric.timedomain.driver`), not its numerics: it
serves excitations without a closed form (any callable ``eta''(t)``) and cross-validates
the closed form in the tests and the benchmark.

* **slip** in direction ``s = +-1``: ``M u'' + c u' + k u = -s mu_k N - M eta''(t)``
  is integrated with DOP853 (default ``rtol = 1e-12``, absolute tolerances
  ``rtol * (z_l, z_l omega_max)`` scaled to the lock zone). A terminal event
  ``s u' = 0`` (direction: falling) ends it.
* **stick** at ``u = u_s``: no state changes; a dummy ODE ``y' = 0`` is stepped so that
  ``solve_ivp`` samples the conditions ``mu_s N -+ (k u_s + M eta''(t))`` as terminal
  events (breakaway when either reaches zero).
* The phase entered at a slip end is the driver's decision
  (:func:`hbfric.timedomain.driver.decide`): stick if ``|k u + M eta''| < mu_s N`` (or
  ``==`` with ``|k u + M eta''|`` decreasing), else slip in the direction of
  ``-(k u + M eta'')``.

The step is capped at a fraction of the shortest period (of ``omega0`` and of every
track component) so the step-wise sign test of the events does not jump over an
excursion longer than a step; unlike the closed-form path there is no certificate.

Public: :func:`simulate_ivp` -> :class:`hbfric.timedomain.driver.Trajectory` and
:func:`steady_state_ivp` -> :class:`hbfric.solution.PeriodicSolution` (periodic steady
state by plain iteration of the period map to a stated tolerance).
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp

from ..errors import SolverError, ValidationError
from ..model import Oscillator, Track
from ..model import finite_real as _check_real  # one rule for finite reals
from ..solution import PeriodicSolution, Status
from . import driver
from .driver import STICK, PhaseEnd, Trajectory
from .shooting import solution_of_trajectory

__all__ = ["SolveIvp", "simulate_ivp", "steady_state_ivp"]

#: the residual norm of :func:`steady_state_ivp`
RESIDUAL_NORM_IVP = ("estimated distance to the fixed point of the stroboscopic map, "
                     "|x_n - x_(n-1)| rho / (1 - rho) in the scale (z_l, z_l omega)")


# ----------------------------------------------------------------------------------
# excitation
# ----------------------------------------------------------------------------------
class _Excitation:
    """``eta''`` on arrays from the scalar function the integrator uses."""

    def __init__(self, edd: Callable[[float], float]):
        self.edd = edd

    def eta_ddot(self, t):
        return np.array([self.edd(float(x)) for x in np.atleast_1d(t)])


class _Piece:
    """One segment of the ``solve_ivp`` path: ``u, u'`` from DOP853's dense output of a
    slip (or constant at rest), ``u''`` from the equation of motion at that state."""

    __slots__ = ("model", "phase", "dense", "u_rest")

    def __init__(self, model: Oscillator, phase: int, dense=None, u_rest: float = 0.0):
        self.model, self.phase, self.dense, self.u_rest = model, int(phase), dense, u_rest

    def state(self, t, eta_ddot):
        m = self.model
        t = np.asarray(t, dtype=float)
        edd = np.asarray(eta_ddot, dtype=float)
        if self.dense is None:
            u, v = np.full(t.shape, self.u_rest), np.zeros(t.shape)
        else:
            y = self.dense(t)
            u, v = y[0], y[1]
        if self.phase == STICK:
            F = -(m.k * u + m.M * edd)
            return u, v, np.zeros(t.shape), F
        F = np.full(t.shape, self.phase * m.kinetic_friction)
        return u, v, (-F - m.c * v - m.k * u) / m.M - edd, F


class SolveIvp:
    """The ``solve_ivp`` phase integrator of :func:`hbfric.timedomain.driver.run`.

    Parameters
    ----------
    model, track : the inputs
    edd, eddd : callable
        ``eta''(t)`` and ``eta'''(t)`` for one float time (m/s^2, m/s^3).
    hold : callable
        ``hold(u, t) = k u + M eta''(t)`` as the decisions use it (N).
    bound : float or None
        An upper bound of ``|eta''|`` (to certify a final stop), ``None`` if unknown.
    rtol : float
        Relative tolerance of DOP853.
    w_max : float
        Highest angular frequency of the motion (rad/s): the absolute tolerances and
        the step cap.
    max_step_fraction : float
        Largest step as a fraction of ``2 pi / w_max``.
    """

    def __init__(self, model, track, edd, eddd, hold, bound, rtol, w_max, max_step_fraction):
        self.model, self.track = model, track
        self.edd, self.eddd, self._hold, self.bound = edd, eddd, hold, bound
        self.excitation = _Excitation(edd)
        # the static limit as the closed-form path applies it (mu_s N plus 8 ulp of rounding)
        self.static_limit = model.static_friction * (1.0 + 8.0 * np.finfo(float).eps)
        self.rtol = rtol
        zl = model.lock_zone
        self.atol = [rtol * zl, rtol * zl * w_max]
        self.h_max = 2.0 * math.pi / w_max * max_step_fraction
        self.rhs_evaluations = 0

    def hold(self, u: float, t: float) -> float:
        return self._hold(u, t)

    def hold_rate(self, t: float) -> float:
        return self.model.M * self.eddd(t)

    def permanent(self, u: float) -> bool:
        return self.bound is not None and abs(self.model.k * u) + self.model.M * self.bound < \
            self.static_limit * (1.0 - 1e-12)

    def stick(self, t: float, u: float, t_end: float) -> PhaseEnd:
        M, FmuS, edd, start = self.model.M, self.static_limit, self.edd, t
        ku = self.model.k * u

        def g_hi(tt, y):  # mu_s N - h: reaches 0 when h = +mu_s N
            return FmuS - (ku + M * edd(tt)) if tt > start else 1.0

        def g_lo(tt, y):  # mu_s N + h: reaches 0 when h = -mu_s N
            return FmuS + (ku + M * edd(tt)) if tt > start else 1.0

        for g in (g_hi, g_lo):
            g.terminal, g.direction = True, -1
        sol = solve_ivp(lambda tt, y: (0.0,), (t, t_end), [0.0], method="RK23", events=(g_hi, g_lo),
                        max_step=self.h_max, rtol=1e-3, atol=1.0)
        hits = [float(te[0]) for te in sol.t_events if len(te)]
        return PhaseEnd(min(hits) if hits else None, u, 0.0, _Piece(self.model, STICK, u_rest=u))

    def slip(self, t: float, u: float, v: float, s: int, t_end: float) -> PhaseEnd:
        m, edd, start = self.model, self.edd, t
        r = -s * m.kinetic_friction / m.M
        w02, cM = m.k / m.M, m.c / m.M

        def rhs(tt, y):
            return (y[1], r - cM * y[1] - w02 * y[0] - edd(tt))

        def g_slip(tt, y):  # s u' > 0 while slipping
            return s * y[1] if tt > start else 1.0

        g_slip.terminal, g_slip.direction = True, -1
        sol = solve_ivp(rhs, (t, t_end), [u, v], method="DOP853", rtol=self.rtol, atol=self.atol,
                        events=g_slip, dense_output=True, max_step=self.h_max)
        if sol.status < 0:
            raise SolverError("integration", f"solve_ivp failed at t = {t:.9g} s: {sol.message}")
        self.rhs_evaluations += int(sol.nfev)
        piece = _Piece(m, s, dense=sol.sol)
        if len(sol.t_events[0]) == 0:
            return PhaseEnd(None, float(sol.y[0, -1]), float(sol.y[1, -1]), piece)
        return PhaseEnd(float(sol.t_events[0][0]), float(sol.y_events[0][0][0]), 0.0, piece)

    def rest_piece(self, t: float, u: float, phase: int):
        return _Piece(self.model, phase, u_rest=u)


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
) -> Trajectory:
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
    Trajectory
        Its ``n_rhs`` counts the slip ODE's right-hand-side evaluations; ``stopped``
        is only known for a :class:`Track` or when ``eta_ddot_bound`` is given.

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

    k, M = model.k, model.M
    w_list = [model.omega0] + [cc.omega for cc in track.components]
    if eta_ddot is None:
        def edd(t):
            return track.displacement(t, 2)

        def eddd(t):
            return track.displacement(t, 3)

        bound = track.max_displacement(2)
        # the decisions use the closed-form path's hold-force sum (the model's
        # switching rule, bit for bit), so the two paths take the same branch on a
        # stick/slip boundary
        hold = _hold_sum(model, track)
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

        def hold(u_, t_):
            return k * u_ + M * edd(t_)
    integ = SolveIvp(model, track, edd, eddd, hold, bound, rtol, max(w_list), max_step_fraction)
    return driver.run(integ, t0, u0, v0, t0 + duration, int(max_events))


def _hold_sum(model: Oscillator, track: Track):
    """``k u + M eta''(t)`` for one time, from the track's scalar sum (the one the
    closed-form path decides with)."""
    k, M = model.k, model.M

    def hold(u, t):
        return k * u + M * track.displacement(float(t), 2)

    return hold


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
        ``detail`` a :class:`hbfric.timedomain.shooting.ShootingDetail` over the last period, with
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

"""Periodic steady state of the exact switching solver (shooting on an event map).

This module owns the time-domain periodic steady state under a periodic track: the
reference every harmonic-balance result is judged against.

Method. The Poincare section is a *slip end* (``u' = 0``), whose state is the pair
``x = (t_e, u_e)``; the map ``P`` integrates exactly (:func:`hbfric.timedomain.simulate`)
from ``(t_e, u_e, u' = 0)`` to the slip end nearest to ``t_e + T``. A periodic steady
state is a fixed point ``P(x) = x + (T, 0)``, found by Newton's method with a
finite-difference Jacobian after a short run-in from rest. For a single-harmonic track
the half-period map with the symmetry ``u(t + T/2) = -u(t)`` is solved first (half
the work); the result is always verified on the full period, and the full-period map
is solved when the symmetric orbit does not close. Convergence: the scaled residual
``|t' - t_e - T| / T + |u' - u_e| / z_l <= tol`` (default ``1e-11``). A locked
steady state (no event in a whole period, the suspension riding rigidly) is recognised
and returned as such. Failure to converge is reported in ``converged``/``message``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import metrics
from .errors import SolverError, ValidationError
from .validation import check_fields
from .model import Oscillator, Track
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
        Periods simulated from rest before Newton starts (doubled on each retry).
    max_run_in_periods : int
        Upper limit of the run-in.
    symmetric : bool or None
        Use the half-period symmetric map first. ``None``: when the track is a single
        harmonic.
    solver : SolverOptions
    """

    n_harmonics: int = 25
    tol: float = 1e-11
    max_newton: int = 25
    run_in_periods: int = 2
    max_run_in_periods: int = 1024
    symmetric: bool | None = None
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


@dataclass(frozen=True)
class SteadyState:
    """Result of :func:`steady_state`. SI units; times within one period.

    Attributes
    ----------
    model, track : inputs
    freq_hz, period, omega : excitation frequency (Hz), period ``T`` (s), ``2 pi / T``
    A : non-dimensional amplitude ``M omega^2 eta0 / (mu_s N)`` of the primary harmonic
    t_section : start of the reported period (s), a slip end (or 0 when locked)
    trajectory : :class:`~hbfric.timedomain.Trajectory` over ``[t_section, t_section + T]``
    u_harmonics, F_harmonics, acc_harmonics, dq_harmonics : complex arrays ``X_0..X_H``
        (convention of :mod:`hbfric.metrics`) of ``u`` (m), ``F`` (N), ``z''`` (m/s^2),
        ``dQ`` (N)
    u1_amplitude : ``|X_1|`` of ``u`` (m)
    rms_acc, peak_acc : rms and peak of ``z''`` (m/s^2)
    rms_dq, peak_dq : rms and peak of ``dQ`` (N)
    dq_over_q0 : ``peak_dq / Q0``
    peak_u : ``max |u|`` (m)
    stick_fraction : time stuck / T
    stick_intervals : ``(n, 2)`` array of ``[start, end]`` of each stick interval (s)
    transition_times, transition_kinds : the events of the period, from the section
        (s; ``omega t mod 2 pi`` gives the phase) and their kinds
    locked : True when the motion never slips (suspension locked)
    converged : bool; residual : final scaled residual; iterations : Newton iterations
    symmetric : whether the half-period symmetric map gave the solution
    message : what happened
    """

    model: Oscillator
    track: Track
    freq_hz: float
    period: float
    omega: float
    A: float
    t_section: float
    trajectory: Trajectory
    u_harmonics: np.ndarray
    F_harmonics: np.ndarray
    acc_harmonics: np.ndarray
    dq_harmonics: np.ndarray
    u1_amplitude: float
    rms_acc: float
    peak_acc: float
    rms_dq: float
    peak_dq: float
    dq_over_q0: float
    peak_u: float
    stick_fraction: float
    stick_intervals: np.ndarray
    transition_times: np.ndarray
    transition_kinds: tuple
    locked: bool
    converged: bool
    residual: float
    iterations: int
    symmetric: bool
    message: str

    @property
    def stick_intervals_per_period(self) -> int:
        return int(len(self.stick_intervals))

    @property
    def n_harmonics(self) -> int:
        return len(self.u_harmonics) - 1

    def summary(self) -> dict:
        """The scalar results as a JSON-ready dict (SI units in the key names)."""
        return {
            "freq_hz": self.freq_hz,
            "amp_m": self.track.primary.amp_m if self.track.primary else 0.0,
            "A": self.A,
            "rms_acc_m_s2": self.rms_acc,
            "peak_acc_m_s2": self.peak_acc,
            "rms_dq_N": self.rms_dq,
            "peak_dq_N": self.peak_dq,
            "dq_over_q0": self.dq_over_q0,
            "peak_u_m": self.peak_u,
            "u1_amplitude_m": self.u1_amplitude,
            "u1_phase_rad": float(np.angle(self.u_harmonics[1])),
            "stick_fraction": self.stick_fraction,
            "stick_intervals_per_period": self.stick_intervals_per_period,
            "transition_times_s": [float(x) for x in self.transition_times],
            "transition_phases_rad": [float((self.omega * x) % (2 * math.pi)) for x in self.transition_times],
            "transition_kinds": list(self.transition_kinds),
            "locked": self.locked,
            "converged": self.converged,
            "residual": self.residual,
            "iterations": self.iterations,
            "message": self.message,
        }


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
    """The event map ``(t_e, u_e) -> (t', u')`` over ``span`` periods, with sign ``sym``."""

    def __init__(self, model, track, T, span, sym, opts):
        self.model, self.track, self.T = model, track, T
        self.span, self.sym, self.opts = span, sym, opts
        self.zl = model.lock_zone

    def residual(self, x):
        te, ue = x
        target = te + self.span * self.T
        traj = simulate(self.model, self.track, (self.span + 0.25) * self.T, u0=ue, v0=0.0, t0=te, options=self.opts)
        ts, us = _slip_ends(traj)
        if len(ts) == 0:
            return None
        i = int(np.argmin(np.abs(ts - target)))
        return np.array([(ts[i] - target) / self.T, (us[i] - self.sym * ue) / self.zl])


def _newton(fmap: _Map, x0, tol, max_iter):
    """Damped Newton on the scaled event map: a forward-difference Jacobian, kept with
    Broyden updates while the residual falls twentyfold per step, refreshed otherwise."""
    x = np.array(x0, dtype=float)
    scale = np.array([fmap.T, fmap.zl])
    r = fmap.residual(x)
    if r is None:
        return x, math.inf, 0, False

    def fd_jacobian(x, r):
        # forward differences: an O(1e-8) relative Jacobian error only slows the
        # (otherwise quadratic) convergence to a contraction of ~1e-8 per step
        J = np.empty((2, 2))
        for j in range(2):
            dx = np.zeros(2)
            dx[j] = 1e-8 * scale[j]
            rp = fmap.residual(x + dx)
            if rp is None:
                return None
            J[:, j] = (rp - r) / dx[j] * scale[j]
        return J

    J = None
    for it in range(1, max_iter + 1):
        nr = float(np.sum(np.abs(r)))
        if nr <= tol:
            return x, nr, it - 1, True
        if J is None:
            J = fd_jacobian(x, r)
            if J is None:
                return x, nr, it, False
        try:
            dxs = np.linalg.solve(J, -r)  # scaled step
        except np.linalg.LinAlgError:
            return x, nr, it, False
        lam, accepted = 1.0, False
        for _ in range(12):
            xn = x + lam * dxs * scale
            rn = fmap.residual(xn)
            if rn is not None and float(np.sum(np.abs(rn))) < nr:
                accepted = True
                break
            lam *= 0.5
        if not accepted:
            return x, nr, it, False
        if lam == 1.0 and float(np.sum(np.abs(rn))) < 0.05 * nr:
            # fast contraction: keep the Jacobian with Broyden's rank-one update
            ds = dxs
            J = J + np.outer((rn - r) - J @ ds, ds) / float(ds @ ds)
        else:
            J = None  # slow progress: a fresh Jacobian next time
        x, r = xn, rn
    nr = float(np.sum(np.abs(r)))
    return x, nr, max_iter, nr <= tol


def steady_state(model: Oscillator, track: Track, options: SteadyOptions | None = None) -> SteadyState:
    """Exact periodic steady state of the stick/slip motion under a periodic track.

    Parameters
    ----------
    model : Oscillator
    track : Track
        A primary harmonic plus optional components at integer multiples of it.
    options : SteadyOptions, optional

    Returns
    -------
    SteadyState
        With ``converged`` False (and ``message`` saying why) when Newton did not reach
        ``options.tol``; its metrics are then those of the last iterate.

    Notes
    -----
    The metrics are exact integrals of the closed-form motion over one period (see
    :mod:`hbfric.metrics`)::

        rms_acc = sqrt((1/T) int_T z''^2 dt),   dQ = m eta'' + M z'',
        X_n = (2/T) int_T x e^{-i n omega t} dt.
    """
    opts = options or SteadyOptions()
    if not isinstance(model, Oscillator):
        raise ValidationError("model", model, "must be an hbfric.Oscillator")
    if not isinstance(track, Track):
        raise ValidationError("track", track, "must be an hbfric.Track")
    T = _period_of(track)
    sym_default = len(track.components) == 1
    use_sym = sym_default if opts.symmetric is None else bool(opts.symmetric)

    n_run = opts.run_in_periods
    message = ""
    result = None
    x_dh = _den_hartog_section(model, track) if use_sym else None
    if x_dh is not None:
        # a non-stop orbit exists in closed form: start Newton on it (no run-in); the
        # exact event map decides, and any failure falls back to the run-in below
        result, _ = _solve_from(x_dh, model, track, T, use_sym, opts, "")
    while result is None:
        run = simulate(model, track, n_run * T, options=opts.solver)
        last = run.events.t > run.t_end - T
        if not np.any(last) and run.seg_phase[-1] == STICK:
            # no event over the last whole period and stuck: the locked steady state
            result = ("locked", run.t_end - T, run.final_u, 0.0, 0, True, False, None)
            break
        ts, us = _slip_ends(run)
        if len(ts) == 0:
            message = f"no slip end within {n_run} periods"
        else:
            result, message = _solve_from((ts[-1], us[-1]), model, track, T, use_sym, opts, message)
            if result is None:
                # Newton can fail where the map is ill-conditioned (a breakaway grazing the
                # forcing's maximum just above A = 1); the run-in itself may have settled:
                # accept it when its last slip end repeats one period earlier to tol
                prev = np.flatnonzero(np.abs(ts - (ts[-1] - T)) < 0.25 * T)
                if prev.size:
                    j = int(prev[np.argmin(np.abs(ts[prev] - (ts[-1] - T)))])
                    rres = abs(ts[-1] - ts[j] - T) / T + abs(us[-1] - us[j]) / model.lock_zone
                    if rres <= opts.tol:
                        traj = simulate(model, track, T, u0=us[-1], v0=0.0, t0=ts[-1], options=opts.solver)
                        result = ("slip", ts[-1], us[-1], rres, 0, True, False, traj)
                        message = "run-in settled"
            if result is not None:
                break
        growth = _growth(run, T)
        if growth is not None or n_run * 2 > opts.max_run_in_periods:
            if growth is not None:
                message = growth
            # report the run-in's last period as the unconverged answer
            ts, us = _slip_ends(run)
            t_sec = ts[-1] - T if len(ts) else run.t_end - T
            t_sec = max(t_sec, run.t0)
            result = ("fail", t_sec, None, math.inf, 0, False, False, None)
            message = message or "no convergence"
            break
        n_run *= 2
    kind, t_sec, u_sec, res, iters, conv, was_sym, traj = result
    if kind == "locked":
        traj = simulate(model, track, T, u0=u_sec, v0=0.0, t0=t_sec, options=opts.solver)
        message = "locked: the suspension does not slip (A <= 1 or enough static friction)"
    elif kind == "fail":
        traj = simulate(model, track, T, u0=float(run.evaluate([t_sec]).u[0]),
                        v0=float(run.evaluate([t_sec]).v[0]), t0=t_sec, options=opts.solver)
        if not message.startswith("unbounded"):
            message = f"not converged within {n_run} periods of run-in: {message}"
    else:
        message = (f"converged ({'half-period symmetric' if was_sym else 'full-period'} map)" if message !=
                   "run-in settled" else f"converged (the run-in settled to {res:.2g})")
    return _reduce(model, track, T, t_sec, traj, opts, conv, res, iters, was_sym, message, kind == "locked")


def _solve_from(x0, model, track, T, use_sym, opts, message):
    """Newton on the event map from the section guess ``x0 = (t_e, u_e)`` (the half-period
    symmetric map first when ``use_sym``), verified on the full period. Returns
    ``(result, message)`` with ``result`` ``None`` on failure."""
    attempts = ([(0.5, -1.0)] if use_sym else []) + [(1.0, 1.0)]
    for span, sgn in attempts:
        fmap = _Map(model, track, T, span, sgn, opts.solver)
        x, res, it, ok = _newton(fmap, x0, opts.tol, opts.max_newton)
        if ok:
            # verify on the full period: the state after exactly T must be the section
            # state (u_e, u' = 0)
            traj = simulate(model, track, T, u0=x[1], v0=0.0, t0=x[0], options=opts.solver)
            fres = abs(traj.final_u - x[1]) / model.lock_zone + abs(traj.final_v) / (
                2 * math.pi / T * model.lock_zone
            )
            if fres <= max(opts.tol, 10 * res) * 10:
                return ("slip", x[0], x[1], max(fres, res), it, True, span == 0.5, traj), message
            message = f"symmetric orbit does not close on the full period (residual {fres:.3g})"
        else:
            message = f"Newton did not converge: residual {res:.3g} after {it} iterations"
    return None, message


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


def _growth(run: Trajectory, T: float):
    """A message when the run-in's amplitude grows without sign of levelling off
    (resonance with too little friction: no finite steady state), else ``None``.

    Criterion: over at least 16 periods, the peak ``|u|`` of each period increases
    monotonically and the last is more than twice the one a third of the way in.
    """
    n = int(round((run.t_end - run.t0) / T))
    if n < 16:
        return None
    ev = run.events
    peaks = []
    for i in range(n):
        sel = (ev.t >= run.t0 + i * T) & (ev.t < run.t0 + (i + 1) * T)
        peaks.append(float(np.max(np.abs(ev.u[sel]))) if np.any(sel) else 0.0)
    tail = np.array(peaks[n // 3:])
    if tail.size >= 4 and np.all(np.diff(tail) > 0) and tail[-1] > 2.0 * tail[0] > 0:
        rate = (tail[-1] - tail[0]) / ((tail.size - 1) * T)
        return (f"unbounded response: the peak |u| grows from {tail[0]:.3g} m to {tail[-1]:.3g} m over "
                f"{tail.size - 1} periods ({rate:.3g} m/s) with no sign of a steady state "
                f"(at resonance, too little friction to bound the motion)")
    return None


def _reduce(model, track, T, t_sec, traj, opts, conv, res, iters, was_sym, message, locked) -> SteadyState:
    H = opts.n_harmonics
    omega = 2.0 * math.pi / T
    w_content = max([model.omega0] + [c.omega for c in track.components])
    breakpoints = traj.seg_t1[:-1]
    nodes, wts = metrics.quadrature_grid(breakpoints, t_sec, T, max(w_content, H * omega))
    st = traj.evaluate(nodes)
    names = ("u", "F", "z_acc", "dQ")
    Xall = metrics.harmonics_from_samples(np.vstack([getattr(st, k) for k in names]), nodes, wts, omega, H, T)
    X = dict(zip(names, Xall))
    rms_acc = metrics.rms(st.z_acc, wts, T)
    rms_dq = metrics.rms(st.dQ, wts, T)
    def signals(t):
        e = traj.evaluate(t)
        return np.vstack([e.z_acc, e.dQ, e.u])

    (peak_acc, peak_dq, peak_u), _ = metrics.peaks_abs(signals, breakpoints, t_sec, T, w_content)
    peak_acc, peak_dq, peak_u = float(peak_acc), float(peak_dq), float(peak_u)
    stick = traj.seg_phase == STICK
    lengths = traj.seg_t1 - traj.seg_t0
    stick_fraction = float(np.sum(lengths[stick]) / T)
    ints = np.column_stack([traj.seg_t0[stick], traj.seg_t1[stick]]) if np.any(stick) else np.zeros((0, 2))
    if locked:
        ints = np.array([[t_sec, t_sec + T]])
    elif len(ints) >= 2 and np.isclose(ints[0, 0], t_sec) and np.isclose(ints[-1, 1], t_sec + T):
        # a stick interval cut by the section: count it once
        ints = np.vstack([[ints[-1, 0], ints[0, 1] + T], ints[1:-1]])
    ints = ints[(ints[:, 1] - ints[:, 0]) > 0] if len(ints) else ints
    ev = traj.events
    inside = ev.t < t_sec + T * (1 - 1e-9)  # the slip end closing the period is the section itself
    tr_t, tr_k = ev.t[inside], tuple(k for k, i in zip(ev.kind, inside) if i)
    if not locked:
        # the section itself is a slip end: it opens the list
        tr_t = np.concatenate(([t_sec], tr_t))
        tr_k = ("stick" if traj.seg_phase[0] == STICK else "reversal",) + tr_k
    A = model.amplitude_ratio(track.primary.amp_m, track.primary.freq_hz)
    return SteadyState(
        model=model,
        track=track,
        freq_hz=1.0 / T,
        period=T,
        omega=omega,
        A=A,
        t_section=t_sec,
        trajectory=traj,
        u_harmonics=X["u"],
        F_harmonics=X["F"],
        acc_harmonics=X["z_acc"],
        dq_harmonics=X["dQ"],
        u1_amplitude=float(abs(X["u"][1])),
        rms_acc=rms_acc,
        peak_acc=peak_acc,
        rms_dq=rms_dq,
        peak_dq=peak_dq,
        dq_over_q0=peak_dq / model.Q0,
        peak_u=peak_u,
        stick_fraction=1.0 if locked else stick_fraction,
        stick_intervals=ints,
        transition_times=tr_t,
        transition_kinds=tr_k,
        locked=locked,
        converged=conv,
        residual=float(res),
        iterations=int(iters),
        symmetric=was_sym,
        message=message,
    )


__all__ = ["SteadyOptions", "SteadyState", "steady_state", "SolverError", "EV_BREAKAWAY"]

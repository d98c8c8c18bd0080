r"""The exact branch: continuation of the time-domain periodic orbit by shooting.

The section is a slip end (``u' = 0``) at time ``t_e`` and deflection ``u_e``; the period
map ``P`` integrates the exact event-driven motion (:func:`hbfric.timedomain.simulate`)
from ``(t_e, u_e, u' = 0)`` to the slip end nearest ``t_e + k T``. A periodic orbit is
a zero of (:class:`ShootingProblem`)::

    R(z, lambda) = [omega (t' - t_e) - 2 pi k,  (u' - u_e) / z_l],
    z = (phi_e, x_e) = (omega t_e, u_e / z_l),

with ``omega = 2 pi f(lambda)`` the excitation and ``z_l`` the lock zone.
``dR/dz`` is exact: the variation of the closed-form phases with the saltation
matrices of the events (:meth:`hbfric.stability.LinearPart.variation`), with
``Phi`` the variation from ``t_e+`` to ``t'-`` and ``a+``, ``a-`` the accelerations after
the start and before the end::

    dt' = -(Phi [du_e, -a+ dt_e])_v / a-,    du' = (Phi [du_e, -a+ dt_e])_u.

``dR/dlambda`` is a central difference of ``R`` in ``lambda`` at fixed ``z`` (two more
runs of the map). The branch follows this system with the generic predictor-corrector
(:func:`hbfric.continuation.algorithm.follow`); the exact solver changes topology by
itself, so the shooting branch needs no topology monitors, and every point is recorded
from its orbit as a :class:`~hbfric.solution.PeriodicSolution` (metrics by the exact
per-segment quadrature of :mod:`hbfric.metrics`, multipliers from the exact monodromy).
A locked orbit has no slip end: the branch stops where the motion locks.
"""

from __future__ import annotations

import math
import time

import numpy as np

from .. import stability
from ..timedomain import solution_of_trajectory, steady_state
from ..errors import SolverError, ValidationError
from ..model import Oscillator
from ..solution import PeriodicSolution, Status
from ..timedomain import SolverOptions, simulate
from . import algorithm
from .branch import Branch, SpecialPoint, row_of
from .lenses import ParameterLens
from .options import ContinuationOptions
from .problem import Timers

__all__ = ["ShootingProblem", "continue_shooting"]

TWO_PI = 2.0 * math.pi
_SLIP_ENDS = ("stick", "reversal")

#: what the residual of the shooting branch measures
RESIDUAL_NORM = "max-norm of [omega (t' - t_e) - 2 pi k, (u' - u_e) / z_l]"

#: the relative step of the central difference ``dR/dlambda`` (of the parameter's range)
LAMBDA_STEP = 1e-6


class ShootingProblem:
    """The period map of the exact time domain along a lens (module docstring).

    Parameters
    ----------
    model : Oscillator
    lens : ParameterLens
    lam_scale : float
        The range of ``lambda`` (its weight in the arclength norm is ``1/lam_scale``).
    tol : float
        Max-norm of ``R`` accepted (``R`` is in rad and lock zones).
    harmonics : int
        ``H`` of the recorded harmonics.
    solver : SolverOptions, optional
    """

    def __init__(self, model: Oscillator, lens: ParameterLens, lam_scale: float, tol: float = 1e-11,
                 harmonics: int = 25, solver: SolverOptions | None = None, timers: Timers | None = None):
        self.model, self.lens = model, lens
        self.lam_scale = max(abs(float(lam_scale)), 1e-12)
        self.tol, self.harmonics = float(tol), int(harmonics)
        self.solver = solver or SolverOptions()
        self.timers = timers or Timers()
        self.k = 1
        self.zl = model.lock_zone
        self.map_runs = 0
        self._linear = {}

    # ------------------------------------------------------------- the map
    def _run(self, z, lam):
        """The orbit from the section ``z`` at ``lambda``: ``(track, omega, t_e, u_e,
        trajectory, index of the closing slip end)`` or ``None`` (no slip end)."""
        track = self.lens.track(lam)
        if track.is_flat:
            return None
        omega = track.primary.omega
        T = TWO_PI / omega
        te, ue = float(z[0]) / omega, float(z[1]) * self.zl
        try:
            traj = simulate(self.model, track, (self.k + 0.25) * T, u0=ue, v0=0.0, t0=te, options=self.solver)
        except (SolverError, ValidationError):
            return None
        self.map_runs += 1
        ev = traj.events
        keep = np.flatnonzero([k in _SLIP_ENDS for k in ev.kind])
        if len(keep) == 0:
            return None
        target = te + self.k * T
        i = int(keep[np.argmin(np.abs(ev.t[keep] - target))])
        return track, omega, te, ue, traj, i

    def residual(self, z, lam):
        run = self._run(z, lam)
        if run is None:
            return np.full(2, np.nan)
        track, omega, te, ue, traj, i = run
        t1, u1 = float(traj.events.t[i]), float(traj.events.u[i])
        return np.array([omega * (t1 - te) - TWO_PI * self.k, (u1 - ue) / self.zl])

    def _jz(self, run):
        track, omega, te, ue, traj, i = run
        t1, u1 = float(traj.events.t[i]), float(traj.events.u[i])
        segs = stability.segments_of_trajectory(traj, te, t1 - te)
        key = tuple((c.amp_m, c.freq_hz, c.phase_rad) for c in track.components)
        lin = self._linear.get(key)
        if lin is None:
            self._linear = {key: stability.LinearPart(self.model, track)}
            lin = self._linear[key]
        Phi = lin.variation(segs) if segs else np.full((2, 2), np.nan)
        a_plus = lin.acceleration_at_rest(ue, te, segs[0].phase) if segs else 0.0
        a_minus = lin.acceleration_at_rest(u1, t1, segs[-1].phase) if segs else 0.0
        if a_minus == 0.0 or not np.all(np.isfinite(Phi)):
            return np.full((2, 2), np.nan)  # a grazing slip end: the map is not differentiable
        dt_du, dt_dt = -Phi[1, 0] / a_minus, Phi[1, 1] * a_plus / a_minus
        du_du, du_dt = Phi[0, 0], -Phi[0, 1] * a_plus
        zl = self.zl
        # in z = (omega t_e, u_e / z_l)
        return np.array([[dt_dt - 1.0, omega * zl * dt_du], [du_dt / (omega * zl), du_du - 1.0]])

    def jacobians(self, z, lam):
        """``R``, the exact ``dR/dz`` and the central difference ``dR/dlambda``."""
        run = self._run(z, lam)
        if run is None:
            nan = np.full(2, np.nan)
            return nan, np.full((2, 2), np.nan), nan
        track, omega, te, ue, traj, i = run
        t1, u1 = float(traj.events.t[i]), float(traj.events.u[i])
        r = np.array([omega * (t1 - te) - TWO_PI * self.k, (u1 - ue) / self.zl])
        h = LAMBDA_STEP * self.lam_scale
        dl = (self.residual(z, lam + h) - self.residual(z, lam - h)) / (2 * h)
        return r, self._jz(run), dl

    def scale(self):
        return np.array([1.0, 1.0, 1.0 / self.lam_scale])

    def tolerance(self, z, lam) -> float:
        return self.tol

    def correct(self, z, lam, max_iter: int = 25):
        """Newton at fixed ``lambda`` with the exact ``dR/dz``; returns ``(z, converged)``."""
        z = np.array(z, float)
        for _ in range(max_iter):
            run = self._run(z, lam)
            if run is None:
                return z, False
            r = self.residual(z, lam)
            if np.max(np.abs(r)) <= self.tol:
                return z, True
            J = self._jz(run)
            try:
                z = z - np.linalg.solve(J, r)
            except np.linalg.LinAlgError:
                return z, False
        return z, bool(np.max(np.abs(self.residual(z, lam))) <= self.tol)

    def monitors(self, z, lam):
        """None: the exact solver changes topology by itself."""
        return np.zeros(0)

    def floquet(self, z, lam):
        run = self._run(z, lam)
        if run is None:
            return None
        track, omega, te, ue, traj, i = run
        return stability.floquet_of_trajectory(traj, te, TWO_PI * self.k / omega)

    # -------------------------------------------------------------- record
    def record(self, z, lam, iterations: int = 0, residual: float = 0.0) -> PeriodicSolution:
        """The orbit through the section ``z`` as a :class:`PeriodicSolution`
        (:func:`hbfric.timedomain.solution_of_trajectory`: exact per-segment quadratures of
        the closed-form motion over one period), with the multipliers of the exact
        monodromy."""
        t0 = time.perf_counter()
        track = self.lens.track(lam)
        omega = track.primary.omega
        T = TWO_PI / omega
        P = self.k * T
        te, ue = float(z[0]) / omega, float(z[1]) * self.zl
        traj = simulate(self.model, track, P, u0=ue, v0=0.0, t0=te, options=self.solver)
        fl = stability.floquet_of_trajectory(traj, te, P)
        sol = solution_of_trajectory(
            self.model, track, T, self.k, te, traj, self.harmonics, status=Status.CONVERGED,
            message="continued by shooting", residual=float(residual), residual_norm=RESIDUAL_NORM,
            iterations=int(iterations), evaluations=int(iterations), floquet=fl)
        self.timers.metrics += time.perf_counter() - t0
        return sol


def section_of(prob: ShootingProblem, ss: PeriodicSolution, lam: float):
    """The section ``z`` of an exact steady state (a time-domain solution with its
    :class:`~hbfric.timedomain.ShootingDetail`), corrected by the problem's Newton at
    ``lambda``; returns ``(z, converged)``. Raises SolverError when the state does not
    move or is not of period 1."""
    if not ss.success or ss.locked or int(ss.period_multiple) != 1:
        raise SolverError(f"no moving period-1 steady state to start the shooting branch at {prob.lens.name} = "
                          f"{lam:.6g}: {ss.message}")
    d = ss.detail
    omega = prob.lens.track(lam).primary.omega
    u_sec = float(d.trajectory.evaluate([d.t_section]).u[0])
    return prob.correct([omega * d.t_section, u_sec / prob.model.lock_zone], lam)


def continue_shooting(model: Oscillator, lens: ParameterLens, lam_from: float, lam_to: float,
                      options: ContinuationOptions | None = None, progress=None) -> Branch:
    """The exact branch along ``lens`` from ``lam_from`` to ``lam_to`` by shooting.

    Seeded from the exact steady state from rest at ``lam_from`` (a slip end of its
    orbit is the section), followed by the generic predictor-corrector through folds
    and topology changes (which the exact solver makes by itself); stops where the
    motion locks (no slip end), at the end of the range, or with ``"minimum step"``.
    """
    opts = options or ContinuationOptions()
    t_start = time.perf_counter()
    timers = Timers()
    prob = ShootingProblem(model, lens, lam_to - lam_from, opts.hb.tol, opts.hb.harmonics, timers=timers)
    z0, ok = section_of(prob, steady_state(model, lens.track(lam_from)), lam_from)
    if not ok:
        raise SolverError(f"the shooting Newton does not converge at {lens.name} = {lam_from:.6g}")
    rows = []

    def on_point(y, t):
        t0 = time.perf_counter()
        sol = prob.record(y[:2], y[2])
        rows.append(row_of(sol))
        timers.record += time.perf_counter() - t0
        if progress:
            progress(len(rows), y[2])
        return None

    on_point(np.concatenate([z0, [lam_from]]), None)
    ao = algorithm.ArclengthOptions(step=opts.step_control(),
                                    max_corrector=opts.max_corrector, max_points=opts.max_points,
                                    max_parameter_step=opts.max_parameter_step)
    tc = time.perf_counter()
    curve = algorithm.follow(prob, z0, lam_from, lam_to, ao, on_point=on_point)
    timers.corrector += time.perf_counter() - tc - timers.record
    special = [SpecialPoint("fold", float(yf[2]), float(lens.A(yf[2])), "turning point of the exact branch")
               for yf in curve.folds]
    if curve.stop == "end of range":
        special.append(SpecialPoint("end", float(curve.lam[-1]), float(lens.A(curve.lam[-1])), "end of range"))
    from .branch import COLUMNS, named_columns

    cols = {k: np.array([r[k] for r in rows], dtype=object if k == "topology" else None) for k in COLUMNS}
    cols.update(named_columns(rows))
    cols["stable"] = np.array([bool(r["stable"]) for r in rows], dtype=bool)
    for r, it in zip(rows, curve.evaluations):
        r["iterations"] = it
    cols["iterations"] = np.array(curve.evaluations[:len(rows)])
    timing = {"total": time.perf_counter() - t_start}
    timing.update(timers.as_dict())
    meta = {"model": model.as_dict(), "base_track": lens.base.as_list(), "options": opts.flat(),
            "range": [lam_from, lam_to], "timing_s": timing, "method": "shooting", "map_runs": prob.map_runs,
            "period_multiple": 1}
    return Branch(parameter=lens.name, columns=cols, event_tau=tuple(r["_events"] for r in rows),
                  event_kind=tuple(r["_kinds"] for r in rows), u_harmonics=np.array([r["_uh"] for r in rows]),
                  special=tuple(special), stop_reason=curve.stop, message=curve.message or curve.stop, meta=meta,
                  floquet_multipliers=np.array([r["_mult"] for r in rows], complex).reshape(len(rows), 2))

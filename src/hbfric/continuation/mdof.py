r"""Continuation of a multi-DOF structure's DLFT balance through the generic algorithm.

:class:`StructureDLFTProblem` is a :class:`~hbfric.continuation.problem.ContinuationProblem`:
the N-DOF DLFT balance (:class:`hbfric.harmonic_balance.StructureDLFTBalance`) along a
parameter lens (amplitude ``A`` or frequency, :mod:`~hbfric.continuation.lenses`)::

    R(z, lambda) = R_DLFT(z; track(lambda)),   z = per contact the harmonics of g_j / z_l_j,

``dR/dz`` exact (casadi), ``dR/dlambda`` a central difference of ``R`` in ``lambda`` at
fixed ``z`` (two residuals and two linear parts; the piecewise-smooth sampled law has
no derivative in ``lambda`` at a switching sample, and the difference only steers the
predictor and the bordered Newton). The branch is followed by the generic
pseudo-arclength predictor-corrector (:func:`hbfric.continuation.algorithm.follow`), as
the 1-DOF's branches.

The DLFT assumes no topology, so the branch passes through the topology changes of
every contact by itself (and through the locked stretch, where ``z = 0`` balances: a
contact stuck in every sample cell is pinned at rest). The changes are read off the
recorded points: where a contact's :class:`~hbfric.solution.Topology` differs between
two consecutive points, the change is located by bisection in ``lambda`` (pointwise
corrections, :data:`LOCATE_HALVINGS` halvings) and recorded as a ``"topology change"``
special point naming the contact. ``monitors`` are the contacts' stick fractions.

Stability: every recorded point carries the Floquet multipliers of its orbit, the
exact N-DOF monodromy along the DLFT's events
(:func:`hbfric.harmonic_balance.mdof.dlft.floquet_of_structure_dlft`; they carry the
error of the DLFT's event instants). Stability changes along the branch are recorded as
special points of the kind the critical multiplier suggests (real positive ``"fold"``,
real negative ``"period-doubling"``, complex ``"neimark-sacker"``) at the first point
past the crossing (not located).
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..errors import SolverError, ValidationError
from ..harmonic_balance import DLFTOptions, StructureDLFTBalance, solve_structure_dlft
from ..model import Track
from ..solution import PeriodicSolution
from ..structure import Structure
from . import algorithm
from .branch import COLUMNS, Branch, SpecialPoint, row_of
from .lenses import AmplitudeLens, FrequencyLens, ParameterLens, frequency_branch_track
from .options import ContinuationOptions
from .problem import Timers

__all__ = ["StructureDLFTProblem", "continue_structure", "continue_structure_amplitude",
           "continue_structure_frequency"]

#: relative step (of the parameter's range) of the central difference dR/dlambda
LAMBDA_STEP = 1e-7
#: halvings of the parameter interval when locating a contact's topology change
LOCATE_HALVINGS = 12
#: steps of the scan for the end of a locked stretch
LOCK_SCAN = 400
#: bound on the followed stretches of one branch (each ends where every contact locks,
#: or at a jump of the sampled balance)
MAX_SEGMENTS = 16
#: the restart distance past a jump of the DLFT branch (fraction of the range)
JUMP_STEP = 2e-3


class StructureDLFTProblem:
    """The N-DOF DLFT along a lens (module docstring).

    Parameters
    ----------
    structure : Structure
    lens : ParameterLens
        Built on the structure (its ``amplitude_ratio``) and a base track.
    options : DLFTOptions
    lam_scale : float
        The range of ``lambda`` (its weight in the arclength norm is ``1 / lam_scale``).
    """

    def __init__(self, structure: Structure, lens: ParameterLens, options: DLFTOptions, lam_scale: float,
                 timers: Timers | None = None):
        self.structure, self.lens, self.options = structure, lens, options
        self.lam_scale = max(abs(float(lam_scale)), 1e-12)
        self.timers = timers or Timers()
        self.balance = StructureDLFTBalance(structure, options, lens.base)
        self.timers.build += self.balance.build_time_s

    def _track(self, lam):
        return self.lens.track(float(lam))

    def jacobians(self, z, lam):
        """``R``, the exact ``dR/dz`` and the central difference ``dR/dlambda``."""
        r, Jz = self.balance.residual_and_jacobian(z, self._track(lam))
        h = LAMBDA_STEP * self.lam_scale
        dl = (self.balance.residual(z, self._track(lam + h)) - self.balance.residual(z, self._track(lam - h))) / (2 * h)
        self.timers.jacobian_evals += 1
        return r, Jz, dl

    def residual(self, z, lam):
        return self.balance.residual(z, self._track(lam))

    def scale(self):
        """Weights of ``(z, lambda)``: harmonics in lock zones, ``lambda`` over its range."""
        return np.concatenate([np.ones(self.balance.n_unknowns), [1.0 / self.lam_scale]])

    def tolerance(self, z, lam) -> float:
        return self.options.tol

    def correct(self, z, lam):
        """Newton (the DLFT's solver) at fixed ``lambda``; returns ``(z, converged)``."""
        zc, _, ok, _, _ = self.balance.solve(z, self._track(lam))
        return zc, ok

    def monitors(self, z, lam):
        """Each contact's stick fraction at ``(z, lambda)`` (0: pure slip, 1: locked)."""
        sol = self.record(z, lam)
        return np.array([c.stick_fraction for c in sol.response.contacts])

    def floquet(self, z, lam):
        """The Floquet analysis of the DLFT orbit at ``(z, lambda)`` (module docstring)."""
        t0 = time.perf_counter()
        fl = self.record(z, lam).floquet
        self.timers.stability += time.perf_counter() - t0
        self.timers.stability_evals += 1
        return fl

    def record(self, z, lam, iterations: int = 0, residual: float | None = None) -> PeriodicSolution:
        """The point as a :class:`PeriodicSolution` (every DOF, contact and wheel)."""
        t0 = time.perf_counter()
        track = self._track(lam)
        if residual is None:
            residual = float(np.max(np.abs(self.residual(z, lam))))
        sol = self.balance.solution(z, track, residual=residual, iterations=iterations,
                                    converged=residual <= 10 * self.options.tol, message="continued (N-DOF DLFT)")
        self.timers.metrics += time.perf_counter() - t0
        return sol


def _labels(sol: PeriodicSolution) -> tuple:
    return tuple(c.topology.label for c in sol.response.contacts)


def _locate(prob: StructureDLFTProblem, ya, yb, la: tuple, j: int):
    """Bisection in ``lambda`` between the points ``ya`` (contact labels ``la``) and
    ``yb`` for the change of contact ``j``'s topology: ``(lambda, label before, label
    after)`` with ``lambda`` the midpoint of the final bracket."""
    n = len(ya) - 1
    a, b = ya.copy(), yb.copy()
    for _ in range(LOCATE_HALVINGS):
        lm = 0.5 * (a[n] + b[n])
        frac = (lm - a[n]) / (b[n] - a[n]) if b[n] != a[n] else 0.5
        zg = a[:n] + frac * (b[:n] - a[:n])
        zm, ok = prob.correct(zg, lm)
        if not ok:
            break
        lab = _labels(prob.record(zm, lm))[j]
        ym = np.concatenate([zm, [lm]])
        if lab == la[j]:
            a = ym
        else:
            b = ym
    return 0.5 * (a[n] + b[n])


def _stability_change(sol: PeriodicSolution, lam: float, before) -> SpecialPoint:
    """The special point of a stability change between the previous point (Floquet
    analysis ``before``) and ``sol`` at ``lam``: the kind from the critical multiplier
    (the largest one on the unstable side) -- real and positive a fold, real and negative
    a period doubling, else Neimark-Sacker."""
    fl = before if sol.floquet.stable else sol.floquet
    crit = complex(fl.multipliers[0])
    if abs(crit.imag) <= 1e-6 * abs(crit):
        kind = "fold" if crit.real > 0 else "period-doubling"
    else:
        kind = "neimark-sacker"
    return SpecialPoint(kind, float(lam), float(sol.A), f"{'gain' if sol.floquet.stable else 'loss'} of stability "
                        f"(max |lambda| {before.max_abs:.6g} -> {sol.floquet.max_abs:.6g}; at the first point "
                        "past it, not located)",
                        multipliers=tuple((float(z.real), float(z.imag)) for z in fl.multipliers[:2]))


def _unlock(prob: StructureDLFTProblem, lam: float, lam_to: float) -> float:
    """The first ``lambda`` from ``lam`` towards ``lam_to`` where some contact's holding
    force reaches ``mu_s N`` (:meth:`StructureDLFTBalance.holding_ratio` > 1): a scan of
    :data:`LOCK_SCAN` steps, then bisection to 1e-13 of the range; ``lam_to`` when the
    structure stays locked."""
    def locked(x):
        return prob.balance.holding_ratio(prob.lens.track(x)) <= 1.0

    grid = np.linspace(lam, lam_to, LOCK_SCAN + 1)
    prev = lam
    for x in grid[1:]:
        if not locked(x):
            a, b = prev, x
            for _ in range(200):
                if abs(b - a) <= 1e-13 * max(abs(lam_to - lam), 1e-300):
                    break
                mid = 0.5 * (a + b)
                a, b = (mid, b) if locked(mid) else (a, mid)
            return b
        prev = x
    return lam_to


def continue_structure(structure: Structure, lens: ParameterLens, lam_from: float, lam_to: float,
                       options: ContinuationOptions | None = None, dlft: DLFTOptions | None = None,
                       progress=None) -> Branch:
    """The N-DOF DLFT branch of ``structure`` along ``lens`` from ``lam_from`` to
    ``lam_to`` (module docstring).

    Where every contact is held (the holding force of the structure stuck at rest stays
    within ``mu_s N`` at every contact), the locked state is exact: ``options.locked_points``
    points are drawn up to the breakaway (located by bisection on the holding ratio, a
    ``"breakaway"`` special point), and the branch is seeded there by
    :func:`hbfric.harmonic_balance.solve_structure_dlft`; it is followed by the generic
    predictor-corrector until the range ends or every contact locks again (then the
    locked stretch is drawn the same way). Every point is recorded as a
    :class:`PeriodicSolution` (rows as the 1-DOF's branches; the branch's meta holds each
    point's per-contact topologies).

    Where the corrector fails at the minimum step (the sampled, piecewise-smooth balance
    jumps there) the branch restarts :data:`JUMP_STEP` of the range further, from a
    pointwise solve started at the last point, and records a ``"jump"`` special point.

    Stop reasons: ``"end of range"``, ``"minimum step"`` (no restart possible),
    ``"max points"``, ``"corrector failure"`` (a seed that does not converge).

    Raises
    ------
    SolverError
        When the first seed does not converge.
    """
    opts = options or ContinuationOptions()
    dopts = dlft or DLFTOptions(harmonics=opts.hb.harmonics)
    if not isinstance(dopts, DLFTOptions):
        raise ValidationError("dlft", dlft, "must be a DLFTOptions")
    t_start = time.perf_counter()
    timers = Timers()
    prob = StructureDLFTProblem(structure, lens, dopts, lam_to - lam_from, timers)
    direction = 1.0 if lam_to >= lam_from else -1.0
    span = abs(lam_to - lam_from)
    rows, labels, ys, evals = [], [], [], []
    special = []
    names = structure.contact_names
    nz = prob.balance.n_unknowns

    def on_point(y, t, evaluations=0):
        t0 = time.perf_counter()
        sol = prob.record(y[:-1], y[-1])
        lab = _labels(sol)
        all_locked = all(c.topology.locked for c in sol.response.contacts)
        was_locked = bool(labels) and all(x == "locked" for x in labels[-1])
        if labels and lab != labels[-1] and not (all_locked or was_locked):
            for j, (old, new) in enumerate(zip(labels[-1], lab)):
                if old != new:
                    lam_c = _locate(prob, ys[-1], y, labels[-1], j)
                    special.append(SpecialPoint("topology change", float(lam_c), float(lens.A(lam_c)),
                                                f"contact {names[j]!r}: {old} -> {new}"))
        if rows and sol.floquet is not None and rows[-1]["_floquet"] is not None \
                and bool(sol.floquet.stable) != bool(rows[-1]["_floquet"].stable) \
                and not (sol.floquet.neutral or rows[-1]["_floquet"].neutral):
            special.append(_stability_change(sol, y[-1], rows[-1]["_floquet"]))
        rows.append(row_of(sol))
        labels.append(lab)
        ys.append(np.array(y, float))
        evals.append(int(evaluations))
        timers.record += time.perf_counter() - t0
        if progress:
            progress(len(rows), y[-1])
        return "locked" if all_locked and len(rows) > 1 and not was_locked else None

    ao = algorithm.ArclengthOptions(step=opts.step_control(), max_corrector=opts.max_corrector,
                                    max_points=opts.max_points, max_parameter_step=opts.max_parameter_step)
    lam = float(lam_from)
    stop, message = "max points", ""
    folds = []
    guess = None
    for segment in range(MAX_SEGMENTS):
        if prob.balance.holding_ratio(lens.track(lam)) <= 1.0:
            lam_end = _unlock(prob, lam, lam_to)
            first = 1 if rows else 0
            for x in np.linspace(lam, lam_end, max(int(opts.locked_points), 2))[first:]:
                on_point(np.concatenate([np.zeros(nz), [x]]), None)
            if lam_end == lam_to:
                stop, message = "end of range", "locked to the end of the range"
                break
            special.append(SpecialPoint("breakaway", float(lam_end), float(lens.A(lam_end)),
                                        "a contact's holding force reaches mu_s N (the locked state ends)"))
            lam = lam_end + direction * 1e-9 * span
        seed = solve_structure_dlft(structure, lens.track(lam), dopts, guess=guess,
                                    receptance=prob.balance.receptance)
        if not seed.success:
            if segment == 0:
                raise SolverError("no_convergence",
                                  f"the N-DOF DLFT does not converge at {lens.name} = {lam:.6g}: {seed.message}")
            stop, message = "corrector failure", f"no converged seed at {lens.name} = {lam:.6g}: {seed.message}"
            break
        on_point(np.concatenate([seed.detail.z, [lam]]), None)
        tc = time.perf_counter()
        rec0 = timers.record
        curve = algorithm.follow(prob, seed.detail.z, lam, lam_to, ao,
                                 on_point=on_point)
        timers.corrector += time.perf_counter() - tc - (timers.record - rec0)
        k = len(curve.evaluations) - 1  # the points follow recorded after its start
        if k > 0:
            evals[-k:] = curve.evaluations[1:]
        folds += curve.folds
        if curve.stop == "minimum step" and segment + 1 < MAX_SEGMENTS:
            # the sampled balance is only piecewise smooth: where its solution jumps (a
            # stick run that changes its sample count abruptly) the corrector fails at
            # any step; restart a little further from the last point
            lam_last = float(curve.lam[-1])
            lam = lam_last + direction * JUMP_STEP * span
            if (lam - lam_to) * direction >= 0:
                stop, message = curve.stop, curve.message
                break
            special.append(SpecialPoint("jump", lam_last, float(lens.A(lam_last)),
                                        f"the DLFT branch is not continuous here; restarted at {lens.name} = "
                                        f"{lam:.6g}"))
            guess = curve.z[-1]
            continue
        guess = None
        if curve.stop != "locked":
            stop, message = curve.stop, curve.message
            break
        lam = float(curve.lam[-1])
    special += [SpecialPoint("fold", float(yf[-1]), float(lens.A(yf[-1])), "turning point of the DLFT branch")
                for yf in folds]
    if stop == "end of range":
        special.append(SpecialPoint("end", float(ys[-1][-1]), float(lens.A(ys[-1][-1])), "end of range"))
    special.sort(key=lambda s: (s.parameter - lam_from) * direction)
    cols = {k: np.array([r[k] for r in rows], dtype=object if k == "topology" else None) for k in COLUMNS}
    cols["stable"] = np.array([bool(r["stable"]) for r in rows], dtype=bool)
    cols["iterations"] = np.array(evals)
    timing = {"total": time.perf_counter() - t_start}
    timing.update(timers.as_dict())
    meta = {"model": structure.as_dict(), "base_track": lens.base.as_list(), "options": opts.flat(),
            "dlft": {"harmonics": dopts.harmonics, "samples": dopts.n_samples, "epsilon": dopts.epsilon,
                     "tol": dopts.tol},
            "range": [lam_from, lam_to], "timing_s": timing, "method": "dlft", "period_multiple": 1,
            "contacts": list(names), "contact_topology": [list(lab) for lab in labels]}
    return Branch(parameter=lens.name, columns=cols, event_tau=tuple(r["_events"] for r in rows),
                  event_kind=tuple(r["_kinds"] for r in rows), u_harmonics=np.array([r["_uh"] for r in rows]),
                  special=tuple(special), stop_reason=stop, message=message or stop, meta=meta,
                  floquet_multipliers=np.array([r["_mult"] for r in rows], complex).reshape(len(rows), 2))


def continue_structure_amplitude(structure: Structure, freq_hz: float, A_from: float, A_to: float,
                                 options: ContinuationOptions | None = None, *, dlft: DLFTOptions | None = None,
                                 track: Track | None = None, progress=None) -> Branch:
    """Response curve of ``structure`` versus ``A = m_ref omega^2 eta0 / (mu_s N)`` (the
    first contact's, :meth:`Structure.amplitude_ratio`) at ``freq_hz``, by the N-DOF DLFT.
    Parameters as :func:`hbfric.continuation.continue_amplitude`, ``dlft`` the balance's
    options (default ``H`` = ``options.hb.harmonics``)."""
    for name, v in (("A_from", A_from), ("A_to", A_to)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValidationError(name, v, "must be a finite number > 0")
    if A_from == A_to:
        raise ValidationError("A_to", A_to, "must differ from A_from")
    base = track or Track.harmonic(structure.amplitude_for_ratio(1.0, freq_hz), freq_hz)
    return continue_structure(structure, AmplitudeLens(structure, base), float(A_from), float(A_to), options, dlft,
                              progress)


def continue_structure_frequency(structure: Structure, amp_m: float, f_from: float, f_to: float,
                                 options: ContinuationOptions | None = None, *, dlft: DLFTOptions | None = None,
                                 track: Track | None = None, progress=None) -> Branch:
    """Response curve of ``structure`` versus the excitation frequency (Hz) at track
    amplitude ``amp_m``, by the N-DOF DLFT (as :func:`continue_structure_amplitude`)."""
    base = frequency_branch_track(amp_m, f_from, f_to, track)
    return continue_structure(structure, FrequencyLens(structure, base), float(f_from), float(f_to), options, dlft,
                              progress)

"""The cross-check of a branch (:class:`hbfric.continuation.Branch`) point by point.

Each checked point becomes a job: the exact solutions at its parameters
(:func:`~hbfric.crosscheck.exact.exact_attractors`) and the approximation there -- the
branch's own point (:func:`branch_point`, method ``"hb"``), the slip-only HB or the
describing function -- compared by :func:`~hbfric.crosscheck.compare.compare`. The jobs
run through :func:`hbfric.parallel.parallel_map`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import ValidationError
from ..harmonic_balance import HBOptions, solve_hb
from ..model import Oscillator, Track
from ..parallel import parallel_map
from ..solution import TWO_PI, Event, EventKind, Method, PeriodicSolution, Status, Topology
from ..stability import Floquet
from .approximations import describing_solution, hb_solution, slip_only_solution
from .compare import FLAGS, Tolerances, compare
from .exact import attractor_starts, exact_attractors

__all__ = ["BRANCH_METHODS", "CrossCheck", "branch_point", "check_point", "crosscheck_branch"]

#: what :func:`crosscheck_branch` can check at a branch's parameter values
BRANCH_METHODS = ("hb", "slip-only", "describing")


@dataclass(frozen=True)
class CrossCheck:
    """Point checks of one approximation along a branch, with the tolerances used."""

    method: str
    points: tuple
    tolerances: Tolerances
    meta: dict = field(default_factory=dict)

    @property
    def flags(self) -> np.ndarray:
        return np.array([p.flag for p in self.points], dtype=object)

    @property
    def A(self) -> np.ndarray:
        return np.array([p.A for p in self.points])

    def columns(self) -> dict:
        """One CSV row per point (:meth:`PointCheck.row`: the approximation's columns,
        ``td_`` columns, ``diff_`` columns, ``flag``, ``reasons``)."""
        rows = [p.row() for p in self.points]
        keys = []
        for r in rows:
            for k in r:
                if k not in keys:
                    keys.append(k)
        return {k: [r.get(k, "") for r in rows] for k in keys}

    def sidecar(self) -> dict:
        """The JSON sidecar of :meth:`columns` (written by
        :func:`hbfric.io.save_result`): the run's metadata, the tolerances and the
        count of each flag."""
        side = dict(self.meta)
        side.update({"method": self.method, "tolerances": self.tolerances.__dict__,
                     "flags": {f: int(np.sum(self.flags == f)) for f in FLAGS}})
        return side


# ----------------------------------------------------------------------------------
# a branch row as a periodic solution
# ----------------------------------------------------------------------------------
def _unwrapped(taus) -> list | None:
    """Event phases in time order from the first, each past the previous; ``None`` when
    they span more than one period."""
    out = [float(taus[0])]
    for x in taus[1:]:
        x = float(x)
        while x < out[-1] - 1e-12:
            x += TWO_PI
        out.append(x)
    return out if out[-1] <= out[0] + TWO_PI else None


def _topology_and_seed(kinds, taus, X, zl: float):
    """Topology and event unknowns of a point from its event phases and ``u`` series
    (slip directions from the sign of ``u'`` in the middle of each slip, stuck ``u``
    from the middle of each stick); ``None`` where that is not possible."""
    if not kinds or len(kinds) != len(taus):
        return None
    n = np.arange(X.size)

    def u_of(tau, d=0):
        # u(tau) = Re sum X_n e^{i n tau}; derivatives in tau (the signs are what count)
        return float(np.real(np.sum(X * (1j * n) ** d * np.exp(1j * n * tau))))

    t_un = _unwrapped(taus)
    if t_un is None:
        return None
    nxt = t_un[1:] + [t_un[0] + TWO_PI]
    events, z, j = [], [], 0
    while j < len(kinds):
        if kinds[j] == "reversal":
            events.append((EventKind.REVERSAL, 1 if u_of(0.5 * (t_un[j] + nxt[j]), 1) > 0 else -1))
            z.append(t_un[j])
            j += 1
        elif kinds[j] == "stick" and j + 1 < len(kinds) and kinds[j + 1] == "breakaway":
            events.append((EventKind.STICK, 1 if u_of(0.5 * (t_un[j + 1] + nxt[j + 1]), 1) > 0 else -1))
            z += [t_un[j], t_un[j + 1], u_of(0.5 * (t_un[j] + t_un[j + 1])) / zl]
            j += 2
        else:
            return None
    try:
        return Topology(tuple(events)), np.array(z)
    except ValidationError:
        return None


def _topology_of_label(label: str) -> Topology:
    """A topology with the label's stick count, where the events do not give one."""
    if label == "locked":
        return Topology(())
    if label == "slip":
        return Topology.pure_slip()
    n = int(label[len("stick-slip("):-1])
    return Topology(tuple((EventKind.STICK, 1 if i % 2 else -1) for i in range(n)))


def _recorded_floquet(branch, i: int, period: float, locked: bool) -> Floquet | None:
    """The stability the branch records for point ``i`` (its multipliers, ``max |lambda|``
    and ``stable``; the monodromy itself is not kept), ``None`` when it records none
    (``stable`` false with no multiplier: a branch written without stability). The
    locked state is neutrally stable."""
    cols = branch.columns
    stable = cols.get("stable")
    v = None if stable is None else stable[i]
    if isinstance(v, str):
        v = {"true": True, "false": False, "1": True, "0": False}.get(v.strip().lower())
    mx = float(cols["max_abs_multiplier"][i]) if "max_abs_multiplier" in cols else math.nan
    nan2 = np.full((2, 2), np.nan)
    if v is None or (not v and not math.isfinite(mx)):
        if locked:
            return Floquet(np.ones(2, complex), nan2, period, 1.0, True, True)
        return None
    lam = (np.asarray(branch.floquet_multipliers[i], complex) if branch.floquet_multipliers is not None
           else np.full(2, np.nan + 0j))
    return Floquet(lam, nan2, period, mx, bool(v), locked)


def branch_point(branch, i: int, model: Oscillator) -> tuple[PeriodicSolution, tuple | None]:
    """Point ``i`` of ``branch`` as a :class:`PeriodicSolution` (method
    :attr:`Method.EVENTS`, its recorded values, events, ``u`` harmonics and stability;
    the harmonics of ``F``, ``z''`` and ``dQ`` are not recorded and are empty), with the
    ``(topology, event unknowns)`` that restart its balance (``None`` when the events do
    not give them)."""
    col = branch.columns
    f, a = float(col["freq_hz"][i]), float(col["amp_m"][i])
    track = Track.harmonic(a, f)
    k = int(col["period_multiple"][i]) if "period_multiple" in col else int(branch.meta.get("period_multiple", 1))
    label = str(col["topology"][i])
    kinds = [str(x) for x in branch.event_kind[i]]
    taus = np.asarray(branch.event_tau[i], dtype=float)
    X = np.asarray(branch.u_harmonics[i], complex)
    seed = None if label == "locked" else _topology_and_seed(kinds, taus, X, model.lock_zone)
    topology = seed[0] if seed is not None else _topology_of_label(label)
    events = tuple(Event(t, kd) for t, kd in zip(taus, kinds))
    starts = [t for t, kd in zip(taus, kinds) if kd == "stick"]
    ends = [t for t, kd in zip(taus, kinds) if kd == "breakaway"]
    intervals = [(s, s + (e - s) % TWO_PI) for s, e in zip(starts, ends)]
    period = TWO_PI * k / track.primary.omega
    empty = np.zeros(0, complex)
    sol = PeriodicSolution(
        model=model, track=track, method=Method.EVENTS, status=Status.CONVERGED,
        message="a point of a continued branch", period_multiple=k, topology=topology, events=events,
        stick_intervals=np.array(intervals).reshape(-1, 2), stick_fraction=float(col["stick_fraction"][i]),
        u_harmonics=X, F_harmonics=empty, acc_harmonics=empty, dq_harmonics=empty,
        u1_amplitude=float(col["u1_amplitude_m"][i]), peak_u=float(col["peak_u_m"][i]) if "peak_u_m" in col else math.nan,
        rms_acc=float(col["rms_acc_m_s2"][i]), peak_acc=float(col["peak_acc_m_s2"][i]),
        rms_dq=float(col["rms_dq_N"][i]), peak_dq=float(col["peak_dq_N"][i]),
        dq_over_q0=float(col["dq_over_q0"][i]) if "dq_over_q0" in col else math.nan,
        residual=float(col["residual"][i]) if "residual" in col else math.nan,
        residual_norm="as recorded by the continuation", iterations=0, evaluations=0,
        consistent=bool(col["consistent"][i]) if "consistent" in col else True,
        floquet=_recorded_floquet(branch, i, period, label == "locked"))
    return sol, None if seed is None else (seed[0], seed[1])


def _with_stability(point: PeriodicSolution, seed, harmonics: int, tail: bool) -> PeriodicSolution:
    """``point`` with the Floquet analysis of its balance re-solved from its own events
    (a branch file without stability keeps no event unknowns to form the monodromy
    from); unchanged when the re-solve does not land on the point (u1 within 1e-6)."""
    if point.floquet is not None or seed is None:
        return point
    try:
        sol = solve_hb(point.model, point.track, HBOptions(harmonics=harmonics, tail=tail), topology=seed[0],
                       guess=seed[1])
    except (ValidationError, ValueError, ArithmeticError):
        return point
    scale = max(abs(point.u1_amplitude), point.model.lock_zone)
    if sol.status not in (Status.CONVERGED, Status.INCONSISTENT) or \
            not abs(sol.u1_amplitude - point.u1_amplitude) <= 1e-6 * scale:
        return point
    return replace(point, floquet=sol.floquet)


# ----------------------------------------------------------------------------------
# the check of one point and of a branch
# ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class PointJob:
    """One point of a cross-check (picklable): the point, what to check there and how."""

    model: Oscillator
    track: Track
    method: str
    harmonics: int
    tail: bool
    tolerances: Tolerances
    point: PeriodicSolution | None = None
    seed: tuple | None = None
    n_starts: int = 1


def check_point(job: PointJob):
    """Worker: the :class:`~hbfric.crosscheck.compare.PointCheck` of one job."""
    states = exact_attractors(job.model, job.track, job.n_starts)
    if job.point is not None:
        approx = _with_stability(job.point, job.seed, job.harmonics, job.tail)
    elif job.method == "describing":
        approx = describing_solution(job.model, job.track)
    elif job.method == "slip-only":
        approx = slip_only_solution(job.model, job.track, job.harmonics, job.tail)
    else:
        approx = hb_solution(job.model, job.track, states, job.harmonics, job.tail)
    return compare(approx, states, job.tolerances, label=job.method)


def crosscheck_branch(branch, model: Oscillator, *, method: str = "hb", tolerances: Tolerances | None = None,
                      indices=None, executor=None, workers: int | None = 1, progress=None,
                      harmonics: int | None = None, tail: bool | None = None,
                      attractors: bool = False, n_starts: int = 5) -> CrossCheck:
    """Cross-check a branch (:class:`hbfric.continuation.Branch`) point by point.

    Parameters
    ----------
    branch : Branch
        The HB branch; its own points are checked when ``method == "hb"``.
    model : Oscillator
        The model the branch was computed for.
    method : {"hb", "slip-only", "describing"}
        Which approximation to check at the branch's parameter values: the branch itself,
        the slip-only HB, or the describing function.
    tolerances : Tolerances
    indices : sequence of int, optional
        Points to check (default: all; points without a track, ``amp_m = 0``, are skipped).
    executor, workers, progress : see :func:`hbfric.parallel.parallel_map`.
    harmonics, tail : optional
        Of the balances solved here (default: the branch's options).
    attractors : bool
        Also find the coexisting attractors (``n_starts`` initial states in all, rest
        included) and judge each point against the one it matches best. Default: the
        orbit reached from rest only.
    n_starts : int
        Initial states with ``attractors`` (1..64).

    The branch's own stability is the one it records; where it records none the balance
    is re-solved at the point's own events for its monodromy.
    """
    tol = tolerances or Tolerances()
    starts = attractor_starts(attractors, n_starts)
    if method not in BRANCH_METHODS:
        raise ValidationError("method", method, "must be 'hb', 'slip-only' or 'describing'")
    n = len(branch)
    idx = list(range(n)) if indices is None else [int(i) for i in indices]
    for i in idx:
        if not 0 <= i < n:
            raise ValidationError("indices", i, f"must lie in 0..{n - 1}")
    opts = branch.meta.get("options", {})
    H = harmonics or int(opts.get("harmonics", 25))
    tl = bool(opts.get("tail", True)) if tail is None else tail
    jobs = []
    for i in idx:
        f, a = float(branch["freq_hz"][i]), float(branch["amp_m"][i])
        if not a > 0:
            continue
        track = Track.harmonic(a, f)
        point, seed = branch_point(branch, i, model) if method == "hb" else (None, None)
        jobs.append(PointJob(model, track, method, H, tl, tol, point, seed, starts))
    pts = parallel_map(check_point, jobs, executor, workers, progress)
    meta = {"model": model.as_dict(), "harmonics": H, "tail": tl, "branch_parameter": branch.parameter,
            "exact_side": ("the orbit reached from rest and the distinct attractors from "
                           f"{starts - 1} further initial states") if starts > 1 else "the orbit reached from rest"}
    return CrossCheck(method, tuple(pts), tol, meta)

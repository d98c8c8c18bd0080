"""The stick-slip map: a grid of (frequency, ``A``) points classified by the exact
motion (locked / stick-slip / pure sliding), by what the wagon does from rest (the
field ``attractor``: :data:`~hbfric.crosscheck.compare.ATTRACTOR_VALUES`) and by the
flag of each approximation; with the breakaway boundary ``A = 1`` and the no-stick
boundary, computed (bisection on the exact steady state) and in closed form
(:func:`no_stick_threshold`, from Den Hartog's non-stop solution). The cells and the
bisections run through :func:`hbfric.parallel.parallel_map`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import HbfricError, ValidationError
from ..model import Oscillator, Track
from ..parallel import parallel_map
from ..steady import den_hartog_terms, steady_state
from .approximations import describing_solution, hb_solution, slip_only_solution
from .compare import (ATTRACTOR_VALUES, EXACT_FAILED, INVALID, Tolerances, classify_attractors, compare,
                      distinct_attractors, exact_topology, half_wave_symmetric)
from .exact import attractor_starts, exact_attractors

__all__ = ["METHODS", "StickSlipMap", "computed_no_stick_threshold", "no_stick_threshold", "stick_slip_map"]

#: the approximations a map judges: the tailed and the truncated event HB, the slip-only
#: HB and the describing function
METHODS = ("hb", "hb-truncated", "slip-only", "describing")


# ----------------------------------------------------------------------------------
# the no-stick threshold: closed form (Den Hartog) and bisection on the exact solution
# ----------------------------------------------------------------------------------
def no_stick_threshold(model: Oscillator, freq_hz: float) -> float:
    """Track amplitude (m) above which the harmonic steady state never sticks (c = 0).

    Den Hartog's (1931) non-stop solution of ``M u'' + k u + mu_k N sign(u') = P0 sin wt``
    (here ``P0 = M w^2 eta0``), half-wave symmetric with one reversal per half period,
    has the reversal amplitude ``U`` with::

        U^2 = X^2 - (d beta tan(pi beta / 2))^2,   X = P0 / (k (1 - Omega^2)),
        d = mu_k N / k,  beta = 1 / Omega,  Omega = w / omega0,

    and at a reversal the force needed to hold the mass is ``|k u + M eta''| = M w^2 U``
    (the slip equation at ``u' = 0`` with the reversal's phase). The motion does not
    stick while that exceeds ``mu_s N``, i.e. ``U > z_l / Omega^2``; the threshold is::

        eta0* = |1 - Omega^2| / Omega^2 * sqrt((z_l / Omega^2)^2 + (d beta tan(pi beta / 2))^2).

    Valid for ``c = 0`` and ``Omega`` above the range where the non-stop orbit has more
    than two reversals per period (``Omega > 1/2`` suffices here); raises otherwise.
    """
    if model.c != 0:
        raise ValidationError("c", model.c, "the closed-form no-stick threshold holds for c = 0 only")
    w = 2 * math.pi * float(freq_hz)
    Om = w / model.omega0
    if not Om > 0.5:
        raise ValidationError("freq_hz", freq_hz, f"needs Omega = {Om:.3g} > 0.5 (two reversals per period)")
    if abs(Om - 1.0) < 1e-12:
        return math.inf  # at resonance the non-stop amplitude is unbounded or absent
    Om, tb = den_hartog_terms(model, w)
    zl = model.lock_zone
    return abs(1 - Om * Om) / (Om * Om) * math.sqrt((zl / (Om * Om)) ** 2 + tb * tb)


def _sticks(model, freq_hz, amp_m) -> bool:
    ss = steady_state(model, Track.harmonic(amp_m, freq_hz))
    if not ss.success:
        raise ValidationError("amp_m", amp_m, f"no exact steady state at {freq_hz} Hz: {ss.message}")
    return ss.locked or ss.topology.n_stick > 0


def computed_no_stick_threshold(model: Oscillator, freq_hz: float, lo_m: float, hi_m: float,
                                rtol: float = 1e-9) -> float:
    """The no-stick threshold amplitude (m) by bisection on the exact steady state
    between ``lo_m`` (sticks) and ``hi_m`` (does not), to ``rtol`` relative."""
    if not _sticks(model, freq_hz, lo_m):
        raise ValidationError("lo_m", lo_m, "the motion must stick at the lower bracket")
    if _sticks(model, freq_hz, hi_m):
        raise ValidationError("hi_m", hi_m, "the motion must not stick at the upper bracket")
    a, b = lo_m, hi_m
    while (b - a) > rtol * b:  # halves each step: about log2(1/rtol) steps
        m = 0.5 * (a + b)
        if _sticks(model, freq_hz, m):
            a = m
        else:
            b = m
    return 0.5 * (a + b)


# ----------------------------------------------------------------------------------
# the map
# ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class CellJob:
    """One cell of the map (picklable)."""

    model: Oscillator
    freq_hz: float
    A: float
    harmonics: int
    tolerances: Tolerances
    methods: tuple
    n_starts: int


def _approximation(method: str, job: CellJob, track: Track, states):
    if method == "describing":
        return describing_solution(job.model, track)
    if method == "slip-only":
        return slip_only_solution(job.model, track, job.harmonics, True)
    return hb_solution(job.model, track, states, job.harmonics, method == "hb")


def map_cell(job: CellJob) -> dict:
    """Worker: the row of one cell (exact classification, a flag and reasons per method)."""
    f, A, model = job.freq_hz, job.A, job.model
    a = model.amplitude_for_ratio(A, f)
    track = Track.harmonic(a, f)
    try:
        states = exact_attractors(model, track, job.n_starts)
    except HbfricError as exc:  # no exact reference here (e.g. zeno): the cell's verdict, the map goes on
        row = {"freq_hz": f, "A": A, "amp_m": a, "td_topology": EXACT_FAILED, "td_stick_fraction": math.nan,
               "attractor": EXACT_FAILED, "n_attractors": 0, "td_period_multiple": 0, "td_symmetric": None,
               "td_max_abs_multiplier": math.nan, "td_wheel_unloading": None}
        for meth in job.methods:
            row[f"flag_{meth}"] = EXACT_FAILED
            row[f"reasons_{meth}"] = f"no exact steady state: {exc}"
        return row
    ss = states[0]
    ok = ss.success
    row = {"freq_hz": f, "A": A, "amp_m": a, "td_topology": exact_topology(ss),
           "td_stick_fraction": ss.stick_fraction if ok else math.nan,
           "attractor": classify_attractors(states), "n_attractors": distinct_attractors(states),
           "td_period_multiple": ss.period_multiple if ok else 0,
           "td_symmetric": half_wave_symmetric(ss, exact=True) if ok else None,
           "td_max_abs_multiplier": float(ss.floquet.max_abs) if (ok and ss.floquet is not None) else math.nan,
           "td_wheel_unloading": ss.wheel_unloading if ok else None}
    for meth in job.methods:
        try:
            pc = compare(_approximation(meth, job, track, states), states, job.tolerances, label=meth)
            row[f"flag_{meth}"] = pc.flag
            row[f"reasons_{meth}"] = "; ".join(pc.reasons)
        except Exception as exc:  # noqa: BLE001 - a failed approximation is a verdict, not a crash
            row[f"flag_{meth}"] = INVALID
            row[f"reasons_{meth}"] = f"{type(exc).__name__}: {exc}"
    return row


@dataclass(frozen=True)
class StickSlipMap:
    """The exact topology and each approximation's flag on a grid of (frequency, A).

    Attributes
    ----------
    freq_hz, A : 1-D arrays (the grid axes)
    td_topology : 2-D object array (len(A), len(freq_hz)): the exact motion from rest
        (``locked``, ``slip``, ``stick-slip(n)``, with ``", period k"`` for a subharmonic,
        or the failure verdict)
    td_stick_fraction : 2-D float array
    flags : dict method -> 2-D object array of the :data:`~hbfric.crosscheck.compare.FLAGS`
    no_stick_closed_form_A, no_stick_computed_A : 1-D arrays per frequency (``nan``
        where not defined)
    tolerances : Tolerances
    meta : dict
    attractor : 2-D array of str: what the wagon does from rest, one of
        :data:`ATTRACTOR_VALUES` (``"subharmonic k"`` with the integer ``k``;
        ``"several attractors"`` only when the search from several initial states was
        asked for)
    td_period_multiple : 2-D int array: ``k`` of the orbit reached from rest (0: none)
    td_symmetric : 2-D object array: whether that orbit is half-period symmetric
        (``None``: locked or none)
    n_attractors : 2-D int array: distinct periodic attractors found (an orbit, its
        shifts by whole periods and its mirror image once)
    reasons : dict method -> 2-D object array of the reasons of each flag
    td_wheel_unloading : 2-D object array: the orbit reached from rest has
        ``dQ/Q0 >= 1`` (the wheel unloads: outside the model; ``None``: no orbit)
    """

    freq_hz: np.ndarray
    A: np.ndarray
    td_topology: np.ndarray
    td_stick_fraction: np.ndarray
    flags: dict
    no_stick_closed_form_A: np.ndarray
    no_stick_computed_A: np.ndarray
    tolerances: Tolerances
    meta: dict = field(default_factory=dict)
    attractor: np.ndarray | None = None
    td_period_multiple: np.ndarray | None = None
    td_symmetric: np.ndarray | None = None
    n_attractors: np.ndarray | None = None
    reasons: dict = field(default_factory=dict)
    td_wheel_unloading: np.ndarray | None = None

    def columns(self) -> dict:
        """One CSV row per cell (frequency fastest)."""
        F, AA = np.meshgrid(self.freq_hz, self.A)
        cols = {"freq_hz": F.ravel(), "A": AA.ravel(), "td_topology": self.td_topology.ravel(),
                "td_stick_fraction": self.td_stick_fraction.ravel()}
        for name in ("attractor", "td_period_multiple", "td_symmetric", "n_attractors", "td_wheel_unloading"):
            v = getattr(self, name)
            if v is not None:
                cols[name] = np.asarray(v, dtype=object).ravel()
        for m, fl in self.flags.items():
            cols[f"flag_{m}"] = fl.ravel()
        for m, r in self.reasons.items():
            cols[f"reasons_{m}"] = r.ravel()
        return cols

    def sidecar(self) -> dict:
        """The JSON sidecar of :meth:`columns` (written by
        :func:`hbfric.io.save_result`): metadata, tolerances, the no-stick boundary per
        frequency and the attractor grid."""
        side = dict(self.meta)
        side.update({"tolerances": self.tolerances.__dict__,
                     "no_stick_boundary": {"freq_hz": self.freq_hz, "closed_form_A": self.no_stick_closed_form_A,
                                           "computed_A": self.no_stick_computed_A}})
        if self.attractor is not None:
            side["attractor"] = {"values": list(ATTRACTOR_VALUES), "counts": self.attractor_counts(),
                                 "grid": [[str(x) for x in row] for row in self.attractor],
                                 "grid_axes": ["A", "freq_hz"]}
        return side

    def attractor_counts(self) -> dict:
        """``{attractor value: number of cells}``."""
        if self.attractor is None:
            return {}
        vals, counts = np.unique(np.asarray(self.attractor, dtype=str), return_counts=True)
        return {str(v): int(c) for v, c in zip(vals, counts)}


@dataclass(frozen=True)
class BoundaryJob:
    """The bisection of one column's no-stick boundary (picklable)."""

    column: int
    model: Oscillator
    freq_hz: float
    lo_m: float
    hi_m: float
    rtol: float


def boundary_of_column(job: BoundaryJob) -> float:
    """Worker: the computed no-stick boundary of one column, ``nan`` where the bisection
    meets a point without an exact steady state (no boundary to locate there)."""
    try:
        return computed_no_stick_threshold(job.model, job.freq_hz, job.lo_m, job.hi_m, job.rtol)
    except HbfricError:  # the bracket holds no exact steady state: no computed boundary there
        return math.nan


def stick_slip_map(model: Oscillator, freq_hz, A, *, methods=METHODS, harmonics: int = 25,
                   tolerances: Tolerances | None = None, executor=None, workers: int | None = None,
                   boundary_rtol: float = 1e-9, progress=None, attractors: bool = False,
                   n_starts: int = 5) -> StickSlipMap:
    """The stick-slip map over the grid ``freq_hz x A`` (see the module docstring).

    Every cell's exact side is the motion from rest; with ``attractors`` also the
    search from ``n_starts - 1`` further initial states
    (:func:`~hbfric.crosscheck.exact.exact_attractors`), which makes ``"several
    attractors"`` possible in the ``attractor`` field and costs up to ``n_starts`` times
    the exact solve per cell. A cell without a steady state (no periodic attractor,
    unbounded) gets that verdict and the map goes on.

    The computed no-stick boundary at each frequency is the bisection of the exact
    steady state between the largest sticking and the smallest non-sticking grid
    amplitude of that column (to ``boundary_rtol``), where the column has both, every
    cell between them has a steady state, and the bisection meets one at every step.
    """
    tol = tolerances or Tolerances()
    starts = attractor_starts(attractors, n_starts)
    fs = np.asarray(freq_hz, dtype=float).ravel()
    As = np.asarray(A, dtype=float).ravel()
    if fs.size == 0 or As.size == 0:
        raise ValidationError("grid", (fs.size, As.size), "needs at least one frequency and one amplitude")
    if np.any(fs <= 0) or not np.all(np.isfinite(fs)):
        raise ValidationError("freq_hz", fs.tolist(), "must be finite and > 0 Hz")
    if np.any(As <= 0) or not np.all(np.isfinite(As)):
        raise ValidationError("A", As.tolist(), "must be finite and > 0")
    for m in methods:
        if m not in METHODS:
            raise ValidationError("methods", m, f"must be among {METHODS}")
    jobs = [CellJob(model, float(f), float(a), harmonics, tol, tuple(methods), starts) for a in As for f in fs]
    rows = parallel_map(map_cell, jobs, executor, workers, progress)
    shape = (As.size, fs.size)

    def grid(key, dtype=object):
        return np.array([r[key] for r in rows], dtype=dtype).reshape(shape)

    topo = grid("td_topology")
    closed = np.full(fs.size, np.nan)
    computed = np.full(fs.size, np.nan)
    bjobs = []
    for j, f in enumerate(fs):
        try:
            a_star = no_stick_threshold(model, f)
            closed[j] = model.amplitude_ratio(a_star, f) if math.isfinite(a_star) else np.nan
        except ValidationError:
            pass
        col = topo[:, j]
        stick = [i for i in range(As.size) if col[i] == "locked" or str(col[i]).startswith("stick-slip")]
        slip = [i for i in range(As.size) if col[i] == "slip"]
        between = [] if not (stick and slip) else \
            [i for i in range(As.size) if max(As[stick]) < As[i] < min(As[slip])]
        if stick and slip and max(As[stick]) < min(As[slip]) and not between:
            lo = model.amplitude_for_ratio(max(As[stick]), f)
            hi = model.amplitude_for_ratio(min(As[slip]), f)
            bjobs.append(BoundaryJob(j, model, f, lo, hi, boundary_rtol))
    for bj, a_m in zip(bjobs, parallel_map(boundary_of_column, bjobs, executor, workers)):
        computed[bj.column] = model.amplitude_ratio(a_m, fs[bj.column]) if math.isfinite(a_m) else np.nan
    meta = {"model": model.as_dict(), "harmonics": harmonics, "methods": list(methods),
            "exact_side": ("motion from rest and the distinct attractors from "
                           f"{starts - 1} further initial states") if starts > 1 else "motion from rest",
            "attractor_search_initial_states": starts}
    return StickSlipMap(fs, As, topo, grid("td_stick_fraction", float), {m: grid(f"flag_{m}") for m in methods},
                        closed, computed, tol, meta, attractor=np.array([r["attractor"] for r in rows],
                                                                         dtype=str).reshape(shape),
                        td_period_multiple=grid("td_period_multiple", int), td_symmetric=grid("td_symmetric"),
                        n_attractors=grid("n_attractors", int), reasons={m: grid(f"reasons_{m}") for m in methods},
                        td_wheel_unloading=grid("td_wheel_unloading"))

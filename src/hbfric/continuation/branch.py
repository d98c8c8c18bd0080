"""A branch is data: :class:`Branch` (the points of a response curve, their events,
harmonics and Floquet multipliers, the special points, the stop reason) and
:class:`SpecialPoint`. Writing and reading them is :mod:`hbfric.continuation.branch_io`'s.

The row of a point is derived once from its :class:`~hbfric.solution.PeriodicSolution`
(:func:`row_of`): the columns of :data:`COLUMNS` are those of
:meth:`PeriodicSolution.row` plus the topology's stick count and the step; a multi-DOF
structure's branch also has the named columns of its response (:func:`named_columns`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import stability
from ..solution import EventKind, PeriodicSolution

__all__ = ["BIFURCATION_KINDS", "Branch", "COLUMNS", "SpecialPoint", "named_columns", "row_of", "rest_row"]

#: scalar columns of a branch, in CSV order
COLUMNS = (
    "freq_hz", "amp_m", "A", "rms_acc_m_s2", "peak_acc_m_s2", "rms_dq_N", "peak_dq_N", "dq_over_q0",
    "stick_fraction", "u1_amplitude_m", "u1_phase_rad", "peak_u_m", "topology", "n_stick",
    "residual", "iterations", "step", "consistent", "stable", "max_abs_multiplier",
)

#: kinds of the located losses and gains of stability (:class:`hbfric.stability.Bifurcation` values)
BIFURCATION_KINDS = tuple(b.value for b in stability.Bifurcation)


@dataclass(frozen=True)
class SpecialPoint:
    """A special point of a branch.

    Attributes
    ----------
    kind : str
        ``"fold"``, ``"symmetry-breaking"``, ``"period-doubling"``, ``"neimark-sacker"``
        (a Floquet multiplier crosses the unit circle: :data:`BIFURCATION_KINDS`),
        ``"topology change"``, ``"breakaway"`` or ``"end"``.
    parameter : float
        Where (the branch parameter: ``A`` or Hz).
    A : float
    detail : str
    multipliers : tuple of (float, float)
        The Floquet multipliers ``(re, im)`` over the orbit period at the point (empty
        for the topology kinds).
    """

    kind: str
    parameter: float
    A: float
    detail: str
    multipliers: tuple = ()

    def __post_init__(self):
        object.__setattr__(self, "multipliers", tuple(tuple(float(x) for x in m) for m in self.multipliers))


@dataclass(frozen=True)
class Branch:
    """A response curve: one row per point (arrays in ``columns``), the events of each
    point (``event_tau``, ``event_kind``), the harmonics of ``u`` (``u_harmonics``,
    complex, SI), the Floquet multipliers, special points and the stop reason.

    Attributes
    ----------
    parameter : str
        ``"A"`` (amplitude continuation) or ``"freq_hz"``.
    columns : dict of str -> ndarray
        See :data:`COLUMNS` (SI units in the names). ``stable`` (bool): every Floquet
        multiplier ``|lambda| < 1 - 1e-9`` or the neutral locked state;
        ``max_abs_multiplier``: ``max |lambda|`` (1 on a locked stretch).
    event_tau : tuple of ndarray
        Event phases per point (rad of ``(omega / k) t`` mod 2 pi, ``k`` =
        ``meta["period_multiple"]``), in cyclic order from the first event that is not a
        breakaway (every stick followed by its breakaway).
    event_kind : tuple of tuple of str
    u_harmonics : ndarray, shape (n_points, H + 1)
    special : tuple of SpecialPoint
    stop_reason : str
    message : str
    meta : dict
        Model, base track, options, timings and package versions (the JSON sidecar).
    floquet_multipliers : ndarray of complex, shape (n_points, 2)
        The multipliers of each point over its orbit period, by decreasing modulus.
    switched : tuple of Branch
        Branches switched onto at bifurcations of this one (the asymmetric branch at a
        symmetry-breaking point, the period-2 branch at a period doubling). Each has
        ``meta["switched_from"]``: the kind and the parameter of the point it starts from
        (its first row), and ``meta["name"]``, the suffix of its file (``"asym"``,
        ``"asym2"``, ``"attractor"``, ``"period2"``, ``"period2_2"``, ...).

    ``meta["period_multiple"]`` is ``k`` of the period-``k T`` orbits of the branch (1, or
    2 on a period-2 branch): ``event_tau`` are then in rad of ``(omega / k) t`` over the
    orbit period ``k T``, ``u_harmonics`` are multiples of ``omega / k`` (the excitation
    frequency is harmonic ``k``; ``u1_amplitude_m`` is ``|X_k|``), and the multipliers
    are those of the ``k T`` map.
    """

    parameter: str
    columns: dict
    event_tau: tuple
    event_kind: tuple
    u_harmonics: np.ndarray
    special: tuple
    stop_reason: str
    message: str
    meta: dict = field(default_factory=dict)
    floquet_multipliers: np.ndarray | None = None
    switched: tuple = ()

    def __post_init__(self):
        if self.floquet_multipliers is None and "floquet_multipliers" in self.columns:
            object.__setattr__(self, "floquet_multipliers", np.asarray(self.columns["floquet_multipliers"], complex))

    def __len__(self):
        return len(self.columns["A"])

    def __getitem__(self, key):
        return self.columns[key]

    @property
    def parameter_values(self) -> np.ndarray:
        return self.columns[self.parameter]

    @property
    def stable(self) -> np.ndarray:
        """Per point: asymptotically stable (or neutral locked)."""
        return self.columns.get("stable")

    @property
    def max_abs_multiplier(self) -> np.ndarray:
        return self.columns.get("max_abs_multiplier")

    def topology_changes(self):
        return [s for s in self.special if s.kind in ("topology change", "breakaway")]

    def folds(self):
        return [s for s in self.special if s.kind == "fold"]

    def bifurcations(self):
        """The located crossings of the unit circle (folds included)."""
        return [s for s in self.special if s.kind in BIFURCATION_KINDS]

    def all_branches(self):
        """This branch and every branch switched onto from it (depth first)."""
        out = [self]
        for b in self.switched:
            out += b.all_branches()
        return out


def row_of(sol: PeriodicSolution, step: float = 0.0) -> dict:
    """The branch row of a point (:data:`COLUMNS` plus the private ``_events``,
    ``_kinds``, ``_uh``, ``_violations``, ``_floquet``, ``_mult`` and ``_solution``)."""
    r = sol.row()
    row = {k: r[k] for k in COLUMNS if k in r}
    row["n_stick"] = 0 if sol.topology.locked else sol.topology.n_stick
    row["step"] = float(step)
    row["stable"] = bool(sol.stable) if sol.stable is not None else False
    row["consistent"] = bool(sol.consistent)
    # the events by phase, as a cycle started at an event that is not a breakaway, so that
    # every stick is followed by its breakaway (a stick that wraps past 2 pi included)
    ev = list(sol.events)
    if ev and ev[0].kind is EventKind.BREAKAWAY:
        ev = ev[1:] + ev[:1]
    row["_events"] = np.array([e.phase for e in ev])
    row["_kinds"] = tuple(str(e.kind) for e in ev)
    row["_uh"] = np.asarray(sol.u_harmonics, complex)
    row["_violations"] = tuple(sol.violations)
    row["_solution"] = sol
    if sol.response is not None:  # a structure's per-DOF, per-contact, per-wheel columns
        row.update(sol.response.row())
    _stability(row, sol.floquet)
    return row


def named_columns(rows) -> dict:
    """The named columns of a structure's branch (``rms_acc_m_s2[carbody]``, ...: the
    keys with a ``[name]`` of :meth:`StructureResponse.row`), in first-seen order; a row
    without one (the rest state) holds NaN there (``""`` in a text column)."""
    keys = []
    for r in rows:
        keys += [k for k in r if k.endswith("]") and "[" in k and k not in keys]
    out = {}
    for k in keys:
        vals = [r.get(k) for r in rows]
        if any(isinstance(v, str) for v in vals):
            out[k] = np.array(["" if v is None else v for v in vals], dtype=object)
        elif all(isinstance(v, bool) or v is None for v in vals):
            out[k] = np.array([bool(v) for v in vals], dtype=bool)
        else:
            out[k] = np.array([math.nan if v is None else float(v) for v in vals])
    return out


def rest_row(freq_hz: float, harmonics: int, floquet, step: float = 0.0) -> dict:
    """The row of the rest state under a flat track (``A = 0``: no excitation, no motion)."""
    row = {
        "freq_hz": freq_hz, "amp_m": 0.0, "A": 0.0, "rms_acc_m_s2": 0.0, "peak_acc_m_s2": 0.0, "rms_dq_N": 0.0,
        "peak_dq_N": 0.0, "dq_over_q0": 0.0, "stick_fraction": 1.0, "u1_amplitude_m": 0.0, "u1_phase_rad": 0.0,
        "peak_u_m": 0.0, "topology": "locked", "n_stick": 0, "residual": 0.0, "iterations": 0, "step": float(step),
        "consistent": True, "_events": np.zeros(0), "_kinds": (), "_uh": np.zeros(harmonics + 1, complex),
        "_violations": (), "_solution": None,
    }
    _stability(row, floquet)
    return row


def _stability(row, fl):
    row["_floquet"] = fl
    if fl is None:
        row.update(stable=False, max_abs_multiplier=math.nan, _mult=np.full(2, np.nan + 0j))
        return
    mult = np.full(2, 0j)
    mult[:len(fl.multipliers)] = fl.multipliers[:2]
    row.update(stable=bool(fl.stable), max_abs_multiplier=float(fl.max_abs), _mult=mult)

"""The cross-check of a multi-DOF structure: one point, and the map of every contact's
regime over (frequency, ``A``).

The exact side is the orbit the motion settles on from rest
(:func:`hbfric.timedomain.mdof.steady_state_structure`: shooting with the exact
monodromy); the approximations are the event-based balance
(:func:`~hbfric.harmonic_balance.mdof.events.solve_structure_hb`, ``"events"``) and the
DLFT (:func:`~hbfric.harmonic_balance.mdof.dlft.solve_structure_dlft`, ``"dlft"``), judged
by the one :func:`~hbfric.crosscheck.compare.compare` (which for two structure solutions
also compares every contact's topology and stick fraction, every DOF's rms acceleration
and every wheel's peak ``dQ``). The cells of a map run through
:func:`hbfric.parallel.parallel_map`; a cell without an exact steady state gets that
verdict and the map goes on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import HbfricError, ValidationError
from ..model import Track
from ..parallel import parallel_map
from ..structure import Structure
from .compare import EXACT_FAILED, INVALID, PointCheck, Tolerances, attractor_label, compare, exact_topology

__all__ = ["STRUCTURE_METHODS", "StructureMap", "check_structure_point", "structure_map"]

#: the approximations judged on a structure
STRUCTURE_METHODS = ("events", "dlft")


def _exact(structure: Structure, track: Track, harmonics: int):
    from ..timedomain.mdof import StructureSteadyOptions, steady_state_structure

    return steady_state_structure(structure, track, StructureSteadyOptions(n_harmonics=harmonics))


def _approximation(method: str, structure: Structure, track: Track, harmonics: int):
    if method == "events":
        from ..harmonic_balance.mdof.events import StructureEventsOptions, solve_structure_hb

        return solve_structure_hb(structure, track, StructureEventsOptions(harmonics=harmonics))
    from ..harmonic_balance import DLFTOptions
    from ..harmonic_balance.mdof.dlft import solve_structure_dlft

    return solve_structure_dlft(structure, track, DLFTOptions(harmonics=harmonics))


def _method(method: str) -> str:
    if method not in STRUCTURE_METHODS:
        raise ValidationError("method", method, f"must be one of {', '.join(STRUCTURE_METHODS)}")
    return method


def check_structure_point(structure: Structure, track: Track, method: str = "events", *, harmonics: int = 25,
                          tolerances: Tolerances | None = None, exact=None) -> PointCheck:
    """The verdict on one approximation of ``structure`` under ``track`` against the
    exact steady state (computed unless given as ``exact``)."""
    _method(method)
    ss = exact if exact is not None else _exact(structure, track, harmonics)
    return compare(_approximation(method, structure, track, harmonics), ss, tolerances, label=method)


@dataclass(frozen=True)
class StructureCellJob:
    """One cell of a structure's map (picklable)."""

    structure: Structure
    freq_hz: float
    A: float
    harmonics: int
    tolerances: Tolerances
    methods: tuple


def structure_cell(job: StructureCellJob) -> dict:
    """Worker: one cell's row (the exact motion, every contact's regime, a flag per method)."""
    s, f, A = job.structure, job.freq_hz, job.A
    a = s.amplitude_for_ratio(A, f)
    track = Track.harmonic(a, f)
    row = {"freq_hz": f, "A": A, "amp_m": a}
    names = s.contact_names
    try:
        ss = _exact(s, track, job.harmonics)
    except HbfricError as exc:  # no exact reference here: the cell's verdict, the map goes on
        row.update(td_topology=EXACT_FAILED, attractor=EXACT_FAILED, td_max_abs_multiplier=math.nan,
                   td_wheel_unloading=None)
        for c in names:
            row[f"regime[{c}]"], row[f"stick_fraction[{c}]"] = EXACT_FAILED, math.nan
        for m in job.methods:
            row[f"flag_{m}"], row[f"reasons_{m}"] = EXACT_FAILED, f"no exact steady state: {exc}"
        return row
    ok = ss.success
    row.update(td_topology=exact_topology(ss), attractor=attractor_label(ss),
               td_max_abs_multiplier=ss.max_abs_multiplier if ok else math.nan,
               td_wheel_unloading=ss.wheel_unloading if ok else None)
    for c in names:
        cr = ss.response.contact(c) if (ok and ss.response is not None) else None
        row[f"regime[{c}]"] = _regime(cr) if cr is not None else row["td_topology"]
        row[f"stick_fraction[{c}]"] = cr.stick_fraction if cr is not None else math.nan
    for m in job.methods:
        try:
            pc = compare(_approximation(m, s, track, job.harmonics), ss, job.tolerances, label=m)
            row[f"flag_{m}"], row[f"reasons_{m}"] = pc.flag, "; ".join(pc.reasons)
        except HbfricError as exc:  # a failed approximation is its verdict, not a crash of the map
            row[f"flag_{m}"], row[f"reasons_{m}"] = INVALID, f"{type(exc).__name__}: {exc}"
    return row


def _regime(contact) -> str:
    """``locked``, ``slip`` or ``stick-slip`` of one contact's orbit."""
    t = contact.topology
    if t.locked:
        return "locked"
    return "slip" if t.n_stick == 0 else "stick-slip"


@dataclass(frozen=True)
class StructureMap:
    """Every contact's regime and each approximation's flag on a grid of (frequency, A).

    Attributes
    ----------
    freq_hz, A : 1-D arrays (the grid axes; ``A`` of the first contact)
    rows : tuple of dict
        One row per cell, frequency fastest: ``td_topology`` (first contact) and
        ``attractor`` of the motion from rest, ``regime[<contact>]`` and
        ``stick_fraction[<contact>]`` per contact, ``td_max_abs_multiplier``,
        ``td_wheel_unloading``, ``flag_<method>`` and ``reasons_<method>``.
    methods : tuple of str
    tolerances : Tolerances
    meta : dict
    """

    freq_hz: np.ndarray
    A: np.ndarray
    rows: tuple
    methods: tuple
    tolerances: Tolerances
    meta: dict = field(default_factory=dict)

    def grid(self, key: str) -> np.ndarray:
        """One column as a (len(A), len(freq_hz)) object array."""
        return np.array([r[key] for r in self.rows], dtype=object).reshape(self.A.size, self.freq_hz.size)

    def columns(self) -> dict:
        keys = list(self.rows[0])
        return {k: np.array([r[k] for r in self.rows], dtype=object) for k in keys}

    def sidecar(self) -> dict:
        side = dict(self.meta)
        side["tolerances"] = self.tolerances.__dict__
        side["regimes"] = {c: {str(v): int(n) for v, n in zip(*np.unique(self.grid(f"regime[{c}]").astype(str),
                                                                            return_counts=True))}
                           for c in self.meta.get("contacts", ())}
        return side


def structure_map(structure: Structure, freq_hz, A, *, methods=STRUCTURE_METHODS, harmonics: int = 25,
                  tolerances: Tolerances | None = None, executor=None, workers: int | None = None,
                  progress=None) -> StructureMap:
    """The map of ``structure`` over the grid ``freq_hz x A`` (module docstring)."""
    tol = tolerances or Tolerances()
    fs = np.asarray(freq_hz, dtype=float).ravel()
    As = np.asarray(A, dtype=float).ravel()
    if fs.size == 0 or As.size == 0:
        raise ValidationError("grid", (fs.size, As.size), "needs at least one frequency and one amplitude")
    if np.any(fs <= 0) or not np.all(np.isfinite(fs)):
        raise ValidationError("freq_hz", fs.tolist(), "must be finite and > 0 Hz")
    if np.any(As <= 0) or not np.all(np.isfinite(As)):
        raise ValidationError("A", As.tolist(), "must be finite and > 0")
    methods = tuple(_method(m) for m in methods)
    jobs = [StructureCellJob(structure, float(f), float(a), harmonics, tol, methods) for a in As for f in fs]
    rows = tuple(parallel_map(structure_cell, jobs, executor, workers, progress))
    meta = {"model": structure.as_dict(), "harmonics": harmonics, "methods": list(methods),
            "contacts": list(structure.contact_names), "exact_side": "motion from rest (shooting)"}
    return StructureMap(fs, As, rows, methods, tol, meta)

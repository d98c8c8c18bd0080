"""The periodic-solution protocol: one result type for every periodic solver.

Shooting on the exact time domain, the event-based harmonic balance, the DLFT and the
describing function all return a :class:`PeriodicSolution`. It owns the names and the
conventions that every consumer (continuation, cross-check, I/O, CLI, figures) reads:

- **time**: absolute time ``t`` (s) of the track (the excitation's origin). The orbit
  repeats after ``k T`` (``k`` = :attr:`PeriodicSolution.period_multiple`, ``T`` the
  primary track period); ``omega_base = omega / k`` is its base angular frequency.
- **phases**: an instant is given as its phase ``omega_base t mod 2 pi`` (rad), in
  ``[0, 2 pi)``; :attr:`PeriodicSolution.events` are ``(phase, kind)`` pairs sorted by
  phase, :attr:`PeriodicSolution.stick_intervals` ``[start, end]`` phase pairs with
  ``start`` in ``[0, 2 pi)`` and ``end = start + duration`` (so ``end`` may exceed
  ``2 pi`` for an interval that wraps).
- **harmonics**: the convention of :mod:`hbfric.fourier` at the base frequency
  ``omega_base`` (harmonic ``k`` is the excitation frequency).
- **status**: a :class:`Status`; ``success`` is ``status == Status.CONVERGED``;
  ``message`` says what happened and, on failure, what was reached.
- **stability**: the Floquet analysis of the orbit (:class:`hbfric.stability.Floquet`);
  ``stable`` is ``None`` when no analysis was possible (e.g. not converged).

What only one method has (the trajectory of a shooting solution, the event unknowns of
the harmonic balance, the samples of the DLFT) is its :attr:`PeriodicSolution.detail`,
an object with an ``evaluate(t)`` method; consumers that are not method-specific never
read it.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .errors import ValidationError
from .model import Oscillator, Track

if TYPE_CHECKING:  # the protocol sits below hbfric.stability and hbfric.structure's users
    from .stability import Floquet
    from .structure import Structure

TWO_PI = 2.0 * math.pi

__all__ = [
    "ContactResponse",
    "DofResponse",
    "Event",
    "EventKind",
    "Method",
    "PeriodicSolution",
    "Phase",
    "Status",
    "StructureResponse",
    "Topology",
    "WheelResponse",
    "TWO_PI",
]


class Method(enum.StrEnum):
    """The solver that produced a solution."""

    #: exact time domain: shooting on the event-driven closed-form solver
    SHOOTING = "shooting"
    #: event-based harmonic balance with the exact friction harmonics (and tail)
    EVENTS = "events"
    #: alternating frequency-time harmonic balance with the dynamic Lagrangian
    DLFT = "dlft"
    #: first-harmonic describing function (Den Hartog's slip, stick-slip extension)
    DESCRIBING = "describing"


class Status(enum.IntEnum):
    """How a solve ended (``0`` is success, like :class:`scipy.optimize.OptimizeResult`)."""

    #: a periodic solution within the stated residual, consistent with its assumptions
    CONVERGED = 0
    #: the iteration stopped at its bound; ``residual`` is what was reached
    NOT_CONVERGED = 1
    #: balanced, but the solution violates the assumptions of its topology
    #: (``violations`` lists them)
    INCONSISTENT = 2
    #: the response grows without bound (resonance without enough damping)
    UNBOUNDED = 3
    #: from the given start no periodic attractor was reached within the run-in bound
    NO_ATTRACTOR = 4
    #: the solver could not proceed (e.g. an accumulation of events, a budget)
    FAILED = 5


class EventKind(enum.StrEnum):
    """A switching event of the friction contact."""

    #: slip direction reverses without stick (``u'`` crosses zero)
    REVERSAL = "reversal"
    #: slip ends in stick (``u'`` reaches zero and the hold force is within ``mu_s N``)
    STICK = "stick"
    #: stick ends (the hold force reaches ``mu_s N``)
    BREAKAWAY = "breakaway"


class Phase(enum.IntEnum):
    """State of the friction contact; the value is the sign of ``u'``."""

    SLIP_NEGATIVE = -1
    STICK = 0
    SLIP_POSITIVE = 1


@dataclass(frozen=True)
class Event:
    """One switching event of an orbit.

    Attributes
    ----------
    phase : float
        ``omega_base t mod 2 pi`` (rad), in ``[0, 2 pi)``.
    kind : EventKind
    """

    phase: float
    kind: EventKind

    def __post_init__(self):
        object.__setattr__(self, "phase", float(self.phase) % TWO_PI)
        object.__setattr__(self, "kind", EventKind(self.kind))

    def time(self, omega_base: float) -> float:
        """The event's time within the orbit period, ``phase / omega_base`` (s)."""
        return self.phase / omega_base


@dataclass(frozen=True)
class Topology:
    """The cyclic sequence of slip ends over one orbit period.

    Parameters
    ----------
    events : tuple of (kind, s_after)
        ``kind`` is :attr:`EventKind.REVERSAL` or :attr:`EventKind.STICK` (a stick
        interval with its breakaway); ``s_after = +1/-1`` is the slip direction that
        follows it (after the breakaway for a stick). An empty tuple is the locked
        state.
    """

    events: tuple = ()

    def __post_init__(self):
        ev = []
        for i, (k, s) in enumerate(self.events):
            try:
                kind = EventKind(k)
            except ValueError:
                raise ValidationError(f"events[{i}]", k, "kind must be 'reversal' or 'stick'") from None
            if kind is EventKind.BREAKAWAY:
                raise ValidationError(f"events[{i}]", k, "kind must be 'reversal' or 'stick'")
            if s not in (-1, 1):
                raise ValidationError(f"events[{i}]", s, "direction after must be +1 or -1")
            ev.append((kind, int(s)))
        # the slip before event i is the slip after event i-1; a reversal flips it
        for i, (k, s) in enumerate(ev):
            if k is EventKind.REVERSAL and s != -ev[i - 1][1]:
                raise ValidationError(f"events[{i}]", (str(k), s), "a reversal must flip the slip direction")
        object.__setattr__(self, "events", tuple(ev))

    @property
    def locked(self) -> bool:
        """No slip at all (the suspension is locked)."""
        return not self.events

    @property
    def n_stick(self) -> int:
        """Stick intervals per orbit period."""
        return sum(1 for k, _ in self.events if k is EventKind.STICK)

    @property
    def label(self) -> str:
        """``"locked"``, ``"slip"`` (pure sliding) or ``"stick-slip(n)"``."""
        if self.locked:
            return "locked"
        if self.n_stick == 0:
            return "slip"
        return f"stick-slip({self.n_stick})"

    @property
    def symmetric(self) -> bool:
        """The second half of the sequence mirrors the first (``s -> -s``): the
        topology a half-wave symmetric orbit ``u(t + T/2) = -u(t)`` has."""
        n = len(self.events)
        if n == 0 or n % 2:
            return n == 0
        h = n // 2
        return all(self.events[i + h] == (self.events[i][0], -self.events[i][1]) for i in range(h))

    def __str__(self):
        return self.label

    @classmethod
    def pure_slip(cls) -> "Topology":
        """Two reversals per period (slip+ then slip-)."""
        return cls(((EventKind.REVERSAL, -1), (EventKind.REVERSAL, 1)))

    @classmethod
    def two_stick(cls) -> "Topology":
        """Two stick intervals per period (as at 6 Hz, 566 um on the seed's model)."""
        return cls(((EventKind.STICK, -1), (EventKind.STICK, 1)))

    @classmethod
    def from_phases(cls, phases) -> "Topology":
        """The topology of a cyclic sequence of contact phases over one orbit period.

        Parameters
        ----------
        phases : sequence of Phase (or -1, 0, +1)
            The phases in time order (consecutive repeats allowed); the sequence is
            cyclic (the last phase is followed by the first).
        """
        seq = [Phase(int(p)) for p in phases]
        seq = [p for i, p in enumerate(seq) if i == 0 or p != seq[i - 1]]
        while len(seq) > 1 and seq[-1] == seq[0]:
            seq.pop()
        if all(p is Phase.STICK for p in seq):
            return cls(())
        if all(p is not Phase.STICK for p in seq) and len(seq) == 1:
            raise ValidationError("phases", [int(p) for p in phases], "a periodic orbit cannot slip one way only")
        events = []
        n = len(seq)
        for i, p in enumerate(seq):
            nxt = seq[(i + 1) % n]
            if p is Phase.STICK:
                continue
            if nxt is Phase.STICK:
                after = seq[(i + 2) % n]
                events.append((EventKind.STICK, int(after) if after is not Phase.STICK else int(p)))
            else:
                events.append((EventKind.REVERSAL, int(nxt)))
        return cls(tuple(events))


@dataclass(frozen=True)
class DofResponse:
    """The periodic response of one DOF of a structure.

    Attributes
    ----------
    name : str
    x_harmonics, acc_harmonics : ndarray of complex
        ``X_0..X_H`` of the coordinate ``x_i`` (m, or rad for a rotation) and of its
        absolute acceleration ``x_i'' + r_i eta''`` (m/s^2).
    x1_amplitude : float
        ``|X_k|`` at the excitation frequency.
    peak_x, rms_acc, peak_acc : float
    """

    name: str
    x_harmonics: np.ndarray
    acc_harmonics: np.ndarray
    x1_amplitude: float
    peak_x: float
    rms_acc: float
    peak_acc: float

    def summary(self) -> dict:
        return {"x1_amplitude": self.x1_amplitude, "peak_x": self.peak_x, "rms_acc_m_s2": self.rms_acc,
                "peak_acc_m_s2": self.peak_acc}


@dataclass(frozen=True)
class ContactResponse:
    """The periodic response of one friction contact: its own stick/slip sequence.

    Attributes
    ----------
    name : str
    topology : Topology
    events : tuple of Event
        Sorted by phase (same convention as :attr:`PeriodicSolution.events`).
    stick_intervals : ndarray (n, 2)
        ``[start, end]`` phases (rad).
    stick_fraction : float
    g_harmonics, f_harmonics : ndarray of complex
        The slip coordinate ``g_j`` (m) and the friction force ``f_j`` (N).
    peak_g : float
        ``max |g_j|`` (m).
    """

    name: str
    topology: Topology
    events: tuple
    stick_intervals: np.ndarray
    stick_fraction: float
    g_harmonics: np.ndarray
    f_harmonics: np.ndarray
    peak_g: float

    def __post_init__(self):
        object.__setattr__(self, "events", tuple(sorted(self.events, key=lambda e: e.phase)))
        object.__setattr__(self, "stick_intervals", np.asarray(self.stick_intervals, float).reshape(-1, 2))

    def summary(self) -> dict:
        return {"topology": self.topology.label, "stick_fraction": self.stick_fraction, "peak_g_m": self.peak_g,
                "event_phases_rad": [e.phase for e in self.events],
                "event_kinds": [str(e.kind) for e in self.events]}


@dataclass(frozen=True)
class WheelResponse:
    """The dynamic wheel-rail contact force of one wheel: ``dq_harmonics`` (N), ``rms_dq``,
    ``peak_dq`` (N), ``dq_over_q0 = peak_dq / Q0``."""

    name: str
    dq_harmonics: np.ndarray
    rms_dq: float
    peak_dq: float
    dq_over_q0: float

    def summary(self) -> dict:
        return {"rms_dq_N": self.rms_dq, "peak_dq_N": self.peak_dq, "dq_over_q0": self.dq_over_q0,
                "wheel_unloading": bool(self.dq_over_q0 >= 1.0) if math.isfinite(self.dq_over_q0) else None}


@dataclass(frozen=True)
class StructureResponse:
    """Per-DOF, per-contact and per-wheel results of a multi-DOF periodic solution,
    named by the structure's names. :attr:`PeriodicSolution.response` holds it; the
    solution's own scalar fields then describe the *primary* members (the first contact,
    the structure's ``primary_dof``, the first wheel).
    """

    dofs: tuple
    contacts: tuple
    wheels: tuple = ()

    def dof(self, name: str) -> DofResponse:
        return _by_name(self.dofs, name, "dof")

    def contact(self, name: str) -> ContactResponse:
        return _by_name(self.contacts, name, "contact")

    def wheel(self, name: str) -> WheelResponse:
        return _by_name(self.wheels, name, "wheel")

    def summary(self) -> dict:
        """``{"dofs": {name: {...}}, "contacts": {...}, "wheels": {...}}``."""
        return {"dofs": {d.name: d.summary() for d in self.dofs},
                "contacts": {c.name: c.summary() for c in self.contacts},
                "wheels": {w.name: w.summary() for w in self.wheels}}

    def row(self) -> dict:
        """Flat CSV columns ``<quantity>[<name>]`` (numbers and short strings only)."""
        out = {}
        for group in ("dofs", "contacts", "wheels"):
            for name, vals in self.summary()[group].items():
                for key, v in vals.items():
                    if not isinstance(v, list):
                        out[f"{key}[{name}]"] = v
        return out


def _by_name(items, name, what):
    for it in items:
        if it.name == name:
            return it
    raise ValidationError(what, name, f"unknown {what}; known: {', '.join(i.name for i in items)}")


@dataclass(frozen=True)
class PeriodicSolution:
    """A periodic steady state of the oscillator, from any solver.

    SI units; phases and harmonics in the conventions of the module docstring.

    Attributes
    ----------
    model, track : the inputs
    method : Method
    status : Status
    message : str
        What happened; on failure why, and what was reached.
    period_multiple : int
        ``k``: the orbit repeats after ``k T`` (1, or a period-``k`` subharmonic).
    topology : Topology
        The stick/slip sequence of the orbit.
    events : tuple of Event
        The switching events of one orbit period, sorted by phase.
    stick_intervals : ndarray, shape (n, 2)
        ``[start, end]`` phases (rad) of each stick interval.
    stick_fraction : float
        Time stuck over the orbit period.
    u_harmonics, F_harmonics, acc_harmonics, dq_harmonics : ndarray of complex
        ``X_0..X_H`` of the suspension deflection ``u`` (m), the friction force ``F``
        (N), the body acceleration ``z''`` (m/s^2) and the dynamic wheel-rail contact
        force ``dQ`` (N).
    u1_amplitude : float
        Amplitude of ``u`` at the excitation frequency, ``|X_k|`` (m).
    peak_u : float
        ``max |u|`` (m).
    rms_acc, peak_acc : float
        rms and peak of ``z''`` (m/s^2).
    rms_dq, peak_dq : float
        rms and peak of ``dQ`` (N).
    dq_over_q0 : float
        ``peak_dq / Q0``.
    residual : float
        The final residual, in the norm :attr:`residual_norm` names.
    residual_norm : str
        What :attr:`residual` measures.
    iterations : int
        Newton (or fixed-point) steps.
    evaluations : int
        Residual evaluations (each simulated period counts once for shooting).
    consistent : bool
        The solution satisfies the assumptions of its topology (always ``True`` for the
        exact time domain).
    violations : tuple of str
        The violated assumptions when not consistent.
    floquet : hbfric.stability.Floquet or None
        The orbit's Floquet analysis; ``stable``, ``max_abs_multiplier`` and
        ``floquet_multipliers`` read it.
    solve_time_s : float
        Wall time of the solve (s).
    detail : object
        Method-specific data with an ``evaluate(t)`` method (see each solver).
    response : StructureResponse or None
        Per-DOF, per-contact and per-wheel results (multi-DOF structures only).
    """

    model: "Oscillator | Structure"
    track: Track
    method: Method
    status: Status
    message: str
    period_multiple: int
    topology: Topology
    events: tuple
    stick_intervals: np.ndarray
    stick_fraction: float
    u_harmonics: np.ndarray
    F_harmonics: np.ndarray
    acc_harmonics: np.ndarray
    dq_harmonics: np.ndarray
    u1_amplitude: float
    peak_u: float
    rms_acc: float
    peak_acc: float
    rms_dq: float
    peak_dq: float
    dq_over_q0: float
    residual: float
    residual_norm: str
    iterations: int
    evaluations: int
    consistent: bool = True
    violations: tuple = ()
    floquet: Floquet | None = None
    solve_time_s: float = 0.0
    detail: object = field(default=None, repr=False, compare=False)
    response: StructureResponse | None = None

    def __post_init__(self):
        object.__setattr__(self, "method", Method(self.method))
        object.__setattr__(self, "status", Status(self.status))
        object.__setattr__(self, "events", tuple(sorted(self.events, key=lambda e: e.phase)))
        object.__setattr__(self, "violations", tuple(self.violations))
        si = np.asarray(self.stick_intervals, dtype=float).reshape(-1, 2)
        object.__setattr__(self, "stick_intervals", si)

    # ------------------------------------------------------------------ status
    @property
    def success(self) -> bool:
        """``status == Status.CONVERGED``."""
        return self.status is Status.CONVERGED

    # --------------------------------------------------------------- stability
    @property
    def stable(self) -> bool | None:
        """Asymptotically stable (every ``|lambda| < 1``; the locked state counts as
        stable, neutrally); ``None`` without a Floquet analysis."""
        return None if self.floquet is None else bool(self.floquet.stable)

    @property
    def max_abs_multiplier(self) -> float:
        """``max |lambda|`` (NaN without a Floquet analysis)."""
        return math.nan if self.floquet is None else float(self.floquet.max_abs)

    @property
    def floquet_multipliers(self) -> np.ndarray:
        """The Floquet multipliers over the orbit period (complex; empty without analysis)."""
        return np.zeros(0, complex) if self.floquet is None else np.asarray(self.floquet.multipliers)

    # --------------------------------------------------------------- frequency
    @property
    def freq_hz(self) -> float:
        """Excitation (primary track) frequency (Hz)."""
        return self.track.primary.freq_hz

    @property
    def omega(self) -> float:
        """Excitation angular frequency (rad/s)."""
        return self.track.primary.omega

    @property
    def omega_base(self) -> float:
        """Base angular frequency of the orbit, ``omega / k`` (rad/s)."""
        return self.omega / self.period_multiple

    @property
    def period(self) -> float:
        """Orbit period ``k T`` (s)."""
        return TWO_PI / self.omega_base

    @property
    def excitation_period(self) -> float:
        """Primary track period ``T`` (s)."""
        return TWO_PI / self.omega

    @property
    def amp_m(self) -> float:
        """Amplitude of the primary track harmonic (m)."""
        return self.track.primary.amp_m

    @property
    def A(self) -> float:
        """Non-dimensional amplitude ``M omega^2 eta0 / (mu_s N)`` of the primary harmonic."""
        return self.model.amplitude_ratio(self.amp_m, self.freq_hz)

    # ---------------------------------------------------------------- response
    @property
    def locked(self) -> bool:
        """The suspension never slips."""
        return self.topology.locked

    @property
    def n_harmonics(self) -> int:
        """``H``: the highest harmonic index held."""
        return len(self.u_harmonics) - 1

    @property
    def u1_phase(self) -> float:
        """Phase ``arg X_k`` of ``u`` at the excitation frequency (rad)."""
        k = self.period_multiple
        return float(np.angle(self.u_harmonics[k])) if len(self.u_harmonics) > k else 0.0

    @property
    def stick_intervals_per_period(self) -> int:
        """Stick intervals per orbit period (the locked state counts one)."""
        return 1 if self.locked else int(len(self.stick_intervals))

    @property
    def wheel_unloading(self) -> bool | None:
        """``dQ/Q0 >= 1``: the wheel unloads and the model's permanent contact no longer
        holds; ``None`` when not known."""
        return bool(self.dq_over_q0 >= 1.0) if math.isfinite(self.dq_over_q0) else None

    def evaluate(self, t):
        """The orbit at times ``t`` (s).

        Returns
        -------
        dict of ndarray
            ``t, u, v, F, z_acc, dQ, phase`` (SI; ``phase`` 0 stick, +-1 slip direction).
        """
        if self.detail is None or not hasattr(self.detail, "evaluate"):
            raise AttributeError(f"a {self.method} solution without detail cannot be evaluated")
        return self.detail.evaluate(np.atleast_1d(np.asarray(t, dtype=float)))

    # ----------------------------------------------------------------- records
    def summary(self) -> dict:
        """The scalar results as a JSON-ready dict (SI units in the key names)."""
        return {
            "method": str(self.method),
            "status": self.status.name.lower(),
            "success": self.success,
            "message": self.message,
            "freq_hz": self.freq_hz,
            "amp_m": self.amp_m,
            "A": self.A,
            "period_multiple": self.period_multiple,
            "harmonics": self.n_harmonics,
            "topology": self.topology.label,
            "locked": self.locked,
            "u1_amplitude_m": self.u1_amplitude,
            "u1_phase_rad": self.u1_phase,
            "peak_u_m": self.peak_u,
            "rms_acc_m_s2": self.rms_acc,
            "peak_acc_m_s2": self.peak_acc,
            "rms_dq_N": self.rms_dq,
            "peak_dq_N": self.peak_dq,
            "dq_over_q0": self.dq_over_q0,
            "wheel_unloading": self.wheel_unloading,
            "stick_fraction": self.stick_fraction,
            "stick_intervals_per_period": self.stick_intervals_per_period,
            "event_phases_rad": [e.phase for e in self.events],
            "event_kinds": [str(e.kind) for e in self.events],
            "stable": self.stable,
            "max_abs_multiplier": None if self.floquet is None else self.max_abs_multiplier,
            "floquet_multipliers": [[float(z.real), float(z.imag)] for z in self.floquet_multipliers],
            "residual": self.residual,
            "residual_norm": self.residual_norm,
            "iterations": self.iterations,
            "evaluations": self.evaluations,
            "consistent": self.consistent,
            "violations": list(self.violations),
            "solve_time_s": self.solve_time_s,
        } | ({} if self.response is None else {"structure": self.response.summary()})

    def row(self) -> dict:
        """The scalar results as one flat CSV row (numbers and short strings only)."""
        s = self.summary()
        lam = self.floquet_multipliers
        row = {k: v for k, v in s.items() if not isinstance(v, (list, dict))}
        row["events"] = " ".join(f"{k}@{p:.12g}" for k, p in zip(s["event_kinds"], s["event_phases_rad"]))
        row["violations"] = "; ".join(self.violations)
        for i in range(2):
            row[f"multiplier_{i + 1}_re"] = float(lam[i].real) if i < len(lam) else math.nan
            row[f"multiplier_{i + 1}_im"] = float(lam[i].imag) if i < len(lam) else math.nan
        if self.response is not None:
            row.update(self.response.row())
        return row

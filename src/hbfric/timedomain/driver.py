"""The switching driver: one event loop for every phase integrator of the time domain.

The motion of the model in :mod:`hbfric.model` is a sequence of phases (stick, slip in
direction ``s = sign(u') = +-1``). The driver owns what does not depend on how a phase
is integrated:

* the **decision** of the phase entered from a state ``(t, u, u')`` (:func:`decide`):
  slip in ``sign(u')`` if moving; else stick if the hold force
  ``h = k u + M eta''(t)`` satisfies ``|h| < mu_s N`` (or ``|h| = mu_s N`` with ``|h|``
  decreasing); else slip in the direction of ``-h``;
* the **events**: a slip ends at the first zero of ``u'`` (then it sticks or reverses by
  the rule above), a stick at the first ``|h| = mu_s N`` (breakaway in the direction
  of ``-h``);
* the bookkeeping (segments, events, the end of the span, a final stop, the event
  budget and the detection of an accumulation of events at one instant);
* the :class:`Trajectory` with its dense evaluation.

A *phase integrator* supplies the rest (the closed form of
:mod:`hbfric.timedomain.closed_form`, or ``solve_ivp`` in :mod:`hbfric.timedomain.ivp`):

``model, track, excitation``
    the inputs; ``excitation.eta_ddot(t)`` is ``eta''`` on an array (m/s^2).
``static_limit``
    the static friction limit as the decisions apply it (N).
``hold(u, t)``, ``hold_rate(t)``
    ``k u + M eta''(t)`` and ``M eta'''(t)`` for one time (N, N/s).
``permanent(u)``
    whether a stick at ``u`` provably never ends.
``stick(t, u, t_end)``, ``slip(t, u, v, s, t_end)``
    the phase from ``t``: a :class:`PhaseEnd`.
``rest_piece(t, u, phase)``
    a zero-length piece of ``phase`` at rest at ``t`` (closes a span ending on an event).
``rhs_evaluations``
    right-hand-side evaluations so far (0 for a closed form).

A piece (one segment's motion) has ``state(t, eta_ddot) -> (u, u', u'', F)`` on arrays of
absolute times ``t`` inside its segment.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import SolverError, ValidationError
from ..model import Oscillator, Track
from ..solution import EventKind, Phase

__all__ = [
    "EV_BREAKAWAY",
    "EV_REVERSAL",
    "EV_STICK",
    "Events",
    "PHASE_NAMES",
    "PhaseEnd",
    "SLIP_NEG",
    "SLIP_POS",
    "STICK",
    "StopReason",
    "Trajectory",
    "TrajectoryState",
    "decide",
    "run",
]

#: Phase labels of the segments (the integer values are the sign of ``u'``).
STICK, SLIP_POS, SLIP_NEG = Phase.STICK, Phase.SLIP_POSITIVE, Phase.SLIP_NEGATIVE
PHASE_NAMES = {STICK: "stick", SLIP_POS: "slip+", SLIP_NEG: "slip-"}

#: Event kinds (:class:`hbfric.solution.EventKind`; equal to the strings of their values).
EV_STICK = EventKind.STICK  # slip ended (u' = 0) and the motion sticks
EV_REVERSAL = EventKind.REVERSAL  # slip ended (u' = 0) and the motion slips the other way
EV_BREAKAWAY = EventKind.BREAKAWAY  # stick ended (|k u + M eta''| = mu_s N)

#: more events than this at one instant: the switching does not resolve (Zeno)
MAX_SAME_INSTANT = 16


class StopReason(enum.Enum):
    """How a simulated span ended."""

    #: the span was integrated to its end
    END_OF_SPAN = "end of span"
    #: the last phase is a stick that provably never ends
    AT_REST = "at rest"


@dataclass(frozen=True)
class PhaseEnd:
    """The end of one phase from a phase integrator.

    Attributes
    ----------
    t : float or None
        Time of the event that ends the phase (s); ``None`` when the phase lasts to the
        end of the span.
    u, v : float
        State at that event, or at the end of the span (m, m/s).
    piece : object
        The phase's motion (``state(t, eta_ddot)``).
    """

    t: float | None
    u: float
    v: float
    piece: object


def decide(hold: float, hold_rate: float, v: float, static_limit: float) -> Phase:
    """The phase entered with rate ``v`` (m/s) under the hold force ``h = k u + M eta''``
    (N) changing at ``hold_rate`` (N/s): slip in ``sign(v)`` if moving; stick if
    ``|h| < static_limit``, or ``|h| == static_limit`` with ``|h|`` decreasing
    (``h h' < 0``); else slip in the direction of ``-h``."""
    if v > 0:
        return SLIP_POS
    if v < 0:
        return SLIP_NEG
    if abs(hold) < static_limit:
        return STICK
    if abs(hold) == static_limit and hold * hold_rate < 0:
        return STICK  # on the boundary with |h| decreasing
    return SLIP_POS if hold < 0 else SLIP_NEG


def _enter(integ, t: float, u: float, v: float) -> Phase:
    """:func:`decide` with the integrator's hold force (its rate only on the boundary)."""
    if v != 0.0:
        return SLIP_POS if v > 0 else SLIP_NEG
    h = integ.hold(u, t)
    rate = integ.hold_rate(t) if abs(h) == integ.static_limit else 0.0
    return decide(h, rate, 0.0, integ.static_limit)


@dataclass(frozen=True)
class Events:
    """The events of a trajectory (arrays of equal length).

    Attributes
    ----------
    t : ndarray
        Event times (s).
    kind : tuple of EventKind
        ``stick`` (slip ended, motion sticks), ``reversal`` (slip ended, slips the
        other way), ``breakaway`` (stick ended).
    u : ndarray
        Displacement ``u`` at the event (m).
    phase_after : ndarray of int
        Phase label after the event (``0`` stick, ``+1`` / ``-1`` slip).
    """

    t: np.ndarray
    kind: tuple
    u: np.ndarray
    phase_after: np.ndarray

    def __len__(self):
        return len(self.t)


@dataclass(frozen=True)
class TrajectoryState:
    """Dense output of a trajectory at sample times ``t`` (all arrays, SI units).

    Attributes
    ----------
    t : time (s); u, v, a : ``u, u', u''`` (m, m/s, m/s^2); z_acc : suspended-mass
    acceleration ``z'' = u'' + eta''`` (m/s^2); F : friction force (N);
    dQ : dynamic wheel-rail contact force ``m eta'' + M z''`` (N);
    phase : ``0`` stick, ``+1``/``-1`` slip; eta, eta_ddot : track (m, m/s^2).
    """

    t: np.ndarray
    u: np.ndarray
    v: np.ndarray
    a: np.ndarray
    z_acc: np.ndarray
    F: np.ndarray
    dQ: np.ndarray
    phase: np.ndarray
    eta: np.ndarray
    eta_ddot: np.ndarray


@dataclass(frozen=True)
class Trajectory:
    """A simulated span: segments, events and dense evaluation.

    Attributes
    ----------
    model, track : the inputs (with an ``eta_ddot`` override of the ``solve_ivp`` path
        the override, not the track, drives the motion; the track then only fills
        ``eta`` in the output).
    t0, t_end : float
        Time span simulated (s).
    seg_t0, seg_t1 : ndarray
        Start and end of each segment (s).
    seg_phase : ndarray of int
        Phase of each segment: ``0`` stick, ``+1`` slip with ``u' > 0``, ``-1``.
    seg_u0, seg_v0 : ndarray
        State at each segment's start.
    events : Events
        The switching events in time order.
    stop_reason : StopReason
        ``AT_REST`` when the motion has come to rest for good: the last segment is a
        stick that provably never ends (``k |u_s| + max |M eta''| < mu_s N``).
    stop_time : float or None
        Start of that final stick (s), or ``None``.
    final_u, final_v : float
        State at ``t_end`` (m, m/s).
    n_rhs : int
        Right-hand-side evaluations of the slip ODE (``solve_ivp`` path; 0 for the
        closed form).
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
    stop_reason: StopReason
    stop_time: float | None
    final_u: float
    final_v: float
    n_rhs: int = 0
    _pieces: tuple = field(repr=False, default=())
    _excitation: object = field(repr=False, default=None)

    @property
    def stopped(self) -> bool:
        """The motion has come to rest for good (:attr:`stop_reason` ``AT_REST``)."""
        return self.stop_reason is StopReason.AT_REST

    @property
    def n_events(self) -> int:
        return len(self.events)

    def segment_index(self, t) -> np.ndarray:
        """Index of the segment containing each time in ``t``."""
        t = np.asarray(t, dtype=float)
        if np.any(t < self.t0 - 1e-12 * max(1.0, abs(self.t0))) or np.any(
            t > self.t_end + 1e-12 * max(1.0, abs(self.t_end))
        ):
            raise ValidationError("t", "outside", f"must lie in [{self.t0}, {self.t_end}] s")
        idx = np.searchsorted(self.seg_t1, t, side="left")
        return np.clip(idx, 0, len(self.seg_t0) - 1)

    def evaluate(self, t) -> TrajectoryState:
        """Dense output at the times ``t`` (s): see :class:`TrajectoryState`.

        Each segment is evaluated by its own piece (the closed form: exact up to
        rounding; ``solve_ivp``: its dense output), so the friction force keeps its
        true jumps.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        idx = self.segment_index(t)
        edd = self._excitation.eta_ddot(t)
        u = np.empty_like(t)
        v = np.empty_like(t)
        a = np.empty_like(t)
        F = np.empty_like(t)
        for j in sorted(set(idx.tolist())):  # not np.unique: it imports numpy.ma
            sel = idx == j
            u[sel], v[sel], a[sel], F[sel] = self._pieces[j].state(t[sel], edd[sel])
        z_acc = a + edd
        dQ = self.model.m * edd + self.model.M * z_acc
        eta = self.track.eta(t)
        return TrajectoryState(t, u, v, a, z_acc, F, dQ, self.seg_phase[idx].astype(int), eta, edd)

    def sample(self, dt: float | None = None, n: int | None = None, include_events: bool = True):
        """Dense output on a uniform grid (step ``dt`` s or ``n`` points), plus the
        instants just before and after every event when ``include_events``."""
        if n is None:
            if dt is None:
                dt = (self.t_end - self.t0) / 2000.0
            if not (dt > 0 and math.isfinite(dt)):
                raise ValidationError("dt", dt, "must be a positive finite time step (s)")
            n = int(math.floor((self.t_end - self.t0) / dt)) + 1
        t = np.linspace(self.t0, self.t_end, max(int(n), 2))
        if include_events and len(self.seg_t0) > 1:
            ends = self.seg_t1[:-1]
            t = np.union1d(t, ends)
        return self.evaluate(t)


class _Record:
    """The segments and events collected by :func:`run`."""

    def __init__(self):
        self.seg_t0, self.seg_t1, self.seg_ph, self.seg_u0, self.seg_v0, self.pieces = [], [], [], [], [], []
        self.ev_t, self.ev_kind, self.ev_u, self.ev_ph = [], [], [], []

    def segment(self, t0, t1, phase, u0, v0, piece):
        self.seg_t0.append(t0)
        self.seg_t1.append(t1)
        self.seg_ph.append(int(phase))
        self.seg_u0.append(u0)
        self.seg_v0.append(v0)
        self.pieces.append(piece)

    def event(self, t, kind, u, phase_after):
        self.ev_t.append(t)
        self.ev_kind.append(kind)
        self.ev_u.append(u)
        self.ev_ph.append(int(phase_after))


def run(integ, t0: float, u0: float, v0: float, t_end: float, max_events: int) -> Trajectory:
    """Integrate the motion from ``(u0, v0)`` at ``t0`` to ``t_end`` with the phase
    integrator ``integ`` (see the module docstring).

    Raises
    ------
    SolverError
        ``"zeno"`` when more than :data:`MAX_SAME_INSTANT` events fall on one instant
        (a degenerate stick/slip boundary); ``"max_events"`` beyond ``max_events``.
    """
    rec = _Record()
    t, u, v = t0, u0, v0
    phase = _enter(integ, t, u, v)
    stop, stop_time = StopReason.END_OF_SPAN, None
    final_u, final_v = u, v
    same_instant = 0
    while True:
        if phase == STICK:
            if integ.permanent(u):
                rec.segment(t, t_end, STICK, u, 0.0, integ.rest_piece(t, u, STICK))
                stop, stop_time = StopReason.AT_REST, t
                final_u, final_v = u, 0.0
                break
            end = integ.stick(t, u, t_end)
            rec.segment(t, t_end if end.t is None else end.t, STICK, u, 0.0, end.piece)
            if end.t is None:
                final_u, final_v = u, 0.0
                break
            t_new = end.t
            phase = SLIP_POS if integ.hold(u, t_new) < 0 else SLIP_NEG
            rec.event(t_new, EV_BREAKAWAY, u, phase)
            t, v = t_new, 0.0
        else:
            end = integ.slip(t, u, v, phase, t_end)
            rec.segment(t, t_end if end.t is None else end.t, phase, u, v, end.piece)
            if end.t is None:
                final_u, final_v = end.u, end.v
                break
            t, u, v = end.t, end.u, 0.0
            new_phase = _enter(integ, t, u, 0.0)
            rec.event(t, EV_STICK if new_phase == STICK else EV_REVERSAL, u, new_phase)
            phase = new_phase
        if len(rec.ev_t) >= 2 and rec.ev_t[-1] == rec.ev_t[-2]:
            same_instant += 1
            if same_instant > MAX_SAME_INSTANT:
                raise SolverError(
                    "zeno",
                    f"{same_instant} events at the same instant t = {t:.17g} s (u = {u:.6g} m): the switching "
                    f"does not resolve (a degenerate stick/slip boundary); reached {len(rec.ev_t)} events",
                    reached={"t": t, "u": u, "n_events": len(rec.ev_t)},
                )
        else:
            same_instant = 0
        if len(rec.ev_t) > max_events:
            raise SolverError(
                "max_events",
                f"more than {max_events} events before t = {t:.6g} s "
                f"(of {t0:.6g}..{t_end:.6g} s); raise the event budget (max_events)",
                reached={"t": t, "u": u, "n_events": len(rec.ev_t)},
            )
        if t >= t_end:
            # the event fell on the end of the span: close with a zero-length segment
            # of the new phase, for evaluation at t_end
            final_u, final_v = u, v
            rec.segment(t, t_end, phase, u, 0.0, integ.rest_piece(t, u, phase))
            break
    events = Events(np.array(rec.ev_t, dtype=float), tuple(rec.ev_kind), np.array(rec.ev_u, dtype=float),
                    np.array(rec.ev_ph, dtype=int))
    return Trajectory(
        model=integ.model,
        track=integ.track,
        t0=t0,
        t_end=t_end,
        seg_t0=np.array(rec.seg_t0),
        seg_t1=np.array(rec.seg_t1),
        seg_phase=np.array(rec.seg_ph, dtype=int),
        seg_u0=np.array(rec.seg_u0),
        seg_v0=np.array(rec.seg_v0),
        events=events,
        stop_reason=stop,
        stop_time=stop_time,
        final_u=final_u,
        final_v=final_v,
        n_rhs=int(integ.rhs_evaluations),
        _pieces=tuple(rec.pieces),
        _excitation=integ.excitation,
    )

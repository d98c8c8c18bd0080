"""Topologies and event unknowns of the event-based balance read off the exact time domain.

The event-based balance (:mod:`.events`) needs the cyclic sequence of slip ends of the
orbit (its :class:`~hbfric.solution.Topology`) and a start for its event unknowns
``z`` (instants in rad of ``tau = omega_base t``, stuck displacements in units of the
lock zone ``z_l``). The exact time domain gives both: from a steady state or from any
run that has settled.
"""

from __future__ import annotations

import numpy as np

from ..errors import SolverError, ValidationError
from ..solution import TWO_PI, EventKind, Topology
from .nondim import check_period_multiple as _period_multiple

REVERSAL = EventKind.REVERSAL
STICK_EVENT = EventKind.STICK

__all__ = ["guess_from_steady_state", "guess_from_trajectory"]


def guess_from_steady_state(ss) -> tuple[Topology, np.ndarray]:
    """Topology and event unknowns from an exact time-domain steady state
    (a shooting :class:`hbfric.solution.PeriodicSolution`), over its orbit period ``P = k T``
    (``k = ss.period_multiple``; solve with ``HBOptions(period_multiple=k)``).

    Built from the trajectory's phases over the orbit period ``[t_s, t_s + P]``: pieces
    shorter than ``1e-9 P`` are dropped and neighbouring pieces of the same phase
    merged. A zero-length stick (slip ends exactly at the static limit and breaks
    away at once, as when ``mu_s = mu_k``) or a zero-length slip between events at
    the same instant thereby disappears: between two slips of opposite direction it is
    a reversal, between two of the same direction a touch (``u' = 0`` without a
    change of direction), which the topology needs no event for.

    Raises
    ------
    SolverError
        ``"topology"`` when the phases give no periodic slip sequence (e.g. a single
        slip direction throughout).
    """
    if ss.locked:
        return Topology(()), np.array([ss.detail.trajectory.seg_u0[0] / ss.model.lock_zone])
    traj = ss.detail.trajectory
    zl = ss.model.lock_zone
    k_orbit = int(getattr(ss, "period_multiple", 1))
    w = ss.omega / k_orbit  # tau = (omega / k) t over the orbit period
    T = ss.period  # the orbit period k T
    t_s = float(ss.detail.t_section)
    t_end = t_s + T
    # phases over one period, as (phase, start, end); the run-in is not part of it
    segs = []
    for ph, a, b in zip(traj.seg_phase, traj.seg_t0, traj.seg_t1):
        a, b = max(float(a), t_s), min(float(b), t_end)
        if b - a <= 1e-9 * T:
            continue
        if segs and segs[-1][0] == int(ph):
            segs[-1][2] = b
        else:
            segs.append([int(ph), a, b])
    if len(segs) > 1 and segs[0][0] == segs[-1][0]:  # the section cut one phase in two
        ph, a, b = segs.pop()
        segs[0] = [ph, a - T, segs[0][2]]
    if len(segs) == 1 and segs[0][0] == 0:
        return Topology(()), np.array([float(traj.evaluate([0.5 * (segs[0][1] + segs[0][2])]).u[0]) / zl])
    if len(segs) < 2:
        raise SolverError("topology", f"the exact steady state has no periodic slip sequence "
                                      f"(phases over the period: {[g[0] for g in segs]})", reached=ss)
    if segs[-1][0] == 0:  # the period would open with a breakaway: start at that stick
        ph, a, b = segs.pop()
        segs.insert(0, [ph, a - T, b - T])
    shift = (w * t_s) % TWO_PI

    def tau(t):
        return w * (t - t_s) + shift

    events, z = [], []
    n = len(segs)
    for k, (ph, a, b) in enumerate(segs):
        if ph == 0:
            after = segs[(k + 1) % n][0]
            mid = t_s + (0.5 * (a + b) - t_s) % T  # the same stuck state, inside the computed period
            us = float(traj.evaluate([min(max(mid, traj.t0), traj.t_end)]).u[0]) / zl
            events.append((STICK_EVENT, after))
            z += [tau(a), tau(b), us]
        elif segs[k - 1][0] != 0:  # slip after slip (of the other direction): a reversal
            events.append((REVERSAL, ph))
            z.append(tau(a))
    return Topology(tuple(events)), np.array(z)


def guess_from_trajectory(traj, t_start: float, period_multiple: int = 1) -> tuple[Topology, np.ndarray]:
    """Topology and event unknowns of one orbit period read off a time-domain run.

    The orbit period is ``k T`` (``k = period_multiple``, ``T`` the primary track
    period). The events of :class:`hbfric.timedomain.Trajectory` ``traj`` from the first
    slip end at or after ``t_start`` over ``k T`` give the topology (each stick with the
    breakaway that ends it) and the unknowns in ``tau = (omega/k) t``. A stick whose
    breakaway lies beyond the run is closed by the breakaway one orbit period earlier
    (a periodic motion). The run should have settled on its attractor by ``t_start``
    and extend at least ``k T`` beyond it.

    Returns
    -------
    (Topology, ndarray)
        For a motion without event over ``[t_start, t_start + k T]`` (locked): the
        empty topology and the stuck displacement (units of ``z_l``).

    Raises
    ------
    ValidationError
        When the run is flat, shorter than ``t_start + k T`` or has no slip end there.
    """
    k = _period_multiple(period_multiple)
    track, model = traj.track, traj.model
    if track.is_flat:
        raise ValidationError("track", "flat", "a periodic orbit needs a track irregularity")
    T = k / track.primary.freq_hz
    wb = track.primary.omega / k
    if not traj.t0 <= t_start <= traj.t_end - T * (1 - 1e-12):
        raise ValidationError("t_start", t_start, f"must lie in [{traj.t0}, {traj.t_end - T}] s "
                              f"(one orbit period {T:.6g} s before the end of the run)")
    ev = traj.events
    t_ev = np.asarray(ev.t, dtype=float)
    kinds = tuple(ev.kind)
    ends = [i for i in range(len(t_ev)) if kinds[i] in ("stick", "reversal") and t_start <= t_ev[i] < t_start + T]
    if not ends:
        if not np.any((t_ev >= t_start) & (t_ev <= t_start + T)):
            return Topology(()), np.array([float(traj.evaluate([t_start]).u[0]) / model.lock_zone])
        raise ValidationError("t_start", t_start, "no slip end within one orbit period after it")
    i0 = ends[0]
    t_first = t_ev[i0]
    tau0 = (wb * t_first) % TWO_PI
    events, z = [], []
    for i in range(i0, len(t_ev)):
        t = t_ev[i]
        if t >= t_first + T * (1 - 1e-12):
            break
        tau = tau0 + wb * (t - t_first)
        if kinds[i] == "reversal":
            events.append((REVERSAL, int(ev.phase_after[i])))
            z.append(tau)
        elif kinds[i] == "stick":
            if i + 1 < len(t_ev) and kinds[i + 1] == "breakaway":
                tb, s_after = t_ev[i + 1], int(ev.phase_after[i + 1])
            else:  # the breakaway one orbit period earlier
                prev = [j for j in range(len(t_ev)) if kinds[j] == "breakaway" and t_ev[j] < t_first + 1e-12 * T]
                if not prev:
                    raise ValidationError("t_start", t_start, "the last stick's breakaway is not in the run")
                j = prev[-1]
                tb, s_after = t_ev[j] + T, int(ev.phase_after[j])
            events.append((STICK_EVENT, s_after))
            z += [tau, tau0 + wb * (tb - t_first), float(ev.u[i]) / model.lock_zone]
    return Topology(tuple(events)), np.array(z)

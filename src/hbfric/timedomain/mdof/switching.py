"""The event-driven motion of a multi-DOF structure with friction contacts: the one
switching loop over the closed-form modes of :mod:`hbfric.timedomain.mdof.phases`.

A motion is a sequence of segments, each in one *mode* (a
:class:`~hbfric.solution.Phase` per contact) and integrated in closed form
(:class:`~hbfric.timedomain.mdof.phases.PhaseFlow`). A segment ends at the first event
of its mode (certified search): a slipping contact stops (``g_j' = 0``) or a stuck one
reaches its static limit (``|f_j| = mu_s_j N_j``). The state ``(x, v)`` is continuous
across an event; the new mode is resolved by the rule below.

**Mode resolution** at time ``t`` in the state ``(x, v)``. The *candidates* ``Z`` are
the contacts at zero relative velocity: the stuck ones, the one whose slip stopped, and
every other contact whose ``|g_j'|`` is at the rounding level of its closed form
(``64 eps`` times the sum of the magnitudes of its terms; at the initial state: of
``|w_j| |v| + |s_j'|``), so contacts stopping at one instant are resolved together.
Every other contact keeps slipping in ``sign(g_j')``. A stuck contact whose force has
just reached its limit while growing (a breakaway event, not a touch of the limit) may
not stick again (as in the 1-DOF solver, it breaks away). The velocity is first
projected (a rounding-level, minimum-norm correction) so that ``g_j' = 0`` exactly for
``j`` in ``Z``. A choice is a stick set ``S`` of ``Z`` and a slip direction ``sigma_j``
for every released contact ``j`` in ``Z \\ S``; it is **consistent** when, in the mode
it defines (constraint forces and accelerations from the Lagrange-multiplier form of
:meth:`~hbfric.timedomain.mdof.phases.PhaseSystem.constraint_force_of`),

- every stuck contact holds: ``|f_j| < L_j``, or ``|f_j| = L_j`` with ``|f_j|``
  decreasing (``f_j f_j' < 0``, from the mode's closed form), where ``L_j`` is
  :func:`~hbfric.timedomain.mdof.phases.stick_limit` (``mu_s N`` up to 8 ulp);
- every released contact moves off in its direction: ``q = sigma_j g_j'`` grows from
  0 (``sigma_j g_j'' > 0``; with ``g_j''`` at rounding level, the Taylor test of
  :func:`hbfric.timedomain.roots.first_zero` on the closed form).

The search tries, in this deterministic order, and takes the first consistent choice:
first every stick set with the *natural* directions ``sigma_j = sign(f_j^Z)`` (the
direction of the force that would hold ``j`` with all of ``Z`` stuck: a released
contact slips the way its net force pushes it), stick sets by decreasing size (a
contact sticks if it can), sets of one size in lexicographic order of contact indices;
then the same sets with every other sign vector (lexicographic, ``+1`` first). At most
:attr:`SwitchingOptions.max_mode_candidates` choices are tried; if none is consistent
the motion is refused with :class:`~hbfric.errors.SolverError` ``"no_consistent_mode"``.
With one contact this is the rule of :func:`hbfric.timedomain.driver.decide` (stick if
``|h| < mu_s N``, else slip the way the holding force pushes), which with
``mu_s > mu_k`` is always consistent.

**Events.** One :class:`ContactSwitch` per contact whose phase changes at an event, and
one ``REVERSAL`` for a stopped contact that slips on the same way (a touch of
``g' = 0``). Contacts that the rounding of their closed forms puts a few ulp apart
give several events at (nearly) one instant, separated by zero-length segments. The
**Zeno guard**: more than :attr:`SwitchingOptions.zeno_events` events within
:attr:`SwitchingOptions.zeno_window_periods` of the shortest period of the structure
(all contacts slipping) and of the track raise ``SolverError("zeno")``; more than
:attr:`SwitchingOptions.max_events` in all raise ``"max_events"``. Every loop is
bounded.
"""

from __future__ import annotations

import itertools
import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from ...errors import SolverError, ValidationError
from ...model import Track, finite_real
from ...solution import EventKind, Phase
from ...structure.system import Forcing, Structure
from ..roots import _start_offset
from .phases import PhaseFlow, _SlipStop, forcing_of, phase_system, stick_limit

__all__ = ["ContactSwitch", "Segment", "StructureTrajectory", "SwitchingOptions", "initial_mode",
           "resolve_mode", "simulate_structure"]

_EPS = float(np.finfo(float).eps)
#: a relative velocity below this multiple of the rounding scale of its closed form (the
#: sum of the magnitudes of its terms, times eps) is zero
_ROUNDING_RATE = 64.0 * _EPS


@dataclass(frozen=True)
class SwitchingOptions:
    """Options of :func:`simulate_structure` (validated here, in one place).

    Parameters
    ----------
    cells_per_period : int
        Grid cells per shortest period of a mode (``2 pi / w_max``) for the certified
        event search; the certificate makes it exact for any value, this sets the speed.
        >= 4.
    chunk_cells : int
        Cells evaluated per vectorised batch, 1..4096.
    max_events : int
        Events in all before ``SolverError("max_events")``, >= 1.
    zeno_events : int
        At most this many events within one Zeno window, >= 2.
    zeno_window_periods : float
        The Zeno window as a fraction of the shortest period of the structure (every
        contact slipping) and of the track, in (0, 1].
    max_mode_candidates : int
        Choices tried by one mode resolution (module docstring), >= 1.
    """

    cells_per_period: int = 12
    chunk_cells: int = 16
    max_events: int = 2_000_000
    zeno_events: int = 64
    zeno_window_periods: float = 1e-6
    max_mode_candidates: int = 4096

    def __post_init__(self):
        for name, lo, hi in (("cells_per_period", 4, None), ("chunk_cells", 1, 4096), ("max_events", 1, None),
                             ("zeno_events", 2, None), ("max_mode_candidates", 1, None)):
            val = getattr(self, name)
            if isinstance(val, bool) or int(val) != val or val < lo or (hi is not None and val > hi):
                rule = f"must be an integer >= {lo}" if hi is None else f"must be an integer in {lo}..{hi}"
                raise ValidationError(name, val, rule)
            object.__setattr__(self, name, int(val))
        z = finite_real("zeno_window_periods", self.zeno_window_periods)
        if not 0.0 < z <= 1.0:
            raise ValidationError("zeno_window_periods", z, "must be in (0, 1]")
        object.__setattr__(self, "zeno_window_periods", z)


@dataclass(frozen=True)
class Segment:
    """One segment of a motion: ``mode`` on ``[t0, t1]`` from ``(x0, v0)`` (s, m, m/s);
    ``flow`` its closed form (:class:`~hbfric.timedomain.mdof.phases.PhaseFlow`, e.g.
    ``flow.transition(t1)`` for the monodromy)."""

    mode: tuple
    t0: float
    t1: float
    x0: np.ndarray
    v0: np.ndarray
    flow: PhaseFlow = field(repr=False)


@dataclass(frozen=True)
class ContactSwitch:
    """An event: contact ``contact`` changes its phase at ``t`` (s).

    ``kind`` is ``STICK`` (a slip ended in stick), ``REVERSAL`` (a slip ended and the
    contact slips again, either way), ``BREAKAWAY`` (a stick ended); ``mode_after`` is the
    mode of the structure after the event.
    """

    t: float
    contact: int
    kind: EventKind
    mode_after: tuple


@dataclass(frozen=True)
class StructureTrajectory:
    """A simulated span of a structure.

    Attributes
    ----------
    structure : Structure;  track : Track;  forcing : Forcing
    t0, t_end : float
        The span (s).
    segments : tuple of Segment
        In time order, covering ``[t0, t_end]`` (zero-length ones at multiple events).
    events : tuple of ContactSwitch
        In time order.
    final_x, final_v : ndarray (n,)
        State at ``t_end`` (m, m/s).
    final_mode : tuple of Phase
        Mode at ``t_end``.
    at_rest : bool
        The last segment has every contact stuck and provably never breaks away (its
        constraint forces are bounded below the static limits for all times).
    """

    structure: Structure
    track: Track
    forcing: Forcing
    t0: float
    t_end: float
    segments: tuple
    events: tuple
    final_x: np.ndarray
    final_v: np.ndarray
    final_mode: tuple
    at_rest: bool = False

    @property
    def n_events(self) -> int:
        return len(self.events)

    @property
    def event_times(self) -> np.ndarray:
        return np.array([e.t for e in self.events], dtype=float)

    def segment_index(self, t) -> np.ndarray:
        """Index of the segment containing each time of ``t`` (the last one of a shared
        end point is the earlier segment)."""
        t = np.asarray(t, dtype=float)
        tol = 1e-12 * max(1.0, abs(self.t0), abs(self.t_end))
        if np.any(t < self.t0 - tol) or np.any(t > self.t_end + tol):
            raise ValidationError("t", "outside", f"must lie in [{self.t0}, {self.t_end}] s")
        ends = np.array([s.t1 for s in self.segments])
        return np.clip(np.searchsorted(ends, t, side="left"), 0, len(self.segments) - 1)

    def evaluate(self, t) -> dict:
        """Dense output at the times ``t`` (s, array of shape (N,)): a dict of ``x``, ``v``,
        ``a`` (N, n) (m, m/s, m/s^2), ``g``, ``gdot``, ``f`` (N, m) (m, m/s, N) and
        ``mode`` (N, m) (int, the Phase of each contact), each segment by its own closed
        form (so the friction forces keep their jumps)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        idx = self.segment_index(t)
        n, m = self.structure.n_dofs, self.structure.n_contacts
        out = {k: np.empty((t.size, n)) for k in ("x", "v", "a")}
        out.update({k: np.empty((t.size, m)) for k in ("g", "gdot", "f")})
        out["mode"] = np.empty((t.size, m), dtype=int)
        for i in sorted(set(idx.tolist())):
            sel = idx == i
            seg = self.segments[i]
            fl, ts = seg.flow, t[sel]
            out["x"][sel], out["v"][sel] = fl.state(ts)
            out["a"][sel] = fl.acceleration(ts)
            out["g"][sel] = fl.contact_displacement(ts)
            out["gdot"][sel] = fl.contact_velocity(ts)
            out["f"][sel] = fl.contact_force(ts)
            out["mode"][sel] = np.array([int(p) for p in seg.mode])
        return out


# ----------------------------------------------------------------------------------
# mode resolution
# ----------------------------------------------------------------------------------
_PINV: dict = {}
_LIMITS: dict = {}


def _limits(structure: Structure) -> np.ndarray:
    """:func:`~hbfric.timedomain.mdof.phases.stick_limit`, once per structure."""
    hit = _LIMITS.get(id(structure))
    if hit is None or hit[0] is not structure:
        if len(_LIMITS) > 4096:
            _LIMITS.clear()
        hit = _LIMITS[id(structure)] = (structure, stick_limit(structure))
    return hit[1]


def _track_rate(forcing: Forcing, t: float, cols) -> np.ndarray:
    """``s_j'(t)`` of the contacts ``cols`` (m/s)."""
    if not forcing.omegas.size:
        return np.zeros(len(cols))
    e = 1j * forcing.omegas * np.exp(1j * forcing.omegas * float(t))
    return (e @ np.asarray(forcing.S)[:, cols]).real


def _project_velocity(structure: Structure, forcing: Forcing, t: float, v: np.ndarray, zero) -> np.ndarray:
    """``v`` with the minimum-norm correction that makes ``g_j' = 0`` for ``j`` in ``zero``."""
    if not zero:
        return v
    Z = list(zero)
    WZ = np.asarray(structure.W)[:, Z]
    resid = WZ.T @ v - _track_rate(forcing, t, Z)
    if not np.any(resid):
        return v
    key = (id(structure), tuple(Z))
    hit = _PINV.get(key)
    if hit is None or hit[0] is not structure:
        if len(_PINV) > 4096:
            _PINV.clear()
        hit = _PINV[key] = (structure, np.linalg.pinv(WZ.T))
    return v - hit[1] @ resid


def _consistent(ps, t: float, x, v, released, limits: np.ndarray, h: float) -> bool:
    """Whether the mode of ``ps`` is a consistent choice at ``(t, x, v)`` (module
    docstring), from the state-level forms (the Lagrange multipliers and accelerations of
    :class:`~hbfric.timedomain.mdof.phases.PhaseSystem`); only a case on a boundary
    (a force exactly at its limit, a relative acceleration at rounding level) is decided
    on the mode's closed form (its derivatives at ``t``)."""
    flow = None
    fS = ps.constraint_force_of(t, x, v)
    if ps.varying_normal:
        limits = ps.limits_of(t, x)
    for q, j in enumerate(ps.stuck):
        a = abs(fS[q])
        if a < limits[j]:
            continue
        if a > limits[j]:
            return False
        flow = flow or ps.start(t, x, v)
        if ps.structure.contacts[j].state_dependent_normal_force:
            # at the limit and the margin mu_s N - |f| not growing
            sg = 1 if fS[q] >= 0.0 else -1
            if flow._limit_margin(q, j, sg).scalar(0.0, 1) <= 0.0:
                return False
        elif fS[q] * flow.f_stuck.scalar(0.0, 1, q) >= 0.0:  # at the limit and not decreasing
            return False
    if not released:
        return True
    # relative accelerations g'' = w^T x'' - s'' of the released contacts
    rhs = ps.load(t) - ps._C @ v - ps._K @ x - ps._W_fL
    if ps.stuck:
        rhs = rhs - ps.WS @ fS
    acc = ps._Mi @ rhs
    fo = ps.forcing
    if fo.omegas.size:
        sdd = ((-(fo.omegas**2) * np.exp(1j * fo.omegas * float(t))) @ np.asarray(fo.S)).real
    else:
        sdd = np.zeros(ps.structure.n_contacts)
    scale_vec = np.abs(ps._Mi) @ (np.abs(ps.load(t)) + np.abs(ps._C) @ np.abs(v) + np.abs(ps._K) @ np.abs(x)
                                  + np.abs(ps._W) @ np.abs(ps.f_slip)
                                  + (np.abs(ps.WS) @ np.abs(fS) if ps.stuck else 0.0))
    for j in released:
        w = ps._W[:, j]
        q1 = int(ps.mode[j]) * (w @ acc - sdd[j])
        tol = _ROUNDING_RATE * (np.abs(w) @ scale_vec + abs(sdd[j]))
        if q1 > tol:
            continue
        if q1 < -tol:
            return False
        flow = flow or ps.start(t, x, v)
        if _start_offset(_SlipStop(flow.g.component(j), int(ps.mode[j])), h, h) is None:
            return False
    return True


def resolve_mode(structure: Structure, forcing: Forcing, t: float, x, v, base_mode, zero,
                 options: SwitchingOptions | None = None, release=()):
    """The mode entered at ``t`` from ``(x, v)`` (module docstring).

    Parameters
    ----------
    base_mode : sequence of Phase
        The phases of the contacts not in ``zero`` (their slip directions are kept).
    zero : sequence of int
        The candidates ``Z`` (contacts at zero relative velocity).
    release : sequence of int, optional
        Candidates that may not stick (a stuck contact whose force has just reached its
        static limit while growing: it breaks away).

    Returns
    -------
    (mode, flow, v)
        The mode, its flow from ``(t, x, v)`` and the projected velocity.
    """
    opts = options or SwitchingOptions()
    x = np.asarray(x, dtype=float)
    zero = tuple(sorted(set(int(j) for j in zero)))
    v = _project_velocity(structure, forcing, t, np.asarray(v, dtype=float), zero)
    base = list(Phase(int(p)) for p in base_mode)
    limits = _limits(structure)
    if not zero:
        ps = phase_system(structure, forcing, tuple(base))
        return ps.mode, ps.start(t, x, v), v
    # natural directions: the forces holding Z with all of Z stuck
    natural = {j: Phase.SLIP_POSITIVE for j in zero}
    try:
        allz = list(base)
        for j in zero:
            allz[j] = Phase.STICK
        fz = phase_system(structure, forcing, tuple(allz)).constraint_force_of(t, x, v)
        stuck_all = [j for j, p in enumerate(allz) if p == Phase.STICK]
        for q, j in enumerate(stuck_all):
            if j in natural:
                natural[j] = Phase.SLIP_POSITIVE if fz[q] >= 0.0 else Phase.SLIP_NEGATIVE
    except SolverError:
        pass  # dependent candidates: keep +1 as the natural order's first guess
    tried = 0
    last_error = None
    for natural_pass in (True, False):
        for k in range(len(zero), -1, -1):
            for S in itertools.combinations(zero, k):
                if any(j in release for j in S):
                    continue
                released = [j for j in zero if j not in S]
                if natural_pass:
                    sign_vectors = [tuple(natural[j] for j in released)]
                else:
                    nat = tuple(natural[j] for j in released)
                    sign_vectors = [sv for sv in itertools.product((Phase.SLIP_POSITIVE, Phase.SLIP_NEGATIVE),
                                                                   repeat=len(released)) if sv != nat]
                for sv in sign_vectors:
                    tried += 1
                    if tried > opts.max_mode_candidates:
                        raise SolverError(
                            "no_consistent_mode",
                            f"no consistent mode among the first {opts.max_mode_candidates} choices at t = {t:.17g} s "
                            f"(candidates {[structure.contacts[j].name for j in zero]}); raise max_mode_candidates",
                            reached={"t": t, "x": x, "v": v},
                        )
                    mode = list(base)
                    for j in S:
                        mode[j] = Phase.STICK
                    for j, s in zip(released, sv):
                        mode[j] = s
                    try:
                        ps = phase_system(structure, forcing, tuple(mode))
                    except SolverError as err:
                        last_error = err
                        continue
                    h = 2.0 * math.pi / ps.w_max / opts.cells_per_period
                    if _consistent(ps, t, x, v, released, limits, h):
                        return ps.mode, ps.start(t, x, v), v
    raise SolverError(
        "no_consistent_mode",
        f"no stick set of the contacts {[structure.contacts[j].name for j in zero]} at zero relative velocity at "
        f"t = {t:.17g} s is consistent (constraint forces within mu_s N, released contacts moving with their "
        f"net force)" + (f"; last refused mode: {last_error}" if last_error is not None else ""),
        reached={"t": t, "x": x, "v": v},
    )


def _at_rest_contacts(structure: Structure, forcing: Forcing, t: float, v: np.ndarray):
    """Contacts with ``|g_j'| <= 4 eps (|w_j| |v| + |s_j'(t)|)`` (zero up to rounding),
    and ``g'`` of every contact."""
    W = np.asarray(structure.W)
    sd = _track_rate(forcing, t, list(range(structure.n_contacts)))
    gd = W.T @ v - sd
    tol = 4.0 * _EPS * (np.abs(W).T @ np.abs(v) + np.abs(sd))
    return [j for j in range(structure.n_contacts) if abs(gd[j]) <= tol[j]], gd


def initial_mode(structure: Structure, forcing: Forcing, t0: float, x0, v0,
                 options: SwitchingOptions | None = None, zero=None):
    """The mode entered from ``(x0, v0)`` at ``t0``: contacts with ``|g_j'|`` at
    rounding level (``<= 4 eps (|w_j| |v0| + |s_j'(t0)|)``; or the given ``zero``) are the
    candidates of :func:`resolve_mode`, the others slip in ``sign(g_j')``. Returns
    ``(mode, flow, v0)``."""
    v0 = np.asarray(v0, dtype=float)
    zero_found, gd = _at_rest_contacts(structure, forcing, t0, v0)
    zero = zero_found if zero is None else list(zero)
    base = [Phase.STICK if j in zero else (Phase.SLIP_POSITIVE if gd[j] > 0 else Phase.SLIP_NEGATIVE)
            for j in range(structure.n_contacts)]
    return resolve_mode(structure, forcing, t0, x0, v0, base, zero, options)


def _permanent(flow: PhaseFlow, limits: np.ndarray) -> bool:
    """Every contact stuck and ``sup |f_j| < L_j`` over all later times (a bound)."""
    ps = flow.system
    if ps.slipping or ps.varying_normal:
        return False
    fs = flow.f_stuck
    if fs.B.shape[0] or np.any(fs.s.real > 0.0):
        return False
    b = fs.bound(0, math.inf)
    return bool(np.all(b < limits[list(ps.stuck)] * (1.0 - 1e-12)))


# ----------------------------------------------------------------------------------
# the switching loop
# ----------------------------------------------------------------------------------
def _kind(before: Phase, after: Phase) -> EventKind | None:
    if before == after:
        return None
    if before == Phase.STICK:
        return EventKind.BREAKAWAY
    return EventKind.STICK if after == Phase.STICK else EventKind.REVERSAL


def simulate_structure(structure: Structure, track: Track, t_end: float, *, t0: float = 0.0, x0=None, v0=None,
                       mode0=None, options: SwitchingOptions | None = None) -> StructureTrajectory:
    """The exact motion of ``structure`` on ``track`` from ``(x0, v0)`` at ``t0`` to
    ``t_end`` (absolute times, s; module docstring).

    Parameters
    ----------
    structure : Structure
    track : Track
    t_end : float
        End of the span (s), > ``t0``.
    t0 : float
    x0, v0 : array (n,), optional
        Initial displacement and velocity (m, m/s); default at rest at zero.
    mode0 : sequence of Phase, optional
        The initial mode, instead of :func:`initial_mode` (its stuck contacts' relative
        velocity is projected to zero).
    options : SwitchingOptions, optional

    Returns
    -------
    StructureTrajectory

    Raises
    ------
    ValidationError
        Bad inputs (a non-finite state, a wrong size, ``t_end <= t0``).
    SolverError
        ``"zeno"``, ``"max_events"``, ``"no_consistent_mode"``, ``"defective"``.
    """
    opts = options or SwitchingOptions()
    if not isinstance(opts, SwitchingOptions):
        raise ValidationError("options", opts, "must be a SwitchingOptions")
    if not isinstance(structure, Structure):
        raise ValidationError("structure", structure, "must be a hbfric.structure.Structure")
    if not isinstance(track, Track):
        raise ValidationError("track", track, "must be a hbfric.Track")
    t0 = finite_real("t0", t0)
    t_end = finite_real("t_end", t_end)
    if not t_end > t0:
        raise ValidationError("t_end", t_end, f"must be > t0 = {t0!r} s")
    n = structure.n_dofs
    state = []
    for name, val in (("x0", x0), ("v0", v0)):
        arr = np.zeros(n) if val is None else np.asarray(val, dtype=float).reshape(-1)
        if arr.size != n:
            raise ValidationError(name, list(arr), f"must have {n} entries (one per DOF)")
        if not np.all(np.isfinite(arr)):
            raise ValidationError(name, list(arr), "must be finite")
        state.append(arr)
    x, v = state
    forcing = forcing_of(structure, track)
    limits = _limits(structure)
    if mode0 is None:
        initial_zero = tuple(_at_rest_contacts(structure, forcing, t0, v)[0])
        mode, flow, v = initial_mode(structure, forcing, t0, x, v, opts, zero=initial_zero)
    else:
        ps = phase_system(structure, forcing, mode0)
        v = _project_velocity(structure, forcing, t0, v, ps.stuck)
        mode, flow = ps.mode, ps.start(t0, x, v)
    w_ref = max([2.0 * math.pi * float(np.max(structure.natural_frequencies_hz))]
                + [float(w) for w in forcing.omegas])
    zeno_window = opts.zeno_window_periods * 2.0 * math.pi / w_ref
    recent = deque(maxlen=opts.zeno_events + 1)
    segments, events = [], []
    boundary = tuple(_at_rest_contacts(structure, forcing, t0, v)[0]) if mode0 is not None else initial_zero
    t = t0
    at_rest = False
    # each pass ends a segment at an event or at t_end; every event is counted
    for _ in range(2 * opts.max_events + 2):
        if _permanent(flow, limits):
            segments.append(Segment(mode, t, t_end, x, v, flow))
            x, v = flow.state(t_end)
            at_rest = True
            break
        ev = flow.next_event(t_end, opts.cells_per_period, opts.chunk_cells, boundary)
        if ev is None:
            segments.append(Segment(mode, t, t_end, x, v, flow))
            x, v = flow.state(t_end)
            break
        te = float(ev.t)
        segments.append(Segment(mode, t, te, x, v, flow))
        x, v = flow.state(te)
        stuck = [j for j in range(len(mode)) if mode[j] == Phase.STICK]
        # candidates: the stuck contacts, the one that stopped, and every other slipping
        # contact at zero relative velocity up to the rounding of its closed form (two
        # contacts stopping at one instant are resolved together)
        others = [j for j in range(len(mode)) if mode[j] != Phase.STICK and j != ev.contact]
        near = []
        if others:
            gd = flow.contact_velocity(te)
            tol = _ROUNDING_RATE * flow.g.bound(1, te - flow.t0)
            near = [j for j in others if abs(gd[j]) <= tol[j]]
        zero = sorted(set(stuck) | {ev.contact} | set(near))
        release = ()
        if ev.stuck:
            # |f_j| reached its limit: the contact breaks away, unless the limit was only
            # touched (|f_j| decreasing again: f f' < 0)
            q = flow.system.stuck.index(ev.contact)
            fj = flow.f_stuck.scalar(te - flow.t0, 0, q)
            if structure.contacts[ev.contact].state_dependent_normal_force:
                sg = 1 if fj >= 0.0 else -1
                if flow._limit_margin(q, ev.contact, sg).scalar(te - flow.t0, 1) <= 0.0:
                    release = (ev.contact,)
            elif fj * flow.f_stuck.scalar(te - flow.t0, 1, q) >= 0.0:
                release = (ev.contact,)
        new_mode, flow, v = resolve_mode(structure, forcing, te, x, v, mode, zero, opts, release)
        changed = [j for j in range(len(mode)) if new_mode[j] != mode[j]]
        if ev.contact not in changed and not ev.stuck:
            changed = sorted(changed + [ev.contact])  # a slip stopped and went on the same way
        for j in changed:
            kind = _kind(mode[j], new_mode[j]) or EventKind.REVERSAL
            events.append(ContactSwitch(te, j, kind, new_mode))
            recent.append(te)
        if len(events) > opts.max_events:
            raise SolverError(
                "max_events",
                f"more than {opts.max_events} events before t = {te:.6g} s (of {t0:.6g}..{t_end:.6g} s); raise "
                f"max_events",
                reached={"t": te, "x": x, "v": v, "n_events": len(events)},
            )
        if len(recent) == recent.maxlen and recent[-1] - recent[0] <= zeno_window:
            raise SolverError(
                "zeno",
                f"{len(recent)} events within {recent[-1] - recent[0]:.3g} s (window {zeno_window:.3g} s) at "
                f"t = {te:.17g} s: the switching accumulates (a Zeno point or a degenerate stick/slip "
                f"boundary); reached {len(events)} events",
                reached={"t": te, "x": x, "v": v, "n_events": len(events)},
            )
        mode, t = new_mode, te
        boundary = tuple(zero)
        if t >= t_end:
            segments.append(Segment(mode, t, t_end, x, v, flow))
            break
    else:  # pragma: no cover - the event budget raises first
        raise SolverError("max_events", f"switching loop exhausted at t = {t:.6g} s", reached={"t": t})
    return StructureTrajectory(structure, track, forcing, t0, t_end, tuple(segments), tuple(events),
                               np.asarray(x, dtype=float), np.asarray(v, dtype=float), tuple(mode), at_rest)

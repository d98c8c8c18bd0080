"""Cross-check of frequency-domain results against the exact time domain, and the
stick-slip map.

This module owns the verdict on an approximation: for a point (or every point of a
branch) it runs the exact time-domain periodic steady state (:mod:`hbfric.steady`) at
the same parameters and compares the first harmonic of ``u`` (amplitude and phase),
rms and peak of ``z''`` and ``dQ``, the stick fraction and the transition instants. Each
point gets a flag:

* ``valid`` -- same topology and every difference within its tolerance;
* ``inaccurate`` -- same topology, some value beyond its tolerance;
* ``invalid`` -- the topology differs (e.g. the approximation assumes pure sliding
  where the exact motion sticks, or a different number of stick intervals), the exact
  motion is a period-``k`` subharmonic or an asymmetric orbit where the approximation
  is a period-1 or symmetric one, or the approximation's orbit is unstable (reason
  ``unstable``: the wagon does not settle on it);
* ``no periodic attractor`` / ``unbounded`` -- the exact motion from rest settles on no
  periodic orbit within the run-in budget, or grows without bound (resonance with too
  little friction): there is no steady state to compare with (``exact solve failed``
  when the time-domain solver itself fails).

The exact side is the orbit the motion reaches *from rest* (:func:`hbfric.steady.steady_state`);
with ``attractors=True`` also the coexisting attractors from other initial states
(:func:`hbfric.steady.find_attractors`), and the approximation is then judged against
the one it matches best (``matched_attractor``; 0 is the one reached from rest).

The approximations that can be checked: the event-based HB (tailed or truncated,
:mod:`hbfric.harmonic_balance`), a *slip-only* HB that ignores stick (the usual
assumption of friction-damper HB), and the single-harmonic describing function
(:mod:`hbfric.describing`).

The stick-slip map classifies a grid of (frequency, ``A``) points by the exact motion
(locked / stick-slip / pure sliding), by what the wagon does from rest (the field
``attractor``: :data:`ATTRACTOR_VALUES`) and by the flag of each approximation, and draws
the breakaway boundary ``A = 1`` and the no-stick boundary -- computed (bisection on the
exact steady state) and in closed form (:func:`no_stick_threshold`, from Den Hartog's
non-stop solution). Points run in parallel through an executor: a local process pool
by default, any :class:`concurrent.futures.Executor`, or a Dask ``distributed.Client``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .errors import ValidationError
from .model import Oscillator, Track

VALID, INACCURATE, INVALID = "valid", "inaccurate", "invalid"
#: verdicts where the exact side has no steady state to compare with
NO_ATTRACTOR, UNBOUNDED, EXACT_FAILED = "no periodic attractor", "unbounded", "exact solve failed"
FLAGS = (VALID, INACCURATE, INVALID, NO_ATTRACTOR, UNBOUNDED, EXACT_FAILED)
#: what the wagon does from rest, per map cell (``"subharmonic k"`` with the integer ``k``)
ATTRACTOR_VALUES = ("locked", "stick-slip", "slip", "subharmonic k", "several attractors",
                    "no periodic attractor", "unbounded", "exact solve failed")
QUANTITIES = ("u1_amplitude_m", "rms_acc_m_s2", "peak_acc_m_s2", "rms_dq_N", "peak_dq_N")


@dataclass(frozen=True)
class Tolerances:
    """Tolerances of the cross-check (stated in every output).

    Parameters
    ----------
    rel : float
        Relative tolerance on the u1 amplitude and on rms/peak of ``z''`` and ``dQ``.
    phase_rad : float
        Absolute tolerance on the u1 phase and on the transition instants (rad of
        ``omega t``).
    stick_fraction : float
        Absolute tolerance on the stick fraction.
    """

    rel: float = 1e-3
    phase_rad: float = 1e-3
    stick_fraction: float = 1e-3

    def __post_init__(self):
        for k in ("rel", "phase_rad", "stick_fraction"):
            v = getattr(self, k)
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and v > 0 and math.isfinite(v)):
                raise ValidationError(k, v, "must be a positive finite tolerance")


def _failure_flag(ss) -> str:
    """The verdict where the exact search found no steady state (from its message)."""
    msg = str(ss.message)
    if msg.startswith("unbounded"):
        return UNBOUNDED
    if msg.startswith("no periodic attractor"):
        return NO_ATTRACTOR
    return EXACT_FAILED


def _td_topology(ss) -> str:
    """``locked``, ``slip``, ``stick-slip(n)`` (``n`` stick intervals per orbit period),
    with ``", period k"`` for a period-``k`` subharmonic; the failure verdict when the
    exact search found no steady state."""
    if not ss.success:
        return _failure_flag(ss)
    if ss.locked:
        return "locked"
    n = ss.stick_intervals_per_period
    base = "slip" if n == 0 else f"stick-slip({n})"
    k = int(getattr(ss, "period_multiple", 1))
    return base if k == 1 else f"{base}, period {k}"


def attractor_label(ss) -> str:
    """What the motion settles on, as one of :data:`ATTRACTOR_VALUES` (one initial state):
    ``locked``, ``stick-slip`` or ``slip`` (period ``T``), ``subharmonic k`` (period ``k T``,
    any topology), or the failure verdict."""
    if not ss.success:
        return _failure_flag(ss)
    k = int(getattr(ss, "period_multiple", 1))
    if k > 1:
        return f"subharmonic {k}"
    if ss.locked:
        return "locked"
    return "slip" if ss.stick_intervals_per_period == 0 else "stick-slip"


def _equivalent(a, b, rtol: float = 1e-6) -> bool:
    """Whether orbits ``a`` and ``b`` are one motion up to the symmetries of the
    excitation: a shift by whole periods ``j T`` (a period-``k`` orbit passes through
    ``k`` stroboscopic states) and, under a single-harmonic track, the mirror image
    ``u(t) -> -u(t + T/2)``. With the orbit's base frequency ``omega / k`` the shift
    takes ``X_n -> X_n exp(2 pi i n j / k)`` and the mirror ``X_n -> -X_n exp(i n pi / k)``;
    rms, peaks and stick fraction are unchanged."""
    if a.period_multiple != b.period_multiple or a.locked or b.locked:
        return False
    k = a.period_multiple
    if abs(a.rms_acc - b.rms_acc) > 10 * rtol * max(a.rms_acc, 1e-300) or \
            abs(a.stick_fraction - b.stick_fraction) > 1e-6:
        return False
    n = np.arange(min(len(a.u_harmonics), len(b.u_harmonics), 3 * k + 1))
    Xa, Xb = a.u_harmonics[n], b.u_harmonics[n]
    scale = 10 * rtol * max(a.peak_u, a.model.lock_zone)
    mirrors = (1, -1) if len(a.track.components) == 1 else (1,)
    for j in range(k):
        for m in mirrors:
            ph = 2 * math.pi * j / k + (math.pi / k if m < 0 else 0.0)
            if np.max(np.abs(m * Xa * np.exp(1j * n * ph) - Xb)) <= scale:
                return True
    return False


def distinct_attractors(states) -> int:
    """Number of distinct periodic attractors among converged exact results, an orbit
    and its shifts by whole periods and mirror image (:func:`_equivalent`) counted once, and every locked
    state once (the stuck states form one neutrally stable continuum: where the mass
    stops depends on the initial state)."""
    reps, locked = [], False
    for s in states:
        if not s.success:
            continue
        if s.locked:
            locked = True
        elif not any(_equivalent(r, s) for r in reps):
            reps.append(s)
    return len(reps) + int(locked)


def classify_attractors(states) -> str:
    """The map cell's ``attractor`` value from the exact results at one point, the one
    reached from rest first: ``several attractors`` when more than one distinct
    attractor was found (each distinct periodic orbit counts, an orbit, its shifts by
    whole periods and its mirror image ``-u(t + T/2)`` once, and a search that found no periodic
    attractor counts as one non-periodic attractor), else :func:`attractor_label` of
    the one from rest."""
    states = list(states)
    periodic = distinct_attractors(states)
    nonperiodic = any((not s.success) and _failure_flag(s) == NO_ATTRACTOR for s in states)
    if periodic + int(nonperiodic) >= 2:
        return "several attractors"
    return attractor_label(states[0])


def _exact_symmetric(ss):
    """Whether the exact orbit has the half-period symmetry ``u(t + P/2) = -u(t)``
    (from its monodromy's symmetry detection); ``None`` for the locked state or without
    multipliers."""
    if ss.locked or getattr(ss, "floquet", None) is None:
        return None
    return bool(ss.floquet.symmetric)


def _events_symmetric(phases, tol: float = 1e-6):
    """Whether a set of event phases (rad) is invariant under a shift by ``pi`` (the
    event pattern of a half-period symmetric orbit); ``None`` without events."""
    ev = _merge_coincident(np.sort(np.mod(np.asarray(phases, float), 2 * math.pi)))
    if ev.size == 0 or ev.size % 2:
        return None if ev.size == 0 else False
    shifted = np.sort(np.mod(ev + math.pi, 2 * math.pi))
    d = np.abs(_wrap(ev[:, None] - shifted[None, :]))
    return bool(np.max(np.min(d, axis=1)) <= tol)


def _merge_coincident(ev, tol=1e-9):
    """Sorted phases with those closer than ``tol`` rad (cyclically) merged into one."""
    ev = np.asarray(ev, float)
    if ev.size < 2:
        return ev
    keep = [ev[0]]
    for x in ev[1:]:
        if x - keep[-1] > tol:
            keep.append(x)
    if len(keep) > 1 and keep[0] + 2 * math.pi - keep[-1] <= tol:
        keep.pop()
    return np.array(keep)


def _wrap(x):
    return (np.asarray(x) + math.pi) % (2 * math.pi) - math.pi


def _rel(a, b):
    a, b = float(a), float(b)
    if not (math.isfinite(a) and math.isfinite(b)):
        return math.inf
    scale = max(abs(b), 1e-300)
    return abs(a - b) / scale if b != 0 else (0.0 if a == 0 else math.inf)


@dataclass(frozen=True)
class PointCheck:
    """The comparison at one point: approximation values, exact (``td_``) values, their
    differences and the flag (with the reasons).

    ``values`` and ``td_values`` also hold ``period_multiple``, ``symmetric``, ``stable``
    and ``max_abs_multiplier`` (``None``/``nan`` where unknown). ``attractor`` is what
    the wagon does from rest (:func:`classify_attractors`), ``n_attractors`` the number
    of exact results the approximation was compared with and ``matched_attractor`` the
    index of the one it is judged against (0: the one reached from rest).
    """

    freq_hz: float
    amp_m: float
    A: float
    method: str
    topology: str
    td_topology: str
    values: dict
    td_values: dict
    diffs: dict
    flag: str
    reasons: tuple
    attractor: str = ""
    n_attractors: int = 1
    matched_attractor: int = 0

    def row(self) -> dict:
        out = {"freq_hz": self.freq_hz, "amp_m": self.amp_m, "A": self.A, "method": self.method,
               "topology": self.topology, "td_topology": self.td_topology}
        for k, v in self.values.items():
            out[k] = v
        for k, v in self.td_values.items():
            out["td_" + k] = v
        for k, v in self.diffs.items():
            out["diff_" + k] = v
        out["flag"] = self.flag
        out["reasons"] = "; ".join(self.reasons)
        out["attractor"] = self.attractor
        out["n_attractors"] = self.n_attractors
        out["matched_attractor"] = self.matched_attractor
        return out


_RANK = {VALID: 0, INACCURATE: 1, INVALID: 2}


def compare(approx: dict, ss, tol: Tolerances, method: str) -> PointCheck:
    """Compare an approximation's values with the exact steady state ``ss``.

    Parameters
    ----------
    approx : dict
        ``topology``, the :data:`QUANTITIES`, ``u1_phase_rad``, ``stick_fraction`` and
        ``event_phases_rad`` (any may be ``nan``/missing when the approximation does not
        provide it); optionally ``period_multiple`` (default 1), ``symmetric``,
        ``stable`` and ``max_abs_multiplier`` of its orbit (missing/``None``: not judged).
    ss : PeriodicSolution or sequence of PeriodicSolution (shooting)
        The exact result reached from rest, or that one first followed by the
        coexisting attractors: the approximation is judged against the one it matches
        best (flag order valid, inaccurate, invalid; ties go to the earlier one).
    tol : Tolerances
    method : str
        The approximation's name (for the output).

    Notes
    -----
    The first harmonic compared is the one at the excitation frequency: for a
    period-``k`` orbit, ``X_k`` of its ``u`` series (base frequency ``omega / k``). The
    flag is ``invalid`` when the topology differs, when the periods differ (reason
    ``subharmonic``), when one orbit is half-period symmetric and the other not (reason
    ``asymmetric`` / ``symmetric``), or when the approximation's orbit is unstable
    (reason ``unstable``); a failed exact search gives its own verdict
    (:data:`NO_ATTRACTOR`, :data:`UNBOUNDED`, :data:`EXACT_FAILED`).
    """
    states = [ss] if not isinstance(ss, (list, tuple)) else list(ss)
    if not states:
        raise ValidationError("ss", ss, "needs at least one exact steady state")
    label = classify_attractors(states)
    checks = [_compare_one(approx, s, tol, method) for s in states]
    best = min(range(len(checks)), key=lambda i: (_RANK.get(checks[i].flag, 3), i))
    return replace(checks[best], attractor=label, n_attractors=len(states), matched_attractor=best)


def _compare_one(approx: dict, ss, tol: Tolerances, method: str) -> PointCheck:
    nan = math.nan
    k = int(getattr(ss, "period_multiple", 1))
    td_topo = _td_topology(ss)
    fl = getattr(ss, "floquet", None)
    td_extra = {"period_multiple": k, "symmetric": _exact_symmetric(ss),
                "stable": bool(ss.stable) if ss.success else None,
                "max_abs_multiplier": float(fl.max_abs) if fl is not None else nan,
                # dQ/Q0 >= 1: the wheel unloads; the model's permanent contact no longer holds
                "wheel_unloading": bool(ss.dq_over_q0 >= 1.0) if ss.success else None}
    p = ss.track.primary
    numeric = ("u1_amplitude_m", "u1_phase_rad") + QUANTITIES[1:] + ("stick_fraction",)
    vals = {key: float(approx.get(key, nan)) for key in numeric}
    ak = approx.get("period_multiple", 1)
    am = approx.get("max_abs_multiplier")
    a_extra = {"period_multiple": int(ak) if ak is not None else 1, "symmetric": approx.get("symmetric"),
               "stable": approx.get("stable"), "max_abs_multiplier": float(am) if am is not None else nan}
    topo = str(approx.get("topology", "?"))
    if not ss.success:
        # no steady state to compare with: the verdict is the exact side's
        td = dict({key: nan for key in numeric}, **td_extra)
        diffs = {key: nan for key in QUANTITIES + ("u1_phase_rad", "stick_fraction", "events_rad")}
        return PointCheck(p.freq_hz, p.amp_m, ss.A, method, topo, td_topo, dict(vals, **a_extra), td, diffs,
                          _failure_flag(ss), (f"exact: {ss.message}",))
    td = {
        "u1_amplitude_m": ss.u1_amplitude, "u1_phase_rad": float(np.angle(ss.u_harmonics[k])),
        "rms_acc_m_s2": ss.rms_acc, "peak_acc_m_s2": ss.peak_acc, "rms_dq_N": ss.rms_dq, "peak_dq_N": ss.peak_dq,
        "stick_fraction": ss.stick_fraction,
    }
    # a period-k orbit: events in rad of the base frequency, (omega / k) t over the orbit
    # period k T (the convention of a period-k harmonic balance's event phases)
    td_events = np.sort([e.phase for e in ss.events]) if not ss.locked else np.zeros(0)
    diffs, reasons = {}, []
    for key in QUANTITIES:
        diffs[key] = _rel(vals[key], td[key])
        if td[key] == 0 and vals[key] == 0:
            diffs[key] = 0.0
    u1_small = td["u1_amplitude_m"] <= 1e-12 * max(ss.model.lock_zone, 1e-300)
    diffs["u1_phase_rad"] = 0.0 if u1_small else float(abs(_wrap(vals["u1_phase_rad"] - td["u1_phase_rad"])))
    diffs["stick_fraction"] = abs(vals["stick_fraction"] - td["stick_fraction"])
    ev_given = approx.get("event_phases_rad")
    ev = np.sort(np.mod(np.asarray(ev_given if ev_given is not None else [], float), 2 * math.pi))
    # a stick of zero length (at a located topology change) lists its start and end at
    # one instant: it is one reversal
    ev = _merge_coincident(ev)
    td_events = _merge_coincident(td_events)
    if ev_given is None:
        diffs["events_rad"] = math.nan  # the approximation has no event instants
    elif ev.size == td_events.size and ev.size:
        d = np.abs(_wrap(ev[:, None] - td_events[None, :]))
        diffs["events_rad"] = float(np.max(np.min(d, axis=1)))
    elif ev.size == td_events.size:
        diffs["events_rad"] = 0.0
    else:
        diffs["events_rad"] = math.inf
    # at a located topology change the stick intervals have zero length: a stick of no
    # duration is a reversal, so compare as pure sliding there (either side is right)
    if topo.startswith("stick-slip") and vals["stick_fraction"] <= 1e-9:
        topo_cmp = "slip"
    else:
        topo_cmp = topo
    td_base = td_topo.split(",")[0]
    td_cmp = "slip" if td_base.startswith("stick-slip") and td["stick_fraction"] <= 1e-9 else td_base
    invalid = []
    if a_extra["period_multiple"] != k:
        invalid.append(f"subharmonic: the exact motion repeats after {k} T (period-{k} orbit), "
                       f"the approximation after {a_extra['period_multiple']} T")
    elif topo_cmp != td_cmp:
        invalid.append(f"topology {topo} but the exact motion is {td_topo}")
    a_sym, t_sym = a_extra["symmetric"], td_extra["symmetric"]
    if a_sym is not None and t_sym is not None and bool(a_sym) != t_sym:
        if t_sym:
            invalid.append("symmetric: the exact motion is half-period symmetric (u(t + T/2) = -u(t)), "
                           "the approximation's orbit is not")
        else:
            invalid.append("asymmetric: the exact motion is not half-period symmetric (u(t + T/2) != -u(t)), "
                           "the approximation's orbit is")
    if a_extra["stable"] is False:
        m = a_extra["max_abs_multiplier"]
        invalid.append(f"unstable: the approximation's orbit has max |Floquet multiplier| {m:.4g} >= 1 "
                       "(the motion does not settle on it)")
    if invalid:
        flag = INVALID
        reasons = invalid
    else:
        for key in QUANTITIES:
            if not diffs[key] <= tol.rel:
                reasons.append(f"{key} differs by {diffs[key]:.3g} (relative) > {tol.rel:g}")
        for key in ("u1_phase_rad", "events_rad"):
            if key == "events_rad" and ev_given is None:
                continue
            if not diffs[key] <= tol.phase_rad:
                reasons.append(f"{key} differs by {diffs[key]:.3g} rad > {tol.phase_rad:g}")
        if not diffs["stick_fraction"] <= tol.stick_fraction:
            reasons.append(f"stick fraction differs by {diffs['stick_fraction']:.3g} > {tol.stick_fraction:g}")
        flag = INACCURATE if reasons else VALID
    return PointCheck(p.freq_hz, p.amp_m, ss.A, method, topo, td_topo, dict(vals, **a_extra),
                      dict(td, **td_extra), diffs, flag, tuple(reasons))


# ----------------------------------------------------------------------------------
# the approximations, as dicts of comparable values
# ----------------------------------------------------------------------------------
def hb_values(sol) -> dict:
    """Comparable values of a harmonic-balance :class:`~hbfric.solution.PeriodicSolution` (events or DLFT),
    with the stability of its orbit: the solution's own ``stable`` when it has one, else
    the exact monodromy at its events (:func:`hbfric.stability.floquet_of_hb`)."""
    from .solution import Status

    d = sol.summary()
    if sol.status not in (Status.CONVERGED, Status.INCONSISTENT):
        d["topology"] = "not converged"
        return d
    d.update(orbit_stability(sol))
    return d


def orbit_stability(sol) -> dict:
    """``period_multiple``, ``symmetric``, ``stable``, ``max_abs_multiplier`` of a converged
    harmonic-balance solution (``None``/``nan`` where its monodromy cannot be formed,
    e.g. a solution without event unknowns)."""
    from . import stability

    out = {"period_multiple": int(getattr(sol, "period_multiple", 1) or 1), "symmetric": None, "stable": None,
           "max_abs_multiplier": math.nan}
    fl = getattr(sol, "floquet", None)
    if fl is None:
        try:
            fl = stability.floquet_of_hb(sol)
        except (AttributeError, TypeError, ValueError, IndexError, ValidationError):
            fl = None  # no event description to form the monodromy from
    if fl is not None:
        out.update(symmetric=None if sol.topology.locked else bool(fl.symmetric), stable=bool(fl.stable),
                   max_abs_multiplier=float(fl.max_abs))
    own = getattr(sol, "stable", None)
    if isinstance(own, (bool, np.bool_)):
        out["stable"] = bool(own)
    return out


def describing_values(model: Oscillator, track: Track) -> dict:
    """Comparable values of the single-harmonic describing-function solution.

    Its ``u`` is one harmonic, so ``z'' = -omega^2 u_1 + eta''`` and ``dQ = m eta'' +
    M z''`` are single harmonics too: rms = amplitude / sqrt(2), peak = amplitude.
    """
    from .describing import describing_response
    from .errors import SolverError

    p = track.primary
    try:
        dp = describing_response(model, p.freq_hz, p.amp_m)
    except SolverError as exc:  # no finite describing-function solution (e.g. resonance)
        nan = math.nan
        return {"topology": f"no solution ({exc.reason})", "u1_amplitude_m": nan, "u1_phase_rad": nan,
                "rms_acc_m_s2": nan, "peak_acc_m_s2": nan, "rms_dq_N": nan, "peak_dq_N": nan,
                "stick_fraction": nan, "event_phases_rad": None}
    w = p.omega
    X1 = dp.amplitude_m * np.exp(-1j * dp.phase_rad)  # u ~ a cos(w t - phase)
    E1 = -1j * p.amp_m * np.exp(1j * p.phase_rad)  # eta = eta0 sin(w t + phi)
    acc = -w * w * (X1 + E1) if dp.regime != "locked" else -w * w * E1
    dq = model.m * (-w * w * E1) + model.M * acc
    topo = {"locked": "locked", "slip": "slip", "stick-slip": "stick-slip(2)"}[dp.regime]
    return {
        "topology": topo if dp.consistent else topo + " (inconsistent)",
        "u1_amplitude_m": abs(X1), "u1_phase_rad": float(np.angle(X1)),
        "rms_acc_m_s2": abs(acc) / math.sqrt(2), "peak_acc_m_s2": abs(acc),
        "rms_dq_N": abs(dq) / math.sqrt(2), "peak_dq_N": abs(dq),
        "stick_fraction": dp.stick_fraction if dp.regime != "locked" else 1.0,
        "event_phases_rad": None,
        # one harmonic: period T and half-period symmetric by construction; no monodromy
        "period_multiple": 1, "symmetric": None if dp.regime == "locked" else True,
    }


def slip_only_values(model: Oscillator, track: Track, harmonics: int = 25, tail: bool = True) -> dict:
    """Comparable values of the HB that assumes pure sliding (two reversals per period)
    whatever the exact motion does -- the usual assumption of friction HB. Its
    consistency check is switched off: it reports what that assumption computes."""
    from . import harmonic_balance as hbm
    from .describing import describing_response
    from .errors import SolverError
    from .solution import Status

    p = track.primary
    try:
        dp = describing_response(model, p.freq_hz, p.amp_m)
        a, phase = dp.amplitude_m, dp.phase_rad
    except SolverError:
        a, phase = 0.0, 0.0
    # guess: the reversals at the extremes of the describing-function harmonic
    if not a > 0:
        a, phase = model.lock_zone, -math.pi / 2
    t_max = phase % (2 * math.pi)  # u = a cos(tau - phase) is largest at tau = phase
    z0 = np.array([t_max, t_max + math.pi])
    opts = hbm.HBOptions(harmonics=harmonics, tail=tail, check_consistency=False)
    sol = hbm.solve_hb(model, track, opts, topology=hbm.Topology.pure_slip(), guess=z0)
    d = hb_values(sol)
    d["stick_fraction"] = 0.0 if sol.status is not Status.NOT_CONVERGED else math.nan
    return d


# ----------------------------------------------------------------------------------
# executors
# ----------------------------------------------------------------------------------
def _is_dask_client(ex) -> bool:
    return type(ex).__module__.startswith("distributed") and hasattr(ex, "gather")


def _ignore_sigint():
    """Worker initializer: Ctrl-C goes to the parent, which cancels the work; a worker
    that also received it would print its own traceback."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def parallel_map(fn, items, executor=None, workers: int | None = None, progress=None):
    """``[fn(x) for x in items]`` in parallel.

    ``executor``: ``None`` (a local process pool of ``workers`` processes; ``workers =
    1`` runs in this process), a :class:`concurrent.futures.Executor`, or a Dask
    ``distributed.Client`` (``client.map`` + ``gather``). Results keep the order of
    ``items``; ``progress(done, total)`` is called as results arrive.

    An exception in the caller's process (Ctrl-C: ``KeyboardInterrupt``) or in a point
    cancels the pending points; the own pool's workers are stopped at once, so an
    interrupted map ends within a second instead of finishing its queue.
    """
    if workers is not None:
        from .validation import integer

        workers = integer("workers", workers, lo=1)
    items = list(items)
    n = len(items)
    if executor is None and (workers == 1 or n <= 1):
        out = []
        for i, x in enumerate(items):
            out.append(fn(x))
            if progress:
                progress(i + 1, n)
        return out
    if executor is not None and _is_dask_client(executor):
        futs = executor.map(fn, items, pure=False)
        try:
            import distributed

            out = [None] * n
            index = {f.key: i for i, f in enumerate(futs)}
            done = 0
            for f in distributed.as_completed(futs):
                out[index[f.key]] = f.result()
                done += 1
                if progress:
                    progress(done, n)
            return out
        except BaseException:
            executor.cancel(futs)
            raise
    import concurrent.futures as cf

    own = executor is None
    ex = executor or cf.ProcessPoolExecutor(max_workers=workers or None, initializer=_ignore_sigint)
    futs = []
    try:
        futs = [ex.submit(fn, x) for x in items]
        index = {f: i for i, f in enumerate(futs)}
        out = [None] * n
        done = 0
        for f in cf.as_completed(futs):
            out[index[f]] = f.result()
            done += 1
            if progress:
                progress(done, n)
    except BaseException:
        for f in futs:
            f.cancel()
        if own:
            procs = list(getattr(ex, "_processes", {}).values())  # the pool's own workers
            ex.shutdown(wait=False, cancel_futures=True)
            for proc in procs:
                proc.terminate()
            for proc in procs:
                proc.join(timeout=1.0)
        raise
    if own:
        ex.shutdown()
    return out


# ----------------------------------------------------------------------------------
# branch cross-check
# ----------------------------------------------------------------------------------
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
        rows = [p.row() for p in self.points]
        keys = []
        for r in rows:
            for k in r:
                if k not in keys:
                    keys.append(k)
        return {k: [r.get(k, "") for r in rows] for k in keys}

    def save(self, csv_path, json_path=None):
        """CSV (HB columns, ``td_`` columns, ``diff_`` columns, ``flag``) + JSON sidecar
        with the tolerances, written atomically."""
        from . import files

        text = files.csv_text(self.columns())
        side = dict(self.meta)
        side.update({"method": self.method, "tolerances": self.tolerances.__dict__,
                     "flags": {f: int(np.sum(self.flags == f)) for f in FLAGS}})
        return files.write_pair(csv_path, text, side, json_path)


def _spread_states(model: Oscillator, track: Track, n: int):
    """``n`` initial deflections at rest (m, m/s) spread over ``+-3`` times the larger of
    the lock zone and the frictionless response ``M omega^2 eta0 / |k - M omega^2|``
    (capped at 1000 lock zones), the spread :func:`hbfric.steady.find_attractors` uses."""
    h = track.primary
    w = h.omega
    X = model.M * w * w * h.amp_m / max(abs(model.k - model.M * w * w), 1e-300 * model.k)
    U = 3.0 * max(model.lock_zone, min(X, 1e3 * model.lock_zone))
    return [(float(u), 0.0) for u in np.linspace(-U, U, n)]


def exact_attractors(model: Oscillator, track: Track, n_starts: int = 1, options=None) -> tuple:
    """The exact results at one point: the one reached from rest first, then (with
    ``n_starts > 1``) the distinct attractors from ``n_starts - 1`` further initial
    states (:func:`hbfric.steady.find_attractors`), and at most one failed search per
    verdict not already given from rest.

    Parameters
    ----------
    model, track : the point
    n_starts : int
        Initial states in all, rest included (1..64).
    options : SteadyOptions, optional
    """
    from .steady import _same_orbit, find_attractors, steady_state

    if isinstance(n_starts, bool) or int(n_starts) != n_starts or not 1 <= n_starts <= 64:
        raise ValidationError("n_starts", n_starts, "must be an integer in 1..64")
    out = [steady_state(model, track, options)]
    if n_starts == 1:
        return tuple(out)
    for s in find_attractors(model, track, _spread_states(model, track, int(n_starts) - 1), options):
        if s.success:
            if not any(o.success and _same_orbit(s, o) for o in out):
                out.append(s)
        elif not any((not o.success) and _failure_flag(o) == _failure_flag(s) for o in out):
            out.append(s)
    return tuple(out)


def _hb_guess(model, track, states):
    """Topology and unknowns to start a period-``T`` HB from: the exact period-``T``
    attractor when there is one, else the first period-``T`` orbit the exact search
    finds, stable or not (what a period-``T`` balance can converge to there); ``None``
    when there is none."""
    from .harmonic_balance import guess_from_steady_state
    from .steady import SteadyOptions, steady_state

    for s in states:
        if s.success and s.period_multiple == 1:
            return guess_from_steady_state(s)
    s = steady_state(model, track, SteadyOptions(attractor=False))
    if s.success and s.period_multiple == 1:
        return guess_from_steady_state(s)
    return None


def _check_point(job):
    """Worker: one point (picklable job tuple)."""
    model, track, method, harmonics, tail, tol, values, n_starts = job
    states = exact_attractors(model, track, n_starts)
    if values is not None and values.get("_hb_seed") is not None:
        values = dict(values)
        values.update(_reseeded_stability(model, track, values.pop("_hb_seed"), values, harmonics, tail))
    if values is None:
        if method == "describing":
            values = describing_values(model, track)
        elif method == "slip-only":
            values = slip_only_values(model, track, harmonics, tail)
        else:
            values = _hb_point_values(model, track, states, harmonics, tail)
    return compare(values, states, tol, method)


def _hb_point_values(model, track, states, harmonics, tail):
    """The event-based HB at a point: the balance of the orbit the motion settles on (a
    period-``k`` one at base frequency ``omega / k`` with ``k`` times the harmonics, the
    same content per track period), started on it; where the motion settles on no
    periodic orbit, the period-``T`` balance of the first period-``T`` orbit found."""
    from .harmonic_balance import HBOptions, guess_from_steady_state, solve_hb
    from .validation import MAX_HARMONICS

    first = states[0]
    if first.success and first.period_multiple > 1:
        k = int(first.period_multiple)
        topo, z = guess_from_steady_state(first)
        opts = HBOptions(harmonics=min(k * harmonics, MAX_HARMONICS), tail=tail, period_multiple=k)
        return hb_values(solve_hb(model, track, opts, topology=topo, guess=z))
    g = _hb_guess(model, track, states)
    if g is None:
        return {"topology": "not converged (no period-T orbit to start from)"}
    return hb_values(solve_hb(model, track, HBOptions(harmonics=harmonics, tail=tail), topology=g[0], guess=g[1]))


def crosscheck_branch(branch, model: Oscillator, *, method: str = "hb", tolerances: Tolerances | None = None,
                      indices=None, executor=None, workers: int | None = 1, progress=None,
                      harmonics: int | None = None, tail: bool | None = None,
                      attractors: bool = False, n_starts: int = 5) -> CrossCheck:
    """Cross-check a branch (:class:`hbfric.continuation.Branch`) point by point.

    Parameters
    ----------
    branch : Branch
        The HB branch; its own values are checked when ``method == "hb"``.
    model : Oscillator
        The model the branch was computed for.
    method : {"hb", "slip-only", "describing"}
        Which approximation to check at the branch's parameter values: the branch itself,
        the slip-only HB, or the describing function.
    tolerances : Tolerances
    indices : sequence of int, optional
        Points to check (default: all).
    executor, workers, progress : see :func:`parallel_map`.
    attractors : bool
        Also find the coexisting attractors (``n_starts`` initial states in all, rest
        included, :func:`exact_attractors`) and judge each point against the one it
        matches best. Default: the orbit reached from rest only.
    n_starts : int
        Initial states with ``attractors`` (1..64).

    The branch's own stability is taken from its ``stable`` and ``max_abs_multiplier``
    columns when it has them; its symmetry from its event phases.
    """
    tol = tolerances or Tolerances()
    if not isinstance(attractors, (bool, np.bool_)):
        raise ValidationError("attractors", attractors, "must be True or False")
    if isinstance(n_starts, bool) or not isinstance(n_starts, (int, np.integer)) or not 1 <= n_starts <= 64:
        raise ValidationError("n_starts", n_starts, "must be an integer in 1..64")
    starts = int(n_starts) if attractors else 1
    if method not in ("hb", "slip-only", "describing"):
        raise ValidationError("method", method, "must be 'hb', 'slip-only' or 'describing'")
    n = len(branch)
    idx = list(range(n)) if indices is None else [int(i) for i in indices]
    for i in idx:
        if not 0 <= i < n:
            raise ValidationError("indices", i, f"must lie in 0..{n - 1}")
    H = harmonics or int(branch.meta.get("options", {}).get("harmonics", 25))
    tl = bool(branch.meta.get("options", {}).get("tail", True)) if tail is None else tail
    jobs = []
    for i in idx:
        f, a = float(branch["freq_hz"][i]), float(branch["amp_m"][i])
        track = Track.harmonic(a, f) if a > 0 else None
        if track is None or track.is_flat:
            continue
        vals = None
        if method == "hb":
            vals = {k: float(branch[k][i]) for k in ("u1_amplitude_m", "u1_phase_rad", "rms_acc_m_s2",
                                                     "peak_acc_m_s2", "rms_dq_N", "peak_dq_N", "stick_fraction")}
            vals["topology"] = str(branch["topology"][i])
            vals["event_phases_rad"] = list(branch.event_tau[i])  # rad of (omega / k) t
            vals["period_multiple"] = int(branch.meta.get("period_multiple", 1))
            vals.update(_branch_stability(branch, i, model.lock_zone))
        jobs.append((model, track, method, H, tl, tol, vals, starts))
    pts = parallel_map(_check_point, jobs, executor, workers, progress)
    meta = {"model": model.as_dict(), "harmonics": H, "tail": tl, "branch_parameter": branch.parameter,
            "exact_side": ("the orbit reached from rest and the distinct attractors from "
                           f"{starts - 1} further initial states") if starts > 1 else "the orbit reached from rest"}
    return CrossCheck(method, tuple(pts), tol, meta)


def _branch_seed(branch, i: int, zl: float):
    """Topology and event unknowns of branch point ``i`` rebuilt from its event instants
    and ``u`` series (slip directions from the sign of ``u'`` in the middle of each slip,
    stuck ``u`` from the middle of each stick); ``None`` where that is not possible."""
    from .harmonic_balance import REVERSAL, STICK_EVENT, Topology

    kinds = list(branch.event_kind[i])
    taus = np.asarray(branch.event_tau[i], dtype=float)
    if not kinds or len(kinds) != taus.size:
        return None
    X = np.asarray(branch.u_harmonics[i])
    n = np.arange(X.size)

    def u_of(tau, d=0):
        # x(t) = Re sum X_n e^{i n omega t}; derivatives in tau (the signs are what count)
        return float(np.real(np.sum(X * (1j * n) ** d * np.exp(1j * n * tau))))

    t_un = [float(taus[0])]
    for x in taus[1:]:
        x = float(x)
        while x < t_un[-1] - 1e-12:
            x += 2 * math.pi
        t_un.append(x)
    if t_un[-1] > t_un[0] + 2 * math.pi:
        return None
    nxt = t_un[1:] + [t_un[0] + 2 * math.pi]
    events, z, j = [], [], 0
    while j < len(kinds):
        if kinds[j] == "reversal":
            s_after = 1 if u_of(0.5 * (t_un[j] + nxt[j]), 1) > 0 else -1
            events.append((REVERSAL, s_after))
            z.append(t_un[j])
            j += 1
        elif kinds[j] == "stick" and j + 1 < len(kinds) and kinds[j + 1] == "breakaway":
            s_after = 1 if u_of(0.5 * (t_un[j + 1] + nxt[j + 1]), 1) > 0 else -1
            events.append((STICK_EVENT, s_after))
            z += [t_un[j], t_un[j + 1], u_of(0.5 * (t_un[j] + t_un[j + 1])) / zl]
            j += 2
        else:
            return None
    try:
        return Topology(tuple(events)), np.array(z)
    except ValidationError:
        return None


def _reseeded_stability(model, track, seed, values, harmonics, tail) -> dict:
    """Stability of a branch point from the HB re-solved at it from its own events (the
    monodromy needs the event unknowns, which a branch file does not keep); nothing
    when the re-solve does not land on the branch's point (u1 within 1e-6)."""
    from .harmonic_balance import HBOptions, solve_hb
    from .solution import Status

    try:
        sol = solve_hb(model, track, HBOptions(harmonics=harmonics, tail=tail), topology=seed[0], guess=seed[1])
    except (ValidationError, ValueError, ArithmeticError):
        return {}
    balanced = sol.status in (Status.CONVERGED, Status.INCONSISTENT)
    if not balanced or not abs(sol.u1_amplitude - values.get("u1_amplitude_m", math.nan)) <= \
            1e-6 * max(abs(values.get("u1_amplitude_m", 0.0)), model.lock_zone):
        return {}
    st = orbit_stability(sol)
    return {k: v for k, v in st.items() if k != "symmetric" or v is not None}


def _branch_stability(branch, i: int, zl: float) -> dict:
    """Period, symmetry and stability of branch point ``i`` (from its ``stable`` and
    ``max_abs_multiplier`` columns where they are known; else ``_hb_seed`` for the
    worker to form the monodromy)."""
    cols = getattr(branch, "columns", {})
    out = {"period_multiple": 1, "symmetric": None, "stable": None, "max_abs_multiplier": math.nan}
    if "period_multiple" in cols:
        out["period_multiple"] = int(cols["period_multiple"][i])
    if str(branch["topology"][i]) != "locked":
        out["symmetric"] = _events_symmetric(branch.event_tau[i])
    if "stable" in cols:
        v = cols["stable"][i]
        if isinstance(v, str):
            v = {"true": True, "false": False, "1": True, "0": False}.get(v.strip().lower())
        out["stable"] = None if v is None else bool(v)
    if "max_abs_multiplier" in cols:
        out["max_abs_multiplier"] = float(cols["max_abs_multiplier"][i])
    if out["stable"] is False and not math.isfinite(out["max_abs_multiplier"]):
        out["stable"] = None  # a branch written without stability says False with no multiplier: unknown
    if out["stable"] is None:
        if str(branch["topology"][i]) == "locked":
            out["stable"] = True  # the locked state: neutrally stable
        else:
            out["_hb_seed"] = _branch_seed(branch, i, zl)
    return out


# ----------------------------------------------------------------------------------
# closed-form no-stick threshold (Den Hartog)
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
    from .steady import den_hartog_terms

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
    from .steady import steady_state

    ss = steady_state(model, Track.harmonic(amp_m, freq_hz))
    if not ss.success:
        raise ValidationError("amp_m", amp_m, f"no exact steady state at {freq_hz} Hz: {ss.message}")
    return ss.locked or ss.stick_intervals_per_period > 0


def computed_no_stick_threshold(model: Oscillator, freq_hz: float, lo_m: float, hi_m: float,
                                rtol: float = 1e-9) -> float:
    """The no-stick threshold amplitude (m) by bisection on the exact steady state
    between ``lo_m`` (sticks) and ``hi_m`` (does not), to ``rtol`` relative."""
    if not _sticks(model, freq_hz, lo_m):
        raise ValidationError("lo_m", lo_m, "the motion must stick at the lower bracket")
    if _sticks(model, freq_hz, hi_m):
        raise ValidationError("hi_m", hi_m, "the motion must not stick at the upper bracket")
    a, b = lo_m, hi_m
    while (b - a) > rtol * b:
        m = 0.5 * (a + b)
        if _sticks(model, freq_hz, m):
            a = m
        else:
            b = m
    return 0.5 * (a + b)


# ----------------------------------------------------------------------------------
# the stick-slip map
# ----------------------------------------------------------------------------------
METHODS = ("hb", "hb-truncated", "slip-only", "describing")


def _map_point(job):
    model, f, A, harmonics, tol, methods, n_starts = job
    from .errors import HbfricError

    a = model.amplitude_for_ratio(A, f)
    track = Track.harmonic(a, f)
    try:
        states = exact_attractors(model, track, n_starts)
    except HbfricError as exc:  # no exact reference here (e.g. zeno): the point's verdict, the map goes on
        row = {"freq_hz": f, "A": A, "amp_m": a, "td_topology": EXACT_FAILED, "td_stick_fraction": math.nan,
               "attractor": EXACT_FAILED, "n_attractors": 0, "td_period_multiple": 0, "td_symmetric": None,
               "td_max_abs_multiplier": math.nan, "td_wheel_unloading": None}
        for meth in methods:
            row[f"flag_{meth}"] = EXACT_FAILED
            row[f"reasons_{meth}"] = f"no exact steady state: {exc}"
        return row
    ss = states[0]
    fl = ss.floquet
    row = {"freq_hz": f, "A": A, "amp_m": a, "td_topology": _td_topology(ss),
           "td_stick_fraction": ss.stick_fraction if ss.success else math.nan,
           "attractor": classify_attractors(states), "n_attractors": distinct_attractors(states),
           "td_period_multiple": ss.period_multiple if ss.success else 0,
           "td_symmetric": _exact_symmetric(ss) if ss.success else None,
           "td_max_abs_multiplier": float(fl.max_abs) if (ss.success and fl is not None) else math.nan,
           "td_wheel_unloading": bool(ss.dq_over_q0 >= 1.0) if ss.success else None}
    for meth in methods:
        try:
            if meth == "describing":
                vals = describing_values(model, track)
            elif meth == "slip-only":
                vals = slip_only_values(model, track, harmonics, True)
            else:
                vals = _hb_point_values(model, track, states, harmonics, meth == "hb")
            pc = compare(vals, states, tol, meth)
            row[f"flag_{meth}"] = pc.flag
            row[f"reasons_{meth}"] = "; ".join(pc.reasons)
        except Exception as exc:  # a failed approximation is a verdict, not a crash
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
    flags : dict method -> 2-D object array of the :data:`FLAGS`
    attractor : 2-D array of str: what the wagon does from rest, one of
        :data:`ATTRACTOR_VALUES` (``"subharmonic k"`` with the integer ``k``;
        ``"several attractors"`` only when the search from several initial states was
        asked for)
    td_period_multiple : 2-D int array: ``k`` of the orbit reached from rest (0: none)
    td_symmetric : 2-D object array: whether that orbit is half-period symmetric
        (``None``: locked or none)
    n_attractors : 2-D int array: distinct periodic attractors found (an orbit, its
        shifts by whole periods and its mirror image once)
    td_wheel_unloading : 2-D object array: the orbit reached from rest has
        ``dQ/Q0 >= 1`` (the wheel unloads: outside the model; ``None``: no orbit)
    no_stick_closed_form_A, no_stick_computed_A : 1-D arrays per frequency (``nan``
        where not defined)
    tolerances : Tolerances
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

    def attractor_counts(self) -> dict:
        """``{attractor value: number of cells}``."""
        if self.attractor is None:
            return {}
        vals, counts = np.unique(np.asarray(self.attractor, dtype=str), return_counts=True)
        return {str(v): int(c) for v, c in zip(vals, counts)}

    def save(self, csv_path, json_path=None):
        from . import files

        text = files.csv_text(self.columns())
        side = dict(self.meta)
        side.update({"tolerances": self.tolerances.__dict__,
                     "no_stick_boundary": {"freq_hz": self.freq_hz, "closed_form_A": self.no_stick_closed_form_A,
                                           "computed_A": self.no_stick_computed_A}})
        if self.attractor is not None:
            side["attractor"] = {"values": list(ATTRACTOR_VALUES), "counts": self.attractor_counts(),
                                 "grid": [[str(x) for x in row] for row in self.attractor],
                                 "grid_axes": ["A", "freq_hz"]}
        return files.write_pair(csv_path, text, side, json_path)


def stick_slip_map(model: Oscillator, freq_hz, A, *, methods=METHODS, harmonics: int = 25,
                   tolerances: Tolerances | None = None, executor=None, workers: int | None = None,
                   boundary_rtol: float = 1e-9, progress=None, attractors: bool = False,
                   n_starts: int = 5) -> StickSlipMap:
    """The stick-slip map over the grid ``freq_hz x A`` (see the module docstring).

    Every cell's exact side is the motion from rest; with ``attractors`` also the
    search from ``n_starts - 1`` further initial states (:func:`exact_attractors`), which
    makes ``"several attractors"`` possible in the ``attractor`` field and costs up to
    ``n_starts`` times the exact solve per cell. A cell without a steady state (no
    periodic attractor, unbounded) gets that verdict and the map goes on.

    The computed no-stick boundary at each frequency is the bisection of the exact
    steady state between the largest sticking and the smallest non-sticking grid
    amplitude of that column (to ``boundary_rtol``), where the column has both, every
    cell between them has a steady state, and the bisection meets one at every step.
    """
    tol = tolerances or Tolerances()
    if not isinstance(attractors, (bool, np.bool_)):
        raise ValidationError("attractors", attractors, "must be True or False")
    if isinstance(n_starts, bool) or not isinstance(n_starts, (int, np.integer)) or not 1 <= n_starts <= 64:
        raise ValidationError("n_starts", n_starts, "must be an integer in 1..64")
    starts = int(n_starts) if attractors else 1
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
    jobs = [(model, float(f), float(a), harmonics, tol, tuple(methods), starts) for a in As for f in fs]
    rows = parallel_map(_map_point, jobs, executor, workers, progress)
    shape = (As.size, fs.size)

    def grid(key, dtype=object):
        return np.array([r[key] for r in rows], dtype=dtype).reshape(shape)

    topo = grid("td_topology")
    sf = grid("td_stick_fraction", float)
    flags = {m: grid(f"flag_{m}") for m in methods}
    reasons = {m: grid(f"reasons_{m}") for m in methods}
    attr = np.array([r["attractor"] for r in rows], dtype=str).reshape(shape)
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
            bjobs.append((j, model, f, lo, hi, boundary_rtol))
    res = parallel_map(_boundary_job, bjobs, executor, workers)
    for (j, *_), a_m in zip(bjobs, res):
        computed[j] = model.amplitude_ratio(a_m, fs[j]) if math.isfinite(a_m) else np.nan
    meta = {"model": model.as_dict(), "harmonics": harmonics, "methods": list(methods),
            "exact_side": ("motion from rest and the distinct attractors from "
                           f"{starts - 1} further initial states") if starts > 1 else "motion from rest",
            "attractor_search_initial_states": starts}
    return StickSlipMap(fs, As, topo, sf, flags, closed, computed, tol, meta, attractor=attr,
                        td_period_multiple=grid("td_period_multiple", int), td_symmetric=grid("td_symmetric"),
                        n_attractors=grid("n_attractors", int), reasons=reasons,
                        td_wheel_unloading=grid("td_wheel_unloading"))


def _boundary_job(job):
    """Worker: the computed no-stick boundary of one column, ``nan`` where the bisection
    meets a point without an exact steady state (no boundary to locate there)."""
    from .errors import HbfricError

    j, model, f, lo, hi, rtol = job
    try:
        return computed_no_stick_threshold(model, f, lo, hi, rtol)
    except HbfricError:  # the bracket holds no exact steady state: no computed boundary there
        return math.nan


__all__ = [
    "Tolerances", "PointCheck", "CrossCheck", "StickSlipMap", "compare", "crosscheck_branch", "stick_slip_map",
    "no_stick_threshold", "computed_no_stick_threshold", "parallel_map", "hb_values", "describing_values",
    "slip_only_values", "VALID", "INACCURATE", "INVALID", "NO_ATTRACTOR", "UNBOUNDED", "EXACT_FAILED", "FLAGS",
    "ATTRACTOR_VALUES", "attractor_label", "classify_attractors", "exact_attractors", "orbit_stability",
]

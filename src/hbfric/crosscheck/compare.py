"""The verdict on one approximation at one point: :func:`compare` of two
:class:`~hbfric.solution.PeriodicSolution` objects.

``compare(approx, exact, tolerances)`` compares the first harmonic of ``u`` at the
excitation frequency (amplitude and phase), rms and peak of ``z''`` and ``dQ``, the
stick fraction and the event phases of the approximation with those of the exact
(time-domain) solution, and flags the point:

* ``valid`` -- same topology and every difference within its tolerance;
* ``inaccurate`` -- same topology, some value beyond its tolerance;
* ``invalid`` -- the topology differs (e.g. the approximation assumes pure sliding
  where the exact motion sticks), the periods differ (the exact motion is a period-``k``
  subharmonic), one orbit is half-wave symmetric and the other not, or the
  approximation's orbit is unstable (the wagon does not settle on it);
* for a multi-DOF structure (both solutions carry a ``response``) also every contact's
  topology (``invalid`` when one differs) and stick fraction, every DOF's rms absolute
  acceleration and every wheel's peak ``dQ`` (keys ``<quantity>[<name>]``);
* ``no periodic attractor`` / ``unbounded`` / ``exact solve failed`` -- the exact side
  has no steady state to compare with (its :class:`~hbfric.solution.Status`).

With several exact solutions (the one reached from rest first, then the coexisting
attractors) the approximation is judged against the one it matches best. This module
reads only the public fields of the protocol; it runs no solver.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import ValidationError
from ..solution import TWO_PI, Method, PeriodicSolution, Status

VALID, INACCURATE, INVALID = "valid", "inaccurate", "invalid"
#: verdicts where the exact side has no steady state to compare with
NO_ATTRACTOR, UNBOUNDED, EXACT_FAILED = "no periodic attractor", "unbounded", "exact solve failed"
FLAGS = (VALID, INACCURATE, INVALID, NO_ATTRACTOR, UNBOUNDED, EXACT_FAILED)
#: what the wagon does from rest, per point (``"subharmonic k"`` with the integer ``k``)
ATTRACTOR_VALUES = ("locked", "stick-slip", "slip", "subharmonic k", "several attractors",
                    "no periodic attractor", "unbounded", "exact solve failed")
#: the quantities compared relative to the exact value
QUANTITIES = ("u1_amplitude_m", "rms_acc_m_s2", "peak_acc_m_s2", "rms_dq_N", "peak_dq_N")
#: a stick shorter than this fraction of the period is a reversal: at a located topology
#: change the stick intervals have zero length (the exact ones there are ~5e-13)
ZERO_STICK_FRACTION = 1e-9

__all__ = [
    "ATTRACTOR_VALUES", "EXACT_FAILED", "FLAGS", "INACCURATE", "INVALID", "NO_ATTRACTOR", "QUANTITIES",
    "UNBOUNDED", "VALID", "PointCheck", "Tolerances", "attractor_label", "classify_attractors", "compare",
    "distinct_attractors", "equivalent_orbits", "exact_topology", "failure_flag", "half_wave_symmetric",
    "same_orbit",
]


@dataclass(frozen=True)
class Tolerances:
    """Tolerances of the cross-check (stated in every output).

    Parameters
    ----------
    rel : float
        Relative tolerance on the u1 amplitude and on rms/peak of ``z''`` and ``dQ``.
    phase_rad : float
        Absolute tolerance on the u1 phase and on the event phases (rad of
        ``omega_base t``).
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


# ----------------------------------------------------------------------------------
# the exact side: its verdict when it failed, its topology, its attractors
# ----------------------------------------------------------------------------------
def failure_flag(exact: PeriodicSolution) -> str:
    """The verdict where the exact search found no steady state (from its status)."""
    if exact.status is Status.UNBOUNDED:
        return UNBOUNDED
    if exact.status is Status.NO_ATTRACTOR:
        return NO_ATTRACTOR
    return EXACT_FAILED


def exact_topology(exact: PeriodicSolution) -> str:
    """``locked``, ``slip``, ``stick-slip(n)`` (``n`` stick intervals per orbit period),
    with ``", period k"`` for a period-``k`` subharmonic; the failure verdict when the
    exact search found no steady state."""
    if not exact.success:
        return failure_flag(exact)
    base = exact.topology.label
    k = exact.period_multiple
    return base if k == 1 else f"{base}, period {k}"


def attractor_label(exact: PeriodicSolution) -> str:
    """What the motion settles on, as one of :data:`ATTRACTOR_VALUES` (one initial
    state): ``locked``, ``stick-slip`` or ``slip`` (period ``T``), ``subharmonic k``
    (period ``k T``, any topology), or the failure verdict."""
    if not exact.success:
        return failure_flag(exact)
    if exact.period_multiple > 1:
        return f"subharmonic {exact.period_multiple}"
    if exact.locked:
        return "locked"
    return "slip" if exact.topology.n_stick == 0 else "stick-slip"


def _close(a: PeriodicSolution, b: PeriodicSolution, rtol: float) -> bool:
    """Equal rms of ``z''`` (to ``10 rtol``) and stick fraction (to 1e-6)."""
    return (abs(a.rms_acc - b.rms_acc) <= 10 * rtol * max(a.rms_acc, 1e-300)
            and abs(a.stick_fraction - b.stick_fraction) <= 1e-6)


def same_orbit(a: PeriodicSolution, b: PeriodicSolution, rtol: float = 1e-6) -> bool:
    """Whether ``a`` and ``b`` are one orbit as computed: the same period, ``X_0``,
    ``X_k`` and ``X_2k`` of ``u`` within ``10 rtol`` of the orbit's size, rms of ``z''``
    and stick fraction; every locked state is one (the stuck states form one
    continuum). A mirror image ``-u(t + T/2)`` is another orbit here."""
    if a.period_multiple != b.period_multiple or a.locked != b.locked:
        return False
    if a.locked:
        return True
    k = a.period_multiple
    scale = 10 * rtol * max(a.peak_u, a.model.lock_zone)
    for n in (0, k, 2 * k):
        if n < min(len(a.u_harmonics), len(b.u_harmonics)) and abs(a.u_harmonics[n] - b.u_harmonics[n]) > scale:
            return False
    return _close(a, b, rtol)


def equivalent_orbits(a: PeriodicSolution, b: PeriodicSolution, rtol: float = 1e-6) -> bool:
    """Whether orbits ``a`` and ``b`` are one motion up to the symmetries of the
    excitation: a shift by whole periods ``j T`` (a period-``k`` orbit passes through
    ``k`` stroboscopic states) and, under a single-harmonic track, the mirror image
    ``u(t) -> -u(t + T/2)``. With the orbit's base frequency ``omega / k`` the shift
    takes ``X_n -> X_n exp(2 pi i n j / k)`` and the mirror ``X_n -> -X_n exp(i n pi / k)``;
    rms, peaks and stick fraction are unchanged. Locked states are not compared here
    (:func:`distinct_attractors` counts them once)."""
    if a.period_multiple != b.period_multiple or a.locked or b.locked:
        return False
    if not _close(a, b, rtol):
        return False
    k = a.period_multiple
    n = np.arange(min(len(a.u_harmonics), len(b.u_harmonics), 3 * k + 1))
    Xa, Xb = a.u_harmonics[n], b.u_harmonics[n]
    scale = 10 * rtol * max(a.peak_u, a.model.lock_zone)
    mirrors = (1, -1) if len(a.track.components) == 1 else (1,)
    for j in range(k):
        for m in mirrors:
            ph = TWO_PI * j / k + (math.pi / k if m < 0 else 0.0)
            if np.max(np.abs(m * Xa * np.exp(1j * n * ph) - Xb)) <= scale:
                return True
    return False


def distinct_attractors(states) -> int:
    """Number of distinct periodic attractors among the successful exact solutions: an
    orbit, its shifts by whole periods and its mirror image (:func:`equivalent_orbits`)
    count once, and every locked state once (the stuck states form one neutrally stable
    continuum: where the mass stops depends on the initial state)."""
    reps, locked = [], False
    for s in states:
        if not s.success:
            continue
        if s.locked:
            locked = True
        elif not any(equivalent_orbits(r, s) for r in reps):
            reps.append(s)
    return len(reps) + int(locked)


def classify_attractors(states) -> str:
    """The ``attractor`` value of a point from its exact solutions, the one reached from
    rest first: ``several attractors`` when more than one distinct attractor was found
    (:func:`distinct_attractors`; a search that found no periodic attractor counts as
    one non-periodic attractor), else :func:`attractor_label` of the one from rest."""
    states = list(states)
    periodic = distinct_attractors(states)
    nonperiodic = any((not s.success) and failure_flag(s) == NO_ATTRACTOR for s in states)
    if periodic + int(nonperiodic) >= 2:
        return "several attractors"
    return attractor_label(states[0])


# ----------------------------------------------------------------------------------
# symmetry and events
# ----------------------------------------------------------------------------------
def _wrap(x):
    return (np.asarray(x) + math.pi) % TWO_PI - math.pi


def _merge_coincident(ev, tol: float = 1e-9):
    """Sorted phases with those closer than ``tol`` rad (cyclically) merged into one."""
    ev = np.asarray(ev, float)
    if ev.size < 2:
        return ev
    keep = [ev[0]]
    for x in ev[1:]:
        if x - keep[-1] > tol:
            keep.append(x)
    if len(keep) > 1 and keep[0] + TWO_PI - keep[-1] <= tol:
        keep.pop()
    return np.array(keep)


def _events_symmetric(phases, tol: float = 1e-6):
    """Whether a set of event phases (rad) is invariant under a shift by ``pi`` (the
    event pattern of a half-wave symmetric orbit); ``None`` without events."""
    ev = _merge_coincident(np.sort(np.mod(np.asarray(phases, float), TWO_PI)))
    if ev.size == 0 or ev.size % 2:
        return None if ev.size == 0 else False
    shifted = np.sort(np.mod(ev + math.pi, TWO_PI))
    d = np.abs(_wrap(ev[:, None] - shifted[None, :]))
    return bool(np.max(np.min(d, axis=1)) <= tol)


def half_wave_symmetric(sol: PeriodicSolution, *, exact: bool = False) -> bool | None:
    """Whether the orbit has the half-period symmetry ``u(t + P/2) = -u(t)``; ``None``
    for the locked state or when it cannot be told.

    For the exact side (``exact=True``) the symmetry its monodromy detected
    (:attr:`hbfric.stability.Floquet.symmetric`). For an approximation the invariance of
    its event phases under a shift by ``pi`` (every event-based result has its events, a
    branch read from a file included), else its Floquet analysis, else its harmonics: a
    half-wave symmetric signal has odd harmonics only (``|X_2n| <= 1e-12 max |X_n|``).
    """
    if sol.locked or not _balanced(sol):
        return None
    if exact:
        return None if sol.floquet is None else bool(sol.floquet.symmetric)
    if sol.events:
        return _events_symmetric([e.phase for e in sol.events])
    if sol.floquet is not None:
        return bool(sol.floquet.symmetric)
    X = np.abs(np.asarray(sol.u_harmonics))
    if X.size < 2 or not np.all(np.isfinite(X)):
        return None
    return bool(np.max(X[0::2]) <= 1e-12 * np.max(X))


# ----------------------------------------------------------------------------------
# the comparison
# ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class PointCheck:
    """The comparison at one point: approximation values, exact (``td_``) values, their
    differences and the flag (with the reasons).

    ``values`` and ``td_values`` hold the :data:`QUANTITIES`, ``u1_phase_rad``,
    ``stick_fraction``, ``period_multiple``, ``symmetric``, ``stable`` and
    ``max_abs_multiplier`` (``None``/``nan`` where unknown); ``td_values`` also
    ``wheel_unloading``. ``attractor`` is what the wagon does from rest
    (:func:`classify_attractors`), ``n_attractors`` the number of exact solutions the
    approximation was compared with and ``matched_attractor`` the index of the one it
    is judged against (0: the one reached from rest).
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
        """One flat CSV row: the approximation's values, ``td_`` values, ``diff_``
        values, ``flag``, ``reasons`` and the attractor fields."""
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
_NUMERIC = ("u1_amplitude_m", "u1_phase_rad") + QUANTITIES[1:] + ("stick_fraction",)


def _balanced(sol: PeriodicSolution) -> bool:
    """A solution of its equations: converged, or balanced but violating the
    assumptions of its topology (its values are still the balance's)."""
    return sol.status in (Status.CONVERGED, Status.INCONSISTENT)


def approximation_topology(sol: PeriodicSolution) -> str:
    """The approximation's topology as compared: its label; ``not converged`` when the
    iteration stopped at its bound, ``no solution (...)`` when it could not proceed; a
    describing-function waveform that violates its own stick assumption is not a
    solution of that topology (``... (inconsistent)``; a balanced harmonic-balance
    solution is judged on its values)."""
    if sol.status is Status.NOT_CONVERGED:
        return "not converged"
    if not _balanced(sol):
        return f"no solution ({sol.message})"
    if sol.method is Method.DESCRIBING and not sol.consistent:
        return sol.topology.label + " (inconsistent)"
    return sol.topology.label


def _values(sol: PeriodicSolution, *, exact: bool) -> dict:
    ok = sol.success if exact else _balanced(sol)
    nan = math.nan
    v = {"u1_amplitude_m": sol.u1_amplitude, "u1_phase_rad": sol.u1_phase, "rms_acc_m_s2": sol.rms_acc,
         "peak_acc_m_s2": sol.peak_acc, "rms_dq_N": sol.rms_dq, "peak_dq_N": sol.peak_dq,
         "stick_fraction": sol.stick_fraction}
    v = {k: (float(x) if ok and x is not None else nan) for k, x in v.items()}
    v.update(period_multiple=int(sol.period_multiple), symmetric=half_wave_symmetric(sol, exact=exact) if ok else None,
             stable=sol.stable if ok else None,
             max_abs_multiplier=float(sol.max_abs_multiplier) if ok and sol.floquet is not None else nan)
    if exact:
        # dQ/Q0 >= 1: the wheel unloads; the model's permanent contact no longer holds
        v["wheel_unloading"] = sol.wheel_unloading if ok else None
    return v


def _rel(a, b):
    a, b = float(a), float(b)
    if not (math.isfinite(a) and math.isfinite(b)):
        return math.inf
    if a == 0 and b == 0:
        return 0.0
    return abs(a - b) / abs(b) if b != 0 else math.inf


def _member_diffs(approx: PeriodicSolution, exact: PeriodicSolution) -> dict:
    """Per-member differences of two multi-DOF solutions (empty unless both have a
    ``response``): ``stick_fraction[c]`` absolute, ``rms_acc_m_s2[d]`` and
    ``peak_dq_N[w]`` relative, and under ``"topologies"`` each contact's pair of labels."""
    out = {"topologies": {}}
    a, e = approx.response, exact.response
    if a is None or e is None:
        return out
    for ce in e.contacts:
        ca = a.contact(ce.name)
        out["topologies"][ce.name] = (_topology_label(ca), _topology_label(ce))
        out[f"stick_fraction[{ce.name}]"] = abs(ca.stick_fraction - ce.stick_fraction)
    for de in e.dofs:
        out[f"rms_acc_m_s2[{de.name}]"] = _rel(a.dof(de.name).rms_acc, de.rms_acc)
    for we in e.wheels:
        out[f"peak_dq_N[{we.name}]"] = _rel(a.wheel(we.name).peak_dq, we.peak_dq)
    return out


def _topology_label(contact) -> str:
    """A contact's topology label, a zero-length stick compared as sliding."""
    label = contact.topology.label
    return "slip" if label.startswith("stick-slip") and contact.stick_fraction <= ZERO_STICK_FRACTION else label


def compare(approx: PeriodicSolution, exact, tolerances: Tolerances | None = None, *,
            label: str | None = None) -> PointCheck:
    """Compare an approximation with the exact periodic solution at the same point.

    Parameters
    ----------
    approx : PeriodicSolution
        The approximation (harmonic balance, describing function, a branch point).
    exact : PeriodicSolution or sequence of PeriodicSolution
        The exact solution reached from rest, or that one first followed by the
        coexisting attractors: the approximation is judged against the one it matches
        best (flag order valid, inaccurate, invalid; ties go to the earlier one).
    tolerances : Tolerances, optional
        Default :class:`Tolerances()`.
    label : str, optional
        The approximation's name in the output (default its method).

    Returns
    -------
    PointCheck

    Notes
    -----
    The first harmonic compared is the one at the excitation frequency: ``X_k`` of a
    period-``k`` orbit (base frequency ``omega / k``), and the events are phases of
    ``(omega / k) t``. Relative differences are ``|a - e| / |e|`` (0 when both are 0),
    the phases' the shortest way round the circle; the events' difference is the
    largest distance of an approximation event from the nearest exact one (infinite
    when their numbers differ), events closer than 1e-9 rad merged first (a stick of
    zero length lists its start and end at one instant: it is a reversal). A stick
    fraction below :data:`ZERO_STICK_FRACTION` compares as pure sliding on either side
    (at a located topology change either is right). A missing value (``nan``) is no
    agreement; an approximation without event instants (the describing function) is
    not judged on them.
    """
    tol = tolerances or Tolerances()
    states = [exact] if isinstance(exact, PeriodicSolution) else list(exact)
    if not states:
        raise ValidationError("exact", exact, "needs at least one exact periodic solution")
    name = str(approx.method) if label is None else label
    attractor = classify_attractors(states)
    checks = [_compare_one(approx, s, tol, name) for s in states]
    best = min(range(len(checks)), key=lambda i: (_RANK.get(checks[i].flag, 3), i))
    return replace(checks[best], attractor=attractor, n_attractors=len(states), matched_attractor=best)


def _compare_one(approx: PeriodicSolution, ss: PeriodicSolution, tol: Tolerances, method: str) -> PointCheck:
    nan = math.nan
    p = ss.track.primary
    A = ss.A
    topo = approximation_topology(approx)
    td_topo = exact_topology(ss)
    vals = _values(approx, exact=False)
    td = _values(ss, exact=True)
    if not ss.success:
        # no steady state to compare with: the verdict is the exact side's
        diffs = {key: nan for key in QUANTITIES + ("u1_phase_rad", "stick_fraction", "events_rad")}
        return PointCheck(p.freq_hz, p.amp_m, A, method, topo, td_topo, vals, td, diffs, failure_flag(ss),
                          (f"exact: {ss.message}",))
    k = ss.period_multiple
    diffs, reasons = {}, []
    for key in QUANTITIES:
        diffs[key] = _rel(vals[key], td[key])
    u1_small = td["u1_amplitude_m"] <= 1e-12 * max(ss.model.lock_zone, 1e-300)
    diffs["u1_phase_rad"] = 0.0 if u1_small else float(abs(_wrap(vals["u1_phase_rad"] - td["u1_phase_rad"])))
    diffs["stick_fraction"] = abs(vals["stick_fraction"] - td["stick_fraction"])
    has_events = bool(approx.events) or approx.locked or not _balanced(approx)
    ev = _merge_coincident(np.sort([e.phase for e in approx.events]))
    td_events = _merge_coincident(np.sort([e.phase for e in ss.events]) if not ss.locked else np.zeros(0))
    if not has_events:
        diffs["events_rad"] = nan  # the approximation has no event instants
    elif ev.size == td_events.size and ev.size:
        d = np.abs(_wrap(ev[:, None] - td_events[None, :]))
        diffs["events_rad"] = float(np.max(np.min(d, axis=1)))
    elif ev.size == td_events.size:
        diffs["events_rad"] = 0.0
    else:
        diffs["events_rad"] = math.inf
    topo_cmp = "slip" if topo.startswith("stick-slip") and vals["stick_fraction"] <= ZERO_STICK_FRACTION else topo
    td_base = td_topo.split(",")[0]
    td_cmp = "slip" if td_base.startswith("stick-slip") and td["stick_fraction"] <= ZERO_STICK_FRACTION else td_base
    invalid = []
    if vals["period_multiple"] != k:
        invalid.append(f"subharmonic: the exact motion repeats after {k} T (period-{k} orbit), "
                       f"the approximation after {vals['period_multiple']} T")
    elif topo_cmp != td_cmp:
        invalid.append(f"topology {topo} but the exact motion is {td_topo}")
    a_sym, t_sym = vals["symmetric"], td["symmetric"]
    if a_sym is not None and t_sym is not None and bool(a_sym) != t_sym:
        if t_sym:
            invalid.append("symmetric: the exact motion is half-period symmetric (u(t + T/2) = -u(t)), "
                           "the approximation's orbit is not")
        else:
            invalid.append("asymmetric: the exact motion is not half-period symmetric (u(t + T/2) != -u(t)), "
                           "the approximation's orbit is")
    if vals["stable"] is False:
        invalid.append(f"unstable: the approximation's orbit has max |Floquet multiplier| "
                       f"{vals['max_abs_multiplier']:.4g} >= 1 (the motion does not settle on it)")
    members = _member_diffs(approx, ss)
    for name, (a_topo, e_topo) in members.pop("topologies").items():
        if a_topo != e_topo:
            invalid.append(f"contact {name}: topology {a_topo} but the exact motion is {e_topo}")
    diffs.update(members)
    if invalid:
        flag, reasons = INVALID, invalid
    else:
        for key in QUANTITIES:
            if not diffs[key] <= tol.rel:
                reasons.append(f"{key} differs by {diffs[key]:.3g} (relative) > {tol.rel:g}")
        for key in ("u1_phase_rad", "events_rad"):
            if key == "events_rad" and not has_events:
                continue
            if not diffs[key] <= tol.phase_rad:
                reasons.append(f"{key} differs by {diffs[key]:.3g} rad > {tol.phase_rad:g}")
        if not diffs["stick_fraction"] <= tol.stick_fraction:
            reasons.append(f"stick fraction differs by {diffs['stick_fraction']:.3g} > {tol.stick_fraction:g}")
        for key, d in members.items():
            limit = tol.stick_fraction if key.startswith("stick_fraction[") else tol.rel
            if not d <= limit:
                reasons.append(f"{key} differs by {d:.3g} > {limit:g}")
        flag = INACCURATE if reasons else VALID
    return PointCheck(p.freq_hz, p.amp_m, A, method, topo, td_topo, vals, td, diffs, flag, tuple(reasons))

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
  where the exact motion sticks, or a different number of stick intervals).

The approximations that can be checked: the event-based HB (tailed or truncated,
:mod:`hbfric.harmonic_balance`), a *slip-only* HB that ignores stick (the usual
assumption of friction-damper HB), and the single-harmonic describing function
(:mod:`hbfric.describing`).

The stick-slip map classifies a grid of (frequency, ``A``) points by the exact motion
(locked / stick-slip / pure sliding) and by the flag of each approximation, and draws
the breakaway boundary ``A = 1`` and the no-stick boundary -- computed (bisection on the
exact steady state) and in closed form (:func:`no_stick_threshold`, from Den Hartog's
non-stop solution). Points run in parallel through an executor: a local process pool
by default, any :class:`concurrent.futures.Executor`, or a Dask ``distributed.Client``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .errors import ValidationError
from .model import Oscillator, Track

VALID, INACCURATE, INVALID = "valid", "inaccurate", "invalid"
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


def _td_topology(ss) -> str:
    if ss.locked:
        return "locked"
    n = ss.stick_intervals_per_period
    return "slip" if n == 0 else f"stick-slip({n})"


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
    differences and the flag (with the reasons)."""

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
        return out


def compare(approx: dict, ss, tol: Tolerances, method: str) -> PointCheck:
    """Compare an approximation's values with the exact steady state ``ss``.

    ``approx`` holds ``topology``, the :data:`QUANTITIES`, ``u1_phase_rad``,
    ``stick_fraction`` and ``event_phases_rad`` (any may be ``nan``/missing when the
    approximation does not provide it).
    """
    k_td = int(getattr(ss, "period_multiple", 1))
    # a period-k orbit: harmonics of omega / k (the excitation frequency is harmonic k),
    # events in rad of (omega / k) t over the orbit period k T
    td = {
        "u1_amplitude_m": ss.u1_amplitude, "u1_phase_rad": float(np.angle(ss.u_harmonics[k_td])),
        "rms_acc_m_s2": ss.rms_acc, "peak_acc_m_s2": ss.peak_acc, "rms_dq_N": ss.rms_dq, "peak_dq_N": ss.peak_dq,
        "stick_fraction": ss.stick_fraction,
    }
    td_events = (np.sort(np.mod(ss.omega / k_td * np.asarray(ss.transition_times), 2 * math.pi))
                 if not ss.locked else np.zeros(0))
    td_topo = _td_topology(ss)
    vals = {k: float(approx.get(k, math.nan)) for k in td}
    diffs, reasons = {}, []
    for k in QUANTITIES:
        diffs[k] = _rel(vals[k], td[k])
        if td[k] == 0 and vals[k] == 0:
            diffs[k] = 0.0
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
    topo = str(approx.get("topology", "?"))
    # at a located topology change the stick intervals have zero length: a stick of no
    # duration is a reversal, so compare as pure sliding there (either side is right)
    if topo.startswith("stick-slip") and vals["stick_fraction"] <= 1e-9:
        topo_cmp = "slip"
    else:
        topo_cmp = topo
    td_cmp = "slip" if td_topo.startswith("stick-slip") and td["stick_fraction"] <= 1e-9 else td_topo
    k_ap = int(approx.get("period_multiple", 1) or 1)
    if k_ap != k_td:
        flag = INVALID
        reasons.append(f"a period-{k_ap} orbit but the exact motion has period {k_td} T")
    elif topo_cmp != td_cmp:
        flag = INVALID
        reasons.append(f"topology {topo} but the exact motion is {td_topo}")
    else:
        for k in QUANTITIES:
            if not diffs[k] <= tol.rel:
                reasons.append(f"{k} differs by {diffs[k]:.3g} (relative) > {tol.rel:g}")
        for k in ("u1_phase_rad", "events_rad"):
            if k == "events_rad" and ev_given is None:
                continue
            if not diffs[k] <= tol.phase_rad:
                reasons.append(f"{k} differs by {diffs[k]:.3g} rad > {tol.phase_rad:g}")
        if not diffs["stick_fraction"] <= tol.stick_fraction:
            reasons.append(f"stick fraction differs by {diffs['stick_fraction']:.3g} > {tol.stick_fraction:g}")
        flag = INACCURATE if reasons else VALID
    p = ss.track.primary
    return PointCheck(p.freq_hz, p.amp_m, ss.A, method, topo, td_topo, vals, td, diffs, flag, tuple(reasons))


# ----------------------------------------------------------------------------------
# the approximations, as dicts of comparable values
# ----------------------------------------------------------------------------------
def hb_values(sol) -> dict:
    """Comparable values of an :class:`~hbfric.harmonic_balance.HBSolution` (or a DLFT one)."""
    d = sol.summary()
    if not d.get("converged", False):
        d["topology"] = "not converged"
    return d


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
    }


def slip_only_values(model: Oscillator, track: Track, harmonics: int = 25, tail: bool = True) -> dict:
    """Comparable values of the HB that assumes pure sliding (two reversals per period)
    whatever the exact motion does -- the usual assumption of friction HB. Its
    consistency check is switched off: it reports what that assumption computes."""
    from . import harmonic_balance as hbm
    from .describing import describing_response

    from .errors import SolverError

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
    d["stick_fraction"] = 0.0 if sol.converged else math.nan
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
                     "flags": {f: int(np.sum(self.flags == f)) for f in (VALID, INACCURATE, INVALID)}})
        return files.write_pair(csv_path, text, side, json_path)


def _check_point(job):
    """Worker: one point (picklable job tuple)."""
    model, track, method, harmonics, tail, tol, values = job
    from .steady import steady_state

    ss = steady_state(model, track)
    if values is None:
        if method == "describing":
            values = describing_values(model, track)
        elif method == "slip-only":
            values = slip_only_values(model, track, harmonics, tail)
        else:
            from .harmonic_balance import HBOptions, solve_hb
            from .validation import MAX_HARMONICS

            # the balance of the orbit the motion settles on, at its base frequency
            # omega / k, with k times the harmonics (the same content per track period)
            k = int(getattr(ss, "period_multiple", 1)) if ss.converged else 1
            values = hb_values(solve_hb(model, track, HBOptions(harmonics=min(k * harmonics, MAX_HARMONICS),
                                                                tail=tail, period_multiple=k)))
    return compare(values, ss, tol, method)


def crosscheck_branch(branch, model: Oscillator, *, method: str = "hb", tolerances: Tolerances | None = None,
                      indices=None, executor=None, workers: int | None = 1, progress=None,
                      harmonics: int | None = None, tail: bool | None = None) -> CrossCheck:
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
    """
    tol = tolerances or Tolerances()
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
        jobs.append((model, track, method, H, tl, tol, vals))
    pts = parallel_map(_check_point, jobs, executor, workers, progress)
    meta = {"model": model.as_dict(), "harmonics": H, "tail": tl, "branch_parameter": branch.parameter}
    return CrossCheck(method, tuple(pts), tol, meta)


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
    if not ss.converged:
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
    model, f, A, harmonics, tol, methods = job
    from .harmonic_balance import HBOptions, solve_hb, guess_from_steady_state
    from .steady import steady_state

    from .errors import HbfricError

    a = model.amplitude_for_ratio(A, f)
    track = Track.harmonic(a, f)
    try:
        ss = steady_state(model, track)
    except HbfricError as exc:  # no exact reference here (e.g. zeno): the point's verdict, the map goes on
        row = {"freq_hz": f, "A": A, "amp_m": a, "td_topology": "not converged", "td_stick_fraction": math.nan}
        for meth in methods:
            row[f"flag_{meth}"] = INVALID
            row[f"error_{meth}"] = f"no exact steady state: {exc}"
        return row
    row = {"freq_hz": f, "A": A, "amp_m": a, "td_topology": _td_topology(ss) if ss.converged else "not converged",
           "td_stick_fraction": ss.stick_fraction}
    for meth in methods:
        try:
            if meth == "describing":
                vals = describing_values(model, track)
            elif meth == "slip-only":
                vals = slip_only_values(model, track, harmonics, True)
            else:
                tail = meth == "hb"
                topo, z = guess_from_steady_state(ss)
                vals = hb_values(solve_hb(model, track, HBOptions(harmonics=harmonics, tail=tail),
                                          topology=topo, guess=z))
            pc = compare(vals, ss, tol, meth)
            row[f"flag_{meth}"] = pc.flag
        except Exception as exc:  # a failed approximation is a verdict, not a crash
            row[f"flag_{meth}"] = INVALID
            row[f"error_{meth}"] = f"{type(exc).__name__}: {exc}"
    return row


@dataclass(frozen=True)
class StickSlipMap:
    """The exact topology and each approximation's flag on a grid of (frequency, A).

    Attributes
    ----------
    freq_hz, A : 1-D arrays (the grid axes)
    td_topology : 2-D object array (len(A), len(freq_hz))
    flags : dict method -> 2-D object array of ``valid/inaccurate/invalid``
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

    def columns(self) -> dict:
        F, AA = np.meshgrid(self.freq_hz, self.A)
        cols = {"freq_hz": F.ravel(), "A": AA.ravel(), "td_topology": self.td_topology.ravel(),
                "td_stick_fraction": self.td_stick_fraction.ravel()}
        for m, fl in self.flags.items():
            cols[f"flag_{m}"] = fl.ravel()
        return cols

    def save(self, csv_path, json_path=None):
        from . import files

        text = files.csv_text(self.columns())
        side = dict(self.meta)
        side.update({"tolerances": self.tolerances.__dict__,
                     "no_stick_boundary": {"freq_hz": self.freq_hz, "closed_form_A": self.no_stick_closed_form_A,
                                           "computed_A": self.no_stick_computed_A}})
        return files.write_pair(csv_path, text, side, json_path)


def stick_slip_map(model: Oscillator, freq_hz, A, *, methods=METHODS, harmonics: int = 25,
                   tolerances: Tolerances | None = None, executor=None, workers: int | None = None,
                   boundary_rtol: float = 1e-9, progress=None) -> StickSlipMap:
    """The stick-slip map over the grid ``freq_hz x A`` (see the module docstring).

    The computed no-stick boundary at each frequency is the bisection of the exact
    steady state between the largest sticking and the smallest non-sticking grid
    amplitude of that column (to ``boundary_rtol``), where the column has both.
    """
    tol = tolerances or Tolerances()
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
    jobs = [(model, float(f), float(a), harmonics, tol, tuple(methods)) for a in As for f in fs]
    rows = parallel_map(_map_point, jobs, executor, workers, progress)
    shape = (As.size, fs.size)
    topo = np.array([r["td_topology"] for r in rows], dtype=object).reshape(shape)
    sf = np.array([r["td_stick_fraction"] for r in rows]).reshape(shape)
    flags = {m: np.array([r[f"flag_{m}"] for r in rows], dtype=object).reshape(shape) for m in methods}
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
        stick = [i for i in range(As.size) if col[i] != "slip"]
        slip = [i for i in range(As.size) if col[i] == "slip"]
        if stick and slip and max(As[stick]) < min(As[slip]):
            lo = model.amplitude_for_ratio(max(As[stick]), f)
            hi = model.amplitude_for_ratio(min(As[slip]), f)
            bjobs.append((j, model, f, lo, hi, boundary_rtol))
    res = parallel_map(_boundary_job, bjobs, executor, workers)
    for (j, *_), a_m in zip(bjobs, res):
        computed[j] = model.amplitude_ratio(a_m, fs[j]) if math.isfinite(a_m) else np.nan
    meta = {"model": model.as_dict(), "harmonics": harmonics, "methods": list(methods)}
    return StickSlipMap(fs, As, topo, sf, flags, closed, computed, tol, meta)


def _boundary_job(job):
    from .errors import HbfricError

    j, model, f, lo, hi, rtol = job
    try:
        return computed_no_stick_threshold(model, f, lo, hi, rtol)
    except HbfricError:  # the bracket holds no exact steady state: no computed boundary there
        return math.nan


__all__ = [
    "Tolerances", "PointCheck", "CrossCheck", "StickSlipMap", "compare", "crosscheck_branch", "stick_slip_map",
    "no_stick_threshold", "computed_no_stick_threshold", "parallel_map", "hb_values", "describing_values",
    "slip_only_values", "VALID", "INACCURATE", "INVALID",
]

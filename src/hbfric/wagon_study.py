"""The four-axle wagon ``y25-wagon`` on a periodic track: what a railway engineer reads,
and its response versus speed (top layer: this module runs solvers).

Outputs of one steady state (:func:`wagon_point`, a :class:`WagonPoint`), from the
``response`` of a :class:`~hbfric.solution.PeriodicSolution` of ``y25-wagon``:

- per axle ``i``: the peak suspension deflection ``max |g_i|`` (m), the stick fraction
  of its Lenoir damper and its :class:`Regime` (LOCKED: stuck the whole period,
  SLIP: never stuck, STICK_SLIP otherwise);
- the carbody's absolute vertical acceleration at its centre and above each bogie,
  ``z_c'' + xi theta_c''`` at ``xi = 0, +a, -a`` (bogie 1 leads, at ``+a``), from the
  DOF harmonics ``A_k`` (``a(t) = Re sum_k A_k e^{i k omega t}``)::

      rms = sqrt(|A_0|^2 + (1/2) sum_{k>=1} |A_k|^2),
      peak = max_t |a(t)| on 64 (H + 1) samples of the period;

- per axle ``dQ_i / Q0_i`` (peak over static wheel load) and the wheel-unloading flag
  ``dQ/Q0 >= 1``: the wheel would lift off, the model (wheels always on the rail) no
  longer applies there and the point says so (:attr:`WagonPoint.model_valid`).

Geometric filtering (:func:`filter_speeds`). Axle ``i`` sees ``eta(t - x_i / V)``,
``x_i = (0, 2b, 2a, 2a + 2b)``. A track harmonic of wavelength ``lambda`` (frequency
``f = V / lambda``) enters the carbody's bounce through the sum of the axle inputs and
its pitch through the moment about the centre::

    bounce:  sum_i e^{-i 2 pi x_i / lambda} = (1 + e^{-i 2 pi 2b/lambda})(1 + e^{-i 2 pi 2a/lambda}),
             |.| = 4 |cos(pi 2b / lambda)| |cos(pi 2a / lambda)|
    pitch:   a [(1 + e^{-i 2 pi 2b/lambda})(1 - e^{-i 2 pi 2a/lambda})],
             |.| = 4 a |cos(pi 2b / lambda)| |sin(pi 2a / lambda)|

so the bounce input vanishes at ``2a / lambda = j + 1/2`` (bogie distance) or
``2b / lambda = j + 1/2`` (wheelbase), the pitch input at ``2a / lambda = j`` (``j >= 1``)
or ``2b / lambda = j + 1/2``. The harmonic that excites a body mode of frequency ``f_m``
has ``lambda = V / f_m``: the mode is filtered at the speeds
``V = 2a f_m / (j + 1/2)``, ``2b f_m / (j + 1/2)`` (bounce) and ``2a f_m / j``,
``2b f_m / (j + 1/2)`` (pitch). On a profile of period ``L`` harmonic ``k`` has
``lambda = L / k`` whatever the speed (its delay phase ``2 pi k x_i / L`` does not depend
on ``V``), so at a filter speed the mode is met by the harmonic ``k = f_m L / V`` only
when that is an integer; otherwise the nearest harmonics are attenuated by the gains
above (:func:`filter_gain`). The body modes are the carbody's bounce and pitch with the
dampers all stuck and all slipping (:func:`body_modes`).

Sweeps (:func:`speed_sweep`, :func:`regime_map`): pointwise over speed, each point a
new structure (delays ``x_i / V``) and track (frequency ``V / L``), solved by the exact
shooting method (:func:`~hbfric.timedomain.mdof.shooting.steady_state_structure`,
Floquet multipliers from the exact monodromy), started from the previous point's state.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

from . import fourier
from .errors import SolverError, ValidationError
from .profiles import Profile, RailJoints, kmh_to_m_s
from .solution import PeriodicSolution
from .structure.wagon import DOFS, Y25Wagon

__all__ = ["Regime", "WagonPoint", "BodyMode", "FilterSpeed", "SweepOptions", "wagon_point", "body_modes",
           "filter_gain", "filter_speeds", "solve_point", "speed_sweep", "regime_map", "LOCK_TOL"]

#: A damper stuck for all but this fraction of the period counts as LOCKED (and one
#: stuck for less as SLIP): the stick fraction is a ratio of event phases, exact to rounding.
LOCK_TOL = 1e-9


class Regime(enum.Enum):
    """The regime of one Lenoir damper over a period."""

    LOCKED = "locked"
    STICK_SLIP = "stick-slip"
    SLIP = "slip"

    @classmethod
    def of(cls, stick_fraction: float) -> "Regime":
        if stick_fraction >= 1.0 - LOCK_TOL:
            return cls.LOCKED
        if stick_fraction <= LOCK_TOL:
            return cls.SLIP
        return cls.STICK_SLIP


def _rms_peak(A: np.ndarray, omega: float) -> tuple:
    """rms and peak of ``Re sum_k A_k e^{i k omega t}`` (module docstring)."""
    A = np.asarray(A, complex)
    rms = math.sqrt(abs(A[0]) ** 2 + 0.5 * float(np.sum(np.abs(A[1:]) ** 2)))
    T = 2.0 * math.pi / omega
    t = np.linspace(0.0, T, 64 * A.size, endpoint=False)
    return rms, float(np.max(np.abs(fourier.evaluate(A, omega, t))))


@dataclass(frozen=True)
class WagonPoint:
    """The engineer's outputs of one steady state of ``y25-wagon`` (module docstring).

    Attributes
    ----------
    speed_kmh, dip_m : float
        Speed (km/h) and the profile's peak-to-peak height (m; the dip depth of rail joints).
    status : str
        The solver's status name.
    stable : bool or None
        Floquet verdict (``None``: not computed).
    max_multiplier : float
        Largest Floquet multiplier modulus (``nan`` if not computed).
    deflection_peak_m, stick_fraction, dq_over_q0 : tuple of float
        Per axle 1..4.
    regime : tuple of Regime
        Per axle.
    unloading : tuple of bool
        Per axle ``dQ/Q0 >= 1``.
    acc_rms_m_s2, acc_peak_m_s2 : tuple of float
        Carbody acceleration at (centre, over bogie 1, over bogie 2) (m/s^2).
    """

    speed_kmh: float
    dip_m: float
    status: str
    stable: bool | None
    max_multiplier: float
    deflection_peak_m: tuple
    stick_fraction: tuple
    regime: tuple
    dq_over_q0: tuple
    unloading: tuple
    acc_rms_m_s2: tuple
    acc_peak_m_s2: tuple

    @property
    def model_valid(self) -> bool:
        """False when a wheel unloads (``dQ/Q0 >= 1``): the model then no longer applies."""
        return not any(self.unloading)

    @property
    def note(self) -> str:
        if self.model_valid:
            return ""
        axles = ", ".join(str(i + 1) for i, u in enumerate(self.unloading) if u)
        return f"wheel unloading at axle {axles} (dQ/Q0 >= 1): contact lost, the model no longer applies"

    def row(self) -> dict:
        """Flat CSV columns (numbers and short strings)."""
        out = {"speed_kmh": self.speed_kmh, "dip_m": self.dip_m, "status": self.status,
               "stable": "" if self.stable is None else bool(self.stable), "max_multiplier": self.max_multiplier}
        for i in range(4):
            out[f"deflection_peak_m[axle{i + 1}]"] = self.deflection_peak_m[i]
            out[f"stick_fraction[axle{i + 1}]"] = self.stick_fraction[i]
            out[f"regime[axle{i + 1}]"] = self.regime[i].value
            out[f"dq_over_q0[axle{i + 1}]"] = self.dq_over_q0[i]
            out[f"wheel_unloading[axle{i + 1}]"] = bool(self.unloading[i])
        for j, where in enumerate(("centre", "bogie1", "bogie2")):
            out[f"acc_rms_m_s2[{where}]"] = self.acc_rms_m_s2[j]
            out[f"acc_peak_m_s2[{where}]"] = self.acc_peak_m_s2[j]
        out["model_valid"] = self.model_valid
        out["note"] = self.note
        return out


def wagon_point(solution: PeriodicSolution, speed_kmh: float, *, dip_m: float = math.nan,
                wagon: Y25Wagon | None = None) -> WagonPoint:
    """The outputs of a ``y25-wagon`` steady state (module docstring).

    Parameters
    ----------
    solution : PeriodicSolution
        With ``response`` filled (any N-DOF periodic solver).
    speed_kmh : float
    dip_m : float
        Recorded with the point (m).
    wagon : Y25Wagon, optional
        The parameters the structure was built from (its ``a``); default the preset's.
    """
    wg = Y25Wagon() if wagon is None else wagon
    resp = getattr(solution, "response", None)
    if resp is None or tuple(d.name for d in resp.dofs) != DOFS or len(resp.contacts) != 4:
        raise ValidationError("solution", type(solution).__name__,
                              "must be a periodic solution of y25-wagon (response with its 6 DOFs and 4 contacts)")
    omega = solution.omega_base  # the harmonics are of the orbit's base frequency
    zc, th = resp.dof("carbody").acc_harmonics, resp.dof("carbody_pitch").acc_harmonics
    rms, peak = [], []
    for xi in (0.0, wg.a, -wg.a):
        r, p = _rms_peak(np.asarray(zc) + xi * np.asarray(th), omega)
        rms.append(r)
        peak.append(p)
    sf = tuple(float(c.stick_fraction) for c in resp.contacts)
    dq = tuple(float(w.dq_over_q0) for w in resp.wheels)
    fl = solution.floquet
    stable = None if fl is None else bool(fl.stable)
    mm = math.nan if fl is None or len(fl.multipliers) == 0 else float(np.max(np.abs(fl.multipliers)))
    return WagonPoint(float(speed_kmh), float(dip_m), solution.status.name, stable, mm,
                      tuple(float(c.peak_g) for c in resp.contacts), sf, tuple(Regime.of(s) for s in sf), dq,
                      tuple(bool(v >= 1.0) for v in dq), tuple(rms), tuple(peak))


# ----------------------------------------------------------------------------------
# geometric filtering
# ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class BodyMode:
    """A carbody mode: ``kind`` "bounce" or "pitch", ``dampers`` "stuck" or "slipping",
    ``frequency_hz``."""

    kind: str
    dampers: str
    frequency_hz: float


def body_modes(wagon: Y25Wagon | None = None) -> tuple:
    """The carbody bounce and pitch modes with every damper stuck and every damper
    slipping (undamped, the slipping dampers' friction constant): of the generalised
    eigenproblem of ``(T^T K T, T^T M T)`` (``T`` the null space of the stuck contacts'
    ``w^T``), the mode whose kinetic energy is most in ``z_c`` (bounce) and in
    ``theta_c`` (pitch)."""
    wg = Y25Wagon() if wagon is None else wagon
    st = wg.structure(20.0)
    M, K = np.asarray(st.M), np.asarray(st.stiffness)
    out = []
    for label, stuck in (("stuck", True), ("slipping", False)):
        T = np.eye(6)
        if stuck:
            _, sv, Vt = np.linalg.svd(np.asarray(st.W).T)
            T = Vt[int(np.sum(sv > 1e-12 * sv[0])):].T
        Mr, Kr = T.T @ M @ T, T.T @ K @ T
        lam, V = _eigh(Kr, Mr)
        X = T @ V
        energy = (X * (M @ X))  # per DOF share of each mode's kinetic energy
        for kind, dof in (("bounce", 0), ("pitch", 1)):
            share = energy[dof] / np.sum(energy, axis=0)
            j = int(np.argmax(share))
            out.append(BodyMode(kind, label, float(math.sqrt(max(lam[j], 0.0)) / (2 * math.pi))))
    return tuple(out)


def _eigh(K, M):
    L = np.linalg.cholesky(M)
    Li = np.linalg.inv(L)
    lam, U = np.linalg.eigh(Li @ K @ Li.T)
    return lam, Li.T @ U


def filter_gain(wavelength_m, kind: str, wagon: Y25Wagon | None = None) -> np.ndarray:
    """``|cos(pi 2b/lambda) cos(pi 2a/lambda)|`` (bounce) or
    ``|cos(pi 2b/lambda) sin(pi 2a/lambda)|`` (pitch): the carbody's input of a track
    harmonic of wavelength ``lambda`` (m) relative to four axles in phase (module docstring)."""
    wg = Y25Wagon() if wagon is None else wagon
    lam = np.asarray(wavelength_m, float)
    cb = np.abs(np.cos(math.pi * 2 * wg.b / lam))
    if kind == "bounce":
        return cb * np.abs(np.cos(math.pi * 2 * wg.a / lam))
    if kind == "pitch":
        return cb * np.abs(np.sin(math.pi * 2 * wg.a / lam))
    raise ValidationError("kind", kind, "must be 'bounce' or 'pitch'")


@dataclass(frozen=True)
class FilterSpeed:
    """A speed (km/h) at which ``base`` ("2a" or "2b") cancels the input of ``mode``:
    ``2a / lambda`` or ``2b / lambda = order`` with ``lambda = V / f_m``."""

    speed_kmh: float
    mode: BodyMode
    base: str
    order: float


def filter_speeds(speed_from_kmh: float = 20.0, speed_to_kmh: float = 120.0, wagon: Y25Wagon | None = None,
                  modes=None, max_order: float = 3.0) -> tuple:
    """The filter speeds of the carbody's body modes in the range (module docstring),
    sorted by speed, of order (``2a / lambda`` or ``2b / lambda``) up to ``max_order``."""
    wg = Y25Wagon() if wagon is None else wagon
    modes = body_modes(wg) if modes is None else modes
    out = []
    for m in modes:
        for base, length in (("2a", 2 * wg.a), ("2b", 2 * wg.b)):
            half = m.kind == "bounce" or base == "2b"
            for j in range(0, 200):
                order = j + 0.5 if half else float(j + 1)
                v = 3.6 * length * m.frequency_hz / order
                if v < speed_from_kmh or order > max_order:
                    break
                if v <= speed_to_kmh:
                    out.append(FilterSpeed(v, m, base, order))
    return tuple(sorted(out, key=lambda f: f.speed_kmh))


# ----------------------------------------------------------------------------------
# sweeps
# ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class SweepOptions:
    """Options of :func:`speed_sweep` and :func:`regime_map`.

    Parameters
    ----------
    profile_harmonics : int
        Track harmonics kept of the profile (the truncation; its bound
        :meth:`Profile.error_bound_m` is recorded by the caller).
    n_harmonics : int
        Harmonics reported per signal (the outputs' rms and peak use them).
    max_run_in_periods : int
        The shooting's budget of run-in periods per point (bounds each point's time).
    """

    profile_harmonics: int = 12
    n_harmonics: int = 25
    max_run_in_periods: int = 64

    def __post_init__(self):
        for name in ("profile_harmonics", "n_harmonics", "max_run_in_periods"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValidationError(name, v, "must be a positive integer")


def solve_point(profile: Profile, speed_kmh: float, options: SweepOptions | None = None, *, start=None,
                wagon: Y25Wagon | None = None) -> PeriodicSolution:
    """The exact steady state of ``y25-wagon`` at ``speed_kmh`` on ``profile`` (shooting,
    Floquet from the exact monodromy); ``start``: a previous solution whose state at
    ``t = 0`` starts the run-in."""
    from .timedomain.mdof.shooting import StructureSteadyOptions, steady_state_structure

    opts = SweepOptions() if options is None else options
    wg = Y25Wagon() if wagon is None else wagon
    V = kmh_to_m_s(speed_kmh)
    x0 = v0 = None
    if start is not None and getattr(start, "detail", None) is not None and hasattr(start.detail, "evaluate"):
        e = start.detail.evaluate(0.0)
        x0, v0 = e["x"][:, 0], e["xdot"][:, 0]
    return steady_state_structure(wg.structure(V), profile.track(V, n_harmonics=opts.profile_harmonics),
                                  StructureSteadyOptions(n_harmonics=opts.n_harmonics,
                                                         max_run_in_periods=opts.max_run_in_periods), x0=x0, v0=v0)


def _failed_point(speed_kmh, dip_m, message) -> WagonPoint:
    nan4 = (math.nan,) * 4
    return WagonPoint(float(speed_kmh), float(dip_m), f"FAILED: {message}", None, math.nan, nan4, nan4,
                      (Regime.SLIP,) * 4, nan4, (False,) * 4, (math.nan,) * 3, (math.nan,) * 3)


def speed_sweep(profile: Profile, speeds_kmh, options: SweepOptions | None = None, *,
                wagon: Y25Wagon | None = None, progress=None) -> tuple:
    """``(points, solutions)``: the wagon's steady states at each speed (km/h), each
    started from the previous point's state (module docstring)."""
    speeds = [float(v) for v in np.atleast_1d(speeds_kmh)]
    if not speeds or any(not math.isfinite(v) or v <= 0 for v in speeds):
        raise ValidationError("speeds_kmh", speeds_kmh, "must be positive finite speeds (km/h)")
    dip = profile.peak_to_peak_m
    pts, sols, prev = [], [], None
    for i, v in enumerate(speeds):
        try:
            sol = solve_point(profile, v, options, start=prev, wagon=wagon)
            pts.append(wagon_point(sol, v, dip_m=dip, wagon=wagon))
            sols.append(sol)
            prev = sol if sol.success else None
        except SolverError as exc:
            pts.append(_failed_point(v, dip, str(exc)))
            sols.append(None)
            prev = None
        if progress is not None:
            progress(i + 1, len(speeds))
    return tuple(pts), tuple(sols)


def _map_job(job):
    rail, dip, length, speed, options = job
    prof = RailJoints(rail, dip, length)
    try:
        sol = solve_point(prof, speed, options)
        return wagon_point(sol, speed, dip_m=dip)
    except SolverError as exc:
        return _failed_point(speed, dip, str(exc))


def regime_map(speeds_kmh, dips_m, *, rail_length_m: float = 25.0, dip_length_m: float = 2.0,
               options: SweepOptions | None = None, executor=None, workers: int | None = 2,
               progress=None) -> list:
    """The points of a speed x dip grid of rail-joint profiles (``len(dips)`` rows of
    ``len(speeds)`` points), solved independently through
    :func:`hbfric.parallel.parallel_map`."""
    from .parallel import parallel_map

    opts = SweepOptions() if options is None else options
    jobs = [(rail_length_m, float(d), dip_length_m, float(v), opts) for d in dips_m for v in speeds_kmh]
    res = parallel_map(_map_job, jobs, executor=executor, workers=workers, progress=progress)
    nv = len(list(speeds_kmh))
    return [res[i * nv:(i + 1) * nv] for i in range(len(list(dips_m)))]

"""Track profiles described in space, with a period, and the time signals they give.

A profile is the rail's vertical height ``z(s)`` (m, up positive) as a function of the
position ``s`` (m) along the track, periodic with period ``L`` (m). Its Fourier series in
multiples of ``2 pi / L``::

    z(s) = z_0 + sum_{k >= 1} [A_k cos(2 pi k s / L) + B_k sin(2 pi k s / L)].

A wheel running at speed ``V`` (m/s) that passes ``s = 0`` at time ``delay_s`` sees
``z(V (t - delay_s))``; the time signal of the first ``n`` harmonics is the
:class:`~hbfric.model.Track`::

    eta(t) = sum_{k=1}^{n} a_k sin(w_k t + phi_k),    w_k = 2 pi k V / L,
    a_k = hypot(A_k, B_k),   phi_k = atan2(A_k, B_k) - w_k delay_s,

with the primary frequency ``V / L`` (Hz). The mean level ``z_0`` is left out of the
track: a constant height moves every body with the wheels and deflects nothing.
:meth:`Profile.track` truncates the series at the smallest ``n`` whose rigorous bound
on ``sup_s |z(s) - z_n(s)|`` (``z_n`` the series to order ``n``, mean included) is
within a tolerance; :meth:`Profile.error_bound_m` is that bound (each profile states its
derivation), computed as the exact sum of the amplitudes ``a_k`` from ``n + 1`` to
``K = max(8 n, K_min)`` plus a closed-form bound of the rest, so that it overstates the
true sum ``sum_{k > n} a_k`` only by the small remainder beyond ``8 n``.

Profiles:

- :class:`Sinusoid`: ``a sin(2 pi s / lambda)``, one harmonic, exact.
- :class:`RailJoints`: a dip of depth ``d`` and length ``l`` centred on every joint of
  rails of length ``L``, of :class:`DipShape` ``COSINE`` (raised cosine, smooth slope)
  or ``VEE`` (two straight ramps), with closed-form coefficients (derived in
  ``derivations/rail_joints.py``).
- :class:`CsvProfile`: the piecewise-linear interpolant of (position, height) points
  over one period, coefficients by exact integration of the interpolant.

The truncation bound is on the height. The derivatives of a truncated series converge
more slowly: where ``z''`` jumps (COSINE: at the dip ends) a truncated ``eta''`` converges
only in the mean (with Gibbs overshoot), and where the slope jumps (VEE, CSV knots) the
exact ``eta''`` holds an impulse; :meth:`Profile.peak_acceleration_m_s2` is the exact
peak ``V^2 max |z''|`` (``inf`` with kinks), the acceleration a wheel that follows the
rail rigidly must have.

Speeds: :func:`kmh_to_m_s`, :func:`m_s_to_kmh`.
"""

from __future__ import annotations

import csv
import enum
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import ValidationError
from .model import Harmonic, Track, finite_real

__all__ = ["DipShape", "Profile", "Sinusoid", "RailJoints", "CsvProfile", "FourierSeries",
           "kmh_to_m_s", "m_s_to_kmh", "DEFAULT_RELATIVE_TOLERANCE", "MAX_HARMONICS"]

#: Default truncation tolerance of :meth:`Profile.track`, relative to the profile's
#: peak-to-peak height: ``tol_m = 1e-2 (max z - min z)``.
DEFAULT_RELATIVE_TOLERANCE = 1e-2
#: Most harmonics a truncation may keep (a tolerance that needs more is refused).
MAX_HARMONICS = 20000
#: The exact partial sum of the error bound runs to ``_TAIL_FACTOR * n`` harmonics.
_TAIL_FACTOR = 8
#: Products (harmonics x points) evaluated at once (bounded memory).
_BLOCK = 1 << 20


def kmh_to_m_s(speed_kmh: float) -> float:
    """A speed in km/h as m/s (``V = v / 3.6``)."""
    return finite_real("speed_kmh", speed_kmh) / 3.6


def m_s_to_kmh(speed_m_s: float) -> float:
    """A speed in m/s as km/h (``v = 3.6 V``)."""
    return 3.6 * finite_real("speed_m_s", speed_m_s)


def _positive(name: str, value) -> float:
    x = finite_real(name, value)
    if x <= 0.0:
        raise ValidationError(name, value, "must be > 0")
    return x


def _nonnegative(name: str, value) -> float:
    x = finite_real(name, value)
    if x < 0.0:
        raise ValidationError(name, value, "must be >= 0")
    return x


def _count(name: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValidationError(name, value, "must be an integer")
    n = int(value)
    if not 0 <= n <= MAX_HARMONICS:
        raise ValidationError(name, n, f"must lie in 0..{MAX_HARMONICS}")
    return n


def _positions(s) -> np.ndarray:
    try:
        return np.asarray(s, dtype=float)
    except (TypeError, ValueError):
        raise ValidationError("s", s, "must be a position (m) or an array of positions") from None


@dataclass(frozen=True, eq=False)  # holds arrays: compared by identity
class FourierSeries:
    """A truncated Fourier series of a profile (see the module docstring).

    Attributes
    ----------
    period_m : float
        ``L`` (m).
    mean_m : float
        ``z_0`` (m).
    cos_m, sin_m : ndarray (n,)
        ``A_k``, ``B_k`` (m) for ``k = 1..n``.
    error_bound_m : float
        A rigorous bound on ``sup_s |z(s) - z_n(s)|`` (m), ``z_n`` this series.
    """

    period_m: float
    mean_m: float
    cos_m: np.ndarray
    sin_m: np.ndarray
    error_bound_m: float

    @property
    def n_harmonics(self) -> int:
        return int(self.cos_m.size)

    @property
    def amplitudes_m(self) -> np.ndarray:
        """``a_k = hypot(A_k, B_k)`` (m)."""
        return np.hypot(self.cos_m, self.sin_m)

    @property
    def phases_rad(self) -> np.ndarray:
        """``phi_k = atan2(A_k, B_k)`` (rad): ``A cos x + B sin x = a sin(x + phi)``."""
        return np.arctan2(self.cos_m, self.sin_m)

    def height(self, s) -> np.ndarray:
        """``z_n(s)`` (m), the truncated series with its mean, at positions ``s`` (m)."""
        s = _positions(s)
        flat = (s / self.period_m).reshape(-1)
        out = np.full(flat.shape, self.mean_m)
        n = self.n_harmonics
        if n:
            k = np.arange(1, n + 1)
            step = max(1, _BLOCK // n)  # positions per block: bounded memory
            for i in range(0, flat.size, step):
                # the phase k s / L reduced modulo one period before the trigonometry
                x = 2.0 * math.pi * np.mod(np.multiply.outer(flat[i:i + step], k), 1.0)
                out[i:i + step] += np.cos(x) @ self.cos_m + np.sin(x) @ self.sin_m
        return out.reshape(s.shape)

    def track(self, speed_m_s: float, delay_s: float = 0.0) -> Track:
        """The time signal ``z_n(V (t - delay_s)) - z_0`` as a :class:`Track`:
        ``sum_k a_k sin(w_k t + phi_k - w_k delay_s)``, ``w_k = 2 pi k V / L``.

        The components are in the order ``k = 1..n``; a harmonic of amplitude exactly 0
        is left out by :class:`Track` (its primary is then the first nonzero one; the
        period of the signal is still ``L / V``).
        """
        V = _positive("speed_m_s", speed_m_s)
        tau = finite_real("delay_s", delay_s)
        L = self.period_m
        shift = V * tau / L  # periods travelled during the delay
        comps = []
        for k, (a, phi) in enumerate(zip(self.amplitudes_m, self.phases_rad), start=1):
            lag = 2.0 * math.pi * math.fmod(k * shift, 1.0) if tau else 0.0
            comps.append(Harmonic(float(a), k * V / L, float(phi) - lag))
        return Track(tuple(comps))


class Profile:
    """A periodic track profile (base of :class:`Sinusoid`, :class:`RailJoints`,
    :class:`CsvProfile`).

    A subclass gives ``period_m``, ``mean_m``, ``peak_to_peak_m``, ``height(s)`` (the
    profile itself), ``_coefficients(n)`` (the exact ``A_k, B_k``, ``k = 1..n``) and
    ``_tail_bounds(K)`` (a closed-form bound ``T(K)`` of ``sum_{k > K} a_k`` for an
    array of ``K``, ``inf`` where it does not hold: ``K < _tail_from``).
    """

    _tail_from = 1

    # -- to be provided -------------------------------------------------------------
    period_m: float

    @property
    def mean_m(self) -> float:  # pragma: no cover - abstract
        raise NotImplementedError

    @property
    def peak_to_peak_m(self) -> float:  # pragma: no cover - abstract
        raise NotImplementedError

    def height(self, s) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def _coefficients(self, n: int) -> tuple:  # pragma: no cover - abstract
        raise NotImplementedError

    def _tail_bounds(self, K: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def _tail_bound(self, K: int) -> float:
        return float(self._tail_bounds(np.array([K]))[0])

    # -- common -----------------------------------------------------------------------
    def coefficients(self, n_harmonics: int) -> tuple:
        """``(A, B)``: the exact ``A_k``, ``B_k`` (m), ``k = 1..n_harmonics``."""
        n = _count("n_harmonics", n_harmonics)
        A, B = self._coefficients(n)
        return np.asarray(A, dtype=float), np.asarray(B, dtype=float)

    def _bounds(self, n_max: int) -> np.ndarray:
        """The error bound for every ``n = 0..n_max`` (one vectorised pass)."""
        ns = np.arange(n_max + 1)
        K = np.maximum(_TAIL_FACTOR * ns, self._tail_from)
        A, B = self._coefficients(int(K[-1]))
        cum = np.concatenate(([0.0], np.cumsum(np.hypot(A, B))))
        return cum[K] - cum[ns] + self._tail_bounds(K)

    def error_bound_m(self, n_harmonics: int) -> float:
        """A rigorous bound (m) on ``sup_s |z(s) - z_n(s)|`` for ``n = n_harmonics``::

            sup |z - z_n| <= sum_{k > n} a_k <= sum_{k=n+1}^{K} a_k + T(K),
            K = max(8 n, K_min),

        ``T`` the profile's closed-form bound of ``sum_{k > K} a_k``.
        """
        n = _count("n_harmonics", n_harmonics)
        return float(self._bounds(n)[-1])

    def default_tolerance_m(self) -> float:
        """``DEFAULT_RELATIVE_TOLERANCE`` times the peak-to-peak height (m)."""
        return DEFAULT_RELATIVE_TOLERANCE * self.peak_to_peak_m

    def harmonics_for(self, tol_m: float) -> int:
        """The smallest ``n`` whose :meth:`error_bound_m` is ``<= tol_m`` (m)."""
        tol = _positive("tol_m", tol_m)
        n_hi = self._harmonics_upper(tol)
        if n_hi > MAX_HARMONICS:
            raise ValidationError("tol_m", tol, f"needs more than MAX_HARMONICS = {MAX_HARMONICS} "
                                  "harmonics; give a larger tolerance")
        ok = np.nonzero(self._bounds(n_hi) <= tol)[0]
        return int(ok[0]) if ok.size else n_hi

    def _harmonics_upper(self, tol: float) -> int:
        """An ``n`` with ``T(n) <= tol`` (so its error bound is within ``tol``)."""
        n = max(self._tail_from, 1)
        while self._tail_bound(n) > tol and n <= MAX_HARMONICS:
            n *= 2
        if n > MAX_HARMONICS:
            return n
        lo, hi = n // 2, n  # T(hi) <= tol; bisect down (T is non-increasing)
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if mid >= self._tail_from and self._tail_bound(mid) <= tol:
                hi = mid
            else:
                lo = mid
        return hi

    def series(self, *, tol_m: float | None = None, n_harmonics: int | None = None) -> FourierSeries:
        """The Fourier series truncated at ``n_harmonics``, or else at the smallest
        order whose error bound is within ``tol_m`` (m; default
        :meth:`default_tolerance_m`). Not both."""
        if n_harmonics is not None and tol_m is not None:
            raise ValidationError("n_harmonics", n_harmonics, "must not be given together with tol_m")
        if n_harmonics is None:
            if tol_m is None:
                tol_m = self.default_tolerance_m()
                if tol_m == 0.0:  # a flat profile
                    n_harmonics = 0
            if n_harmonics is None:
                n_harmonics = self.harmonics_for(tol_m)
        n = _count("n_harmonics", n_harmonics)
        A, B = self.coefficients(n)
        for arr in (A, B):
            arr.setflags(write=False)
        return FourierSeries(self.period_m, self.mean_m, A, B, self.error_bound_m(n))

    def track(self, speed_m_s: float, delay_s: float = 0.0, *, tol_m: float | None = None,
              n_harmonics: int | None = None) -> Track:
        """The time signal at speed ``speed_m_s`` (m/s) of a wheel that passes ``s = 0``
        at ``delay_s`` (s), truncated as in :meth:`series` (see the module docstring)."""
        return self.series(tol_m=tol_m, n_harmonics=n_harmonics).track(speed_m_s, delay_s)

    def fundamental_hz(self, speed_m_s: float) -> float:
        """The primary frequency ``V / L`` (Hz)."""
        return _positive("speed_m_s", speed_m_s) / self.period_m

    def peak_acceleration_m_s2(self, speed_m_s: float) -> float:
        """``max_t |eta''(t)| = V^2 max_s |z''(s)|`` (m/s^2) of the profile itself (not of
        a truncation): the acceleration a wheel that follows it rigidly must have;
        ``inf`` where the slope jumps (a kink asks for an impulse)."""
        V = _positive("speed_m_s", speed_m_s)
        return V * V * self._max_curvature()

    def _max_curvature(self) -> float:
        return math.inf


# ---------------------------------------------------------------------------- sinusoid
@dataclass(frozen=True)
class Sinusoid(Profile):
    """``z(s) = amplitude_m sin(2 pi s / wavelength_m)``: one harmonic, period the
    wavelength; its track at ``V`` is ``Track.harmonic(amplitude_m, V / wavelength_m)``."""

    amplitude_m: float
    wavelength_m: float

    def __post_init__(self):
        object.__setattr__(self, "amplitude_m", _nonnegative("amplitude_m", self.amplitude_m))
        object.__setattr__(self, "wavelength_m", _positive("wavelength_m", self.wavelength_m))

    @property
    def period_m(self) -> float:
        return self.wavelength_m

    @property
    def mean_m(self) -> float:
        return 0.0

    @property
    def peak_to_peak_m(self) -> float:
        return 2.0 * self.amplitude_m

    def height(self, s) -> np.ndarray:
        s = _positions(s)
        return self.amplitude_m * np.sin(2.0 * math.pi * np.mod(s / self.wavelength_m, 1.0))

    def _coefficients(self, n: int) -> tuple:
        A, B = np.zeros(n), np.zeros(n)
        if n:
            B[0] = self.amplitude_m
        return A, B

    def _tail_bounds(self, K: np.ndarray) -> np.ndarray:
        return np.where(np.asarray(K) >= 1, 0.0, self.amplitude_m)

    def harmonics_for(self, tol_m: float) -> int:
        _positive("tol_m", tol_m)
        return 1 if self.amplitude_m > tol_m else 0

    def _max_curvature(self) -> float:
        return self.amplitude_m * (2.0 * math.pi / self.wavelength_m) ** 2


# ------------------------------------------------------------------------- rail joints
class DipShape(enum.Enum):
    """The shape of a joint dip of depth ``d`` and length ``l`` centred on ``s = 0``,
    height for ``|s| <= l / 2`` (zero elsewhere)::

        COSINE:  z(s) = -(d / 2) (1 + cos(2 pi s / l))     (a raised cosine; slope continuous)
        VEE:     z(s) = -d (1 - 2 |s| / l)                  (two straight ramps; slope jumps)
    """

    COSINE = "cosine"
    VEE = "vee"


def _sinc(x):
    """``sin(pi x) / (pi x)`` (numpy's normalised sinc)."""
    return np.sinc(x)


@dataclass(frozen=True)
class RailJoints(Profile):
    """Jointed track: rails of length ``rail_length_m`` (``L``) with a dip of depth
    ``depth_m`` (``d``, >= 0; the rail is lower by ``d`` at the joint) and length
    ``dip_length_m`` (``l``, ``0 < l <= L``) centred on every joint ``s = j L``, of
    :class:`DipShape` ``shape``.

    Exact Fourier series (derived in ``derivations/rail_joints.py``), with
    ``r = k l / L`` and ``sinc(x) = sin(pi x) / (pi x)``; both dips are even, so
    ``B_k = 0``::

        COSINE:  z_0 = -d l / (2 L),   A_k = -(d l / L) sinc(r) / (1 - r^2)
                                             (= -(d l / L) sinc(1 - r) / (r (1 + r)), regular at r = 1)
        VEE:     z_0 = -d l / (2 L),   A_k = -(d l / L) sinc(r / 2)^2

    Decay and tail bounds (``R = K l / L``)::

        COSINE:  |A_k| <= (d l / (pi L)) / (r (r^2 - 1))  for r > 1  (A_k ~ k^-3)
                 sum_{k > K} |A_k| <= (l/L)^-1 int_R^inf (d l / (pi L)) dr / (r (r^2 - 1))
                                   = -(d / (2 pi)) ln(1 - 1 / R^2)          (R > 1)
        VEE:     |A_k| <= 4 d / (pi^2 (l/L) k^2)                            (A_k ~ k^-2)
                 sum_{k > K} |A_k| <= 4 d L / (pi^2 l K)
    """

    rail_length_m: float
    depth_m: float
    dip_length_m: float
    shape: DipShape = DipShape.COSINE

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "rail_length_m", _positive("rail_length_m", self.rail_length_m))
        set_(self, "depth_m", _nonnegative("depth_m", self.depth_m))
        set_(self, "dip_length_m", _positive("dip_length_m", self.dip_length_m))
        if self.dip_length_m > self.rail_length_m:
            raise ValidationError("dip_length_m", self.dip_length_m,
                                  f"must be <= rail_length_m = {self.rail_length_m!r}")
        shape = self.shape
        if isinstance(shape, str):
            try:
                shape = DipShape(shape.strip().lower())
            except ValueError:
                shape = None
        if not isinstance(shape, DipShape):
            raise ValidationError("shape", self.shape,
                                  f"must be one of {', '.join(s.value for s in DipShape)}")
        set_(self, "shape", shape)

    @property
    def period_m(self) -> float:
        return self.rail_length_m

    @property
    def _ratio(self) -> float:
        """``l / L``."""
        return self.dip_length_m / self.rail_length_m

    @property
    def _tail_from(self) -> int:
        # the COSINE tail bound needs R = K l / L > 1
        if self.shape is DipShape.COSINE:
            return math.floor(1.0 / self._ratio) + 1
        return 1

    @property
    def mean_m(self) -> float:
        return -0.5 * self.depth_m * self._ratio

    @property
    def peak_to_peak_m(self) -> float:
        return self.depth_m

    def height(self, s) -> np.ndarray:
        """The dip profile itself (m) at positions ``s`` (m)."""
        s = _positions(s)
        L, l, d = self.rail_length_m, self.dip_length_m, self.depth_m
        x = L * (np.mod(s / L + 0.5, 1.0) - 0.5)  # position relative to the nearest joint
        inside = np.abs(x) <= 0.5 * l
        if self.shape is DipShape.COSINE:
            dip = -0.5 * d * (1.0 + np.cos(2.0 * math.pi * x / l))
        else:
            dip = -d * (1.0 - 2.0 * np.abs(x) / l)
        return np.where(inside, dip, 0.0)

    def _coefficients(self, n: int) -> tuple:
        eps, d = self._ratio, self.depth_m
        r = np.arange(1, n + 1) * eps
        if self.shape is DipShape.COSINE:
            with np.errstate(divide="ignore", invalid="ignore"):
                near = np.abs(r - 1.0) < 0.5
                f = np.where(near, _sinc(1.0 - r) / (r * (1.0 + r)), _sinc(r) / (1.0 - r * r))
        else:
            f = _sinc(0.5 * r) ** 2
        return -d * eps * f, np.zeros(n)

    def _max_curvature(self) -> float:
        # COSINE: |z''| = (d / 2) (2 pi / l)^2 |cos(2 pi s / l)|; VEE: kinks
        if self.depth_m == 0.0:
            return 0.0
        if self.shape is DipShape.COSINE:
            return 0.5 * self.depth_m * (2.0 * math.pi / self.dip_length_m) ** 2
        return math.inf

    def _tail_bounds(self, K: np.ndarray) -> np.ndarray:
        eps, d = self._ratio, self.depth_m
        K = np.asarray(K, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            if self.shape is DipShape.COSINE:
                R = K * eps
                out = -d / (2.0 * math.pi) * np.log1p(-1.0 / (R * R))
                return np.where(R > 1.0, out, math.inf)
            return np.where(K >= 1, 4.0 * d / (math.pi**2 * eps * K), math.inf)


# ------------------------------------------------------------------------------ CSV
@dataclass(frozen=True)
class CsvProfile(Profile):
    """The piecewise-linear interpolant of points ``(s_j, z_j)`` over one period.

    Parameters
    ----------
    positions_m : sequence of float
        ``s_0 < s_1 < ... < s_n`` (m), at least two points.
    heights_m : sequence of float
        ``z_j`` (m).
    period_m : float, optional
        ``L`` (m). Without it the last point closes the period: ``L = s_n - s_0``, and
        ``z_n`` must equal ``z_0``. With it, ``L > s_n - s_0`` and the interpolant
        closes with a straight line from ``(s_n, z_n)`` to ``(s_0 + L, z_0)``.

    The series is exact for the interpolant. With the closed knot list
    ``(s_j, z_j)``, ``j = 0..n`` (``s_n = s_0 + L``, ``z_n = z_0``), slopes
    ``m_j = (z_{j+1} - z_j) / (s_{j+1} - s_j)`` and slope jumps
    ``D_j = m_j - m_{j-1}`` (``m_{-1} = m_{n-1}``), the interpolant's second derivative
    is ``sum_j D_j delta(s - s_j)``, so its complex coefficients are, with
    ``q_k = 2 pi k / L``::

        c_k = (1/L) int_0^L z e^{-i q_k s} ds = -(1 / (L q_k^2)) sum_j D_j e^{-i q_k s_j}
        A_k = 2 Re c_k,  B_k = -2 Im c_k,   z_0 = (1/L) sum_j (z_j + z_{j+1}) (s_{j+1} - s_j) / 2

    and with ``S = sum_j |D_j|``: ``a_k <= S L / (2 pi^2 k^2)``,
    ``sum_{k > K} a_k <= S L / (2 pi^2 K)``.
    """

    positions_m: tuple
    heights_m: tuple
    period_m: float | None = None

    def __post_init__(self):
        set_ = object.__setattr__
        try:
            s = np.asarray(self.positions_m, dtype=float).reshape(-1)
            z = np.asarray(self.heights_m, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise ValidationError("positions_m", self.positions_m, "must be sequences of real numbers") from None
        if s.size != z.size:
            raise ValidationError("heights_m", f"{z.size} values", f"must have one per position ({s.size})")
        if s.size < 2:
            raise ValidationError("positions_m", list(s), "must hold at least two points")
        if not (np.all(np.isfinite(s)) and np.all(np.isfinite(z))):
            raise ValidationError("positions_m", "(points)", "positions and heights must be finite")
        steps = np.diff(s)
        if np.any(steps <= 0.0):
            j = int(np.nonzero(steps <= 0.0)[0][0])
            raise ValidationError("positions_m", float(s[j + 1]),
                                  f"must increase strictly (point {j + 1} after {float(s[j])!r})")
        span = float(s[-1] - s[0])
        if self.period_m is None:
            scale = max(float(np.max(np.abs(z))), 1e-300)
            if abs(z[-1] - z[0]) > 1e-9 * scale:
                raise ValidationError("heights_m", float(z[-1]), f"the last height must equal the first "
                                      f"({float(z[0])!r}) to close one period, or give period_m")
            period = span
            z = z.copy()
            z[-1] = z[0]
        else:
            period = _positive("period_m", self.period_m)
            if period <= span:
                raise ValidationError("period_m", period, f"must exceed the span of the positions ({span!r} m)")
        set_(self, "positions_m", tuple(float(v) for v in s))
        set_(self, "heights_m", tuple(float(v) for v in z))
        set_(self, "period_m", float(period))

    @classmethod
    def read(cls, path, period_m: float | None = None) -> "CsvProfile":
        """Read ``position,height`` rows (m) from a CSV file; a first row that is not two
        numbers is taken as a header, lines starting with ``#`` are skipped."""
        p = Path(path)
        try:
            text = p.read_text(encoding="utf-8")
        except OSError as exc:
            raise ValidationError("profile", str(path), f"cannot be read ({exc.strerror or exc})") from None
        s, z = [], []
        rows = [r for r in csv.reader(text.splitlines()) if r and not r[0].lstrip().startswith("#")]
        for i, row in enumerate(rows):
            cells = [c.strip() for c in row if c.strip()]
            try:
                if len(cells) != 2:
                    raise ValueError
                a, b = float(cells[0]), float(cells[1])
            except ValueError:
                if i == 0 and not s:
                    continue  # header
                raise ValidationError(f"profile {p.name} row {i + 1}", ",".join(row),
                                      "must be two numbers: position (m), height (m)") from None
            s.append(a)
            z.append(b)
        return cls(tuple(s), tuple(z), period_m)

    # -- the closed knot list ------------------------------------------------------------
    def _knots(self) -> tuple:
        s = np.array(self.positions_m)
        z = np.array(self.heights_m)
        if s[-1] - s[0] < self.period_m:  # an explicit period: close with a straight line
            s = np.append(s, s[0] + self.period_m)
            z = np.append(z, z[0])
        return s, z

    def _slope_jumps(self) -> tuple:
        s, z = self._knots()
        m = np.diff(z) / np.diff(s)
        D = m - np.roll(m, 1)  # D_j = m_j - m_{j-1} at knots s_0..s_{n-1}
        return s[:-1], D

    @property
    def mean_m(self) -> float:
        s, z = self._knots()
        return float(np.sum(0.5 * (z[1:] + z[:-1]) * np.diff(s)) / self.period_m)

    @property
    def peak_to_peak_m(self) -> float:
        return float(max(self.heights_m) - min(self.heights_m))

    def _max_curvature(self) -> float:
        return 0.0 if not np.any(self._slope_jumps()[1]) else math.inf

    def height(self, s) -> np.ndarray:
        """The interpolant (m) at positions ``s`` (m), periodic."""
        s = _positions(s)
        ks, kz = self._knots()
        u = ks[0] + self.period_m * np.mod((s - ks[0]) / self.period_m, 1.0)
        return np.interp(u, ks, kz)

    def _coefficients(self, n: int) -> tuple:
        sj, D = self._slope_jumps()
        L = self.period_m
        u = sj / L
        c = np.empty(n, complex)
        step = max(1, _BLOCK // u.size)  # harmonics per block: bounded memory
        for k0 in range(1, n + 1, step):
            k = np.arange(k0, min(n, k0 + step - 1) + 1)
            # e^{-i q_k s_j} with the phase k s_j / L reduced modulo one period first
            e = np.exp(-2j * math.pi * np.mod(np.multiply.outer(k, u), 1.0))
            c[k0 - 1:k[-1]] = -(e @ D) / (L * (2.0 * math.pi * k / L) ** 2)
        return 2.0 * c.real, -2.0 * c.imag

    def _tail_bounds(self, K: np.ndarray) -> np.ndarray:
        _, D = self._slope_jumps()
        K = np.asarray(K, dtype=float)
        with np.errstate(divide="ignore"):
            return np.where(K >= 1, float(np.sum(np.abs(D))) * self.period_m / (2.0 * math.pi**2 * K), math.inf)

"""The mechanical model: the oscillator with dry friction and the track that excites it.

This module owns the validated, immutable inputs of every computation in hbfric and the
quantities derived from them. It knows nothing about how the motion is solved.

The system (the seed paper's 1/8 freight wagon, sign convention of its reading notes)::

    M u'' + c u' + k u + F = -M eta''        u = z - eta  (suspension deflection, m)
    dQ = m eta'' - k u - c u' - F = m eta'' + M z''   (dynamic wheel-rail force, N)
    slip  (u' != 0):  F = mu_k N sign(u')
    stick (u' == 0):  F = -(k u + M eta''), valid while |k u + M eta''| <= mu_s N

Symbols, used under these names throughout the package:

========  =========================================================  ======
``M``     suspended mass                                             kg
``m``     wheel (unsprung) mass                                      kg
``k``     suspension stiffness                                       N/m
``c``     optional linear (viscous) damping, in parallel             N s/m
``mu_s``  static friction coefficient, ``mu_s >= mu_k``              --
``mu_k``  kinetic friction coefficient                               --
``N``     normal force on the friction surfaces                      N
``eta``   track irregularity (wheel displacement), sum of sines      m
========  =========================================================  ======

Derived: ``omega0 = sqrt(k/M)`` (rad/s), ``f0`` (Hz), the lock zone
``lock_zone = z_l = mu_s N / k`` (m), the kinetic offset ``kinetic_offset = mu_k N / k``
(m; each free half period removes twice this from the amplitude), the static wheel
load ``Q0 = (M + m) g`` (N), and the non-dimensional amplitude
``A = M omega^2 eta0 / (mu_s N)`` (inertial forcing over static friction; ``A <= 1``
keeps the suspension locked).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field, replace
from typing import Iterable

from .errors import ValidationError

#: Standard gravity (m/s^2), used for the static wheel load.
G_STANDARD = 9.80665


def finite_real(name: str, value) -> float:
    """``value`` as a finite float (the rule of every real input of the model and the
    solvers); a ``ValidationError`` naming ``name`` for a bool, a string, a non-number
    or a non-finite value."""
    if isinstance(value, (bool, str, bytes)):
        raise ValidationError(name, value, "must be a real number")
    try:
        x = float(value)
    except (TypeError, ValueError, OverflowError):
        raise ValidationError(name, _short(value), "must be a real number within the float range") from None
    if not math.isfinite(x):
        raise ValidationError(name, value, "must be finite")
    return x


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


def _within(name: str, x: float, lo: float, hi: float, unit: str) -> float:
    if not lo <= x <= hi:
        raise ValidationError(name, x, f"must lie in [{lo:g}, {hi:g}] {unit}".rstrip())
    return x


# -- the range in which the model is solved ---------------------------------------
# The motion depends on the dimensional inputs only through the scaled quantities
# Omega = omega / omega0, A, mu_k / mu_s and the damping ratio; the absolute scales
# (omega0, z_l) only have to stay where double precision represents the motion with
# its full relative accuracy. These bounds keep every product the solvers form
# (M omega^2 eta0, k u, omega t) far from overflow and underflow, and cover any
# mechanical oscillator (a MEMS resonator to a bridge).
#: Bounds of M, m, k, N and g (SI units).
PARAMETER_RANGE = (1e-30, 1e30)
#: Bound of the friction coefficients mu_s, mu_k (--).
MAX_FRICTION_COEFFICIENT = 10.0
#: Bounds of the natural angular frequency omega0 = sqrt(k/M) (rad/s).
OMEGA0_RANGE = (1e-3, 1e7)
#: Bounds of the lock zone z_l = mu_s N / k (m).
LOCK_ZONE_RANGE = (1e-12, 1e3)
#: Bounds of the scaled excitation frequency Omega = omega / omega0 of a periodic
#: steady state. Below 0.01 one excitation period holds more than a hundred free
#: oscillations (the event count per period grows as 1/Omega); above 100 the
#: suspension is a pure inertia and the tail of the balance is of order Omega^-2H.
OMEGA_RANGE = (1e-2, 1e2)
#: Largest non-dimensional amplitude A = M omega^2 eta0 / (mu_s N). Far below it the
#: wheel already unloads (dQ/Q0 >= 1), where the permanent-contact model no longer
#: holds; the bound only keeps the computations meaningful.
MAX_A = 1e3


def _short(value):
    text = repr(value)
    if len(text) > 40:
        return f"{text[:12]}...({len(text)} characters)"
    return value


@dataclass(frozen=True)
class Oscillator:
    """A mass on a spring in parallel with a dry-friction element, riding on a wheel.

    Parameters
    ----------
    M : float
        Suspended mass (kg), > 0.
    m : float
        Wheel mass (kg), > 0. Enters only the contact force ``dQ``.
    k : float
        Suspension stiffness (N/m), > 0.
    mu_s, mu_k : float
        Static and kinetic friction coefficients, ``0 < mu_k <= mu_s``.
    N : float
        Normal force on the friction surfaces (N), > 0.
    c : float, optional
        Linear viscous damping (N s/m) in parallel, ``0 <= c < 2 sqrt(k M)``
        (below critical: the closed-form slip solution assumes an underdamped pair).
    g : float, optional
        Gravitational acceleration (m/s^2) for the static wheel load ``Q0``.
    name : str, optional
        A label (the preset's name), carried into result files.

    Raises
    ------
    ValidationError
        If any value breaks its rule; the message names the field.
    """

    M: float
    m: float
    k: float
    mu_s: float
    mu_k: float
    N: float
    c: float = 0.0
    g: float = G_STANDARD
    name: str = "custom"

    def __post_init__(self):
        set_ = object.__setattr__
        lo, hi = PARAMETER_RANGE
        for key in ("M", "m", "k", "N", "g"):
            set_(self, key, _within(key, _positive(key, getattr(self, key)), lo, hi, ""))
        for key in ("mu_s", "mu_k"):
            x = _positive(key, getattr(self, key))
            if x > MAX_FRICTION_COEFFICIENT:
                raise ValidationError(key, x, f"must be <= {MAX_FRICTION_COEFFICIENT:g} (a friction coefficient)")
            set_(self, key, x)
        set_(self, "c", _nonnegative("c", self.c))
        if not isinstance(self.name, str):
            raise ValidationError("name", self.name, "must be a string")
        if self.mu_s < self.mu_k:
            raise ValidationError("mu_s", self.mu_s, f"must be >= mu_k = {self.mu_k!r}")
        c_crit = 2.0 * math.sqrt(self.k * self.M)
        if self.c >= c_crit:
            raise ValidationError(
                "c", self.c, f"must be below critical damping 2 sqrt(k M) = {c_crit:.6g} N s/m"
            )
        w0 = self.omega0
        if not OMEGA0_RANGE[0] <= w0 <= OMEGA0_RANGE[1]:
            raise ValidationError("k", self.k, f"gives omega0 = sqrt(k/M) = {w0:.3g} rad/s with M = {self.M:g} kg; "
                                  f"omega0 must lie in [{OMEGA0_RANGE[0]:g}, {OMEGA0_RANGE[1]:g}] rad/s")
        zl = self.lock_zone
        if not LOCK_ZONE_RANGE[0] <= zl <= LOCK_ZONE_RANGE[1]:
            raise ValidationError("N", self.N, f"gives the lock zone z_l = mu_s N / k = {zl:.3g} m; "
                                  f"z_l must lie in [{LOCK_ZONE_RANGE[0]:g}, {LOCK_ZONE_RANGE[1]:g}] m")

    def check_excitation(self, freq_hz, *, amp_m=None, A=None, freq_name="freq_hz", amp_name="amp_m",
                         A_name="A") -> None:
        """Raise :class:`ValidationError` unless a periodic steady state at ``freq_hz``
        (Hz) with track amplitude ``amp_m`` (m) or ratio ``A`` lies in the solved range:
        ``Omega = omega / omega0`` in :data:`OMEGA_RANGE` and ``A <= MAX_A``.

        The ``*_name`` arguments are the names the caller's user typed (a CLI flag or a
        study-file key), used in the message.
        """
        f = _positive(freq_name, freq_hz)
        Om = 2.0 * math.pi * f / self.omega0
        lo, hi = OMEGA_RANGE
        if not lo <= Om <= hi:
            raise ValidationError(freq_name, f, f"gives Omega = omega/omega0 = {Om:.3g} (f0 = {self.f0:.4g} Hz); "
                                  f"a periodic steady state is solved for Omega in [{lo:g}, {hi:g}], "
                                  f"i.e. {lo * self.f0:.4g} to {hi * self.f0:.4g} Hz")
        if amp_m is not None:
            a = self.amplitude_ratio(_nonnegative(amp_name, amp_m), f)
            if a > MAX_A:
                raise ValidationError(amp_name, float(amp_m), f"gives A = {a:.4g}; A must be <= {MAX_A:g} "
                                      f"(eta0 <= {self.amplitude_for_ratio(MAX_A, f):.4g} m at {f:g} Hz)")
        if A is not None:
            a = _nonnegative(A_name, A)
            if a > MAX_A:
                raise ValidationError(A_name, a, f"must be <= {MAX_A:g} (far beyond wheel unloading)")

    # -- derived quantities -------------------------------------------------------
    @property
    def omega0(self) -> float:
        """Undamped natural angular frequency ``sqrt(k/M)`` (rad/s)."""
        return math.sqrt(self.k / self.M)

    @property
    def f0(self) -> float:
        """Undamped natural frequency ``omega0 / (2 pi)`` (Hz)."""
        return self.omega0 / (2.0 * math.pi)

    @property
    def damping_ratio(self) -> float:
        """Viscous damping ratio ``zeta = c / (2 sqrt(k M))`` (--)."""
        return self.c / (2.0 * math.sqrt(self.k * self.M))

    @property
    def lock_zone(self) -> float:
        """Half-width of the lock zone ``z_l = mu_s N / k`` (m)."""
        return self.mu_s * self.N / self.k

    @property
    def kinetic_offset(self) -> float:
        """Kinetic offset ``du = mu_k N / k`` (m)."""
        return self.mu_k * self.N / self.k

    @property
    def static_friction(self) -> float:
        """Static friction force limit ``mu_s N`` (N)."""
        return self.mu_s * self.N

    @property
    def kinetic_friction(self) -> float:
        """Kinetic friction force ``mu_k N`` (N)."""
        return self.mu_k * self.N

    @property
    def Q0(self) -> float:
        """Static wheel load ``(M + m) g`` (N)."""
        return (self.M + self.m) * self.g

    def amplitude_ratio(self, amp_m: float, freq_hz: float) -> float:
        """Non-dimensional amplitude ``A = M omega^2 eta0 / (mu_s N)``.

        ``A`` is the inertial forcing amplitude over the static friction force;
        ``A <= 1`` means the suspension stays locked (for ``c = 0``).
        """
        amp = _nonnegative("amp_m", amp_m)
        w = 2.0 * math.pi * _positive("freq_hz", freq_hz)
        return self.M * w * w * amp / self.static_friction

    def amplitude_for_ratio(self, A: float, freq_hz: float) -> float:
        """Track amplitude ``eta0 = A mu_s N / (M omega^2)`` (m) giving ratio ``A``."""
        a = _nonnegative("A", A)
        w = 2.0 * math.pi * _positive("freq_hz", freq_hz)
        return a * self.static_friction / (self.M * w * w)

    def with_(self, **changes) -> "Oscillator":
        """A copy with some fields changed (validated again)."""
        unknown = set(changes) - set(self.__dataclass_fields__)
        if unknown:
            name = sorted(unknown)[0]
            raise ValidationError(name, changes[name], "is not a model parameter")
        return replace(self, **changes)

    def as_dict(self) -> dict:
        """The parameters as a plain dict (for result sidecars)."""
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


@dataclass(frozen=True)
class Harmonic:
    """One sinusoidal component of the track: ``eta_j(t) = amp_m sin(2 pi freq_hz t + phase_rad)``.

    Parameters
    ----------
    amp_m : float
        Amplitude (m), >= 0.
    freq_hz : float
        Frequency (Hz), > 0.
    phase_rad : float, optional
        Phase (rad).
    """

    amp_m: float
    freq_hz: float
    phase_rad: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "amp_m", _nonnegative("amp_m", self.amp_m))
        object.__setattr__(self, "freq_hz", _positive("freq_hz", self.freq_hz))
        object.__setattr__(self, "phase_rad", finite_real("phase_rad", self.phase_rad))

    @property
    def omega(self) -> float:
        """Angular frequency (rad/s)."""
        return 2.0 * math.pi * self.freq_hz


def _derivative_order(derivative) -> int:
    if isinstance(derivative, bool) or not isinstance(derivative, int) or not 0 <= derivative <= 8:
        raise ValidationError("derivative", derivative, "must be an integer in 0..8")
    return derivative


@dataclass(frozen=True)
class Track:
    """The track irregularity as a sum of sinusoids, ``eta(t) = sum_j a_j sin(w_j t + phi_j)``.

    The first component is the *primary* harmonic irregularity (its frequency defines
    the period of a periodic steady state); further components are e.g. dither. An
    empty track is flat (free vibration).
    """

    components: tuple[Harmonic, ...] = field(default_factory=tuple)

    def __post_init__(self):
        try:
            comps = tuple(self.components)
        except TypeError:
            raise ValidationError("components", self.components, "must be a sequence of Harmonic") from None
        for i, c in enumerate(comps):
            if not isinstance(c, Harmonic):
                raise ValidationError(f"components[{i}]", c, "must be a Harmonic")
        # zero-amplitude components carry nothing: drop them so a flat track is empty
        object.__setattr__(self, "components", tuple(c for c in comps if c.amp_m > 0.0))

    @classmethod
    def flat(cls) -> "Track":
        """No irregularity: free vibration."""
        return cls(())

    @classmethod
    def harmonic(
        cls,
        amp_m: float | None = None,
        freq_hz: float | None = None,
        *,
        dither_amp_m: float | None = None,
        dither_freq_hz: float | None = None,
    ) -> "Track":
        """A harmonic irregularity ``eta0 sin(omega t)`` plus an optional dither.

        Either both of ``amp_m`` and ``freq_hz`` are given or neither (flat track);
        likewise for the dither pair.
        """
        comps: list[Harmonic] = []
        for a, f, an, fn in (
            (amp_m, freq_hz, "amp", "freq"),
            (dither_amp_m, dither_freq_hz, "dither_amp", "dither_freq"),
        ):
            if (a is None) != (f is None):
                given, missing = (an, fn) if f is None else (fn, an)
                raise ValidationError(missing, None, f"must be given together with {given}")
            if a is not None:
                comps.append(Harmonic(a, f))
        return cls(tuple(comps))

    @property
    def is_flat(self) -> bool:
        return not self.components

    @property
    def primary(self) -> Harmonic | None:
        """The first (primary) component, or ``None`` on a flat track."""
        return self.components[0] if self.components else None

    @functools.cached_property
    def _terms(self) -> tuple:
        """``(a_j, w_j, phi_j)`` of each component (m, rad/s, rad)."""
        return tuple((c.amp_m, c.omega, c.phase_rad) for c in self.components)

    def displacement(self, t, derivative: int = 0):
        """The track displacement or one of its time derivatives, ``d^n eta / dt^n``
        (m/s^n, ``n = derivative`` in 0..8)::

            eta^(n)(t) = sum_j a_j w_j^n sin(w_j t + phi_j + n pi / 2).

        ``t`` (s) a float gives a float, summed component by component in the track's
        order (the sum every stick/slip decision compares with ``mu_s N``); an array
        gives an array. This is the one place the forcing is evaluated.
        """
        n = _derivative_order(derivative)
        sign = -1.0 if n % 4 >= 2 else 1.0
        if isinstance(t, (float, int)) and not isinstance(t, bool):
            trig = math.cos if n % 2 else math.sin
            acc = 0.0
            for a, w, p in self._terms:
                acc += sign * (a * w**n) * trig(w * t + p)
            return acc
        import numpy as np

        trig = np.cos if n % 2 else np.sin
        t = np.asarray(t, dtype=float)
        out = np.zeros_like(t)
        for a, w, p in self._terms:
            out = out + sign * (a * w**n) * trig(w * t + p)
        return out

    def max_displacement(self, derivative: int = 0) -> float:
        """Upper bound of ``|d^n eta / dt^n|`` over all ``t``: ``sum_j a_j w_j^n``."""
        n = _derivative_order(derivative)
        return float(sum(a * w**n for a, w, _ in self._terms))

    def eta(self, t):
        """Track displacement ``eta(t)`` (m); ``t`` scalar or array (s)."""
        return self.displacement(t, 0)

    def eta_dot(self, t):
        """Track velocity ``eta'(t)`` (m/s)."""
        return self.displacement(t, 1)

    def eta_ddot(self, t):
        """Track acceleration ``eta''(t)`` (m/s^2)."""
        return self.displacement(t, 2)

    def max_inertia_force(self, M: float) -> float:
        """Upper bound of ``|M eta''(t)|`` over all t (N): ``M sum_j a_j w_j^2``."""
        return M * self.max_displacement(2)

    def as_list(self) -> list[dict]:
        return [
            {"amp_m": c.amp_m, "freq_hz": c.freq_hz, "phase_rad": c.phase_rad}
            for c in self.components
        ]


def _y25_empty() -> Oscillator:
    # The seed paper, Sec. 3: 1/8 empty freight wagon on Y25 bogies, Lenoir damper,
    # N = M g tan(alpha), alpha = 21 deg 43' (the paper rounds N to 9126 N).
    return Oscillator(M=2325.0, m=650.0, k=830e3, mu_s=0.204, mu_k=0.17, N=9126.0, name="y25-empty")


PRESETS = {"y25-empty": _y25_empty}


def preset(name: str) -> Oscillator:
    """A named built-in model. ``"y25-empty"``: the seed paper's empty Y25 wagon.

    Raises
    ------
    ValidationError
        If the name is unknown (the message lists the known ones).
    """
    if not isinstance(name, str):
        raise ValidationError("preset", name, f"must be a preset name (a string); known: {', '.join(sorted(PRESETS))}")
    try:
        return PRESETS[name]()
    except KeyError:
        raise ValidationError(
            "preset", name, f"unknown preset; known: {', '.join(sorted(PRESETS))}"
        ) from None


def preset_names() -> Iterable[str]:
    return sorted(PRESETS)

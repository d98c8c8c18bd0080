"""The non-dimensional data of a harmonic-balance point.

With ``tau = omega_base t`` (``omega_base = omega / k`` for a period-``k`` orbit), ``x = u / z_l``
(``z_l = mu_s N / k`` the lock zone) and forces over ``mu_s N`` the oscillator reads::

    Omega^2 x'' + 2 zeta Omega x' + x + f(tau) = g(tau),
    Omega = omega_base / omega0,  zeta = c / (2 sqrt(k M)),  r = mu_k / mu_s,
    g = -M eta'' / (mu_s N) = sum_p p^2 (alpha_p cos p tau + beta_p sin p tau),
    f = +-r (slip),   f = g - x_s (stick at x_s, valid while |g - x_s| <= 1).

Every balance of this subpackage (event-based, DLFT) is written in these variables;
this module builds them from a model and a track and guards the points where the
linear part is resonant (``n Omega = 1``), where no harmonic balance is well posed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import SolverError, ValidationError
from ..model import Oscillator, Track

__all__ = [
    "MAX_PERIOD_MULTIPLE",
    "NonDim",
    "RESONANCE_GUARD",
    "check_not_resonant",
    "check_period_multiple",
    "g",
    "nondimensional",
    "resonance_distance",
    "resonance_hint",
]


@dataclass(frozen=True)
class NonDim:
    """The non-dimensional parameters of one point (module docstring).

    Attributes
    ----------
    Omega : float
        ``omega_base / omega0``, ``omega_base = omega / k`` the base frequency.
    zeta : float
        Damping ratio ``c / (2 sqrt(k M))``.
    r : float
        ``mu_k / mu_s``.
    p : tuple of int
        Excitation orders, multiples of ``omega_base``.
    alpha, beta : tuple of float
        ``g = sum_p p^2 (alpha_p cos p tau + beta_p sin p tau)``.
    period_multiple : int
        ``k``.
    """

    Omega: float
    zeta: float
    r: float
    p: tuple
    alpha: tuple
    beta: tuple
    period_multiple: int = 1

    @classmethod
    def from_vector(cls, P, orders: tuple, period_multiple: int = 1) -> "NonDim":
        """The parameters of the vector ``P`` (:attr:`vector`) for excitation ``orders``."""
        P = np.asarray(P, dtype=float)
        Omega = math.sqrt(P[0])
        zeta = P[1] / (2 * Omega) if Omega > 0 else 0.0
        n = len(orders)
        return cls(Omega, zeta, float(P[2]), tuple(orders), tuple(float(P[3 + 2 * i]) for i in range(n)),
                   tuple(float(P[4 + 2 * i]) for i in range(n)), int(period_multiple))

    @property
    def vector(self) -> np.ndarray:
        """The parameter vector ``P = [Omega^2, 2 zeta Omega, r, alpha_1, beta_1, ...]``
        of the compiled balances."""
        out = [self.Omega**2, 2.0 * self.zeta * self.Omega, self.r]
        for a, b in zip(self.alpha, self.beta):
            out += [a, b]
        return np.array(out, dtype=float)


def nondimensional(model: Oscillator, track: Track, period_multiple: int = 1) -> NonDim:
    """The non-dimensional parameters (:class:`NonDim`) of ``model`` under ``track``.

    The track must be a primary harmonic plus components at integer multiples of it.
    For a period-``k`` orbit (``period_multiple = k``) the time is ``tau = (omega/k) t``:
    ``Omega = omega / (k omega0)`` and a track component of order ``p`` (frequency
    ``p omega``) enters ``g`` at order ``k p``, with the same amplitude
    (``(k p)^2 alpha`` with ``alpha = M (omega/k)^2 eta_p / (mu_s N)``).
    """
    if track.is_flat:
        raise ValidationError("track", "flat", "harmonic balance needs a track irregularity (--freq, --amp)")
    k = check_period_multiple(period_multiple)
    f1 = track.primary.freq_hz
    w = track.primary.omega / k
    scale = model.M * w * w / model.static_friction
    orders: dict[int, list] = {}
    for c in track.components:
        ratio = c.freq_hz / f1
        p = int(round(ratio))
        if abs(ratio - p) > 1e-9 * ratio:
            raise ValidationError("freq_hz", c.freq_hz, f"must be an integer multiple of the primary {f1!r} Hz")
        p *= k
        # eta_p = a sin(p tau + phi) = a sin(phi) cos(p tau) + a cos(phi) sin(p tau)
        acc = orders.setdefault(p, [0.0, 0.0])
        acc[0] += scale * c.amp_m * math.sin(c.phase_rad)
        acc[1] += scale * c.amp_m * math.cos(c.phase_rad)
    ps = tuple(sorted(orders))
    return NonDim(
        Omega=w / model.omega0,
        zeta=model.damping_ratio,
        r=model.mu_k / model.mu_s,
        p=ps,
        alpha=tuple(orders[p][0] for p in ps),
        beta=tuple(orders[p][1] for p in ps),
        period_multiple=k,
    )


#: the largest period multiple accepted (a period-k balance needs H >= k harmonics)
MAX_PERIOD_MULTIPLE = 64


def check_period_multiple(k) -> int:
    """The validated period multiple (an integer 1..MAX_PERIOD_MULTIPLE)."""
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 1 <= int(k) <= MAX_PERIOD_MULTIPLE:
        raise ValidationError("period_multiple", k, f"must be an integer from 1 to {MAX_PERIOD_MULTIPLE}")
    return int(k)


def g(tau, nd: NonDim, deriv: int = 0):
    """The non-dimensional forcing ``g^(deriv)(tau) = -M eta^(deriv+2) / (mu_s N)``
    (numpy; ``tau = omega_base t``)."""
    tau = np.asarray(tau, dtype=float)
    out = np.zeros_like(tau)
    for p, a, b in zip(nd.p, nd.alpha, nd.beta):
        ph = deriv * math.pi / 2
        out = out + p ** (2 + deriv) * (a * np.cos(p * tau + ph) + b * np.sin(p * tau + ph))
    return out


#: relative distance to a resonance ``n Omega = 1`` of the linear part below which the
#: harmonic balance refuses (see :func:`check_not_resonant`)
RESONANCE_GUARD = 1e-8
#: the relative distance from the resonance that the refusal suggests
RESONANCE_SUGGESTED_SHIFT = 1e-6


def check_not_resonant(nd: NonDim, freq_hz: float | None = None):
    """Refuse a point too close to a resonance ``n Omega = 1`` of the linear part.

    The balance of harmonic ``n`` reads ``D_n X_n = G_n - F_n`` with
    ``D_n = 1 - n^2 Omega^2 + 2 i zeta n Omega``; at ``D_n = 0`` (``c = 0``, ``n Omega = 1``)
    ``X_n`` is not determined by the elimination (for ``n > H`` the closed-form tail is
    singular). Close to it the elimination amplifies rounding by ``1 / |D_n|``: the
    event residual's floor grows like ``eps ||dR/dz|| ~ 1 / d`` and so does the
    error of the reconstruction, with the relative distance
    ``d = |D_n| / 2`` (``~ |n Omega - 1|`` for ``c = 0``).

    Rule (the tailed balance; the errors per distance are printed by
    ``benchmarks/hb_resonance.py``):

    - ``d < RESONANCE_GUARD = 1e-8``: refused here (:class:`SolverError`
      ``"resonance"``), with the frequency a relative ``RESONANCE_SUGGESTED_SHIFT = 1e-6``
      away from the resonance as the alternative (or the exact time domain, which has
      no such singularity).
    - ``d >= 1e-8``: Newton converges (mostly to the rounding floor of
      :func:`hbfric.harmonic_balance.events.newton`) and the error against the exact
      steady state is the balance's error away from resonance (its ``H``-dependent
      truncation) plus at most about ``3e-15 / d`` (u1, rms and peaks of z'' and dQ,
      peak u).
    - At small ``H`` Newton from the exact steady state's events may fail for
      ``d <= 1e-7`` (its basin shrinks with ``d`` while the truncation moves the
      events); such a failure is reported as not converged, with this advice.
    """
    if nd.Omega <= 0:
        return
    n, dist = resonance_distance(nd)
    q = n * nd.Omega
    if dist >= RESONANCE_GUARD:
        return
    component, where = _resonance_words(n, nd.period_multiple)
    suggestion = "use hbfric.timedomain.steady_state (the exact time-domain steady state)"
    reached = {"n": n, "relative_distance": dist, "period_multiple": nd.period_multiple}
    if freq_hz is not None:
        f_res = freq_hz / q
        side = 1.0 if freq_hz >= f_res else -1.0
        f_new = f_res * (1.0 + side * RESONANCE_SUGGESTED_SHIFT)
        reached.update(resonance_freq_hz=f_res, suggested_freq_hz=f_new)
        suggestion = (f"use 'hbfric steady' / hbfric.timedomain.steady_state (the exact time-domain steady state), "
                      f"or move the frequency to {f_new:.12g} Hz (a relative {RESONANCE_SUGGESTED_SHIFT:g} from "
                      f"the resonance, where the harmonic balance is as accurate as away from it)")
    raise SolverError(
        "resonance",
        f"the excitation is at a relative distance {dist:.2g} from " + (
            f"the resonance n Omega = 1 of harmonic n = {n} of the undamped linear part ({where})"
            if nd.period_multiple == 1 else
            f"a resonance of the undamped linear part with {component} (the excitation at {where})")
        + f", closer than {RESONANCE_GUARD:g}: the harmonic balance is too "
        f"ill-conditioned there (it loses about log10(1/distance) digits); {suggestion}",
        reached=reached,
    )


def _resonance_words(n: int, k: int) -> tuple[str, str]:
    """The response component that resonates at ``n Omega = 1`` (harmonic ``n`` of the base
    frequency ``omega / k``, i.e. ``n / k`` times the excitation frequency ``omega``) and
    the excitation frequency where that happens, ``omega = (k / n) omega0``, in words."""
    g = math.gcd(n, k)
    a, b = n // g, k // g  # the component is (a / b) omega, the resonance omega = (b / a) omega0
    if b == 1:
        component = "the excitation frequency" if a == 1 else f"harmonic {a} of the excitation frequency"
    else:
        component = f"the subharmonic {a}/{b} of the excitation frequency (period-{k} orbit)"
    where = ("omega0" if a == b else f"omega0/{a}" if b == 1 else f"{b} omega0" if a == 1
             else f"{b}/{a} omega0")
    return component, where


def resonance_distance(nd: NonDim):
    """``(n, d)``: the harmonic ``n`` nearest to resonance and the relative distance
    ``d = |1 - n^2 Omega^2 + 2 i zeta n Omega| / 2`` (``~ |n Omega - 1|`` for c = 0)."""
    n = max(1, int(round(1.0 / nd.Omega)))
    q = n * nd.Omega
    return n, 0.5 * math.hypot(1.0 - q * q, 2.0 * nd.zeta * q)


def resonance_hint(nd: NonDim, freq_hz: float) -> str:
    """What to try when Newton failed close to a resonance ``n Omega = 1`` (else "")."""
    n, dist = resonance_distance(nd)
    if dist >= 1e-4:
        return ""
    f_res = freq_hz / (n * nd.Omega)
    component, _ = _resonance_words(n, nd.period_multiple)
    return (f" (within a relative {dist:.2g} of the resonance with {component}, at {f_res:.12g} Hz, where "
            f"the balance is ill-conditioned: use 'hbfric steady' / hbfric.timedomain.steady_state, or more harmonics)")

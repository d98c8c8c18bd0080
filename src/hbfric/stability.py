"""Stability of periodic stick/slip orbits: the exact monodromy and its Floquet multipliers.

This module owns the answer to "does the system settle on this orbit?". For the
1-DOF model of :mod:`hbfric.model` the state is ``x = (u, u')`` and the motion is a
sequence of phases, each linear in ``x``:

* **slip** in direction ``s``: ``x' = A x + b_s(t)``, ``A = [[0, 1], [-omega0^2, -2 sigma]]``
  (``sigma = c / 2M``). The variation of a slip of length ``tau`` is the matrix
  exponential, in closed form (``omega_d^2 = omega0^2 - sigma^2``)::

      Phi(tau) = e^{-sigma tau} [cos(omega_d tau) I + sin(omega_d tau)/omega_d (A + sigma I)]

  (``(A + sigma I)^2 = -omega_d^2 I``). The forcing ``b_s`` does not enter the variation.
* **stick** at ``u_s``: ``u' = 0``; a perturbation of ``u_s`` persists and one of
  ``u'`` does not exist (the state is on the stick manifold): ``Phi = [[1, 0], [0, 0]]``.

At an event the flow switches from the vector field ``f-`` to ``f+``; a perturbation
crosses it through the saltation matrix ``S = I + (f+ - f-) grad(h)^T / (grad(h) . f- + h_t)``
of the event surface ``h(x, t) = 0``. With ``a(u, t, F) = -(k u + F + M eta''(t)) / M`` the
acceleration at ``u' = 0`` under friction force ``F``:

* slip end into **stick** (``h = u'``, ``f+ = 0``): ``S = [[1, 0], [0, 0]]``, the state collapses;
* **reversal** (``h = u'``, slip ``s`` to ``-s``): ``S = [[1, 0], [0, a+ / a-]]``,
  ``a-+ = a(u, t, +-s mu_k N)``;
* **breakaway** (``h = k u + M eta''(t) -+ mu_s N``, from rest): the breakaway instant moves
  by ``dt = -k du / (M eta'''(t))`` and the slip starts later with ``a+``:
  ``S = [[1, 0], [a+ k / (M eta'''), 1]]``.

The monodromy of an orbit of period ``P`` is the ordered product of the phase matrices
and the saltation matrices of every event over ``P`` (the section just after an
event, so the event closing the period is included); its eigenvalues are the
Floquet multipliers ``lambda``. The orbit is asymptotically stable when every
``|lambda| < 1``. An orbit with a stick phase has ``lambda = 0`` (the collapse) and one
real multiplier, the trace. The locked state has ``lambda = 1`` exactly: a continuum of
stuck states, each neutrally stable (``Floquet.neutral``).

A symmetric orbit (``u(t + P/2) = -u(t)``, a single-harmonic track) is also a fixed
point of the symmetry-reduced half-period map ``x -> -phi_{P/2}(x)``, with Jacobian
``J_h = -Phi_half`` and multipliers ``mu`` (``lambda = mu^2``). Their crossings of the
unit circle classify a loss of stability: ``mu = +1`` a fold, ``mu = -1`` a
symmetry-breaking pitchfork (onto a pair of asymmetric orbits), a complex pair a
Neimark-Sacker point. On an asymmetric orbit ``lambda = +1`` is a fold and ``lambda = -1``
a period doubling. The smooth test functions ``det(I - J)``, ``det(I + J)`` and
``det J - 1`` of the 2 x 2 Jacobian change sign at these crossings
(:meth:`Floquet.test_functions`), which is how a continuation locates them.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from .errors import ValidationError
from .model import Oscillator, Track
from .solution import Status

#: phase labels (the same integers as :mod:`hbfric.timedomain`)
STICK, SLIP_POS, SLIP_NEG = 0, 1, -1

#: an orbit is reported stable when every multiplier is below 1 by more than this
STABILITY_MARGIN = 1e-9


class Bifurcation(enum.Enum):
    """What a multiplier crossing the unit circle means."""

    FOLD = "fold"
    SYMMETRY_BREAKING = "symmetry-breaking"
    PERIOD_DOUBLING = "period-doubling"
    NEIMARK_SACKER = "neimark-sacker"


@dataclass(frozen=True)
class Segment:
    """One phase of a periodic motion.

    Attributes
    ----------
    phase : int
        ``0`` stick, ``+1`` slip with ``u' > 0``, ``-1`` slip with ``u' < 0``.
    t0, t1 : float
        Start and end (s, absolute time).
    u0 : float
        ``u`` at the start (m): the stuck displacement of a stick.
    """

    phase: int
    t0: float
    t1: float
    u0: float


@dataclass(frozen=True)
class Floquet:
    """Floquet multipliers of a periodic orbit and the monodromy they come from.

    Attributes
    ----------
    multipliers : ndarray of complex, shape (d,)
        Eigenvalues of :attr:`monodromy`, by decreasing modulus.
    monodromy : ndarray, shape (d, d)
        Jacobian of the map over the orbit's period: ``d = 2``, state ``(u, u')`` (m, m/s)
        of the 1-DOF model; ``d = 2n``, state ``(x, x')`` of an ``n``-DOF structure
        (:mod:`hbfric.timedomain.mdof.monodromy`).
    period : float
        The orbit's period (s): the track period times the period multiple.
    max_abs : float
        ``max |lambda|``.
    stable : bool
        Asymptotically stable (``max_abs < 1 - STABILITY_MARGIN``), or the neutral
        locked state.
    neutral : bool
        The locked state (``lambda = 1`` exactly: any nearby stuck state is also a
        steady state).
    half_jacobian : ndarray or None
        ``J_h`` of the symmetry-reduced half-period map of a symmetric orbit.
    """

    multipliers: np.ndarray
    monodromy: np.ndarray
    period: float
    max_abs: float
    stable: bool
    neutral: bool
    half_jacobian: np.ndarray | None = None

    @property
    def symmetric(self) -> bool:
        return self.half_jacobian is not None

    @property
    def half_multipliers(self) -> np.ndarray | None:
        """Multipliers ``mu`` of the half-period map (``lambda = mu^2``), symmetric orbits only."""
        if self.half_jacobian is None:
            return None
        return _sorted_eig(self.half_jacobian)

    def test_functions(self) -> dict:
        """Smooth functions of the orbit that change sign where a multiplier crosses
        the unit circle, keyed by :class:`Bifurcation`.

        With ``J`` the half-period Jacobian of a symmetric orbit (else the monodromy):
        ``FOLD: det(I - J)``, ``SYMMETRY_BREAKING`` (symmetric) or ``PERIOD_DOUBLING``
        (asymmetric): ``det(I + J)``, and ``NEIMARK_SACKER: det J - 1`` while the
        multipliers are a complex pair (``None`` otherwise). For ``J`` larger than
        2 x 2 the same three, the last as ``prod_{i<j} (lambda_i lambda_j - 1)`` while
        any complex pair exists (:func:`_test_functions_nd`).
        """
        J = self.half_jacobian if self.half_jacobian is not None else self.monodromy
        flip = Bifurcation.SYMMETRY_BREAKING if self.symmetric else Bifurcation.PERIOD_DOUBLING
        if np.shape(J) != (2, 2):
            return _test_functions_nd(np.asarray(J, dtype=float), flip)
        tr, det = float(np.trace(J)), float(np.linalg.det(J))
        out = {
            Bifurcation.FOLD: 1.0 - tr + det,
            flip: 1.0 + tr + det,
            Bifurcation.NEIMARK_SACKER: (det - 1.0) if tr * tr < 4.0 * det else None,
        }
        return out

    def critical(self) -> Bifurcation:
        """The crossing the largest multiplier would make on losing stability."""
        J = self.half_jacobian if self.half_jacobian is not None else self.monodromy
        ev = _sorted_eig(J)
        lead = ev[0]
        if abs(lead.imag) > 1e-12 * max(1.0, abs(lead)):
            return Bifurcation.NEIMARK_SACKER
        if lead.real >= 0:
            return Bifurcation.FOLD
        return Bifurcation.SYMMETRY_BREAKING if self.symmetric else Bifurcation.PERIOD_DOUBLING

    def summary(self) -> dict:
        """JSON-ready: ``floquet_multipliers`` as ``[re, im]`` pairs, ``max_abs_multiplier``, ``stable``."""
        return {
            "floquet_multipliers": [[float(z.real), float(z.imag)] for z in self.multipliers],
            "max_abs_multiplier": float(self.max_abs),
            "stable": bool(self.stable),
        }


def _test_functions_nd(J: np.ndarray, flip: Bifurcation) -> dict:
    """The test functions of :meth:`Floquet.test_functions` for a Jacobian of any size
    ``d x d`` (the state ``(x, x')`` of an ``n``-DOF structure, ``d = 2n``)::

        FOLD: det(I - J),   flip: det(I + J),
        NEIMARK_SACKER: prod_{i < j} (lambda_i lambda_j - 1)   (while a complex pair exists)

    The last is the determinant of the bialternate product ``J (.) J - I``, which vanishes
    where a complex pair crosses the unit circle (``lambda lambda* = 1``); for ``d = 2``
    it is ``det J - 1``, the 2 x 2 formula.
    """
    eye = np.eye(J.shape[0])
    ev = np.linalg.eigvals(J)
    pair = bool(np.any(np.abs(ev.imag) > 1e-12 * np.maximum(1.0, np.abs(ev))))
    ns = None
    if pair:
        i, j = np.triu_indices(len(ev), 1)
        ns = float(np.real(np.prod(ev[i] * ev[j] - 1.0)))
    return {Bifurcation.FOLD: float(np.linalg.det(eye - J)), flip: float(np.linalg.det(eye + J)),
            Bifurcation.NEIMARK_SACKER: ns}


def _sorted_eig(J) -> np.ndarray:
    ev = np.linalg.eigvals(np.asarray(J, dtype=float)).astype(complex)
    return ev[np.argsort(-np.abs(ev), kind="stable")]


# ----------------------------------------------------------------------------------
# the pieces: phase matrices and saltation matrices
# ----------------------------------------------------------------------------------
class _Linear:
    """Constants of the linear part and the track derivatives the saltations need."""

    def __init__(self, model: Oscillator, track: Track):
        self.model = model
        self.M, self.k, self.c = model.M, model.k, model.c
        self.w02 = model.k / model.M
        self.sigma = model.c / (2.0 * model.M)
        self.wd = math.sqrt(self.w02 - self.sigma**2)
        self.FmuK = model.kinetic_friction
        comps = track.components
        self.a = np.array([h.amp_m for h in comps], dtype=float)
        self.w = np.array([h.omega for h in comps], dtype=float)
        self.phi = np.array([h.phase_rad for h in comps], dtype=float)

    def eta_ddot(self, t: float) -> float:
        return float(-np.sum(self.a * self.w**2 * np.sin(self.w * t + self.phi)))

    def eta_dddot(self, t: float) -> float:
        return float(-np.sum(self.a * self.w**3 * np.cos(self.w * t + self.phi)))

    def accel(self, u: float, t: float, F: float) -> float:
        """``u''`` at ``u' = 0`` under the friction force ``F`` (m/s^2)."""
        return -(self.k * u + F + self.M * self.eta_ddot(t)) / self.M

    def flow(self, phase: int, tau: float) -> np.ndarray:
        """Variation of one phase of length ``tau`` (s)."""
        if phase == STICK:
            return np.array([[1.0, 0.0], [0.0, 0.0]])
        s, wd = self.sigma, self.wd
        e = math.exp(-s * tau)
        cs, sn = math.cos(wd * tau), math.sin(wd * tau) / wd
        return e * np.array([[cs + s * sn, sn], [-self.w02 * sn, cs - s * sn]])

    def saltation(self, before: int, after: int, u: float, t: float) -> np.ndarray:
        """Saltation matrix of the event at ``t`` (state ``u``, ``u' = 0``) from phase
        ``before`` into phase ``after``."""
        if before == after:
            # a touch of u' = 0 without a switch (or a stick continuing): smooth
            return np.eye(2) if before != STICK else np.array([[1.0, 0.0], [0.0, 0.0]])
        if after == STICK:
            return np.array([[1.0, 0.0], [0.0, 0.0]])
        if before == STICK:
            ap = self.accel(u, t, after * self.FmuK)
            jerk = self.M * self.eta_dddot(t)
            if jerk == 0.0:
                # breakaway at a stationary holding force: the instant is not
                # differentiable in u (a grazing breakaway); report it as such
                return np.array([[1.0, 0.0], [math.copysign(math.inf, -ap) if ap else 0.0, 1.0]])
            return np.array([[1.0, 0.0], [ap * self.k / jerk, 1.0]])
        am = self.accel(u, t, before * self.FmuK)
        ap = self.accel(u, t, after * self.FmuK)
        ratio = ap / am if am != 0.0 else math.copysign(math.inf, ap) if ap else 1.0
        return np.array([[1.0, 0.0], [0.0, ratio]])


def _merge(segments):
    """Merge consecutive segments of the same phase (a touch of ``u' = 0`` without a
    switch, or a split at the window's edge); nothing else is dropped (a zero-length
    stick between two slips is a genuine pair of events)."""
    segs = [Segment(int(s.phase), float(s.t0), float(s.t1), float(s.u0)) for s in segments]
    if not segs:
        raise ValidationError("segments", "[]", "must hold at least one segment")
    out = [segs[0]]
    for s in segs[1:]:
        if s.phase == out[-1].phase:
            out[-1] = Segment(out[-1].phase, out[-1].t0, s.t1, out[-1].u0)
        else:
            out.append(s)
    return out


def _rotate_to_event(segs, period: float):
    """The same cycle with the section moved back to the last event before the first
    segment (the first and last segments merged when they are one phase)."""
    out = list(segs)
    if len(out) > 1 and out[0].phase == out[-1].phase:
        last = out.pop()
        first = out[0]
        out[0] = Segment(first.phase, last.t0 - period, first.t1, last.u0)
    return out


def _chain(lin: _Linear, segs, period: float, close: bool = True) -> np.ndarray:
    """Product of phase and saltation matrices over ``segs``; with ``close`` the event
    between the last segment and the first (one ``period`` later) is included."""
    Mx = np.eye(2)
    n = len(segs)
    for i, s in enumerate(segs):
        Mx = lin.flow(s.phase, max(s.t1 - s.t0, 0.0)) @ Mx
        if i + 1 < n:
            nxt = segs[i + 1]
            Mx = lin.saltation(s.phase, nxt.phase, nxt.u0, s.t1) @ Mx
        elif close:
            nxt = segs[0]
            Mx = lin.saltation(s.phase, nxt.phase, nxt.u0, nxt.t0 + period) @ Mx
    return Mx


def _half_symmetric(segs, period: float, rtol: float):
    """Index ``m`` such that segment ``i + m`` mirrors segment ``i`` half a period later
    (``u -> -u``, phase reversed), or ``None`` if the orbit is not symmetric."""
    n = len(segs)
    if n % 2 or n == 0:
        return None
    m = n // 2
    scale_u = max(max(abs(s.u0) for s in segs), 1e-300)
    for i in range(m):
        a, b = segs[i], segs[i + m]
        if b.phase != -a.phase:
            return None
        if abs((b.t0 - a.t0) - 0.5 * period) > rtol * period or abs((b.t1 - a.t1) - 0.5 * period) > rtol * period:
            return None
        if abs(b.u0 + a.u0) > rtol * scale_u:
            return None
    return m


def floquet_from_segments(
    model: Oscillator,
    track: Track,
    segments,
    *,
    period: float,
    symmetric: bool | None = None,
    symmetry_rtol: float = 1e-7,
) -> Floquet:
    """Floquet multipliers of the periodic orbit made of ``segments``.

    Parameters
    ----------
    model, track : the system.
    segments : sequence of :class:`Segment`
        One orbit period ``[segments[0].t0, segments[0].t0 + period]`` in time order,
        each starting where the previous ends.
    period : float
        The orbit's period (s): the track period, or ``k`` times it for a period-``k``
        subharmonic.
    symmetric : bool or None
        Whether to form the half-period map of a symmetric orbit; ``None`` detects the
        symmetry from the segments (mirror images half a period apart to
        ``symmetry_rtol``).

    Returns
    -------
    Floquet
    """
    if not (period > 0 and math.isfinite(period)):
        raise ValidationError("period", period, "must be a positive finite time (s)")
    lin = _Linear(model, track)
    segs = _merge(segments)
    if len(segs) == 1 and segs[0].phase == STICK:
        Mx = np.array([[1.0, 0.0], [0.0, 0.0]])
        return Floquet(np.array([1.0 + 0j, 0j]), Mx, period, 1.0, True, True, None)
    # the map from just after segments[0].t0 to one period later (a stroboscopic map
    # when that instant is inside a phase)
    Mx = _chain(lin, segs, period)
    Jh = None
    segs = _rotate_to_event(segs, period)
    m = _half_symmetric(segs, period, symmetry_rtol) if symmetric in (None, True) else None
    if symmetric and m is None:
        raise ValidationError("symmetric", True, "the segments are not a symmetric orbit")
    if m is not None:
        half = segs[:m]
        Ph = _chain(lin, half, period, close=False)
        Ph = lin.saltation(half[-1].phase, segs[m].phase, segs[m].u0, segs[m].t0) @ Ph
        Jh = -Ph
    ev = _sorted_eig(Mx)
    mx = float(np.max(np.abs(ev))) if np.all(np.isfinite(Mx)) else math.inf
    return Floquet(ev, Mx, period, mx, bool(mx < 1.0 - STABILITY_MARGIN), False, Jh)


class LinearPart:
    """The linear part of one model under one track, built once for repeated
    variations (a shooting Newton evaluates them at every iteration)."""

    def __init__(self, model: Oscillator, track: Track):
        self._lin = _Linear(model, track)

    def variation(self, segments) -> np.ndarray:
        """Jacobian of the state just before the end of ``segments`` with respect to the
        state just after their start (the phase matrices and the saltations of the events
        between them; neither the event that opens the first segment nor the one that
        closes the last)."""
        return _chain(self._lin, _merge(segments), 0.0, close=False)

    def acceleration_at_rest(self, u: float, t: float, phase: int) -> float:
        """``u''`` (m/s^2) at ``u' = 0`` in ``phase`` (``0`` stick gives 0; ``+-1`` slip
        under ``F = +-mu_k N``): ``-(k u + F + M eta''(t)) / M``."""
        if phase == STICK:
            return 0.0
        return self._lin.accel(u, t, phase * self._lin.FmuK)


def variation(model: Oscillator, track: Track, segments) -> np.ndarray:
    """:meth:`LinearPart.variation` for one call."""
    return LinearPart(model, track).variation(segments)


def acceleration_at_rest(model: Oscillator, track: Track, u: float, t: float, phase: int) -> float:
    """:meth:`LinearPart.acceleration_at_rest` for one call."""
    return LinearPart(model, track).acceleration_at_rest(u, t, phase)


def segments_of_trajectory(traj, t_start: float, period: float):
    """The :class:`Segment` list of a :class:`~hbfric.timedomain.Trajectory` over
    ``[t_start, t_start + period]`` (segments clipped to that window)."""
    t_end = t_start + period
    out = []
    for ph, a, b, u0 in zip(traj.seg_phase, traj.seg_t0, traj.seg_t1, traj.seg_u0):
        lo, hi = max(a, t_start), min(b, t_end)
        if hi < lo or (hi == lo and not (a == b and lo >= t_start and lo < t_end)):
            continue
        u_lo = float(u0) if lo == a else float(traj.evaluate([lo]).u[0])
        out.append(Segment(int(ph), float(lo), float(hi), u_lo))
    return out


def floquet_of_trajectory(traj, t_start: float, period: float, *, symmetric: bool | None = None) -> Floquet:
    """Floquet multipliers of the periodic orbit traced by ``traj`` over one period
    from ``t_start`` (the trajectory must cover ``[t_start, t_start + period]``)."""
    segs = segments_of_trajectory(traj, t_start, period)
    return floquet_from_segments(traj.model, traj.track, segs, period=period, symmetric=symmetric)


def floquet_of_hb(sol) -> Floquet | None:
    """Floquet multipliers of a harmonic-balance :class:`~hbfric.solution.PeriodicSolution`
    (event-based or DLFT), from the phases its ``detail`` describes (``detail.segments()``:
    event instants and ``u`` at every event); ``None`` when the balance did not converge
    or describes no periodic stick/slip pattern.

    The slip phases are linear, so the monodromy needs only the event instants and
    states: the tailed balance, exact to its residual, gives the multipliers to the
    same accuracy.
    """
    if sol.status not in (Status.CONVERGED, Status.INCONSISTENT) or not hasattr(sol.detail, "segments"):
        return None
    segs = sol.detail.segments()
    if not segs:
        return None
    return floquet_from_segments(sol.model, sol.track, segs, period=sol.period)


__all__ = [
    "Bifurcation",
    "Floquet",
    "Segment",
    "STABILITY_MARGIN",
    "LinearPart",
    "floquet_from_segments",
    "floquet_of_trajectory",
    "floquet_of_hb",
    "segments_of_trajectory",
    "variation",
    "acceleration_at_rest",
]

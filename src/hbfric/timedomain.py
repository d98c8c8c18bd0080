"""The exact time-domain stick/slip switching solver (the ground truth of hbfric).

This module owns the event-driven integration of the model in :mod:`hbfric.model`:
no regularisation and no time step. The motion is a sequence of phases:

* **slip** in direction ``s = sign(u') = +-1``: the linear equation
  ``M u'' + c u' + k u = -s mu_k N - M eta''(t)`` has a closed-form solution
  (the seed's Eq. (10), generalised to any sum of sinusoids, to viscous damping and to
  exact resonance). With ``omega0^2 = k/M``, ``sigma = c/(2M)``,
  ``omega_d = sqrt(omega0^2 - sigma^2)`` and ``lambda_{1,2} = -sigma +- i omega_d``,
  a slip that starts at ``t_k`` from ``(u_k, v_k)`` is, with ``tau = t - t_k``,
  ``r = -s mu_k N / M`` and ``-eta'' = sum_j F_j sin(w_j t + phi_j)``, ``F_j = a_j w_j^2``::

      u(tau) = r/omega0^2 + Re[C e^{lambda_1 tau}]
               + sum_j Re[-i F_j e^{i theta_j} (E(lambda_1, i w_j) - E(lambda_2, i w_j))
                          / (lambda_1 - lambda_2)]
      C = (u_k - r/omega0^2) - i (v_k + sigma (u_k - r/omega0^2)) / omega_d
      E(lambda, mu; tau) = (e^{mu tau} - e^{lambda tau}) / (mu - lambda)
                         = tau e^{lambda tau} exprel((mu - lambda) tau)
      theta_j = w_j t_k + phi_j

  ``E(lambda_1, i w_j)`` is evaluated through ``exprel(z) = (e^z - 1)/z``, so the
  resonant case ``w_j = omega0`` (and any near-resonant one) is exact without a
  division by zero or a cancellation.
* **stick** at ``u = u_s``: ``F = -(k u_s + M eta''(t))``, valid while
  ``|k u_s + M eta''(t)| < mu_s N``.

Events: a slip ends at the first zero of ``u'`` (then it sticks if
``|k u + M eta''| < mu_s N``, else it reverses); a stick ends at the first time
``|k u_s + M eta''| = mu_s N`` (breakaway, in the direction of ``-(k u_s + M eta'')``).
The first zero of an event function ``q`` is found on a grid of ``cells_per_period``
cells per shortest period, with a *certificate* per cell: from the bound ``B`` of
``|q''|`` (computed from the closed form), ``q >= min(q(a), q(b)) - B h^2/8`` on a
cell of width ``h``; a cell is passed only when that is positive, or when ``q'`` has a
certified sign (``q`` monotone); other cells are bisected. So no short excursion and
no double zero of ``u'`` is missed. A root is then polished by Brent's method to
machine precision.

The result is a :class:`Trajectory`: the segment list with phase labels, the event
list, and dense evaluation of ``u, u', u'', z'', F, dQ`` and the phase at any time.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass, field

import numpy as np

from .brent import brentq
from .errors import SolverError, ValidationError
from .model import Oscillator, Track, _finite

#: Phase labels of the segments: stick, slip with u' > 0, slip with u' < 0.
STICK, SLIP_POS, SLIP_NEG = 0, 1, -1
PHASE_NAMES = {STICK: "stick", SLIP_POS: "slip+", SLIP_NEG: "slip-"}

#: Event kinds.
EV_STICK = "stick"  # slip ended (u' = 0) and the motion sticks
EV_REVERSAL = "reversal"  # slip ended (u' = 0) and the motion slips the other way
EV_BREAKAWAY = "breakaway"  # stick ended (|k u + M eta''| = mu_s N)

_EPS = np.finfo(float).eps
_ARANGE = np.arange(4097, dtype=float)  # grid offsets (chunk_cells is at most 4096)


@dataclass(frozen=True)
class SolverOptions:
    """Options of the switching solver.

    Parameters
    ----------
    cells_per_period : int
        Grid cells per shortest period (of ``omega0`` and of every track component)
        for bracketing events. The certificate makes the search exact for any value;
        this only sets the speed. >= 4.
    max_events : int
        Stop with a :class:`~hbfric.errors.SolverError` (``"max_events"``) beyond this.
    chunk_cells : int
        Cells evaluated per vectorised batch.
    """

    cells_per_period: int = 12
    max_events: int = 2_000_000
    chunk_cells: int = 16

    def __post_init__(self):
        if int(self.cells_per_period) != self.cells_per_period or self.cells_per_period < 4:
            raise ValidationError("cells_per_period", self.cells_per_period, "must be an integer >= 4")
        if int(self.max_events) != self.max_events or self.max_events < 1:
            raise ValidationError("max_events", self.max_events, "must be an integer >= 1")
        if int(self.chunk_cells) != self.chunk_cells or not 1 <= self.chunk_cells <= 4096:
            raise ValidationError("chunk_cells", self.chunk_cells, "must be an integer in 1..4096")


# ----------------------------------------------------------------------------------
# closed-form pieces
# ----------------------------------------------------------------------------------
def _exprel(z):
    """``(e^z - 1)/z`` for complex arrays, accurate near 0 (value 1 at 0)."""
    z = np.asarray(z, dtype=complex)
    a, b = z.real, z.imag
    s = np.sin(0.5 * b)
    em1 = (np.expm1(a) * np.cos(b) - 2.0 * s * s) + 1j * (np.exp(a) * np.sin(b))
    small = np.abs(z) < 1e-8
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(small, 1.0 + 0.5 * z, em1 / np.where(small, 1.0, z))
    return out


class _Constants:
    """Per-model constants used by the pieces (cached once per solve)."""

    def __init__(self, model: Oscillator, track: Track):
        self.model = model
        self.track = track
        M, k, c = model.M, model.k, model.c
        self.M, self.m, self.k, self.c = M, model.m, k, c
        self.w02 = k / M
        self.w0 = math.sqrt(self.w02)
        self.sigma = c / (2.0 * M)
        self.wd = math.sqrt(self.w02 - self.sigma**2)
        self.lam1 = complex(-self.sigma, self.wd)
        self.lam2 = self.lam1.conjugate()
        self.FmuK = model.kinetic_friction
        self.FmuS = model.static_friction
        #: the static limit as the stick decisions apply it: a holding force that exceeds
        #: mu_s N by less than the rounding of its own sum (8 ulp) does not break a stick
        #: (so A = 1 exactly stays locked, as the physics says)
        self.FmuS_hold = model.static_friction * (1.0 + 8.0 * _EPS)
        comps = track.components
        self.a = np.array([cc.amp_m for cc in comps], dtype=float)
        self.w = np.array([cc.omega for cc in comps], dtype=float)
        self.phi = np.array([cc.phase_rad for cc in comps], dtype=float)
        self.Fj = self.a * self.w**2  # -eta'' = sum F_j sin(w_j t + phi_j)
        wmax = max([self.w0] + list(self.w))
        self.w_max = wmax
        self.inertia_max = M * float(np.sum(self.Fj))

    def eta_ddot(self, t):
        t = np.asarray(t, dtype=float)
        if self.a.size == 0:
            return np.zeros_like(t)
        return -np.sin(np.multiply.outer(t, self.w) + self.phi) @ self.Fj

    def eta_dddot(self, t):
        t = np.asarray(t, dtype=float)
        if self.a.size == 0:
            return np.zeros_like(t)
        return -np.cos(np.multiply.outer(t, self.w) + self.phi) @ (self.Fj * self.w)

    def hold_force(self, u, t):
        """``h = k u + M eta''(t)``: a stuck state needs ``F = -h``."""
        return self.k * u + self.M * self.eta_ddot(t)

    def hold_scalar(self, u: float, t: float) -> float:
        """:meth:`hold_force` for one time, summed in the same order by every decision
        (stick or slip, breakaway instant, breakaway direction), so that they agree
        to the last bit."""
        h = self.k * u
        for Fj, wj, pj in zip(self.Fj, self.w, self.phi):
            h -= self.M * Fj * math.sin(wj * t + pj)
        return h


class _SlipPiece:
    """Closed-form slip from ``(t0, u0, v0)`` in direction ``s`` (see module docstring).

    ``u(tau) = Re[sum_i C_i e^{nu_i tau}] + Re[sum_r K_r tau e^{lambda_1 tau}
    exprel(delta_r tau)]``: exponential terms (the constant ``nu = 0``, the free
    oscillation ``nu = lambda_1`` into which the ``lambda_2`` terms are folded by
    conjugation, and each forcing frequency ``nu = i w_j``), plus one *special* term per
    forcing component within ``omega0/4`` of resonance, kept in the exprel form so
    that ``w_j -> omega0`` is exact.
    """

    __slots__ = ("cst", "t0", "u0", "v0", "s", "nu", "C", "K", "lam", "dl", "_nuC", "_sp")

    #: forcing components with |i w - lambda_1| below this fraction of omega0 use the
    #: exprel (resonance-exact) form
    NEAR_RESONANCE = 0.25

    def __init__(self, cst: _Constants, t0: float, u0: float, v0: float, s: int):
        self.cst, self.t0, self.u0, self.v0, self.s = cst, t0, u0, v0, s
        r = -s * cst.FmuK / cst.M
        ueq = r / cst.w02
        lam1, lam2 = cst.lam1, cst.lam2
        d0 = u0 - ueq
        c_free = complex(d0, -(v0 + cst.sigma * d0) / cst.wd)
        nu = [0.0j]
        C = [complex(ueq)]
        K, dl = [], []
        inv = 1.0 / (lam1 - lam2)
        for Fj, wj, pj in zip(cst.Fj, cst.w, cst.phi):
            mu = complex(0.0, wj)
            # response to Im(F e^{i theta} e^{mu tau}) = Re(-i F e^{i theta} x(tau)),
            # x = [E(lam1, mu) - E(lam2, mu)] / (lam1 - lam2), zero initial conditions
            G = -1j * Fj * cmath.exp(1j * (wj * t0 + pj)) * inv
            g2 = G / (mu - lam2)
            # -G E(lam2, mu) = -g2 e^{mu tau} + g2 e^{lam2 tau};  Re(g2 e^{lam2 tau})
            # = Re(conj(g2) e^{lam1 tau})
            c_free += g2.conjugate()
            cmu = -g2
            delta = mu - lam1
            if abs(delta) < self.NEAR_RESONANCE * cst.w0:
                K.append(G)  # G E(lam1, mu), exprel form
                dl.append(delta)
            else:
                g1 = G / delta  # G E(lam1, mu) = g1 (e^{mu tau} - e^{lam1 tau})
                cmu += g1
                c_free -= g1
            nu.append(mu)
            C.append(cmu)
        nu.append(lam1)
        C.append(c_free)
        self.nu = np.array(nu)
        self.C = np.array(C)
        self.K = np.array(K, dtype=complex)
        self.lam = np.full(len(K), lam1)
        self.dl = np.array(dl, dtype=complex)
        self._nuC = [(complex(a), complex(b)) for a, b in zip(self.nu, self.C)]
        self._sp = [(complex(a), complex(b)) for a, b in zip(self.K, self.dl)]

    def derivs(self, tau, nmax: int):
        """``[u, u', ..., u^(nmax)]`` at the local times ``tau`` (arrays)."""
        tau = np.asarray(tau, dtype=float)
        ex = np.exp(np.multiply.outer(tau, self.nu))
        out = []
        if self.K.size:
            el = np.exp(np.multiply.outer(tau, self.lam))
            S = self.K * tau[..., None] * el * _exprel(np.multiply.outer(tau, self.dl))
            mu = self.lam + self.dl
        for n in range(nmax + 1):
            val = ex @ (self.C * self.nu**n)
            if self.K.size:
                val = val + S @ (mu**n)
                if n:
                    geo = sum(mu**j * self.lam ** (n - 1 - j) for j in range(n))
                    val = val + el @ (self.K * geo)
            out.append(val.real)
        return out

    def deriv_scalar(self, tau: float, n: int) -> float:
        """``u^(n)(tau)`` for one float ``tau`` (fast path for root polishing)."""
        val = 0j
        for nu, C in self._nuC:
            val += C * nu**n * cmath.exp(nu * tau)
        if self._sp:
            lam = self.cst.lam1
            el = cmath.exp(lam * tau)
            for K, dl in self._sp:
                mu = lam + dl
                z = dl * tau
                ex = (cmath.exp(z) - 1.0) / z if abs(z) > 1e-8 else 1.0 + 0.5 * z
                S = K * tau * el * ex
                val += mu**n * S
                if n:
                    val += K * el * sum(mu**j * lam ** (n - 1 - j) for j in range(n))
        return val.real

    def bound(self, n: int, tau_max: float) -> float:
        """Upper bound of ``|u^(n)(tau)|`` for ``0 <= tau <= tau_max`` (no growing
        exponentials: ``Re nu <= 0``; the special terms grow at most linearly)."""
        b = float(np.sum(np.abs(self.C) * np.abs(self.nu) ** n))
        if self.K.size:
            mu = np.abs(self.lam + self.dl)
            lm = np.abs(self.lam)
            big = np.maximum(mu, lm)
            secular = mu**n * tau_max + n * big ** max(n - 1, 0)
            adl = np.abs(self.dl)
            split = np.where(adl > 0, (mu**n + lm**n) / np.where(adl > 0, adl, 1.0), np.inf)
            b += float(np.sum(np.abs(self.K) * np.minimum(secular, split)))
        return b


class _StickPiece:
    """Stuck at ``u_s`` from ``t0``: the event function is ``mu_s N - |k u_s + M eta''|``."""

    __slots__ = ("cst", "t0", "us")

    def __init__(self, cst: _Constants, t0: float, us: float):
        self.cst, self.t0, self.us = cst, t0, us

    def hold(self, tau):
        return self.cst.hold_force(self.us, self.t0 + np.asarray(tau, dtype=float))

    def hold_rate(self, tau):
        return self.cst.M * self.cst.eta_dddot(self.t0 + np.asarray(tau, dtype=float))


# ----------------------------------------------------------------------------------
# certified first-zero search
# ----------------------------------------------------------------------------------
class _EventFunction:
    """``q(tau)`` with ``q > 0`` inside the phase; the phase ends at its first zero."""

    def q_dq(self, tau):  # -> (q, dq) arrays
        raise NotImplementedError

    def q_scalar(self, tau: float) -> float:
        return float(self.q_dq(np.array([tau]))[0][0])

    def bound2(self, tau_max: float) -> float:  # bound of |q''|
        raise NotImplementedError

    def bound3(self, tau_max: float) -> float:  # bound of |q'''|
        raise NotImplementedError


class _SlipEvent(_EventFunction):
    """``q = s u'``."""

    def __init__(self, piece: _SlipPiece):
        self.p = piece

    def q_dq(self, tau):
        _, v, a = self.p.derivs(tau, 2)
        s = self.p.s
        return s * v, s * a

    def q_scalar(self, tau):
        return self.p.s * self.p.deriv_scalar(tau, 1)

    def taylor0(self):
        d = self.p.derivs(np.array([0.0]), 3)
        s = self.p.s
        return s * d[2][0], s * d[3][0], None  # q'(0), q''(0)

    def bound2(self, tau_max):
        return self.p.bound(3, tau_max)

    def bound3(self, tau_max):
        return self.p.bound(4, tau_max)


class _StickEvent(_EventFunction):
    """``q = mu_s N - |k u_s + M eta''|``."""

    def __init__(self, piece: _StickPiece):
        self.p = piece
        cst = piece.cst
        self.FmuS = cst.FmuS_hold
        self.b2 = cst.M * float(np.sum(cst.Fj * cst.w**2))
        self.b3 = cst.M * float(np.sum(cst.Fj * cst.w**3))

    def q_dq(self, tau):
        h = self.p.hold(tau)
        dh = self.p.hold_rate(tau)
        sg = np.where(h >= 0.0, 1.0, -1.0)
        return self.FmuS - np.abs(h), -sg * dh

    def q_scalar(self, tau):
        return self.FmuS - abs(self.p.cst.hold_scalar(self.p.us, self.p.t0 + tau))

    def taylor0(self):
        q, dq = self.q_dq(np.array([0.0]))
        h = float(self.p.hold(np.array([0.0]))[0])
        cst = self.p.cst
        sg = 1.0 if h >= 0 else -1.0
        d2 = sg * cst.M * float(np.sum(cst.Fj * cst.w**2 * np.sin(cst.w * self.p.t0 + cst.phi)))
        return float(dq[0]), d2, None  # q'(0), q''(0)

    def bound2(self, tau_max):
        return self.b2

    def bound3(self, tau_max):
        return self.b3


def _polish(ev: _EventFunction, a: float, b: float) -> float:
    fa, fb = ev.q_scalar(a), ev.q_scalar(b)
    if fb == 0.0:
        return b
    if fa * fb > 0.0:  # cannot happen for a certified bracket; be safe
        return b
    return brentq(ev.q_scalar, a, b, xtol=1e-300, rtol=4 * _EPS, maxiter=200)


def _resolve_cell(ev, a, b, qa, qb, dqa, dqb, B2, B3, depth):
    """First zero of ``q`` in ``(a, b]`` given ``qa > 0``, or ``None`` (certified)."""
    h = b - a
    lin = B2 * h * h / 8.0
    mono = dqa * dqb > 0.0 and min(abs(dqa), abs(dqb)) > B3 * h * h / 8.0
    if qb <= 0.0:
        if mono:
            return _polish(ev, a, b)
    else:
        if min(qa, qb) > lin or mono:
            return None
    if depth > 60 or h <= 4.0 * _EPS * max(abs(a), abs(b), 1e-300):
        # machine resolution: a double zero (touch) or a root at b
        return b if qb <= 0.0 else (a + b) / 2.0 if min(qa, qb) <= 0.0 else None
    m = 0.5 * (a + b)
    qm, dqm = (float(x[0]) for x in ev.q_dq(np.array([m])))
    if qm <= 0.0:
        r = _resolve_cell(ev, a, m, qa, qm, dqa, dqm, B2, B3, depth + 1)
        return r if r is not None else _polish(ev, a, m) if qa > 0 else m
    r = _resolve_cell(ev, a, m, qa, qm, dqa, dqm, B2, B3, depth + 1)
    if r is not None:
        return r
    return _resolve_cell(ev, m, b, qm, qb, dqm, dqb, B2, B3, depth + 1)


def _start_offset(ev, h, tau_max):
    """For ``q(0) = 0`` with ``q`` growing: a ``tau_eps > 0`` with ``q > 0`` on ``(0, tau_eps]``."""
    d1, d2, _ = ev.taylor0()
    B2 = ev.bound2(h)
    # a first derivative at rounding level (mu_s == mu_k: the slip starts with zero
    # acceleration) is zero: the second derivative decides
    if abs(d1) <= 64.0 * _EPS * max(B2 * h, abs(d2) * h):
        d1 = 0.0
    if d1 > 0.0:
        return min(h, d1 / B2 if B2 > 0 else h, tau_max)
    if d1 == 0.0 and d2 > 0.0:
        B3 = ev.bound3(h)
        return min(h, 1.5 * d2 / B3 if B3 > 0 else h, tau_max)
    return None  # q does not grow: the phase ends at once


def _first_zero(ev: _EventFunction, h: float, tau_max: float, q0_is_zero: bool, chunk: int):
    """First zero of ``q`` in ``(0, tau_max]``; ``None`` if there is none (certified)."""
    lo = 0.0
    if q0_is_zero:
        eps0 = _start_offset(ev, h, tau_max)
        if eps0 is None:
            return 0.0
        lo = eps0
        q_lo = ev.q_scalar(lo)
        if q_lo <= 0.0:  # not expected: Taylor bound guarantees q(eps0) > 0
            return _polish(ev, 0.5 * lo, lo) if ev.q_scalar(0.5 * lo) > 0 else lo
    while lo < tau_max:
        hi = min(lo + chunk * h, tau_max)
        n = max(1, int(math.ceil((hi - lo) / h - 1e-9)))
        grid = lo + ((hi - lo) / n) * _ARANGE[: n + 1]
        grid[-1] = hi
        q, dq = ev.q_dq(grid)
        if q[0] <= 0.0:  # only at the very start of a phase entered at its boundary
            return lo
        B2 = ev.bound2(hi)
        B3 = ev.bound3(hi)
        hc = grid[1] - grid[0]
        qa, qb = q[:-1], q[1:]
        dqa, dqb = dq[:-1], dq[1:]
        safe = (qb > 0.0) & (
            (np.minimum(qa, qb) > B2 * hc * hc / 8.0)
            | ((dqa * dqb > 0.0) & (np.minimum(np.abs(dqa), np.abs(dqb)) > B3 * hc * hc / 8.0))
        )
        for i in np.flatnonzero(~safe):
            r = _resolve_cell(ev, grid[i], grid[i + 1], qa[i], qb[i], dqa[i], dqb[i], B2, B3, 0)
            if r is not None:
                return r
        lo = hi
    return None


# ----------------------------------------------------------------------------------
# the trajectory
# ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class Events:
    """The events of a trajectory (arrays of equal length).

    Attributes
    ----------
    t : ndarray
        Event times (s).
    kind : tuple of str
        ``"stick"`` (slip ended, motion sticks), ``"reversal"`` (slip ended, slips the
        other way), ``"breakaway"`` (stick ended).
    u : ndarray
        Displacement ``u`` at the event (m).
    phase_after : ndarray of int
        Phase label after the event (``0`` stick, ``+1`` / ``-1`` slip).
    """

    t: np.ndarray
    kind: tuple
    u: np.ndarray
    phase_after: np.ndarray

    def __len__(self):
        return len(self.t)


@dataclass(frozen=True)
class TrajectoryState:
    """Dense output of a trajectory at sample times ``t`` (all arrays, SI units).

    Attributes
    ----------
    t : time (s); u, v, a : ``u, u', u''`` (m, m/s, m/s^2); z_acc : suspended-mass
    acceleration ``z'' = u'' + eta''`` (m/s^2); F : friction force (N);
    dQ : dynamic wheel-rail contact force ``m eta'' + M z''`` (N);
    phase : ``0`` stick, ``+1``/``-1`` slip; eta, eta_ddot : track (m, m/s^2).
    """

    t: np.ndarray
    u: np.ndarray
    v: np.ndarray
    a: np.ndarray
    z_acc: np.ndarray
    F: np.ndarray
    dQ: np.ndarray
    phase: np.ndarray
    eta: np.ndarray
    eta_ddot: np.ndarray


@dataclass(frozen=True)
class Trajectory:
    """Result of :func:`simulate`: segments, events and dense evaluation.

    Attributes
    ----------
    model, track : the inputs.
    t0, t_end : float
        Time span simulated (s).
    seg_t0, seg_t1 : ndarray
        Start and end of each segment (s).
    seg_phase : ndarray of int
        Phase of each segment: ``0`` stick, ``+1`` slip with ``u' > 0``, ``-1``.
    seg_u0, seg_v0 : ndarray
        State at each segment's start.
    events : Events
        The switching events in time order.
    stopped : bool
        ``True`` when the motion has come to rest for good: the last segment is a
        stick that provably never ends (``k |u_s| + max |M eta''| < mu_s N``).
    stop_time : float or None
        Start of that final stick (s), or ``None``.
    final_u, final_v : float
        State at ``t_end`` (m, m/s).
    """

    model: Oscillator
    track: Track
    t0: float
    t_end: float
    seg_t0: np.ndarray
    seg_t1: np.ndarray
    seg_phase: np.ndarray
    seg_u0: np.ndarray
    seg_v0: np.ndarray
    events: Events
    stopped: bool
    stop_time: float | None
    final_u: float
    final_v: float
    _pieces: tuple = field(repr=False, default=())

    @property
    def n_events(self) -> int:
        return len(self.events)

    def segment_index(self, t) -> np.ndarray:
        """Index of the segment containing each time in ``t``."""
        t = np.asarray(t, dtype=float)
        if np.any(t < self.t0 - 1e-12 * max(1.0, abs(self.t0))) or np.any(
            t > self.t_end + 1e-12 * max(1.0, abs(self.t_end))
        ):
            raise ValidationError("t", "outside", f"must lie in [{self.t0}, {self.t_end}] s")
        idx = np.searchsorted(self.seg_t1, t, side="left")
        return np.clip(idx, 0, len(self.seg_t0) - 1)

    def evaluate(self, t) -> TrajectoryState:
        """Dense output at the times ``t`` (s): see :class:`TrajectoryState`.

        Uses the closed form of each segment, so the values are exact up to rounding
        (no interpolation), and the friction force keeps its true jumps.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        idx = self.segment_index(t)
        cst = self._pieces[0].cst
        u = np.empty_like(t)
        v = np.zeros_like(t)
        a = np.zeros_like(t)
        F = np.empty_like(t)
        ph = self.seg_phase[idx].astype(int)
        for j in sorted(set(idx.tolist())):  # not np.unique: it imports numpy.ma
            sel = idx == j
            piece = self._pieces[j]
            if isinstance(piece, _StickPiece):
                u[sel] = piece.us
                F[sel] = -cst.hold_force(piece.us, t[sel])
            else:
                uu, vv, aa = piece.derivs(t[sel] - piece.t0, 2)
                u[sel], v[sel], a[sel] = uu, vv, aa
                F[sel] = piece.s * cst.FmuK
        edd = cst.eta_ddot(t)
        z_acc = a + edd
        dQ = self.model.m * edd + self.model.M * z_acc
        eta = self.track.eta(t)
        return TrajectoryState(t, u, v, a, z_acc, F, dQ, ph, eta, edd)

    def sample(self, dt: float | None = None, n: int | None = None, include_events: bool = True):
        """Dense output on a uniform grid (step ``dt`` s or ``n`` points), plus the
        instants just before and after every event when ``include_events``."""
        if n is None:
            if dt is None:
                dt = (self.t_end - self.t0) / 2000.0
            if not (dt > 0 and math.isfinite(dt)):
                raise ValidationError("dt", dt, "must be a positive finite time step (s)")
            n = int(math.floor((self.t_end - self.t0) / dt)) + 1
        t = np.linspace(self.t0, self.t_end, max(int(n), 2))
        if include_events and len(self.seg_t0) > 1:
            ends = self.seg_t1[:-1]
            t = np.union1d(t, ends)
        return self.evaluate(t)


def _hold_is_permanent(cst: _Constants, us: float) -> bool:
    return abs(cst.k * us) + cst.inertia_max < cst.FmuS * (1.0 - 1e-12)


def initial_phase(model: Oscillator, track: Track, t0: float, u0: float, v0: float) -> int:
    """Phase entered from ``(u0, v0)`` at ``t0``: slip in ``sign(v0)`` if moving, else
    stick if ``|k u0 + M eta''(t0)| < mu_s N``, else slip in ``sign(-(k u0 + M eta''))``."""
    cst = _Constants(model, track)
    return _phase_from_rest(cst, t0, u0, v0)


def _phase_from_rest(cst: _Constants, t0, u0, v0) -> int:
    if v0 > 0:
        return SLIP_POS
    if v0 < 0:
        return SLIP_NEG
    h = cst.hold_scalar(float(u0), float(t0))
    if abs(h) < cst.FmuS_hold:
        return STICK
    if abs(h) == cst.FmuS_hold:
        # on the boundary: sticks only if |h| is decreasing
        rate = float(cst.M * cst.eta_dddot(t0))
        if h * rate < 0:
            return STICK
    return SLIP_POS if h < 0 else SLIP_NEG


def simulate(
    model: Oscillator,
    track: Track,
    duration: float,
    *,
    u0: float = 0.0,
    v0: float = 0.0,
    t0: float = 0.0,
    options: SolverOptions | None = None,
) -> Trajectory:
    """Integrate the motion exactly from ``(u0, v0)`` at ``t0`` over ``duration`` seconds.

    Parameters
    ----------
    model : Oscillator
    track : Track
        Track irregularity ``eta(t)`` (flat for free vibration).
    duration : float
        Length of the time span (s), > 0.
    u0, v0 : float
        Initial deflection ``u = z - eta`` (m) and its rate (m/s).
    t0 : float
        Initial time (s).
    options : SolverOptions, optional

    Returns
    -------
    Trajectory
        Segments, events, dense evaluation; ``stopped`` when the motion provably
        stays stuck for ever.

    Raises
    ------
    ValidationError
        For a non-positive or non-finite duration or non-finite initial state.
    SolverError
        ``"max_events"`` when more than ``options.max_events`` events occur.
    """
    opts = options or SolverOptions()
    if not isinstance(model, Oscillator):
        raise ValidationError("model", model, "must be an hbfric.Oscillator")
    if not isinstance(track, Track):
        raise ValidationError("track", track, "must be an hbfric.Track")
    for name, val in (("duration", duration), ("u0", u0), ("v0", v0), ("t0", t0)):
        _finite(name, val)
    if not duration > 0:
        raise ValidationError("duration", duration, "must be > 0 s")
    t0, u0, v0 = float(t0), float(u0), float(v0)
    t_end = t0 + float(duration)
    cst = _Constants(model, track)
    h = 2.0 * math.pi / cst.w_max / opts.cells_per_period

    seg_t0, seg_t1, seg_ph, seg_u0, seg_v0, pieces = [], [], [], [], [], []
    ev_t, ev_kind, ev_u, ev_ph = [], [], [], []
    t, u, v = t0, u0, v0
    phase = _phase_from_rest(cst, t, u, v)
    stopped, stop_time = False, None
    final_u, final_v = u, v
    same_instant = 0
    while True:
        if phase == STICK:
            piece = _StickPiece(cst, t, u)
            if _hold_is_permanent(cst, u):
                tau = None
            else:
                ev = _StickEvent(piece)
                q0 = float(ev.q_dq(np.array([0.0]))[0][0])
                tau = _first_zero(ev, h, t_end - t, q0 <= 0.0, opts.chunk_cells)
            seg_t0.append(t)
            seg_ph.append(STICK)
            seg_u0.append(u)
            seg_v0.append(0.0)
            pieces.append(piece)
            if tau is None:
                seg_t1.append(t_end)
                if _hold_is_permanent(cst, u):
                    stopped, stop_time = True, t
                final_u, final_v = u, 0.0
                break
            t_new = t + tau
            seg_t1.append(t_new)
            hb = cst.hold_scalar(u, t_new)
            phase = SLIP_POS if hb < 0 else SLIP_NEG
            ev_t.append(t_new)
            ev_kind.append(EV_BREAKAWAY)
            ev_u.append(u)
            ev_ph.append(phase)
            t, v = t_new, 0.0
        else:
            piece = _SlipPiece(cst, t, u, v, phase)
            ev = _SlipEvent(piece)
            tau = _first_zero(ev, h, t_end - t, v == 0.0, opts.chunk_cells)
            seg_t0.append(t)
            seg_ph.append(phase)
            seg_u0.append(u)
            seg_v0.append(v)
            pieces.append(piece)
            if tau is None:
                seg_t1.append(t_end)
                uu, vv = piece.derivs(np.array([t_end - t]), 1)
                final_u, final_v = float(uu[0]), float(vv[0])
                break
            t_new = t + tau
            seg_t1.append(t_new)
            u = float(piece.derivs(np.array([tau]), 0)[0][0])
            v = 0.0
            new_phase = _phase_from_rest(cst, t_new, u, 0.0)
            if new_phase == phase:
                # a touch of u' = 0 without sticking (mu_s == mu_k boundary): continue
                new_phase = phase
            kind = EV_STICK if new_phase == STICK else EV_REVERSAL
            ev_t.append(t_new)
            ev_kind.append(kind)
            ev_u.append(u)
            ev_ph.append(new_phase)
            t, phase = t_new, new_phase
        if len(ev_t) >= 2 and ev_t[-1] == ev_t[-2]:
            same_instant += 1
            if same_instant > 16:
                raise SolverError(
                    "zeno",
                    f"{same_instant} events at the same instant t = {t:.17g} s (u = {u:.6g} m): the switching "
                    f"does not resolve (a degenerate stick/slip boundary); reached {len(ev_t)} events",
                    reached={"t": t, "u": u, "n_events": len(ev_t)},
                )
        else:
            same_instant = 0
        if len(ev_t) > opts.max_events:
            raise SolverError(
                "max_events",
                f"more than {opts.max_events} events before t = {t:.6g} s "
                f"(of {t0:.6g}..{t_end:.6g} s); raise SolverOptions.max_events",
                reached={"t": t, "u": u, "n_events": len(ev_t)},
            )
        if t >= t_end:
            # the event fell on the end of the span
            if seg_t1[-1] < t_end:
                continue
            final_u, final_v = u, v
            # close with a zero-length segment of the new phase for evaluation
            if phase == STICK:
                pieces.append(_StickPiece(cst, t, u))
            else:
                pieces.append(_SlipPiece(cst, t, u, 0.0, phase))
            seg_t0.append(t)
            seg_t1.append(t_end)
            seg_ph.append(phase)
            seg_u0.append(u)
            seg_v0.append(0.0)
            break
    events = Events(
        np.array(ev_t, dtype=float), tuple(ev_kind), np.array(ev_u, dtype=float), np.array(ev_ph, dtype=int)
    )
    return Trajectory(
        model=model,
        track=track,
        t0=t0,
        t_end=t_end,
        seg_t0=np.array(seg_t0),
        seg_t1=np.array(seg_t1),
        seg_phase=np.array(seg_ph, dtype=int),
        seg_u0=np.array(seg_u0),
        seg_v0=np.array(seg_v0),
        events=events,
        stopped=stopped,
        stop_time=stop_time,
        final_u=final_u,
        final_v=final_v,
        _pieces=tuple(pieces),
    )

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

Events: the phase ends are the first zeros of the event functions ``q = s u'`` (slip)
and ``q = mu_s N - |k u_s + M eta''|`` (stick), found by the certified search of
:mod:`hbfric.timedomain.roots` with the bounds of ``|q''|`` and ``|q'''|`` that the closed
form gives, on a grid of ``cells_per_period`` cells per shortest period. The switching
rules and the bookkeeping are the driver's (:mod:`hbfric.timedomain.driver`); this
module is its closed-form phase integrator (:class:`ClosedForm`), and :func:`simulate`
runs the two.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass

import numpy as np

from ..errors import ValidationError
from ..model import Oscillator, Track, finite_real
from . import driver
from .driver import STICK, PhaseEnd, Trajectory
from .roots import EventFunction, first_zero

__all__ = ["SolverOptions", "ClosedForm", "simulate", "initial_phase"]

_EPS = np.finfo(float).eps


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


class SlipConstants:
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
        self.Fj = self.a * self.w**2  # -eta'' = sum F_j sin(w_j t + phi_j), the slip's forcing
        wmax = max([self.w0] + list(self.w))
        self.w_max = wmax
        self.inertia_max = track.max_inertia_force(M)

    def eta_ddot(self, t):
        """``eta''(t)`` on an array (m/s^2), :meth:`hbfric.model.Track.displacement`."""
        return self.track.displacement(np.asarray(t, dtype=float), 2)

    def eta_dddot(self, t):
        """``eta'''(t)`` (m/s^3): an array for an array, a float for a float."""
        return self.track.displacement(t, 3)

    def hold_force(self, u, t):
        """``h = k u + M eta''(t)``: a stuck state needs ``F = -h``."""
        return self.k * u + self.M * self.eta_ddot(t)

    def hold_scalar(self, u: float, t: float) -> float:
        """:meth:`hold_force` for one time, from the track's scalar sum (the one every
        decision uses: stick or slip, breakaway instant, breakaway direction), so that
        they agree to the last bit."""
        return self.k * u + self.M * self.track.displacement(float(t), 2)


class SlipPiece:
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

    def __init__(self, cst: SlipConstants, t0: float, u0: float, v0: float, s: int):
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

    def state(self, t, eta_ddot):
        """``(u, u', u'', F)`` at the absolute times ``t`` (``F = s mu_k N``)."""
        u, v, a = self.derivs(np.asarray(t, dtype=float) - self.t0, 2)
        return u, v, a, np.full(np.shape(u), self.s * self.cst.FmuK)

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

    def __init__(self, cst: SlipConstants, t0: float, us: float):
        self.cst, self.t0, self.us = cst, t0, us

    def state(self, t, eta_ddot):
        """``(u, u', u'', F)`` at the absolute times ``t`` with ``eta''(t)`` given."""
        n = np.shape(t)
        return (np.full(n, self.us), np.zeros(n), np.zeros(n),
                -(self.cst.k * self.us + self.cst.M * np.asarray(eta_ddot)))

    def hold(self, tau):
        return self.cst.hold_force(self.us, self.t0 + np.asarray(tau, dtype=float))

    def hold_rate(self, tau):
        return self.cst.M * self.cst.eta_dddot(self.t0 + np.asarray(tau, dtype=float))


class _SlipEvent(EventFunction):
    """``q = s u'``."""

    def __init__(self, piece: SlipPiece):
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


class _StickEvent(EventFunction):
    """``q = mu_s N - |k u_s + M eta''|``."""

    def __init__(self, piece: _StickPiece):
        self.p = piece
        cst = piece.cst
        self.FmuS = cst.FmuS_hold
        # |q''| <= M max|eta^(4)|, |q^(3)| <= M max|eta^(5)|
        self.b2 = cst.M * cst.track.max_displacement(4)
        self.b3 = cst.M * cst.track.max_displacement(5)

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
        # q = mu_s N - sg h, and h'' = M eta^(4) while h keeps its sign
        d2 = -sg * cst.M * cst.track.displacement(float(self.p.t0), 4)
        return float(dq[0]), d2, None  # q'(0), q''(0)

    def bound2(self, tau_max):
        return self.b2

    def bound3(self, tau_max):
        return self.b3





# ----------------------------------------------------------------------------------
# the phase integrator of the driver
# ----------------------------------------------------------------------------------
class ClosedForm:
    """The closed-form phase integrator of :func:`hbfric.timedomain.driver.run`.

    A slip is a :class:`SlipPiece` ended at the certified first zero of ``s u'``; a stick
    a :class:`_StickPiece` ended at the certified first ``|k u_s + M eta''| = mu_s N``.
    The grid of the zero search has ``options.cells_per_period`` cells per shortest
    period (of ``omega0`` and of every track component).
    """

    rhs_evaluations = 0  # a closed form evaluates no right-hand side

    def __init__(self, model: Oscillator, track: Track, options: SolverOptions):
        self.model, self.track, self.options = model, track, options
        self.cst = SlipConstants(model, track)
        self.excitation = self.cst
        self.static_limit = self.cst.FmuS_hold
        self.h = 2.0 * math.pi / self.cst.w_max / options.cells_per_period

    def hold(self, u: float, t: float) -> float:
        return self.cst.hold_scalar(u, t)

    def hold_rate(self, t: float) -> float:
        return self.cst.M * self.cst.eta_dddot(float(t))

    def permanent(self, u: float) -> bool:
        """``k |u| + max |M eta''| < mu_s N``: the stick never ends."""
        cst = self.cst
        return abs(cst.k * u) + cst.inertia_max < cst.FmuS * (1.0 - 1e-12)

    def stick(self, t: float, u: float, t_end: float) -> PhaseEnd:
        piece = _StickPiece(self.cst, t, u)
        ev = _StickEvent(piece)
        q0 = float(ev.q_dq(np.array([0.0]))[0][0])
        tau = first_zero(ev, self.h, t_end - t, q0 <= 0.0, self.options.chunk_cells)
        return PhaseEnd(None if tau is None else t + tau, u, 0.0, piece)

    def slip(self, t: float, u: float, v: float, s: int, t_end: float) -> PhaseEnd:
        piece = SlipPiece(self.cst, t, u, v, int(s))
        tau = first_zero(_SlipEvent(piece), self.h, t_end - t, v == 0.0, self.options.chunk_cells)
        if tau is None:
            uu, vv = piece.derivs(np.array([t_end - t]), 1)
            return PhaseEnd(None, float(uu[0]), float(vv[0]), piece)
        return PhaseEnd(t + tau, float(piece.derivs(np.array([tau]), 0)[0][0]), 0.0, piece)

    def rest_piece(self, t: float, u: float, phase: int):
        return _StickPiece(self.cst, t, u) if phase == STICK else SlipPiece(self.cst, t, u, 0.0, int(phase))


def initial_phase(model: Oscillator, track: Track, t0: float, u0: float, v0: float) -> int:
    """Phase entered from ``(u0, v0)`` at ``t0``: slip in ``sign(v0)`` if moving, else
    stick if ``|k u0 + M eta''(t0)| < mu_s N``, else slip in ``sign(-(k u0 + M eta''))``
    (:func:`hbfric.timedomain.driver.decide`)."""
    return driver._enter(ClosedForm(model, track, SolverOptions()), float(t0), float(u0), float(v0))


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
        ``"max_events"`` when more than ``options.max_events`` events occur; ``"zeno"``
        when the events accumulate at one instant.
    """
    opts = options or SolverOptions()
    if not isinstance(model, Oscillator):
        raise ValidationError("model", model, "must be an hbfric.Oscillator")
    if not isinstance(track, Track):
        raise ValidationError("track", track, "must be an hbfric.Track")
    for name, val in (("duration", duration), ("u0", u0), ("v0", v0), ("t0", t0)):
        finite_real(name, val)
    if not duration > 0:
        raise ValidationError("duration", duration, "must be > 0 s")
    t0 = float(t0)
    return driver.run(ClosedForm(model, track, opts), t0, float(u0), float(v0), t0 + float(duration),
                      opts.max_events)

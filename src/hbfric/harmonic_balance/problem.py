"""The harmonic balances as problems ``R(z; p) = 0``: the public interface of continuation.

A continuation (or any other driver: a parameter study, an optimiser) follows the zeros
of a residual ``R(z; p)`` in unknowns ``z`` and a parameter vector ``p`` that a track
determines. This module states both balances of the subpackage in that form, with the
exact Jacobians (casadi) and the record of a point as a
:class:`~hbfric.solution.PeriodicSolution`:

- :class:`EventBalance` -- the event-based balance of one :class:`~hbfric.solution.Topology`
  (:mod:`.events`): ``z`` are the event unknowns, ``R`` the event conditions after the
  exact elimination of the harmonics;
- :class:`DLFTBalance` -- the DLFT (:mod:`.dlft`): ``z`` are the harmonics of ``x``,
  ``R`` the balance of every harmonic.

Units. Everything in ``z``, ``p`` and ``R`` is non-dimensional (:mod:`.nondim`):
instants in rad of ``tau = omega_base t`` (``omega_base = omega / k``), displacements in
units of the lock zone ``z_l = mu_s N / k``, forces in units of ``mu_s N``. A track maps
to ``p`` through :meth:`parameters`; ``dp/dlambda`` of a continuation parameter
``lambda`` is the caller's (the chain rule on :meth:`jacobian`'s ``J_p``).

A problem is built for one structure (model, topology or harmonic count, the excitation
orders of a base track): its casadi graph is compiled once and cached, and every track
passed to :meth:`parameters` must have the same excitation orders.
"""

from __future__ import annotations

import numpy as np

from ..errors import ValidationError
from ..model import Oscillator, Track
from ..solution import EventKind, PeriodicSolution, Status, Topology
from . import dlft as _dlft
from . import events as _ev
from .dlft import DLFTOptions
from .events import HBOptions, NewtonResult
from .nondim import NonDim, g, nondimensional

__all__ = ["DLFTBalance", "EventBalance"]


def _orders(model: Oscillator, track: Track, k: int, harmonics: int) -> tuple:
    """The excitation orders of ``track`` at the base frequency ``omega / k``, refused
    when the balance's ``harmonics`` do not reach the highest of them."""
    orders = tuple(nondimensional(model, track, k).p)
    if max(orders) > harmonics:
        raise ValidationError("harmonics", harmonics, f"must be >= the highest excitation order {max(orders)}")
    return orders


class EventBalance:
    """The event-based balance of one topology, ``R(z; p) = 0``.

    The unknowns ``z`` follow ``topology.events``: a reversal contributes its instant
    ``tau_e`` (rad), a stick its start ``tau_a``, end ``tau_b`` (rad) and stuck
    displacement ``x_s`` (units of ``z_l``); the locked state has the one unknown ``x_s``
    and no residual. The residual has one equation per unknown::

        reversal:  x'(tau_e) = 0,
        stick:     x'(tau_a) = 0,   x(tau_a) - x_s = 0,   g(tau_b) - x_s - s_next = 0,

    with ``x(tau)`` the balanced response of the piecewise friction force the events
    define (every harmonic ``n <= H`` balanced exactly, the harmonics above ``H`` in
    closed form when ``options.tail``; :mod:`.events`). The parameter vector is
    ``p = [Omega^2, 2 zeta Omega, r, alpha_1, beta_1, ...]`` (:attr:`NonDim.vector`).

    Parameters
    ----------
    model : Oscillator
    topology : Topology
    options : HBOptions
        ``harmonics``, ``tail``, ``tol``, ``max_iter``, ``jit``, ``period_multiple``.
    base : Track
        Fixes the excitation orders (multiples of ``omega_base``) of the problem.
    """

    def __init__(self, model: Oscillator, topology: Topology, options: HBOptions, base: Track):
        if not isinstance(options, HBOptions):
            raise ValidationError("options", options, "must be an HBOptions")
        if not isinstance(topology, Topology):
            raise ValidationError("topology", topology, "must be an hbfric.solution.Topology")
        self.model = model
        self.topology = topology
        self.options = options
        self.period_multiple = options.period_multiple
        self.orders = _orders(model, base, self.period_multiple, options.harmonics)
        #: seconds spent building casadi graphs for this problem (0 when cached)
        self.build_time_s = 0.0
        self._funs = None

    # -- structure ------------------------------------------------------------------
    @property
    def n_unknowns(self) -> int:
        """Size of ``z`` (:func:`~hbfric.harmonic_balance.n_unknowns`)."""
        return _ev.n_unknowns(self.topology)

    @property
    def n_parameters(self) -> int:
        """Size of ``p``: ``3 + 2 x`` (excitation orders)."""
        return 3 + 2 * len(self.orders)

    def functions(self):
        """The compiled casadi functions ``(z, p) -> (R, J_z)``, ``-> R``, ``-> (R, J_z,
        J_p)`` (built once per structure and cached)."""
        if self._funs is None:
            key = (self.topology, int(self.options.harmonics), self.orders, bool(self.options.tail),
                   bool(self.options.jit))
            self.build_time_s += _ev.build_time(*key)
            self._funs = _ev._compiled(*key)[0]
        return self._funs

    # -- parameters -----------------------------------------------------------------
    def parameters(self, track: Track) -> np.ndarray:
        """``p`` of ``track`` (:attr:`NonDim.vector`).

        Raises
        ------
        ValidationError
            When ``track`` has other excitation orders than the problem's base track.
        """
        nd = nondimensional(self.model, track, self.period_multiple)
        if tuple(nd.p) != self.orders:
            raise ValidationError("track", track.as_list(), f"must have the excitation orders {self.orders} "
                                  f"of the problem (has {tuple(nd.p)})")
        return nd.vector

    def nondim(self, p) -> NonDim:
        """The non-dimensional parameters of ``p``."""
        return NonDim.from_vector(p, self.orders, self.period_multiple)

    def forcing(self, tau, p, derivative: int = 0) -> np.ndarray:
        """``g^(derivative)(tau)`` under ``p`` (units of ``mu_s N``)."""
        return g(tau, self.nondim(p), derivative)

    # -- residual and Jacobians ---------------------------------------------------------
    def residual(self, z, p) -> np.ndarray:
        """``R(z; p)`` (the event conditions of the class docstring)."""
        if self.topology.locked:
            return np.zeros(0)
        return np.asarray(self.functions()[1](np.asarray(z, float), np.asarray(p, float)), float).ravel()

    def jacobian(self, z, p):
        """``(J_z, J_p) = (dR/dz, dR/dp)`` at ``(z, p)``, exact (casadi AD through the
        elimination and the closed-form tail)."""
        _, Jz, Jp = self.residual_and_jacobian(z, p)
        return Jz, Jp

    def residual_and_jacobian(self, z, p):
        """``(R, J_z, J_p)`` in one evaluation."""
        if self.topology.locked:
            return np.zeros(0), np.zeros((0, 1)), np.zeros((0, self.n_parameters))
        r, Jz, Jp = self.functions()[2](np.asarray(z, float), np.asarray(p, float))
        return np.asarray(r, float).ravel(), np.asarray(Jz, float), np.asarray(Jp, float)

    def rounding_scale(self, z, p) -> float:
        """The residual's rounding scale in units of eps (``nan`` for events that span
        more than one period): a residual below ``tol`` times it is at the floor double
        precision allows (:func:`hbfric.harmonic_balance.events.rounding_scale`)."""
        return _ev.rounding_scale(self.topology, z, self.nondim(p), self.options.harmonics)

    def newton(self, z0, p, max_iter: int | None = None) -> NewtonResult:
        """Damped Newton on ``R(z; p) = 0`` from ``z0`` at fixed ``p`` (to ``options.tol``
        or the rounding floor; :func:`hbfric.harmonic_balance.events.newton`)."""
        if self.topology.locked:
            return NewtonResult(np.array(z0, dtype=float), 0.0, 0, 0, True, "locked")
        n = self.options.max_iter if max_iter is None else int(max_iter)
        return _ev.newton(self.functions(), z0, np.asarray(p, float), self.options.tol, n,
                          floor=lambda zv: self.rounding_scale(zv, p))

    # -- the response and its checks ----------------------------------------------------
    def ordered(self, z, p) -> bool:
        """The events of ``z`` lie in order within one period (no piece of negative length)."""
        return self.topology.locked or _ev._ordered(self.topology, z, self.nondim(p))

    def response(self, z, p):
        """The balanced response ``x^(d)(tau)`` of ``z`` as a callable ``(tau, d)``
        (``d`` = 0, 1, 2; numpy, many ``tau`` at once); ``None`` for the locked state.
        A stick of negative length is evaluated as one of zero length."""
        if self.topology.locked:
            return None
        zc = np.array(z, float)
        for kind, _, j in _ev._pieces(self.topology, list(zc), 0.0).table:
            if kind is EventKind.STICK:
                zc[j + 1] = max(zc[j + 1], zc[j])
        return _ev._Evaluator(self.options.harmonics, self.topology, zc, self.nondim(p), self.options.tail)

    def monitors(self, z, p, response=None) -> np.ndarray:
        """One value per event whose sign change is a change of topology: a stick's
        length ``tau_b - tau_a`` (rad; < 0 once the stick has vanished) and, at a
        reversal, ``|x - g| - 1`` (the holding force over ``mu_s N`` minus one; < 0 once
        the motion would stick there).

        ``response`` (optional) is :meth:`response` of the same ``(z, p)``, already
        evaluated by the caller; it is built here when not given."""
        ev = response
        out = []
        for kind, _, j in _ev._pieces(self.topology, [float(v) for v in z], 0.0).table:
            if kind is EventKind.STICK:
                out.append(float(z[j + 1] - z[j]))
            else:
                ev = ev or self.response(z, p)
                x = float(ev(np.array([z[j]]), 0)[0])
                out.append(abs(x - float(self.forcing(z[j], p))) - 1.0)
        return np.array(out)

    def slip_lengths(self, z) -> np.ndarray:
        """The length (rad) of every slip piece of ``z``, in topology order: from each
        reversal or breakaway to the next event (the last one to ``tau_0 + 2 pi``).
        A negative length means that two events have crossed (the slip has vanished).
        Empty for the locked state."""
        if self.topology.locked:
            return np.zeros(0)
        pc = _ev._pieces(self.topology, [float(v) for v in z], 0.0)
        return np.array([b1 - b0 for b0, b1, st in zip(pc.bounds, pc.bounds[1:], pc.stick) if not st], dtype=float)

    def violations(self, z, p) -> tuple:
        """The assumptions of the topology that ``z`` violates (empty if none;
        :func:`~hbfric.harmonic_balance.check_solution`, checked on the events)."""
        return _ev.check_solution(self.topology, z, self.nondim(p), self.options.harmonics, self.options.tail)

    # -- the record -----------------------------------------------------------------
    def solution(self, z, track: Track, *, residual: float = 0.0, iterations: int = 0, evaluations: int = 0,
                 converged: bool = True, message: str = "converged", solve_time_s: float = 0.0) -> PeriodicSolution:
        """The :class:`PeriodicSolution` of the balanced ``z`` under ``track``: consistency
        (with ``options.check_consistency``), metrics (:func:`~hbfric.harmonic_balance.orbit_metrics`)
        and the exact Floquet analysis at its events. ``converged=False`` records a
        failed solve (NOT_CONVERGED, no metrics)."""
        self.parameters(track)  # the same structure
        nd = nondimensional(self.model, track, self.period_multiple)
        return _ev._finish(self.model, track, self.options, self.topology, np.asarray(z, float), nd, residual,
                           iterations, converged, message, solve_time_s, evaluations=evaluations)


class DLFTBalance:
    """The DLFT balance, ``R(z; p) = L(p) z + Lambda(z; p) - G(p) = 0``.

    ``z = [X_0, a_1, b_1, ..., a_H, b_H]`` are the harmonics of ``x = u / z_l`` (the real
    layout of :func:`hbfric.fourier.to_real`), ``Lambda`` the harmonics of the Dynamic
    Lagrangian friction force on ``N`` samples (:mod:`.dlft`). The parameter vector is
    ``p = [Omega^2, 2 zeta Omega, r, eps, G_0, G_1c, G_1s, ..., G_Hc, G_Hs]``: the linear
    part, the friction ratio, the Dynamic Lagrangian parameter and the harmonics of the
    forcing ``g`` in the real layout (units of ``mu_s N``). The problem has no topology:
    the stick/slip pattern is an outcome, and ``R`` is piecewise smooth in ``z``.

    Parameters
    ----------
    model : Oscillator
    options : DLFTOptions
    base : Track
        A period-``T`` track (the DLFT balances the base frequency ``omega``).
    """

    def __init__(self, model: Oscillator, options: DLFTOptions, base: Track):
        if not isinstance(options, DLFTOptions):
            raise ValidationError("options", options, "must be a DLFTOptions")
        self.model = model
        self.options = options
        self.orders = _orders(model, base, 1, options.harmonics)
        self.build_time_s = 0.0
        self._funs = None

    @property
    def n_unknowns(self) -> int:
        """``2 H + 1``."""
        return 2 * self.options.harmonics + 1

    @property
    def n_parameters(self) -> int:
        """``4 + 2 H + 1``."""
        return 4 + self.n_unknowns

    def functions(self):
        """The compiled casadi functions of :func:`hbfric.harmonic_balance.dlft._compiled`."""
        if self._funs is None:
            o = self.options
            self._funs, bt = _dlft._compiled(o.harmonics, o.n_samples, int(o.passes), o.formulation == "velocity",
                                             bool(o.subsample))
            self.build_time_s += bt
        return self._funs

    def parameters(self, track: Track) -> np.ndarray:
        """``p`` of ``track`` (class docstring)."""
        nd = nondimensional(self.model, track, 1)
        if tuple(nd.p) != self.orders:
            raise ValidationError("track", track.as_list(), f"must have the excitation orders {self.orders} "
                                  f"of the problem (has {tuple(nd.p)})")
        P = [nd.Omega ** 2, 2.0 * nd.zeta * nd.Omega, nd.r, self.options.epsilon]
        return np.concatenate((P, _dlft._forcing(nd, self.options.harmonics)))

    @staticmethod
    def _split(p):
        p = np.asarray(p, float)
        return p[4:], p[:4]

    def residual(self, z, p) -> np.ndarray:
        """``R(z; p)``."""
        G, P = self._split(p)
        return np.asarray(self.functions()[1](np.asarray(z, float), G, P), float).ravel()

    def jacobian(self, z, p):
        """``(J_z, J_p)``, exact for the piecewise-smooth map (casadi AD through the
        stick/slip state machine; one-sided at a switching kink)."""
        _, Jz, Jp = self.residual_and_jacobian(z, p)
        return Jz, Jp

    def residual_and_jacobian(self, z, p):
        """``(R, J_z, J_p)`` in one evaluation."""
        G, P = self._split(p)
        r, Jz, JP, JG = self.functions()[3]()(np.asarray(z, float), G, P)
        return (np.asarray(r, float).ravel(), np.asarray(Jz, float),
                np.hstack([np.asarray(JP, float), np.asarray(JG, float)]))

    def newton(self, z0, p, max_iter: int | None = None) -> NewtonResult:
        """Powell's hybrid method with the exact Jacobian, retried at ``4 eps`` on
        failure (:func:`hbfric.harmonic_balance.dlft._solve_retry`); ``max_iter`` limits
        the residual evaluations to ``max_iter (2 H + 1)``."""
        G, P = self._split(p)
        n = self.options.max_iter if max_iter is None else int(max_iter)
        z, res, count, ok, why = _dlft._solve_retry(self.functions(), np.asarray(z0, float), G, P,
                                                    self.options.tol, n)
        return NewtonResult(np.asarray(z, float), float(res), count.iterations, count.evaluations, bool(ok), why)

    def solution(self, z, track: Track, *, residual: float = 0.0, iterations: int = 0, evaluations: int = 0,
                 converged: bool = True, message: str = "converged", solve_time_s: float = 0.0) -> PeriodicSolution:
        """The :class:`PeriodicSolution` of ``z`` under ``track`` (samples, metrics,
        topology from the stick/slip pattern, Floquet analysis when converged)."""
        p = self.parameters(track)
        G, P = self._split(p)
        z = np.asarray(z, float)
        lam, alt, frac, stw, mism = [np.asarray(v, dtype=float).ravel() for v in self.functions()[2](z, G, P)]
        periodic = float(mism[0]) <= 1e-9 * max(1.0, float(np.max(np.abs(z))))
        nd = nondimensional(self.model, track, 1)
        status = Status.CONVERGED if converged else Status.NOT_CONVERGED
        return _dlft._finish(self.model, track, self.options, nd, G, z, lam, alt, frac, stw, residual,
                             _dlft._Count(iterations, evaluations), status, periodic, message, solve_time_s,
                             self.build_time_s)

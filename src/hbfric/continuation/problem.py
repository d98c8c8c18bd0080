r"""The continuation-problem protocol and its implementations.

A continuation problem is a square system ``R(z, lambda) = 0`` in the unknowns ``z``
(``n`` of them) and the parameter ``lambda`` of a :mod:`lens <hbfric.continuation.lenses>`,
with what the path following needs around it (:class:`ContinuationProblem`):

- ``jacobians(z, lam) -> (R, dR/dz, dR/dlambda)``; ``scale()`` the weights ``S`` of
  ``(z, lambda)`` in the arclength norm; ``tolerance(z, lam)`` the max-norm of ``R`` a
  corrector accepts there; ``correct(z, lam)`` Newton at fixed ``lambda``;
- ``monitors(z, lam)``: one value per event of the topology, whose sign change is a
  topology change (the event-ordering/consistency quantities);
- ``floquet(z, lam)``: the orbit's Floquet analysis, whose
  :meth:`~hbfric.stability.Floquet.test_functions` are the stability test functions;
- ``record(z, lam) -> PeriodicSolution``: the point as the one result type.

Implementations: :class:`EventHBProblem`, the event-based harmonic balance in one
topology (the unknowns are its event instants and stuck displacements), and
:class:`ShootingProblem` in :mod:`hbfric.continuation.shooting`, the exact time domain
(the unknowns are the state on a section, ``R`` the period map minus identity).

The HB problem is the public :class:`hbfric.harmonic_balance.EventBalance` of one
topology with the parameter vector of a lens (``P(lambda)``, ``dP/dlambda`` by the chain
rule on the lens's track rates).
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import Protocol, runtime_checkable

import numpy as np

from .. import stability
from ..errors import ValidationError
from ..harmonic_balance import (MAX_PERIOD_MULTIPLE, EventBalance, HBOptions, Topology, guess_from_steady_state,
                                nondimensional)
from ..model import Oscillator
from ..solution import EventKind, PeriodicSolution
from .lenses import ParameterLens

__all__ = ["ContinuationProblem", "EventHBProblem", "MAX_PERIOD_MULTIPLE", "TWO_PI"]

TWO_PI = 2.0 * math.pi


@runtime_checkable
class ContinuationProblem(Protocol):
    """What a branch of periodic solutions needs from its solver (see the module docstring)."""

    lens: ParameterLens

    def jacobians(self, z, lam): ...

    def scale(self): ...

    def tolerance(self, z, lam) -> float: ...

    def correct(self, z, lam): ...

    def monitors(self, z, lam): ...

    def floquet(self, z, lam): ...

    def record(self, z, lam) -> PeriodicSolution: ...


class Timers:
    """Wall time (s) and counts of the parts of a branch, shared by the problems of one
    branch: ``build`` (casadi graphs), ``metrics`` (the record of a point),
    ``stability`` (Floquet analyses), ``locate`` (locating stability crossings),
    ``predictor``, ``corrector``."""

    def __init__(self):
        self.build = self.metrics = self.stability = self.locate = 0.0
        self.predictor = self.corrector = self.record = 0.0
        self.stability_evals = 0
        self.jacobian_evals = 0

    def as_dict(self) -> dict:
        return {"graph_build": self.build, "metrics": self.metrics, "stability": self.stability,
                "stability_located": self.locate, "predictor": self.predictor, "corrector": self.corrector,
                "record": self.record}


class EventHBProblem:
    """The event-based harmonic balance of one topology along a lens.

    Parameters
    ----------
    model : Oscillator
    lens : ParameterLens
    topology : Topology
        The stick/slip sequence (:class:`hbfric.harmonic_balance.Topology`).
    hb : HBOptions
        The balance (``period_multiple`` ``k``: orbits of period ``k T``, the balance
        at ``omega / k``).
    lam_scale : float
        The range of ``lambda``: its weight in the arclength norm is ``1/lam_scale``.
    timers : Timers, optional
        Shared with the other problems of a branch.

    The unknowns ``z`` are those of :class:`hbfric.harmonic_balance.EventBalance`:
    per reversal its instant ``tau`` (rad of ``(omega/k) t``), per stick the stick
    start, the breakaway and the stuck displacement (in lock zones).
    """

    def __init__(self, model: Oscillator, lens: ParameterLens, topology: Topology, hb: HBOptions,
                 lam_scale: float, timers: Timers | None = None):
        self.model, self.lens, self.topology, self.hb = model, lens, topology, hb
        self.k = int(hb.period_multiple)
        self.lam_scale = max(abs(float(lam_scale)), 1e-12)
        self.timers = timers or Timers()
        #: the balance ``R(z; P)`` of the topology (the public problem of the harmonic balance)
        self.balance = EventBalance(model, topology, hb, lens.base)
        #: the non-dimensional parameters of the lens's base track
        self.nd0 = nondimensional(model, lens.base, self.k)
        #: the excitation orders (multiples of omega / k) of the problem
        self.orders = tuple(self.balance.orders)
        self._P_cache = (None, None, None)
        #: the part of the balance's graph-build time already added to ``timers.build``
        self._build_counted_s = 0.0
        #: the series of the last recorded point, reused by its monitors
        self._ev_cache = (None, None)

    # ------------------------------------------------------------ variants
    def with_topology(self, topology: Topology) -> "EventHBProblem":
        return EventHBProblem(self.model, self.lens, topology, self.hb, self.lam_scale, self.timers)

    def with_balance(self, hb: HBOptions) -> "EventHBProblem":
        """The same problem with another balance (e.g. period ``2k`` at twice ``H``)."""
        return EventHBProblem(self.model, self.lens, self.topology, hb, self.lam_scale, self.timers)

    @property
    def period_multiple(self) -> int:
        return self.k

    @property
    def harmonics(self) -> int:
        return self.hb.harmonics

    # ---------------------------------------------------------- parameters
    def _Pd(self, lam):
        """``P(lambda)`` (the parameter vector of :meth:`EventBalance.parameters`) and
        ``dP/dlambda`` from the lens's track and rates (chain rule)."""
        lam = float(lam)
        if self._P_cache[0] == lam:
            return self._P_cache[1], self._P_cache[2]
        m, k = self.model, self.k
        f1 = self.lens.primary_freq_hz(lam)
        w = TWO_PI * f1 / k
        base = self.lens.base.components
        rates = self.lens.rates(lam)
        amp, _ = self.lens.components(lam)
        dlnf = rates.freq_hz[0] / f1 if f1 else 0.0
        Om = w / m.omega0
        scale = m.M * w * w / m.static_friction
        P = np.zeros(self.balance.n_parameters)
        dP = np.zeros_like(P)
        P[0], P[1], P[2] = Om * Om, 2.0 * m.damping_ratio * Om, m.mu_k / m.mu_s
        dP[0], dP[1] = 2.0 * P[0] * dlnf, P[1] * dlnf
        idx = {p: i for i, p in enumerate(self.orders)}
        for c, a, ra in zip(base, amp, rates.amp_m):
            p = int(round(c.freq_hz / base[0].freq_hz)) * k
            i = 3 + 2 * idx[p]
            s, co = math.sin(c.phase_rad), math.cos(c.phase_rad)
            P[i] += scale * a * s
            P[i + 1] += scale * a * co
            dP[i] += scale * (ra * s + 2.0 * a * s * dlnf)
            dP[i + 1] += scale * (ra * co + 2.0 * a * co * dlnf)
        self._P_cache = (lam, P, dP)
        return P, dP

    def P(self, lam):
        return self._Pd(lam)[0]

    def dP(self, lam):
        return self._Pd(lam)[1]

    # ------------------------------------------------------------ residual
    def _count_build(self):
        """Add the balance's graph-build time (0 when the graph was cached) to the timers."""
        new = self.balance.build_time_s - self._build_counted_s
        if new:
            self.timers.build += new
            self._build_counted_s = self.balance.build_time_s

    def jacobians(self, z, lam):
        """``R``, ``dR/dz`` and ``dR/dlambda = dR/dP dP/dlambda`` (casadi, exact)."""
        P, dP = self._Pd(lam)
        r, Jz, JP = self.balance.residual_and_jacobian(z, P)
        self._count_build()
        self.timers.jacobian_evals += 1
        return r, Jz, JP @ dP

    def residual(self, z, lam):
        """``R`` alone (a cheaper casadi function than :meth:`jacobians`)."""
        r = self.balance.residual(z, self.P(lam))
        self._count_build()
        return r

    def scale(self):
        """Weights of ``(z, lambda)``: instants in rad, displacements in lock zones, and
        ``lambda`` over its range."""
        s = []
        for kind, _ in self.topology.events:
            s += [1.0, 1.0, 1.0] if kind == EventKind.STICK else [1.0]
        return np.array(s + [1.0 / self.lam_scale])

    def rounding_scale(self, z, lam) -> float:
        """Rounding scale of the residual (:meth:`EventBalance.rounding_scale`)."""
        return self.balance.rounding_scale(z, self.P(lam))

    def tolerance(self, z, lam) -> float:
        """``tol`` times the rounding scale: near a resonance of the linear part the
        residual's rounding error grows, and the tolerance follows it (``nan`` scale:
        events beyond one period, the plain ``tol``)."""
        z = np.asarray(z, float)
        sc = self.rounding_scale(z, lam) if np.all(np.isfinite(z)) and math.isfinite(lam) else 1.0
        return self.hb.tol * (sc if math.isfinite(sc) else 1.0)

    def correct(self, z, lam):
        """Newton at fixed ``lambda``; returns ``(z, converged)``."""
        res = self.balance.newton(np.asarray(z, float), self.P(lam))
        self._count_build()
        return res.z, res.converged

    # ------------------------------------------------------------ topology
    def event_index(self, i: int) -> int:
        """Position in ``z`` of the first unknown of event ``i``."""
        return sum(3 if k == EventKind.STICK else 1 for k, _ in self.topology.events[:i])

    def evaluator(self, z, lam):
        """The balanced response ``x^(d)(tau)`` as a callable ``(tau, d)``
        (:meth:`EventBalance.response`)."""
        return self.balance.response(z, self.P(lam))

    def x_at(self, z, lam, tau: float, evaluator=None) -> float:
        """The balanced response ``x(tau)`` (lock zones)."""
        ev = evaluator or self.evaluator(z, lam)
        return float(ev(np.array([tau]), 0)[0])

    def _key(self, z, lam):
        return (np.asarray(z, float).tobytes(), float(lam))

    def monitors(self, z, lam):
        """One value per event whose sign change is a topology change: the length
        ``tau_b - tau_a`` of each stick interval (zero: the stick vanishes) and the hold
        margin ``|x - g| - 1`` at each reversal (zero: the reversal starts to stick);
        :meth:`EventBalance.monitors`, with the series of the last recorded point when
        ``(z, lambda)`` is that point."""
        key, cached = self._ev_cache
        return self.balance.monitors(z, self.P(lam), response=cached if key == self._key(z, lam) else None)

    def ordered(self, z, lam) -> bool:
        """The events are in order over one period (non-negative piece lengths)."""
        return bool(self.balance.ordered(np.asarray(z, float), self.P(lam)))

    def slip_vanishes(self, z) -> bool:
        """A slip phase has negative length (two events merged; stick intervals are
        watched by the monitors; :meth:`EventBalance.slip_lengths`)."""
        return bool(np.any(self.balance.slip_lengths(z) < -1e-11))

    def violations(self, z, lam) -> tuple:
        """The violated assumptions of the topology at ``(z, lambda)``
        (:meth:`EventBalance.violations`)."""
        return tuple(self.balance.violations(np.asarray(z, float), self.P(lam)))

    # ----------------------------------------------------------- stability
    def floquet(self, z, lam, symmetric=None, evaluator=None):
        """Floquet analysis of the orbit ``z`` at ``lambda``: the exact monodromy at the
        balance's events (:func:`hbfric.stability.floquet_from_segments`).

        The segments are the phases between the events: a stick at its stuck ``x_s``,
        a slip from each reversal (``u`` there from the balanced series) or breakaway.
        ``symmetric`` asks for (True) or forbids (False) the half-period map; ``None``
        detects it. A locked state (or no excitation) is neutral.
        """
        t0 = time.perf_counter()
        topo = self.topology
        track = self.lens.track(lam)
        T = self.k / track.primary.freq_hz if not track.is_flat else 1.0
        zl = self.model.lock_zone
        if topo.locked or track.is_flat:
            u = float(z[0]) * zl if len(z) else 0.0
            fl = stability.floquet_from_segments(self.model, track if not track.is_flat else self.lens.base,
                                                 [stability.Segment(stability.STICK, 0.0, T, u)], period=T)
            self.timers.stability += time.perf_counter() - t0
            return fl
        omega = TWO_PI / T
        ev = evaluator
        tau_b, phases, u_at = [], [], []
        j = 0
        for kind, sgn in topo.events:
            if kind == EventKind.STICK:
                tau_b += [z[j], z[j + 1]]
                phases += [stability.STICK, sgn]
                u_at += [z[j + 2] * zl, z[j + 2] * zl]
                j += 3
            else:
                if ev is None:
                    ev = self.evaluator(z, lam)
                tau_b.append(z[j])
                phases.append(sgn)
                u_at.append(float(ev(np.array([z[j]]), 0)[0]) * zl)
                j += 1
        tb = np.asarray(tau_b, float) / omega
        segs = [stability.Segment(phases[i], float(tb[i]), float(tb[i + 1] if i + 1 < len(tb) else tb[0] + T),
                                  float(u_at[i])) for i in range(len(tb))]
        try:
            fl = stability.floquet_from_segments(self.model, track, segs, period=T, symmetric=symmetric)
        except ValidationError:  # asked for a half-period map of an orbit that is not symmetric
            fl = stability.floquet_from_segments(self.model, track, segs, period=T, symmetric=None)
        self.timers.stability += time.perf_counter() - t0
        self.timers.stability_evals += 1
        return fl

    # -------------------------------------------------------------- record
    def record(self, z, lam, iterations: int = 0, residual: float = 0.0, symmetric=None) -> PeriodicSolution:
        """The point ``(z, lambda)`` as a :class:`PeriodicSolution` with its metrics and
        its Floquet analysis (none when the events are out of order)."""
        t0 = time.perf_counter()
        track = self.lens.track(lam)
        if track.is_flat:
            raise ValidationError("lambda", lam, "a flat track has no harmonic balance (record the rest state)")
        sol = self.balance.solution(np.asarray(z, float), track, residual=float(residual), iterations=int(iterations),
                                    evaluations=int(iterations), message="continuation")
        ev = sol.detail.evaluator
        # the series of an ordered orbit (no negative stick), for the monitors at this point
        self._ev_cache = (self._key(z, lam), ev) if ev is not None else (None, None)
        self.timers.metrics += time.perf_counter() - t0
        if sol.floquet is None and not any(v.startswith("events out of order") for v in sol.violations):
            sol = replace(sol, floquet=self.floquet(np.array(z, float), lam, symmetric=symmetric, evaluator=ev))
        return replace(sol, solve_time_s=time.perf_counter() - t0)


def seed_from_steady_state(ss):
    """The topology and HB unknowns of an exact steady state (a time-domain seed)."""
    return guess_from_steady_state(ss)


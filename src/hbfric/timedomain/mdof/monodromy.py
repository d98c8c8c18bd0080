"""The exact monodromy of a periodic stick/slip motion of an N-DOF structure.

This module owns the Jacobian of the flow of a :class:`~hbfric.structure.Structure`
over a sequence of phases: the product of the transition matrices of each phase and
the saltation matrices of every event between them. Its eigenvalues over one orbit
period are the Floquet multipliers (:class:`hbfric.stability.Floquet`).

The state is ``z = (x, x')`` in R^{2n}. In a *mode* ``sigma`` (one
:class:`~hbfric.solution.Phase` per contact) the slipping contacts ``j`` carry the
constant forces ``f_j = s_j mu_k_j N_j`` and the stuck set ``S`` the constraint forces
``lambda`` that hold ``W_S^T x'' = s_S''(t)``. With ``G = W_S^T M^-1 W_S`` and the
projector ``Pi = I - M^-1 W_S G^-1 W_S^T``::

    x'' = a_sigma(z, t) = Pi M^-1 (p(t) - C x' - K x - W_slip f_slip) + M^-1 W_S G^-1 s_S''(t)
    lambda(z, t) = G^-1 (W_S^T M^-1 (p(t) - C x' - K x - W_slip f_slip) - s_S''(t))

so ``z' = A_sigma z + b_sigma(t)``, ``A_sigma = [[0, I], [-Pi M^-1 K, -Pi M^-1 C]]``, on the
whole of R^{2n}: the flow keeps ``W_S^T x' - s_S'(t)`` constant, so it is the physical
flow on the stick manifold (where that constant is 0) and a smooth extension off it.
The transition of a phase of length ``tau`` is ``Phi = expm(A_sigma tau)`` (the forcing
does not enter the variation); it is exact to rounding (scaling and squaring, Pade 13).

At an event at ``(z, t)`` the mode switches from ``sigma-`` to ``sigma+`` on a surface
``h(z, t) = 0``; a perturbation crosses it through the saltation matrix (no state jump:
``x`` and ``x'`` are continuous at every friction event)::

    S = I + (f+ - f-) grad(h)^T / (grad(h) . f- + dh/dt),    f+- = (x', a_sigma+-(z, t))

with, for contact ``j`` the one that changes,

* a slip end (into stick, or a reversal), ``h = w_j^T x' - s_j'(t)``: ``grad h = (0, w_j)``,
  ``grad(h) . f- + dh/dt = g_j''-`` (the slip acceleration of the contact before). Into
  stick, ``w_j^T S dz`` has no ``x'`` part left: the perturbation collapses onto the
  stick manifold.
* a breakaway, ``h = lambda_j(z, t) - s mu_s_j N_j`` (the constraint force of ``sigma-``
  reaching static friction): ``grad h = -(G^-1 W_S^T M^-1 [K, C])_j``, and
  ``grad(h) . f- + dh/dt = lambda_j'`` along the stick flow,
  ``lambda' = G^-1 (W_S^T M^-1 (p'(t) - K x' - C a-) - s_S'''(t))``.

Several contacts that change at one instant are taken one at a time, in contact order,
through the intermediate modes (each saltation at the same ``(z, t)``). This is the
derivative of the map whenever the order does not matter (contacts that do not see
each other's switch, e.g. decoupled copies); where it does, the exact map is only
piecewise smooth at that orbit and the product is its derivative on the side of that
order.

A grazing event (``grad(h) . f- + dh/dt = 0``) has no saltation matrix: the product is
then not finite (``inf``), and :func:`monodromy` says so through ``np.isfinite``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ...solution import Phase
from ...structure import Forcing, Structure

__all__ = ["ModeMatrices", "MonodromyBuilder", "monodromy", "saltation"]


class ModeMatrices:
    """The linear algebra of one mode (built once per mode and structure).

    Attributes
    ----------
    mode : tuple of Phase
    stuck : ndarray of int
        Indices of the stuck contacts.
    A : ndarray (2n, 2n)
        ``A_sigma`` of the module docstring.
    """

    def __init__(self, structure: Structure, mode):
        self.mode = tuple(Phase(int(p)) for p in mode)
        n = structure.n_dofs
        M = np.asarray(structure.M)
        K = np.asarray(structure.stiffness)
        C = np.asarray(structure.damping)
        W = np.asarray(structure.W)
        Minv = np.linalg.inv(M)
        self.stuck = np.array([j for j, p in enumerate(self.mode) if p is Phase.STICK], dtype=int)
        slip = np.array([j for j, p in enumerate(self.mode) if p is not Phase.STICK], dtype=int)
        f_slip = np.array([int(self.mode[j]) for j in slip], float) * structure.kinetic_friction[slip]
        # the constant slip load on the DOFs (N)
        self.slip_load = -(W[:, slip] @ f_slip) if slip.size else np.zeros(n)
        if self.stuck.size:
            Ws = W[:, self.stuck]
            G = Ws.T @ Minv @ Ws
            Gi = np.linalg.inv(G)
            self.L = Gi @ Ws.T @ Minv  # lambda = L (load) - Gi s_S''
            self.Gi = Gi
            Pi_Minv = Minv - Minv @ Ws @ self.L
            self.B_s = Minv @ Ws @ Gi  # a += B_s s_S''
        else:
            self.L = np.zeros((0, n))
            self.Gi = np.zeros((0, 0))
            Pi_Minv = Minv
            self.B_s = np.zeros((n, 0))
        self.Pi_Minv = Pi_Minv
        self.K, self.C = K, C
        self.A = np.block([[np.zeros((n, n)), np.eye(n)], [-Pi_Minv @ K, -Pi_Minv @ C]])
        self.n = n

    def transition(self, tau: float) -> np.ndarray:
        """``Phi = expm(A tau)``: ``dz(t0 + tau) / dz(t0)`` in this mode (exact to rounding)."""
        if tau == 0.0:
            return np.eye(2 * self.n)
        return scipy.linalg.expm(self.A * tau)

    def acceleration(self, x, v, load, s_ddot_stuck) -> np.ndarray:
        """``a_sigma`` (m/s^2) at one state under the track load ``p(t)`` (N) and the
        stuck contacts' input accelerations ``s_S''(t)`` (m/s^2)."""
        F = load + self.slip_load - self.C @ v - self.K @ x
        return self.Pi_Minv @ F + self.B_s @ s_ddot_stuck

    def constraint_force(self, x, v, load, s_ddot_stuck) -> np.ndarray:
        """``lambda`` (N) of the stuck contacts at one state."""
        F = load + self.slip_load - self.C @ v - self.K @ x
        return self.L @ F - self.Gi @ s_ddot_stuck


@dataclass(frozen=True)
class _Signals:
    """The track's load ``p`` and contact inputs ``s`` (and derivatives) at one time."""

    p: np.ndarray
    dp: np.ndarray
    s1: np.ndarray
    s2: np.ndarray
    s3: np.ndarray


class MonodromyBuilder:
    """Monodromies of one structure under one forcing (mode matrices cached)."""

    def __init__(self, structure: Structure, forcing: Forcing):
        self.structure = structure
        self.forcing = forcing
        self._modes: dict = {}
        self.W = np.asarray(structure.W)
        self._PS = np.hstack([np.asarray(forcing.P, complex).reshape(len(forcing.omegas), -1),
                              np.asarray(forcing.S, complex).reshape(len(forcing.omegas), -1)])
        self._iw = 1j * np.asarray(forcing.omegas, float)

    def mode(self, mode) -> ModeMatrices:
        key = tuple(int(p) for p in mode)
        mm = self._modes.get(key)
        if mm is None:
            mm = self._modes[key] = ModeMatrices(self.structure, key)
        return mm

    def _signals(self, t: float) -> _Signals:
        """``p, p'`` and the first three derivatives of ``s`` at one time:
        ``Re sum_k X_k (i w_k)^d e^{i w_k t}`` (as :meth:`Forcing.signal`, one
        exponential per track component for all five)."""
        e = np.exp(self._iw * float(t))
        n = self.structure.n_dofs
        d0 = e @ self._PS
        d1 = (self._iw * e) @ self._PS
        d2 = (self._iw**2 * e) @ self._PS
        d3 = (self._iw**3 * e) @ self._PS
        return _Signals(d0[:n].real, d1[:n].real, d1[n:].real, d2[n:].real, d3[n:].real)

    def saltation(self, before, after, x, v, t: float) -> np.ndarray:
        """Saltation matrix of the switch ``before -> after`` (modes) at state
        ``(x, v)`` and time ``t`` (s): one factor per contact that changes, in contact
        order (module docstring)."""
        before = tuple(int(p) for p in before)
        after = tuple(int(p) for p in after)
        n = self.structure.n_dofs
        S = np.eye(2 * n)
        if before == after:
            return S
        x = np.asarray(x, float)
        v = np.asarray(v, float)
        sg = self._signals(t)
        cur = list(before)
        for j in range(len(before)):
            if before[j] == after[j]:
                continue
            nxt = list(cur)
            nxt[j] = after[j]
            S = self._single(tuple(cur), tuple(nxt), j, x, v, sg) @ S
            cur = nxt
        return S

    def _single(self, ma, mb, j, x, v, sg: _Signals) -> np.ndarray:
        A_, B_ = self.mode(ma), self.mode(mb)
        n = self.structure.n_dofs
        aa = A_.acceleration(x, v, sg.p, sg.s2[A_.stuck])
        ab = B_.acceleration(x, v, sg.p, sg.s2[B_.stuck])
        grad = np.zeros(2 * n)
        if ma[j] != Phase.STICK:
            # slip end: h = w_j^T x' - s_j'(t)
            w = self.W[:, j]
            grad[n:] = w
            rate = float(w @ aa - sg.s2[j])
        else:
            # breakaway: h = lambda_j(z, t) -+ mu_s N_j
            r = int(np.flatnonzero(A_.stuck == j)[0])
            Lr = A_.L[r]
            grad[:n] = -Lr @ A_.K
            grad[n:] = -Lr @ A_.C
            dload = sg.dp - A_.K @ v - A_.C @ aa
            rate = float(Lr @ dload - A_.Gi[r] @ sg.s3[A_.stuck])
        jump = np.zeros(2 * n)
        jump[n:] = ab - aa
        if rate == 0.0:
            out = np.eye(2 * n)
            out += np.outer(jump, grad) * math.inf  # a grazing event: no saltation matrix
            return out
        return np.eye(2 * n) + np.outer(jump, grad) / rate

    def product(self, segments, t_start: float, t_end: float) -> np.ndarray:
        """``dz(t_end) / dz(t_start)`` over the phases ``segments`` (objects with ``mode,
        t0, t1, x0, v0``; time order, each starting where the previous ends) clipped to
        ``[t_start, t_end]``: the phases' transitions and the saltations at every mode
        change strictly inside the window."""
        n = self.structure.n_dofs
        Mx = np.eye(2 * n)
        prev = None
        for seg in segments:
            lo, hi = max(float(seg.t0), t_start), min(float(seg.t1), t_end)
            if hi < lo or seg.t0 > t_end or seg.t1 < t_start:
                continue
            if prev is not None and tuple(prev.mode) != tuple(seg.mode) and float(seg.t0) > t_start:
                Mx = self.saltation(prev.mode, seg.mode, seg.x0, seg.v0, float(seg.t0)) @ Mx
            Mx = self.mode(seg.mode).transition(hi - lo) @ Mx
            prev = seg
        return Mx


def saltation(structure: Structure, forcing: Forcing, before, after, x, v, t: float) -> np.ndarray:
    """:meth:`MonodromyBuilder.saltation` for one call."""
    return MonodromyBuilder(structure, forcing).saltation(before, after, x, v, t)


def monodromy(structure: Structure, forcing: Forcing, segments, t_start: float, t_end: float) -> np.ndarray:
    """:meth:`MonodromyBuilder.product` for one call: ``dz(t_end) / dz(t_start)``, the
    monodromy when ``t_end - t_start`` is the orbit's period."""
    return MonodromyBuilder(structure, forcing).product(segments, t_start, t_end)

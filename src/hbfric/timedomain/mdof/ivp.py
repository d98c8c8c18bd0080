"""The independent ``solve_ivp`` path of the N-DOF stick/slip motion: the cross-check of
the closed-form phases.

It integrates the model of :mod:`hbfric.structure.system` numerically, phase by phase,
from its equations alone (no eigen-decomposition, no closed form)::

    M x'' + C x' + K x = p(t) - W f,         g_j = w_j^T x - s_j(t),  s_j = e_j eta(t - d_j)
    p(t) = sum_i b_i (k_i eta(t - d_i) + c_i eta'(t - d_i)) - M r eta''(t)

with ``C`` and ``K`` the assembled matrices (:attr:`Structure.damping`,
:attr:`Structure.stiffness`) and ``p``, ``s`` evaluated from the track's components in
the time domain, not from :class:`~hbfric.structure.Forcing`: the decisions and the
dense output take the direct sums of :meth:`hbfric.model.Track.displacement`, the
inner loop their angle-difference expansion in ``sin`` and ``cos`` of each component's
phase ``w_k t + phi_k``.

**One mode** (a :class:`~hbfric.solution.Phase` per contact): the slipping contacts
``j`` carry ``f_j = sigma_j mu_k_j N_j`` (``sigma_j = +-1``); the stuck set ``S`` holds
``g_S'' = 0`` by its constraint forces ``f_S``, the Lagrange multipliers of::

    [ M     W_S ] [ x'' ]   [ p(t) - C x' - K x - sum_{j slip} w_j sigma_j mu_k_j N_j ]
    [ W_S^T  0  ] [ f_S ] = [ s_S''(t)                                                ]

(``W_S`` of full column rank; the block matrix is inverted once per mode). The first
order system ``(x, x')' = (x', x'')`` is integrated with DOP853 (default ``rtol =
1e-12``, ``atol = rtol`` times the displacement and velocity scales of the structure,
:class:`IvpOptions`), the step capped at a fraction of the shortest period of the
motion so that the step-wise sign test of the event functions does not jump over an
excursion longer than a step (there is no certificate, unlike the closed form). At the
start of a stuck phase the velocity is projected (in the metric of ``M``) onto
``W_S^T x' = s_S'(t)``, which the event location satisfies only to its tolerance.

**Load-proportional normal forces** ``N_j(t) = N_j + n_j^T x + nu_j eta(t - dN_j)``
(:class:`~hbfric.structure.system.Contact`): the slip forces ``sigma_j mu_k_j N_j(t)`` are
evaluated from the state at every right-hand side (a direct sum, not folded into the
stiffness), the stick limits are ``mu_s_j N_j(t)`` at the state, and a zero of
``N_j(t)`` stops the run (``"lift_off"``).

**Events** (terminal, falling zero crossings):

* slip -> (stick or reversal) of contact ``j``: ``sigma_j g_j' = 0``;
* breakaway of stuck contact ``j``: ``mu_s_j N_j - f_j = 0`` or ``mu_s_j N_j + f_j = 0``.

**The mode after an event** (:func:`resolve_mode`): contacts with ``g_j' != 0`` keep
slipping in ``sign(g_j')``; the *candidates* (the contact whose event fired, the stuck
ones, and the slipping ones that stop at the same instant: ``|g_j'|`` within the event
location's tolerance while decelerating) get a stick set ``S`` and release directions
``sigma_R`` by complementarity: every ``j`` in ``S`` holds, ``|f_j| < mu_s_j N_j`` (or
within :data:`BOUNDARY_REL` of it with ``|f_j|`` decreasing), every released ``j``
accelerates in its slip direction, ``sigma_j g_j'' > 0`` (or ``g_j''`` within
:data:`BOUNDARY_REL` of zero and ``sigma_j g_j''' > 0``). The first consistent choice
is taken in the order of the closed-form path's rule
(:mod:`hbfric.timedomain.mdof.switching`): every stick set with the *natural*
directions (those of the forces that would hold all candidates stuck), by decreasing
size (a contact sticks whenever it can, as in the 1-DOF rule) and lexicographically
within a size; then the same sets with the other sign vectors (lexicographic, ``+1``
first). Contacts that stop at the same instant are decided together, in one step (the
closed form separates them by zero-length segments). The contacts whose phase changes
get an event, and so does a stopped contact that slips on the same way (a touch of
``g_j' = 0``, a ``REVERSAL`` as the closed form records it); a stuck contact whose
force touches its limit and stays stuck gets none. More than
:data:`MAX_SAME_INSTANT` phase changes at one instant stop the run (``"zeno"``).

Public: :func:`simulate_structure_ivp` -> :class:`IvpTrajectory` (segments with their
modes, events ``(t, contact, EventKind)``, dense evaluation), :class:`IvpOptions`,
:func:`resolve_mode` (the rule on given numbers) and :func:`mode_at` (the rule at a
state of a structure).
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from scipy.integrate import solve_ivp

from ...errors import SolverError, ValidationError
from ...model import Track, finite_real
from ...solution import EventKind, Phase
from ...structure.system import Structure

__all__ = [
    "IvpEvent",
    "IvpOptions",
    "IvpSegment",
    "IvpTrajectory",
    "MAX_SAME_INSTANT",
    "mode_at",
    "resolve_mode",
    "simulate_structure_ivp",
]

#: more events than this at one instant: the switching does not resolve (Zeno)
MAX_SAME_INSTANT = 16

#: relative width of the stick/slip boundaries in :func:`resolve_mode`: a force within
#: this fraction of ``mu_s N`` (or an acceleration within this fraction of the one
#: ``mu_s N`` gives the contact) is *on* the boundary and decided by its rate; the
#: event location and DOP853 at ``rtol = 1e-12`` put the state within ~1e-12 of it
BOUNDARY_REL = 1e-9


# ----------------------------------------------------------------------------------
# options and results
# ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class IvpOptions:
    """Options of :func:`simulate_structure_ivp`.

    Attributes
    ----------
    rtol : float
        Relative tolerance of DOP853, in ``[1e-13, 1e-3]``.
    atol_scale : float or None
        Absolute tolerance on the displacements as a fraction of the displacement
        scale ``z = max_j mu_s_j N_j / lambda_min(K)`` plus the track's amplitude (m);
        the velocities get it times ``omega_max``. Default: ``rtol``.
    max_step_fraction : float
        Largest step as a fraction of the shortest period ``2 pi / omega_max`` (the
        highest natural frequency with every contact slipping, or of the track), in
        ``(0, 1]``: it bounds how short an excursion of an event function may be
        before the sign test could miss it.
    max_events : int
        Stop with :class:`~hbfric.errors.SolverError` (``"max_events"``) beyond this.
    """

    rtol: float = 1e-12
    atol_scale: float | None = None
    max_step_fraction: float = 1.0 / 32.0
    max_events: int = 100_000

    def __post_init__(self):
        rtol = finite_real("rtol", self.rtol)
        if not 1e-13 <= rtol <= 1e-3:
            raise ValidationError("rtol", rtol, "must lie in [1e-13, 1e-3]")
        object.__setattr__(self, "rtol", rtol)
        if self.atol_scale is not None:
            a = finite_real("atol_scale", self.atol_scale)
            if not a > 0:
                raise ValidationError("atol_scale", a, "must be > 0")
            object.__setattr__(self, "atol_scale", a)
        f = finite_real("max_step_fraction", self.max_step_fraction)
        if not 0 < f <= 1:
            raise ValidationError("max_step_fraction", f, "must lie in (0, 1]")
        object.__setattr__(self, "max_step_fraction", f)
        if isinstance(self.max_events, bool) or int(self.max_events) != self.max_events or self.max_events < 1:
            raise ValidationError("max_events", self.max_events, "must be an integer >= 1")
        object.__setattr__(self, "max_events", int(self.max_events))


class IvpSegment(NamedTuple):
    """One phase of the motion: ``mode`` (a :class:`Phase` per contact) on ``[t0, t1]``
    (s) from the state ``x0`` (m), ``v0`` (m/s)."""

    mode: tuple
    t0: float
    t1: float
    x0: np.ndarray
    v0: np.ndarray


class IvpEvent(NamedTuple):
    """A switching event: time (s), contact index, kind."""

    t: float
    contact: int
    kind: EventKind


@dataclass(frozen=True)
class IvpTrajectory:
    """A span simulated by :func:`simulate_structure_ivp`.

    Attributes
    ----------
    structure, track : the inputs
    t0, t_end : float
        The span (s).
    segments : tuple of IvpSegment
        In time order; a span that ends on an event closes with a zero-length segment
        of the new mode.
    events : tuple of IvpEvent
        In time order (several at one instant in contact order).
    final_x, final_v : ndarray
        State at ``t_end``.
    final_mode : tuple of Phase
    n_rhs : int
        Right-hand-side evaluations of all phases.
    """

    structure: Structure
    track: Track
    t0: float
    t_end: float
    segments: tuple
    events: tuple
    final_x: np.ndarray
    final_v: np.ndarray
    final_mode: tuple
    n_rhs: int
    _dense: tuple = field(repr=False, default=())
    _model: object = field(repr=False, default=None)

    @property
    def n_events(self) -> int:
        return len(self.events)

    @property
    def event_times(self) -> np.ndarray:
        return np.array([e.t for e in self.events], dtype=float)

    def segment_index(self, t) -> np.ndarray:
        """Index of the segment holding each time (the earlier one at an event)."""
        t = np.asarray(t, dtype=float)
        tol = 1e-12 * max(1.0, abs(self.t0), abs(self.t_end))
        if np.any(t < self.t0 - tol) or np.any(t > self.t_end + tol):
            raise ValidationError("t", "outside", f"must lie in [{self.t0}, {self.t_end}] s")
        t1 = np.array([s.t1 for s in self.segments])
        return np.clip(np.searchsorted(t1, t, side="left"), 0, len(self.segments) - 1)

    def evaluate(self, t) -> dict:
        """Dense output at times ``t`` (s, array of ``K`` times): a dict of arrays

        ``x``, ``v``, ``a`` (K, n): ``x, x', x''`` (m, m/s, m/s^2);
        ``g``, ``gdot`` (K, m): ``g_j`` and ``g_j'``; ``f`` (K, m): contact forces (N);
        ``mode`` (K, m): the :class:`Phase` values of the segment holding each time.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        idx = self.segment_index(t)
        n, m = self.structure.n_dofs, self.structure.n_contacts
        out = {key: np.empty((t.size, size)) for key, size in
               (("x", n), ("v", n), ("a", n), ("g", m), ("gdot", m), ("f", m))}
        out["mode"] = np.empty((t.size, m), dtype=int)
        for i in sorted(set(idx.tolist())):
            sel = idx == i
            ts = t[sel]
            seg = self.segments[i]
            dense = self._dense[i]
            if dense is None:  # zero-length segment: its start state
                y = np.concatenate([seg.x0, seg.v0])[:, None] * np.ones(ts.size)
            else:
                y = dense(ts)
            x, v = y[:n], y[n:]
            mm = self._model.mode(seg.mode)
            a, f = mm.accel_force(ts, x, v)
            out["x"][sel], out["v"][sel], out["a"][sel], out["f"][sel] = x.T, v.T, a.T, f.T
            s0, s1 = self._model.contact_input(ts, 0), self._model.contact_input(ts, 1)
            out["g"][sel] = (self._model.WT @ x).T - s0.T
            out["gdot"][sel] = (self._model.WT @ v).T - s1.T
            out["mode"][sel] = np.array([int(p) for p in seg.mode])
        return out


# ----------------------------------------------------------------------------------
# the model in the time domain
# ----------------------------------------------------------------------------------
class _Model:
    """The structure's equations evaluated from the track in the time domain."""

    def __init__(self, structure: Structure, track: Track):
        self.structure, self.track = structure, track
        self.M = np.asarray(structure.M, float)
        self.C = np.asarray(structure.damping, float)
        self.K = np.asarray(structure.stiffness, float)
        self.W = np.asarray(structure.W, float)
        self.WT = self.W.T.copy()
        self.n, self.m = structure.n_dofs, structure.n_contacts
        self.kinetic = structure.kinetic_friction
        self.static = structure.static_friction
        self.flat = track.is_flat
        # load terms: (b_i k_i, b_i c_i, d_i) per input, the inertial vector M r
        self.inputs = [(np.asarray(it.b) * it.k, np.asarray(it.b) * it.c, it.delay_s) for it in structure.inputs]
        r = structure.inertial
        self.Mr = None if r is None or not any(r) else self.M @ np.asarray(r)
        self.gains = np.array([c.track_gain for c in structure.contacts])
        self.varying = structure.state_dependent_normal_force
        self.N0 = structure.normal_force
        self.Ng = np.asarray(structure.normal_gains, float)
        self.nu = structure.normal_track_gains
        self.dN = np.array([c.normal_delay_s for c in structure.contacts])
        self.delays = np.array([c.delay_s for c in structure.contacts])
        self._modes = {}
        self._trig_coefficients()

    def _trig_coefficients(self):
        """``p(t)``, ``s'(t)`` and ``s''(t)`` as ``A sin(theta(t)) + B cos(theta(t))``,
        ``theta_k = w_k t + phi_k`` per track component (the inner loop of the
        integration; :meth:`load` and :meth:`contact_input` are the direct sums).

        With ``eta_k(t - d) = a_k sin(theta_k - w_k d)`` expanded by the angle-difference
        formula: ``b k eta_k(t - d)`` adds ``b k a (cos(w d), -sin(w d))`` to the
        (sin, cos) coefficients, ``b c eta_k'(t - d)`` adds ``b c a w (sin(w d), cos(w d))``,
        ``-M r eta_k''(t)`` adds ``(M r a w^2, 0)``; ``e eta_k^(n)(t - d)`` likewise."""
        comps = self.track.components
        K = len(comps)
        self.omega = np.array([c.omega for c in comps], float)
        self.phi = np.array([c.phase_rad for c in comps], float)
        self.p_sin, self.p_cos = np.zeros((self.n, K)), np.zeros((self.n, K))
        self.s1_sin, self.s1_cos = np.zeros((self.m, K)), np.zeros((self.m, K))
        self.s2_sin, self.s2_cos = np.zeros((self.m, K)), np.zeros((self.m, K))
        for k, c in enumerate(comps):
            a, w = c.amp_m, c.omega
            for bk, bc, d in self.inputs:
                cd, sd = math.cos(w * d), math.sin(w * d)
                self.p_sin[:, k] += a * (bk * cd + bc * w * sd)
                self.p_cos[:, k] += a * (-bk * sd + bc * w * cd)
            if self.Mr is not None:
                self.p_sin[:, k] += self.Mr * a * w * w
            for j in range(self.m):
                e, d = self.gains[j], self.delays[j]
                cd, sd = math.cos(w * d), math.sin(w * d)
                # eta' = a w cos(theta - w d), eta'' = -a w^2 sin(theta - w d)
                self.s1_sin[j, k] = e * a * w * sd
                self.s1_cos[j, k] = e * a * w * cd
                self.s2_sin[j, k] = -e * a * w * w * cd
                self.s2_cos[j, k] = e * a * w * w * sd

    def trig(self, t: float):
        th = self.omega * t + self.phi
        return np.sin(th), np.cos(th)

    def eta(self, t, d: int):
        return self.track.displacement(t, d)

    def load(self, t, d: int = 0):
        """``d^d p / dt^d`` at time(s) ``t``: shape (n,) for a float, (n, K) for an array."""
        scalar = isinstance(t, float)
        tt = t if scalar else np.asarray(t, float)
        shape = (self.n,) if scalar else (self.n, tt.size)
        p = np.zeros(shape)
        if self.flat:
            return p
        for bk, bc, delay in self.inputs:
            p += np.multiply.outer(bk, self.eta(tt - delay, d))
            if bc.any():
                p += np.multiply.outer(bc, self.eta(tt - delay, d + 1))
        if self.Mr is not None:
            p -= np.multiply.outer(self.Mr, self.eta(tt, d + 2))
        return p

    def contact_input(self, t, d: int, which=None):
        """``d^d s_j / dt^d`` for the contacts ``which`` (all by default)."""
        idx = range(self.m) if which is None else which
        scalar = isinstance(t, float)
        if scalar:
            return np.array([self.gains[j] * self.eta(t - self.delays[j], d) if self.gains[j] and not self.flat
                             else 0.0 for j in idx])
        tt = np.asarray(t, float)
        rows = [self.gains[j] * self.eta(tt - self.delays[j], d) if self.gains[j] and not self.flat
                else np.zeros(tt.size) for j in idx]
        return np.array(rows).reshape(len(rows), tt.size)

    def normal(self, t, x, v=None, d: int = 0):
        """``N_j(t) = N_j + n_j^T x + nu_j eta(t - dN_j)`` (``d = 1``: ``n_j^T x' + nu_j
        eta'(t - dN_j)``) of every contact (N); ``t`` a float or an array (then ``x`` is
        (n, T) and the result (m, T))."""
        scalar = isinstance(t, float)
        out = self.Ng.T @ np.asarray(x if d == 0 else v, float)
        if d == 0:
            out = out + (self.N0 if scalar else self.N0[:, None])
        if not self.flat:
            for j in range(self.m):
                if self.nu[j]:
                    out[j] = out[j] + self.nu[j] * self.eta((t if scalar else np.asarray(t, float)) - self.dN[j], d)
        return out

    def limits(self, t: float, x) -> np.ndarray:
        """``mu_s_j N_j(t)`` at a state (N)."""
        return self.static if not self.varying else self.structure.mu_s * self.normal(t, x)

    @functools.cached_property
    def accel_scale(self) -> np.ndarray:
        """``g_j''`` that ``mu_s_j N_j`` alone gives, ``mu_s_j N_j w_j^T M^-1 w_j`` (m/s^2)."""
        return self.static * np.einsum("ij,ji->i", self.WT, np.linalg.solve(self.M, self.W))

    def decide(self, t: float, x, v, moving: dict, candidates, release=()) -> tuple:
        """:func:`resolve_mode` at ``(t, x, v)`` with this model's modes (the velocity
        projected onto each tried stick set's constraint)."""
        def evaluate(mode):
            mm = self.mode(mode)
            a, jerk, f, fd = mm.rates(t, x, mm.project(t, v))
            return self.WT @ a - self.contact_input(t, 2), self.WT @ jerk - self.contact_input(t, 3), f, fd

        if not self.varying:
            return resolve_mode(self.m, moving, candidates, evaluate, self.static, self.accel_scale,
                                release=release)
        lim = self.limits(t, x)
        rate = self.structure.mu_s * self.normal(t, x, v, 1)
        return resolve_mode(self.m, moving, candidates, evaluate, lim, self.accel_scale, rate, release=release)

    def mode(self, mode: tuple) -> "_Mode":
        mode = tuple(Phase(int(p)) for p in mode)
        if mode not in self._modes:
            self._modes[mode] = _Mode(self, mode)
        return self._modes[mode]


class _Mode:
    """The equations of one mode: the block system solved once for its inverse."""

    def __init__(self, model: _Model, mode: tuple):
        self.model, self.mode = model, mode
        n = model.n
        self.stuck = [j for j, p in enumerate(mode) if p == Phase.STICK]
        self.slipping = [j for j, p in enumerate(mode) if p != Phase.STICK]
        sigma = np.array([int(p) for p in mode], float)
        # constant load of the slipping contacts' kinetic friction
        self.q = -model.W @ (sigma * model.kinetic)
        ns = len(self.stuck)
        WS = model.W[:, self.stuck]
        self.WS = WS
        if ns and np.linalg.matrix_rank(WS) < ns:
            raise _Singular(self.stuck)
        A = np.block([[model.M, WS], [WS.T, np.zeros((ns, ns))]])
        Ai = np.linalg.inv(A)
        self.P11, self.P12 = Ai[:n, :n], Ai[:n, n:]
        self.P21, self.P22 = Ai[n:, :n], Ai[n:, n:]
        # the velocity projection onto W_S^T v = s_S' in the metric of M
        if ns:
            Minv_WS = np.linalg.solve(model.M, WS)
            self._proj = Minv_WS @ np.linalg.inv(WS.T @ Minv_WS)
        # the inner loop: x'' = Ax x + Av v + a0 + As sin(theta) + Ac cos(theta), and
        # likewise the stuck forces (rows Fx, Fv, f0, Fs, Fc)
        P11, P12 = self.P11, self.P12
        self.Ax, self.Av, self.a0 = -P11 @ model.K, -P11 @ model.C, P11 @ self.q
        self.As = P11 @ model.p_sin + P12 @ model.s2_sin[self.stuck]
        self.Ac = P11 @ model.p_cos + P12 @ model.s2_cos[self.stuck]
        P21, P22 = self.P21, self.P22
        self.Fx, self.Fv, self.f0 = -P21 @ model.K, -P21 @ model.C, P21 @ self.q
        self.Fs = P21 @ model.p_sin + P22 @ model.s2_sin[self.stuck]
        self.Fc = P21 @ model.p_cos + P22 @ model.s2_cos[self.stuck]
        self._sk = sigma * np.array([c.mu_k for c in model.structure.contacts])  # sigma mu_k (0 if stuck)

    def rhs_force(self, t, x, v):
        md = self.model
        r = md.load(t) - md.C @ v - md.K @ x
        if md.varying:
            return r - md.W @ (self._sk[:, None] * md.normal(t, x) if r.ndim > 1 else self._sk * md.normal(t, x))
        return r + (self.q if r.ndim == 1 else self.q[:, None])

    def slip_force(self, t, x):
        """``sigma_j mu_k_j N_j(t)`` of every contact (0 for stuck ones), N."""
        return self._sk * self.model.normal(t, x) if np.ndim(t) == 0 else \
            self._sk[:, None] * self.model.normal(t, x)

    def accel_force(self, t, x, v):
        """``x''`` and every contact force at ``(t, x, v)`` (arrays over time allowed)."""
        md = self.model
        t = np.asarray(t, float)
        scalar = t.ndim == 0
        tt = float(t) if scalar else t
        r = self.rhs_force(tt, x, v)
        if md.varying:
            f = np.array(self.slip_force(tt, x), float)
        else:
            f = np.multiply.outer(np.array([int(p) for p in self.mode], float) * md.kinetic,
                                  np.ones(()) if scalar else np.ones(t.size))
        if self.stuck:
            s2 = md.contact_input(tt, 2, self.stuck)
            a = self.P11 @ r + self.P12 @ s2
            f[self.stuck] = self.P21 @ r + self.P22 @ s2
        else:
            a = self.P11 @ r
        return a, f

    def rates(self, t: float, x, v):
        """``x''``, ``x'''``, every contact force and its rate at one instant (stuck
        forces from the differentiated block system, slip forces constant)."""
        md = self.model
        a, f = self.accel_force(t, x, v)
        r1 = md.load(t, 1) - md.C @ a - md.K @ v
        if md.varying:
            r1 = r1 - md.W @ (self._sk * md.normal(t, x, v, 1))
        fdot = np.zeros(md.m)
        if self.stuck:
            s3 = md.contact_input(t, 3, self.stuck)
            j = self.P11 @ r1 + self.P12 @ s3
            fdot[self.stuck] = self.P21 @ r1 + self.P22 @ s3
        else:
            j = self.P11 @ r1
        return a, j, f, fdot

    def project(self, t: float, v):
        if not self.stuck:
            return v
        res = self.WS.T @ v - self.model.contact_input(t, 1, self.stuck)
        return v - self._proj @ res

    def fun(self, t, y):
        n = self.model.n
        x, v = y[:n], y[n:]
        if self.model.varying:
            return np.concatenate([v, self.accel_force(float(t), x, v)[0]])
        sn, cs = self.model.trig(t)
        a = self.Ax @ x + self.Av @ v + self.a0 + self.As @ sn + self.Ac @ cs
        return np.concatenate([v, a])

    def stuck_force(self, t, y, pos: int) -> float:
        """The constraint force of the ``pos``-th stuck contact (N), inner-loop form."""
        n = self.model.n
        if self.model.varying:
            return float(self.accel_force(float(t), y[:n], y[n:])[1][self.stuck[pos]])
        sn, cs = self.model.trig(t)
        return float(self.Fx[pos] @ y[:n] + self.Fv[pos] @ y[n:] + self.f0[pos] + self.Fs[pos] @ sn
                     + self.Fc[pos] @ cs)


class _Singular(Exception):
    """The stuck contacts' directions are linearly dependent."""

    def __init__(self, stuck):
        self.stuck = stuck


# ----------------------------------------------------------------------------------
# the decision at an event
# ----------------------------------------------------------------------------------
def resolve_mode(n_contacts: int, moving: dict, candidates, evaluate, static_limit, accel_scale,
                 limit_rate=None, release=()) -> tuple:
    """The mode entered at an instant, by complementarity (module docstring).

    Parameters
    ----------
    n_contacts : int
    moving : dict
        ``{j: Phase}`` of the contacts that keep slipping (``g_j' != 0``).
    candidates : sequence of int
        The contacts with ``g_j' = 0`` whose phase is to be decided.
    evaluate : callable
        ``evaluate(mode) -> (gdd, gddd, f, fdot)`` at the instant for a full mode:
        ``g''`` and ``g'''`` of every contact (m/s^2, m/s^3), its force and force rate
        (N, N/s).
    static_limit : array (m,)
        ``mu_s_j N_j`` (N).
    accel_scale : array (m,)
        The ``g_j''`` that ``mu_s_j N_j`` alone gives (m/s^2), the scale of the
        boundary test on the accelerations.
    limit_rate : array (m,), optional
        ``d/dt (mu_s_j N_j(t))`` (N/s) of a varying static limit: a force at its limit
        holds while ``|f_j|`` grows slower than it.
    release : sequence of int, optional
        Stuck contacts whose force has just reached its static limit while growing: they
        break away (the stick sets holding them are tried only when no other is
        consistent), so a contact below its limit is never released in their place.

    Returns
    -------
    tuple of Phase

    Raises
    ------
    SolverError
        ``"no_consistent_mode"`` when no choice is consistent; ``"dependent_contacts"``
        when a stick set to be tried has linearly dependent directions.
    """
    cand = sorted(candidates)
    base = [moving.get(j, Phase.STICK) for j in range(n_contacts)]
    try:
        return _resolve(cand, base, evaluate, static_limit, accel_scale, limit_rate, tuple(release))
    except _Singular as exc:
        raise SolverError("dependent_contacts", f"the contacts {exc.stuck} would stick together with linearly "
                          "dependent directions: their constraint forces are not unique (not supported)") from None


def _resolve(cand, base, evaluate, static_limit, accel_scale, limit_rate=None, release=()):
    def stick_ok(j, f, fd):
        lim = static_limit[j]
        if abs(f[j]) < lim * (1.0 - BOUNDARY_REL):
            return True
        if limit_rate is not None and limit_rate[j]:
            return abs(f[j]) <= lim * (1.0 + BOUNDARY_REL) and math.copysign(1.0, f[j]) * fd[j] < limit_rate[j]
        return abs(f[j]) <= lim * (1.0 + BOUNDARY_REL) and f[j] * fd[j] < 0.0

    def release_ok(j, sigma, gdd, gddd):
        tol = BOUNDARY_REL * accel_scale[j]
        if sigma * gdd[j] > tol:
            return True
        return abs(gdd[j]) <= tol and sigma * gddd[j] > 0.0

    # the natural release directions: those of the forces that would hold every candidate
    _, _, f_all, _ = evaluate(tuple(base))
    natural = {j: (1 if f_all[j] >= 0 else -1) for j in cand}
    sets = [S for size in range(len(cand), -1, -1) for S in itertools.combinations(cand, size)]
    sets = [S for S in sets if not set(S) & set(release)] + [S for S in sets if set(S) & set(release)]

    def consistent(S, R, signs):
        mode = list(base)
        for j, sg in zip(R, signs):
            mode[j] = Phase(sg)
        mode = tuple(mode)
        gdd, gddd, f, fd = evaluate(mode)
        if all(stick_ok(j, f, fd) for j in S) and all(release_ok(j, sg, gdd, gddd) for j, sg in zip(R, signs)):
            return mode
        return None

    # first every stick set with the natural directions, then with the other ones
    for S in sets:
        R = [j for j in cand if j not in S]
        mode = consistent(S, R, [natural[j] for j in R])
        if mode is not None:
            return mode
    for S in sets:
        R = [j for j in cand if j not in S]
        nat = tuple(natural[j] for j in R)
        for signs in itertools.product((1, -1), repeat=len(R)):
            if signs != nat:
                mode = consistent(S, R, signs)
                if mode is not None:
                    return mode
    raise SolverError("no_consistent_mode", f"no stick set of the contacts {cand} is consistent (complementarity)")


# ----------------------------------------------------------------------------------
# the integrator
# ----------------------------------------------------------------------------------
def _scales(structure: Structure, track: Track):
    """Displacement scale (m) and the highest angular frequency (rad/s)."""
    K = np.asarray(structure.stiffness)
    kmin = float(np.linalg.eigvalsh(K)[0])
    z = float(np.max(structure.static_friction)) / kmin
    z += track.max_displacement(0) if not track.is_flat else 0.0
    w = [2.0 * math.pi * float(structure.natural_frequencies_hz[-1])]
    w += [c.omega for c in track.components]
    return z, max(w)


def simulate_structure_ivp(structure: Structure, track: Track, t_end: float, *, t0: float = 0.0,
                           x0=None, v0=None, mode0=None, options: IvpOptions | None = None) -> IvpTrajectory:
    """Integrate the stick/slip motion of ``structure`` under ``track`` with ``solve_ivp``
    (DOP853) and event functions, from ``(x0, v0)`` at ``t0`` to ``t_end`` (module
    docstring).

    Parameters
    ----------
    structure : Structure
    track : Track
        Flat for free vibration.
    t_end : float
        End of the span (s), > ``t0``.
    t0 : float
        Start (s).
    x0, v0 : array (n,), optional
        Initial displacements (m) and velocities (m/s); zeros by default.
    mode0 : sequence of Phase, optional
        The initial mode; by default contacts with ``g_j' != 0`` slip in its sign and the
        others are decided by :func:`resolve_mode`. A given stick must have ``g_j' = 0``.
    options : IvpOptions, optional

    Returns
    -------
    IvpTrajectory

    Raises
    ------
    ValidationError
        A bad input (the message names it).
    SolverError
        ``"integration"`` when ``solve_ivp`` fails, ``"no_consistent_mode"`` when no mode is
        consistent, ``"dependent_contacts"`` for stuck contacts with dependent directions,
        ``"zeno"``, ``"max_events"``.
    """
    opts = options or IvpOptions()
    if not isinstance(structure, Structure):
        raise ValidationError("structure", structure, "must be a hbfric.structure.Structure")
    if not isinstance(track, Track):
        raise ValidationError("track", track, "must be a hbfric.Track")
    if not isinstance(opts, IvpOptions):
        raise ValidationError("options", opts, "must be an IvpOptions")
    t0, t_end = float(finite_real("t0", t0)), float(finite_real("t_end", t_end))
    if not t_end > t0:
        raise ValidationError("t_end", t_end, f"must be > t0 = {t0!r} s")
    n, m = structure.n_dofs, structure.n_contacts
    x = _state("x0", x0, n)
    v = _state("v0", v0, n)
    model = _Model(structure, track)
    z, w_max = _scales(structure, track)
    atol_frac = opts.rtol if opts.atol_scale is None else opts.atol_scale
    atol = np.concatenate([np.full(n, atol_frac * z), np.full(n, atol_frac * z * w_max)])
    h_max = 2.0 * math.pi / w_max * opts.max_step_fraction
    v_tol = 1e-12 * z * w_max  # |g'| below this at the start counts as at rest
    v_same = 1e-10 * z * w_max  # |g'| below this at another's event: it stops too
    decide = model.decide

    gdot0 = model.WT @ v - model.contact_input(t0, 1)
    if mode0 is None:
        moving = {j: Phase(1 if gdot0[j] > 0 else -1) for j in range(m) if abs(gdot0[j]) > v_tol}
        mode = decide(t0, x, v, moving, [j for j in range(m) if j not in moving])
    else:
        try:
            mode = tuple(Phase(int(p)) for p in mode0)
        except (TypeError, ValueError):
            raise ValidationError("mode0", mode0, "must be a sequence of Phase (-1, 0, +1)") from None
        if len(mode) != m:
            raise ValidationError("mode0", mode0, f"must have {m} entries (one per contact)")
        for j, p in enumerate(mode):
            if p == Phase.STICK and abs(gdot0[j]) > max(v_tol, 1e-9 * np.abs(v).max(initial=0.0)):
                raise ValidationError("mode0", mode0, f"contact {j} is stuck but moves (g' = {gdot0[j]:.3g} m/s)")

    segments, dense, events = [], [], []
    n_rhs = 0
    t = t0
    same_instant = 0
    while True:
        try:
            mm = model.mode(mode)
        except _Singular as exc:
            raise SolverError("dependent_contacts", f"the stuck contacts {exc.stuck} have linearly dependent "
                              f"directions at t = {t:.9g} s: their constraint forces are not unique") from None
        v = mm.project(t, v)
        evs, owners = _event_functions(mm, t)
        sol = solve_ivp(mm.fun, (t, t_end), np.concatenate([x, v]), method="DOP853", rtol=opts.rtol,
                        atol=atol, events=evs, dense_output=True, max_step=h_max)
        if sol.status < 0:
            raise SolverError("integration", f"solve_ivp failed at t = {t:.9g} s: {sol.message}",
                              reached={"t": float(sol.t[-1])})
        n_rhs += int(sol.nfev)
        hits = [(float(te[0]), i) for i, te in enumerate(sol.t_events) if len(te)]
        if not hits:
            segments.append(IvpSegment(mode, t, t_end, x, v))
            dense.append(sol.sol)
            x, v = sol.y[:n, -1].copy(), sol.y[n:, -1].copy()
            break
        t_ev, i_ev = min(hits)
        y_ev = sol.y_events[i_ev][0]
        if isinstance(owners[i_ev], tuple):
            c = structure.contacts[owners[i_ev][1]]
            raise SolverError("lift_off", f"the normal force of contact {c.name!r} reaches 0 at t = {t_ev:.10g} s "
                              f"(the contact lifts off and the friction model no longer applies)",
                              reached={"t": t_ev, "contact": c.name})
        segments.append(IvpSegment(mode, t, t_ev, x, v))
        dense.append(sol.sol)
        x, v = y_ev[:n].copy(), y_ev[n:].copy()
        trigger = owners[i_ev]
        # the contacts whose phase is decided now: the trigger, every stuck contact and
        # every slipping one that stops at the same instant (g' at the event location's
        # tolerance, decelerating)
        a_ev, _ = mm.accel_force(t_ev, x, v)
        gd = model.WT @ v - model.contact_input(t_ev, 1)
        gdd = model.WT @ a_ev - model.contact_input(t_ev, 2)
        moving = {j: mode[j] for j in range(m) if mode[j] != Phase.STICK and j != trigger
                  and not (abs(gd[j]) <= v_same and int(mode[j]) * gdd[j] <= 0.0)}
        breaking = (trigger,) if isinstance(trigger, int) and mode[trigger] == Phase.STICK else ()
        new_mode = decide(t_ev, x, v, moving, [j for j in range(m) if j not in moving], breaking)
        for j in range(m):
            if new_mode[j] == mode[j]:
                # a stopped contact that slips on the same way (a touch of g' = 0) is
                # recorded as the closed form records it, a reversal
                if j == trigger and mode[j] != Phase.STICK:
                    events.append(IvpEvent(t_ev, j, EventKind.REVERSAL))
                continue
            if mode[j] == Phase.STICK:
                k = EventKind.BREAKAWAY
            elif new_mode[j] == Phase.STICK:
                k = EventKind.STICK
            else:
                k = EventKind.REVERSAL
            events.append(IvpEvent(t_ev, j, k))
        same_instant = same_instant + 1 if t_ev - t <= 4.0 * np.finfo(float).eps * max(1.0, abs(t_ev)) else 0
        if same_instant > MAX_SAME_INSTANT:
            raise SolverError("zeno", f"{same_instant} phase changes at the same instant t = {t_ev:.17g} s: the "
                              f"switching does not resolve; reached {len(events)} events",
                              reached={"t": t_ev, "n_events": len(events)})
        if len(events) > opts.max_events:
            raise SolverError("max_events", f"more than {opts.max_events} events before t = {t_ev:.6g} s "
                              f"(of {t0:.6g}..{t_end:.6g} s); raise the event budget (max_events)",
                              reached={"t": t_ev, "n_events": len(events)})
        mode, t = new_mode, t_ev
        if t >= t_end:
            segments.append(IvpSegment(mode, t, t_end, x, v))
            dense.append(None)
            break
    return IvpTrajectory(structure, track, t0, t_end, tuple(segments), tuple(events), x, v, mode, n_rhs,
                         tuple(dense), model)


def _event_functions(mm: _Mode, start: float):
    """The terminal event functions of a mode and, per function, its contact.

    Each is held positive at the phase's first instant, where it starts on zero (a
    contact just released) or at rounding distance from it."""
    md = mm.model
    n = md.n
    funcs, owners = [], []
    for j in mm.slipping:
        sigma = float(int(mm.mode[j]))
        w, s1s, s1c = md.WT[j], md.s1_sin[j], md.s1_cos[j]

        def g_slip(t, y, w=w, sigma=sigma, s1s=s1s, s1c=s1c):
            if t <= start:
                return 1.0
            sn, cs = md.trig(t)
            return sigma * (w @ y[n:] - s1s @ sn - s1c @ cs)

        funcs.append(g_slip)
        owners.append(j)
    for pos, j in enumerate(mm.stuck):
        if md.varying:
            mus = md.structure.contacts[j].mu_s

            def g_hi(t, y, pos=pos, j=j, mus=mus):
                return 1.0 if t <= start else mus * md.normal(float(t), y[:n])[j] - mm.stuck_force(t, y, pos)

            def g_lo(t, y, pos=pos, j=j, mus=mus):
                return 1.0 if t <= start else mus * md.normal(float(t), y[:n])[j] + mm.stuck_force(t, y, pos)
        else:
            lim = md.static[j]

            def g_hi(t, y, pos=pos, lim=lim):
                return 1.0 if t <= start else lim - mm.stuck_force(t, y, pos)

            def g_lo(t, y, pos=pos, lim=lim):
                return 1.0 if t <= start else lim + mm.stuck_force(t, y, pos)

        funcs += [g_hi, g_lo]
        owners += [j, j]
    for j, c in enumerate(md.structure.contacts):
        if c.state_dependent_normal_force:
            def g_lift(t, y, j=j):
                return md.normal(float(t), y[:n])[j]

            funcs.append(g_lift)
            owners.append(("lift_off", j))
    for g in funcs:
        g.terminal, g.direction = True, -1
    return funcs, owners


def mode_at(structure: Structure, track: Track, t: float, x, v, moving: dict, candidates) -> tuple:
    """The mode :func:`simulate_structure_ivp` enters at time ``t`` (s) from ``(x, v)``:
    the contacts in ``moving`` (``{j: Phase}``) keep slipping, the ``candidates`` are
    decided by :func:`resolve_mode` (the velocity projected onto each tried stick set's
    constraint ``W_S^T x' = s_S'(t)``)."""
    n = structure.n_dofs
    return _Model(structure, track).decide(float(t), _state("x", x, n), _state("v", v, n),
                                           {int(j): Phase(int(p)) for j, p in moving.items()},
                                           [int(j) for j in candidates])


def _state(where: str, value, n: int) -> np.ndarray:
    if value is None:
        return np.zeros(n)
    try:
        arr = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ValidationError(where, value, "must be a vector of real numbers") from None
    if arr.size != n:
        raise ValidationError(where, list(arr), f"must have {n} entries (one per DOF)")
    if not np.all(np.isfinite(arr)):
        raise ValidationError(where, list(arr), "must be finite")
    return arr.copy()

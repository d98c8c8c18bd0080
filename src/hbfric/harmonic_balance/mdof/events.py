"""Event-based harmonic balance of an N-DOF structure with the exact friction harmonics.

The model (:mod:`hbfric.structure.system`)::

    M x'' + C x' + K x = p(t) - W f,     g = W^T x - s(t),
    slip:  f_j = mu_k_j N_j sign(g_j'),   stick: g_j' = 0, |f_j| <= mu_s_j N_j.

**The linear part, all harmonics.** Per harmonic ``g_n = g_lin,n - G(n omega) f_n`` with
``G(w) = W^T H(w) W``. Written in the complex modes of the first-order system
(``A = [[0, I], [-M^-1 K, -M^-1 C]] = V diag(lambda) V^-1``, ``X = [I 0] V``,
``Y = V^-1 [0; M^-1]``) the receptance is a sum of partial fractions::

    G(w) = sum_r R_r / (i w - lambda_r),   R_r = (W^T X)_{:r} (Y W)_{r:}   (rank one),

so the friction part of the contact motion is, with *every* harmonic (``n <= H`` and the
tail ``n > H`` together), a sum of first-order periodic responses::

    g(t) = g_lin(t) - Re sum_r (W^T X)_{:r} q_r(t),      q_r' = lambda_r q_r + (Y W f)_r(t),
    g'(t) = g_lin'(t) - Re sum_r (W^T X)_{:r} lambda_r q_r(t)        (X Y = 0).

The periodic ``q_r`` of a force that is a sum of exponentials on each piece is closed
form (below), so the balance holds for all harmonics exactly: the tail above ``H`` is not
dropped and costs nothing extra. ``H`` is the number of harmonics the result reports
(``x_n = H(n omega)(P_n - W f_n)`` per DOF, ``f_n`` exact from the pieces); the solve
does not depend on it. ``tail=False`` solves the classical truncated balance instead
(``g' = g_lin' - Re sum_{n <= H} i n omega G(n omega) f_n e^{i n omega t}``), which
converges only algebraically in ``H`` because ``f`` jumps at every event.

**The friction force.** Contact ``j`` follows its own :class:`~hbfric.solution.Topology`.
In slip, ``f_j = s mu_k_j N_j`` (constant). On a stick interval ``[t_a, t_b]`` the
exact constraint force is a combination of the exponentials of the motion with contact
``j`` held (the stuck system's modes ``e^{nu (t - t_a)}``), the excitation sinusoids
``e^{i p omega t}`` and a constant; the representation used is exactly that basis::

    f_j(t) = mu_s_j N_j sum_b c_b Re(kappa_b e^{mu_b (t - t_a)}),
    mu_b in {0} u {+-i p omega: track orders p} u {nu: stuck-system modes},

(``kappa = 1`` and ``-i`` give the real and imaginary parts of a complex pair). For a
structure with one contact (``y25-empty``, ``y25-2dof``) it is exact with all stuck
modes, so the stick-slip balance is exact like the pure-slip one. With several contacts
the held system of contact ``j`` is taken with the others slipping (their switches inside
the stick interval change it), and ``stick_modes`` keeps the slowest stuck modes only:
then the representation is an approximation whose error the collocation residual of the
interval does not show; the solution's ``detail.stick_modes_dropped`` says how many.

Periodic response of one mode ``lambda`` (``Re lambda < 0``) to one basis piece
``e^{mu (t - a)}`` on ``[a, a + L]``, at ``t`` with ``tau = (t - a) mod T``::

    tau <  L:  Q = E(lambda tau; mu - lambda, tau) + E(lambda (tau + T); mu - lambda, L) / (1 - e^{lambda T})
    tau >= L:  Q = E(lambda tau; mu - lambda, L) / (1 - e^{lambda T}),
    E(B; z, l) = e^B (e^{z l} - 1) / z      (by its Taylor series for |z l| < 1/2),

with the exact derivatives ``dQ/dtau = lambda Q + e^{mu tau} [tau < L]`` and ``dQ/dL =
e^{lambda (tau + T [tau < L] - L) + mu L} / (1 - e^{lambda T})``: the Jacobian of the
balance is analytic.

**Unknowns and equations** (per contact, in its topology's order; instants as phases
``omega t`` in rad, stick coefficients in units of ``mu_s N``):

- reversal at ``t_e``: unknown ``t_e``; equation ``g_j'(t_e) = 0``;
- stick interval: unknowns ``t_a, t_b, c_1..c_B``; equations ``g_j'(t_a) = 0`` (stick
  onset), ``g_j'(t_k) = 0`` at the ``B`` Chebyshev points ``t_k = t_a + L (1 - cos(k pi
  / B)) / 2``, ``k = 1..B`` (so at ``t_b`` too), and ``f_j(t_b) = s mu_s_j N_j``
  (breakaway into slip ``s``).

The velocities are scaled by ``omega mu_s N |G(0)_jj|``. Newton (damped, analytic
Jacobian) solves the system; after it the solution is checked on the exact closed form:
ordered events; at each reversal the force that would hold the contact (the others'
forces as they are) beyond ``mu_s N`` (else it would stick there); on a sampling of
``CHECK_SAMPLES`` instants per period, slip velocities of the assumed sign and stick
forces within ``mu_s N``.

Cost. One residual with its Jacobian costs ``O(N_t * 2n * N_e)`` exponentials (``N_t``
evaluation instants, ``N_e`` force elements: one per slip piece, ``B`` per stick
interval), so it grows linearly with the DOF count ``n`` -- the price of the exact tail
(every mode's periodic response); the eigen-decompositions are made once per structure
and cached. The conditioning of a stick basis worsens as its exponents crowd on a short
interval (several stuck modes with ``|nu| L`` small): its coefficients then cancel and
the residual reaches a floor above rounding.

Public: :func:`solve_structure_hb`, :class:`StructureEventsOptions`, :class:`EventsDetail`,
:func:`guess_from_trajectory`, :func:`slip_guess`, :func:`contact_topologies`.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ... import metrics, stability
from ...errors import SolverError, ValidationError
from ...model import Track
from ...solution import (TWO_PI, ContactResponse, DofResponse, Event, EventKind, Method, PeriodicSolution, Phase,
                         Status, StructureResponse, Topology, WheelResponse)
from ...structure.receptance import Receptance
from ...structure.system import Structure

__all__ = ["EventsDetail", "StructureEventsOptions", "contact_topologies", "guess_from_trajectory",
           "guess_from_steady_state", "slip_guess", "solve_structure_hb", "stick_basis"]

#: samples per period of the consistency check and of the peaks / rms
CHECK_SAMPLES = 1024
#: below this |z l| the exponential difference is summed from its Taylor series
_SERIES_BELOW = 0.5
_SERIES_TERMS = 18


# ----------------------------------------------------------------------------------
# options
# ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class StructureEventsOptions:
    """Options of :func:`solve_structure_hb`.

    Parameters
    ----------
    harmonics : int
        ``H``: harmonics reported in the result (and balanced, with ``tail=False``).
    tail : bool
        Balance every harmonic (closed-form modal sums; default). ``False``: the
        truncated balance of harmonics ``n <= H`` only (finite-difference Jacobian).
    stick_modes : int or None
        Stuck-system modes (complex pairs or real modes, slowest first) in each stick
        basis; ``None`` keeps up to ``MAX_STICK_MODES``.
    tol : float
        Newton stops when the max-norm of the scaled residual is below.
    max_iter : int
    check_consistency : bool
    stability : bool
        Floquet multipliers from the exact monodromy along the orbit (``2n x 2n``
        transition matrices: for large ``n`` more than the balance itself costs).
    """

    harmonics: int = 25
    tail: bool = True
    stick_modes: int | None = None
    tol: float = 1e-12
    max_iter: int = 40
    check_consistency: bool = True
    stability: bool = True

    def __post_init__(self):
        for key, lo in (("harmonics", 1), ("max_iter", 1)):
            v = getattr(self, key)
            if isinstance(v, bool) or int(v) != v or v < lo:
                raise ValidationError(key, v, f"must be an integer >= {lo}")
            object.__setattr__(self, key, int(v))
        if self.stick_modes is not None:
            v = self.stick_modes
            if isinstance(v, bool) or int(v) != v or v < 0:
                raise ValidationError("stick_modes", v, "must be None or an integer >= 0")
            object.__setattr__(self, "stick_modes", int(v))
        if not (isinstance(self.tol, (int, float)) and math.isfinite(self.tol) and self.tol > 0):
            raise ValidationError("tol", self.tol, "must be a positive finite number")
        for key in ("tail", "check_consistency", "stability"):
            if not isinstance(getattr(self, key), bool):
                raise ValidationError(key, getattr(self, key), "must be true or false")


#: stuck-system modes kept per stick basis by default
MAX_STICK_MODES = 8

RESIDUAL_NORM = ("max-norm of the event conditions: g_j' over omega mu_s N |G(0)_jj| at reversals, stick "
                 "onsets and stick collocation points; the breakaway force over mu_s N")


# ----------------------------------------------------------------------------------
# the structure's modal data (once per structure)
# ----------------------------------------------------------------------------------
class _Modes:
    """Complex modes of the first-order system and their contact residues."""

    def __init__(self, structure: Structure):
        n = structure.n_dofs
        M = np.asarray(structure.M)
        Minv = np.linalg.inv(M)
        A = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-Minv @ structure.stiffness, -Minv @ structure.damping]])
        lam, V = np.linalg.eig(A)
        cond = np.linalg.cond(V)
        if not cond < 1e10:
            raise SolverError("defective", f"the structure's first-order system is (nearly) defective: eigenvector "
                                           f"condition number {cond:.3g} (e.g. critically damped modes); the "
                                           "modal closed form of the event balance needs distinct modes")
        Vi = np.linalg.inv(V)
        W = np.asarray(structure.W)
        self.lam = lam
        self.X = V[:n]
        self.Y = Vi[:, n:] @ Minv
        self.C = W.T @ self.X            # (m, 2n)
        self.B = self.Y @ W              # (2n, m)
        self.Clam = self.C * lam         # (m, 2n)
        self.Xlam = self.X * lam


#: the modal data of the last structures (a structure holds arrays: not hashable)
_MODE_CACHE: dict = {}


def _cached(structure: Structure, key, build):
    """``build()`` once per structure object and key (the structure's eigen-decompositions
    are its own: computed once, reused by every point of a sweep)."""
    hit = _MODE_CACHE.get((id(structure), key))
    if hit is not None and hit[0] is structure:
        return hit[1]
    if len(_MODE_CACHE) >= 64:
        _MODE_CACHE.clear()
    out = build()
    _MODE_CACHE[(id(structure), key)] = (structure, out)
    return out


def _modes(structure: Structure) -> _Modes:
    return _cached(structure, "modes", lambda: _Modes(structure))


def _receptance(structure: Structure) -> Receptance:
    return _cached(structure, "receptance", lambda: Receptance(structure))


def _stuck_modes(structure: Structure, j: int) -> np.ndarray:
    """Eigenvalues of the structure with contact ``j`` held (``w_j^T x`` fixed), one per
    complex pair (``Im > 0``) and the real ones, slowest first."""
    def build():
        n = structure.n_dofs
        w = np.asarray(structure.contacts[j].w, dtype=float)
        q, _ = np.linalg.qr(np.column_stack([w, np.eye(n)]))
        N = q[:, 1:n]                                        # orthonormal basis of w^T x = 0
        Mr = N.T @ structure.M @ N
        Kr = N.T @ structure.stiffness @ N
        Cr = N.T @ structure.damping @ N
        k = n - 1
        Mi = np.linalg.inv(Mr)
        A = np.block([[np.zeros((k, k)), np.eye(k)], [-Mi @ Kr, -Mi @ Cr]])
        nu = np.linalg.eigvals(A)
        keep = nu[(nu.imag > 0) | (np.abs(nu.imag) <= 1e-12 * np.abs(nu))]
        return keep[np.argsort(np.abs(keep))]
    return _cached(structure, ("stuck", j), build)


def stick_basis(structure: Structure, j: int, orders, omega: float, stick_modes: int | None) -> tuple:
    """The exponents ``mu_b`` and weights ``kappa_b`` of contact ``j``'s stick basis, and
    how many stuck modes were dropped (module docstring)."""
    mus, kap = [0.0 + 0j], [1.0 + 0j]
    for p in orders:
        mus += [1j * p * omega, 1j * p * omega]
        kap += [1.0, -1j]
    dropped = 0
    if structure.n_dofs > 1 and (stick_modes is None or stick_modes > 0):
        keep = _stuck_modes(structure, j)
        limit = MAX_STICK_MODES if stick_modes is None else stick_modes
        dropped = max(0, len(keep) - limit)
        for v in keep[:limit]:
            if abs(v.imag) <= 1e-12 * abs(v):
                mus.append(complex(v.real, 0.0))
                kap.append(1.0)
            else:
                mus += [v, v]
                kap += [1.0, -1j]
    return np.array(mus, complex), np.array(kap, complex), dropped


# ----------------------------------------------------------------------------------
# layout of the unknowns
# ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Slot:
    contact: int
    kind: EventKind
    s_after: int
    index: int          # first unknown
    size: int


class _Layout:
    """Where each contact's unknowns sit in ``z``; the basis of each contact's sticks."""

    def __init__(self, structure, topologies, orders, omega, stick_modes):
        self.topologies = tuple(topologies)
        self.bases = []
        self.dropped = 0
        self.slots = []
        i = 0
        for j, topo in enumerate(self.topologies):
            if topo.locked:
                raise ValidationError("topology", f"contact {structure.contacts[j].name!r} locked",
                                      "a contact stuck over the whole period is not supported by the event "
                                      "balance (its stuck level is not determined by the balance)")
            if topo.n_stick:
                mus, kap, dropped = stick_basis(structure, j, orders, omega, stick_modes)
                self.dropped += dropped
            else:
                mus, kap = np.zeros(0, complex), np.zeros(0, complex)
            self.bases.append((mus, kap))
            for kind, s in topo.events:
                size = 2 + len(mus) if kind is EventKind.STICK else 1
                self.slots.append(_Slot(j, kind, s, i, size))
                i += size
        self.size = i

    def contact_slots(self, j):
        return [s for s in self.slots if s.contact == j]


# ----------------------------------------------------------------------------------
# closed forms
# ----------------------------------------------------------------------------------
def _expdiff(B, z, ell):
    """``e^B (e^{z ell} - 1) / z`` elementwise, without cancellation at small ``z ell``."""
    B, z, ell = np.broadcast_arrays(B, z, ell)
    zl = z * ell
    small = np.abs(zl) < _SERIES_BELOW
    with np.errstate(divide="ignore", invalid="ignore"):
        out = (np.exp(B + zl) - np.exp(B)) / z
    if np.any(small):
        zs = zl[small]
        ser = np.ones_like(zs)
        for k in range(_SERIES_TERMS, 1, -1):   # phi_1(x) = 1 + x/2! + x^2/3! + ... (Horner)
            ser = 1.0 + ser * zs / k
        out[small] = np.exp(B[small]) * ell[small] * ser
    return out


class _Pieces:
    """The friction elements of unknowns ``z``: per element its contact, start ``a`` (s),
    length ``L`` (s), exponent ``mu``, complex amplitude (N), and how these depend on ``z``
    (indices of the unknowns, for the Jacobian)."""

    def __init__(self, structure, layout: _Layout, z, omega):
        T = TWO_PI / omega
        a, L, mu, amp, cj = [], [], [], [], []
        ia, ib, ic = [], [], []              # a = z[ia]/w; L = (z[ib] - z[ia])/w (+ T); amp = z[ic] * base
        base = []
        for j in range(len(layout.topologies)):
            con = structure.contacts[j]
            slots = layout.contact_slots(j)
            mus, kap = layout.bases[j]
            starts = [s.index for s in slots]
            for q, s in enumerate(slots):
                nxt = starts[(q + 1) % len(slots)]
                wrap = T if q + 1 == len(slots) else 0.0
                if s.kind is EventKind.STICK:
                    i0, i1 = s.index, s.index + 1
                    for b in range(len(mus)):
                        a.append(z[i0] / omega)
                        L.append((z[i1] - z[i0]) / omega)
                        mu.append(mus[b])
                        base.append(kap[b] * con.static_friction)
                        amp.append(kap[b] * con.static_friction * z[s.index + 2 + b])
                        cj.append(j)
                        ia.append(i0), ib.append(i1), ic.append(s.index + 2 + b)
                    slip_from = i1
                else:
                    slip_from = s.index
                a.append(z[slip_from] / omega)
                L.append((z[nxt] - z[slip_from]) / omega + wrap)
                mu.append(0.0)
                base.append(0.0)
                amp.append(s.s_after * con.kinetic_friction + 0j)
                cj.append(j)
                ia.append(slip_from), ib.append(nxt), ic.append(-1)
        self.T, self.omega = T, omega
        self.a, self.L = np.array(a, float), np.array(L, float)
        self.mu, self.amp = np.array(mu, complex), np.array(amp, complex)
        self.base = np.array(base, complex)
        self.cj = np.array(cj, int)
        self.ia, self.ib, self.ic = np.array(ia, int), np.array(ib, int), np.array(ic, int)

    def force(self, t, j=None):
        """The exact friction forces at times ``t`` (s): shape (len(t), m) (or (len(t),) for ``j``)."""
        t = np.atleast_1d(np.asarray(t, float))
        tau = np.mod(t[:, None] - self.a[None, :], self.T)
        inside = tau < self.L[None, :]
        val = np.real(self.amp[None, :] * np.exp(self.mu[None, :] * np.where(inside, tau, 0.0))) * inside
        m = int(self.cj.max()) + 1
        out = np.zeros((t.size, m))
        for jj in range(m):
            out[:, jj] = val[:, self.cj == jj].sum(axis=1)
        return out if j is None else out[:, j]


class _Linear:
    """The excitation's part: ``g_lin``, ``x_lin`` and their derivatives in the time domain."""

    def __init__(self, structure: Structure, track: Track, rec: Receptance, modes: "_Modes | None" = None):
        fo = structure.forcing(track)
        self.fo = fo
        self.rec = rec
        self.omegas = np.asarray(fo.omegas)
        if modes is not None:
            # g_lin = W^T X diag(1/(i w - lambda)) Y P - S: the contact rows only, O(n) per
            # component once Y P is formed (the DOF response is formed when asked for)
            self.glin = np.array([modes.C @ ((modes.Y @ fo.P[k]) / (1j * w - modes.lam)) - fo.S[k]
                                  for k, w in enumerate(self.omegas)])
        else:
            self.glin = np.array([rec.contact_linear(w, fo.P[k], fo.S[k]) for k, w in enumerate(self.omegas)])

    @functools.cached_property
    def xlin(self) -> np.ndarray:
        return np.array([self.rec.solve(w, self.fo.P[k]) for k, w in enumerate(self.omegas)])

    def g(self, t, d=0):
        return Structure_signal(self.omegas, self.glin, t, d)

    def x(self, t, d=0):
        return Structure_signal(self.omegas, self.xlin, t, d)


def Structure_signal(omegas, amps, t, d):
    """``d^d/dt^d Re sum_k amps[k] e^{i w_k t}`` at times ``t``: (len(t),) + amps.shape[1:].

    Summed elementwise: a few track components only, and a BLAS call on such small
    complex arrays costs more than the sum (thread start-up)."""
    t = np.atleast_1d(np.asarray(t, float))
    ph = np.exp(1j * np.multiply.outer(t, omegas)) * (1j * omegas) ** d
    amps = np.asarray(amps)
    if amps.ndim == 1:
        return np.real((ph * amps[None, :]).sum(axis=1))
    return np.real((ph[:, :, None] * amps[None, :, :]).sum(axis=1))


def _phi1(x):
    """``(e^x - 1) / x`` by its Taylor series (Horner), for ``|x| < _SERIES_BELOW``."""
    ser = np.ones_like(x)
    for k in range(_SERIES_TERMS, 1, -1):
        ser = 1.0 + ser * x / k
    return ser


def _mode_tensors(t, pc: _Pieces, lam, need_derivs=True):
    """``Q[t, r, e]`` and its derivatives by ``tau`` and ``L`` (module docstring).

    With ``P = tau + T [tau < L]`` (the start of the piece's latest complete occurrence
    before ``t``) and ``z = mu - lambda``::

        Q = [tau < L] (e^{mu tau} - e^{lambda tau}) / z + (e^{lambda (P - L) + mu L} - e^{lambda P}) / (z (1 - e^{lambda T}))

    Two exponentials of the full tensor (``e^{lambda tau}``, ``e^{lambda (P - L)}``, both
    of arguments with ``Re <= 0``: no overflow); where ``|z tau|`` or ``|z L|`` is small the
    differences are taken by the series of ``(e^x - 1)/x``."""
    T = pc.T
    tau = np.mod(t[:, None] - pc.a[None, :], T)                # (Nt, Ne)
    inside = tau < pc.L[None, :]
    den = -lam * T * _phi1_or_direct(lam * T)                   # 1 - e^{lam T}, no cancellation
    eT = np.exp(lam * T)
    lam3 = lam[None, :, None]
    in3 = inside[:, None, :]
    tau3 = tau[:, None, :]
    L3 = pc.L[None, None, :]
    mu3 = pc.mu[None, None, :]
    z = mu3 - lam3
    e_lt = np.exp(lam3 * tau3)                                  # e^{lambda tau}
    E1 = np.where(in3, e_lt * eT[None, :, None], e_lt)          # e^{lambda P}
    P3 = tau3 + np.where(in3, T, 0.0)
    emuL = np.exp(pc.mu * pc.L)[None, None, :]
    E2 = np.exp(lam3 * (P3 - L3)) * emuL                        # e^{lambda (P - L) + mu L}
    emt = np.where(inside, np.exp(pc.mu[None, :] * np.where(inside, tau, 0.0)), 0.0)[:, None, :]
    den3 = den[None, :, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        part = np.where(in3, (emt - e_lt) / z, 0.0)
        full = (E2 - E1) / (z * den3)
    zt = np.broadcast_to(z * np.where(in3, tau3, 0.0), part.shape)
    sp = in3 & (np.abs(zt) < _SERIES_BELOW)
    if np.any(sp):
        tb = np.broadcast_to(tau3, sp.shape)
        part[sp] = np.broadcast_to(e_lt, sp.shape)[sp] * tb[sp] * _phi1(zt[sp])
    zL = np.broadcast_to(z * L3, full.shape)
    sf = np.abs(zL) < _SERIES_BELOW
    if np.any(sf):
        Lb = np.broadcast_to(L3, sf.shape)
        full[sf] = (E1[sf] * Lb[sf] * _phi1(zL[sf])) / np.broadcast_to(den3, sf.shape)[sf]
    Q = part + full
    if not need_derivs:
        return Q, None, None
    Qt = lam3 * Q + emt
    QL = E2 / den3
    return Q, Qt, QL


def _phi1_or_direct(x):
    """``(e^x - 1) / x`` for a vector ``x`` (series where small)."""
    x = np.asarray(x)
    small = np.abs(x) < _SERIES_BELOW
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(small, 1.0, (np.exp(x) - 1.0) / np.where(small, 1.0, x))
    if np.any(small):
        out = np.array(out)
        out[small] = _phi1(x[small])
    return out


# ----------------------------------------------------------------------------------
# the residual and its Jacobian
# ----------------------------------------------------------------------------------
class _Balance:
    """The event conditions of one point (structure, track, topologies)."""

    def __init__(self, structure, track, topologies, options):
        self.structure, self.track, self.opts = structure, track, options
        self.omega = track.primary.omega
        self.orders = _orders(track)
        self.rec = _receptance(structure)
        self.modes = _modes(structure)
        self.lin = _Linear(structure, track, self.rec, self.modes)
        self.layout = _Layout(structure, topologies, self.orders, self.omega, options.stick_modes)
        G0 = np.abs(np.diag(self.rec.static_contact))
        self.vref = self.omega * structure.static_friction * G0
        self._Gn = None

    # evaluation instants and the rows they feed
    def _instants(self, z):
        """``(t, contact, ia, ib, xi)``: instant ``t = (z[ia] + xi (z[ib] - z[ia]))/omega``."""
        out = []
        for s in self.layout.slots:
            if s.kind is EventKind.REVERSAL:
                out.append((s.contact, s.index, s.index, 0.0))
            else:
                B = self.layout.bases[s.contact][0].size
                out.append((s.contact, s.index, s.index + 1, 0.0))
                for k in range(1, B + 1):
                    out.append((s.contact, s.index, s.index + 1, 0.5 * (1.0 - math.cos(k * math.pi / B))))
        j = np.array([o[0] for o in out], int)
        ia = np.array([o[1] for o in out], int)
        ib = np.array([o[2] for o in out], int)
        xi = np.array([o[3] for o in out], float)
        t = (z[ia] + xi * (z[ib] - z[ia])) / self.omega
        return t, j, ia, ib, xi

    def gdot(self, t, pc):
        """``g'`` (m/s) of every contact at times ``t``: shape (len(t), m)."""
        if not self.opts.tail:
            return self._gdot_truncated(t, pc)
        Q, _, _ = _mode_tensors(t, pc, self.modes.lam, need_derivs=False)
        Bc = self.modes.B[:, pc.cj] * pc.amp[None, :]
        q = np.einsum("tre,re->tr", Q, Bc)
        return self.lin.g(t, 1) - np.real(q @ self.modes.Clam.T)

    def residual(self, z, jac=True):
        z = np.asarray(z, float)
        w = self.omega
        pc = _Pieces(self.structure, self.layout, z, w)
        t, jc, ia, ib, xi = self._instants(z)
        nz = z.size
        rows_gd = len(t)
        if not self.opts.tail:
            R = self._residual_values(z, pc, t, jc)
            if not jac:
                return R, None
            return R, self._fd_jacobian(z, R)
        lam = self.modes.lam
        Q, Qt, QL = _mode_tensors(t, pc, lam)
        Bc = self.modes.B[:, pc.cj]                                   # (2n, Ne)
        CjT = self.modes.Clam[jc]                                      # (Nt, 2n): row of contact j(t)
        # K*[t, e] = sum_r Clam[j(t), r] B[r, c(e)] Q*[t, r, e]
        Kq = np.einsum("tr,re,tre->te", CjT, Bc, Q)
        gd = self.lin.g(t, 1)[np.arange(rows_gd), jc] - np.real((Kq * pc.amp[None, :]).sum(axis=1))
        R = np.empty(nz)
        scale = self.vref[jc]
        Rg = gd / scale
        J = np.zeros((nz, nz)) if jac else None
        if jac:
            Kt = np.einsum("tr,re,tre->te", CjT, Bc, Qt)
            KL = np.einsum("tr,re,tre->te", CjT, Bc, QL)
            gdd = self.lin.g(t, 2)[np.arange(rows_gd), jc] - np.real((Kt * pc.amp[None, :]).sum(axis=1))
            Jg = np.zeros((rows_gd, nz))
            # the instant t = (z[ia] + xi (z[ib] - z[ia])) / omega
            np.add.at(Jg, (np.arange(rows_gd), ia), gdd * (1.0 - xi) / w)
            np.add.at(Jg, (np.arange(rows_gd), ib), gdd * xi / w)
            # the pieces: a_e = z[ia_e]/w (tau = t - a), L_e = (z[ib_e] - z[ia_e])/w
            dA = np.real(Kt * pc.amp[None, :]) / w            # d gd / d z[ia_e] via a (tau decreases)
            dL = -np.real(KL * pc.amp[None, :]) / w
            for e in range(pc.a.size):
                Jg[:, pc.ia[e]] += dA[:, e] - dL[:, e]
                Jg[:, pc.ib[e]] += dL[:, e]
                if pc.ic[e] >= 0:
                    Jg[:, pc.ic[e]] += -np.real(Kq[:, e] * pc.base[e])
            Jg /= scale[:, None]
        # assemble rows in slot order: reversal -> 1 row; stick -> onset + B collocation + breakaway
        k = 0
        for s in self.layout.slots:
            if s.kind is EventKind.REVERSAL:
                R[s.index] = Rg[k]
                if jac:
                    J[s.index] = Jg[k]
                k += 1
            else:
                mus, kap = self.layout.bases[s.contact]
                B = mus.size
                R[s.index:s.index + B + 1] = Rg[k:k + B + 1]
                if jac:
                    J[s.index:s.index + B + 1] = Jg[k:k + B + 1]
                k += B + 1
                Lb = (z[s.index + 1] - z[s.index]) / w
                ex = kap * np.exp(mus * Lb)
                c = z[s.index + 2:s.index + 2 + B]
                rb = s.index + B + 1
                R[rb] = float(np.real(ex) @ c) - s.s_after
                if jac:
                    J[rb, s.index + 2:s.index + 2 + B] = np.real(ex)
                    dl = float(np.real(mus * ex) @ c) / w
                    J[rb, s.index + 1] += dl
                    J[rb, s.index] -= dl
        return R, J

    # ------------------------------------------------------------- truncated balance
    def _harmonic_receptances(self):
        if self._Gn is None:
            H = self.opts.harmonics
            self._Gn = np.array([self.rec.contact(n * self.omega) for n in range(1, H + 1)])
        return self._Gn

    def force_harmonics(self, pc, H):
        """Exact one-sided harmonics ``F_0..F_H`` (N) of every contact's force, (H+1, m)."""
        n = np.arange(H + 1)
        inw = 1j * n * self.omega
        T = pc.T
        out = np.zeros((H + 1, self.structure.n_contacts), complex)
        for mu_sign in (1, -1):
            mu = pc.mu if mu_sign == 1 else np.conj(pc.mu)
            amp = pc.amp if mu_sign == 1 else np.conj(pc.amp)
            zz = mu[None, :] - inw[:, None]
            c = amp[None, :] * np.exp(-inw[:, None] * pc.a[None, :]) * _expdiff(0.0, zz, pc.L[None, :]) / (2 * T)
            for j in range(out.shape[1]):
                out[:, j] += c[:, pc.cj == j].sum(axis=1)
        out[1:] *= 2.0
        return out

    def _gdot_truncated(self, t, pc):
        H = self.opts.harmonics
        F = self.force_harmonics(pc, H)
        Gn = self._harmonic_receptances()
        n = np.arange(1, H + 1)
        gn = np.einsum("nij,nj->ni", Gn, F[1:])                       # (H, m)
        ph = np.exp(1j * np.multiply.outer(t, n * self.omega)) * (1j * n * self.omega)
        return self.lin.g(t, 1) - np.real(ph @ gn)

    def _residual_values(self, z, pc, t, jc):
        gd = self.gdot(t, pc)[np.arange(len(t)), jc] / self.vref[jc]
        R = np.empty(z.size)
        k = 0
        w = self.omega
        for s in self.layout.slots:
            if s.kind is EventKind.REVERSAL:
                R[s.index] = gd[k]
                k += 1
            else:
                mus, kap = self.layout.bases[s.contact]
                B = mus.size
                R[s.index:s.index + B + 1] = gd[k:k + B + 1]
                k += B + 1
                Lb = (z[s.index + 1] - z[s.index]) / w
                R[s.index + B + 1] = float(np.real(kap * np.exp(mus * Lb)) @ z[s.index + 2:s.index + 2 + B]) - s.s_after
        return R

    def _fd_jacobian(self, z, R):
        J = np.empty((z.size, z.size))
        for i in range(z.size):
            h = 1e-7 * max(1.0, abs(z[i]))
            zp = z.copy()
            zp[i] += h
            pc = _Pieces(self.structure, self.layout, zp, self.omega)
            t, jc, *_ = self._instants(zp)
            J[:, i] = (self._residual_values(zp, pc, t, jc) - R) / h
        return J


def _orders(track: Track) -> tuple:
    """Track orders ``p_k = omega_k / omega`` (integers)."""
    w = track.primary.omega
    out = []
    for c in track.components:
        p = c.omega / w
        if abs(p - round(p)) > 1e-9 * p or round(p) < 1:
            raise ValidationError("track", c.freq_hz, "every track component must be an integer multiple of the "
                                  "primary frequency for a periodic balance")
        out.append(int(round(p)))
    return tuple(out)


# ----------------------------------------------------------------------------------
# Newton
# ----------------------------------------------------------------------------------
def _newton(bal: _Balance, z0, tol, max_iter):
    z = np.array(z0, float)
    R, J = bal.residual(z)
    nr = float(np.max(np.abs(R)))
    nev = 1
    for it in range(max_iter + 1):
        if not math.isfinite(nr):
            return z, nr, it, nev, False, "residual not finite"
        if nr <= tol:
            return z, nr, it, nev, True, "converged"
        if it == max_iter:
            break
        try:
            dz = np.linalg.solve(J, -R)
        except np.linalg.LinAlgError:
            return z, nr, it, nev, False, "singular Jacobian"
        # the full step with its Jacobian (it is nearly always taken); shorter steps
        # are tried on the residual alone, the Jacobian formed where one is taken
        lam = 1.0
        for trial in range(30):
            zn = z + lam * dz
            with np.errstate(all="ignore"):
                Rn, Jn = bal.residual(zn, jac=trial == 0)
            nev += 1
            nrn = float(np.max(np.abs(Rn)))
            if math.isfinite(nrn) and nrn < nr * (1.0 - 1e-4 * lam):
                if Jn is None:
                    Rn, Jn = bal.residual(zn)
                    nev += 1
                break
            lam *= 0.5
        else:
            floor = 1e3 * np.finfo(float).eps * max(1.0, float(np.max(np.abs(z))))
            if nr <= max(tol, floor) * 1e2:
                return z, nr, it, nev, True, f"converged to the rounding floor (residual {nr:.3g})"
            return z, nr, it, nev, False, f"no descent (residual stuck at {nr:.3g})"
        z, R, J, nr = zn, Rn, Jn, nrn
    return z, nr, max_iter, nev, False, f"no convergence in {max_iter} iterations (residual {nr:.3g})"


# ----------------------------------------------------------------------------------
# guesses
# ----------------------------------------------------------------------------------
def contact_topologies(phases_per_contact) -> tuple:
    """One :class:`Topology` per contact from its cyclic sequence of phases."""
    return tuple(Topology.from_phases(p) for p in phases_per_contact)


def slip_guess(structure: Structure, track: Track):
    """Pure-slip topologies and instants from the frictionless motion: each contact
    reverses where ``g_lin'`` changes sign (two reversals per period; a guess for large
    amplitudes)."""
    rec = _receptance(structure)
    lin = _Linear(structure, track, rec)
    w = track.primary.omega
    tt = np.linspace(0.0, TWO_PI / w, 4097)[:-1]
    gd = lin.g(tt, 1)
    topos, z = [], []
    for j in range(structure.n_contacts):
        s = np.sign(gd[:, j])
        idx = np.nonzero(s != np.roll(s, -1))[0]
        if len(idx) != 2:
            raise ValidationError("guess", None, f"contact {structure.contacts[j].name!r}: the frictionless motion "
                                  f"reverses {len(idx)} times per period; give topologies and a guess")
        ev = []
        for i in idx:
            ev.append((float(tt[i] * w), int(s[(i + 1) % len(s)])))
        ev.sort()
        topos.append(Topology(tuple((EventKind.REVERSAL, sa) for _, sa in ev)))
        z += [p for p, _ in ev]
    return tuple(topos), np.array(z)


def guess_from_trajectory(structure: Structure, track: Track, traj, t_start: float, options=None):
    """Topologies and unknowns from one period ``[t_start, t_start + T]`` of a trajectory
    (an object with ``.events`` of ``(t, contact, kind)``, ``.t_end`` and ``.evaluate(t)``
    giving ``mode`` and ``f``; it must extend one stick interval beyond the period). The
    stick coefficients are least-squares fits of the basis to its constraint forces; the
    instants are shifted by whole periods into ``[0, 2 pi)`` of ``t_start``'s period."""
    opts = options or StructureEventsOptions()
    w = track.primary.omega
    T = TWO_PI / w
    orders = _orders(track)
    shift = T * math.floor(t_start / T)
    topos, z = [], []
    for j in range(structure.n_contacts):
        evs = [e.t for e in traj.events if e.contact == j and t_start <= e.t < t_start + T]
        evs = sorted(set(evs))
        if not evs:
            raise ValidationError("guess", None, f"contact {structure.contacts[j].name!r} has no event in the "
                                  "trajectory's last period (locked, or no periodic motion)")
        n_ev = len(evs)
        nxt = np.array(evs[1:] + [evs[0] + T])
        mid = 0.5 * (np.array(evs) + nxt)
        after = [int(p) for p in traj.evaluate(np.where(mid > traj.t_end, mid - T, mid))["mode"][:, j]]
        mus, kap, _ = stick_basis(structure, j, orders, w, opts.stick_modes)
        events, zz = [], []
        for i in range(n_ev):
            before, now = after[i - 1], after[i]
            if before == 0 or now == before:
                continue                        # a breakaway (taken with its stick) or no change
            t_e = evs[i]
            if now != 0:
                events.append((EventKind.REVERSAL, now))
                zz.append((t_e - shift) * w)
                continue
            tb = nxt[i]
            events.append((EventKind.STICK, after[(i + 1) % n_ev]))
            ts = np.linspace(t_e, tb, 4 * mus.size + 8)[1:-1]
            f = traj.evaluate(ts)["f"][:, j] / structure.contacts[j].static_friction
            A = np.real(kap[None, :] * np.exp(np.outer(ts - t_e, mus)))
            c, *_ = np.linalg.lstsq(A, f, rcond=None)
            zz += [(t_e - shift) * w, (tb - shift) * w] + list(c)
        topos.append(Topology(tuple(events)))
        z += zz
    return tuple(topos), np.array(z, float)


class _PeriodicOrbit:
    """One period of a shooting solution as :func:`guess_from_trajectory` reads it."""

    def __init__(self, detail):
        self.events = detail.trajectory.events
        self.t_end = math.inf
        self._detail = detail

    def evaluate(self, t):
        """``mode`` and ``f`` with time on the first axis (the shooting detail has the
        contacts first)."""
        e = self._detail.evaluate(t)
        return {"mode": np.asarray(e["mode"]).T, "f": np.asarray(e["f"]).T}


def guess_from_steady_state(solution, options=None):
    """Topologies and unknowns from a time-domain steady state of the structure (a
    :class:`PeriodicSolution` of :func:`hbfric.timedomain.mdof.shooting.steady_state_structure`)."""
    d = solution.detail
    return guess_from_trajectory(solution.model, solution.track, _PeriodicOrbit(d), d.t_section, options)


def _exact_steady_state(structure, track):
    from ...timedomain.mdof.shooting import steady_state_structure

    return steady_state_structure(structure, track)


def _time_domain_guess(ss, opts):
    if not ss.success:
        raise SolverError("no_convergence", f"the exact time-domain steady state that gives the event balance its "
                          f"topologies and guess did not converge: {ss.message}", reached=ss)
    if ss.period_multiple != 1:
        raise ValidationError("guess", None, f"needed: the time-domain attractor has period multiple "
                              f"{ss.period_multiple} (the event balance of a structure solves period-1 orbits)")
    return guess_from_steady_state(ss, opts)


# ----------------------------------------------------------------------------------
# the solution
# ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class EventsDetail:
    """The event balance's own data of a solution (:attr:`PeriodicSolution.detail`).

    Attributes
    ----------
    structure, track, options, topologies : the inputs
    z : ndarray
        The unknowns (module docstring).
    stick_modes_dropped : int
        Stuck-system modes left out of the stick bases (0: the stick representation is exact).
    """

    structure: Structure
    track: Track
    options: StructureEventsOptions
    topologies: tuple
    z: np.ndarray
    stick_modes_dropped: int
    balance: object = field(default=None, repr=False, compare=False)

    @functools.cached_property
    def _pieces(self):
        return _Pieces(self.structure, self.balance.layout, self.z, self.balance.omega)

    @functools.cached_property
    def samples(self) -> dict:
        """:meth:`evaluate` on ``CHECK_SAMPLES`` instants of one period (the check, peaks, rms)."""
        T = TWO_PI / self.balance.omega
        return self.evaluate(np.linspace(0.0, T, CHECK_SAMPLES, endpoint=False))

    def hold_force(self, t, j):
        """The force (N) that would hold contact ``j`` at times ``t`` with the other
        contacts' forces as they are: ``w_j^T M^-1 (p - C x' - K x - sum_{i != j} w_i f_i)
        - s_j'' = (w_j^T M^-1 w_j) f_hold``."""
        st, fo = self.structure, self.balance.lin.fo
        t = np.atleast_1d(np.asarray(t, float))
        x, v = self.state(t)
        f = self._pieces.force(t)
        f[:, j] = 0.0
        p = Structure_signal(fo.omegas, fo.P, t, 0)
        rhs = np.linalg.solve(st.M, (p - v @ st.damping.T - x @ st.stiffness.T - f @ st.W.T).T).T
        w = np.asarray(st.contacts[j].w)
        s2 = Structure_signal(fo.omegas, fo.S[:, j], t, 2)
        return (rhs @ w - s2) / float(w @ np.linalg.solve(st.M, w))

    def state(self, t):
        """``x, x'`` (m, m/s) of every DOF at times ``t`` (s): arrays (len(t), n)."""
        t = np.atleast_1d(np.asarray(t, float))
        bal, pc = self.balance, self._pieces
        Q, _, _ = _mode_tensors(t, pc, bal.modes.lam, need_derivs=False)
        q = np.einsum("tre,re->tr", Q, bal.modes.B[:, pc.cj] * pc.amp[None, :])
        x = bal.lin.x(t, 0) - np.real(q @ bal.modes.X.T)
        v = bal.lin.x(t, 1) - np.real(q @ bal.modes.Xlam.T)
        return x, v

    def evaluate(self, t):
        """The orbit at times ``t`` (s): ``t, x, v, a`` (absolute accelerations), ``g,
        gdot, f`` (exact piecewise), ``phase`` (per contact), and the primary ``u, F,
        z_acc, dQ``."""
        t = np.atleast_1d(np.asarray(t, float))
        st, bal, pc = self.structure, self.balance, self._pieces
        x, v = self.state(t)
        f = pc.force(t)
        fo = bal.lin.fo
        p = Structure_signal(fo.omegas, fo.P, t, 0)
        acc = np.linalg.solve(st.M, (p - v @ st.damping.T - x @ st.stiffness.T - f @ st.W.T).T).T
        eta_dd = Structure_signal(fo.omegas, fo.E, t, 2)
        if st.inertial is not None:
            acc = acc + np.outer(eta_dd, np.asarray(st.inertial))
        sj = Structure_signal(fo.omegas, fo.S, t, 0)
        sj1 = Structure_signal(fo.omegas, fo.S, t, 1)
        g = x @ st.W - sj
        gd = v @ st.W - sj1
        phase = np.zeros((t.size, st.n_contacts), int)
        for j in range(st.n_contacts):
            phase[:, j] = _phase_of(self, t, j)
        dQ = _wheel_forces(st, fo, t, x, v, f)
        out = {"t": t, "x": x, "v": v, "a": acc, "g": g, "gdot": gd, "f": f, "phase": phase,
               "u": g[:, 0], "F": f[:, 0], "z_acc": acc[:, st.primary_dof],
               "dQ": dQ[:, 0] if dQ.shape[1] else np.full(t.size, np.nan)}
        return out


def _wheel_forces(st, fo, t, x, v, f):
    out = np.zeros((t.size, len(st.wheels)))
    for l, wl in enumerate(st.wheels):
        eta = Structure_signal(fo.omegas, fo.Y[:, l], t, 0)
        eta1 = Structure_signal(fo.omegas, fo.Y[:, l], t, 1)
        eta2 = Structure_signal(fo.omegas, fo.Y[:, l], t, 2)
        out[:, l] = wl.m * eta2 - (x @ np.asarray(wl.kx) + v @ np.asarray(wl.cx) - wl.k_track * eta
                                   - wl.c_track * eta1 + f @ np.asarray(wl.friction))
    return out


def _intervals(detail: EventsDetail, j):
    """``(t0, t1, phase)`` of contact ``j``'s pieces in topology order (s)."""
    w = detail.balance.omega
    T = TWO_PI / w
    z = detail.z
    slots = detail.balance.layout.contact_slots(j)
    out = []
    for q, s in enumerate(slots):
        nxt = z[slots[(q + 1) % len(slots)].index] / w + (T if q + 1 == len(slots) else 0.0)
        if s.kind is EventKind.STICK:
            out.append((z[s.index] / w, z[s.index + 1] / w, 0))
            out.append((z[s.index + 1] / w, nxt, s.s_after))
        else:
            out.append((z[s.index] / w, nxt, s.s_after))
    return out


def _phase_of(detail, t, j):
    T = TWO_PI / detail.balance.omega
    iv = _intervals(detail, j)
    t0 = iv[0][0]
    rel = np.mod(t - t0, T) + t0
    ph = np.zeros(t.size, int)
    for a, b, p in iv:
        ph[(rel >= a) & (rel < b)] = p
    return ph


def _check(detail: EventsDetail) -> tuple:
    out = []
    st = detail.structure
    w = detail.balance.omega
    T = TWO_PI / w
    for j in range(st.n_contacts):
        iv = _intervals(detail, j)
        lens = [b - a for a, b, _ in iv]
        if min(lens) < -1e-12 * T:
            out.append(f"contact {st.contacts[j].name!r}: events out of order (a piece of length "
                       f"{min(lens):.3g} s)")
    if out:
        return tuple(out)
    ev = detail.samples
    for j in range(st.n_contacts):
        name = st.contacts[j].name
        fs = st.contacts[j].static_friction
        rev = [detail.z[s.index] / w for s in detail.balance.layout.contact_slots(j) if s.kind is EventKind.REVERSAL]
        if rev:
            hold = np.abs(detail.hold_force(rev, j))
            if np.any(hold <= fs):
                out.append(f"contact {name!r}: sticks at a reversal (the force to hold it, "
                           f"{float(np.min(hold)):.6g} N, is within mu_s N = {fs:.6g} N)")
        ph = ev["phase"][:, j]
        gd = ev["gdot"][:, j]
        f = ev["f"][:, j]
        vs = detail.balance.vref[j]
        bad = (ph != 0) & (ph * gd < -1e-7 * vs)
        if np.any(bad):
            out.append(f"contact {name!r}: slip velocity against the assumed direction "
                       f"(min s g' = {float(np.min(ph[bad] * gd[bad])):.3g} m/s)")
        stick = ph == 0
        if np.any(stick) and float(np.max(np.abs(f[stick]))) > fs * (1 + 1e-7):
            out.append(f"contact {name!r}: stick force {float(np.max(np.abs(f[stick]))):.6g} N beyond "
                       f"mu_s N = {fs:.6g} N")
    return tuple(out)


def _response(detail: EventsDetail, H: int):
    st, bal = detail.structure, detail.balance
    w = bal.omega
    fo = bal.lin.fo
    pc = detail._pieces
    F = bal.force_harmonics(pc, H)                               # (H+1, m)
    n = np.arange(H + 1)
    Pn = np.zeros((H + 1, st.n_dofs), complex)
    Sn = np.zeros((H + 1, st.n_contacts), complex)
    En = np.zeros(H + 1, complex)
    Yn = np.zeros((H + 1, len(st.wheels)), complex)
    for k, p in enumerate(bal.orders):
        if p <= H:
            Pn[p] += fo.P[k]
            Sn[p] += fo.S[k]
            En[p] += fo.E[k]
            Yn[p] += fo.Y[k]
    Xn = np.array([bal.rec.solve(nn * w, Pn[nn] - st.W @ F[nn]) for nn in n])      # (H+1, n)
    gn = Xn @ st.W - Sn
    iw = 1j * n * w
    accn = (iw**2)[:, None] * Xn
    if st.inertial is not None:
        accn = accn + np.outer((iw**2) * En, np.asarray(st.inertial))
    dqn = np.zeros((H + 1, len(st.wheels)), complex)
    for l, wl in enumerate(st.wheels):
        dqn[:, l] = (wl.m * iw**2 * Yn[:, l] - (Xn @ np.asarray(wl.kx) + iw * (Xn @ np.asarray(wl.cx))
                     - (wl.k_track + iw * wl.c_track) * Yn[:, l] + F @ np.asarray(wl.friction)))
    T = TWO_PI / w
    # rms and peaks as the exact steady state's (hbfric.metrics: Gauss-Legendre on the
    # smooth pieces between the events, peaks refined on every piece, its ends included)
    breaks = np.unique(np.mod(detail.z[_event_indices(bal.layout)] / w, T))
    w_content = max([2.0 * math.pi * float(np.max(st.natural_frequencies_hz))] + [float(x) for x in fo.omegas])
    tq, wq = metrics.quadrature_grid(breaks, 0.0, T, w_content)
    qd = detail.evaluate(tq)
    dq_q = _wheel_forces(st, fo, tq, qd["x"], qd["v"], qd["f"])
    m = st.n_contacts

    def signals(t):
        e = detail.evaluate(t)
        return np.vstack([e["x"].T, e["a"].T, e["g"].T, _wheel_forces(st, fo, t, e["x"], e["v"], e["f"]).T])

    pk, _ = metrics.peaks_abs(signals, breaks, 0.0, T, w_content)
    nd = st.n_dofs
    pk_x, pk_a, pk_g, pk_q = pk[:nd], pk[nd:2 * nd], pk[2 * nd:2 * nd + m], pk[2 * nd + m:]

    def peak(key, i):
        return float({"x": pk_x, "a": pk_a, "g": pk_g}[key][i])

    def rms(values):
        return metrics.rms(values, wq, T)

    pm = 1
    dofs = tuple(DofResponse(name, Xn[:, i], accn[:, i], float(abs(Xn[pm, i])) if H >= pm else math.nan,
                             peak("x", i), rms(qd["a"][:, i]), peak("a", i)) for i, name in enumerate(st.dofs))
    contacts = []
    for j, c in enumerate(st.contacts):
        iv = _intervals(detail, j)
        events, sticks = [], []
        slots = bal.layout.contact_slots(j)
        for s in slots:
            if s.kind is EventKind.REVERSAL:
                events.append(Event(detail.z[s.index], EventKind.REVERSAL))
            else:
                events += [Event(detail.z[s.index], EventKind.STICK), Event(detail.z[s.index + 1], EventKind.BREAKAWAY)]
                a = float(detail.z[s.index]) % TWO_PI
                sticks.append((a, a + float(detail.z[s.index + 1] - detail.z[s.index])))
        frac = sum(b - a for a, b, p in iv if p == 0) / T
        contacts.append(ContactResponse(c.name, detail.topologies[j], tuple(events), np.array(sticks).reshape(-1, 2),
                                        float(frac), gn[:, j], F[:, j], peak("g", j)))
    wheels = []
    for l, wl in enumerate(st.wheels):
        wheels.append(WheelResponse(wl.name, dqn[:, l], rms(dq_q[:, l]), float(pk_q[l]),
                                    float(pk_q[l]) / wl.static_load_N))
    return StructureResponse(dofs, tuple(contacts), tuple(wheels))


def _event_indices(layout) -> np.ndarray:
    """Indices of the unknowns that are event phases (rad), every contact."""
    idx = []
    for slot in layout.slots:
        idx += [slot.index, slot.index + 1] if slot.kind is EventKind.STICK else [slot.index]
    return np.asarray(idx, dtype=int)


def _segments(detail: EventsDetail):
    """The orbit's phases as ``(mode, t0, t1, x0, v0)`` over one period (for the monodromy)."""
    from collections import namedtuple

    Seg = namedtuple("Seg", "mode t0 t1 x0 v0")
    st = detail.structure
    T = TWO_PI / detail.balance.omega
    cuts = []
    for j in range(st.n_contacts):
        cuts += [a for a, _, _ in _intervals(detail, j)]
    t0 = min(cuts)
    cuts = np.unique(np.round(np.mod(np.array(cuts) - t0, T) + t0, 15))
    cuts = np.concatenate([cuts, [t0 + T]])
    mids = 0.5 * (cuts[:-1] + cuts[1:])
    phases = np.array([_phase_of(detail, mids, j) for j in range(st.n_contacts)]).T
    x, v = detail.state(cuts[:-1])
    return [Seg(tuple(Phase(int(p)) for p in phases[i]), float(cuts[i]), float(cuts[i + 1]), x[i], v[i])
            for i in range(len(mids))], float(t0)


def _floquet(detail: EventsDetail):
    try:
        from ...timedomain.mdof.monodromy import monodromy
    except ImportError:  # the exact monodromy of the N-DOF motion is not installed
        return None
    segs, t0 = _segments(detail)
    T = TWO_PI / detail.balance.omega
    # a window that opens inside the first phase, so that every event of the period,
    # the closing one included, lies strictly inside it and gets its saltation
    first = segs[0]
    segs = segs + [first._replace(t0=first.t0 + T, t1=first.t1 + T)]
    ts = 0.5 * (first.t0 + first.t1)
    J = monodromy(detail.structure, detail.balance.lin.fo, segs, ts, ts + T)
    if not np.all(np.isfinite(J)):
        return None
    ev = np.linalg.eigvals(J).astype(complex)
    ev = ev[np.argsort(-np.abs(ev), kind="stable")]
    mx = float(np.max(np.abs(ev)))
    return stability.Floquet(multipliers=ev, monodromy=J, period=T, max_abs=mx,
                             stable=bool(mx < 1.0 - stability.STABILITY_MARGIN), neutral=False)


def solve_structure_hb(structure: Structure, track: Track, options: StructureEventsOptions | None = None, *,
                       topologies=None, guess=None) -> PeriodicSolution:
    """Periodic steady state of ``structure`` under ``track`` by the event balance.

    Parameters
    ----------
    structure : Structure
    track : Track
        A primary harmonic plus integer multiples of it.
    options : StructureEventsOptions
    topologies : sequence of Topology, optional
        One per contact. Default (with ``guess``): from the exact time-domain steady state
        (:func:`hbfric.timedomain.mdof.shooting.steady_state_structure`).
    guess : array_like, optional
        The unknowns for ``topologies`` (module docstring).

    Returns
    -------
    PeriodicSolution
        ``method`` EVENTS, ``response`` filled; ``status`` CONVERGED, NOT_CONVERGED or
        INCONSISTENT (``violations`` lists what failed); ``detail`` an :class:`EventsDetail`.
    """
    opts = options or StructureEventsOptions()
    if not isinstance(structure, Structure):
        raise ValidationError("structure", structure, "must be a hbfric.structure.Structure")
    if structure.state_dependent_normal_force:
        raise ValidationError("structure", structure.name, "has a state-dependent (load-proportional) normal "
                              "force: the event balance has constant slip forces; use the exact time domain")
    if not isinstance(track, Track) or track.is_flat:
        raise ValidationError("track", track, "must be a non-flat hbfric.Track")
    if (topologies is None) != (guess is None):
        raise ValidationError("guess", None, "topologies and guess go together")
    if topologies is None:
        ss = _exact_steady_state(structure, track)
        if ss.success and ss.response is not None and all(c.topology.locked for c in ss.response.contacts):
            # no contact slips: no event to balance; the locked state is the periodic
            # response of the stuck structure, linear and in closed form
            return replace(ss, method=Method.EVENTS, message="locked: every contact is held over the whole "
                           "period (the periodic response of the stuck structure, in closed form)")
        if ss.success and ss.response is not None and any(c.topology.locked for c in ss.response.contacts):
            held = [c.name for c in ss.response.contacts if c.topology.locked]
            raise SolverError("unsupported", f"contact(s) {', '.join(held)} held over the whole period while "
                              f"others slip: the event balance of a structure needs events on every contact "
                              f"(use the DLFT, or the exact steady state)", reached=ss)
        topologies, guess = _time_domain_guess(ss, opts)
    topologies = tuple(topologies)
    if len(topologies) != structure.n_contacts:
        raise ValidationError("topologies", len(topologies), f"must hold one Topology per contact "
                              f"({structure.n_contacts})")
    t0 = time.perf_counter()
    bal = _Balance(structure, track, topologies, opts)
    z0 = np.asarray(guess, float).ravel()
    if z0.size != bal.layout.size:
        raise ValidationError("guess", z0.size, f"must have {bal.layout.size} entries for these topologies")
    z, res, it, nev, ok, why = _newton(bal, z0, opts.tol, opts.max_iter)
    elapsed = time.perf_counter() - t0
    detail = EventsDetail(structure, track, opts, topologies, z, bal.layout.dropped, bal)
    return _finish(detail, res, it, nev, ok, why, elapsed)


def _finish(detail, res, it, nev, ok, why, elapsed):
    st, opts, track = detail.structure, detail.options, detail.track
    H = opts.harmonics
    violations = ()
    if ok:
        violations = _check(detail) if opts.check_consistency else ("consistency not checked",)
    ordered = not any("out of order" in v for v in violations)
    nan_h = np.full(H + 1, np.nan + 0j)
    resp, floq = None, None
    fields = dict(u_harmonics=nan_h, F_harmonics=nan_h, acc_harmonics=nan_h, dq_harmonics=nan_h,
                  u1_amplitude=math.nan, peak_u=math.nan, rms_acc=math.nan, peak_acc=math.nan, rms_dq=math.nan,
                  peak_dq=math.nan, dq_over_q0=math.nan, stick_fraction=math.nan)
    if ok and ordered:
        resp = _response(detail, H)
        c0, d0 = resp.contacts[0], resp.dofs[st.primary_dof]
        w0 = resp.wheels[0] if resp.wheels else None
        fields = dict(u_harmonics=c0.g_harmonics, F_harmonics=c0.f_harmonics, acc_harmonics=d0.acc_harmonics,
                      dq_harmonics=w0.dq_harmonics if w0 else nan_h, u1_amplitude=float(abs(c0.g_harmonics[1])),
                      peak_u=c0.peak_g, rms_acc=d0.rms_acc, peak_acc=d0.peak_acc,
                      rms_dq=w0.rms_dq if w0 else math.nan, peak_dq=w0.peak_dq if w0 else math.nan,
                      dq_over_q0=w0.dq_over_q0 if w0 else math.nan, stick_fraction=c0.stick_fraction)
        floq = _floquet(detail) if opts.stability else None
    if not ok:
        status, message = Status.NOT_CONVERGED, f"not converged: {why}"
    elif violations:
        status, message = Status.INCONSISTENT, f"{why}; violates: {'; '.join(violations)}"
    else:
        status, message = Status.CONVERGED, why
    c0 = resp.contacts[0] if resp else None
    return PeriodicSolution(
        model=st, track=track, method=Method.EVENTS, status=status, message=message, period_multiple=1,
        topology=detail.topologies[0], events=c0.events if c0 else (),
        stick_intervals=c0.stick_intervals if c0 else np.zeros((0, 2)), residual=float(res),
        residual_norm=RESIDUAL_NORM, iterations=int(it), evaluations=int(nev),
        consistent=bool(ok and not violations), violations=tuple(violations), floquet=floq,
        solve_time_s=float(elapsed), detail=detail, response=resp, **fields)

"""The phases of a multi-DOF structure with friction contacts, each in closed form.

A *mode* is a tuple of :class:`hbfric.solution.Phase`, one per contact of the
:class:`~hbfric.structure.system.Structure`. In a mode the motion is linear and
time-invariant (SI units; ``x`` in R^n, ``W = [w_1 ... w_m]``)::

    M x'' + C x' + K x = p(t) - W_L f_L - W_S f_S
    slip contacts L:   f_j = sigma_j mu_k_j N_j           (sigma_j = +-1, the mode's sign)
    stuck contacts S:  w_j^T x = s_j(t) + g_j*             (g_j = w_j^T x - s_j(t) held at g_j*)

with ``p(t) = Re sum_k P_k e^{i w_k t}`` and ``s(t) = Re sum_k S_k e^{i w_k t}`` from
:class:`~hbfric.structure.system.Forcing` and ``M, C, K`` the assembled matrices.

**Elimination of the stuck coordinates.** ``T`` (n x r, ``r = n - |S|``) an
orthonormal basis of the null space of ``W_S^T`` and ``R = W_S (W_S^T W_S)^-1`` a right
inverse (``W_S^T R = I``), so every motion that keeps the stuck contacts stuck is
``x = T y + R (s_S(t) + g*)``. Projecting with ``T^T`` (which annihilates ``W_S f_S``)::

    M_r y'' + C_r y' + K_r y = F(t),     M_r = T^T M T,  C_r = T^T C T,  K_r = T^T K T
    F(t) = F_0 + Re sum_k F_k e^{i w_k t}
    F_0  = -T^T (W_L f_L + K R g*)
    F_k  = T^T (P_k - (K - w_k^2 M + i w_k C) R S_k,S)

**Closed form.** The first-order system ``z = (y, y'/w_s)`` (``w_s`` a frequency scale
that balances the state) is ``z' = A z + b(t)``, ``A = V diag(lambda) V^-1`` (complex
modes: non-proportional damping is exact). Each modal coordinate
``q = (V^-1 z)_i`` obeys ``q' = lambda q + sum_mu beta_mu e^{mu tau}`` (``tau = t - t0``,
``mu`` in ``{i w_k} U {0}``), solved exactly::

    q(tau) = e^{lambda tau} q(0) + sum_mu beta_mu tau e^{lambda tau} phi1((mu - lambda) tau),
    phi1(z) = (e^z - 1) / z   (evaluated stably near 0, value 1 at 0),

so an exact resonance ``mu = lambda`` (undamped) gives the secular term
``beta tau e^{lambda tau}`` with no division by zero. Away from resonance
(``|mu - lambda| >= NEAR_RESONANCE |lambda|``, 5 %) the term is split into
``beta/(mu - lambda) (e^{mu tau} - e^{lambda tau})``. Every quantity of the flow is
then a :class:`Series`, a sum of exponentials plus those secular terms, and its
derivatives and bounds are exact.

**Constraint forces.** With ``W_S^T R = I`` the equation of motion gives

    f_S = R^T (p - W_L f_L - M x'' - C x' - K x),

a :class:`Series` too. A defective (nearly non-diagonalizable) reduced system, e.g. a
critically damped mode, is refused (:class:`~hbfric.errors.SolverError`
``"defective"``); so are linearly dependent stuck contacts (``"dependent_contacts"``),
whose constraint forces are not unique.

**Events** (for :func:`hbfric.timedomain.roots.first_zero`, ``q > 0`` inside the phase):

- slip contact ``j`` (sign ``sigma_j``): ``q = sigma_j g_j'`` (a zero: the contact stops,
  a stick candidate);
- stuck contact ``j``: ``q = L_j - f_j`` and ``q = L_j + f_j`` with
  ``L_j = mu_s_j N_j (1 + 8 eps)`` (a zero: ``|f_j|`` reaches the static limit,
  breakaway; two smooth functions, so the bounds of ``f``'s derivatives are theirs).
  The ``8 eps`` is the rounding of the force's own sum, as in the 1-DOF solver (an
  excitation exactly at the limit holds).

Their bounds of ``|q''|`` and ``|q'''|`` on ``[0, tau_max]`` come from the series: for
``c e^{s tau}``, ``|d^k/dtau^k| <= |c| |s|^k max(1, e^{Re s tau_max})``; for a secular
term ``B h(tau)``, ``h = (e^{mu tau} - e^{lambda tau})/(mu - lambda)``,
``|h^(k)| <= |B| (|mu|^k tau_max + k max(|mu|, |lambda|)^(k-1)) E`` with
``E = max(1, e^{Re mu tau_max}, e^{Re lambda tau_max})`` (``h`` is the integral of
``e^{lambda (tau - u) + mu u}`` over ``u`` in ``[0, tau]``), or the split bound
``|B| (|mu|^k + |lambda|^k) E / |mu - lambda|``, whichever is smaller.

**Real parts.** Only the ``e^{+i w_k t}`` components are carried: the system is real,
so the response to ``Re(F e^{i w t})`` is the real part of the response to
``F e^{i w t}``. The two exponents of a conjugate pair of eigenvalues are folded into
one, ``Re(a e^{lambda tau} + b e^{conj(lambda) tau}) = Re((a + conj(b)) e^{lambda tau})``.

**Cost.** Build a :class:`PhaseSystem` once per (structure, forcing, mode)
(:func:`phase_system` caches them, :func:`forcing_of` the forcings). The coefficients
of a flow are affine in ``(x0, v0, Re e^{i w t0}, Im e^{i w t0})``; the system tabulates
that map once, so :meth:`PhaseSystem.start` is a few matrix-vector products. The event
search of one event function uses cells of ``1/cells_per_period`` of the period
``2 pi / w_q``, ``w_q = sqrt(max|q''| / max|q|)`` from its bounds (clipped to
``[1e-3, 1] w_max``): the certificate holds for any cell width, this only sets the
work.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass

import numpy as np

from ...errors import SolverError, ValidationError
from ...solution import Phase
from ...structure.system import Forcing, Structure
from ..roots import EventFunction, first_zero

__all__ = [
    "ContactEvent",
    "NEAR_RESONANCE",
    "PhaseFlow",
    "PhaseSystem",
    "Series",
    "MAX_MODAL_CONDITION",
    "forcing_of",
    "phase_system",
    "stick_limit",
]

_EPS = float(np.finfo(float).eps)

#: forcing exponents closer than this fraction of ``|lambda|`` to a modal eigenvalue
#: ``lambda`` are kept in the secular (resonance-exact) form; farther ones are split,
#: whose rounding ``eps |beta| / |mu - lambda|`` is then at most ``20 eps`` of the
#: term's scale ``|beta| / |lambda|``
NEAR_RESONANCE = 0.05
#: largest condition number of the (balanced) eigenvector matrix of a mode; beyond it
#: the reduced system is treated as defective
MAX_MODAL_CONDITION = 1e8


def stick_limit(structure: Structure) -> np.ndarray:
    """The static limits as the stick decisions apply them, ``mu_s_j N_j (1 + 8 eps)`` (N):
    a force exceeding ``mu_s N`` by less than the rounding of its own sum does not break a
    stick (as in :mod:`hbfric.timedomain.closed_form`)."""
    return structure.static_friction * (1.0 + 8.0 * _EPS)


def _phi1(z):
    """``(e^z - 1)/z`` for complex arrays, accurate near 0 (value 1 at 0): ``e^z - 1``
    from ``expm1`` of the real part, ``e^{a+ib} - 1 = expm1(a) cos b - 2 sin^2(b/2) +
    i e^a sin b`` (error ``~ eps |z|``, no cancellation against the 1)."""
    z = np.asarray(z, dtype=complex)
    a, b = z.real, z.imag
    sb = np.sin(0.5 * b)
    em1 = (np.expm1(a) * np.cos(b) - 2.0 * sb * sb) + 1j * (np.exp(a) * np.sin(b))
    small = np.abs(z) < 1e-8
    if not small.any():
        return em1 / z
    zz = np.where(small, 1.0, z)
    return np.where(small, 1.0 + 0.5 * z, em1 / zz)


def _phi1_scalar(z: complex) -> complex:
    """:func:`_phi1` for one complex number."""
    if abs(z) < 1e-8:
        return 1.0 + 0.5 * z
    a, b = z.real, z.imag
    sb = math.sin(0.5 * b)
    return complex(math.expm1(a) * math.cos(b) - 2.0 * sb * sb, math.exp(a) * math.sin(b)) / z


# ----------------------------------------------------------------------------------
# series of exponentials with secular terms
# ----------------------------------------------------------------------------------
class Series:
    """A real vector function of the local time ``tau >= 0`` (``d`` components)::

        y^(n)(tau) = Re[ sum_l s_l^n e^{s_l tau} A_l
                         + sum_m (mu_m^n h_m(tau) + e^{lam_m tau} G_n(mu_m, lam_m)) B_m ]
        h_m(tau)   = tau e^{lam_m tau} phi1(dl_m tau),   dl_m = mu_m - lam_m,
        G_n(mu, lam) = sum_{j<n} mu^j lam^(n-1-j)

    (``h' = mu h + e^{lam tau}``, so ``G_n`` collects the derivatives of ``h``).

    Attributes
    ----------
    s : ndarray complex (L,);  A : ndarray complex (L, d)
    lam, dl : ndarray complex (J,);  B : ndarray complex (J, d)
    """

    __slots__ = ("s", "A", "lam", "dl", "B", "_sc", "_bexp", "_decay")

    def __init__(self, s, A, lam, dl, B, decay: bool | None = None):
        self.s, self.A, self.lam, self.dl, self.B = s, A, lam, dl, B
        self._sc = None
        self._bexp = {}
        #: no growing exponential (``Re s <= 0``): the bounds do not depend on tau_max
        self._decay = bool(np.all(s.real <= 0.0)) if decay is None else decay

    @property
    def dim(self) -> int:
        return self.A.shape[1]

    def map(self, L: np.ndarray) -> "Series":
        """``L y`` for a matrix ``L`` (d_out x d)."""
        return Series(self.s, self.A @ L.T, self.lam, self.dl, self.B @ L.T)

    def component(self, j: int) -> "Series":
        """Component ``j`` as a 1-component series (kept, with its cached bounds)."""
        key = ("component", j)
        hit = self._bexp.get(key)
        if hit is None:
            hit = self._bexp[key] = Series(self.s, self.A[:, j : j + 1], self.lam, self.dl, self.B[:, j : j + 1],
                                           self._decay)
        return hit

    def _coef(self, n: int):
        """``(A s^n, B mu^n, B G_n)`` (cached per derivative order)."""
        key = ("coef", n)
        hit = self._bexp.get(key)
        if hit is None:
            An = self.A * (self.s**n)[:, None] if n else self.A
            if self.B.shape[0]:
                mu = self.lam + self.dl
                Bn = self.B * (mu**n)[:, None]
                Gn = self.B * sum(mu**j * self.lam ** (n - 1 - j) for j in range(n))[:, None] if n else None
            else:
                Bn = Gn = None
            hit = self._bexp[key] = (An, Bn, Gn)
        return hit

    def __call__(self, tau, n: int = 0) -> np.ndarray:
        """``y^(n)`` at the local times ``tau`` (array of shape (N,) or scalar): shape
        ``tau.shape + (d,)``."""
        return self.derivatives(tau, (n,))[0]

    def derivatives(self, tau, orders) -> list:
        """``[y^(n) for n in orders]`` at the local times ``tau`` (the exponentials
        evaluated once)."""
        tau = np.asarray(tau, dtype=float)
        ex = np.exp(np.multiply.outer(tau, self.s))
        if self.B.shape[0]:
            el = np.exp(np.multiply.outer(tau, self.lam))
            h = tau[..., None] * el * _phi1(np.multiply.outer(tau, self.dl))
        out = []
        for n in orders:
            An, Bn, Gn = self._coef(n)
            val = ex @ An
            if Bn is not None:
                val = val + h @ Bn
                if Gn is not None:
                    val = val + el @ Gn
            out.append(val.real)
        return out

    def scalar(self, tau: float, n: int = 0, j: int = 0) -> float:
        """Component ``j`` of ``y^(n)(tau)`` for one float (fast path for root polishing)."""
        if self._sc is None:
            self._sc = (list(zip(self.s.tolist(), self.A.tolist())),
                        list(zip(self.lam.tolist(), self.dl.tolist(), self.B.tolist())))
        exps, secs = self._sc
        val = 0j
        for s, a in exps:
            val += a[j] * s**n * cmath.exp(s * tau)
        for lam, dl, b in secs:
            mu = lam + dl
            el = cmath.exp(lam * tau)
            val += b[j] * (mu**n * tau * el * _phi1_scalar(dl * tau))
            if n:
                val += b[j] * el * sum(mu**i * lam ** (n - 1 - i) for i in range(n))
        return val.real

    def bound1(self, n: int, tau_max: float) -> float:
        """:meth:`bound` of component 0 as a float (the event functions' fast path)."""
        key = ("bound1", n)
        parts = self._bexp.get(key)
        if parts is None:
            if not self._decay:
                parts = None
            else:
                b0 = float(self.bound(n, 0.0)[0]) if not self.B.shape[0] else \
                    float(((np.abs(self.s) ** n) @ np.abs(self.A))[0])
                sec = []
                if self.B.shape[0]:
                    mu = self.lam + self.dl
                    for m in range(self.B.shape[0]):
                        amu, alam, adl = abs(mu[m]), abs(self.lam[m]), abs(self.dl[m])
                        re = max(mu[m].real, self.lam[m].real, 0.0)
                        split = (amu**n + alam**n) / adl if adl > 0 else math.inf
                        sec.append((amu**n, n * max(amu, alam) ** max(n - 1, 0), split, abs(self.B[m, 0]), re))
                parts = (b0, sec)
            self._bexp[key] = parts
        if parts is None:
            return float(self.bound(n, tau_max)[0])
        b, sec = parts
        for c1, c0, split, absb, re in sec:
            E = 1.0 if re == 0.0 else (math.exp(re * tau_max) if math.isfinite(tau_max) else math.inf)
            b += min(c1 * tau_max + c0, split) * E * absb
        return b

    def bound(self, n: int, tau_max: float) -> np.ndarray:
        """Upper bound of ``|y^(n)(tau)|`` over ``0 <= tau <= tau_max``, per component."""
        # max(1, e^{Re s tau_max}), with tau_max = inf allowed (a bound over all times);
        # without growing exponentials (the usual case) it does not depend on tau_max
        if self._decay:
            b = self._bexp.get(n)
            if b is None:
                b = self._bexp[n] = (np.abs(self.s) ** n) @ np.abs(self.A)
        else:
            grow = np.exp(np.maximum(self.s.real, 0.0) * tau_max) if math.isfinite(tau_max) else \
                np.where(self.s.real > 0.0, np.inf, 1.0)
            b = (np.abs(self.s) ** n * grow) @ np.abs(self.A)
        if self.B.shape[0]:
            key = ("secular", n)
            parts = self._bexp.get(key)
            if parts is None:
                mu = self.lam + self.dl
                amu, alam = np.abs(mu), np.abs(self.lam)
                re = np.maximum(np.maximum(mu.real, self.lam.real), 0.0)
                adl = np.abs(self.dl)
                with np.errstate(divide="ignore", invalid="ignore"):
                    split = np.where(adl > 0, (amu**n + alam**n) / np.where(adl > 0, adl, 1.0), np.inf)
                parts = self._bexp[key] = (re, amu**n, n * np.maximum(amu, alam) ** max(n - 1, 0), split,
                                           np.abs(self.B), bool(np.all(re == 0.0)))
            re, c1, c0, split, absB, flat = parts
            if flat:
                E = 1.0
            else:
                E = np.exp(re * tau_max) if math.isfinite(tau_max) else np.where(re > 0.0, np.inf, 1.0)
            b = b + (np.minimum(c1 * tau_max + c0, split) * E) @ absB
        return b


# ----------------------------------------------------------------------------------
# event functions
# ----------------------------------------------------------------------------------
class _SlipStop(EventFunction):
    """``q = sigma g_j'`` of a slipping contact (``g`` the contact's 1-component series)."""

    def __init__(self, g: Series, sigma: int):
        self.g, self.sg = g, float(sigma)

    def q_dq(self, tau):
        d1, d2 = self.g.derivatives(tau, (1, 2))
        return self.sg * d1[..., 0], self.sg * d2[..., 0]

    def q_scalar(self, tau):
        return self.sg * self.g.scalar(float(tau), 1)

    def taylor0(self):
        return self.sg * self.g.scalar(0.0, 2), self.sg * self.g.scalar(0.0, 3), None

    def bound2(self, tau_max):
        return self.g.bound1(3, tau_max)

    def frequency_scale(self, tau_max):
        b1 = self.g.bound1(1, tau_max)
        return math.sqrt(self.g.bound1(3, tau_max) / b1) if b1 > 0 else 0.0

    def bound3(self, tau_max):
        return self.g.bound1(4, tau_max)


class _Breakaway(EventFunction):
    """``q = L - sigma f_j`` of a stuck contact for one sign ``sigma = +-1`` (``f`` its
    1-component force series): a zero is ``sigma f_j`` reaching the static limit."""

    def __init__(self, f: Series, limit: float, sigma: int):
        self.f, self.L, self.sg = f, limit, float(sigma)

    def q_dq(self, tau):
        d0, d1 = self.f.derivatives(tau, (0, 1))
        return self.L - self.sg * d0[..., 0], -self.sg * d1[..., 0]

    def q_scalar(self, tau):
        return self.L - self.sg * self.f.scalar(float(tau), 0)

    def taylor0(self):
        return -self.sg * self.f.scalar(0.0, 1), -self.sg * self.f.scalar(0.0, 2), None

    def bound2(self, tau_max):
        return self.f.bound1(2, tau_max)

    def frequency_scale(self, tau_max):
        b0 = self.f.bound1(0, tau_max)
        return math.sqrt(self.f.bound1(2, tau_max) / b0) if b0 > 0 else 0.0

    def bound3(self, tau_max):
        return self.f.bound1(3, tau_max)


@dataclass(frozen=True)
class ContactEvent:
    """The first event of a phase.

    Attributes
    ----------
    t : float
        Absolute time of the event (s).
    contact : int
        Index of the contact whose event function vanishes first.
    stuck : bool
        ``True`` for a breakaway candidate (the contact was stuck and ``|f_j|`` reached
        its static limit), ``False`` for a stop (a slipping contact's ``g_j'`` reached 0).
    """

    t: float
    contact: int
    stuck: bool


# ----------------------------------------------------------------------------------
# the LTI system of one mode
# ----------------------------------------------------------------------------------
def _normal_input(structure: Structure, forcing: Forcing) -> np.ndarray:
    """``nu_j E_k e^{-i w_k dN_j}`` (K, m): the track part of the normal forces."""
    nu = structure.normal_track_gains
    dN = np.array([c.normal_delay_s for c in structure.contacts])
    om = np.asarray(forcing.omegas, dtype=float)
    return np.asarray(forcing.E)[:, None] * nu[None, :] * np.exp(-1j * np.outer(om, dN))


def _mode_of(structure: Structure, mode) -> tuple:
    try:
        mode = tuple(Phase(int(p)) for p in mode)
    except (TypeError, ValueError):
        raise ValidationError("mode", mode, "must be a sequence of Phase (-1, 0, +1), one per contact") from None
    if len(mode) != structure.n_contacts:
        raise ValidationError("mode", mode, f"must have {structure.n_contacts} entries (one per contact)")
    return mode


class _Affine:
    """``u -> (D u + c)`` reshaped to ``c``'s shape (complex coefficients of a flow)."""

    __slots__ = ("D", "c")

    def __init__(self, D: np.ndarray, c: np.ndarray):
        self.D, self.c = D, c

    def eval(self, u: np.ndarray) -> np.ndarray:
        return (self.D @ u).reshape(self.c.shape) + self.c


class PhaseSystem:
    """The linear time-invariant system of one mode (module docstring).

    Parameters
    ----------
    structure : Structure
    forcing : Forcing
        ``structure.forcing(track)``.
    mode : sequence of Phase
        One per contact: ``STICK``, or the slip direction ``SLIP_POSITIVE`` /
        ``SLIP_NEGATIVE`` (``sigma_j = sign(g_j')``).

    Attributes
    ----------
    stuck, slipping : tuple of int
        Contact indices of each kind.
    T : ndarray (n, r);  R : ndarray (n, |S|)
        Null-space basis (orthonormal) and right inverse of ``W_S^T``.
    f_slip : ndarray (m,)
        ``sigma_j mu_k_j N_j`` for slipping contacts, 0 for stuck ones (N).
    eigenvalues : ndarray complex (2r,)
        ``lambda`` of the reduced first-order system (1/s).
    w_max : float
        Largest of ``|lambda|`` and the forcing frequencies (rad/s): sets the grid of the
        event search.

    Raises
    ------
    SolverError
        ``"dependent_contacts"`` (the stuck contacts' directions are linearly dependent)
        or ``"defective"`` (the reduced system has no well-conditioned eigenbasis).
    """

    def __init__(self, structure: Structure, forcing: Forcing, mode):
        self.structure, self.forcing = structure, forcing
        self.mode = mode = _mode_of(structure, mode)
        M = np.asarray(structure.M)
        C = np.asarray(structure.damping)
        K = np.asarray(structure.stiffness)
        W = np.asarray(structure.W)
        n, m = structure.n_dofs, structure.n_contacts
        self.n = n
        self.stuck = tuple(j for j, p in enumerate(mode) if p == Phase.STICK)
        self.slipping = tuple(j for j, p in enumerate(mode) if p != Phase.STICK)
        S = list(self.stuck)
        self.f_slip = np.array([float(int(p)) * c.kinetic_friction for p, c in zip(mode, structure.contacts)])
        om = np.asarray(forcing.omegas, dtype=float)
        #: the normal forces vary (load-proportional law): N(t) = N + n^T x + nu eta(t - dN)
        self.varying_normal = structure.state_dependent_normal_force
        self._NE = _normal_input(structure, forcing) if om.size else np.zeros((0, m), complex)
        if self.varying_normal:
            # slip force sigma mu_k (N + n^T x + nu eta): its x part joins the stiffness
            # (non-symmetric), its track part the load
            Ng = np.asarray(structure.normal_gains)
            sm = np.array([float(int(p)) * c.mu_k for p, c in zip(mode, structure.contacts)])
            K = K + (W * sm) @ Ng.T
        P_mode = np.asarray(forcing.P) if om.size else np.zeros((0, n), complex)
        if self.varying_normal and om.size:
            P_mode = P_mode - self._NE @ (W * sm).T
        self._P = P_mode
        WS = W[:, S]
        if S:
            sv = np.linalg.svd(WS, compute_uv=False)
            if len(S) > n or sv[-1] <= 1e-10 * sv[0]:
                raise SolverError(
                    "dependent_contacts",
                    f"the stuck contacts {[structure.contacts[j].name for j in S]} have linearly dependent "
                    f"directions w (singular values {sv.tolist()}): their constraint forces are not unique",
                    reached={"mode": mode},
                )
            Q, _ = np.linalg.qr(WS, mode="complete")
            T = Q[:, len(S):]
            R = WS @ np.linalg.inv(WS.T @ WS)
        else:
            T = np.eye(n)
            R = np.zeros((n, 0))
        self.T, self.R = T, R
        self.WS = WS
        r = T.shape[1]
        self.r = r
        self.omegas = om
        nk = om.size
        SS = np.asarray(forcing.S)[:, S] if nk else np.zeros((0, len(S)), complex)
        P = P_mode
        self._M, self._C, self._K, self._W = M, C, K, W
        # the exponents mu of the forcing: i w_k, then the constant
        mu = np.concatenate([1j * om, [0.0j]])
        self._mu = mu
        # x-space coefficients of the constraint motion R s_S(t) per component (no phase)
        self._RS = SS @ R.T  # (K, n)
        # constraint force coefficients: f_S = R^T (p - W_L f_L - M x'' - C x' - K x)
        self._RT = R.T
        self._RTP = P @ R  # (K, |S|)
        self._RT_WfL = R.T @ (W @ self.f_slip)
        self._SP = np.asarray(forcing.S) if nk else np.zeros((0, m), complex)
        self.w_max = float(max([1e-300] + list(om)))
        if r:
            Mr, Cr, Kr = T.T @ M @ T, T.T @ C @ T, T.T @ K @ T
            Mri = np.linalg.inv(Mr)
            evk = np.linalg.eigvals(Mri @ Kr)
            top = float(np.max(evk.real))
            if not top > 0.0:  # a slip stiffness that is not positive (load-proportional friction)
                top = float(np.max(np.abs(evk)))
            ws = math.sqrt(max(top, 1e-300))
            self.ws = ws
            A = np.block([[np.zeros((r, r)), ws * np.eye(r)], [-(Mri @ Kr) / ws, -(Mri @ Cr)]])
            lam, V = np.linalg.eig(A)
            cond = np.linalg.cond(V)
            if not np.isfinite(cond) or cond > MAX_MODAL_CONDITION:
                raise SolverError(
                    "defective",
                    f"mode {tuple(int(p) for p in mode)}: the reduced system (r = {r}) is nearly defective "
                    f"(eigenvector condition number {cond:.3g} > {MAX_MODAL_CONDITION:.0e}; e.g. a critically "
                    f"damped mode); eigenvalues {np.round(lam, 6).tolist()}",
                    reached={"mode": mode, "eigenvalues": lam},
                )
            Vi = np.linalg.inv(V)
            self.eigenvalues = lam
            self._V, self._Vi = V, Vi
            self._TV = T @ V[:r]  # x = T y + ..., y = V[:r] q
            self._TVv = ws * (T @ V[r:])  # v = T y' + ..., y' = ws V[r:] q
            # forcing in modal coordinates: b = [0; Mr^-1 F / ws]
            Gin = Vi[:, r:] @ Mri / ws  # (2r, r): modal load of a reduced force
            self._Gin = Gin
            Fk = (P - ((K[None] - (om**2)[:, None, None] * M[None] + 1j * om[:, None, None] * C[None])
                       @ R[None] @ SS[..., None])[..., 0]) @ T if nk else np.zeros((0, r), complex)
            self._beta_k = Fk @ Gin.T  # (K, 2r) without the phase e^{i w t0}
            self._beta0_fixed = Gin @ (-(T.T @ (W @ self.f_slip)))  # (2r,)
            self._beta0_g = Gin @ (-(T.T @ K @ R))  # (2r, |S|)
            d = mu[None, :] - lam[:, None]  # (2r, K+1)
            near = np.abs(d) < NEAR_RESONANCE * np.abs(lam)[:, None]
            self._near = near
            self._sec = np.argwhere(near)  # (i, k) pairs kept secular
            with np.errstate(divide="ignore"):
                self._dinv = np.where(near, 0.0, 1.0 / np.where(near, 1.0, d))
            # z0 from (x0, v0): y0 = T^T (x0 - R(s + g*)), y0' = T^T (v0 - R s')
            self._Pz_x = Vi[:, :r] @ T.T  # (2r, n)
            self._Pz_v = Vi[:, r:] @ T.T / ws
            self.w_max = float(max(self.w_max, np.max(np.abs(lam))))
        else:
            self.ws = 1.0
            self.eigenvalues = np.zeros(0, complex)
        self._eigen_exponents = self.eigenvalues
        self._Mi = np.linalg.inv(M)
        self._MiW = self._Mi @ WS
        self._G = np.linalg.inv(WS.T @ self._MiW) if S else np.zeros((0, 0))
        self._SS = SS
        self._W_fL = W @ self.f_slip
        # conjugate pairs of eigenvalues fold into one exponent: Re(a e^{lam t} +
        # b e^{conj(lam) t}) = Re((a + conj(b)) e^{lam t}) (fewer terms, tighter bounds)
        lam = self.eigenvalues
        keep, partner = [], []
        used = set()
        for i in range(lam.size):
            if i in used:
                continue
            if lam[i].imag > 0.0:
                cands = [j for j in range(lam.size) if j not in used and j != i and lam[j].imag < 0.0]
                j = min(cands, key=lambda j: abs(lam[j] - lam[i].conjugate())) if cands else -1
                if j >= 0 and abs(lam[j] - lam[i].conjugate()) <= 1e-12 * abs(lam[i]):
                    used.add(j)
                else:
                    j = -1
            elif lam[i].imag < 0.0:
                cands = [j for j in range(lam.size) if j not in used and j != i and lam[j].imag > 0.0
                         and abs(lam[j] - lam[i].conjugate()) <= 1e-12 * abs(lam[i])]
                if cands:
                    continue  # folded into its partner
                j = -1
            else:
                j = -1
            used.add(i)
            keep.append(i)
            partner.append(j)
        self._keep = np.array(keep, dtype=int)
        self._partner = np.array(partner, dtype=int)
        self._has_partner = self._partner >= 0
        self._ne = len(keep)
        row_of = {i: q for q, i in enumerate(keep)}
        self._sec_row = np.array([row_of[int(i)] for i in self._sec[:, 0]], dtype=int) if r and self._sec.size \
            else np.zeros(0, dtype=int)
        self._s = np.concatenate([lam[self._keep], mu])
        if r and self._sec.size:
            self._sec_lam = lam[self._sec[:, 0]]
            self._sec_dl = mu[self._sec[:, 1]] - self._sec_lam
        else:
            self._sec_lam = self._sec_dl = np.zeros(0, complex)
            self._sec = np.zeros((0, 2), dtype=int)
        self._maps = None
        self._decay = bool(np.all(self._s.real <= 0.0))
        #: the static limits of the stick decisions (:func:`stick_limit`), N
        self.limits = stick_limit(structure)

    # ------------------------------------------------------------ coefficients
    def _coefficients(self, x0: np.ndarray, v0: np.ndarray, ph: np.ndarray) -> tuple:
        """The series coefficients of the flow from ``(x0, v0)`` with the forcing phases
        ``ph = e^{i w_k t0}`` (module docstring): ``(A_x, B_x, g*, A_g, A_f, B_f)``.
        Affine in ``(x0, v0, Re ph, Im ph)``; :meth:`_affine_maps` tabulates it."""
        S = list(self.stuck)
        nk = self.omegas.size
        ne = 2 * self.r
        n = self.n
        s_t0 = (self._SP[:, S].T @ ph).real if nk else np.zeros(len(S))
        g_star = self.WS.T @ x0 - s_t0
        A = np.zeros((ne + nk + 1, n), complex)
        # constraint motion R (s_S(t) + g*)
        if S:
            A[ne:ne + nk] += self._RS * ph[:, None]
            A[ne + nk] += self.R @ g_star
        B = np.zeros((0, n), complex)
        if self.r:
            # modal initial state: z0 = V^-1 (y0, y0'/ws)
            sdot = (self._SP[:, S].T @ (1j * self.omegas * ph)).real if (S and nk) else np.zeros(len(S))
            xs = x0 - self.R @ (s_t0 + g_star)
            vs = v0 - self.R @ sdot
            q0 = self._Pz_x @ xs + self._Pz_v @ vs
            beta = np.empty((ne, nk + 1), complex)
            beta[:, :nk] = (self._beta_k * ph[:, None]).T
            beta[:, nk] = self._beta0_fixed + self._beta0_g @ g_star
            bd = beta * self._dinv
            cl = q0 - bd.sum(axis=1)
            A[:ne] = cl[:, None] * self._TV.T
            A[ne:] += bd.T @ self._TV.T
            if self._sec.size:
                ii, kk = self._sec[:, 0], self._sec[:, 1]
                B = beta[ii, kk][:, None] * self._TV.T[ii]
        if ne:
            Ae = A[self._keep]
            if np.any(self._has_partner):
                Ae[self._has_partner] += A[self._partner[self._has_partner]].conj()
            A = np.concatenate([Ae, A[ne:]])
        # contacts: g = W^T x - s(t)
        Ag = A @ self._W
        ne = self._ne
        if nk:
            Ag[ne:ne + nk] -= self._SP * ph[:, None]
        # constraint forces: -(R^T (M s^2 + C s + K)) A_l per exponent, + R^T (p - W_L f_L)
        s = self._s
        RT, M, C, K = self._RT, self._M, self._C, self._K
        if RT.size:
            Af = -np.einsum("ij,ljk,lk->li", RT, M[None] * (s**2)[:, None, None] + C[None] * s[:, None, None]
                            + K[None], A)
            if nk:
                Af[ne:ne + nk] += self._RTP * ph[:, None]
            Af[ne + nk] -= self._RT_WfL
        else:
            Af = np.zeros((s.size, 0), complex)
        Bf = np.zeros((B.shape[0], RT.shape[0]), complex)
        if B.shape[0] and RT.size:
            lam, mu = self._sec_lam, self._sec_lam + self._sec_dl
            for q in range(B.shape[0]):
                Bf[q] = -RT @ ((M * mu[q] ** 2 + C * mu[q] + K) @ B[q])
                # the secular term's e^{lam tau} part joins its exponent's row
                Af[int(self._sec_row[q])] -= RT @ ((M * (mu[q] + lam[q]) + C) @ B[q])
        return A, B, g_star.astype(complex), Ag, Af, Bf

    def _affine_maps(self) -> tuple:
        """:meth:`_coefficients` as affine maps of ``u = (x0, v0, Re ph, Im ph)``, built once
        from its values at ``u = 0`` and at the unit vectors (it is affine), so that a
        :meth:`start` is a few matrix-vector products."""
        if self._maps is None:
            n, nk = self.n, self.omegas.size
            nu = 2 * n + 2 * nk

            def call(u):
                ph = u[2 * n:2 * n + nk] + 1j * u[2 * n + nk:]
                return self._coefficients(u[:n], u[n:2 * n], ph)

            base = call(np.zeros(nu))
            cols = [[] for _ in base]
            for i in range(nu):
                e = np.zeros(nu)
                e[i] = 1.0
                for c, (val, b0) in zip(cols, zip(call(e), base)):
                    c.append((val - b0).ravel())
            self._maps = tuple(_Affine(np.array(c).T if c else np.zeros((b0.size, 0), complex), b0)
                               for c, b0 in zip(cols, base))
        return self._maps

    # ------------------------------------------------------------------ states
    def start(self, t0: float, x0, v0) -> "PhaseFlow":
        """The flow of this mode from ``(x0, v0)`` (m, m/s) at ``t0`` (s).

        The stuck values are ``g_j* = w_j^T x0 - s_j(t0)``; ``v0`` is taken as the
        velocity of the constrained motion (its component along the stuck directions is
        replaced by the track's ``R s_S'(t0)``, which is ``v0``'s own when the stuck
        contacts are at zero relative velocity).
        """
        return PhaseFlow(self, float(t0), np.asarray(x0, dtype=float), np.asarray(v0, dtype=float))

    def load(self, t: float) -> np.ndarray:
        """``p(t)`` (N) at one time, shape ``(n,)``."""
        if not self.omegas.size:
            return np.zeros(self.n)
        return (np.exp(1j * self.omegas * float(t)) @ self._P).real

    def normal_force_of(self, t: float, x, v=None, derivative: int = 0) -> np.ndarray:
        """``N_j(t) = N_j + n_j^T x + nu_j eta(t - dN_j)`` of every contact at a state (N);
        ``derivative=1``: ``N_j' = n_j^T v + nu_j eta'(t - dN_j)`` (N/s)."""
        st = self.structure
        Ng = np.asarray(st.normal_gains)
        if derivative == 0:
            out = st.normal_force + Ng.T @ np.asarray(x, dtype=float)
        else:
            out = Ng.T @ np.asarray(v, dtype=float)
        if self.omegas.size:
            e = np.exp(1j * self.omegas * float(t)) * (1j * self.omegas) ** derivative
            out = out + (e @ self._NE).real
        return out

    def limits_of(self, t: float, x) -> np.ndarray:
        """The static limits of the stick decisions at a state, ``mu_s_j N_j(t) (1 + 8
        eps)`` (N) (:attr:`limits` when the normal forces are constant)."""
        if not self.varying_normal:
            return self.limits
        return self.structure.mu_s * self.normal_force_of(t, x) * (1.0 + 8.0 * _EPS)

    def acceleration_of(self, t: float, x, v) -> np.ndarray:
        """``x''`` of this mode at a state ``(x, v)`` consistent with the stuck contacts
        (m/s^2): ``M a = p - C v - K x - W_L f_L - W_S f_S`` with ``W_S^T a = s_S''(t)``."""
        f = self.constraint_force_of(t, x, v)
        rhs = self.load(t) - self._C @ v - self._K @ x - self._W @ self.f_slip - self.WS @ f
        return self._Mi @ rhs

    def constraint_force_of(self, t: float, x, v) -> np.ndarray:
        """Constraint forces of the stuck contacts at ``(x, v)`` (N, shape (|S|,)),
        ``f_S = G (W_S^T M^-1 (p - C v - K x - W_L f_L) - s_S''(t))``,
        ``G = (W_S^T M^-1 W_S)^-1`` (the Lagrange-multiplier form; equal to the series
        :attr:`PhaseFlow.f_stuck` on the mode's motion)."""
        if not self.stuck:
            return np.zeros(0)
        rhs = self.load(t) - self._C @ np.asarray(v) - self._K @ np.asarray(x) - self._W_fL
        if self.omegas.size:
            e = np.exp(1j * self.omegas * float(t)) * (-(self.omegas**2))
            sdd = (e @ self._SS).real
        else:
            sdd = np.zeros(len(self.stuck))
        return self._G @ (self._MiW.T @ rhs - sdd)

    def constraint_force_jacobian(self) -> tuple:
        """``(d f_S / d x, d f_S / d v)`` of :meth:`constraint_force_of` (each |S| x n):
        ``-G W_S^T M^-1 K`` and ``-G W_S^T M^-1 C``."""
        if not self.stuck:
            return np.zeros((0, self.n)), np.zeros((0, self.n))
        return -self._G @ self._MiW.T @ self._K, -self._G @ self._MiW.T @ self._C


class PhaseFlow:
    """The closed-form motion of one mode from ``(t0, x0, v0)`` (see the module docstring).

    Times are absolute (s); ``t`` a float gives arrays of shape ``(n,)`` (or ``(m,)``),
    an array of shape ``(N,)`` gives ``(N, n)``.

    Attributes
    ----------
    system : PhaseSystem
    t0 : float;  x0, v0 : ndarray (n,)
    g_star : ndarray (|S|,)
        Held values ``w_j^T x0 - s_j(t0)`` of the stuck contacts (m).
    x : Series
        The displacement ``x(t0 + tau)``.
    """

    def __init__(self, system: PhaseSystem, t0: float, x0: np.ndarray, v0: np.ndarray):
        self.system, self.t0, self.x0, self.v0 = system, t0, x0, v0
        ps = system
        self._maps = maps = ps._affine_maps()
        ph = np.exp(1j * ps.omegas * t0)  # e^{i w_k t0}
        self._u = u = np.concatenate([x0, v0, ph.real, ph.imag])
        xA, xB, gs = (m.eval(u) for m in maps[:3])
        self.g_star = gs.real
        self.x = Series(ps._s, xA, ps._sec_lam, ps._sec_dl, xB, ps._decay)
        self._g = None
        self._f = None

    # -------------------------------------------------------------- series
    @property
    def g(self) -> Series:
        """Slip coordinates ``g = W^T x - s(t)`` of every contact (m)."""
        if self._g is None:
            ps = self.system
            self._g = Series(ps._s, self._maps[3].eval(self._u), ps._sec_lam, ps._sec_dl,
                             self.x.B @ ps._W, ps._decay)
        return self._g

    @property
    def normal(self) -> Series:
        """Normal forces ``N_j(t) = N_j + n_j^T x + nu_j eta(t - dN_j)`` of every contact (N)."""
        if getattr(self, "_N", None) is None:
            ps = self.system
            st = ps.structure
            Ng = np.asarray(st.normal_gains)
            A = self.x.A @ Ng
            ne, nk = ps._ne, ps.omegas.size
            if nk:
                ph = np.exp(1j * ps.omegas * self.t0)
                A[ne:ne + nk] += ps._NE * ph[:, None]
            A[ne + nk] += st.normal_force
            self._N = Series(ps._s, A, ps._sec_lam, ps._sec_dl, self.x.B @ Ng, ps._decay)
        return self._N

    def _limit_margin(self, q: int, j: int, sigma: int) -> Series:
        """``mu_s_j N_j(t) (1 + 8 eps) - sigma f_j(t)`` of stuck contact ``j`` (the ``q``-th
        stuck one) as a series: the breakaway function with a varying normal force."""
        fs, Ns = self.f_stuck, self.normal
        c = self.system.structure.contacts[j].mu_s * (1.0 + 8.0 * _EPS)
        return Series(fs.s, c * Ns.A[:, j:j + 1] - sigma * fs.A[:, q:q + 1], fs.lam, fs.dl,
                      c * Ns.B[:, j:j + 1] - sigma * fs.B[:, q:q + 1], fs._decay)

    @property
    def f_stuck(self) -> Series:
        """Constraint forces of the stuck contacts, ``R^T (p - W_L f_L - M x'' - C x' - K x)``
        (N, one component per stuck contact in the order of ``system.stuck``)."""
        if self._f is None:
            ps = self.system
            self._f = Series(ps._s, self._maps[4].eval(self._u), ps._sec_lam, ps._sec_dl,
                             self._maps[5].eval(self._u), ps._decay)
        return self._f

    # -------------------------------------------------------------- values
    def _eval(self, series: Series, t, n: int):
        t_arr = np.asarray(t, dtype=float)
        return series(t_arr - self.t0, n)

    def state(self, t):
        """``(x, v)`` at ``t`` (m, m/s)."""
        x, v = self.x.derivatives(np.asarray(t, dtype=float) - self.t0, (0, 1))
        return x, v

    def acceleration(self, t):
        """``x''`` at ``t`` (m/s^2)."""
        return self._eval(self.x, t, 2)

    def contact_displacement(self, t):
        """``g_j`` of every contact at ``t`` (m)."""
        return self._eval(self.g, t, 0)

    def contact_velocity(self, t, derivative: int = 0):
        """``g_j'`` of every contact at ``t`` (m/s) (``derivative``: further derivatives)."""
        return self._eval(self.g, t, 1 + derivative)

    def contact_force(self, t, derivative: int = 0):
        """``f_j`` of every contact at ``t`` (N): ``sigma_j mu_k_j N_j`` in slip, the
        constraint force in stick (``derivative``: its time derivatives; 0 in slip)."""
        ps = self.system
        t_arr = np.asarray(t, dtype=float)
        out = np.zeros(t_arr.shape + (ps.structure.n_contacts,))
        if ps.varying_normal and ps.slipping:
            sl = list(ps.slipping)
            sm = np.array([int(ps.mode[j]) * ps.structure.contacts[j].mu_k for j in sl])
            out[..., sl] = self._eval(self.normal, t, derivative)[..., sl] * sm
        elif derivative == 0:
            out[..., list(ps.slipping)] = ps.f_slip[list(ps.slipping)]
        if ps.stuck:
            out[..., list(ps.stuck)] = self._eval(self.f_stuck, t, derivative)
        return out

    def transition(self, t) -> np.ndarray:
        """``Phi = d(x, v)(t) / d(x0, v0)`` (2n x 2n) in this mode, with the stuck values
        ``g* = W_S^T x0 - s_S(t0)`` following ``x0``::

            z(tau) = E z0 + Psi b0(g*) + (terms independent of the initial state)
            E = V e^{Lambda tau} V^-1,  Psi = V diag(tau phi1(lambda tau)) V^-1
            dz0/dx0 = [T^T (I - R W_S^T); 0],  dz0/dv0 = [0; T^T / w_s]
            db0/dx0 = [0; M_r^-1 (-T^T K R) W_S^T / w_s]
            x = T y + R (s_S + g*),  v = T y' + R s_S'
        """
        ps = self.system
        n, r = ps.n, ps.r
        tau = float(t) - self.t0
        Phi = np.zeros((2 * n, 2 * n))
        RW = ps.R @ ps.WS.T if ps.stuck else np.zeros((n, n))
        Phi[:n, :n] = RW
        if r:
            lam = ps.eigenvalues
            e = np.exp(lam * tau)
            psi = tau * _phi1(lam * tau)
            # modal derivatives: dq/dx0 = e * (Pz_x (I - R W_S^T)) + psi * (beta0_g W_S^T)
            dq_dx = e[:, None] * (ps._Pz_x @ (np.eye(n) - RW))
            if ps.stuck:
                dq_dx = dq_dx + psi[:, None] * (ps._beta0_g @ ps.WS.T)
            dq_dv = e[:, None] * ps._Pz_v
            TV, TVv = ps._TV, ps._TVv
            Phi[:n, :n] += (TV @ dq_dx).real
            Phi[:n, n:] = (TV @ dq_dv).real
            Phi[n:, :n] = (TVv @ dq_dx).real
            Phi[n:, n:] = (TVv @ dq_dv).real
        return Phi

    # -------------------------------------------------------------- events
    def event_functions(self) -> list:
        """``[(contact index, stuck?, EventFunction)]`` of this mode (module docstring):
        ``sigma_j g_j'`` for each slipping contact, ``L_j - f_j`` and ``L_j + f_j`` for each
        stuck one; local time ``tau = t - t0``."""
        ps = self.system
        out = []
        for j in ps.slipping:
            out.append((j, False, _SlipStop(self.g.component(j), int(ps.mode[j]))))
        if ps.stuck:
            lim = ps.limits
            fs = self.f_stuck
            for q, j in enumerate(ps.stuck):
                fj = fs.component(q)
                # the side the force is on first (its limit is the one it can reach soonest)
                first = 1 if fj.scalar(0.0, 0) >= 0.0 else -1
                for sg in (first, -first):
                    if ps.structure.contacts[j].state_dependent_normal_force:
                        # mu_s N(t) - sg f(t) as one series, reaching 0 from above
                        out.append((j, True, _Breakaway(self._limit_margin(q, j, sg), 0.0, -1)))
                    else:
                        out.append((j, True, _Breakaway(fj, float(lim[j]), sg)))
        return out

    def liftoff_functions(self) -> list:
        """``[(contact index, EventFunction)]``: ``q = N_j(t)`` of every contact whose
        normal force varies (a zero: the contact lifts off and the model ends)."""
        ps = self.system
        return [(j, _Breakaway(self.normal.component(j), 0.0, -1))
                for j, c in enumerate(ps.structure.contacts) if c.state_dependent_normal_force]

    def next_event(self, t_end: float, cells_per_period: int = 12, chunk_cells: int = 16,
                   started_at_boundary: tuple = ()) -> ContactEvent | None:
        """The first event in ``(t0, t_end]``, or ``None`` (certified,
        :func:`hbfric.timedomain.roots.first_zero` on a grid of ``cells_per_period``
        cells per shortest period ``2 pi / w_max``).

        ``started_at_boundary``: slipping contacts entered at ``g_j' = 0`` (their
        ``q = sigma_j g_j'`` is zero at ``t0`` up to rounding); their search starts from
        the Taylor expansion at ``t0``. A stuck contact starts from its Taylor expansion
        when its ``q(0) = L_j -+ f_j(t0) <= 0`` (entered exactly at its limit). Any other
        event function that is ``<= 0`` at ``t0`` ends the phase at once (a zero-length
        phase: two contacts switching at one instant). Ties (two contacts at the same
        instant) go to the lower contact index.
        """
        tau_max = float(t_end) - self.t0
        if not tau_max > 0:
            return None
        w_max = self.system.w_max
        best = None
        for j, stuck, ev in self.event_functions():
            # the grid follows the frequency content of this event function,
            # sqrt(max|q''| / max|q|) from its bounds (between 1e-3 w_max and w_max): a
            # mode that barely shows in q does not refine its grid (the certificate holds
            # for any cell width)
            w_eff = min(w_max, max(1e-3 * w_max, ev.frequency_scale(tau_max)))
            h = 2.0 * math.pi / w_eff / cells_per_period
            at0 = ev.q_scalar(0.0) <= 0.0 if stuck else j in started_at_boundary
            tau = first_zero(ev, h, tau_max if best is None else best[0], at0, chunk_cells)
            if tau is not None and (best is None or tau < best[0]):
                best = (tau, j, stuck)
        for j, ev in self.liftoff_functions():
            if ev.q_scalar(0.0) < 0.0:
                self._lift_off(j, self.t0)
            w_eff = min(w_max, max(1e-3 * w_max, ev.frequency_scale(tau_max)))
            h = 2.0 * math.pi / w_eff / cells_per_period
            tau = first_zero(ev, h, tau_max if best is None else best[0], False, chunk_cells)
            if tau is not None and (best is None or tau <= best[0]):
                self._lift_off(j, self.t0 + tau)
        if best is None:
            return None
        return ContactEvent(self.t0 + best[0], best[1], best[2])

    def _lift_off(self, j: int, t: float):
        c = self.system.structure.contacts[j]
        raise SolverError(
            "lift_off",
            f"the normal force of contact {c.name!r} reaches 0 at t = {t:.10g} s (N(t) = N + n^T x + "
            f"nu eta(t - dN) would become negative: the contact lifts off and the friction model no longer "
            f"applies)",
            reached={"t": t, "contact": c.name},
        )


# ----------------------------------------------------------------------------------
# cache
# ----------------------------------------------------------------------------------
_CACHE: dict = {}
_CACHE_LIMIT = 4096


_FORCINGS: dict = {}


def forcing_of(structure: Structure, track) -> Forcing:
    """``structure.forcing(track)``, built once per (structure, track) and cached (both
    immutable), so that :func:`phase_system` finds its systems again on every run."""
    key = (id(structure), track)
    hit = _FORCINGS.get(key)
    if hit is not None and hit[0] is structure:
        return hit[1]
    if len(_FORCINGS) >= _CACHE_LIMIT:
        _FORCINGS.clear()
    fo = structure.forcing(track)
    _FORCINGS[key] = (structure, fo)
    return fo


def phase_system(structure: Structure, forcing: Forcing, mode) -> PhaseSystem:
    """The :class:`PhaseSystem` of ``(structure, forcing, mode)``, built once and cached
    (keyed by the objects' identities and the mode; the structure and the forcing are
    immutable)."""
    try:  # Phase is an IntEnum: a tuple of ints or of Phase finds the same entry
        hit = _CACHE.get((id(structure), id(forcing), tuple(mode)))
    except TypeError:
        hit = None
    if hit is not None and hit.structure is structure and hit.forcing is forcing:
        return hit
    mode = _mode_of(structure, mode)
    key = (id(structure), id(forcing), mode)
    if len(_CACHE) >= _CACHE_LIMIT:
        _CACHE.clear()
    ps = PhaseSystem(structure, forcing, mode)
    _CACHE[key] = ps
    return ps

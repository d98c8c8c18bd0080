"""Metrics of a periodic stick/slip orbit from its closed-form pieces.

This module owns the reduction of a periodic orbit, given as its list of phases (the
:class:`hbfric.stability.Segment` list: phase, start, end, ``u`` at the start), to the
numbers every solver reports: the harmonics of ``u``, ``F``, ``z''`` and ``dQ``, the rms
of ``z''`` and ``dQ``, the peaks of ``|u|``, ``|z''|`` and ``|dQ|``, and the consistency
of the orbit with its stick/slip assumptions. The exact time domain (the segments of
its shooting orbit, :func:`hbfric.stability.segments_of_trajectory`) and the
event-based harmonic balance (its event instants and the states there,
:func:`segments_of_hb`) give the same kind of list. The balance takes its peaks, stick
fraction, friction harmonics and consistency check from here (its rms too where the
pieces through its events close, i.e. the orbit they make is exact).

Each piece is a closed form (the model of :mod:`hbfric.model`, SI units):

* **slip** in direction ``s`` from ``(t_0, u_0, u'_0)`` (``u'_0 = 0`` after a reversal or
  a breakaway): the closed-form slip piece of :mod:`hbfric.timedomain`,
  ``u(tau) = Re sum_i C_i e^{nu_i tau}`` (+ resonance-exact terms
  ``Re K tau e^{lambda tau} exprel(delta tau)``), ``F = s mu_k N``;
* **stick** at ``u_s``: ``u = u_s``, ``F = -(k u_s + M eta''(t))``;

and everywhere ``z'' = u'' + eta''``, ``dQ = m eta'' + M z''``, with
``eta''(t) = Re sum_j i F_j e^{i (w_j t + phi_j)}`` (``F_j = a_j w_j^2``).

Integrals (harmonics, rms), exact in closed form. On a piece of length ``L`` every
signal is ``x(tau) = (1/2) sum_t (A_t e^{beta_t tau} + conj(A_t) e^{conj(beta_t) tau})``,
so with ``Phi(alpha) = int_0^L e^{alpha tau} d tau = L exprel(alpha L)``::

    int_piece x e^{-i n w t} dt = (1/2) e^{-i n w t_0} sum_t [A_t Phi(beta_t - i n w)
                                   + conj(A_t) Phi(conj(beta_t) - i n w)],
    int_piece x^2 dt = (1/4) sum_{i,j} b_i b_j Phi(g_i + g_j),

(``b, g`` the list of ``A, conj(A)`` and of their exponents); ``exprel`` is evaluated
without cancellation at ``alpha L -> 0`` (a forcing harmonic integrated against itself).
A piece with resonance-exact terms (a track component within ``omega0 / 4`` of
``omega0``), or ``quadrature=True``, is integrated instead by composite
``N = 16``-point Gauss-Legendre on cells of width ``h`` with ``kappa h <= THETA``
(``THETA = 15`` rad; ``kappa`` the largest rate of the integrands,
``max(max |beta| + H w, 2 max |beta|)``): every integrand is an exponential sum
``sum c_i e^{a_i tau}`` with ``Re a_i <= 0``, so ``|f^(2N)| <= sum |c_i| kappa^{2N}`` and the
Gauss-Legendre remainder ``h^{2N+1} (N!)^4 / ((2N + 1) ((2N)!)^3) f^(2N)`` is at most
``1.4e-17 h sum |c_i|`` (a resonance-exact term counts ``|K| (h + 2N / kappa)``): exact to
rounding relative to the scale of the signal too.

Peaks: the maximum of ``x`` over a piece is either at one of its ends (the one-sided
values at the events, evaluated exactly at the event instant) or at an interior zero
of ``x'``. Each piece is sampled on a grid of spacing ``h`` (``max |beta| h <= 2 pi / 32``);
a cell can hold a value above the best sample ``b`` only when
``max(x_a, x_b) + B_2 h^2 / 8 > b`` (``B_2 = sum |A_t| |beta_t|^2`` bounds ``|x''|`` on the
piece; the slip piece's own bound for its resonance-exact terms), and only such cells
are searched: the zero of ``x'`` is started by the secant of ``x'`` over the cell and
polished by one safeguarded Halley step (kept inside the cell). Every
returned peak is a value of the closed form at a point of the piece, never an
extrapolation.

Consistency (instead of sampling), with the wording and the order of
``harmonic_balance.check_solution``: piece lengths non-negative (else nothing else is
checked and no metric is defined); at a reversal the motion must not stick
(``|k u + M eta''| > mu_s N (1 - 1e-9)``); on a stick piece the hold force
``|k u_s + M eta''|`` stays within ``mu_s N (1 + 1e-7)`` (``1 + 1e-9`` for the locked
state; its certified maximum, as for the peaks); on a slip piece the velocity has the
assumed sign (the certified minimum of ``s u'``, with the tolerance ``1e-7 max |u'|``
plus the velocity the piece has at its own end, which an orbit assembled from
approximate events, a harmonic balance's, does not bring exactly to zero). The closure
(``u`` and ``u'`` at each piece's end against the next piece's start) is reported.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .model import Oscillator, Track
from .stability import Segment

# the closed-form slip piece and its per-model constants (one import line)
from .timedomain.closed_form import SlipConstants, SlipPiece

__all__ = ["OrbitMetrics", "orbit_metrics", "segments_of_hb", "nondimensional_system", "GL_NODES", "THETA"]

#: Gauss-Legendre nodes per quadrature cell
GL_NODES = 16
#: largest rate x width of a quadrature cell (rad): the remainder bound above
THETA = 15.0
_GL_X, _GL_W = np.polynomial.legendre.leggauss(GL_NODES)
#: grid cells of the peak search per fastest free period (rate max |nu|)
PEAK_CELLS_PER_PERIOD = 32

#: stick hold-force tolerance (relative to mu_s N) on a stick interval / the locked state
STICK_TOL = 1e-7
LOCKED_TOL = 1e-9
#: a reversal sticks when its hold force is below mu_s N (1 - REVERSAL_TOL)
REVERSAL_TOL = 1e-9
#: slip-velocity sign tolerance, relative to max |u'| on the piece
VELOCITY_TOL = 1e-7


@dataclass(frozen=True)
class OrbitMetrics:
    """The metrics of one periodic orbit (SI units).

    Attributes
    ----------
    u_harmonics, F_harmonics, acc_harmonics, dq_harmonics : ndarray of complex
        ``X_0..X_H`` (convention of :mod:`hbfric.fourier`, base frequency
        ``2 pi / period``, absolute time) of ``u`` (m), ``F`` (N), ``z''`` (m/s^2),
        ``dQ`` (N).
    rms_acc, rms_dq : float
        ``sqrt((1/P) int_P x^2 dt)`` of ``z''`` and ``dQ``.
    peak_u, peak_acc, peak_dq : float
        ``max |x|`` over the period of ``u``, ``z''``, ``dQ``.
    dq_over_q0 : float
        ``peak_dq / Q0``.
    stick_fraction : float
        Time stuck over the period.
    violations : tuple of str
        The violated stick/slip assumptions (empty when consistent, or when not checked).
    closure_u_m, closure_v_m_s : float
        Largest mismatch of ``u`` (m) and ``u'`` (m/s) between a piece's end and the
        next piece's start (rounding for an exact orbit).
    quadrature_nodes : int
        Gauss-Legendre nodes used over the period.
    """

    u_harmonics: np.ndarray
    F_harmonics: np.ndarray
    acc_harmonics: np.ndarray
    dq_harmonics: np.ndarray
    rms_acc: float
    rms_dq: float
    peak_u: float
    peak_acc: float
    peak_dq: float
    dq_over_q0: float
    stick_fraction: float
    violations: tuple = ()
    closure_u_m: float = 0.0
    closure_v_m_s: float = 0.0
    quadrature_nodes: int = 0


def _exprel(z):
    """``(e^z - 1) / z`` for complex arrays (1 at 0, no cancellation near 0)."""
    small = np.abs(z) < 1e-8
    zs = np.where(small, 1.0, z)
    return np.where(small, 1.0 + 0.5 * z, np.expm1(zs) / zs)


class _Pieces:
    """The pieces of one orbit as exponential sums, stacked so that every evaluation is
    one array operation.

    On piece ``p`` (local time ``tau = t - t0[p]``) every signal ``q`` is
    ``x_q(tau) = Re sum_t A[q, p, t] e^{BETA[p, t] tau}`` (+ for the signals built from
    ``u``, the resonance-exact terms of the slip piece): ``BETA`` holds the exponents of
    the slip piece (``0``, the free oscillation ``lambda_1``, each forcing ``i w_j``;
    a stick piece has only ``0``) and those of ``eta''`` (``i w_j``).
    """

    def __init__(self, model: Oscillator, track: Track, segments):
        cst = _constants(model, track)
        self.model, self.cst = model, cst
        n = len(segments)
        self.n = n
        self.phase = np.array([int(s.phase) for s in segments], dtype=int)
        self.t0 = np.array([float(s.t0) for s in segments])
        self.L = np.array([float(s.t1) - float(s.t0) for s in segments])
        self.u0 = np.array([float(s.u0) for s in segments])
        self.v_start = np.array([float(getattr(s, "v0", 0.0)) for s in segments])
        w = np.asarray(cst.w, float)
        Jw = w.size
        nus, Cs, sp, slip_pieces = [], [], [], {}
        for p in range(n):
            if self.phase[p] == 0:
                nus.append(np.zeros(1, complex))
                Cs.append(np.array([complex(self.u0[p])]))
                sp.append(None)
                continue
            pc = SlipPiece(cst, self.t0[p], self.u0[p], self.v_start[p], int(self.phase[p]))
            nus.append(np.asarray(pc.nu, complex))
            Cs.append(np.asarray(pc.C, complex))
            sp.append((pc.K, pc.lam, pc.dl) if len(pc.K) else None)
            slip_pieces[p] = pc
        T = max(len(v) for v in nus)
        NU = np.zeros((n, T), complex)
        C = np.zeros((n, T), complex)
        for p in range(n):
            NU[p, : len(nus[p])] = nus[p]
            C[p, : len(Cs[p])] = Cs[p]
        # eta''(t0 + tau) = Re sum_j Bp_j e^{i w_j tau}, Bp_j = i F_j e^{i (w_j t0 + phi_j)}
        Bp = 1j * np.asarray(cst.Fj, float) * np.exp(1j * (np.multiply.outer(self.t0, w) + np.asarray(cst.phi)))
        self.BETA = np.concatenate([NU, np.broadcast_to(1j * w, (n, Jw))], axis=1)
        M, m, k = model.M, model.m, model.k
        stick = self.phase == 0
        # signal q = a u + b u' + c u'' + e eta'' (rows U, V, ACC, DQ, HOLD); FORCE apart
        coef = _coefs(M, m, k)
        Cpow = np.stack([C, C * NU, C * NU * NU])  # (3, n, T): the u, u', u'' amplitudes
        A = np.empty((6, n, T + Jw), complex)
        A[:5, :, :T] = np.einsum("qd,dpt->qpt", coef[:, :3], Cpow)
        A[:5, :, T:] = coef[:, 3, None, None] * Bp[None]
        # F: s mu_k N on a slip (the nu = 0 slot), -(k u_s + M eta'') on a stick
        A[FORCE, :, :T] = np.where(stick[:, None], -k * C, 0.0)
        A[FORCE, :, 0] += np.where(stick, 0.0, self.phase * model.kinetic_friction)
        A[FORCE, :, T:] = np.where(stick[:, None], -M * Bp, 0.0)
        #: amplitude tables A[q] (n, T + J) of the signals U, V, ACC, DQ, HOLD, FORCE
        self.A = A
        #: u-derivative shift of each signal's resonance-exact part: (a, b, c) of a u + b u' + c u''
        self.SHIFT = np.vstack([coef[:, :3], np.zeros((1, 3))])
        self.special = {p: s for p, s in enumerate(sp) if s is not None}
        absb = np.abs(self.BETA)
        #: |x_q''| <= BOUND2[q, p] on the piece
        self.BOUND2 = np.einsum("qpt,pt->qp", np.abs(self.A), absb * absb)
        for p in self.special:
            pc = slip_pieces[p]
            Lp = max(self.L[p], 0.0)
            ex = [pc.bound(d, Lp) - float(np.sum(np.abs(pc.C) * np.abs(pc.nu) ** d)) for d in (2, 3, 4)]
            self.BOUND2[:, p] += np.abs(self.SHIFT) @ np.array(ex)
        self.nu_max = max(float(absb.max()), model.omega0)

    def values(self, q, p, tau, nd: int):
        """``[x_q^(d)(tau)]`` for d < nd at points given by signal ``q``, piece ``p`` and
        local time ``tau`` (arrays of equal length)."""
        beta = self.BETA[p]
        W = self.A[q, p] * np.exp(beta * tau[:, None])
        out = []
        for d in range(nd):
            out.append(W.sum(axis=1).real)
            if d + 1 < nd:
                W = W * beta
        if self.special:
            for pp, (K, lam, dl) in self.special.items():
                sel = p == pp
                if not np.any(sel):
                    continue
                Us = _special_derivs(K, lam, dl, tau[sel], nd + 2)
                sh = self.SHIFT[q[sel]]
                for d in range(nd):
                    out[d][sel] += sh[:, 0] * Us[d] + sh[:, 1] * Us[d + 1] + sh[:, 2] * Us[d + 2]
        return out


def _special_derivs(K, lam, dl, tau, nmax):
    """``d^n/dtau^n Re sum_r K_r tau e^{lam_r tau} exprel(dl_r tau)``, n < nmax."""
    K, lam, dl = (np.asarray(a, complex) for a in (K, lam, dl))
    tau = np.asarray(tau, float)[:, None]
    el = np.exp(lam * tau)
    S = K * tau * el * _exprel(dl * tau)
    mu = lam + dl
    Kel = K * el
    geo = np.zeros_like(S)
    mun = np.ones_like(S)
    lamn = np.ones_like(S)
    out = []
    for _ in range(nmax):
        out.append((mun * S + Kel * geo).sum(axis=1).real)
        geo = mu * geo + lamn
        mun = mun * mu
        lamn = lamn * lam
    return out


@functools.lru_cache(maxsize=16)
def _coefs(M: float, m: float, k: float) -> np.ndarray:
    """``(a, b, c, e)`` of ``x = a u + b u' + c u'' + e eta''`` for U, V, ACC, DQ, HOLD."""
    out = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 1], [0, 0, M, M + m], [k, 0, 0, M]], float)
    out.setflags(write=False)
    return out


@functools.lru_cache(maxsize=16)
def _constants(model: Oscillator, track: Track):
    return SlipConstants(model, track)


#: signal indices in _Pieces.A
U, V, ACC, DQ, HOLD, FORCE = range(6)


def _maxima(pc: _Pieces, q, piece, sig, group):
    """Certified maxima of ``sigma x_q`` over whole pieces (module docstring).

    Parameters
    ----------
    q, piece, sig, group : int/float arrays of equal length (one entry per job)
        Find ``max sig x_q`` on ``piece``; the candidate cells of a job are those that
        can beat the best sample of its *group* (jobs whose maximum is only needed
        together).

    Returns
    -------
    best, t_best : ndarray
        The maximum per job (a value of the closed form at a point of the piece) and
        where it is (local time, s).
    end_vals : (x, x') of every job's signal at its piece's end (one-sided).
    """
    J = q.size
    L = np.maximum(pc.L[piece], 0.0)
    lstep = 2.0 * math.pi / (PEAK_CELLS_PER_PERIOD * pc.nu_max)
    m = np.maximum(4, np.ceil(L / lstep).astype(int))
    G = int(m.max()) + 1
    k = np.minimum(np.arange(G)[None, :], m[:, None])
    h = L / m
    tau = h[:, None] * k
    tau[np.arange(J), m] = L  # the end exactly (the one-sided value at the event)
    x, d1 = pc.values(np.repeat(q, G), np.repeat(piece, G), tau.ravel(), 2)
    x = x.reshape(J, G) * sig[:, None]
    d1 = d1.reshape(J, G) * sig[:, None]
    ib = x.argmax(axis=1)
    best = x[np.arange(J), ib]
    tbest = tau[np.arange(J), ib]
    gbest = np.full(group.max() + 1, -np.inf)
    np.maximum.at(gbest, group, best)
    B2 = pc.BOUND2[q, piece]
    up = np.maximum(x[:, :-1], x[:, 1:]) + (B2 * h * h / 8.0)[:, None]
    real_cell = np.arange(G - 1)[None, :] < m[:, None]
    jj, ii = np.nonzero(real_cell & (up > gbest[group][:, None]))
    if jj.size:
        lo, hi = tau[jj, ii], tau[jj, ii + 1]
        ga, gb = d1[jj, ii], d1[jj, ii + 1]
        cross = ga * gb < 0
        # the secant zero of x' where it changes sign over the cell, else the midpoint
        t = np.where(cross, lo - ga * (hi - lo) / np.where(cross, gb - ga, 1.0), 0.5 * (lo + hi))
        t = np.minimum(np.maximum(t, lo), hi)
        qj, pj, sj = q[jj], piece[jj], sig[jj]
        # one safeguarded Halley step on x' from the secant start (cubic convergence:
        # from |t - t*| ~ kappa h^2 / 8 to ~ kappa^2 (kappa h^2 / 8)^3), then the value
        t_start = t
        x0, g, g1, g2 = (sj * v for v in pc.values(qj, pj, t, 4))
        with np.errstate(divide="ignore", invalid="ignore"):
            tn = t - 2.0 * g * g1 / (2.0 * g1 * g1 - g * g2)
        lo = np.where(g > 0, t, lo)
        hi = np.where(g > 0, hi, t)
        ok = (g1 < 0) & (tn >= lo) & (tn <= hi)
        t = np.where(ok, tn, 0.5 * (lo + hi))
        x1 = sj * pc.values(qj, pj, t, 1)[0]
        vals = np.maximum(x0, x1)
        tv = np.where(x1 >= x0, t, t_start)
        # the best candidate of each job (several cells of one job may be searched)
        order = np.lexsort((vals, jj))
        last = np.r_[jj[order][1:] != jj[order][:-1], True]
        sel = order[last]
        up_ = vals[sel] > best[jj[sel]]
        best[jj[sel][up_]] = vals[sel][up_]
        tbest[jj[sel][up_]] = tv[sel][up_]
    rows = np.arange(J)
    return best, tbest, (x[rows, m] * sig, d1[rows, m] * sig)


def _exprel_L(alpha, L):
    """``int_0^L e^{alpha tau} d tau = L exprel(alpha L)`` (``L`` broadcast)."""
    return L * _exprel(alpha * L)


def _integrals_closed(pc: _Pieces, H: int, wb: float, period: float):
    """Harmonics of ``u, F, z'', dQ`` and ``int z''^2``, ``int dQ^2`` over the period from
    the closed-form integrals of the exponential sums (no special terms)."""
    n = np.arange(H + 1)
    L = np.maximum(pc.L, 0.0)[:, None, None]
    beta2 = np.concatenate([pc.BETA, pc.BETA.conj()], axis=1)  # (P, 2T)
    sig = pc.A[[U, FORCE, ACC, DQ]]
    A2 = np.concatenate([sig, sig.conj()], axis=2)  # (4, P, 2T): x = (1/2) sum A2 e^{beta2 tau}
    Phi = _exprel_L(beta2[:, :, None] - 1j * wb * n[None, None, :], L)  # (P, 2T, H+1)
    Phi *= np.exp(-1j * wb * np.multiply.outer(pc.t0, n))[:, None, :]
    X = np.einsum("qpt,ptn->qn", A2, Phi) * (1.0 / period)
    X[:, 0] *= 0.5
    # int x^2 = (1/4) sum_ij b_i b_j Phi(beta_i + beta_j)
    Phi2 = _exprel_L(beta2[:, :, None] + beta2[:, None, :], L)  # (P, 2T, 2T)
    sq = A2[2:]  # z'', dQ
    I2 = 0.25 * np.einsum("qpi,pij,qpj->q", sq, Phi2, sq).real
    return X, I2, 0


def _integrals_gl(pc: _Pieces, H: int, wb: float, period: float):
    """As :func:`_integrals_closed`, by the certified Gauss-Legendre rule (module
    docstring): the path for pieces with resonance-exact terms."""
    kappa = max(pc.nu_max + H * wb, 2.0 * pc.nu_max)
    p, tau, w = _quadrature(pc, kappa)
    t = pc.t0[p] + tau
    rows = []
    for qq in (U, FORCE, ACC, DQ):
        rows.append(pc.values(np.full(p.size, qq), p, tau, 1)[0])
    sig = np.vstack(rows)
    ph = np.multiply.outer(t, np.arange(H + 1) * wb)
    sw = sig * w
    X = (sw @ np.cos(ph) - 1j * (sw @ np.sin(ph))) * (2.0 / period)
    X[:, 0] *= 0.5
    I2 = np.array([np.dot(w, sig[2] ** 2), np.dot(w, sig[3] ** 2)])
    return X, I2, int(tau.size)


def _quadrature(pc: _Pieces, kappa: float):
    """Nodes (piece index, local time) and weights of the composite Gauss-Legendre rule
    (module docstring) over every piece."""
    L = np.maximum(pc.L, 0.0)
    m = np.where(L > 0, np.maximum(1, np.ceil(kappa * L / THETA)).astype(int), 0)
    cell_piece = np.repeat(np.arange(len(L)), m)
    cell_k = np.arange(cell_piece.size) - np.repeat(np.cumsum(m) - m, m)
    h = (L / np.maximum(m, 1))[cell_piece]
    mid = h * (cell_k + 0.5)
    tau = (mid[:, None] + 0.5 * h[:, None] * _GL_X[None, :]).ravel()
    w = (0.5 * h[:, None] * _GL_W[None, :]).ravel()
    p = np.repeat(cell_piece, GL_NODES)
    return p, tau, w


def _violations(pc: _Pieces, model: Oscillator, track: Track, wb: float, mx, tmx, v_end) -> list:
    """The violated stick/slip assumptions (module docstring), in the order of the
    pieces: each stick interval (or the locked state) and each reversal (the event
    that starts a slip of the other direction), then each slip's velocity sign. A slip
    that starts at a reversal which would stick is not checked for its velocity (the
    failure is named once: that slip starts against its direction by construction).
    Phases are reported as ``tau = omega_base t`` (rad)."""
    n = pc.n
    FmuS = model.static_friction
    stick = pc.phase == 0
    ar = np.arange(n)
    prev = (ar - 1) % n
    base = 6 * n
    hold_at = {int(qq): base + 2 * i for i, qq in enumerate(ar[stick])}
    base += 2 * int(stick.sum())
    vel_at = {int(qq): base + 2 * i for i, qq in enumerate(ar[~stick])}
    out, stuck = [], set()
    if n == 1 and stick[0]:
        worst = max(mx[hold_at[0]], mx[hold_at[0] + 1]) / FmuS
        if worst > 1 + LOCKED_TOL:
            out.append(f"locked: holding force reaches {worst:.6g} mu_s N > mu_s N (the suspension breaks away)")
        return out
    for qq in range(n):
        a, b = pc.t0[qq] * wb, (pc.t0[qq] + pc.L[qq]) * wb
        if stick[qq]:
            worst = max(mx[hold_at[qq]], mx[hold_at[qq] + 1]) / FmuS
            if pc.L[qq] > 0 and worst > 1 + STICK_TOL:
                out.append(f"stick interval [{a:.6g}, {b:.6g}] rad: holding force reaches {worst:.6g} mu_s N")
        elif not stick[prev[qq]] and pc.phase[prev[qq]] != pc.phase[qq]:
            hold = abs(model.k * pc.u0[qq] + model.M * float(track.eta_ddot(pc.t0[qq]))) / FmuS
            if hold <= 1 - REVERSAL_TOL:
                stuck.add(qq)
                out.append(f"reversal at tau = {a:.6g} rad would stick: |k u + M eta''| = {hold:.6g} mu_s N "
                           f"<= mu_s N")
    for qq in range(n):
        if stick[qq] or qq in stuck or pc.L[qq] <= 0:
            continue
        j = vel_at[qq]
        neg, vmax = mx[j], max(mx[j + 1], 0.0) or 1.0
        if neg > VELOCITY_TOL * vmax + 2.0 * abs(v_end[qq]):
            a, b = pc.t0[qq] * wb, (pc.t0[qq] + pc.L[qq]) * wb
            where = (pc.t0[qq] + tmx[j]) * wb
            out.append(f"slip {'+' if pc.phase[qq] > 0 else '-'} on [{a:.6g}, {b:.6g}] rad: velocity has the wrong "
                       f"sign at tau = {where:.6g} rad (a stick or reversal is missing)")
    return out


@functools.lru_cache(maxsize=256)
def _jobs(phases: tuple, check: bool):
    """The search jobs ``(signal, piece, sign, group)`` of an orbit with these piece
    phases: max and min of ``u``, ``z''``, ``dQ`` on every piece (one group per signal);
    with ``check``, max ``|hold|`` on every stick piece and the min / max of ``s u'`` on
    every slip piece (the ``u`` jobs' end values give the closure)."""
    n = len(phases)
    phase = np.array(phases, dtype=int)
    stick = phase == 0
    ar = np.arange(n)
    q = [np.repeat([U, ACC, DQ], 2 * n)]
    pj = [np.tile(np.repeat(ar, 2), 3)]
    sj = [np.tile([1.0, -1.0], 3 * n)]
    gj = [np.repeat([0, 1, 2], 2 * n)]
    ar = np.arange(n)
    sticks, slips = ar[stick], ar[~stick]
    if check:
        ns, nl = sticks.size, slips.size
        q += [np.full(2 * ns, HOLD), np.full(2 * nl, V)]
        pj += [np.repeat(sticks, 2), np.repeat(slips, 2)]
        s_ = phase[slips].astype(float)
        sj += [np.tile([1.0, -1.0], ns), np.column_stack([-s_, s_]).ravel()]
        gj += [3 + np.repeat(np.arange(ns), 2), 3 + ns + np.arange(2 * nl)]
    q, pj, sj, gj = (np.concatenate(a) for a in (q, pj, sj, gj))
    out = (q.astype(int), pj.astype(int), sj, gj.astype(int))
    for a in out:
        a.setflags(write=False)
    return out


def orbit_metrics(model: Oscillator, track: Track, segments, period: float, n_harmonics: int,
                  *, check: bool = True, quadrature: bool = False, integrals: bool = True) -> OrbitMetrics:
    """The metrics of the periodic orbit made of ``segments`` (module docstring).

    Parameters
    ----------
    model, track : the system.
    segments : sequence of :class:`hbfric.stability.Segment`
        The phases of one period in time order, covering ``[t_s, t_s + period]``
        (absolute time, s): ``phase`` 0 stick / +-1 slip direction, ``t0``, ``t1``,
        ``u0`` (m, the stuck displacement of a stick); a slip starts at rest
        (``u' = 0``) unless the segment has a ``v0`` attribute (m/s).
    period : float
        The orbit period ``P`` (s); the harmonics are those of ``2 pi / P``.
    n_harmonics : int
        ``H``.
    check : bool
        Check the stick/slip assumptions (:attr:`OrbitMetrics.violations`).
    quadrature : bool
        Integrate by the certified Gauss-Legendre rule instead of the closed-form
        integrals (always so when a piece has resonance-exact terms).
    integrals : bool
        Compute the harmonics and the rms (else they are NaN: for a caller that has
        them from elsewhere).

    Returns
    -------
    OrbitMetrics
    """
    segs = list(segments)
    H = int(n_harmonics)
    pc = _Pieces(model, track, segs)
    wb = 2.0 * math.pi / period
    n = pc.n
    stick = pc.phase == 0
    violations = []
    if np.any(pc.L < -1e-12 * period):
        # no orbit: the pieces overlap (nothing else is checked, no metric is defined)
        i = int(np.argmin(pc.L))
        nan, cnan = math.nan, np.full(H + 1, np.nan + 0j)
        return OrbitMetrics(cnan, cnan.copy(), cnan.copy(), cnan.copy(), nan, nan, nan, nan, nan, nan, nan,
                            violations=(f"events out of order: piece {i} has length {pc.L[i] * wb:.3g} rad < 0",),
                            closure_u_m=nan, closure_v_m_s=nan)

    if integrals:
        integrate = _integrals_gl if (quadrature or pc.special) else _integrals_closed
        X, I2, nodes = integrate(pc, H, wb, period)
        rms_acc, rms_dq = (math.sqrt(max(float(v) / period, 0.0)) for v in I2)
    else:
        X, rms_acc, rms_dq, nodes = np.full((4, H + 1), np.nan + 0j), math.nan, math.nan, 0

    q, pj, sj, gj = _jobs(tuple(int(v) for v in pc.phase), bool(check))
    ar = np.arange(n)
    mx, tmx, (xe, de) = _maxima(pc, q, pj, sj, gj)
    peaks = mx[: 6 * n].reshape(3, 2 * n).max(axis=1)
    u_end = (xe[: 2 * n : 2])  # the max-u jobs come first, one pair per piece
    v_end = de[: 2 * n : 2]
    nxt = (ar + 1) % n
    du = np.abs(u_end - pc.u0[nxt])
    dv = np.abs(v_end - pc.v_start[nxt])
    closure_u = float(np.max(du)) if n > 1 else 0.0
    closure_v = float(np.max(dv[~stick[nxt] | ~stick], initial=0.0)) if n > 1 else 0.0
    if check:
        violations += _violations(pc, model, track, wb, mx, tmx, v_end)
    sf = float(np.sum(np.maximum(pc.L, 0.0)[stick]) / period)
    return OrbitMetrics(
        u_harmonics=X[0], F_harmonics=X[1], acc_harmonics=X[2], dq_harmonics=X[3],
        rms_acc=rms_acc, rms_dq=rms_dq, peak_u=float(peaks[0]), peak_acc=float(peaks[1]),
        peak_dq=float(peaks[2]), dq_over_q0=float(peaks[2]) / model.Q0, stick_fraction=sf,
        violations=tuple(violations), closure_u_m=closure_u, closure_v_m_s=closure_v,
        quadrature_nodes=nodes,
    )


def segments_of_hb(sol) -> list:
    """The :class:`~hbfric.stability.Segment` list of a harmonic-balance solution: its
    event instants, the stuck displacements, and ``u`` at each reversal from the
    balanced series (every slip starts at rest). Over ``[tau_0, tau_0 + 2 pi]`` of
    ``tau = omega_base t`` (``tau_0`` the first event unknown); the unknowns are read
    from the solution (``z``) or its ``detail``."""
    w = sol.omega_base
    P = 2.0 * math.pi / w
    topo = sol.topology
    d = getattr(sol, "detail", None)
    z = np.asarray(d.z if hasattr(d, "z") else sol.z, dtype=float)
    zl = sol.model.lock_zone
    if topo.locked:
        us = float(z[0]) * zl if z.size else 0.0
        return [Segment(0, 0.0, P, us)]
    bounds, phases, xs = [], [], []
    j = 0
    for kind, s in topo.events:
        if str(kind) == "stick":
            bounds += [z[j], z[j + 1]]
            phases += [0, int(s)]
            xs += [z[j + 2] * zl, z[j + 2] * zl]
            j += 3
        else:
            bounds.append(z[j])
            phases.append(int(s))
            xs.append(None)
            j += 1
    tb = np.array(bounds, dtype=float) / w
    rev = [i for i, x in enumerate(xs) if x is None]
    if rev:
        ur = np.asarray(sol.evaluate(tb[rev])["u"], dtype=float)
        for i, u in zip(rev, ur):
            xs[i] = float(u)
    out = []
    for i in range(len(tb)):
        t1 = tb[i + 1] if i + 1 < len(tb) else tb[0] + P
        out.append(Segment(phases[i], float(tb[i]), float(t1), float(xs[i])))
    return out


def nondimensional_system(Omega: float, zeta: float, r: float, p, alpha, beta):
    """The oscillator and track whose SI equation is the harmonic balance's
    non-dimensional one, ``Omega^2 x'' + 2 zeta Omega x' + x + f = g(tau)`` with
    ``g = sum_p p^2 (alpha_p cos p tau + beta_p sin p tau)``, time ``tau`` and force unit
    ``mu_s N``: ``M = Omega^2``, ``k = 1``, ``c = 2 zeta Omega``, ``N = mu_s = 1``,
    ``mu_k = r`` (so ``z_l = 1``), and ``eta = sum_p (alpha_p cos p tau + beta_p sin p tau)
    / Omega^2`` (``-M eta'' = g``). For checks on the balance's own unknowns.

    Returns
    -------
    (Oscillator, Track)
    """
    from .model import Harmonic

    M = float(Omega) ** 2
    model = Oscillator(M=M, m=1.0, k=1.0, mu_s=1.0, mu_k=float(r), N=1.0, c=2.0 * float(zeta) * float(Omega))
    comps = []
    for pp, a, b in zip(p, alpha, beta):
        amp = math.hypot(a, b) / M
        if amp > 0:  # a sin(p tau + phi) = a sin(phi) cos(p tau) + a cos(phi) sin(p tau)
            comps.append(Harmonic(amp, float(pp) / (2.0 * math.pi), math.atan2(a, b)))
    return model, Track(tuple(comps))

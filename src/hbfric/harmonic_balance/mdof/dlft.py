r"""The DLFT harmonic balance of a multi-DOF structure, condensed onto its contacts.

The linear part of a :class:`~hbfric.structure.Structure` is condensed onto the ``m``
contact coordinates by its receptances (:class:`~hbfric.structure.Receptance`, computed
once per harmonic frequency ``n omega``; modally for many DOFs)::

    g_n = g_lin(n omega) - G(n omega) f_n,        n = 0..H,
    G = W^T H W,   g_lin = W^T H P_n - S_n,   H(w) = (K - w^2 M + i w C)^{-1},

so the unknowns are the harmonics ``0..H`` of the ``m`` slip coordinates ``g_j`` only,
and the cost of a point does not depend on the number of DOFs. Every DOF is
reconstructed afterwards, ``x_n = H(n omega) (P_n - W f_n)``.

Non-dimensional form. Contact ``j`` has the force scale ``mu_s_j N_j`` and the
displacement scale (its lock zone) ``z_l_j = mu_s_j N_j G_jj(0)``, the static
deflection of the structure under the static friction limit (``mu_s N / k`` for the
seed's model). With ``x = Z^{-1} g``, ``lambda = F^{-1} f`` (``Z``, ``F`` diagonal)
the balance of harmonic ``n`` multiplied by ``(G_n F)^{-1}`` reads::

    R_n = L_n x_n - gamma_n + Lambda_n = 0,
    L_n = F^{-1} G_n^{-1} Z,     gamma_n = F^{-1} G_n^{-1} g_lin,n,

the force form of the 1-DOF DLFT (:mod:`hbfric.harmonic_balance.dlft`: there
``L_n = 1 - n^2 Omega^2 + 2 i zeta Omega n`` and ``gamma`` the harmonics of
``-M eta'' / (mu_s N)``). It is the displacement balance ``g - g_lin + G f = 0`` per
harmonic, scaled so that each row is a force in units of its contact's ``mu_s N``:
the residual's tolerance then means the same for every contact and for the 1-DOF.
``L_n`` is a full ``m x m`` matrix: the contacts are coupled through the structure.

The AFT map ``x -> Lambda`` is the 1-DOF DLFT's, contact by contact: on ``N`` samples
the force the linear part needs, ``f_lin = gamma - L x`` (per contact, inverse DFT),
the prediction ``lambda_pred = f_lin + eps x'`` (velocity level) or ``f_lin + eps (x - w)``
(displacement level), and the sequential stick/slip correction (stuck while
``|lambda_pred| <= 1``, i.e. ``mu_s N``; sliding at ``r_j = mu_k_j / mu_s_j``; the
sub-sample breakaway; two sweeps), then the DFT of the cell-averaged force. At
convergence the penalty term has no harmonics up to ``H``, so ``eps`` is a convergence
parameter, not a contact stiffness. The whole map is one casadi graph (the 1-DOF's SX
step function, applied to each contact and folded over the samples), whose Jacobian in
``x`` is exact: the derivative of the sampled, piecewise-smooth law. At velocity level
it is assembled from the law's local derivatives (:class:`_BandedJacobian`: the force
of a cell depends on the inputs of three samples), about 15x cheaper than forward AD
of the whole graph and equal to it to rounding; at displacement level (the slider
position carries derivatives through whole stick runs) casadi's AD is used. The nonlinear
system is solved as the 1-DOF's (MINPACK's Powell hybrid with that Jacobian, a
polishing Newton, a retry at ``4 eps``, the ladder of harmonic counts), so that a
one-DOF structure (:meth:`Structure.from_oscillator`) reproduces :func:`solve_dlft`.

The locked state. When the holding force of the structure with every contact stuck at
its rest position, ``f = G_n^{-1} g_lin,n``, stays within ``mu_s_j N_j`` at every
contact over the period, nothing ever slips: that linear response is returned directly
(``g = 0``, the state reached from rest). A contact that never slips while others do is
left to the balance; its mean position is then not determined by the periodic balance
(any stuck position balances it: the zeroth-harmonic row of that contact vanishes
identically). The residual pins it to the rest position, ``R_0j + x_0j`` while contact
``j`` is stuck in every sample cell (which leaves every balance with a slipping contact
unchanged), so the Jacobian stays regular and the answer is the one reached from rest.

Output. Per DOF the harmonics of ``x_i`` and of its absolute acceleration
``x_i'' + r_i eta''`` (rms and peak from the samples, with the sampled friction force,
so the jumps are kept), per contact its ``g``, ``f``, stick intervals, events and
:class:`~hbfric.solution.Topology` (the 1-DOF's reading of the samples, contact by
contact), per wheel ``dQ``; the solution's own scalar fields describe the first contact,
the primary DOF and the first wheel.

Stability. The contacts' events are merged into the phases of the structure (a mode per
interval, the state at its start from the balanced series of every DOF) and go through
the exact N-DOF monodromy (:mod:`hbfric.timedomain.mdof.monodromy`: closed-form
transitions, saltation at every event; :func:`floquet_of_structure_dlft`), as the 1-DOF
DLFT's events go through the 1-DOF one. The multipliers carry the error of the DLFT's
event instants (on ``y25-2dof`` at H = 25: ``max |lambda|`` within 1.3e-4 of the exact
orbit's in pure slip, 3e-2 in stick-slip; ``benchmarks/mdof_hb.py``).

Accuracy. As the 1-DOF DLFT: about ``1/H`` in pure sliding (``y25-2dof``, 6 Hz, 4 mm:
the first harmonic of ``g`` within 5.4e-3 at H = 7, 1.5e-3 at H = 25, 5.8e-4 at H = 50
of the exact time domain), in stick-slip limited by the smeared transitions (566 um:
2.6e-2 at H = 25, the stick fraction within 0.02); asserted in
``tests/harmonic_balance/mdof/test_crosscheck.py``.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field, replace
from types import SimpleNamespace
from typing import NamedTuple

import numpy as np

from ... import fourier
from ...errors import SolverError, ValidationError
from ...model import Track
from ...solution import (TWO_PI, ContactResponse, DofResponse, EventKind, Method, PeriodicSolution, Phase, Status,
                         StructureResponse, WheelResponse)
from ...stability import STABILITY_MARGIN, Floquet
from ...structure import Forcing, Receptance, Structure
from ...timedomain.mdof.monodromy import MonodromyBuilder
from .. import dlft as _dlft1
from ..dlft import DLFTOptions, default_epsilon, default_samples

__all__ = ["StructureDLFTDetail", "StructureSystem", "floquet_of_structure_dlft", "solve_structure_dlft",
           "holding_ratio"]

#: what :attr:`PeriodicSolution.residual` of the N-DOF DLFT measures
RESIDUAL_NORM = ("max-norm of the harmonic balance R_n = L_n x_n - gamma_n + Lambda_n of every contact "
                 "(non-dimensional, units of each contact's mu_s N)")

#: the harmonic counts of the globalisation ladder (as the 1-DOF DLFT's)
LADDER = (1, 3, 7, 15, 25, 50, 100)

#: samples per primary period of the locked-state test (as the 1-DOF's)
HOLD_SAMPLES = 4096


# ----------------------------------------------------------------------------------
# the casadi graph
# ----------------------------------------------------------------------------------
def _step_m(m: int, velocity: bool):
    """The 1-DOF step function (:func:`hbfric.harmonic_balance.dlft._step_sx`) applied to
    ``m`` contacts at once: inputs ``(state 4 x m, p m x 1, lu m x 1, r m x 1, eps)``,
    outputs ``(state' 4 x m, out 7 x m)``."""
    import casadi as ca

    step = _dlft1._step_sx(velocity)
    st = ca.SX.sym("state", 4, m)
    pm = ca.SX.sym("p", m)
    um = ca.SX.sym("lu", m)
    r = ca.SX.sym("r", m)
    eps = ca.SX.sym("eps")
    cols_s, cols_o = [], []
    for j in range(m):
        s_new, out = step(st[:, j], pm[j], um[j], r[j], eps)
        cols_s.append(s_new)
        cols_o.append(out)
    return ca.Function("dlft_step_m", [st, pm, um, r, eps], [ca.horzcat(*cols_s), ca.horzcat(*cols_o)])


@functools.lru_cache(maxsize=32)
def _compiled(H: int, N: int, m: int, passes: int, velocity: bool, subsample: bool):
    """casadi Functions ``(z, Gam, P) -> (R, J)``, ``-> R``, ``-> details`` of the
    ``m``-contact balance (cached), and the build time (s).

    ``z`` and ``Gam`` are ``m (2 H + 1)`` long, contact-major (contact ``j``'s real
    layout in ``[j (2H+1), (j+1)(2H+1))``); ``P = [eps, r_1..r_m, vec(L)]`` with ``L``
    the real ``m (2H+1)`` square matrix of the linear part (column-major)."""
    import casadi as ca

    t0 = time.perf_counter()
    nh = 2 * H + 1
    nz = m * nh
    step = _step_m(m, velocity).mapaccum("dlft_pass_m", N)
    _, E, D, D1 = _dlft1._bases(H, N)
    z = ca.MX.sym("z", nz)
    Gam = ca.MX.sym("Gam", nz)
    P = ca.MX.sym("P", 1 + m + nz * nz)
    eps = P[0]
    r = P[1:1 + m]
    L = ca.reshape(P[1 + m:], nz, nz)
    Lz = ca.mtimes(L, z)
    Zm = ca.reshape(z, nh, m)
    xs = ca.mtimes(ca.DM(E), Zm).T  # m x N
    lus = ca.mtimes(ca.DM(E), ca.reshape(Gam - Lz, nh, m)).T
    pred = ca.mtimes(ca.DM(E @ D1), Zm).T if velocity else xs
    state = ca.vertcat(ca.DM.zeros(1, m), xs[:, 0].T, ca.fmin(ca.fmax(lus[:, 0].T, -1.0), 1.0), ca.DM.zeros(1, m))
    ends = []
    out = None
    starts, stss = [], []
    for _ in range(passes):
        starts.append(state)
        sts, out = step(state, pred, lus, r, eps)
        stss.append(sts)
        state = sts[:, -m:]
        ends.append(state)

    def row(i):  # output row i as m x N (sample k of contact j at (j, k))
        return ca.reshape(out[i, :], m, N)

    lam, alt, frac, stw = row(0), row(1), row(2), row(3)
    if subsample:

        def shift(v):  # the value computed at sample k+1 for cell k
            return ca.horzcat(v[:, 1:], v[:, 0])

        p_alt, p_frac, p_stw = shift(row(4)), shift(row(5)), shift(row(6))
        has = p_frac > 0
        alt = alt + has * (p_alt - alt)
        frac = frac + has * (p_frac - frac)
        stw = stw + p_stw
    else:
        alt, frac = lam, 0.0 * frac
        stw = stw > 0.5
    if passes > 1:
        mism = ca.sum2(ca.fabs(ends[-1][0, :] - ends[-2][0, :]) + ca.fabs(ends[-1][1, :] - ends[-2][1, :]))
    else:
        mism = ca.MX(0.0)
    lq = lam + frac * (alt - lam)  # m x N
    Lam = ca.reshape(ca.mtimes(ca.DM(D), lq.T), nz, 1)
    # a contact stuck in every cell: its balance does not depend on its mean position
    # (any stuck position balances); pin that mean to the rest position (zero)
    pins = []
    for j in range(m):
        allstuck = ca.mmin(stw[j, :]) >= 1.0 - 1e-12
        pins.append(ca.vertcat(allstuck * z[j * nh], ca.MX.zeros(nh - 1, 1)))
    R = Lz + Lam - Gam + ca.vertcat(*pins)
    J = ca.jacobian(R, z)
    ad = ca.Function("dlft_m_rj", [z, Gam, P], [R, J])
    res = ca.Function("dlft_m_r", [z, Gam, P], [R])
    detail = ca.Function("dlft_m_detail", [z, Gam, P], [lam, alt, frac, stw, mism])
    fun = ad
    if velocity and passes > 1:
        # the local derivatives of the last sweep, sample by sample (module docstring,
        # Jacobian): the state before each sample, the step's Jacobians there
        dstep = _dstep(velocity).map(m * N)
        before = ca.horzcat(starts[-1], stss[-1][:, :-m])
        flat = lambda v: ca.reshape(v, 1, m * N)  # noqa: E731 -- (j, k) -> column k m + j
        rr = ca.repmat(r.T, 1, N)
        A, Bst, Cin = dstep(before, flat(pred), flat(lus), rr, eps)
        # the sample before the first: the last of the previous sweep
        d1 = _dstep(velocity).map(m)
        prev_state = stss[-2][:, -2 * m:-m] if N > 1 else starts[-2]
        _, _, Cin0 = d1(prev_state, pred[:, -1].T, lus[:, -1].T, r.T, eps)
        allst = ca.vertcat(*[ca.mmin(stw[j, :]) >= 1.0 - 1e-12 for j in range(m)])
        local = ca.Function("dlft_m_local", [z, Gam, P],
                            [R, row(0), row(1), row(2), row(4), row(5), A, Bst, Cin, Cin0, allst])
        fun = _BandedJacobian(local, H, N, m, subsample)

    @functools.cache
    def full():
        # R with its Jacobians in z and in the parameters, built on first use (continuation)
        return ca.Function("dlft_m_full", [z, Gam, P], [R, J, ca.jacobian(R, P), ca.jacobian(R, Gam)])

    return (fun, res, detail, full, ad), time.perf_counter() - t0


@functools.lru_cache(maxsize=2)
def _dstep(velocity: bool):
    """The local Jacobians of one sample of the 1-DOF step (SX): inputs as the step's,
    outputs ``d out / d (p, lu)`` (7 x 2), ``d out / d state`` (7 x 4) and
    ``d state' / d (p, lu)`` (4 x 2)."""
    import casadi as ca

    step = _dlft1._step_sx(velocity)
    st = ca.SX.sym("state", 4)
    pm = ca.SX.sym("p")
    um = ca.SX.sym("lu")
    r = ca.SX.sym("r")
    eps = ca.SX.sym("eps")
    s_new, out = step(st, pm, um, r, eps)
    pu = ca.vertcat(pm, um)
    return ca.Function("dlft_dstep", [st, pm, um, r, eps],
                       [ca.jacobian(out, pu), ca.jacobian(out, st), ca.jacobian(s_new, pu)])


class _BandedJacobian:
    """``(z, Gam, P) -> (R, dR/dz)`` with the Jacobian assembled from the local
    derivatives of the sampled law (velocity level).

    At velocity level the corrected force of cell ``k`` depends on the prediction's
    inputs ``(x', f_lin)`` at samples ``k - 1``, ``k`` and ``k + 1`` only: in stick the
    force is the prediction itself, in slip a constant, the breakaway fraction reads the
    last stuck force and the prediction, the stick-onset fraction the last slip margin
    (the state carried between samples that enters the force: the previous force and
    margin, each a function of the previous sample's inputs; the mode's derivative is
    zero). So ``d lambda / d (x', f_lin)`` is a cyclic band of width 3 per contact, and::

        dR/dz = L + D (B_p E D1 - B_u E L) (+ the pin of a contact stuck in every cell)

    with ``B_p``, ``B_u`` the bands. It is the derivative casadi's forward AD of the
    whole graph gives (asserted to rounding in the tests), at ``O(m N H)`` per band
    instead of ``m (2 H + 1)`` sweeps of the graph.
    """

    def __init__(self, local, H: int, N: int, m: int, subsample: bool):
        self.local, self.H, self.N, self.m, self.subsample = local, H, N, m, subsample
        _, E, D, D1 = _dlft1._bases(H, N)
        self.E, self.D, self.ED1 = E, D, E @ D1

    def __call__(self, z, Gam, P):
        H, N, m = self.H, self.N, self.m
        nh = 2 * H + 1
        nz = m * nh
        R, lam, alt, frac, o4, o5, A, Bst, Cin, Cin0, allst = self.local(z, Gam, P)
        R = np.asarray(R, float)
        lam, alt, frac, o4, o5 = (np.asarray(v, float).reshape(m, N) for v in (lam, alt, frac, o4, o5))
        # (o, k, j, i): output o at sample k of contact j, input i (0: x', 1: f_lin)
        A = np.asarray(A, float).reshape(7, N, m, 2)
        Bst = np.asarray(Bst, float).reshape(7, N, m, 4)
        Cin = np.asarray(Cin, float).reshape(4, N, m, 2)
        Cin0 = np.asarray(Cin0, float).reshape(4, m, 2)
        Cprev = np.concatenate([Cin0[:, None], Cin[:, :-1]], axis=1)  # the state's inputs: sample k - 1
        dcur = A  # w.r.t. the inputs of sample k
        dprev = np.einsum("oksj,skji->okji", Bst.transpose(0, 1, 3, 2), Cprev.transpose(0, 1, 2, 3))
        # lq_k = lam_k + frac'_k (alt'_k - lam_k); coefficients on samples k-1, k, k+1
        lamT, altT, fracT = lam.T, alt.T, frac.T  # (k, j)
        cprev = np.zeros((N, m, 2))
        ccur = np.zeros((N, m, 2))
        cnext = np.zeros((N, m, 2))
        if self.subsample:
            o4n, o5n = np.roll(o4.T, -1, axis=0), np.roll(o5.T, -1, axis=0)
            has = o5n > 0
            fp = np.where(has, o5n, fracT)
            ap = np.where(has, o4n, altT)
            w_lam = (1.0 - fp)[..., None]
            cprev += w_lam * dprev[0]
            ccur += w_lam * dcur[0]
            own_alt = (~has)[..., None] * fracT[..., None]
            own_frac = (~has)[..., None] * (altT - lamT)[..., None]
            cprev += own_alt * dprev[1] + own_frac * dprev[2]
            ccur += own_alt * dcur[1] + own_frac * dcur[2]
            nxt_alt = has[..., None] * o5n[..., None]
            nxt_frac = has[..., None] * (ap - lamT)[..., None]
            d4p, d4c = np.roll(dprev[4], -1, axis=0), np.roll(dcur[4], -1, axis=0)
            d5p, d5c = np.roll(dprev[5], -1, axis=0), np.roll(dcur[5], -1, axis=0)
            ccur += nxt_alt * d4p + nxt_frac * d5p
            cnext += nxt_alt * d4c + nxt_frac * d5c
        else:
            cprev += dprev[0]
            ccur += dcur[0]
        allst = np.asarray(allst, float).ravel()
        Lm = np.asarray(P[1 + m:], float).reshape(nz, nz, order="F")
        J = Lm.copy()
        for j in range(m):
            rows = slice(j * nh, (j + 1) * nh)
            Ylu = -(self.E @ Lm[rows])  # d f_lin_j(tau_k) / dz, (N, nz)
            dlq = np.zeros((N, nz))
            blk = dlq[:, rows]
            for c, off in ((cprev, -1), (ccur, 0), (cnext, 1)):
                if not np.any(c[:, j]):
                    continue
                blk += c[:, j, 0:1] * np.roll(self.ED1, -off, axis=0)
                dlq += c[:, j, 1:2] * np.roll(Ylu, -off, axis=0)
            J[rows] += self.D @ dlq
            if allst[j] > 0.5:
                J[j * nh, j * nh] += 1.0
        return R, J


def _graph(H: int, N: int, m: int, passes: int, velocity: bool, subsample: bool):
    """:func:`_compiled` and the seconds spent building it now (0 when cached)."""
    misses = _compiled.cache_info().misses
    funs, bt = _compiled(H, N, m, passes, velocity, subsample)
    return funs, (bt if _compiled.cache_info().misses > misses else 0.0)


# ----------------------------------------------------------------------------------
# the linear part at one frequency
# ----------------------------------------------------------------------------------
def _orders(track: Track) -> tuple:
    """The order ``p = omega_c / omega_1`` of every track component (integers)."""
    w1 = track.primary.omega
    out = []
    for c in track.components:
        p = c.omega / w1
        if abs(p - round(p)) > 1e-9 * max(1.0, p) or round(p) < 1:
            raise ValidationError("track", track.as_list(), "every component's frequency must be an integer "
                                  "multiple of the primary's (a periodic excitation)")
        out.append(int(round(p)))
    return tuple(out)


class StructureSystem:
    """The condensed linear part of a structure under one track, up to harmonic ``H``.

    Attributes (non-dimensional, module docstring)
    ----------
    omega : float
        Primary angular frequency (rad/s).
    G : ndarray complex (H+1, m, m)
        ``G(n omega)`` (m/N), ``G[0] = G(0)``.
    glin : ndarray complex (H+1, m)
        ``g_lin(n omega)`` (m).
    P, S, Eta : ndarray complex (H+1, n), (H+1, m), (H+1,)
        Load, contact inputs and track ``eta`` per harmonic of ``omega``.
    Y : ndarray complex (H+1, n_wheels)
        ``eta(t - d_wheel)`` per harmonic.
    force_scale, lock_zone : ndarray (m,)
        ``mu_s_j N_j`` (N) and ``z_l_j = mu_s_j N_j G_jj(0)`` (m).
    L : ndarray complex (H+1, m, m)
        ``L_n = F^{-1} G_n^{-1} Z``.
    gamma : ndarray complex (H+1, m)
        ``F^{-1} G_n^{-1} g_lin,n``.
    """

    def __init__(self, structure: Structure, track: Track, H: int, receptance: Receptance | None = None):
        self.structure = structure
        self.track = track
        self.H = int(H)
        self.receptance = receptance or Receptance(structure)
        self.orders = _orders(track)
        if max(self.orders) > self.H:
            raise ValidationError("harmonics", self.H, f"must be >= the highest excitation order {max(self.orders)}")
        fc = Forcing.of(structure, track)
        n, m = structure.n_dofs, structure.n_contacts
        nw = len(structure.wheels)
        Hh = self.H + 1
        self.omega = track.primary.omega
        self.P = np.zeros((Hh, n), complex)
        self.S = np.zeros((Hh, m), complex)
        self.Y = np.zeros((Hh, nw), complex)
        self.Eta = np.zeros(Hh, complex)
        for k, p in enumerate(self.orders):
            self.P[p] += fc.P[k]
            self.S[p] += fc.S[k]
            self.Y[p] += fc.Y[k]
            self.Eta[p] += fc.E[k]
        rec = self.receptance
        self.G = np.zeros((Hh, m, m), complex)
        self.glin = np.zeros((Hh, m), complex)
        self.G[0] = rec.static_contact
        h = 0
        try:
            for h in range(1, Hh):
                w = h * self.omega
                self.G[h] = rec.contact(w)
                if np.any(self.P[h]) or np.any(self.S[h]):
                    self.glin[h] = rec.contact_linear(w, self.P[h], self.S[h])
            Ginv = np.linalg.inv(self.G)
        except np.linalg.LinAlgError:
            Ginv = None
        if Ginv is None or not (np.all(np.isfinite(self.G)) and np.all(np.isfinite(Ginv))):
            raise SolverError("singular", f"the linear part of {structure.name!r} is singular near harmonic "
                              f"{h} of {track.primary.freq_hz:.6g} Hz (an undamped resonance of the structure, "
                              "or contacts that cannot move): no harmonic balance there")
        self.force_scale = structure.static_friction
        self.lock_zone = self.force_scale * np.real(np.diag(self.G[0]))
        self.r = structure.mu_k / structure.mu_s
        self.L = Ginv * (self.lock_zone[None, None, :] / self.force_scale[None, :, None])
        self.gamma = np.einsum("hij,hj->hi", Ginv, self.glin) / self.force_scale[None, :]

    @property
    def m(self) -> int:
        return self.structure.n_contacts

    def real_matrix(self) -> np.ndarray:
        """``L`` as the real square matrix acting on the contact-major real layout."""
        m, H = self.m, self.H
        nh = 2 * H + 1
        out = np.zeros((m * nh, m * nh))
        for i in range(m):
            for j in range(m):
                blk = out[i * nh:(i + 1) * nh, j * nh:(j + 1) * nh]
                blk[0, 0] = self.L[0, i, j].real
                Lr, Li = self.L[1:, i, j].real, self.L[1:, i, j].imag
                a, b = np.arange(1, nh, 2), np.arange(2, nh, 2)
                blk[a, a] = Lr
                blk[a, b] = Li
                blk[b, a] = -Li
                blk[b, b] = Lr
        return out

    def gamma_real(self) -> np.ndarray:
        """``gamma`` in the contact-major real layout."""
        return np.concatenate([fourier.to_real(self.gamma[:, j]) for j in range(self.m)])

    def parameters(self, epsilon: float) -> np.ndarray:
        """``P = [eps, r_1..r_m, vec(L)]`` of the casadi graph (column-major ``L``)."""
        return np.concatenate(([float(epsilon)], self.r, self.real_matrix().ravel(order="F")))

    def holding_ratio(self) -> float:
        """``max_j max_t |f_j(t)| / (mu_s_j N_j)`` of the structure with every contact stuck
        at rest (``f_n = G_n^{-1} g_lin,n``), on :data:`HOLD_SAMPLES` samples per
        primary period: nothing slips while it is ``<= 1``."""
        tau = np.linspace(0.0, TWO_PI, HOLD_SAMPLES * max(self.orders), endpoint=False)
        best = 0.0
        for j in range(self.m):
            best = max(best, float(np.max(np.abs(fourier.evaluate(self.gamma[:, j], 1.0, tau)))))
        return best


def holding_ratio(structure: Structure, track: Track) -> float:
    """:meth:`StructureSystem.holding_ratio` of ``structure`` under ``track``."""
    return StructureSystem(structure, track, max(_orders(track))).holding_ratio()


# ----------------------------------------------------------------------------------
# options, detail
# ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class StructureDLFTDetail:
    """The DLFT's own data of an N-DOF solution (:attr:`PeriodicSolution.detail`).

    Attributes
    ----------
    structure, track, options : the inputs (``options`` a :class:`DLFTOptions`)
    z : ndarray
        The unknowns: per contact the real layout of ``g_j / z_l_j`` (contact-major).
    system : StructureSystem
    tau : ndarray (N,)
        Sample phases (rad).
    f, f_alt, frac, stick : ndarray (m, N)
        Per contact and sample the corrected force (units of ``mu_s N``), the other
        force of a split cell, its fraction and the cell's stick weight.
    x_harmonics : ndarray complex (H+1, n)
        Every DOF (m).
    periodic : bool
    build_time_s : float
    """

    structure: Structure
    track: Track
    options: DLFTOptions
    z: np.ndarray
    system: StructureSystem = field(repr=False)
    tau: np.ndarray = field(repr=False)
    f: np.ndarray = field(repr=False)
    f_alt: np.ndarray = field(repr=False)
    frac: np.ndarray = field(repr=False)
    stick: np.ndarray = field(repr=False)
    x_harmonics: np.ndarray = field(repr=False)
    periodic: bool = True
    build_time_s: float = 0.0

    @property
    def force(self) -> np.ndarray:
        """Cell-averaged force per contact and sample (units of ``mu_s N``)."""
        return self.f + self.frac * (self.f_alt - self.f)

    def evaluate(self, t):
        """The orbit at times ``t`` (s): ``x`` (n DOFs, from the series), ``g``, ``f`` per
        contact (``f`` the cell-averaged force of the sample cell containing ``t``), and
        per contact ``phase`` (0 in a stuck cell, else the sign of the force).

        Returns
        -------
        dict of arrays: ``t``, ``x`` (len(t), n), ``g`` and ``f`` (len(t), m), ``phase``,
        and the 1-DOF keys of the first contact ``u`` (its ``g``) and ``F``.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        w = self.system.omega
        N = len(self.tau)
        cell = np.rint(((w * t) % TWO_PI) / (TWO_PI / N)).astype(int) % N
        ph = np.exp(1j * np.outer(t, np.arange(self.x_harmonics.shape[0]) * w))
        x = np.real(ph @ self.x_harmonics)
        g = np.real(ph @ _contact_harmonics(self.z, self.system))
        f = (self.force[:, cell] * self.system.force_scale[:, None]).T
        phase = np.where(self.stick[:, cell] > 0.5, 0, np.where(self.f[:, cell] >= 0, 1, -1)).T.astype(int)
        return {"t": t, "x": x, "g": g, "f": f, "phase": phase, "u": g[:, 0], "F": f[:, 0]}


def _contact_harmonics(z, system: StructureSystem) -> np.ndarray:
    """``g_j`` harmonics (m), shape (H+1, m), from the contact-major unknowns."""
    nh = 2 * system.H + 1
    return np.stack([fourier.from_real(z[j * nh:(j + 1) * nh]) * system.lock_zone[j] for j in range(system.m)],
                    axis=1)


def _unknowns(gh, system: StructureSystem, H: int) -> np.ndarray:
    """The contact-major real unknowns of ``g`` harmonics (m, shape (H'+1, m)), cut or
    padded to ``H``."""
    gh = np.asarray(gh, complex)
    out = []
    for j in range(system.m):
        X = np.zeros(H + 1, complex)
        k = min(H + 1, gh.shape[0])
        X[:k] = gh[:k, j] / system.lock_zone[j]
        out.append(fourier.to_real(X))
    return np.concatenate(out)


# ----------------------------------------------------------------------------------
# guess
# ----------------------------------------------------------------------------------
def _equivalent_guess(system: StructureSystem):
    """First-harmonic guess of the contact motion by equivalent linearisation: a
    contact sliding with first harmonic ``X_j`` carries the first harmonic
    ``(4 / pi) mu_k N i X_j / |X_j|`` of its square-wave force (the describing function
    of Coulomb friction), so ``(I + G_1 D(X)) X = g_lin,1`` with
    ``D = diag(i 4 mu_k_j N_j / (pi |X_j|))``, solved by a damped fixed point (40
    iterations). A contact whose amplitude falls below a tenth of its lock zone is
    given that amplitude (stick-slip expected there).
    """
    G1, g1 = system.G[1], system.glin[1]
    m = system.m
    fk = system.force_scale * system.r
    X = g1.copy()
    floor = 0.1 * system.lock_zone
    for _ in range(40):
        a = np.maximum(np.abs(X), floor)
        Dm = np.diag(1j * 4.0 * fk / (math.pi * a))
        try:
            Xn = np.linalg.solve(np.eye(m) + G1 @ Dm, g1)
        except np.linalg.LinAlgError:
            break
        X = 0.5 * (X + Xn)
    gh = np.zeros((system.H + 1, m), complex)
    gh[1] = X
    return gh, "equivalent linearisation of every contact (first harmonic)"


def _guess_vector(guess, system: StructureSystem, H: int) -> np.ndarray:
    """Initial unknowns from a user guess: a :class:`PeriodicSolution` with ``response``
    (its contacts' ``g_harmonics``), a complex array ``(H'+1, m)`` of ``g`` harmonics (m)
    (for one contact also ``(H'+1,)``), or a real vector of the ``m (2 H + 1)``
    non-dimensional unknowns."""
    m = system.m
    resp = getattr(guess, "response", None)
    if resp is not None:
        gh = np.stack([c.g_harmonics for c in resp.contacts], axis=1)
        if gh.shape[1] != m:
            raise ValidationError("guess", "(solution)", f"must be a solution of a structure with {m} contacts")
        return _unknowns(gh, system, H)
    if hasattr(guess, "u_harmonics") and m == 1:
        return _unknowns(np.asarray(guess.u_harmonics, complex)[:, None], system, H)
    g = np.asarray(guess)
    if np.iscomplexobj(g):
        if g.ndim == 1 and m == 1:
            g = g[:, None]
        if g.ndim != 2 or g.shape[1] != m or not np.all(np.isfinite(g)):
            raise ValidationError("guess", f"array of shape {g.shape}", f"a complex guess must be finite "
                                  f"g harmonics of shape (H + 1, {m})")
        return _unknowns(g, system, H)
    if g.ndim != 1 or g.size != m * (2 * H + 1) or not np.all(np.isfinite(g)):
        raise ValidationError("guess", f"array of shape {g.shape}", "must be a structure solution, complex g "
                              f"harmonics (H + 1, {m}) or a finite real vector of m (2 H + 1) = "
                              f"{m * (2 * H + 1)} entries")
    return g.astype(float)


# ----------------------------------------------------------------------------------
# solve
# ----------------------------------------------------------------------------------
def _solve_retry(funs, z0, Gam, sysP, tol, max_iter):
    """The 1-DOF solver (:func:`hbfric.harmonic_balance.dlft._solve`: Powell hybrid with
    the exact Jacobian, polishing Newton steps); on failure, a solve at ``4 eps`` and
    back to ``eps`` from there."""
    z, nr, its, ok, why = _dlft1._solve(funs, z0, Gam, sysP, tol, max_iter)
    if ok:
        return z, nr, its, ok, why
    P4 = np.array(sysP, dtype=float)
    P4[0] *= 4.0
    z4, _, its4, ok4, _ = _dlft1._solve(funs, z0, Gam, P4, tol, max_iter)
    its += its4
    if ok4:
        z5, nr5, its5, ok5, why5 = _dlft1._solve(funs, z4, Gam, sysP, tol, max_iter)
        its += its5
        if ok5 or nr5 < nr:
            return z5, nr5, its, ok5, why5 + " (via 4 eps)"
    return z, nr, its, ok, why


def _check(structure, track, options):
    opts = DLFTOptions() if options is None else options
    if not isinstance(opts, DLFTOptions):
        raise ValidationError("options", options, "must be a DLFTOptions")
    if not isinstance(structure, Structure):
        raise ValidationError("structure", structure, "must be an hbfric.structure.Structure")
    if not isinstance(track, Track):
        raise ValidationError("track", track, "must be an hbfric.Track")
    if track.is_flat:
        raise ValidationError("track", "flat", "a periodic solution needs a track irregularity")
    return opts


def solve_structure_dlft(structure: Structure, track: Track, options: DLFTOptions | None = None, *, guess=None,
                         receptance: Receptance | None = None, stability: bool = True) -> PeriodicSolution:
    """Periodic steady state of a multi-DOF structure by the DLFT on its contacts.

    Solves ``R_n = L_n x_n - gamma_n + Lambda_n = 0``, ``n = 0..H``, for the harmonics
    of the contact coordinates (module docstring), then reconstructs every DOF.

    Parameters
    ----------
    structure : Structure
    track : Track
        A primary harmonic plus optional components at integer multiples of it
        (orders ``<= H``).
    options : DLFTOptions, optional
        The 1-DOF DLFT's options (``harmonics``, ``samples``, ``epsilon``,
        ``formulation``, ``subsample``, ``passes``, ``tol``, ``max_iter``), meaning the
        same per contact.
    guess : optional
        A previous solution of the structure, complex ``g`` harmonics (m, shape
        ``(H' + 1, m)``) or the real non-dimensional unknowns; default the equivalent
        linearisation (:func:`_equivalent_guess`).
    receptance : Receptance, optional
        The structure's receptances, when the caller holds them (built otherwise).
    stability : bool
        Compute the Floquet multipliers (:func:`floquet_of_structure_dlft`; their cost
        grows with the DOF count: one matrix exponential of size 2n per phase).

    Returns
    -------
    PeriodicSolution
        ``method`` DLFT, ``response`` filled (every DOF, contact, wheel), ``detail`` a
        :class:`StructureDLFTDetail`, ``floquet`` from the exact N-DOF monodromy along
        the DLFT's events when asked for (:func:`floquet_of_structure_dlft`).
        Non-convergence is a status (NOT_CONVERGED) with the residual reached; a
        correction that does not repeat over its last two sweeps is INCONSISTENT.

    Raises
    ------
    ValidationError
        On bad input (``structure``, ``track``, ``options``, ``harmonics``, ``guess``).
    SolverError
        When the linear part is singular at a harmonic (an undamped resonance of the
        structure exactly at ``n omega``): the balance cannot be written there.
    """
    opts = _check(structure, track, options)
    H, N = opts.harmonics, opts.n_samples
    t0 = time.perf_counter()
    system = StructureSystem(structure, track, H, receptance)
    m = system.m
    nh = 2 * H + 1
    velocity = opts.formulation == "velocity"
    if system.holding_ratio() <= 1.0 + 1e-12:
        z = np.zeros(m * nh)
        gam = system.gamma_real()
        _, E, _, _ = _dlft1._bases(H, N)
        f = np.stack([E @ gam[j * nh:(j + 1) * nh] for j in range(m)])
        sol = _finish(system, opts, z, f, f, np.zeros_like(f), np.ones_like(f), 0.0, _dlft1._Count(),
                      Status.CONVERGED, True, "locked: the holding force never reaches mu_s N at any contact "
                      "(every contact stuck at rest)", time.perf_counter() - t0, 0.0, locked=True)
        return _with_floquet(sol) if stability else sol
    how = "user guess"
    if guess is None:
        gh0, how = _equivalent_guess(system)
        z0 = _unknowns(gh0, system, H)
    else:
        z0 = _guess_vector(guess, system, H)
    funs, bt = _graph(H, N, m, int(opts.passes), velocity, bool(opts.subsample))
    P = system.parameters(opts.epsilon)
    Gam = system.gamma_real()
    eps_rule = opts.epsilon == default_epsilon(H)
    direct = guess is not None or H <= 25
    if direct:
        z, res, its, ok, why = _solve_retry(funs, z0, Gam, P, opts.tol, opts.max_iter)
    else:
        z, res, its, ok, why = z0, math.inf, _dlft1._Count(), False, "skipped"
    if not ok and H > 1:
        # globalisation: the 1-DOF's ladder of harmonic counts, each rung's solution
        # the next rung's guess
        zr, total, rungs = z0, its, []
        ladder = [h for h in LADDER if h < H and h >= max(system.orders)] + [H]
        Hr_prev = H
        for Hr in ladder:
            sys_r = system if Hr == H else StructureSystem(structure, track, Hr, system.receptance)
            zg = _unknowns(_contact_harmonics(zr, _cut(system, Hr_prev)), sys_r, Hr)
            Nr = N if Hr == H else default_samples(Hr)
            fr, btr = _graph(Hr, Nr, m, int(opts.passes), velocity, bool(opts.subsample))
            bt += btr
            Pr = sys_r.parameters(default_epsilon(Hr) if eps_rule else opts.epsilon)
            zs, rs, it_r, ok_r, _ = _solve_retry(fr, zg, sys_r.gamma_real(), Pr, opts.tol, opts.max_iter)
            total += it_r
            rungs.append(f"H={Hr}:{'ok' if ok_r else 'failed'}")
            if ok_r:
                zr, Hr_prev = zs, Hr
            if Hr == H:
                z, res, ok = zs, rs, ok_r
        its = total
        tag = "converged" if ok else f"not converged: residual {res:.3g} > tol {opts.tol:.3g}"
        why = (f"{tag} after climbing the harmonic ladder ({', '.join(rungs)}; "
               f"{'direct solve failed' if direct else 'no direct solve for H > 25 from the guess'})")
    lam, alt, frac, stw, mism = [np.asarray(v, dtype=float) for v in funs[2](z, Gam, P)]
    elapsed = time.perf_counter() - t0
    periodic = float(mism.ravel()[0]) <= 1e-9 * max(1.0, float(np.max(np.abs(z))))
    status = Status.CONVERGED if ok else Status.NOT_CONVERGED
    if ok and not periodic:
        why = "converged, but the stick/slip correction is not periodic (a contact that never slips?)"
    why = f"{why}; initial guess: {how}"
    sol = _finish(system, opts, z, lam, alt, frac, stw, res, its, status, periodic, why, elapsed, bt)
    return _with_floquet(sol) if stability else sol


def _with_floquet(sol: PeriodicSolution) -> PeriodicSolution:
    fl = floquet_of_structure_dlft(sol)
    return sol if fl is None else replace(sol, floquet=fl)


class _cut:
    """The lock zones and size of a system seen at another harmonic count (for
    :func:`_contact_harmonics` of a ladder rung)."""

    def __init__(self, system: StructureSystem, H: int):
        self.H, self.m, self.lock_zone = H, system.m, system.lock_zone


# ----------------------------------------------------------------------------------
# the record
# ----------------------------------------------------------------------------------
def _samples(X, N: int, derivative: int = 0, omega: float = 1.0) -> np.ndarray:
    """``d^k/dtau^k Re sum_n X_n e^{i n tau}`` (times ``omega^k``) on ``N`` phases
    ``2 pi k / N`` by FFT; ``X`` of shape (H+1, ...) -> (N, ...)."""
    X = np.asarray(X, complex)
    n = np.arange(X.shape[0]).reshape((-1,) + (1,) * (X.ndim - 1))
    Xd = X * (1j * n * omega) ** derivative
    Y = np.zeros((N // 2 + 1,) + X.shape[1:], complex)
    k = min(X.shape[0], N // 2 + 1)
    Y[:k] = Xd[:k] * 0.5
    Y[0] = Xd[0]
    return np.fft.irfft(Y, n=N, axis=0) * N


def _split_forces(lam, alt, frac):
    """Two force patterns per cell and the weight of the second, for the rms:
    ``phi = max_j frac_j`` and ``f_b = lam + (frac / phi)(alt - lam)``, which keeps every
    contact's cell average (exact when one contact splits the cell; for one contact
    ``f_b = alt``, the 1-DOF's rule). The peaks are taken over ``lam`` and ``alt``
    (the force at a breakaway instant, the static limit, even when the cell is not
    split), as the 1-DOF's."""
    phi = np.max(frac, axis=0)
    safe = np.where(phi > 0, phi, 1.0)
    fb = lam + (frac / safe[None, :]) * (alt - lam)
    return phi, fb


def _finish(system: StructureSystem, opts, z, lam, alt, frac, stw, res, count, status, periodic, why, elapsed, bt,
            locked=False) -> PeriodicSolution:
    """The :class:`PeriodicSolution` of the unknowns ``z`` with their samples (module
    docstring, Output)."""
    st = system.structure
    tr = system.track
    H, N = opts.harmonics, opts.n_samples
    m, n = system.m, st.n_dofs
    nh = 2 * H + 1
    w = system.omega
    Fs = system.force_scale
    _, E, D, D1 = _dlft1._bases(H, N)
    lam, alt, frac, stw = (np.asarray(a, float).reshape(m, N) for a in (lam, alt, frac, stw))
    lq = lam + frac * (alt - lam)
    gh = _contact_harmonics(z, system)  # (H+1, m), m
    fh = np.stack([fourier.from_real(D @ lq[j]) for j in range(m)], axis=1) * Fs[None, :]  # N
    Wm = np.asarray(st.W)
    xh = np.zeros((H + 1, n), complex)
    rec = system.receptance
    xh[0] = np.linalg.solve(np.asarray(st.stiffness), system.P[0].real - Wm @ fh[0].real)
    loads = system.P[1:] - fh[1:] @ Wm.T
    for h in range(1, H + 1):
        xh[h] = rec.solve(h * w, loads[h - 1])
    # absolute accelerations per harmonic
    nn = np.arange(H + 1)
    r_in = np.zeros(n) if st.inertial is None else np.asarray(st.inertial)
    eta_h = system.Eta
    acc_h = (-(nn * w) ** 2)[:, None] * (xh + eta_h[:, None] * r_in[None, :])
    # samples: smooth series for x and x', the sampled force for the accelerations
    xs = _samples(xh, N)  # (N, n)
    vs = _samples(xh, N, 1, w)
    eta_dd = _samples(eta_h, N, 2, w)
    ps = _samples(system.P, N)  # (N, n)
    phi, fb = _split_forces(lam, alt, frac)
    fa_N = (lam * Fs[:, None]).T  # (N, m)
    fb_N = (fb * Fs[:, None]).T
    fc_N = (alt * Fs[:, None]).T  # peaks: every contact at its other force (the static limit at a breakaway)
    Kx = np.asarray(st.stiffness)
    Cx = np.asarray(st.damping)
    Mch = np.linalg.cholesky(np.asarray(st.M))

    def minv(b):  # M^-1 b for the columns of b (n, k)
        return np.linalg.solve(Mch.T, np.linalg.solve(Mch, b))

    # x'' = M^-1 (p - C x' - K x) - (M^-1 W) f: one solve for the smooth part, the
    # friction patterns through M^-1 W (n x m)
    MiW = minv(Wm)
    smooth = minv((ps - vs @ Cx.T - xs @ Kx.T).T).T + eta_dd[:, None] * r_in[None, :]
    acc_a = smooth - fa_N @ MiW.T
    acc_b = smooth - fb_N @ MiW.T
    acc_c = smooth - fc_N @ MiW.T
    fine = _samples(xh, 8 * N)
    dofs = []
    for i, name in enumerate(st.dofs):
        rms = math.sqrt(float(np.mean((1 - phi) * acc_a[:, i] ** 2 + phi * acc_b[:, i] ** 2)))
        peak = float(max(np.max(np.abs(acc_a[:, i])), np.max(np.abs(acc_c[:, i]))))
        dofs.append(DofResponse(name, xh[:, i].copy(), acc_h[:, i].copy(), float(abs(xh[1, i])) if H >= 1 else 0.0,
                                float(np.max(np.abs(fine[:, i]))), rms, peak))
    # contacts: the 1-DOF's reading of the samples, contact by contact
    gfine = _samples(gh, 8 * N)
    tau = TWO_PI * np.arange(N) / N
    contacts = []
    for j, c in enumerate(st.contacts):
        zj = z[j * nh:(j + 1) * nh]
        if locked:
            runs, label, sf = np.zeros((0, 2)), "locked", 1.0
        else:
            runs, label = _dlft1._stick_runs(stw[j], H, N)
            sf = float(np.clip(np.mean(stw[j]), 0.0, 1.0))
        view = SimpleNamespace(
            samples=SimpleNamespace(tau=tau, f=lam[j], stick=stw[j], v=E @ (D1 @ zj)),
            track=tr, model=SimpleNamespace(lock_zone=float(system.lock_zone[j])), z=zj,
            options=SimpleNamespace(harmonics=H), locked=bool(np.all(stw[j] > 0.5)), stick_runs=runs)
        segs = [] if label == "locked" else _dlft1.segments_of_dlft(view)
        topo, events = _dlft1._topology_of(segs, label, w)
        contacts.append(ContactResponse(c.name, topo, events, runs, sf, gh[:, j].copy(), fh[:, j].copy(),
                                        float(np.max(np.abs(gfine[:, j])))))
    violations = []
    if not periodic:
        violations.append("the stick/slip correction did not repeat over the last two sweeps")
    for j, cr in enumerate(contacts):
        if not locked and not cr.topology.locked and len(cr.events) < 2:
            violations.append(f"contact {cr.name!r}: the samples show no periodic stick/slip pattern")
    if status is Status.CONVERGED and violations:
        status = Status.INCONSISTENT
    # wheels
    wheels = []
    for l, wl in enumerate(st.wheels):
        kx, cx, fr = np.asarray(wl.kx), np.asarray(wl.cx), np.asarray(wl.friction)
        yh = system.Y[:, l]
        dqh = (wl.m * (-(nn * w) ** 2) * yh - (xh @ kx + (1j * nn * w) * (xh @ cx) - wl.k_track * yh
                                                - wl.c_track * (1j * nn * w) * yh + fh @ fr))
        ys = _samples(yh, N)
        yds = _samples(yh, N, 1, w)
        ydds = _samples(yh, N, 2, w)
        common = wl.m * ydds - (xs @ kx + vs @ cx - wl.k_track * ys - wl.c_track * yds)
        qa = common - fa_N @ fr
        qb = common - fb_N @ fr
        qc = common - fc_N @ fr
        rms = math.sqrt(float(np.mean((1 - phi) * qa ** 2 + phi * qb ** 2)))
        peak = float(max(np.max(np.abs(qa)), np.max(np.abs(qc))))
        wheels.append(WheelResponse(wl.name, dqh, rms, peak, peak / wl.static_load_N))
    resp = StructureResponse(tuple(dofs), tuple(contacts), tuple(wheels))
    detail = StructureDLFTDetail(st, tr, opts, np.asarray(z, float), system, tau, lam, alt, frac, stw, xh,
                                 bool(periodic), float(bt))
    c0, d0 = contacts[0], dofs[st.primary_dof]
    w0 = wheels[0] if wheels else None
    return PeriodicSolution(
        model=st, track=tr, method=Method.DLFT, status=status, message=why, period_multiple=1,
        topology=c0.topology, events=c0.events, stick_intervals=c0.stick_intervals, stick_fraction=c0.stick_fraction,
        u_harmonics=c0.g_harmonics, F_harmonics=c0.f_harmonics, acc_harmonics=d0.acc_harmonics,
        dq_harmonics=w0.dq_harmonics if w0 else np.zeros(H + 1, complex),
        u1_amplitude=float(abs(c0.g_harmonics[1])) if H >= 1 else 0.0, peak_u=c0.peak_g,
        rms_acc=d0.rms_acc, peak_acc=d0.peak_acc, rms_dq=w0.rms_dq if w0 else math.nan,
        peak_dq=w0.peak_dq if w0 else math.nan, dq_over_q0=w0.dq_over_q0 if w0 else math.nan,
        residual=float(res), residual_norm=RESIDUAL_NORM, iterations=int(count.iterations),
        evaluations=int(count.evaluations), consistent=status is Status.CONVERGED, violations=tuple(violations),
        floquet=None, solve_time_s=float(elapsed), detail=detail, response=resp)


# ----------------------------------------------------------------------------------
# stability
# ----------------------------------------------------------------------------------
class _Piece(NamedTuple):
    """One phase of the orbit for the monodromy: ``mode`` (a Phase per contact) on
    ``[t0, t1]`` (s) from ``(x0, v0)``."""

    mode: tuple
    t0: float
    t1: float
    x0: np.ndarray
    v0: np.ndarray


def pieces_of_structure_dlft(sol: PeriodicSolution) -> list:
    """The phases of the orbit a converged N-DOF DLFT solution describes, for the exact
    monodromy: every contact's events (:attr:`ContactResponse.events`, the 1-DOF's
    reading of its samples) merged in time; between two consecutive events each
    contact is stuck (after a stick) or slips in the sign of its sampled force midway
    to its next event (after a breakaway or a reversal); ``(x, x')`` at each phase's
    start from the balanced series of every DOF. The list covers one period from the
    middle of the first phase (so that every event lies strictly inside it); empty
    when no contact has events (every contact locked)."""
    d = sol.detail
    w = d.system.omega
    T = TWO_PI / w
    N = len(d.tau)
    per = []  # (phase of the event, contact, phase after)
    for j, c in enumerate(sol.response.contacts):
        ev = sorted(c.events, key=lambda e: e.phase)
        for i, e in enumerate(ev):
            if e.kind is EventKind.STICK:
                after = Phase.STICK
            else:
                nxt = ev[(i + 1) % len(ev)].phase + (TWO_PI if i + 1 == len(ev) else 0.0)
                mid = 0.5 * (e.phase + nxt) % TWO_PI
                k = int(round(mid / (TWO_PI / N))) % N
                after = Phase.SLIP_POSITIVE if d.f[j, k] >= 0 else Phase.SLIP_NEGATIVE
            per.append((float(e.phase), j, after))
    if not per:
        return []
    per.sort(key=lambda e: (e[0], e[1]))
    m = sol.response.contacts.__len__()
    # the phase of every contact just before the first event: after its last one
    mode = [Phase.STICK] * m
    for _, j, after in per:
        mode[j] = after
    times = sorted({p for p, _, _ in per})
    modes = []
    for tau in times:
        for p, j, after in per:
            if p == tau:
                mode[j] = after
        modes.append(tuple(mode))
    bounds = times + [times[0] + TWO_PI]
    mid0 = 0.5 * (bounds[0] + bounds[1])
    spans = [(mid0, bounds[1], modes[0])]
    spans += [(bounds[i], bounds[i + 1], modes[i]) for i in range(1, len(times))]
    spans.append((bounds[-1], mid0 + TWO_PI, modes[0]))
    t0s = np.array([a for a, _, _ in spans]) / w
    nn = np.arange(d.x_harmonics.shape[0])
    ph = np.exp(1j * np.outer(t0s, nn * w))
    xs = np.real(ph @ d.x_harmonics)
    vs = np.real(ph @ ((1j * nn * w)[:, None] * d.x_harmonics))
    return [_Piece(md, a / w, b / w, xs[i], vs[i]) for i, (a, b, md) in enumerate(spans)]


def floquet_of_structure_dlft(sol: PeriodicSolution):
    """Floquet analysis of the orbit an N-DOF DLFT solution describes: its phases
    (:func:`pieces_of_structure_dlft`) through the exact N-DOF monodromy (closed-form
    transitions of each mode, saltation at every event;
    :mod:`hbfric.timedomain.mdof.monodromy`), multipliers by decreasing modulus. Like the
    1-DOF's :func:`~hbfric.harmonic_balance.dlft.floquet_of_dlft`, it carries the error
    of the DLFT's event instants. A window that starts with stuck contacts is taken on
    their stick manifold (:func:`_stick_projector`). Every contact locked: the neutral
    locked state.
    ``None`` when the solution did not converge or a grazing event has no saltation
    matrix.
    """
    if sol.status not in (Status.CONVERGED, Status.INCONSISTENT) or sol.detail is None:
        return None
    st, tr = sol.model, sol.track
    T = TWO_PI / tr.primary.omega
    builder = MonodromyBuilder(st, Forcing.of(st, tr))
    pieces = pieces_of_structure_dlft(sol)
    if not pieces:
        mode0 = (Phase.STICK,) * st.n_contacts
        Mx = builder.mode(mode0).transition(T)
        locked = True
    else:
        mode0 = pieces[0].mode
        Mx = builder.product(pieces, pieces[0].t0, pieces[0].t0 + T)
        locked = False
    Mx = Mx @ _stick_projector(st, mode0)
    if not np.all(np.isfinite(Mx)):
        return None
    ev = np.linalg.eigvals(Mx)
    ev = ev[np.argsort(-np.abs(ev), kind="stable")]
    mx = float(np.max(np.abs(ev)))
    return Floquet(ev, Mx, T, mx, bool(locked or mx < 1.0 - STABILITY_MARGIN), bool(locked), None)


def _stick_projector(structure: Structure, mode) -> np.ndarray:
    """The projection of a perturbation ``(dx, dv)`` onto the stick manifold of ``mode``
    at the start of the window: the velocity of every stuck contact is held, so
    ``dv -> dv - M^-1 W_S (W_S^T M^-1 W_S)^-1 W_S^T dv`` (the ``M``-orthogonal
    projection; ``dx`` unchanged). Its collapsed directions give the multiplier 0 the
    1-DOF analysis has for the stuck velocity (and the locked state ``(1, 0)``)."""
    n = structure.n_dofs
    S = [j for j, p in enumerate(mode) if Phase(int(p)) is Phase.STICK]
    Pm = np.eye(2 * n)
    if S:
        Ws = np.asarray(structure.W)[:, S]
        MiW = np.linalg.solve(np.asarray(structure.M), Ws)
        Pm[n:, n:] -= MiW @ np.linalg.solve(Ws.T @ MiW, Ws.T)
    return Pm

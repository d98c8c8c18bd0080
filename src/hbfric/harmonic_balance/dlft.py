"""Alternating frequency-time harmonic balance with the Dynamic Lagrangian (DLFT).

This module owns the second harmonic-balance formulation of hbfric: the robust
fallback and the comparison for the event-based balance of
:mod:`hbfric.harmonic_balance`. It needs no topology (no event instants, no count
of stick intervals): the friction force is computed on time samples by the Dynamic
Lagrangian prediction-correction of Nacivet, Pierre, Thouverez & Jezequel (2003),
which lets the contact stick, and the static *and* kinetic coefficients are both
honoured (breakaway at ``mu_s N``, sliding at ``mu_k N``).

Non-dimensional form (as in :mod:`hbfric.harmonic_balance`; ``tau = omega t``,
``x = u / z_l``, forces over ``mu_s N``, ``r = mu_k / mu_s``)::

    Omega^2 x'' + 2 zeta Omega x' + x + f(tau) = g(tau),      g = -M eta'' / (mu_s N).

Unknowns. The Fourier coefficients of ``x`` up to ``H``, all harmonics, in the real
layout ``z = [X_0, a_1, b_1, ..., a_H, b_H]``, ``x = X_0 + sum a_n cos n tau + b_n sin n tau``
(``2 H + 1`` unknowns). With the linear operator ``L`` (per harmonic
``(1 - n^2 Omega^2) a_n + 2 zeta Omega n b_n`` and ``(1 - n^2 Omega^2) b_n - 2 zeta Omega n a_n``)
the balance is

    R(z) = L z + Lambda(z) - G = 0,

``G`` the harmonics of ``g`` and ``Lambda`` those of the DLFT friction force.

The AFT map ``z -> Lambda``. On ``N`` samples ``tau_m = 2 pi m / N``:

1. *Frequency domain*: the force the linear part needs, ``f_lin = g - L x``
   (``lambda_u`` in Nacivet et al.), and the penalty-like prediction
   ``lambda_pred = f_lin + eps v`` with ``v = x'`` (velocity level, the default) or
   ``lambda_pred = f_lin + eps (x - w)`` with ``w`` the contact (slider) position
   (displacement level, Nacivet's original; ``formulation="displacement"``).
   Both are sampled by an inverse DFT.
2. *Time domain*, sequentially over the samples, a stick/slip state machine
   (state ``0`` stick, ``+-1`` slip in that direction):

   - stuck: stays stuck while ``|lambda_pred| <= 1`` (static limit ``mu_s N``), force
     ``lambda = lambda_pred``; otherwise *breakaway* in the direction
     ``s = sign(lambda_pred)`` with ``lambda = s r`` (kinetic ``mu_k N``);
   - slipping in direction ``s``: keeps slipping while ``s lambda_pred >= r``
     (``lambda = s r``); otherwise it sticks (``lambda = lambda_pred``) if
     ``|lambda_pred| <= 1``, else it reverses (``lambda = -s r``).

   At convergence ``lambda = f_lin`` in the balanced harmonics, so the penalty term
   vanishes there: in stick the relative velocity (displacement level: ``x - w``)
   has no harmonics up to ``H``, and ``eps`` is a convergence parameter, not a
   physical stiffness (it still shifts the truncated solution slightly).
   Sub-sample breakaway (``subsample=True``, default): the force jumps from
   ``+-1`` to ``+-r`` at a breakaway, so a sampled law would make ``R``
   *discontinuous* in ``z`` (a jump of ``2 (1 - r) / N`` whenever the breakaway moves
   by one sample, and Newton stalls there). The crossing ``|lambda| = 1`` is located
   inside the sample interval by linear interpolation between the last stuck force
   and the prediction, and the two cells around it get the cell averages of the
   force (part static limit, part kinetic). That makes ``R`` continuous at a
   breakaway and its timing second-order in ``1/N``.
   The period is swept twice (``passes``); the second sweep, which starts from the
   state the first ended in, is used, so the correction is periodic whenever a slip
   occurs in the period (checked and reported).
3. *FFT back*: ``Lambda`` = the DFT of the cell-averaged force.

Solver. The whole AFT map is one casadi graph (MX; the per-sample state machine is an
SX step function with ``if_else`` switching, folded over the samples by
``mapaccum``), so casadi gives the *exact* Jacobian of the piecewise-smooth map
(forward AD, ``2 H + 1`` directions) and the graph builds in well under a second.
The nonsmooth system is solved by MINPACK's Powell hybrid method
(``scipy.optimize.root(method="hybr")``) with that Jacobian: a plain damped Newton with
a residual line search stalls on the switching kinks in stick-slip, the trust-region
dogleg does not. ``Status.CONVERGED`` means ``max |R| <= tol``, checked here.
Globalisation: a failed solve is retried with ``4 eps`` and continued back to ``eps``;
if that fails, a ladder of harmonic counts ``1, 3, 7, 15, 25, 50, ..., H`` is climbed,
each rung's solution (its own default ``eps``) the next one's guess. For ``H > 25``
without a user guess the ladder is climbed directly. What still fails is reported as
not converged (stick-slip points close to ``A = 1`` are the hard ones).

Why velocity level by default. With ``mu_s > mu_k`` the force drops at each
breakaway, and the band-limited ``f_lin`` carries that drop smeared over ``~pi/H``.
At displacement level the test that keeps a slip going reads
``s (Delta f_lin + eps Delta x) >= 0`` per sample; right after a breakaway
``Delta x`` is second order (the slip starts from rest) while ``Delta f_lin`` points
backwards, so the contact re-sticks spuriously unless ``eps`` is huge, and a huge
``eps`` makes stick infeasible for a truncated series. The displacement form therefore
converges in pure sliding but in stick-slip only for some ``eps`` and with a wrong
stick fraction; the velocity form converges for both with ``eps ~ 100``.

Accuracy. The balance is truncated (no tail), so in pure sliding the error falls like
the classical AFT, about ``1/H``. In stick-slip the DLFT is limited by the smeared
``f_lin`` at the transitions: rms and peaks of ``z''`` and ``dQ`` are close, the stick
fraction within a few hundredths, but the first harmonic just above breakaway (a small
motion) can be off by tens of per cent. ``eps`` trades convergence for accuracy there:
a larger ``eps`` breaks away on the series' velocity ripple and shortens the stick,
and at ``H = 50`` only large ``eps`` converge, so the default rule makes ``H = 50``
less accurate than ``H = 25`` in stick-slip. The figures are asserted in
``tests/harmonic_balance/test_dlft.py`` (and printed by ``benchmarks/hb.py``). Metrics
(rms, peak, stick fraction) come from the time samples, with the sampled,
cell-averaged force: ``z''`` and ``dQ`` keep their jumps (no Gibbs ringing), the peaks are sample maxima.

Stability. The DLFT has no event unknowns; its stick/slip pattern is read off its
samples (:func:`segments_of_dlft`: the labelled stick runs with their sub-sample
start and end, a reversal at each short stuck run or sign change of the slip force
between them) and goes through the same exact monodromy as the event HB
(:func:`floquet_of_dlft`, :func:`hbfric.stability.floquet_from_segments`). Its
multipliers therefore carry the error of its event instants. Rule of thumb at H = 25
on the Y25 wagon (``tests/harmonic_balance/test_dlft.py``): within about 1e-2 of the exact multipliers
in pure sliding and in stick-slip away from breakaway, but only to about 0.1 just
above breakaway (6 Hz/566 um, where its stick fraction is off by 0.03); the stability
verdict is safe when ``max |lambda|`` is further than that from 1 *and* the DLFT has
the right stick/slip pattern. Where it has not, its multipliers describe another
orbit: on the Y25 wagon at 1.5 Hz, A = 3 it converges on the symmetric pure-slip orbit
(max |lambda| 0.9997), although at its reversals the holding force is 0.994 mu_s N
(the exact motion sticks there) and the attractor is an asymmetric stick-slip orbit
with lambda = 0.798; the event HB flags that slip orbit as inconsistent.

The locked state. When ``max |g| <= 1`` (single harmonic: ``A <= 1``) the suspension
never breaks away; the DLFT would have a singular zeroth harmonic there (any stuck
position is a solution), so the locked state is returned directly with ``u = 0``
(the one reached from rest), ``F = -M eta''``.
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass, field

import numpy as np

from .. import fourier, stability
from ..errors import ValidationError
from ..validation import DLFT_MAX_HARMONICS, check_fields
from .nondim import nondimensional
from ..model import Oscillator, Track
from ..solution import TWO_PI, Event, EventKind, Method, PeriodicSolution, Status, Topology
FORMULATIONS = ("velocity", "displacement")

__all__ = ["DLFTDetail", "DLFTOptions", "DLFTSamples", "solve_dlft", "default_samples", "default_epsilon", "build_time"]


# ----------------------------------------------------------------------------------
# the casadi graph
# ----------------------------------------------------------------------------------
def _step_sx(velocity: bool):
    """One sample of the sequential stick/slip correction (casadi SX Function).

    Inputs ``(state, p, lu, r, eps)``: ``state = (mode, w, lambda_prev, q_prev)`` with
    ``mode`` 0 stick or +-1 slip, ``w`` the slider position (displacement level), the
    force at the previous sample and the slip margin ``mode lambda_pred - r`` there;
    ``p`` is ``x'`` (velocity level) or ``x`` (displacement level), ``lu = f_lin``.
    Outputs ``(state', out)`` with ``out = (lambda, alt, frac, stick, alt_prev,
    frac_prev, stick_prev)``: the force at the sample, the other force of a split
    cell and the fraction of the cell at it, the stick weight of the cell, and the
    same corrections for the previous cell.
    """
    import casadi as ca

    st = ca.SX.sym("state", 4)
    pm = ca.SX.sym("p")
    um = ca.SX.sym("lu")
    r = ca.SX.sym("r")
    eps = ca.SX.sym("eps")
    mode, w, lam, qprev = st[0], st[1], st[2], st[3]
    lp = um + eps * (pm if velocity else (pm - w))  # stick prediction
    slipping = ca.fabs(mode) > 0.5
    q = mode * lp - r
    cont = ca.logic_and(slipping, q >= 0)  # slip goes on
    holds = ca.logic_and(ca.logic_not(cont), ca.fabs(lp) <= 1.0)  # (re)stick within mu_s N
    brk = ca.logic_and(ca.logic_not(cont), ca.logic_not(holds))  # breakaway / reversal
    s = ca.sign(lp)
    lam_new = ca.if_else(cont, mode * r, ca.if_else(holds, lp, s * r))
    mode_new = ca.if_else(cont, mode, ca.if_else(holds, 0.0, s))
    w_new = ca.if_else(holds, w, pm - (lam_new - um) / eps)
    # breakaway inside (tau_{m-1}, tau_m]: |lambda| = 1 crossed at tau_{m-1} + theta h
    den = ca.if_else(brk, s * lp - s * lam, 1.0)  # > 0 on a breakaway
    theta = ca.if_else(brk, (1.0 - s * lam) / den, 1.0)
    sigma = ca.fmax(theta - 0.5, 0.0)  # part of cell m still at the static limit
    back = ca.fmax(0.5 - theta, 0.0)  # part of cell m-1 already slipping
    was_stick = ca.logic_not(slipping)
    # stick onset inside (tau_{m-1}, tau_m]: slip margin q crosses 0 (stick weight only)
    onset = ca.logic_and(slipping, holds)
    den_on = ca.if_else(onset, qprev - q, 1.0)
    th_on = ca.if_else(onset, qprev / den_on, 1.0)
    alt = ca.if_else(brk, s, lam_new)
    frac = ca.if_else(brk, sigma, 0.0)
    stw = ca.if_else(holds, 1.0, 0.0)
    stw = ca.if_else(onset, 1.0 - ca.fmax(th_on - 0.5, 0.0), stw)
    stw = ca.if_else(ca.logic_and(brk, was_stick), sigma, stw)
    prev_frac = ca.if_else(brk, back, 0.0)
    prev_stw = ca.if_else(ca.logic_and(brk, was_stick), -back, 0.0) + ca.if_else(
        onset, ca.fmax(0.5 - th_on, 0.0), 0.0
    )
    st_new = ca.vertcat(mode_new, w_new, lam_new, ca.if_else(cont, q, 0.0))
    out = ca.vertcat(lam_new, alt, frac, stw, s * r, prev_frac, prev_stw)
    return ca.Function("dlft_step", [st, pm, um, r, eps], [st_new, out])


def _bases(H: int, N: int):
    """Sample phases, inverse DFT ``E`` (N x 2H+1), DFT ``D`` (2H+1 x N), derivative ``D1``."""
    tau = TWO_PI * np.arange(N) / N
    n = np.arange(1, H + 1)
    E = np.empty((N, 2 * H + 1))
    E[:, 0] = 1.0
    E[:, 1::2] = np.cos(np.outer(tau, n))
    E[:, 2::2] = np.sin(np.outer(tau, n))
    D = E.T * (2.0 / N)
    D[0] *= 0.5
    D1 = np.zeros((2 * H + 1, 2 * H + 1))  # (a_n, b_n) -> (n b_n, -n a_n)
    for i, k in enumerate(n):
        D1[1 + 2 * i, 2 + 2 * i] = k
        D1[2 + 2 * i, 1 + 2 * i] = -k
    return tau, E, D, D1


@functools.lru_cache(maxsize=32)
def _compiled(H: int, N: int, passes: int, velocity: bool, subsample: bool):
    """casadi Functions ``(z, G, P) -> (R, J)``, ``-> R``, ``-> details`` and a builder of
    ``-> (R, dR/dz, dR/dP, dR/dG)`` (cached); ``P = (Omega^2, 2 zeta Omega, r, eps)``.
    Returns ``(functions, build seconds)``."""
    import casadi as ca

    t0 = time.perf_counter()
    step = _step_sx(velocity).mapaccum("dlft_pass", N)
    _, E, D, D1 = _bases(H, N)
    nz = 2 * H + 1
    nn = np.zeros(nz)
    nn[1::2] = np.arange(1, H + 1) ** 2
    nn[2::2] = nn[1::2]
    z = ca.MX.sym("z", nz)
    G = ca.MX.sym("G", nz)
    P = ca.MX.sym("P", 4)
    Lz = z - P[0] * (ca.DM(nn) * z) + P[1] * ca.mtimes(ca.DM(D1), z)
    xs = ca.mtimes(ca.DM(E), z).T
    lus = ca.mtimes(ca.DM(E), G - Lz).T
    pred = ca.mtimes(ca.DM(E @ D1), z).T if velocity else xs
    state = ca.vertcat(0.0, xs[0], ca.fmin(ca.fmax(lus[0], -1.0), 1.0), 0.0)
    ends = []
    out = None
    for _ in range(passes):
        sts, out = step(state, pred, lus, P[2], P[3])
        state = sts[:, -1]
        ends.append(state)
    lam, alt, frac, stw = out[0, :], out[1, :], out[2, :], out[3, :]
    if subsample:

        def shift(v):  # the value computed at sample m+1 for cell m
            return ca.horzcat(v[:, 1:], v[:, 0])

        p_alt, p_frac, p_stw = shift(out[4, :]), shift(out[5, :]), shift(out[6, :])
        has = p_frac > 0
        alt = alt + has * (p_alt - alt)
        frac = frac + has * (p_frac - frac)
        stw = stw + p_stw
    else:
        # plain sampled law: each sample's force holds over its whole cell
        alt, frac = lam, 0.0 * frac
        stw = stw > 0.5
    if passes > 1:
        mism = ca.fabs(ends[-1][0] - ends[-2][0]) + ca.fabs(ends[-1][1] - ends[-2][1])
    else:
        mism = ca.MX(0.0)
    lq = (lam + frac * (alt - lam)).T
    R = Lz + ca.mtimes(ca.DM(D), lq) - G
    J = ca.jacobian(R, z)
    fun = ca.Function("dlft_rj", [z, G, P], [R, J])
    res = ca.Function("dlft_r", [z, G, P], [R])
    detail = ca.Function("dlft_detail", [z, G, P], [lam, alt, frac, stw, mism])

    @functools.cache
    def full():
        # R with its Jacobians in z, P and G, built on first use (continuation only)
        return ca.Function("dlft_full", [z, G, P], [R, J, ca.jacobian(R, P), ca.jacobian(R, G)])

    return (fun, res, detail, full), time.perf_counter() - t0


def build_time(H: int, N: int | None = None, formulation: str = "velocity", subsample: bool = True,
               passes: int = 2) -> float:
    """Seconds spent building (0 when cached) the casadi graph of one ``(H, N)``."""
    N = default_samples(H) if N is None else int(N)
    info = _compiled.cache_info()
    _, t = _compiled(int(H), N, int(passes), formulation == "velocity", bool(subsample))
    return t if _compiled.cache_info().misses > info.misses else 0.0


# ----------------------------------------------------------------------------------
# options, result
# ----------------------------------------------------------------------------------
def default_samples(H: int) -> int:
    """Default samples per period: the power of two ``>= max(512, 16 H)``."""
    n = max(512, 16 * int(H))
    return 1 << (n - 1).bit_length()


def default_epsilon(H: int) -> float:
    """Default Dynamic Lagrangian parameter: ``max(100, 0.16 H^2)`` (stick-slip needs
    a larger ``eps`` as ``H`` grows: ``~ 400`` at ``H = 50``, ``100`` up to ``H = 25``)."""
    return float(max(100.0, 0.16 * H * H))


@dataclass(frozen=True)
class DLFTOptions:
    """Options of :func:`solve_dlft`.

    Parameters
    ----------
    harmonics : int
        ``H``, the highest harmonic of ``x`` (all harmonics ``0..H``), >= 1.
    samples : int or None
        ``N``, time samples per period, ``>= 4 H`` (aliasing) and >= 8. ``None``:
        :func:`default_samples` (the power of two ``>= max(512, 16 H)``).
    epsilon : float or None
        The Dynamic Lagrangian parameter ``eps`` (non-dimensional, > 0). Velocity
        level: ``lambda_pred = f_lin + eps x'``. ``None``: :func:`default_epsilon`
        (``max(100, 0.16 H^2)``, measured to converge on the Y25 cases; too small an
        ``eps`` lets the smeared ``f_lin`` re-stick a fresh slip, see the module
        docstring). Displacement level needs ``~1e5`` and converges in pure sliding only.
    formulation : str
        ``"velocity"`` (default) or ``"displacement"`` (Nacivet's ``eps (x - w)``).
    subsample : bool
        Locate the breakaway inside the sample interval (default; keeps the residual
        continuous). ``False``: the plain sampled law.
    passes : int
        Sweeps of the period in the correction (the last one is used), >= 2.
    tol : float
        Converged when ``max |R| <= tol`` (non-dimensional force, units of ``mu_s N``).
    max_iter : int
        Limit of residual evaluations of the nonlinear solver (times ``2 H + 1``).
    """

    harmonics: int = 25
    samples: int | None = None
    epsilon: float | None = None
    formulation: str = "velocity"
    subsample: bool = True
    passes: int = 2
    tol: float = 1e-9
    max_iter: int = 200

    def __post_init__(self):
        check_fields(self, harmonics=("harmonics",), ints=("max_iter",), positive=("tol",), max_harmonics=DLFT_MAX_HARMONICS)  # noqa: E501
        if isinstance(self.harmonics, bool) or int(self.harmonics) != self.harmonics or self.harmonics < 1:
            raise ValidationError("harmonics", self.harmonics, "must be an integer >= 1")
        object.__setattr__(self, "harmonics", int(self.harmonics))
        if self.samples is not None:
            if isinstance(self.samples, bool) or int(self.samples) != self.samples:
                raise ValidationError("samples", self.samples, "must be an integer (or None for the default)")
            if self.samples < max(8, 4 * self.harmonics):
                raise ValidationError("samples", self.samples,
                                      f"must be >= max(8, 4 H) = {max(8, 4 * self.harmonics)} (aliasing)")
            object.__setattr__(self, "samples", int(self.samples))
        if self.epsilon is None:
            object.__setattr__(self, "epsilon", default_epsilon(self.harmonics))
        try:
            eps = float(self.epsilon)
        except (TypeError, ValueError):
            raise ValidationError("epsilon", self.epsilon, "must be a positive finite number") from None
        if not (math.isfinite(eps) and eps > 0):
            raise ValidationError("epsilon", self.epsilon, "must be a positive finite number")
        object.__setattr__(self, "epsilon", eps)
        if self.formulation not in FORMULATIONS:
            raise ValidationError("formulation", self.formulation, f"must be one of {', '.join(FORMULATIONS)}")
        if isinstance(self.passes, bool) or int(self.passes) != self.passes or self.passes < 2:
            raise ValidationError("passes", self.passes, "must be an integer >= 2")
        if not (isinstance(self.tol, (int, float)) and math.isfinite(self.tol) and self.tol > 0):
            raise ValidationError("tol", self.tol, "must be a positive finite number")
        if isinstance(self.max_iter, bool) or int(self.max_iter) != self.max_iter or self.max_iter < 1:
            raise ValidationError("max_iter", self.max_iter, "must be an integer >= 1")

    @property
    def n_samples(self) -> int:
        """``N`` actually used."""
        return default_samples(self.harmonics) if self.samples is None else self.samples


#: what :attr:`PeriodicSolution.residual` of the DLFT measures
RESIDUAL_NORM = "max-norm of the harmonic balance R(z) = L z + Lambda(z) - G (non-dimensional, units of mu_s N)"


@dataclass(frozen=True)
class DLFTSamples:
    """The time samples of a DLFT solution over one period (non-dimensional).

    Attributes
    ----------
    tau : ndarray
        Sample phases ``2 pi m / N`` (rad).
    x, v : ndarray
        ``x = u / z_l`` and ``x' = dx/dtau`` of the series at the samples.
    f, f_alt, frac : ndarray
        The corrected friction force at each sample (units of ``mu_s N``), the other force
        of a cell split by a breakaway and the fraction of the cell at it (the cell
        average is ``f + frac (f_alt - f)``).
    stick : ndarray
        Stick weight of each cell (0..1).
    g : ndarray
        The forcing ``g`` at the samples.
    """

    tau: np.ndarray
    x: np.ndarray
    v: np.ndarray
    f: np.ndarray
    f_alt: np.ndarray
    frac: np.ndarray
    stick: np.ndarray
    g: np.ndarray

    @property
    def force(self) -> np.ndarray:
        """Cell-averaged force ``f + frac (f_alt - f)`` (units of ``mu_s N``)."""
        return self.f + self.frac * (self.f_alt - self.f)


@dataclass(frozen=True)
class DLFTDetail:
    """The DLFT's own data of a solution (:attr:`PeriodicSolution.detail`).

    Attributes
    ----------
    model, track, options : the inputs
    z : ndarray
        The unknowns, non-dimensional real layout ``[X_0, a_1, b_1, ...]`` of ``u / z_l``
        (:func:`hbfric.fourier.to_real`).
    nondim : the non-dimensional parameters of the point
    samples : DLFTSamples
    stick_runs : ndarray, shape (n, 2)
        ``[start, end]`` phases (rad) of the stick runs long enough to be sticks
        (:func:`_stick_runs`); shorter stuck runs are the DLFT's rendering of a reversal.
    periodic : bool
        The stick/slip correction's end state repeated between its last two sweeps.
    build_time_s : float
        casadi graph build time of the solve (s; 0 when cached).
    """

    model: Oscillator
    track: Track
    options: "DLFTOptions"
    z: np.ndarray
    nondim: object
    samples: DLFTSamples = field(repr=False)
    stick_runs: np.ndarray = field(repr=False)
    periodic: bool = True
    build_time_s: float = 0.0

    @property
    def locked(self) -> bool:
        return bool(np.all(self.samples.stick > 0.5))

    def x_at(self, tau, derivative: int = 0) -> np.ndarray:
        """The series ``d^m x / dtau^m`` at phases ``tau`` (rad), ``m = derivative``."""
        return fourier.evaluate(fourier.from_real(self.z), 1.0, np.atleast_1d(tau), derivative)

    def evaluate(self, t):
        """The orbit at times ``t`` (s): ``u`` and ``u'`` from the series, ``F`` the
        cell-averaged force of the sample cell containing ``t`` (held over the cell),
        ``z'' = -(k u + c u' + F)/M`` and ``dQ = m eta'' + M z''``; ``phase`` 0 in a stuck
        cell (stick weight > 1/2), else the sign of the force.

        Returns
        -------
        dict of arrays: ``t, u, v, F, z_acc, dQ, phase``.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        m = self.model
        w = self.track.primary.omega
        tau = w * t
        smp = self.samples
        N = len(smp.tau)
        cell = np.rint((tau % TWO_PI) / (TWO_PI / N)).astype(int) % N
        u = self.x_at(tau) * m.lock_zone
        v = self.x_at(tau, 1) * m.lock_zone * w
        F = smp.force[cell] * m.static_friction
        z_acc = -(m.k * u + m.c * v + F) / m.M
        dQ = m.m * self.track.eta_ddot(t) + m.M * z_acc
        phase = np.where(smp.stick[cell] > 0.5, 0, np.where(smp.f[cell] >= 0, 1, -1)).astype(int)
        return {"t": t, "u": u, "v": v, "F": F, "z_acc": z_acc, "dQ": dQ, "phase": phase}

    def segments(self) -> list:
        """The stick/slip pattern as :class:`hbfric.stability.Segment` pieces
        (:func:`segments_of_dlft`)."""
        return segments_of_dlft(self)


# ----------------------------------------------------------------------------------
# helpers
# ----------------------------------------------------------------------------------
def _forcing(nd, H):
    """Harmonics of ``g`` in the real layout."""
    G = np.zeros(2 * H + 1)
    for p, a, b in zip(nd.p, nd.alpha, nd.beta):
        G[2 * p - 1] += p * p * a
        G[2 * p] += p * p * b
    return G


_to_complex = fourier.from_real


def _from_complex(X, H):
    """The real layout of ``X_0..X_H`` (:func:`hbfric.fourier.to_real`), ``X`` cut or
    padded with zeros to ``H + 1`` harmonics."""
    X = np.asarray(X, dtype=complex).ravel()[: H + 1]
    return fourier.to_real(np.concatenate((X, np.zeros(H + 1 - X.size, complex))))


def _max_abs_g(nd, samples=4096):
    tau = np.linspace(0.0, TWO_PI, samples * max(nd.p), endpoint=False)
    g = np.zeros_like(tau)
    for p, a, b in zip(nd.p, nd.alpha, nd.beta):
        g += p * p * (a * np.cos(p * tau) + b * np.sin(p * tau))
    return float(np.max(np.abs(g)))


def _describing_guess(model, track, nd, H):
    """Initial unknowns from the first-harmonic describing function.

    Uses :func:`hbfric.harmonic_balance.describing_response` (slip or stick-slip) when it
    is available; otherwise the equivalent viscous damping of pure sliding,
    ``c_eq = 4 mu_k N / (pi omega a)``: in non-dimensional form the amplitude solves
    ``((1 - Omega^2) a)^2 + (2 zeta Omega a + 4 r / pi)^2 = A^2`` and
    ``X_1 = G_1 / (1 - Omega^2 + i (2 zeta Omega + 4 r / (pi a)))``; when that has no
    root (``A`` too small for pure sliding) the amplitude is taken as ``(A - 1) / |1 - Omega^2|``.
    """
    zl = model.lock_zone
    prim = track.primary
    if len(track.components) == 1:
        try:
            from .describing import describing_response

            dp = describing_response(model, prim.freq_hz, prim.amp_m)
            if dp.regime != "locked" and math.isfinite(dp.amplitude_m) and dp.amplitude_m > 0:
                # u ~ a cos(omega t - phi) for eta = amp sin(omega t); shift for the track phase
                X1 = dp.amplitude_m / zl * np.exp(-1j * dp.phase_rad) * np.exp(1j * prim.phase_rad)
                X = np.zeros(H + 1, complex)
                X[1] = X1
                return _from_complex(X, H), "describing function (" + dp.regime + ")"
        except Exception:  # noqa: BLE001 -- optional helper; fall back to the closed form below
            pass
    G = _forcing(nd, H)
    G1 = G[1] - 1j * G[2]
    Agc = abs(G1)
    Om2, c2, r = nd.Omega**2, 2.0 * nd.zeta * nd.Omega, nd.r
    # ((1-Om2)^2 + c2^2) a^2 + 2 c2 (4r/pi) a + (4r/pi)^2 - A^2 = 0
    k4 = 4.0 * r / math.pi
    qa, qb, qc = (1 - Om2) ** 2 + c2 * c2, 2 * c2 * k4, k4 * k4 - Agc * Agc
    disc = qb * qb - 4 * qa * qc
    how = "equivalent viscous damping (pure sliding)"
    if qa < 1e-12:  # undamped resonance: linear in a, or no bounded amplitude at all
        if qb > 0 and qc < 0:
            a = -qc / qb
        else:
            a = 10.0 * max(Agc, 1.0) if qc < 0 else 0.0
            how = "a large amplitude (the describing function has no bounded response at resonance)"
    else:
        a = (-qb + math.sqrt(disc)) / (2 * qa) if disc >= 0 and qc < 0 else 0.0
    if a <= 0:
        a = max(Agc - 1.0, 1e-3) / max(abs(1 - Om2), 1e-3)
        how = "equivalent viscous damping at a small amplitude (stick-slip expected)"
    X1 = G1 / (1 - Om2 + 1j * (c2 + k4 / a))
    X = np.zeros(H + 1, complex)
    X[1] = X1
    return _from_complex(X, H), how


def _guess_vector(guess, model, H):
    """Initial unknowns from a user guess: a solution object with ``u_harmonics`` (SI),
    a complex array of ``u`` harmonics (m), or a real vector of length ``2 H + 1``."""
    zl = model.lock_zone
    if hasattr(guess, "u_harmonics"):
        return _from_complex(np.asarray(guess.u_harmonics) / zl, H)
    g = np.asarray(guess)
    if g.ndim != 1 or g.size == 0:
        raise ValidationError("guess", guess, "must be a solution object, a complex array of u harmonics (m) "
                              "or a real vector of 2 H + 1 non-dimensional unknowns")
    if np.iscomplexobj(g):
        if not np.all(np.isfinite(g)):
            raise ValidationError("guess", guess, "must be finite")
        return _from_complex(g / zl, H)
    if g.size != 2 * H + 1:
        raise ValidationError("guess", g.tolist() if g.size < 12 else f"array of {g.size}",
                              f"a real guess must have 2 H + 1 = {2 * H + 1} entries")
    if not np.all(np.isfinite(g)):
        raise ValidationError("guess", guess, "must be finite")
    return g.astype(float)


def _unbounded_verdict(model, track, nd, G):
    """The exact time domain's "unbounded response" message where the friction cannot
    bound the motion at the primary resonance, else ``None``.

    Criterion (Den Hartog 1931, "Forced vibrations with combined Coulomb and viscous
    friction", Trans. ASME 53, APM-53-9; the non-stop solution is bounded at resonance
    only for ``F / P0 > pi / 4``): with ``c = 0`` and ``Omega = 1`` a periodic motion
    must satisfy the balance of harmonic 1, ``(1 - Omega^2) X_1 = G_1 - F_1``, i.e.
    ``F_1 = G_1``. A force of constant magnitude ``mu_k N`` (pure sliding) has a first
    harmonic of at most ``(4 / pi) mu_k N`` (the square wave), so no sliding orbit exists
    when ``mu_k N < (pi / 4) P0`` (non-dimensional ``r < (pi / 4) |G_1|``, ``P0 = M omega^2
    eta0`` the forcing amplitude). Near ``Omega = 1`` the balance then has a sliding
    orbit of amplitude ``|X_1| ~ sqrt(|G_1|^2 - (4 r / pi)^2) / |D|``,
    ``D = 1 - Omega^2 + 2 i zeta Omega`` (kilometres at ``|D| ~ 1e-6``), while the
    motion from rest grows by at most ``~ pi |G_1|`` per period, so it needs at least
    ``~ 1 / (pi |D|)`` periods to get there. Where the criterion holds and
    ``|D| < 2e-4`` (orbit beyond ~5000 static deflections, reached after more than ~1600
    periods) the exact steady state is consulted, so that the DLFT gives the verdict
    ``hbfric steady`` gives.
    """
    G1 = math.hypot(G[1], G[2]) if len(G) > 2 else 0.0
    near = math.hypot(1.0 - nd.Omega**2, 2.0 * nd.zeta * nd.Omega) < 2e-4
    if not (near and nd.r < 0.25 * math.pi * G1):
        return None
    from ..timedomain import steady_state

    ss = steady_state(model, track)
    if not ss.success and ss.message.startswith("unbounded"):
        return ss.message
    return None


@dataclass(frozen=True)
class _Count:
    """Work of a solve: ``iterations`` (Jacobian evaluations, each a linearisation of the
    balance: MINPACK's and the polishing Newton steps') and ``evaluations`` (residuals)."""

    iterations: int = 0
    evaluations: int = 0

    def __add__(self, other: "_Count") -> "_Count":
        return _Count(self.iterations + other.iterations, self.evaluations + other.evaluations)


def _solve(funs, z0, G, P, tol, max_iter):
    """Powell hybrid (MINPACK hybrj) with the exact casadi Jacobian, then a few Newton
    steps to polish. Returns ``(z, residual, count, ok, why)`` (``count`` a :class:`_Count`)."""
    from scipy.optimize import root

    fun, fres = funs[0], funs[1]
    n = len(z0)
    count = [0, 0]  # residual evaluations, Jacobian evaluations

    def F(z):
        count[0] += 1
        return np.asarray(fres(z, G, P), dtype=float).ravel()

    def J(z):
        count[1] += 1
        return np.asarray(fun(z, G, P)[1], dtype=float)

    with np.errstate(all="ignore"):
        sol = root(F, z0, jac=J, method="hybr", options={"maxfev": int(max_iter) * (n + 1), "xtol": 1e-13})
    z = np.asarray(sol.x, dtype=float)
    r = F(z)
    nr = float(np.max(np.abs(r))) if np.all(np.isfinite(r)) else math.inf
    # polish: full Newton steps while they reduce the residual
    for _ in range(5):
        if nr <= tol or not math.isfinite(nr):
            break
        try:
            dz = np.linalg.solve(J(z), -r)
        except np.linalg.LinAlgError:
            break
        rn = F(z + dz)
        nn = float(np.max(np.abs(rn))) if np.all(np.isfinite(rn)) else math.inf
        if nn >= nr:
            break
        z, r, nr = z + dz, rn, nn
    ok = nr <= tol
    why = "converged" if ok else f"not converged: residual {nr:.3g} > tol {tol:.3g} ({sol.message.strip()})"
    return z, nr, _Count(count[1], count[0]), ok, why


def _solve_retry(funs, z0, G, P, tol, max_iter):
    """:func:`_solve`; on failure, solve with ``4 eps`` (a stiffer stick prediction,
    measured to converge more often) and return to ``eps`` from there."""
    z, nr, its, ok, why = _solve(funs, z0, G, P, tol, max_iter)
    if ok:
        return z, nr, its, ok, why
    P4 = np.array(P, dtype=float)
    P4[3] *= 4.0
    z4, _, its4, ok4, _ = _solve(funs, z0, G, P4, tol, max_iter)
    its += its4
    if ok4:
        z5, nr5, its5, ok5, why5 = _solve(funs, z4, G, P, tol, max_iter)
        its += its5
        if ok5 or nr5 < nr:
            return z5, nr5, its, ok5, why5 + " (via 4 eps)"
    return z, nr, its, ok, why


def _stick_runs(stw, H, N):
    """Stick runs ``(start, end)`` (rad; ``start`` in ``[0, 2 pi)``, ``end = start +
    duration``) of the cyclic cell weights, those long enough to count as sticks, and
    the count as a label."""
    h = TWO_PI / N
    stuck = stw > 0.5
    if stuck.all():
        return np.zeros((0, 2)), "locked"
    if not stuck.any():
        return np.zeros((0, 2)), "slip"
    k0 = int(np.argmin(stuck))  # a slipping cell: start the cyclic scan after it
    order = (np.arange(N) + k0) % N
    runs, cur = [], []
    for j in order:
        if stuck[j]:
            cur.append(j)
        elif cur:
            runs.append(cur)
            cur = []
    if cur:
        runs.append(cur)
    out = []
    min_len = max(2.0 * h, 0.02 * TWO_PI)
    for run in runs:
        dur = float(np.sum(stw[run])) * h
        if dur < min_len:
            continue
        start = (run[0] * h - 0.5 * h + (1.0 - float(stw[run[0]])) * h) % TWO_PI
        out.append((start, start + dur))
    lab = "slip" if not out else f"stick-slip({len(out)})"
    return np.array(out).reshape(-1, 2), lab


def _finish(model, track, opts, nd, G, z, lam, alt, frac, stw, res, count, status, periodic, why, elapsed, bt,
            locked=False) -> PeriodicSolution:
    """The :class:`PeriodicSolution` of the DLFT unknowns ``z`` with their samples.

    The metrics come from the time samples (cell-averaged force, so ``z''`` and ``dQ``
    keep their jumps) whatever the status; the topology and events from the samples'
    stick/slip pattern (:func:`segments_of_dlft`); the Floquet analysis only when the
    balance converged."""
    H, N = opts.harmonics, opts.n_samples
    fs = model.static_friction
    zl = model.lock_zone
    c2 = 2.0 * nd.zeta * nd.Omega
    _, E, D, D1 = _bases(H, N)
    x = E @ z
    v = E @ (D1 @ z)
    g = E @ G
    lq = lam + frac * (alt - lam)
    Fz = D @ lq
    Xc = fourier.from_real(z)
    Fc = fourier.from_real(Fz)
    Gc = fourier.from_real(G)
    n = np.arange(H + 1)
    acc_nd = -(Xc * (1.0 + 1j * n * c2) + Fc)
    acc_h = acc_nd * fs / model.M
    dq_h = -(model.m / model.M) * Gc * fs + model.M * acc_h
    a = -(x + c2 * v + lam)
    a_alt = -(x + c2 * v + alt)
    q = -(model.m / model.M) * g + a
    q_alt = -(model.m / model.M) * g + a_alt
    rms_acc = math.sqrt(float(np.mean((1 - frac) * a * a + frac * a_alt * a_alt))) * fs / model.M
    rms_dq = math.sqrt(float(np.mean((1 - frac) * q * q + frac * q_alt * q_alt))) * fs
    peak_acc = float(max(np.max(np.abs(a)), np.max(np.abs(a_alt)))) * fs / model.M
    peak_dq = float(max(np.max(np.abs(q)), np.max(np.abs(q_alt)))) * fs
    # u is a smooth series: its peak on a grid 8x finer than the samples
    tf = np.linspace(0.0, TWO_PI, 8 * N, endpoint=False)
    nh = np.arange(1, H + 1)
    xf = z[0] + np.cos(np.outer(tf, nh)) @ z[1::2] + np.sin(np.outer(tf, nh)) @ z[2::2]
    peak_u = float(np.max(np.abs(xf))) * zl
    if locked:
        runs, label, sf = np.zeros((0, 2)), "locked", 1.0
    else:
        runs, label = _stick_runs(stw, H, N)
        sf = float(np.clip(np.mean(stw), 0.0, 1.0))
    samples = DLFTSamples(tau=TWO_PI * np.arange(N) / N, x=x, v=v, f=np.asarray(lam, float),
                          f_alt=np.asarray(alt, float), frac=np.asarray(frac, float), stick=np.asarray(stw, float),
                          g=g)
    detail = DLFTDetail(model=model, track=track, options=opts, z=np.asarray(z, dtype=float), nondim=nd,
                        samples=samples, stick_runs=runs, periodic=bool(periodic), build_time_s=float(bt))
    violations = []
    if not periodic:
        violations.append("the stick/slip correction did not repeat over the last two sweeps")
    segs = [] if label == "locked" else segments_of_dlft(detail)
    topology, events = _topology_of(segs, label, track.primary.omega)
    if label != "locked" and not segs:
        violations.append("the samples show no periodic stick/slip pattern (fewer than two events)")
    if status is Status.CONVERGED and violations:
        status = Status.INCONSISTENT
    floquet = None
    if status in (Status.CONVERGED, Status.INCONSISTENT):
        segs_f = segs if label != "locked" else segments_of_dlft(detail)
        if segs_f:
            floquet = stability.floquet_from_segments(model, track, segs_f, period=TWO_PI / track.primary.omega)
    return PeriodicSolution(
        model=model, track=track, method=Method.DLFT, status=status, message=why, period_multiple=1,
        topology=topology, events=events, stick_intervals=runs, stick_fraction=sf,
        u_harmonics=Xc * zl, F_harmonics=Fc * fs, acc_harmonics=acc_h, dq_harmonics=dq_h,
        u1_amplitude=float(abs(Xc[1])) * zl if H >= 1 else 0.0, peak_u=peak_u,
        rms_acc=rms_acc, peak_acc=peak_acc, rms_dq=rms_dq, peak_dq=peak_dq, dq_over_q0=peak_dq / model.Q0,
        residual=float(res), residual_norm=RESIDUAL_NORM, iterations=int(count.iterations),
        evaluations=int(count.evaluations), consistent=status is Status.CONVERGED, violations=tuple(violations),
        floquet=floquet, solve_time_s=float(elapsed), detail=detail)


def _topology_of(segs, label: str, omega: float):
    """Topology and events of the segments of a DLFT solution (:func:`segments_of_dlft`).

    Each segment starts with an event: a stick, the breakaway of a slip after a stick,
    else a reversal. Without segments (no periodic pattern in the samples) the label's
    count of sticks stands in: pure slip, or that many sticks of alternating direction.
    """
    if label == "locked":
        return Topology(()), ()
    if segs:
        events = []
        for i, sg in enumerate(segs):
            prev = segs[i - 1].phase
            kind = (EventKind.STICK if sg.phase == 0 else EventKind.BREAKAWAY if prev == 0
                    else EventKind.REVERSAL)
            events.append(Event(omega * sg.t0, kind))
        try:
            return Topology.from_phases([sg.phase for sg in segs]), tuple(events)
        except ValidationError:
            pass
    n = int(label[len("stick-slip("):-1]) if label.startswith("stick-slip(") else 0
    if n == 0:
        return Topology.pure_slip(), ()
    return Topology(tuple((EventKind.STICK, -1 if i % 2 == 0 else 1) for i in range(n))), ()


def segments_of_dlft(d: DLFTDetail):
    """The stick/slip pattern of a DLFT solution (its :class:`DLFTDetail`) as
    :class:`hbfric.stability.Segment` pieces over one period (absolute time ``t = tau / omega``).

    Sticks are the labelled stick runs (:attr:`DLFTDetail.stick_runs`, their
    sub-sample interpolated start and end); a shorter stuck run is the DLFT's rendering
    of a reversal, placed at its middle; elsewhere the slip direction is the sign of the
    corrected force (``f = s r`` while slipping in direction ``s``), and a direct sign
    change between two samples is a reversal at the zero of the series velocity
    (linear interpolation). ``u`` at each piece's start is the series ``x z_l`` there;
    a stick's ``u`` is the series at the middle of the stick (a truncated series is
    not exactly constant while stuck), and the slip after it starts there.

    Returns an empty list when the samples show no periodic stick/slip pattern (fewer
    than two events).
    """
    smp = d.samples
    N = len(smp.tau)
    h = TWO_PI / N
    w = d.track.primary.omega
    zl = d.model.lock_zone
    T = TWO_PI / w
    z = d.z
    nh = np.arange(1, d.options.harmonics + 1)

    def x_at(tau):
        tau = np.atleast_1d(tau)
        return z[0] + np.cos(np.outer(tau, nh)) @ z[1::2] + np.sin(np.outer(tau, nh)) @ z[2::2]

    if d.locked:
        return [stability.Segment(stability.STICK, 0.0, T, float(x_at(0.0)[0]) * zl)]
    runs = np.asarray(d.stick_runs, dtype=float).reshape(-1, 2)
    tau = smp.tau
    # per sample: 0 inside a labelled stick, None in a short stuck run, else the slip sign
    lab = np.where(np.asarray(smp.f) >= 0, 1, -1).astype(object)
    lab[np.asarray(smp.stick) > 0.5] = None
    for a, b in runs:
        inside = ((tau - a) % TWO_PI) <= ((b - a) % TWO_PI)
        lab[inside] = 0
    # events: (tau, phase after); every labelled stick starts one
    events = [(a, 0) for a, _ in runs]
    # walk the samples cyclically, from a labelled (non-None) sample
    start = next((i for i in range(N) if lab[i] is not None), None)
    if start is None:
        return [stability.Segment(stability.STICK, 0.0, T, float(x_at(0.0)[0]) * zl)]
    prev, prev_i, gap = lab[start], start, 0
    for step in range(1, N + 1):
        i = (start + step) % N
        cur = lab[i]
        if cur is None:
            gap += 1
            continue
        if cur != prev:
            if cur != 0 and prev == 0:  # breakaway: the end of the labelled stick
                b = next((bb for _, bb in runs if abs(((tau[i] - bb + np.pi) % TWO_PI) - np.pi) <= (gap + 2) * h),
                         tau[prev_i] + 0.5 * (gap + 1) * h)
                events.append((b % TWO_PI, cur))
            elif cur != 0 and prev != 0:  # reversal
                if gap:
                    t_rev = tau[prev_i] + 0.5 * (gap + 1) * h
                else:
                    v0, v1 = smp.v[prev_i], smp.v[i]
                    t_rev = tau[prev_i] + h * (v0 / (v0 - v1) if v0 != v1 else 0.5)
                events.append((t_rev % TWO_PI, cur))
        prev, prev_i, gap = cur, i, 0
    if len(events) < 2:
        return []
    events.sort(key=lambda e: e[0])
    n_ev = len(events)
    ends = [events[j + 1][0] if j + 1 < n_ev else events[0][0] + TWO_PI for j in range(n_ev)]
    # u of each piece at its start; a stick's u is the series at its middle
    u0 = [float(x_at(0.5 * (te + t1) if ph == 0 else te)[0]) * zl for (te, ph), t1 in zip(events, ends)]
    for j, (_, ph) in enumerate(events):
        if ph != 0 and events[j - 1][1] == 0:  # a slip after a breakaway starts at the stuck u
            u0[j] = u0[j - 1]
    return [stability.Segment(int(ph), te / w, t1 / w, u) for (te, ph), t1, u in zip(events, ends, u0)]


def floquet_of_dlft(sol: PeriodicSolution):
    """Floquet multipliers of the orbit a DLFT solution describes: its stick/slip
    pattern and event instants (:func:`segments_of_dlft`) through the exact monodromy
    of :func:`hbfric.stability.floquet_from_segments` (closed-form slip flows, saltation
    at every event). ``None`` when the solve did not converge or its samples show no
    periodic stick/slip pattern.

    The DLFT's events are only as good as its truncated, sampled balance: the multipliers
    carry the error of its event instants (see the module docstring's accuracy note).
    """
    return stability.floquet_of_hb(sol)


# ----------------------------------------------------------------------------------
# the public solve
# ----------------------------------------------------------------------------------
def solve_dlft(model: Oscillator, track: Track, options: DLFTOptions | None = None, *,
               guess=None) -> PeriodicSolution:
    """Periodic steady state by AFT harmonic balance with the Dynamic Lagrangian.

    Solves ``R(z) = L z + Lambda(z) - G = 0`` (module docstring) for the harmonics
    ``0..H`` of ``x = u / z_l``, with ``Lambda`` from the sequential stick/slip
    correction on ``N`` samples per period.

    Parameters
    ----------
    model : Oscillator
    track : Track
        A primary harmonic plus optional components at integer multiples of it
        (orders ``<= H``).
    options : DLFTOptions, optional
    guess : optional
        Initial state: a solution object with ``u_harmonics`` (a previous
        :class:`PeriodicSolution` of period ``T``), a complex array of ``u`` harmonics
        (m, :mod:`hbfric.fourier` convention), or a real
        vector of the ``2 H + 1`` non-dimensional unknowns. Default: the describing
        function (first harmonic with equivalent viscous damping); ignored when the
        track cannot break the suspension loose (``max |g| <= 1``, i.e. ``A <= 1``),
        where the locked state is returned.

    Returns
    -------
    PeriodicSolution
        ``method`` :attr:`Method.DLFT`, ``detail`` a :class:`DLFTDetail`. Non-convergence
        is reported in ``status`` (NOT_CONVERGED) and ``message``, never raised; so is a
        balance that converged to an orbit the motion cannot have (at an undamped
        primary resonance with too little friction, ``_unbounded_verdict``: UNBOUNDED,
        with the exact steady state's "unbounded response" message). A balance whose
        correction is not periodic is INCONSISTENT.

    Raises
    ------
    ValidationError
        On bad input; the message names the field (``model``, ``track``,
        ``options``, ``harmonics``, ``guess``, ...).
    """
    opts = DLFTOptions() if options is None else options
    if not isinstance(opts, DLFTOptions):
        raise ValidationError("options", options, "must be a DLFTOptions")
    if not isinstance(model, Oscillator):
        raise ValidationError("model", model, "must be an hbfric.Oscillator")
    if not isinstance(track, Track):
        raise ValidationError("track", track, "must be an hbfric.Track")
    nd = nondimensional(model, track)
    H, N = opts.harmonics, opts.n_samples
    if max(nd.p) > H:
        raise ValidationError("harmonics", H, f"must be >= the highest excitation order {max(nd.p)}")
    G = _forcing(nd, H)
    t0 = time.perf_counter()
    if _max_abs_g(nd) <= 1.0 + 1e-12:
        z = np.zeros(2 * H + 1)
        _, E, _, _ = _bases(H, N)
        g = E @ G
        return _finish(model, track, opts, nd, G, z, g, g, np.zeros(N), np.ones(N), 0.0, _Count(), Status.CONVERGED,
                       True,
                       "locked: the holding force never reaches mu_s N (max |k u + M eta''| <= mu_s N)",
                       time.perf_counter() - t0, 0.0, locked=True)
    how = "user guess"
    if guess is None:
        z0, how = _describing_guess(model, track, nd, H)
    else:
        z0 = _guess_vector(guess, model, H)
    funs, bt = _compiled(H, N, int(opts.passes), opts.formulation == "velocity", bool(opts.subsample))
    P = np.array([nd.Omega**2, 2.0 * nd.zeta * nd.Omega, nd.r, opts.epsilon])
    eps_rule = opts.epsilon == default_epsilon(H)
    t0 = time.perf_counter()
    direct = guess is not None or H <= 25
    if direct:
        z, res, its, ok, why = _solve_retry(funs, z0, G, P, opts.tol, opts.max_iter)
    else:  # a describing-function guess is too far for H > 25: start on the ladder
        z, res, its, ok, why = z0, math.inf, _Count(), False, "skipped"
    if not ok and H > 1:
        # globalisation: climb a ladder of harmonic counts from the same guess, each
        # rung's solution the next rung's guess (measured: turns most stick-slip
        # failures from the describing function into convergence)
        zr, total, rungs = z0, its, []
        ladder = [h for h in (1, 3, 7, 15, 25, 50, 100) if h < H and h >= max(nd.p)] + [H]
        for Hr in ladder:
            Gr = _forcing(nd, Hr)
            zg = _from_complex(_to_complex(zr), Hr)
            fr, btr = _compiled(Hr, opts.n_samples if Hr == H else default_samples(Hr), int(opts.passes),
                                opts.formulation == "velocity", bool(opts.subsample))
            bt += btr
            Pr = P.copy()
            if eps_rule:
                Pr[3] = default_epsilon(Hr)
            zs, rs, it_r, ok_r, _ = _solve_retry(fr, zg, Gr, Pr, opts.tol, opts.max_iter)
            total += it_r
            rungs.append(f"H={Hr}:{'ok' if ok_r else 'failed'}")
            if ok_r:
                zr = zs
            if Hr == H:
                z, res, ok = zs, rs, ok_r
        its = total
        tag = "converged" if ok else f"not converged: residual {res:.3g} > tol {opts.tol:.3g}"
        why = (f"{tag} after climbing the harmonic ladder ({', '.join(rungs)}; "
               f"{'direct solve failed' if direct else 'no direct solve for H > 25 from the describing function'})")
    lam, alt, frac, stw, mism = [np.asarray(v, dtype=float).ravel() for v in funs[2](z, G, P)]
    elapsed = time.perf_counter() - t0
    periodic = float(mism[0]) <= 1e-9 * max(1.0, float(np.max(np.abs(z))))
    status = Status.CONVERGED if ok else Status.NOT_CONVERGED
    if ok and not periodic:
        why = "converged, but the stick/slip correction is not periodic (no slip in the period?)"
    unbounded = _unbounded_verdict(model, track, nd, G)
    if unbounded is not None:
        status = Status.UNBOUNDED
        why = (f"not converged: no bounded steady state -- {unbounded} (the balance reached u1 = "
               f"{abs(_to_complex(z)[1]) * model.lock_zone:.3g} m, residual {res:.3g})")
    why = f"{why}; initial guess: {how}"
    return _finish(model, track, opts, nd, G, z, lam, alt, frac, stw, res, its, status, periodic, why, elapsed, bt)

"""Closed-form response of the linear part to the harmonics above H (derivation: derivations/tails.md).

Owns the analytic tail of the multi-harmonic balance. The linear part, in
``tau = omega t`` (``' = d/dtau``), is

    M omega^2 u'' + c omega u' + k u = q(tau).

If ``q`` (for the friction force: ``q = -F``) has a jump ``J`` of its ``m``-th
tau-derivative at ``tau_j`` (m = 0: a jump, m = 1: a kink, ...), its harmonics carry
``J S_m(tau - tau_j)``, with the Bernoulli-type sawtooth

    S_m(x) = (1/pi) sum_{n>=1} Im[e^{i n x} / (i^m n^(m+1))],
    S_0(x) = (pi - x)/(2 pi) on (0, 2 pi),  S_m' = S_{m-1},  zero mean,

and the linear part answers harmonic by harmonic with ``R(n) = 1/(k - M omega^2 n^2 +
i c omega n)``. :func:`tail` is the sum of those answers over ``n > H`` only: the
closed-form full sum (the periodic solution of the ODE forced by ``S_m``) minus the
finite sum ``n <= H``. It is exact (no truncation), smooth in every argument, and
works on numpy arrays or casadi symbols. For ``H = 0`` it is the full periodic
response. :func:`force_tail` assembles these tails for a piecewise friction force
from its jumps (``hbfric.kernels.fourier.piecewise_jumps``), with a remainder from the jump orders
left out.

:func:`friction_response` is the exact periodic response (all harmonics) of the linear
part to a piecewise friction force -- piecewise particular solutions plus periodic
homogeneous solutions that restore continuity of ``u`` and ``u'`` at the bounds -- and
:func:`friction_response_tail` its harmonics above ``H``: an exact tail with no
remainder, for stick pieces with any excitation order (the piece holding ``tau`` must
be named, which the event conditions know).

Restrictions: underdamped (``c < 2 sqrt(k M)``); the closed form is singular when
``c = 0`` and ``omega0/omega`` is an integer (a harmonic in exact resonance); near such
a point the subtraction loses digits (about ``log10(1/dist)``). ``H`` is a number.

The closed forms are printed by sympy into ``hbfric._generated.tails`` as functions of
the linear part in resonance-safe variables (:func:`_linear_part`, computed here once
per call); this module validates, reduces the position into one period and adds the
finite sums.
"""

from __future__ import annotations

import numpy as _np

from .._generated import tails as _g
from ..errors import ValidationError
from . import fourier as _fourier
from . import namespace as _ns

__all__ = [
    "tail",
    "full_response",
    "jump_tail",
    "kink_tail",
    "force_tail",
    "friction_response",
    "friction_response_tail",
    "locate_piece",
    "sawtooth",
    "sawtooth_tail",
    "bernoulli_sum",
    "cos_over_n2_minus_a2",
    "ORDERS",
    "DERIVS",
]


def _linear_part(M, c, k, omega, xp):
    """The linear part in the variables of the generated closed forms.

    ``m2 = M omega^2``, ``sigma = -c omega/(2 m2)``, ``w2 = k/m2``, ``nu = sqrt(w2 -
    sigma^2)`` (the damped frequency in units of ``omega``), and the cancellation-free
    ``e1 = exp(2 pi sigma) - 1``, ``s2 = sin^2(pi r)``, ``S = sin(2 pi r)`` with ``r =
    nu - round(nu)``: near a harmonic resonance (``nu`` close to an integer with ``c =
    0``) ``exp(2 pi sigma)`` and ``cos(2 pi nu)`` are both close to 1, and forming
    ``1 - cos(2 pi nu) = 2 s2`` from ``r`` keeps every digit. ``r`` itself is formed as
    ``(w2 - n0^2 - sigma^2)/(nu + n0)``, which has full relative accuracy.

    Returns
    -------
    m2, sigma, nu, w2, e1, s2, S
    """
    m2 = M * omega**2
    c1 = c * omega
    sigma = -c1 / (2 * m2)
    w2 = k / m2
    nu = xp.sqrt(w2 - sigma**2)
    e1 = xp.expm1(2 * xp.pi * sigma)
    n0 = xp.floor(nu + 0.5)
    r = ((k - m2 * n0**2) / m2 - sigma**2) / (nu + n0)
    s2 = xp.sin(xp.pi * r) ** 2
    S = xp.sin(2 * xp.pi * r)
    return m2, sigma, nu, w2, e1, s2, S


def _reduce(x, xp):
    """``x`` shifted by whole periods into ``[0, 2 pi)``."""
    return x - 2 * xp.pi * xp.floor(x / (2 * xp.pi))


def _periodic(generated, reduce):
    """A kernel ``f(x, M, c, k, omega, xp)`` from a generated function of the linear part."""

    def kernel(x, M, c, k, omega, xp):
        xp = _ns.select(xp, x, M, c, k, omega)
        return generated(_reduce(x, xp) if reduce else x, *_linear_part(M, c, k, omega, xp), xp)

    kernel.__doc__ = generated.__doc__
    return kernel


def _particular(generated):
    """A kernel ``f(x, p, alpha, beta, M, c, k, omega, xp)`` from a generated particular solution."""

    def kernel(x, p, alpha, beta, M, c, k, omega, xp):
        return generated(x, p, alpha, beta, M * omega**2, c * omega, k, xp)

    kernel.__doc__ = generated.__doc__
    return kernel


def _of_position(generated):
    """A kernel ``f(x, *args, xp)`` for any real ``x`` from a generated function on ``[0, 2 pi)``."""

    def kernel(x, *args):
        xp = args[-1]
        return generated(_reduce(x, xp), *args)

    kernel.__doc__ = generated.__doc__
    return kernel


#: ``sum_{n>=1} cos(n x)/(n^2 - a^2)`` in closed form, ``f(x, a, xp)``, any real x
_cos_n2a2_full = _of_position(_g.cos_n2a2)


ORDERS = 4  #: orders m available: jumps of q, q', ..., q^(ORDERS-1)
DERIVS = 3  #: derivatives d available: u, u', ..., u^(DERIVS-1)

#: full sums (all n >= 1) of the response to a unit jump of q^(m), ``f(x, M, c, k, omega, xp)``
_FULL = {(m, d): _periodic(getattr(_g, f"full_m{m}_d{d}"), True) for m in range(ORDERS) for d in range(DERIVS)}
#: the Bernoulli-type sawtooths S_m, ``f(x, xp)``, any real x
_SAW = [_of_position(getattr(_g, f"sawtooth_m{m}")) for m in range(ORDERS)]


def _check_md(order, deriv):
    m, d = int(order), int(deriv)
    if not (0 <= m < ORDERS) or m != order:
        raise ValidationError("order", order, f"must be an integer in 0..{ORDERS - 1}")
    if not (0 <= d < DERIVS) or d != deriv:
        raise ValidationError("deriv", deriv, f"must be an integer in 0..{DERIVS - 1}")
    return m, d


def _check_H(H):
    if int(H) != H or H < 0:
        raise ValidationError("H", H, "must be an integer >= 0")
    return int(H)


def _finite(m, d, x, H, M, c, k, omega, xp, odd):
    """sum_{n=1}^{H} Im[(i n)^d R(n) e^{inx} / (pi i^m n^(m+1))] (odd n only if ``odd``)."""
    n = _np.arange(1, H + 1, dtype=float)
    if odd:
        n = n[n % 2 == 1]
    if n.size == 0:
        return 0.0
    q = (d - m) % 4
    N = xp.over(n, x, M, c, k, omega)
    K = k - M * omega**2 * N**2
    Cn = c * omega * N
    th = N * x + q * _np.pi / 2
    w = xp.over(n ** (d - m - 1) / _np.pi, x, M, c, k, omega)
    return xp.total(w * (K * xp.sin(th) - Cn * xp.cos(th)) / (K**2 + Cn**2))


def tail(order, deriv, x, H, M, c, k, omega, odd=False, xp=None):
    r"""Response above H to a unit jump of ``q^(order)`` at ``x = 0``.

    .. math::

        T_{m,d}(x; H) = \sum_{n>H} \operatorname{Im}\Big[\frac{(in)^d R(n)\, e^{inx}}{\pi\, i^m n^{m+1}}\Big],
        \qquad R(n) = \frac{1}{k - M\omega^2 n^2 + i c\omega n}

    Parameters
    ----------
    order : int
        ``m``: 0 for a jump of ``q``, 1 for a kink (jump of ``dq/dtau``), up to ``ORDERS - 1``.
    deriv : int
        ``d``: 0 gives ``u``, 1 gives ``du/dtau``, 2 gives ``d^2u/dtau^2`` (multiply by
        ``omega^d`` for time derivatives).
    x : float, array or casadi scalar
        Position relative to the jump, ``x = tau - tau_j`` (any real; reduced mod 2 pi).
    H : int
        Harmonics ``n <= H`` are excluded (``H = 0``: the full periodic response).
    M, c, k, omega : float or casadi scalar
        Linear part (any consistent units, e.g. non-dimensional with ``omega = 1``).
    odd : bool
        Sum over odd ``n`` only (``= (T(x) - T(x + pi))/2``): the tail of a half-wave
        antisymmetric pair of jumps (``J`` at ``tau_j``, ``-J`` at ``tau_j + pi``) is
        ``2 J`` times this.

    Returns
    -------
    The tail, shaped like ``x`` (casadi: a scalar expression).

    Notes
    -----
    ``u`` and ``u'`` are continuous in ``x``; for ``order = 0``, ``deriv = 2`` the
    value jumps at ``x = 0`` (mod 2 pi) and the function returns the right limit.
    ``d T / d tau_j = -T_{m,d+1}`` and ``T_{m,d}' = T_{m-1,d}`` -- casadi's AD finds
    these by itself.
    """
    m, d = _check_md(order, deriv)
    H = _check_H(H)
    xp = _ns.select(xp, x, M, c, k, omega)
    if odd:
        return 0.5 * (_FULL[m, d](x, M, c, k, omega, xp) - _FULL[m, d](x + _np.pi, M, c, k, omega, xp)) \
            - _finite(m, d, x, H, M, c, k, omega, xp, True)
    return _FULL[m, d](x, M, c, k, omega, xp) - _finite(m, d, x, H, M, c, k, omega, xp, False)


def full_response(order, deriv, x, M, c, k, omega, xp=None):
    """The full sum (every ``n >= 1``) of the response to a unit jump of ``q^(order)`` at
    ``x = 0``, ``d``-th derivative: ``T_{m,d}(x; H = 0)`` of :func:`tail`, without its
    (empty) finite sum. ``x`` any real (numpy array or casadi scalar)."""
    m, d = _check_md(order, deriv)
    return _FULL[m, d](x, M, c, k, omega, _ns.select(xp, x, M, c, k, omega))


def jump_tail(x, H, J, M, c, k, omega, deriv=0, odd=False, xp=None):
    """Tail above H of the response to a jump ``J`` of ``q`` at ``x = 0``: ``J * tail(0, deriv, ...)``."""
    return J * tail(0, deriv, x, H, M, c, k, omega, odd=odd, xp=xp)


def kink_tail(x, H, K, M, c, k, omega, deriv=0, odd=False, xp=None):
    """Tail above H of the response to a kink (jump ``K`` of ``dq/dtau``) at ``x = 0``: ``K * tail(1, deriv, ...)``."""
    return K * tail(1, deriv, x, H, M, c, k, omega, odd=odd, xp=xp)


def force_tail(tau, H, bounds, levels, stick, M, c, k, omega, p=(), alpha=(), beta=(),
               orders=2, deriv=0, xp=None):
    """Tail above H of the response of the linear part to a piecewise friction force.

    The friction force enters as ``q = -F`` (``M u'' + c u' + k u + F = ...``). With the
    jumps ``J_{i,m}`` of ``F^(m)`` at the bounds (``fourier.piecewise_jumps``),

        u_tail^(d)(tau) = - sum_i sum_{m < orders} J_{i,m} T_{m,d}(tau - tau_i; H).

    For slip-only forces (piecewise constant) ``orders = 1`` is already exact; a stick
    piece with excitation ``p`` leaves a remainder of relative size about
    ``(p/H)^orders`` of the next order's tail.

    Parameters
    ----------
    tau : float, array or casadi scalar
        Where to evaluate.
    H : int
    bounds, levels, stick, p, alpha, beta
        The full-period piecewise force, as in ``fourier.piecewise_coeffs``
        (``bounds[-1] = bounds[0] + 2 pi``).
    M, c, k, omega : linear part.
    orders : int
        How many jump orders to include (1 .. ORDERS).
    deriv : int
        0: ``u``, 1: ``du/dtau``, 2: ``d^2u/dtau^2``.
    """
    if not (1 <= int(orders) <= ORDERS):
        raise ValidationError("orders", orders, f"must be in 1..{ORDERS}")
    xp = _ns.select(xp, tau, list(bounds), list(levels), list(alpha), list(beta), M, c, k, omega)
    out = 0.0
    for m in range(int(orders)):
        jumps = _fourier.piecewise_jumps(m, bounds, levels, stick, p, alpha, beta, xp=xp)
        for tj, J in zip(bounds[:-1], jumps):
            out = out - J * tail(m, deriv, tau - tj, H, M, c, k, omega, xp=xp)
    return out


#: periodic homogeneous responses with a unit jump of u (j = 0) or u' (j = 1) at 0,
#: ``f(x, M, c, k, omega, xp)`` for x in [0, 2 pi] (not reduced: 2 pi is the left limit)
_GREEN = {(j, d): _periodic(getattr(_g, f"green_j{j}_d{d}"), False) for j in (0, 1) for d in range(DERIVS)}
#: particular responses to p^2 (alpha cos p x + beta sin p x), ``f(x, p, alpha, beta, M, c, k, omega, xp)``
_PART = [_particular(getattr(_g, f"part_d{d}")) for d in range(DERIVS)]


def _piece_particular(i, tau, deriv, levels, stick, M, c, k, omega, p, alpha, beta, xp):
    """Particular response to ``q = -F_i`` of piece ``i`` (its own formula, continued everywhere)."""
    out = -levels[i] / k if deriv == 0 else 0.0 * levels[i]
    if stick[i]:
        for pp, al, be in zip(p, alpha, beta):
            out = out - _PART[deriv](tau, _ns.order(pp), al, be, M, c, k, omega, xp)
    return out


def _check_period(bounds):
    if _fourier._is_numeric(bounds[0], bounds[-1]) and abs(float(bounds[-1]) - float(bounds[0]) - 2 * _np.pi) > 1e-9:
        raise ValidationError("bounds", bounds, "must span one full period: bounds[-1] = bounds[0] + 2 pi")


def locate_piece(tau, bounds):
    """The piece holding ``tau`` (numeric): ``(i, t)`` with ``bounds[i] <= t <= bounds[i+1]``,
    ``t = tau`` shifted by whole periods (arrays: element-wise)."""
    b = _np.asarray([float(v) for v in bounds])
    t = b[0] + _np.mod(_np.asarray(tau, dtype=float) - b[0], 2 * _np.pi)
    i = _np.clip(_np.searchsorted(b, t, side="right") - 1, 0, len(b) - 2)
    return i, t


def friction_response(tau, piece, bounds, levels, stick, M, c, k, omega, p=(), alpha=(), beta=(),
                      deriv=0, xp=None):
    """Exact periodic response of the linear part to a piecewise friction force (all harmonics).

    Solves ``M omega^2 u'' + c omega u' + k u = -F(tau)`` exactly, for ``F`` the full-period
    piecewise force of ``fourier.piecewise_coeffs``. On piece ``i`` the response is the
    piece's particular solution ``u_i`` plus periodic homogeneous responses to the jumps
    of the particular solutions at the bounds:

        u(tau) = u_i(tau) + sum_j [D_j G_0(tau - tau_j) + D'_j G_1(tau - tau_j)],
        D_j = -(u_j(tau_j) - u_{j-1}(tau_j)),  D'_j = -(u_j'(tau_j) - u_{j-1}'(tau_j)),

    with ``G_0`` (``G_1``) the periodic homogeneous solution whose value (slope) jumps by
    one at 0, so that ``u`` and ``u'`` are continuous. No truncation, no remainder.

    Parameters
    ----------
    tau : float, array or casadi scalar
        Where to evaluate, inside piece ``piece``: ``bounds[piece] <= tau <= bounds[piece+1]``
        (not reduced: pass it in the same unwrapped range as the bounds; at a bound the
        value is the limit from inside the piece).
    piece : int or None
        The piece holding ``tau``; ``None`` (numpy only) locates it (mod 2 pi).
    bounds, levels, stick, p, alpha, beta
        The force, as in ``fourier.piecewise_coeffs``; ``bounds[-1] = bounds[0] + 2 pi``.
    M, c, k, omega : linear part (any consistent units).
    deriv : int
        0: ``u``, 1: ``du/dtau``, 2: ``d^2u/dtau^2``.
    """
    _fourier._check_sequence(bounds, levels, stick, p, alpha, beta)
    _check_period(bounds)
    m, d = len(levels), int(deriv)
    _check_md(0, d)
    if piece is None:
        if xp is not None and xp is not _ns.NUMPY and getattr(xp, "name", xp) != "numpy":
            raise ValidationError("piece", piece, "must be given for casadi expressions")
        idx, t = locate_piece(tau, bounds)
        out = _np.zeros(_np.shape(t))
        for i in _np.unique(idx):
            sel = idx == i
            out[sel] = friction_response(t[sel], int(i), bounds, levels, stick, M, c, k, omega, p, alpha,
                                         beta, d, xp=_ns.NUMPY)
        return out if _np.ndim(tau) else float(out)
    i = int(piece)
    if not 0 <= i < m:
        raise ValidationError("piece", piece, f"must be in 0..{m - 1}")
    xp = _ns.select(xp, tau, list(bounds), list(levels), list(alpha), list(beta), M, c, k, omega)
    args = (levels, stick, M, c, k, omega, p, alpha, beta, xp)
    out = _piece_particular(i, tau, d, *args)
    for j in range(m):
        tj = bounds[j]
        jl, tl = (j - 1, tj) if j else (m - 1, bounds[m])
        D0 = -(_piece_particular(j, tj, 0, *args) - _piece_particular(jl, tl, 0, *args))
        D1 = -(_piece_particular(j, tj, 1, *args) - _piece_particular(jl, tl, 1, *args))
        xj = tau - tj + (2 * _np.pi if j > i else 0.0)
        out = out + D0 * _GREEN[0, d](xj, M, c, k, omega, xp) + D1 * _GREEN[1, d](xj, M, c, k, omega, xp)
    return out


def _mean(bounds, levels, stick, p, alpha, beta, xp):
    F0 = 0.0
    for i in range(len(levels)):
        F0 = F0 + _fourier.const_piece_mean(bounds[i], bounds[i + 1], levels[i], xp=xp)
        if stick[i]:
            for pp, al, be in zip(p, alpha, beta):
                F0 = F0 + _fourier.harmonic_piece_mean(bounds[i], bounds[i + 1], pp, al, be, xp=xp)
    return F0


def friction_response_tail(tau, piece, H, bounds, levels, stick, M, c, k, omega, p=(), alpha=(), beta=(),
                           deriv=0, xp=None):
    """Exact tail: :func:`friction_response` minus its harmonics ``n <= H`` (and the mean).

    The harmonics ``n <= H`` of the response to ``-F`` are ``u_n = (X K - Y C) cos n tau +
    (X C + Y K) sin n tau`` over ``K^2 + C^2``, with ``X = -Fc_n``, ``Y = -Fs_n`` (exact, from
    ``fourier.piecewise_coeffs``), ``K = k - M omega^2 n^2``, ``C = c omega n``; the mean is
    ``-F0/k``. Unlike :func:`force_tail` this has no remainder at all (stick pieces with any
    excitation order included); the price is that the piece holding ``tau`` must be known.
    """
    H = _check_H(H)
    d = int(deriv)
    if piece is None:
        idx, t = locate_piece(tau, bounds)
        out = _np.zeros(_np.shape(t))
        for i in _np.unique(idx):
            sel = idx == i
            out[sel] = friction_response_tail(t[sel], int(i), H, bounds, levels, stick, M, c, k, omega, p,
                                              alpha, beta, d, xp=_ns.NUMPY)
        return out if _np.ndim(tau) else float(out)
    xp = _ns.select(xp, tau, list(bounds), list(levels), list(alpha), list(beta), M, c, k, omega)
    out = friction_response(tau, piece, bounds, levels, stick, M, c, k, omega, p, alpha, beta, d, xp=xp)
    if d == 0:
        out = out + _mean(bounds, levels, stick, p, alpha, beta, xp) / k
    if H:
        n = _np.arange(1, H + 1, dtype=float)
        _, Fc, Fs = _fourier.piecewise_coeffs(n, bounds, levels, stick, p, alpha, beta, xp=xp)
        N = xp.over(n, tau)
        if xp is _ns.NUMPY:
            shape = (-1,) + (1,) * _np.ndim(tau)
            Fc, Fs = _np.reshape(Fc, shape), _np.reshape(Fs, shape)
        K = k - M * omega**2 * N**2
        C = c * omega * N
        D = K**2 + C**2
        U = (-Fc * K + Fs * C) / D
        V = (-Fc * C - Fs * K) / D
        th = N * tau + d * _np.pi / 2
        out = out - xp.total(N**d * (U * xp.cos(th) + V * xp.sin(th)))
    return out


def sawtooth(order, x, xp=None):
    """``S_m(x) = (1/pi) sum_{n>=1} Im[e^{inx}/(i^m n^(m+1))]`` in closed form (a Bernoulli polynomial)."""
    m, _ = _check_md(order, 0)
    xp = _ns.select(xp, x)
    return _SAW[m](x, xp)


def bernoulli_sum(order, x, H=0, xp=None):
    """``sum_{n>H} Im[e^{inx}/(i^m n^(m+1))]``: m = 0: ``sum sin(nx)/n``, 1: ``-sum cos(nx)/n^2``,
    2: ``-sum sin(nx)/n^3``, 3: ``sum cos(nx)/n^4`` (closed form minus the finite sum)."""
    m, _ = _check_md(order, 0)
    H = _check_H(H)
    xp = _ns.select(xp, x)
    out = _np.pi * _SAW[m](x, xp)
    if H:
        n = _np.arange(1, H + 1, dtype=float)
        th = xp.over(n, x) * x - m * _np.pi / 2
        out = out - xp.total(xp.over(1.0 / n ** (m + 1), x) * xp.sin(th))
    return out


def sawtooth_tail(order, x, H, xp=None):
    """``S_m`` restricted to the harmonics ``n > H``: ``bernoulli_sum(order, x, H) / pi``."""
    return bernoulli_sum(order, x, H, xp=xp) / _np.pi


def cos_over_n2_minus_a2(x, a, H=0, odd=False, xp=None):
    """``sum_{n>H} cos(n x)/(n^2 - a^2)`` (odd ``n`` only if ``odd``), ``a`` not an integer.

    Closed form ``1/(2a^2) - pi cos(a(pi - x))/(2 a sin(pi a))`` on ``[0, 2 pi]``, minus the
    finite sum; the odd part is ``(f(x) - f(x + pi))/2``.
    """
    H = _check_H(H)
    xp = _ns.select(xp, x, a)
    if odd:
        out = 0.5 * (_cos_n2a2_full(x, a, xp) - _cos_n2a2_full(x + _np.pi, a, xp))
    else:
        out = _cos_n2a2_full(x, a, xp)
    n = _np.arange(1, H + 1, dtype=float)
    if odd:
        n = n[n % 2 == 1]
    if n.size:
        N = xp.over(n, x, a)
        out = out - xp.total(xp.cos(N * x) / (N**2 - a**2))
    return out

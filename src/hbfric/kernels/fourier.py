"""Exact Fourier coefficients of the piecewise friction force (derivation: derivations/fourier.md).

Owns the closed forms of the harmonics of a force that is, over one period in
``tau = omega t``, a sequence of pieces ``[tau_i, tau_{i+1}]``, each

    F_i(tau) = level_i + stick_i * sum_p p^2 (alpha_p cos p tau + beta_p sin p tau)

(slip: ``level = +-mu_k N``, ``stick = False``; stick at ``u_s``: ``level = -k u_s``,
``stick = True``, where ``-M eta'' = sum_p p^2 (alpha_p cos p tau + beta_p sin p tau)``,
i.e. ``(alpha_p, beta_p) = M omega^2 (a_p, b_p)`` for ``eta = sum_p a_p cos p tau +
b_p sin p tau``), with the Fourier convention

    F(tau) ~ F0 + sum_{n>=1} (Fc_n cos n tau + Fs_n sin n tau),
    Fc_n = (1/pi) int F cos n tau,  Fs_n = (1/pi) int F sin n tau,  F0 = (1/2pi) int F.

The per-piece closed forms and their derivatives are printed by sympy into
``hbfric._generated.fourier``; this module validates the arguments, chooses the math
namespace, blends the resonant projections ``n == p`` into the general ones, and
assembles a whole piece sequence.

Interval convention: a piece ``[ta, tb]`` has ``ta <= tb <= ta + 2 pi`` and may lie
anywhere on the real line; it stands for the set ``[ta, tb] mod 2 pi`` (so a piece
that wraps around 2 pi is written with ``tb > 2 pi``, e.g. ``[5.5, 7.0]``; never with
``tb < ta``). All integrands are 2 pi-periodic, so no case distinction is needed. A
zero-length piece contributes zero and still has the right derivatives.

Orders ``n`` (harmonics, >= 1; the mean has its own functions) and ``p`` (excitation
harmonics, >= 1) are numbers; every other argument may be a float, a numpy array
broadcasting against ``n``, or a casadi SX/MX scalar (``xp=None`` detects it; see
:mod:`hbfric.kernels.namespace`). Results over ``n`` are numpy arrays shaped like ``n``
or casadi columns.
"""

from __future__ import annotations

import numpy as _np

from .._generated import fourier as _g
from ..errors import ValidationError
from . import namespace as _ns

__all__ = [
    "const_piece_mean",
    "const_piece_mean_grad",
    "const_piece_coeffs",
    "const_piece_coeffs_grad",
    "harmonic_piece_mean",
    "harmonic_piece_mean_grad",
    "harmonic_piece_coeffs",
    "harmonic_piece_coeffs_grad",
    "piece_value",
    "piecewise_coeffs",
    "piecewise_coeffs_grad",
    "piecewise_jumps",
]

_CONST = ("ta", "tb", "s")
_HARM = ("ta", "tb", "alpha", "beta")


def _pairs(names, flat):
    """``{name: (dFc, dFs)}`` from the generated flat tuple ``(dFc/dx0, dFs/dx0, dFc/dx1, ...)``."""
    return {nm: (flat[2 * i], flat[2 * i + 1]) for i, nm in enumerate(names)}


def const_piece_mean(ta, tb, s, xp=None):
    """Mean of a constant piece: ``F0 = s (tb - ta) / (2 pi)``."""
    xp = _ns.select(xp, ta, tb, s)
    return _g.const_piece_mean(ta, tb, s, xp)


def const_piece_mean_grad(ta, tb, s, xp=None):
    """Partial derivatives of :func:`const_piece_mean`: dict ``{"ta", "tb", "s"}``."""
    xp = _ns.select(xp, ta, tb, s)
    return dict(zip(_CONST, _g.const_piece_mean_grad(ta, tb, s, xp)))


def const_piece_coeffs(n, ta, tb, s, xp=None):
    r"""Fourier coefficients of a constant piece ``F = s`` on ``[ta, tb]``.

    .. math::

        F^c_n = \frac{s}{\pi n} (\sin n\tau_b - \sin n\tau_a), \qquad
        F^s_n = \frac{s}{\pi n} (\cos n\tau_a - \cos n\tau_b)

    Parameters
    ----------
    n : array_like of int
        Harmonic orders, >= 1.
    ta, tb : float, array or casadi scalar
        Bounds, ``ta <= tb <= ta + 2 pi``.
    s : float, array or casadi scalar
        The force level (``+-mu_k N`` in slip, ``-k u_s`` in stick).
    xp : namespace, optional

    Returns
    -------
    Fc, Fs : arrays over n (or casadi columns)
    """
    xp = _ns.select(xp, ta, tb, s)
    return _g.const_piece_coeffs(xp.num(_ns.orders(n)), ta, tb, s, xp)


def const_piece_coeffs_grad(n, ta, tb, s, xp=None):
    """Partial derivatives of :func:`const_piece_coeffs`.

    Returns
    -------
    dict
        ``{"ta": (dFc/dta, dFs/dta), "tb": (...), "s": (...)}``; e.g.
        ``dFc/dtb = s cos(n tb) / pi``.
    """
    xp = _ns.select(xp, ta, tb, s)
    return _pairs(_CONST, _g.const_piece_coeffs_grad(xp.num(_ns.orders(n)), ta, tb, s, xp))


def harmonic_piece_mean(ta, tb, p, alpha, beta, xp=None):
    """Mean of a harmonic piece ``F = p^2 (alpha cos p tau + beta sin p tau)`` on ``[ta, tb]``.

    ``F0 = p (alpha (sin p tb - sin p ta) + beta (cos p ta - cos p tb)) / (2 pi)``.
    """
    xp = _ns.select(xp, ta, tb, alpha, beta)
    return _g.harmonic_piece_mean(ta, tb, _ns.order(p), alpha, beta, xp)


def harmonic_piece_mean_grad(ta, tb, p, alpha, beta, xp=None):
    """Partial derivatives of :func:`harmonic_piece_mean`: dict ``{"ta", "tb", "alpha", "beta"}``."""
    xp = _ns.select(xp, ta, tb, alpha, beta)
    return dict(zip(_HARM, _g.harmonic_piece_mean_grad(ta, tb, _ns.order(p), alpha, beta, xp)))


def _blend_resonant(n, ta, tb, p, alpha, beta, xp, general, resonant):
    """Evaluate ``general`` over ``n`` and replace the entries ``n == p`` by ``resonant``.

    The general-position closed form divides by ``n - p``; the resonant entries are
    evaluated there at the dummy order ``p + 1`` and then masked with the numeric weight
    ``w = [n == p]`` as ``out (1 - w) + resonant w`` (a numeric mask keeps one casadi
    expression for every ``n``).
    """
    xp = _ns.select(xp, ta, tb, alpha, beta)
    n = _ns.orders(n)
    p = _ns.order(p)
    res = n == p
    out = general(xp.num(_np.where(res, p + 1.0, n)), ta, tb, p, alpha, beta, xp)
    if res.any():
        w = xp.num(res.astype(float))
        out = tuple(o * (1 - w) + r * w for o, r in zip(out, resonant(ta, tb, p, alpha, beta, xp)))
    return out


def harmonic_piece_coeffs(n, ta, tb, p, alpha, beta, xp=None):
    r"""Fourier coefficients of a harmonic piece ``F = p^2 (alpha cos p tau + beta sin p tau)`` on ``[ta, tb]``.

    General position (n != p), from the product-to-sum formulas,

    .. math::

        F^c_n = \frac{p^2}{\pi}\Big[\alpha \Big(\frac{\sin(n-p)\tau}{2(n-p)}
                + \frac{\sin(n+p)\tau}{2(n+p)}\Big)
                + \beta \Big(\frac{\cos(n-p)\tau}{2(n-p)}
                - \frac{\cos(n+p)\tau}{2(n+p)}\Big)\Big]_{\tau_a}^{\tau_b}

    (and likewise ``Fs_n``); in resonance (n == p) the ``1/(n-p)`` terms become
    ``(tau_b - tau_a)/2`` (for the ``alpha cos`` / ``beta sin`` projections) and zero. The branch
    is chosen per entry of ``n`` by a numeric mask.

    Parameters
    ----------
    n : array_like of int
        Harmonic orders, >= 1.
    ta, tb : bounds, ``ta <= tb <= ta + 2 pi``
    p : int
        Excitation harmonic order, >= 1.
    alpha, beta : float, array or casadi scalar
        ``M omega^2`` times the track's ``cos``/``sin`` coefficients of harmonic ``p``.

    Returns
    -------
    Fc, Fs : arrays over n (or casadi columns)
    """
    return _blend_resonant(n, ta, tb, p, alpha, beta, xp, _g.harmonic_piece_coeffs,
                           _g.harmonic_piece_coeffs_resonant)


def harmonic_piece_coeffs_grad(n, ta, tb, p, alpha, beta, xp=None):
    """Partial derivatives of :func:`harmonic_piece_coeffs`.

    Returns
    -------
    dict
        ``{"ta": (dFc, dFs), "tb": (...), "alpha": (...), "beta": (...)}``.
    """
    flat = _blend_resonant(n, ta, tb, p, alpha, beta, xp, _g.harmonic_piece_coeffs_grad,
                           _g.harmonic_piece_coeffs_resonant_grad)
    return _pairs(_HARM, flat)


def _is_numeric(*xs):
    """Whether every value is a plain number (casadi values, even DM, are not checked)."""
    if any(_ns._is_casadi(x) for x in xs):
        return False
    try:
        for x in xs:
            float(x)
        return True
    except (TypeError, ValueError):
        return False


def _check_sequence(bounds, levels, stick, p, alpha, beta):
    """Lengths consistent; numeric bounds non-decreasing and within one period."""
    m = len(levels)
    if len(bounds) != m + 1:
        raise ValidationError("bounds", bounds, f"must have len(levels) + 1 = {m + 1} entries")
    if len(stick) != m:
        raise ValidationError("stick", stick, f"must have len(levels) = {m} entries")
    if not (len(p) == len(alpha) == len(beta)):
        raise ValidationError("p", p, "p, alpha and beta must have equal lengths")
    if _is_numeric(*bounds):
        b = _np.asarray([float(x) for x in bounds])
        if _np.any(_np.diff(b) < 0):
            raise ValidationError("bounds", bounds, "must be non-decreasing")
        if b[-1] - b[0] > 2 * _np.pi * (1 + 1e-12):
            raise ValidationError("bounds", bounds, "must span at most one period 2 pi")


def piece_value(order, tau, level, stick, p=(), alpha=(), beta=(), xp=None):
    """The ``order``-th tau-derivative of one piece's force at ``tau``.

    ``d^m/dtau^m [level + stick sum_p p^2 (alpha_p cos p tau + beta_p sin p tau)]``
    ``= [m == 0] level + stick sum_p p^(2+m) (alpha_p cos(p tau + m pi/2) + beta_p sin(p tau + m pi/2))``.
    """
    xp = _ns.select(xp, tau, level, list(alpha), list(beta))
    m = int(order)
    out = level if m == 0 else 0.0
    if stick:
        for pp, a, b in zip(p, alpha, beta):
            pp = _ns.order(pp)
            ph = m * _np.pi / 2
            out = out + pp ** (2 + m) * (a * xp.cos(pp * tau + ph) + b * xp.sin(pp * tau + ph))
    return out


def piecewise_coeffs(n, bounds, levels, stick, p=(), alpha=(), beta=(), xp=None):
    """Fourier coefficients of a piecewise friction force.

    Parameters
    ----------
    n : array_like of int
        Harmonic orders, >= 1.
    bounds : sequence of m + 1 bounds ``tau_0 <= tau_1 <= ... <= tau_m``
        Piece ``i`` is ``[tau_i, tau_{i+1}]``. For a full period ``tau_m = tau_0 + 2 pi``;
        ``tau_0`` may be anywhere, so pieces may wrap around 2 pi; pieces may have zero length.
    levels : sequence of m levels
        Constant part of each piece: ``+-mu_k N`` (slip) or ``-k u_s`` (stick).
    stick : sequence of m bools
        Whether piece ``i`` carries the inertia term ``-M eta''``.
    p, alpha, beta : sequences of equal length
        Excitation orders and ``M omega^2`` times the track's cos/sin coefficients:
        ``-M eta'' = sum_p p^2 (alpha_p cos p tau + beta_p sin p tau)``.
    xp : namespace, optional

    Returns
    -------
    F0, Fc, Fs
        The mean and the arrays (casadi columns) of the cos and sin coefficients over ``n``.
    """
    _check_sequence(bounds, levels, stick, p, alpha, beta)
    xp = _ns.select(xp, list(bounds), list(levels), list(alpha), list(beta))
    F0 = 0.0
    Fc = 0.0
    Fs = 0.0
    for i, (lv, st) in enumerate(zip(levels, stick)):
        a, b = bounds[i], bounds[i + 1]
        F0 = F0 + const_piece_mean(a, b, lv, xp=xp)
        c, s_ = const_piece_coeffs(n, a, b, lv, xp=xp)
        Fc, Fs = Fc + c, Fs + s_
        if st:
            for pp, al, be in zip(p, alpha, beta):
                F0 = F0 + harmonic_piece_mean(a, b, pp, al, be, xp=xp)
                c, s_ = harmonic_piece_coeffs(n, a, b, pp, al, be, xp=xp)
                Fc, Fs = Fc + c, Fs + s_
    zero = 0.0 * xp.num(_ns.orders(n))
    return F0, Fc + zero, Fs + zero


def piecewise_coeffs_grad(n, bounds, levels, stick, p=(), alpha=(), beta=(), xp=None):
    """Exact partial derivatives of :func:`piecewise_coeffs`.

    Returns
    -------
    dict
        ``"bounds"``: list (one per bound) of ``(dF0, dFc, dFs)``;
        ``"levels"``: list (one per piece) of ``(dF0, dFc, dFs)``;
        ``"alpha"``, ``"beta"``: lists (one per excitation order) of ``(dF0, dFc, dFs)``.
        A bound shared by two pieces collects both pieces' terms (the jump of
        ``F(tau) cos(n tau) / pi`` across it).
    """
    _check_sequence(bounds, levels, stick, p, alpha, beta)
    xp = _ns.select(xp, list(bounds), list(levels), list(alpha), list(beta))
    zero = 0.0 * xp.num(_ns.orders(n))
    z3 = lambda: [0.0, zero, zero]  # noqa: E731
    dB = [z3() for _ in bounds]
    dL = [z3() for _ in levels]
    dA = [z3() for _ in p]
    dE = [z3() for _ in p]

    def add(acc, m0, cs):
        acc[0] = acc[0] + m0
        acc[1] = acc[1] + cs[0]
        acc[2] = acc[2] + cs[1]

    for i, (lv, st) in enumerate(zip(levels, stick)):
        a, b = bounds[i], bounds[i + 1]
        gm = const_piece_mean_grad(a, b, lv, xp=xp)
        gc = const_piece_coeffs_grad(n, a, b, lv, xp=xp)
        add(dB[i], gm["ta"], gc["ta"])
        add(dB[i + 1], gm["tb"], gc["tb"])
        add(dL[i], gm["s"], gc["s"])
        if st:
            for j, (pp, al, be) in enumerate(zip(p, alpha, beta)):
                gm = harmonic_piece_mean_grad(a, b, pp, al, be, xp=xp)
                gc = harmonic_piece_coeffs_grad(n, a, b, pp, al, be, xp=xp)
                add(dB[i], gm["ta"], gc["ta"])
                add(dB[i + 1], gm["tb"], gc["tb"])
                add(dA[j], gm["alpha"], gc["alpha"])
                add(dE[j], gm["beta"], gc["beta"])
    tup = lambda L: [tuple(x) for x in L]  # noqa: E731
    return {"bounds": tup(dB), "levels": tup(dL), "alpha": tup(dA), "beta": tup(dE)}


def piecewise_jumps(order, bounds, levels, stick, p=(), alpha=(), beta=(), xp=None):
    """Jumps of the ``order``-th tau-derivative of a full-period piecewise force.

    For a full period (``bounds[-1] == bounds[0] + 2 pi``), the jump at ``tau_i``
    (``i = 0 .. m-1``) is ``F_i^(order)(tau_i) - F_{i-1}^(order)(tau_i)``, where piece
    ``-1`` is the last piece evaluated at ``tau_m = tau_0 + 2 pi``. These feed the
    closed-form tails of :mod:`hbfric.kernels.tails` (order 0: jumps, order 1: kinks, ...).

    Returns
    -------
    list of m jumps (floats or casadi scalars), one per ``bounds[:-1]``.
    """
    _check_sequence(bounds, levels, stick, p, alpha, beta)
    m = len(levels)
    out = []
    for i in range(m):
        right = piece_value(order, bounds[i], levels[i], stick[i], p, alpha, beta, xp=xp)
        j = i - 1 if i > 0 else m - 1
        left = piece_value(order, bounds[i] if i > 0 else bounds[m], levels[j], stick[j], p, alpha, beta, xp=xp)
        out.append(right - left)
    return out

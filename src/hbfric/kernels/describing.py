"""First-harmonic describing functions of dry friction with stick (derivation: derivations/describing_functions.md).

Owns the closed forms of the classical single-harmonic approximation of

    M u'' + c u' + k u + F = -M eta''      (' = d/dt),   u ~ a cos(tau),  tau = omega t,

in a frame where ``tau = 0`` is a maximum of ``u`` and ``-M eta'' = alpha cos tau + beta
sin tau``. ``fk = mu_k N``, ``fs = mu_s N``. Pure slip: ``F ~ c_eq u'`` with
``c_eq = 4 fk/(pi omega a)``. Stick-slip: stuck at ``+a`` on ``[0, theta]`` (``F = -k a
+ alpha cos tau + beta sin tau``), slipping down on ``[theta, pi]`` (``F = -fk``), and
the half-wave antisymmetric continuation. The expressions are printed by sympy into
``hbfric._generated.describing``; this module picks the math namespace (numpy arrays
or casadi symbols, see :mod:`hbfric.kernels.namespace`). ``hbfric.harmonic_balance.describing`` turns
them into the response curve.
"""

from __future__ import annotations

from .._generated import describing as _g
from . import namespace as _ns

__all__ = [
    "slip_damping",
    "slip_amplitude",
    "stick_slip_first_harmonic",
    "stick_slip_equivalent",
    "stick_slip_branch",
]


def slip_damping(a, omega, fk, xp=None):
    """Equivalent viscous damping of pure sliding: ``c_eq = 4 fk / (pi omega a)``."""
    return _g.slip_damping(a, omega, fk, _ns.select(xp, a, omega, fk))


def slip_amplitude(P, M, c, k, omega, fk, xp=None):
    r"""Pure-slip describing-function amplitude for the forcing amplitude ``P = M omega^2 eta0``.

    Root of ``((k - M omega^2) a)^2 + (c omega a + 4 fk/pi)^2 = P^2``:

    .. math::

        a = \frac{-C f + \sqrt{(K^2 + C^2) P^2 - K^2 f^2}}{K^2 + C^2},\quad
        K = k - M\omega^2,\ C = c\omega,\ f = 4 f_k/\pi

    (real and positive only for ``P > f``; ``nan`` otherwise with numpy).
    """
    return _g.slip_amplitude(P, M, c, k, omega, fk, _ns.select(xp, P, M, c, k, omega, fk))


def stick_slip_first_harmonic(a, theta, alpha, beta, k, fk, xp=None):
    """First harmonic ``(Fc1, Fs1)`` of the stick-slip friction waveform.

    Coefficients of ``cos tau`` and ``sin tau``; stick at ``+a`` on ``[0, theta]``, slip
    on ``[theta, pi]``, half-wave antisymmetric.
    """
    return _g.stick_slip_first_harmonic(a, theta, alpha, beta, k, fk, _ns.select(xp, a, theta, alpha, beta, k, fk))


def stick_slip_equivalent(a, theta, alpha, beta, k, fk, omega, xp=None):
    """In-phase and quadrature describing function of stick-slip, ``(k_eq, c_eq)``.

    ``k_eq = Fc1/a`` (stiffness-like) and ``c_eq = -Fs1/(omega a)`` (damping-like), so
    that ``F_1 = k_eq u + c_eq u'``.
    """
    xp = _ns.select(xp, a, theta, alpha, beta, k, fk, omega)
    return _g.stick_slip_equivalent(a, theta, alpha, beta, k, fk, omega, xp)


def stick_slip_branch(theta, M, c, k, omega, fk, fs, xp=None):
    """The stick-slip describing-function branch parametrised by the stick angle ``theta``.

    Solves the linear system (balance of ``cos tau``, of ``sin tau``, and breakaway at ``theta``)

        (k - M omega^2) a + Fc1 = alpha,   -c omega a + Fs1 = beta,
        -k a + alpha cos theta + beta sin theta = -fs

    for ``(a, alpha, beta)``; the forcing amplitude is ``P = sqrt(alpha^2 + beta^2)`` and
    ``u ~ a cos(omega t - atan2(alpha, beta))`` for ``eta = eta0 sin(omega t)``.

    Returns
    -------
    a, alpha, beta
    """
    return _g.stick_slip_branch(theta, M, c, k, omega, fk, fs, _ns.select(xp, theta, M, c, k, omega, fk, fs))

"""Derivation 4: the closed-form solution of one slip sequence (the seed's Eqs. (10) and (13)).

During a slip sequence sign(u') = s is constant and the equation of motion is linear:

    M u'' + c u' + k u + s mu_k N = -M eta''(t) = sum_j M w_j^2 a_j sin(w_j t + phi_j).

This script (a) verifies the seed paper's Eq. (10) (c = 0, one harmonic, start at rest at
u_ak at time t_k) and its zero-velocity condition Eq. (13) symbolically from the equation
of motion; (b) derives the general solution as a free part (initial state u0, v0, the
kinetic offset, damping) plus, per excitation component, the response from rest to
Q sin(w t + phi) -- damped (c > 0), and undamped in a form that stays regular at and
near resonance w = omega0 (no 1/(1 - Omega^2)); (c) derives the resonant (Omega = 1)
secular solution as the limit and checks the regular form against it. Nothing is
generated from it: :func:`numeric` turns the checked expressions into numpy functions,
and the tests compare the time-domain solver (``hbfric.timedomain.simulate``, which has
its own closed-form phases) with them. See slip.md.
"""

from __future__ import annotations

import sympy as sp

try:
    from . import _codegen as cg
except ImportError:
    import _codegen as cg

SCRIPT = "slip.py"

t = sp.Symbol("t", real=True)  # time since the start of the slip sequence (t* in the paper)
tk, uak, eta0, w, w0, du = sp.symbols("t_k u_ak eta0 omega omega0 Delta_u", real=True)
sg = sp.Symbol("s", real=True)  # sign of u' during the slip, +-1
M, k, c, fk, Q, phi, u0, v0 = sp.symbols("M k c f_k Q phi u0 v0", real=True)
sinc = cg.sinc


def _sinc_to_sin(e):
    return e.replace(sinc, lambda z: sp.sin(z) / z)


def derive():
    F = {}
    Om = w / w0
    B = Om**2 / (1 - Om**2) * eta0
    # the seed's Eq. (10), literally
    F["eq10"] = ((uak + du * sg - B * sp.sin(w * tk)) * sp.cos(w0 * t) - du * sg
                 - Om**3 / (1 - Om**2) * eta0 * sp.cos(w * tk) * sp.sin(w0 * t)
                 + B * sp.sin(w * (tk + t)))
    # ... and Eq. (13) with t_k^* replaced by t
    F["eq13"] = (w0 * (uak + du * sg - B * sp.sin(w * tk)) * sp.sin(w0 * t)
                 + w0 * Om**3 / (1 - Om**2) * eta0 * sp.cos(w * tk) * sp.cos(w0 * t)
                 - w * B * sp.cos(w * (tk + t)))
    # general free part: M u'' + c u' + k u + s fk = 0, u(0) = u0, u'(0) = v0
    sig = sp.Symbol("sigma", real=True)
    nu = sp.Symbol("nu", positive=True)
    A0 = u0 + sg * fk / k
    B0 = (v0 - sig * A0) / nu
    uf = -sg * fk / k + sp.exp(sig * t) * (A0 * sp.cos(nu * t) + B0 * sp.sin(nu * t))
    F["free"] = [uf, sp.diff(uf, t), sp.diff(uf, t, 2)]
    F["_sig_nu"] = (sig, nu)
    # damped response from rest to Q sin(w t + phi): particular minus the matching free motion
    D = (k - M * w**2) ** 2 + (c * w) ** 2
    up = Q * ((k - M * w**2) * sp.sin(w * t + phi) - c * w * sp.cos(w * t + phi)) / D
    Ah = -up.subs(t, 0)
    Bh = (-sp.diff(up, t).subs(t, 0) - sig * Ah) / nu
    ud = up + sp.exp(sig * t) * (Ah * sp.cos(nu * t) + Bh * sp.sin(nu * t))
    F["damped"] = [ud, sp.diff(ud, t), sp.diff(ud, t, 2)]
    # undamped response from rest, regular at w = omega0 (delta = omega0 - w, Sg = omega0 + w)
    dl, Sg = w0 - w, w0 + w
    G1 = (sp.sin(w0 * t) - w0 * t * sp.cos(Sg * t / 2) * sinc(dl * t / 2)) / (w0 * Sg)
    G2 = t * sp.sin(Sg * t / 2) * sinc(dl * t / 2) / Sg
    dG2 = (w0 * t * sp.cos(Sg * t / 2) * sinc(dl * t / 2) + sp.sin(w * t)) / Sg
    uu = Q / M * (sp.cos(phi) * G1 + sp.sin(phi) * G2)
    vu = Q / M * (sp.cos(phi) * w * G2 + sp.sin(phi) * dG2)
    au = (Q * sp.sin(w * t + phi) - M * w0**2 * uu) / M
    F["undamped"] = [uu, vu, au]
    # the textbook singular form, and its resonant limit
    F["undamped_singular"] = Q / (M * (w0**2 - w**2)) * (
        sp.sin(w * t + phi) - sp.sin(phi) * sp.cos(w0 * t) - (w / w0) * sp.cos(phi) * sp.sin(w0 * t))
    F["resonant"] = sp.simplify(sp.limit(F["undamped_singular"], w, w0))
    return F


def check(F):
    import mpmath as mp

    # (a) Eq. (10) solves the equation of motion with k = M w0^2, mu_k N = k du
    u = F["eq10"]
    eom = M * sp.diff(u, t, 2) + M * w0**2 * u + M * w0**2 * du * sg - w**2 * M * eta0 * sp.sin(w * (tk + t))
    assert sp.simplify(eom) == 0
    assert sp.simplify(u.subs(t, 0) - uak) == 0
    assert sp.simplify(sp.diff(u, t).subs(t, 0)) == 0
    # Eq. (13) is -u'(t) = 0
    assert sp.simplify(F["eq13"] + sp.diff(u, t)) == 0
    # (b) free and damped parts solve their equations, with sigma, nu of the damped pair
    sig, nu = F["_sig_nu"]
    pair = {sig: -c / (2 * M), nu: sp.sqrt(k / M - c**2 / (4 * M**2))}
    uf = F["free"][0].subs(pair)
    assert sp.simplify(M * sp.diff(uf, t, 2) + c * sp.diff(uf, t) + k * uf + sg * fk) == 0
    assert sp.simplify(uf.subs(t, 0) - u0) == 0 and sp.simplify(sp.diff(uf, t).subs(t, 0) - v0) == 0
    vals = {M: 1.3, c: 0.21, k: 2.2, Q: 0.7, w: 1.9, phi: 0.4}
    vals.update({sig: -vals[c] / (2 * vals[M]), nu: mp.sqrt(vals[k] / vals[M] - vals[c] ** 2 / (4 * vals[M] ** 2))})
    ud = [e.subs(vals) for e in F["damped"]]
    for tv in (0.0, 0.7, 3.1):
        r = vals[M] * ud[2] + vals[c] * ud[1] + vals[k] * ud[0] - vals[Q] * sp.sin(vals[w] * t + vals[phi])
        assert abs(float(r.subs(t, tv))) < 1e-12
    assert abs(float(ud[0].subs(t, 0))) < 1e-14 and abs(float(ud[1].subs(t, 0))) < 1e-14
    # (c) the regular undamped form equals the singular one off resonance, the limit at it,
    # and solves M u'' + M w0^2 u = Q sin(w t + phi) from rest
    mp.mp.dps = 30
    reg = [_sinc_to_sin(e) for e in F["undamped"]]
    R = sp.Rational
    for wv in (R(37, 100), R(14, 10), 2 - R(1, 10**7), R(29, 10)):
        v = {M: R(13, 10), Q: R(7, 10), w0: 2, w: wv, phi: R(4, 10)}
        for tv in (R(3, 10), R(11, 10), R(77, 10)):
            sing = F["undamped_singular"].subs(v).subs(t, tv).evalf(30)
            assert abs(float(reg[0].subs(v).subs(t, tv).evalf(30) - sing)) < 1e-12 * (1 + abs(float(sing)))
            d1 = sp.diff(F["undamped_singular"], t).subs(v).subs(t, tv).evalf(30)
            assert abs(float(reg[1].subs(v).subs(t, tv).evalf(30) - d1)) < 1e-12 * (1 + abs(float(d1)))
    v = {M: 1.3, Q: 0.7, w0: 2.0, phi: 0.4}
    for tv in (0.3, 1.1, 7.7):
        lim = F["resonant"].subs(v)
        at = [e.subs(v).subs(w, 2.0) for e in F["undamped"]]
        # sinc(0) = 1 at exact resonance
        at = [e.replace(sinc, lambda z: sp.Integer(1) if z == 0 else sp.sin(z) / z) for e in at]
        assert abs(float(at[0].subs(t, tv) - lim.subs(t, tv))) < 1e-12
        assert abs(float(at[1].subs(t, tv) - sp.diff(lim, t).subs(t, tv))) < 1e-12
        r = sp.diff(lim, t, 2) + 4 * lim - v[Q] / v[M] * sp.sin(2 * t + v[phi])
        assert abs(float(r.subs(t, tv))) < 1e-12


def numeric(F):
    """The derived closed forms as numpy functions (``sympy.lambdify``), for verification.

    Nothing of the slip phase is generated into ``src``: the time-domain solver has its
    own closed-form phases, and the tests compare them with these (derived, checked)
    expressions. Every response returns ``(u, u', u'')`` (time derivatives).

    Returns
    -------
    types.SimpleNamespace
        ``paper_eq10(t, tk, uak, s, eta0, w, w0, du)``, ``paper_eq13(...)``;
        ``free_response(t, u0, v0, s, M, c, k, fk)``; ``forced_response_damped(t, Q, w,
        phi, M, c, k)``; ``forced_response_undamped(t, Q, w, phi, M, k)``;
        ``resonant_response(t, Q, phi, M, k)``; ``slip_phase(t, t0, u0, v0, s, M, c, k,
        fk, amps, omegas, phases)``: the motion at ``t0 + t`` of a slip sequence starting
        at ``t0`` under the track ``eta = sum_j amps_j sin(omegas_j t_abs + phases_j)``
        (the sum of the free part and one response from rest per component; undamped
        components use the form regular at resonance).
    """
    import types

    import numpy as np

    sig, nu = F["_sig_nu"]
    mods = [{"sinc": lambda z: np.sinc(np.asarray(z, dtype=float) / np.pi)}, "numpy"]

    def fun(args, exprs):
        f = sp.lambdify(args, list(exprs), mods)
        return lambda *a: tuple(np.broadcast_to(np.asarray(v, dtype=float), np.shape(a[0])) for v in f(*a))

    free = fun((t, u0, v0, sg, M, c, k, fk, sig, nu), F["free"])
    damped = fun((t, Q, w, phi, M, c, k, sig, nu), F["damped"])
    undamped = fun((t, Q, w, phi, M, w0), F["undamped"])
    res = F["resonant"]
    resonant = fun((t, Q, phi, M, w0), (res, sp.diff(res, t), sp.diff(res, t, 2)))
    eq10 = sp.lambdify((t, tk, uak, sg, eta0, w, w0, du), F["eq10"], "numpy")
    eq13 = sp.lambdify((t, tk, uak, sg, eta0, w, w0, du), F["eq13"], "numpy")

    def pair(M_, c_, k_):
        sigma = -c_ / (2 * M_)
        return sigma, np.sqrt(k_ / M_ - sigma**2)

    def free_response(t_, u0_, v0_, s_, M_, c_, k_, fk_):
        return free(t_, u0_, v0_, s_, M_, c_, k_, fk_, *pair(M_, c_, k_))

    def forced_response_damped(t_, Q_, w_, phi_, M_, c_, k_):
        return damped(t_, Q_, w_, phi_, M_, c_, k_, *pair(M_, c_, k_))

    def forced_response_undamped(t_, Q_, w_, phi_, M_, k_):
        return undamped(t_, Q_, w_, phi_, M_, np.sqrt(k_ / M_))

    def resonant_response(t_, Q_, phi_, M_, k_):
        return resonant(t_, Q_, phi_, M_, np.sqrt(k_ / M_))

    def slip_phase(t_, t0, u0_, v0_, s_, M_, c_, k_, fk_, amps=(), omegas=(), phases=()):
        t_ = np.asarray(t_, dtype=float)
        u, v, a = free_response(t_, u0_, v0_, s_, M_, c_, k_, fk_)
        for aj, wj, pj in zip(amps, omegas, phases):
            Qj, ph = M_ * wj**2 * aj, wj * t0 + pj
            if c_ == 0.0:
                du_, dv, da = forced_response_undamped(t_, Qj, wj, ph, M_, k_)
            else:
                du_, dv, da = forced_response_damped(t_, Qj, wj, ph, M_, c_, k_)
            u, v, a = u + du_, v + dv, a + da
        return u, v, a

    return types.SimpleNamespace(
        paper_eq10=eq10, paper_eq13=eq13, free_response=free_response,
        forced_response_damped=forced_response_damped, forced_response_undamped=forced_response_undamped,
        resonant_response=resonant_response, slip_phase=slip_phase)


if __name__ == "__main__":  # derive and run the self-checks (no output file)
    check(derive())
    print(f"{SCRIPT}: derivation self-checks passed")

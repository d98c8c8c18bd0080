"""Derivation 3: closed-form sums for the harmonics above H (the analytic tail).

The friction force jumps (and has kinks) at the event instants, so its harmonics decay
only like 1/n. The periodic response of the linear part

    M omega^2 u'' + c omega u' + k u = q(tau)          (' = d/dtau)

to a unit jump of q^(m) (the m-th tau-derivative of q) at x = 0 is, harmonic by harmonic,

    u_m(x) = sum_{n>=1} Im[ R(n) e^{i n x} / (pi i^m n^(m+1)) ],   R(n) = 1/(k - M omega^2 n^2 + i c omega n),

because the periodic function with such a unit jump and otherwise polynomial shape is
the Bernoulli-type sawtooth S_m(x) = (1/pi) sum Im[e^{inx}/(i^m n^(m+1))] (S_0 = (pi - x)/(2 pi)
on (0, 2 pi), S_{m+1}' = S_m, zero mean). The full sum is the periodic solution of the ODE
with forcing S_m: a polynomial particular solution plus e^{sigma x}(A cos nu x + B sin nu x),
with A, B fixed by periodicity of u and u'. The tail above H is that closed form minus the
finite sum n <= H. This script derives both (orders m = 0..3, derivatives d = 0..2),
checks the closed form against the ODE, periodicity and direct summation, and writes
``hbfric/_generated/tails.py`` (used through ``hbfric.kernels.tails``). It also derives the
classical sums used to explain it (sum cos(nx)/n^2 and relatives: Bernoulli polynomials;
sum cos(nx)/(n^2 - a^2)). See tails.md.
"""

from __future__ import annotations

import sympy as sp

try:
    from . import _codegen as cg
except ImportError:
    import _codegen as cg

SCRIPT = "tails.py"
ORDERS = 4  # m = 0 .. 3: jump, kink, jump of q'', jump of q'''
DERIVS = 3  # u, u', u''

x = sp.Symbol("x", real=True)
sigma = sp.Symbol("sigma", real=True)
nu = sp.Symbol("nu", positive=True)
m2 = sp.Symbol("m2", positive=True)
E, C, S = sp.symbols("E C S", real=True)  # exp(2 pi sigma), cos(2 pi nu), sin(2 pi nu)
a = sp.Symbol("a", positive=True)
W2 = sp.Symbol("w2", positive=True)  # sigma^2 + nu^2
# cancellation-free replacements near a harmonic resonance (nu close to an integer, c = 0):
# E = 1 + e1 with e1 = expm1(2 pi sigma), C = 1 - 2 s2 with s2 = sin^2(pi r), r = nu - round(nu)
e1, s2 = sp.symbols("e1 s2", real=True)


def stable(v):
    """A rational function of E, C, S rewritten in e1, s2, S with the 1 - 1 cancellations done symbolically."""
    num, den = sp.fraction(sp.together(v))
    rep = {C: 1 - 2 * s2, E: 1 + e1}
    num, den = (sp.collect(sp.expand(t.subs(rep)), [e1, s2, S]) for t in (num, den))
    return num / den


def sawtooths(M=ORDERS):
    """S_0 .. S_{M-1} on [0, 2 pi): S_0 = (pi - x)/(2 pi), S_m' = S_{m-1}, zero mean."""
    out = [(sp.pi - x) / (2 * sp.pi)]
    for _ in range(1, M):
        P = sp.integrate(out[-1], (x, 0, x))
        P = P - sp.integrate(P, (x, 0, 2 * sp.pi)) / (2 * sp.pi)
        out.append(sp.expand(P))
    return out


def periodic_response(q):
    """Periodic solution on [0, 2 pi) of m2 (u'' - 2 sigma u' + (sigma^2 + nu^2) u) = q(x), q polynomial."""
    deg = sp.degree(q, x)
    cs = sp.symbols(f"c0:{deg + 1}")
    P = sum(ci * x**i for i, ci in enumerate(cs))
    w2 = W2  # = sigma^2 + nu^2 = k / (M omega^2), kept as one symbol
    res = sp.expand(m2 * (sp.diff(P, x, 2) - 2 * sigma * sp.diff(P, x) + w2 * P) - q)
    sol = sp.solve(sp.Poly(res, x).coeffs(), cs, dict=True)[0]
    P = sp.collect(sp.expand(P.subs(sol)), x, sp.factor)
    # homogeneous part e^{sigma x}(A cos nu x + B sin nu x); periodicity of u and u'
    A, B = sp.symbols("A B")
    r1 = -(P.subs(x, 2 * sp.pi) - P.subs(x, 0))
    dP = sp.diff(P, x)
    r2 = -(dP.subs(x, 2 * sp.pi) - dP.subs(x, 0))
    aa, bb = E * C - 1, E * S
    # u_h(2pi) - u_h(0) = aa A + bb B ; u_h'(2pi) - u_h'(0) = (sigma aa - nu bb) A + (nu aa + sigma bb) B
    sol = sp.solve([aa * A + bb * B - r1, (sigma * aa - nu * bb) * A + (nu * aa + sigma * bb) * B - r2],
                   [A, B], dict=True)[0]
    det = E**2 - 2 * E * C + 1
    # C^2 + S^2 = 1 turns the determinant of the 2x2 system into det
    Av = sp.factor(sp.cancel(sp.expand(sp.numer(sp.together(sol[A]))).subs(S**2, 1 - C**2)
                             / sp.expand(sp.denom(sp.together(sol[A]))).subs(S**2, 1 - C**2)))
    Bv = sp.factor(sp.cancel(sp.expand(sp.numer(sp.together(sol[B]))).subs(S**2, 1 - C**2)
                             / sp.expand(sp.denom(sp.together(sol[B]))).subs(S**2, 1 - C**2)))
    Av, Bv = (sp.factor(sp.expand(v).subs(nu**2, W2 - sigma**2)).subs(sp.sqrt(W2 - sigma**2), nu)
              for v in (Av, Bv))
    uh = sp.exp(sigma * x) * (Av * sp.cos(nu * x) + Bv * sp.sin(nu * x))
    uh_st = sp.exp(sigma * x) * (stable(Av) * sp.cos(nu * x) + stable(Bv) * sp.sin(nu * x))
    return P, uh, uh_st


def green_jump(j):
    """Periodic homogeneous solution on [0, 2 pi] whose u (j = 0) or u' (j = 1) jumps by 1 at x = 0.

    u = e^{sigma x}(A cos nu x + B sin nu x) on (0, 2 pi) with
    u(0+) - u(2 pi-) = [j == 0],  u'(0+) - u'(2 pi-) = [j == 1].
    """
    A, B = sp.symbols("A B")
    # u(0) - u(2pi) = -(aa A + bb B); u'(0) - u'(2pi) = -((sigma aa - nu bb) A + (nu aa + sigma bb) B)
    aa, bb = E * C - 1, E * S
    r = [-1 if j == 0 else 0, -1 if j == 1 else 0]
    sol = sp.solve([aa * A + bb * B - r[0], (sigma * aa - nu * bb) * A + (nu * aa + sigma * bb) * B - r[1]],
                   [A, B], dict=True)[0]
    out = []
    for v in (sol[A], sol[B]):
        num, den = (sp.expand(t).subs(S**2, 1 - C**2) for t in sp.fraction(sp.together(v)))
        out.append(sp.factor(sp.cancel(num / den)))
    g = sp.exp(sigma * x) * (out[0] * sp.cos(nu * x) + out[1] * sp.sin(nu * x))
    g_st = sp.exp(sigma * x) * (stable(out[0]) * sp.cos(nu * x) + stable(out[1]) * sp.sin(nu * x))
    return g, g_st


def particular_harmonic():
    """Particular solution of m2 u'' + c1 u' + k u = p^2 (alpha cos p x + beta sin p x), derivatives 0..2."""
    p_, al, be, k_, c1 = sp.symbols("p alpha beta k c1", real=True)
    X, Y = sp.symbols("X Y")
    u = X * sp.cos(p_ * x) + Y * sp.sin(p_ * x)
    res = sp.expand(m2 * sp.diff(u, x, 2) + c1 * sp.diff(u, x) + k_ * u
                    - p_**2 * (al * sp.cos(p_ * x) + be * sp.sin(p_ * x)))
    eqs = [res.coeff(sp.cos(p_ * x)), res.coeff(sp.sin(p_ * x))]
    sol = sp.solve(eqs, [X, Y], dict=True)[0]
    u = u.subs({X: sp.factor(sol[X]), Y: sp.factor(sol[Y])})
    return [sp.diff(u, x, d) for d in range(DERIVS)]


def derive():
    F = {"S": sawtooths()}
    F["full"], F["full_st"] = {}, {}
    for m, Sm in enumerate(F["S"]):
        P, uh, uh_st = periodic_response(Sm)
        for d in range(DERIVS):
            F["full"][m, d] = sp.diff(P + uh, x, d)
            F["full_st"][m, d] = sp.diff(P + uh_st, x, d)
    # exact periodic response to a piecewise force: periodic homogeneous solutions with a
    # unit jump of u (j = 0) or of u' (j = 1) at x = 0, and the particular solutions
    F["green"], F["green_st"] = {}, {}
    for j in (0, 1):
        g, g_st = green_jump(j)
        for d in range(DERIVS):
            F["green"][j, d] = sp.diff(g, x, d)
            F["green_st"][j, d] = sp.diff(g_st, x, d)
    F["part"] = particular_harmonic()
    # classical sums (for the write-up and as building blocks):
    #   sum_{n>=1} cos(nx)/(n^2 - a^2) = 1/(2 a^2) - pi cos(a (pi - x)) / (2 a sin(pi a)),  0 <= x <= 2 pi
    F["cos_n2a2"] = 1 / (2 * a**2) - sp.pi * sp.cos(a * (sp.pi - x)) / (2 * a * sp.sin(sp.pi * a))
    return F


def check(F):
    import mpmath as mp

    Ss = F["S"]
    # S_m really is (1/pi) sum Im[e^{inx}/(i^m n^{m+1})]: compare with mpmath's nsum
    for m, Sm in enumerate(Ss):
        for xv in (0.3, 2.0, 5.1):
            f = lambda n: mp.im(mp.expj(n * xv) / (mp.mpc(0, 1) ** m * n ** (m + 1))) / mp.pi  # noqa: E731
            ref = mp.nsum(f, [1, mp.inf]) if m > 0 else (mp.pi - xv) / (2 * mp.pi)
            assert abs(float(Sm.subs(x, xv)) - float(ref)) < 1e-12, (m, xv)
    # the closed forms satisfy the ODE, and u, u' are periodic
    vals = {sigma: -0.07, nu: 0.61, m2: 1.3}
    vals[W2] = vals[sigma] ** 2 + vals[nu] ** 2
    vals.update({E: sp.exp(2 * sp.pi * vals[sigma]), C: sp.cos(2 * sp.pi * vals[nu]),
                 S: sp.sin(2 * sp.pi * vals[nu])})
    w2 = vals[sigma] ** 2 + vals[nu] ** 2
    for m, Sm in enumerate(Ss):
        u = F["full"][m, 0].subs(vals)
        res = m2.subs(vals) * (sp.diff(u, x, 2) - 2 * vals[sigma] * sp.diff(u, x) + w2 * u) - Sm
        for xv in (0.1, 1.7, 4.4):
            assert abs(float(res.subs(x, xv))) < 1e-12, (m, xv)
        for d in (0, 1):
            ud = F["full"][m, d].subs(vals)
            assert abs(float(ud.subs(x, 0) - ud.subs(x, 2 * sp.pi))) < 1e-12, (m, d)
        # and match the harmonic sum (mpmath nsum of the real-form terms)
        k = m2.subs(vals) * w2
        c1 = -2 * m2.subs(vals) * vals[sigma]
        for d in range(DERIVS):
            if m == 0 and d == 2:
                continue  # only conditionally convergent
            xv = 2.3
            q = (d - m) % 4

            def term(n):
                K = k - m2.subs(vals) * n**2
                Cn = c1 * n
                th = n * xv + q * mp.pi / 2
                return n ** (d - m - 1) * (K * mp.sin(th) - Cn * mp.cos(th)) / (mp.pi * (K**2 + Cn**2))

            ref = mp.nsum(lambda n: term(float(n)), [1, mp.inf])
            val = float(F["full"][m, d].subs(vals).subs(x, xv))
            assert abs(val - float(ref)) < 1e-9 * (1 + abs(val)), (m, d, val, ref)
    # the cancellation-free forms (the ones emitted) equal the plain ones
    syms = (x, sigma, nu, m2, W2, E, C, S, e1, s2)
    nv = [float(vals[v]) for v in (sigma, nu, m2, W2, E, C, S)]
    nv += [float(sp.exp(2 * sp.pi * vals[sigma]) - 1), float(sp.sin(sp.pi * vals[nu]) ** 2)]
    for key in ("full", "green"):
        for md, e in F[key].items():
            fa = sp.lambdify(syms, e, "math")
            fb = sp.lambdify(syms, F[key + "_st"][md], "math")
            for xv in (0.3, 5.0):
                a_, b_ = fa(xv, *nv), fb(xv, *nv)
                assert abs(a_ - b_) < 1e-12 * (1 + abs(a_)), (key, md, a_, b_)
            assert not (F[key + "_st"][md].free_symbols & {E, C}), (key, md)
    # jump Green's functions: homogeneous, periodic jumps as specified
    for j in (0, 1):
        g = [F["green"][j, d].subs(vals) for d in range(DERIVS)]
        for xv in (0.4, 3.0):
            r = g[2] - 2 * vals[sigma] * g[1] + w2 * g[0]
            assert abs(float(r.subs(x, xv))) < 1e-12
        for d in (0, 1):
            jump = float(g[d].subs(x, 0) - g[d].subs(x, 2 * sp.pi))
            assert abs(jump - (1.0 if d == j else 0.0)) < 1e-12, (j, d, jump)
    # particular solution of the harmonic piece
    up = F["part"]
    p_, al, be, k_, c1 = sp.symbols("p alpha beta k c1", real=True)
    vv = {p_: 3, al: 0.3, be: -0.8, k_: 0.7, c1: 0.2, m2: 1.3}
    r = (m2 * up[2] + c1 * up[1] + k_ * up[0] - p_**2 * (al * sp.cos(p_ * x) + be * sp.sin(p_ * x))).subs(vv)
    for xv in (0.1, 2.2):
        assert abs(float(r.subs(x, xv))) < 1e-12
    # the classical sum
    for av, xv in ((0.37, 1.1), (2.6, 5.0)):
        ref = mp.nsum(lambda n: mp.cos(n * xv) / (n**2 - av**2), [1, mp.inf])
        assert abs(float(F["cos_n2a2"].subs({a: av, x: xv})) - float(ref)) < 1e-10


#: arguments of the full sums and the jump Green's functions: the position ``x`` and the
#: linear part in the resonance-safe variables (computed once, in ``hbfric.kernels.tails``)
LINEAR = "x, m2, sigma, nu, w2, e1, s2, S, xp"


def emit(F):
    """Source of ``hbfric/_generated/tails.py`` (used through ``hbfric.kernels.tails``)."""
    fn = cg.function
    funcs = []
    for (m, d), e in sorted(F["full_st"].items()):
        funcs.append(fn(f"full_m{m}_d{d}", LINEAR,
                        f"Full sum (all n >= 1) of the response to a unit jump of q^({m}) at x = 0, "
                        f"d^{d}u/dtau^{d}, for x in [0, 2 pi).", [e]))
    for (j, d), e in sorted(F["green_st"].items()):
        funcs.append(fn(f"green_j{j}_d{d}", LINEAR,
                        f"Periodic homogeneous response with a unit jump of u{chr(39) * j} at x = 0, "
                        f"d^{d}/dtau^{d}, for x in [0, 2 pi].", [e]))
    for d, e in enumerate(F["part"]):
        funcs.append(fn(f"part_d{d}", "x, p, alpha, beta, m2, c1, k, xp",
                        f"Particular response d^{d}u/dtau^{d} to p^2 (alpha cos p x + beta sin p x).", [e]))
    funcs.append(fn("cos_n2a2", "x, a, xp", "sum_{n>=1} cos(n x)/(n^2 - a^2) for x in [0, 2 pi].",
                    [F["cos_n2a2"]]))
    for m, Sm in enumerate(F["S"]):
        funcs.append(fn(f"sawtooth_m{m}", "x, xp", f"S_{m}(x) on [0, 2 pi): {sp.sstr(Sm)}.", [Sm]))
    return cg.module(SCRIPT, MODULE_DOC, funcs)


MODULE_DOC = r"""
Closed-form periodic responses of the linear part to jumps of the force (derivations/tails.md).

In ``tau = omega t`` the linear part is ``m2 u'' + c1 u' + k u = q`` with ``m2 = M
omega^2``, ``c1 = c omega``, written in ``sigma = -c1/(2 m2)``, ``w2 = k/m2``, ``nu =
sqrt(w2 - sigma^2)`` and the cancellation-free ``e1 = exp(2 pi sigma) - 1``, ``s2 =
sin^2(pi r)``, ``S = sin(2 pi r)``, ``r = nu - round(nu)``. The public API (the tails
above H, the exact response to a piecewise force) is ``hbfric.kernels.tails``.
"""


if __name__ == "__main__":  # derive and run the self-checks (no output file)
    check(derive())
    print(f"{SCRIPT}: derivation self-checks passed")

"""Derivation 2: first-harmonic describing functions and the single-harmonic response curve.

Single-harmonic ansatz u = a cos(tau) (tau = omega t, measured from an extreme of u).
Pure slip: F = mu_k N sign(u') = -f_k sign(sin tau), whose first harmonic is the
equivalent viscous damping c_eq = 4 f_k / (pi omega a).

Stick-slip (half-wave antisymmetric): the motion sticks at the extreme u_s = a on
[0, theta], slips down on [theta, pi], sticks at -a on [pi, pi + theta], slips up on
[pi + theta, 2 pi]. With -M eta'' = alpha cos tau + beta sin tau (in this frame),

    stick at +a:  F = -k a + alpha cos tau + beta sin tau,    slip down: F = -f_k,

and the half-wave antisymmetric continuation. The first harmonic (Fc1, Fs1) of that
waveform, the two balance equations and the breakaway condition at theta,

    (k - M omega^2) a + Fc1 = alpha,   -c omega a + Fs1 = beta,   -k a + alpha cos theta + beta sin theta = -f_s,

are linear in (a, alpha, beta) for fixed theta: the stick-slip branch is in closed
form parametrised by the stick angle theta; the amplitude for a given forcing
P = M omega^2 eta0 = sqrt(alpha^2 + beta^2) is one scalar root in theta. The pure-slip
branch is a quadratic in a. See describing_functions.md.
"""

from __future__ import annotations

import sympy as sp

try:
    from . import _codegen as cg
except ImportError:
    import _codegen as cg

SCRIPT = "describing_functions.py"

t = sp.Symbol("tau", real=True)
a, theta, alpha, beta, k, fk, fs, P = sp.symbols("a theta alpha beta k f_k f_s P", real=True)
M, c, omega = sp.symbols("M c omega", positive=True)


def derive():
    F = {}
    # pure slip, u = a cos tau, u' < 0 on (0, pi): F = -f_k there, +f_k on (pi, 2 pi)
    Fs1 = (sp.integrate(-fk * sp.sin(t), (t, 0, sp.pi)) + sp.integrate(fk * sp.sin(t), (t, sp.pi, 2 * sp.pi))) / sp.pi
    Fc1 = (sp.integrate(-fk * sp.cos(t), (t, 0, sp.pi)) + sp.integrate(fk * sp.cos(t), (t, sp.pi, 2 * sp.pi))) / sp.pi
    F["slip_Fc1"], F["slip_Fs1"] = sp.simplify(Fc1), sp.simplify(Fs1)
    # F1 = Fs1 sin tau = c_eq u'(t) = c_eq (-a omega sin tau)  ->  c_eq = -Fs1/(a omega)
    F["slip_ceq"] = sp.simplify(-F["slip_Fs1"] / (a * omega))
    # pure slip response: (k - M w^2) a = alpha, -c w a + Fs1 = beta, alpha^2 + beta^2 = P^2
    K, Cw, f = k - M * omega**2, c * omega, -F["slip_Fs1"]
    sols = sp.solve(sp.Eq((K * a) ** 2 + (Cw * a + f) ** 2, P**2), a)
    # the root that is positive for P > f
    ap = [s for s in sols if s.subs({k: 3, M: 1, omega: 1, c: sp.Rational(1, 10), fk: 1, P: 5}).is_positive][0]
    F["slip_a"] = sp.simplify(ap)
    # stick-slip waveform, first harmonic (half-wave antisymmetry: 2/pi times the half period)
    Fst = -k * a + alpha * sp.cos(t) + beta * sp.sin(t)
    F["ss_Fc1"] = sp.trigsimp(sp.expand(2 / sp.pi * (sp.integrate(Fst * sp.cos(t), (t, 0, theta))
                                                      + sp.integrate(-fk * sp.cos(t), (t, theta, sp.pi)))))
    F["ss_Fs1"] = sp.trigsimp(sp.expand(2 / sp.pi * (sp.integrate(Fst * sp.sin(t), (t, 0, theta))
                                                      + sp.integrate(-fk * sp.sin(t), (t, theta, sp.pi)))))
    F["ss_keq"] = F["ss_Fc1"] / a
    F["ss_ceq"] = -F["ss_Fs1"] / (a * omega)
    F["_Fst"] = Fst
    # the branch: linear in (a, alpha, beta) at fixed theta
    eqs = [K * a + F["ss_Fc1"] - alpha, -Cw * a + F["ss_Fs1"] - beta,
           Fst.subs(t, theta) + fs]
    # polynomial algebra in st = sin(theta), ct = cos(theta), reduced by st^2 + ct^2 = 1
    st, ct = sp.symbols("s_theta c_theta", real=True)
    poly = [sp.expand(sp.expand_trig(e)).subs({sp.sin(theta): st, sp.cos(theta): ct}) for e in eqs]
    A_, b_ = sp.linear_eq_to_matrix(poly, [a, alpha, beta])
    adj = A_.adjugate()

    def red(e):
        e = sp.expand(e)
        return sp.reduced(e, [st**2 + ct**2 - 1], st, ct, theta)[1] if e != 0 else e

    det = sp.factor(red(A_.det(method="berkowitz")))
    back = {st: sp.sin(theta), ct: sp.cos(theta)}
    F["branch"] = [(sp.collect(red((adj.row(i) * b_)[0]), [fk, fs], sp.factor) / det).subs(back)
                   for i in range(3)]
    return F


def check(F):
    import mpmath as mp

    # first harmonic of the stick-slip waveform vs quadrature of the full period
    vals = {a: 0.8, theta: 0.9, alpha: 0.7, beta: -0.4, k: 1.3, fk: 0.3}
    Fst = sp.lambdify(t, F["_Fst"].subs(vals), "mpmath")
    th = vals[theta]

    def Fw(x):
        x = x % (2 * mp.pi)
        if x < th:
            return Fst(x)
        if x < mp.pi:
            return -vals[fk]
        return -Fw(x - mp.pi)

    pts = [0, th, mp.pi, mp.pi + th, 2 * mp.pi]
    fc = mp.quad(lambda x: Fw(x) * mp.cos(x), pts) / mp.pi
    fsn = mp.quad(lambda x: Fw(x) * mp.sin(x), pts) / mp.pi
    assert abs(float(F["ss_Fc1"].subs(vals)) - float(fc)) < 1e-12
    assert abs(float(F["ss_Fs1"].subs(vals)) - float(fsn)) < 1e-12
    # theta -> 0 reduces to pure slip
    assert sp.simplify(F["ss_Fs1"].subs(theta, 0) - F["slip_Fs1"]) == 0
    assert sp.simplify(F["ss_Fc1"].subs(theta, 0) - F["slip_Fc1"]) == 0
    assert sp.simplify(F["slip_ceq"] - 4 * fk / (sp.pi * omega * a)) == 0
    # branch satisfies its equations
    v = {theta: 0.7, M: 1.1, c: 0.05, k: 0.9, omega: 1.7, fk: 0.2, fs: 0.25}
    av, al, be = (float(e.subs(v)) for e in F["branch"])
    K, Cw = float((k - M * omega**2).subs(v)), float((c * omega).subs(v))
    sub = dict(v)
    sub.update({a: av, alpha: al, beta: be})
    assert abs(K * av + float(F["ss_Fc1"].subs(sub)) - al) < 1e-12
    assert abs(-Cw * av + float(F["ss_Fs1"].subs(sub)) - be) < 1e-12
    assert abs(float(F["_Fst"].subs(sub).subs(t, v[theta])) + v[fs]) < 1e-12
    # pure-slip amplitude satisfies its quadratic
    v = {M: 1.1, c: 0.05, k: 0.9, omega: 1.7, fk: 0.2, P: 1.0}
    av = float(F["slip_a"].subs(v))
    K, Cw = float((k - M * omega**2).subs(v)), float((c * omega).subs(v))
    assert abs((K * av) ** 2 + (Cw * av + 4 * 0.2 / float(sp.pi)) ** 2 - 1.0) < 1e-12


def _names(e):
    m = {fk: sp.Symbol("fk"), fs: sp.Symbol("fs")}
    return sp.sympify(e).subs(m)


def emit(F):
    """Source of ``hbfric/_generated/describing.py`` (used through ``hbfric.kernels.describing``)."""
    N = _names
    fn = cg.function
    funcs = [
        fn("slip_damping", "a, omega, fk, xp", "Equivalent viscous damping of pure sliding.",
           [N(F["slip_ceq"])]),
        fn("slip_amplitude", "P, M, c, k, omega, fk, xp", "Pure-slip amplitude for the forcing amplitude ``P``.",
           [N(F["slip_a"])]),
        fn("stick_slip_first_harmonic", "a, theta, alpha, beta, k, fk, xp",
           "First harmonic ``Fc1, Fs1`` of the stick-slip friction waveform.",
           [N(F["ss_Fc1"]), N(F["ss_Fs1"])]),
        fn("stick_slip_equivalent", "a, theta, alpha, beta, k, fk, omega, xp",
           "In-phase and quadrature describing functions ``k_eq, c_eq`` of stick-slip.",
           [N(F["ss_keq"]), N(F["ss_ceq"])]),
        fn("stick_slip_branch", "theta, M, c, k, omega, fk, fs, xp",
           "The stick-slip branch ``a, alpha, beta`` at the stick angle ``theta``.",
           [N(e) for e in F["branch"]]),
    ]
    return cg.module(SCRIPT, MODULE_DOC, funcs)


MODULE_DOC = r"""
First-harmonic describing functions of dry friction with stick (derivations/describing_functions.md).

Closed forms of the single-harmonic approximation; the public API with their
documentation is ``hbfric.kernels.describing``.
"""


if __name__ == "__main__":  # derive and run the self-checks (no output file)
    check(derive())
    print(f"{SCRIPT}: derivation self-checks passed")

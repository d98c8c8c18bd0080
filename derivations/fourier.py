"""Derivation 1: Fourier coefficients of the piecewise friction force, and their derivatives.

Over one period (tau = omega t in [tau_0, tau_0 + 2 pi)) the friction force is piecewise:

* slip on [tau_a, tau_b]:  F = s,  s = +-mu_k N;
* stick on [tau_a, tau_b]: F = -k u_s - M eta''(tau) = -k u_s + sum_p p^2 (alpha_p cos p tau + beta_p sin p tau)
  with eta = sum_p (a_p cos p tau + b_p sin p tau) and (alpha_p, beta_p) = M omega^2 (a_p, b_p).

So every piece is a *constant piece* (level s; for stick s = -k u_s) plus, while stuck,
*harmonic pieces* p^2 (alpha cos p tau + beta sin p tau). This script integrates both
against cos(n tau), sin(n tau) and 1 with sympy, in general position (n != p) and in
resonance (n == p), checks the results and their derivatives, and writes
``hbfric/_generated/fourier.py`` (used through ``hbfric.kernels.fourier``). See fourier.md for
the mathematics.

Run through ``python derivations/generate.py``.
"""

from __future__ import annotations

import random

import sympy as sp

try:
    from . import _codegen as cg
except ImportError:  # run as a script from derivations/
    import _codegen as cg

SCRIPT = "fourier.py"

t, ta, tb = sp.symbols("tau tau_a tau_b", real=True)
n, p = sp.symbols("n p", positive=True, integer=True)
s, alpha, beta = sp.symbols("s alpha beta", real=True)


def _definite(expr_of_t):
    """int_{ta}^{tb} expr dt via the antiderivative G(tb) - G(ta)."""
    G = sp.piecewise_fold(sp.integrate(expr_of_t, t))
    if isinstance(G, sp.Piecewise):  # general position: the branch valid for n != p
        G = [e for e, c in G.args if c != True][0]  # noqa: E712
    # sin^2 + cos^2 = 1 (the resonant antiderivatives carry tau (sin^2 p tau + cos^2 p tau)/2)
    G = sp.expand(sp.expand(G).replace(lambda e: e.is_Pow and e.exp == 2 and isinstance(e.base, sp.sin),
                                       lambda e: 1 - sp.cos(e.base.args[0]) ** 2))
    return sp.expand(G.subs(t, tb) - G.subs(t, ta))


def derive():
    """All closed forms: dict name -> expression (and the integrands used in checks)."""
    g = p**2 * (alpha * sp.cos(p * t) + beta * sp.sin(p * t))  # harmonic piece
    out = {}
    # constant piece -------------------------------------------------------------
    out["const_mean"] = sp.simplify(_definite(s) / (2 * sp.pi))
    out["const_c"] = _definite(s * sp.cos(n * t)) / sp.pi
    out["const_s"] = _definite(s * sp.sin(n * t)) / sp.pi
    # harmonic piece, general position n != p -------------------------------------
    out["harm_mean"] = _definite(g) / (2 * sp.pi)
    out["harm_c"] = sp.collect(_definite(g * sp.cos(n * t)) / sp.pi, [alpha, beta])
    out["harm_s"] = sp.collect(_definite(g * sp.sin(n * t)) / sp.pi, [alpha, beta])
    # harmonic piece in resonance n == p: integrate with n replaced by p ------------
    gr = g
    out["harm_c_res"] = sp.collect(_definite(gr * sp.cos(p * t)) / sp.pi, [alpha, beta])
    out["harm_s_res"] = sp.collect(_definite(gr * sp.sin(p * t)) / sp.pi, [alpha, beta])
    out["_g"] = g
    return out


def check(F):
    """Numerical checks of the closed forms against direct quadrature (mpmath)."""
    import mpmath as mp

    rng = random.Random(3)
    g = F["_g"]
    cases = [
        ("const_c", s * sp.cos(n * t), 1), ("const_s", s * sp.sin(n * t), 1),
        ("const_mean", s, 0.5), ("harm_mean", g, 0.5),
        ("harm_c", g * sp.cos(n * t), 1), ("harm_s", g * sp.sin(n * t), 1),
        ("harm_c_res", g.subs(p, n) * sp.cos(n * t), 1),
        ("harm_s_res", g.subs(p, n) * sp.sin(n * t), 1),
    ]
    for key, integrand, fac in cases:
        for _ in range(3):
            nv = rng.randint(1, 7)
            pv = nv if key.endswith("_res") else rng.choice([k for k in range(1, 8) if k != nv])
            vals = {ta: rng.uniform(-1, 7), s: rng.uniform(-2, 2), alpha: rng.uniform(-2, 2),
                    beta: rng.uniform(-2, 2), n: nv, p: pv}
            vals[tb] = vals[ta] + rng.uniform(0, 2 * 3.14159)
            closed = float(F[key].subs(vals))
            f = sp.lambdify(t, integrand.subs({k: v for k, v in vals.items() if k not in (ta, tb)}), "mpmath")
            ref = float(mp.quad(f, [vals[ta], vals[tb]])) * fac / float(mp.pi)
            assert abs(closed - ref) <= 1e-12 * (1 + abs(ref)), (key, closed, ref)
        # the derivative w.r.t. a bound is the integrand there (fundamental theorem)
        e = F[key]
        ig = integrand if not key.endswith("_res") else integrand.subs(n, p)
        d = sp.simplify(sp.expand_trig(sp.diff(e, tb) - fac * ig.subs(t, tb) / sp.pi))
        assert d == 0, (key, d)
        d = sp.simplify(sp.expand_trig(sp.diff(e, ta) + fac * ig.subs(t, ta) / sp.pi))
        assert d == 0, (key, d)


_GRAD_CONST = ("ta", "tb", "s")
_GRAD_HARM = ("ta", "tb", "alpha", "beta")


def _sym_of(name):
    return {"ta": ta, "tb": tb, "s": s, "alpha": alpha, "beta": beta}[name]


def _subs_names(exprs):
    """Rename sympy symbols to the generated functions' argument names."""
    m = {ta: sp.Symbol("ta"), tb: sp.Symbol("tb")}
    return [sp.sympify(e).subs(m) for e in exprs]


def _grads(exprs, names):
    """d e / d name for every name, then every expression: (de0/dx0, de1/dx0, de0/dx1, ...)."""
    return [sp.diff(e, _sym_of(k)) for k in names for e in exprs]


def emit(F) -> str:
    """Source of ``hbfric/_generated/fourier.py``: one function per closed form.

    ``n`` arrives as the namespace's array of orders and ``p`` as a float (the
    hand-written ``hbfric.kernels.fourier`` validates and converts them, and blends the
    resonant entries ``n == p``).
    """
    S = _subs_names
    cm, cc, cs = F["const_mean"], F["const_c"], F["const_s"]
    hm, hc, hs = F["harm_mean"], F["harm_c"], F["harm_s"]
    hcr, hsr = F["harm_c_res"], F["harm_s_res"]
    fn = cg.function
    funcs = [
        fn("const_piece_mean", "ta, tb, s, xp", "Mean of the constant piece ``s`` on ``[ta, tb]``.", S([cm])),
        fn("const_piece_mean_grad", "ta, tb, s, xp",
           "Derivatives of ``const_piece_mean`` w.r.t. ``ta, tb, s``.", S(_grads([cm], _GRAD_CONST))),
        fn("const_piece_coeffs", "n, ta, tb, s, xp", "``Fc, Fs`` over ``n`` of the constant piece ``s`` on ``[ta, tb]``.",
           S([cc, cs])),
        fn("const_piece_coeffs_grad", "n, ta, tb, s, xp",
           "Derivatives of ``const_piece_coeffs`` w.r.t. ``ta, tb, s``: ``dFc/dta, dFs/dta, dFc/dtb, ...``.",
           S(_grads([cc, cs], _GRAD_CONST))),
        fn("harmonic_piece_mean", "ta, tb, p, alpha, beta, xp",
           "Mean of the harmonic piece ``p^2 (alpha cos p tau + beta sin p tau)`` on ``[ta, tb]``.", S([hm])),
        fn("harmonic_piece_mean_grad", "ta, tb, p, alpha, beta, xp",
           "Derivatives of ``harmonic_piece_mean`` w.r.t. ``ta, tb, alpha, beta``.", S(_grads([hm], _GRAD_HARM))),
        fn("harmonic_piece_coeffs", "n, ta, tb, p, alpha, beta, xp",
           "``Fc, Fs`` over ``n`` of the harmonic piece, general position ``n != p``.", S([hc, hs]), prefix="_g"),
        fn("harmonic_piece_coeffs_resonant", "ta, tb, p, alpha, beta, xp",
           "``Fc, Fs`` of the harmonic piece at its own order ``n = p``.", S([hcr, hsr]), prefix="_r"),
        fn("harmonic_piece_coeffs_grad", "n, ta, tb, p, alpha, beta, xp",
           "Derivatives of ``harmonic_piece_coeffs`` w.r.t. ``ta, tb, alpha, beta``: ``dFc/dta, dFs/dta, ...``.",
           S(_grads([hc, hs], _GRAD_HARM)), prefix="_g"),
        fn("harmonic_piece_coeffs_resonant_grad", "ta, tb, p, alpha, beta, xp",
           "Derivatives of ``harmonic_piece_coeffs_resonant`` w.r.t. ``ta, tb, alpha, beta``.",
           S(_grads([hcr, hsr], _GRAD_HARM)), prefix="_r"),
    ]
    return cg.module(SCRIPT, MODULE_DOC, funcs)


MODULE_DOC = r"""
Closed-form Fourier coefficients of the pieces of the friction force (derivations/fourier.md).

Constant pieces ``F = s`` and harmonic pieces ``F = p^2 (alpha cos p tau + beta sin p
tau)`` on ``[ta, tb]``, in ``F ~ F0 + sum_n (Fc_n cos n tau + Fs_n sin n tau)``, and their
partial derivatives. The public, validated API with the assembly over a piece sequence
is ``hbfric.kernels.fourier``.
"""


if __name__ == "__main__":  # derive and run the self-checks (no output file)
    check(derive())
    print(f"{SCRIPT}: derivation self-checks passed")

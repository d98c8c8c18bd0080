"""Derivation 5: the Fourier series of the periodic track profiles (``hbfric.profiles``).

Rails of length L with a dip of depth d and length l centred on every joint (s = 0),
height z(s) for |s| <= l/2, zero elsewhere:

    COSINE: z = -(d/2) (1 + cos(2 pi s / l)),     VEE: z = -d (1 - 2 |s| / l).

Both are even, so z(s) = z0 + sum_k A_k cos(q_k s), q_k = 2 pi k / L, with
z0 = (1/L) int z ds and A_k = (2/L) int z cos(q_k s) ds over the dip. This script
integrates both symbolically, checks the closed forms that ``hbfric.profiles.RailJoints``
evaluates (with r = k l / L, sinc(x) = sin(pi x)/(pi x)):

    z0 = -d l / (2 L);   COSINE: A_k = -(d l / L) sinc(r) / (1 - r^2),   VEE: A_k = -(d l / L) sinc(r/2)^2,

the regular form at r = 1 (COSINE: sinc(r)/(1 - r^2) = sinc(1 - r)/(r (1 + r))), the
tail integral of the COSINE bound, int_R^oo dr / (r (r^2 - 1)) = -ln(1 - 1/R^2) / 2, and the
piecewise-linear (CSV) coefficient formula c_k = -(1/(L q^2)) sum_j D_j exp(-i q s_j)
on a three-knot example. Nothing is generated: the runtime evaluates the closed forms
with numpy (it never imports sympy). Run: ``python derivations/rail_joints.py``.
"""

from __future__ import annotations

import sympy as sp

s, L, l, d, r, R = sp.symbols("s L l d r R", positive=True)
k = sp.Symbol("k", positive=True, integer=True)


def sinc(x):
    return sp.sin(sp.pi * x) / (sp.pi * x)


def check_zero(expr, what: str, subs_list=None):
    e = sp.simplify(expr)
    if e != 0:  # numeric spot checks where simplify leaves a form it cannot close
        assert subs_list, (what, e)
        for sub in subs_list:
            v = complex(sp.N(expr.subs(sub), 30))
            assert abs(v) < 1e-25, (what, sub, v)
    print(f"ok: {what}")


def derive():
    q = 2 * sp.pi * k / L
    spots = [{k: 3, L: 25, l: sp.Rational(1, 2), d: sp.Rational(2, 1000)},
             {k: 7, L: 18, l: sp.Rational(13, 10), d: sp.Rational(3, 1000)}]
    # ---- COSINE dip
    z_cos = -(d / 2) * (1 + sp.cos(2 * sp.pi * s / l))
    z0 = sp.integrate(z_cos, (s, -l / 2, l / 2)) / L
    check_zero(z0 + d * l / (2 * L), "COSINE mean z0 = -d l / (2 L)")
    Ak = 2 * sp.integrate(z_cos * sp.cos(q * s), (s, 0, l / 2)) * 2 / L  # even integrand
    closed = -(d * l / L) * sinc(k * l / L) / (1 - (k * l / L) ** 2)
    check_zero(Ak - closed, "COSINE A_k = -(d l / L) sinc(r) / (1 - r^2)", spots)
    check_zero(sinc(r) / (1 - r**2) - sinc(1 - r) / (r * (1 + r)), "sinc(r)/(1-r^2) = sinc(1-r)/(r(1+r))")
    lim = sp.limit(sinc(r) / (1 - r**2), r, 1)
    assert sp.simplify(lim - sp.Rational(1, 2)) == 0
    print("ok: COSINE at r = 1: sinc(r)/(1-r^2) -> 1/2")
    # the decay bound |A_k| <= (d l / (pi L)) / (r (r^2 - 1)) and its tail integral
    check_zero(closed.subs(k, r * L / l) - (-(d * l / (sp.pi * L)) * sp.sin(sp.pi * r) / (r * (1 - r**2))),
               "COSINE A_k = -(d l/(pi L)) sin(pi r)/(r (1 - r^2))")
    tail = sp.integrate(1 / (r * (r**2 - 1)), (r, R, sp.oo), conds="none")
    check_zero(tail - (-sp.log(1 - 1 / R**2) / 2), "int_R^oo dr/(r(r^2-1)) = -ln(1 - 1/R^2)/2",
               [{R: sp.Rational(3, 2)}, {R: 7}])
    # ---- VEE dip
    z_vee = -d * (1 - 2 * s / l)  # s >= 0 half, mirrored
    z0v = 2 * sp.integrate(z_vee, (s, 0, l / 2)) / L
    check_zero(z0v + d * l / (2 * L), "VEE mean z0 = -d l / (2 L)")
    Akv = 2 * sp.integrate(z_vee * sp.cos(q * s), (s, 0, l / 2)) * 2 / L
    closedv = -(d * l / L) * sinc(k * l / (2 * L)) ** 2
    check_zero(Akv - closedv, "VEE A_k = -(d l / L) sinc(r/2)^2", spots)
    # ---- piecewise linear (CSV): knots (0, 0), (a, h), (L, 0), closed over one period
    a, h = sp.symbols("a h", positive=True)
    zpl = sp.Piecewise((h * s / a, s <= a), (h * (L - s) / (L - a), True))
    ck = sp.integrate(zpl * sp.exp(-sp.I * q * s), (s, 0, L)) / L
    m = [h / a, -h / (L - a)]
    D = [m[0] - m[1], m[1] - m[0]]  # slope jumps at s = 0 and s = a
    ck_closed = -(D[0] + D[1] * sp.exp(-sp.I * q * a)) / (L * q**2)
    check_zero(ck - ck_closed, "CSV c_k = -(1/(L q^2)) sum_j D_j exp(-i q s_j)",
               [{k: 3, L: 25, a: 4, h: sp.Rational(1, 1000)}, {k: 11, L: 7, a: sp.Rational(5, 2), h: 2}])
    return {"cos": closed, "vee": closedv}


if __name__ == "__main__":
    derive()

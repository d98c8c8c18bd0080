"""Measurement: how close to a resonance ``n Omega = 1`` of the undamped linear part
(c = 0) the tailed event HB still agrees with the exact time-domain steady state.

For each case (``y25-empty`` with c = 0; ``n`` = 1, 2, 3; stick-slip and pure slip) and
each signed relative distance ``d`` (the frequency is ``f0/n (1 + d)``), it solves the
HB the way ``hbfric hb`` does (topology and guess from the exact steady state) and
prints the outcome (``ok``, ``floor`` = converged to the rounding floor, ``REF`` =
refused as too close, ``FAIL``) and the largest relative error of |X_1(u)|, rms and
peak of z'' and dQ, and peak u against the exact steady state.

Usage::

    python benchmarks/hb_resonance.py            # H = 25
    python benchmarks/hb_resonance.py --H 7 13 25
"""

from __future__ import annotations

import argparse
import math

from hbfric import Track, preset
from hbfric.errors import SolverError
from hbfric.harmonic_balance import HBOptions, solve_hb
from hbfric.steady import steady_state

CASES = [  # (n, eta0 in m, what it is)
    (1, 2.3e-3, "bounded stick-slip at resonance (F/P0 > pi/4)"),
    (2, 0.02, "stick-slip"),
    (2, 0.05, "pure slip"),
    (3, 0.03, "stick-slip"),
    (3, 0.06, "stick-slip"),
    (3, 0.2, "stick-slip"),
    (3, 0.5, "stick-slip"),
]
DISTANCES = (3e-9, 1.01e-8, 3e-8, 1e-7, 1e-6, -1e-6, 1e-5, 1e-3)


def errors(sol, ss):
    def rel(a, b):
        return abs(a - b) / abs(b) if b else abs(a - b)

    return max(rel(sol.u_harmonics[1], ss.u_harmonics[1]) if abs(ss.u_harmonics[1]) else 0.0,
               rel(sol.rms_acc, ss.rms_acc), rel(sol.peak_acc, ss.peak_acc), rel(sol.rms_dq, ss.rms_dq),
               rel(sol.peak_dq, ss.peak_dq), rel(sol.peak_u, ss.peak_u) if ss.peak_u else 0.0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--H", type=int, nargs="+", default=[25])
    a = ap.parse_args(argv)
    m = preset("y25-empty")
    assert m.c == 0.0
    worst: dict = {}
    for H in a.H:
        print(f"H = {H}")
        print(f"{'n':>2} {'eta0/m':>7} {'topology':>14} " + " ".join(f"{d:>13.2g}" for d in DISTANCES))
        for n, amp, _ in CASES:
            cells, topo = [], "?"
            for d in DISTANCES:
                tr = Track.harmonic(amp, m.f0 / n * (1.0 + d))
                ss = steady_state(m, tr)
                try:
                    sol = solve_hb(m, tr, HBOptions(harmonics=H))
                except SolverError as exc:
                    cells.append("REF" if exc.reason == "resonance" else exc.reason[:5])
                    continue
                topo = sol.topology.label
                if not sol.success:
                    cells.append("FAIL")
                    continue
                e = errors(sol, ss)
                tag = "f" if "floor" in sol.message else " "
                cells.append(f"{e:.1e}{tag}")
                worst[(H, abs(d))] = max(worst.get((H, abs(d)), 0.0), e)
            print(f"{n:>2} {amp:>7.3g} {topo:>14} " + " ".join(f"{c:>13}" for c in cells))
        print("  (f: converged to the rounding floor; REF: refused, closer than the guard)")
    print("worst error over the cases, per |d|:")
    for (H, d), e in sorted(worst.items()):
        print(f"  H = {H:2d}  |d| = {d:.2g}: {e:.2g}")


if __name__ == "__main__":
    main()

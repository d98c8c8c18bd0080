"""Benchmark: what stability and the attractor search cost an exact steady state.

Measured in one process, interleaved, on the ``y25-empty`` preset (machines are
shared: read the ratios, not the absolute times):

1. the exact Jacobian of the slip-end map against forward differences in the shooting
   Newton (the same search otherwise: ``_Map._jacobian`` disabled makes Newton fall back
   to differences), per steady state, at stick-slip and pure-slip points;
2. the Floquet multipliers of a converged orbit (:func:`hbfric.stability.floquet_of_trajectory`)
   against the whole steady state at the same point (target: under 20 %);
3. the attractor search: periods simulated and time per point on a grid near
   ``f0 / 2`` where symmetric orbits lose stability.

Usage::

    python benchmarks/stability.py            # 5 repeats per point
    python benchmarks/stability.py --quick    # 2 repeats
"""

from __future__ import annotations

import argparse
import statistics
import time

import hbfric
from hbfric import stability, steady
from hbfric.model import Track

Y25 = hbfric.preset("y25-empty")
POINTS = [("stick-slip", 6.0, 1.2), ("stick-slip", 9.0, 1.2), ("stick-slip", 4.0, 1.6),
          ("pure slip", 6.0, 2.5), ("pure slip", 9.0, 4.0), ("pure slip", 12.0, 3.0)]
GRID = [(f, A) for f in (1.4, 1.5, 1.6) for A in (2.5, 3.0, 3.5, 4.0)]


def _time(fn, repeats):
    fn()  # warm-up
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return statistics.median(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    rep = 2 if args.quick else 5

    print("1. shooting Newton: exact Jacobian vs forward differences (median of %d)" % rep)
    print(f"{'point':28s} {'exact ms':>9s} {'fd ms':>9s} {'fd/exact':>9s} {'iters':>6s}")
    exact_jac = steady._Map._jacobian
    for kind, f, A in POINTS:
        track = Track.harmonic(Y25.amplitude_for_ratio(A, f), f)
        ss = steady.steady_state(Y25, track)
        t_ex = _time(lambda: steady.steady_state(Y25, track), rep)
        steady._Map._jacobian = lambda self, *a: None
        try:
            t_fd = _time(lambda: steady.steady_state(Y25, track), rep)
        finally:
            steady._Map._jacobian = exact_jac
        print(f"{kind + f' {f:g} Hz A={A:g}':28s} {t_ex * 1e3:9.2f} {t_fd * 1e3:9.2f} {t_fd / t_ex:9.2f} "
              f"{ss.iterations:6d}")

    print("\n2. Floquet multipliers of a converged orbit vs the whole steady state")
    print(f"{'point':28s} {'floquet ms':>10s} {'steady ms':>10s} {'share':>7s}")
    for kind, f, A in POINTS:
        track = Track.harmonic(Y25.amplitude_for_ratio(A, f), f)
        ss = steady.steady_state(Y25, track)
        t_fl = _time(lambda: stability.floquet_of_trajectory(ss.detail.trajectory, ss.detail.t_section, ss.period), rep)
        t_ss = _time(lambda: steady.steady_state(Y25, track), rep)
        print(f"{kind + f' {f:g} Hz A={A:g}':28s} {t_fl * 1e3:10.3f} {t_ss * 1e3:10.2f} {t_fl / t_ss:7.1%}")

    print("\n3. attractor search near f0/2 (one run per point)")
    print(f"{'f Hz':>5s} {'A':>4s} {'ms':>8s} {'periods':>8s} {'k':>3s} {'stable':>6s}  message")
    for f, A in GRID:
        track = Track.harmonic(Y25.amplitude_for_ratio(A, f), f)
        t0 = time.perf_counter()
        ss = steady.steady_state(Y25, track)
        dt = time.perf_counter() - t0
        print(f"{f:5.2f} {A:4.1f} {dt * 1e3:8.1f} {ss.detail.periods_run:8d} {ss.period_multiple:3d} {str(ss.stable):>6s}  "
              f"{ss.message[:70]}")


if __name__ == "__main__":
    main()

"""Benchmark: time per periodic steady state, closed form versus ``solve_ivp``.

For a fixed grid of (frequency, non-dimensional amplitude A) points of the
``y25-empty`` preset, times :func:`hbfric.steady.steady_state` (Newton shooting on the
exact event map) and :func:`hbfric.ivp.steady_state_ivp` (DOP853 + events, iterated
period by period) in the same run, and reports

* the median and percentiles of the closed-form time per steady state,
* the per-point ratio ivp time / closed-form time (and, separately, of the two
  integrators alone: 10 periods from rest, ``simulate`` vs ``simulate_ivp``),
* the agreement of the two (relative differences of the complex first harmonic of
  ``u``, of rms ``z''`` and ``dQ``, of peak ``z''``; stick fraction absolute), next to
  each method's own convergence measure, so the ratio is read at a known, equal
  accuracy.

Targets: median < 2 ms per steady state, ratio >= 20.

Usage::

    python benchmarks/timedomain.py                 # full grid, 5 repeats closed, 1 ivp
    python benchmarks/timedomain.py --quick         # 2 x 3 grid, for a smoke test
    python benchmarks/timedomain.py --profile       # plus a cProfile of the closed form
    python benchmarks/timedomain.py --json out.json # also write the raw numbers

Reproducible: fixed grid, fixed repeats, ``time.perf_counter``; every timing is a
median over repeats after one untimed warm-up call per point; conclusions use ratios
and medians, not absolute thresholds of a particular machine.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import json
import math
import platform
import pstats
import statistics
import sys
import time
import warnings

import numpy as np

import hbfric
from hbfric.ivp import simulate_ivp, steady_state_ivp
from hbfric.model import Track
from hbfric.steady import steady_state
from hbfric.timedomain import simulate

FREQS = (4.0, 6.0, 9.0, 12.0)
AMPS = (1.2, 1.6, 2.0, 2.5, 3.0, 4.0)
QUICK_FREQS = (6.0, 9.0)
QUICK_AMPS = (1.2, 2.0, 4.0)


def _rel(a, b):
    d = abs(a - b)
    s = abs(a)
    return d / s if s > 0 else d


def _time(fn, repeats):
    ts = []
    out = None
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t)
    return out, ts


def _pct(xs, q):
    return float(np.percentile(np.asarray(xs), q))


def run(freqs, amps, repeats, ivp_repeats, ivp_rtol, ivp_tol):
    model = hbfric.preset("y25-empty")
    rows = []
    all_closed = []
    for f in freqs:
        for A in amps:
            track = Track.harmonic(model.amplitude_for_ratio(A, f), f)
            steady_state(model, track)  # warm-up (untimed)
            a, ts_a = _time(lambda: steady_state(model, track), repeats)
            b, ts_b = _time(lambda: steady_state_ivp(model, track, rtol=ivp_rtol, tol=ivp_tol), ivp_repeats)
            all_closed.extend(ts_a)
            ta, tb = statistics.median(ts_a), statistics.median(ts_b)
            # integrator against integrator: the same 10 periods from rest
            _, ts_sa = _time(lambda: simulate(model, track, 10.0 / f), repeats)
            _, ts_sb = _time(lambda: simulate_ivp(model, track, 10.0 / f, rtol=ivp_rtol), ivp_repeats)
            tsa, tsb = statistics.median(ts_sa), statistics.median(ts_sb)
            rows.append(
                {
                    "freq_hz": f,
                    "A": A,
                    "amp_m": track.primary.amp_m,
                    "stick_fraction": a.stick_fraction,
                    "n_stick": a.stick_intervals_per_period,
                    "closed_ms": 1e3 * ta,
                    "closed_ms_all": [1e3 * x for x in ts_a],
                    "ivp_ms": 1e3 * tb,
                    "ratio": tb / ta,
                    "sim10_closed_ms": 1e3 * tsa,
                    "sim10_ivp_ms": 1e3 * tsb,
                    "sim_ratio": tsb / tsa,
                    "closed_converged": bool(a.success),
                    "closed_residual": float(a.residual),
                    "closed_iterations": int(a.iterations),
                    "ivp_converged": bool(b.success),
                    "ivp_error_estimate": float(b.residual),
                    "ivp_periods": int(b.detail.periods_run),
                    "ivp_nfev": int(b.detail.rhs_evaluations),
                    "d_u1": float(abs(b.u_harmonics[1] - a.u_harmonics[1]) / abs(a.u_harmonics[1])),
                    "d_rms_acc": float(_rel(a.rms_acc, b.rms_acc)),
                    "d_rms_dq": float(_rel(a.rms_dq, b.rms_dq)),
                    "d_peak_acc": float(_rel(a.peak_acc, b.peak_acc)),
                    "d_stick": float(abs(a.stick_fraction - b.stick_fraction)),
                }
            )
            print(".", end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    return rows, all_closed


def report(rows, all_closed, repeats, ivp_repeats, ivp_rtol, ivp_tol):
    print(f"hbfric {hbfric.__version__}, Python {platform.python_version()}, numpy {np.__version__}, "
          f"{platform.machine()} / {platform.processor() or platform.platform()}")
    print(f"closed form: steady_state() defaults, {repeats} timed repeats per point (median); "
          f"ivp: steady_state_ivp(rtol={ivp_rtol:g}, tol={ivp_tol:g}), {ivp_repeats} repeat(s)")
    print()
    hdr = (f"{'f/Hz':>5} {'A':>4} {'eta0/um':>8} {'stick':>6} {'n':>2} {'closed/ms':>9} {'ivp/ms':>8} "
           f"{'ratio':>6} {'sim10':>6} {'simr':>5} {'res':>8} {'ivp_err':>8} {'d_u1':>8} {'d_rmsacc':>8} {'d_rmsdq':>8} "
           f"{'d_pkacc':>8} {'d_stick':>8}")
    print(hdr)
    print("-" * len(hdr))
    for r in rows:
        flag = "" if r["closed_converged"] and r["ivp_converged"] else "  NOT CONVERGED"
        print(f"{r['freq_hz']:5.1f} {r['A']:4.1f} {1e6 * r['amp_m']:8.1f} {r['stick_fraction']:6.3f} "
              f"{r['n_stick']:2d} {r['closed_ms']:9.2f} {r['ivp_ms']:8.1f} {r['ratio']:6.1f} "
              f"{r['sim10_closed_ms']:6.2f} {r['sim_ratio']:5.1f} {r['closed_residual']:8.1e} {r['ivp_error_estimate']:8.1e} {r['d_u1']:8.1e} "
              f"{r['d_rms_acc']:8.1e} {r['d_rms_dq']:8.1e} {r['d_peak_acc']:8.1e} {r['d_stick']:8.1e}{flag}")
    ms = [1e3 * x for x in all_closed]
    per_point = [r["closed_ms"] for r in rows]
    ratios = [r["ratio"] for r in rows]
    print()
    print(f"closed form, all {len(ms)} timed runs: median {statistics.median(ms):.2f} ms, "
          f"p10 {_pct(ms, 10):.2f}, p90 {_pct(ms, 90):.2f}, min {min(ms):.2f}, max {max(ms):.2f} ms")
    print(f"closed form, per-point medians: median {statistics.median(per_point):.2f} ms")
    print(f"ivp / closed ratio over points: median {statistics.median(ratios):.1f}, "
          f"min {min(ratios):.1f}, max {max(ratios):.1f}")
    sr = [r["sim_ratio"] for r in rows]
    print(f"simulate 10 periods from rest (sim10, ms): median {statistics.median([r['sim10_closed_ms'] for r in rows]):.2f}; "
          f"simulate_ivp / simulate ratio (simr): median {statistics.median(sr):.1f}, min {min(sr):.1f}")
    worst = {k: max(r[k] for r in rows) for k in ("d_u1", "d_rms_acc", "d_rms_dq", "d_peak_acc", "d_stick")}
    print("agreement closed vs ivp (worst over points): "
          + ", ".join(f"{k[2:]} {v:.1e}" for k, v in worst.items()))
    print(f"own convergence: closed residual <= {max(r['closed_residual'] for r in rows):.1e} "
          f"(tol 1e-11), ivp estimated error <= {max(r['ivp_error_estimate'] for r in rows):.1e} "
          f"(tol {ivp_tol:g})")
    med = statistics.median(ms)
    print(f"target median < 2 ms: {'met' if med < 2.0 else 'NOT met'} ({med:.2f} ms); "
          f"target ratio >= 20: {'met' if statistics.median(ratios) >= 20 else 'NOT met'} "
          f"(median {statistics.median(ratios):.1f}, min {min(ratios):.1f})")


def profile(freqs, amps, top):
    model = hbfric.preset("y25-empty")
    tracks = [Track.harmonic(model.amplitude_for_ratio(A, f), f) for f in freqs for A in amps]
    pr = cProfile.Profile()
    pr.enable()
    for tr in tracks:
        steady_state(model, tr)
    pr.disable()
    for key in ("cumulative", "tottime"):
        s = io.StringIO()
        pstats.Stats(pr, stream=s).sort_stats(key).print_stats(top)
        print(f"\n--- cProfile of steady_state over the grid, sorted by {key} ---")
        print(s.getvalue())


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="small grid (smoke test)")
    p.add_argument("--repeats", type=int, default=5, help="timed repeats of the closed form per point")
    p.add_argument("--ivp-repeats", type=int, default=1, help="timed repeats of the ivp path per point")
    p.add_argument("--ivp-rtol", type=float, default=1e-12)
    p.add_argument("--ivp-tol", type=float, default=1e-10)
    p.add_argument("--profile", action="store_true", help="cProfile the closed-form steady state")
    p.add_argument("--top", type=int, default=25, help="lines of the profile")
    p.add_argument("--json", metavar="PATH", help="write the raw numbers")
    args = p.parse_args(argv)
    freqs, amps = (QUICK_FREQS, QUICK_AMPS) if args.quick else (FREQS, AMPS)
    warnings.simplefilter("ignore", RuntimeWarning)
    rows, all_closed = run(freqs, amps, args.repeats, args.ivp_repeats, args.ivp_rtol, args.ivp_tol)
    report(rows, all_closed, args.repeats, args.ivp_repeats, args.ivp_rtol, args.ivp_tol)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"rows": rows, "closed_s_all": all_closed, "args": vars(args)}, fh, indent=1)
    if args.profile:
        profile(freqs, amps, args.top)


if __name__ == "__main__":
    main()

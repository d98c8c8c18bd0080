"""Benchmark: one harmonic-balance point versus H, per variant, against the exact
time-domain steady state, in one process.

For a pure-slip point (6 Hz, eta0 = 1 mm) and a stick-slip point (6 Hz, 566 um) of the
``y25-empty`` preset, and H in (7, 13, 25, 49), per variant

* ``tailed``: event-based HB with the closed-form tail (the default),
* ``plain``: event-based HB, truncated balance (``tail=False``),
* ``tailed+jit``: the tailed point at H = 25 with the casadi graph JIT-compiled
  (``HBOptions(jit=True)``; skip with ``--no-jit``),
* ``dlft``: AFT with the dynamic Lagrangian (``hbfric.dlft.solve_dlft``, default
  ``DLFTOptions`` but ``harmonics``; skipped when it cannot be imported); its
  ``newton/ms`` is ``PeriodicSolution.solve_time_s`` (MINPACK hybr with the casadi Jacobian)
  and ``it`` counts residual evaluations,

it reports

* ``build/s``: casadi graph build of the structure (``harmonic_balance.build_time``,
  first call; later solves reuse the cached graph);
* ``newton/ms``: the Newton solve only (``PeriodicSolution.solve_time_s``), median over
  ``--repeats`` solves from the same guess after one untimed warm-up;
* ``it``: Newton iterations from the guess of the exact steady state at the same point
  (what ``solve_hb`` does by default) and, ``it_nb``/``nb/ms``, from the guess of the
  steady state at a neighbouring amplitude (+2 %: a continuation-like predictor);
* ``metr/ms``: the rest of a ``solve_hb`` call (consistency check, reconstruction,
  rms/peaks, harmonics, Floquet multipliers), median wall time of the call minus its
  Newton time;
* ``stab%``: the share of the whole ``solve_hb`` call spent on the Floquet multipliers
  (``hbfric.stability.floquet_of_hb``, median of its own repeats);
* errors relative to the time-domain steady state: ``|X_1(u)|``, rms z'', rms dQ, and
  the stick fraction (absolute);
* the ratio of one time-domain steady state (median over repeats) to one HB point:
  Newton only, and the whole ``solve_hb`` call.

Target: a tailed event point at H = 25 in under 0.2 ms (Newton solve).

Usage::

    python benchmarks/hb.py                 # 20 repeats per cell
    python benchmarks/hb.py --repeats 5 --H 7 25
    python benchmarks/hb.py --json out.json
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import sys
import time

import numpy as np

import hbfric
from hbfric import harmonic_balance as hbm
from hbfric.harmonic_balance import HBOptions, guess_from_steady_state, solve_hb
from hbfric.solution import Status
from hbfric.steady import steady_state

POINTS = (("pure slip", 6.0, 1e-3), ("stick-slip", 6.0, 566e-6))
HS = (7, 13, 25, 49)


def _rel(a, b):
    return abs(a / b - 1.0) if b != 0 else abs(a - b)


def _median_time(fn, repeats):
    ts = []
    out = None
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t)
    return out, statistics.median(ts)


def _dlft():
    try:
        from hbfric.dlft import solve_dlft  # noqa: F401
    except Exception as exc:  # the module is a prototype while being written
        return None, f"{type(exc).__name__}: {exc}"
    return solve_dlft, ""


def _errors(sol, ss):
    return {
        "e_u1": _rel(sol.u1_amplitude, ss.u1_amplitude),
        "e_rms_acc": _rel(sol.rms_acc, ss.rms_acc),
        "e_rms_dq": _rel(sol.rms_dq, ss.rms_dq),
        "e_stick": abs(sol.stick_fraction - ss.stick_fraction),
    }


def _balanced(sol) -> bool:
    """Newton (or the DLFT's solver) converged, consistent or not."""
    return sol.status in (Status.CONVERGED, Status.INCONSISTENT)


def run_events(model, name, f, amp, H, tail, ss, ss_nb, repeats, jit=False):
    track = hbfric.Track.harmonic(amp, f)
    opts = HBOptions(harmonics=H, tail=tail, jit=jit)
    topo, z0 = guess_from_steady_state(ss)
    topo_nb, z_nb = guess_from_steady_state(ss_nb)
    nd = hbm.nondimensional(model, track)
    build = hbm.build_time(topo, H, tuple(nd.p), tail, jit)
    solve = lambda z: solve_hb(model, track, opts, topology=topo, guess=z)  # noqa: E731
    sol = solve(z0)  # warm-up (untimed)
    newton, wall = [], []
    for _ in range(repeats):
        t = time.perf_counter()
        s = solve(z0)
        wall.append(time.perf_counter() - t)
        newton.append(s.solve_time_s)
    from hbfric import stability

    stab = []
    for _ in range(repeats):
        t = time.perf_counter()
        stability.floquet_of_hb(sol)
        stab.append(time.perf_counter() - t)
    row = {
        "point": name, "variant": ("tailed" if tail else "plain") + ("+jit" if jit else ""), "H": H,
        "stability_ms": 1e3 * statistics.median(stab),
        "stability_share": statistics.median(stab) / statistics.median(wall),
        "topology": topo.label,
        "build_s": build, "newton_ms": 1e3 * statistics.median(newton),
        "call_ms": 1e3 * statistics.median(wall),
        "metrics_ms": 1e3 * (statistics.median(wall) - statistics.median(newton)),
        "iterations": sol.iterations, "converged": _balanced(sol), "consistent": sol.consistent,
        "residual": sol.residual,
    }
    if topo_nb == topo:
        nbt = []
        for _ in range(max(3, repeats // 2)):
            snb = solve(z_nb)
            nbt.append(snb.solve_time_s)
        row.update(it_nb=snb.iterations, nb_ms=1e3 * statistics.median(nbt), nb_converged=_balanced(snb))
    else:
        row.update(it_nb=None, nb_ms=None, nb_converged=None)
    row.update(_errors(sol, ss) if _balanced(sol) else {"e_u1": np.nan, "e_rms_acc": np.nan, "e_rms_dq": np.nan,
                                                       "e_stick": np.nan})
    return row


def run_dlft(solve_dlft, model, name, f, amp, H, ss, ss_nb, repeats):
    from hbfric.dlft import DLFTOptions

    track = hbfric.Track.harmonic(amp, f)
    opts = DLFTOptions(harmonics=H)
    sol = solve_dlft(model, track, opts, guess=ss)  # first call: builds the graph (untimed warm-up)
    build = sol.detail.build_time_s
    times, wall = [], []
    for _ in range(repeats):
        t = time.perf_counter()
        s = solve_dlft(model, track, opts, guess=ss)
        wall.append(time.perf_counter() - t)
        times.append(s.solve_time_s)
    newton = statistics.median(times)
    nb = [solve_dlft(model, track, opts, guess=ss_nb) for _ in range(max(1, repeats // 2))]
    row = {
        "point": name, "variant": "dlft", "H": H, "topology": sol.topology.label,
        "build_s": build, "newton_ms": 1e3 * newton,
        "call_ms": 1e3 * statistics.median(wall), "metrics_ms": 1e3 * (statistics.median(wall) - newton),
        "iterations": sol.iterations, "converged": _balanced(sol), "consistent": sol.success,
        "residual": sol.residual,
        "it_nb": nb[-1].iterations, "nb_ms": 1e3 * statistics.median([x.solve_time_s for x in nb]),
        "nb_converged": _balanced(nb[-1]),
    }
    row.update(_errors(sol, ss))
    return row


def run(Hs, repeats, td_repeats, jit=True):
    model = hbfric.preset("y25-empty")
    solve_dlft, why = _dlft()
    rows, td = [], {}
    for name, f, amp in POINTS:
        track = hbfric.Track.harmonic(amp, f)
        steady_state(model, track)  # warm-up
        ss, t_td = _median_time(lambda: steady_state(model, track), td_repeats)  # noqa: B023
        ss_nb = steady_state(model, hbfric.Track.harmonic(1.02 * amp, f))
        td[name] = {"ms": 1e3 * t_td, "A": ss.A, "topology": "slip" if ss.stick_intervals_per_period == 0
                    else f"stick-slip({ss.stick_intervals_per_period})"}
        for tail in (True, False):
            for H in Hs:
                rows.append(run_events(model, name, f, amp, H, tail, ss, ss_nb, repeats))
                print(".", end="", flush=True, file=sys.stderr)
        if jit and 25 in Hs:
            # the same tailed point with the casadi graph compiled (HBOptions(jit=True))
            try:
                rows.append(run_events(model, name, f, amp, 25, True, ss, ss_nb, repeats, jit=True))
            except Exception as exc:  # e.g. no C compiler: report, do not abort
                rows.append({"point": name, "variant": "tailed+jit", "H": 25, "error": f"{type(exc).__name__}: {exc}"})
        if solve_dlft is not None:
            for H in Hs:
                try:
                    rows.append(run_dlft(solve_dlft, model, name, f, amp, H, ss, ss_nb, max(3, repeats // 4)))
                except Exception as exc:  # report, do not abort the benchmark
                    rows.append({"point": name, "variant": "dlft", "H": H, "error": f"{type(exc).__name__}: {exc}"})
    print(file=sys.stderr)
    return rows, td, why


def _fmt(x, spec, width):
    if x is None or (isinstance(x, float) and not np.isfinite(x)):
        return f"{'-':>{width}}"
    return f"{x:>{width}{spec}}"


def report(rows, td, why, repeats, td_repeats):
    print(f"python {platform.python_version()} | numpy {np.__version__} | {platform.machine()} | "
          f"repeats {repeats} (HB), {td_repeats} (time domain)")
    for name, d in td.items():
        print(f"time-domain steady state, {name} (A = {d['A']:.4f}, {d['topology']}): {d['ms']:.2f} ms")
    print()
    hdr = (f"{'point':<10} {'variant':<7} {'H':>3} {'build/s':>7} {'newton/ms':>9} {'it':>3} {'it_nb':>5} "
           f"{'nb/ms':>6} {'metr/ms':>7} {'e_u1':>8} {'e_rmsacc':>8} {'e_rmsdq':>8} {'e_stick':>8} "
           f"{'td/newton':>9} {'td/call':>7} {'stab%':>5}")
    print(hdr)
    print("-" * len(hdr))
    for r in rows:
        if "error" in r:
            print(f"{r['point']:<10} {r['variant']:<7} {r['H']:>3} failed: {r['error']}")
            continue
        tdms = td[r["point"]]["ms"]
        flag = "" if r["converged"] and r["consistent"] else "  (not converged/consistent)"
        print(f"{r['point']:<10} {r['variant']:<7} {r['H']:>3} {_fmt(r['build_s'], '.3f', 7)} "
              f"{_fmt(r['newton_ms'], '.3f', 9)} {_fmt(r['iterations'], 'd', 3)} {_fmt(r['it_nb'], 'd', 5)} "
              f"{_fmt(r['nb_ms'], '.3f', 6)} {_fmt(r['metrics_ms'], '.2f', 7)} {_fmt(r['e_u1'], '.1e', 8)} "
              f"{_fmt(r['e_rms_acc'], '.1e', 8)} {_fmt(r['e_rms_dq'], '.1e', 8)} {_fmt(r['e_stick'], '.1e', 8)} "
              f"{_fmt(tdms / r['newton_ms'], '.3g', 9)} {_fmt(tdms / r['call_ms'], '.2g', 7)} "
              f"{_fmt(None if r.get('stability_share') is None else 100 * r['stability_share'], '.0f', 5)}{flag}")
    print("-" * len(hdr))
    print("newton/ms: Newton solve only (PeriodicSolution.solve_time_s) from the exact steady state's guess;")
    print("it_nb, nb/ms: iterations and Newton time from the guess of the steady state at 1.02 eta0;")
    print("metr/ms: rest of the solve_hb call (consistency check, reconstruction, rms/peaks, harmonics, Floquet);")
    print("stab%: share of the solve_hb call spent on the Floquet multipliers (stability.floquet_of_hb);")
    print("e_*: relative error vs the time-domain steady state (stick fraction absolute);")
    print("td/newton, td/call: one time-domain steady state over one HB point (Newton only / whole call).")
    if why:
        print(f"DLFT: not benchmarked ({why})")
    tgt = [r for r in rows if r.get("variant", "").startswith("tailed") and r.get("H") == 25 and "error" not in r]
    for r in tgt:
        print(f"target {r['variant']} H = 25 Newton < 0.2 ms, {r['point']}: exact-state guess "
              f"{'met' if r['newton_ms'] < 0.2 else 'NOT met'} ({r['newton_ms']:.3f} ms, {r['iterations']} "
              f"iterations); neighbour guess {'met' if (r['nb_ms'] or 1e9) < 0.2 else 'NOT met'} "
              f"({_fmt(r['nb_ms'], '.3f', 0)} ms, {r['it_nb']} iterations); whole solve_hb call {r['call_ms']:.2f} ms")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=20, help="timed HB solves per cell")
    p.add_argument("--td-repeats", type=int, default=5, help="timed time-domain steady states per point")
    p.add_argument("--H", type=int, nargs="+", default=list(HS), help="harmonics")
    p.add_argument("--json", metavar="PATH", help="write the raw numbers")
    p.add_argument("--no-jit", dest="jit", action="store_false", help="skip the JIT-compiled row (H = 25)")
    args = p.parse_args(argv)
    if args.repeats < 1 or args.td_repeats < 1:
        p.error("--repeats and --td-repeats must be >= 1")
    rows, td, why = run(tuple(args.H), args.repeats, args.td_repeats, args.jit)
    report(rows, td, why, args.repeats, args.td_repeats)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"rows": rows, "time_domain": td, "dlft": why or "benchmarked", "args": vars(args)}, fh,
                      indent=1, default=float)


if __name__ == "__main__":
    main()

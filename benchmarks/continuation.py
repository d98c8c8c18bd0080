"""Benchmark: the default study (Fig. 8: y25-empty, 6 and 9 Hz, A from 0 to 5) by
continuation, end to end and per point, against the same curves computed point by point
with the exact time-domain steady state, in one process.

What is measured (``time.perf_counter``):

* ``cold``: the first run of each branch in a fresh process, casadi graph builds
  included; ``build`` is the graph-build time the branch reports
  (``Branch.meta["timing_s"]["graph_build"]``) and, as a cross-check, ``cold - warm``;
* ``warm``: the median over ``--repeats`` further runs of the same branch (graphs
  cached: the cost "after the casadi graphs are built"), with the part spent in the
  per-point metrics (reconstruction, rms/peaks, harmonics) shown separately
  (``Branch.meta["timing_s"]["metrics"]``); the warm runs include the time-domain seeds
  the continuation itself uses (one per segment);
* ``td``: :func:`hbfric.steady.steady_state` at every amplitude of the branch (the same
  points), summed; median over ``--td-repeats`` passes;
* ratios ``td / warm`` per point (all points; and over the points that need a solve,
  i.e. not locked, where the locked stretch is exact and nearly free in both);
* agreement: worst relative difference of rms z'' and rms dQ between the branch and the
  time domain at those points (so the ratio is read at a known accuracy).

* stability: the part of each warm branch spent on the Floquet multipliers of every
  point (``Branch.meta["timing_s"]["stability"]``, the exact monodromy at the
  balance's events) and on locating crossings of the unit circle
  (``"stability_located"``), per point and as a share of the branch; the same for the
  y25-empty 1.5 Hz branch over A = 1..5 (a symmetry-breaking point, located, and the
  asymmetric branch switched onto, timed separately).

Targets: the whole default study under 1 s after the graph build; per point at
least 10 times faster than the time-domain steady state. Stability: under 20 % of a
point's cost.

Usage::

    python benchmarks/continuation.py                # 5 warm repeats, 3 time-domain passes
    python benchmarks/continuation.py --repeats 2 --td-repeats 1   # quicker
    python benchmarks/continuation.py --json out.json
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
from hbfric.continuation import continue_amplitude
from hbfric.steady import steady_state
from hbfric.io.study import default_study


def _run_branch(study, spec):
    t = time.perf_counter()
    b = continue_amplitude(study.model, spec.freq_hz, spec.A_from, spec.A_to, study.options)
    return b, time.perf_counter() - t


def _td_pass(model, freq, amps):
    out = []
    t_all = time.perf_counter()
    for a in amps:
        t = time.perf_counter()
        ss = steady_state(model, hbfric.Track.harmonic(float(a), freq))
        out.append((ss, time.perf_counter() - t))
    return out, time.perf_counter() - t_all


def run(repeats: int, td_repeats: int):
    study = default_study()
    model = study.model
    rows = []
    # ---- cold: first run of every branch (graph builds included) ----------------
    cold = {}
    t0 = time.perf_counter()
    for spec in study.branches:
        b, dt = _run_branch(study, spec)
        cold[spec.freq_hz] = (b, dt)
    cold_study = time.perf_counter() - t0
    # ---- warm: graphs cached -----------------------------------------------------
    warm_study = []
    warm = {spec.freq_hz: [] for spec in study.branches}
    for _ in range(repeats):
        t0 = time.perf_counter()
        for spec in study.branches:
            b, dt = _run_branch(study, spec)
            warm[spec.freq_hz].append((b, dt))
        warm_study.append(time.perf_counter() - t0)
    # ---- the same points by the time-domain steady state --------------------------
    for spec in study.branches:
        f = spec.freq_hz
        b_cold, t_cold = cold[f]
        wt = [dt for _, dt in warm[f]]
        b = warm[f][-1][0]
        t_warm = statistics.median(wt)
        t_metrics = statistics.median([bb.meta["timing_s"]["metrics"] for bb, _ in warm[f]])
        amps = b["amp_m"]
        solved = np.asarray(b["topology"] != "locked") & (amps > 0)
        pts = np.flatnonzero(amps > 0)
        td_tot, td_solved, td_pp = [], [], []
        ss_list = None
        for _ in range(td_repeats):
            res, tot = _td_pass(model, f, amps[pts])
            td_tot.append(tot)
            td_solved.append(sum(dt for (ss, dt), i in zip(res, pts) if solved[i]))
            td_pp.append([dt for _, dt in res])
            ss_list = [ss for ss, _ in res]
        td_total = statistics.median(td_tot)
        td_solved_total = statistics.median(td_solved)
        d_acc = max(abs(b["rms_acc_m_s2"][i] / ss.rms_acc - 1) for i, ss in zip(pts, ss_list))
        d_dq = max(abs(b["rms_dq_N"][i] / ss.rms_dq - 1) for i, ss in zip(pts, ss_list))
        n = len(b)
        n_solved = int(np.sum(solved))
        # the warm branch time attributed to the solved points: everything but the
        # (exact, closed-form) locked points, whose cost is their metrics only
        rows.append({
            "freq_hz": f,
            "points": n,
            "points_solved": n_solved,
            "topologies": {t: int(np.sum(b["topology"] == t)) for t in dict.fromkeys(b["topology"])},
            "stop_reason": b.stop_reason,
            "cold_s": t_cold,
            "build_s_meta": b_cold.meta["timing_s"]["graph_build"],
            "build_s_cold_minus_warm": t_cold - t_warm,
            "warm_s": t_warm,
            "warm_s_all": wt,
            "warm_metrics_s": t_metrics,
            "warm_ms_per_point": 1e3 * t_warm / n,
            "warm_ms_per_solved_point": 1e3 * t_warm / max(n_solved, 1),
            "td_s": td_total,
            "td_ms_per_point": 1e3 * td_total / len(pts),
            "td_ms_per_point_median": 1e3 * statistics.median(np.median(np.array(td_pp), axis=0)),
            "td_solved_s": td_solved_total,
            "ratio_all": td_total / t_warm * n / len(pts),
            "core_ms_per_point": 1e3 * (t_warm - t_metrics) / n,
            "ratio_core": (td_total / len(pts)) / ((t_warm - t_metrics) / n),
            "ratio_solved": td_solved_total / max(n_solved, 1) / (t_warm / max(n_solved, 1)),
            "d_rms_acc": d_acc,
            "d_rms_dq": d_dq,
            "stability_s": b.meta["timing_s"]["stability"] + b.meta["timing_s"]["stability_located"],
        })
    summary = {
        "cold_study_s": cold_study,
        "warm_study_s": statistics.median(warm_study),
        "warm_study_s_all": warm_study,
        "build_s_meta": sum(r["build_s_meta"] for r in rows),
        "metrics_s": sum(r["warm_metrics_s"] for r in rows),
        "td_study_s": sum(r["td_s"] for r in rows),
    }
    summary["stability_rows"] = _stability_rows(study.options)
    return rows, summary


def _stability_rows(options):
    """Share of the stability in the warm runs of the 1.5 Hz preset branch (with a
    symmetry-breaking point and a switched branch)."""
    model = hbfric.preset("y25-empty")
    out = []
    continue_amplitude(model, 1.5, 1.0, 5.0, options)  # graphs
    t = time.perf_counter()
    b = continue_amplitude(model, 1.5, 1.0, 5.0, options)
    total = time.perf_counter() - t
    for br in b.all_branches():
        ts = br.meta["timing_s"]
        stab = ts["stability"] + ts["stability_located"]
        own = ts["total"] - sum(c.meta["timing_s"]["total"] for c in br.switched)
        out.append({"branch": "1.5 Hz" + (f" {br.meta['name']}" if "name" in br.meta else ""), "points": len(br),
                    "total_s": own, "stability_s": stab, "located_s": ts["stability_located"],
                    "evaluations": br.meta.get("stability_evaluations", 0),
                    "bifurcations": [s.kind for s in br.bifurcations()]})
    out.append({"branch": "1.5 Hz all", "points": sum(r["points"] for r in out), "total_s": total,
                "stability_s": sum(r["stability_s"] for r in out), "located_s": sum(r["located_s"] for r in out),
                "evaluations": sum(r["evaluations"] for r in out), "bifurcations": []})
    return out


def report(rows, s, repeats, td_repeats):
    print(f"hbfric {hbfric.__version__ if hasattr(hbfric, '__version__') else ''} | python "
          f"{platform.python_version()} | numpy {np.__version__} | {platform.machine()} | "
          f"warm repeats {repeats}, time-domain passes {td_repeats}")
    print("default study: y25-empty, A 0 -> 5, H = 25 tailed (ContinuationOptions defaults)\n")
    hdr = (f"{'f/Hz':>5} {'pts':>4} {'solved':>6} {'stop':>12} {'cold/s':>7} {'build/s':>8} "
           f"{'warm/s':>7} {'metr/s':>7} {'ms/pt':>6} {'td ms/pt':>8} {'ratio':>6} {'ratio*':>6} "
           f"{'core':>5} {'ratio_c':>7} {'d_rms_acc':>9} {'d_rms_dq':>9}")
    print(hdr)
    print("-" * len(hdr))
    for r in rows:
        print(f"{r['freq_hz']:>5g} {r['points']:>4d} {r['points_solved']:>6d} {r['stop_reason']:>12} "
              f"{r['cold_s']:>7.3f} {r['build_s_meta']:>8.3f} {r['warm_s']:>7.3f} {r['warm_metrics_s']:>7.3f} "
              f"{r['warm_ms_per_point']:>6.2f} {r['td_ms_per_point']:>8.2f} {r['ratio_all']:>6.1f} "
              f"{r['ratio_solved']:>6.1f} {r['core_ms_per_point']:>5.2f} {r['ratio_core']:>7.1f} "
              f"{r['d_rms_acc']:>9.1e} {r['d_rms_dq']:>9.1e}")
    print("-" * len(hdr))
    print("pts: points on the branch; solved: not locked (locked points are exact and nearly free);")
    print("ms/pt: warm branch time / pts; td ms/pt: time-domain steady state per point (mean);")
    print("ratio = td / continuation per point over all points; ratio* over the solved points only")
    print("  (the whole continuation time vs the time domain at those points);")
    print("metr/s: per-point metrics and consistency checks inside the warm run (Branch.meta timing);")
    print("core: (warm - metrics) / pts in ms, the continuation proper (predictor, corrector, tangents,")
    print("  monitors, time-domain seeds); ratio_c = td ms/pt / core;")
    print("d_rms_*: worst relative difference branch vs time domain over the points.")
    for r in rows:
        print(f"  {r['freq_hz']:g} Hz topologies {r['topologies']}; build cold-warm "
              f"{r['build_s_cold_minus_warm']:.3f} s; warm runs {', '.join(f'{x:.3f}' for x in r['warm_s_all'])} s")
    print()
    print(f"whole study cold (graph builds included): {s['cold_study_s']:.3f} s; graph build (meta): "
          f"{s['build_s_meta']:.3f} s")
    print(f"whole study after the graph build (warm, median of {repeats}): {s['warm_study_s']:.3f} s "
          f"(of which per-point metrics {s['metrics_s']:.3f} s, i.e. {s['warm_study_s'] - s['metrics_s']:.3f} s "
          f"continuation proper incl. time-domain seeds)")
    print(f"same points by the time-domain steady state: {s['td_study_s']:.3f} s")
    print()
    print("stability (Floquet multipliers at every point + locating crossings), warm runs:")
    for r in rows:
        share = r["stability_s"] / r["warm_s"]
        print(f"  {r['freq_hz']:g} Hz: {1e3 * r['stability_s'] / r['points']:.3f} ms/pt of "
              f"{r['warm_ms_per_point']:.3f} ms/pt ({100 * share:.1f} % of the branch)")
    for r in s["stability_rows"]:
        share = r["stability_s"] / r["total_s"]
        print(f"  {r['branch']}: {r['points']} pts, {r['evaluations']} monodromies, stability "
              f"{1e3 * r['stability_s']:.1f} ms (locating {1e3 * r['located_s']:.1f} ms) of {r['total_s']:.3f} s "
              f"({100 * share:.1f} %; {1e3 * r['stability_s'] / max(r['points'], 1):.3f} ms/pt of "
              f"{1e3 * r['total_s'] / max(r['points'], 1):.2f} ms/pt) {' '.join(r['bifurcations'])}")
    worst = max([r["stability_s"] / r["warm_s"] for r in rows]
                + [r["stability_s"] / r["total_s"] for r in s["stability_rows"]])
    print(f"target stability < 20 % of a point's cost: {'met' if worst < 0.2 else 'NOT met'} "
          f"(worst share {100 * worst:.1f} %)")
    ok1 = s["warm_study_s"] < 1.0
    rmin = min(r["ratio_all"] for r in rows)
    rmin_s = min(r["ratio_solved"] for r in rows)
    print(f"target whole study < 1 s after build: {'met' if ok1 else 'NOT met'} ({s['warm_study_s']:.3f} s)")
    print(f"target per point >= 10x faster than the time domain: "
          f"{'met' if rmin >= 10 else 'NOT met'} (all points: min {rmin:.1f}x; solved points: min {rmin_s:.1f}x)")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=5, help="warm runs of the whole study")
    p.add_argument("--td-repeats", type=int, default=3, help="passes of the time-domain curve")
    p.add_argument("--json", metavar="PATH", help="write the raw numbers")
    args = p.parse_args(argv)
    if args.repeats < 1 or args.td_repeats < 1:
        p.error("--repeats and --td-repeats must be >= 1")
    rows, summary = run(args.repeats, args.td_repeats)
    report(rows, summary, args.repeats, args.td_repeats)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"rows": rows, "summary": summary, "args": vars(args), "argv": sys.argv}, fh, indent=1,
                      default=float)


if __name__ == "__main__":
    main()

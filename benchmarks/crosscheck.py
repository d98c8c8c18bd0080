"""Benchmark: the cross-check of the default study and a 40 x 40 stick-slip map, wall
time with 1 and 2 local workers, in one run.

What is measured (``time.perf_counter``, wall time):

* ``continuation``: the two branches of the default study (Fig. 8: y25-empty, 6 and
  9 Hz, ``A`` from 0 to 5, tailed event HB), once, untimed against the workers (the
  cross-check starts from the saved-in-memory branches, as ``hbfric crosscheck
  --branch`` does);
* ``crosscheck``: :func:`hbfric.crosscheck.crosscheck_branch` (``method="hb"``) of both
  branches: one exact time-domain steady state per branch point, compared with the
  branch's own values;
* ``map`` (split into ``grid`` and ``bound.``, the boundary bisection, by the time of
  the last progress call): :func:`hbfric.crosscheck.stick_slip_map` on ``freq_hz = linspace(4, 12, 40)``
  x ``A = linspace(0.5, 3, 40)`` (1600 points) with the methods ``hb`` and
  ``slip-only`` (``--methods`` to change): per point the exact steady state, each
  method's solve and the comparison; then the computed no-stick boundary (bisection of
  the exact steady state to 1e-9 relative) per frequency column.

``workers = 1`` runs in this process (no pool); ``workers = 2`` is a fresh
``concurrent.futures.ProcessPoolExecutor`` per call (its start-up is included). One
untimed warm-up of every method runs first, so the in-process graph caches are built
before any timing (the pool's workers are forked from this process on Linux and
inherit them). The results of the 1- and 2-worker runs are checked to be identical
(flags, topologies, boundary), and the table reports the flag counts and the worst
relative difference of the computed no-stick boundary from the closed form. ``CPU s`` is
the CPU time of this process and the pool's workers during the run (with 2 workers
well below 2 x wall time, the cores were not both ours); the load average before and
after is printed, since the machine may be shared.

Result on the development machine (2 cores, shared; 2026-12-13, after commit 32db913;
two runs started on a quiet machine, load average 1.2 and 0.6)::

    workers | crosscheck s  ms/point |  map s  grid s  bound. s  ms/point | speed-up cc   map | CPU s
          1 |    0.45         4.4    |  29.5    22.4     7.1      18.4    |     1.00     1.00 |  30.0
          2 |    0.46         4.5    |  15.7    12.0     3.7       9.8    |     0.99     1.88 |  32.0
          1 |    0.45         4.5    |  27.3    21.2     6.2      17.1    |     1.00     1.00 |  27.8
          2 |    0.39         3.8    |  15.6    12.0     3.5       9.7    |     1.18     1.76 |  31.6

    default study: 102 points (100 with a track), continuation 1.8 s; flags 50/0/0 (6 Hz) and
    50/0/0 (9 Hz) valid/inaccurate/invalid; map: locked 320, stick-slip 326, slip 954;
    hb 1600 valid; slip-only 954 valid / 646 invalid (exactly the locked + stick-slip
    points); computed vs closed-form no-stick boundary <= 3.5e-10 relative in all 40
    columns; 1- and 2-worker results identical.

The map scales with the workers (1.8x on 2 cores, CPU time ~2 x wall); the branch
cross-check does not (4.5 ms per point: the pool's start-up and one submit per point
cost as much as the second core saves). Runs with another test suite on the second
core gave 1.0-1.4x for the map (CPU time ~= wall time), so read the table with the
load line.

Usage::

    python benchmarks/crosscheck.py                 # the full benchmark (minutes)
    python benchmarks/crosscheck.py --n 8           # 8 x 8 map, quick look
    python benchmarks/crosscheck.py --json out.json
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time

import numpy as np

import hbfric
from hbfric.crosscheck import crosscheck_branch, stick_slip_map
from hbfric.io.study import default_study, run_branch


def _cpu() -> float:
    """CPU seconds of this process and its reaped children (the pool's workers)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def _timed(fn):
    t = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t


def _flag_counts(flags) -> str:
    fl = np.asarray(flags, dtype=object).ravel()
    return "/".join(str(int(np.sum(fl == f))) for f in ("valid", "inaccurate", "invalid"))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=40, help="map grid size n x n (default 40)")
    ap.add_argument("--methods", default="hb,slip-only", help="map methods (default hb,slip-only)")
    ap.add_argument("--workers", default="1,2", help="worker counts to time (default 1,2)")
    ap.add_argument("--json", help="write the raw numbers as JSON")
    args = ap.parse_args(argv)
    methods = tuple(args.methods.split(","))
    worker_counts = [int(w) for w in args.workers.split(",")]

    study = default_study()
    model = study.model
    (branches, t_cont) = _timed(lambda: [run_branch(study, s) for s in study.branches])
    n_pts = sum(len(b) for b in branches)
    fs = np.linspace(4.0, 12.0, args.n)
    As = np.linspace(0.5, 3.0, args.n)

    # untimed warm-up: every method once in this process (graph caches, imports)
    stick_slip_map(model, fs[:1], As[[0, -1]], methods=methods, workers=1)
    crosscheck_branch(branches[0], model, indices=[len(branches[0]) - 1], workers=1)

    rows, results = [], {}
    load0 = os.getloadavg()
    for w in worker_counts:
        c0 = _cpu()
        ccs, t_cc = _timed(lambda: [crosscheck_branch(b, model, method="hb", workers=w) for b in branches])
        last = [0.0]

        def progress(done, total):  # called for the grid points only, not the boundary
            last[0] = time.perf_counter()

        t0 = time.perf_counter()
        sm, t_map = _timed(lambda: stick_slip_map(model, fs, As, methods=methods, workers=w, progress=progress))
        t_grid = last[0] - t0
        cpu = _cpu() - c0
        results[w] = (ccs, sm)
        rows.append({"workers": w, "crosscheck_s": t_cc, "crosscheck_points": n_pts,
                     "map_s": t_map, "map_grid_s": t_grid, "map_boundary_s": t_map - t_grid,
                     "map_points": int(fs.size * As.size), "cpu_s": cpu})
    load1 = os.getloadavg()

    # the runs must agree with each other (the pool changes the schedule, not the numbers)
    ref_cc, ref_sm = results[worker_counts[0]]
    for w in worker_counts[1:]:
        ccs, sm = results[w]
        for a, b in zip(ref_cc, ccs):
            assert list(a.flags) == list(b.flags), f"crosscheck flags differ between workers {worker_counts[0]} and {w}"
        assert (sm.td_topology == ref_sm.td_topology).all(), f"map topology differs with {w} workers"
        for m in methods:
            assert (sm.flags[m] == ref_sm.flags[m]).all(), f"map flags of {m} differ with {w} workers"
        assert np.array_equal(sm.no_stick_computed_A, ref_sm.no_stick_computed_A, equal_nan=True)

    rel = np.abs(ref_sm.no_stick_computed_A / ref_sm.no_stick_closed_form_A - 1.0)
    n_bnd = int(np.sum(np.isfinite(rel)))
    worst_bnd = float(np.nanmax(rel)) if n_bnd else float("nan")

    print(f"hbfric {hbfric.__version__}, Python {platform.python_version()}, {os.cpu_count()} cores "
          f"({platform.machine()}), numpy {np.__version__}")
    print(f"default study: {len(branches)} branches, {n_pts} points; continuation {t_cont:.2f} s (once)")
    print(f"map: {fs.size} x {As.size} (f = 4..12 Hz, A = 0.5..3), methods {', '.join(methods)}")
    print()
    hdr = (f"{'workers':>7} | {'crosscheck s':>12} {'ms/point':>9} | {'map s':>8} {'grid s':>7} "
           f"{'bound. s':>8} {'ms/point':>9} | {'speed-up cc':>11} {'map':>6}")
    print(hdr)
    print("-" * len(hdr))
    base = rows[0]
    for r in rows:
        print(f"{r['workers']:>7} | {r['crosscheck_s']:>12.2f} {1e3 * r['crosscheck_s'] / n_pts:>9.2f} | "
              f"{r['map_s']:>8.1f} {r['map_grid_s']:>7.1f} {r['map_boundary_s']:>8.1f} "
              f"{1e3 * r['map_s'] / r['map_points']:>9.2f} | "
              f"{base['crosscheck_s'] / r['crosscheck_s']:>11.2f} {base['map_s'] / r['map_s']:>6.2f} | "
              f"{r['cpu_s']:>6.1f}")
    print()
    for b, c in zip(branches, ref_cc):
        print(f"crosscheck {b['freq_hz'][0]:g} Hz: {len(c.points)} points, valid/inaccurate/invalid "
              f"{_flag_counts(c.flags)}")
    topo = ref_sm.td_topology.ravel()
    print(f"map exact topology: locked {int(np.sum(topo == 'locked'))}, stick-slip "
          f"{int(sum(str(t).startswith('stick-slip') for t in topo))}, slip {int(np.sum(topo == 'slip'))}, "
          f"other {int(sum(t not in ('locked', 'slip') and not str(t).startswith('stick-slip') for t in topo))}")
    for m in methods:
        print(f"map flags {m}: valid/inaccurate/invalid {_flag_counts(ref_sm.flags[m])}")
    print(f"no-stick boundary: computed in {n_bnd}/{fs.size} columns, worst |computed/closed - 1| = {worst_bnd:.2e}")
    print(f"load average (1 min) before / after the timed runs: {load0[0]:.2f} / {load1[0]:.2f} "
          f""
          f"(this benchmark alone adds ~1 with 1 worker, ~2 with 2; more means shared cores)")
    if len(worker_counts) > 1:
        print(f"{worker_counts[0]}- and {'/'.join(map(str, worker_counts[1:]))}-worker results identical: yes")

    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"rows": rows, "continuation_s": t_cont, "n_map": args.n, "methods": methods,
                       "boundary_worst_rel": worst_bnd, "loadavg": [load0, load1], "python": platform.python_version(),
                       "cores": os.cpu_count()}, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Audit: a stick-slip map's "from rest" column against long exact runs from rest.

Reads a map CSV written by ``hbfric map`` (columns ``freq_hz``, ``A``,
``td_period_multiple``, ``td_topology``) and, for every cell, runs the exact switching
solver from rest for ``--periods`` periods (independent of the attractor search that
made the map), then classifies the run's end: ``locked`` (no event in the last
period), period ``k`` (the stroboscopic samples of the last 8 periods repeat after
``k <= 8`` periods to 1e-6 of their size), or ``none``. Prints the cells where the two
disagree and the count.

    python benchmarks/map_audit.py MAP.csv [--mu-s 0.3 --mu-k 0.1] [--periods 3000] [--workers 2]
"""

from __future__ import annotations

import argparse
import csv
import math
from concurrent.futures import ProcessPoolExecutor

import numpy as np

import hbfric
from hbfric.model import Track
from hbfric.timedomain import simulate


def _long_run_class(job):
    model, f, A, periods = job
    T = 1.0 / f
    run = simulate(model, Track.harmonic(model.amplitude_for_ratio(A, f), f), periods * T)
    if not np.any(run.events.t > run.t_end - T):
        return "locked"
    st = run.evaluate(run.t_end - T * np.arange(17))
    U = max(float(np.max(np.abs(st.u))), model.lock_zone)
    V = U * 2 * math.pi * f
    for k in range(1, 9):
        d = max(np.max(np.abs(st.u[:8] - st.u[k:8 + k])) / U, np.max(np.abs(st.v[:8] - st.v[k:8 + k])) / V)
        if d < 1e-6:
            return f"period {k}"
    return "none"


def _map_class(row) -> str:
    if row["td_topology"] == "locked":
        return "locked"
    k = int(float(row["td_period_multiple"] or 0))
    return f"period {k}" if k > 0 else "none"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("--mu-s", type=float, default=None)
    ap.add_argument("--mu-k", type=float, default=None)
    ap.add_argument("--periods", type=int, default=3000)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    model = hbfric.preset("y25-empty")
    changes = {k: v for k, v in (("mu_s", args.mu_s), ("mu_k", args.mu_k)) if v is not None}
    if changes:
        model = model.with_(**changes)
    with open(args.csv, newline="") as fh:
        rows = list(csv.DictReader(fh))
    jobs = [(model, float(r["freq_hz"]), float(r["A"]), args.periods) for r in rows]
    with ProcessPoolExecutor(args.workers) as ex:
        classes = list(ex.map(_long_run_class, jobs, chunksize=8))
    bad = [(r, c) for r, c in zip(rows, classes) if c != _map_class(r)]
    print(f"{len(rows)} cells, {len(rows) - len(bad)} agree with a {args.periods}-period run from rest, "
          f"{len(bad)} disagree")
    for r, c in bad:
        print(f"  {float(r['freq_hz']):7.3f} Hz  A = {float(r['A']):5.2f}  map: {_map_class(r):10s} "
              f"({r['td_topology']})  long run: {c}")


if __name__ == "__main__":
    main()

"""Speed of the multi-DOF exact time domain (:func:`hbfric.timedomain.mdof.simulate_structure`).

One period of motion on the attractor (after a run-in of ``--run-in`` periods from
rest), timed as process CPU time (best of ``--repeats`` batches of ``--batch`` calls,
so other processes on a shared machine inflate it less than wall time), for

- ``y25-2dof`` through the general path (``mdof``),
- ``y25-empty`` through the general path (``mdof-1``),
- the 1-DOF :func:`hbfric.timedomain.simulate` on the same track (``1dof``),

in the same process; ratios against the 1-DOF solver. Also the cost of a transition
matrix per segment (what a shooting Newton step needs besides the period).

    python benchmarks/mdof_timedomain.py [--repeats 7] [--batch 20] [--json PATH]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from hbfric.model import Track, preset
from hbfric.structure import structure_preset
from hbfric.timedomain import simulate
from hbfric.timedomain.mdof import simulate_structure

POINTS = [(2.0, 1.5), (3.5, 1.2), (5.0, 3.0), (8.0, 5.0), (12.0, 2.0)]  # (f Hz, A of y25-empty)


def _best(fn, repeats, batch):
    best = np.inf
    for _ in range(repeats):
        t0 = time.process_time()
        for _ in range(batch):
            fn()
        best = min(best, (time.process_time() - t0) / batch)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--batch", type=int, default=20)
    ap.add_argument("--run-in", type=int, default=50)
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    osc = preset("y25-empty")
    st1 = structure_preset("y25-empty")
    st2 = structure_preset("y25-2dof")
    rows = []
    print(f"{'f/Hz':>5} {'A':>4} {'ev/T':>5} {'mdof/ms':>8} {'mdof-1/ms':>9} {'1dof/ms':>8} {'mdof/1dof':>9} "
          f"{'mdof-1/1dof':>11} {'Phi/us':>7}")
    for f, A in POINTS:
        tr = Track.harmonic(osc.amplitude_for_ratio(A, f), f)
        T = 1.0 / f
        t0 = args.run_in * T
        r2 = simulate_structure(st2, tr, t0)
        r1 = simulate(osc, tr, t0)
        x2, v2 = r2.final_x, r2.final_v
        u1, w1 = r1.final_u, r1.final_v
        one = simulate_structure(st2, tr, t0 + T, t0=t0, x0=x2, v0=v2)
        t_mdof = _best(lambda: simulate_structure(st2, tr, t0 + T, t0=t0, x0=x2, v0=v2), args.repeats, args.batch)
        t_mdof1 = _best(lambda: simulate_structure(st1, tr, t0 + T, t0=t0, x0=[u1], v0=[w1]),
                        args.repeats, args.batch)
        t_1dof = _best(lambda: simulate(osc, tr, T, t0=t0, u0=u1, v0=w1), args.repeats, args.batch)
        segs = one.segments
        t_phi = _best(lambda: [s.flow.transition(s.t1) for s in segs], args.repeats, args.batch) / len(segs)
        row = dict(freq_hz=f, A=A, events_per_period=one.n_events, mdof_ms=1e3 * t_mdof, mdof1_ms=1e3 * t_mdof1,
                   onedof_ms=1e3 * t_1dof, ratio_mdof=t_mdof / t_1dof, ratio_mdof1=t_mdof1 / t_1dof,
                   transition_us=1e6 * t_phi)
        rows.append(row)
        print(f"{f:5.1f} {A:4.1f} {one.n_events:5d} {row['mdof_ms']:8.3f} {row['mdof1_ms']:9.3f} "
              f"{row['onedof_ms']:8.3f} {row['ratio_mdof']:9.1f} {row['ratio_mdof1']:11.1f} {row['transition_us']:7.1f}")
    med = float(np.median([r["mdof_ms"] for r in rows]))
    print(f"y25-2dof, one period: median {med:.3f} ms (CPU), target < 1 ms: {'met' if med < 1.0 else 'NOT met'}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()

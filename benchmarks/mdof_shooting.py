"""Benchmark: time of an N-DOF periodic steady state by shooting (``y25-2dof``) next to
the 1-DOF steady state (``y25-empty``) under the same track, in one process.

For a stick-slip and a pure-slip point at 6 Hz it times
:func:`hbfric.timedomain.mdof.shooting.steady_state_structure` on ``y25-2dof`` and
:func:`hbfric.timedomain.steady_state` on ``y25-empty`` (interleaved, median over
repeats after one untimed warm-up each), and reports

* the median times, their ratio and the target (< 5 ms absolute for ``y25-2dof``),
* what a solve costs: periods of motion simulated (run-in, Newton maps, verification)
  and the switching solver's time per simulated period of each model, so the floor
  ``periods x time per period`` is visible beside the total,
* the accuracy of the harmonics' quadrature (composite 20-point Gauss-Legendre per
  phase, :mod:`hbfric.metrics`): the largest difference of every DOF's, contact's and
  wheel's harmonics from a rule with sub-intervals half as long, relative to each
  signal's peak.

BLAS is pinned to one thread before numpy is imported (on a shared 2-core machine its
threads make a 4 x 4 ``expm`` 20x slower); both solvers run under the same setting.

Usage::

    python benchmarks/mdof_shooting.py            # 7 repeats
    python benchmarks/mdof_shooting.py --quick    # 3 repeats
    python benchmarks/mdof_shooting.py --json out.json
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

import hbfric  # noqa: E402
from hbfric import metrics  # noqa: E402
from hbfric.model import Track  # noqa: E402
from hbfric.structure import y25_2dof  # noqa: E402
from hbfric.timedomain import simulate, steady_state  # noqa: E402
from hbfric.timedomain.mdof.shooting import steady_state_structure  # noqa: E402
from hbfric.timedomain.mdof.switching import simulate_structure  # noqa: E402

POINTS = ((1e-3, 6.0, "stick-slip"), (1e-2, 6.0, "pure slip"))
TARGET_MS = 5.0


def _median_ms(fn, repeats):
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return 1e3 * statistics.median(ts)


def _quadrature_error(sol) -> float:
    """Largest difference of the harmonics from a rule twice as fine, relative to each
    signal's peak."""
    d = sol.detail
    S = sol.model
    w_content = 2.0 * math.pi * float(np.max(S.natural_frequencies_hz))
    H = sol.n_harmonics
    P = d.period
    bps = [s.t1 for s in d.trajectory.segments]

    def rows(t):
        e = d.evaluate(t)
        return np.vstack([e["x"], e["acc"], e["g"], e["f"], e["dq"]])

    omega_max = max(w_content, H * 2.0 * math.pi / P)
    nodes, wts = metrics.quadrature_grid(bps, d.t_section, P, 2.0 * omega_max)
    fine = metrics.harmonics_from_samples(rows(nodes), nodes, wts, 2.0 * math.pi / P, H, P)
    r = sol.response
    ours = [x.x_harmonics for x in r.dofs] + [x.acc_harmonics for x in r.dofs] + \
        [c.g_harmonics for c in r.contacts] + [c.f_harmonics for c in r.contacts] + [w.dq_harmonics for w in r.wheels]
    peaks = [x.peak_x for x in r.dofs] + [x.peak_acc for x in r.dofs] + [c.peak_g for c in r.contacts] + \
        [c.static_friction for c in S.contacts] + \
        [w.peak_dq for w in r.wheels]
    return float(max(np.max(np.abs(a - b)) / p for a, b, p in zip(ours, fine, peaks)))


def run(repeats: int) -> dict:
    S = y25_2dof()
    Y = hbfric.preset("y25-empty")
    out = {"python": platform.python_version(), "numpy": np.__version__, "machine": platform.machine(),
           "cpus": os.cpu_count(), "blas_threads": os.environ.get("OPENBLAS_NUM_THREADS"), "points": []}
    for amp, f, label in POINTS:
        tr = Track.harmonic(amp, f)
        sol2 = steady_state_structure(S, tr)  # warm-up (untimed)
        sol1 = steady_state(Y, tr)
        t2, t1 = [], []
        for _ in range(repeats):  # interleaved, so a change of the machine's load hits both
            t2.append(_median_ms(lambda: steady_state_structure(S, tr), 1))
            t1.append(_median_ms(lambda: steady_state(Y, tr), 1))
        T = 1.0 / f
        sim2 = _median_ms(lambda: simulate_structure(S, tr, 10 * T), max(1, repeats // 2)) / 10
        sim1 = _median_ms(lambda: simulate(Y, tr, 10 * T), max(1, repeats // 2)) / 10
        # periods of motion one solve simulates: the run-in, and each map evaluation
        # (half a period on the symmetric map, else k periods) plus the verification
        out["points"].append({
            "label": label, "amp_m": amp, "freq_hz": f,
            "topology_2dof": sol2.topology.label, "stable_2dof": sol2.stable,
            "max_abs_multiplier_2dof": sol2.max_abs_multiplier, "message_2dof": sol2.message,
            "ms_2dof": statistics.median(t2), "ms_1dof": statistics.median(t1),
            "ratio": statistics.median(t2) / statistics.median(t1),
            "target_met": statistics.median(t2) < TARGET_MS,
            "evaluations_2dof": sol2.evaluations, "run_in_periods_2dof": sol2.detail.periods_run,
            "evaluations_1dof": sol1.evaluations,
            "sim_ms_per_period_2dof": sim2, "sim_ms_per_period_1dof": sim1,
            "quadrature_error_2dof": _quadrature_error(sol2),
        })
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="3 repeats instead of 7")
    ap.add_argument("--repeats", type=int, default=None)
    ap.add_argument("--json", default=None, help="also write the raw numbers to this file")
    a = ap.parse_args(argv)
    repeats = a.repeats or (3 if a.quick else 7)
    res = run(repeats)
    print(f"BLAS threads {res['blas_threads']}, {res['cpus']} CPUs, numpy {res['numpy']}; median of {repeats}")
    print(f"{'point':<11} {'2-DOF ms':>9} {'1-DOF ms':>9} {'ratio':>6} {'<5 ms':>6} {'evals':>6} {'run-in':>7} "
          f"{'sim ms/T 2|1':>13} {'quad err':>9}  topology, stable, max|lambda|")
    for p in res["points"]:
        print(f"{p['label']:<11} {p['ms_2dof']:9.1f} {p['ms_1dof']:9.1f} {p['ratio']:6.2f} "
              f"{'yes' if p['target_met'] else 'NO':>6} {p['evaluations_2dof']:6d} {p['run_in_periods_2dof']:7d} "
              f"{p['sim_ms_per_period_2dof']:6.2f}|{p['sim_ms_per_period_1dof']:<6.2f} "
              f"{p['quadrature_error_2dof']:9.1e}  {p['topology_2dof']}, {p['stable_2dof']}, "
              f"{p['max_abs_multiplier_2dof']:.4f}")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(res, fh, indent=2)


if __name__ == "__main__":
    main()

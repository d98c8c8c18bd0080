"""The tailed event HB's Newton solve at H = 25: where its time goes.

For each point the Newton solve (``harmonic_balance.events.solve_events``, from the exact
steady state's events, as ``solve_hb`` times it in ``solve_time_s``) is timed
interleaved with its parts, in one run so that the ratios hold under the same load:

* ``newton``: the solve as the package does it (the step expected to converge is
  evaluated without its Jacobian);
* ``newton_J``: the same iteration with the Jacobian formed at every step;
* ``R+J`` and ``R``: one evaluation of the compiled residual with and without its
  Jacobian (casadi's virtual machine; the graph's instruction counts are printed);
* ``after_metrics``: the solve right after a full ``solve_hb`` (its metrics evict the
  graph's work memory from the cache, as in a continuation).

    python benchmarks/hb_newton.py [--repeats 200]
"""

from __future__ import annotations

import argparse
import statistics
import time

import casadi as ca
import numpy as np

import hbfric
from hbfric.harmonic_balance import HBOptions, guess_from_steady_state, nondimensional, solve_hb
from hbfric.harmonic_balance import events as hbe
from hbfric.timedomain import steady_state

POINTS = (("6Hz/566um", 6.0, 566e-6), ("9Hz/300um", 9.0, 300e-6), ("6Hz/1mm", 6.0, 1e-3))
TARGET_MS = 0.2


def _newton_every_jacobian(funs, z0, P, tol, max_iter):
    """Newton with the Jacobian at every step (the reference scheme)."""
    Pd = ca.DM(P)
    z = np.array(z0, float)
    r, J = (v.full() for v in funs[0](z, Pd))
    r = r.ravel()
    for _ in range(max_iter):
        if np.max(np.abs(r)) <= tol:
            break
        z = z + np.linalg.solve(J, -r)
        r, J = (v.full() for v in funs[0](z, Pd))
        r = r.ravel()
    return z


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=200)
    a = ap.parse_args(argv)
    model = hbfric.preset("y25-empty")
    opts = HBOptions(harmonics=25)
    print(f"{'point':<10} {'topology':<14} {'it':>2} {'ev':>2} {'newton/ms':>9} {'newton_J/ms':>11} {'R+J/ms':>7} "
          f"{'R/ms':>6} {'after_metrics/ms':>16} {'instr R+J':>9} {'instr R':>7}")
    for name, f, amp in POINTS:
        track = hbfric.Track.harmonic(amp, f)
        topo, z0 = guess_from_steady_state(steady_state(model, track))
        nd = nondimensional(model, track)
        funs, _ = hbe._compiled(topo, opts.harmonics, tuple(nd.p), True, False)
        P = nd.vector
        Pd = ca.DM(P)
        res = hbe.solve_events(topo, z0, nd, opts)
        parts = {k: [] for k in ("newton", "newton_J", "RJ", "R", "after")}
        for i in range(a.repeats):
            t = time.perf_counter()
            hbe.solve_events(topo, z0, nd, opts)
            parts["newton"].append(time.perf_counter() - t)
            t = time.perf_counter()
            _newton_every_jacobian(funs, z0, P, opts.tol, opts.max_iter)
            parts["newton_J"].append(time.perf_counter() - t)
            t = time.perf_counter()
            funs[0](z0, Pd)
            parts["RJ"].append(time.perf_counter() - t)
            t = time.perf_counter()
            funs[1](z0, Pd)
            parts["R"].append(time.perf_counter() - t)
            if i % 10 == 0:
                parts["after"].append(solve_hb(model, track, opts, topology=topo, guess=z0).solve_time_s)
        ms = {k: 1e3 * statistics.median(v) for k, v in parts.items()}
        print(f"{name:<10} {topo.label:<14} {res.iterations:>2} {res.evaluations:>2} {ms['newton']:>9.3f} "
              f"{ms['newton_J']:>11.3f} {ms['RJ']:>7.3f} {ms['R']:>6.3f} {ms['after']:>16.3f} "
              f"{funs[0].n_instructions():>9} {funs[1].n_instructions():>7}")
        print(f"  target tailed H = 25 Newton < {TARGET_MS} ms: warm {'met' if ms['newton'] < TARGET_MS else 'NOT met'}"
              f", after the metrics {'met' if ms['after'] < TARGET_MS else 'NOT met'}; "
              f"newton / newton_J = {ms['newton'] / ms['newton_J']:.2f}")


if __name__ == "__main__":
    main()

"""Benchmark: the cost of one warm branch point against an exact steady state at the
same point, and the part of it that is the point's metrics, in one process.

The branch: y25-empty at 6 Hz over eta0 = 1..5 mm (pure sliding), event-based HB with
the tail at ``--harmonics`` (default 21). What is measured (``time.perf_counter``,
median of ``--repeats`` interleaved rounds, so that a load on the machine hits every
column alike):

* ``point``: a warm branch point, ``continue_amplitude`` (graphs built by a first,
  untimed run) divided by its number of points;
* ``td``: :func:`hbfric.timedomain.steady_state` at the branch's amplitudes, per point;
* ``finish``: what the balance spends on a point after Newton (the balance's solution assembly:
  the consistency check, the metrics, the Floquet multipliers), as the continuation
  calls it for every point it records;
* ``orbit_metrics``: :func:`hbfric.orbit_metrics.orbit_metrics` alone on the pieces of
  the same solutions (harmonics, rms, peaks and the check on the events).

Printed: the ratios ``point / td`` (target <= 0.1), ``finish / td`` and
``orbit_metrics / td``. (The agreement of ``orbit_metrics`` with the sampled reduction
is verified in ``tests/test_orbit_metrics.py``.)

Usage::

    python benchmarks/branch_point.py
    python benchmarks/branch_point.py --repeats 5 --harmonics 25 --json out.json
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import numpy as np

import hbfric
from hbfric import harmonic_balance as hbm
from hbfric.continuation import ContinuationOptions, continue_amplitude
from hbfric.orbit_metrics import orbit_metrics, segments_of_hb
from hbfric.timedomain import steady_state

try:  # the event balance's own module (a subpackage's, or the module itself)
    from hbfric.harmonic_balance import events as hbe
except ImportError:
    hbe = hbm

FREQ_HZ = 6.0
AMP_FROM_M, AMP_TO_M = 1e-3, 5e-3


def _unknowns(sol):
    """(topology, z, nondimensional parameters) of an event-HB solution."""
    d = getattr(sol, "detail", None)
    if d is not None and hasattr(d, "nondim"):
        return sol.topology, d.z, d.nondim
    return sol.topology, sol.z, sol._nd


def _time(f, n=1):
    t = time.perf_counter()
    for _ in range(n):
        out = f()
    return (time.perf_counter() - t) / n, out


def run(repeats: int, H: int, inner: int):
    model = hbfric.preset("y25-empty")
    A0, A1 = (model.amplitude_ratio(a, FREQ_HZ) for a in (AMP_FROM_M, AMP_TO_M))
    opts = ContinuationOptions(hb=hbm.HBOptions(harmonics=H))
    branch = continue_amplitude(model, FREQ_HZ, A0, A1, opts)  # graphs built here (untimed)
    amps = np.asarray(branch.columns["amp_m"], dtype=float)
    n_pts = len(amps)
    hbo = hbm.HBOptions(harmonics=H)
    sols = []
    for a, tau in zip(amps, branch.event_tau):
        tr = hbfric.Track.harmonic(float(a), FREQ_HZ)
        sols.append(hbm.solve_hb(model, tr, hbo, topology=hbm.Topology.pure_slip(),
                                 guess=np.sort(np.asarray(tau, float))))
    unk = [_unknowns(s) for s in sols]
    segs = [segments_of_hb(s) for s in sols]

    def finish():
        for s, (topo, z, nd) in zip(sols, unk):
            hbe._finish(model, s.track, hbo, topo, z, nd, 0.0, 0, True, "benchmark", 0.0)

    def closed():
        return [orbit_metrics(model, s.track, g, s.period, H) for s, g in zip(sols, segs)]

    def td():
        for a in amps:
            steady_state(model, hbfric.Track.harmonic(float(a), FREQ_HZ))

    fs = {"point": lambda: continue_amplitude(model, FREQ_HZ, A0, A1, opts), "td": td, "finish": finish,
          "closed": closed}
    cols = {k: [] for k in fs}
    for _ in range(repeats):
        for k, f in fs.items():
            cols[k].append(_time(f, 1 if k in ("point", "td") else inner)[0] / n_pts)
    med = {k: statistics.median(v) for k, v in cols.items()}
    out = {
        "branch": f"y25-empty, {FREQ_HZ} Hz, eta0 {AMP_FROM_M * 1e3:g}..{AMP_TO_M * 1e3:g} mm, H = {H}",
        "points": n_pts,
        "repeats": repeats,
        "per_point_ms": {k: v * 1e3 for k, v in med.items()},
        "ratio_point_over_td": med["point"] / med["td"],
        "ratio_finish_over_td": med["finish"] / med["td"],
        "ratio_orbit_metrics_over_td": med["closed"] / med["td"],
        "target_ratio": 0.1,
    }
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--harmonics", type=int, default=21)
    ap.add_argument("--inner", type=int, default=3, help="passes over the points per timing of the metrics")
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    r = run(a.repeats, a.harmonics, a.inner)
    ms = r["per_point_ms"]
    tgt = r["target_ratio"]
    print(f"{r['branch']}: {r['points']} points, median of {r['repeats']} rounds, per point")
    print(f"  warm branch point            {ms['point']:8.3f} ms  ratio to td {r['ratio_point_over_td']:.3f} "
          f"against the target {tgt}: {'met' if r['ratio_point_over_td'] <= tgt else 'not met'}")
    print(f"  exact steady state (td)      {ms['td']:8.3f} ms")
    print(f"  balance after Newton         {ms['finish']:8.3f} ms  ({r['ratio_finish_over_td']:.3f} x td: "
          f"check + metrics + Floquet)")
    print(f"  orbit_metrics alone          {ms['closed']:8.3f} ms  ({r['ratio_orbit_metrics_over_td']:.3f} x td)")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(r, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Benchmark: the cost of one warm branch point against an exact steady state at the
same point, and the part of it that is the point's metrics, in one process.

The branch: y25-empty at 6 Hz over eta0 = 1..5 mm (pure sliding), event-based HB with
the tail at ``--harmonics`` (default 21). What is measured (``time.perf_counter``,
median of ``--repeats`` interleaved rounds, so that a load on the machine hits every
column alike):

* ``point``: a warm branch point, ``continue_amplitude`` (graphs built by a first,
  untimed run) divided by its number of points;
* ``td``: :func:`hbfric.steady.steady_state` at the branch's amplitudes, per point;
* ``metrics (sampled)``: what the balance's ``_finish`` spends after Newton on the
  reconstruction metrics: the sampled consistency check
  (``harmonic_balance.check_solution``) plus ``_with_metrics`` without its Floquet part
  (timed alone and subtracted);
* ``metrics (closed form)``: :func:`hbfric.orbit_metrics.orbit_metrics` on the pieces
  of the same solution (:func:`hbfric.orbit_metrics.segments_of_hb` included), with
  its consistency check;
* ``evaluator``: building the balance's series evaluator (``_Evaluator``), shared by
  both metrics and by the Floquet multipliers (``u`` at the reversals), so counted in
  neither metric column but shown;
* ``point, closed-form metrics``: when the balance still uses the sampled metrics,
  the warm point with the sampled metrics replaced by the closed-form ones
  (``point - sampled + closed form``); when it uses :mod:`hbfric.orbit_metrics`
  already, ``point`` itself.

Printed: the ratios ``point / td`` (target <= 0.1) and ``metrics / td``, and the worst
relative difference between the two metrics at these points.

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
from hbfric import stability
from hbfric.continuation import ContinuationOptions, continue_amplitude
from hbfric.orbit_metrics import orbit_metrics, segments_of_hb
from hbfric.steady import steady_state

FREQ_HZ = 6.0
AMP_FROM_M, AMP_TO_M = 1e-3, 5e-3


def _uses_orbit_metrics() -> bool:
    """Whether the balance's solutions already take their metrics from orbit_metrics."""
    import inspect

    try:
        return "orbit_metrics" in inspect.getsource(hbm)
    except (OSError, TypeError):
        return False


def _time(f, n=1):
    t = time.perf_counter()
    for _ in range(n):
        out = f()
    return (time.perf_counter() - t) / n, out


def run(repeats: int, H: int, inner: int):
    model = hbfric.preset("y25-empty")
    A0, A1 = (model.amplitude_ratio(a, FREQ_HZ) for a in (AMP_FROM_M, AMP_TO_M))
    opts = ContinuationOptions(harmonics=H)
    branch = continue_amplitude(model, FREQ_HZ, A0, A1, opts)  # graphs built here (untimed)
    amps = np.asarray(branch.columns["amp_m"], dtype=float)
    n_pts = len(amps)
    # the HB solutions at the branch's points (for the metrics alone), from the branch's events
    sols = []
    for a, tau in zip(amps, branch.event_tau):
        tr = hbfric.Track.harmonic(float(a), FREQ_HZ)
        sols.append(hbm.solve_hb(model, tr, hbm.HBOptions(harmonics=H), topology=hbm.Topology.pure_slip(),
                                 guess=np.sort(np.asarray(tau, float))))

    def sampled():
        for s in sols:
            hbm.check_solution(s.topology, s.z, s._nd, H, True, s.options.check_samples, evaluator=s._ev)
            hbm._with_metrics(s)

    def evaluator():
        for s in sols:
            hbm._Evaluator(H, s.topology, s.z, s._nd, True)

    def floquet_only():
        for s in sols:
            stability.floquet_of_hb(s)

    def closed():
        return [orbit_metrics(s.model, s.track, segments_of_hb(s), s.period, H) for s in sols]

    def td():
        for a in amps:
            steady_state(model, hbfric.Track.harmonic(float(a), FREQ_HZ))

    cols = {k: [] for k in ("point", "td", "sampled", "floquet", "closed", "evaluator")}
    for _ in range(repeats):
        cols["point"].append(_time(lambda: continue_amplitude(model, FREQ_HZ, A0, A1, opts))[0] / n_pts)
        cols["td"].append(_time(td)[0] / n_pts)
        cols["sampled"].append(_time(sampled, inner)[0] / n_pts)
        cols["floquet"].append(_time(floquet_only, inner)[0] / n_pts)
        cols["closed"].append(_time(closed, inner)[0] / n_pts)
        cols["evaluator"].append(_time(evaluator, inner)[0] / n_pts)
    med = {k: statistics.median(v) for k, v in cols.items()}
    sampled_metrics = max(med["sampled"] - med["floquet"], 0.0)
    integrated = _uses_orbit_metrics()
    point_cf = med["point"] if integrated else med["point"] - sampled_metrics + med["closed"]
    # agreement of the two metrics at these points
    worst = 0.0
    for s, m in zip(sols, closed()):
        for name in ("rms_acc", "rms_dq", "peak_acc", "peak_dq", "peak_u"):
            worst = max(worst, abs(getattr(m, name) - getattr(s, name)) / abs(getattr(s, name)))
        for name in ("u_harmonics", "acc_harmonics", "dq_harmonics", "F_harmonics"):
            a, b = getattr(m, name), getattr(s, name)
            worst = max(worst, float(np.max(np.abs(a - b)) / np.max(np.abs(b))))
    return {
        "branch": f"y25-empty, {FREQ_HZ} Hz, eta0 {AMP_FROM_M * 1e3:g}..{AMP_TO_M * 1e3:g} mm, H = {H}",
        "points": n_pts,
        "repeats": repeats,
        "balance_uses_orbit_metrics": integrated,
        "per_point_ms": {k: v * 1e3 for k, v in med.items()},
        "sampled_metrics_ms": sampled_metrics * 1e3,
        "point_with_closed_form_metrics_ms": point_cf * 1e3,
        "ratio_point_over_td": med["point"] / med["td"],
        "ratio_point_closed_form_over_td": point_cf / med["td"],
        "ratio_sampled_metrics_over_td": sampled_metrics / med["td"],
        "ratio_closed_metrics_over_td": med["closed"] / med["td"],
        "speedup_metrics": sampled_metrics / med["closed"] if med["closed"] > 0 else float("nan"),
        "worst_relative_difference": worst,
        "target_ratio": 0.1,
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--harmonics", type=int, default=21)
    ap.add_argument("--inner", type=int, default=3, help="passes over the points per timing of the metrics")
    ap.add_argument("--json", default=None)
    a = ap.parse_args(argv)
    r = run(a.repeats, a.harmonics, a.inner)
    ms = r["per_point_ms"]
    print(f"{r['branch']}: {r['points']} points, median of {r['repeats']} rounds")
    print(f"  warm branch point            {ms['point']:8.3f} ms  ({r['ratio_point_over_td']:.3f} x td)"
          f"{'  [balance uses orbit_metrics]' if r['balance_uses_orbit_metrics'] else '  [balance uses sampled metrics]'}")
    print(f"  exact steady state (td)      {ms['td']:8.3f} ms")
    print(f"  metrics, sampled             {r['sampled_metrics_ms']:8.3f} ms  ({r['ratio_sampled_metrics_over_td']:.3f} x td)"
          f"  [check + _with_metrics {ms['sampled']:.3f} minus Floquet {ms['floquet']:.3f}]")
    print(f"  metrics, closed form         {ms['closed']:8.3f} ms  ({r['ratio_closed_metrics_over_td']:.3f} x td)"
          f"  {r['speedup_metrics']:.1f}x faster")
    print(f"  series evaluator (shared)    {ms['evaluator']:8.3f} ms  Floquet multipliers {ms['floquet']:.3f} ms")
    tgt = r["target_ratio"]
    rc = r["ratio_point_closed_form_over_td"]
    print(f"  branch point with closed-form metrics {r['point_with_closed_form_metrics_ms']:.3f} ms: "
          f"ratio to td {rc:.3f} against the target {tgt}: {'met' if rc <= tgt else 'not met'}")
    print(f"  worst relative difference closed form vs sampled metrics: {r['worst_relative_difference']:.2e}")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(r, fh, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())

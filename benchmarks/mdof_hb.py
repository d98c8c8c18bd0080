"""Benchmark: the N-DOF DLFT (``hbfric.harmonic_balance.solve_structure_dlft``) against
the 1-DOF DLFT, the exact time domain, and in DOF count, in one process.

Three tables:

1. ``general path``: ``y25-empty`` through the general path against the 1-DOF
   ``solve_dlft`` at the same options and guess (H = 25): the max relative difference
   of the harmonics of u, F, z'', dQ and of the metrics (rounding is ~1e-15).
2. ``convergence in H`` on ``y25-2dof`` at a pure-slip point (6 Hz, 4 mm) and a
   stick-slip point (6 Hz, 566 um): the DLFT at H = 3 .. 50 (default samples and
   epsilon; each H started from the equivalent-linearisation guess, the ladder if
   needed; ``ms`` the solve without the casadi graph's first build) against
   the time-domain steady state (run from rest until one period repeats to
   ``--td-tol`` of the motion's scale; harmonics by a 4096-sample FFT of the last
   period). Errors: complex first harmonic of the contact deflection ``g`` (relative),
   rms of the carbody's absolute acceleration (relative), peak dQ (relative), the
   contact's stick fraction (absolute), and, with the N-DOF monodromy, ``max |lambda|``
   of the DLFT orbit against that of the exact monodromy along the time domain's orbit
   (absolute).
3. ``cost in n``: the chain of ``tests/harmonic_balance/mdof/systems.py`` (two
   contacts) at n = 2, 20, 200 DOFs, 6 Hz, 600 um, H = 25: ``solve/ms`` the DLFT solve
   (``PeriodicSolution.solve_time_s``: the linear part of the track's 26 harmonics and the
   Newton solve, from the solution at +2 % amplitude, receptance prebuilt), median of
   ``--repeats``; ``record/ms`` the rest of the call (reconstruction of every DOF);
   ``+floq/ms`` one whole call with the Floquet multipliers (the exact N-DOF monodromy,
   one matrix exponential of size 2n per phase; when available); ``td/ms`` one steady
   state by the time domain (the periods to convergence) and the ratio td / solve, for
   ``n <= --td-max-n`` (the ``solve_ivp`` path's step follows the chain's highest mode,
   kHz at n = 200); ``shoot/ms`` the exact steady state by shooting
   (``hbfric.timedomain.mdof.shooting.steady_state_structure``, when installed; one
   call after a warm-up), its ratio to the DLFT solve and the DLFT's error against it
   (first harmonic of every contact's ``g``).

The time domain is the exact closed form (``hbfric.timedomain.mdof.simulate_structure``)
when the package has it, else the independent ``solve_ivp`` path
(``hbfric.timedomain.mdof.ivp.simulate_structure_ivp``, DOP853 at rtol 1e-12); without
either, tables 2 and 3 print the DLFT alone.

Usage::

    python benchmarks/mdof_hb.py
    python benchmarks/mdof_hb.py --repeats 3 --H 7 25
    python benchmarks/mdof_hb.py --json out.json
"""

from __future__ import annotations

import os

# one BLAS thread: the small matrix products of a point lose to thread start-up, and on
# a shared machine several BLAS threads per process oversubscribe the cores (measured
# on 2 cores at load 5: the Jacobian assembly 10 ms single-threaded, 160 ms threaded)
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

import hbfric  # noqa: E402
from hbfric.harmonic_balance import DLFTOptions, solve_dlft, solve_structure_dlft  # noqa: E402
from hbfric.structure import Receptance, structure_preset  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "harmonic_balance" / "mdof"))
from reference import exact_steady, time_domain  # noqa: E402
from systems import chain  # noqa: E402


def general_path(H=25):
    osc = hbfric.model.preset("y25-empty")
    st = structure_preset("y25-empty")
    o = DLFTOptions(harmonics=H)
    rows = []
    for amp, f in [(2e-3, 6.0), (566e-6, 6.0), (300e-6, 9.0)]:
        tr = hbfric.Track.harmonic(amp, f)
        w = 2 * math.pi * f
        X = np.zeros(H + 1, complex)
        X[1] = 0.5 * (osc.M * w * w * (-1j * amp)) / (osc.k - osc.M * w * w)
        a = solve_dlft(osc, tr, o, guess=X)
        b = solve_structure_dlft(st, tr, o, guess=X)
        dh = max(float(np.max(np.abs(getattr(b, k) - getattr(a, k))) / np.max(np.abs(getattr(a, k))))
                 for k in ("u_harmonics", "F_harmonics", "acc_harmonics", "dq_harmonics"))
        dm = max(abs(getattr(b, k) - getattr(a, k)) / abs(getattr(a, k))
                 for k in ("u1_amplitude", "peak_u", "rms_acc", "peak_acc", "rms_dq", "peak_dq"))
        rows.append({"amp_m": amp, "freq_hz": f, "topology": a.topology.label, "d_harmonics": dh, "d_metrics": dm,
                     "d_stick_fraction": abs(b.stick_fraction - a.stick_fraction),
                     "same_topology": a.topology == b.topology})
    return rows


def convergence(Hs, simulate, td_tol):
    st = structure_preset("y25-2dof")
    rows = []
    for label, amp, f in [("pure slip", 4e-3, 6.0), ("stick-slip", 566e-6, 6.0)]:
        tr = hbfric.Track.harmonic(amp, f)
        ref = exact_steady(st, tr, simulate, tol=td_tol) if simulate else None
        for H in Hs:
            sol = solve_structure_dlft(st, tr, DLFTOptions(harmonics=H))
            row = {"point": label, "amp_m": amp, "freq_hz": f, "H": H, "status": sol.status.name,
                   "topology": sol.topology.label, "stick_fraction": sol.stick_fraction,
                   "solve_ms": (sol.solve_time_s - sol.detail.build_time_s) * 1e3,
                   "build_s": sol.detail.build_time_s}
            if ref is not None:
                g1 = ref["g_h"][1, 0]
                row.update(td_periods=ref["periods"], td_change=ref["change"],
                           e_g1=abs(sol.u_harmonics[1] - g1) / abs(g1),
                           e_rms_acc=abs(sol.rms_acc - ref["rms_acc"]) / ref["rms_acc"],
                           e_peak_dq=abs(sol.peak_dq - ref["peak_dq"]) / ref["peak_dq"],
                           e_stick_fraction=abs(sol.stick_fraction - ref["stick_fraction"][0]),
                           td_stick_fraction=ref["stick_fraction"][0])
                if "max_abs_multiplier" in ref and sol.floquet is not None:
                    row.update(e_max_abs_multiplier=abs(sol.max_abs_multiplier - ref["max_abs_multiplier"]),
                               td_max_abs_multiplier=ref["max_abs_multiplier"])
            rows.append(row)
    return rows


def _print_cost_header():
    print(f"{'n':>4} {'modal':>5} {'status':>10} {'solve/ms':>9} {'record/ms':>9} {'+floq/ms':>9} {'evals':>5} "
          f"{'shoot/ms':>9} {'ratio':>6} {'e|g1|':>9} {'td/ms':>9} {'periods':>7} {'ratio':>7} {'e|g1|':>9}  "
          "topologies", flush=True)


def _print_cost_row(r):
    sh = (f"{r['shoot_ms']:9.1f} {r['shoot_ratio']:6.1f} {r['e_g1_shoot']:9.2e}" if "shoot_ms" in r
          else f"{'':9} {'':6} {'':9}")
    td = (f"{r['td_ms']:9.1f} {r['td_periods']:7d} {r['ratio']:7.1f} {r['e_g1']:9.2e}" if "td_ms" in r
          else f"{'':9} {'':7} {'':7} {'':9}")
    print(f"{r['n']:4d} {str(r['modal']):>5} {r['status']:>10} {r['solve_ms']:9.1f} {r['record_ms']:9.1f} "
          f"{r['with_floquet_ms']:9.1f} {r['evaluations']:5d} {sh} {td}  {r['topologies']}", flush=True)


def cost_in_n(ns, repeats, simulate, td_tol, td_max_n):
    try:
        from hbfric.timedomain.mdof.shooting import steady_state_structure as shoot
    except ImportError:
        shoot = None
    rows = []
    for n in ns:
        st = chain(n)
        rec = Receptance(st)
        tr = hbfric.Track.harmonic(600e-6, 6.0)
        o = DLFTOptions(harmonics=25)
        near = solve_structure_dlft(st, hbfric.Track.harmonic(612e-6, 6.0), o, receptance=rec)
        solve_structure_dlft(st, tr, o, guess=near, receptance=rec)  # warm-up
        t_solve, t_call = [], []
        sol = None
        for _ in range(repeats):
            t0 = time.perf_counter()
            sol = solve_structure_dlft(st, tr, o, guess=near, receptance=rec, stability=False)
            t_call.append(time.perf_counter() - t0)
            t_solve.append(sol.solve_time_s)
        row = {"n": n, "modal": rec.modal, "status": sol.status.name,
               "topologies": [c.topology.label for c in sol.response.contacts],
               "solve_ms": statistics.median(t_solve) * 1e3,
               "record_ms": (statistics.median(t_call) - statistics.median(t_solve)) * 1e3,
               "evaluations": sol.evaluations}
        t0 = time.perf_counter()
        fl = solve_structure_dlft(st, tr, o, guess=near, receptance=rec, stability=True)
        row["with_floquet_ms"] = (time.perf_counter() - t0) * 1e3
        row["max_abs_multiplier"] = fl.max_abs_multiplier
        if shoot is not None and n <= td_max_n:
            shoot(st, tr)  # warm-up
            t0 = time.perf_counter()
            ss = shoot(st, tr)
            row.update(shoot_ms=(time.perf_counter() - t0) * 1e3, shoot_status=ss.status.name,
                       shoot_ratio=(time.perf_counter() - t0) / statistics.median(t_solve),
                       e_g1_shoot=float(np.max(np.abs(np.stack([c.g_harmonics[1] for c in sol.response.contacts])
                                                      - np.stack([c.g_harmonics[1] for c in ss.response.contacts]))
                                               / np.abs(np.stack([c.g_harmonics[1] for c in ss.response.contacts])))))
        if simulate is not None and n <= td_max_n:
            ref = exact_steady(st, tr, simulate, tol=td_tol)
            row.update(td_ms=ref["seconds"] * 1e3, td_periods=ref["periods"],
                       ratio=ref["seconds"] / statistics.median(t_solve),
                       e_g1=float(np.max(np.abs(np.stack([c.g_harmonics[1] for c in sol.response.contacts])
                                                - ref["g_h"][1]) / np.abs(ref["g_h"][1]))))
        rows.append(row)
        _print_cost_row(row)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--H", type=int, nargs="+", default=[3, 5, 7, 11, 15, 25, 35, 50])
    ap.add_argument("--n", type=int, nargs="+", default=[2, 20, 200])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--td-tol", type=float, default=1e-10)
    ap.add_argument("--td-max-n", type=int, default=20,
                    help="largest chain run by the time domain (solve_ivp's step follows the chain's highest mode)")
    ap.add_argument("--json", type=str, default=None)
    ap.add_argument("--tables", type=int, nargs="+", default=[1, 2, 3], help="which tables to run (1, 2, 3)")
    args = ap.parse_args(argv)
    td_name, simulate = time_domain()
    print(f"# hbfric N-DOF DLFT benchmark ({platform.machine()}, python {platform.python_version()}); "
          f"time domain: {td_name or 'none available'}")
    out = {"time_domain": td_name}

    if 1 in args.tables:
        _table1(out)
    if 2 in args.tables:
        _table2(out, args, simulate)
    if 3 in args.tables:
        _table3(out, args, simulate)
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1, default=str))


def _table1(out):
    print("\n## 1. y25-empty through the general path vs the 1-DOF solve_dlft (H = 25, same guess)")
    rows = general_path()
    print(f"{'amp/um':>7} {'f/Hz':>5} {'topology':>14} {'d_harm':>9} {'d_metr':>9} {'d_sf':>9} same_topo")
    for r in rows:
        print(f"{r['amp_m'] * 1e6:7.0f} {r['freq_hz']:5.1f} {r['topology']:>14} {r['d_harmonics']:9.1e} "
              f"{r['d_metrics']:9.1e} {r['d_stick_fraction']:9.1e} {r['same_topology']}")
    out["general_path"] = rows


def _table2(out, args, simulate):
    print("\n## 2. y25-2dof: the DLFT against the time-domain steady state, versus H")
    rows = convergence(args.H, simulate, args.td_tol)
    print(f"{'point':>10} {'H':>3} {'status':>10} {'topology':>14} {'sf':>6} {'ms':>8} "
          f"{'e|g1|':>9} {'e_rms_acc':>9} {'e_pk_dQ':>9} {'e_sf':>7} {'e|lam|':>8}")
    for r in rows:
        e = (f"{r['e_g1']:9.2e} {r['e_rms_acc']:9.2e} {r['e_peak_dq']:9.2e} {r['e_stick_fraction']:7.4f}"
             if "e_g1" in r else "")
        if "e_max_abs_multiplier" in r:
            e += f" {r['e_max_abs_multiplier']:8.1e}"
        print(f"{r['point']:>10} {r['H']:3d} {r['status']:>10} {r['topology']:>14} {r['stick_fraction']:6.3f} "
              f"{r['solve_ms']:8.1f} {e}")
    if rows and "td_periods" in rows[0]:
        for p in ("pure slip", "stick-slip"):
            r = next(x for x in rows if x["point"] == p)
            print(f"   time domain at {p}: {r['td_periods']} periods from rest, last-period change "
                  f"{r['td_change']:.1e}, stick fraction {r['td_stick_fraction']:.4f}"
                  + (f", max |lambda| {r['td_max_abs_multiplier']:.6f} (exact monodromy on its orbit)"
                     if "td_max_abs_multiplier" in r else ""))
    out["convergence"] = rows


def _table3(out, args, simulate):
    print("\n## 3. cost of a point versus the DOF count (chain, two contacts, 6 Hz, 600 um, H = 25)")
    _print_cost_header()
    rows = cost_in_n(args.n, args.repeats, simulate, args.td_tol, args.td_max_n)
    out["cost_in_n"] = rows


if __name__ == "__main__":
    main()

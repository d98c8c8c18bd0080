"""The N-DOF event balance (``harmonic_balance.mdof.events``): accuracy against the
exact steady state and the cost of a point in the DOF count, in one run.

Part 1, ``y25-2dof``: the exact steady state by shooting (``steady_state_structure``)
at a pure-slip and a stick-slip point; the event balance from the shooting's topology
and events at ``H = 1 .. 100``, with every harmonic (the default: the modal closed form,
the tail above ``H`` included) and truncated at ``H`` (``tail=False``). Printed: the
largest event error (rad) and the largest error of any DOF's harmonics ``n <= 7``
relative to the largest harmonic.

Part 2, the chain of ``tests/harmonic_balance/mdof/test_events.py`` (two friction
contacts, lumped masses at the contacts) at ``n = 2, 20, 200`` DOFs, a pure-slip point:
the structure's one-time set-up (its eigen-decompositions), the balance's point (the
Newton solve from the frictionless motion's reversals; median of ``--repeats``), the
full solution (response, check; with and without the Floquet analysis), the shooting
steady state, their ratio and the event difference.

    python benchmarks/mdof_events.py [--repeats 5] [--skip-shooting-200] [--part all|y25-2dof|chain]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

import numpy as np

from hbfric.harmonic_balance.mdof import events as E
from hbfric.model import Track
from hbfric.structure import presets
from hbfric.timedomain.mdof.shooting import steady_state_structure

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests", "harmonic_balance", "mdof"))
from test_events import SLIP, STICK_SLIP, chain_structure  # noqa: E402

CHAIN_POINT = dict(amp_m=2e-3, freq_hz=3.0, normal_n=(300.0, 200.0))


def _event_error(sol, ref) -> float:
    out = 0.0
    for a, b in zip(sol.response.contacts, ref.response.contacts):
        pa, pb = np.sort([e.phase for e in a.events]), np.sort([e.phase for e in b.events])
        if pa.size != pb.size:
            return float("inf")
        d = np.abs(pa - pb)
        out = max(out, float(np.max(np.minimum(d, 2 * np.pi - d))))
    return out


def _harmonic_error(sol, ref, n=8) -> float:
    out = 0.0
    for a, b in zip(sol.response.dofs, ref.response.dofs):
        k = min(n, len(a.x_harmonics), len(b.x_harmonics))
        out = max(out, float(np.max(np.abs(a.x_harmonics[:k] - b.x_harmonics[:k])) / np.max(np.abs(b.x_harmonics))))
    return out


def part_y25_2dof():
    st = presets.structure_preset("y25-2dof")
    print("== y25-2dof against shooting (event error rad, harmonic error relative)")
    print(f"{'point':12s} {'H':>4s} {'all harmonics':>28s} {'truncated at H':>28s}")
    for name, (amp, f) in (("pure slip", SLIP), ("stick-slip", STICK_SLIP)):
        tr = Track.harmonic(amp, f)
        t0 = time.perf_counter()
        ss = steady_state_structure(st, tr)
        t_shoot = time.perf_counter() - t0
        topo, z = E.guess_from_steady_state(ss)
        print(f"{name}: {amp * 1e3:.3g} mm at {f:g} Hz, topology {ss.topology}, shooting {t_shoot * 1e3:.1f} ms")
        for H in (1, 3, 7, 15, 25, 50, 100):
            cells = []
            for tail in (True, False):
                sol = E.solve_structure_hb(st, tr, E.StructureEventsOptions(harmonics=H, tail=tail, stability=False),
                                           topologies=topo, guess=z)
                if sol.response is None:
                    cells.append(f"{'(' + sol.status.name.lower() + ')':>28s}")
                else:
                    cells.append(f"{_event_error(sol, ss):13.2e} {_harmonic_error(sol, ss):14.2e}")
            print(f"{'':12s} {H:4d} {cells[0]} {cells[1]}")


def _median_point(st, tr, topo, z, opts, repeats):
    ts, sol = [], None
    for _ in range(repeats):
        sol = E.solve_structure_hb(st, tr, opts, topologies=topo, guess=z)
        ts.append(sol.solve_time_s)
    return statistics.median(ts), sol


def part_chain(repeats: int, skip_shooting_200: bool):
    p = CHAIN_POINT
    tr = Track.harmonic(p["amp_m"], p["freq_hz"])
    print(f"\n== chain with two contacts, {p['amp_m'] * 1e3:g} mm at {p['freq_hz']:g} Hz, N = {p['normal_n']} N "
          "(times in ms; point = the balance's Newton solve)")
    print(f"{'n':>4s} {'set-up':>9s} {'point':>8s} {'iters':>5s} {'full':>9s} {'full+floq':>10s} {'shooting':>10s} "
          f"{'ratio':>7s} {'event diff':>11s}")
    for n in (2, 20, 200):
        st = chain_structure(n, normal_n=p["normal_n"])
        t0 = time.perf_counter()
        E._modes(st)
        E._receptance(st)
        t_setup = time.perf_counter() - t0
        topo, z = E.slip_guess(st, tr)
        opts = E.StructureEventsOptions(harmonics=25, stability=False)
        t_point, sol = _median_point(st, tr, topo, z, opts, repeats)
        t0 = time.perf_counter()
        E.solve_structure_hb(st, tr, opts, topologies=topo, guess=z)
        t_full = time.perf_counter() - t0
        t0 = time.perf_counter()
        sol_f = E.solve_structure_hb(st, tr, E.StructureEventsOptions(harmonics=25), topologies=topo, guess=z)
        t_floq = time.perf_counter() - t0
        if n == 200 and skip_shooting_200:
            t_shoot, diff = float("nan"), float("nan")
        else:
            t0 = time.perf_counter()
            ss = steady_state_structure(st, tr)
            t_shoot = time.perf_counter() - t0
            diff = _event_error(sol, ss) if ss.success and ss.response is not None else float("nan")
        print(f"{n:4d} {t_setup * 1e3:9.1f} {t_point * 1e3:8.2f} {sol.iterations:5d} {t_full * 1e3:9.1f} "
              f"{t_floq * 1e3:10.1f} {t_shoot * 1e3:10.1f} {t_shoot / t_point:7.0f} {diff:11.2e}   "
              f"{sol.status.name.lower()} {[str(c) for c in sol.detail.topologies]} "
              f"|lambda| {sol_f.max_abs_multiplier:.6f}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--skip-shooting-200", action="store_true")
    ap.add_argument("--part", choices=("all", "y25-2dof", "chain"), default="all")
    args = ap.parse_args(argv)
    if args.part in ("all", "y25-2dof"):
        part_y25_2dof()
    if args.part in ("all", "chain"):
        part_chain(args.repeats, args.skip_shooting_200)


if __name__ == "__main__":
    main()

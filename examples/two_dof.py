"""The two-mass Y25 wagon (carbody over bogie frame over the Lenoir friction damper):
a response curve over the track amplitude at one frequency, both masses and the stick
phases of the contact, cross-checked point by point against the exact steady state.

    python examples/two_dof.py                       # 6 Hz, A = 0.75 .. 4, figures into two-dof-out/
    python examples/two_dof.py --freq 9 --points 25 --method dlft
    python examples/two_dof.py --model examples/models/y25-2dof.toml

Writes ``two_dof_response.png`` (rms acceleration of the carbody and of the frame, the
contact's stick fraction; shaded where it sticks, darker where it is locked; the exact
steady states as circles), ``two_dof_period.png`` (one period at a stick-slip point: both
accelerations and the friction force, the harmonic balance over the exact orbit) and
prints the cross-check table against the exact shooting solution: per DOF the largest
difference of the absolute acceleration over the period relative to its peak, and the
difference of the stick fraction.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from hbfric import Track
from hbfric.errors import HbfricError
from hbfric.plotting import save, structure_orbit, structure_period_figure, structure_response_figure
from hbfric.structure import structure_preset
from hbfric.structure.model_file import load_model


def _balance(method: str, harmonics: int):
    """The harmonic balance of a structure: the event balance (exact friction harmonics,
    closed-form tail) or the DLFT."""
    if method == "events":
        from hbfric.harmonic_balance.mdof.events import StructureEventsOptions, solve_structure_hb

        opts = StructureEventsOptions(harmonics=harmonics)
        return lambda s, tr: solve_structure_hb(s, tr, opts)
    from hbfric.harmonic_balance import DLFTOptions
    from hbfric.harmonic_balance.mdof.dlft import solve_structure_dlft

    opts = DLFTOptions(harmonics=harmonics)
    return lambda s, tr: solve_structure_dlft(s, tr, opts)


def _exact():
    """The exact periodic steady state (shooting on the event-driven time domain), or
    ``None`` when this installation has none."""
    try:
        from hbfric.timedomain.mdof.shooting import StructureSteadyOptions, steady_state_structure
    except ImportError:
        return None
    return lambda s, tr, H: steady_state_structure(s, tr, StructureSteadyOptions(n_harmonics=H))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--model", help="a TOML model file (default: the preset y25-2dof)")
    p.add_argument("--freq", type=float, default=6.0, help="excitation frequency, Hz (default 6)")
    p.add_argument("--A-from", dest="A_from", type=float, default=0.75)
    p.add_argument("--A-to", dest="A_to", type=float, default=4.0)
    p.add_argument("--points", type=int, default=15, help="points of the sweep (default 15)")
    p.add_argument("--check-every", type=int, default=2, help="exact steady state at every k-th point (default 2)")
    p.add_argument("--method", choices=("events", "dlft"), default="events")
    p.add_argument("--harmonics", type=int, default=25)
    p.add_argument("--out", default="two-dof-out")
    args = p.parse_args(argv)

    s = load_model(args.model) if args.model else structure_preset("y25-2dof")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    hb, exact = _balance(args.method, args.harmonics), _exact()
    As = np.linspace(args.A_from, args.A_to, args.points)
    sweep, checks = [], []
    t0 = time.perf_counter()
    for i, A in enumerate(As):
        track = Track.harmonic(s.amplitude_for_ratio(A, args.freq), args.freq)
        try:
            sol = hb(s, track)
        except HbfricError as exc:  # e.g. a balance that needs events where every contact is locked
            print(f"A = {A:.4g}: no {args.method} solution: {exc}")
            continue
        if not sol.success:
            print(f"A = {A:.4g}: {args.method} not converged: {sol.message}")
            continue
        sweep.append(sol)
        if exact is not None and i % args.check_every == 0:
            checks.append((sol, exact(s, track, args.harmonics)))
    print(f"{s.name}: {len(sweep)} points by {args.method} (H = {args.harmonics}) in "
          f"{time.perf_counter() - t0:.1f} s, {len(checks)} exact steady states")

    if exact is None:
        print("no exact steady state in this installation (hbfric.timedomain.mdof.shooting): figure without "
              "the cross-check")
    else:
        names = list(s.dofs)
        head = "  ".join(f"{'acc. ' + n:>14s}" for n in names)
        print("the harmonic balance against the exact steady state: per DOF the largest difference of the "
              "absolute acceleration over one period (sampled at 20001 instants) relative to its peak, and the "
              "difference of the stick fraction")
        print(f"{'A':>6s}  {'topology':>14s}  {head}  {'stick fraction':>14s}")
        worst = {n: 0.0 for n in names}
        worst_sf = 0.0
        for sol, ex in checks:
            if not (sol.success and ex.success):
                print(f"{sol.A:6.3f}  not compared: {sol.status.name.lower()} / {ex.status.name.lower()}")
                continue
            t = np.linspace(0.0, ex.period, 20001)
            a, b = structure_orbit(sol, t)["acc"], structure_orbit(ex, t)["acc"]
            rel = {n: float(np.max(np.abs(a[:, i] - b[:, i])) / np.max(np.abs(b[:, i]))) for i, n in enumerate(names)}
            dsf = max(abs(c.stick_fraction - e.stick_fraction)
                      for c, e in zip(sol.response.contacts, ex.response.contacts))
            for n in names:
                worst[n] = max(worst[n], rel[n])
            worst_sf = max(worst_sf, dsf)
            print(f"{sol.A:6.3f}  {ex.topology.label:>14s}  " + "  ".join(f"{rel[n]:14.2e}" for n in names)
                  + f"  {dsf:14.2e}")
        print("worst: " + ", ".join(f"acceleration of {n} {worst[n]:.2e}" for n in names)
              + f", stick fraction {worst_sf:.2e}")

    fig = structure_response_figure(
        [sweep], [f"{args.freq:g} Hz"], x="A", exact=[e for _, e in checks] or None,
        title=f"{s.name}: response at {args.freq:g} Hz ({args.method} harmonic balance, H = {args.harmonics}"
              f"{'; circles: exact steady state' if checks else ''})")
    print(f"figure: {save(fig, out / 'two_dof_response.png')}")
    # one period at the stick-slip point nearest A = 1.5, the balance over the exact orbit
    k = int(np.argmin([abs(x.A - 1.5) for x in sweep]))
    ref = exact(s, sweep[k].track, args.harmonics) if exact is not None else None
    fig = structure_period_figure(sweep[k], exact=ref)
    print(f"figure: {save(fig, out / 'two_dof_period.png')}")


if __name__ == "__main__":
    main()

"""The empty four-axle wagon ``y25-wagon`` on jointed track versus speed.

Writes ``wagon_speed.png`` (carbody acceleration at the centre and over each bogie,
dQ/Q0 per axle with the unloading line, each damper's stick fraction; stable solid,
unstable dashed, the filter speeds of the carbody modes marked), ``wagon_regimes.png``
(speed x dip map of each axle's regime) and the CSV of the sweep, in ``--out``.

    PYTHONPATH=src python examples/wagon_speed.py --out docs --step 5 --map-step 20
"""

import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from hbfric.profiles import RailJoints  # noqa: E402
from hbfric.wagon_study import Regime, SweepOptions, filter_speeds, regime_map, speed_sweep  # noqa: E402


def _segments(x, y, stable):
    """Runs of equal stability (None counts as stable) for solid / dashed lines."""
    runs, start = [], 0
    for i in range(1, len(x) + 1):
        if i == len(x) or bool(stable[i] is False) != bool(stable[start] is False):
            runs.append((x[start:i + 1] if i < len(x) else x[start:i], y[start:i + 1] if i < len(x) else y[start:i],
                         stable[start] is not False))
            start = i
    return runs


def _plot_line(ax, x, y, stable, **kw):
    label = kw.pop("label", None)
    for xs, ys, st in _segments(np.asarray(x), np.asarray(y), stable):
        ax.plot(xs, ys, "-" if st else "--", label=label, **kw)
        label = None


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=".")
    ap.add_argument("--dip", type=float, default=2e-3, help="dip depth of the sweep (m)")
    ap.add_argument("--dip-length", type=float, default=2.0, help="dip length (m)")
    ap.add_argument("--step", type=float, default=5.0, help="speed step of the sweep (km/h)")
    ap.add_argument("--map-step", type=float, default=20.0, help="speed step of the map (km/h); 0: no map")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    opts = SweepOptions()
    prof = RailJoints(25.0, a.dip, a.dip_length)
    speeds = np.arange(20.0, 120.0 + 1e-9, a.step)
    t0 = time.perf_counter()
    pts, _ = speed_sweep(prof, speeds, opts, progress=lambda i, n: print(f"  sweep {i}/{n}", file=sys.stderr))
    print(f"sweep: {len(speeds)} points in {time.perf_counter() - t0:.1f} s; profile truncation "
          f"{opts.profile_harmonics} harmonics, bound {prof.error_bound_m(opts.profile_harmonics):.3g} m")
    with open(out / "wagon_speed.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(pts[0].row()))
        w.writeheader()
        for p in pts:
            w.writerow(p.row())
    v = np.array([p.speed_kmh for p in pts])
    stab = [p.stable for p in pts]
    fig, axs = plt.subplots(3, 1, figsize=(8, 10), sharex=True)
    for j, (name, c) in enumerate((("centre", "k"), ("over bogie 1", "C0"), ("over bogie 2", "C1"))):
        _plot_line(axs[0], v, [p.acc_rms_m_s2[j] for p in pts], stab, color=c, label=f"rms, {name}")
        _plot_line(axs[0], v, [p.acc_peak_m_s2[j] for p in pts], stab, color=c, alpha=0.5, lw=0.8,
                   label=f"peak, {name}")
    axs[0].set_ylabel("carbody acceleration (m/s$^2$)")
    for i in range(4):
        _plot_line(axs[1], v, [p.dq_over_q0[i] for p in pts], stab, color=f"C{i}", label=f"axle {i + 1}")
        _plot_line(axs[2], v, [p.stick_fraction[i] for p in pts], stab, color=f"C{i}", label=f"axle {i + 1}")
    axs[1].axhline(1.0, color="r", lw=1.5, label="wheel unloading dQ/Q0 = 1")
    axs[1].set_ylabel("dQ / Q0 (-)")
    axs[2].set_ylabel("stick fraction (-)")
    axs[2].set_ylim(-0.05, 1.05)
    axs[2].axhspan(0.999, 1.05, color="0.85", label="locked")
    axs[2].set_xlabel("speed (km/h)")
    for f in filter_speeds(20.0, 120.0, max_order=2.5):
        ls = ":" if f.mode.dampers == "slipping" else "-."
        for ax in axs:
            ax.axvline(f.speed_kmh, color="0.6", ls=ls, lw=0.8)
        axs[0].annotate(f"{f.mode.kind} {f.mode.frequency_hz:.1f} Hz\n{f.base}/$\\lambda$={f.order:g}",
                        (f.speed_kmh, 1.0), xycoords=("data", "axes fraction"), fontsize=6, rotation=90,
                        va="top", ha="right", color="0.4")
    for ax in axs:
        ax.legend(fontsize=7, ncol=2)
        ax.grid(alpha=0.3)
    axs[0].set_title(f"y25-wagon, 25 m rails, {a.dip * 1e3:g} mm x {a.dip_length:g} m dips; exact shooting "
                     "(solid stable, dashed unstable; vertical lines: filter speeds)", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "wagon_speed.png", dpi=110)
    print(f"wrote {out / 'wagon_speed.png'}")
    if a.map_step > 0:
        ms = np.arange(20.0, 120.0 + 1e-9, a.map_step)
        dips = [1e-3, 2e-3, 3e-3, 5e-3]
        t0 = time.perf_counter()
        grid = regime_map(ms, dips, dip_length_m=a.dip_length, options=opts, workers=a.workers)
        print(f"map: {len(ms)} x {len(dips)} points in {time.perf_counter() - t0:.1f} s ({a.workers} workers)")
        code = {Regime.LOCKED: 0, Regime.STICK_SLIP: 1, Regime.SLIP: 2}
        fig, axs = plt.subplots(2, 2, figsize=(9, 6), sharex=True, sharey=True)
        cmap = matplotlib.colors.ListedColormap(["#4477aa", "#ddaa33", "#bb5566"])
        for i, ax in enumerate(axs.flat):
            Z = np.array([[code[p.regime[i]] if p.status == "CONVERGED" else np.nan for p in row] for row in grid])
            ax.pcolormesh(ms, np.array(dips) * 1e3, Z, cmap=cmap, vmin=-0.5, vmax=2.5, shading="nearest")
            for r, row in enumerate(grid):
                for c, p in enumerate(row):
                    if not p.model_valid:
                        ax.plot(ms[c], dips[r] * 1e3, "kx")
            ax.set_title(f"axle {i + 1}", fontsize=9)
            ax.set_xlabel("speed (km/h)")
            ax.set_ylabel("dip depth (mm)")
        handles = [matplotlib.patches.Patch(color=cmap(k), label=r.value) for r, k in code.items()]
        handles.append(matplotlib.lines.Line2D([], [], color="k", marker="x", ls="", label="wheel unloading"))
        fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8)
        fig.suptitle(f"y25-wagon on 25 m rails ({a.dip_length:g} m dips): regime of each Lenoir damper", fontsize=10)
        fig.tight_layout(rect=(0, 0.06, 1, 1))
        fig.savefig(out / "wagon_regimes.png", dpi=110)
        print(f"wrote {out / 'wagon_regimes.png'}")


if __name__ == "__main__":
    main()

"""What does the wagon do from rest? The stick-slip map with the attractor field, for
the Y25 empty wagon and for the same wagon with mu_s / mu_k = 3 (mu_s = 0.3,
mu_k = 0.1), over 0.4-12 Hz and A up to 5.

Each cell: the motion from rest (locked / stick-slip / slip / subharmonic k / no
periodic attractor / unbounded), the search from 4 further initial states ("several
attractors" when it finds another one), and the verdict on each approximation.

    python examples/stability_map.py [OUT_DIR] [--full] [--workers N]

The default grid (4 frequencies x 4 amplitudes per wagon) runs in seconds; ``--full``
is the 24 x 20 grid of the study (a few minutes of CPU per wagon).
"""

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from hbfric import preset, stick_slip_map
from hbfric.io import save_result
from hbfric.plotting import map_figure, save

ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
ap.add_argument("out", nargs="?", default="stability-map", help="output folder (default %(default)s)")
ap.add_argument("--full", action="store_true", help="the 24 x 20 grid of the study (else 4 x 4)")
ap.add_argument("--workers", type=int, default=1, help="worker processes (default %(default)s)")
args = ap.parse_args()
if args.workers < 1:
    ap.error(f"--workers {args.workers}: must be >= 1")

out = Path(args.out)
out.mkdir(parents=True, exist_ok=True)
n_f, n_A = (24, 20) if args.full else (4, 4)
freqs = np.linspace(0.4, 12.0, n_f)
amps = np.linspace(5.0 / n_A, 5.0, n_A)

wagon = preset("y25-empty")
wagons = {"y25-empty": wagon, "mu-ratio-3": dataclasses.replace(wagon, mu_s=0.3, mu_k=0.1)}
for name, model in wagons.items():
    smap = stick_slip_map(model, freqs, amps, workers=args.workers, attractors=True, n_starts=5)
    save_result(smap, out / f"map_{name}.csv")
    save(map_figure(smap, title=f"{name}: stick-slip map (mu_s = {model.mu_s:g}, mu_k = {model.mu_k:g})"),
         out / f"map_{name}.png")
    print(f"{name}: {n_f} x {n_A} cells; attractor from rest:", smap.attractor_counts())
    for m, fl in smap.flags.items():
        vals, counts = np.unique(fl.astype(str), return_counts=True)
        print(f"  {m:13s}", dict(zip(vals.tolist(), counts.tolist())))

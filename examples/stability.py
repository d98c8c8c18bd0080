"""Stability along a response curve: the y25-empty wagon at 1.5 Hz (below f0 / 2).

The symmetric two-stick orbit loses stability at a symmetry-breaking point; the
continuation locates it, marks the symmetric branch unstable beyond it, switches onto
the asymmetric branch that the motion actually settles on, and every point carries its
Floquet multipliers. Checked here against the exact time domain: the motion from rest
just below and just above the point.

    python examples/stability.py [OUT_DIR]
"""

import sys
from pathlib import Path

from hbfric import Track, continue_amplitude, preset
from hbfric.continuation import save_branch
from hbfric.plotting import multiplier_figure, response_figure, save
from hbfric.timedomain import steady_state

out = Path(sys.argv[1] if len(sys.argv) > 1 else "stability")
out.mkdir(parents=True, exist_ok=True)
wagon = preset("y25-empty")
f = 1.5

branch = continue_amplitude(wagon, f, 1.0, 4.0)   # switch_branches is on by default
save_branch(branch, out / "branch_1.5Hz.csv")      # + branch_1.5Hz_asym.csv beside it
branches = [branch] + list(branch.switched)
labels = [f"{f:g} Hz"] + [f"{f:g} Hz ({b.meta.get('name', 'switched')})" for b in branch.switched]
save(response_figure(branches, labels), out / "response_1.5Hz.png")
save(multiplier_figure(branch), out / "multipliers_1.5Hz.png")

for sp in branch.special:
    print(f"{sp.kind:18s} A = {sp.A:.10f}  {sp.detail[:90]}")
sb = next(sp for sp in branch.special if sp.kind == "symmetry-breaking")
for A in (0.98 * sb.A, 1.02 * sb.A):
    ss = steady_state(wagon, Track.harmonic(wagon.amplitude_for_ratio(A, f), f))
    print(f"from rest at A = {A:.4f}: {ss.stick_intervals_per_period} stick interval(s) per period, "
          f"stable = {ss.stable}, max |multiplier| = {ss.max_abs_multiplier:.4f}")

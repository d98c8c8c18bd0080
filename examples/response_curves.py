"""Response curves by continuation: over the track amplitude at 6 Hz and over the
frequency at 1 mm, with the topology changes located, saved as CSV + JSON and drawn.

    python examples/response_curves.py [OUT_DIR]
"""

import sys
from pathlib import Path

from hbfric import continue_amplitude, continue_frequency, preset
from hbfric.continuation import save_branch
from hbfric.plotting import response_figure, save

out = Path(sys.argv[1] if len(sys.argv) > 1 else "response-curves")
out.mkdir(parents=True, exist_ok=True)
wagon = preset("y25-empty")

b_amp = continue_amplitude(wagon, 6.0, 0.0, 5.0)          # A = M w^2 eta0 / (mu_s N) from 0 to 5
save_branch(b_amp, out / "amplitude_6Hz.csv")
save(response_figure([b_amp], ["6 Hz"]), out / "amplitude_6Hz.png")

b_freq = continue_frequency(wagon, 1e-3, 2.0, 12.0)        # eta0 = 1 mm, 2..12 Hz
save_branch(b_freq, out / "frequency_1mm.csv")
save(response_figure([b_freq], ["η0 = 1 mm"], x="freq_hz"), out / "frequency_1mm.png")

for br in (b_amp, b_freq):
    print(f"{len(br)} points, stop: {br.stop_reason}")
    for sp in br.special:
        print(f"   {sp.kind:16s} A = {sp.A:.8f}  {sp.detail}")

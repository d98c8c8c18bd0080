"""Where do the classical approximations break? Cross-check the HB branch, a slip-only
HB and the describing function against the exact time domain, and draw a small
stick-slip map.

    python examples/crosscheck.py [OUT_DIR]
"""

import sys
from pathlib import Path

import numpy as np

from hbfric import continue_amplitude, crosscheck_branch, preset, stick_slip_map
from hbfric.io import save_result
from hbfric.plotting import crosscheck_figure, map_figure, save

out = Path(sys.argv[1] if len(sys.argv) > 1 else "crosscheck")
out.mkdir(parents=True, exist_ok=True)
wagon = preset("y25-empty")

branch = continue_amplitude(wagon, 6.0, 0.0, 5.0)
checks = [crosscheck_branch(branch, wagon, method=m, workers=2) for m in ("hb", "slip-only", "describing")]
for cc in checks:
    flags = cc.flags
    print(f"{cc.method:11s}", {f: int((flags == f).sum()) for f in ("valid", "inaccurate", "invalid")})
    save_result(cc, out / f"crosscheck_{cc.method}.csv")
save(crosscheck_figure(checks), out / "crosscheck.png")

smap = stick_slip_map(wagon, np.linspace(4, 12, 9), np.linspace(0.5, 3.0, 11), workers=2)
save_result(smap, out / "map.csv")
save(map_figure(smap), out / "map.png")
print("no-stick boundary A*(f): closed form", np.round(smap.no_stick_closed_form_A, 6))
print("                         computed   ", np.round(smap.no_stick_computed_A, 6))

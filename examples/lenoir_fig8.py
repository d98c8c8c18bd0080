"""What the load-proportional Lenoir friction changes on Fig. 8 of the 1/8 model.

The seed's contact has the constant normal force ``N = M g tan(alpha)`` (9126 N). In a
Lenoir damper the link presses the friction faces with ``tan(alpha)`` times the load of
the suspension spring, ``N(t) = tan(alpha) (Q_s - k u)`` (``alpha = 21 deg 43'``,
``Q_s = N / tan(alpha)`` so that the static value is the seed's; ``u`` is counted as an
extension of the suspension, as in the seed's ``dQ = m eta'' - k u - F``, so the spring's
load falls with ``u``). Both laws are solved
by exact shooting (:func:`hbfric.timedomain.mdof.shooting.steady_state_structure`) at
the seed's Fig. 8 frequencies (6 and 9 Hz) over ``A = M w^2 eta0 / (mu_s N)``; the
table gives the rms acceleration of the suspended mass, the stick fraction and the
stability (Floquet multipliers of the exact monodromy), the figure the rms
acceleration versus ``A`` (stable solid, unstable dashed; a failed solve is left out).

    python examples/lenoir_fig8.py [OUT_DIR] [N_POINTS]
"""

import math
import sys
from pathlib import Path

import numpy as np

from hbfric.model import Track, preset
from hbfric.structure import Structure
from hbfric.structure.system import lenoir_normal_force
from hbfric.timedomain.mdof.shooting import steady_state_structure

ALPHA = math.radians(21.0 + 43.0 / 60.0)

out = Path(sys.argv[1] if len(sys.argv) > 1 else "lenoir-fig8")
n_pts = int(sys.argv[2]) if len(sys.argv) > 2 else 15
out.mkdir(parents=True, exist_ok=True)
osc = preset("y25-empty")
constant = Structure.from_oscillator(osc)
lenoir = lenoir_normal_force(constant, 0, ALPHA, (-osc.k,))
laws = {"constant N": constant, "N = tan(a)(Q_s - k u)": lenoir}
A_values = np.linspace(0.25, 5.0, n_pts)

rows = []
print(f"tan(alpha) = {math.tan(ALPHA):.5f}; M g tan(alpha) = {osc.M * osc.g * math.tan(ALPHA):.1f} N "
      f"(the seed's N = {osc.N:g} N, kept as the static value)")
print(f"{'f_Hz':>5} {'A':>6} {'law':>24} {'rms_acc_m/s2':>13} {'rms_dQ_N':>9} {'stick_frac':>10} {'stable':>6} "
      f"{'N_min_N':>9} {'N_max_N':>9} status")
for f in (6.0, 9.0):
    for A in A_values:
        for name, st in laws.items():
            tr = Track.harmonic(st.amplitude_for_ratio(A, f), f)
            sol = steady_state_structure(st, tr)
            ok = sol.status.name == "CONVERGED"
            stable = sol.floquet.stable if sol.floquet is not None else None
            if ok and st.state_dependent_normal_force:
                d = sol.detail
                t = np.linspace(d.t_section, d.t_section + d.period, 2001)
                u = d.trajectory.evaluate(t)["x"][:, 0]
                N = st.contacts[0].N + st.contacts[0].normal_gain[0] * u
                nmin, nmax = float(N.min()), float(N.max())
            else:
                nmin = nmax = st.contacts[0].N
            rows.append((f, A, name, sol.rms_acc if ok else math.nan, sol.stick_fraction if ok else math.nan,
                         stable if ok else None, sol.rms_dq if ok else math.nan))
            print(f"{f:5.1f} {A:6.3f} {name:>24} {sol.rms_acc:13.4f} {sol.rms_dq:9.1f} {sol.stick_fraction:10.3f} "
                  f"{str(stable):>6} {nmin:9.0f} {nmax:9.0f} {sol.status.name}"
                  + ("" if ok else f" ({sol.message[:90]})"))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

fig, axes = plt.subplots(2, 2, figsize=(11, 6.5), sharex=True, gridspec_kw={"height_ratios": [2, 1]})
for col, f in enumerate((6.0, 9.0)):
    ax, ax2 = axes[0, col], axes[1, col]
    series = {}
    for name, colour in zip(laws, ("tab:blue", "tab:red")):
        r = [row for row in rows if row[0] == f and row[2] == name]
        A = np.array([row[1] for row in r])
        y = np.array([row[3] for row in r])
        stab = [row[5] for row in r]
        series[name] = y
        ax.plot(A, y, "o", ms=3, color=colour)
        for i in range(len(A) - 1):
            if not (np.isfinite(y[i]) and np.isfinite(y[i + 1])):
                continue
            dashed = stab[i] is False or stab[i + 1] is False
            ax.plot(A[i:i + 2], y[i:i + 2], "--" if dashed else "-", color=colour, lw=1.6 if colour == "tab:blue"
                    else 1.0, label=name if i == 0 else None)
    const, prop = series.values()
    ax2.plot(A, 100.0 * (prop - const) / const, "o-", ms=3, color="k", lw=1.2)
    for a_ in (ax, ax2):
        a_.axvspan(0.0, 1.0, color="0.85", zorder=0)
        a_.grid(alpha=0.3)
    ax.text(0.5, 0.97, "lock zone\n(A < 1)", transform=ax.get_xaxis_transform(), ha="center", va="top", fontsize=8)
    ax.set_title(f"{f:g} Hz")
    ax2.set_xlabel(r"$A = M\omega^2\eta_0/(\mu_s N)$ (-)")
    ax2.set_xlim(0.0, 5.1)
axes[0, 0].set_ylabel(r"rms $\ddot z$ (m/s$^2$)")
axes[1, 0].set_ylabel("load-proportional\nminus constant (%)")
axes[0, 0].legend(title="solid: stable, dashed: unstable", fontsize=8, loc="lower right")
fig.suptitle("Fig. 8 of the 1/8 model: constant vs load-proportional Lenoir friction (exact shooting)")
fig.tight_layout()
fig.savefig(out / "lenoir_fig8.png", dpi=120)
print(f"wrote {out / 'lenoir_fig8.png'}")

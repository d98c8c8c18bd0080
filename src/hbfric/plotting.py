"""Figures: time histories with the lock zone and stick phases, steady-state periods,
response curves with their stability, Floquet multipliers, cross-checks, the stick-slip map.

This module owns every figure hbfric draws. Conventions, the same in every figure:

- SI quantities shown in the units engineers read (u in mm or um, z'' in m/s^2, dQ in
  kN, time in s), every axis labelled with its unit; symbols in one notation (mathtext).
- The lock zone ``+-z_l`` dashed red (or named in the panel when the motion is too
  small to draw against it); stick phases shaded grey; where sticks are too many or too
  short to draw one by one, the fraction of time stuck per bin is drawn instead.
- Topology by colour (grey locked, orange stick-slip, blue pure sliding); stable parts
  of a response curve solid, unstable parts dashed; each kind of special point its own
  marker, with a legend entry only when it occurs.
- Legends beside or below the data, never over it.

Figures are written atomically through :mod:`hbfric.io` (PNG, PDF or SVG by the
file suffix). matplotlib is imported by the functions that draw (:func:`_plt` and the
artists they need), not with this module: it is the slowest import of the package and
only a command that draws a figure needs it.
"""

from __future__ import annotations

import io
import math
import os

import numpy as np

from .errors import ValidationError
from .io import check_writable, write_atomic
from .model import Oscillator, preset
from .timedomain import STICK, Trajectory

STICK_COLOUR = "0.85"
LOCK_STYLE = dict(color="tab:red", linestyle="--", linewidth=1.0)

# Axis labels: symbols in mathtext, units in parentheses.
LABEL_U_MM = r"deflection $u = z - \eta$ (mm)"
LABEL_ACC = r"suspended-mass acc. $\ddot{z}$ (m/s²)"
LABEL_DQ = r"contact force $\Delta Q$ (kN)"
LABEL_F = r"friction force $F$ (kN)"
LABEL_ETA = r"track $\eta$ (mm)"
LABEL_A = r"non-dimensional amplitude $A = M\omega^2\eta_0/(\mu_s N)$"
LABEL_FREQ = "excitation frequency $f$ (Hz)"
LABEL_ETA0 = r"track amplitude $\eta_0$ (mm)"
LABEL_LOCK = r"lock zone $\pm z_l$"
LABEL_TIME = "time $t$ (s)"


def _plt():
    import matplotlib

    if os.environ.get("MPLBACKEND") is None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def model_label(model) -> str:
    """A model's name for a title, naming every parameter that differs from its preset.

    A model whose name is ``"<preset>+overrides"`` (what the command line and study
    files build) or the name of a preset is compared field by field with that preset:
    ``"y25-empty (mu_s = 0.22, N = 9000 N)"``. Any other name is returned as it is.
    """
    name = str(getattr(model, "name", "custom"))
    base_name = name.split("+", 1)[0]
    try:
        base = preset(base_name)
    except Exception:  # noqa: BLE001 - not a preset: the name is all there is
        return name
    units = {"M": " kg", "m": " kg", "k": " N/m", "c": " N s/m", "N": " N", "g": " m/s²"}
    diffs = [f"{k} = {getattr(model, k):.6g}{units.get(k, '')}" for k in ("M", "m", "k", "c", "mu_s", "mu_k", "N", "g")
             if getattr(model, k) != getattr(base, k)]
    return f"{base_name} ({', '.join(diffs)})" if diffs else base_name


def _title_with_model(title, model):
    """``title`` with a ``<preset>+overrides`` model name replaced by :func:`model_label`."""
    if title and model is not None and "+overrides" in str(getattr(model, "name", "")):
        return title.replace(model.name, model_label(model))
    return title


def _model_of(meta):
    """The :class:`hbfric.model.Oscillator` recorded in a result's ``meta`` (or ``None``)."""
    md = (meta or {}).get("model")
    if isinstance(md, dict):
        try:
            return Oscillator(**md)
        except Exception:  # noqa: BLE001 - a damaged sidecar only loses the title's detail
            return None
    return None


# ----------------------------------------------------------------------------------
# time histories
# ----------------------------------------------------------------------------------
def _stick_runs(traj: Trajectory, t_from: float, t_to: float):
    """(start, end) of every stick phase of ``traj`` clipped to ``[t_from, t_to]``."""
    st = (traj.seg_phase == STICK) & (traj.seg_t1 > t_from) & (traj.seg_t0 < t_to)
    return np.maximum(traj.seg_t0[st], t_from), np.minimum(traj.seg_t1[st], t_to)


def _sticks_too_dense(a, b, t_from, t_to, width_px=1100.0):
    """Whether stick phases cannot be drawn one by one: many of them (> 60) with a
    median duration below 3 pixels, where shading draws a moire, not the sticks."""
    if a.size <= 60:
        return False
    px = (t_to - t_from) / width_px
    return float(np.median(b - a)) < 3.0 * px


def stick_fraction_bins(traj: Trajectory, t_from: float, t_to: float, n_bins: int):
    """Fraction of time stuck in each of ``n_bins`` equal bins of ``[t_from, t_to]``.

    ``phi_i = (1 / dt) * sum_s |[a_s, b_s] ∩ [t_i, t_i + dt]|`` over the stick phases s.
    Returns the bin edges (s) and the fractions (0..1).
    """
    edges = np.linspace(t_from, t_to, n_bins + 1)
    a, b = _stick_runs(traj, t_from, t_to)
    frac = np.zeros(n_bins)
    for lo, hi in zip(a, b):
        i0 = max(int(np.searchsorted(edges, lo, side="right")) - 1, 0)
        i1 = min(int(np.searchsorted(edges, hi, side="left")) - 1, n_bins - 1)
        for i in range(i0, i1 + 1):
            frac[i] += max(0.0, min(hi, edges[i + 1]) - max(lo, edges[i]))
    return edges, frac / np.diff(edges)


def shade_stick(ax, traj: Trajectory, t_from: float, t_to: float, label: bool = True, width_px: float = 1100.0):
    """Shade the stick segments of ``traj`` within ``[t_from, t_to]`` on ``ax``.

    Sticks shorter than a pixel are drawn as ticks along the bottom of the axis (a
    shaded span of that width would not show); returns the number of sticks drawn.
    """
    a, b = _stick_runs(traj, t_from, t_to)
    px = (t_to - t_from) / width_px
    wide = (b - a) >= px
    first = label
    for lo, hi in zip(a[wide], b[wide]):
        ax.axvspan(lo, hi, color=STICK_COLOUR, lw=0, zorder=0, label="stick" if first else None)
        first = False
    if np.any(~wide):
        mid = 0.5 * (a[~wide] + b[~wide])
        ax.plot(mid, np.full(mid.size, 0.02), "|", color="0.45", ms=9, mew=1.2, transform=ax.get_xaxis_transform(),
                zorder=1, label=("stick (shorter than 1 px, ticks)" if label else None))
    return int(a.size)


def _sample_times(traj, t0, t1, n_samples):
    t = np.linspace(t0, t1, n_samples)
    inner = traj.seg_t1[:-1]
    inner = inner[(inner > t0) & (inner < t1)]
    # sample both sides of every event so jumps are drawn as jumps
    d = 1e-9 * max(1.0, abs(t1))
    t = np.unique(np.concatenate([t, inner - d, inner + d]))
    return t[(t >= t0) & (t <= t1)]


def time_history_figure(
    traj: Trajectory,
    *,
    t_from: float | None = None,
    t_to: float | None = None,
    quantities=("u",),
    title: str | None = None,
    n_samples: int = 4000,
    zoom: tuple | None = None,
    detail: tuple | None = None,
):
    """A figure of ``traj`` over ``[t_from, t_to]``: one panel per quantity.

    ``quantities`` from ``"u"`` (deflection, with the lock zone), ``"acc"``
    (suspended-mass acceleration z'', m/s^2), ``"dq"`` (contact force dQ, kN), ``"F"``
    (friction force, kN), ``"eta"`` (track, mm). Stick phases are shaded; where they
    are too many and too short to shade one by one (see :func:`_sticks_too_dense`) a
    strip under the first panel shows the fraction of time stuck per bin
    (:func:`stick_fraction_bins`) instead.

    ``u`` is drawn in mm with the lock zone ``+-z_l`` when the motion reaches 10 % of
    ``z_l``; smaller motion is drawn in um on its own scale and the lock zone is named
    in the panel (it lies off the axis).

    ``zoom=(ta, tb)`` adds an inset on the ``u`` panel showing ``u`` in um over
    ``[ta, tb]``; ``detail=(ta, tb)`` adds a panel at the bottom showing ``u`` in um
    over the short window ``[ta, tb]`` with every stick shaded (for sticks too short to
    see on the whole span).
    """
    plt = _plt()
    t0 = traj.t0 if t_from is None else t_from
    t1 = traj.t_end if t_to is None else t_to
    t = _sample_times(traj, t0, t1, n_samples)
    st = traj.evaluate(t)
    zl = traj.model.lock_zone
    u_small = float(np.max(np.abs(st.u))) < 0.1 * zl
    spec = {
        "u": (st.u * 1e6, r"deflection $u = z - \eta$ (µm)") if u_small else (st.u * 1e3, LABEL_U_MM),
        "acc": (st.z_acc, LABEL_ACC),
        "dq": (st.dQ * 1e-3, LABEL_DQ),
        "F": (st.F * 1e-3, LABEL_F),
        "eta": (st.eta * 1e3, LABEL_ETA),
    }
    for q in quantities:
        if q not in spec:
            raise ValidationError("quantities", q, f"must be one of {sorted(spec)}")
    sa, sb = _stick_runs(traj, t0, t1)
    dense = _sticks_too_dense(sa, sb, t0, t1)
    rows = [("q", q) for q in quantities]
    if dense:
        rows.insert(1, ("density", None))
    if detail:
        rows.append(("detail", None))
    heights = {"q": 2.6, "density": 0.8, "detail": 2.0}
    hr = [heights[r[0]] for r in rows]
    fig = plt.figure(figsize=(8.0, sum(hr) + 0.8), layout="constrained")
    gs = fig.add_gridspec(len(rows), 1, height_ratios=hr)
    axes = []
    main = None
    for i, (kind, q) in enumerate(rows):
        ax = fig.add_subplot(gs[i, 0], sharex=main if kind != "detail" else None)
        if kind != "detail" and main is None:
            main = ax
        axes.append((kind, q, ax))
    legend_ax = axes[0][2]
    last_shared = [ax for kind, _, ax in axes if kind != "detail"][-1]
    for kind, q, ax in axes:
        if kind == "q":
            y, lab = spec[q]
            if not dense:
                shade_stick(ax, traj, t0, t1, label=(ax is legend_ax))
            ax.plot(t, y, color="tab:blue", lw=1.0, label="vibration" if q == "u" else None)
            if q == "u" and not u_small:
                ax.axhline(zl * 1e3, **LOCK_STYLE, label=LABEL_LOCK)
                ax.axhline(-zl * 1e3, **LOCK_STYLE)
            elif q == "u":  # named in the legend: drawn, the lines would flatten the motion
                ax.plot([], [], **LOCK_STYLE, label=rf"lock zone $\pm z_l$ = ±{zl * 1e3:.3g} mm, off scale "
                        rf"($|u| \leq$ {np.max(np.abs(st.u)) / zl * 100:.2g} % of $z_l$)")
            ax.set_ylabel(lab)
        elif kind == "density":
            n_bins = 150
            edges, frac = stick_fraction_bins(traj, t0, t1, n_bins)
            ax.stairs(frac * 100, edges, fill=True, color="0.6", lw=0)
            ax.set_ylim(0, 100)
            ax.set_yticks([0, 50, 100])
            ax.set_ylabel("stuck (%)", fontsize=8)
            density_label = (f"time stuck per {(t1 - t0) / n_bins * 1e3:.3g} ms bin (strip below; "
                             f"{sa.size} sticks, median {np.median(sb - sa) * 1e3:.2g} ms)")
        else:
            za, zb = max(detail[0], t0), min(detail[1], t1)
            tz = _sample_times(traj, za, zb, 2000)
            shade_stick(ax, traj, za, zb, label=False)
            ax.plot(tz, traj.evaluate(tz).u * 1e6, color="tab:blue", lw=1.0)
            ax.set_xlim(za, zb)
            ax.set_ylabel(r"$u$ (µm)")
            ax.set_xlabel(LABEL_TIME + f", detail {za:g}-{zb:g} s (every stick shaded)")
            # where the detail window lies on the whole span
            for _, _, a_ in axes:
                if a_ is main:
                    a_.axvspan(za, zb, ymin=0.0, ymax=0.04, color="k", lw=0, zorder=3)
                    a_.text(zb, 0.05, " detail (bottom panel)", transform=a_.get_xaxis_transform(), fontsize=7,
                            ha="left", va="bottom")
        ax.grid(True, lw=0.3, alpha=0.6)
    for kind, _, ax in axes:
        if kind != "detail" and ax is not last_shared:
            ax.tick_params(labelbottom=False)
    last_shared.set_xlabel(LABEL_TIME)
    last_shared.set_xlim(t0, t1)
    if zoom and "u" in quantities:
        ax = [a_ for kind, q, a_ in axes if q == "u"][0]
        za, zb = max(zoom[0], t0), min(zoom[1], t1)
        tz = _sample_times(traj, za, zb, 2000)
        ins = ax.inset_axes([0.50, 0.57, 0.47, 0.36])
        if not _sticks_too_dense(*_stick_runs(traj, za, zb), za, zb, width_px=500):
            shade_stick(ins, traj, za, zb, label=False, width_px=500)
        ins.plot(tz, traj.evaluate(tz).u * 1e6, color="tab:blue", lw=0.8)
        ins.set_xlim(za, zb)
        ins.set_ylabel(r"$u$ (µm)", fontsize=7, labelpad=1)
        ins.text(0.98, 0.94, f"zoom {za:g}-{zb:g} s", transform=ins.transAxes, ha="right", va="top", fontsize=7)
        ins.tick_params(labelsize=6)
        ins.grid(True, lw=0.3, alpha=0.6)
    handles, labels = legend_ax.get_legend_handles_labels()
    if dense:
        from matplotlib.patches import Patch

        handles.append(Patch(color="0.6", label=density_label))
    if handles:
        # above the first panel: a legend inside would cover the motion somewhere
        legend_ax.legend(handles=handles, loc="lower right", bbox_to_anchor=(1.0, 1.0), ncol=len(handles),
                         fontsize=7, frameon=False, borderaxespad=0.2)
    if title:
        fig.suptitle(title, fontsize=10)
    return fig


def save(fig, path, field: str = "plot"):
    """Save ``fig`` to ``path`` atomically (format from the suffix: .png, .pdf, .svg)."""
    p = check_writable(path, field)
    fmt = p.suffix.lstrip(".").lower() or "png"
    if fmt not in ("png", "pdf", "svg"):
        raise ValidationError(field, str(path), "must end in .png, .pdf or .svg")
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=150)
    _plt().close(fig)
    write_atomic(p, buf.getvalue(), field)
    return p


def _diff_scale(values, unit_si: str):
    """A readable unit for a difference signal: (scale, unit) from its largest value."""
    finite = np.abs(np.asarray(values, float))
    finite = finite[np.isfinite(finite)]
    big = float(finite.max()) if finite.size else 0.0
    table = {"m": [(1e3, "mm"), (1e6, "µm"), (1e9, "nm"), (1e12, "pm")],
             "m/s²": [(1.0, "m/s²"), (1e3, "mm/s²"), (1e6, "µm/s²")],
             "N": [(1e-3, "kN"), (1.0, "N"), (1e3, "mN"), (1e6, "µN")]}[unit_si]
    for sc, name in table:
        if big * sc >= 1.0:
            return sc, name
    return table[-1]


def _hb_label(sol) -> str:
    """Legend label of a harmonic-balance solution: the event HB (with or without its
    tail) or the DLFT, and its harmonic count."""
    if str(sol.method) == "dlft":
        return f"DLFT, H = {sol.n_harmonics}"
    tail = getattr(getattr(sol.detail, "options", None), "tail", True)
    return f"HB, H = {sol.n_harmonics}{'' if tail else ', no tail'}"


def hb_period_figure(sol, exact=None, title: str | None = None, n_samples: int = 1500):
    """One orbit period of a harmonic-balance solution (u, z'', dQ), stick phases shaded.

    The orbit period is ``k T`` for a period-``k`` solution (``sol.period``, with the
    event instants in rad of the base frequency ``sol.omega_base = omega / k``), ``T``
    for the usual period-1 one.

    With ``exact`` (a shooting :class:`hbfric.solution.PeriodicSolution`) the exact trajectory is drawn
    dashed over the HB curve, at the same phase of the track (``t = 0`` at
    ``omega t = 0``), repeated with its own orbit period when that is shorter, and under
    each quantity a panel shows the difference ``HB - exact`` in a unit chosen for its
    size (the two curves agree far below the line width, so only the difference shows
    how far apart they are).
    """
    plt = _plt()
    k_orbit = int(getattr(sol, "period_multiple", 1))
    w_base = getattr(sol, "omega_base", sol.omega / k_orbit)
    T = 2 * math.pi / w_base  # the orbit period k T (s)
    t = np.linspace(0.0, T, n_samples)
    ev_t = np.sort(np.array([e.phase for e in sol.events]) / w_base)
    d = 1e-9 * T
    t = np.unique(np.concatenate([t, ev_t - d, ev_t + d]))
    t = t[(t >= 0) & (t <= T)]
    rec = sol.evaluate(t)
    name = "DLFT" if str(sol.method) == "dlft" else "HB"
    spec = [("u", 1e3, LABEL_U_MM, "m"), ("z_acc", 1.0, LABEL_ACC, "m/s²"), ("dQ", 1e-3, LABEL_DQ, "N")]
    short = {"u": "$u$", "z_acc": r"$\ddot{z}$", "dQ": r"$\Delta Q$"}
    ex = None
    near_event = np.zeros(t.size, bool)
    dt_events = math.nan
    guard = 0.0
    if exact is not None:
        tr, t_sec = exact.detail.trajectory, exact.detail.t_section
        P = float(exact.period)  # the exact orbit's period (s)
        ex = exact.evaluate(t)  # same phase of the track
        # z'' and dQ jump at every event: where the two event instants differ by dt, the
        # difference is a jump-sized spike of width dt; those samples are left out of the
        # difference and the event mismatch is reported instead
        in_period = tr.seg_t1[(tr.seg_t1 >= t_sec) & (tr.seg_t1 < t_sec + P)]
        reps = max(1, int(round(T / P)))
        ev_x = np.mod(np.concatenate([in_period + j * P for j in range(reps)]), T)
        if ev_t.size and ev_x.size:
            gap = np.abs(ev_t[:, None] - ev_x[None, :])
            gap = np.minimum(gap, T - gap)
            dt_events = float(np.max(np.min(gap, axis=1)))
        guard = min(max(1e-6 * T, 3.0 * dt_events if np.isfinite(dt_events) else 0.0), 0.01 * T)
        for tev in np.concatenate([ev_t, ev_x]):
            dd = np.abs(t - tev)
            near_event |= np.minimum(dd, T - dd) <= guard
    rows = [(k, False) for k, *_ in spec]
    if ex is not None:
        rows = [r for k, *_ in spec for r in ((k, False), (k, True))]
    hr = [1.0 if diff else 2.6 for _, diff in rows]
    fig, axes = plt.subplots(len(rows), 1, figsize=(8.0, sum(hr) + 1.0), sharex=True, layout="constrained",
                             gridspec_kw=dict(height_ratios=hr))
    stuck = rec["phase"] == 0
    edges = np.flatnonzero(np.diff(np.concatenate(([0], stuck.astype(int), [0])))) if np.any(stuck) else []
    for ax, (key, diff) in zip(axes, rows):
        _, scale, lab, unit = next(s for s in spec if s[0] == key)
        for k, (a, b) in enumerate(zip(edges[::2], edges[1::2])):
            ax.axvspan(t[a], t[min(b, len(t) - 1)], color=STICK_COLOUR, lw=0, zorder=0,
                       label=f"stick ({name})" if (k == 0 and key == "u" and not diff) else None)
        if diff:
            dv = rec[key] - ex[key]
            if key != "u":  # u is continuous at the events; z'' and dQ jump
                dv = np.where(near_event, np.nan, dv)
            sc, uname = _diff_scale(dv, unit)
            ax.plot(t, dv * sc, color="tab:purple", lw=0.9)
            ax.axhline(0.0, color="0.3", lw=0.6)
            ax.set_ylabel(f"{name} − exact\n{short[key]} ({uname})", fontsize=8)
            note = f"max |{name} − exact| = {np.nanmax(np.abs(dv)) * sc:.3g} {uname}"
            if key == "u" and np.isfinite(dt_events):
                note += f"; event instants differ by ≤ {dt_events:.2g} s"
            elif key != "u":
                note += f" (samples within {guard:.2g} s of an event left out)"
            ax.text(0.99, 0.92, note, transform=ax.transAxes,
                    ha="right", va="top", fontsize=7, bbox=dict(fc="white", ec="none", alpha=0.8, pad=1))
        else:
            ax.plot(t, rec[key] * scale, color="tab:blue", lw=1.6,
                    label=_hb_label(sol)
                    if key == "u" else None)
            if ex is not None:
                ax.plot(t, ex[key] * scale, color="k", lw=0.9, ls=(0, (4, 3)),
                        label="exact (time domain)" if key == "u" else None)
            if key == "u":
                zl = sol.model.lock_zone * 1e3
                if np.max(np.abs(rec["u"])) * 1e3 > 0.3 * zl:
                    ax.axhline(zl, **LOCK_STYLE, label=LABEL_LOCK)
                    ax.axhline(-zl, **LOCK_STYLE)
                else:
                    ax.plot([], [], **LOCK_STYLE, label=rf"lock zone $\pm z_l$ = ±{zl:.3g} mm, off scale")
            ax.set_ylabel(lab)
        ax.grid(True, lw=0.3, alpha=0.6)
    axes[0].legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), ncol=4, fontsize=7, frameon=False,
                   borderaxespad=0.2)
    axes[-1].set_xlabel(LABEL_TIME + (f", one orbit period ({k_orbit} T = {T:.4g} s)" if k_orbit > 1
                                       else ", one period"))
    axes[-1].set_xlim(0, T)
    fig.suptitle(title or f"{sol.freq_hz:g} Hz, $\\eta_0$ = {sol.track.primary.amp_m * 1e6:.1f} µm, "
                 f"A = {sol.A:.3f}, topology {sol.topology.label}"
                 + (f", period-{k_orbit} orbit" if k_orbit > 1 else ""), fontsize=10)
    return fig


# ----------------------------------------------------------------------------------
# response curves, stability, multipliers
# ----------------------------------------------------------------------------------
TOPOLOGY_COLOURS = {"locked": "tab:gray", "slip": "tab:blue"}

# kind -> (marker, size, face, legend label); every kind a marker of its own
SPECIAL_MARKERS = {
    "breakaway": ("o", 8, "none", "breakaway (A = 1)"),
    "topology change": ("D", 6.5, "none", "topology change"),
    "fold": ("X", 8, "k", "fold"),
    "symmetry-breaking": ("^", 8, "none", "symmetry-breaking"),
    "period-doubling": ("s", 7, "none", "period-doubling"),
    "neimark-sacker": ("*", 11, "none", "Neimark-Sacker"),
}
BRANCH_MARKERS = ("o", "s", "v", "d", "<", ">")
UNSTABLE_STYLE = (0, (4, 2.5))


def _topology_colour(label: str):
    if label in TOPOLOGY_COLOURS:
        return TOPOLOGY_COLOURS[label]
    return "tab:orange" if str(label).startswith("stick-slip") else "tab:red"


def _field(obj, name):
    """A per-point field of a result: an attribute, else a column (``None`` when absent)."""
    v = getattr(obj, name, None)
    if v is None:
        cols = getattr(obj, "columns", None)
        if isinstance(cols, dict):
            v = cols.get(name)
    return v


def _stable_of(br, n):
    """The branch's boolean stability per point, or ``None`` when it does not carry one."""
    s = _field(br, "stable")
    if s is None:
        return None
    s = np.asarray(s)
    if s.shape != (n,):
        return None
    if s.dtype.kind in "OUS":  # read back from a CSV as text
        s = np.array([str(v).strip().lower() in ("true", "1") for v in s])
    return s.astype(bool)


def _multipliers_of(br, n):
    """Floquet multipliers per point as a complex (n, k) array, or ``None``."""
    m = _field(br, "floquet_multipliers")
    if m is None:
        return None
    m = np.asarray(m)
    if m.dtype.kind != "c" and m.ndim == 3 and m.shape[-1] == 2:  # [[re, im], ...] per point
        m = m[..., 0] + 1j * m[..., 1]
    m = np.asarray(m, complex)
    if m.ndim != 2 or m.shape[0] != n:
        return None
    return m


def _runs(keys):
    """(start, stop) of runs of equal consecutive ``keys``."""
    out, start = [], 0
    for i in range(1, len(keys) + 1):
        if i == len(keys) or keys[i] != keys[start]:
            out.append((start, i))
            start = i
    return out


def _plot_branch_line(ax, x, y, topo, stable=None, lw=1.6):
    """Draw a curve coloured by topology, solid where stable (or unknown), dashed where
    unstable; each run starts at the last point of the previous one so it is joined."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    topo = [str(t) for t in topo]
    keys = [(t, True if stable is None else bool(s)) for t, s in zip(topo, stable if stable is not None else topo)]
    lines = []
    for a, b in _runs(keys):
        t, st = keys[a]
        j0 = a - 1 if a > 0 else a
        (ln,) = ax.plot(x[j0:b], y[j0:b], color=_topology_colour(t), lw=lw, ls="-" if st else UNSTABLE_STYLE)
        ln.set_gid("unstable" if not st else "stable")
        lines.append(ln)
    return lines


def _locate_special(br, sp, stable):
    """Fractional point index of special point ``sp`` on branch ``br`` (``nan`` if none).

    The point lies where the branch's own parameter passes ``sp.parameter``; on a
    folded branch that happens more than once, so the segment where the point's own
    indicator changes is preferred (topology for a topology change, stability for a
    bifurcation, the direction of the parameter for a fold)."""
    idx = getattr(sp, "index", None)
    lam = np.asarray(br[br.parameter], float)
    n = lam.size
    if idx is not None and 0 <= idx < n:
        return float(idx)
    if n == 0:
        return math.nan
    if n == 1:
        return 0.0
    p = float(sp.parameter)
    cand = [i for i in range(n - 1) if (lam[i] - p) * (lam[i + 1] - p) <= 0 and lam[i] != lam[i + 1]]
    topo = [str(t) for t in br["topology"]]

    def changes(i):
        if sp.kind in ("topology change", "breakaway"):
            return topo[i] != topo[i + 1]
        if sp.kind == "fold":
            d = np.diff(lam)
            return any(0 < k < d.size and d[k - 1] * d[k] < 0 for k in (i, i + 1))
        if stable is not None:
            return bool(stable[i]) != bool(stable[i + 1])
        return False

    pick = [i for i in cand if changes(i)] or cand
    if not pick:
        return float(np.argmin(np.abs(lam - p)))
    i = pick[0]
    return i + (p - lam[i]) / (lam[i + 1] - lam[i])


def _at(v, fi):
    """``v`` interpolated at fractional index ``fi``."""
    v = np.asarray(v, float)
    if not np.isfinite(fi):
        return math.nan
    i = min(int(math.floor(fi)), v.size - 1)
    if i >= v.size - 1:
        return float(v[-1])
    w = fi - i
    return float((1 - w) * v[i] + w * v[i + 1])


def _positive_ratio(num, den):
    """The constant ratio ``num / den`` of two proportional columns (median over den > 0)."""
    num, den = np.asarray(num, float), np.asarray(den, float)
    ok = (den > 0) & np.isfinite(num) & np.isfinite(den)
    return float(np.median(num[ok] / den[ok])) if np.any(ok) else math.nan


def response_figure(branches, labels, x="A", title=None):
    """Response curves of several branches (e.g. 6 and 9 Hz): rms and peak of the
    suspended-mass acceleration and of the contact force versus ``x`` (``"A"``,
    ``"freq_hz"`` or ``"amp_m"``).

    Colour gives the topology (grey locked, orange stick-slip, blue pure sliding), line
    style the stability (solid stable, dashed unstable, when the branch carries a
    boolean ``stable`` per point), small filled markers and a label at the curve's end
    the branch. Special points (breakaway, topology change, fold, symmetry-breaking,
    period-doubling, Neimark-Sacker) each have their own open marker, in the legend
    only when one occurs. Over ``A`` the lock zone ``A <= 1`` is shaded and a top axis
    per frequency gives the track amplitude ``eta0 = A mu_s N / (M omega^2)`` in mm;
    over frequency the top axis gives ``A``.
    """
    plt = _plt()
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    if x not in ("A", "freq_hz", "amp_m"):
        raise ValidationError("x", x, "must be 'A', 'freq_hz' or 'amp_m'")
    fig, axes = plt.subplots(2, 2, figsize=(12.0, 7.8), sharex=True, layout="constrained")
    qty = [("rms_acc_m_s2", r"rms $\ddot{z}$ (m/s²)"), ("peak_acc_m_s2", r"peak $|\ddot{z}|$ (m/s²)"),
           ("rms_dq_N", r"rms $\Delta Q$ (kN)"), ("peak_dq_N", r"peak $|\Delta Q|$ (kN)")]
    xlab = {"A": LABEL_A, "freq_hz": LABEL_FREQ, "amp_m": LABEL_ETA0}[x]
    nb = len(branches)
    kinds_seen, any_stability, any_unstable, topo_seen = [], False, False, []
    for k, (br, lab) in enumerate(zip(branches, labels)):
        n = len(br)
        if n == 0:
            continue
        xs = np.asarray(br[x], float) * (1e3 if x == "amp_m" else 1.0)
        stable = _stable_of(br, n)
        any_stability |= stable is not None
        any_unstable |= stable is not None and not np.all(stable)
        for t in br["topology"]:
            key = "stick-slip" if str(t).startswith("stick-slip") else str(t)
            if key not in topo_seen:
                topo_seen.append(key)
        # branch markers at equal steps of arc length, staggered between branches so
        # curves that coincide (the locked part) still show every branch's markers
        s = np.concatenate(([0.0], np.cumsum(np.abs(np.diff(xs)))))
        n_mark = 10
        at = (np.arange(n_mark) + (k + 0.5) / max(nb, 1)) / n_mark * (s[-1] or 1.0)
        mi = np.unique(np.clip(np.searchsorted(s, at), 0, n - 1))
        for ax, (col, ylab) in zip(axes.ravel(), qty):
            sc = 1e-3 if col.endswith("_N") else 1.0
            ys = np.asarray(br[col], float) * sc
            _plot_branch_line(ax, xs, ys, br["topology"], stable)
            ax.scatter(xs[mi], ys[mi], s=14, marker=BRANCH_MARKERS[k % len(BRANCH_MARKERS)],
                       c=[_topology_colour(str(br["topology"][i])) for i in mi], edgecolors="k", linewidths=0.4,
                       zorder=4)
            ax.annotate(lab, (xs[-1], ys[-1]), xytext=(4, 0), textcoords="offset points", fontsize=8,
                        va="center", ha="left", color="0.15")
            for sp in br.special:
                if sp.kind not in SPECIAL_MARKERS:
                    continue
                fi = _locate_special(br, sp, stable)
                px, py = _at(xs, fi), _at(ys, fi)
                mk, ms, face, _ = SPECIAL_MARKERS[sp.kind]
                ax.plot([px], [py], mk, color="k", ms=ms, mfc=face, mew=1.3, zorder=6)
                if sp.kind not in kinds_seen:
                    kinds_seen.append(sp.kind)
            ax.set_ylabel(ylab)
            ax.grid(True, lw=0.3, alpha=0.6)
    for ax in axes[1]:
        ax.set_xlabel(xlab)
    allx = np.concatenate([np.asarray(br[x], float) * (1e3 if x == "amp_m" else 1.0) for br in branches
                           if len(br)] or [np.zeros(1)])
    xlo, xhi = float(np.nanmin(allx)), float(np.nanmax(allx))
    span = (xhi - xlo) or 1.0
    for ax in axes.ravel():  # room on the right for the end labels
        ax.set_xlim(xlo - 0.02 * span, xhi + 0.09 * span)
    # the lock zone A <= 1 and the second axis
    lock_note = None
    if x == "A":
        for ax in axes.ravel():
            ax.axvspan(ax.get_xlim()[0], 1.0, color="0.93", zorder=0)
        if nb > 1:
            lock_note = "locked (A ≤ 1): z = η, the curves of\nall frequencies coincide"
        seen = []
        for br in branches:
            if br.parameter != "A" or len(br) == 0:
                continue
            f = float(np.median(br["freq_hz"]))
            r = _positive_ratio(br["amp_m"], br["A"]) * 1e3  # mm per unit A
            if not np.isfinite(r) or any(abs(f - g) < 1e-9 * f for g in seen):
                continue
            seen.append(f)
            for ax in axes[0]:
                sec = ax.secondary_xaxis(1.0 + 0.13 * (len(seen) - 1),
                                         functions=(lambda a, r=r: a * r, lambda e, r=r: e / r))
                sec.set_xlabel(rf"$\eta_0$ at {f:g} Hz (mm)", fontsize=8, labelpad=2)
                sec.tick_params(labelsize=7)
    elif x == "freq_hz":
        amps = [float(np.median(br["amp_m"])) for br in branches if br.parameter == "freq_hz" and len(br)]
        if len(amps) == 1 or (amps and np.ptp(amps) <= 1e-12 * max(amps)):
            br = next(b for b in branches if b.parameter == "freq_hz" and len(b))
            c = _positive_ratio(br["A"], np.asarray(br["freq_hz"], float) ** 2)  # A = c f^2
            if np.isfinite(c) and c > 0:
                f_lock = math.sqrt(1.0 / c)
                for ax in axes.ravel():
                    lo = ax.get_xlim()[0]
                    if f_lock > lo:
                        ax.axvspan(lo, f_lock, color="0.93", zorder=0)
                lock_note = f"locked (A ≤ 1 below {f_lock:.3g} Hz)"
                for ax in axes[0]:
                    sec = ax.secondary_xaxis("top", functions=(lambda f, c=c: c * np.square(f),
                                                               lambda a, c=c: np.sqrt(np.maximum(a, 0) / c)))
                    sec.set_xlabel(rf"$A$ at $\eta_0$ = {amps[0] * 1e3:.3g} mm", fontsize=8, labelpad=2)
                    sec.tick_params(labelsize=7)
    # where a branch unloads the wheel (dQ/Q0 >= 1) the model no longer applies: hatched
    unloading = False
    for br in branches:
        if len(br) == 0:
            continue
        try:
            flag = np.asarray(br["dq_over_q0"], float) >= 1.0
        except (KeyError, ValueError, TypeError):
            continue
        xs = np.asarray(br[x], float) * (1e3 if x == "amp_m" else 1.0)
        for a, b in _runs(list(flag)):
            if flag[a]:
                unloading = True
                for ax in axes.ravel():
                    ax.axvspan(xs[a], xs[b - 1], facecolor="none", edgecolor="tab:red", hatch="//", lw=0,
                               alpha=0.5, zorder=0)
    # legend beside the panels: branches, topology, stability, special points present
    handles = [Line2D([], [], color="0.4", ls="", marker=BRANCH_MARKERS[k % len(BRANCH_MARKERS)], mec="k",
                      mew=0.4, ms=5, label=lab) for k, lab in enumerate(labels)]
    if unloading:
        handles.append(Patch(facecolor="none", edgecolor="tab:red", hatch="//",
                             label="dQ/Q0 ≥ 1: the wheel unloads\n(outside the model)"))
    handles += [Patch(color=_topology_colour(t), label={"slip": "pure sliding"}.get(t, t))
                for t in ("locked", "stick-slip", "slip") if t in topo_seen]
    if any_stability:
        handles.append(Line2D([], [], color="k", ls="-", label="stable"))
        if any_unstable:
            handles.append(Line2D([], [], color="k", ls=UNSTABLE_STYLE, label="unstable"))
    else:
        handles.append(Line2D([], [], color="none", label="(stability not computed)"))
    for kind in SPECIAL_MARKERS:
        if kind in kinds_seen:
            mk, ms, face, name = SPECIAL_MARKERS[kind]
            handles.append(Line2D([], [], color="k", marker=mk, ms=ms * 0.8, mfc=face, ls="", label=name))
    if lock_note:
        handles.append(Patch(color="0.93", label=lock_note))
    fig.legend(handles=handles, loc="outside right center", fontsize=8, frameon=False)
    if title:
        model = _model_of(getattr(branches[0], "meta", None)) if branches else None
        fig.suptitle(_title_with_model(title, model), fontsize=11)
    return fig


def multiplier_figure(branch, x=None, title=None):
    """The Floquet multipliers along a branch.

    Left: ``|lambda|`` of each multiplier and their maximum versus the branch parameter
    (``A``, or frequency in Hz), with the stability limit ``|lambda| = 1`` and the
    unstable stretches shaded. Right: the multipliers in the complex plane with the unit
    circle, coloured by the parameter. Needs ``branch.floquet_multipliers`` (complex,
    shape (n_points, k)); ``max_abs_multiplier`` is drawn when present.
    """
    plt = _plt()
    n = len(branch)
    mult = _multipliers_of(branch, n)
    if mult is None:
        raise ValidationError("branch", "floquet_multipliers", "the branch carries no Floquet multipliers")
    x = x or branch.parameter
    xs = np.asarray(branch[x], float)
    xlab = {"A": LABEL_A, "freq_hz": LABEL_FREQ, "amp_m": LABEL_ETA0}.get(x, x)
    if x == "amp_m":
        xs = xs * 1e3
    mabs = _field(branch, "max_abs_multiplier")
    mabs = np.abs(mult).max(axis=1) if mabs is None else np.asarray(mabs, float)
    fig, (ax, axc) = plt.subplots(1, 2, figsize=(12.0, 5.0), layout="constrained",
                                  gridspec_kw=dict(width_ratios=[1.5, 1.0]))
    unst = mabs > 1.0
    for a, b in _runs(list(unst)):
        if unst[a]:
            lo = xs[a - 1] if a > 0 else xs[a]
            hi = xs[b] if b < n else xs[b - 1]
            ax.axvspan(min(lo, hi), max(lo, hi), color="tab:red", alpha=0.12, lw=0, zorder=0)
    if x == "A":
        ax.axvspan(min(0.0, np.nanmin(xs)), 1.0, color="0.93", zorder=0, label="locked (A ≤ 1)")
    cols = ("tab:blue", "tab:green", "tab:olive", "tab:cyan")
    for j in range(mult.shape[1]):
        ax.plot(xs, np.abs(mult[:, j]), ".", ms=3.5, color=cols[j % 4], label=rf"$|\lambda_{j + 1}|$")
    ax.plot(xs, mabs, "-", color="k", lw=0.9, label=r"max $|\lambda|$")
    ax.axhline(1.0, **LOCK_STYLE, label=r"$|\lambda| = 1$ (stability limit)")
    for sp in getattr(branch, "special", ()):
        if sp.kind in SPECIAL_MARKERS and sp.kind not in ("topology change", "breakaway"):
            fi = _locate_special(branch, sp, _stable_of(branch, n))
            mk, ms, face, name = SPECIAL_MARKERS[sp.kind]
            ax.plot([_at(xs, fi)], [1.0], mk, color="k", ms=ms, mfc=face, ls="", zorder=6, label=name)
    h, lab = ax.get_legend_handles_labels()
    uniq = dict(zip(lab, h))
    if np.any(unst):
        from matplotlib.patches import Patch

        uniq["unstable (max |λ| > 1)"] = Patch(color="tab:red", alpha=0.12)
    ax.legend(uniq.values(), uniq.keys(), fontsize=7, loc="upper left", bbox_to_anchor=(0.0, 1.0), framealpha=0.9)
    top = max(1.25, float(np.nanmax(np.abs(mult))) * 1.08) if np.any(np.isfinite(np.abs(mult))) else 1.25
    ax.set_ylim(0.0, top)
    ax.set_xlabel(xlab)
    ax.set_ylabel(r"multiplier modulus $|\lambda|$ (–)")
    ax.grid(True, lw=0.3, alpha=0.6)
    th = np.linspace(0, 2 * np.pi, 361)
    axc.plot(np.cos(th), np.sin(th), **LOCK_STYLE, label="unit circle")
    axc.axhline(0, color="0.5", lw=0.5)
    axc.axvline(0, color="0.5", lw=0.5)
    cc = np.repeat(xs[:, None], mult.shape[1], axis=1)
    sc = axc.scatter(mult.real.ravel(), mult.imag.ravel(), c=cc.ravel(), s=10, cmap="viridis", zorder=3)
    cb = fig.colorbar(sc, ax=axc, shrink=0.85)
    cb.set_label({"A": "A (–)", "freq_hz": "f (Hz)", "amp_m": r"$\eta_0$ (mm)"}.get(x, x))
    r = max(1.2, float(np.nanmax(np.abs(mult))) * 1.05) if mult.size else 1.2
    axc.set_xlim(-r, r)
    axc.set_ylim(-r, r)
    axc.set_aspect("equal")
    axc.set_xlabel(r"Re $\lambda$ (–)")
    axc.set_ylabel(r"Im $\lambda$ (–)")
    axc.legend(fontsize=7, loc="upper right")
    axc.grid(True, lw=0.3, alpha=0.6)
    model = _model_of(getattr(branch, "meta", None))
    where = ""
    if branch.parameter == "A" and n:
        where = f" at {float(np.median(branch['freq_hz'])):g} Hz"
    elif n:
        where = rf" at $\eta_0$ = {float(np.median(branch['amp_m'])) * 1e3:.3g} mm"
    fig.suptitle(title or f"{model_label(model) if model else 'branch'}{where}: Floquet multipliers", fontsize=11)
    return fig


# ----------------------------------------------------------------------------------
# cross-checks and the stick-slip map
# ----------------------------------------------------------------------------------
FLAG_COLOURS = {"valid": "#d9f0d3", "invalid": "tab:red", "inaccurate": "gold"}
FLAG_LABELS = {"valid": "valid", "invalid": "invalid (topology differs)", "inaccurate": "inaccurate (beyond tolerance)"}
OTHER_FLAG_COLOUR = "0.55"


def _flag_colour(flag):
    return FLAG_COLOURS.get(str(flag), OTHER_FLAG_COLOUR)


def _flag_spans(x, flags):
    """Contiguous spans (x0, x1, flag) of non-valid flags along a sorted ``x``."""
    x = np.asarray(x, float)
    spans = []
    i = 0
    while i < len(x):
        f = flags[i]
        if f == "valid":
            i += 1
            continue
        j = i
        while j + 1 < len(x) and flags[j + 1] == f:
            j += 1
        lo = 0.5 * (x[i - 1] + x[i]) if i > 0 else x[i]
        hi = 0.5 * (x[j] + x[j + 1]) if j + 1 < len(x) else x[j]
        spans.append((lo, hi, f))
        i = j + 1
    return spans


def _branch_description(cc) -> str:
    """Which branch a cross-check is of: '6 Hz, A = 0.25-5' or 'eta0 = 1 mm, 2-12 Hz'."""
    pts = cc.points
    if not pts:
        return "an empty branch"
    f = np.array([p.freq_hz for p in pts])
    a = np.array([p.amp_m for p in pts])
    A = np.array([p.A for p in pts])
    if cc.meta.get("branch_parameter") == "freq_hz":
        return rf"the $\eta_0$ = {np.median(a) * 1e3:.3g} mm branch, f = {f.min():.3g}-{f.max():.3g} Hz"
    return f"the {np.median(f):g} Hz branch, A = {A.min():.3g}-{A.max():.3g}"


def crosscheck_figure(checks, title=None):
    """Response curves of one or more cross-checked approximations against the exact
    time-domain points: rms/peak of z'' and dQ versus A (or frequency). Each
    approximation is a line (drawn over the exact points, which are open circles, so
    both show); the bottom rows show, per approximation, the ranges where it is
    ``valid`` (pale green), ``invalid`` (red) or ``inaccurate`` (yellow). The title
    names the branch, the legend only the approximations that have a value to draw."""
    plt = _plt()
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    fig = plt.figure(figsize=(12.0, 8.6), layout="constrained")
    gs = fig.add_gridspec(3, 2, height_ratios=[3, 3, 0.35 + 0.25 * len(checks)])
    axes = np.array([[fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[0, 1])],
                     [fig.add_subplot(gs[1, 0]), fig.add_subplot(gs[1, 1])]])
    bands = [fig.add_subplot(gs[2, 0], sharex=axes[1, 0]), fig.add_subplot(gs[2, 1], sharex=axes[1, 1])]
    qty = [("rms_acc_m_s2", r"rms $\ddot{z}$ (m/s²)", 1.0), ("peak_acc_m_s2", r"peak $|\ddot{z}|$ (m/s²)", 1.0),
           ("rms_dq_N", r"rms $\Delta Q$ (kN)", 1e-3), ("peak_dq_N", r"peak $|\Delta Q|$ (kN)", 1e-3)]
    styles = {"hb": ("tab:blue", "-", 1.4), "slip-only": ("tab:purple", (0, (1, 1.5)), 2.2),
              "describing": ("tab:green", "--", 1.4)}
    names = {"hb": "HB (events)", "slip-only": "HB slip-only", "describing": "describing function"}
    over_freq = checks[0].meta.get("branch_parameter") == "freq_hz"
    xlabel = LABEL_FREQ if over_freq else LABEL_A

    def xs(cc):
        return np.array([p.freq_hz for p in cc.points]) if over_freq else cc.A

    handles = []
    flags_seen = set()
    for k, cc in enumerate(checks):
        A = xs(cc)
        order = np.argsort(A)
        A = A[order]
        pts = [cc.points[i] for i in order]
        col, ls, lw = styles.get(cc.method, ("tab:gray", "-", 1.4))
        drawn = False
        for ax, (key, lab, sc) in zip(axes.ravel(), qty):
            v = np.array([p.values.get(key, np.nan) for p in pts], float) * sc
            drawn |= bool(np.any(np.isfinite(v)))
            ax.plot(A, v, ls=ls, color=col, lw=lw, zorder=4 + k)
            if k == 0:
                tv = np.array([p.td_values[key] for p in pts]) * sc
                ax.plot(A, tv, "o", color="k", ms=4.5, mfc="none", mew=0.8, zorder=3)
            ax.set_ylabel(lab)
            ax.grid(True, lw=0.3, alpha=0.6)
        if drawn:
            handles.append(Line2D([], [], ls=ls, color=col, lw=lw, label=names.get(cc.method, cc.method)))
        else:
            handles.append(Line2D([], [], color="none", label=f"{names.get(cc.method, cc.method)}: no value"))
        for bax in bands:
            if len(A):
                bax.barh(k, A[-1] - A[0], left=A[0], height=0.7, color=FLAG_COLOURS["valid"], lw=0)
            for lo, hi, f in _flag_spans(A, [p.flag for p in pts]):
                bax.barh(k, hi - lo, left=lo, height=0.7, color=_flag_colour(f), lw=0)
        flags_seen |= {str(p.flag) for p in pts}
    handles.insert(0, Line2D([], [], ls="", marker="o", color="k", mfc="none", ms=4.5, label="exact (time domain)"))
    for bax in bands:
        bax.set_yticks(range(len(checks)))
        bax.set_yticklabels([names.get(c.method, c.method) for c in checks], fontsize=7)
        bax.invert_yaxis()
        bax.set_xlabel(xlabel)
    lo = min(float(np.min(xs(c))) for c in checks if c.points)
    hi = max(float(np.max(xs(c))) for c in checks if c.points)
    for ax in list(axes.ravel()) + bands:
        ax.set_xlim(lo, hi)
    if not over_freq and lo < 1.0:
        for ax in axes.ravel():
            ax.axvspan(lo, 1.0, color="0.93", zorder=0)
    for ax in axes.ravel():
        ax.tick_params(labelbottom=False)
    for f in ("valid", "invalid", "inaccurate"):
        if f in flags_seen or f == "valid":
            handles.append(Patch(color=FLAG_COLOURS[f], label=FLAG_LABELS[f]))
    for f in sorted(flags_seen - set(FLAG_COLOURS)):
        handles.append(Patch(color=OTHER_FLAG_COLOUR, label=f))
    if not over_freq and lo < 1.0:
        handles.append(Patch(color="0.93", label="locked (A ≤ 1)"))
    fig.legend(handles=handles, loc="outside right center", fontsize=8, frameon=False)
    tol = checks[0].tolerances
    model = _model_of(checks[0].meta)
    who = f"{model_label(model)}: " if model else ""
    fig.suptitle(title or f"{who}cross-check of {_branch_description(checks[0])} against the exact time domain\n"
                 f"(tolerances: {tol.rel:g} relative, {tol.phase_rad:g} rad, stick fraction {tol.stick_fraction:g})",
                 fontsize=10)
    return fig


ATTRACTOR_COLOURS = {"locked": "0.80", "stick-slip": "tab:orange", "slip": "tab:blue",
                     "several attractors": "tab:green", "no periodic attractor": "0.15"}
SUBHARMONIC_COLOURS = ("#c9a0dc", "#9b59b6", "#6c3483", "#4a235a")


def _attractor_colour(cat: str):
    if cat in ATTRACTOR_COLOURS:
        return ATTRACTOR_COLOURS[cat]
    if cat.startswith("subharmonic"):
        try:
            k = int(cat.split()[-1])
        except ValueError:
            k = 2
        return SUBHARMONIC_COLOURS[min(max(k - 2, 0), len(SUBHARMONIC_COLOURS) - 1)]
    return "tab:pink"


def _topology_category(t) -> str:
    t = str(t)
    if t.startswith("stick-slip"):
        return "stick-slip"
    return t if t in ("locked", "slip") else "no steady state"


def _cell_edges(v):
    """Cell edges around grid values ``v``: midpoints, half a step beyond the ends."""
    v = np.asarray(v, float)
    if v.size == 1:
        return np.array([v[0] * 0.95, v[0] * 1.05])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate(([v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]))


def _column_edges(A, cats, no_stick_A):
    """A-edges of the cells of one frequency column, with each edge between two regimes
    on the boundary that is known there: ``A = 1`` between locked and moving cells (exact
    breakaway), the computed no-stick amplitude between stick-slip and pure sliding;
    elsewhere the midpoint between the samples."""
    e = _cell_edges(A)
    e[0] = max(e[0], 0.0)
    for i in range(len(A) - 1):
        a, b = cats[i], cats[i + 1]
        if (a == "locked") != (b == "locked") and min(A[i], A[i + 1]) <= 1.0 < max(A[i], A[i + 1]):
            e[i + 1] = 1.0
        elif {a, b} == {"stick-slip", "slip"} and np.isfinite(no_stick_A) and A[i] < no_stick_A < A[i + 1]:
            e[i + 1] = no_stick_A
    return e


def _draw_categories(ax, fe, A, cats_grid, colour_of, col_edges):
    """Fill the cells of a (len(A), len(f)) grid of categories, column by column."""
    from matplotlib.colors import ListedColormap

    present = sorted({str(c) for c in np.ravel(cats_grid)})
    idx = {c: i for i, c in enumerate(present)}
    cmap = ListedColormap([colour_of(c) for c in present])
    for j in range(cats_grid.shape[1]):
        code = np.array([[idx[str(c)]] for c in cats_grid[:, j]], float)
        ax.pcolormesh(fe[j:j + 2], col_edges[j], code, cmap=cmap, vmin=-0.5, vmax=len(present) - 0.5,
                      shading="flat", edgecolors="face", linewidth=0.0)
    return present


def map_figure(smap, title=None):
    """The stick-slip map over (frequency, A).

    Panels: the exact topology of the periodic steady state; what the motion settles on
    from rest (when the map carries ``attractor``, an array of str shaped like the grid:
    "locked", "stick-slip", "slip", "subharmonic k", "several attractors", "no periodic
    attractor"); one panel per approximation coloured by its verdict (valid, inaccurate,
    invalid). Every panel carries the breakaway line ``A = 1`` and the no-stick boundary
    (closed form line, computed points). Cells end on those boundaries where they are
    known (:func:`_column_edges`), so no locked cell is drawn above ``A = 1``.
    """
    plt = _plt()
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    methods = list(smap.flags)
    f, A = np.asarray(smap.freq_hz, float), np.asarray(smap.A, float)
    topo = np.vectorize(_topology_category, otypes=[object])(np.asarray(smap.td_topology, dtype=object))
    attractor = getattr(smap, "attractor", None)
    if attractor is not None:
        attractor = np.asarray(attractor, dtype=object)
        if attractor.shape != topo.shape:
            attractor = None
    panels = [("exact periodic steady state (time domain)", "topology")]
    if attractor is not None:
        panels.append(("from rest: what the motion settles on", "attractor"))
    panels += [(f"validity: {m}", m) for m in methods]
    n = len(panels)
    ncol = 2 if n > 1 else 1
    legend_slot = n % 2 == 1 and n > 1  # the empty last cell holds the legend
    nrow = int(np.ceil((n + (1 if legend_slot else 0)) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(5.6 * ncol, 3.9 * nrow + 0.6), squeeze=False, sharex=True,
                             sharey=True, layout="constrained")
    fe = _cell_edges(f)
    col_edges = [_column_edges(A, list(topo[:, j]), float(smap.no_stick_computed_A[j])) for j in range(f.size)]
    seen = {"topology": set(), "attractor": set(), "flag": set()}
    for ax, (name, what) in zip(axes.ravel(), panels):
        if what == "topology":
            seen["topology"] |= set(_draw_categories(ax, fe, A, topo, lambda c: ATTRACTOR_COLOURS.get(
                c, "white"), col_edges))
        elif what == "attractor":
            seen["attractor"] |= set(_draw_categories(ax, fe, A, attractor, _attractor_colour, col_edges))
        else:
            seen["flag"] |= set(_draw_categories(ax, fe, A, np.asarray(smap.flags[what], dtype=object),
                                                 _flag_colour, col_edges))
        ax.axhline(1.0, color="k", lw=1.2, ls="--")
        ok = np.isfinite(smap.no_stick_closed_form_A)
        ax.plot(f[ok], smap.no_stick_closed_form_A[ok], "-", color="k", lw=1.4)
        okc = np.isfinite(smap.no_stick_computed_A)
        ax.plot(f[okc], smap.no_stick_computed_A[okc], "o", color="w", mec="k", ms=4)
        ax.set_title(name, fontsize=9)
        ax.set_xlim(fe[0], fe[-1])
        ax.set_ylim(col_edges[0][0], max(e[-1] for e in col_edges))
    for ax in axes.ravel()[:n]:
        ax.set_xlabel(LABEL_FREQ)
        ax.tick_params(labelbottom=True)
    for ax in axes[:, 0]:
        ax.set_ylabel(r"$A = M\omega^2\eta_0/(\mu_s N)$ (–)")
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    names = {"slip": "pure sliding", "no steady state": "no steady state (not converged)"}
    handles = [Patch(color=ATTRACTOR_COLOURS.get(c, "white"), ec="0.5", lw=0.5, label=names.get(c, c))
               for c in ("locked", "stick-slip", "slip", "no steady state") if c in seen["topology"]]
    if attractor is not None:
        extra = sorted(seen["attractor"] - {"locked", "stick-slip", "slip"})
        handles += [Patch(color=_attractor_colour(c), label=f"from rest: {c}") for c in extra]
    handles += [Patch(color=_flag_colour(c), label=FLAG_LABELS.get(c, c))
                for c in ["valid", "inaccurate", "invalid"] + sorted(seen["flag"] - set(FLAG_COLOURS))
                if c in seen["flag"]]
    handles += [Line2D([], [], color="k", ls="--", label="breakaway A = 1"),
                Line2D([], [], color="k", label="no-stick boundary (closed form)"),
                Line2D([], [], color="w", marker="o", mec="k", ls="", label="no-stick boundary (computed)")]
    if legend_slot:
        lax = axes.ravel()[n]
        lax.legend(handles=handles, loc="center", fontsize=8, frameon=False)
    else:
        fig.legend(handles=handles, loc="outside lower center", ncol=4, fontsize=8, frameon=False)
    model = _model_of(getattr(smap, "meta", None))
    fig.suptitle(_title_with_model(title, model) or
                 f"{model_label(model) + ': ' if model else ''}stick-slip map and validity of the approximations",
                 fontsize=11)
    return fig


# ----------------------------------------------------------------------------------
# multi-DOF structures
# ----------------------------------------------------------------------------------
#: One colour per friction contact (its stick phases, its force), in contact order.
CONTACT_COLOURS = ("tab:orange", "tab:green", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan")
#: Shading of a parameter range where a contact sticks part of the period / is locked.
STICK_SLIP_ALPHA, LOCKED_ALPHA = 0.12, 0.35
#: Most DOF panels a structure figure draws by default.
MAX_DOF_PANELS = 6


def _contact_colour(j: int) -> str:
    return CONTACT_COLOURS[j % len(CONTACT_COLOURS)]


def _dof_unit(name: str) -> str:
    from .structure.signals import dof_unit

    return dof_unit(name)


def _default_dofs(structure) -> list:
    """The DOFs of interest: all of them up to :data:`MAX_DOF_PANELS`, else the primary
    DOF and those the contacts act on."""
    n = structure.n_dofs
    if n <= MAX_DOF_PANELS:
        return list(range(n))
    touched = [i for i in range(n) if np.any(np.asarray(structure.W)[i] != 0)]
    out = [structure.primary_dof] + [i for i in touched if i != structure.primary_dof]
    return out[:MAX_DOF_PANELS]


def _dof_indices(structure, dofs) -> list:
    if dofs is None:
        return _default_dofs(structure)
    out = []
    for d in dofs:
        if isinstance(d, str):
            if d not in structure.dofs:
                raise ValidationError("dofs", d, f"unknown DOF; known: {', '.join(structure.dofs)}")
            out.append(structure.dofs.index(d))
        else:
            out.append(int(d))
    return out


def structure_orbit(sol, t):
    """The orbit of an N-DOF periodic solution at times ``t`` (s), per DOF and contact.

    ``x`` and ``f`` come from the solver's own ``detail.evaluate`` when it gives them
    (the exact trajectory of a shooting solution, the DLFT's sampled contact forces),
    else from the harmonics in ``sol.response``; the acceleration ``x''`` from ``detail``
    when it gives one (key ``a`` or ``xddot``; ``v`` or ``xdot`` for ``x'``), else from
    the equation of motion ``M x'' = p(t) - C x' - K x - W f``
    (assembled matrices), which keeps the jumps of the friction force that a truncated
    series of ``x''`` would smear. Returns ``dict(x, acc, f)``: ``x`` (len(t), n) in m
    (rad), ``acc`` the absolute acceleration ``x'' + r eta''`` (len(t), n), ``f`` (len(t), m) in N.
    """
    from . import fourier
    from .structure.signals import absolute_acceleration, as_samples

    s, resp = sol.model, sol.response
    t = np.atleast_1d(np.asarray(t, dtype=float))
    nt, n, m = t.size, s.n_dofs, s.n_contacts
    w = sol.omega_base
    ev = {}
    if sol.detail is not None and hasattr(sol.detail, "evaluate"):
        try:
            ev = sol.detail.evaluate(t)
        except Exception:  # noqa: BLE001 - a detail without a usable evaluate: the harmonics serve
            ev = {}

    def get(keys, width):  # the first of the solvers' names for a signal that fits
        for key in keys:
            try:
                return as_samples(ev[key], nt, width, key)
            except (KeyError, ValueError, TypeError):
                continue
        return None

    def series(harmonics, derivative=0):  # (len(t), k) from k series of the convention of hbfric.fourier
        return np.column_stack([fourier.evaluate(h, w, t, derivative) for h in harmonics])

    X = [d.x_harmonics for d in resp.dofs]
    x = get(("x",), n)
    if x is None:
        x = series(X)
    f = get(("f",), m)
    if f is None:
        f = series([c.f_harmonics for c in resp.contacts])
    a = get(("a", "xddot"), n)
    if a is None:
        v = get(("v", "xdot"), n)
        if v is None:
            v = series(X, 1)
        fo = s.forcing(sol.track)
        p = fo.signal(fo.omegas, fo.P, t)
        rhs = p - v @ np.asarray(s.damping).T - x @ np.asarray(s.stiffness).T - f @ np.asarray(s.W).T
        a = np.linalg.solve(np.asarray(s.M), rhs.T).T
    return {"x": x, "acc": absolute_acceleration(s, sol.track, t, a), "f": f}


def _shade_contact_sticks(axes, sol, t0, t1, legend_ax=None):
    """Shade each contact's stick intervals (phases -> times over ``[t0, t1]``), one
    colour per contact, on every axis of ``axes``: with several contacts each has its
    own horizontal band of the panel (contact ``j`` of ``m`` the ``j``-th ``1/m`` from
    the top), so overlapping sticks stay apart. Returns the legend handles."""
    from matplotlib.patches import Patch

    w = sol.omega_base
    handles = []
    m = len(sol.response.contacts)
    for j, c in enumerate(sol.response.contacts):
        band = (1.0 - (j + 1) / m, 1.0 - j / m)
        col = _contact_colour(j)
        spans = []
        for a, b in np.asarray(c.stick_intervals, float).reshape(-1, 2):
            for k in range(-1, 2):  # an interval that wraps past the period shows at both ends
                lo, hi = (a + k * TWO_PI_) / w, (b + k * TWO_PI_) / w
                if hi > t0 and lo < t1:
                    spans.append((max(lo, t0), min(hi, t1)))
        if c.topology.locked:
            spans = [(t0, t1)]
        for ax in axes:
            for lo, hi in spans:
                ax.axvspan(lo, hi, ymin=band[0], ymax=band[1], color=col, alpha=0.22, lw=0, zorder=0)
        label = f"stick: {c.name}" + (" (locked)" if c.topology.locked else "" if spans else " (never)")
        handles.append(Patch(facecolor=col, alpha=0.35, label=label))
    return handles


TWO_PI_ = 2.0 * math.pi


def structure_period_figure(sol, dofs=None, quantity="acc", exact=None, title=None, n_samples=2000):
    """One orbit period of an N-DOF periodic solution: one panel per DOF of interest
    (absolute acceleration ``x'' + r eta''`` in m/s², or displacement in mm; rad/s² and
    mrad for a pitch DOF) and one of the contact forces (kN), each contact's stick
    phases shaded in its own colour in every panel.

    Parameters
    ----------
    sol : PeriodicSolution
        With ``response`` (any N-DOF solver).
    dofs : sequence of str or int, optional
        The DOFs to draw (default: all, or the primary and the contacted ones beyond
        :data:`MAX_DOF_PANELS`).
    quantity : {"acc", "x"}
    exact : PeriodicSolution, optional
        A reference orbit of the same structure and track (e.g. the exact shooting
        solution under a harmonic balance), drawn thin black underneath.
    """
    plt = _plt()
    from matplotlib.lines import Line2D

    if getattr(sol, "response", None) is None:
        raise ValidationError("sol", type(sol).__name__, "must be a multi-DOF solution (with a response)")
    if quantity not in ("acc", "x"):
        raise ValidationError("quantity", quantity, "must be 'acc' or 'x'")
    s = sol.model
    idx = _dof_indices(s, dofs)
    T = sol.period
    t = np.linspace(0.0, T, n_samples)
    orb = structure_orbit(sol, t)
    ref = structure_orbit(exact, t) if exact is not None else None
    key = "acc" if quantity == "acc" else "x"
    fig, axes = plt.subplots(len(idx) + 1, 1, figsize=(8.5, 1.9 * (len(idx) + 1) + 0.8), sharex=True,
                             constrained_layout=True)
    axes = np.atleast_1d(axes)
    label = _solution_label(sol)
    for ax, i in zip(axes, idx):
        name = s.dofs[i]
        rot = _dof_unit(name) == "rad"
        if quantity == "acc":
            scale, unit, what = 1.0, "rad/s²" if rot else "m/s²", "ang. acc." if rot else "abs. acc."
        else:
            scale, unit, what = 1e3, "mrad" if rot else "mm", "rotation" if rot else "displacement"
        if ref is not None:
            ax.plot(t, ref[key][:, i] * scale, color="k", lw=2.4, alpha=0.35, label=_solution_label(exact))
        ax.plot(t, orb[key][:, i] * scale, color="tab:blue", lw=1.2, label=label)
        ax.set_ylabel(f"{name}\n{what} ({unit})")
        ax.axhline(0.0, color="0.6", lw=0.5)
    axf = axes[-1]
    for j, c in enumerate(s.contacts):
        col = _contact_colour(j)
        if ref is not None:
            axf.plot(t, ref["f"][:, j] * 1e-3, color="k", lw=2.4, alpha=0.35)
        axf.plot(t, orb["f"][:, j] * 1e-3, color=col, lw=1.3)
        for sgn in (1, -1):
            axf.axhline(sgn * c.static_friction * 1e-3, color=col, lw=0.8, ls=":")
    axf.set_ylabel("contact force\n$f$ (kN)")
    axf.set_xlabel(f"{LABEL_TIME} over one period ({T * 1e3:.4g} ms)")
    axf.set_xlim(0.0, T)
    handles = _shade_contact_sticks(axes, sol, 0.0, T)
    lines = [Line2D([], [], color="tab:blue", lw=1.2, label=label)]
    if ref is not None:
        lines.append(Line2D([], [], color="k", lw=2.4, alpha=0.35, label=_solution_label(exact)))
    lines.append(Line2D([], [], color="0.3", lw=0.8, ls=":", label=r"$\pm\mu_s N$ of each contact"))
    fig.legend(handles=lines + handles, loc="outside lower center", ncol=min(4, len(lines) + len(handles)),
               fontsize=8, frameon=False)
    fig.suptitle(title or f"{s.name}: one period at {sol.freq_hz:g} Hz, η0 = {sol.amp_m * 1e6:.4g} µm "
                          f"(A = {sol.A:.3f})", fontsize=10)
    return fig


def _solution_label(sol) -> str:
    if sol is None:
        return ""
    if str(sol.method) in ("events", "dlft"):
        return _hb_label(sol)
    return f"exact ({sol.method})"


def structure_time_history_figure(structure, columns, dofs=None, title=None):
    """A time history of a structure (the named columns of ``hbfric simulate --model``:
    ``t_s``, ``acc_m_s2[dof]``, ``f_N[contact]``, ``phase[contact]``): one panel per DOF
    of interest (absolute acceleration), one of the contact forces, stick phases of each
    contact shaded in its colour."""
    plt = _plt()
    from matplotlib.patches import Patch

    idx = _dof_indices(structure, dofs)
    t = np.asarray(columns["t_s"], float)
    fig, axes = plt.subplots(len(idx) + 1, 1, figsize=(8.5, 1.9 * (len(idx) + 1) + 0.8), sharex=True,
                             constrained_layout=True)
    axes = np.atleast_1d(axes)
    for ax, i in zip(axes, idx):
        name = structure.dofs[i]
        u = _dof_unit(name)
        ax.plot(t, np.asarray(columns[f"acc_{u}_s2[{name}]"], float), color="tab:blue", lw=0.9)
        ax.set_ylabel(f"{name}\n" + ("ang. acc. (rad/s²)" if u == "rad" else "abs. acc. (m/s²)"))
    axf = axes[-1]
    handles = []
    for j, c in enumerate(structure.contacts):
        col = _contact_colour(j)
        axf.plot(t, np.asarray(columns[f"f_N[{c.name}]"], float) * 1e-3, color=col, lw=0.9)
        ph = columns.get(f"phase[{c.name}]")
        m = structure.n_contacts
        if ph is not None:
            st = np.array([p == "stick" for p in ph])
            edges = np.flatnonzero(np.diff(np.r_[0, st.astype(int), 0]))
            for a, b in zip(edges[::2], edges[1::2]):
                for ax in axes:  # contact j's band of the panel, as in structure_period_figure
                    ax.axvspan(t[a], t[min(b, len(t) - 1)], ymin=1.0 - (j + 1) / m, ymax=1.0 - j / m, color=col,
                               alpha=0.22, lw=0, zorder=0)
        handles.append(Patch(facecolor=col, alpha=0.35, label=f"stick: {c.name}"))
    axf.set_ylabel("contact force\n$f$ (kN)")
    axf.set_xlabel(LABEL_TIME)
    axf.set_xlim(t[0], t[-1])
    fig.legend(handles=handles, loc="outside lower center", ncol=min(4, len(handles)), fontsize=8, frameon=False)
    fig.suptitle(title or f"{structure.name}: time history", fontsize=10)
    return fig


def _columns_of(branch, x):
    """The columns of a branch (``.columns``) or of a sequence of N-DOF solutions
    (their ``row()``), as arrays by name."""
    if hasattr(branch, "columns"):
        cols = {k: np.asarray(v) for k, v in branch.columns.items()}
        model = (getattr(branch, "meta", None) or {}).get("model")
        if not any(k.endswith("]") for k in cols) and isinstance(model, dict) and model.get("dofs"):
            # a branch without named columns: its primary members only (the primary DOF's
            # acceleration, the first contact's stick fraction)
            dof = model["dofs"][int(model.get("primary_dof", 0))]
            for q in ("rms_acc_m_s2", "peak_acc_m_s2"):
                if q in cols:
                    cols[f"{q}[{dof}]"] = cols[q]
            if model.get("contacts") and "stick_fraction" in cols:
                cols[f"stick_fraction[{model['contacts'][0]['name']}]"] = cols["stick_fraction"]
        return cols
    rows = [sol.row() for sol in branch]
    out = {}
    for k in (list(rows[0]) if rows else []):
        vals = [r.get(k) for r in rows]
        numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals)
        out[k] = np.asarray(vals, dtype=float if numeric else object)
    return out


_QUANTITY_LABELS = {
    "rms_acc_m_s2": ("rms acc.", "m/s²", "rad/s²"),
    "peak_acc_m_s2": ("peak acc.", "m/s²", "rad/s²"),
    "x1_amplitude": ("first-harmonic amplitude", "mm", "mrad"),
    "peak_x": ("peak displacement", "mm", "mrad"),
}


def structure_response_figure(branches, labels=None, x="A", quantity="rms_acc_m_s2", dofs=None, exact=None,
                              title=None):
    """Response curves of an N-DOF structure: one panel per DOF of interest
    (``quantity[dof]`` against ``x``) and one of each contact's stick fraction;
    where a contact sticks (0 < stick fraction) its colour shades the parameter range in
    every panel. Stable parts solid, unstable dashed, stability not computed dotted.

    Parameters
    ----------
    branches : sequence
        Each a branch with named columns (``rms_acc_m_s2[carbody]``, ...,
        ``stick_fraction[lenoir]``, ``stable``) or a sequence of N-DOF
        :class:`~hbfric.solution.PeriodicSolution` (a sweep).
    x : {"A", "freq_hz", "amp_m"}
    quantity : {"rms_acc_m_s2", "peak_acc_m_s2", "x1_amplitude", "peak_x"}
    exact : sequence of PeriodicSolution, optional
        Reference solutions (e.g. exact shooting at some points), drawn as black circles.
    """
    plt = _plt()
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    if x not in ("A", "freq_hz", "amp_m"):
        raise ValidationError("x", x, "must be 'A', 'freq_hz' or 'amp_m'")
    if quantity not in _QUANTITY_LABELS:
        raise ValidationError("quantity", quantity, f"must be one of {', '.join(_QUANTITY_LABELS)}")
    cols = [_columns_of(b, x) for b in branches]
    labels = list(labels) if labels is not None else [f"branch {i + 1}" for i in range(len(cols))]
    dof_names = [k[len(quantity) + 1:-1] for k in cols[0] if k.startswith(f"{quantity}[")]
    contact_names = [k[len("stick_fraction["):-1] for k in cols[0] if k.startswith("stick_fraction[")]
    if dofs is not None:
        for d in dofs:
            if d not in dof_names:
                raise ValidationError("dofs", d, f"unknown DOF; known: {', '.join(dof_names)}")
        dof_names = list(dofs)
    elif len(dof_names) > MAX_DOF_PANELS:
        dof_names = dof_names[:MAX_DOF_PANELS]
    if not dof_names:
        raise ValidationError("branches", quantity, "have no per-DOF columns (not an N-DOF branch)")
    fig, axes = plt.subplots(len(dof_names) + 1, 1, figsize=(8.5, 2.0 * (len(dof_names) + 1) + 0.9), sharex=True,
                             constrained_layout=True)
    axes = np.atleast_1d(axes)
    what, unit_m, unit_r = _QUANTITY_LABELS[quantity]
    scale_disp = 1e3 if quantity in ("x1_amplitude", "peak_x") else 1.0
    seen_styles, shaded = set(), set()
    for bi, (c, lab) in enumerate(zip(cols, labels)):
        xv = np.asarray(c[x], float)
        stable = c.get("stable")
        stable = list(stable) if stable is not None else [None] * len(xv)
        if "max_abs_multiplier" in c:  # a branch marks a point without Floquet analysis by NaN there
            mam = [v for v in c["max_abs_multiplier"]]
            stable = [None if (m is None or (isinstance(m, float) and math.isnan(m))) else v
                      for v, m in zip(stable, mam)]
        st = ["unknown" if v is None else ("stable" if bool(v) else "unstable") for v in stable]
        colour = f"C{bi % 10}" if bi else "tab:blue"
        for ax, d in zip(axes, dof_names):
            y = np.asarray(c[f"{quantity}[{d}]"], float) * scale_disp
            for a, b in _runs(st):
                j0 = a - 1 if a > 0 else a
                ls = {"stable": "-", "unstable": UNSTABLE_STYLE, "unknown": ":"}[st[a]]
                seen_styles.add(st[a])
                ax.plot(xv[j0:b], y[j0:b], color=colour, lw=1.6, ls=ls)
            ax.plot(xv, y, ls="none", marker=".", ms=3, color=colour)
        for j, cn in enumerate(contact_names):
            sf = np.asarray(c[f"stick_fraction[{cn}]"], float)
            axes[-1].plot(xv, sf, color=_contact_colour(j), lw=1.4, marker=".", ms=3)
            # light where the contact sticks part of the period, dark where it is locked
            for sticks, alpha in ((sf > 0) & (sf < 1.0 - 1e-12), STICK_SLIP_ALPHA), (sf >= 1.0 - 1e-12, LOCKED_ALPHA):
                edges = np.flatnonzero(np.diff(np.r_[0, sticks.astype(int), 0]))
                for a, b in zip(edges[::2], edges[1::2]):
                    lo = 0.5 * (xv[a - 1] + xv[a]) if a > 0 else xv[a]
                    hi = 0.5 * (xv[b - 1] + xv[b]) if b < len(xv) else xv[b - 1]
                    shaded.add((j, alpha))
                    for ax in axes:
                        ax.axvspan(lo, hi, color=_contact_colour(j), alpha=alpha, lw=0, zorder=0)
    if exact:
        for ax, d in zip(axes, dof_names):
            xs = [getattr(e, x) for e in exact]
            ys = [getattr(e.response.dof(d), {"rms_acc_m_s2": "rms_acc", "peak_acc_m_s2": "peak_acc"}.get(
                quantity, quantity)) * scale_disp for e in exact]
            ax.plot(xs, ys, ls="none", marker="o", mfc="none", mec="k", ms=6, mew=1.0)
        for j, cn in enumerate(contact_names):
            axes[-1].plot([getattr(e, x) for e in exact], [e.response.contact(cn).stick_fraction for e in exact],
                          ls="none", marker="o", mfc="none", mec="k", ms=6, mew=1.0)
    for ax, d in zip(axes, dof_names):
        ax.set_ylabel(f"{d}\n{what} ({unit_r if _dof_unit(d) == 'rad' else unit_m})")
        ax.set_ylim(bottom=0.0)
    axes[-1].set_ylabel("stick fraction\nper contact (–)")
    axes[-1].set_ylim(-0.03, 1.03)
    axes[-1].set_xlabel({"A": LABEL_A, "freq_hz": LABEL_FREQ, "amp_m": r"track amplitude $\eta_0$ (m)"}[x])
    handles = [Line2D([], [], color=(f"C{i % 10}" if i else "tab:blue"), lw=1.6, label=lab)
               for i, lab in enumerate(labels)] if len(labels) > 1 else []
    style_names = {"stable": ("-", "stable"), "unstable": (UNSTABLE_STYLE, "unstable"),
                   "unknown": (":", "stability not computed")}
    handles += [Line2D([], [], color="0.3", lw=1.6, ls=style_names[k][0], label=style_names[k][1])
                for k in ("stable", "unstable", "unknown") if k in seen_styles]
    if exact:
        handles.append(Line2D([], [], ls="none", marker="o", mfc="none", mec="k", label=_solution_label(exact[0])))
    for j, cn in enumerate(contact_names):
        handles.append(Line2D([], [], color=_contact_colour(j), lw=1.4, label=f"stick fraction: {cn}"))
        for alpha, what in ((STICK_SLIP_ALPHA, "stick-slip"), (LOCKED_ALPHA, "locked")):
            if (j, alpha) in shaded:
                handles.append(Patch(facecolor=_contact_colour(j), alpha=alpha, label=f"{cn}: {what}"))
    fig.legend(handles=handles, loc="outside lower center", ncol=min(3, len(handles)), fontsize=8, frameon=False)
    if title:
        fig.suptitle(title, fontsize=10)
    return fig

"""Reproduction of the seed paper's figures (Figs. 3-7) on the Y25 empty wagon.

This module owns the *cases* of the paper (initial conditions, track, time span) and
turns each into a figure in the paper's style: ``u`` versus ``t`` with the lock zone
``+-z_l`` dashed and the stick phases shaded; for the forced cases also the
suspended-mass acceleration and the contact force. Figure 8 (response curves versus
the non-dimensional amplitude at 6 and 9 Hz, rms and peak) comes from the
continuation of the harmonic balance (:func:`fig8_branches`).

Cases (reading notes' numbering of the claims):

========  ===============================================  ==============================
figure    case                                             the paper says
========  ===============================================  ==============================
fig3      free vibration from ``u0 = 14 z_l``, at rest      stops after 8 half periods
fig4      free, with 90 Hz dither of 10 um                  decay turns exponential-like,
                                                           never stops
fig5      free, with 90 Hz dither of 1.75 um                the lock zone stops it
fig6      6 Hz, ``eta0 = 566 um``, from rest                two stick/slip sequences
                                                           per period
fig7      6 Hz, ``eta0 = 841 um``, from rest                no stick sequences
========  ===============================================  ==============================
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .files import ensure_dir
from .model import Oscillator, Track, preset
from .plotting import save, time_history_figure
from .timedomain import Trajectory, simulate


@dataclass(frozen=True)
class PaperCase:
    """One figure of the paper: the track, the initial state and the span shown."""

    name: str
    title: str
    track: Track
    u0_lock_zones: float
    duration_s: float
    quantities: tuple
    zoom: tuple | None = None
    detail: tuple | None = None


def paper_cases() -> tuple[PaperCase, ...]:
    """The cases of Figs. 3-7 (see the module docstring)."""
    return (
        PaperCase("fig3", r"Fig. 3: free vibration from $u_0 = 14 z_l$", Track.flat(), 14.0, 2.0, ("u",)),
        PaperCase(
            "fig4",
            "Fig. 4: free vibration with 90 Hz dither, 10 µm",
            Track.harmonic(dither_amp_m=10e-6, dither_freq_hz=90.0),
            14.0,
            4.0,
            ("u",),
            (1.4, 4.0),
        ),
        PaperCase(
            "fig5",
            "Fig. 5: free vibration with 90 Hz dither, 1.75 µm",
            Track.harmonic(dither_amp_m=1.75e-6, dither_freq_hz=90.0),
            14.0,
            12.0,
            ("u",),
            (1.4, 12.0),
            (4.0, 4.1),
        ),
        PaperCase(
            "fig6",
            r"Fig. 6: forced vibration, $\eta_0$ = 566 µm, 6 Hz",
            Track.harmonic(566e-6, 6.0),
            0.0,
            1.0,
            ("u", "acc", "dq"),
        ),
        PaperCase(
            "fig7",
            r"Fig. 7: forced vibration, $\eta_0$ = 841 µm, 6 Hz",
            Track.harmonic(841e-6, 6.0),
            0.0,
            1.0,
            ("u", "acc", "dq"),
        ),
    )


def run_case(case: PaperCase, model: Oscillator | None = None) -> Trajectory:
    """The exact trajectory of one case (default model: the ``y25-empty`` preset)."""
    m = model or preset("y25-empty")
    return simulate(m, case.track, case.duration_s, u0=case.u0_lock_zones * m.lock_zone)


def fig8_branches(model: Oscillator | None = None, A_to: float = 5.0):
    """The two branches of Fig. 8: ``A`` from 0 to ``A_to`` at 6 Hz and at 9 Hz."""
    from .continuation import continue_amplitude

    m = model or preset("y25-empty")
    return [continue_amplitude(m, f, 0.0, A_to) for f in (6.0, 9.0)]


def make_figures(out_dir, model: Oscillator | None = None, fmt: str = "png", progress=None) -> dict:
    """Write Figs. 3-8 into ``out_dir`` (created if needed); return ``{name: path}``."""
    out = ensure_dir(out_dir)
    m = model or preset("y25-empty")
    paths = {}
    for case in paper_cases():
        traj = run_case(case, m)
        title = case.title
        if traj.stopped:
            title += f"  (stops at t = {traj.stop_time:.3f} s)"
        fig = time_history_figure(traj, quantities=case.quantities, title=title, zoom=case.zoom,
                                  detail=case.detail)
        paths[case.name] = save(fig, Path(out) / f"{case.name}.{fmt}")
        if progress:
            progress(case.name)
    from .plotting import response_figure

    b6, b9 = fig8_branches(m)
    fig = response_figure([b6, b9], ["6 Hz", "9 Hz"],
                          title=r"Fig. 8: suspended-mass acceleration $\ddot{z}$ and contact force $\Delta Q$ "
                                r"vs $A$ (rms and peak)")
    paths["fig8"] = save(fig, Path(out) / f"fig8.{fmt}")
    if progress:
        progress("fig8")
    return paths

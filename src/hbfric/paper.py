"""The seed paper's figure cases (Figs. 3-8 on the Y25 empty wagon), as data, and the
function that runs them into figures.

This is an application of the package, not part of its core: it imports only public
names (the time domain, the continuation, the figures, the result files) and nothing in
the package imports it. Each case is a frozen record -- the track, the initial state and
the span shown for a time history (:class:`PaperCase`, Figs. 3-7), the frequencies and
the ``A`` range for the response curves (:class:`ResponseCase`, Fig. 8) -- so a study of
the paper's claims (``tests/paper/``) and the figures read the same numbers.
:func:`make_figures` draws them in the paper's style: ``u`` versus ``t`` with the lock
zone ``+-z_l`` dashed and the stick phases shaded, for the forced cases also the
suspended-mass acceleration and the contact force; Fig. 8 as rms and peak of ``z''``
and ``dQ`` versus ``A`` from the continuation of the harmonic balance.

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
fig8      6 and 9 Hz, ``A`` from 0 to 5 (response curves)   dQ higher at 9 Hz
========  ===============================================  ==============================
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from .continuation import Branch, ContinuationOptions, continue_amplitude
from .io import ensure_dir
from .model import Oscillator, Track, preset
from .plotting import response_figure, save, time_history_figure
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


@dataclass(frozen=True)
class ResponseCase:
    """The response-curve figure: amplitude branches over ``A`` at each frequency."""

    name: str
    title: str
    freqs_hz: tuple
    A_from: float
    A_to: float


#: The paper's model.
PAPER_MODEL = "y25-empty"

FIG8 = ResponseCase("fig8", r"Fig. 8: suspended-mass acceleration $\ddot{z}$ and contact force $\Delta Q$ "
                            r"vs $A$ (rms and peak)", (6.0, 9.0), 0.0, 5.0)


def paper_cases() -> tuple[PaperCase, ...]:
    """The time-history cases of Figs. 3-7 (see the module docstring)."""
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
    """The exact trajectory of one case (default model: :data:`PAPER_MODEL`)."""
    m = model or preset(PAPER_MODEL)
    return simulate(m, case.track, case.duration_s, u0=case.u0_lock_zones * m.lock_zone)


def run_response_case(case: ResponseCase = FIG8, model: Oscillator | None = None,
                      options: ContinuationOptions | None = None) -> list[Branch]:
    """The branches of a response case, one per frequency, over ``A`` from
    ``case.A_from`` to ``case.A_to`` (default model: :data:`PAPER_MODEL`)."""
    m = model or preset(PAPER_MODEL)
    return [continue_amplitude(m, f, case.A_from, case.A_to, options) for f in case.freqs_hz]


def fig8_branches(model: Oscillator | None = None, A_to: float = FIG8.A_to) -> list[Branch]:
    """The branches of Fig. 8 (6 and 9 Hz), ``A`` from 0 to ``A_to``."""
    return run_response_case(replace(FIG8, A_to=A_to), model)


def make_figures(out_dir, model: Oscillator | None = None, fmt: str = "png", progress=None) -> dict:
    """Write Figs. 3-8 into ``out_dir`` (created if needed); return ``{name: path}``."""
    out = ensure_dir(out_dir)
    m = model or preset(PAPER_MODEL)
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
    branches = run_response_case(FIG8, m)
    fig = response_figure(branches, [f"{f:g} Hz" for f in FIG8.freqs_hz], title=FIG8.title)
    paths[FIG8.name] = save(fig, Path(out) / f"{FIG8.name}.{fmt}")
    if progress:
        progress(FIG8.name)
    return paths

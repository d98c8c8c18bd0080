"""hbfric: steady-state response of oscillators with dry friction and stick-slip.

Frequency domain (multi-harmonic balance with exact friction terms) checked against an
exact time-domain stick/slip switching solver. The main public names are re-exported
here; everything else lives in its own module (see each module's docstring):

- inputs: :class:`Oscillator`, :class:`Track`, :class:`Harmonic`, :func:`preset`
- the one result type of every periodic solver: :class:`PeriodicSolution` (with
  :class:`Status`; conventions in :mod:`hbfric.solution` and :mod:`hbfric.fourier`)
- exact time domain: :func:`simulate`, :func:`steady_state`
- harmonic balance: :func:`solve_hb` (events, exact friction, analytic tail),
  :func:`solve_dlft` (alternating frequency-time with the dynamic Lagrangian)
- response curves: :func:`continue_amplitude`, :func:`continue_frequency`, :class:`Branch`
- verdicts: :func:`crosscheck_branch`, :func:`stick_slip_map`

Submodules import lazily, so ``import hbfric`` stays light (casadi loads on first use).
"""

from .errors import HbfricError, SolverError, ValidationError
from .model import Harmonic, Oscillator, Track, preset, preset_names

__version__ = "0.1.0"

_LAZY = {
    "PeriodicSolution": ("solution", "PeriodicSolution"),
    "Status": ("solution", "Status"),
    "simulate": ("timedomain", "simulate"),
    "steady_state": ("timedomain", "steady_state"),
    "solve_hb": ("harmonic_balance", "solve_hb"),
    "HBOptions": ("harmonic_balance", "HBOptions"),
    "Topology": ("harmonic_balance", "Topology"),
    "solve_dlft": ("harmonic_balance", "solve_dlft"),
    "DLFTOptions": ("harmonic_balance", "DLFTOptions"),
    "continue_amplitude": ("continuation", "continue_amplitude"),
    "continue_frequency": ("continuation", "continue_frequency"),
    "ContinuationOptions": ("continuation", "ContinuationOptions"),
    "Branch": ("continuation", "Branch"),
    "crosscheck_branch": ("crosscheck", "crosscheck_branch"),
    "stick_slip_map": ("crosscheck", "stick_slip_map"),
    "Tolerances": ("crosscheck", "Tolerances"),
}


def __getattr__(name):
    if name in _LAZY:
        import importlib

        mod, attr = _LAZY[name]
        return getattr(importlib.import_module(f".{mod}", __name__), attr)
    raise AttributeError(f"module 'hbfric' has no attribute {name!r}")


__all__ = [
    "HbfricError",
    "SolverError",
    "ValidationError",
    "Harmonic",
    "Oscillator",
    "Track",
    "preset",
    "preset_names",
    "__version__",
    *_LAZY,
]

"""Harmonic balance of the friction oscillator: three methods, one result type.

- :mod:`.events` -- the event-based balance with the exact friction harmonics and
  their closed-form tail (:func:`solve_hb`, :class:`HBOptions`): the balance eliminated
  onto the event instants of an assumed :class:`~hbfric.solution.Topology`;
- :mod:`.dlft` -- the alternating frequency-time balance with the Dynamic Lagrangian
  (:func:`solve_dlft`, :class:`DLFTOptions`): no topology assumed;
- :mod:`.describing` -- the single-harmonic describing function (the baseline);
- :mod:`.nondim` -- the non-dimensional data every balance is written in;
- :mod:`.guesses` -- topologies and event unknowns read off the exact time domain;
- :mod:`.mdof` -- the balances of multi-DOF structures condensed onto their contacts
  (:func:`solve_structure_dlft`, :class:`StructureDLFTBalance`);
- :mod:`.problem` -- the balances as problems (residual, exact Jacobians in the unknowns
  and the parameters, Newton, the record of a point) for continuation.

:func:`solve_hb` and :func:`solve_dlft` return :class:`hbfric.solution.PeriodicSolution`;
their method-specific data is its ``detail`` (:class:`HBDetail`, :class:`DLFTDetail`).
"""

from ..solution import Topology
from .describing import (
    DescribingPoint,
    describing_curve,
    describing_response,
    equivalent_slip_damping,
    stick_slip_branch,
    stick_slip_components,
)
from .dlft import DLFTDetail, DLFTOptions, DLFTSamples, default_epsilon, default_samples, solve_dlft
from .events import HBDetail, HBOptions, NewtonResult, build_time, check_solution, n_unknowns, orbit_metrics, solve_hb
from .guesses import guess_from_steady_state, guess_from_trajectory
from .mdof import StructureDLFTBalance, solve_structure_dlft
from .nondim import MAX_PERIOD_MULTIPLE, NonDim, nondimensional
from .problem import DLFTBalance, EventBalance

__all__ = [
    "DLFTBalance",
    "DLFTDetail",
    "DLFTOptions",
    "DLFTSamples",
    "DescribingPoint",
    "EventBalance",
    "HBDetail",
    "HBOptions",
    "MAX_PERIOD_MULTIPLE",
    "NewtonResult",
    "NonDim",
    "StructureDLFTBalance",
    "Topology",
    "build_time",
    "check_solution",
    "default_epsilon",
    "default_samples",
    "describing_curve",
    "describing_response",
    "equivalent_slip_damping",
    "guess_from_steady_state",
    "guess_from_trajectory",
    "n_unknowns",
    "nondimensional",
    "orbit_metrics",
    "solve_dlft",
    "solve_hb",
    "solve_structure_dlft",
    "stick_slip_branch",
    "stick_slip_components",
]

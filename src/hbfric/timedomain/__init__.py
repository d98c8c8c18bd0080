"""The exact time domain: the event-driven stick/slip solver and its periodic steady states.

Layout (each module imports only those before it):

- :mod:`~hbfric.timedomain.driver`: the one switching loop (phase decisions, events,
  bookkeeping) and the :class:`Trajectory` it returns, for any phase integrator;
- :mod:`~hbfric.timedomain.roots`: the certified first-zero search of an event function;
- :mod:`~hbfric.timedomain.closed_form`: the closed-form phase integrator (the ground
  truth) and :func:`simulate`;
- :mod:`~hbfric.timedomain.shooting`: the periodic steady state by shooting on the
  event map (:func:`steady_state`, :func:`find_attractors`), returning
  :class:`hbfric.solution.PeriodicSolution`;
- :mod:`~hbfric.timedomain.ivp`: the independent ``solve_ivp`` phase integrator
  (:func:`simulate_ivp`, :func:`steady_state_ivp`), the cross-check of the closed form;
  imported on first use (it needs ``scipy.integrate``, which the closed form does not);
- :mod:`~hbfric.timedomain.mdof`: the same for multi-DOF structures with several
  friction contacts (closed-form modes, switching, monodromy, shooting, ``solve_ivp``).
"""

from .closed_form import SolverOptions, initial_phase, simulate
from .driver import (
    EV_BREAKAWAY,
    EV_REVERSAL,
    EV_STICK,
    PHASE_NAMES,
    SLIP_NEG,
    SLIP_POS,
    STICK,
    Events,
    StopReason,
    Trajectory,
    TrajectoryState,
)
from .shooting import (
    ShootingDetail,
    SteadyOptions,
    den_hartog_terms,
    find_attractors,
    mirror_of,
    same_orbit,
    solution_of_trajectory,
    steady_state,
)

__all__ = [
    "EV_BREAKAWAY",
    "EV_REVERSAL",
    "EV_STICK",
    "Events",
    "PHASE_NAMES",
    "SLIP_NEG",
    "SLIP_POS",
    "STICK",
    "ShootingDetail",
    "SolverOptions",
    "SteadyOptions",
    "StopReason",
    "Trajectory",
    "TrajectoryState",
    "den_hartog_terms",
    "find_attractors",
    "initial_phase",
    "mirror_of",
    "same_orbit",
    "simulate",
    "simulate_ivp",
    "solution_of_trajectory",
    "steady_state",
    "steady_state_ivp",
]


_LAZY_IVP = ("simulate_ivp", "steady_state_ivp")


def __getattr__(name):
    if name in _LAZY_IVP:
        from . import ivp

        return getattr(ivp, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

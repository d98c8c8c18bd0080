"""The exact event-driven time domain of multi-DOF structures with friction contacts.

- :mod:`.phases`: the linear system of one mode (a :class:`~hbfric.solution.Phase` per
  contact) in closed form (:class:`PhaseSystem`, :class:`PhaseFlow`), its constraint
  forces, transition matrix and event functions.
- :mod:`.switching`: the switching loop (:func:`simulate_structure`), the mode
  resolution at events (complementarity), the :class:`StructureTrajectory`.
- :mod:`.energy`: the energy balance of a motion (:func:`energy_balance`).
- :mod:`.monodromy`: the exact monodromy of a motion (mode transitions and saltations).
- :mod:`.shooting`: the periodic steady state the motion settles on
  (:func:`steady_state_structure`, :func:`find_structure_attractors`), returning
  :class:`hbfric.solution.PeriodicSolution` with its ``response``.
- :mod:`.ivp`: the independent ``solve_ivp`` path (:func:`simulate_structure_ivp`), the
  cross-check of the closed form; imported on first use (it needs ``scipy.integrate``).
"""

from .energy import EnergyBalance, energy_balance
from .monodromy import monodromy, saltation
from .phases import ContactEvent, PhaseFlow, PhaseSystem, Series, phase_system, stick_limit
from .shooting import (StructureSteadyOptions, find_structure_attractors, same_structure_orbit,
                       steady_state_structure)
from .switching import (ContactSwitch, Segment, StructureTrajectory, SwitchingOptions, initial_mode,
                        resolve_mode, simulate_structure)

_LAZY = {"simulate_structure_ivp": "ivp", "IvpOptions": "ivp", "IvpTrajectory": "ivp"}


def __getattr__(name):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = ["ContactEvent", "ContactSwitch", "EnergyBalance", "IvpOptions", "IvpTrajectory", "PhaseFlow",
           "PhaseSystem", "Segment", "Series", "StructureSteadyOptions", "StructureTrajectory",
           "SwitchingOptions", "energy_balance", "find_structure_attractors", "initial_mode", "monodromy",
           "phase_system", "resolve_mode", "same_structure_orbit", "saltation", "simulate_structure",
           "simulate_structure_ivp", "steady_state_structure", "stick_limit"]

"""The exact event-driven time domain of multi-DOF structures with friction contacts.

- :mod:`.phases`: the linear system of one mode (a :class:`~hbfric.solution.Phase` per
  contact) in closed form (:class:`PhaseSystem`, :class:`PhaseFlow`), its constraint
  forces, transition matrix and event functions.
- :mod:`.switching`: the switching loop (:func:`simulate_structure`), the mode
  resolution at events (complementarity), the :class:`StructureTrajectory`.
- :mod:`.energy`: the energy balance of a motion (:func:`energy_balance`).
- :mod:`.ivp`: the independent ``solve_ivp`` path (:func:`~.ivp.simulate_structure_ivp`),
  the cross-check of the closed-form phases; imported on first use (it needs
  ``scipy.integrate``).
"""

from .phases import ContactEvent, PhaseFlow, PhaseSystem, Series, phase_system, stick_limit

from .energy import EnergyBalance, energy_balance
from .switching import (ContactSwitch, Segment, StructureTrajectory, SwitchingOptions, initial_mode,
                        resolve_mode, simulate_structure)

__all__ = ["ContactEvent", "EnergyBalance", "energy_balance", "ContactSwitch", "PhaseFlow", "PhaseSystem", "Segment", "Series", "StructureTrajectory",
           "SwitchingOptions", "initial_mode", "phase_system", "resolve_mode", "simulate_structure", "stick_limit"]

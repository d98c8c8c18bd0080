"""The exact event-driven time domain of multi-DOF structures with friction contacts.

- :mod:`.phases`: the linear system of one mode (a :class:`~hbfric.solution.Phase` per
  contact) in closed form (:class:`PhaseSystem`, :class:`PhaseFlow`), its constraint
  forces, transition matrix and event functions.
- :mod:`.switching`: the switching loop (:func:`simulate_structure`), the mode
  resolution at events (complementarity), the :class:`StructureTrajectory`.
"""

from .phases import ContactEvent, PhaseFlow, PhaseSystem, Series, phase_system, stick_limit

from .switching import (ContactSwitch, Segment, StructureTrajectory, SwitchingOptions, initial_mode,
                        resolve_mode, simulate_structure)

__all__ = ["ContactEvent", "ContactSwitch", "PhaseFlow", "PhaseSystem", "Segment", "Series", "StructureTrajectory",
           "SwitchingOptions", "initial_mode", "phase_system", "resolve_mode", "simulate_structure", "stick_limit"]

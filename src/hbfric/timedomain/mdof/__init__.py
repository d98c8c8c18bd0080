"""The exact event-driven time domain of multi-DOF structures with friction contacts.

- :mod:`.phases`: the linear system of one mode (a :class:`~hbfric.solution.Phase` per
  contact) in closed form (:class:`PhaseSystem`, :class:`PhaseFlow`), its constraint
  forces, transition matrix and event functions.
"""

from .phases import ContactEvent, PhaseFlow, PhaseSystem, Series, phase_system, stick_limit

__all__ = ["ContactEvent", "PhaseFlow", "PhaseSystem", "Series", "phase_system", "stick_limit"]

"""Multi-DOF structures with several friction contacts (the general model).

- :mod:`.system`: :class:`Structure` (matrices, named DOFs), :class:`Contact`,
  :class:`TrackInput`, :class:`WheelLoad`, and :class:`Forcing` (the track's excitation
  as complex amplitudes); the seed's model is :meth:`Structure.from_oscillator`.
- :mod:`.receptance`: :class:`Receptance`, the linear part per frequency condensed onto
  the contact coordinates.
- :mod:`.presets`: ``y25-empty`` and ``y25-2dof``.
"""

from .presets import structure_preset, structure_preset_names, y25_2dof
from .receptance import Receptance
from .system import Contact, Forcing, Structure, TrackInput, WheelLoad

__all__ = ["Contact", "Forcing", "Receptance", "Structure", "TrackInput", "WheelLoad",
           "structure_preset", "structure_preset_names", "y25_2dof"]

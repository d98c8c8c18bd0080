"""Multi-DOF structures with several friction contacts (the general model).

- :mod:`.system`: :class:`Structure` (matrices, named DOFs), :class:`Contact`,
  :class:`TrackInput`, :class:`WheelLoad`, and :class:`Forcing` (the track's excitation
  as complex amplitudes); the seed's model is :meth:`Structure.from_oscillator`.
- :mod:`.receptance`: :class:`Receptance`, the linear part per frequency condensed onto
  the contact coordinates.
- :mod:`.presets`: ``y25-empty`` and ``y25-2dof``.
- :mod:`.model_file`: :func:`load_model`, a structure from a TOML model file (named
  elements or plain matrices).
- :mod:`.signals`: named time signals of a structure's motion (absolute accelerations,
  slip coordinates, wheel loads).
"""

from .presets import structure_preset, structure_preset_names, y25_2dof
from .receptance import Receptance
from .system import Contact, Forcing, Structure, TrackInput, WheelLoad

from .model_file import load_model  # noqa: E402 - after .system, which it builds on

__all__ = ["Contact", "Forcing", "Receptance", "Structure", "TrackInput", "WheelLoad",
           "load_model", "structure_preset", "structure_preset_names", "y25_2dof"]

"""Multi-DOF structures with several friction contacts (the general model).

- :mod:`.system`: :class:`Structure` (matrices, named DOFs), :class:`Contact`,
  :class:`TrackInput`, :class:`WheelLoad`, and :class:`Forcing` (the track's excitation
  as complex amplitudes); the seed's model is :meth:`Structure.from_oscillator`.
- :mod:`.receptance`: :class:`Receptance`, the linear part per frequency condensed onto
  the contact coordinates.
- :mod:`.presets`: ``y25-empty``, ``y25-2dof`` and ``y25-wagon``.
- :mod:`.wagon`: :func:`y25_wagon`, the four-axle wagon on two Y25 bogies.
- :mod:`.model_file`: :func:`load_model`, a structure from a TOML model file (named
  elements or plain matrices).
- :mod:`.signals`: named time signals of a structure's motion (absolute accelerations,
  slip coordinates, wheel loads).
"""

from .system import Contact, Forcing, Structure, TrackInput, WheelLoad, lenoir_normal_force
from .model_file import load_model
from .presets import structure_preset, structure_preset_names, y25_2dof
from .receptance import Receptance
from .wagon import Y25Wagon, y25_wagon

__all__ = ["Contact", "Forcing", "Receptance", "Structure", "TrackInput", "WheelLoad", "Y25Wagon",
           "lenoir_normal_force", "load_model", "structure_preset", "structure_preset_names", "y25_2dof",
           "y25_wagon"]

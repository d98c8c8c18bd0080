"""Built-in structures: the seed's one-mass model and the two-mass Y25 model.

``y25-empty``
    The seed paper's 1/8 empty wagon (:func:`hbfric.model.preset`) through the general
    form (:meth:`Structure.from_oscillator`): one DOF, the suspension deflection.
``y25-2dof``
    A carbody share ``Mc = 1925 kg`` on a pivot spring ``kp = 8.0e6 N/m`` with damping
    ``cp = 2000 N s/m`` over a bogie-frame share ``Mf = 400 kg``, which sits on the
    Lenoir suspension (``k = 830e3 N/m``, ``mu_s = 0.204``, ``mu_k = 0.17``,
    ``N = 9126 N``) over the wheelset (``m = 650 kg``, the seed's wheel mass), which
    follows the track. Absolute vertical coordinates ``x = (z_c, z_f)``; the friction
    acts on the frame-to-wheelset deflection ``g = z_f - eta``. ``Mc + Mf`` is the seed's
    ``M = 2325 kg``, so with a rigid pivot it reduces to ``y25-empty``.
``y25-wagon``
    The whole empty four-axle wagon on two Y25 bogies (6 DOFs, four Lenoir contacts,
    axle delays ``x_i / V``) at 80 km/h: :mod:`hbfric.structure.wagon`.
"""

from __future__ import annotations

from ..errors import ValidationError
from ..model import G_STANDARD
from ..model import preset as oscillator_preset
from .system import Contact, Structure, TrackInput, WheelLoad
from .wagon import DEFAULT_SPEED_KMH, y25_wagon

__all__ = ["structure_preset", "structure_preset_names", "y25_2dof"]


def y25_2dof(*, Mc: float = 1925.0, Mf: float = 400.0, kp: float = 8.0e6, cp: float = 2000.0,
             k: float = 830e3, mu_s: float = 0.204, mu_k: float = 0.17, N: float = 9126.0,
             m_wheel: float = 650.0) -> Structure:
    """The two-mass Y25 model (module docstring); keyword arguments change a parameter."""
    return Structure(
        dofs=("carbody", "frame"),
        M=[[Mc, 0.0], [0.0, Mf]],
        K=[[kp, -kp], [-kp, kp]],
        C=[[cp, -cp], [-cp, cp]],
        contacts=(Contact("lenoir", (0.0, 1.0), mu_s, mu_k, N, track_gain=1.0),),
        inputs=(TrackInput("wheelset", (0.0, 1.0), k),),
        wheels=(WheelLoad("wheelset", m_wheel, (Mc + Mf + m_wheel) * G_STANDARD, kx=(0.0, k), cx=(0.0, 0.0),
                          friction=(1.0,), k_track=k),),
        name="y25-2dof",
        reference_mass=Mc + Mf,
        primary_dof=0,
    )


PRESETS = {
    "y25-empty": lambda: Structure.from_oscillator(oscillator_preset("y25-empty")),
    "y25-2dof": y25_2dof,
    "y25-wagon": lambda: y25_wagon(DEFAULT_SPEED_KMH / 3.6),
}


def structure_preset(name: str) -> Structure:
    """A built-in structure by name (``y25-empty``, ``y25-2dof``, ``y25-wagon``).

    Raises
    ------
    ValidationError
        For an unknown name (the message lists the known ones).
    """
    if not isinstance(name, str) or name not in PRESETS:
        raise ValidationError("preset", name, f"unknown preset; known: {', '.join(sorted(PRESETS))}")
    return PRESETS[name]()


def structure_preset_names() -> list:
    return sorted(PRESETS)

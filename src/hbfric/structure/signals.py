"""Named output signals of a structure's motion, sampled in time: what a time history
file and a figure show of a :class:`~hbfric.structure.system.Structure`.

From the sampled state ``x, x', x''`` (per DOF) and the contact forces ``f`` of any
solver, at absolute times ``t`` (s) under a :class:`~hbfric.model.Track` ``eta``::

    absolute acceleration of DOF i   x_i'' + r_i eta''(t)          (r the inertial vector)
    slip coordinate of contact j     g_j = w_j^T x - e_j eta(t - d_j)
    wheel l                          dQ_l = m eta''(t - d) - [kx^T x + cx^T x'
                                            - k_track eta(t - d) - c_track eta'(t - d) + friction^T f]

(the definitions of :mod:`hbfric.structure.system`).
"""

from __future__ import annotations

import numpy as np

from ..model import Track
from .system import Structure

__all__ = ["ROTATION_SUFFIXES", "absolute_acceleration", "as_samples", "contact_slip", "dof_unit", "wheel_loads"]

#: DOF-name endings that mark a rotation (rad): ``<body>.pitch`` of a model file, ...
ROTATION_SUFFIXES = ("pitch", "roll", "yaw", "theta")


def dof_unit(name: str) -> str:
    """``"rad"`` for a rotation DOF (its name ends in one of :data:`ROTATION_SUFFIXES`),
    else ``"m"``."""
    return "rad" if str(name).lower().endswith(ROTATION_SUFFIXES) else "m"


def as_samples(values, n_times: int, width: int, what: str = "signal") -> np.ndarray:
    """``values`` as an array of shape ``(n_times, width)`` (one row per time): accepts that
    shape, its transpose, or a vector when ``width == 1`` or ``n_times == 1``."""
    a = np.asarray(values, dtype=float)
    if a.ndim == 1 and a.size == n_times * width:
        return a.reshape(n_times, width)
    if a.shape == (n_times, width):
        return a
    if a.shape == (width, n_times):
        return a.T
    raise ValueError(f"{what} has shape {a.shape}; expected ({n_times}, {width})")


def absolute_acceleration(structure: Structure, track: Track, t, a) -> np.ndarray:
    """``x'' + r eta''(t)`` per DOF (m/s^2, rad/s^2 for a rotation), shape (len(t), n)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    a = as_samples(a, t.size, structure.n_dofs, "acceleration")
    if structure.inertial is None:
        return a
    return a + np.outer(track.displacement(t, 2), np.asarray(structure.inertial))


def contact_slip(structure: Structure, track: Track, t, x) -> np.ndarray:
    """``g_j = w_j^T x - e_j eta(t - d_j)`` per contact (m), shape (len(t), m)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    x = as_samples(x, t.size, structure.n_dofs, "x")
    g = x @ structure.W
    for j, c in enumerate(structure.contacts):
        if c.track_gain:
            g[:, j] -= c.track_gain * track.displacement(t - c.delay_s)
    return g


def wheel_loads(structure: Structure, track: Track, t, x, v, f) -> np.ndarray:
    """``dQ`` per wheel (N), shape (len(t), n_wheels)."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    n, m = structure.n_dofs, structure.n_contacts
    x = as_samples(x, t.size, n, "x")
    v = as_samples(v, t.size, n, "v")
    f = as_samples(f, t.size, m, "f")
    out = np.empty((t.size, len(structure.wheels)))
    for l, wl in enumerate(structure.wheels):
        td = t - wl.delay_s
        carried = (x @ np.asarray(wl.kx) + v @ np.asarray(wl.cx) - wl.k_track * track.displacement(td)
                   - wl.c_track * track.displacement(td, 1) + f @ np.asarray(wl.friction))
        out[:, l] = wl.m * track.displacement(td, 2) - carried
    return out

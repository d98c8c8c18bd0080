"""Structures for the tests of the N-DOF harmonic balance (builders, no assertions)."""

from __future__ import annotations

import numpy as np

from hbfric.model import Oscillator
from hbfric.structure import Contact, Structure, TrackInput, WheelLoad


def decoupled_copies(osc_a: Oscillator, osc_b: Oscillator) -> Structure:
    """Two seed oscillators side by side, uncoupled (inertial form, ``x = (u_a, u_b)``,
    ``g_j = u_j``): each contact must carry its own 1-DOF answer."""
    return Structure(
        dofs=("u_a", "u_b"),
        M=np.diag([osc_a.M, osc_b.M]),
        K=np.diag([osc_a.k, osc_b.k]),
        C=np.diag([osc_a.c, osc_b.c]),
        contacts=(Contact("a", (1.0, 0.0), osc_a.mu_s, osc_a.mu_k, osc_a.N),
                  Contact("b", (0.0, 1.0), osc_b.mu_s, osc_b.mu_k, osc_b.N)),
        inertial=(1.0, 1.0),
        wheels=(WheelLoad("wheel_a", osc_a.m, osc_a.Q0, kx=(osc_a.k, 0.0), cx=(osc_a.c, 0.0), friction=(1.0, 0.0)),
                WheelLoad("wheel_b", osc_b.m, osc_b.Q0, kx=(0.0, osc_b.k), cx=(0.0, osc_b.c), friction=(0.0, 1.0))),
        name="decoupled-copies",
        reference_mass=osc_a.M,
    )


def chain(n: int, *, total_mass: float = 2325.0, k_chain: float = 8.0e6, c_chain: float = 2000.0,
          k_input: float = 830e3, mu_s: float = 0.204, mu_k: float = 0.17, N: float = 9126.0,
          tip_normal: float = 900.0) -> Structure:
    """A chain of ``n`` equal masses (``total_mass / n`` each, kg) joined by ``n - 1``
    springs and dampers in series whose total is ``k_chain`` (N/m) and ``c_chain``
    (N s/m) (each element ``(n - 1)`` times stiffer), so the chain tends to an elastic
    rod as ``n`` grows. The first mass is on the track through ``k_input`` with a
    friction contact parallel to it (``g = x_0 - eta``, the Lenoir damper's place);
    the last mass rubs against the ground (``g = x_{n-1}``, normal force
    ``tip_normal``, N).
    """
    if n < 2:
        raise ValueError("a chain needs at least two masses")
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    for i in range(n - 1):
        for A, v in ((K, k_chain * (n - 1)), (C, c_chain * (n - 1))):
            A[i, i] += v
            A[i + 1, i + 1] += v
            A[i, i + 1] -= v
            A[i + 1, i] -= v
    b = np.zeros(n)
    b[0] = 1.0
    tip = np.zeros(n)
    tip[-1] = 1.0
    return Structure(
        dofs=tuple(f"m{i}" for i in range(n)),
        M=np.eye(n) * (total_mass / n),
        K=K, C=C,
        contacts=(Contact("base", tuple(b), mu_s, mu_k, N, track_gain=1.0),
                  Contact("tip", tuple(tip), mu_s, mu_k, tip_normal)),
        inputs=(TrackInput("track", tuple(b), k_input),),
        name=f"chain-{n}",
        reference_mass=total_mass,
        primary_dof=n - 1,
    )

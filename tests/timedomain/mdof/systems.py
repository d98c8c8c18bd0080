"""Small structures the multi-DOF time-domain tests share (built from the physics, with
no relation to the presets' numbers unless named so)."""

from __future__ import annotations

import numpy as np

from hbfric.model import Harmonic, Track
from hbfric.structure import Contact, Structure, TrackInput


def chain3(*, damped: bool = True, delay: float = 0.013) -> Structure:
    """Three masses in a chain on the ground, the first driven through a spring/damper by
    the track; contact ``a`` between masses 1 and 2, contact ``b`` from mass 3 to the
    (delayed) track."""
    M = np.diag([2.0, 1.5, 1.0])
    k1, k2, k3 = 400.0, 300.0, 250.0
    K = np.array([[k1 + k2, -k2, 0.0], [-k2, k2 + k3, -k3], [0.0, -k3, k3]])
    C = (0.002 * K + 0.05 * np.diag([1.0, 0.0, 2.0])) if damped else np.zeros((3, 3))
    return Structure(
        dofs=("m1", "m2", "m3"),
        M=M,
        K=K,
        C=C,
        contacts=(Contact("a", (1.0, -1.0, 0.0), 0.3, 0.25, 4.0),
                  Contact("b", (0.0, 0.0, 1.0), 0.4, 0.3, 3.0, track_gain=1.0, delay_s=delay)),
        inputs=(TrackInput("drive", (1.0, 0.0, 0.0), 500.0, 2.0, delay_s=0.004),),
        name="chain3",
    )


def two_track(freq_hz: float = 2.1, amp_m: float = 0.02) -> Track:
    return Track((Harmonic(amp_m, freq_hz), Harmonic(0.15 * amp_m, 3.0 * freq_hz, 0.7)))


# ----------------------------------------------------------------------------------
# the systems of the solve_ivp battery (test_ivp.py, test_ivp_battery.py): each builder
# returns a Structure; CASES pairs them with a track, a span and an initial state chosen
# so that the span holds both stick and slip phases of every contact (SI units)
# ----------------------------------------------------------------------------------
from typing import NamedTuple  # noqa: E402

import hbfric  # noqa: E402
from hbfric.structure import y25_2dof  # noqa: E402


def two_mass_between(*, m1=300.0, m2=100.0, k_in=1.0e6, k12=4.0e5, k2=1.0e5, c=0.0,
                     mu_s=0.3, mu_k=0.25, N=2000.0) -> Structure:
    """Two masses in a chain on a track spring ``k_in`` (on mass 1), coupled by ``k12``,
    mass 2 held by ``k2``; the friction contact acts between the masses (``g = x2 - x1``)."""
    return Structure(
        dofs=("m1", "m2"),
        M=np.diag([m1, m2]),
        K=[[k12, -k12], [-k12, k12 + k2]],
        C=[[c, -c], [-c, c]],
        contacts=(Contact("between", (-1.0, 1.0), mu_s, mu_k, N),),
        inputs=(TrackInput("base", (1.0, 0.0), k_in),),
        name="two-mass-between",
    )


def ground_contact(*, m1=300.0, m2=100.0, k_in=1.0e6, k12=4.0e5, mu_s=0.3, mu_k=0.2, N=1500.0) -> Structure:
    """Two masses in a chain on a track spring (mass 1); mass 2 rubs on the ground
    (``g = x2``)."""
    return Structure(
        dofs=("m1", "m2"),
        M=np.diag([m1, m2]),
        K=[[k12, -k12], [-k12, k12]],
        contacts=(Contact("ground", (0.0, 1.0), mu_s, mu_k, N),),
        inputs=(TrackInput("base", (1.0, 0.0), k_in),),
        name="ground-contact",
    )


def three_dof_two_contacts(*, m=(200.0, 150.0, 100.0), k_in=1.0e6, k12=5.0e5, k23=3.0e5, k3=1.0e5,
                           muA=(0.3, 0.25, 2000.0), muB=(0.25, 0.2, 1200.0)) -> Structure:
    """A chain of three masses on a track spring (mass 1); contact ``A`` between masses 1
    and 2, contact ``B`` between mass 3 and the ground; mass 3 also held by ``k3``."""
    return Structure(
        dofs=("m1", "m2", "m3"),
        M=np.diag(m),
        K=[[k12, -k12, 0.0], [-k12, k12 + k23, -k23], [0.0, -k23, k23 + k3]],
        contacts=(Contact("A", (-1.0, 1.0, 0.0), *muA), Contact("B", (0.0, 0.0, 1.0), *muB)),
        inputs=(TrackInput("base", (1.0, 0.0, 0.0), k_in),),
        name="three-dof-two-contacts",
    )


def damped_nonproportional(*, Mc=1500.0, Mf=500.0, kp=3.0e6, cp=6000.0, k=800e3, c_susp=3000.0,
                           mu_s=0.2, mu_k=0.15, N=9000.0) -> Structure:
    """The two-mass suspension of ``y25-2dof`` with a viscous pivot damper ``cp`` and a
    damper ``c_susp`` beside the friction contact (frame to wheelset, an input damper):
    the damping is not proportional to ``M`` or ``K``; the friction acts on the
    frame-to-track deflection ``g = z_f - eta``."""
    return Structure(
        dofs=("carbody", "frame"),
        M=np.diag([Mc, Mf]),
        K=[[kp, -kp], [-kp, kp]],
        C=[[cp, -cp], [-cp, cp]],
        contacts=(Contact("lenoir", (0.0, 1.0), mu_s, mu_k, N, track_gain=1.0),),
        inputs=(TrackInput("wheelset", (0.0, 1.0), k, c_susp),),
        name="damped-nonproportional",
    )


def near_simultaneous(*, m=400.0, k=600e3, k_c=2.0e3, mu_s=0.25, mu_k=0.2, N=3000.0,
                      delay_s=2.0e-7) -> Structure:
    """Two equal masses on track springs, weakly coupled (``k_c``), each rubbing on its
    own track input (``g_i = x_i - eta(t - d_i)``); the second input is delayed by
    ``delay_s``, so the two contacts change at nearly the same instants."""
    return Structure(
        dofs=("a", "b"),
        M=np.diag([m, m]),
        K=[[k_c, -k_c], [-k_c, k_c]],
        contacts=(Contact("a", (1.0, 0.0), mu_s, mu_k, N, track_gain=1.0),
                  Contact("b", (0.0, 1.0), mu_s, mu_k, N, track_gain=1.0, delay_s=delay_s)),
        inputs=(TrackInput("a", (1.0, 0.0), k), TrackInput("b", (0.0, 1.0), k, delay_s=delay_s)),
        name="near-simultaneous",
    )


def pitch_bounce(*, M=2000.0, J=1200.0, a=1.0, k=700e3, c=0.0, mu_s=0.2, mu_k=0.16, N=8000.0,
                 speed_m_s=20.0) -> Structure:
    """A rigid body (bounce ``z``, pitch ``theta``) on two suspensions at ``+-a`` (m),
    each a spring (and damper) to its axle and a friction contact on the axle's
    deflection ``z +- a theta - eta(t - d)``; the rear axle follows the track
    ``2 a / speed`` later (delayed inputs)."""
    d = 2.0 * a / speed_m_s
    return Structure(
        dofs=("bounce", "pitch"),
        M=np.diag([M, J]),
        K=np.zeros((2, 2)),
        contacts=(Contact("front", (1.0, a), mu_s, mu_k, N, track_gain=1.0),
                  Contact("rear", (1.0, -a), mu_s, mu_k, N, track_gain=1.0, delay_s=d)),
        inputs=(TrackInput("front", (1.0, a), k, c), TrackInput("rear", (1.0, -a), k, c, delay_s=d)),
        name="pitch-bounce",
    )


def decoupled_copies(osc=None) -> Structure:
    """Two identical, uncoupled copies of the seed's oscillator (inertial form, each its
    own contact): each must move as the 1-DOF model."""
    osc = osc or hbfric.preset("y25-empty")
    return Structure(
        dofs=("u1", "u2"),
        M=np.diag([osc.M, osc.M]),
        K=np.diag([osc.k, osc.k]),
        C=np.diag([osc.c, osc.c]),
        contacts=(Contact("c1", (1.0, 0.0), osc.mu_s, osc.mu_k, osc.N),
                  Contact("c2", (0.0, 1.0), osc.mu_s, osc.mu_k, osc.N)),
        inputs=(),
        inertial=(1.0, 1.0),
        name="decoupled-copies",
        reference_mass=osc.M,
    )


class Case(NamedTuple):
    """A system of the battery: structure, track, span end (s), initial state."""

    structure: Structure
    track: Track
    t_end: float
    x0: tuple | None = None
    v0: tuple | None = None


#: the battery's systems (name -> Case)
CASES = {
    "two-mass-between": Case(two_mass_between(), Track.harmonic(1e-3, 9.0), 1.0),
    "ground-contact": Case(ground_contact(), Track.harmonic(1e-3, 7.0), 1.0),
    "three-dof-two-contacts": Case(three_dof_two_contacts(), Track.harmonic(1e-3, 8.0), 1.0),
    "damped-nonproportional": Case(damped_nonproportional(), Track.harmonic(2.5e-3, 5.0), 1.0),
    "near-simultaneous": Case(near_simultaneous(), Track.harmonic(1.5e-3, 6.0), 1.0),
    "delayed-inputs": Case(pitch_bounce(), Track((Harmonic(2.5e-3, 4.0), Harmonic(1e-3, 11.0, 0.3))), 1.0),
    "y25-2dof-stick-slip": Case(y25_2dof(), Track.harmonic(566e-6, 6.0), 1.0),
    # two contacts changing at exactly the same instants
    "decoupled-seeds": Case(decoupled_copies(), Track.harmonic(566e-6, 6.0), 1.0),
    "symmetric-pair": Case(near_simultaneous(delay_s=0.0), Track.harmonic(1.5e-3, 6.0), 1.0),
}


def ivp_run(name: str):
    """The ``solve_ivp`` run of the battery case ``name`` (for the session memo
    ``solved(ivp_run, name)`` of tests/conftest.py)."""
    from hbfric.timedomain.mdof.ivp import simulate_structure_ivp

    c = CASES[name]
    return simulate_structure_ivp(c.structure, c.track, c.t_end, x0=c.x0, v0=c.v0)

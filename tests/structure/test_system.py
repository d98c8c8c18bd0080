"""The multi-DOF model: validation, assembly, the excitation of a track and the
receptances, each against an independent evaluation."""

import math

import numpy as np
import pytest

from hbfric import Track, ValidationError, preset
from hbfric.model import Harmonic
from hbfric.structure import (Contact, Forcing, Receptance, Structure, TrackInput, WheelLoad, structure_preset,
                              y25_2dof)
from hbfric.structure.receptance import MODAL_FROM_DOFS


def chain(n, *, k=1e5, m=10.0, damping=1e-4, contacts=((0, None), (5, 6))):
    """A fixed-free spring chain with contacts on DOF i (to ground) or between i and j."""
    K = np.diag(np.full(n, 2 * k)) - np.diag(np.full(n - 1, k), 1) - np.diag(np.full(n - 1, k), -1)
    K[-1, -1] = k
    cs = []
    for a, b in contacts:
        w = np.zeros(n)
        w[a] = 1.0
        if b is not None:
            w[b] = -1.0
        cs.append(Contact(f"c{a}", w, 0.3, 0.2, 10.0))
    return Structure(dofs=[f"m{i}" for i in range(n)], M=np.eye(n) * m, K=K, C=damping * K, contacts=tuple(cs))


# ------------------------------------------------------------------ validation
@pytest.mark.parametrize("change, field", [
    (dict(M=[[1.0, 0.0], [0.0, -1.0]]), "M"),
    (dict(M=[[1.0, 0.2], [0.1, 1.0]]), "M"),
    (dict(K=[[1.0, -1.0], [-1.0, 1.0]], inputs=()), "K"),
    (dict(dofs=("a", "a")), "dofs"),
    (dict(C=[[-1.0, 0.0], [0.0, 0.0]]), "C"),
    (dict(primary_dof=2), "primary_dof"),
    (dict(contacts=()), "contacts"),
])
def test_invalid_structures_name_the_field(change, field):
    s = y25_2dof()
    kw = dict(dofs=s.dofs, M=s.M, K=s.K, C=s.C, contacts=s.contacts, inputs=s.inputs, wheels=s.wheels)
    kw.update(change)
    with pytest.raises(ValidationError) as e:
        Structure(**kw)
    assert e.value.field == field


def test_contact_rules():
    with pytest.raises(ValidationError, match="mu_s"):
        Contact("c", (1.0,), 0.1, 0.2, 1.0)
    with pytest.raises(ValidationError, match="all zeros"):
        Contact("c", (0.0, 0.0), 0.2, 0.1, 1.0)
    with pytest.raises(ValidationError, match="one per DOF"):
        Structure(dofs=("a", "b"), M=np.eye(2), K=np.eye(2), contacts=(Contact("c", (1.0,), 0.2, 0.1, 1.0),))


# ------------------------------------------------------------------ assembly
def test_y25_2dof_assembly():
    s = y25_2dof()
    assert s.n_dofs == 2 and s.n_contacts == 1
    np.testing.assert_array_equal(s.stiffness, [[8.0e6, -8.0e6], [-8.0e6, 8.0e6 + 830e3]])
    np.testing.assert_array_equal(s.damping, [[2000.0, -2000.0], [-2000.0, 2000.0]])
    assert s.reference_mass == 2325.0
    assert s.contacts[0].static_friction == pytest.approx(0.204 * 9126.0, rel=1e-15)


def test_from_oscillator_is_the_seed_equation():
    osc = preset("y25-empty")
    s = structure_preset("y25-empty")
    assert s.M[0, 0] == osc.M and s.stiffness[0, 0] == osc.k and s.inertial == (1.0,)
    assert s.amplitude_ratio(1e-3, 6.0) == pytest.approx(osc.amplitude_ratio(1e-3, 6.0), rel=1e-15)
    assert s.natural_frequencies_hz[0] == pytest.approx(osc.f0, rel=1e-14)


# ------------------------------------------------------------------ forcing
def test_forcing_is_the_load_of_the_equation():
    """P, S, Y evaluated in time against the equation's terms computed directly from
    the track: b (k eta(t-d) + c eta'(t-d)) - M r eta''(t), e eta(t - d_j)."""
    track = Track((Harmonic(1e-3, 5.0, 0.3), Harmonic(2e-4, 13.0, -1.1)))
    s = Structure(
        dofs=("a", "b"), M=[[2.0, 0.1], [0.1, 1.0]], K=[[3e3, -1e3], [-1e3, 1e3]],
        contacts=(Contact("c", (0.0, 1.0), 0.3, 0.2, 5.0, track_gain=1.0, delay_s=0.013),),
        inputs=(TrackInput("w1", (1.0, 0.0), 2e3, 30.0, 0.0), TrackInput("w2", (0.0, 1.0), 1e3, 5.0, 0.02)),
        inertial=(0.5, 0.0),
        wheels=(WheelLoad("w", 1.0, 10.0, kx=(0.0, 1e3), cx=(0.0, 0.0), friction=(1.0,), delay_s=0.02),),
    )
    f = s.forcing(track)
    t = np.linspace(0.0, 0.7, 57)
    p = Forcing.signal(f.omegas, f.P, t)
    direct = np.zeros((t.size, 2))
    for it in s.inputs:
        direct += np.outer(it.k * track.eta(t - it.delay_s) + it.c * track.eta_dot(t - it.delay_s), it.b)
    direct -= np.outer(track.eta_ddot(t), s.M @ np.asarray(s.inertial))
    np.testing.assert_allclose(p, direct, rtol=0, atol=1e-13 * np.abs(direct).max())
    np.testing.assert_allclose(Forcing.signal(f.omegas, f.S, t)[:, 0], track.eta(t - 0.013), rtol=0,
                               atol=1e-13 * track.max_displacement(0))
    np.testing.assert_allclose(Forcing.signal(f.omegas, f.Y, t, 2)[:, 0], track.eta_ddot(t - 0.02), rtol=0,
                               atol=1e-13 * track.max_displacement(2))


# ------------------------------------------------------------------ receptance
def test_y25_2dof_contact_receptance_closed_form():
    """g = z_f - eta of the two-mass model: the 2x2 dynamic stiffness inverted by hand."""
    s = y25_2dof()
    R = Receptance(s)
    Mc, Mf, kp, cp, k = 1925.0, 400.0, 8.0e6, 2000.0, 830e3
    for w in (2 * math.pi * 1.0, 2 * math.pi * 6.0, 2 * math.pi * 25.6, 2 * math.pi * 80.0):
        zp = kp + 1j * w * cp
        a, d = zp - w * w * Mc, zp + k - w * w * Mf
        G = a / (a * d - zp * zp)  # (H)_ff of [[a, -zp], [-zp, d]]
        assert abs(R.contact(w)[0, 0] - G) <= 1e-13 * abs(G)


def test_stiff_pivot_gives_the_seed_receptance():
    """With a rigid pivot the two masses move together: G -> 1 / (k - w^2 (Mc + Mf))."""
    s = y25_2dof(kp=1e14, cp=0.0)
    w = 2 * math.pi * 6.0
    G1 = 1.0 / (830e3 - w * w * 2325.0)
    assert abs(Receptance(s).contact(w)[0, 0] - G1) <= 1e-6 * abs(G1)


@pytest.mark.parametrize("n", [MODAL_FROM_DOFS, 60])
def test_modal_receptance_equals_the_direct_solve(n):
    s = chain(n)
    R = Receptance(s)
    assert R.modal
    rng = np.random.default_rng(1)
    for w in (0.3, 37.0, 140.0, 1e3):
        Z = R.dynamic_stiffness(w)
        G = s.W.T @ np.linalg.solve(Z, s.W.astype(complex))
        assert np.abs(R.contact(w) - G).max() <= 1e-11 * np.abs(G).max()
        L = rng.normal(size=(n, 2)) + 1j * rng.normal(size=(n, 2))
        X = np.linalg.solve(Z, L)
        assert np.abs(R.solve(w, L) - X).max() <= 1e-11 * np.abs(X).max()
        assert np.abs(R.solve(w, L[:, 0]) - X[:, 0]).max() <= 1e-11 * np.abs(X).max()


def test_static_receptance():
    s = chain(8)
    np.testing.assert_allclose(Receptance(s).static_contact, s.W.T @ np.linalg.solve(s.stiffness, s.W), rtol=1e-14)

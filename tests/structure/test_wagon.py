"""Tests of hbfric.structure.wagon: the four-axle wagon ``y25-wagon``.

References, independent of the element assembly under test:
- statics by hand: the carbody weight over two pivots, each bogie's load over its two
  axles (``Q0_i = (Mc/4 + Mf/2 + m) g``, their sum the total weight);
- the equations of motion written out by hand (6 x 6 ``K``, ``C``, ``M``) and the
  natural frequencies in closed form from the symmetric / antisymmetric decoupling
  (bounce 2-DOF, pitch-bounce 2-DOF, two frame pitches; all stuck: the carbody on its
  pivots over locked frames);
- for the reduction to the 1/8 model (linear part): the lead's ``y25_2dof`` with the
  per-axle mass shares (exact at any pivot stiffness), and the seed's one-mass model
  ``Structure.from_oscillator`` with ``M = Mc/8 + Mf/4`` (the limit of stiff pivots),
  both through ``Receptance``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hbfric.errors import ValidationError
from hbfric.model import G_STANDARD, Oscillator
from hbfric.profiles import RailJoints, Sinusoid, kmh_to_m_s
from hbfric.structure import Receptance, Structure, structure_preset, structure_preset_names, y25_2dof
from hbfric.structure.wagon import DOFS, Y25Wagon, natural_frequencies_hz, y25_wagon

P = Y25Wagon()  # the parameters
Mc, Jc, Mf, Jf, a, b = 15000.0, 3.5e5, 1600.0, 1200.0, 4.5, 0.9
kp, cp, ks, m_ws = 2.0e7, 1.0e4, 2 * 830e3, 1300.0
g = G_STANDARD


def _hand_matrices(kp=kp, cp=cp, ks=ks):
    """``M, K, C`` of the wagon written out from its equations of motion
    (x = z_c, theta_c, z_1, theta_1, z_2, theta_2; pivots at +-a, axles at +-b)."""
    M = np.diag([Mc, Jc, Mf, Jf, Mf, Jf])
    K = np.array([
        [2 * kp, 0.0, -kp, 0.0, -kp, 0.0],
        [0.0, 2 * kp * a * a, -kp * a, 0.0, kp * a, 0.0],
        [-kp, -kp * a, kp + 2 * ks, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 2 * ks * b * b, 0.0, 0.0],
        [-kp, kp * a, 0.0, 0.0, kp + 2 * ks, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 2 * ks * b * b],
    ])
    C = np.array([
        [2 * cp, 0.0, -cp, 0.0, -cp, 0.0],
        [0.0, 2 * cp * a * a, -cp * a, 0.0, cp * a, 0.0],
        [-cp, -cp * a, cp, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [-cp, cp * a, 0.0, 0.0, cp, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    ])
    return M, K, C


def _two_dof_hz(m1, m2, k11, k12, k22):
    """Natural frequencies (Hz) of ``diag(m1, m2)``, ``[[k11, k12], [k12, k22]]`` by the
    quadratic formula."""
    tr = k11 / m1 + k22 / m2
    det = (k11 * k22 - k12 * k12) / (m1 * m2)
    disc = math.sqrt(tr * tr / 4.0 - det)
    return [math.sqrt(tr / 2.0 - disc) / (2 * math.pi), math.sqrt(tr / 2.0 + disc) / (2 * math.pi)]


# ------------------------------------------------------------------------------ model
def test_matrices_against_the_hand_written_equations_of_motion():
    s = y25_wagon(20.0)
    M, K, C = _hand_matrices()
    assert s.dofs == DOFS
    np.testing.assert_array_equal(s.M, M)
    np.testing.assert_allclose(s.stiffness, K, rtol=0, atol=1e-9 * kp)
    np.testing.assert_allclose(s.damping, C, rtol=0, atol=1e-12 * cp)
    assert s.contact_names == ("lenoir1", "lenoir2", "lenoir3", "lenoir4")
    for c in s.contacts:
        assert (c.mu_s, c.mu_k, c.N, c.track_gain) == (0.204, 0.17, 2 * 9126.0, 1.0)
    assert s.reference_mass == Mc / 4 + Mf / 2


def test_axle_delays_follow_the_positions():
    V = kmh_to_m_s(90.0)
    s = y25_wagon(V)
    x = (0.0, 2 * b, 2 * a, 2 * a + 2 * b)
    for group in (s.contacts, s.inputs, s.wheels):
        assert [it.delay_s for it in group] == pytest.approx([xi / V for xi in x], rel=1e-15)
    # the input of axle i is the profile at V t - x_i
    prof = RailJoints(25.0, 2e-3, 0.5)
    ser = prof.series(tol_m=2e-5)
    F = s.forcing(ser.track(V))
    t = np.linspace(0.0, 2.0, 801)
    for i, xi in enumerate(x):
        np.testing.assert_allclose(F.signal(F.omegas, F.S[:, i], t), ser.height(V * t - xi) - ser.mean_m,
                                   rtol=0, atol=1e-14)


# ---------------------------------------------------------------------------- statics
def test_static_deflections_and_wheel_loads_by_hand():
    st = P.static_state()
    d_pivot = Mc * g / 2 / kp
    d_susp = (Mc / 4 + Mf / 2) * g / ks
    np.testing.assert_allclose(st.pivot_compression_m, [d_pivot] * 2, rtol=1e-13)
    np.testing.assert_allclose(st.suspension_compression_m, [d_susp] * 4, rtol=1e-13)
    np.testing.assert_allclose(st.displacement, [-(d_susp + d_pivot), 0, -d_susp, 0, -d_susp, 0],
                               rtol=1e-13, atol=1e-17)
    # the same state from the hand-written stiffness: K x = -g (Mc, 0, Mf, 0, Mf, 0)
    _, K, _ = _hand_matrices()
    np.testing.assert_allclose(st.displacement, np.linalg.solve(K, -g * np.array([Mc, 0, Mf, 0, Mf, 0])),
                               rtol=1e-12, atol=1e-17)
    Q0 = (Mc / 4 + Mf / 2 + m_ws) * g
    np.testing.assert_allclose(st.wheel_loads_N, [Q0] * 4, rtol=1e-13)
    assert st.wheel_loads_N.sum() == pytest.approx((Mc + 2 * Mf + 4 * m_ws) * g, rel=1e-13)
    assert [w.static_load_N for w in y25_wagon(10.0).wheels] == pytest.approx([Q0] * 4, rel=1e-13)
    # per wheel: (M + m) g of a 1/8 model with M = Mc/8 + Mf/4 = 2275 kg, m = 650 kg
    assert Q0 / 2 == pytest.approx(Oscillator(2275.0, 650.0, 830e3, 0.204, 0.17, 9126.0).Q0, rel=1e-13)


def test_static_loads_of_other_masses_by_hand():
    # a heavier carbody changes the pivot and suspension loads by hand as well
    w = Y25Wagon(Mc=24000.0, Mf=1800.0)
    st = w.static_state()
    np.testing.assert_allclose(st.wheel_loads_N, (24000 / 4 + 1800 / 2 + m_ws) * g, rtol=1e-13)
    np.testing.assert_allclose(st.pivot_compression_m, 24000 * g / 2 / kp, rtol=1e-13)


# ------------------------------------------------------------- natural frequencies
def test_natural_frequencies_all_free_against_the_decoupled_hand_model():
    s = y25_wagon(20.0)
    # symmetric: z_1 = z_2, carbody bounce; antisymmetric: z_1 = -z_2 with carbody pitch
    bounce = _two_dof_hz(Mc, 2 * Mf, 2 * kp, -2 * kp, 2 * kp + 4 * ks)
    pitch = _two_dof_hz(Jc, 2 * Mf, 2 * kp * a * a, -2 * kp * a, 2 * kp + 4 * ks)
    frame_pitch = [math.sqrt(2 * ks * b * b / Jf) / (2 * math.pi)] * 2
    expected = np.sort(bounce + pitch + frame_pitch)
    np.testing.assert_allclose(natural_frequencies_hz(s), expected, rtol=1e-12)
    np.testing.assert_allclose(s.natural_frequencies_hz, expected, rtol=1e-12)
    M, K, _ = _hand_matrices()
    lam = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
    np.testing.assert_allclose(np.sqrt(lam) / (2 * math.pi), expected, rtol=1e-12)


def test_natural_frequencies_all_stuck_carbody_on_its_pivots():
    s = y25_wagon(20.0)
    f = natural_frequencies_hz(s, stuck=[True] * 4)
    expected = np.sort([math.sqrt(2 * kp / Mc), math.sqrt(2 * kp * a * a / Jc)]) / (2 * math.pi)
    np.testing.assert_allclose(f, expected, rtol=1e-12)  # 7.656 Hz pitch, 8.219 Hz bounce


def test_natural_frequencies_one_bogie_stuck_against_the_reduced_hand_model():
    s = y25_wagon(20.0)
    f = natural_frequencies_hz(s, stuck=[True, True, False, False])  # frame 1 held
    M, K, _ = _hand_matrices()
    keep = [0, 1, 4, 5]
    lam = np.sort(np.linalg.eigvals(np.linalg.solve(M[np.ix_(keep, keep)], K[np.ix_(keep, keep)])).real)
    np.testing.assert_allclose(f, np.sqrt(lam) / (2 * math.pi), rtol=1e-12)
    with pytest.raises(ValidationError, match="^stuck"):
        natural_frequencies_hz(s, stuck=[True])


# -------------------------------------------------------- the 1/8 model (linear part)
FREQS_HZ = (0.5, 2.0, 2.7, 6.0, 9.0, 15.0, 25.0)


def _in_phase_linear(structure: Structure, omega: float):
    """With the same unit input at every axle: ``(sum_j G_ij, g_lin_i, x, dQ_i)`` per axle,
    the contact motion, DOFs and wheel loads without friction."""
    R = Receptance(structure)
    E = -1j  # eta = sin(omega t)
    P = sum(np.asarray(it.b) * it.k * E for it in structure.inputs)
    if structure.inertial is not None:
        P = P + omega**2 * structure.M @ np.asarray(structure.inertial) * E
    S = np.array([c.track_gain * E for c in structure.contacts])
    G = R.contact(omega)
    x = R.solve(omega, P)
    glin = R.contact_linear(omega, P, S)
    dQ = np.array([-(omega**2) * w.m * E - (np.asarray(w.kx) @ x + 1j * omega * np.asarray(w.cx) @ x
                                            - (w.k_track + 1j * omega * w.c_track) * E)
                   for w in structure.wheels])
    return G.sum(axis=1), glin, x, dQ


def test_sinusoid_of_wavelength_2b_puts_all_axles_in_phase():
    s = y25_wagon(kmh_to_m_s(73.0))
    F = s.forcing(Sinusoid(1e-3, 2 * b).track(kmh_to_m_s(73.0)))
    np.testing.assert_allclose(F.S[0], F.S[0, 0], rtol=1e-13)
    np.testing.assert_allclose(F.Y[0], F.Y[0, 0], rtol=1e-13)


@pytest.mark.parametrize("kp_test", [2.0e7, 1.0e9])
def test_in_phase_wagon_is_four_two_mass_models(kp_test):
    """Exact at any pivot stiffness: each axle of the wagon with all axles in phase is the
    two-mass model with the per-axle shares Mc/4, Mf/2, kp/2, cp/2, 2k, 2N."""
    wagon = y25_wagon(20.0, kp=kp_test)
    share = y25_2dof(Mc=Mc / 4, Mf=Mf / 2, kp=kp_test / 2, cp=cp / 2, k=ks, N=2 * 9126.0, m_wheel=m_ws)
    for f in FREQS_HZ:
        w = 2 * math.pi * f
        Gs, glin, x, dQ = _in_phase_linear(wagon, w)
        G2, glin2, x2, dQ2 = _in_phase_linear(share, w)
        np.testing.assert_allclose(Gs, G2[0], rtol=1e-11)
        np.testing.assert_allclose(glin, glin2[0], rtol=1e-11)
        np.testing.assert_allclose(dQ, dQ2[0], rtol=1e-11)
        # the pitch DOFs stay at rest; bounces as the two-mass model's
        assert np.max(np.abs(x[[1, 3, 5]])) * a < 1e-12 * np.max(np.abs(x))
        np.testing.assert_allclose(x[[0, 2, 4]], [x2[0], x2[1], x2[1]], rtol=1e-11)


def test_stiff_pivots_reduce_to_the_one_mass_model_with_the_mass_share():
    """kp -> oo: per wheel the seed's one-mass model with M = Mc/8 + Mf/4 = 2275 kg,
    m = 650 kg: sum_j G_ij = G_1/8 / 2 (the axle's friction force is 2 mu N), g_lin and
    dQ / Q0 equal; the difference falls as 1 / kp."""
    seed = Structure.from_oscillator(Oscillator(M=Mc / 8 + Mf / 4, m=m_ws / 2, k=830e3, mu_s=0.204,
                                                mu_k=0.17, N=9126.0))
    Q0_seed = seed.wheels[0].static_load_N
    errs = {}
    for kp_test in (1e9, 1e10, 1e11):
        wagon = y25_wagon(20.0, kp=kp_test)
        Q0 = wagon.wheels[0].static_load_N
        assert Q0 == pytest.approx(2 * Q0_seed, rel=1e-13)
        e = 0.0
        for f in FREQS_HZ:
            w = 2 * math.pi * f
            Gs, glin, _, dQ = _in_phase_linear(wagon, w)
            G1, glin1, _, dQ1 = _in_phase_linear(seed, w)
            e = max(e, np.max(np.abs(Gs / (G1[0] / 2) - 1)), np.max(np.abs(glin / glin1[0] - 1)),
                    np.max(np.abs((dQ / Q0) / (dQ1[0] / Q0_seed) - 1)))
        errs[kp_test] = e
    # measured (max over 0.5-25 Hz, at 25 Hz): 1.6e-1 at kp = 1e9, 1.55e-2 at 1e10, 1.55e-3 at 1e11
    assert errs[1e11] < 1.6e-3
    assert 8 < errs[1e9] / errs[1e10] < 12 and 8 < errs[1e10] / errs[1e11] < 12


def test_at_the_real_pivot_stiffness_the_one_mass_model_holds_only_well_below_the_pivot_mode():
    seed = Structure.from_oscillator(Oscillator(M=Mc / 8 + Mf / 4, m=m_ws / 2, k=830e3, mu_s=0.204,
                                                mu_k=0.17, N=9126.0))
    wagon = y25_wagon(20.0)

    def dev(f):
        w = 2 * math.pi * f
        return abs(_in_phase_linear(wagon, w)[0][0] / (_in_phase_linear(seed, w)[0][0] / 2) - 1)

    # measured: 8.5e-5 at 0.5 Hz, 4.1e-2 at 2 Hz, 0.56 at 6 Hz
    assert dev(0.5) < 1e-4 and 0.03 < dev(2.0) < 0.05 and dev(6.0) > 0.5


# ------------------------------------------------------------------------ the preset
def test_preset_registered_at_the_default_speed():
    assert "y25-wagon" in structure_preset_names()
    assert structure_preset("y25-wagon").as_dict() == y25_wagon(80.0 / 3.6).as_dict()


@pytest.mark.parametrize("call, field", [
    (lambda: y25_wagon(0.0), "speed_m_s"),
    (lambda: y25_wagon(20.0, Mc=-1.0), "Mc"),
    (lambda: y25_wagon(20.0, b=5.0), "b"),
    (lambda: y25_wagon(20.0, mu_k=0.3), "mu_s"),
    (lambda: y25_wagon(20.0, units=0), "units"),
    (lambda: y25_wagon(20.0, mass=1.0), "mass"),
])
def test_validation(call, field):
    with pytest.raises(ValidationError) as e:
        call()
    assert e.value.field == field and "\n" not in str(e.value)


# ------------------------------------------------- the 1/8 model, phase by phase
@pytest.mark.parametrize("mode", [(0, 0, 0, 0), (1, 1, 1, 1), (-1, -1, -1, -1)])
def test_in_phase_wagon_phase_flows_are_the_two_mass_model_s(mode):
    """One phase of the motion (all stuck, or all slipping the same way) from the same
    state under an in-phase track: the wagon's exact flow (hbfric.timedomain.mdof) is
    the per-axle two-mass model's -- contact motion, constraint forces, bounces. What
    this does not yet show: that the switching between phases, and so the stick-slip
    steady state, reduces too (for the N-DOF solvers)."""
    from hbfric.solution import Phase
    from hbfric.timedomain.mdof import PhaseSystem

    V = 6.0 * 2 * b  # 6 Hz on a 1.8 m sinusoid: every axle in phase
    track = Sinusoid(1.5e-3, 2 * b).track(V)
    wagon = y25_wagon(V)
    share = y25_2dof(Mc=Mc / 4, Mf=Mf / 2, kp=kp / 2, cp=cp / 2, k=ks, N=2 * 9126.0, m_wheel=m_ws)
    phases = tuple(Phase(p) for p in mode)
    # (a stuck phase takes the frame's velocity from the track, whatever v0 says)
    x0_2, v0_2 = np.array([-1e-4, 2e-4]), np.array([0.01, -0.02])
    x0 = np.array([x0_2[0], 0, x0_2[1], 0, x0_2[1], 0])
    v0 = np.array([v0_2[0], 0, v0_2[1], 0, v0_2[1], 0])
    fw = PhaseSystem(wagon, wagon.forcing(track), phases).start(0.3, x0, v0)
    f2 = PhaseSystem(share, share.forcing(track), phases[:1]).start(0.3, x0_2, v0_2)
    t = np.linspace(0.3, 0.5, 201)
    g2, F2 = f2.contact_displacement(t)[:, 0], f2.contact_force(t)[:, 0]
    scale_g, scale_f = np.max(np.abs(g2)), 2 * 9126.0 * 0.204
    for i in range(4):
        np.testing.assert_allclose(fw.contact_displacement(t)[:, i], g2, rtol=0, atol=1e-10 * scale_g)
        np.testing.assert_allclose(fw.contact_force(t)[:, i], F2, rtol=0, atol=1e-10 * scale_f)
    x, _ = fw.state(t)
    x2, _ = f2.state(t)
    np.testing.assert_allclose(x[:, [0, 2, 4]], x2[:, [0, 1, 1]], rtol=0, atol=1e-10 * np.max(np.abs(x2)))

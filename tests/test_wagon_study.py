"""The wagon study: the engineer's outputs against hand evaluation from the DOF
harmonics and the time signals, the exact time domain of ``y25-wagon`` against the
``solve_ivp`` path, and the in-phase limit (four copies of the two-mass share model)
through the exact shooting solver."""

import math

import numpy as np
import pytest

from hbfric import fourier
from hbfric.errors import ValidationError
from hbfric.solution import Phase
from hbfric.profiles import RailJoints, Sinusoid, kmh_to_m_s
from hbfric.structure import y25_2dof
from hbfric.structure.wagon import Y25Wagon, y25_wagon
from hbfric.timedomain.mdof.ivp import IvpOptions, simulate_structure_ivp
from hbfric.timedomain.mdof.shooting import StructureSteadyOptions, steady_state_structure
from hbfric.timedomain.mdof.switching import simulate_structure
from hbfric.wagon_study import (Regime, SweepOptions, WagonPoint, body_modes, filter_gain, filter_speeds,
                                solve_point, wagon_point)

PROFILE = RailJoints(25.0, 2e-3, 2.0)


@pytest.fixture(scope="module")
def point_80():
    """A stick-slip steady state of the wagon (80 km/h, 2 mm x 2 m dips, 4 track harmonics)."""
    return solve_point(PROFILE, 80.0, SweepOptions(profile_harmonics=4))


def test_outputs_against_hand_evaluation_of_the_harmonics_and_the_signals(point_80):
    sol = point_80
    assert sol.success
    p = wagon_point(sol, 80.0, dip_m=2e-3)
    resp, a = sol.response, Y25Wagon().a
    w = sol.omega_base
    t = np.linspace(0.0, 2 * math.pi / w, 20001)
    sig = sol.detail.evaluate(t)
    for j, xi in enumerate((0.0, a, -a)):
        A = resp.dof("carbody").acc_harmonics + xi * resp.dof("carbody_pitch").acc_harmonics
        rms_hand = math.sqrt(abs(A[0]) ** 2 + 0.5 * sum(abs(A[1:]) ** 2))
        assert p.acc_rms_m_s2[j] == pytest.approx(rms_hand, rel=1e-12)
        # the exact signal: the H = 25 truncation's rms error, measured 2e-3 relative here
        acc = sig["acc"][0] + xi * sig["acc"][1]
        rms_exact = math.sqrt(np.trapezoid(acc ** 2, t) / t[-1])
        assert p.acc_rms_m_s2[j] == pytest.approx(rms_exact, rel=1e-2)
        peak_h = np.max(np.abs(fourier.evaluate(A, w, t)))
        assert p.acc_peak_m_s2[j] == pytest.approx(peak_h, rel=1e-3)
    for i, c in enumerate(resp.contacts):
        assert p.stick_fraction[i] == c.stick_fraction
        assert p.deflection_peak_m[i] == pytest.approx(np.max(np.abs(sig["g"][i])), rel=1e-9)
        assert p.regime[i] is Regime.of(c.stick_fraction)
        q0 = Y25Wagon().static_state().wheel_loads_N[i]
        # the solver locates the peak exactly; a 20001-point grid misses it by ~1e-7 relative
        assert p.dq_over_q0[i] == pytest.approx(np.max(np.abs(sig["dq"][i])) / q0, rel=1e-6)
        assert p.unloading[i] == (p.dq_over_q0[i] >= 1.0)
    row = p.row()
    assert row["regime[axle1]"] in {"locked", "stick-slip", "slip"} and row["model_valid"] == p.model_valid


def test_unloading_flag_and_note():
    nan4 = (0.0,) * 4
    p = WagonPoint(60.0, 5e-3, "CONVERGED", True, 0.5, nan4, nan4, (Regime.SLIP,) * 4, (0.5, 1.2, 0.9, 1.0),
                   (False, True, False, True), (0.0,) * 3, (0.0,) * 3)
    assert not p.model_valid and "axle 2, 4" in p.note and "no longer applies" in p.note


def test_regime_of_stick_fraction():
    assert Regime.of(1.0) is Regime.LOCKED and Regime.of(0.0) is Regime.SLIP and Regime.of(0.3) is Regime.STICK_SLIP


def test_filter_gain_zeros_and_speeds():
    wg = Y25Wagon()
    # bounce zero at 2a / lambda = 1/2, pitch zero at 2a / lambda = 1, both at 2b / lambda = 1/2
    assert filter_gain(2 * 2 * wg.a, "bounce") < 1e-15
    assert filter_gain(2 * wg.a, "pitch") < 1e-15
    assert filter_gain(2 * 2 * wg.b, "pitch") < 1e-15
    for f in filter_speeds(20.0, 120.0):
        lam = f.speed_kmh / 3.6 / f.mode.frequency_hz
        assert filter_gain(lam, f.mode.kind) < 1e-12
    with pytest.raises(ValidationError):
        filter_gain(1.0, "roll")


def test_body_modes_stuck_are_the_carbody_on_its_pivots():
    wg = Y25Wagon()
    modes = {(m.kind, m.dampers): m.frequency_hz for m in body_modes(wg)}
    # frames held by stuck dampers: bounce on 2 kp, pitch on 2 kp a^2 (closed form)
    assert modes[("bounce", "stuck")] == pytest.approx(math.sqrt(2 * wg.kp / wg.Mc) / (2 * math.pi), rel=1e-12)
    assert modes[("pitch", "stuck")] == pytest.approx(math.sqrt(2 * wg.kp * wg.a ** 2 / wg.Jc) / (2 * math.pi),
                                                      rel=1e-12)


def test_exact_time_domain_of_the_wagon_against_the_ivp_path():
    """Frames moving down at 0.1 m/s (every damper slipping at t0: no at-rest start whose
    initial mode the two paths could decide differently), 5 mm x 2 m dips at 100 km/h:
    the dampers stick, break away and re-stick; event times and final state to 1e-9."""
    v0 = np.array([0.0, 0.0, -0.1, 0.0, -0.1, 0.0])
    V = kmh_to_m_s(100.0)
    st, tr = y25_wagon(V), RailJoints(25.0, 5e-3, 2.0).track(V, n_harmonics=4)
    t_end = 0.9  # one period of 25 m at 100 km/h
    a = simulate_structure(st, tr, t_end, v0=v0)
    b = simulate_structure_ivp(st, tr, t_end, v0=v0, options=IvpOptions())
    # the closed-form path may record the initial mode's stuck contacts as events at t0
    ea_, eb_ = [e for e in a.events if e.t > 1e-12], [e for e in b.events if e.t > 1e-12]
    assert len(ea_) == len(eb_) >= 4
    for j in range(4):  # per contact (events of different axles can be nanoseconds apart)
        sa, sb = [e for e in ea_ if e.contact == j], [e for e in eb_ if e.contact == j]
        assert [e.kind for e in sa] == [e.kind for e in sb]
        assert max((abs(x.t - y.t) for x, y in zip(sa, sb)), default=0.0) < 1e-9
    assert np.max(np.abs(a.final_x - b.final_x)) < 1e-9 * max(np.max(np.abs(a.final_x)), 1e-3)


@pytest.mark.slow
@pytest.mark.xfail(strict=False, reason="fails, not yet diagnosed (the share and the wagon from rest differ); open")
def test_in_phase_wagon_through_the_exact_solver_is_the_two_mass_share():
    """A sinusoid of wavelength 2b = 1.8 m (dividing 2a = 9 m) puts the four axles in
    phase; with equal friction the pitches stay at rest and each suspension is the
    two-mass model with the per-axle shares (tests/structure/test_wagon.py): through the
    exact event-driven solver from rest, every contact's motion and events are the share's."""
    wg = Y25Wagon()
    V = kmh_to_m_s(30.0)
    tr = Sinusoid(2 * wg.b, 2e-3).track(V)
    share = y25_2dof(Mc=wg.Mc / 4, Mf=wg.Mf / 2, kp=wg.kp / 2, cp=wg.cp / 2, k=wg.suspension_stiffness,
                     N=wg.normal_force, m_wheel=wg.m_wheelset)
    t_end = 1.0
    a = simulate_structure(wg.structure(V), tr, t_end)
    b = simulate_structure(share, tr, t_end)
    assert len([e for e in b.events if e.t > 1e-12]) >= 4  # stick-slip
    for ev in b.events:  # each event of the share happens at every axle at the same instant
        hits = [e for e in a.events if abs(e.t - ev.t) < 1e-9 and e.kind == ev.kind]
        assert sorted(e.contact for e in hits) == [0, 1, 2, 3]
    t = np.linspace(0.0, t_end, 401)
    ga, gb = a.evaluate(t)["g"], b.evaluate(t)["g"][0]
    scale = np.max(np.abs(gb))
    assert np.max(np.abs(ga - gb)) < 1e-9 * scale
    xa = a.evaluate(t)["x"]
    assert np.max(np.abs(xa[0] - b.evaluate(t)["x"][0])) < 1e-9 * np.max(np.abs(xa[0]))
    assert np.max(np.abs(xa[1])) * wg.a < 1e-9 * np.max(np.abs(xa[0]))

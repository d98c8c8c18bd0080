"""Tests of the closed-form phases of a multi-DOF structure
(:mod:`hbfric.timedomain.mdof.phases`), each against an independent result: the 1-DOF
closed form of :mod:`hbfric.timedomain.closed_form` (a different formula), a textbook
resonance solution, ``solve_ivp`` of the constrained equations of motion written here
from the physics, and finite differences of the flow (exact here: a mode's flow is
affine in its initial state).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hbfric.errors import SolverError, ValidationError
from hbfric.model import Harmonic, Oscillator, Track, preset
from hbfric.solution import Phase
from hbfric.structure import Contact, Structure, structure_preset
from hbfric.timedomain.closed_form import SlipConstants, SlipPiece
from hbfric.timedomain.mdof.phases import PhaseSystem, phase_system

from .systems import chain3, two_track

ST, SN, SP = Phase.STICK, Phase.SLIP_NEGATIVE, Phase.SLIP_POSITIVE


@pytest.mark.parametrize("osc", [preset("y25-empty"), Oscillator(M=1.5, m=0.4, k=60.0, c=0.9, mu_s=0.3,
                                                                 mu_k=0.2, N=2.0)], ids=["y25", "damped"])
@pytest.mark.parametrize("s", [1, -1])
def test_one_dof_slip_equals_the_seed_closed_form(osc, s):
    st = Structure.from_oscillator(osc)
    tr = Track((Harmonic(0.004, 0.8 * osc.f0), Harmonic(0.001, 2.3 * osc.f0, 0.4)))
    flow = PhaseSystem(st, st.forcing(tr), (Phase(s),)).start(0.37, [0.002], [-0.01])
    ref = SlipPiece(SlipConstants(osc, tr), 0.37, 0.002, -0.01, s)
    t = 0.37 + np.linspace(0.0, 3.0 / osc.f0, 41)
    x, v = flow.state(t)
    u, du, ddu = ref.derivs(t - 0.37, 2)
    # both are exact closed forms: rounding of sums of O(1e-3 m) terms over 3 periods
    np.testing.assert_allclose(x[:, 0], u, rtol=0, atol=1e-14)
    np.testing.assert_allclose(v[:, 0], du, rtol=0, atol=1e-12 * np.max(np.abs(du)))
    np.testing.assert_allclose(flow.acceleration(t)[:, 0], ddu, rtol=0, atol=1e-12 * np.max(np.abs(ddu)))
    np.testing.assert_allclose(flow.contact_force(t)[:, 0], s * osc.kinetic_friction, rtol=0, atol=0)


def test_one_dof_stick_force_is_the_hold_force():
    osc = preset("y25-empty")
    st = Structure.from_oscillator(osc)
    tr = Track.harmonic(0.001, 2.5)
    flow = PhaseSystem(st, st.forcing(tr), (ST,)).start(0.1, [3e-4], [0.0])
    t = np.linspace(0.1, 0.6, 17)
    x, v = flow.state(t)
    assert np.all(x[:, 0] == 3e-4) and np.all(v == 0.0)
    hold = osc.k * 3e-4 + osc.M * tr.eta_ddot(t)
    np.testing.assert_allclose(flow.contact_force(t)[:, 0], -hold, rtol=0, atol=1e-12 * np.max(np.abs(hold)))


def test_exact_resonance_is_secular():
    """``u'' + w0^2 u = -r - a w0^2 sin(w0 t)`` (``M = 1``, the inertial load at resonance)
    from rest: ``u = -r (1 - cos w0 t)/w0^2 + a w0 (sin(w0 t)/w0 - t cos(w0 t)) / 2``."""
    w0 = 2.0 * math.pi
    osc = Oscillator(M=1.0, m=0.1, k=w0 * w0, mu_s=0.3, mu_k=0.2, N=1.0)
    st = Structure.from_oscillator(osc)
    a = 0.01
    tr = Track.harmonic(a, 1.0)  # eta = a sin(w0 t): the load -M eta'' = a w0^2 sin(w0 t)
    flow = PhaseSystem(st, st.forcing(tr), (SP,)).start(0.0, [0.0], [0.0])
    t = np.linspace(0.0, 20.0, 201)
    r = osc.kinetic_friction
    exact = -r * (1 - np.cos(w0 * t)) / w0**2 + 0.5 * a * w0 * (np.sin(w0 * t) / w0 - t * np.cos(w0 * t))
    np.testing.assert_allclose(flow.state(t)[0][:, 0], exact, rtol=0, atol=1e-13 * np.max(np.abs(exact)))
    assert flow.x.B.shape[0] == 1  # the mode lambda = +i w0 is kept in the secular form


def _ivp_reference(st: Structure, tr: Track, mode, t0, x0, v0, t1):
    """``solve_ivp`` of ``M x'' = p - C x' - K x - W_L f_L - W_S f_S`` with the stuck
    contacts' constraint ``W_S^T x'' = s_S''(t)`` solved for ``f_S`` at every step (the
    Lagrange-multiplier form, not the null-space reduction of the code)."""
    fo = st.forcing(tr)
    M, C, K, W = st.M, st.damping, st.stiffness, st.W
    S = [j for j, p in enumerate(mode) if p == ST]
    fL = np.array([int(p) * c.kinetic_friction for p, c in zip(mode, st.contacts)])
    Mi = np.linalg.inv(M)

    def forces(t, x, v):
        p = np.real(np.exp(1j * fo.omegas * t) @ fo.P)
        base = p - C @ v - K @ x - W @ fL
        if not S:
            return base, np.zeros(0)
        WS = W[:, S]
        sdd = np.real((np.exp(1j * fo.omegas * t) * (1j * fo.omegas) ** 2) @ fo.S[:, S])
        fS = np.linalg.solve(WS.T @ Mi @ WS, WS.T @ Mi @ base - sdd)
        return base - WS @ fS, fS

    def rhs(t, y):
        n = len(x0)
        a = Mi @ forces(t, y[:n], y[n:])[0]
        return np.concatenate([y[n:], a])

    sol = solve_ivp(rhs, (t0, t1), np.concatenate([x0, v0]), method="DOP853", rtol=1e-13, atol=1e-16,
                    dense_output=True)
    return sol, forces


CASES = [
    ("y25-2dof", (SP,)), ("y25-2dof", (ST,)), ("y25-2dof", (SN,)),
    ("chain3", (SP, SN)), ("chain3", (ST, SP)), ("chain3", (SN, ST)), ("chain3", (ST, ST)),
]


def _case(name):
    if name == "y25-2dof":
        st = structure_preset("y25-2dof")
        return st, Track((Harmonic(0.003, 7.0), Harmonic(0.0005, 19.0, 0.3))), 0.05
    return chain3(), two_track(), 1.5


def _consistent_state(st, tr, mode, t0, x0, v0):
    """Project ``v0`` so the stuck contacts move with their track (``g_j' = 0``)."""
    fo = st.forcing(tr)
    S = [j for j, p in enumerate(mode) if p == ST]
    if not S:
        return np.asarray(v0, float)
    WS = st.W[:, S]
    sd = np.real((np.exp(1j * fo.omegas * t0) * 1j * fo.omegas) @ fo.S[:, S])
    v0 = np.asarray(v0, float)
    return v0 - WS @ np.linalg.solve(WS.T @ WS, WS.T @ v0 - sd)


@pytest.mark.parametrize("name,mode", CASES)
def test_flow_matches_solve_ivp_of_the_constrained_equations(name, mode):
    st, tr, span = _case(name)
    n = st.n_dofs
    t0 = 0.21
    x0 = np.linspace(1e-3, -2e-3, n)
    v0 = _consistent_state(st, tr, mode, t0, x0, np.linspace(-0.02, 0.03, n))
    flow = phase_system(st, st.forcing(tr), mode).start(t0, x0, v0)
    sol, forces = _ivp_reference(st, tr, mode, t0, x0, v0, t0 + span)
    t = np.linspace(t0, t0 + span, 23)
    x, v = flow.state(t)
    ref = sol.sol(t).T
    scale_x = np.max(np.abs(ref[:, :n]))
    scale_v = np.max(np.abs(ref[:, n:]))
    # DOP853 at rtol 1e-13 over a few dozen oscillations: its error is ~1e-11 relative
    np.testing.assert_allclose(x, ref[:, :n], rtol=0, atol=1e-10 * scale_x)
    np.testing.assert_allclose(v, ref[:, n:], rtol=0, atol=1e-10 * scale_v)
    # contact forces: the multiplier form at the exact state vs the closed-form series
    f = flow.contact_force(t)
    a = flow.acceleration(t)
    S = [j for j, p in enumerate(mode) if p == ST]
    for i, ti in enumerate(t):
        total, fS = forces(ti, x[i], v[i])
        np.testing.assert_allclose(a[i], np.linalg.solve(st.M, total), rtol=0,
                                   atol=1e-11 * np.max(np.abs(a)))
        np.testing.assert_allclose(f[i, S], fS, rtol=0, atol=1e-11 * max(1.0, np.max(np.abs(fS), initial=0.0)))
    # the stuck contacts hold their g, the constraint form agrees with the state form
    g = flow.contact_displacement(t)
    for j in S:
        np.testing.assert_allclose(g[:, j], g[0, j], rtol=0, atol=1e-14 * max(1.0, np.max(np.abs(x))))
        np.testing.assert_allclose(flow.contact_velocity(t)[:, j], 0.0, atol=1e-13 * scale_v)
    ps = flow.system
    for i in (0, 7, 22):
        np.testing.assert_allclose(ps.constraint_force_of(t[i], x[i], v[i]), f[i, S], rtol=0,
                                   atol=1e-10 * max(1.0, np.max(np.abs(f))))


@pytest.mark.parametrize("name,mode", CASES)
def test_transition_is_the_derivative_of_the_flow(name, mode):
    """The flow of a mode is affine in ``(x0, v0)`` (stuck values following ``x0``), so a
    finite difference of any step is its exact derivative up to rounding."""
    st, tr, span = _case(name)
    n = st.n_dofs
    ps = phase_system(st, st.forcing(tr), mode)
    t0, t1 = 0.13, 0.13 + 0.37 * span
    x0 = np.linspace(2e-3, -1e-3, n)
    v0 = np.linspace(0.01, -0.02, n)
    Phi = ps.start(t0, x0, v0).transition(t1)
    base = np.concatenate(ps.start(t0, x0, v0).state(t1))
    fd = np.empty((2 * n, 2 * n))
    for k in range(2 * n):
        dz = np.zeros(2 * n)
        dz[k] = 1e-3
        fd[:, k] = (np.concatenate(ps.start(t0, x0 + dz[:n], v0 + dz[n:]).state(t1)) - base) / 1e-3
    np.testing.assert_allclose(Phi, fd, rtol=0, atol=1e-9 * np.max(np.abs(Phi)))


@pytest.mark.parametrize("name,mode", CASES)
def test_derivative_bounds_hold(name, mode):
    st, tr, span = _case(name)
    n = st.n_dofs
    x0 = np.linspace(1e-3, -2e-3, n)
    v0 = _consistent_state(st, tr, mode, 0.0, x0, np.linspace(-0.02, 0.03, n))
    flow = phase_system(st, st.forcing(tr), mode).start(0.0, x0, v0)
    tau = np.linspace(0.0, span, 4001)
    for ser in (flow.x, flow.g, flow.f_stuck):
        for k in range(5):
            vals = np.max(np.abs(ser(tau, k)), axis=0) if ser.dim else np.zeros(0)
            assert np.all(vals <= ser.bound(k, span) * (1 + 1e-12) + 1e-300)
        # the scalar path equals the array path (values and bounds)
        for j in range(ser.dim):
            c = ser.component(j)
            for k in range(5):
                for tm in (0.0, 0.3 * span, span):
                    assert c.bound1(k, tm) == pytest.approx(float(ser.bound(k, tm)[j]), rel=1e-13)
            for k in range(4):
                assert ser.scalar(0.31 * span, k, j) == pytest.approx(ser(np.array([0.31 * span]), k)[0, j],
                                                                      rel=1e-12, abs=1e-14 * ser.bound(k, span)[j])


def test_free_slip_stops_after_half_a_period():
    """Undamped 2-DOF with the contact to the ground, released from rest in the slowest
    mode shape's direction ... the 1-DOF limit: a rigid pair (one mass) slips for half a
    period ``pi / w0`` of ``(K, M)``."""
    osc = Oscillator(M=2.0, m=0.1, k=50.0, mu_s=0.3, mu_k=0.2, N=1.0)
    st = Structure.from_oscillator(osc)
    ps = PhaseSystem(st, st.forcing(Track.flat()), (SN,))
    ev = ps.start(0.0, [0.1], [0.0]).next_event(10.0, started_at_boundary=(0,))
    assert ev.contact == 0 and not ev.stuck
    assert ev.t == pytest.approx(math.pi / osc.omega0, rel=1e-14)


def test_breakaway_event_time():
    """Stuck 1-DOF under ``-M eta''``: breakaway when ``|k u_s + M eta''(t)| = mu_s N``."""
    osc = preset("y25-empty")
    st = Structure.from_oscillator(osc)
    w = 2 * math.pi * 3.0
    a = 2.0 * osc.static_friction / (osc.M * w * w)  # A = 2
    tr = Track.harmonic(a, 3.0)
    ev = PhaseSystem(st, st.forcing(tr), (ST,)).start(0.0, [0.0], [0.0]).next_event(1.0)
    # M a w^2 |sin(w t)| = mu_s N at sin(w t) = 1/2
    assert ev.stuck and ev.contact == 0
    assert ev.t == pytest.approx(math.asin(0.5) / w, rel=1e-12)


def test_defective_and_dependent_modes_are_refused():
    # critically damped: c = 2 sqrt(k M)
    st = Structure(dofs=("u",), M=[[1.0]], K=[[4.0]], C=[[4.0]], contacts=(Contact("c", (1.0,), 0.3, 0.2, 1.0),))
    with pytest.raises(SolverError, match="defective"):
        PhaseSystem(st, st.forcing(Track.flat()), (SP,))
    two = Structure(dofs=("a",), M=[[1.0]], K=[[3.0]],
                    contacts=(Contact("c1", (1.0,), 0.3, 0.2, 1.0), Contact("c2", (2.0,), 0.3, 0.2, 1.0)))
    with pytest.raises(SolverError, match="dependent_contacts"):
        PhaseSystem(two, two.forcing(Track.flat()), (ST, ST))
    PhaseSystem(two, two.forcing(Track.flat()), (ST, SP))  # one of them stuck is fine
    with pytest.raises(ValidationError, match="mode"):
        PhaseSystem(two, two.forcing(Track.flat()), (ST,))


def test_phase_systems_are_cached_per_mode():
    st = structure_preset("y25-2dof")
    fo = st.forcing(Track.harmonic(0.001, 5.0))
    assert phase_system(st, fo, (SP,)) is phase_system(st, fo, (1,))
    assert phase_system(st, fo, (SP,)) is not phase_system(st, fo, (SN,))

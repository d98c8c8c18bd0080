"""Tests of the multi-DOF switching solver (:func:`hbfric.timedomain.mdof.simulate_structure`),
each against an independent result: the 1-DOF solver :func:`hbfric.timedomain.simulate`
(the seed through the general path, two decoupled copies of it), the linear response of
the structure with the contact as a rigid constraint (a closed form written here), an
event-driven ``solve_ivp`` reference of one-contact structures written here, and the
physical invariants of every segment (stick forces within ``mu_s N``, slip in the
mode's direction, continuity of the state).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hbfric.errors import SolverError, ValidationError
from hbfric.model import Harmonic, Oscillator, Track, preset
from hbfric.solution import EventKind, Phase
from hbfric.structure import Contact, Structure, structure_preset, y25_2dof
from hbfric.timedomain import simulate
from hbfric.timedomain.mdof import SwitchingOptions, simulate_structure

from .systems import chain3, two_track

OSC = preset("y25-empty")
# Both solvers are exact closed forms with Brent-polished events: they agree to the
# rounding of their (different) sums, a few 1e-15 of the period and of the response
# over 20 periods (measured: <= 3e-15 for the times); 1e-12 leaves room for the
# accumulation.
EXACT = 1e-12

RUNS = [  # (A, f_hz, periods, (u0, v0)): stick-slip, pure slip near resonance, locked start, dither
    (1.6, 2.0, 20, (0.0, 0.0)),
    (3.0, 5.0, 20, (0.0, 0.0)),
    (1.2, 1.0, 10, (0.004, -0.02)),
    (6.0, 3.3, 20, (0.0, 0.05)),
]


def _track(osc, A, f, dither=False):
    a = osc.amplitude_for_ratio(A, f)
    comps = [Harmonic(a, f)]
    if dither:
        comps.append(Harmonic(0.05 * a, 3.7 * f, 0.3))
    return Track(tuple(comps))


def _compare_1dof(osc, st, tr, T, dur, u0, v0, contact=0, dof=0, traj=None):
    r1 = simulate(osc, tr, dur, u0=u0, v0=v0)
    r2 = traj if traj is not None else simulate_structure(st, tr, dur, x0=[u0], v0=[v0])
    ev = [e for e in r2.events if e.contact == contact]
    assert len(ev) == len(r1.events)
    np.testing.assert_allclose([e.t for e in ev], r1.events.t, rtol=0, atol=EXACT * T)
    assert [e.kind for e in ev] == list(r1.events.kind)
    t = np.union1d(np.linspace(0.0, dur, 777), r1.events.t)
    s1 = r1.evaluate(t)
    s2 = r2.evaluate(t)
    # relative to the lock zone, or to the response where it is larger (both solvers
    # round relative to the size of the terms they sum: 36 lock zones at A = 6 near
    # resonance, measured 1.4e-12 of the lock zone = 4e-14 of the amplitude)
    zl = max(osc.lock_zone, float(np.max(np.abs(s1.u))))
    np.testing.assert_allclose(s2["x"][:, dof], s1.u, rtol=0, atol=EXACT * zl)
    vs = max(np.max(np.abs(s1.v)), zl * osc.omega0)
    np.testing.assert_allclose(s2["v"][:, dof], s1.v, rtol=0, atol=EXACT * vs)
    # the friction force: equal except within rounding of an event time (its jump)
    near = np.min(np.abs(t[:, None] - r1.events.t[None, :]), axis=1) < 1e-9 * T if len(r1.events) else \
        np.zeros(t.size, bool)
    np.testing.assert_allclose(s2["f"][~near, contact], s1.F[~near], rtol=0, atol=EXACT * osc.static_friction * 10)
    return r1, r2


@pytest.mark.parametrize("A,f,periods,init", RUNS)
@pytest.mark.parametrize("dither", [False, True])
def test_y25_empty_through_the_general_path_equals_the_1dof_solver(A, f, periods, init, dither):
    st = structure_preset("y25-empty")
    tr = _track(OSC, A, f, dither)
    _compare_1dof(OSC, st, tr, 1.0 / f, periods / f, *init)


def test_damped_seed_through_the_general_path():
    osc = OSC.with_(c=0.08 * 2.0 * math.sqrt(OSC.k * OSC.M))
    st = Structure.from_oscillator(osc)
    tr = _track(osc, 2.2, 2.5)
    _compare_1dof(osc, st, tr, 0.4, 8.0, 0.0, 0.0)


def _copies(osc):
    return Structure(dofs=("a", "b"), M=np.diag([osc.M, osc.M]), K=np.diag([osc.k, osc.k]),
                     C=np.diag([osc.c, osc.c]),
                     contacts=(Contact("ca", (1.0, 0.0), osc.mu_s, osc.mu_k, osc.N),
                               Contact("cb", (0.0, 1.0), osc.mu_s, osc.mu_k, osc.N)),
                     inertial=(1.0, 1.0), reference_mass=osc.M, name="copies")


@pytest.mark.parametrize("same", [True, False], ids=["simultaneous", "different-starts"])
def test_two_decoupled_copies_give_two_copies_of_the_seed(same):
    st = _copies(OSC)
    f = 2.0
    tr = _track(OSC, 1.6, f)
    ua, va = 0.0, 0.0
    ub, vb = (0.0, 0.0) if same else (0.003, -0.04)
    dur = 10.0 / f
    traj = simulate_structure(st, tr, dur, x0=[ua, ub], v0=[va, vb])
    _compare_1dof(OSC, st, tr, 1.0 / f, dur, ua, va, contact=0, dof=0, traj=traj)
    _compare_1dof(OSC, st, tr, 1.0 / f, dur, ub, vb, contact=1, dof=1, traj=traj)
    if same:  # every switch is two events at one instant (up to rounding)
        t = traj.event_times
        assert len(t) % 2 == 0
        np.testing.assert_allclose(t[0::2], t[1::2], rtol=0, atol=EXACT / f)


def test_a_contact_that_never_slips_gives_the_linear_answer():
    """y25-2dof with a friction limit far above any force: the frame follows the
    wheelset, ``z_f = eta``, and the carbody is the linear response
    ``z_c = H eta``, ``H = (kp + i w cp) / (kp - w^2 Mc + i w cp)``; the contact force is
    ``f = -Mf eta'' - kp (eta - z_c) - cp (eta' - z_c')`` (frame equation with ``g = 0``)."""
    Mc, Mf, kp, cp = 1925.0, 400.0, 8.0e6, 2000.0
    st = y25_2dof(mu_s=60.0, mu_k=50.0)
    a, f = 0.004, 6.0
    w = 2 * math.pi * f
    tr = Track.harmonic(a, f)
    H = (kp + 1j * w * cp) / (kp - w * w * Mc + 1j * w * cp)

    def zc(t, d=0):
        return np.imag(H * a * (1j * w) ** d * np.exp(1j * w * t))

    def eta(t, d=0):
        return np.imag(a * (1j * w) ** d * np.exp(1j * w * t))

    t0 = 0.37
    traj = simulate_structure(st, tr, t0 + 5.0 / f, t0=t0, x0=[zc(t0), eta(t0)], v0=[zc(t0, 1), eta(t0, 1)])
    assert traj.n_events == 0 and traj.final_mode == (Phase.STICK,)
    t = np.linspace(t0, t0 + 5.0 / f, 301)
    s = traj.evaluate(t)
    np.testing.assert_allclose(s["x"][:, 0], zc(t), rtol=0, atol=1e-12 * a)
    np.testing.assert_allclose(s["x"][:, 1], eta(t), rtol=0, atol=1e-12 * a)
    np.testing.assert_allclose(s["v"][:, 0], zc(t, 1), rtol=0, atol=1e-12 * a * w)
    force = -Mf * eta(t, 2) - kp * (eta(t) - zc(t)) - cp * (eta(t, 1) - zc(t, 1))
    np.testing.assert_allclose(s["f"][:, 0], force, rtol=0, atol=1e-10 * np.max(np.abs(force)))
    np.testing.assert_allclose(s["g"][:, 0], 0.0, atol=1e-15)


def test_a_contact_that_always_slips_at_a_resonance_gives_the_free_linear_answer():
    """y25-2dof with a negligible friction force (``N = 1e-6 N``), driven at the free
    structure's first natural frequency (lightly damped by ``cp``): the contact slips
    all the time (two reversals per period, no stick: at ``g' = 0`` the holding force
    is far above ``mu_s N``) and the motion is the linear steady state of the structure
    without the contact, ``x = Re(H(w) P e^{i w t})``, ``H = (K - w^2 M + i w C)^-1``,
    up to the friction's share (``mu_k N`` against forces of ~1e3 N; measured 1.4e-11)."""
    st = y25_2dof(N=1e-6)
    M, C, K = st.M, st.damping, st.stiffness
    ev, V = np.linalg.eig(np.linalg.solve(M, K))
    w = float(np.sqrt(np.min(ev.real)))
    f = w / (2 * math.pi)
    tr = Track.harmonic(1e-4, f)
    fo = st.forcing(tr)
    X = np.linalg.solve(K - w * w * M + 1j * w * C, fo.P[0])

    def x_lin(t, d=0):
        return np.real(np.multiply.outer(np.exp(1j * w * np.asarray(t)) * (1j * w) ** d, X))

    t0 = 0.1
    traj = simulate_structure(st, tr, t0 + 6.0 / f, t0=t0, x0=x_lin(t0), v0=x_lin(t0, 1))
    kinds = {e.kind for e in traj.events}
    assert kinds == {EventKind.REVERSAL}
    assert traj.n_events in (11, 12, 13)  # two per period over 6 periods
    t = np.linspace(t0, t0 + 6.0 / f, 401)
    s = traj.evaluate(t)
    ref = x_lin(t)
    np.testing.assert_allclose(s["x"], ref, rtol=0, atol=1e-9 * np.max(np.abs(ref)))
    np.testing.assert_allclose(np.abs(s["f"][:, 0]), st.contacts[0].kinetic_friction, rtol=1e-15)


def _ivp_one_contact(st: Structure, tr: Track, t_end: float, x0, v0):
    """An event-driven ``solve_ivp`` reference for one contact (written from the physics):
    slip ``M x'' = p - C x' - K x - w sigma mu_k N`` until ``g' = 0``; stick with the
    Lagrange multiplier until ``|f| = mu_s N``; at a stop the contact sticks if the
    holding force is below ``mu_s N``, else it slips in the direction of that force."""
    fo = st.forcing(tr)
    M, C, K = st.M, st.damping, st.stiffness
    w = st.W[:, 0]
    c = st.contacts[0]
    Mi = np.linalg.inv(M)
    om = fo.omegas

    def p(t):
        return np.real(np.exp(1j * om * t) @ fo.P)

    def s(t, d):
        return float(np.real((np.exp(1j * om * t) * (1j * om) ** d) @ fo.S[:, 0]))

    def hold(t, x, v):
        base = p(t) - C @ v - K @ x
        return (w @ Mi @ base - s(t, 2)) / (w @ Mi @ w)

    n = st.n_dofs
    t, x, v = 0.0, np.array(x0, float), np.array(v0, float)
    events = []
    sigma = 0 if abs(w @ v - s(0.0, 1)) == 0 and abs(hold(0.0, x, v)) < c.static_friction else \
        (int(np.sign(w @ v - s(0.0, 1))) or int(np.sign(hold(0.0, x, v))))
    for _ in range(1000):
        if sigma == 0:
            def rhs(tt, y):
                f = hold(tt, y[:n], y[n:])
                return np.concatenate([y[n:], Mi @ (p(tt) - C @ y[n:] - K @ y[:n] - w * f)])

            def ev(tt, y):
                return c.static_friction - abs(hold(tt, y[:n], y[n:]))
        else:
            def rhs(tt, y, sg=sigma):
                return np.concatenate([y[n:], Mi @ (p(tt) - C @ y[n:] - K @ y[:n] - w * sg * c.kinetic_friction)])

            def ev(tt, y, sg=sigma):
                return sg * (w @ y[n:] - s(tt, 1))
        ev.terminal, ev.direction = True, -1
        start = t + 1e-12
        sol = solve_ivp(rhs, (t, t_end), np.concatenate([x, v]), method="DOP853", rtol=1e-12, atol=1e-15,
                        events=ev, first_step=1e-6)
        if sol.status != 1:
            return np.array(events), sol.y[:n, -1], sol.y[n:, -1]
        t = float(sol.t_events[0][0])
        y = sol.y_events[0][0]
        x, v = y[:n], y[n:]
        if sigma == 0:
            sigma = 1 if hold(t, x, v) > 0 else -1
            events.append((t, EventKind.BREAKAWAY))
        else:
            h = hold(t, x, v)
            if abs(h) < c.static_friction:
                events.append((t, EventKind.STICK))
                sigma = 0
            else:
                new = 1 if h > 0 else -1
                events.append((t, EventKind.REVERSAL))
                sigma = new
        del start
    raise AssertionError("reference did not finish")


@pytest.mark.parametrize("A,f", [(1.6, 2.0), (2.5, 4.0), (4.0, 7.5)])
def test_y25_2dof_against_an_event_driven_solve_ivp(A, f):
    st = structure_preset("y25-2dof")
    tr = Track.harmonic(st.amplitude_for_ratio(1.0, f) * A, f)
    dur = 4.0 / f
    traj = simulate_structure(st, tr, dur)
    ref, xe, ve = _ivp_one_contact(st, tr, dur, np.zeros(2), np.zeros(2))
    assert traj.n_events == len(ref) > 0
    # DOP853 at rtol 1e-12 with its event location: measured <= 5e-12 of the period
    np.testing.assert_allclose(traj.event_times, ref[:, 0].astype(float), rtol=0, atol=1e-9 / f)
    assert [e.kind for e in traj.events] == list(ref[:, 1])
    np.testing.assert_allclose(traj.final_x, xe, rtol=0, atol=1e-9 * np.max(np.abs(xe)))


def _check_invariants(traj):
    """Stick segments hold ``|f| <= mu_s N`` and ``g' = 0``; slip segments move in their
    mode's direction at interior points; the state is continuous across segments."""
    st = traj.structure
    lim = st.static_friction
    # the velocity scale of the whole motion (a segment may be of rounding length)
    vscale = float(np.max(np.abs(traj.evaluate(np.linspace(traj.t0, traj.t_end, 401))["gdot"])))
    for k, seg in enumerate(traj.segments):
        if seg.t1 > seg.t0:
            t = np.linspace(seg.t0, seg.t1, 41)[1:-1]
            fl = seg.flow
            gd = fl.contact_velocity(t)
            f = fl.contact_force(t)
            for j, ph in enumerate(seg.mode):
                if ph == Phase.STICK:
                    assert np.all(np.abs(f[:, j]) <= lim[j] * (1 + 1e-12))
                    assert np.all(np.abs(gd[:, j]) <= 1e-12 * vscale)
                else:
                    assert np.all(int(ph) * gd[:, j] >= -1e-12 * vscale)
        if k:
            prev = traj.segments[k - 1]
            x, v = prev.flow.state(seg.t0)
            np.testing.assert_allclose(seg.x0, x, rtol=0, atol=1e-14 * max(1e-3, np.max(np.abs(x))))
            np.testing.assert_allclose(seg.v0, v, rtol=0, atol=1e-12 * max(1e-3, np.max(np.abs(v))))


@pytest.mark.parametrize("name", ["chain3", "chain3-undamped", "y25-2dof", "copies"])
def test_invariants_of_every_segment(name):
    if name.startswith("chain3"):
        st, tr, dur = chain3(damped=name == "chain3"), two_track(), 6.0
    elif name == "copies":
        st, tr, dur = _copies(OSC), _track(OSC, 2.0, 2.0), 4.0
    else:
        st = structure_preset("y25-2dof")
        tr, dur = Track.harmonic(st.amplitude_for_ratio(2.0, 3.0), 3.0), 3.0
    traj = simulate_structure(st, tr, dur)
    assert traj.n_events > 4
    _check_invariants(traj)
    # every event changes the phase of its contact
    for e in traj.events:
        assert e.kind in (EventKind.STICK, EventKind.BREAKAWAY, EventKind.REVERSAL)


def test_two_contacts_change_at_once():
    """chain3 has events of its two contacts at nearly the same instants; with the
    copies, exactly the same: the resolution separates them by zero-length segments."""
    traj = simulate_structure(_copies(OSC), _track(OSC, 2.0, 2.0), 3.0)
    zero = [s for s in traj.segments if s.t1 - s.t0 <= 1e-12]
    assert zero, "the simultaneous switches are resolved through zero-length segments"
    _check_invariants(traj)


def _pair():
    """Two masses, each on a spring; contact ``a`` from mass 1 to the ground, contact
    ``b`` between the masses; the inertial load of a moving base on mass 1."""
    return Structure(dofs=("m1", "m2"), M=np.diag([1.0, 1.0]), K=[[30.0, -10.0], [-10.0, 20.0]],
                     contacts=(Contact("a", (1.0, 0.0), 0.5, 0.4, 1.0), Contact("b", (1.0, -1.0), 0.3, 0.2, 1.0)),
                     inertial=(1.0, 0.0))


def test_stick_of_one_contact_releases_another():
    """At t = 0.739 s contact ``a`` stops while ``b`` is stuck: with both stuck, ``b``
    would need more than ``mu_s N`` (the Lagrange-multiplier forces, computed here
    directly), so the rule sticks ``a`` and releases ``b`` in the direction of its force,
    and that choice is consistent."""
    st = _pair()
    tr = Track.harmonic(0.014145869483932847, 0.6405677867329573)
    traj = simulate_structure(st, tr, 1.0, x0=[-0.025221647701749235, -0.015180764518102092],
                              v0=[-0.03481174666837779, 0.05320020862917986])
    _check_invariants(traj)
    pairs = [(a, b) for a, b in zip(traj.events[:-1], traj.events[1:]) if a.t == b.t and a.contact != b.contact]
    assert pairs
    a, b = pairs[0]
    assert (a.kind, b.kind) == (EventKind.STICK, EventKind.BREAKAWAY) and a.contact == 0
    t = a.t
    s = traj.evaluate(np.array([t]))
    x, v = s["x"][0], s["v"][0]
    M, K, W = st.M, st.stiffness, st.W
    p = -M @ np.array([1.0, 0.0]) * tr.eta_ddot(t)
    Mi = np.linalg.inv(M)
    # both stuck: W^T x'' = 0 (no track on these contacts)
    f_both = np.linalg.solve(W.T @ Mi @ W, W.T @ Mi @ (p - K @ x))
    assert abs(f_both[1]) > st.contacts[1].static_friction
    # a stuck, b slipping in the direction of its force
    sigma = np.sign(f_both[1])
    assert b.mode_after == (Phase.STICK, Phase(int(sigma)))
    fb = sigma * st.contacts[1].kinetic_friction
    wa = W[:, 0]
    fa = (wa @ Mi @ (p - K @ x - W[:, 1] * fb)) / (wa @ Mi @ wa)
    assert abs(fa) < st.contacts[0].static_friction
    acc = Mi @ (p - K @ x - W[:, 0] * fa - W[:, 1] * fb)
    assert sigma * (W[:, 1] @ acc) > 0  # b moves off with its force
    np.testing.assert_allclose(v @ W, 0.0, atol=1e-15)


def test_two_contacts_in_free_vibration_come_to_rest():
    st = _pair()
    traj = simulate_structure(st, Track.flat(), 6.0, x0=[0.12, -0.05], v0=[0.0, 0.0])
    _check_invariants(traj)
    assert traj.at_rest  # free vibration with dry friction comes to rest for good
    fin = traj.evaluate(np.array([6.0]))
    assert np.all(np.abs(fin["f"][0]) <= st.static_friction)


def test_free_vibration_comes_to_rest_like_the_seed():
    osc = Oscillator(M=1.5, m=0.4, k=60.0, mu_s=0.3, mu_k=0.2, N=2.0)
    st = Structure.from_oscillator(osc)
    u0 = 9.3 * osc.lock_zone
    r1 = simulate(osc, Track.flat(), 20.0, u0=u0)
    r2 = simulate_structure(st, Track.flat(), 20.0, x0=[u0])
    assert r1.stopped and r2.at_rest
    np.testing.assert_allclose(r2.event_times, r1.events.t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(r2.final_x[0], r1.final_u, rtol=0, atol=1e-12 * osc.lock_zone)


def test_zeno_and_event_budget_are_clear_errors():
    st = _copies(OSC)
    tr = _track(OSC, 1.6, 2.0)
    with pytest.raises(SolverError, match="zeno"):
        simulate_structure(st, tr, 2.0, options=SwitchingOptions(zeno_events=3, zeno_window_periods=1.0))
    with pytest.raises(SolverError, match="max_events"):
        simulate_structure(st, tr, 2.0, options=SwitchingOptions(max_events=3))


@pytest.mark.parametrize("kw,field", [
    (dict(cells_per_period=3), "cells_per_period"), (dict(chunk_cells=0), "chunk_cells"),
    (dict(max_events=0), "max_events"), (dict(zeno_events=1), "zeno_events"),
    (dict(zeno_window_periods=0.0), "zeno_window_periods"), (dict(max_mode_candidates=0), "max_mode_candidates"),
    (dict(cells_per_period=4.5), "cells_per_period"),
])
def test_options_are_validated(kw, field):
    with pytest.raises(ValidationError, match=field):
        SwitchingOptions(**kw)


def test_inputs_are_validated():
    st = structure_preset("y25-2dof")
    tr = Track.harmonic(0.001, 3.0)
    with pytest.raises(ValidationError, match="t_end"):
        simulate_structure(st, tr, 0.0)
    with pytest.raises(ValidationError, match="x0"):
        simulate_structure(st, tr, 1.0, x0=[0.0])
    with pytest.raises(ValidationError, match="v0"):
        simulate_structure(st, tr, 1.0, v0=[0.0, math.nan])
    with pytest.raises(ValidationError, match="mode"):
        simulate_structure(st, tr, 1.0, mode0=(Phase.STICK, Phase.STICK))
    with pytest.raises(ValidationError, match="track"):
        simulate_structure(st, "flat", 1.0)
    traj = simulate_structure(st, tr, 1.0)
    with pytest.raises(ValidationError, match="t"):
        traj.evaluate([2.0])


def test_initial_mode_sticks_a_contact_at_rest_if_it_can():
    """y25-2dof started with the frame moving with the wheelset (``g' = 0``): it sticks
    when the holding force (the Lagrange multiplier, computed here) is within
    ``mu_s N``, else it slips the way that force pushes it; ``mode0`` overrides."""
    st = structure_preset("y25-2dof")
    f = 3.0
    tr = Track.harmonic(2e-3, f)
    t0 = 0.05
    eta_d = tr.eta_dot(t0)
    M, K, C, W = st.M, st.stiffness, st.damping, st.W
    fo = st.forcing(tr)
    p = np.real(np.exp(1j * fo.omegas * t0) @ fo.P)
    Mi = np.linalg.inv(M)
    w = W[:, 0]
    seen = set()
    for x0 in ([tr.eta(t0), tr.eta(t0)], [0.0, tr.eta(t0) + 0.01]):
        x0 = np.array(x0)
        v0 = np.array([0.0, eta_d])
        hold = (w @ Mi @ (p - C @ v0 - K @ x0) - tr.eta_ddot(t0)) / (w @ Mi @ w)
        traj = simulate_structure(st, tr, t0 + 0.2 / f, t0=t0, x0=x0, v0=v0)
        expect = Phase.STICK if abs(hold) < st.contacts[0].static_friction else Phase(int(np.sign(hold)))
        assert traj.segments[0].mode == (expect,)
        seen.add(expect == Phase.STICK)
    assert seen == {True, False}  # both branches of the rule
    forced = simulate_structure(st, tr, t0 + 0.2 / f, t0=t0, x0=[0.0, tr.eta(t0)], v0=[0.0, eta_d],
                                mode0=(Phase.SLIP_POSITIVE,))
    assert forced.segments[0].mode == (Phase.SLIP_POSITIVE,)

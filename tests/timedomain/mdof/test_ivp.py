"""The N-DOF ``solve_ivp`` path (:func:`hbfric.timedomain.mdof.ivp.simulate_structure_ivp`)
against answers that do not use it: the 1-DOF closed form through the general model,
two decoupled copies of the seed, a contact that never slips against the linear
response of the constrained structure (receptances and the matrix exponential), and the
model's own identities along its trajectories.

Tolerances: DOP853 at ``rtol = 1e-12`` with ``atol`` scaled to the structure reaches
event times within ~1e-13 s and displacements within ~2e-11 of their largest value
against the 1-DOF closed form (measured on the seed cases below); the tests ask 1e-9
(times relative to the shortest period of the motion, states relative to their largest
value), a margin of ~50 that a wrong decision, a missed event or a wrong sign (all
O(1)) cannot pass.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm, null_space

import hbfric
from hbfric.errors import SolverError, ValidationError
from hbfric.model import Track
from hbfric.solution import EventKind, Phase
from hbfric.structure import Contact, Receptance, Structure
from hbfric.timedomain import simulate
from hbfric.timedomain.mdof.ivp import IvpOptions, resolve_mode, simulate_structure_ivp

from .systems import CASES, damped_nonproportional, decoupled_copies, ivp_run, near_simultaneous, two_mass_between

Y25 = hbfric.preset("y25-empty")
REL = 1e-9

SEED_CASES = {
    "stick-slip-566um": (Y25, Track.harmonic(566e-6, 6.0), 2.0, 0.0),
    "slip-841um": (Y25, Track.harmonic(841e-6, 6.0), 2.0, 0.0),
    "free-decay": (Y25, Track.flat(), 3.0, 14 * Y25.lock_zone),
    # mu_s = mu_k: a breakaway has g'' = 0 and is decided by g''' (resolve_mode)
    "equal-coefficients": (Y25.with_(mu_s=Y25.mu_k), Track.harmonic(566e-6, 6.0), 2.0, 0.0),
    "damped-dither": (Y25.with_(c=3000.0), Track.harmonic(700e-6, 3.0, dither_amp_m=20e-6, dither_freq_hz=40.0),
                      2.0, 0.0),
}


def _period_min(structure, track):
    w = [2 * math.pi * structure.natural_frequencies_hz[-1]] + [c.omega for c in track.components]
    return 2 * math.pi / max(w)


@pytest.mark.parametrize("name", sorted(SEED_CASES))
def test_seed_through_the_general_model(name):
    """``Structure.from_oscillator`` integrated by this path = the 1-DOF closed form."""
    osc, track, dur, u0 = SEED_CASES[name]
    st = Structure.from_oscillator(osc)
    ref = simulate(osc, track, dur, u0=u0)
    got = simulate_structure_ivp(st, track, dur, x0=[u0])
    assert len(got.events) == len(ref.events) > 5
    assert [e.kind for e in got.events] == list(ref.events.kind)
    T = _period_min(st, track)
    assert np.max(np.abs(got.event_times - ref.events.t)) < REL * T
    ts = np.linspace(0.0, dur, 301)
    a, b = got.evaluate(ts), ref.evaluate(ts)
    scale = np.max(np.abs(b.u))
    assert np.max(np.abs(a["x"][:, 0] - b.u)) < REL * scale
    assert np.max(np.abs(a["v"][:, 0] - b.v)) < REL * np.max(np.abs(b.v))
    assert np.max(np.abs(a["f"][:, 0] - b.F)) < REL * osc.static_friction
    assert np.array_equal(a["mode"][:, 0], b.phase)


def test_two_decoupled_copies_give_two_copies_of_the_seed():
    """Two identical uncoupled seeds in one structure: both contacts follow the 1-DOF
    answer, and each 1-DOF event appears once per contact at the same instant (the two
    contacts change simultaneously: the decision resolves both at once)."""
    track, dur = Track.harmonic(566e-6, 6.0), 2.0
    ref = simulate(Y25, track, dur)
    got = simulate_structure_ivp(decoupled_copies(Y25), track, dur)
    for j in (0, 1):
        ev = [e for e in got.events if e.contact == j]
        assert [e.kind for e in ev] == list(ref.events.kind)
        assert np.max(np.abs(np.array([e.t for e in ev]) - ref.events.t)) < REL * _period_min(decoupled_copies(), track)
    # the pairs share their instants exactly: no zero-length phase between them
    t = got.event_times
    assert np.array_equal(t[0::2], t[1::2])
    ts = np.linspace(0.0, dur, 301)
    a, b = got.evaluate(ts), ref.evaluate(ts)
    for j in (0, 1):
        assert np.max(np.abs(a["x"][:, j] - b.u)) < REL * np.max(np.abs(b.u))
        assert np.max(np.abs(a["f"][:, j] - b.F)) < REL * Y25.static_friction
    assert np.array_equal(a["x"][:, 0], a["x"][:, 1])


def _never_slipping(structure: Structure, mu: float = 50.0) -> Structure:
    """The structure with friction coefficients so large that no contact can slip."""
    contacts = tuple(Contact(c.name, c.w, mu, mu, c.N, c.track_gain, c.delay_s) for c in structure.contacts)
    return Structure(structure.dofs, structure.M, structure.K, contacts, C=structure.C, inputs=structure.inputs,
                     inertial=structure.inertial, name=structure.name)


def _periodic_stuck(structure: Structure, track: Track):
    """The linear periodic response with every contact stuck (``g_n = 0``, n >= 1) from
    the receptances: ``f_n = G^-1 g_lin``, ``X_n = H (P_n - W f_n)``."""
    R = Receptance(structure)
    F = structure.forcing(track)
    Xs, Fs = [], []
    for k, w in enumerate(F.omegas):
        G = R.contact(w)
        glin = structure.W.T @ R.solve(w, F.P[k]) - F.S[k]
        f = np.linalg.solve(G, glin)
        Xs.append(R.solve(w, F.P[k] - structure.W @ f))
        Fs.append(f)
    Xs, Fs = np.array(Xs), np.array(Fs)

    def at(t, d=0):
        return F.signal(F.omegas, Xs, t, d)

    return at, lambda t: F.signal(F.omegas, Fs, t)


@pytest.mark.parametrize("builder", [damped_nonproportional, two_mass_between], ids=lambda b: b.__name__)
def test_never_slipping_contact_on_its_periodic_orbit(builder):
    """Started on the stuck linear periodic orbit (receptances), the motion stays on it:
    displacements and the constraint force within 1e-9 of their amplitudes."""
    st = _never_slipping(builder())
    track = Track.harmonic(2e-3, 5.0)
    x_p, f_p = _periodic_stuck(st, track)
    T = 1.0 / 5.0
    got = simulate_structure_ivp(st, track, 2 * T, x0=x_p(0.0), v0=x_p(0.0, 1))
    assert got.events == () and all(p == Phase.STICK for p in got.segments[0].mode)
    ts = np.linspace(0.0, 2 * T, 201)
    a = got.evaluate(ts)
    xr, fr = x_p(ts), f_p(ts)
    assert np.max(np.abs(a["x"] - xr)) < REL * np.max(np.abs(xr))
    assert np.max(np.abs(a["f"] - fr)) < REL * np.max(np.abs(fr))
    assert np.max(np.abs(fr)) < st.static_friction[0]  # it indeed never slips


def test_never_slipping_contact_from_rest_is_the_linear_answer():
    """From rest: the stuck periodic response plus the free transient of the constrained
    structure, ``x_h = T q`` with ``W^T T = 0`` and ``(q, q')`` by the matrix exponential
    of ``T^T M T q'' + T^T C T q' + T^T K T q = 0`` (damped, so the transient decays)."""
    base = two_mass_between(c=800.0)
    st = _never_slipping(base)
    track = Track.harmonic(2e-3, 6.0)
    x_p, _ = _periodic_stuck(st, track)
    Tn = null_space(st.W.T)
    Mr, Cr, Kr = (Tn.T @ A @ Tn for A in (st.M, st.damping, st.stiffness))
    r = Tn.shape[1]
    A = np.block([[np.zeros((r, r)), np.eye(r)], [-np.linalg.solve(Mr, Kr), -np.linalg.solve(Mr, Cr)]])
    # initial transient (x, v)(0) = -(x_p, v_p)(0), in range(Tn) since g_p = 0
    q0 = np.linalg.lstsq(Tn, -x_p(0.0), rcond=None)[0]
    qd0 = np.linalg.lstsq(Tn, -x_p(0.0, 1), rcond=None)[0]
    assert np.allclose(Tn @ q0, -x_p(0.0), atol=1e-15)
    got = simulate_structure_ivp(st, track, 1.0)
    assert got.events == ()
    ts = np.linspace(0.0, 1.0, 41)
    xs = np.array([x_p(t) + Tn @ (expm(A * t) @ np.concatenate([q0, qd0]))[:r] for t in ts])
    a = got.evaluate(ts)
    assert np.max(np.abs(a["x"] - xs)) < REL * np.max(np.abs(xs))


def test_free_decay_of_a_linear_two_dof():
    """Two masses, the contact holding them together cannot slip, free decay from an
    initial displacement of the pair against the springs: the matrix exponential of
    the constrained (one-DOF) system ``(m1 + m2) z'' + c z' + (k_in + k2) z = 0``."""
    st = _never_slipping(two_mass_between(c=500.0, k12=4e5))
    z0 = 1e-3
    got = simulate_structure_ivp(st, Track.flat(), 1.0, x0=[z0, z0])
    m, k = 400.0, 1.0e6 + 1.0e5
    A = np.array([[0.0, 1.0], [-k / m, 0.0]])  # the coupling damper acts on x2 - x1 = const
    ts = np.linspace(0.0, 1.0, 51)
    z = np.array([(expm(A * t) @ [z0, 0.0])[0] for t in ts])
    a = got.evaluate(ts)
    assert np.max(np.abs(a["x"][:, 0] - z)) < REL * z0
    assert np.max(np.abs(a["x"][:, 1] - z)) < REL * z0
    assert np.max(np.abs(a["g"])) < 1e-15


@pytest.mark.parametrize("name", sorted(CASES))
def test_model_identities_along_the_battery(name, solved):
    """On every battery system: stuck contacts keep ``g' = 0`` with ``|f| <= mu_s N``,
    slipping ones carry ``f = sigma mu_k N`` and move in ``sigma``; the equation of
    motion holds with these forces; the events alternate consistently per contact."""
    case = CASES[name]
    st = case.structure
    got = solved(ivp_run, name)
    assert len(got.events) >= 10
    ts = np.concatenate([np.linspace(s.t0, s.t1, 7)[1:-1] for s in got.segments if s.t1 > s.t0])
    a = got.evaluate(ts)
    # the systems are chosen so that every contact both sticks and slips on the span
    assert np.all(np.any(a["mode"] == 0, axis=0)) and np.all(np.any(a["mode"] != 0, axis=0))
    vs = np.max(np.abs(a["gdot"])) + 1e-300
    stuck = a["mode"] == 0
    assert np.max(np.abs(a["gdot"][stuck]), initial=0.0) < 1e-9 * vs
    assert np.all(np.abs(a["f"][stuck]) <= (st.static_friction * np.ones_like(a["f"]))[stuck] * (1 + 1e-9))
    slip = ~stuck
    kin = st.kinetic_friction * np.ones_like(a["f"])
    assert np.allclose(a["f"][slip], (a["mode"] * kin)[slip], rtol=0, atol=1e-12 * kin.max())
    assert np.all(a["gdot"][slip] * a["mode"][slip] > 0)
    # M x'' + C x' + K x = p(t) - W f, with p(t) from the Forcing's complex amplitudes
    Fo = st.forcing(case.track)
    p = Fo.signal(Fo.omegas, Fo.P, ts)
    res = a["a"] @ st.M + a["v"] @ st.damping + a["x"] @ st.stiffness - p + a["f"] @ st.W.T
    assert np.max(np.abs(res)) < 1e-9 * np.max(np.abs(p) + np.abs(a["f"] @ st.W.T))
    # g from the Forcing's contact inputs
    g = a["x"] @ st.W - Fo.signal(Fo.omegas, Fo.S, ts)
    assert np.max(np.abs(a["g"] - g)) < 1e-12 * (np.max(np.abs(a["x"])) + case.track.max_displacement())
    # per contact: stick is entered only from slip, breakaway only from stick
    for j in range(st.n_contacts):
        for e in (e for e in got.events if e.contact == j):
            before = got.evaluate([e.t])["mode"][0, j]  # the segment ending at e.t
            assert (before == 0) == (e.kind is EventKind.BREAKAWAY)


def test_resolve_mode_prefers_the_largest_stick_set_and_checks_the_released():
    """The decision rule on hand-made numbers: two candidates whose joint stick force
    exceeds the limit on one contact; alone the other can stick."""
    lim = np.array([1.0, 1.0])
    scale = np.array([1.0, 1.0])

    def evaluate(mode):
        f = np.zeros(2)
        gdd = np.zeros(2)
        if mode == (Phase.STICK, Phase.STICK):
            f[:] = (1.5, 0.4)  # contact 0 over the limit
        elif mode == (Phase.SLIP_POSITIVE, Phase.STICK):
            f[:] = (0.8, 0.6)
            gdd[0] = 0.3
        elif mode == (Phase.STICK, Phase.SLIP_POSITIVE):
            f[:] = (1.2, 0.8)
            gdd[1] = 0.1
        else:  # contact 0 cannot stick while 1 slips either way; both slipping
            gdd[:] = (0.2 * mode[0], 0.1 * mode[1])
            f[:] = 0.8 * np.array(mode)
            if mode[0] == Phase.STICK:
                f[0] = 1.2
        return gdd, np.zeros(2), f, np.zeros(2)

    got = resolve_mode(2, {}, [0, 1], evaluate, lim, scale)
    assert got == (Phase.SLIP_POSITIVE, Phase.STICK)
    # on the boundary: |f| = mu_s N increasing -> released, decreasing -> stuck
    def boundary(rate):
        def ev(mode):
            if mode == (Phase.STICK,):
                return np.zeros(1), np.zeros(1), np.array([1.0]), np.array([rate])
            return np.array([0.1 * mode[0]]), np.zeros(1), np.array([0.8 * mode[0]]), np.zeros(1)
        return ev
    assert resolve_mode(1, {}, [0], boundary(+1.0), lim[:1], scale[:1]) == (Phase.SLIP_POSITIVE,)
    assert resolve_mode(1, {}, [0], boundary(-1.0), lim[:1], scale[:1]) == (Phase.STICK,)


def test_options_and_inputs_are_validated():
    st = two_mass_between()
    tr = Track.harmonic(1e-3, 9.0)
    with pytest.raises(ValidationError, match="t_end"):
        simulate_structure_ivp(st, tr, 0.0)
    with pytest.raises(ValidationError, match="x0"):
        simulate_structure_ivp(st, tr, 1.0, x0=[0.0])
    with pytest.raises(ValidationError, match="rtol"):
        IvpOptions(rtol=1e-20)
    with pytest.raises(ValidationError, match="max_step_fraction"):
        IvpOptions(max_step_fraction=2.0)
    with pytest.raises(ValidationError, match="mode0"):
        simulate_structure_ivp(st, tr, 1.0, v0=[0.0, 1.0], mode0=(Phase.STICK,))
    with pytest.raises(SolverError, match="max_events"):
        simulate_structure_ivp(st, tr, 1.0, options=IvpOptions(max_events=3))


def test_symmetric_coupled_pair_changes_both_contacts_at_once():
    """Two equal masses coupled by a spring, driven alike: the motion stays symmetric, the
    coupling spring idle, and each mass is the seed's form ``M u'' + k u = -M eta'' - f``
    in ``u = x - eta`` (an :class:`hbfric.Oscillator`); both contacts change at the same
    instants, decided together (the symmetry holds to rounding: the block inverse is
    not bitwise symmetric)."""
    st = near_simultaneous(delay_s=0.0)
    track = Track.harmonic(1.5e-3, 6.0)
    osc = hbfric.Oscillator(M=400.0, m=100.0, k=600e3, mu_s=0.25, mu_k=0.2, N=3000.0)
    ref = simulate(osc, track, 1.0, u0=0.0, v0=-track.displacement(0.0, 1))
    got = simulate_structure_ivp(st, track, 1.0)
    t = got.event_times
    assert len(t) == 2 * len(ref.events) > 10 and np.array_equal(t[0::2], t[1::2])
    assert [e.kind for e in got.events[0::2]] == list(ref.events.kind)
    assert [e.kind for e in got.events[1::2]] == list(ref.events.kind)
    assert np.max(np.abs(t[0::2] - ref.events.t)) < REL * _period_min(st, track)
    ts = np.linspace(0.0, 1.0, 201)
    a, b = got.evaluate(ts), ref.evaluate(ts)
    scale = np.max(np.abs(b.u))
    assert np.max(np.abs(a["x"][:, 0] - a["x"][:, 1])) < REL * scale
    for j in (0, 1):
        assert np.max(np.abs(a["g"][:, j] - b.u)) < REL * scale


def test_parallel_contacts_are_refused_when_they_would_stick_together():
    """Two contacts along one direction: their constraint forces are not unique."""
    base = two_mass_between()
    c = base.contacts[0]
    st = Structure(base.dofs, base.M, base.K, (c, Contact("twin", c.w, c.mu_s, c.mu_k, c.N)), C=base.C,
                   inputs=base.inputs)
    with pytest.raises(SolverError, match="dependent_contacts"):
        simulate_structure_ivp(st, Track.harmonic(1e-3, 9.0), 1.0)

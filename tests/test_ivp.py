"""Closed form (:func:`hbfric.timedomain.simulate`) versus the independent ``solve_ivp``
path (:func:`hbfric.ivp.simulate_ivp`), and the ``solve_ivp`` path on its own.

Tolerance of the cross-check: the issue asks for event times and ``u`` at the events
to 1e-9 relative or better. Times are compared relative to the shortest period
``2 pi / omega_max`` of the motion (stricter than relative to ``t``), ``u`` relative to
the largest ``|u|`` at the events. DOP853 at ``rtol = 1e-12`` with ``atol`` scaled to
the lock zone reaches ~1e-12 on these cases (measured), so 1e-9 keeps a margin of
about 100 for the accumulation over many phases and still fails for any physics
difference (a wrong sign, a wrong phase decision, a missed event is O(1)).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import hbfric
from hbfric.errors import SolverError, ValidationError
from hbfric.ivp import _decide, simulate_ivp, steady_state_ivp
from hbfric.model import Harmonic, Track
from hbfric.steady import steady_state
from hbfric.timedomain import EV_REVERSAL, EV_STICK, STICK, initial_phase, simulate

Y25 = hbfric.preset("y25-empty")
REL = 1e-9

CASES = {
    # free vibration from 14 z_l: 8 half periods, stops in the lock zone
    "free": (Y25, Track.flat(), 3.0, {"u0": 14 * Y25.lock_zone}),
    # paper Fig. 6: 6 Hz at 566 um, alternating stick and slip
    "stick-slip-566um": (Y25, Track.harmonic(566e-6, 6.0), 2.0, {}),
    # paper Fig. 7: 6 Hz at 841 um, pure slip after the run-in
    "slip-841um": (Y25, Track.harmonic(841e-6, 6.0), 2.0, {}),
    # 90 Hz dither of 10 um on the free vibration (short: 1.2 s, ~30 events)
    "dither-90Hz": (Y25, Track.harmonic(dither_amp_m=10e-6, dither_freq_hz=90.0), 1.2, {"u0": 14 * Y25.lock_zone}),
    # viscous damping, stick-slip forcing
    "damped": (Y25.with_(c=4000.0), Track.harmonic(700e-6, 6.0), 2.0, {}),
    # exact resonance Omega = 1: eta0 = 2.3 mm gives A = k eta0 / (mu_s N) = 1.03 > 1
    # (it slips) and 4 mu_k N / pi > k eta0 (Den Hartog's bound: stays bounded)
    "resonance": (Y25, Track((Harmonic(2.3e-3, Y25.f0),)), 3.0, {}),
    "near-resonance": (Y25, Track((Harmonic(2.3e-3, Y25.f0 * (1 + 1e-9)),)), 3.0, {}),
    # forced with a non-zero initial velocity and a start time off zero
    "forced-v0-t0": (Y25, Track.harmonic(1.2e-3, 4.0), 1.5, {"v0": 0.05, "t0": 0.123}),
}


def _w_max(model, track):
    return max([model.omega0] + [c.omega for c in track.components])


@pytest.fixture(scope="module", params=sorted(CASES))
def pair(request):
    model, track, dur, kw = CASES[request.param]
    return request.param, model, track, simulate(model, track, dur, **kw), simulate_ivp(model, track, dur, **kw)


def test_events_agree(pair):
    name, model, track, a, b = pair
    assert len(a.events) > 0
    assert b.events.kind == a.events.kind
    np.testing.assert_array_equal(b.events.phase_after, a.events.phase_after)
    t_scale = 2 * math.pi / _w_max(model, track)
    u_scale = np.max(np.abs(a.events.u))
    assert np.max(np.abs(b.events.t - a.events.t)) <= REL * t_scale
    assert np.max(np.abs(b.events.u - a.events.u)) <= REL * u_scale
    assert b.stopped == a.stopped
    assert b.final_u == pytest.approx(a.final_u, abs=REL * u_scale)


def test_dense_output_agrees(pair):
    # DOP853's dense output is a 7th-order interpolant: a little less accurate than the
    # step ends, still ~1e-11 here; 1e-9 of the scale as above
    name, model, track, a, b = pair
    t = np.linspace(a.t0, a.t_end, 777)
    sa, sb = a.evaluate(t), b.evaluate(t)
    u_scale = max(np.max(np.abs(sa.u)), 1e-300)
    v_scale = max(np.max(np.abs(sa.v)), u_scale * model.omega0)
    assert np.max(np.abs(sb.u - sa.u)) <= REL * u_scale
    assert np.max(np.abs(sb.v - sa.v)) <= REL * v_scale
    # phases agree except where an event falls between neighbouring samples (none
    # lands on a sample here); forces and accelerations then agree as well
    np.testing.assert_array_equal(sb.phase, sa.phase)
    f_scale = model.static_friction + track.max_inertia_force(model.M) + model.k * u_scale
    assert np.max(np.abs(sb.F - sa.F)) <= REL * f_scale
    assert np.max(np.abs(sb.dQ - sa.dQ)) <= REL * (f_scale + model.m * np.max(np.abs(sa.eta_ddot)))


def test_dither_keeps_moving():
    # paper claim 2 on the ivp path alone: with 10 um at 90 Hz the motion does not stop
    # within the 8 half periods after which the undithered motion stops (see "free")
    model, track, _, kw = CASES["dither-90Hz"]
    b = simulate_ivp(model, track, 1.6, **kw)
    assert not b.stopped
    assert np.sum(b.events.t > 8 * math.pi / model.omega0) > 0


def test_phase_decision_matches_timedomain():
    # the ivp path restates initial_phase for any excitation: it must decide the same
    # for states inside, outside and exactly on the static-friction boundary
    model = Y25
    track = Track.harmonic(700e-6, 6.0)
    rng = np.random.default_rng(1)
    edd = lambda t: float(track.eta_ddot(t))  # noqa: E731
    cases = [(t, u, v) for t, u, v in zip(rng.uniform(0, 1, 200), rng.normal(0, 2 * model.lock_zone, 200),
                                          np.where(rng.uniform(size=200) < 0.3, rng.normal(0, 1, 200), 0.0))]
    # exactly on the boundary, |h| increasing and decreasing
    for t in (0.01, 0.05, 0.1, 0.13):
        cases.append((t, (model.static_friction - model.M * edd(t)) / model.k, 0.0))
        cases.append((t, (-model.static_friction - model.M * edd(t)) / model.k, 0.0))
    n_stick = 0
    # on the boundary the decision is made by the last bit of the hold force: both paths
    # take it from the same sum (timedomain._Constants.hold_scalar) against the same
    # static limit (FmuS_hold: mu_s N plus 8 ulp of rounding)
    from hbfric.timedomain import _Constants

    cst = _Constants(model, track)
    for t, u, v in cases:
        w = 2 * math.pi * 6.0
        rate = -model.M * 700e-6 * w**3 * math.cos(w * t)
        ph = _decide(cst.hold_scalar(u, t), rate, v, cst.FmuS_hold)
        assert ph == initial_phase(model, track, t, u, v)
        n_stick += ph == STICK
    assert 0 < n_stick < len(cases)  # both outcomes exercised


def test_eta_ddot_override_equals_track():
    # the callable override with the track's own acceleration reproduces the closed form
    model, track, dur, kw = CASES["stick-slip-566um"]
    a = simulate(model, track, dur, **kw)
    b = simulate_ivp(model, Track.flat(), dur, eta_ddot=lambda t: float(track.eta_ddot(t)),
                     omega_max=track.primary.omega, **kw)
    assert b.events.kind == a.events.kind
    assert np.max(np.abs(b.events.t - a.events.t)) <= REL / 6.0
    assert np.max(np.abs(b.events.u - a.events.u)) <= REL * np.max(np.abs(a.events.u))


def test_eta_ddot_override_constant_acceleration():
    # an excitation the closed-form path does not take: a constant eta'' = g1 shifts the
    # centre of the free vibration to u_c = -M g1 / k, and from rest at u_c + 10 z_l the
    # half periods still last pi/omega0 and remove 2 du each (linear decay about u_c).
    # Tolerance: DOP853 at rtol 1e-12 over <= 5 half periods, as in the module docstring
    # (1e-9 of the amplitude / of the period)
    model = Y25
    g1 = 0.3
    uc = -model.M * g1 / model.k
    zl, du = model.lock_zone, model.kinetic_offset
    b = simulate_ivp(model, Track.flat(), 3.0, u0=uc + 10 * zl, eta_ddot=lambda t: g1, eta_ddot_bound=g1)
    d, n = 10 * zl, 0
    exp_t, exp_u = [], []
    while abs(d) > zl:
        n += 1
        d = math.copysign(2 * du, d) - d
        exp_t.append(n * math.pi / model.omega0)
        exp_u.append(uc + d)
    assert len(b.events) == len(exp_t)
    np.testing.assert_allclose(b.events.t, exp_t, rtol=0, atol=REL * 2 * math.pi / model.omega0)
    np.testing.assert_allclose(b.events.u, exp_u, rtol=0, atol=REL * 10 * zl)
    assert b.events.kind[-1] == EV_STICK and set(b.events.kind[:-1]) == {EV_REVERSAL}
    assert b.stopped  # certified by eta_ddot_bound: k |u| + M |g1| < mu_s N


def test_steady_state_ivp_matches_shooting():
    # 6 Hz, 566 um and 4 Hz, A = 1.2 (both stick-slip): the iterated ivp steady state against
    # Newton shooting on the exact map. Both are converged to ~1e-10 in the scaled
    # state; the metrics then agree to ~1e-10 relative (measured); 1e-8 leaves room for
    # the near-breakaway case, whose u1 (29 um) is small against the 2.2 mm lock zone
    # used to scale the iteration's tolerance.
    for f, amp in ((6.0, 566e-6), (4.0, Y25.amplitude_for_ratio(1.2, 4.0))):
        tr = Track.harmonic(amp, f)
        a = steady_state(Y25, tr)
        b = steady_state_ivp(Y25, tr, tol=1e-10)
        assert a.success and b.success
        assert abs(b.u_harmonics[1] - a.u_harmonics[1]) <= 1e-8 * abs(a.u_harmonics[1])
        assert b.rms_acc == pytest.approx(a.rms_acc, rel=1e-8)
        assert b.rms_dq == pytest.approx(a.rms_dq, rel=1e-8)
        assert b.peak_acc == pytest.approx(a.peak_acc, rel=1e-8)
        assert b.stick_fraction == pytest.approx(a.stick_fraction, abs=1e-8)
        assert b.stick_fraction > 0.0  # both cases stick part of the period


def test_steady_state_ivp_locked():
    # A < 1: the suspension rides locked; z'' = eta'' so rms z'' = a w^2 / sqrt(2)
    f = 9.0
    amp = Y25.amplitude_for_ratio(0.9, f)
    b = steady_state_ivp(Y25, Track.harmonic(amp, f))
    assert b.success and b.stick_fraction == 1.0
    assert b.u1_amplitude == 0.0
    w = 2 * math.pi * f
    # quadrature of a pure sine: rounding only
    assert b.rms_acc == pytest.approx(amp * w * w / math.sqrt(2), rel=1e-12)


def test_steady_state_ivp_not_converged_is_reported():
    b = steady_state_ivp(Y25, Track.harmonic(841e-6, 6.0), tol=1e-14, max_periods=3)
    assert not b.success and b.detail.periods_run == 3
    assert "not converged" in b.message


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"duration": 0.0}, "duration"),
        ({"duration": float("nan")}, "duration"),
        ({"duration": 1.0, "u0": float("inf")}, "u0"),
        ({"duration": 1.0, "rtol": 1e-16}, "rtol"),
        ({"duration": 1.0, "max_events": 0}, "max_events"),
        ({"duration": 1.0, "max_step_fraction": 0.0}, "max_step_fraction"),
        ({"duration": 1.0, "eta_ddot": 3.0}, "eta_ddot"),
    ],
)
def test_simulate_ivp_validation(kwargs, field):
    with pytest.raises(ValidationError) as ei:
        simulate_ivp(Y25, Track.flat(), **kwargs)
    assert ei.value.field == field


def test_steady_state_ivp_validation():
    with pytest.raises(ValidationError) as ei:
        steady_state_ivp(Y25, Track.flat())
    assert ei.value.field == "track"
    with pytest.raises(ValidationError) as ei:
        steady_state_ivp(Y25, Track.harmonic(1e-3, 6.0), tol=0.0)
    assert ei.value.field == "tol"


def test_simulate_ivp_max_events():
    with pytest.raises(SolverError) as ei:
        simulate_ivp(Y25, Track.flat(), 3.0, u0=14 * Y25.lock_zone, max_events=2)
    assert ei.value.reason == "max_events"


def _random_case(seed):
    rng = np.random.default_rng(seed)
    mu_k = rng.uniform(0.05, 0.3)
    # mu_s > mu_k only: mu_s == mu_k (a slip that starts with zero acceleration) has its
    # own tests in test_timedomain
    mu_s = mu_k * rng.uniform(1.05, 1.5)
    zeta = rng.choice([0.0, rng.uniform(0.0, 0.3)])
    model = Y25.with_(mu_k=mu_k, mu_s=mu_s, c=zeta * 2 * math.sqrt(Y25.k * Y25.M))
    comps = [Harmonic(model.amplitude_for_ratio(rng.uniform(0.5, 4.0), f1 := rng.uniform(1.0, 15.0)), f1,
                      rng.uniform(0, 2 * math.pi))]
    if rng.uniform() < 0.5:  # a faster second component (not a multiple: no closed period)
        f2 = rng.uniform(15.0, 60.0)
        comps.append(Harmonic(model.amplitude_for_ratio(rng.uniform(0.05, 0.5), f2), f2, rng.uniform(0, 6.3)))
    u0 = rng.normal(0.0, 3 * model.lock_zone)
    v0 = rng.choice([0.0, rng.normal(0.0, 0.05)])
    return model, Track(tuple(comps)), u0, v0


@pytest.mark.parametrize("seed", range(10))
def test_random_cases_agree(seed):
    # random models (friction, damping) and one- or two-component tracks: same event
    # sequence, times and u to 1e-9 (tolerance as in the module docstring)
    model, track, u0, v0 = _random_case(seed)
    a = simulate(model, track, 0.8, u0=u0, v0=v0)
    b = simulate_ivp(model, track, 0.8, u0=u0, v0=v0)
    assert b.events.kind == a.events.kind
    if len(a.events):
        assert np.max(np.abs(b.events.t - a.events.t)) <= REL * 2 * math.pi / _w_max(model, track)
        assert np.max(np.abs(b.events.u - a.events.u)) <= REL * np.max(np.abs(a.events.u))
    assert b.final_u == pytest.approx(a.final_u, rel=REL, abs=REL * model.lock_zone)

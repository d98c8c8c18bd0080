"""Tests of the exact switching solver (:mod:`hbfric.timedomain`) against closed forms
derived here from the physics (not from the code), and of its input validation.

Free vibration, ``c = 0``, starting at rest at ``u_n > z_l``: the slip is toward the
centre, ``M u'' + k u = +mu_k N`` (for ``u_n > 0``), i.e. a harmonic oscillation about
``+du`` (``du = mu_k N / k``) that reverses after exactly half a period ``pi/omega0``
at ``u_{n+1} = 2 du - u_n``: each half period removes ``2 du`` from ``|u|``. The motion
sticks at the first turning point with ``|u| < z_l = mu_s N / k`` and stays there.
With damping, the oscillation about the centre decays by ``exp(-sigma pi / omega_d)``
per half period, which lasts ``pi / omega_d``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import hbfric
from hbfric.errors import SolverError, ValidationError
from hbfric.model import Harmonic, Oscillator, Track
from hbfric.timedomain import EV_BREAKAWAY, EV_REVERSAL, EV_STICK, STICK, SolverOptions, simulate

Y25 = hbfric.preset("y25-empty")
#: a model with no relation to the seed's numbers (the core must not depend on them)
TOY = Oscillator(M=1.5, m=0.4, k=60.0, mu_s=0.3, mu_k=0.2, N=2.0)

# The closed-form solver is exact up to rounding: event times come from Brent's method
# to a few ulp and u from the closed form, so 1e-12 relative (about 1e4 ulp, room for
# the rounding of the trigonometric sums over a few half periods) is the right scale.
EXACT = 1e-12


def _expected_free(model: Oscillator, u0: float):
    """Event times, u at the events and the stop index of free vibration from rest."""
    du, zl, w0 = model.kinetic_offset, model.lock_zone, model.omega0
    times, us = [], []
    u, n = u0, 0
    while abs(u) > zl or (abs(u) == zl):
        n += 1
        # reflection about the centre +-du (the sign of u before the half period):
        # |u| drops by 2 du (and u changes sign while |u| > 2 du)
        u = math.copysign(2.0 * du, u) - u
        times.append(n * math.pi / w0)
        us.append(u)
    return np.array(times), np.array(us)


@pytest.mark.parametrize("model", [Y25, TOY], ids=["y25", "toy"])
@pytest.mark.parametrize("n_zl", [14.0, -14.0, 5.3, 1.5])
def test_free_vibration_linear_decay(model, n_zl):
    u0 = n_zl * model.lock_zone
    t_exp, u_exp = _expected_free(model, u0)
    dur = (len(t_exp) + 1.5) * math.pi / model.omega0
    tj = simulate(model, Track.flat(), dur, u0=u0)
    ev = tj.events
    assert len(ev) == len(t_exp)
    np.testing.assert_allclose(ev.t, t_exp, rtol=EXACT, atol=0)
    np.testing.assert_allclose(ev.u, u_exp, rtol=EXACT, atol=EXACT * model.lock_zone)
    # every turning point but the last reverses, the last sticks inside the lock zone
    assert ev.kind[:-1] == (EV_REVERSAL,) * (len(ev) - 1)
    assert ev.kind[-1] == EV_STICK
    assert abs(ev.u[-1]) < model.lock_zone
    assert tj.stopped and tj.stop_time == pytest.approx(t_exp[-1], rel=EXACT)
    assert tj.final_u == pytest.approx(u_exp[-1], rel=EXACT)


def test_free_vibration_paper_claim_fourteen_lock_zones():
    # Reading notes: from 14 z_l (= 16.8 du since z_l / du = mu_s / mu_k = 1.2) the
    # amplitudes are 14.8, 12.8, ..., 0.8 du: the 8th half period ends at
    # 0.8 du = (2/3) z_l, inside the lock zone; about 3 periods in the first second.
    m = Y25
    tj = simulate(m, Track.flat(), 3.0, u0=14 * m.lock_zone)
    assert len(tj.events) == 8
    assert tj.events.u[-1] == pytest.approx(0.8 * m.kinetic_offset, rel=EXACT)
    assert tj.events.u[-1] / m.lock_zone == pytest.approx(2.0 / 3.0, rel=EXACT)
    assert tj.stop_time == pytest.approx(8 * math.pi / m.omega0, rel=EXACT)
    assert np.sum(tj.events.t < 1.0) == 6  # 6 half periods = 3 periods in 1 s


def test_free_vibration_dense_output_is_the_cosine():
    # first half period from u0 > z_l at rest: u = du + (u0 - du) cos(omega0 t)
    m = TOY
    u0 = 7.0 * m.lock_zone
    tj = simulate(m, Track.flat(), 0.99 * math.pi / m.omega0, u0=u0)
    t = np.linspace(0.0, tj.t_end, 101)
    st = tj.evaluate(t)
    du, w0 = m.kinetic_offset, m.omega0
    np.testing.assert_allclose(st.u, du + (u0 - du) * np.cos(w0 * t), rtol=0, atol=EXACT * u0)
    np.testing.assert_allclose(st.v, -(u0 - du) * w0 * np.sin(w0 * t), rtol=0, atol=EXACT * u0 * w0)
    # slipping toward -u: F = mu_k N sign(u') = -mu_k N (it enters M u'' + k u + F = 0,
    # so it pushes the centre to +du)
    np.testing.assert_allclose(st.F, -m.kinetic_friction, rtol=1e-15)


def test_free_vibration_from_initial_velocity():
    # u0 = 0, v0 = V > 0: slip in +u about -du, u = -du + du cos + (V/w0) sin; u' = 0
    # where tan(w0 t) = V / (w0 du), at u = -du + sqrt(du^2 + (V/w0)^2).
    m = Y25
    du, w0 = m.kinetic_offset, m.omega0
    V = 3.0 * m.lock_zone * w0
    tj = simulate(m, Track.flat(), 1.0, v0=V)
    t1 = math.atan(V / (w0 * du)) / w0
    u1 = -du + math.hypot(du, V / w0)
    assert tj.events.t[0] == pytest.approx(t1, rel=EXACT)
    assert tj.events.u[0] == pytest.approx(u1, rel=EXACT)


@pytest.mark.parametrize("zeta", [0.02, 0.2])
def test_damped_free_vibration(zeta):
    # with c > 0: centre +-du unchanged, half period pi / omega_d, and the distance to
    # the centre shrinks by exp(-sigma pi / omega_d) per half period
    m = Y25.with_(c=zeta * 2.0 * math.sqrt(Y25.k * Y25.M))
    sigma = m.c / (2 * m.M)
    wd = math.sqrt(m.omega0**2 - sigma**2)
    decay = math.exp(-sigma * math.pi / wd)
    du, zl = m.kinetic_offset, m.lock_zone
    u, t, times, us = 14 * zl, 0.0, [], []
    while abs(u) > zl:
        centre = math.copysign(du, u)
        u = centre - (u - centre) * decay
        t += math.pi / wd
        times.append(t)
        us.append(u)
    tj = simulate(m, Track.flat(), t + 1.0, u0=14 * zl)
    assert len(tj.events) == len(times)
    np.testing.assert_allclose(tj.events.t, times, rtol=EXACT)
    np.testing.assert_allclose(tj.events.u, us, rtol=EXACT, atol=EXACT * zl)
    assert tj.stopped


def test_inside_lock_zone_never_moves():
    m = Y25
    tj = simulate(m, Track.flat(), 5.0, u0=0.999 * m.lock_zone)
    assert len(tj.events) == 0 and tj.stopped and tj.stop_time == 0.0
    assert tj.final_u == 0.999 * m.lock_zone


def test_short_breakaway_excursion_not_missed():
    # A stick at u = 0 under eta = a sin(w t) with M a w^2 = (1 + eps) mu_s N: the hold
    # force |M eta''| exceeds mu_s N only within +-d of the peak, d = sqrt(2 eps) / w
    # (here 2d = 7.5e-6 s, 2000 times shorter than a grid cell of the solver).
    # Breakaway at w t_b = asin(1/(1 + eps)). With mu_s = mu_k the slip starts with zero
    # acceleration and M u'' ~ mu_k N (w^2/2) (d^2 - tau^2) about the peak, so
    # u' ~ (tau + d)^2 (2d - tau): a double zero at the start and the slip end 3d later
    # (corrections are O(eps) and O((omega0 d)^2) relative).
    eps = 1e-6
    m = Y25.with_(mu_s=Y25.mu_k)
    f = 6.0
    w = 2 * math.pi * f
    a = (1 + eps) * m.static_friction / (m.M * w * w)
    tj = simulate(m, Track((Harmonic(a, f),)), 0.06)
    d = math.sqrt(2 * eps) / w
    tb = math.asin(1 / (1 + eps)) / w
    assert tj.events.kind == (EV_BREAKAWAY, EV_STICK)
    # the breakaway is a simple root of mu_s N - |h| with slope ~ M a w^3 sqrt(2 eps):
    # its time is conditioned to ~1e-16 / sqrt(eps) relative
    assert tj.events.t[0] == pytest.approx(tb, rel=1e-11)
    assert tj.events.t[1] - tj.events.t[0] == pytest.approx(3 * d, rel=10 * eps)
    assert tj.events.phase_after[0] == 1  # h < 0 near the peak of sin: slips toward +u


def test_short_excursion_with_static_excess():
    # mu_s > mu_k, same grazing peak: the breakaway is still found (first, short
    # excursion of the stick event function), the slip then lasts long (it starts with
    # the finite acceleration (mu_s - mu_k) N / M)
    eps = 1e-9
    m = Y25
    f = 6.0
    w = 2 * math.pi * f
    a = (1 + eps) * m.static_friction / (m.M * w * w)
    tj = simulate(m, Track((Harmonic(a, f),)), 0.06)
    assert tj.events.kind[0] == EV_BREAKAWAY
    # conditioning as above: 1e-16 / sqrt(eps) ~ 3e-12
    assert tj.events.t[0] == pytest.approx(math.asin(1 / (1 + eps)) / w, rel=1e-10)


def test_locked_below_breakaway():
    # A < 1: |M eta''| < mu_s N always, the suspension never slips (reading notes)
    m = Y25
    amp = m.amplitude_for_ratio(0.99, 6.0)
    tj = simulate(m, Track.harmonic(amp, 6.0), 2.0)
    assert len(tj.events) == 0
    assert tj.stopped  # k |0| + max |M eta''| < mu_s N: certified permanent
    st = tj.evaluate(np.linspace(0, 2, 50))
    np.testing.assert_array_equal(st.u, 0.0)
    # stuck: F = -(k u + M eta'') and z'' = eta'' (the mass rides on the wheel)
    np.testing.assert_allclose(st.F, -m.M * Track.harmonic(amp, 6.0).eta_ddot(st.t), rtol=1e-14, atol=1e-9)
    np.testing.assert_allclose(st.z_acc, st.eta_ddot, rtol=1e-15)


def test_dense_output_consistency_forced():
    m = Y25.with_(c=2000.0)
    tr = Track.harmonic(841e-6, 6.0)
    tj = simulate(m, tr, 1.0)
    st = tj.sample(n=4001)
    slip = st.phase != STICK
    # slip: |F| = mu_k N opposing u'; stick: |F| <= mu_s N, u' = 0
    np.testing.assert_allclose(np.abs(st.F[slip]), m.kinetic_friction, rtol=1e-14)
    # F has the sign of u' (sample() includes the event instants, where u' = 0 up to
    # rounding of the closed form, ~1e-15 of the velocity scale)
    vmax = np.max(np.abs(st.v))
    assert np.all(np.sign(st.F[slip]) * st.v[slip] >= -1e-13 * vmax)
    assert np.mean(np.sign(st.F[slip]) * st.v[slip] > 0) > 0.99
    assert np.all(np.abs(st.F[~slip]) <= m.static_friction * (1 + 1e-12))
    # equation of motion at every sample (rounding of the closed form: ~1e-12 of the
    # largest term, the spring force at ~1 mm)
    res = m.M * st.a + m.c * st.v + m.k * st.u + st.F + m.M * st.eta_ddot
    assert np.max(np.abs(res)) <= 1e-9 * m.k * np.max(np.abs(st.u))
    # dQ definition
    np.testing.assert_allclose(st.dQ, m.m * st.eta_ddot + m.M * st.z_acc, rtol=1e-13, atol=1e-9)
    # u is continuous across the events
    te = tj.events.t
    left = tj.evaluate(te - 1e-10).u
    right = tj.evaluate(te + 1e-10).u
    assert np.max(np.abs(left - right)) <= 1e-9 * np.max(np.abs(st.u))


# ----------------------------------------------------------------------------------
# validation
# ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"duration": 0.0}, "duration"),
        ({"duration": -1.0}, "duration"),
        ({"duration": float("nan")}, "duration"),
        ({"duration": float("inf")}, "duration"),
        ({"duration": "long"}, "duration"),
        ({"duration": 1.0, "u0": float("nan")}, "u0"),
        ({"duration": 1.0, "v0": float("inf")}, "v0"),
        ({"duration": 1.0, "t0": "x"}, "t0"),
    ],
)
def test_simulate_validation(kwargs, field):
    with pytest.raises(ValidationError) as ei:
        simulate(Y25, Track.flat(), **kwargs)
    assert ei.value.field == field
    assert field in str(ei.value)


def test_simulate_validation_model_track():
    with pytest.raises(ValidationError) as ei:
        simulate("y25", Track.flat(), 1.0)
    assert ei.value.field == "model"
    with pytest.raises(ValidationError) as ei:
        simulate(Y25, [(1e-3, 6.0)], 1.0)
    assert ei.value.field == "track"


@pytest.mark.parametrize(
    "kwargs, field",
    [({"cells_per_period": 3}, "cells_per_period"), ({"cells_per_period": 4.5}, "cells_per_period"),
     ({"max_events": 0}, "max_events"), ({"chunk_cells": 0}, "chunk_cells")],
)
def test_solver_options_validation(kwargs, field):
    with pytest.raises(ValidationError) as ei:
        SolverOptions(**kwargs)
    assert ei.value.field == field


def test_max_events_is_reported():
    with pytest.raises(SolverError) as ei:
        simulate(Y25, Track.flat(), 3.0, u0=14 * Y25.lock_zone, options=SolverOptions(max_events=3))
    assert ei.value.reason == "max_events"
    assert ei.value.reached["n_events"] > 3


def test_evaluate_outside_span():
    tj = simulate(Y25, Track.flat(), 1.0, u0=5 * Y25.lock_zone)
    with pytest.raises(ValidationError):
        tj.evaluate([1.5])


# ----------------------------------------------------------------------------------
# regression: mu_s == mu_k (classical Coulomb friction) at a breakaway
# ----------------------------------------------------------------------------------
@pytest.mark.parametrize("eps", [1e-8, 1e-6, 1e-3])
def test_equal_coefficients_breakaway_is_one_short_slip(eps):
    # With mu_s = mu_k the slip after a breakaway starts with zero acceleration. Forced
    # just above breakaway (P0 = (1 + eps) mu_s N) from rest at u = 0, the holding force
    # h = -P0 sin(w t) reaches mu_s N at sin(w t_b) = 1/(1 + eps); the slip then grows
    # like u'' = (P0 sin(w t) - mu_k N)/M ~ cubic in (t - t_b) and stops after
    # 3 sqrt(2 eps) / w to leading order in eps (expand sin about t_b); a breakaway that
    # misjudges the zero first derivative loops on zero-length phases instead.
    from math import asin, pi, sqrt

    m = hbfric.preset("y25-empty").with_(mu_s=0.17)
    w = 2 * pi * 6.0
    a = (1 + eps) * m.static_friction / (m.M * w * w)
    tr = simulate(m, Track((Harmonic(a, 6.0),)), 0.06)
    assert tr.events.kind[:2] == ("breakaway", "stick")
    tb = asin(1 / (1 + eps)) / w
    assert tr.events.t[0] == pytest.approx(tb, rel=1e-12)
    # leading-order asymptotics: relative correction O(sqrt(eps))
    assert tr.events.t[1] - tr.events.t[0] == pytest.approx(3 * sqrt(2 * eps) / w, rel=10 * sqrt(eps))

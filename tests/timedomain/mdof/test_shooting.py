"""Tests of the N-DOF periodic steady state by shooting
(:mod:`hbfric.timedomain.mdof.shooting`) against independent results: the 1-DOF
shooting of :mod:`hbfric.timedomain.shooting` (its own section, map, Jacobian and
Floquet formulas) on ``y25-empty`` through the general path, long runs of the switching
solver from rest (what the motion settles on), and the linear relations between the
response's own signals.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import hbfric
from hbfric import metrics
from hbfric.errors import SolverError, ValidationError
from hbfric.model import Track
from hbfric.solution import EventKind, Method, Status
from hbfric.structure import Structure, y25_2dof
from hbfric.timedomain import SteadyOptions, find_attractors, steady_state
from hbfric.timedomain.mdof.shooting import (StructureSteadyOptions, find_structure_attractors,
                                              steady_state_structure)
from hbfric.timedomain.mdof.switching import simulate_structure

Y25 = hbfric.preset("y25-empty")
W31 = Y25.with_(mu_s=0.3, mu_k=0.1)
TIGHT_1 = SteadyOptions(tol=1e-14)
TIGHT_N = StructureSteadyOptions(tol=1e-14)


def _rel(a, b, scale):
    d = float(np.max(np.abs(np.asarray(a) - np.asarray(b))))
    return d / scale if scale > 0 else d


def _cyclic(topo):
    """A topology's events up to the choice of the first (the section)."""
    ev = list(topo.events)
    return min((tuple(ev[i:] + ev[:i]) for i in range(len(ev))), default=())


def _assert_same(a, b, tol=1e-12):
    """Every field a consumer reads, relative to its own scale."""
    assert a.status == b.status and a.period_multiple == b.period_multiple
    assert _cyclic(a.topology) == _cyclic(b.topology) and a.locked == b.locked
    assert _rel(a.u_harmonics, b.u_harmonics, a.peak_u) < tol
    assert _rel(a.F_harmonics, b.F_harmonics, a.model.kinetic_friction) < tol
    assert _rel(a.acc_harmonics, b.acc_harmonics, a.peak_acc) < tol
    assert _rel(a.dq_harmonics, b.dq_harmonics, a.peak_dq) < tol
    for key in ("u1_amplitude", "peak_u", "rms_acc", "peak_acc", "rms_dq", "peak_dq", "dq_over_q0"):
        assert abs(getattr(a, key) - getattr(b, key)) <= tol * abs(getattr(a, key)), key
    assert abs(a.stick_fraction - b.stick_fraction) < tol
    assert [e.kind for e in a.events] == [e.kind for e in b.events]
    assert _rel([e.phase for e in a.events], [e.phase for e in b.events], 1.0) < tol if a.events else True
    sa, sb = np.sort(a.stick_intervals, axis=0), np.sort(b.stick_intervals, axis=0)
    assert sa.shape == sb.shape and (sa.size == 0 or _rel(sa, sb, 1.0) < tol)
    np.testing.assert_allclose(np.sort_complex(a.floquet_multipliers), np.sort_complex(b.floquet_multipliers),
                               rtol=0, atol=tol)
    assert a.stable == b.stable


# measured (both at tol = 1e-14, the Newton converges quadratically to rounding there):
# largest relative difference 1.4e-13 (F at W31 1.2 Hz; multipliers 1.2e-13), 3e-14 or
# less on the others; at the default tol = 1e-11 each solver alone is off by up to
# 3e-11 of the response (the 1-DOF's own residual), hence the tight tolerances here
@pytest.mark.parametrize("model, amp, freq", [
    (Y25, 566e-6, 6.0),                        # stick-slip(2), symmetric
    (Y25, 1e-3, 6.0),                          # pure slip
    (Y25, Y25.amplitude_for_ratio(0.9, 6.0), 6.0),  # locked
    (Y25, 0.027043735178734735, 1.5),          # asymmetric stick-slip(1): the symmetric orbit repels
    (W31, 0.031070467806450754, 1.2),          # asymmetric, two sticks
], ids=["stick-slip", "slip", "locked", "asymmetric-1.5Hz", "W31-1.2Hz"])
def test_y25_empty_through_the_general_path_equals_the_1dof(model, amp, freq):
    track = Track.harmonic(amp, freq)
    a = steady_state(model, track, TIGHT_1)
    b = steady_state_structure(Structure.from_oscillator(model), track, TIGHT_N)
    assert b.method is Method.SHOOTING and b.success, b.message
    _assert_same(a, b)
    # the general response of the one DOF and the one contact are the primary fields
    r = b.response
    assert r.contact("suspension").g_harmonics is b.u_harmonics
    np.testing.assert_allclose(r.dof("u").x_harmonics, b.u_harmonics, rtol=0, atol=1e-15 * max(b.peak_u, 1e-300))


@pytest.mark.slow
def test_period_three_subharmonic_through_the_general_path():
    track = Track.harmonic(W31.amplitude_for_ratio(5.0, 0.5), 0.5)
    a = steady_state(W31, track, TIGHT_1)
    b = steady_state_structure(Structure.from_oscillator(W31), track, TIGHT_N)
    assert a.period_multiple == 3 and b.success
    _assert_same(a, b)


def test_unbounded_response_through_the_general_path():
    b = steady_state_structure(Structure.from_oscillator(Y25), Track.harmonic(5e-3, 3.007))
    assert b.status is Status.UNBOUNDED and not b.success and b.stable is None
    assert b.message.startswith("unbounded response")


def test_coexisting_attractors_through_the_general_path():
    """The two mirror-image asymmetric attractors at 1.5 Hz, as the 1-DOF finds them."""
    track = Track.harmonic(0.027043735178734735, 1.5)
    one = [a for a in find_attractors(Y25, track, n_starts=5) if a.success]
    gen = [a for a in find_structure_attractors(Structure.from_oscillator(Y25), track, n_starts=5) if a.success]
    assert len(one) == len(gen) == 2
    for b in gen:
        assert b.stable and b.stick_intervals_per_period == 1
        assert any(abs(b.u1_amplitude - a.u1_amplitude) < 1e-9 * a.u1_amplitude
                   and abs(b.u_harmonics[0] - a.u_harmonics[0]) < 1e-9 * a.peak_u for a in one)
    # the two are mirror images: the means are opposite
    assert gen[0].u_harmonics[0].real == pytest.approx(-gen[1].u_harmonics[0].real, rel=1e-8)


# ---------------------------------------------------------------------------- y25-2dof
def _long_run_last_period(S, track, periods):
    """The last period of an independent run of ``periods`` from rest: harmonics of
    every DOF by the run's own closed-form segments and the 1-DOF quadrature."""
    T = 1.0 / track.primary.freq_hz
    run = simulate_structure(S, track, periods * T)
    t0 = run.t_end - T
    bps = [s.t1 for s in run.segments]
    X = metrics.fourier_coefficients(lambda t: run.evaluate(t)["x"].T, bps, t0, T, 3,
                                     omega_content=2 * math.pi * float(np.max(S.natural_frequencies_hz)))
    return X, run


@pytest.mark.parametrize("amp, topo, lam_max, periods", [
    (1e-3, "stick-slip(2)", 0.655, 120),   # 0.655^120 ~ 1e-22
    (1e-2, "slip", 0.943, 500),            # 0.943^500 ~ 2e-13
], ids=["stick-slip", "slip"])
def test_y25_2dof_steady_state_is_what_a_long_run_settles_on(amp, topo, lam_max, periods):
    S = y25_2dof()
    track = Track.harmonic(amp, 6.0)
    sol = steady_state_structure(S, track)
    assert sol.success, sol.message
    assert sol.topology.label == topo
    # stable: both are attractors (the multipliers are checked against finite
    # differences in test_monodromy.py)
    assert sol.stable and sol.max_abs_multiplier == pytest.approx(lam_max, abs=1e-3)
    X, _ = _long_run_last_period(S, track, periods)
    for i, name in enumerate(S.dofs):
        Xs = sol.response.dof(name).x_harmonics[:4]
        assert _rel(Xs, X[i], sol.response.dof(name).peak_x) < 1e-8


def test_y25_2dof_response_is_consistent_with_itself():
    """Linear relations between the response's signals: ``g = z_f - eta``, the wheel
    force ``dQ = m eta'' - (k (z_f - eta) + f)``, the friction within its limits, the
    stick intervals where ``f`` is a constraint force; the primary fields."""
    S = y25_2dof()
    track = Track.harmonic(1e-3, 6.0)
    sol = steady_state_structure(S, track)
    r = sol.response
    H = sol.n_harmonics
    w = track.primary.omega
    E = np.zeros(H + 1, complex)
    E[1] = -1j * track.primary.amp_m  # eta = a sin(w t) = Re(-i a e^{i w t})
    c, frame, car = r.contact("lenoir"), r.dof("frame"), r.dof("carbody")
    scale = c.peak_g
    assert _rel(c.g_harmonics, frame.x_harmonics - E, scale) < 1e-12
    n = np.arange(H + 1)
    k = S.inputs[0].k
    dq = 650.0 * (-(n * w) ** 2) * E - (k * (frame.x_harmonics - E) + c.f_harmonics)
    assert _rel(r.wheel("wheelset").dq_harmonics, dq, r.wheel("wheelset").peak_dq) < 1e-12
    # absolute acceleration of the carbody (no inertial load): -(n w)^2 X
    assert _rel(car.acc_harmonics, -((n * w) ** 2) * car.x_harmonics, car.peak_acc) < 1e-9
    assert sol.u_harmonics is c.g_harmonics and sol.acc_harmonics is car.acc_harmonics
    assert sol.topology == c.topology and sol.events == c.events
    assert {e.kind for e in c.events} == {EventKind.STICK, EventKind.BREAKAWAY}
    assert 0 < c.stick_fraction < 1 and len(c.stick_intervals) == 2
    ev = sol.evaluate(np.linspace(0, sol.period, 400))
    assert np.all(np.abs(ev["f"][0]) <= S.contacts[0].static_friction * (1 + 1e-12))
    summ = sol.summary()
    assert summ["structure"]["contacts"]["lenoir"]["topology"] == "stick-slip(2)"
    assert sol.row()["topology[lenoir]"] == "stick-slip(2)"


def test_y25_2dof_locked_below_breakaway():
    S = y25_2dof()
    sol = steady_state_structure(S, Track.harmonic(2e-4, 6.0))
    assert sol.success and sol.locked and sol.stable and sol.floquet.neutral
    assert sol.stick_fraction == 1.0
    # the carbody still moves on its pivot spring, damped: multipliers inside the circle
    lam = np.sort(np.abs(sol.floquet_multipliers))
    assert lam[-1] == pytest.approx(1.0, abs=1e-12) and 0 < lam[-2] < 1


# ---------------------------------------------------------------------------- statuses
def test_failing_switching_is_a_failed_solve(monkeypatch):
    import hbfric.timedomain.mdof.switching as sw

    real = sw.simulate_structure
    calls = []

    def boom(*a, **k):
        calls.append(1)
        if len(calls) == 1:
            raise SolverError("zeno", "events accumulate", reached={"t": 0.5})
        return real(*a, **k)

    monkeypatch.setattr(sw, "simulate_structure", boom)
    sol = steady_state_structure(y25_2dof(), Track.harmonic(1e-3, 6.0))
    assert sol.status is Status.FAILED and "failed at t = 0.5" in sol.message


def test_non_convergence_is_reported():
    opts = StructureSteadyOptions(tol=1e-300, max_newton=1, run_in_periods=4, max_run_in_periods=4)
    sol = steady_state_structure(y25_2dof(), Track.harmonic(1e-3, 6.0), opts)
    assert not sol.success and sol.status is Status.NO_ATTRACTOR
    assert "not converged" in sol.message


@pytest.mark.parametrize("kw, field", [({"n_harmonics": 0}, "n_harmonics"), ({"tol": -1.0}, "tol"),
                                       ({"max_newton": 0}, "max_newton"), ({"reach_tol": 1.5}, "reach_tol"),
                                       ({"max_period_multiple": 65}, "max_period_multiple"),
                                       ({"symmetric": "yes"}, "symmetric"), ({"attractor": 2}, "attractor")])
def test_bad_options_name_the_field(kw, field):
    with pytest.raises(ValidationError) as e:
        StructureSteadyOptions(**kw)
    assert e.value.field == field


def test_bad_inputs_name_the_field():
    S = y25_2dof()
    with pytest.raises(ValidationError) as e:
        steady_state_structure(S, Track.flat())
    assert e.value.field == "track"
    with pytest.raises(ValidationError) as e:
        steady_state_structure(S, Track.harmonic(1e-3, 6.0), x0=[0.0])
    assert e.value.field == "x0"
    with pytest.raises(ValidationError) as e:
        steady_state_structure(Y25, Track.harmonic(1e-3, 6.0))
    assert e.value.field == "structure"
    with pytest.raises(ValidationError) as e:
        find_structure_attractors(S, Track.harmonic(1e-3, 6.0), n_starts=0)
    assert e.value.field == "n_starts"

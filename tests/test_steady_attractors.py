"""The steady state is what the motion settles on: verification against long runs.

Reference: an independent long run of the exact switching solver from rest
(``timedomain.simulate``, hundreds of periods), reduced by its own quadrature of the
last orbit period. The attractors here contract by at least 0.8 per period, so after
300 periods the run is on the attractor to far below the tolerances used (1e-6 on
``u1``; the steady state itself is converged to 1e-11).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import hbfric
from hbfric import metrics
from hbfric.model import Track
from hbfric.steady import SteadyOptions, find_attractors, steady_state
from hbfric.timedomain import STICK, simulate

Y25 = hbfric.preset("y25-empty")
W31 = Y25.with_(mu_s=0.3, mu_k=0.1)


def _long_run(model, track, periods):
    T = 1.0 / track.primary.freq_hz
    return simulate(model, track, periods * T), T


def _window_u_harmonic(run, t0, P, n):
    """|X_n| of u over [t0, t0 + P] by the run's own closed form (base 2 pi / P)."""
    bps = run.seg_t1[:-1]
    X = metrics.fourier_coefficients(lambda t: run.evaluate(t).u, bps, t0, P, n,
                                     omega_content=max(run.model.omega0, 2 * math.pi / P * n))
    return float(abs(X[n]))


def _sticks_in(run, t0, P):
    st = (run.seg_phase == STICK) & (run.seg_t1 > t0) & (run.seg_t0 < t0 + P) & (run.seg_t1 - run.seg_t0 > 0)
    return int(np.sum(st))


@pytest.mark.parametrize("model,amp,freq,sticks", [
    (Y25, 0.027043735178734735, 1.5, 1),   # 1 stick + 1 reversal; the symmetric orbit repels
    (W31, 0.031070467806450754, 1.2, 2),   # asymmetric, two sticks; u1 35 % off the symmetric one
])
def test_reproducers_return_the_orbit_reached_from_rest(model, amp, freq, sticks):
    track = Track.harmonic(amp, freq)
    ss = steady_state(model, track)
    assert ss.success and ss.stable and ss.period_multiple == 1, ss.message
    run, T = _long_run(model, track, 300)
    t0 = run.t_end - T
    assert ss.stick_intervals_per_period == sticks
    # the section of the run's last period may cut a stick interval in two
    assert _sticks_in(run, t0, T) in (sticks, sticks + 1)
    u1_run = _window_u_harmonic(run, t0, T, 1)
    assert ss.u1_amplitude == pytest.approx(u1_run, rel=1e-6)
    # the symmetric orbit exists there too, but it is not what the motion does
    sym = steady_state(model, track, SteadyOptions(attractor=False))
    if sym.detail.symmetric:
        assert not sym.stable


def test_period_three_subharmonic():
    track = Track.harmonic(W31.amplitude_for_ratio(5.0, 0.5), 0.5)
    ss = steady_state(W31, track)
    assert ss.success and ss.stable and ss.period_multiple == 3, ss.message
    run, T = _long_run(W31, track, 300)
    e = run.evaluate(run.t_end - T * np.arange(4))
    zl, vs = W31.lock_zone, W31.lock_zone * 2 * math.pi / T
    d = [max(abs(e.u[0] - e.u[j]) / zl, abs(e.v[0] - e.v[j]) / vs) for j in (1, 2, 3)]
    assert d[2] < 1e-9 and d[0] > 1e-3 and d[1] > 1e-3  # period 3T, not T or 2T
    # amplitude at the excitation frequency (harmonic index 3 of the 3T orbit)
    u_exc = _window_u_harmonic(run, run.t_end - 3 * T, 3 * T, 3)
    assert ss.u1_amplitude == pytest.approx(u_exc, rel=1e-6)
    assert abs(ss.u_harmonics[3]) == ss.u1_amplitude
    assert ss.summary()["period_multiple"] == 3


def test_no_periodic_attractor_is_said_so():
    track = Track.harmonic(W31.amplitude_for_ratio(2.0, 0.9), 0.9)
    ss = steady_state(W31, track, SteadyOptions(max_run_in_periods=256))
    assert not ss.success and not ss.stable
    assert ss.message.startswith("no periodic attractor within 256 periods")
    # independent: the run from rest repeats with no period up to 8 T
    run, T = _long_run(W31, track, 300)
    e = run.evaluate(run.t_end - T * np.arange(9))
    zl, vs = W31.lock_zone, W31.lock_zone * 2 * math.pi / T
    for j in range(1, 9):
        assert max(abs(e.u[0] - e.u[j]) / zl, abs(e.v[0] - e.v[j]) / vs) > 1e-6


def _recurrence(run, T, k):
    e = run.evaluate([run.t_end, run.t_end - k * T])
    zl = run.model.lock_zone
    return max(abs(e.u[0] - e.u[1]) / zl, abs(e.v[0] - e.v[1]) / (zl * 2 * math.pi / T))


@pytest.mark.parametrize("freq,A", [(1.4, 2.5), (1.4, 3.5), (1.5, 2.5), (1.5, 4.0), (1.6, 3.0), (1.6, 4.0)])
def test_preset_near_half_the_natural_frequency_matches_long_runs(freq, A):
    # 3000 periods from rest: the slowest attractor here contracts by 0.988 per
    # period (1.5 Hz, A = 2.5), 0.988^3000 ~ 1e-16
    track = Track.harmonic(Y25.amplitude_for_ratio(A, freq), freq)
    ss = steady_state(Y25, track)
    run, T = _long_run(Y25, track, 3000)
    if ss.success:
        assert ss.stable
        k = ss.period_multiple
        assert _recurrence(run, T, k) < 1e-9
        P = ss.excitation_period
        u_run = _window_u_harmonic(run, run.t_end - P, P, k)
        assert ss.u1_amplitude == pytest.approx(u_run, rel=1e-6)
    else:
        assert ss.message.startswith("no periodic attractor"), ss.message
        assert min(_recurrence(run, T, k) for k in range(1, 9)) > 1e-6


def test_unbounded_response_is_not_an_attractor():
    ss = steady_state(Y25, Track.harmonic(5e-3, 3.007))
    assert not ss.success and not ss.stable
    assert ss.message.startswith("unbounded response")


def test_coexisting_locked_state_and_stick_slip_orbit_below_breakaway():
    # between the fold at A = 0.99451 and breakaway at A = 1 (6 Hz) the motion from
    # rest stays locked, while a large enough start settles on a stick-slip orbit
    track = Track.harmonic(Y25.amplitude_for_ratio(0.997, 6.0), 6.0)
    found = find_attractors(Y25, track, n_starts=9)
    kinds = sorted("locked" if a.locked else f"stick-slip({a.stick_intervals_per_period})" for a in found)
    assert kinds == ["locked", "stick-slip(2)"]
    orbit = next(a for a in found if not a.locked)
    assert orbit.stable
    # independent: a run from the start that reached the orbit stays on it
    T = orbit.excitation_period
    run = simulate(Y25, track, 200 * T, u0=orbit.detail.trajectory.seg_u0[0] * 1.01, t0=orbit.detail.t_section)
    assert not run.stopped and _sticks_in(run, run.t_end - T, T) in (2, 3)


def test_initial_state_is_validated():
    from hbfric.errors import ValidationError

    with pytest.raises(ValidationError, match="u0"):
        steady_state(Y25, Track.harmonic(1e-3, 6.0), u0=math.nan)
    with pytest.raises(ValidationError, match="initial_states"):
        find_attractors(Y25, Track.harmonic(1e-3, 6.0), initial_states=[(1.0,)])


def test_cli_steady_reports_stability_and_coexisting_attractors(capsys):
    import json

    from hbfric.cli import main

    amp = Y25.amplitude_for_ratio(0.997, 6.0)
    assert main(["steady", "--freq", "6", "--amp", repr(amp), "--starts", "9", "--json", "-"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["stable"] is True and out["locked"] is True and out["max_abs_multiplier"] == 1.0
    kinds = sorted((a["locked"], a["stick_intervals_per_period"]) for a in out["attractors"])
    assert kinds == [(False, 2), (True, 1)]
    assert all(len(a["floquet_multipliers"]) == 2 for a in out["attractors"])


def test_a_failing_switching_solver_is_a_failed_solve_not_a_crash(monkeypatch):
    # the switching loop raises SolverError on a Zeno cascade or its event budget;
    # steady_state reports it as a failed solve (status FAILED) with the reason
    from hbfric import steady as steady_mod
    from hbfric.errors import SolverError

    real = steady_mod.simulate
    calls = {"n": 0}

    def failing(*a, **kw):
        calls["n"] += 1
        if calls["n"] == 1:
            raise SolverError("zeno", "17 events at the same instant", reached={"t": 0.25, "u": 0.0, "n_events": 17})
        return real(*a, **kw)

    monkeypatch.setattr(steady_mod, "simulate", failing)
    ss = steady_state(Y25, Track.harmonic(1e-3, 6.0))
    assert not ss.success and not ss.stable
    assert "time-domain solver failed at t = 0.25 s" in ss.message and "same instant" in ss.message


def test_excitation_outside_the_solved_range_is_refused():
    from hbfric.errors import ValidationError

    with pytest.raises(ValidationError, match="Omega"):
        steady_state(Y25, Track.harmonic(1e-3, 1e-6))


def test_summaries_flag_wheel_unloading():
    # dQ/Q0 >= 1 (the wheel lifts off) is flagged in the result itself, not only by the CLI
    from hbfric.harmonic_balance import solve_hb

    low = steady_state(Y25, Track.harmonic(1e-3, 6.0))
    high = steady_state(Y25, Track.harmonic(Y25.amplitude_for_ratio(300.0, 6.0), 6.0))
    assert low.summary()["wheel_unloading"] is False and low.dq_over_q0 < 1
    assert high.summary()["wheel_unloading"] is True and high.dq_over_q0 >= 1
    assert solve_hb(Y25, Track.harmonic(1e-3, 6.0)).summary()["wheel_unloading"] is False


def test_an_asymmetric_attractor_comes_with_its_mirror_image():
    # the track is symmetric, so -u(t + T/2) of the asymmetric 1.5 Hz attractor is one too
    track = Track.harmonic(0.027043735178734735, 1.5)
    found = [a for a in find_attractors(Y25, track, n_starts=9) if a.success]
    assert len(found) == 2 and all(a.stable and a.stick_intervals_per_period == 1 for a in found)
    from hbfric.steady import mirror_of

    assert mirror_of(found[1], found[0]) and not mirror_of(found[0], found[0])
    # independent: the mirror image of the run from rest, -u(t + T/2), matches the other attractor
    a, b = found
    T = a.excitation_period
    ea = a.detail.trajectory.evaluate([a.detail.t_section + 0.3 * T]).u[0]
    eb = b.detail.trajectory.evaluate([b.detail.t_section + ((a.detail.t_section + 0.8 * T - b.detail.t_section) % T)]).u[0]
    assert ea == pytest.approx(-eb, rel=1e-7)


def test_cli_hb_warns_on_an_unstable_orbit(capsys, monkeypatch):
    # the symmetric two-stick HB at 1.5 Hz, A = 3 closes exactly but repels (the time
    # domain's symmetric orbit has half-period multiplier -1.22); `hbfric hb` starts on
    # the attractor, so the unstable orbit is forced here through the solver it calls
    import hbfric.harmonic_balance as hbm
    from hbfric.cli import main

    track = Track.harmonic(0.027043735178734735, 1.5)
    sym = steady_state(Y25, track, SteadyOptions(attractor=False))
    assert sym.detail.symmetric and not sym.stable
    topo, z = hbm.guess_from_steady_state(sym)
    unstable = hbm.solve_hb(Y25, track, topology=topo, guess=z)
    assert unstable.success and unstable.stable is False
    assert main(["hb", "--freq", "1.5", "--amp", "0.027043735178734735"]) == 0
    out, err = capsys.readouterr()
    assert "stable                       True" in out and "unstable" not in err  # the attractor from rest
    monkeypatch.setattr(hbm, "solve_hb", lambda *a, **k: unstable)
    assert main(["hb", "--freq", "1.5", "--amp", "0.027043735178734735"]) == 0
    out, err = capsys.readouterr()
    assert "stable                       False" in out
    assert "warning: this periodic orbit is unstable" in err

"""The seed paper's claims (reading notes, claims 1-6) as the exact model gives them.

Each test states the claim, what the exact switching solver gives (measured numbers in
comments), and asserts the model's behaviour. Where the model disagrees with the paper
the test asserts the model's answer and says so (the README reports these numbers):

* Fig. 5 (dither 1.75 um): the motion does stop, but not at the end of the free decay:
  after the 8th half period (1.330 s, u = 1.497 mm, inside the lock zone) the dither
  makes it creep by one stick/slip per dither cycle until it rests for good at
  t = 9.1883 s, at u = 0.6754 mm (the dither-reduced lock zone
  (mu_s N - M a w^2)/k = 0.6754 mm).
* Fig. 6 caption 560 um: A = 0.9939 < 1, the suspension stays locked; the text's 566 um
  (A = 1.0046) gives the two stick sequences per period.
* Fig. 6 "high peaks": z'' and dQ jump at every stick/breakaway, but their peaks
  (0.792 m/s^2, 2357 N) are slightly *below* the rigid ride's (w^2 eta0 = 0.804 m/s^2,
  (M + m) w^2 eta0 = 2393 N).
* Fig. 8: the contact force is higher at 9 Hz at every A tested (1.05..20, rms and
  peak); the suspended-mass acceleration is higher at 6 Hz only away from breakaway:
  the peak from A ~ 1.28 on, the rms from A ~ 1.52 on; below that (e.g. A = 1.2, both
  frequencies stick/slip) it is higher at 9 Hz.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

import hbfric
from hbfric.steady import steady_state
from hbfric.timedomain import simulate

from den_hartog import no_stick_threshold_amplitude

Y25 = hbfric.preset("y25-empty")
ZL, DU = Y25.lock_zone, Y25.kinetic_offset
HALF = math.pi / Y25.omega0  # free half period (s)


def _dither(amp):
    return hbfric.Track.harmonic(dither_amp_m=amp, dither_freq_hz=90.0)


@functools.lru_cache(maxsize=None)
def _run(amp, duration):
    track = hbfric.Track.flat() if amp == 0.0 else _dither(amp)
    return simulate(Y25, track, duration, u0=14 * ZL)


@functools.lru_cache(maxsize=None)
def _steady(amp, freq):
    return steady_state(Y25, hbfric.Track.harmonic(amp, freq))


def _half_period_envelope(traj, n_half):
    """Peak |<u>| per free half period, <u> = average of u over one dither period
    (removes the 90 Hz relative motion; a 64-point rectangle rule over a full period)."""
    n = 64
    dt = 1.0 / (90.0 * n)
    st = traj.sample(dt=dt, include_events=False)
    ub = np.convolve(st.u, np.ones(n) / n, mode="same")
    out = []
    for k in range(1, n_half + 1):
        s = np.abs(st.t - k * HALF) < 0.5 * HALF
        out.append(float(np.max(np.abs(ub[s]))))
    return np.array(out)


# --------------------------------------------------------------------------------
# claim 1: free vibration from 14 z_l
# --------------------------------------------------------------------------------
def test_claim1_free_vibration_linear_decay_stops_after_8_half_periods():
    r = _run(0.0, 3.0)
    ev = r.events
    kinds = list(ev.kind)
    # 7 reversals, then the 8th slip end sticks for good
    assert kinds == ["reversal"] * 7 + ["stick"]
    assert r.stopped
    k = np.arange(1, 9)
    # each half period lasts exactly pi/omega0 (Coulomb: the frequency is unchanged);
    # 1e-12 relative: event times are polished to machine precision
    np.testing.assert_allclose(ev.t, k * HALF, rtol=1e-12)
    # 3 periods in the first second: 6 reversals before t = 1 s (f0 = 3.007 Hz)
    assert np.sum(ev.t < 1.0) == 6
    # linear decay: |u_k| = 14 z_l - 2 k du exactly (1e-12 of z_l: rounding)
    np.testing.assert_allclose(np.abs(ev.u), 14 * ZL - 2 * k * DU, rtol=0, atol=1e-12 * ZL)
    np.testing.assert_array_equal(np.sign(ev.u), (-1.0) ** k)
    # stops inside the lock zone (1.495 mm < z_l = 2.243 mm), at t = 8 pi/omega0
    assert abs(r.final_u) < ZL and abs(ev.u[6]) > ZL
    assert r.stop_time == pytest.approx(8 * HALF, rel=1e-12)  # 1.3302 s
    assert r.final_v == 0.0


# --------------------------------------------------------------------------------
# claim 2: 90 Hz dither of 10 um: linear, then exponential-like decay; never stops
# --------------------------------------------------------------------------------
def test_claim2_dither_10um_never_stops():
    r = _run(10e-6, 25.0)
    # the dither's inertia force (7435 N) exceeds mu_s N (1862 N): a permanent stick
    # is impossible, and the exact motion indeed never comes to rest
    assert _dither(10e-6).max_inertia_force(Y25.M) > Y25.static_friction
    assert not r.stopped and r.stop_time is None
    # it keeps slipping to the end: 2 reversals per dither cycle (measured 180/s)
    late = r.events.t > r.t_end - 5.0
    assert np.sum(late) >= 5 * 170
    assert all(kd == "reversal" for kd, l in zip(r.events.kind, late) if l)
    assert r.events.t[-1] > r.t_end - 1.0 / 90.0


def test_claim2_dither_10um_decay_linear_then_exponential():
    r = _run(10e-6, 25.0)
    env = _half_period_envelope(r, 16)
    dec = -np.diff(env)
    ratio = env[1:] / env[:-1]
    # linear phase (half periods 1..7): decrement 2 du = 3.738 mm per half period;
    # measured 3.728..3.736 mm, 1 % tolerance (the dither-average filter and the
    # dither's own small effect on the decrement)
    np.testing.assert_allclose(dec[:6], 2 * DU, rtol=0.01)
    # ... which is not exponential: the per-half-period ratio falls (0.86 -> 0.58)
    assert ratio[5] < ratio[0] - 0.2
    # exponential-like phase (half periods 11..15): constant ratio, measured 0.4517
    # (equivalent damping ratio -ln(0.4517)/pi = 0.253); constancy to 2 %
    tail = ratio[10:15]
    assert np.ptp(tail) < 0.02 * np.mean(tail)
    assert 0.3 < np.mean(tail) < 0.6


# --------------------------------------------------------------------------------
# claim 3: 90 Hz dither of 1.75 um: the lock zone stops the motion
# --------------------------------------------------------------------------------
def test_claim3_dither_1p75um_stops():
    r = _run(1.75e-6, 12.0)
    track = _dither(1.75e-6)
    assert r.stopped
    # model result (the paper gives no time): rest for good at t = 9.1883 s; each
    # event is exact to rounding and the time is the same with 4x finer bracketing,
    # so a 1 ms band (a tenth of a dither period) pins the dither cycle that stops it
    assert r.stop_time == pytest.approx(9.18832, abs=1e-3)
    # at rest inside the lock zone, within the dither-reduced lock zone
    # (mu_s N - M a w^2)/k = 0.6754 mm that makes the stick permanent
    reduced = (Y25.static_friction - track.max_inertia_force(Y25.M)) / Y25.k
    assert abs(r.final_u) <= reduced < ZL
    assert abs(r.final_u) == pytest.approx(0.67538e-3, rel=1e-4)
    # the free decay itself is barely changed: 8 half periods, the last reversal at
    # 1.330 s inside the lock zone (time within 1 ms and |u| within 1 % of claim 1)
    rev = np.array([kd == "reversal" for kd in r.events.kind])
    assert rev.sum() == 8
    assert r.events.t[rev][-1] == pytest.approx(8 * HALF, abs=1e-3)
    assert abs(r.events.u[rev][-1]) == pytest.approx(14 * ZL - 16 * DU, rel=0.01)
    # then it creeps: one stick + one breakaway per dither cycle until it rests
    creep = (r.events.t > 2.0) & (r.events.t < 9.0)
    kinds = [kd for kd, c in zip(r.events.kind, creep) if c]
    assert kinds.count("stick") == pytest.approx(7 * 90, abs=3)
    assert kinds.count("breakaway") == pytest.approx(7 * 90, abs=3)


def test_claim3_lock_zone_needs_small_dither():
    # the threshold between claims 2 and 3: a permanent stick needs
    # M a w^2 < mu_s N, i.e. a < 2.506 um at 90 Hz
    w = 2 * math.pi * 90.0
    a_max = Y25.static_friction / (Y25.M * w * w)
    assert 1.75e-6 < a_max < 10e-6


# --------------------------------------------------------------------------------
# claims 4 and 5: forced 6 Hz, 566 um (stick/slip) and 841 um (no stick)
# --------------------------------------------------------------------------------
def test_claim4_566um_two_stick_slip_sequences_per_period():
    ss = _steady(566e-6, 6.0)
    assert ss.success and not ss.locked
    assert ss.stick_intervals_per_period == 2
    kinds = [str(e.kind) for e in ss.events]
    assert sorted(kinds) == ["breakaway", "breakaway", "stick", "stick"]
    # model numbers (for the README): stick fraction 0.588
    assert ss.stick_fraction == pytest.approx(0.5877, abs=5e-4)


def test_claim4_566um_sudden_jumps_of_acceleration_and_contact_force():
    m = Y25
    ss = _steady(566e-6, 6.0)
    tr = ss.detail.trajectory
    dF_break = (m.mu_s - m.mu_k) * m.N  # 310 N
    for t, kd in zip(tr.events.t, tr.events.kind):
        eps = 1e-9 * ss.excitation_period
        if t + eps > tr.t_end:
            continue  # the slip end closing the period is the section, checked at the start
        s = tr.evaluate(np.array([t - eps, t + eps]))
        jump_acc = float(s.z_acc[1] - s.z_acc[0])
        jump_dq = float(s.dQ[1] - s.dQ[0])
        jump_F = float(s.F[1] - s.F[0])
        # M z'' = -(k u + F): z'' jumps by -dF/M, dQ = m eta'' + M z'' by -dF
        # (1e-6 relative: the 2e-9 T window moves the smooth parts by ~1e-8)
        assert jump_acc == pytest.approx(-jump_F / m.M, rel=1e-6)
        assert jump_dq == pytest.approx(-jump_F, rel=1e-6)
        if kd == "breakaway":
            assert abs(jump_F) == pytest.approx(dF_break, rel=1e-6)
            assert abs(jump_acc) == pytest.approx(dF_break / m.M, rel=1e-6)  # 0.1335 m/s^2
        else:  # stick: F from +-mu_k N to the holding force; measured 760 N
            assert abs(jump_F) > 0.2 * m.static_friction


def test_claim4_566um_peaks_versus_rigid_ride():
    # The paper: "high peaks". The exact model: the peaks sit at the breakaway
    # instants (while stuck z'' = eta'') and are 1.5 % BELOW the rigid (locked) ride's
    # w^2 eta0 = 0.804 m/s^2 and (M + m) w^2 eta0 = 2393 N. Measured: 0.7924 m/s^2,
    # 2357 N, dQ/Q0 = 0.081. Tolerances: half a unit of the last digit quoted.
    m = Y25
    ss = _steady(566e-6, 6.0)
    w2e = (2 * math.pi * 6.0) ** 2 * 566e-6
    assert ss.peak_acc == pytest.approx(0.7924, abs=5e-5)
    assert ss.peak_dq == pytest.approx(2357.3, abs=0.05)
    assert ss.dq_over_q0 == pytest.approx(0.0808, abs=5e-5)
    assert ss.peak_acc < w2e and ss.peak_dq < (m.M + m.m) * w2e
    tr = ss.detail.trajectory
    tb = [t for t, kd in zip(tr.events.t, tr.events.kind) if kd == "breakaway"]
    before = tr.evaluate(np.array(tb) - 1e-12)
    np.testing.assert_allclose(np.abs(before.z_acc), ss.peak_acc, rtol=1e-9)


def test_claim5_841um_stick_sequences_disappear():
    for amp in (841e-6, 840e-6):  # the text's and the caption's amplitude
        ss = _steady(amp, 6.0)
        assert ss.success and not ss.locked
        assert ss.stick_intervals_per_period == 0 and ss.stick_fraction == 0.0
        assert all(e.kind == "reversal" for e in ss.events)
    # consistent with the closed-form no-stick threshold 820.8 um (tests/den_hartog.py)
    m = Y25
    thr = no_stick_threshold_amplitude(m.M, m.k, m.mu_s, m.mu_k, m.N, 6.0)
    assert 566e-6 < thr < 840e-6


def test_fig6_caption_560um_is_locked():
    # The caption's 560 um is below breakaway (A = 0.9939): the exact model stays
    # locked, so Fig. 6 must be the text's 566 um.
    ss = _steady(560e-6, 6.0)
    assert ss.A == pytest.approx(0.9939, abs=5e-5)
    assert ss.locked and ss.stick_fraction == 1.0 and ss.peak_u == 0.0


# --------------------------------------------------------------------------------
# claim 6 (pointwise; the continuation is another issue)
# --------------------------------------------------------------------------------
def _at(A, f):
    return _steady(Y25.amplitude_for_ratio(A, f), f)


@pytest.mark.parametrize("A", [1.2, 1.5, 2.0, 3.0, 6.0, 12.0])
def test_claim6_contact_force_higher_at_9hz(A):
    # holds for rms and peak at every A tested (measured e.g. A = 3: rms 2030 vs
    # 1912 N, peak 2550 vs 2153 N)
    s6, s9 = _at(A, 6.0), _at(A, 9.0)
    assert s6.success and s9.success
    assert s9.rms_dq > s6.rms_dq
    assert s9.peak_dq > s6.peak_dq


@pytest.mark.parametrize("A", [2.0, 3.0, 6.0, 12.0])
def test_claim6_acceleration_higher_at_6hz_away_from_breakaway(A):
    # holds for the peak from A ~ 1.28 and for the rms from A ~ 1.52 on (measured
    # A = 1.5: rms 0.6566 vs 0.6587, i.e. not yet; A = 3: rms 0.821 vs 0.682,
    # peak 1.400 vs 0.940 m/s^2)
    s6, s9 = _at(A, 6.0), _at(A, 9.0)
    assert s6.rms_acc > s9.rms_acc
    assert s6.peak_acc > s9.peak_acc


def test_claim6_acceleration_near_breakaway_is_higher_at_9hz():
    # disagreement with the paper near A = 1: at A = 1.2 (both stick/slip) the 9 Hz
    # acceleration is higher: rms 0.625 vs 0.622, peak 0.776 vs 0.735 m/s^2
    s6, s9 = _at(1.2, 6.0), _at(1.2, 9.0)
    assert s9.rms_acc > s6.rms_acc
    assert s9.peak_acc > s6.peak_acc


def test_claim6_nonlinear_in_A():
    # a linear system would give rms/A constant; measured at 6 Hz: 0.351 (A = 2) and
    # 0.196 (A = 12) m/s^2 per unit A; at 9 Hz the contact force per unit A falls from
    # 989 N to 259 N. Assert a change of more than 20 %.
    for f, attr in ((6.0, "rms_acc"), (9.0, "rms_dq"), (6.0, "peak_acc"), (9.0, "peak_dq")):
        lo, hi = getattr(_at(2.0, f), attr) / 2.0, getattr(_at(12.0, f), attr) / 12.0
        assert abs(hi / lo - 1.0) > 0.2

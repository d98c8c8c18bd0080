"""Tests of :mod:`hbfric.continuation.response` (response curves) against physics that does not
depend on it.

References
----------
* The exact time-domain steady state (:func:`hbfric.timedomain.steady_state`, converged to
  a scaled residual of 1e-11, checked against Den Hartog to 1e-9 in tests/timedomain/test_shooting.py).
* Den Hartog's closed-form non-stop solution and its no-stick threshold amplitude
  (``tests/den_hartog.py``, independent of the package).
* A closed-form stick-slip orbit written here (``_fold_closed_form``: the slip ODE
  ``Omega^2 x'' + x + r = A sin tau`` solved by hand) for the fold below ``A = 1``, and
  time-domain runs (:func:`hbfric.timedomain.simulate`) started on that orbit.
* The stick law of READING-NOTES.md: locked for ``A <= 1``.

Measured (when this file was written; Y25 empty, default ContinuationOptions, H = 25,
tailed), which the tolerances below are built on:

* default branches (6 and 9 Hz, A 0..5, 51 points each) vs the time domain at every
  point: rms z'' and rms dQ <= 2.7e-9 relative (stick-slip; <= 4e-11 in pure slip),
  |X_1(u)| <= 4.4e-8, stick fraction <= 7e-9 absolute, peak z'' and dQ <= 5.5e-10.
  The issue asks for 0.1 %.
* no-stick threshold (stick vanishes) vs Den Hartog's closed form: 1.3e-12 relative at
  6 Hz (A* = 1.45688533057), 3.4e-13 at 9 Hz (A* = 1.56043587681); the same at H = 7
  and 13 with the tail. Plain (tail=False): 2.9e-2 (H = 7), 1.7e-2 (13), 9.0e-3 (25),
  4.7e-3 (49): order ~0.9 in H.
* fold of the stick-slip branch continued downwards from A = 1.2 at 6 Hz:
  A_fold = 0.99451019135 vs the closed form 0.99451019039 (9.7e-10 relative); time
  domain started on the closed-form orbit keeps stick-slip for 400 periods at
  A_fold (1 + 1e-4) and locks within 1.5 periods at A_fold (1 - 1e-4).
* frequency branch at eta0 = 2 mm (mu_k N = 0.93 of M omega0^2 eta0: enough friction),
  2..6 Hz: end of range, locked through resonance (breakaway at 3.1846 Hz), pure-slip
  points within 1e-11 of Den Hartog (peak u, X_1(u)).
* eta0 = 3 mm (0.62 < pi/4) and a reduced-friction wagon (0.66 < pi/4) continued down
  in frequency: stop "unbounded" just above f0 with |X_1(u)| up to 8.8 cm, following
  Den Hartog to 1e-13 on the way; the reduced-friction wagon continued up from 2 Hz:
  stop "unbounded" at 2.973 Hz (0.989 f0).
* eta0 = 2.3 mm (0.81 > pi/4, A(f0) = 1.03), 2.99..3.05 Hz: stick-slip(2) through
  resonance, within 1.8e-9 of the time domain (needs the resonance handling of commit
  a01c160: before it the branch stopped with "minimum step" at 3.0019 Hz).
* period doubling, mu_s = 0.3, mu_k = 0.1, eta0 = 0.25 m, 0.6..0.7 Hz, H = 50: located at
  0.6825935508 Hz on the three-stick orbit; the exact period-1 orbit's multiplier
  crosses -1 at 0.68259355069 Hz (1.2e-10 Hz away; 1.5e-8 Hz at H = 25); 1000-period
  runs settle on period 1 at -1e-3 Hz and on period 2 at +5e-4 Hz (the two periods
  3.3e-4 m apart). The period-2 branch (H = 100) vs the exact period-2 attractor up to
  its turning point at 0.68371 Hz: rms z'' <= 6e-11, peak z'' <= 1.8e-8, |X_1(u)| <=
  1.4e-9 relative, multiplier <= 2.7e-7 absolute.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

import hbfric
from hbfric.continuation import (COLUMNS, Branch, ContinuationOptions, continue_amplitude, continue_frequency,
                                 load_branch, save_branch)
from hbfric.harmonic_balance import HBOptions
from hbfric.timedomain import steady_state
from hbfric.timedomain import simulate

from den_hartog import for_model, no_stick_threshold_amplitude

Y25 = hbfric.preset("y25-empty")

# rms z'' and rms dQ vs the time domain: measured <= 2.7e-9 (the HB's stick-slip error at
# H = 25, see tests/harmonic_balance/test_events.py); 1e-7 keeps a factor ~40 of margin and is still
# 10^4 times tighter than the 0.1 %.
RTOL_RMS = 1e-7
# |X_1(u)|: measured <= 4.4e-8 (the most sensitive metric in stick-slip near A = 1).
RTOL_U1 = 1e-6
# stick fraction (absolute): measured <= 7e-9.
ATOL_STICK = 1e-7
# peaks of z'' and dQ: measured <= 5.5e-10. A peak search that zooms on the wrong one of
# two almost equal maxima of |dQ| (2.5e-4 apart at 6 Hz, A = 1.2884) fails 1e-7, which
# leaves a factor ~200 over the measured error.
RTOL_PEAK = 1e-7
# Den Hartog in pure slip: the tailed HB is exact there up to rounding (measured <= 1e-11).
RTOL_DH = 1e-9


def _label(ss) -> str:
    """The topology label of a time-domain steady state, in the Branch's vocabulary."""
    if ss.locked:
        return "locked"
    n = ss.stick_intervals_per_period
    return "slip" if n == 0 else f"stick-slip({n})"


def _default_branch(solved, freq):
    return solved(continue_amplitude, Y25, freq, 0.0, 5.0)


def _steady(solved, model, amp, freq):
    return solved(steady_state, model, hbfric.Track.harmonic(amp, freq))


def _threshold_A(freq, model=Y25):
    m = model
    eta = no_stick_threshold_amplitude(m.M, m.k, m.mu_s, m.mu_k, m.N, freq)
    return m.amplitude_ratio(eta, freq)


# --------------------------------------------------------------------------------
# amplitude branches of the default study
# --------------------------------------------------------------------------------
@pytest.mark.parametrize("freq", [6.0, 9.0])
def test_default_branch_range_topology_and_special_points(freq, solved):
    b = _default_branch(solved, freq)
    A = b["A"]
    A_star = _threshold_A(freq)
    assert b.stop_reason == "end of range"
    assert b.parameter == "A"
    assert A[0] == 0.0 and A[-1] == pytest.approx(5.0, rel=1e-12)
    assert np.all(np.diff(A) >= 0)  # no fold on the way up
    assert np.all(b["consistent"])
    assert np.all(b["residual"] <= 10 * ContinuationOptions().hb.tol)
    assert len(b) >= 40  # max_parameter_step 0.025 of the range and the locked points
    topo = b["topology"]
    for a, t in zip(A, topo):
        if a <= 1.0:
            assert t == "locked", (a, t)  # A <= 1: the suspension rides rigidly
        elif abs(a / A_star - 1) < 1e-8:
            assert t in ("stick-slip(2)", "slip")  # the located change itself
        elif a < A_star:
            assert t == "stick-slip(2)", (a, t)  # two stick intervals per period
        else:
            assert t == "slip", (a, t)
    # all three regimes are populated, in this order
    first = {t: int(np.flatnonzero(topo == t)[0]) for t in ("locked", "stick-slip(2)", "slip")}
    assert first["locked"] < first["stick-slip(2)"] < first["slip"]
    assert np.all(b["stick_fraction"][topo == "locked"] == 1.0)
    assert np.all(b["stick_fraction"][topo == "slip"] == 0.0)
    inner = (topo == "stick-slip(2)") & (np.abs(A / A_star - 1) > 1e-8)
    ss = b["stick_fraction"][inner]
    assert np.all((ss > 0) & (ss < 1))  # 0 only at the located change (zero-length sticks)
    kinds = [s.kind for s in b.special]
    assert kinds == ["breakaway", "topology change", "end"]
    assert b.special[0].A == pytest.approx(1.0, abs=1e-12)  # breakaway at A = 1 exactly
    assert "stick vanishes" in b.special[1].detail
    assert b.folds() == []


@pytest.mark.parametrize("freq", [6.0, 9.0])
def test_default_branch_matches_time_domain_at_every_point(freq, solved):
    b = _default_branch(solved, freq)
    A_star = _threshold_A(freq)
    checked = 0
    for i in range(len(b)):
        if b["A"][i] == 0.0:
            continue
        ss = _steady(solved, Y25, float(b["amp_m"][i]), freq)
        assert ss.success
        ctx = (freq, b["A"][i], b["topology"][i])
        if abs(b["A"][i] / A_star - 1) > 1e-8:  # away from the located change itself
            assert b["topology"][i] == _label(ss), ctx
        assert b["rms_acc_m_s2"][i] == pytest.approx(ss.rms_acc, rel=RTOL_RMS), ctx
        assert b["rms_dq_N"][i] == pytest.approx(ss.rms_dq, rel=RTOL_RMS), ctx
        assert b["peak_acc_m_s2"][i] == pytest.approx(ss.peak_acc, rel=RTOL_PEAK), ctx
        assert b["peak_dq_N"][i] == pytest.approx(ss.peak_dq, rel=RTOL_PEAK), ctx
        assert b["stick_fraction"][i] == pytest.approx(ss.stick_fraction, abs=ATOL_STICK), ctx
        if not ss.locked:
            assert b["u1_amplitude_m"][i] == pytest.approx(ss.u1_amplitude, rel=RTOL_U1), ctx
        else:
            assert b["u1_amplitude_m"][i] == 0.0
        checked += 1
    assert checked >= 40


@pytest.mark.parametrize("freq", [6.0, 9.0])
def test_no_stick_threshold_matches_den_hartog(freq, solved):
    """The located "stick vanishes" point vs Den Hartog's closed-form threshold.

    The issue asks for 1e-6 relative. At the located point the motion is pure slip, where
    the tailed HB is exact to rounding, and the secant stops at |monitor| < 1e-13: measured
    1.3e-12 (6 Hz) and 3.4e-13 (9 Hz), so 1e-9 is asserted."""
    b = _default_branch(solved, freq)
    (tc,) = [s for s in b.special if s.kind == "topology change"]
    A_star = _threshold_A(freq)
    assert tc.A == pytest.approx(A_star, rel=1e-9)
    if freq == 6.0:  # the issue: the exact threshold lies between 800 and 850 um
        assert 800e-6 < Y25.amplitude_for_ratio(tc.A, freq) < 850e-6


def test_plain_threshold_error_shrinks_with_H():
    """Without the tail the event condition x' = 0 is evaluated on the truncated series,
    whose error at the kink is O(1/H): the located threshold converges like 1/H (measured
    2.9e-2, 1.7e-2, 9.0e-3 at H = 7, 13, 25). With the tail it is exact already at H = 7."""
    A_star = _threshold_A(6.0)
    errs = []
    for H in (7, 13, 25):
        b = continue_amplitude(Y25, 6.0, 1.3, 1.6, ContinuationOptions(hb=HBOptions(harmonics=H, tail=False, tol=1e-11)))
        assert b.stop_reason == "end of range"
        (tc,) = [s for s in b.special if s.kind == "topology change"]
        errs.append(tc.A / A_star - 1)
    errs = np.array(errs)
    assert np.all(errs < 0) and np.all(np.abs(errs) > 1e-3)  # a real truncation error
    assert np.all(np.diff(np.abs(errs)) < 0)  # shrinks with H
    order = -math.log(abs(errs[-1] / errs[0])) / math.log(25 / 7)
    assert 0.7 < order < 1.3  # ~1/H (measured 0.92)
    b = continue_amplitude(Y25, 6.0, 1.3, 1.6, ContinuationOptions(hb=HBOptions(harmonics=7, tail=True, tol=1e-11)))
    (tc,) = [s for s in b.special if s.kind == "topology change"]
    assert tc.A == pytest.approx(A_star, rel=1e-9)  # measured 1.3e-12 at H = 7


# --------------------------------------------------------------------------------
# frequency branches through resonance
# --------------------------------------------------------------------------------
def _friction_over_resonant_forcing(model, amp):
    """mu_k N / (M omega0^2 eta0): Den Hartog's non-stop motion is bounded at resonance
    only for values above pi/4."""
    return model.mu_k * model.N / (model.M * model.omega0**2 * amp)


def test_frequency_branch_with_enough_friction_stays_bounded_through_resonance(solved):
    amp = 2e-3
    assert _friction_over_resonant_forcing(Y25, amp) > math.pi / 4  # 0.93
    b = continue_frequency(Y25, amp, 2.0, 6.0)
    f = b["freq_hz"]
    assert b.stop_reason == "end of range"
    assert b.parameter == "freq_hz"
    assert f[0] == 2.0 and f[-1] == pytest.approx(6.0, rel=1e-12)
    assert np.all(np.diff(f) >= 0)
    assert np.all(b["consistent"])
    # bounded: nothing near the unbounded limit (1e3 lock zones); measured max 3.1 mm
    assert np.max(b["u1_amplitude_m"]) < 5e-3
    # the exact motion sticks at resonance: locked there (A(f0) = 0.89 < 1), the branch's
    # locked stretch covers f0, and the time domain agrees
    ss0 = _steady(solved, Y25, amp, Y25.f0)
    assert ss0.success and ss0.locked
    (brk,) = [s for s in b.special if s.kind == "breakaway"]
    assert brk.parameter > Y25.f0 * 1.01
    assert brk.A == pytest.approx(1.0, abs=1e-12)
    assert np.all(b["topology"][f < brk.parameter] == "locked")
    assert set(b["topology"]) == {"locked", "stick-slip(2)", "slip"}
    n_dh = 0
    for i in range(len(b)):
        ss = _steady(solved, Y25, amp, float(f[i]))
        ctx = (f[i], b["topology"][i])
        assert ss.success, ctx
        located = any(abs(f[i] / s.parameter - 1) < 1e-8 for s in b.special)
        if not located:
            assert b["topology"][i] == _label(ss), ctx
        assert b["rms_acc_m_s2"][i] == pytest.approx(ss.rms_acc, rel=RTOL_RMS), ctx
        assert b["rms_dq_N"][i] == pytest.approx(ss.rms_dq, rel=RTOL_RMS), ctx
        # where the motion does not stop: Den Hartog's closed form
        if b["topology"][i] == "slip":
            dh = for_model(Y25, amp, float(f[i]))
            assert dh is not None and dh.is_nonstop(), ctx
            assert b["peak_u_m"][i] == pytest.approx(dh.U, rel=RTOL_DH), ctx
            assert abs(b.u_harmonics[i][1] / dh.u_first_harmonic() - 1) < RTOL_DH, ctx
            assert b["peak_acc_m_s2"][i] == pytest.approx(dh.peak_acceleration, rel=RTOL_DH), ctx
            n_dh += 1
    assert n_dh >= 20


@pytest.mark.parametrize(
    "model, amp",
    [(Y25, 3e-3), (Y25.with_(mu_k=0.12, mu_s=0.144), 2e-3)],
    ids=["y25-3mm", "y25-low-friction-2mm"],
)
def test_frequency_branch_with_too_little_friction_is_unbounded(model, amp):
    """Coming down from 6 Hz in pure slip the response follows Den Hartog's curve, whose
    amplitude grows without bound at f0 when mu_k N < pi/4 M omega0^2 eta0."""
    assert _friction_over_resonant_forcing(model, amp) < math.pi / 4  # 0.62, 0.66
    b = continue_frequency(model, amp, 6.0, 2.0)
    assert b.stop_reason == "unbounded", b.message
    f, u1 = b["freq_hz"], b["u1_amplitude_m"]
    slip = b["topology"] == "slip"
    assert np.all(slip)
    # it stops on the way into resonance, from above, with the amplitude growing
    assert model.f0 < f[-1] < 1.02 * model.f0
    assert np.all(np.diff(f) < 0) and np.all(np.diff(u1) > 0)
    assert u1[-1] > 10 * u1[0]  # measured 8.8 cm vs 6.3 mm at 6 Hz (y25-3mm)
    for i in range(len(b)):
        dh = for_model(model, amp, float(f[i]))
        assert dh is not None
        assert b["peak_u_m"][i] == pytest.approx(dh.U, rel=RTOL_DH), f[i]
        assert abs(b.u_harmonics[i][1] / dh.u_first_harmonic() - 1) < RTOL_DH, f[i]


def test_frequency_branch_through_resonance_in_stick_slip(solved):
    """Enough friction (0.81 > pi/4) but A(f0) = 1.03: the exact motion sticks twice a
    period at resonance, where the condensed balance has 1/(1 - Omega^2) factors. The
    branch must pass f0 and keep matching the time domain (measured 1.8e-9)."""
    amp = 2.3e-3
    assert _friction_over_resonant_forcing(Y25, amp) > math.pi / 4
    ss0 = _steady(solved, Y25, amp, Y25.f0)
    assert ss0.success and _label(ss0) == "stick-slip(2)"
    b = continue_frequency(Y25, amp, 2.99, 3.05)
    assert b.stop_reason == "end of range", b.message
    f = b["freq_hz"]
    assert f[0] < Y25.f0 < f[-1]
    assert np.min(np.abs(f / Y25.f0 - 1)) < 1e-3  # points close to resonance on the way
    assert np.all(b["topology"] == "stick-slip(2)") and np.all(b["consistent"])
    assert np.max(b["u1_amplitude_m"]) < 1e-3  # bounded (measured 0.79 mm)
    for i in range(0, len(b), 3):
        ss = _steady(solved, Y25, amp, float(f[i]))
        assert ss.success and _label(ss) == "stick-slip(2)", f[i]
        assert b["rms_acc_m_s2"][i] == pytest.approx(ss.rms_acc, rel=RTOL_RMS), f[i]
        assert b["rms_dq_N"][i] == pytest.approx(ss.rms_dq, rel=RTOL_RMS), f[i]


def test_frequency_branch_too_little_friction_from_below_is_unbounded():
    """Going up in frequency into resonance with too little friction (0.66 < pi/4): the
    response grows (pure slip, on Den Hartog's curve) until the branch stops with
    "unbounded" at f0."""
    model = Y25.with_(mu_k=0.12, mu_s=0.144)
    amp = 2e-3
    assert _friction_over_resonant_forcing(model, amp) < math.pi / 4
    b = continue_frequency(model, amp, 2.0, 6.0)
    assert b.stop_reason == "unbounded", b.message
    f, u1 = b["freq_hz"], b["u1_amplitude_m"]
    assert 0.97 * model.f0 < f[-1] < 1.02 * model.f0
    slip = np.flatnonzero(b["topology"] == "slip")
    assert len(slip) >= 3 and u1[-1] == np.max(u1)
    assert u1[-1] > 5 * u1[slip[0]]  # growing into resonance
    for i in slip:
        dh = for_model(model, amp, float(f[i]))
        assert dh is not None and dh.is_nonstop()
        assert b["peak_u_m"][i] == pytest.approx(dh.U, rel=RTOL_DH), f[i]


# --------------------------------------------------------------------------------
# fold: the stick-slip branch below A = 1
# --------------------------------------------------------------------------------
def _slip_stop(A, tb, Om, r):
    """Slip + from rest at ``x_s = A sin(tb) - 1`` (breakaway: g - x_s = 1 with
    ``g = A sin tau``) under ``Omega^2 x'' + x + r = A sin tau``, solved in closed form;
    returns (x at the first stop + x_s, tau of that stop, x_s). The half-wave symmetric
    two-stick orbit stops at ``-x_s``, so the first value is its residual."""
    xs = A * math.sin(tb) - 1.0
    D = 1.0 - Om * Om
    w = 1.0 / Om
    a = xs + r - A * math.sin(tb) / D  # x(tb) = x_s
    b = -A * math.cos(tb) * Om / D  # x'(tb) = 0

    def x(t):
        return A * math.sin(t) / D - r + a * math.cos(w * (t - tb)) + b * math.sin(w * (t - tb))

    def v(t):
        return A * math.cos(t) / D - a * w * math.sin(w * (t - tb)) + b * w * math.cos(w * (t - tb))

    ts = tb + np.linspace(1e-9, math.pi, 4001)
    vs = np.array([v(t) for t in ts])
    k = int(np.flatnonzero(vs <= 0)[0])
    t_stop = brentq(v, ts[k - 1], ts[k], xtol=1e-15)
    return x(t_stop) + xs, t_stop, xs


def _fold_closed_form(model, freq):
    """The smallest A of the two-stick orbit: A(tb) from the closed-form residual, then
    its minimum over the breakaway instant tb (the branch can only exist for tb <= pi/2,
    where the holding force still rises at breakaway)."""
    Om = 2 * math.pi * freq / model.omega0
    r = model.mu_k / model.mu_s

    def A_of(tb):
        return brentq(lambda A: _slip_stop(A, tb, Om, r)[0], 0.9, 1.3, xtol=1e-15)

    res = minimize_scalar(A_of, bounds=(1.2, math.pi / 2), method="bounded", options={"xatol": 1e-9})
    return res.fun, res.x, A_of, Om, r


def test_fold_below_breakaway_matches_closed_form_and_time_domain():
    """Continued downwards from A = 1.2 at 6 Hz, the stick-slip branch goes on below
    A = 1 (it coexists with the locked state) and turns at a fold. Its A agrees with the
    closed-form orbit (measured 9.7e-10; 1e-7 allows the HB's stick-slip error, ~3e-9
    in the metrics at H = 25), and the time domain confirms the orbit exists just above
    and not just below."""
    freq = 6.0
    b = continue_amplitude(Y25, freq, 1.2, 0.9)
    assert b.stop_reason == "end of range", b.message
    (fold,) = b.folds()
    A_f, tb_f, A_of, Om, r = _fold_closed_form(Y25, freq)
    assert 0.99 < A_f < 1.0
    assert tb_f < math.pi / 2 - 1e-3  # an interior minimum, not the consistency edge
    assert fold.A == pytest.approx(A_f, rel=1e-7)
    assert "stick-slip(2)" in fold.detail
    # the branch ends locked, after stick-slip points below A = 1
    topo, A = b["topology"], b["A"]
    assert topo[0] == "stick-slip(2)" and topo[-1] == "locked"
    assert np.any((topo == "stick-slip(2)") & (A < 1.0))
    assert np.all(A[topo == "locked"] <= 1.0)
    assert np.all(b["consistent"])
    # time domain, started in the middle of a stick interval of the closed-form orbit
    w, zl, T = 2 * math.pi * freq, Y25.lock_zone, 1.0 / freq
    periods = 100
    # just above: the orbit (upper arm, tb < tb_f) is periodic and persists
    A_up = A_f * (1 + 1e-4)
    tb = brentq(lambda t: A_of(t) - A_up, 1.2, tb_f, xtol=1e-14)
    _, t_stop, xs = _slip_stop(A_up, tb, Om, r)
    t_mid = 0.5 * (t_stop + tb + math.pi)  # stuck at -x_s on [t_stop, tb + pi]
    tr = hbfric.Track.harmonic(Y25.amplitude_for_ratio(A_up, freq), freq)
    run = simulate(Y25, tr, periods * T, u0=-xs * zl, v0=0.0, t0=t_mid / w)
    assert not run.stopped
    last = run.events.t[run.events.t > run.t_end - T]
    assert len(last) == 4  # stick, breakaway, stick, breakaway
    assert run.final_u == pytest.approx(-xs * zl, rel=1e-6)  # back on the orbit after 100 T
    assert run.final_v == 0.0  # stuck
    # just below: no two-stick orbit; from the fold orbit the motion locks for good
    A_dn = A_f * (1 - 1e-4)
    _, t_stop, xs = _slip_stop(A_f, tb_f, Om, r)
    t_mid = 0.5 * (t_stop + tb_f + math.pi)
    tr = hbfric.Track.harmonic(Y25.amplitude_for_ratio(A_dn, freq), freq)
    run = simulate(Y25, tr, periods * T, u0=-xs * zl, v0=0.0, t0=t_mid / w)
    assert run.stopped and run.stop_time < run.t0 + 5 * T  # measured 1.4 periods


# --------------------------------------------------------------------------------
# Branch files
# --------------------------------------------------------------------------------
def _assert_same_branch(a: Branch, b: Branch):
    assert a.parameter == b.parameter
    assert a.stop_reason == b.stop_reason and a.message == b.message
    assert len(a) == len(b)
    for k in COLUMNS:
        x, y = a.columns[k], b.columns[k]
        assert len(x) == len(y), k
        if k == "topology":
            assert list(x) == list(y), k
        else:
            assert np.array_equal(np.asarray(x, dtype=float), np.asarray(y, dtype=float)), k  # exact (repr)
    assert len(a.event_tau) == len(b.event_tau)
    for x, y in zip(a.event_tau, b.event_tau):
        assert np.array_equal(x, y)
    assert tuple(map(tuple, a.event_kind)) == tuple(map(tuple, b.event_kind))
    assert a.u_harmonics.shape == b.u_harmonics.shape
    assert np.array_equal(a.u_harmonics, b.u_harmonics)
    assert np.array_equal(a.floquet_multipliers, b.floquet_multipliers)
    assert a.special == b.special
    assert len(a.switched) == len(b.switched)
    for x, y in zip(a.switched, b.switched):
        _assert_same_branch(x, y)
        assert x.meta["switched_from"] == y.meta["switched_from"]


def test_branch_save_load_round_trip(tmp_path):
    b = continue_amplitude(Y25, 6.0, 1.2, 0.9)  # has a fold, a topology change and an end
    assert {s.kind for s in b.special} >= {"fold", "topology change", "end"}
    csv_path, json_path = save_branch(b, tmp_path / "fold.csv")
    assert json_path.name == "fold.csv.json"
    back = load_branch(csv_path)
    _assert_same_branch(b, back)
    assert back.meta["model"] == b.meta["model"]
    assert back.meta["options"] == b.meta["options"]
    assert back.meta["range"] == [1.2, 0.9]
    assert "versions" in back.meta and "timing_s" in back.meta
    # a second save of the loaded branch writes the same CSV
    csv2, _ = save_branch(back, tmp_path / "again.csv")
    assert csv2.read_text() == csv_path.read_text()


def test_branch_save_load_frequency_branch_and_missing_file(tmp_path, solved):
    b = _default_branch(solved, 9.0)
    p, jp = save_branch(b, tmp_path / "b9.csv", tmp_path / "side.json")
    _assert_same_branch(b, load_branch(p, jp))
    with pytest.raises(hbfric.ValidationError) as e:
        load_branch(p)  # the default sidecar name does not exist
    assert e.value.field == "json"


# --------------------------------------------------------------------------------
# input validation
# --------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, field", [
    (dict(step_init=1.0), "step_init"),
    (dict(step_min=-1.0), "step_min"),
    (dict(harmonics=0), "harmonics"),
    (dict(max_points=0), "max_points"),
    (dict(max_parameter_step=float("nan")), "max_parameter_step"),
])
def test_options_validation_names_the_field(kwargs, field):
    """The flat option keys (a study file's [options], the CLI) name the field."""
    with pytest.raises(hbfric.ValidationError) as e:
        ContinuationOptions.from_flat(**kwargs)
    assert e.value.field == field


def test_range_validation_names_the_field():
    with pytest.raises(hbfric.ValidationError) as e:
        continue_amplitude(Y25, 6.0, -1.0, 5.0)
    assert e.value.field == "A_from"
    with pytest.raises(hbfric.ValidationError) as e:
        continue_amplitude(Y25, 6.0, 2.0, 2.0)
    assert e.value.field == "A_to"
    with pytest.raises(hbfric.ValidationError) as e:
        continue_frequency(Y25, 1e-3, 0.0, 5.0)
    assert e.value.field == "f_from"



# --------------------------------------------------------------------------------
# stability along a branch
# --------------------------------------------------------------------------------
# Independent references: the exact time-domain periodic orbit (hbfric.timedomain, Newton
# shooting on the event map) for the multipliers, and long time-domain runs from rest
# (hbfric.timedomain.simulate) for which orbit the wagon settles on.
#
# Measured (H = 25, tailed): branch multipliers vs the time-domain orbit's <= 3e-9
# absolute on the default branches; located symmetry-breaking points: the time-domain
# symmetric orbit's half-period multiplier mu + 1 changes sign within 1e-8 of them; the
# last period of a 300 s run from rest has |X_1(u)| within 1.7e-4 relative of the stable
# branch linearly interpolated between its points (up to 0.1 apart in A: the
# interpolation error; 5e-8..1.1e-6 next to a point), and the run repeats to 1e-12 z_l
# per period.
ATOL_MULT = 1e-6  # measured <= 3e-9: the HB orbit's error at H = 25 (~1e-8) propagates to the multipliers
RTOL_U1_INTERP = 1e-3  # measured <= 1.7e-4: linear interpolation between branch points


def _last_period(model, freq, A, duration=300.0):
    """Stick intervals and |X_1(u)| of the last period of a run from rest, and how far
    (in lock zones) that period is from the one before (settled: ~1e-12)."""
    tr = hbfric.Track.harmonic(model.amplitude_for_ratio(A, freq), freq)
    T = 1.0 / freq
    run = simulate(model, tr, round(duration * freq) * T)
    t = np.linspace(run.t_end - T, run.t_end, 4096, endpoint=False)
    u = run.evaluate(t).u
    x1 = 2 * abs(np.mean(u * np.exp(-2j * math.pi * freq * t)))
    ev = run.events
    sel = (np.asarray(ev.t) >= run.t_end - T) & (np.asarray(ev.t) < run.t_end)
    n_stick = sum(1 for k in np.asarray(ev.kind, dtype=object)[sel] if k == "stick")
    drift = float(np.max(np.abs(u - run.evaluate(t - T).u))) / model.lock_zone
    return n_stick, x1, drift


def _on(branch, A):
    """|X_1(u)| of ``branch`` at ``A`` (linear interpolation over its rows, which must
    be monotone in A around it) and the topology of the nearest row."""
    a, u1 = branch["A"], branch["u1_amplitude_m"]
    i = int(np.argmin(np.abs(a - A)))
    j = i + 1 if (a[i] < A) == (a[min(i + 1, len(a) - 1)] > a[i]) else i - 1
    j = min(max(j, 0), len(a) - 1)
    w = (A - a[i]) / (a[j] - a[i]) if a[j] != a[i] else 0.0
    return u1[i] + w * (u1[j] - u1[i]), branch["topology"][i], bool(branch["stable"][i])


@pytest.mark.parametrize("freq", [6.0, 9.0])
def test_default_branches_stay_stable_and_match_the_time_domain_multipliers(freq, solved):
    """Fig. 8's branches: every point stable, no bifurcation, nothing switched; the
    multipliers equal those of the exact time-domain orbit (reached from rest) at a
    few points in stick-slip and in pure slip."""
    b = _default_branch(solved, freq)
    assert np.all(b["stable"])
    assert b.bifurcations() == [] and b.switched == ()
    locked = b["topology"] == "locked"
    assert np.all(b["max_abs_multiplier"][locked] == 1.0)
    rows = [i for i in range(len(b)) if not locked[i]][::12]
    assert len(rows) >= 3
    for i in rows:
        ss = _steady(solved, Y25, float(b["amp_m"][i]), freq)
        assert ss.success and ss.stable
        assert _label(ss) == b["topology"][i]
        assert b["max_abs_multiplier"][i] == pytest.approx(ss.max_abs_multiplier, abs=ATOL_MULT)
        lam_b = np.sort_complex(b.floquet_multipliers[i])
        lam_t = np.sort_complex(np.asarray(ss.floquet_multipliers, complex))
        assert np.allclose(lam_b, lam_t, atol=ATOL_MULT)


def _cli_branch(tmpdir):
    """Issue reproducer: ``hbfric continue --mu-s 0.3 --mu-k 0.1 --freq 1.5 --A-from 1 --A-to 2``."""
    from pathlib import Path

    from hbfric.cli import main

    path = Path(tmpdir) / "w.csv"
    rc = main(["continue", "--mu-s", "0.3", "--mu-k", "0.1", "--freq", "1.5", "--A-from", "1", "--A-to", "2",
               "--csv", str(path)])
    assert rc == 0
    return path


def test_reproducer_symmetric_branch_unstable_past_symmetry_breaking_and_asymmetric_branch_followed(tmp_path_factory):
    """mu_s = 0.3, mu_k = 0.1, 1.5 Hz, A = 1..2: the symmetric two-stick branch loses
    stability at a symmetry-breaking point; the CLI writes the asymmetric branch beside
    it (``w_asym.csv``), stable, with one stick interval per period from A ~ 1.15; long
    runs from rest settle on what the branches say."""
    path = _cli_branch(str(tmp_path_factory.mktemp("repro")))
    assert path.with_name("w_asym.csv").exists() and path.with_name("w_asym.csv.json").exists()
    b = load_branch(path)
    model = Y25.with_(mu_s=0.3, mu_k=0.1)
    (sb,) = [s for s in b.special if s.kind == "symmetry-breaking"]
    assert 1.0 < sb.A < 1.1
    lam = np.array([complex(*m) for m in sb.multipliers])
    assert np.max(np.abs(lam)) == pytest.approx(1.0, abs=1e-6)  # lambda = mu^2 = +1
    moving = b["topology"] != "locked"
    assert np.all(b["stable"][moving & (b["A"] < sb.A - 1e-6)])
    assert not np.any(b["stable"][b["A"] > sb.A + 1e-6])
    assert set(b["topology"][moving]) == {"stick-slip(2)"}
    (asym,) = b.switched
    assert asym.meta["switched_from"]["kind"] == "symmetry-breaking"
    assert asym["A"][0] == sb.A and asym.stop_reason == "end of range"
    assert np.all(asym["stable"][1:])
    assert np.all(asym["topology"][asym["A"] > 1.15] == "stick-slip(1)")
    # the time domain from rest: two sticks (the symmetric orbit) below, one above
    for A, branch, n_stick in ((sb.A * 0.98, b, 2), (1.3, asym, 1), (1.9, asym, 1)):
        n, x1, drift = _last_period(model, 1.5, A)
        assert drift < 1e-6
        u1, topo, stable = _on(branch, A)
        assert n == n_stick and topo == f"stick-slip({n_stick})" and stable
        assert x1 == pytest.approx(u1, rel=RTOL_U1_INTERP)


def _preset_branch(solved, freq):
    return solved(continue_amplitude, Y25, freq, 1.0, 5.0)


@pytest.mark.parametrize("freq", [1.5, 2.0 * 0.8])
def test_preset_symmetry_breaking_located_and_confirmed_by_the_time_domain(freq, solved):
    """Y25 at 1.5 and 1.6 Hz: the continuation locates where the symmetric orbit loses
    stability (its located A is a regression value, tests/regression). Independent: the time-domain
    symmetric orbit's half-period multiplier crosses -1 within 1e-8 of it, and long
    runs from rest 2 % below settle on the symmetric orbit (two sticks) and 2 % above
    on a stable orbit with one stick that a switched branch of the result follows."""
    from hbfric.timedomain import SteadyOptions

    b = _preset_branch(solved, freq)
    assert b.stop_reason == "end of range", b.message
    (sb,) = [s for s in b.special if s.kind == "symmetry-breaking"]
    opts = SteadyOptions(attractor=False, symmetric=True)
    mus = []
    for A in (sb.A * (1 - 1e-8), sb.A * (1 + 1e-8)):
        ss = steady_state(Y25, hbfric.Track.harmonic(Y25.amplitude_for_ratio(A, freq), freq), opts)
        assert ss.success and ss.floquet.symmetric
        mu = ss.floquet.half_multipliers
        mus.append(float(np.real(mu[np.argmin(np.abs(mu + 1))])) + 1.0)
    assert mus[0] > 0 > mus[1]  # mu > -1 below (stable), < -1 above
    n, x1, drift = _last_period(Y25, freq, sb.A * 0.98)
    u1, topo, stable = _on(b, sb.A * 0.98)
    assert drift < 1e-6 and n == 2 and topo == "stick-slip(2)" and stable
    assert x1 == pytest.approx(u1, rel=RTOL_U1_INTERP)
    A_up = sb.A * 1.02
    n, x1, drift = _last_period(Y25, freq, A_up)
    assert drift < 1e-6 and n == 1
    past = (b["A"] > sb.A + 1e-6) & (b["A"] < sb.A * 1.1) & (b["topology"] == "stick-slip(2)")
    assert np.any(past) and not np.any(b["stable"][past])  # the symmetric branch is unstable there
    hits = []
    for child in b.switched:
        a = child["A"]
        if len(a) > 2 and a[1:].min() < A_up < a[1:].max():
            u1, topo, stable = _on(child, A_up)
            if stable and topo == "stick-slip(1)":
                hits.append(abs(x1 - u1) / x1)
    assert hits and min(hits) < RTOL_U1_INTERP


def test_reseeded_segment_checks_the_unbounded_limit_at_its_first_point():
    """At resonance with too little friction the branch stops as unbounded without
    writing a point beyond the unbounded limit (the first point of a re-seeded segment
    is checked like every other)."""
    model = Y25.with_(mu_s=0.01, mu_k=0.01)
    b = continue_frequency(model, 1e-3, 2.0, 4.0)
    assert b.stop_reason == "unbounded"
    opts = ContinuationOptions()
    assert np.all(b["u1_amplitude_m"] <= opts.unbounded_amplitude * model.lock_zone)


def test_switch_branches_off_and_option_validation():
    model = Y25.with_(mu_s=0.3, mu_k=0.1)
    b = continue_amplitude(model, 1.5, 1.0, 1.1, ContinuationOptions(switch_branches=False))
    assert b.switched == ()
    assert [s.kind for s in b.special if s.kind == "symmetry-breaking"] == ["symmetry-breaking"]
    for kw, fieldname in ((dict(switch_branches=1), "switch_branches"), (dict(locate_tol=0.0), "locate_tol")):
        with pytest.raises(hbfric.ValidationError) as e:
            ContinuationOptions(**kw)
        assert e.value.field == fieldname


# ----------------------------------------------------------------------------------
# period doubling and the period-2 branch
# ----------------------------------------------------------------------------------
# The period-doubling run (shared_runs.PD_ARGS, H = 50) is the session fixture ``pd_run``
# of tests/conftest.py; its located frequency is pinned in tests/regression.


def _u_of(branch, i, t):
    """``u(t)`` (m) of point ``i`` of a branch from its saved harmonics."""
    k = int(branch.meta.get("period_multiple", 1))
    w = 2 * math.pi * branch["freq_hz"][i] / k
    uh = branch.u_harmonics[i]
    return float(np.real(np.sum(uh * np.exp(1j * np.arange(len(uh)) * w * t))))


def _on_period1_orbit(b, f):
    """A state on the period-1 orbit of ``b`` at the point nearest ``f``: the start of
    its first stick, ``(t, u)`` (s, m)."""
    i = int(np.argmin(np.abs(b["freq_hz"] - f)))
    t = b.event_tau[i][list(b.event_kind[i]).index("stick")] / (2 * math.pi * b["freq_hz"][i])
    return t, _u_of(b, i, t + 1e-4)  # u of the stick (the reconstruction is smooth there)


@pytest.mark.slow
def test_period_doubling_located_and_confirmed_by_the_time_domain(pd_run):
    """The located period doubling (its frequency is a regression value,
    tests/regression): the multiplier is -1 there. Independent: the exact time domain's period-1 orbit (Newton shooting, not
    the attractor) has its multiplier cross -1 within 1e-8 Hz of it (measured 1.2e-10),
    and long runs (1000 T) started on the period-1 orbit settle on period 1 below it
    (multiplier -0.97 there) and on period 2 above it."""
    from hbfric.timedomain import SteadyOptions

    _, b = pd_run
    model = Y25.with_(mu_s=0.3, mu_k=0.1)
    (pd,) = [s for s in b.special if s.kind == "period-doubling" and "jumps" not in s.detail]
    lam = np.array([complex(*m) for m in pd.multipliers])
    assert np.min(np.abs(lam + 1)) < 1e-9
    t_s, u_s = _on_period1_orbit(b, pd.parameter)
    opts = SteadyOptions(attractor=False, max_period_multiple=1, symmetric=False)
    side = []
    for f in (pd.parameter - 1e-8, pd.parameter + 1e-8):
        ss = steady_state(model, hbfric.Track.harmonic(0.25, f), opts, u0=u_s, v0=0.0, t0=t_s)
        assert ss.success and ss.period_multiple == 1 and not ss.floquet.symmetric
        lam1 = ss.floquet_multipliers[np.argmin(np.abs(ss.floquet_multipliers + 1))]
        side.append(float(lam1.real) + 1.0)
    assert side[0] > 0 > side[1]  # lambda > -1 below (stable), < -1 above
    for df, period in ((-1e-3, 1), (5e-4, 2)):
        T = 1.0 / (pd.parameter + df)
        run = simulate(model, hbfric.Track.harmonic(0.25, pd.parameter + df), 1000 * T, u0=u_s, v0=0.0, t0=t_s)
        u = run.evaluate(t_s + T * np.arange(980, 1000)).u  # stroboscopic samples
        # settled: every second sample repeats to 1e-10 m (measured 1e-13)
        assert np.ptp(u[::2]) < 1e-10 and np.ptp(u[1::2]) < 1e-10
        if period == 1:
            assert abs(u[1] - u[0]) < 1e-10
        else:
            assert abs(u[1] - u[0]) > 1e-4  # measured 3.3e-4 m: the two periods differ


@pytest.mark.slow
def test_period2_branch_switched_saved_and_matching_the_exact_period2_attractor(pd_run):
    """The period-2 branch starts at the period doubling, forwards (supercritical),
    stable, saved as ``pd_period2.csv`` and listed in the sidecar; at three of its points
    the exact time domain started on the (now unstable) period-1 orbit returns a
    period-2 attractor with the same rms and peak z'', |X_1(u)| and multiplier
    (measured <= 6e-11, 2e-8, 1.4e-9 relative and 3e-7 absolute)."""
    import json

    from hbfric.timedomain import SteadyOptions

    path, b = pd_run
    model = Y25.with_(mu_s=0.3, mu_k=0.1)
    assert path.with_name("pd_period2.csv").exists() and path.with_name("pd_period2.csv.json").exists()
    side = json.loads(path.with_name("pd.csv.json").read_text())
    assert [c["csv"] for c in side["switched_branches"]] == ["pd_period2.csv"]
    (p2,) = b.switched
    assert p2.meta["name"] == "period2" and p2.meta["period_multiple"] == 2
    assert p2.meta["switched_from"]["kind"] == "period-doubling"
    (pd,) = [s for s in b.special if s.kind == "period-doubling" and "jumps" not in s.detail]
    assert p2["freq_hz"][0] == pytest.approx(pd.parameter, rel=1e-9)
    assert p2["freq_hz"][1] > p2["freq_hz"][0]  # supercritical: the period-2 orbits lie above
    assert np.all(p2["stable"][1:])
    assert np.all(p2["topology"] == "stick-slip(6)")  # three sticks per track period, twice
    # up to the turning point of the period-2 branch (a non-smooth fold)
    (fold,) = [s for s in p2.special if s.kind == "fold"]
    f = p2["freq_hz"]
    rows = [i for i in range(1, len(p2)) if f[i - 1] < f[i] and 0.6827 < f[i] < fold.parameter]
    assert len(rows) >= 5
    t_s, u_s = _on_period1_orbit(b, pd.parameter)
    for i in rows[::2][:3]:
        # just above the doubling the period-1 orbit is barely unstable (|lambda| = 1.004 at
        # 1.5e-4 Hz above it): a start on it needs ~2000 periods to leave it, hence the budget
        ss = steady_state(model, hbfric.Track.harmonic(0.25, f[i]),
                          SteadyOptions(symmetric=False, max_run_in_periods=4096), u0=u_s, v0=0.0, t0=t_s)
        assert ss.success and ss.period_multiple == 2, ss.message
        assert p2["rms_acc_m_s2"][i] == pytest.approx(ss.rms_acc, rel=1e-8)
        assert p2["peak_acc_m_s2"][i] == pytest.approx(ss.peak_acc, rel=1e-6)
        assert p2["u1_amplitude_m"][i] == pytest.approx(ss.u1_amplitude, rel=1e-7)
        assert p2.floquet_multipliers[i][0].real == pytest.approx(ss.floquet_multipliers[0].real, abs=1e-5)


@pytest.mark.parametrize("which", ["A", "freq_hz"])
def test_parameter_of_period2_orbits_is_the_balance_at_half_the_frequency(which):
    """The continuation parameter of a switched period-2 branch maps lambda to the
    balance at omega / 2 (hbfric.harmonic_balance.nondimensional(..., 2), written
    independently of it), with dP/dlambda its derivative (central difference, 1e-7)."""
    from hbfric import harmonic_balance as hbm
    from hbfric.continuation import AmplitudeLens, EventHBProblem, FrequencyLens

    model = Y25.with_(mu_s=0.3, mu_k=0.1)
    base = hbfric.Track.harmonic(0.25, 0.68)
    lens = (AmplitudeLens if which == "A" else FrequencyLens)(model, base)
    p2 = EventHBProblem(model, lens, hbm.Topology.two_stick(), HBOptions(period_multiple=2), 1.0)
    assert p2.period_multiple == 2 and p2.nd0.p == (2,)
    lam = 3.9 if which == "A" else 0.6826
    P = p2.P(lam)
    assert P == pytest.approx(hbm.nondimensional(model, lens.track(lam), 2).vector, rel=1e-14)
    h = 1e-7 * lam
    assert p2.dP(lam) == pytest.approx((p2.P(lam + h) - p2.P(lam - h)) / (2 * h), rel=1e-6, abs=1e-9)
    tr = lens.track(lam)
    assert lens.A(lam) == pytest.approx(model.amplitude_ratio(tr.primary.amp_m, tr.primary.freq_hz), rel=1e-15)

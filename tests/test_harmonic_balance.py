"""Tests of :mod:`hbfric.harmonic_balance` (event-based HB) against physics that does not
depend on it.

References
----------
* Den Hartog's exact non-stop steady state (``tests/den_hartog.py``, an independent
  closed form): peak displacement, reversal phases, first harmonics of ``u`` and of the
  friction force, peak acceleration ``(k U + F)/M``.
* The exact time-domain steady state (:func:`hbfric.steady.steady_state`), converged to
  a scaled residual of 1e-11 and good to ~1e-11 relative (``tests/test_steady.py``
  checks it against Den Hartog to 1e-9).
* The stick law of the model (``READING-NOTES.md``): while stuck ``z'' = eta''`` and
  ``F = -(k u_s + M eta'')`` with ``|F| <= mu_s N``; locked for ``A <= 1``.
* The documented API: ``HBOptions``, ``solve_hb`` (a ``PeriodicSolution``), ``check_solution``.

Measured accuracy (Y25 empty wagon; relative error vs the exact steady state; run
``python -m pytest tests/test_harmonic_balance.py`` -- the numbers below were measured
when this file was written and are what the tolerances are built on)

Pure sliding, tailed (default): every metric (|X_1| and phase of u, rms/peak of z''
and dQ, peak u, reversal phases) within 4e-13 of the exact steady state at every
H = 7 ... 49, for 4.5 Hz/2 mm, 6 Hz/1 mm, 6 Hz/2 mm, 9 Hz/0.5 mm, 12 Hz/0.3 mm: with a
piecewise-constant friction force the closed-form tail makes the balance exact, so
what is left is the reference's own error.

Pure sliding, plain (``tail=False``), error of X_1(u):

    H        7        13       25       49      fitted order
    4.5/2mm  1.5e-2   8.7e-3   4.7e-3   2.4e-3  0.94
    6/1mm    3.2e-2   1.9e-2   1.0e-2   5.2e-3  0.93
    6/2mm    4.7e-3   2.7e-3   1.5e-3   7.6e-4  0.94
    9/0.5mm  2.6e-2   1.5e-2   8.1e-3   4.2e-3  0.93
    12/0.3mm 2.2e-2   1.3e-2   7.0e-3   3.6e-3  0.93

Stick-slip, error of X_1(u) (largest of the metrics), tailed | plain:

    H          7        13       25       49       order (7..49)
    6/566um    2.3e-6   4.6e-7   6.6e-8   2.3e-9   3.5   |  4.2e-1 2.1e-1 1.1e-1 5.6e-2  1.04
    9/300um    1.5e-6   9.8e-8   2.1e-9   9.5e-12  (floor)| 1.8e-1 9.5e-2 5.1e-2 2.6e-2  0.99

rms/peak of z'' and dQ, stick fraction and transition instants of the tailed variant
at H = 25: <= 2.5e-9 (6 Hz), <= 2.2e-10 (9 Hz); the issue's target is 1e-3. The whole
spectra X_0..X_H of u, F, z'', dQ follow X_1(u). With viscous damping (zeta 0.05,
0.2), an asymmetric two-harmonic track (one stick + one reversal per period) and near
resonance the same accuracy holds (see the tests).

Within a relative 1e-8 of ``n Omega = 1`` (c = 0) the HB refuses with a SolverError
``"resonance"`` (the elimination is singular there); the exact time domain covers that
point, and from 1e-8 on the HB converges (``harmonic_balance._check_not_resonant``).
"""

from __future__ import annotations

import functools
import json
import math

import numpy as np
import pytest

import hbfric
from hbfric.harmonic_balance import (
    HBOptions,
    Topology,
    check_solution,
    guess_from_steady_state,
    nondimensional,
    solve_hb,
)
from hbfric.errors import SolverError, ValidationError
from hbfric.steady import steady_state
from hbfric import harmonic_balance as hbm
from hbfric.solution import PeriodicSolution, Status

from den_hartog import for_model, max_friction_ratio, no_stick_threshold_amplitude

Y25 = hbfric.preset("y25-empty")
TWO_PI = 2.0 * math.pi
H_LIST = (7, 13, 25, 49)  # reused everywhere: each (topology, H, tail) graph is built once

SLIP_POINTS = [(4.5, 2e-3), (6.0, 1e-3), (6.0, 2e-3), (9.0, 0.5e-3), (12.0, 0.3e-3)]
STICK_POINTS = [(6.0, 566e-6), (9.0, 300e-6)]

# Pure sliding, tailed: measured <= 4e-13 at every H (module docstring). The reference
# is good to ~1e-11 and test_steady.py holds it to 1e-9 against Den Hartog; 1e-9 is
# therefore the tightest tolerance that tests the HB and not the reference.
TOL_SLIP_TAILED = 1e-9


# --------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------
def _track(freq, amp):
    return hbfric.Track.harmonic(amp, freq)


@functools.lru_cache(maxsize=None)
def _steady(freq, amp):
    ss = steady_state(Y25, _track(freq, amp))
    assert ss.success, ss.message
    return ss


@functools.lru_cache(maxsize=None)
def _hb(freq, amp, H, tail=True):
    """HB from the exact steady state's topology and events (the documented default)."""
    topo, z = guess_from_steady_state(_steady(freq, amp))
    return solve_hb(Y25, _track(freq, amp), HBOptions(harmonics=H, tail=tail), topology=topo, guess=z)


def _balanced(sol) -> bool:
    """Newton converged (the solution consistent with its topology or not)."""
    return sol.status in (Status.CONVERGED, Status.INCONSISTENT)


def _rel(a, b):
    return abs(a - b) / abs(b)


def _circ(a, b):
    """Distance of two phases on the circle (rad)."""
    return abs((a - b + math.pi) % TWO_PI - math.pi)


def _event_error(sol: PeriodicSolution, ss) -> float:
    """Largest distance (rad) of an HB event to the exact transition of the same kind;
    also checks that both have the same events (kinds and count)."""
    ph, kinds = [e.phase for e in ss.events], [str(e.kind) for e in ss.events]
    assert sorted(sol.detail.event_kind) == sorted(kinds), (sol.detail.event_kind, kinds)
    worst = 0.0
    for tau, k in zip(sol.detail.event_tau, sol.detail.event_kind):
        assert 0.0 <= tau < TWO_PI
        worst = max(worst, min(_circ(tau, p) for p, kk in zip(ph, kinds) if kk == k))
    return worst


def _errors(sol: PeriodicSolution, ss) -> dict:
    """Errors of an HB solution against the exact steady state."""
    return {
        "u1": _rel(sol.u_harmonics[1], ss.u_harmonics[1]),  # amplitude and phase
        "rms_acc": _rel(sol.rms_acc, ss.rms_acc),
        "peak_acc": _rel(sol.peak_acc, ss.peak_acc),
        "rms_dq": _rel(sol.rms_dq, ss.rms_dq),
        "peak_dq": _rel(sol.peak_dq, ss.peak_dq),
        "peak_u": _rel(sol.peak_u, ss.peak_u),
        "stick_fraction": abs(sol.stick_fraction - ss.stick_fraction),  # absolute
        "events": _event_error(sol, ss),  # rad, absolute
        # whole spectra X_0..X_H of u, F, z'', dQ (max error over the max amplitude)
        "spectra": max(_spectrum_error(getattr(sol, k), getattr(ss, k))
                       for k in ("u_harmonics", "F_harmonics", "acc_harmonics", "dq_harmonics")),
    }


def _spectrum_error(x, ref):
    ref = ref[: len(x)] if len(ref) >= len(x) else ref
    x = x[: len(ref)]
    return float(np.max(np.abs(x - ref)) / np.max(np.abs(ref)))


def _order(Hs, errs) -> float:
    """Observed order p of err ~ C H^-p (least squares in log-log)."""
    return -float(np.polyfit(np.log(np.asarray(Hs, float)), np.log(np.asarray(errs, float)), 1)[0])


def _den_hartog_guess(dh, shift):
    """Event unknowns of Topology.pure_slip() (reversal into slip -, then into slip +)
    from Den Hartog's reversal instants, shifted by ``shift`` rad (a start Newton must
    correct)."""
    td = dh.t_reversal_down * dh.omega
    tu = dh.t_reversal_up * dh.omega
    if tu < td:
        tu += TWO_PI
    return [td + shift, tu - shift]


# --------------------------------------------------------------------------------
# (1) pure sliding vs Den Hartog and vs the exact steady state
# --------------------------------------------------------------------------------
@pytest.mark.parametrize("freq,amp", SLIP_POINTS)
def test_pure_slip_matches_den_hartog(freq, amp):
    m = Y25
    # the point is a non-stop motion: above the no-stick threshold, Den Hartog exists
    assert amp > no_stick_threshold_amplitude(m.M, m.k, m.mu_s, m.mu_k, m.N, freq)
    dh = for_model(m, amp, freq)
    assert dh is not None and dh.is_nonstop()
    # start 0.3 rad off Den Hartog's reversals: Newton has to do the work
    sol = solve_hb(m, _track(freq, amp), HBOptions(harmonics=25), topology=Topology.pure_slip(),
                   guess=_den_hartog_guess(dh, 0.3))
    assert sol.success, (sol.message, sol.violations)
    assert sol.iterations >= 2 and sol.residual <= sol.detail.options.tol
    assert sol.topology.label == "slip" and sol.detail.event_kind == ("reversal", "reversal")
    assert sol.stick_fraction == 0.0 and sol.detail.stick_u.size == 0
    tol = TOL_SLIP_TAILED
    assert _rel(sol.peak_u, dh.U) < tol
    # reversal phases: after the event at omega t_r (minimum of u) the slip is upwards
    for (kind, s_after), tau in zip(sol.topology.events, sol.detail.event_tau):
        t_ref = dh.t_reversal_up if s_after > 0 else dh.t_reversal_down
        assert _circ(tau, t_ref * dh.omega) < tol
    assert _rel(sol.u_harmonics[1], dh.u_first_harmonic()) < tol
    assert _rel(sol.F_harmonics[1], dh.F_first_harmonic()) < tol
    assert _rel(sol.peak_acc, dh.peak_acceleration) < tol
    # the reversal holds more than static friction (that is why it does not stick)
    assert dh.reversal_hold_force > m.static_friction


@pytest.mark.parametrize("freq,amp", SLIP_POINTS)
def test_pure_slip_tailed_matches_exact_steady_state_at_every_H(freq, amp):
    ss = _steady(freq, amp)
    for H in H_LIST:
        sol = _hb(freq, amp, H)
        assert sol.success, (H, sol.message, sol.violations)
        e = _errors(sol, ss)
        assert max(e.values()) < TOL_SLIP_TAILED, (H, e)
        # the issue's target (1e-5 at H = 25) holds with a wide margin at every H
        assert max(e.values()) < 1e-5


def test_default_solve_takes_topology_and_guess_from_the_time_domain():
    for freq, amp in [(6.0, 1e-3), (6.0, 566e-6)]:
        auto = solve_hb(Y25, _track(freq, amp), HBOptions(harmonics=25))
        ref = _hb(freq, amp, 25)
        assert auto.topology == ref.topology
        assert auto.success
        np.testing.assert_allclose(auto.detail.event_tau, ref.detail.event_tau, rtol=0, atol=1e-10)
        assert _rel(auto.rms_acc, ref.rms_acc) < 1e-10


# --------------------------------------------------------------------------------
# (2) convergence order in H: plain ~ 1/H, tailed far better
# --------------------------------------------------------------------------------
# Band for the plain variant's order. Theory: u' has a kink at every event (the
# friction force jumps), the truncated series misses sum_{n>H} of 1/n^2-coefficients in
# u', so the event condition u' = 0 is off by O(1/H), and every metric with it.
# Measured 0.93-0.94 (pure slip) and 0.99-1.04 (stick-slip) over H = 7..49 (the
# pre-asymptotic curvature pulls the fit slightly below 1). [0.85, 1.15] accepts that
# and rejects both a 1/sqrt(H) and a 1/H^2 behaviour.
ORDER_BAND = (0.85, 1.15)


@pytest.mark.parametrize("freq,amp", SLIP_POINTS + STICK_POINTS)
def test_plain_variant_converges_with_order_one(freq, amp):
    ss = _steady(freq, amp)
    errs = [_errors(_hb(freq, amp, H, tail=False), ss) for H in H_LIST]
    for e in errs:
        assert 0 < e["u1"]  # the plain balance is not exact
    for key in ("u1", "events"):
        p = _order(H_LIST, [e[key] for e in errs])
        assert ORDER_BAND[0] <= p <= ORDER_BAND[1], (key, p)
    # and monotone: each doubling of H roughly halves the error
    u1 = [e["u1"] for e in errs]
    assert all(b < 0.7 * a for a, b in zip(u1, u1[1:])), u1


@pytest.mark.parametrize("freq,amp", SLIP_POINTS + STICK_POINTS)
def test_tailed_error_far_below_plain_at_every_H(freq, amp):
    # measured ratio tailed/plain <= 1e-5 for every metric at every H (largest: the
    # peak of z'' at 9 Hz, 300 um, H = 7: 3.4e-8 vs 3.9e-3); 1e-4 leaves a factor 10.
    ss = _steady(freq, amp)
    for H in H_LIST:
        et = _errors(_hb(freq, amp, H, tail=True), ss)
        ep = _errors(_hb(freq, amp, H, tail=False), ss)
        for key in ("u1", "rms_acc", "peak_acc", "rms_dq", "peak_dq", "events", "spectra"):
            # floor 1e-12: the tailed error may be at rounding level
            assert et[key] <= max(1e-4 * ep[key], 1e-12), (H, key, et[key], ep[key])


def test_plain_variant_reproduces_the_issues_truncation_numbers():
    # peer codes measured the classical truncated balance (exact sign friction,
    # 2^18 samples) at 6 Hz, 2 mm: |X_1(u)| off by +0.47 % (H = 7), +0.17 % (21),
    # +0.09 % (41). The plain variant is that same truncated balance without sampling.
    ss = _steady(6.0, 2e-3)
    topo, z = guess_from_steady_state(ss)
    for H, pct in [(7, 0.47), (21, 0.17), (41, 0.09)]:
        sol = solve_hb(Y25, _track(6.0, 2e-3), HBOptions(harmonics=H, tail=False), topology=topo, guess=z)
        err = 100 * (sol.u1_amplitude / ss.u1_amplitude - 1)
        assert abs(err - pct) < 0.006, (H, err)  # the issue quotes two digits


# --------------------------------------------------------------------------------
# (3) stick-slip vs the exact steady state
# --------------------------------------------------------------------------------
# Tolerances of the tailed variant at H = 25, each ~10-40x the measured error (module
# docstring): X_1(u) 6.6e-8 -> 1e-6 (also the whole spectra of u, F, z'', dQ:
# 6.6e-8); rms/peak of z'' and dQ <= 2.5e-9 -> 1e-7; stick
# fraction 6e-9 -> 1e-7; instants 1.3e-8 rad -> 3e-7 rad; peak u -> 1e-6.
TOL_STICK_H25 = {"spectra": 1e-6, "u1": 1e-6, "rms_acc": 1e-7, "peak_acc": 1e-7, "rms_dq": 1e-7, "peak_dq": 1e-7,
                 "peak_u": 1e-6, "stick_fraction": 1e-7, "events": 3e-7}


@pytest.mark.parametrize("freq,amp", STICK_POINTS)
def test_stick_slip_tailed_matches_exact_steady_state(freq, amp):
    ss = _steady(freq, amp)
    assert ss.stick_intervals_per_period == 2
    sol = _hb(freq, amp, 25)
    assert sol.success, (sol.message, sol.violations)
    assert sol.topology.label == "stick-slip(2)" and sol.stick_intervals_per_period == 2
    assert sol.detail.event_kind.count("stick") == 2 and sol.detail.event_kind.count("breakaway") == 2
    e = _errors(sol, ss)
    for key, tol in TOL_STICK_H25.items():
        assert e[key] < tol, (key, e[key])
    assert max(e.values()) < 1e-3  # the issue's target
    # stuck displacements: the exact u during each stick interval
    u_exact = ss.evaluate(ss.stick_intervals[:, 0] / ss.omega_base)["u"]
    np.testing.assert_allclose(np.sort(sol.detail.stick_u), np.sort(u_exact), rtol=1e-6)
    # a stick interval is a stick: the reconstructed u stays at u_s, F within mu_s N
    w = sol.omega
    for i, k in enumerate(sol.detail.event_kind):
        if k != "stick":
            continue
        ta, tb = sol.detail.event_tau[i], sol.detail.event_tau[(i + 1) % len(sol.detail.event_tau)]
        tb = tb + TWO_PI if tb < ta else tb
        tt = np.linspace(ta, tb, 101)[1:-1] / w
        ev = sol.evaluate(tt)
        assert np.all(ev["phase"] == 0)
        # measured 1.3e-9 z_l (the series with its tail holds u constant)
        assert np.max(np.abs(ev["u"] - ev["u"][0])) < 1e-7 * Y25.lock_zone
        assert np.max(np.abs(ev["F"])) <= Y25.static_friction * (1 + 1e-9)
        # z'' = eta'' while stuck, up to k/M times the u deviation allowed above
        np.testing.assert_allclose(ev["z_acc"], sol.track.eta_ddot(tt), rtol=0,
                                   atol=1e-7 * Y25.k * Y25.lock_zone / Y25.M)


@pytest.mark.parametrize("freq,amp", STICK_POINTS)
def test_stick_slip_tailed_converges_fast_in_H(freq, amp):
    ss = _steady(freq, amp)
    errs = [_errors(_hb(freq, amp, H), ss) for H in H_LIST]
    floor = 1e-10  # ~10x the reference's own accuracy: below it errors are noise
    for key in ("u1", "rms_acc", "rms_dq", "stick_fraction", "events"):
        ys = [e[key] for e in errs]
        for a, b in zip(ys, ys[1:]):
            assert b < a or b < floor, (key, ys)
        # order over H = 7..25: measured 2.6-3.2 (6 Hz), 5.2-6.9 (9 Hz); the plain
        # variant's is 1. At least 2 is asked.
        assert _order(H_LIST[:3], ys[:3]) >= 2.0, (key, ys)
    # already at H = 7 the tailed variant beats the issue's H = 25 target 100-fold
    assert max(errs[0][k] for k in ("u1", "rms_acc", "peak_acc", "rms_dq", "peak_dq")) < 1e-5


@pytest.mark.parametrize("freq,amp", STICK_POINTS)
def test_stick_slip_newton_from_a_perturbed_guess(freq, amp):
    ss = _steady(freq, amp)
    topo, z = guess_from_steady_state(ss)
    ref = _hb(freq, amp, 13)
    g = np.array(z, float)
    for j, (kind, _) in zip([0, 3], topo.events):
        g[j] += 0.05  # stick start later
        g[j + 1] -= 0.05  # breakaway earlier
        g[j + 2] *= 1.1  # stuck displacement off by 10 %
    sol = solve_hb(Y25, _track(freq, amp), HBOptions(harmonics=13), topology=topo, guess=g)
    assert sol.success and sol.iterations >= 2
    np.testing.assert_allclose(sol.detail.z, ref.detail.z, rtol=0, atol=1e-9)


def test_one_stick_and_one_reversal_per_period():
    # an asymmetric track (eta = 900 um sin(w t) + 100 um sin(2 w t), 6 Hz): the motion
    # sticks at one extreme and reverses at the other -- the general topology.
    # Measured at H = 25 (tailed): X_1(u) 2.4e-8, rms z'' 1.1e-8, peak dQ 1.1e-8,
    # stick fraction 8.6e-9; plain: 1.6e-2, 6.6e-3, 3.2e-3, 4.5e-3.
    tr = hbfric.Track((hbfric.Harmonic(900e-6, 6.0), hbfric.Harmonic(100e-6, 12.0)))
    ss = steady_state(Y25, tr)
    topo, z = guess_from_steady_state(ss)
    assert topo.label == "stick-slip(1)" and sorted(k for k, _ in topo.events) == ["reversal", "stick"]
    sol = solve_hb(Y25, tr, HBOptions(harmonics=25), topology=topo, guess=z)
    plain = solve_hb(Y25, tr, HBOptions(harmonics=25, tail=False), topology=topo, guess=z)
    assert sol.success and plain.success
    assert sorted(sol.detail.event_kind) == ["breakaway", "reversal", "stick"]
    e, ep = _errors(sol, ss), _errors(plain, ss)
    assert e["u1"] < 1e-6 and e["rms_acc"] < 3e-7 and e["peak_dq"] < 3e-7, e
    assert e["stick_fraction"] < 3e-7 and e["events"] < 1e-6, e
    for key in ("u1", "rms_acc", "peak_dq", "stick_fraction", "events"):
        assert e[key] < 1e-4 * ep[key], key


@pytest.mark.parametrize("zeta", [0.05, 0.2])
def test_viscous_damping_in_parallel(zeta):
    # the core is not tied to c = 0: with c > 0 the tail's closed forms carry the
    # damping term. Measured (H = 25): pure slip <= 3e-15; stick-slip X_1(u) 6.7e-8,
    # rms z'' 2.7e-9 -- the c = 0 tolerances apply.
    m = Y25.with_(c=zeta * 2.0 * math.sqrt(Y25.k * Y25.M))
    for (freq, amp), tol in [((6.0, 2e-3), {"u1": TOL_SLIP_TAILED, "rms_acc": TOL_SLIP_TAILED,
                                             "peak_dq": TOL_SLIP_TAILED}),
                             ((6.0, 566e-6), TOL_STICK_H25)]:
        tr = _track(freq, amp)
        ss = steady_state(m, tr)
        topo, z = guess_from_steady_state(ss)
        sol = solve_hb(m, tr, HBOptions(harmonics=25), topology=topo, guess=z)
        assert sol.success and sol.topology == topo
        e = _errors(sol, ss)
        for key in ("u1", "rms_acc", "peak_dq"):
            assert e[key] < tol[key], (freq, amp, key, e[key])


def test_track_with_a_second_harmonic():
    # eta = 1 mm sin(w t) + 0.1 mm sin(2 w t + 0.3): still piecewise-constant friction in
    # pure slip, so the tailed balance is exact (measured 2e-14); the plain one is not
    tr = hbfric.Track((hbfric.Harmonic(1e-3, 6.0), hbfric.Harmonic(1e-4, 12.0, 0.3)))
    ss = steady_state(Y25, tr)
    topo, z = guess_from_steady_state(ss)
    assert topo.label == "slip"
    for H in (7, 25):
        sol = solve_hb(Y25, tr, HBOptions(harmonics=H), topology=topo, guess=z)
        plain = solve_hb(Y25, tr, HBOptions(harmonics=H, tail=False), topology=topo, guess=z)
        assert sol.success
        e = _errors(sol, ss)
        assert max(e[k] for k in ("u1", "rms_acc", "peak_acc", "rms_dq", "peak_dq", "events")) < TOL_SLIP_TAILED, e
        assert _errors(plain, ss)["u1"] > 1e-3


# --------------------------------------------------------------------------------
# (4) the locked state
# --------------------------------------------------------------------------------
@pytest.mark.parametrize("freq,A", [(6.0, 0.71), (9.0, 0.999), (4.5, 0.5)])
def test_locked_state_for_A_at_most_one(freq, A):
    m = Y25
    amp = m.amplitude_for_ratio(A, freq)
    sol = solve_hb(m, _track(freq, amp), HBOptions(harmonics=7))
    assert sol.success, (sol.message, sol.violations)
    assert sol.topology.locked and sol.topology.label == "locked"
    assert math.isclose(sol.A, A, rel_tol=1e-12)
    assert sol.stick_fraction == 1.0 and sol.stick_intervals_per_period == 1
    assert sol.detail.event_tau.size == 0 and sol.detail.stick_u.size == 1
    w = TWO_PI * freq
    t = np.linspace(0.0, 1.0 / freq, 97)
    ev = sol.evaluate(t)
    edd = sol.track.eta_ddot(t)
    # u constant, no sliding; the wagon rides rigidly on the wheel: z'' = eta''
    assert np.ptp(ev["u"]) == 0.0 and np.all(ev["v"] == 0.0) and np.all(ev["phase"] == 0)
    np.testing.assert_allclose(ev["u"], sol.detail.stick_u[0], rtol=0, atol=0)
    np.testing.assert_allclose(ev["z_acc"], edd, rtol=0, atol=1e-12 * w * w * amp)
    # the friction force balances spring and inertia and stays within static friction
    np.testing.assert_allclose(ev["F"], -(m.k * ev["u"] + m.M * edd), rtol=1e-12, atol=1e-9)
    assert np.max(np.abs(ev["F"])) <= m.static_friction
    np.testing.assert_allclose(ev["dQ"], (m.m + m.M) * edd, rtol=1e-12, atol=1e-9)
    # metrics in closed form: z'' = -w^2 eta0 sin(w t)
    assert math.isclose(sol.rms_acc, w * w * amp / math.sqrt(2), rel_tol=1e-10)
    assert math.isclose(sol.peak_acc, w * w * amp, rel_tol=1e-10)
    assert math.isclose(sol.peak_dq, (m.m + m.M) * w * w * amp, rel_tol=1e-10)
    assert math.isclose(sol.rms_dq, (m.m + m.M) * w * w * amp / math.sqrt(2), rel_tol=1e-10)
    assert sol.u1_amplitude == 0.0
    assert abs(sol.u_harmonics[0] - sol.detail.stick_u[0]) == 0.0
    # the time domain agrees: locked, same rms
    ss = _steady(freq, amp)
    assert ss.locked and math.isclose(ss.rms_acc, sol.rms_acc, rel_tol=1e-9)


def test_locked_topology_above_breakaway_is_inconsistent():
    # A > 1: the holding force k u_s + M eta'' exceeds mu_s N for every u_s (its
    # oscillating part alone reaches A mu_s N), so no locked state exists
    m = Y25
    tr = _track(6.0, m.amplitude_for_ratio(1.05, 6.0))
    for xs in (0.0, 0.05, -0.3):
        sol = solve_hb(m, tr, HBOptions(harmonics=7), topology=Topology(()), guess=[xs])
        assert not sol.consistent
        assert any("breaks away" in v or "holding force" in v for v in sol.violations), sol.violations
    # A < 1 but the stuck displacement too large: |x_s| + A > 1 breaks away too
    tr = _track(6.0, m.amplitude_for_ratio(0.71, 6.0))
    sol = solve_hb(m, tr, HBOptions(harmonics=7), topology=Topology(()), guess=[0.5])
    assert not sol.consistent and sol.violations
    # ... while |x_s| + A < 1 is a valid locked state
    sol = solve_hb(m, tr, HBOptions(harmonics=7), topology=Topology(()), guess=[0.2])
    assert sol.consistent and math.isclose(sol.detail.stick_u[0], 0.2 * m.lock_zone, rel_tol=1e-12)


# --------------------------------------------------------------------------------
# (5) resonance with too little friction: no finite steady state
# --------------------------------------------------------------------------------
def test_resonance_with_too_little_friction_is_reported_not_a_number():
    m = Y25
    amp = 5e-3
    f = m.f0
    # Den Hartog: at Omega = 1 the non-stop motion is bounded only for F/P0 > pi/4;
    # here F/P0 = mu_k N / (k eta0) = 0.37: the resonant input wins, u grows without bound
    assert m.kinetic_friction / (m.k * amp) < max_friction_ratio(1.0)
    assert for_model(m, amp, f) is None
    tr = _track(f, amp)
    # documented: at exactly n Omega = 1 (c = 0) the HB is singular and says so with a
    # SolverError (never a number): "resonance" for a given topology; without one the
    # exact steady state that would give it says there is no bounded motion
    with pytest.raises(SolverError, match="resonance: .*n Omega = 1 of harmonic n = 1"):
        solve_hb(m, tr, HBOptions(harmonics=7), topology=Topology.pure_slip(), guess=[0.5 * math.pi, 1.5 * math.pi])
    with pytest.raises(SolverError, match="unbounded: .*unbounded response"):
        solve_hb(m, tr, HBOptions(harmonics=7))
    # and the exact time domain names the physics: no finite steady state
    ss = steady_state(m, tr)
    assert ss.success is False and ss.message.startswith("unbounded")


@pytest.mark.parametrize("Omega", [0.95, 0.99, 1.001, 1.01, 1.05, 1.0001])
def test_near_resonance_with_too_little_friction_follows_den_hartog(Omega):
    # off Omega = 1 the too-weakly damped motion is periodic, with Den Hartog's
    # amplitude growing without bound as Omega -> 1 (0.04 m at 0.95 ... 22 m at 1.0001):
    # the HB must either find exactly that motion or say it did not converge.
    m = Y25
    freq, amp = Omega * m.f0, 5e-3
    dh = for_model(m, amp, freq)
    assert dh is not None and dh.is_nonstop()
    sol = solve_hb(m, _track(freq, amp), HBOptions(harmonics=13), topology=Topology.pure_slip(),
                   guess=_den_hartog_guess(dh, 0.1))
    if Omega == 1.0001:
        # measured: "no descent (residual stuck at 2.7e-12)" -- the absolute tol 1e-12
        # is below rounding for x ~ 1e4 z_l; a clear report, not a number
        assert _balanced(sol) or sol.message.startswith("not converged")
        if not _balanced(sol):
            assert math.isnan(sol.peak_u)
            return
    assert sol.success, sol.message
    assert _rel(sol.peak_u, dh.U) < TOL_SLIP_TAILED  # measured <= 5e-13
    assert _rel(sol.u_harmonics[1], dh.u_first_harmonic()) < TOL_SLIP_TAILED


def _resonant_stick_slip(Omega):
    # A = 1.03 > 1 (it slips) but F/P0 = 0.81 > pi/4 (Den Hartog: friction bounds the
    # resonant motion; no non-stop solution): a bounded stick-slip steady state
    m = Y25
    freq = Omega * m.f0
    amp = 2.3e-3
    assert m.amplitude_ratio(amp, freq) > 1.0
    assert m.kinetic_friction / (m.M * (TWO_PI * freq) ** 2 * amp) > max_friction_ratio(1.0)
    ss = steady_state(m, _track(freq, amp))
    assert ss.success and ss.stick_intervals_per_period == 2
    topo, z = guess_from_steady_state(ss)
    sol = solve_hb(m, _track(freq, amp), HBOptions(harmonics=13), topology=topo, guess=z)
    return sol, ss


def test_near_resonance_with_enough_friction_is_bounded_and_accurate():
    # Omega = 1.001; measured at H = 13: X_1(u) 1.1e-7, others smaller
    sol, ss = _resonant_stick_slip(1.001)
    assert sol.success, sol.message
    e = _errors(sol, ss)
    assert e["u1"] < 2e-6 and e["rms_acc"] < 1e-6 and e["events"] < 2e-6, e


def test_exact_resonance_is_refused_with_a_clear_error():
    # at exactly Omega = 1 the n = 1 balance is 0 * X_1 = G_1 - F_1: the elimination is
    # singular, so the HB refuses (a SolverError naming the resonance) instead of
    # returning NaN; the time domain solves the bounded stick-slip there
    with pytest.raises(SolverError, match="resonance: .*harmonic n = 1"):
        _resonant_stick_slip(1.0)


# --------------------------------------------------------------------------------
# (6) a wrong topology is reported as such
# --------------------------------------------------------------------------------
def test_pure_slip_where_the_motion_sticks_is_inconsistent():
    freq, amp = 6.0, 566e-6  # the exact motion sticks twice per period
    m = Y25
    assert amp < no_stick_threshold_amplitude(m.M, m.k, m.mu_s, m.mu_k, m.N, freq)
    assert for_model(m, amp, freq) is None  # Den Hartog: no non-stop motion at all
    ss = _steady(freq, amp)
    stick_starts = sorted(e.phase for e in ss.events if e.kind == "stick")
    tr = _track(freq, amp)
    dh841 = for_model(m, 841e-6, freq)  # pure slip at 841 um (no stick there)
    guesses = [np.round(stick_starts, 2), stick_starts, _den_hartog_guess(dh841, 0.0)]
    n_flagged = 0
    for g in guesses:
        for tail in (True, False):
            sol = solve_hb(m, tr, HBOptions(harmonics=13, tail=tail), topology=Topology.pure_slip(), guess=g)
            # whatever Newton does, the answer is never a consistent pure slip
            assert sol.consistent is False, (g, tail)
            if _balanced(sol):
                # a (degenerate) solution of the balance: the check names the failure
                assert any("would stick" in v for v in sol.violations), sol.violations
                # the public check gives the same verdict
                assert check_solution(sol.topology, sol.detail.z, nondimensional(m, tr), 13, tail) == sol.violations
                n_flagged += 1
            else:
                assert sol.message.startswith("not converged") and not sol.violations
    # measured: the stick starts rounded to 0.01 rad converge (both reversals at
    # 3 pi/2) and are flagged; the exact ones and Den Hartog's 841 um do not converge
    assert n_flagged >= 1
    # the same check passes the true stick-slip solution
    good = _hb(freq, amp, 13)
    assert check_solution(good.topology, good.detail.z, nondimensional(m, tr), 13, True) == ()


def test_pure_slip_balance_that_exists_but_would_stick_is_flagged():
    # 6 Hz, 800 um: Den Hartog's non-stop solution exists (u' > 0 between reversals)
    # but holds only 0.90 mu_s N at its reversals (< mu_s N), so the real motion
    # sticks there (the exact steady state has two short stick intervals). The tailed
    # pure-slip HB finds Den Hartog's solution, and the check must reject it.
    freq, amp = 6.0, 800e-6
    m = Y25
    dh = for_model(m, amp, freq)
    assert dh is not None and dh.is_nonstop()
    hold = dh.reversal_hold_force / m.static_friction
    assert 0.85 < hold < 1.0
    ss = _steady(freq, amp)
    assert ss.stick_intervals_per_period == 2 and ss.stick_fraction > 0.01
    sol = solve_hb(m, _track(freq, amp), HBOptions(harmonics=13), topology=Topology.pure_slip(),
                   guess=_den_hartog_guess(dh, 0.2))
    assert _balanced(sol) and not sol.consistent
    assert _rel(sol.peak_u, dh.U) < TOL_SLIP_TAILED  # it is Den Hartog's motion ...
    stuck = [v for v in sol.violations if "would stick" in v]
    assert len(stuck) == 2  # ... and both reversals are flagged, with the hold force
    for v in stuck:
        assert f"{hold:.6g} mu_s N" in v, (v, hold)


def test_two_stick_where_the_motion_never_sticks_is_rejected():
    freq, amp = 6.0, 2e-3  # above the no-stick threshold: the exact motion never sticks
    m = Y25
    assert amp > no_stick_threshold_amplitude(m.M, m.k, m.mu_s, m.mu_k, m.N, freq)
    ss = _steady(freq, amp)
    assert ss.stick_fraction == 0.0
    td, tu = guess_from_steady_state(ss)[1]
    U = ss.peak_u / m.lock_zone
    # short stick intervals at the exact reversals (max, then min): two_stick() =
    # stick then slip -, stick then slip +
    g = [td, td + 0.05, U, tu, tu + 0.05, -U]
    for tail in (True, False):
        sol = solve_hb(m, _track(freq, amp), HBOptions(harmonics=13, tail=tail), topology=Topology.two_stick(), guess=g)
        assert sol.consistent is False
        if _balanced(sol):
            assert sol.violations and any("stick interval" in v for v in sol.violations), sol.violations
        else:
            assert sol.message.startswith("not converged")


def test_events_out_of_order_are_a_reported_violation():
    # zero-length stick intervals at the reversals of the 2 mm pure-slip motion (the
    # natural start of a topology switch): Newton moves the events out of order.
    # Documented: a violated assumption is reported ("events out of order"), not raised
    # (until the harmonic_balance fix of 18:3x UTC this raised ValidationError("bounds")).
    freq, amp = 6.0, 2e-3
    m = Y25
    ss = _steady(freq, amp)
    td, tu = guess_from_steady_state(ss)[1]
    U = ss.peak_u / m.lock_zone
    sol = solve_hb(m, _track(freq, amp), HBOptions(harmonics=13), topology=Topology.two_stick(),
                   guess=[td, td, U, tu, tu, -U])
    assert sol.consistent is False
    if _balanced(sol):
        assert any(v.startswith("events out of order") for v in sol.violations), sol.violations
        assert math.isnan(sol.rms_acc)  # no reconstruction of a meaningless solution
    else:
        assert sol.message.startswith("not converged")


# --------------------------------------------------------------------------------
# (7) bad input
# --------------------------------------------------------------------------------
def _field(excinfo):
    return excinfo.value.field


def test_flat_track_is_rejected():
    with pytest.raises(hbfric.ValidationError) as ei:
        solve_hb(Y25, hbfric.Track.flat(), HBOptions(harmonics=7))
    assert _field(ei) == "track"


@pytest.mark.parametrize("H", [0, -3, 2.5])
def test_harmonics_below_one_or_fractional_is_rejected(H):
    with pytest.raises(hbfric.ValidationError) as ei:
        HBOptions(harmonics=H)
    assert _field(ei) == "harmonics" and "harmonics" in str(ei.value)


@pytest.mark.parametrize("kw,field", [({"tol": 0.0}, "tol"), ({"tol": math.nan}, "tol"), ({"max_iter": 0}, "max_iter")])
def test_bad_options_name_the_field(kw, field):
    with pytest.raises(hbfric.ValidationError) as ei:
        HBOptions(**kw)
    assert _field(ei) == field


def test_harmonics_below_the_excitation_order_is_rejected():
    tr = hbfric.Track((hbfric.Harmonic(1e-3, 6.0), hbfric.Harmonic(1e-5, 18.0)))
    with pytest.raises(hbfric.ValidationError) as ei:
        solve_hb(Y25, tr, HBOptions(harmonics=2), topology=Topology.pure_slip(), guess=[1.0, 4.0])
    assert _field(ei) == "harmonics"


def test_incommensurate_track_is_rejected():
    tr = hbfric.Track((hbfric.Harmonic(1e-3, 6.0), hbfric.Harmonic(1e-5, 6.0 * math.sqrt(2))))
    with pytest.raises(hbfric.ValidationError) as ei:
        solve_hb(Y25, tr, HBOptions(harmonics=25), topology=Topology.pure_slip(), guess=[1.0, 4.0])
    assert _field(ei) == "freq_hz"


@pytest.mark.parametrize("topo,guess", [
    (Topology.pure_slip(), [1.0, 2.0, 3.0]),
    (Topology.pure_slip(), [1.0]),
    (Topology.two_stick(), [1.0, 2.0, 0.1, 4.0, 5.0]),
    (Topology(()), [0.0, 0.0]),
])
def test_guess_of_wrong_size_is_rejected(topo, guess):
    with pytest.raises(hbfric.ValidationError) as ei:
        solve_hb(Y25, _track(6.0, 1e-3), HBOptions(harmonics=7), topology=topo, guess=guess)
    assert _field(ei) == "guess"


def test_topology_without_guess_that_the_time_domain_contradicts_needs_a_guess():
    with pytest.raises(hbfric.ValidationError) as ei:
        solve_hb(Y25, _track(6.0, 2e-3), HBOptions(harmonics=7), topology=Topology.two_stick())
    assert _field(ei) == "guess"


def test_model_and_track_types_are_checked():
    with pytest.raises(hbfric.ValidationError) as ei:
        solve_hb({"M": 1.0}, _track(6.0, 1e-3))
    assert _field(ei) == "model"
    with pytest.raises(hbfric.ValidationError) as ei:
        solve_hb(Y25, [(1e-3, 6.0)])
    assert _field(ei) == "track"


@pytest.mark.parametrize("events,field", [
    ((("slide", 1), ("reversal", -1)), "events[0]"),
    ((("reversal", 2), ("reversal", -1)), "events[0]"),
    ((("reversal", 1), ("reversal", 1)), "events[0]"),  # a reversal must flip the direction
    ((("reversal", -1), ("stick", 1), ("reversal", 1)), "events[2]"),
])
def test_bad_topology_is_rejected(events, field):
    with pytest.raises(hbfric.ValidationError) as ei:
        Topology(events)
    assert _field(ei) == field


# --------------------------------------------------------------------------------
# (8) evaluate keeps the true jumps; summary
# --------------------------------------------------------------------------------
def test_evaluate_has_the_true_jumps_at_a_stick_start():
    freq, amp = 6.0, 566e-6
    m = Y25
    ss = _steady(freq, amp)
    traj, t_sec = ss.detail.trajectory, ss.detail.t_section
    T = ss.excitation_period
    sol = _hb(freq, amp, 25)
    eps = 1e-6 * T
    # the stick starts as times within the computed period [t_sec, t_sec + T)
    starts = [t_sec + (e.phase / ss.omega - t_sec) % T for e in ss.events if e.kind == "stick"]
    assert len(starts) == 2
    for ts in starts:
        tt = np.array([ts - eps, ts + eps])
        ex = traj.evaluate(np.where(tt < traj.t0, tt + T, tt))
        hb = sol.evaluate(tt)
        assert list(ex.phase) == list(hb["phase"]) and hb["phase"][1] == 0 and hb["phase"][0] != 0
        jump = ex.z_acc[1] - ex.z_acc[0]
        # the jump is O(mu_k N / M): not smeared by a truncated series
        assert abs(jump) > 0.3 * m.kinetic_friction / m.M
        # measured agreement ~1e-9 relative (the HB instant is off by 1e-8 rad)
        np.testing.assert_allclose(hb["z_acc"], ex.z_acc, rtol=1e-6)
        np.testing.assert_allclose(hb["dQ"], ex.dQ, rtol=1e-6)
        assert math.isclose(hb["z_acc"][1] - hb["z_acc"][0], jump, rel_tol=1e-6)
    # at its own events, both variants jump exactly as the stick law says:
    # z'' goes from -(k u_s + s mu_k N)/M (slipping in direction s) to eta''
    for tail in (True, False):
        s = _hb(freq, amp, 25, tail)
        for i, k in enumerate(s.detail.event_kind):
            if k != "stick":
                continue
            t = s.detail.event_tau[i] / s.omega
            e = s.evaluate([t - eps, t + eps])
            us = e["u"][1]
            sdir = e["phase"][0]
            assert sdir in (-1, 1) and e["phase"][1] == 0
            before = -(m.k * us + sdir * m.kinetic_friction) / m.M
            after = float(s.track.eta_ddot(t + eps))
            assert math.isclose(e["z_acc"][0], before, rel_tol=1e-4)
            assert math.isclose(e["z_acc"][1], after, rel_tol=1e-4)
            assert abs(e["v"][1]) < 1e-6 * s.omega * m.lock_zone  # u' = 0 at a slip end


def test_evaluate_pure_slip_force_is_the_kinetic_square_wave():
    sol = _hb(6.0, 2e-3, 25)
    t = np.linspace(0, 1 / 6.0, 400)
    e = sol.evaluate(t)
    # periodic: the same motion three periods later
    e3 = sol.evaluate(t + 3 / 6.0)
    for key in ("u", "v", "F", "z_acc", "dQ"):
        np.testing.assert_allclose(e3[key], e[key], rtol=1e-9, atol=1e-12 * np.max(np.abs(e[key])))
    np.testing.assert_allclose(np.abs(e["F"]), Y25.kinetic_friction, rtol=1e-14)
    # friction opposes the sliding: F = mu_k N sign(u')
    moving = np.abs(e["v"]) > 1e-6 * np.max(np.abs(e["v"]))
    assert np.all(np.sign(e["F"][moving]) == np.sign(e["v"][moving]))
    assert np.all(e["phase"][moving] == np.sign(e["v"][moving]))


STEADY_KEYS = set(_steady(6.0, 1e-3).summary())
HB_EXTRA = {"harmonics", "method", "topology", "residual", "residual_norm", "iterations", "evaluations", "status",
            "success"}
# keys a time-domain summary may carry that the periodic-solution protocol names otherwise
# (status/success, event phases and kinds) or that have no counterpart in the balance
# (the time domain's search budget)
NOT_IN_PROTOCOL = {"converged", "transition_times_s", "transition_phases_rad", "transition_kinds", "periods_run"}


@pytest.mark.parametrize("freq,amp", [(6.0, 1e-3), (6.0, 566e-6)])
def test_summary_has_the_time_domain_keys_that_exist_and_the_hb_keys(freq, amp):
    sol = _hb(freq, amp, 25)
    S = sol.summary()
    json.dumps(S)  # JSON-ready
    assert HB_EXTRA <= set(S)
    assert STEADY_KEYS - NOT_IN_PROTOCOL <= set(S), STEADY_KEYS - set(S)
    assert S["harmonics"] == 25 and S["method"] == "events" and S["topology"] == sol.topology.label
    assert S["success"] is True and S["status"] == "converged"
    assert S["iterations"] == sol.iterations and S["residual"] == sol.residual
    # values agree with the exact steady state's summary (tolerances of the tests above)
    T = _steady(freq, amp).summary()
    for key in ("rms_acc_m_s2", "peak_acc_m_s2", "rms_dq_N", "peak_dq_N", "u1_amplitude_m", "peak_u_m"):
        assert math.isclose(S[key], T[key], rel_tol=1e-6), key
    assert abs(S["u1_phase_rad"] - T["u1_phase_rad"]) < 1e-6
    assert abs(S["stick_fraction"] - T["stick_fraction"]) < 1e-7
    assert S["stick_intervals_per_period"] == T["stick_intervals_per_period"]
    assert math.isclose(S["dq_over_q0"], S["peak_dq_N"] / Y25.Q0, rel_tol=1e-14)
    assert math.isclose(S["dq_over_q0"], T["dq_over_q0"], rel_tol=1e-6)
    assert S["freq_hz"] == T["freq_hz"] and S["amp_m"] == T["amp_m"] and S["A"] == T["A"]


def test_summary_is_the_protocol_summary():
    sol = _hb(6.0, 566e-6, 25)
    S = sol.summary()
    assert S == PeriodicSolution.summary(sol)
    assert S["event_kinds"] == [str(e.kind) for e in sol.events]
    assert S["event_phases_rad"] == sorted(S["event_phases_rad"])


# --------------------------------------------------------------------------------
# the JIT option compiles the same graph: same answer
# --------------------------------------------------------------------------------
@pytest.mark.skipif(not (__import__("shutil").which("gcc") or __import__("shutil").which("cc")),
                    reason="casadi's JIT needs a C compiler")
def test_jit_gives_the_same_solution(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # casadi's shell compiler writes its sources into the working folder
    tr = _track(6.0, 1e-3)
    a = solve_hb(Y25, tr, HBOptions(harmonics=13))
    b = solve_hb(Y25, tr, HBOptions(harmonics=13, jit=True))
    assert b.success
    # same expressions, compiled: identical to rounding
    np.testing.assert_allclose(b.detail.z, a.detail.z, rtol=0, atol=1e-13)
    assert b.rms_acc == pytest.approx(a.rms_acc, rel=1e-12)


# --------------------------------------------------------------------------------
# (9) beyond the symmetric orbit: asymmetric and period-k attractors, Floquet multipliers
# --------------------------------------------------------------------------------
# Reference: the attractor a long exact run from rest settles on, refined by Newton on
# the exact k T event map (this file's own shooting, simulate() only) to a scaled
# residual <= 1e-12; its metrics are exact per-piece integrals of the closed-form motion
# and its multipliers the exact monodromy (hbfric.stability.floquet_of_trajectory).
MU3 = Y25.with_(mu_s=0.3, mu_k=0.1)


def _slip_ends_of(traj):
    keep = np.array([k in ("stick", "reversal") for k in traj.events.kind], dtype=bool)
    return traj.events.t[keep], traj.events.u[keep]


@functools.lru_cache(maxsize=None)
def _attractor(model, freq, A, k, n_run=200):
    """Exact period-``k`` orbit reached from rest: ``(trajectory from the section over
    1.3 k T, t_section, k T)``."""
    from hbfric.timedomain import simulate

    track = hbfric.Track.harmonic(model.amplitude_for_ratio(A, freq), freq)
    P = k / freq
    zl = model.lock_zone
    run = simulate(model, track, n_run / freq)
    ts, us = _slip_ends_of(run)
    x = np.array([ts[-1], us[-1]])

    def R(x):
        tr = simulate(model, track, 1.25 * P, u0=x[1], v0=0.0, t0=x[0])
        t, u = _slip_ends_of(tr)
        i = int(np.argmin(np.abs(t - x[0] - P)))
        return np.array([(t[i] - x[0] - P) / P, (u[i] - x[1]) / zl])

    scale = np.array([P, zl])
    r = R(x)
    for _ in range(12):
        if np.max(np.abs(r)) < 1e-13:
            break
        J = np.column_stack([(R(x + d) - r) / (d / scale).sum() for d in np.diag(1e-8 * scale)])
        x = x + np.linalg.solve(J, -r) * scale
        r = R(x)
    assert np.max(np.abs(r)) < 1e-12, r
    return simulate(model, track, 1.3 * P, u0=x[1], v0=0.0, t0=x[0]), float(x[0]), P


def _exact_metrics(traj, t_sec, P, k):
    """u at the excitation frequency (harmonic k of 2 pi / P), rms z'', event phases
    (rad of (2 pi / P) t, mod 2 pi) and kinds, Floquet multipliers."""
    from hbfric import metrics, stability

    wb = TWO_PI / P
    nodes, wts = metrics.quadrature_grid(traj.events.t, t_sec, P, 80 * wb)
    e = traj.evaluate(nodes)
    Xu = metrics.harmonics_from_samples(e.u, nodes, wts, wb, k, P)[k]
    # the section's own slip end starts the run (not an event of it): its repetition
    # one period later closes the window
    sel = (traj.events.t > t_sec + 1e-9 * P) & (traj.events.t < t_sec + P * (1 + 1e-9))
    ph = np.mod(wb * traj.events.t[sel], TWO_PI)
    kinds = [kk for kk, s in zip(traj.events.kind, sel) if s]
    fq = stability.floquet_of_trajectory(traj, t_sec, P)
    return Xu, metrics.rms(e.z_acc, wts, P), ph, kinds, fq


def _hb_on_attractor(model, freq, A, k, H, mirror=False):
    from hbfric.harmonic_balance import guess_from_trajectory

    traj, t_sec, P = _attractor(model, freq, A, k)
    topo, z = guess_from_trajectory(traj, t_sec, k)
    if mirror:  # u -> -u half a track period later (a single-harmonic track)
        topo, z = _mirrored(topo, z, k)
    track = hbfric.Track.harmonic(model.amplitude_for_ratio(A, freq), freq)
    return solve_hb(model, track, HBOptions(harmonics=H, period_multiple=k), topology=topo, guess=z)


def _mirrored(topo, z, k):
    ev, out, j = [], [], 0
    for kind, s in topo.events:
        ev.append((kind, -s))
        if kind == "stick":
            out += [z[j] + math.pi / k, z[j + 1] + math.pi / k, -z[j + 2]]
            j += 3
        else:
            out.append(z[j] + math.pi / k)
            j += 1
    return Topology(tuple(ev)), np.array(out)


def _attractor_errors(sol, model, freq, A, k, mirror=False):
    traj, t_sec, P = _attractor(model, freq, A, k)
    Xu, rms, ph, kinds, fq = _exact_metrics(traj, t_sec, P, k)
    if mirror:
        ph = np.mod(ph + math.pi / k, TWO_PI)  # the mirror image half a track period later
    assert sol.success, (sol.message, sol.violations)
    assert sorted(sol.detail.event_kind) == sorted(kinds)
    ev = max(min(_circ(t, p) for p, kk in zip(ph, kinds) if kk == kind)
             for t, kind in zip(sol.detail.event_tau, sol.detail.event_kind))
    lam = np.sort_complex(sol.floquet_multipliers)
    return {
        # the mirror image has the same |X_k|; with k = 1 the same X_1 (-u(t - T/2))
        "u_k": abs(abs(sol.u_harmonics[k]) - abs(Xu)) / abs(Xu) if mirror else _rel(sol.u_harmonics[k], Xu),
        "u_k_amp": abs(sol.u1_amplitude - abs(Xu)) / abs(Xu),
        "rms_acc": _rel(sol.rms_acc, rms),
        "events": ev,
        "multipliers": float(np.max(np.abs(lam - np.sort_complex(fq.multipliers)))),
        "stable_td": fq.stable,
    }


# Measured at H = 25 (tailed) against the exact attractor (relative; events in rad of
# tau; multipliers absolute):
#                                     u at omega   rms z''   events    multipliers
#   Y25, 1.5 Hz, A = 3 (stick+rev.)   2.4e-9       4.7e-10   7.0e-9    2.3e-9
#   ... its mirror image              2.2e-9       4.7e-10   7.0e-9    2.3e-9
#   mu 0.3/0.1, 1.2 Hz, A = 1.5       3.0e-9       1.0e-9    1.3e-7    1.1e-8
#   (two sticks, not symmetric; the worst event is a breakaway)
# Tolerances: ~4x the measurement.
ASYM = [(Y25, 1.5, 3.0, False, 3e-8), (Y25, 1.5, 3.0, True, 3e-8), (MU3, 1.2, 1.5, False, 5e-7)]


@pytest.mark.parametrize("model,freq,A,mirror,tol_ev", ASYM)
def test_asymmetric_attractor_matches_the_exact_time_domain(model, freq, A, mirror, tol_ev):
    sol = _hb_on_attractor(model, freq, A, 1, 25, mirror)
    e = _attractor_errors(sol, model, freq, A, 1, mirror)
    print(e)
    traj, t_sec, P = _attractor(model, freq, A, 1)
    # the attractor is not symmetric: no u(t + T/2) = -u(t)
    from hbfric import stability
    assert not stability.floquet_of_trajectory(traj, t_sec, P).symmetric
    assert e["u_k"] < 1.2e-8 and e["rms_acc"] < 4e-9 and e["events"] < tol_ev and e["multipliers"] < 5e-8, e
    assert sol.stable is True and e["stable_td"] is True


def test_one_stick_one_reversal_topology_and_its_mirror():
    # the reproducer: one stick + one reversal per period, and the mirror image, both
    # orbits of the exact dynamics (one reached from rest, one by symmetry)
    a = _hb_on_attractor(Y25, 1.5, 3.0, 1, 25)
    b = _hb_on_attractor(Y25, 1.5, 3.0, 1, 25, mirror=True)
    assert a.topology == Topology((("stick", -1), ("reversal", 1)))
    assert b.topology == Topology((("stick", 1), ("reversal", -1)))
    # mirror: u_b(t) = -u_a(t - T/2) -> X_n(b) = (-1)^(n+1) X_n(a)
    n = np.arange(a.detail.options.harmonics + 1)
    np.testing.assert_allclose(b.u_harmonics, (-1.0) ** (n + 1) * a.u_harmonics, rtol=0,
                               atol=1e-12 * np.max(np.abs(a.u_harmonics)))
    np.testing.assert_allclose(b.floquet_multipliers, a.floquet_multipliers, atol=1e-10)


# Period-k attractors (mu 0.3/0.1). Measured error against the exact attractor (u at the
# excitation frequency omega = harmonic k; rms z''; multipliers absolute), tailed:
#   k = 2 (1.2 Hz, A = 4):  H = 16: 7.4e-7, 8.6e-8, 3.7e-5;  H = 32: 2.1e-8, 2.6e-9, 1.2e-6;
#                           H = 50: 1.6e-9, 6.5e-11, 8.0e-8;  H = 100: 4.3e-11, 6.3e-12, 3.5e-9
#   k = 3 (0.5 Hz, A = 5):  H = 24: 9.6e-6, 5.2e-8, 1.3e-4;  H = 75: 2.1e-8, 8.9e-10, 1.9e-7;
#                           H = 150: 6.4e-10, 2.5e-11, 9.1e-9
# (H counts harmonics of omega / k: H / k per excitation harmonic.) Tolerances: ~3x.
# The k = 3 orbit has 10 sticks (30 unknowns): its casadi graph takes ~15 s to build,
# so only H = 24 is tested; the higher H are from the same helpers, run by hand.
def test_period_two_attractor_and_its_convergence_in_H():
    errs = {}
    for H in (16, 32):
        sol = _hb_on_attractor(MU3, 1.2, 4.0, 2, H)
        assert sol.period_multiple == 2 and sol.summary()["period_multiple"] == 2
        errs[H] = _attractor_errors(sol, MU3, 1.2, 4.0, 2)
    print(errs)
    assert errs[16]["u_k"] < 2.5e-6 and errs[16]["rms_acc"] < 3e-7 and errs[16]["multipliers"] < 1.2e-4
    assert errs[32]["u_k"] < 6e-8 and errs[32]["rms_acc"] < 8e-9 and errs[32]["multipliers"] < 4e-6
    assert errs[32]["events"] < 8e-7
    # fast convergence: more than an order from H = 16 to 32 (a 1/H balance gains 0.3)
    assert errs[32]["u_k"] < 0.1 * errs[16]["u_k"]
    # the orbit is stable with a negative multiplier (the period-2 attractor)
    assert sol.stable and errs[32]["stable_td"] and sol.floquet_multipliers[0].real < 0
    # the subharmonic content is real: the harmonic at omega / 2 carries motion
    assert abs(sol.u_harmonics[1]) > 1e-3 * sol.u1_amplitude


def test_period_three_attractor():
    sol = _hb_on_attractor(MU3, 0.5, 5.0, 3, 24)
    e = _attractor_errors(sol, MU3, 0.5, 5.0, 3)
    print(e)
    assert sol.topology.n_stick == 10 and len(sol.detail.event_tau) == 20
    assert e["u_k"] < 3e-5 and e["rms_acc"] < 1.5e-7 and e["multipliers"] < 4e-4, e
    assert sol.stable and e["stable_td"]
    assert math.isclose(sol.period, 3 / 0.5, rel_tol=1e-15)
    S = sol.summary()
    assert S["period_multiple"] == 3
    np.testing.assert_allclose(S["event_phases_rad"], np.sort(sol.detail.event_tau), rtol=1e-15)
    np.testing.assert_allclose([e.time(sol.omega_base) for e in sol.events],
                               np.sort(sol.detail.event_tau) / (TWO_PI * 0.5 / 3), rtol=1e-15)


# Floquet multipliers of the classical points against the exact steady state's orbit.
# Measured |lambda_HB - lambda_exact| at H = 25: pure slip 6 Hz/2 mm 1.5e-14 (the
# tailed balance is exact there), two-stick 6 Hz/566 um 8.1e-10, 9 Hz/300 um see the
# assertion. Tolerances: 5x.
@pytest.mark.parametrize("freq,amp,tol", [(6.0, 2e-3, 1e-12), (6.0, 1e-3, 1e-12), (6.0, 566e-6, 4e-9),
                                          (9.0, 300e-6, 4e-9)])
def test_floquet_multipliers_match_the_exact_orbit(freq, amp, tol):
    from hbfric import stability

    ss = _steady(freq, amp)
    ref = stability.floquet_of_trajectory(ss.detail.trajectory, ss.detail.t_section, ss.excitation_period)
    sol = _hb(freq, amp, 25)
    d = float(np.max(np.abs(np.sort_complex(sol.floquet_multipliers) - np.sort_complex(ref.multipliers))))
    print(freq, amp, d, sol.floquet_multipliers)
    assert d < tol
    assert sol.stable is True and sol.max_abs_multiplier == pytest.approx(ref.max_abs, abs=tol)
    S = sol.summary()
    json.dumps(S)
    assert S["stable"] is True and S["max_abs_multiplier"] == sol.max_abs_multiplier
    assert len(S["floquet_multipliers"]) == 2 and all(len(p) == 2 for p in S["floquet_multipliers"])


def test_locked_state_is_neutrally_stable():
    tr = _track(6.0, Y25.amplitude_for_ratio(0.7, 6.0))
    sol = solve_hb(Y25, tr, HBOptions(harmonics=7))
    assert sol.topology.locked and sol.floquet.neutral and sol.stable is True
    assert sol.max_abs_multiplier == 1.0


def test_not_converged_has_no_floquet():
    freq, amp = 6.0, 566e-6
    topo, z = guess_from_steady_state(_steady(freq, amp))
    sol = solve_hb(Y25, _track(freq, amp), HBOptions(harmonics=25, max_iter=1), topology=topo,
                   guess=np.asarray(z) + 0.05)
    assert not _balanced(sol)
    assert sol.floquet is None and sol.stable is None and math.isnan(sol.max_abs_multiplier)
    S = sol.summary()
    assert S["stable"] is None and S["floquet_multipliers"] == []


@pytest.mark.parametrize("k", [0, -1, 1.5, True, 65, "2"])
def test_bad_period_multiple_is_rejected(k):
    with pytest.raises(ValidationError) as ei:
        HBOptions(period_multiple=k)
    assert _field(ei) == "period_multiple"


def test_period_multiple_needs_enough_harmonics_and_a_guess():
    tr = _track(6.0, 2e-3)
    with pytest.raises(ValidationError) as ei:
        solve_hb(Y25, tr, HBOptions(harmonics=2, period_multiple=3))
    assert _field(ei) == "harmonics"
    # the time domain from rest settles on a period-1 orbit here: a period-2 balance
    # needs its own guess
    with pytest.raises(ValidationError) as ei:
        solve_hb(Y25, tr, HBOptions(harmonics=14, period_multiple=2))
    assert _field(ei) == "guess"


def test_default_guess_of_a_period_two_attractor_comes_from_the_steady_state():
    # hbfric.steady.steady_state returns the period-2 attractor: solve_hb with
    # period_multiple=2 and no guess starts from it and finds the same orbit as the
    # guess from this file's own run (to the H = 16 accuracy measured above)
    track = hbfric.Track.harmonic(MU3.amplitude_for_ratio(4.0, 1.2), 1.2)
    sol = solve_hb(MU3, track, HBOptions(harmonics=16, period_multiple=2))
    ref = _hb_on_attractor(MU3, 1.2, 4.0, 2, 16)
    assert sol.success and sol.period_multiple == 2
    assert sol.u1_amplitude == pytest.approx(ref.u1_amplitude, rel=1e-12)
    assert sol.rms_acc == pytest.approx(ref.rms_acc, rel=1e-12)
    with pytest.raises(ValidationError) as ei:  # the period-1 balance needs its own guess here
        solve_hb(MU3, track, HBOptions(harmonics=16))
    assert _field(ei) == "guess" and "period_multiple=2" in str(ei.value)


def test_period_one_orbit_solved_as_period_two_is_the_same_orbit():
    # a period-T orbit is also 2T-periodic: the period-2 balance at H = 14 finds it with
    # the odd harmonics (of omega / 2) zero and the even ones those of the period-1
    # balance at H = 7 (the same equations: harmonic 2m of omega / 2 is harmonic m of
    # omega, and the tails cover the same orders), to rounding
    from hbfric.harmonic_balance import guess_from_trajectory

    ss = _steady(6.0, 566e-6)
    from hbfric.timedomain import simulate

    run = simulate(Y25, ss.track, 2.5 * ss.excitation_period, u0=ss.detail.trajectory.seg_u0[0],
                   t0=ss.detail.t_section)
    topo, z = guess_from_trajectory(run, ss.detail.t_section, 2)
    assert topo.n_stick == 4
    s2 = solve_hb(Y25, ss.track, HBOptions(harmonics=14, period_multiple=2), topology=topo, guess=z)
    s1 = _hb(6.0, 566e-6, 7)
    assert s2.success
    assert np.max(np.abs(s2.u_harmonics[1::2])) < 1e-9 * s2.u1_amplitude
    np.testing.assert_allclose(s2.u_harmonics[0::2], s1.u_harmonics, rtol=0, atol=1e-9 * s1.u1_amplitude)
    assert s2.rms_acc == pytest.approx(s1.rms_acc, rel=1e-9)
    # its monodromy over 2T is the square of the one over T
    np.testing.assert_allclose(np.sort_complex(s2.floquet_multipliers), np.sort_complex(s1.floquet_multipliers**2),
                               atol=1e-8)


# peaks in the end cell of a smooth piece
# --------------------------------------------------------------------------------
def test_hb_peak_in_the_end_cell_of_a_piece():
    # 2.9 Hz, 5 mm, pure slip: the peak of dQ lies in the last sampling cell of a slip
    # phase; reference: dense evaluation of the same HB reconstruction (1e5 points per
    # period plus a bounded refinement, tests/dense_reference.py), independent of
    # metrics.peaks_abs, and the exact steady state (pure slip, tailed HB exact to
    # ~1e-13: module docstring). 1e-9 is the required accuracy of the peak search.
    from dense_reference import dense_peak_abs

    tr = _track(2.9, 5e-3)
    sol = solve_hb(Y25, tr, HBOptions(harmonics=25))
    assert sol.success and sol.topology.label == "slip"
    T = TWO_PI / sol.omega
    bps = np.sort(np.asarray(sol.detail.event_tau) % TWO_PI) / sol.omega
    for attr, got in (("dQ", sol.peak_dq), ("z_acc", sol.peak_acc), ("u", sol.peak_u)):
        ref = dense_peak_abs(lambda t: sol.evaluate(t)[attr], bps, 0.0, T, n_total=100_000)
        assert got == pytest.approx(ref, rel=1e-9), attr
    assert sol.peak_dq == pytest.approx(_steady(2.9, 5e-3).peak_dq, rel=1e-9)


# --------------------------------------------------------------------------------
# close to a sub-harmonic resonance n Omega = 1 (c = 0)
# --------------------------------------------------------------------------------
SUBHARMONIC_POINTS = [(2, 0.02), (3, 0.03)]  # (n, eta0): stick-slip, twice per period


@pytest.mark.parametrize("n,amp", SUBHARMONIC_POINTS)
@pytest.mark.parametrize("d", [1e-6, -1e-6, 1e-7])
def test_hb_near_subharmonic_resonance_converges(n, amp, d):
    # within 1e-6 of n Omega = 1 the elimination amplifies rounding by ~1/d, and Newton
    # stalls at a residual of ~eps |dR/dz| |z| (the floor it accepts); it must converge
    # and agree with the exact steady state. Measured (benchmarks/hb_resonance.py,
    # H = 25): <= 1.8e-8 for these points and distances; 1e-7 leaves 5x.
    freq = Y25.f0 / n * (1.0 + d)
    sol = solve_hb(Y25, _track(freq, amp), HBOptions(harmonics=25))
    assert sol.success, sol.message
    ss = steady_state(Y25, _track(freq, amp))
    e = _errors(sol, ss)
    for k in ("u1", "rms_acc", "peak_acc", "rms_dq", "peak_dq", "peak_u"):
        assert e[k] < 1e-7, (k, e)


@pytest.mark.parametrize("n,amp", SUBHARMONIC_POINTS)
def test_hb_at_subharmonic_resonance_refuses_with_a_suggestion_that_works(n, amp):
    # at (and within 1e-8 of) n Omega = 1 the HB refuses with a SolverError whose
    # suggested frequency converges and agrees with the exact steady state there
    for d in (0.0, 1e-9):
        tr = _track(Y25.f0 / n * (1.0 + d), amp)
        with pytest.raises(SolverError, match=f"resonance: .*harmonic n = {n}") as info:
            solve_hb(Y25, tr)
        f_new = info.value.reached["suggested_freq_hz"]
        assert f"{f_new:.12g} Hz" in str(info.value)
        # a relative 1e-6 from the resonance (the suggestion, rounded as printed)
        f_new = float(f"{f_new:.12g}")
        assert abs(f_new * n / Y25.f0 - 1.0) == pytest.approx(1e-6, rel=1e-4)
        sol = solve_hb(Y25, _track(f_new, amp))
        ss = steady_state(Y25, _track(f_new, amp))
        assert sol.success, sol.message
        e = _errors(sol, ss)
        assert max(e[k] for k in ("u1", "rms_acc", "peak_acc", "rms_dq", "peak_dq", "peak_u")) < 1e-7, e


def test_hb_at_subharmonic_resonance_locked_state_is_solved():
    # the locked state balances no harmonic of the linear part: no singularity to refuse
    tr = _track(Y25.f0 / 2, 5e-3)
    assert Y25.amplitude_ratio(5e-3, Y25.f0 / 2) < 1.0
    sol = solve_hb(Y25, tr)
    assert sol.success and sol.topology.locked
    assert _rel(sol.peak_acc, steady_state(Y25, tr).peak_acc) < 1e-12


# --------------------------------------------------------------------------------
# mu_s == mu_k: zero-length events of the time domain
# --------------------------------------------------------------------------------
def test_hb_with_equal_static_and_kinetic_friction_at_low_frequency():
    # with mu_s = mu_k a stick ends exactly at the kinetic level, so the time domain
    # records a cascade of zero-length "reversals" (same direction before and after)
    # at each breakaway; the guess must not turn them into events (they would make an
    # invalid topology: "a reversal must flip the slip direction"). Reference: the
    # exact steady state; measured at H = 25: u1 4.9e-9, peak z'' 1.0e-9, peak u
    # (the stuck displacement) 1.07e-7, falling with H like the truncation (peak u
    # 2.6e-6, 1.1e-7, 4.4e-9 at H = 13, 25, 49); 3e-7 leaves ~3x over the worst.
    m = Y25.with_(mu_s=0.17, mu_k=0.17)
    tr = _track(0.6, 0.05)
    ss = steady_state(m, tr)
    assert ss.success and ss.stick_intervals_per_period == 2
    topo, z = guess_from_steady_state(ss)
    assert topo == Topology.two_stick() or topo.label == "stick-slip(2)"
    b = np.array([z[0], z[1], z[3], z[4]])
    assert np.all(np.diff(b) > 0) and b[-1] - b[0] < TWO_PI
    sol = solve_hb(m, tr, HBOptions(harmonics=25))
    assert sol.success, (sol.message, sol.violations)
    # (not _errors: the steady state's own transition list still holds the zero-length
    # reversals, so its event comparison does not apply; the stick intervals do)
    assert _rel(sol.u_harmonics[1], ss.u_harmonics[1]) < 3e-7
    for k in ("rms_acc", "peak_acc", "rms_dq", "peak_dq", "peak_u"):
        assert _rel(getattr(sol, k), getattr(ss, k)) < 3e-7, k
    assert abs(sol.stick_fraction - ss.stick_fraction) < 3e-7
    starts = sorted(float(t) for t, k in zip(sol.detail.event_tau, sol.detail.event_kind) if k == "stick")
    exact = sorted(a % TWO_PI for a, _ in ss.stick_intervals)
    assert max(_circ(a, b) for a, b in zip(starts, exact)) < 1e-6


# --------------------------------------------------------------------------------
# a bad guess and the resonance message of a period-k balance
# --------------------------------------------------------------------------------
def test_guess_whose_events_span_more_than_a_period_is_a_failed_solve():
    """A guess far from any solution (the two-stick topology with events spread over
    more than 2 pi) whose Newton iterates stop descending: a failed solve that says
    why (converged False), not a ValidationError from the friction pieces."""
    sol = solve_hb(Y25, _track(6.0, 1e-3), HBOptions(), topology=Topology.two_stick(),
                   guess=[0.0, 8.0, 0.5, 3.0, 9.5, -0.5])
    assert sol.status is Status.NOT_CONVERGED and not sol.consistent
    assert "span more than one period" in sol.message
    from hbfric.harmonic_balance import rounding_scale

    nd = hbm.nondimensional(Y25, _track(6.0, 1e-3))
    assert math.isnan(rounding_scale(Topology.two_stick(), [0.0, 8.0, 0.5, 3.0, 9.5, -0.5], nd, 25))
    assert rounding_scale(Topology.two_stick(), [0.0, 1.0, 0.5, 3.0, 4.0, -0.5], nd, 25) >= 1.0


@pytest.mark.parametrize("k, n_res, words", [(2, 2, "the excitation frequency (the excitation at omega0)"),
                                             (2, 1, "the subharmonic 1/2 of the excitation frequency "
                                                    "(period-2 orbit) (the excitation at 2 omega0)"),
                                             (2, 4, "harmonic 2 of the excitation frequency (the excitation "
                                                    "at omega0/2)")])
def test_resonance_refusal_of_a_period_k_balance_names_the_excitation_frequency(k, n_res, words):
    """Harmonic n of the base frequency omega / k at omega0 is the excitation at
    omega = (k / n) omega0: the refusal says so in terms of the excitation frequency
    (and its resonance frequency in Hz is the excitation's)."""
    f = Y25.f0 * k / n_res
    with pytest.raises(SolverError) as exc:
        solve_hb(Y25, _track(f, 1e-3), HBOptions(harmonics=13, period_multiple=k),
                 topology=Topology(((hbm.REVERSAL, -1), (hbm.REVERSAL, 1)) * k),
                 guess=np.arange(2 * k) * math.pi / k + 0.5)
    assert exc.value.reason == "resonance"
    assert words in str(exc.value)
    assert exc.value.reached["resonance_freq_hz"] == pytest.approx(f, rel=1e-12)

"""Tests of :func:`hbfric.dlft.solve_dlft` (AFT harmonic balance, Dynamic Lagrangian).

Reference: the exact time-domain periodic steady state (:func:`hbfric.steady.steady_state`,
good to ~1e-11), on the seed's Y25 wagon. The DLFT is a *truncated* balance with a
sampled force, so it is judged by how close it gets and how its error falls as H and
N grow; the tolerances below are the measured errors (default options: eps =
max(100, 0.16 H^2), N = 512 for H <= 32, 1024 for H = 50) with a margin of about 1.5-2x,
and each assertion names the measurement it rests on.

Measured relative errors vs the exact steady state (default options; sf = stick
fraction, absolute difference):

  case            H    u1        rms z''   peak z''  rms dQ    peak dQ   sf
  6 Hz 1 mm       7   +3.2e-2   +1.3e-2   +1.3e-2   -3.6e-4   +3.2e-3   +0.012
  (pure slip)    15   +1.6e-2   +4.8e-3   +6.4e-3   -1.4e-3   +1.5e-3   +0.011
                 25   +1.0e-2   +2.3e-3   +4.0e-3   -1.3e-3   +9.5e-4   +0.011
                 50   +5.6e-3   +2.1e-3   +2.3e-3   -2.0e-4   +5.3e-4   +0.003
  6 Hz 2 mm       7   +4.7e-3   +8.4e-3   +3.1e-3   +6.3e-4   +2.2e-3   +0.005
  (pure slip)    15   +2.0e-3   +3.5e-3   +1.3e-3   +1.0e-4   +1.1e-3   +0.005
                 25   +1.4e-3   +1.7e-3   +8.6e-4   -6.2e-4   +6.8e-4   +0.005
                 50   +3.3e-4   +5.8e-4   +2.2e-4   +4.1e-5   +1.7e-4   +0.001
  6 Hz 566 um     7   +9.0e-1   -3.8e-5   -1.0e-2   -3.1e-3   -2.6e-2   -0.122
  (stick-slip,   15   +5.8e-1   -3.8e-3   -6.4e-3   -4.5e-3   -1.6e-2   -0.082
   A = 1.0046)   25   +2.6e-1   -2.2e-3   -2.8e-3   -2.3e-3   -5.5e-3   -0.032
                 50   +6.3e-1   -5.5e-3   -7.1e-3   -5.7e-3   -2.2e-2   -0.108
  9 Hz 300 um     7   +1.3e-1   +3.0e-3   -4.4e-3   -1.1e-3   -3.1e-3   -0.003
  (stick-slip)   15   +3.7e-2   +3.3e-4   -1.3e-3   -6.6e-4   +3.2e-3   +0.014
                 25   +2.9e-2   -8.5e-4   -9.9e-4   -1.2e-3   -4.2e-4   +0.002
                 50   +4.2e-2   -1.6e-3   -1.5e-3   -2.0e-3   -9.9e-3   -0.020

Rates. Pure sliding: the u1 error falls like H^-0.9 (1 mm) and H^-1.35 (2 mm) from
H = 7 to 50, the classical ~1/H of a truncated balance of a force with jumps.
Stick-slip: the error falls from H = 7 to 25 at fixed eps (u1 at 9 Hz: 13 %, 3.7 %,
2.9 %; at 566 um: 90 %, 58 %, 26 %), but the first harmonic at 566 um is a small
difference (A - 1 = 0.0046, u1 = 29 um against z_l = 2.2 mm) and stays poor; at H = 50
the default eps rule raises eps to 400 (needed for convergence there), which shortens
the stick (larger eps breaks away on the series' velocity ripple) and the error grows
again. rms and peak of z'' and dQ stay within ~2.5 % everywhere.
In N (H = 25, sub-sample breakaway): the results settle by N = 512 (u1 changes by
< 3e-4 relative from 512 to 2048, 9 Hz and 566 um); without the sub-sample breakaway
the peaks converge only like ~1/N (peak z'' at 566 um: -4.7e-2 at N = 128, -6.6e-3 at
2048; with it: -2.8e-3 at every N).
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

import hbfric
from hbfric.dlft import DLFTOptions, default_epsilon, default_samples, solve_dlft
from hbfric.solution import PeriodicSolution, Status
from hbfric.steady import steady_state

Y25 = hbfric.preset("y25-empty")
KEYS = ("u1_amplitude", "rms_acc", "peak_acc", "rms_dq", "peak_dq")


@functools.lru_cache(maxsize=None)
def _exact(amp, freq):
    return steady_state(Y25, hbfric.Track.harmonic(amp, freq))


@functools.lru_cache(maxsize=None)
def _dlft(amp, freq, H, samples=None, epsilon=None, subsample=True, formulation="velocity"):
    opts = DLFTOptions(harmonics=H, samples=samples, epsilon=epsilon, subsample=subsample, formulation=formulation)
    # H = 50 starts from the converged H = 25 point (continuation in H, as a user would)
    guess = _dlft(amp, freq, 25) if H == 50 and samples is None and epsilon is None else None
    return solve_dlft(Y25, hbfric.Track.harmonic(amp, freq), opts, guess=guess)


def _rel(sol, ref, key):
    return getattr(sol, key) / getattr(ref, key) - 1.0


# ----------------------------------------------------------------------------------
# pure sliding
# ----------------------------------------------------------------------------------
# measured at H = 25 (module docstring); bound ~1.5x
SLIP_TOL_H25 = {
    1e-3: {"u1_amplitude": 1.5e-2, "rms_acc": 4e-3, "peak_acc": 6e-3, "rms_dq": 2e-3, "peak_dq": 1.5e-3},
    2e-3: {"u1_amplitude": 2e-3, "rms_acc": 2.5e-3, "peak_acc": 1.3e-3, "rms_dq": 1e-3, "peak_dq": 1e-3},
}


@pytest.mark.parametrize("amp", [1e-3, 2e-3])
def test_pure_sliding_matches_exact_at_H25(amp):
    ref, sol = _exact(amp, 6.0), _dlft(amp, 6.0, 25)
    assert sol.success and sol.residual <= 1e-9, sol.message
    assert ref.stick_fraction == 0.0
    for key, tol in SLIP_TOL_H25[amp].items():
        assert abs(_rel(sol, ref, key)) < tol, (key, _rel(sol, ref, key))
    # the DLFT renders each reversal as a ~1-sample stick while the force sweeps from
    # +-r to -+1 (measured stick fraction 0.0105 / 0.0047): not a stick interval
    assert sol.stick_fraction < 0.015
    assert sol.topology.label == "slip"
    # complex first harmonic (amplitude and phase; measured |dX1|/|X1| = 1.4e-3 at 2 mm)
    dX = abs(sol.u_harmonics[1] - ref.u_harmonics[1]) / abs(ref.u_harmonics[1])
    assert dX < 1.5 * SLIP_TOL_H25[amp]["u1_amplitude"], dX


@pytest.mark.parametrize("amp", [1e-3, 2e-3])
def test_pure_sliding_converges_in_H(amp):
    ref = _exact(amp, 6.0)
    Hs = (7, 15, 25, 50)
    sols = [_dlft(amp, 6.0, H) for H in Hs]
    assert all(s.success for s in sols), [s.message for s in sols]
    e_u1 = [abs(_rel(s, ref, "u1_amplitude")) for s in sols]
    # u1 error falls monotonically (measured 3.2e-2 .. 5.6e-3 at 1 mm, 4.7e-3 .. 3.3e-4 at 2 mm)
    assert all(a > b for a, b in zip(e_u1, e_u1[1:])), e_u1
    # observed order: fit of log error vs log H; measured 0.89 (1 mm) and 1.35 (2 mm)
    rate = -np.polyfit(np.log(Hs), np.log(e_u1), 1)[0]
    assert rate > 0.7, rate
    # acceleration: rms and peak of z'' improve from H = 7 to H = 50 by > 3x (measured 6x, 14x)
    for key in ("rms_acc", "peak_acc"):
        assert abs(_rel(sols[-1], ref, key)) < abs(_rel(sols[0], ref, key)) / 3, key
    # the spurious reversal 'stick' shrinks with H (measured 0.012 -> 0.003, 0.005 -> 0.001)
    assert sols[-1].stick_fraction < sols[0].stick_fraction


# ----------------------------------------------------------------------------------
# stick-slip
# ----------------------------------------------------------------------------------
# measured at H = 25 (module docstring); metrics bound ~2x, stick fraction ~1.5x
STICK_TOL_H25 = {
    (566e-6, 6.0): ({"u1_amplitude": 0.4, "rms_acc": 5e-3, "peak_acc": 6e-3, "rms_dq": 5e-3, "peak_dq": 1.1e-2}, 0.05),
    (300e-6, 9.0): ({"u1_amplitude": 5e-2, "rms_acc": 2e-3, "peak_acc": 2e-3, "rms_dq": 2.5e-3, "peak_dq": 1e-3}, 0.01),
}


@pytest.mark.parametrize("amp,freq", list(STICK_TOL_H25))
def test_stick_slip_matches_exact_at_H25(amp, freq):
    ref, sol = _exact(amp, freq), _dlft(amp, freq, 25)
    assert sol.success and sol.residual <= 1e-9, sol.message
    assert sol.detail.periodic
    assert ref.stick_intervals_per_period == 2
    assert sol.topology.label == "stick-slip(2)" and sol.stick_intervals_per_period == 2
    tols, sf_tol = STICK_TOL_H25[(amp, freq)]
    for key, tol in tols.items():
        assert abs(_rel(sol, ref, key)) < tol, (key, _rel(sol, ref, key))
    assert abs(sol.stick_fraction - ref.stick_fraction) < sf_tol
    # the stick intervals lie where the exact ones are: each DLFT interval midpoint
    # within 0.15 rad of an exact one (phase of omega t)
    mids_ref = [((a + b) / 2) % (2 * math.pi) for a, b in ref.stick_intervals]  # phases (rad)
    for a, b in sol.stick_intervals:
        mid = (a + ((b - a) % (2 * math.pi)) / 2) % (2 * math.pi)
        d = min(abs((mid - m + math.pi) % (2 * math.pi) - math.pi) for m in mids_ref)
        assert d < 0.15, (mid, mids_ref)


@pytest.mark.parametrize("amp,freq", list(STICK_TOL_H25))
def test_stick_slip_improves_with_H_at_fixed_eps(amp, freq):
    # at fixed eps = 100 the stick-slip error falls from H = 7 to 25 (measured u1:
    # 13 % -> 2.9 % at 9 Hz, 90 % -> 26 % at 566 um; stick fraction error 0.122 -> 0.032
    # at 566 um); at H = 50 the default eps rises (see the module docstring)
    ref = _exact(amp, freq)
    lo, hi = _dlft(amp, freq, 7, epsilon=100.0), _dlft(amp, freq, 25, epsilon=100.0)
    assert lo.success and hi.success
    assert abs(_rel(hi, ref, "u1_amplitude")) < abs(_rel(lo, ref, "u1_amplitude")) / 2.5
    assert abs(hi.stick_fraction - ref.stick_fraction) <= abs(lo.stick_fraction - ref.stick_fraction) + 1e-3
    # every metric within 3 % at H = 50 (default eps; measured worst 2.2e-2, peak dQ at 566 um)
    top = _dlft(amp, freq, 50)
    assert top.success, top.message
    for key in KEYS[1:]:
        assert abs(_rel(top, ref, key)) < 3e-2, key


def test_converges_in_samples():
    # H = 25, 9 Hz / 300 um: u1 relative change from N to 2048 measured 3.6e-3 (128),
    # 1.7e-3 (256), 3e-4 (512), 1e-4 (1024): settles like ~1/N^2 past 256
    amp, freq = 300e-6, 9.0
    u1 = {N: _dlft(amp, freq, 25, samples=N).u1_amplitude for N in (128, 512, 2048)}
    assert all(_dlft(amp, freq, 25, samples=N).success for N in u1)
    assert abs(u1[512] / u1[2048] - 1) < 1e-3
    assert abs(u1[512] / u1[2048] - 1) < abs(u1[128] / u1[2048] - 1)


def test_subsample_breakaway_sharpens_peaks():
    # 566 um, H = 25, N = 256: peak z'' error -2.8e-3 with the sub-sample breakaway,
    # -4.3e-2 with the plain sampled law (measured)
    ref = _exact(566e-6, 6.0)
    sub = _dlft(566e-6, 6.0, 25, samples=256)
    plain = _dlft(566e-6, 6.0, 25, samples=256, subsample=False)
    assert sub.success and plain.success
    assert abs(_rel(sub, ref, "peak_acc")) < 5e-3
    assert abs(_rel(sub, ref, "peak_acc")) < abs(_rel(plain, ref, "peak_acc")) / 3


def test_harmonics_are_consistent_with_the_balance():
    # at convergence the DFT of the corrected force closes the balance: z'' and dQ
    # harmonics follow from u and F (M z'' = -(k u + F), dQ = m eta'' + M z'')
    sol = _dlft(300e-6, 9.0, 25)
    m = Y25
    w = sol.omega
    n = np.arange(len(sol.u_harmonics))
    acc = -(m.k * sol.u_harmonics + sol.F_harmonics) / m.M
    np.testing.assert_allclose(sol.acc_harmonics, acc, atol=1e-9 * np.max(np.abs(acc)))
    eta = np.zeros(len(n), complex)
    eta[1] = -1j * sol.track.primary.amp_m  # amp sin(w t) = Re(-i amp e^{i w t})
    dq = m.m * (-(n * w) ** 2) * eta + m.M * sol.acc_harmonics
    np.testing.assert_allclose(sol.dq_harmonics, dq, atol=1e-9 * np.max(np.abs(dq)))
    ref = _exact(300e-6, 9.0)
    # first harmonic of z'' within 2 % of the exact one (measured 0.3 %)
    assert abs(abs(sol.acc_harmonics[1]) / abs(ref.acc_harmonics[1]) - 1) < 2e-2
    assert sol.dq_over_q0 == pytest.approx(sol.peak_dq / m.Q0)


# ----------------------------------------------------------------------------------
# the locked state
# ----------------------------------------------------------------------------------
@pytest.mark.parametrize("A", [0.5, 0.887, 1.0])
def test_locked_state_for_A_at_most_one(A):
    amp = Y25.amplitude_for_ratio(A, 6.0)
    sol = solve_dlft(Y25, hbfric.Track.harmonic(amp, 6.0), DLFTOptions(harmonics=7))
    assert sol.success and sol.topology.label == "locked" and sol.stick_fraction == 1.0
    assert sol.summary()["locked"] is True
    assert np.all(sol.u_harmonics == 0) and sol.peak_u == 0.0
    # rigid ride: z'' = eta'', F = -M eta'' (amplitude A mu_s N), dQ = (M + m) eta''
    a0 = amp * (2 * math.pi * 6.0) ** 2
    assert sol.peak_acc == pytest.approx(a0, rel=1e-12)
    assert sol.rms_acc == pytest.approx(a0 / math.sqrt(2), rel=1e-12)
    assert sol.peak_dq == pytest.approx((Y25.M + Y25.m) * a0, rel=1e-12)
    assert abs(sol.F_harmonics[1]) == pytest.approx(A * Y25.static_friction, rel=1e-12)
    if A < 1.0:
        ref = steady_state(Y25, hbfric.Track.harmonic(amp, 6.0))
        assert ref.locked
        for key in KEYS[1:]:
            assert getattr(sol, key) == pytest.approx(getattr(ref, key), rel=1e-9)


def test_just_above_breakaway_is_not_locked():
    sol = _dlft(566e-6, 6.0, 25)
    assert sol.A > 1 and sol.topology.label != "locked" and sol.stick_fraction < 1


# ----------------------------------------------------------------------------------
# options, formulations, results
# ----------------------------------------------------------------------------------
def test_defaults():
    assert default_samples(7) == 512 and default_samples(25) == 512 and default_samples(50) == 1024
    assert default_samples(100) == 2048
    assert default_epsilon(25) == 100.0 and default_epsilon(50) == 400.0
    o = DLFTOptions(harmonics=50)
    assert o.n_samples == 1024 and o.epsilon == 400.0


def test_summary_has_the_keys_of_the_event_hb():
    from hbfric.harmonic_balance import HBOptions, solve_hb

    hb = solve_hb(Y25, hbfric.Track.harmonic(2e-3, 6.0), HBOptions(harmonics=7))
    sol = _dlft(2e-3, 6.0, 7)
    s = sol.summary()
    assert set(s) == set(hb.summary())
    assert s["method"] == "dlft" and s["harmonics"] == 7 and s["success"] is True
    assert s["u1_amplitude_m"] == sol.u1_amplitude
    stick = _dlft(300e-6, 9.0, 25).summary()
    assert stick["topology"] == "stick-slip(2)" and sorted(stick["event_kinds"]) == ["breakaway"] * 2 + ["stick"] * 2


def test_guess_forms_and_continuation():
    base = _dlft(300e-6, 9.0, 25)
    tr = hbfric.Track.harmonic(300e-6, 9.0)
    for g in (base, base.u_harmonics, base.detail.z):
        sol = solve_dlft(Y25, tr, DLFTOptions(harmonics=25), guess=g)
        assert sol.success and sol.evaluations <= 10  # residual evaluations (measured 5)
        assert sol.u1_amplitude == pytest.approx(base.u1_amplitude, rel=1e-9)
    # a time-domain steady state is a guess too
    sol = solve_dlft(Y25, tr, DLFTOptions(harmonics=25), guess=_exact(300e-6, 9.0))
    assert sol.success
    assert sol.u1_amplitude == pytest.approx(base.u1_amplitude, rel=1e-6)


def test_displacement_formulation():
    # Nacivet's displacement-level prediction converges in pure sliding (eps = 1e5;
    # measured u1 error +2.2e-3 at H = 25) ...
    ref = _exact(2e-3, 6.0)
    sol = _dlft(2e-3, 6.0, 25, epsilon=1e5, formulation="displacement")
    assert sol.success, sol.message
    assert abs(_rel(sol, ref, "u1_amplitude")) < 4e-3
    # ... and, whatever it reaches in stick-slip, a failure is reported, never hidden
    st = _dlft(300e-6, 9.0, 7, epsilon=1e3, formulation="displacement")
    assert (st.status in (Status.CONVERGED, Status.INCONSISTENT)) == (st.residual <= st.detail.options.tol)
    if st.status is Status.NOT_CONVERGED:
        assert "not converged" in st.message


def test_non_convergence_is_reported():
    # undamped resonance with A = 3 > 4 r / pi: no bounded steady state exists, so the
    # solve must fail -- and say so (measured: residual 1.9, ladder failed)
    amp = Y25.amplitude_for_ratio(3.0, Y25.f0)
    sol = solve_dlft(Y25, hbfric.Track.harmonic(amp, Y25.f0), DLFTOptions(harmonics=7))
    assert isinstance(sol, PeriodicSolution)
    # (the DLFT's resonance verdict names it UNBOUNDED, Den Hartog's bound)
    assert sol.status in (Status.NOT_CONVERGED, Status.UNBOUNDED) and sol.residual > sol.detail.options.tol
    assert "not converged" in sol.message
    s = sol.summary()
    assert s["success"] is False and s["consistent"] is False


def test_multi_harmonic_track():
    # a primary plus a component at 3x: orders up to H are balanced; result is finite
    tr = hbfric.Track((hbfric.Harmonic(2e-3, 6.0), hbfric.Harmonic(50e-6, 18.0)))
    sol = solve_dlft(Y25, tr, DLFTOptions(harmonics=15))
    assert sol.success, sol.message
    assert abs(sol.u_harmonics[3]) > 0


# ----------------------------------------------------------------------------------
# bad input
# ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "kwargs,field",
    [
        ({"harmonics": 0}, "harmonics"),
        ({"harmonics": 2.5}, "harmonics"),
        ({"harmonics": 25, "samples": 64}, "samples"),
        ({"samples": 4.5}, "samples"),
        ({"epsilon": 0.0}, "epsilon"),
        ({"epsilon": float("nan")}, "epsilon"),
        ({"epsilon": "big"}, "epsilon"),
        ({"formulation": "penalty"}, "formulation"),
        ({"passes": 1}, "passes"),
        ({"tol": -1.0}, "tol"),
        ({"max_iter": 0}, "max_iter"),
    ],
)
def test_bad_options(kwargs, field):
    with pytest.raises(hbfric.ValidationError) as e:
        DLFTOptions(**kwargs)
    assert e.value.field == field and field in str(e.value)


def test_bad_solve_input():
    tr = hbfric.Track.harmonic(1e-3, 6.0)
    cases = [
        (lambda: solve_dlft("y25", tr), "model"),
        (lambda: solve_dlft(Y25, "6 Hz"), "track"),
        (lambda: solve_dlft(Y25, hbfric.Track.flat()), "track"),
        (lambda: solve_dlft(Y25, tr, {"harmonics": 7}), "options"),
        (lambda: solve_dlft(Y25, tr, DLFTOptions(harmonics=7), guess=np.zeros(3)), "guess"),
        (lambda: solve_dlft(Y25, tr, DLFTOptions(harmonics=7), guess=np.full(15, np.nan)), "guess"),
        (lambda: solve_dlft(Y25, hbfric.Track((hbfric.Harmonic(1e-3, 6.0), hbfric.Harmonic(1e-5, 30.0))),
                            DLFTOptions(harmonics=3)), "harmonics"),
        (lambda: solve_dlft(Y25, hbfric.Track((hbfric.Harmonic(1e-3, 6.0), hbfric.Harmonic(1e-5, 8.5))),
                            DLFTOptions(harmonics=7)), "freq_hz"),
    ]
    for call, field in cases:
        with pytest.raises(hbfric.ValidationError) as e:
            call()
        assert e.value.field == field, (field, str(e.value))


# ----------------------------------------------------------------------------------
# robustness of the default start (describing function + retries + harmonic ladder)
# ----------------------------------------------------------------------------------
ROBUST_POINTS = [(6, 566e-6), (6, 570e-6), (6, 600e-6), (6, 620e-6), (6, 660e-6), (9, 260e-6), (9, 300e-6),
                 (9, 350e-6), (6, 1e-3), (6, 2e-3), (6, 841e-6), (9, 500e-6), (4, 2e-3), (3, 3e-3), (12, 200e-6)]


def test_default_start_converges_over_a_grid_of_points():
    # measured: 15/15 converge at H = 15 from the default guess (14/15 at H = 25: 9 Hz
    # at 260 um, A = 1.04, fails and says so); each label is checked against the
    # exact steady state: stick-slip where it sticks, slip where it does not (the
    # DLFT's reversal runs, measured <= 1.1 % of the period, stay below the 2 % label
    # threshold); stick fraction within 0.1 (measured worst 0.082, 6 Hz / 566 um)
    for f, a in ROBUST_POINTS:
        sol = solve_dlft(Y25, hbfric.Track.harmonic(a, f), DLFTOptions(harmonics=15))
        assert sol.success, (f, a, sol.message)
        ref = _exact(a, float(f))
        expect = f"stick-slip({ref.stick_intervals_per_period})" if ref.stick_fraction > 0 else "slip"
        # near the stick/no-stick boundary the label is not reliable: at 9 Hz / 350 um
        # (exact stick fraction 0.10) the DLFT sticks 0.040 at H = 15, i.e. two runs of
        # 2.0 % of the period, at the label threshold; label checked where the exact
        # stick fraction is 0 or > 0.15
        if ref.stick_fraction == 0 or ref.stick_fraction > 0.15:
            assert sol.topology.label == expect, (f, a, sol.topology, expect)
        assert abs(sol.stick_fraction - ref.stick_fraction) < 0.1, (f, a)


# ----------------------------------------------------------------------------------
# stability: the DLFT's stick/slip pattern through the exact monodromy
# ----------------------------------------------------------------------------------
# Measured |lambda_DLFT - lambda_exact| at H = 25 (default options), against the exact
# monodromy of the exact steady state (hbfric.stability.floquet_of_trajectory):
#   6 Hz 2 mm 4.0e-4, 6 Hz 1 mm 5.9e-3 (pure slip), 9 Hz 300 um 3.3e-3,
#   6 Hz 566 um 6.6e-2 (stick-slip; A - 1 = 0.0046, the stick fraction off by 0.03).
# Bounds ~2x.
@pytest.mark.parametrize("amp,freq,tol", [(2e-3, 6.0, 1e-3), (1e-3, 6.0, 1.2e-2), (300e-6, 9.0, 7e-3),
                                          (566e-6, 6.0, 0.13)])
def test_floquet_multipliers_against_the_exact_orbit(amp, freq, tol):
    from hbfric import stability

    ss = _exact(amp, freq)
    ref = stability.floquet_of_trajectory(ss.detail.trajectory, ss.detail.t_section, ss.period)
    sol = _dlft(amp, freq, 25)
    assert sol.success and sol.floquet is not None
    d = float(np.max(np.abs(np.sort_complex(sol.floquet_multipliers) - np.sort_complex(ref.multipliers))))
    assert d < tol, d
    assert sol.stable is ref.stable is True
    s = sol.summary()
    assert s["stable"] is True and s["max_abs_multiplier"] == pytest.approx(sol.max_abs_multiplier)
    assert len(s["floquet_multipliers"]) == 2


def test_segments_follow_the_stick_slip_pattern():
    from hbfric.dlft import segments_of_dlft

    sol = _dlft(300e-6, 9.0, 25)
    segs = segments_of_dlft(sol.detail)
    assert [s.phase for s in segs].count(0) == 2 and len(segs) == 4
    T = 1 / 9.0
    assert math.isclose(segs[-1].t1 - segs[0].t0, T, rel_tol=1e-12)
    assert all(a.t1 == b.t0 for a, b in zip(segs, segs[1:]))
    stuck = sum(s.t1 - s.t0 for s in segs if s.phase == 0) / T
    assert abs(stuck - sol.stick_fraction) < 0.02  # the reversals' short stuck runs are not sticks
    slip = [s.phase for s in _dlft(2e-3, 6.0, 25).floquet and segments_of_dlft(_dlft(2e-3, 6.0, 25).detail)]
    assert sorted(slip) == [-1, 1]


def test_locked_and_not_converged_stability():
    locked = solve_dlft(Y25, hbfric.Track.harmonic(Y25.amplitude_for_ratio(0.5, 6.0), 6.0), DLFTOptions(harmonics=7))
    assert locked.stable is True and locked.floquet.neutral
    bad = solve_dlft(Y25, hbfric.Track.harmonic(566e-6, 6.0), DLFTOptions(harmonics=7, max_iter=1))
    if not bad.success:
        assert bad.floquet is None and bad.stable is None and bad.summary()["floquet_multipliers"] == []


def test_dlft_near_resonance_with_too_little_friction_is_not_converged():
    # Omega = 1 + 4e-7 with mu_k N < (pi/4) M omega^2 eta0 (Den Hartog's bound): the
    # balance has a sliding orbit of u1 ~ 5.5 km that the motion from rest never
    # reaches; the exact time domain reports "unbounded response" and so must the DLFT
    # (converged False, that reason), instead of "converged, consistent"
    tr = hbfric.Track.harmonic(5e-3, 3.0071)
    assert Y25.kinetic_friction < 0.25 * math.pi * Y25.M * tr.primary.omega ** 2 * 5e-3
    sol = solve_dlft(Y25, tr, DLFTOptions(harmonics=7))
    assert sol.status is Status.UNBOUNDED and "unbounded response" in sol.message
    assert sol.summary()["consistent"] is False
    # away from the resonance the same forcing is bounded and the verdict is not applied
    ok = solve_dlft(Y25, hbfric.Track.harmonic(5e-3, 1.1 * Y25.f0), DLFTOptions(harmonics=7))
    assert ok.success and "unbounded" not in ok.message


def test_cli_dlft_plot_writes_the_figure(tmp_path, capsys):
    # the DLFT solution evaluates its orbit (detail.evaluate), so 'hb --method dlft --plot'
    # draws it like the event HB's
    from hbfric.cli import main

    png = tmp_path / "dlft.png"
    assert main(["hb", "--freq", "6", "--amp", "1e-3", "--method", "dlft", "--harmonics", "7",
                 "--plot", str(png)]) == 0
    assert png.read_bytes()[:4] == b"\x89PNG"
    sol = _dlft(1e-3, 6.0, 7)
    e = sol.evaluate(np.linspace(0.0, 1 / 6.0, 50))
    # the reconstruction's u is the balance's series: its first harmonic is u_harmonics[1]
    t = np.linspace(0.0, 1 / 6.0, 512, endpoint=False)
    u = sol.evaluate(t)["u"]
    X1 = 2.0 * np.mean(u * np.exp(-1j * 2 * math.pi * 6.0 * t))
    assert abs(X1 - sol.u_harmonics[1]) < 1e-12 * abs(sol.u_harmonics[1]) + 1e-15
    assert np.all(np.abs(np.abs(e["F"][e["phase"] != 0]) - Y25.kinetic_friction) < 1e-9 * Y25.kinetic_friction)

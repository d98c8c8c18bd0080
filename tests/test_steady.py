"""Tests of :func:`hbfric.steady.steady_state` against physics that does not depend on it.

References: Den Hartog's exact non-stop solution (``tests/den_hartog.py``, derived there),
the energy balance of the equation of motion, the half-period symmetry of the
harmonically forced oscillator, the stick law of the model docstring, and the input
validation documented in the docstrings.

Tolerances. The solver is exact up to rounding (closed-form slip, events polished to
machine precision) and the steady state is converged to a scaled residual of 1e-11
(SteadyOptions default). A quantity that is a smooth function of the fixed point is
therefore good to ~1e-11 relative; 1e-9 (the issue's requirement) leaves a factor 100
of margin for conditioning and quadrature (measured agreement: < 2e-11).
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

import hbfric
from hbfric.steady import SteadyOptions, steady_state

from den_hartog import for_model, max_friction_ratio, no_stick_threshold_amplitude, nonstop_solution

Y25 = hbfric.preset("y25-empty")
REL = 1e-9  # see the module docstring


@functools.lru_cache(maxsize=None)
def _steady(amp, freq, c=0.0):
    model = Y25 if c == 0.0 else Y25.with_(c=c)
    return steady_state(model, hbfric.Track.harmonic(amp, freq))


def _threshold(freq):
    m = Y25
    return no_stick_threshold_amplitude(m.M, m.k, m.mu_s, m.mu_k, m.N, freq)


# --------------------------------------------------------------------------------
# independent piecewise quadrature on the Trajectory's dense output
# --------------------------------------------------------------------------------
_GLX, _GLW = np.polynomial.legendre.leggauss(16)


def _integrate(traj, fun, t0, t1, omega_max):
    """int_{t0}^{t1} fun(state) dt, Gauss-Legendre on each segment (never across an
    event, where F and u'' jump), sub-pieces of at most 1/16 of the shortest period."""
    edges = np.union1d(np.clip(np.concatenate([traj.seg_t0, traj.seg_t1]), t0, t1), [t0, t1])
    hmax = 2.0 * math.pi / omega_max / 16.0
    total = 0.0
    for a, b in zip(edges[:-1], edges[1:]):
        if b <= a:
            continue
        n = max(1, int(math.ceil((b - a) / hmax)))
        sub = np.linspace(a, b, n + 1)
        half = 0.5 * np.diff(sub)
        mid = 0.5 * (sub[:-1] + sub[1:])
        nodes = (mid[:, None] + half[:, None] * _GLX).ravel()
        w = (half[:, None] * _GLW).ravel()
        total += float(np.dot(w, fun(traj.evaluate(nodes))))
    return total


def _works(ss):
    """(input work of the track inertia force, friction work, viscous work) per period."""
    traj, m = ss.detail.trajectory, ss.model
    t0, T = ss.detail.t_section, ss.excitation_period
    wmax = max(m.omega0, ss.omega)
    w_in = _integrate(traj, lambda s: -m.M * s.eta_ddot * s.v, t0, t0 + T, wmax)
    w_f = _integrate(traj, lambda s: s.F * s.v, t0, t0 + T, wmax)
    w_c = _integrate(traj, lambda s: m.c * s.v * s.v, t0, t0 + T, wmax)
    return w_in, w_f, w_c


def _reversal_up_time(ss):
    """Time in [0, T) of the reversal after which u' > 0 (the section itself counts)."""
    traj, T = ss.detail.trajectory, ss.excitation_period
    times = [traj.seg_t0[0]] + list(traj.events.t)
    after = [traj.seg_phase[0]] + list(traj.events.phase_after)
    up = [t for t, p in zip(times, after) if p == 1 and t < ss.detail.t_section + T * (1 - 1e-12)]
    assert len(up) == 1, "a non-stop orbit reverses upwards once per period"
    return up[0] % T


def _circ(dt, T):
    return (dt + 0.5 * T) % T - 0.5 * T


# --------------------------------------------------------------------------------
# the reference itself (so a wrong reference cannot pass silently)
# --------------------------------------------------------------------------------
def test_den_hartog_reference_solves_the_ode():
    # The closed form must satisfy M u'' + k u + F sign(u') = P0 sin(w t) and be
    # periodic with reversals at -U, +U. Tolerance 1e-12 relative to the force scale
    # P0: pure floating-point evaluation of trig terms of size ~|X| k.
    m = Y25
    for freq, amp in ((6.0, 1.2e-3), (9.0, 0.6e-3), (2.0, 1.0e-2)):
        d = for_model(m, amp, freq)
        assert d is not None and d.is_nonstop()
        t = np.linspace(0.0, 2 * d.period, 4001)
        t = t[np.abs(_circ(t - d.t_reversal_up, d.period / 2)) > 1e-6]  # off the reversals
        u, v, a = d.u(t), d.u(t, 1), d.u(t, 2)
        res = m.M * a + m.k * u + d.F * np.sign(v) - d.P0 * np.sin(d.omega * t)
        assert np.max(np.abs(res)) < 1e-12 * (d.P0 + m.k * abs(d.X))
        assert d.u(d.t_reversal_up) == pytest.approx(-d.U, rel=1e-12)
        assert d.u(d.t_reversal_down) == pytest.approx(d.U, rel=1e-12)
        assert abs(d.u(d.t_reversal_up, 1)) < 1e-12 * d.omega * d.U


def test_den_hartog_existence_ratio_at_resonance():
    # (1 - W^2) tan(pi/(2W))/W -> -4/pi: r_max is continuous through W = 1. The
    # deviation is O(W - 1) (first-order expansion), so 1e-5 at W = 1 +- 1e-6 is loose.
    assert max_friction_ratio(1.0) == math.pi / 4
    for W in (1 - 1e-6, 1 + 1e-6):
        assert max_friction_ratio(W) == pytest.approx(math.pi / 4, rel=1e-5)
    # no non-stop solution just above the ratio, one just below (same model)
    m = Y25
    W = 2.0
    w = W * m.omega0
    F = m.kinetic_friction
    P0 = F / max_friction_ratio(W)
    assert nonstop_solution(m.M, m.k, F, P0 * 0.999, w) is None
    assert nonstop_solution(m.M, m.k, F, P0 * 1.001, w) is not None


def test_no_stick_threshold_at_6hz_in_bracket():
    # The issue states the 6 Hz threshold lies between 800 and 850 um (and the paper's
    # 566 um sticks, 841 um does not). Closed form: 820.825 um.
    thr = _threshold(6.0)
    assert 800e-6 < thr < 850e-6
    assert 566e-6 < thr < 841e-6


# --------------------------------------------------------------------------------
# Den Hartog: pure sliding steady states
# --------------------------------------------------------------------------------
DH_CASES = [
    (2.0, 1.2),  # below resonance (the 2 Hz no-stick threshold is 7.3 mm)
    (4.0, 1.05),
    (4.0, 3.0),
    (5.0, 1.5),
    (6.0, 1.01),
    (6.0, 2.0),
    (9.0, 1.05),
    (9.0, 3.0),
    (12.0, 1.5),
    (20.0, 1.2),
]


@pytest.mark.parametrize("freq, factor", DH_CASES)
def test_den_hartog_pure_slip(freq, factor):
    amp = factor * _threshold(freq)
    d = for_model(Y25, amp, freq)
    assert d is not None and d.is_nonstop()
    # above the threshold the reversal hold force exceeds mu_s N: no stick is possible
    assert d.reversal_hold_force > Y25.static_friction
    ss = _steady(amp, freq)
    assert ss.success and not ss.locked
    assert ss.stick_intervals_per_period == 0 and ss.stick_fraction == 0.0
    # peak displacement = Den Hartog's amplitude U
    assert ss.peak_u == pytest.approx(d.U, rel=REL)
    # phase of the reversal (relative to the period)
    assert abs(_circ(_reversal_up_time(ss) - d.t_reversal_up, ss.excitation_period)) <= REL * ss.excitation_period
    # first harmonics of u and of the friction force (complex: amplitude and phase)
    assert abs(ss.u_harmonics[1] - d.u_first_harmonic()) <= REL * abs(d.u_first_harmonic())
    assert abs(ss.F_harmonics[1] - d.F_first_harmonic()) <= REL * abs(d.F_first_harmonic())
    # peak suspended-mass acceleration (k U + F)/M
    assert ss.peak_acc == pytest.approx(d.peak_acceleration, rel=REL)


@pytest.mark.parametrize("freq, factor", [(6.0, 2.0), (9.0, 1.05)])
def test_energy_balance_pure_slip_equals_4FU(freq, factor):
    # Over a period: int -M eta'' u' dt = int F u' dt (c = 0), and for the non-stop
    # motion both equal 4 mu_k N U (Den Hartog). 1e-9: module docstring.
    amp = factor * _threshold(freq)
    ss = _steady(amp, freq)
    d = for_model(Y25, amp, freq)
    w_in, w_f, w_c = _works(ss)
    assert w_c == 0.0
    assert w_in == pytest.approx(w_f, rel=REL)
    assert w_f == pytest.approx(d.friction_work, rel=REL)


# --------------------------------------------------------------------------------
# energy balance and symmetry with stick, and with viscous damping
# --------------------------------------------------------------------------------
C10 = 0.1 * 2.0 * math.sqrt(Y25.k * Y25.M)  # 10 % of critical damping


@pytest.mark.parametrize(
    "amp, freq, c",
    [(566e-6, 6.0, 0.0), (700e-6, 9.0, 0.0), (566e-6, 6.0, C10), (841e-6, 6.0, C10), (2e-3, 6.0, C10)],
)
def test_energy_balance(amp, freq, c):
    # int -M eta'' u' dt = int F u' dt + c int u'^2 dt over one period: the change of
    # the mechanical energy over a closed orbit is zero. While stuck u' = 0 adds
    # nothing. Relative tolerance 1e-9 of the input work (module docstring).
    ss = _steady(amp, freq, c)
    assert ss.success
    w_in, w_f, w_c = _works(ss)
    assert w_in > 0 and w_f > 0
    if c > 0:
        assert w_c > 0
    assert w_in == pytest.approx(w_f + w_c, rel=REL)


@pytest.mark.parametrize(
    "amp, freq, c",
    [(566e-6, 6.0, 0.0), (841e-6, 6.0, 0.0), (300e-6, 9.0, 0.0), (566e-6, 6.0, C10), (2e-3, 6.0, C10)],
)
def test_half_period_antisymmetry(amp, freq, c):
    # u(t + T/2) = -u(t) (and for u', F): the equation is odd under u -> -u,
    # t -> t + T/2 for a single harmonic. Absolute tolerance 1e-9 of the scale
    # (peak |u|, peak |u'|, mu_s N): converged fixed point to 1e-11.
    ss = _steady(amp, freq, c)
    assert ss.success
    T = ss.excitation_period
    t = ss.detail.t_section + np.linspace(0.0, 0.5 * T, 1001)[1:-1]
    a, b = ss.detail.trajectory.evaluate(t), ss.detail.trajectory.evaluate(t + 0.5 * T)
    assert np.max(np.abs(a.u + b.u)) <= REL * ss.peak_u
    vmax = np.max(np.abs(a.v))
    assert vmax > 0
    assert np.max(np.abs(a.v + b.v)) <= REL * vmax
    # F jumps at events: compare away from them
    ev = np.concatenate([ss.detail.trajectory.events.t, ss.detail.trajectory.events.t - 0.5 * T])
    far = np.min(np.abs(t[:, None] - ev[None, :]), axis=1) > 1e-9 * T if ev.size else np.ones(t.size, bool)
    assert np.max(np.abs(a.F[far] + b.F[far])) <= REL * Y25.static_friction


# --------------------------------------------------------------------------------
# the locked state (A <= 1) and the jump at breakaway
# --------------------------------------------------------------------------------
@pytest.mark.parametrize("A, freq", [(0.2, 6.0), (0.9, 6.0), (1.0 - 1e-9, 6.0), (0.999, 9.0), (0.5, 3.0)])
def test_locked_for_A_at_most_one(A, freq):
    # A <= 1: |M eta''| <= mu_s N at u = 0, so the suspension never slips: u = 0,
    # z'' = eta'', dQ = (M + m) eta''. Closed forms: peak |z''| = w^2 eta0,
    # rms = w^2 eta0/sqrt(2), peak dQ = (M + m) w^2 eta0. 1e-9: quadrature/peak search
    # are exact to rounding for a pure sinusoid.
    m = Y25
    amp = m.amplitude_for_ratio(A, freq)
    ss = _steady(amp, freq)
    assert ss.locked and ss.success
    assert ss.A == pytest.approx(A, rel=1e-12)
    assert ss.peak_u == 0.0
    assert ss.stick_fraction == 1.0
    acc = (2 * math.pi * freq) ** 2 * amp
    assert ss.peak_acc == pytest.approx(acc, rel=REL)
    assert ss.rms_acc == pytest.approx(acc / math.sqrt(2.0), rel=REL)
    assert ss.peak_dq == pytest.approx((m.M + m.m) * acc, rel=REL)
    assert ss.dq_over_q0 == pytest.approx((m.M + m.m) * acc / m.Q0, rel=REL)


def test_jump_just_above_breakaway():
    # mu_s > mu_k: once the static limit is exceeded the kinetic force is 310 N lower,
    # so the slip is finite even for A = 1 + 1e-9 (the response jumps at A = 1).
    # Measured: peak |u| = 19.99 um; assert > 10 um (an infinitesimal slip would fail).
    amp = Y25.amplitude_for_ratio(1.0 + 1e-9, 6.0)
    ss = _steady(amp, 6.0)
    assert ss.success and not ss.locked
    assert ss.stick_intervals_per_period == 2
    assert ss.peak_u > 10e-6


# --------------------------------------------------------------------------------
# stick-slip at 6 Hz, 566 um (the paper's Fig. 6)
# --------------------------------------------------------------------------------
def test_stick_slip_566um_two_stick_intervals_and_stick_law():
    m = Y25
    ss = _steady(566e-6, 6.0)
    T = ss.excitation_period
    assert ss.success and not ss.locked
    assert ss.A == pytest.approx(566e-6 / 563.4111e-6, rel=1e-6)  # eta0 / eta0(A = 1)
    assert ss.stick_intervals_per_period == 2
    assert 0.0 < ss.stick_fraction < 1.0
    iv = np.sort(ss.stick_intervals, axis=0) / ss.omega  # phases -> times (s)
    # the two stick intervals are half a period apart and equally long (antisymmetry)
    assert _circ(iv[1, 0] - iv[0, 0] - 0.5 * T, T) == pytest.approx(0.0, abs=REL * T)
    assert (iv[1, 1] - iv[1, 0]) == pytest.approx(iv[0, 1] - iv[0, 0], rel=1e-8)
    assert ss.stick_fraction == pytest.approx(float(np.sum(iv[:, 1] - iv[:, 0])) / T, rel=1e-12)
    # the stick law of the model docstring, on the dense output
    st = ss.detail.trajectory.sample(n=4001, include_events=False)
    h = m.k * st.u + m.M * st.eta_ddot
    stuck = st.phase == 0
    assert stuck.any() and (~stuck).any()
    # while stuck: u' = 0, F = -(k u + M eta''), |F| <= mu_s N (1e-9 relative rounding)
    assert np.all(st.v[stuck] == 0.0)
    np.testing.assert_allclose(st.F[stuck], -h[stuck], rtol=0, atol=1e-9 * m.static_friction)
    assert np.all(np.abs(st.F[stuck]) <= m.static_friction * (1 + 1e-12))
    # while slipping: F = mu_k N sign(u')
    slip = ~stuck
    np.testing.assert_array_equal(st.F[slip], m.kinetic_friction * st.phase[slip])
    assert np.all(np.sign(st.v[slip][st.v[slip] != 0]) == st.phase[slip][st.v[slip] != 0])
    # the energy balance closes here too (test_energy_balance); the orbit is not
    # the non-stop one: Den Hartog's reversal would need M w^2 U > mu_s N
    d = for_model(m, 566e-6, 6.0)
    assert d is None or d.reversal_hold_force < m.static_friction


@pytest.mark.parametrize("freq", [4.0, 6.0, 9.0, 12.0])
def test_no_stick_threshold_matches_den_hartog(freq):
    # Closed-form threshold eta0* (tests/den_hartog.py): 0.2 % below it the exact
    # motion sticks twice a period, 0.2 % above it never (measured: the switch is
    # sharp to 0.1 %).
    thr = _threshold(freq)
    below, above = _steady(thr * 0.998, freq), _steady(thr * 1.002, freq)
    assert below.success and above.success
    assert below.stick_intervals_per_period == 2
    assert above.stick_intervals_per_period == 0


# --------------------------------------------------------------------------------
# bad input and non-convergence
# --------------------------------------------------------------------------------
def test_flat_track_rejected_naming_track():
    with pytest.raises(hbfric.ValidationError) as e:
        steady_state(Y25, hbfric.Track.flat())
    assert e.value.field == "track" and "track" in str(e.value)


def test_non_integer_multiple_component_rejected_naming_freq():
    track = hbfric.Track((hbfric.Harmonic(500e-6, 6.0), hbfric.Harmonic(1e-6, 9.5)))
    with pytest.raises(hbfric.ValidationError) as e:
        steady_state(Y25, track)
    assert e.value.field == "freq_hz" and "freq_hz" in str(e.value)


def test_integer_multiple_component_accepted():
    # a second component at 3x the primary is periodic with the primary's period:
    # accepted, and the energy balance still closes (1e-9, module docstring).
    track = hbfric.Track((hbfric.Harmonic(900e-6, 6.0), hbfric.Harmonic(20e-6, 18.0)))
    ss = steady_state(Y25, track)
    assert ss.success
    assert ss.excitation_period == pytest.approx(1 / 6.0, rel=1e-15)
    wmax = 2 * math.pi * 18.0
    t0, T = ss.detail.t_section, ss.excitation_period
    w_in = _integrate(ss.detail.trajectory, lambda s: -Y25.M * s.eta_ddot * s.v, t0, t0 + T, wmax)
    w_f = _integrate(ss.detail.trajectory, lambda s: s.F * s.v, t0, t0 + T, wmax)
    assert w_in == pytest.approx(w_f, rel=REL)


def test_wrong_types_rejected():
    with pytest.raises(hbfric.ValidationError) as e:
        steady_state("y25-empty", hbfric.Track.harmonic(566e-6, 6.0))
    assert e.value.field == "model"
    with pytest.raises(hbfric.ValidationError) as e:
        steady_state(Y25, [566e-6, 6.0])
    assert e.value.field == "track"


@pytest.mark.parametrize(
    "kw, field",
    [({"n_harmonics": 0}, "n_harmonics"), ({"tol": 0.0}, "tol"), ({"tol": math.nan}, "tol"),
     ({"max_newton": 0}, "max_newton"), ({"run_in_periods": 1.5}, "run_in_periods")],
)
def test_bad_options_name_the_field(kw, field):
    with pytest.raises(hbfric.ValidationError) as e:
        SteadyOptions(**kw)
    assert e.value.field == field and field in str(e.value)


def test_non_convergence_is_reported():
    # An unreachable tolerance with one Newton step and a short run-in: the result must
    # say converged = False, with the residual reached above the tolerance.
    opts = SteadyOptions(tol=1e-300, max_newton=1, run_in_periods=4, max_run_in_periods=4)
    ss = steady_state(Y25, hbfric.Track.harmonic(566e-6, 6.0), opts)
    assert not ss.success
    assert not ss.residual <= opts.tol
    assert "not converged" in ss.message


def test_resonance_with_little_friction_is_not_a_steady_state():
    # At exact resonance with mu_k N < pi/4 P0 the non-stop amplitude is unbounded (Den
    # Hartog; tests/den_hartog.py): no finite periodic orbit exists, so a converged
    # answer would be wrong. Here mu_k N / P0 = 0.5 < pi/4.
    m = Y25
    w = m.omega0
    P0 = m.kinetic_friction / 0.5
    amp = P0 / (m.M * w * w)
    assert m.amplitude_ratio(amp, m.f0) > 1.0  # it does break away
    ss = steady_state(m, hbfric.Track.harmonic(amp, m.f0))
    assert not ss.success

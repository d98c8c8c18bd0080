"""Tests of the describing-function baseline (hbfric.describing, hbfric._generated.describing)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hbfric import describing as dfm
from hbfric.kernels import describing as gd
from hbfric.kernels import fourier as fo
from hbfric.errors import SolverError, ValidationError
from hbfric.model import Oscillator, Track, preset

Y25 = preset("y25-empty")


def test_equivalent_slip_damping():
    a, w, fk = 2e-3, 2 * math.pi * 6, Y25.kinetic_friction
    assert dfm.equivalent_slip_damping(a, w, fk) == pytest.approx(4 * fk / (math.pi * w * a), rel=1e-15)
    arr = dfm.equivalent_slip_damping(np.array([1e-3, 2e-3]), w, fk)
    np.testing.assert_allclose(arr, 4 * fk / (math.pi * w * np.array([1e-3, 2e-3])), rtol=1e-15)


@settings(max_examples=30, deadline=None)
@given(a=st.floats(0.05, 3.0), theta=st.floats(0.0, 3.1), alpha=st.floats(-2, 2), beta=st.floats(-2, 2),
       k=st.floats(0.1, 3.0), fk=st.floats(0.0, 1.0))
def test_stick_slip_first_harmonic_equals_fourier_of_the_waveform(a, theta, alpha, beta, k, fk):
    # the describing function's waveform as a piecewise force (derivation 1): one period
    bounds = [0.0, theta, math.pi, math.pi + theta, 2 * math.pi]
    levels = [-k * a, -fk, k * a, fk]
    stick = [True, False, True, False]
    _, Fc, Fs = fo.piecewise_coeffs([1], bounds, levels, stick, [1], [alpha], [beta])
    c1, s1 = gd.stick_slip_first_harmonic(a, theta, alpha, beta, k, fk)
    scale = k * a + fk + abs(alpha) + abs(beta)
    assert abs(c1 - Fc[0]) < 1e-13 * scale
    assert abs(s1 - Fs[0]) < 1e-13 * scale
    keq, ceq = dfm.stick_slip_components(a, theta, alpha, beta, k, fk, 1.7)
    assert keq == pytest.approx(c1 / a, rel=1e-13, abs=1e-13 * scale / a)
    assert ceq == pytest.approx(-s1 / (1.7 * a), rel=1e-13, abs=1e-13 * scale / a)


def test_stick_slip_reduces_to_slip_at_zero_stick():
    a, w, fk, k = 1e-3, 30.0, 1500.0, 8e5
    keq, ceq = dfm.stick_slip_components(a, 0.0, 123.0, -45.0, k, fk, w)
    assert abs(keq) < 1e-9
    assert ceq == pytest.approx(dfm.equivalent_slip_damping(a, w, fk), rel=1e-14)


def _balance_residuals(osc, p: dfm.DescribingPoint):
    """Residuals of the describing-function equations at a returned point (u frame)."""
    w = 2 * math.pi * p.freq_hz
    P = osc.M * w * w * p.amp_m
    al, be = P * math.sin(p.phase_rad), P * math.cos(p.phase_rad)
    a, th = p.amplitude_m, p.theta_rad
    c1, s1 = gd.stick_slip_first_harmonic(a, th, al, be, osc.k, osc.kinetic_friction)
    r1 = (osc.k - osc.M * w * w) * a + c1 - al
    r2 = -osc.c * w * a + s1 - be
    r3 = -osc.k * a + al * math.cos(th) + be * math.sin(th) + osc.static_friction
    return r1 / P, r2 / P, r3 / P


@pytest.mark.parametrize("c", [0.0, 5000.0])
def test_regimes_and_their_equations(c):
    osc = Y25.with_(c=c)
    locked = dfm.describing_response(osc, 6.0, 500e-6)
    assert locked.regime == "locked" and locked.amplitude_m == 0 and locked.stick_fraction == 1.0
    assert locked.A == pytest.approx(osc.amplitude_ratio(500e-6, 6.0))
    slip = dfm.describing_response(osc, 6.0, 2e-3)
    assert slip.regime == "slip" and slip.theta_rad == 0.0
    r1, r2, _ = _balance_residuals(osc, slip)
    assert abs(r1) < 1e-12 and abs(r2) < 1e-12
    w = 2 * math.pi * 6.0
    assert osc.M * w * w * slip.amplitude_m > osc.static_friction
    assert slip.c_eq == pytest.approx(dfm.equivalent_slip_damping(slip.amplitude_m, w, osc.kinetic_friction))
    ss = dfm.describing_response(osc, 6.0, 566e-6)
    assert ss.regime == "stick-slip" and 0 < ss.theta_rad < math.pi and ss.consistent
    for r in _balance_residuals(osc, ss):
        assert abs(r) < 1e-10


def test_slip_and_stick_slip_meet_at_the_boundary():
    osc = Y25
    f = 6.0
    w = 2 * math.pi * f
    fs, fk = osc.static_friction, osc.kinetic_friction
    K = osc.k - osc.M * w * w
    ab = fs / (osc.M * w * w)  # boundary amplitude: M w^2 a = mu_s N
    Pb = math.hypot(K * ab, 4 * fk / math.pi)
    eta_b = Pb / (osc.M * w * w)
    above = dfm.describing_response(osc, f, eta_b * (1 + 1e-9))
    below = dfm.describing_response(osc, f, eta_b * (1 - 1e-9))
    assert above.regime == "slip" and below.regime == "stick-slip"
    assert above.amplitude_m == pytest.approx(ab, rel=1e-6)
    assert below.amplitude_m == pytest.approx(ab, rel=1e-6)
    assert below.theta_rad < 1e-4
    br = dfm.stick_slip_branch(osc, f, 1e-12)
    assert float(br["P"]) == pytest.approx(Pb, rel=1e-9)


def test_curve_over_amplitude_is_ordered():
    amps = np.linspace(400e-6, 2.5e-3, 40)
    cur = dfm.describing_curve(Y25, 6.0, amps)
    order = {"locked": 0, "stick-slip": 1, "slip": 2}
    codes = [order[r] for r in cur["regime"]]
    assert codes == sorted(codes) and set(codes) == {0, 1, 2}
    a = cur["amplitude_m"]
    assert np.all(np.diff(a) >= 0)
    ssf = cur["stick_fraction"][np.array(codes) == 1]
    assert np.all(np.diff(ssf) <= 0)
    for key in ("freq_hz", "amp_m", "A", "phase_rad", "theta_rad", "k_eq", "c_eq", "consistent"):
        assert cur[key].shape == amps.shape
    grid = dfm.describing_curve(Y25, np.array([[6.0], [9.0]]), amps[None, :6])
    assert grid["amplitude_m"].shape == (2, 6)


def test_slip_amplitude_closed_form():
    w, P = 2 * math.pi * 7, 5000.0
    osc = Y25.with_(c=3000.0)
    a = float(gd.slip_amplitude(P, osc.M, osc.c, osc.k, w, osc.kinetic_friction))
    K, C, f = osc.k - osc.M * w * w, osc.c * w, 4 * osc.kinetic_friction / math.pi
    assert (K * a) ** 2 + (C * a + f) ** 2 == pytest.approx(P * P, rel=1e-13)


def test_generated_describing_functions_take_casadi_symbols():
    ca = pytest.importorskip("casadi")
    P = ca.SX.sym("P")
    th = ca.SX.sym("th")
    f = ca.Function("f", [P, th], [gd.slip_amplitude(P, 2325.0, 0.0, 830e3, 37.7, 1551.0),
                                   *gd.stick_slip_branch(th, 2325.0, 0.0, 830e3, 37.7, 1551.0, 1861.0)])
    got = [float(v) for v in f(4000.0, 0.8)]
    ref = [float(gd.slip_amplitude(4000.0, 2325.0, 0.0, 830e3, 37.7, 1551.0)),
           *[float(v) for v in gd.stick_slip_branch(0.8, 2325.0, 0.0, 830e3, 37.7, 1551.0, 1861.0)]]
    np.testing.assert_allclose(got, ref, rtol=1e-13)


def test_describing_function_is_the_classical_approximation_of_the_exact_steady_state():
    # the baseline the multi-harmonic balance must beat: in pure sliding at 6 Hz, 2 mm the
    # describing function is within a few per cent of the exact first harmonic (measured
    # +1.8 %); in stick-slip it is far off (6 Hz, 566 um: a factor of about 3.5)
    steady = pytest.importorskip("hbfric.steady")
    ex = steady.steady_state(Y25, Track.harmonic(2e-3, 6.0))
    df = dfm.describing_response(Y25, 6.0, 2e-3)
    assert df.amplitude_m / ex.u1_amplitude - 1 == pytest.approx(0.018, abs=0.005)


def test_exact_resonance_without_damping_is_unbounded_and_damping_bounds_it():
    w0 = Y25.omega0
    P = 1.2 * 4 * Y25.kinetic_friction / math.pi
    eta0 = P / (Y25.M * w0 * w0)
    with pytest.raises(SolverError) as info:
        dfm.describing_response(Y25, Y25.f0, eta0)
    assert info.value.reason == "unbounded"
    assert info.value.reached.regime == "unbounded" and math.isinf(info.value.reached.amplitude_m)
    marked = dfm.describing_curve(Y25, [Y25.f0, 6.0], eta0)
    assert list(marked["regime"]) == ["unbounded", "slip"]
    d = dfm.describing_response(Y25.with_(c=2000.0), Y25.f0, eta0)
    assert d.regime == "slip"
    # at resonance K = 0: c omega a + 4 fk / pi = P
    assert d.amplitude_m == pytest.approx((P - 4 * Y25.kinetic_friction / math.pi) / (2000.0 * w0), rel=1e-12)
    # a frequency sweep through resonance runs without errors or warnings
    cur = dfm.describing_curve(Y25, np.linspace(0.5, 15.0, 30), 2e-3)
    assert set(cur["regime"]) <= {"locked", "stick-slip", "slip"}


def test_bad_inputs():
    with pytest.raises(ValidationError):
        dfm.describing_response(Y25, 0.0, 1e-3)
    with pytest.raises(ValidationError):
        dfm.describing_response(Y25, 6.0, -1e-3)
    with pytest.raises(ValidationError):
        dfm.describing_response("y25", 6.0, 1e-3)
    with pytest.raises(ValidationError):
        dfm.stick_slip_branch(Y25, float("nan"), 0.5)
    assert isinstance(Y25, Oscillator)

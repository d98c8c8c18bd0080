"""Tests of hbfric.profiles: periodic track profiles in space and their time signals.

References, independent of the closed forms under test:
- the profiles evaluated directly (the dip formula, numpy's interpolant);
- Fourier coefficients by adaptive quadrature (scipy ``quad``) of those direct forms;
- the rigorous truncation bound checked against the measured error (never exceeded)
  and, for the VEE dip, against the exact error at the joint (all ``A_k < 0``, so the
  error at ``s = 0`` is exactly ``sum_{k > n} |A_k|``: the bound must lie within 30 %
  of it, the share of the tail beyond ``8 n`` that the bound replaces by ``T(8 n)``).
"""

from __future__ import annotations

import math
import runpy
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from hbfric.errors import ValidationError
from hbfric.model import Track
from hbfric.profiles import (CsvProfile, DipShape, MAX_HARMONICS, RailJoints, Sinusoid, kmh_to_m_s,
                             m_s_to_kmh)

ROOT = Path(__file__).resolve().parents[1]


def _quad_coefficient(height, L, k, points=()):
    """``(A_k, B_k)`` of ``height`` over one period by quadrature (k = 0: the mean)."""
    q = 2.0 * math.pi * k / L
    kw = dict(limit=400, epsabs=1e-16, epsrel=1e-13, points=list(points) or None)
    if k == 0:
        return quad(lambda s: float(height(s)), -L / 2, L / 2, **kw)[0] / L, 0.0
    A = 2.0 / L * quad(lambda s: float(height(s)) * math.cos(q * s), -L / 2, L / 2, **kw)[0]
    B = 2.0 / L * quad(lambda s: float(height(s)) * math.sin(q * s), -L / 2, L / 2, **kw)[0]
    return A, B


# ------------------------------------------------------------------------------ speed
def test_speed_conversions():
    assert kmh_to_m_s(72.0) == 20.0
    assert m_s_to_kmh(20.0) == 72.0
    with pytest.raises(ValidationError, match="speed_kmh"):
        kmh_to_m_s("fast")


# --------------------------------------------------------------------------- sinusoid
def test_sinusoid_gives_exactly_the_harmonic_track():
    p = Sinusoid(566e-6, 1.8)
    V = 20.0
    assert p.track(V) == Track.harmonic(566e-6, V / 1.8)
    assert p.fundamental_hz(V) == V / 1.8
    assert p.series().error_bound_m == 0.0 and p.series().n_harmonics == 1


def test_sinusoid_delay_is_a_phase_lag():
    p = Sinusoid(1e-3, 2.5)
    V, tau = 30.0, 0.0123
    tr = p.track(V, delay_s=tau)
    t = np.linspace(0.0, 1.0, 1001)
    np.testing.assert_allclose(tr.eta(t), p.height(V * (t - tau)), rtol=0, atol=1e-15)


# ------------------------------------------------------------------------ rail joints
@pytest.mark.parametrize("shape", list(DipShape))
@pytest.mark.parametrize("L, l", [(25.0, 0.5), (18.0, 1.3), (25.0, 25.0)])
def test_rail_joint_coefficients_against_quadrature(shape, L, l):
    p = RailJoints(L, 2e-3, l, shape)
    A, B = p.coefficients(60)
    assert np.all(B == 0.0)
    kinks = (-l / 2, 0.0, l / 2)
    assert p.mean_m == pytest.approx(_quad_coefficient(p.height, L, 0, kinks)[0], rel=1e-12, abs=1e-18)
    # k = 50 at L = 25, l = 0.5 is the removable singularity r = k l / L = 1 of COSINE
    for k in (1, 2, 7, 49, 50, 51, 60):
        Aq, Bq = _quad_coefficient(p.height, L, k, kinks)
        assert A[k - 1] == pytest.approx(Aq, abs=1e-12 * p.depth_m * l / L)
        assert abs(Bq) < 1e-13 * p.depth_m


@pytest.mark.parametrize("shape, tols", [(DipShape.COSINE, (2e-5, 4e-6)), (DipShape.VEE, (4e-5, 2e-5))])
def test_rail_joint_series_within_its_bound(shape, tols):
    p = RailJoints(25.0, 2e-3, 0.5, shape)
    # dense near the dip, where the error lives, plus one whole period and the next
    s = np.concatenate([np.linspace(-0.3, 0.3, 6001), np.linspace(-12.5, 37.5, 2001)])
    for tol in tols:
        ser = p.series(tol_m=tol)
        err = np.max(np.abs(ser.height(s) - p.height(s)))
        assert ser.error_bound_m <= tol
        assert err <= ser.error_bound_m
        # the order is the smallest the bound allows
        assert p.error_bound_m(ser.n_harmonics - 1) > tol
        # the bound is not vacuous: measured 0.60-0.64 (COSINE), 0.89 (VEE) of it
        assert err >= 0.5 * ser.error_bound_m


def test_vee_bound_against_the_exact_error_at_the_joint():
    p = RailJoints(25.0, 3e-3, 0.5, DipShape.VEE)
    for n in (100, 400, 1000):
        ser = p.series(n_harmonics=n)
        exact = abs(float(ser.height(0.0)) - float(p.height(0.0)))
        A, _ = p._coefficients(100 * n)
        partial = np.sum(np.abs(A[n:]))
        assert partial <= exact * (1 + 1e-12) <= partial + p._tail_bound(100 * n)
        assert exact <= ser.error_bound_m <= 1.3 * exact


@pytest.mark.parametrize("shape", list(DipShape))
def test_rail_joint_tail_bound_covers_the_tail(shape):
    p = RailJoints(18.0, 1e-3, 0.7, shape)
    A, _ = p._coefficients(400000)  # beyond the public MAX_HARMONICS
    tail = np.abs(A)[::-1].cumsum()[::-1]  # tail[K] = sum_{k > K} |A_k| (to 400000)
    for K in (26, 30, 100, 1000, 20000):
        assert tail[K] <= p._tail_bound(K)
    # tight to the mean of |sin(pi r)| (COSINE, pi/2) or of sin^2 (VEE, 2): measured at
    # K = 1000 bound / tail = 1.578 (COSINE), 2.001 (VEE)
    assert p._tail_bound(1000) <= {DipShape.COSINE: 1.6, DipShape.VEE: 2.05}[shape] * tail[1000]


def test_rail_joint_profile_shape_and_periodicity():
    p = RailJoints(25.0, 2e-3, 0.5)
    assert p.shape is DipShape.COSINE
    assert p.height(0.0) == -2e-3 and p.height(25.0) == -2e-3 and p.height(-50.0) == -2e-3
    assert p.height(0.25) == 0.0 and p.height(12.5) == 0.0
    assert p.height(0.125) == pytest.approx(-1e-3, rel=1e-12)
    assert RailJoints(25.0, 2e-3, 0.5, "vee").height(0.125) == pytest.approx(-1e-3, rel=1e-12)
    ser = p.series(tol_m=1e-5)
    s = np.linspace(-1, 1, 101)
    np.testing.assert_allclose(ser.height(s + 25.0), ser.height(s), rtol=0, atol=1e-15)
    np.testing.assert_allclose(ser.height(s - 75.0), ser.height(s), rtol=0, atol=1e-15)


def test_rail_joint_track_is_the_series_in_time():
    p = RailJoints(25.0, 2e-3, 0.5)
    V, tau = kmh_to_m_s(80.0), 10.8 / kmh_to_m_s(80.0)  # the last axle of the wagon
    ser = p.series(tol_m=2e-5)
    tr = ser.track(V, delay_s=tau)
    assert tr == p.track(V, delay_s=tau, tol_m=2e-5)
    assert [c.freq_hz for c in tr.components[:3]] == [V / 25.0, 2 * V / 25.0, 3 * V / 25.0]
    assert tr.primary.freq_hz == p.fundamental_hz(V)
    t = np.linspace(0.0, 2.5, 2001)
    np.testing.assert_allclose(tr.eta(t), ser.height(V * (t - tau)) - ser.mean_m, rtol=0, atol=1e-15)
    # periodic in time with L / V
    np.testing.assert_allclose(tr.eta(t + 25.0 / V), tr.eta(t), rtol=0, atol=1e-15)


def test_peak_acceleration_of_a_wheel_that_follows_the_profile():
    V = kmh_to_m_s(80.0)
    p = RailJoints(25.0, 2e-3, 0.5)
    s = np.linspace(-0.3, 0.3, 60001)
    h = s[1] - s[0]
    curv = np.diff(p.height(s), 2) / h**2  # second differences of the dip itself
    assert p.peak_acceleration_m_s2(V) == pytest.approx(V * V * np.max(np.abs(curv)), rel=1e-6)
    assert p.peak_acceleration_m_s2(V) == pytest.approx(78.0, abs=0.1)  # 1300 kg x 78 m/s^2 = 1.8 Q0
    assert RailJoints(25.0, 2e-3, 0.5, "vee").peak_acceleration_m_s2(V) == math.inf
    assert Sinusoid(1e-3, 2.0).peak_acceleration_m_s2(2.0) == pytest.approx(1e-3 * (2 * math.pi) ** 2)
    assert CsvProfile((0.0, 1.0, 2.0), (0.0, 1e-3, 0.0)).peak_acceleration_m_s2(1.0) == math.inf


def test_default_tolerance_is_one_percent_of_the_depth():
    p = RailJoints(25.0, 2e-3, 0.5)
    ser = p.series()
    assert ser.error_bound_m <= 2e-5 < p.error_bound_m(ser.n_harmonics - 1)
    assert RailJoints(25.0, 0.0, 0.5).track(20.0).is_flat


@pytest.mark.parametrize("kwargs, field", [
    (dict(rail_length_m=0.0, depth_m=1e-3, dip_length_m=0.5), "rail_length_m"),
    (dict(rail_length_m=25.0, depth_m=-1e-3, dip_length_m=0.5), "depth_m"),
    (dict(rail_length_m=25.0, depth_m=1e-3, dip_length_m=26.0), "dip_length_m"),
    (dict(rail_length_m=25.0, depth_m=1e-3, dip_length_m=0.5, shape="square"), "shape"),
    (dict(rail_length_m=25.0, depth_m=math.nan, dip_length_m=0.5), "depth_m"),
])
def test_rail_joint_validation(kwargs, field):
    with pytest.raises(ValidationError) as e:
        RailJoints(**kwargs)
    assert e.value.field == field and "\n" not in str(e.value)


def test_truncation_validation():
    p = RailJoints(25.0, 2e-3, 0.5, "vee")
    with pytest.raises(ValidationError, match="^tol_m"):
        p.series(tol_m=1e-9)  # would need more than MAX_HARMONICS
    with pytest.raises(ValidationError, match="^n_harmonics"):
        p.series(tol_m=1e-5, n_harmonics=10)
    with pytest.raises(ValidationError, match="^n_harmonics"):
        p.series(n_harmonics=MAX_HARMONICS + 1)
    with pytest.raises(ValidationError, match="^speed_m_s"):
        p.track(0.0)
    with pytest.raises(ValidationError, match="^delay_s"):
        p.track(10.0, delay_s=math.inf)


# -------------------------------------------------------------------------------- CSV
def _csv_points():
    s = np.array([0.0, 1.0, 2.5, 3.0, 6.0, 8.0])
    z = np.array([0.0, -1e-3, 0.5e-3, 2e-3, -0.7e-3, 0.0])
    return s, z


def test_csv_coefficients_against_quadrature_of_the_interpolant():
    s, z = _csv_points()
    for p in (CsvProfile(s, z), CsvProfile(s[:-1] + 3.0, z[:-1], period_m=8.0)):
        L = p.period_m
        assert L == 8.0
        def interp(x, p=p):  # numpy's interpolant, periodic, independent of the class
            ks = np.append(np.asarray(p.positions_m), p.positions_m[0] + L)[: len(s)]
            kz = np.append(np.asarray(p.heights_m), p.heights_m[0])[: len(s)]
            u = ks[0] + np.mod(x - ks[0], L)
            return np.interp(u, ks, kz)
        kinks = [((x - L / 2) % L) - L / 2 for x in p.positions_m]
        A, B = p.coefficients(40)
        assert p.mean_m == pytest.approx(_quad_coefficient(interp, L, 0, kinks)[0], abs=1e-16)
        for k in (1, 2, 5, 17, 40):
            Aq, Bq = _quad_coefficient(interp, L, k, kinks)
            assert A[k - 1] == pytest.approx(Aq, abs=1e-15)
            assert B[k - 1] == pytest.approx(Bq, abs=1e-15)


def test_csv_series_within_its_bound_and_periodic():
    s, z = _csv_points()
    p = CsvProfile(s, z)
    x = np.concatenate([np.linspace(-8.0, 16.0, 2401), s + 1e-9, s - 1e-9])
    np.testing.assert_allclose(p.height(x + 8.0), p.height(x), rtol=0, atol=1e-18)
    np.testing.assert_allclose(p.height(s), z, rtol=0, atol=0)
    for tol in (3e-5, 3e-6):
        ser = p.series(tol_m=tol)
        err = np.max(np.abs(ser.height(x) - p.height(x)))
        assert err <= ser.error_bound_m <= tol
        assert p.error_bound_m(ser.n_harmonics - 1) > tol


def test_csv_of_a_sampled_dip_converges_to_the_dip():
    # the interpolant of the COSINE dip sampled every h: coefficients O(h^2) close
    dip = RailJoints(25.0, 2e-3, 0.5)
    errs = []
    for n in (200, 400):
        x = np.concatenate([np.linspace(-0.25, 0.25, n + 1), [12.5]])
        x = np.concatenate([[-12.5], x])
        p = CsvProfile(x, dip.height(x))
        A, B = p.coefficients(20)
        errs.append(np.max(np.abs(A - dip.coefficients(20)[0])) + np.max(np.abs(B)))
    assert errs[1] < 0.3 * errs[0] and errs[1] < 1e-9


def test_csv_read(tmp_path):
    f = tmp_path / "profile.csv"
    f.write_text("# measured\nposition_m,height_m\n0,0\n1.0,-0.001\n2.0,0.0005\n4,0\n")
    p = CsvProfile.read(f)
    assert p.positions_m == (0.0, 1.0, 2.0, 4.0) and p.period_m == 4.0
    bad = tmp_path / "bad.csv"
    bad.write_text("0,0\n1,x\n2,0\n")
    with pytest.raises(ValidationError, match="bad.csv row 2"):
        CsvProfile.read(bad)
    with pytest.raises(ValidationError, match="^profile"):
        CsvProfile.read(tmp_path / "missing.csv")


@pytest.mark.parametrize("args, field", [
    (((0.0, 1.0, 1.0, 2.0), (0.0, 1e-3, 0.0, 0.0)), "positions_m"),
    (((0.0, 1.0, 2.0), (0.0, 1e-3, 1e-4)), "heights_m"),
    (((0.0, 1.0, 2.0), (0.0, 1e-3)), "heights_m"),
    (((0.0,), (0.0,)), "positions_m"),
    (((0.0, 1.0, 2.0), (0.0, 1e-3, 1e-4), 2.0), "period_m"),
])
def test_csv_validation(args, field):
    with pytest.raises(ValidationError) as e:
        CsvProfile(*args)
    assert e.value.field == field and "\n" not in str(e.value)


# ------------------------------------------------------------------------ derivation
@pytest.mark.slow
def test_derivation_script_passes_its_self_checks():
    pytest.importorskip("sympy")
    runpy.run_path(str(ROOT / "derivations" / "rail_joints.py"), run_name="__main__")

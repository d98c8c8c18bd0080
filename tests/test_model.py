"""Tests of the model inputs (:mod:`hbfric.model`): validation and derived constants.

Every invalid input must raise :class:`hbfric.ValidationError` whose ``field`` and
message name the offending field (model docstrings). The derived constants of the
``y25-empty`` preset are checked against the reading notes' numbers, each to half a
unit of the last digit given there.
"""

from __future__ import annotations

import math

import pytest

import hbfric
from hbfric import Harmonic, Oscillator, Track, ValidationError

GOOD = dict(M=2325.0, m=650.0, k=830e3, mu_s=0.204, mu_k=0.17, N=9126.0)


def _raises_naming(field, fn, *args, **kw):
    with pytest.raises(ValidationError) as e:
        fn(*args, **kw)
    assert isinstance(e.value, hbfric.HbfricError)
    assert e.value.field == field
    assert str(e.value).startswith(field), str(e.value)
    return e.value


# --------------------------------------------------------------------------------
# Oscillator
# --------------------------------------------------------------------------------
BAD_VALUES = [0.0, -1.0, math.nan, math.inf, -math.inf, "abc", None]


@pytest.mark.parametrize("field", ["M", "m", "k", "mu_s", "mu_k", "N", "g"])
@pytest.mark.parametrize("value", BAD_VALUES)
def test_positive_fields_reject_non_positive_and_non_finite(field, value):
    # (mu_k is checked for > 0 itself, before the rule mu_s >= mu_k)
    _raises_naming(field, Oscillator, **dict(GOOD, **{field: value}))


@pytest.mark.parametrize("value", [-1e-9, -5.0, math.nan, math.inf, "x"])
def test_damping_rejects_negative_and_non_finite(value):
    _raises_naming("c", Oscillator, **GOOD, c=value)


def test_damping_zero_is_allowed_and_critical_rejected():
    assert Oscillator(**GOOD, c=0.0).c == 0.0
    c_crit = 2.0 * math.sqrt(GOOD["k"] * GOOD["M"])
    assert Oscillator(**GOOD, c=0.999 * c_crit).damping_ratio == pytest.approx(0.999, rel=1e-12)
    err = _raises_naming("c", Oscillator, **GOOD, c=c_crit)
    assert "critical" in err.rule


def test_mu_s_below_mu_k_rejected_naming_mu_s():
    err = _raises_naming("mu_s", Oscillator, **dict(GOOD, mu_s=0.16, mu_k=0.17))
    assert "mu_k" in err.rule


def test_mu_s_equal_mu_k_allowed():
    o = Oscillator(**dict(GOOD, mu_s=0.17, mu_k=0.17))
    assert o.lock_zone == o.kinetic_offset


def test_oscillator_is_frozen_and_with_revalidates():
    o = hbfric.preset("y25-empty")
    with pytest.raises(Exception):
        o.M = 1.0  # frozen dataclass
    assert o.with_(c=100.0).c == 100.0 and o.c == 0.0
    _raises_naming("k", o.with_, k=-1.0)
    _raises_naming("mu_s", o.with_, mu_s=0.1)
    _raises_naming("bogus", o.with_, bogus=1.0)


def test_integers_are_stored_as_floats():
    o = Oscillator(M=2325, m=650, k=830000, mu_s=0.204, mu_k=0.17, N=9126)
    assert isinstance(o.M, float) and o.M == 2325.0


def test_amplitude_helpers_validate():
    o = hbfric.preset("y25-empty")
    _raises_naming("freq_hz", o.amplitude_ratio, 1e-3, 0.0)
    _raises_naming("freq_hz", o.amplitude_ratio, 1e-3, -6.0)
    _raises_naming("amp_m", o.amplitude_ratio, -1e-3, 6.0)
    _raises_naming("amp_m", o.amplitude_ratio, math.nan, 6.0)
    _raises_naming("A", o.amplitude_for_ratio, -1.0, 6.0)
    _raises_naming("freq_hz", o.amplitude_for_ratio, 1.0, 0.0)


# --------------------------------------------------------------------------------
# Harmonic and Track
# --------------------------------------------------------------------------------
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, math.inf, "6 Hz"])
def test_harmonic_frequency_must_be_positive_finite(value):
    _raises_naming("freq_hz", Harmonic, 1e-3, value)


@pytest.mark.parametrize("value", [-1e-6, math.nan, math.inf])
def test_harmonic_amplitude_must_be_nonnegative_finite(value):
    _raises_naming("amp_m", Harmonic, value, 6.0)


@pytest.mark.parametrize("value", [math.nan, math.inf])
def test_harmonic_phase_must_be_finite(value):
    _raises_naming("phase_rad", Harmonic, 1e-3, 6.0, value)


def test_track_components_must_be_harmonics():
    _raises_naming("components[1]", Track, (Harmonic(1e-3, 6.0), (1e-3, 9.0)))


def test_track_harmonic_pairs_must_come_together():
    _raises_naming("freq", Track.harmonic, 1e-3, None)
    _raises_naming("amp", Track.harmonic, None, 6.0)
    _raises_naming("dither_freq", Track.harmonic, dither_amp_m=1e-6)
    _raises_naming("dither_amp", Track.harmonic, dither_freq_hz=90.0)
    _raises_naming("freq_hz", Track.harmonic, 1e-3, 0.0)
    _raises_naming("amp_m", Track.harmonic, -1e-3, 6.0)
    _raises_naming("freq_hz", Track.harmonic, 1e-3, 6.0, dither_amp_m=1e-6, dither_freq_hz=0.0)


def test_track_eta_and_derivatives():
    # eta = a sin(w t + p): the derivatives in closed form (1e-12: rounding only)
    tr = Track((Harmonic(2e-3, 6.0, 0.3), Harmonic(1e-5, 90.0)))
    t = 0.0123
    w1, w2 = 2 * math.pi * 6.0, 2 * math.pi * 90.0
    eta = 2e-3 * math.sin(w1 * t + 0.3) + 1e-5 * math.sin(w2 * t)
    edd = -2e-3 * w1**2 * math.sin(w1 * t + 0.3) - 1e-5 * w2**2 * math.sin(w2 * t)
    assert float(tr.eta(t)) == pytest.approx(eta, rel=1e-12)
    assert float(tr.eta_ddot(t)) == pytest.approx(edd, rel=1e-12)
    assert tr.max_inertia_force(2325.0) == pytest.approx(2325.0 * (2e-3 * w1**2 + 1e-5 * w2**2), rel=1e-14)
    assert Track.flat().is_flat and Track.flat().primary is None
    assert Track.harmonic(0.0, 6.0).is_flat  # a zero-amplitude component carries nothing


# --------------------------------------------------------------------------------
# presets and derived constants
# --------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["y25", "Y25-EMPTY", "", "y25-loaded"])
def test_unknown_preset_rejected_naming_preset(name):
    err = _raises_naming("preset", hbfric.preset, name)
    assert "y25-empty" in err.rule  # lists the known ones


def test_preset_names():
    assert "y25-empty" in list(hbfric.preset_names())


def test_y25_empty_parameters():
    o = hbfric.preset("y25-empty")
    assert (o.M, o.m, o.k, o.mu_s, o.mu_k, o.N, o.c) == (2325.0, 650.0, 830e3, 0.204, 0.17, 9126.0, 0.0)
    assert o.name == "y25-empty"


def test_y25_empty_derived_constants_match_reading_notes():
    o = hbfric.preset("y25-empty")
    # each to half a unit of the last digit given in the reading notes
    assert o.omega0 == pytest.approx(18.894, abs=5e-4)  # rad/s
    assert o.f0 == pytest.approx(3.007, abs=5e-4)  # Hz
    assert o.lock_zone == pytest.approx(2.2430e-3, abs=5e-8)  # m (2.2430 mm)
    assert o.kinetic_offset == pytest.approx(1.8692e-3, abs=5e-8)  # m (1.8692 mm)
    assert o.Q0 == pytest.approx(29.2e3, abs=50.0)  # N (29.2 kN)
    assert o.static_friction == pytest.approx(0.204 * 9126.0, rel=1e-15)
    assert o.kinetic_friction == pytest.approx(0.17 * 9126.0, rel=1e-15)
    # A = 1 (breakaway) amplitudes: 563.4 um at 6 Hz, 250.4 um at 9 Hz
    assert o.amplitude_for_ratio(1.0, 6.0) == pytest.approx(563.4e-6, abs=0.05e-6)
    assert o.amplitude_for_ratio(1.0, 9.0) == pytest.approx(250.4e-6, abs=0.05e-6)
    # A is the inertial forcing over static friction, and the two helpers invert
    # each other (1e-14: rounding of a product and a quotient)
    assert o.amplitude_ratio(563.4e-6, 6.0) == pytest.approx(1.0, abs=1e-4)
    for A, f in ((0.5, 6.0), (2.7, 9.0), (1.0, 3.0)):
        assert o.amplitude_ratio(o.amplitude_for_ratio(A, f), f) == pytest.approx(A, rel=1e-14)
    # Fig. 8's definition A = eta0 / (z_l (omega0/omega)^2) is the same number
    eta0, f = 700e-6, 6.0
    w = 2 * math.pi * f
    assert o.amplitude_ratio(eta0, f) == pytest.approx(eta0 / (o.lock_zone * (o.omega0 / w) ** 2), rel=1e-13)


def test_free_decay_numbers_of_the_notes():
    # 14 z_l minus 8 half periods of 2 du ends inside the lock zone, 7 do not
    o = hbfric.preset("y25-empty")
    u0 = 14 * o.lock_zone
    assert abs(u0 - 16 * o.kinetic_offset) < o.lock_zone
    assert abs(u0 - 14 * o.kinetic_offset) > o.lock_zone


# --------------------------------------------------------------------------------
# hardening: every bad value is a ValidationError naming the field
# --------------------------------------------------------------------------------
import math as _math  # noqa: E402

from hbfric.errors import ValidationError as _VE  # noqa: E402
from hbfric.model import Harmonic as _Harmonic, Track as _Track, preset as _preset  # noqa: E402

_Y25 = dict(M=2325.0, m=650.0, k=830e3, mu_s=0.204, mu_k=0.17, N=9126.0)


@pytest.mark.parametrize("field, value", [
    ("M", 10**400), ("M", True), ("M", "5"), ("M", None), ("M", 1e-308), ("k", 1e308), ("N", 1e308),
    ("m", 1e308), ("mu_s", 1e308), ("g", _math.inf), ("c", 10**400),
])
def test_oscillator_rejects_out_of_range_and_non_numbers(field, value):
    with pytest.raises(_VE) as e:
        Oscillator(**dict(_Y25, **{field: value}))
    assert e.value.field == field


def test_oscillator_derived_scales_are_bounded():
    # omega0 = sqrt(k/M) = 1e10 rad/s: outside the solved range, named by k
    with pytest.raises(_VE) as e:
        Oscillator(**dict(_Y25, M=1.0, k=1e20))
    assert e.value.field == "k" and "omega0" in str(e.value)
    # z_l = mu_s N / k = 2e-14 m
    with pytest.raises(_VE) as e:
        Oscillator(**dict(_Y25, N=1e-7))
    assert e.value.field == "N" and "z_l" in str(e.value)


def test_harmonic_track_preset_reject_wrong_types():
    with pytest.raises(_VE) as e:
        _Harmonic(10**400, 6)
    assert e.value.field == "amp_m" and "digits" not in str(e.value) or len(str(e.value)) < 200
    with pytest.raises(_VE) as e:
        _Track(components=5)
    assert e.value.field == "components"
    with pytest.raises(_VE) as e:
        _preset(["y25-empty"])
    assert e.value.field == "preset"


def test_check_excitation_names_the_callers_fields():
    y = _preset("y25-empty")
    y.check_excitation(6.0, amp_m=566e-6)  # the paper's point is inside
    with pytest.raises(_VE) as e:
        y.check_excitation(1e-6, freq_name="--freq")
    assert e.value.field == "--freq" and "Omega" in str(e.value)
    with pytest.raises(_VE) as e:
        y.check_excitation(6.0, amp_m=0.6, amp_name="--amp")  # A = 1066 > 1000
    assert e.value.field == "--amp"
    with pytest.raises(_VE) as e:
        y.check_excitation(6.0, A=1e4, A_name="branch[0].A_to")
    assert e.value.field == "branch[0].A_to"


@pytest.mark.parametrize("make, field", [
    (lambda: __import__("hbfric.harmonic_balance", fromlist=["x"]).HBOptions(harmonics=_math.nan), "harmonics"),
    (lambda: __import__("hbfric.harmonic_balance", fromlist=["x"]).HBOptions(harmonics=_math.inf), "harmonics"),
    (lambda: __import__("hbfric.harmonic_balance", fromlist=["x"]).HBOptions(harmonics=None), "harmonics"),
    (lambda: __import__("hbfric.harmonic_balance", fromlist=["x"]).HBOptions(harmonics=1000), "harmonics"),
    (lambda: __import__("hbfric.harmonic_balance", fromlist=["x"]).HBOptions(tail="yes"), "tail"),
    (lambda: __import__("hbfric.timedomain", fromlist=["x"]).SteadyOptions(n_harmonics=_math.nan), "n_harmonics"),
    (lambda: __import__("hbfric.timedomain", fromlist=["x"]).SteadyOptions(tol="1"), "tol"),
    (lambda: __import__("hbfric.continuation", fromlist=["x"]).ContinuationOptions.from_flat(harmonics=_math.inf), "harmonics"),
    (lambda: __import__("hbfric.continuation", fromlist=["x"]).ContinuationOptions(max_points=_math.nan), "max_points"),
    (lambda: __import__("hbfric.harmonic_balance", fromlist=["x"]).DLFTOptions(harmonics=1000), "harmonics"),
])
def test_options_classes_raise_validation_error_naming_the_field(make, field):
    with pytest.raises(_VE) as e:
        make()
    assert e.value.field == field

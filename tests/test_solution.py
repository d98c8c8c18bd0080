"""The periodic-solution protocol (hbfric.solution) and the Fourier convention (hbfric.fourier)."""

import math

import numpy as np
import pytest

from hbfric import fourier
from hbfric.errors import ValidationError
from hbfric.solution import Event, EventKind, Phase, Topology


def test_real_layout_round_trip_and_meaning():
    rng = np.random.default_rng(1)
    X = rng.normal(size=6) + 1j * rng.normal(size=6)
    X[0] = X[0].real
    v = fourier.to_real(X)
    np.testing.assert_array_equal(fourier.from_real(v), X)
    # x = X0 + sum a_n cos + b_n sin, independently of the complex sum
    t = np.linspace(0.0, 1.0, 17)
    w = 2 * math.pi * 1.3
    direct = v[0] + sum(v[2 * n - 1] * np.cos(n * w * t) + v[2 * n] * np.sin(n * w * t) for n in range(1, 6))
    np.testing.assert_allclose(fourier.evaluate(X, w, t), direct, rtol=0, atol=1e-13)


def test_cos_sin_and_amplitude_lag_conventions():
    t = np.linspace(0.0, 2.0, 11)
    w = 3.0
    X = fourier.from_cos_sin(0.5, [1.0, -2.0], [0.25, 3.0])
    direct = 0.5 + np.cos(w * t) + 0.25 * np.sin(w * t) - 2 * np.cos(2 * w * t) + 3 * np.sin(2 * w * t)
    np.testing.assert_allclose(fourier.evaluate(X, w, t), direct, atol=1e-13)
    X1 = fourier.from_amplitude_lag(2.0, 0.7)
    np.testing.assert_allclose(fourier.evaluate([0.0, X1], w, t), 2.0 * np.cos(w * t - 0.7), atol=1e-13)
    amp, ph = fourier.amplitude_phase([0.0, X1])
    assert amp[1] == pytest.approx(2.0) and ph[1] == pytest.approx(-0.7)


def test_evaluate_derivative():
    X = np.array([0.3, 1 - 2j, 0.5j])
    w, t = 2.0, np.linspace(0, 3, 7)
    h = 1e-6
    fd = (fourier.evaluate(X, w, t + h) - fourier.evaluate(X, w, t - h)) / (2 * h)
    np.testing.assert_allclose(fourier.evaluate(X, w, t, derivative=1), fd, atol=1e-8)


def test_topology_from_phases():
    assert Topology.from_phases([1, -1]) == Topology.pure_slip()
    assert Topology.from_phases([1, 0, -1, 0]) == Topology.two_stick()
    assert Topology.from_phases([0, 0]).locked
    t = Topology.from_phases([1, 0, 1, -1])
    assert t.events == ((EventKind.STICK, 1), (EventKind.REVERSAL, -1), (EventKind.REVERSAL, 1))
    assert t.label == "stick-slip(1)"
    assert Topology.two_stick().symmetric and Topology.pure_slip().symmetric and not t.symmetric
    with pytest.raises(ValidationError):
        Topology.from_phases([1])


def test_topology_validation_and_string_kinds():
    assert Topology((("reversal", -1), ("reversal", 1))) == Topology.pure_slip()
    with pytest.raises(ValidationError, match="reversal must flip"):
        Topology((("reversal", 1), ("reversal", 1)))
    with pytest.raises(ValidationError, match="kind"):
        Topology((("breakaway", 1), ("stick", -1)))
    assert Phase(-1) is Phase.SLIP_NEGATIVE


def test_event_phase_wraps():
    e = Event(2 * math.pi + 0.5, "stick")
    assert e.phase == pytest.approx(0.5) and e.kind is EventKind.STICK
    assert e.time(2.0) == pytest.approx(0.25)

"""Tests of :mod:`hbfric.continuation.lenses` against closed forms: the track at
``lambda`` (``A`` and Hz written out by hand), the rates against central differences,
and the holding ratio (``A`` for one harmonic)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import hbfric
from hbfric.continuation.lenses import AmplitudeLens, FrequencyLens, holding_ratio, lock_end
from hbfric.model import Harmonic, Track

Y25 = hbfric.preset("y25-empty")
BASE = Track((Harmonic(1e-3, 6.0, 0.3), Harmonic(2e-4, 18.0, -1.1)))


def test_amplitude_lens_scales_every_component_with_A():
    lens = AmplitudeLens(Y25, BASE)
    A0 = Y25.amplitude_ratio(1e-3, 6.0)
    tr = lens.track(2.5)
    assert tr.primary.amp_m == pytest.approx(1e-3 * 2.5 / A0, rel=1e-15)
    assert tr.components[1].amp_m == pytest.approx(2e-4 * 2.5 / A0, rel=1e-15)
    assert [c.freq_hz for c in tr.components] == [6.0, 18.0]
    assert [c.phase_rad for c in tr.components] == [0.3, -1.1]
    assert lens.A(2.5) == 2.5 and lens.name == "A"
    assert lens.track(0.0).is_flat


def test_frequency_lens_keeps_the_orders_and_amplitudes():
    lens = FrequencyLens(Y25, BASE)
    tr = lens.track(4.0)
    assert [c.freq_hz for c in tr.components] == pytest.approx([4.0, 12.0], rel=1e-15)
    assert [c.amp_m for c in tr.components] == [1e-3, 2e-4]
    assert lens.A(4.0) == pytest.approx(Y25.M * (2 * math.pi * 4.0) ** 2 * 1e-3 / (Y25.mu_s * Y25.N), rel=1e-14)


@pytest.mark.parametrize("cls, lam", [(AmplitudeLens, 1.7), (FrequencyLens, 5.3)])
def test_rates_are_the_derivatives_of_the_track(cls, lam):
    """Linear in lambda: the central difference is exact up to rounding (1e-9 asserted)."""
    lens = cls(Y25, BASE)
    r = lens.rates(lam)
    h = 1e-5 * lam
    a, b = lens.track(lam - h), lens.track(lam + h)
    for i in range(2):
        da = (b.components[i].amp_m - a.components[i].amp_m) / (2 * h)
        df = (b.components[i].freq_hz - a.components[i].freq_hz) / (2 * h)
        assert r.amp_m[i] == pytest.approx(da, rel=1e-9, abs=1e-18)
        assert r.freq_hz[i] == pytest.approx(df, rel=1e-9, abs=1e-12)


def test_holding_ratio_and_the_end_of_the_locked_stretch():
    """One harmonic: max |M eta''| / (mu_s N) = A exactly, so the lock ends at A = 1;
    two harmonics: the sampled maximum against a dense sampling. A maximum between two of
    the 4096 samples is missed by at most g'' (dt/2)^2 / 2, relative (3 pi / 4096)^2 / 2
    = 2.6e-6 with the third harmonic (measured 1.8e-6); 5e-6 asserted, from below."""
    one = AmplitudeLens(Y25, Track.harmonic(Y25.amplitude_for_ratio(1.0, 6.0), 6.0))
    assert one.holding_ratio(1.0) == 1.0
    assert lock_end(one, 0.2, 3.0) == pytest.approx(1.0, abs=1e-14)
    t = np.linspace(0, 1 / 6.0, 200001)
    dense = float(np.max(np.abs(BASE.eta_ddot(t)))) * Y25.M / Y25.static_friction
    assert holding_ratio(Y25, BASE) == pytest.approx(dense, rel=5e-6)
    assert holding_ratio(Y25, BASE) <= dense
    fl = FrequencyLens(Y25, Track.harmonic(2e-3, 2.0))
    f_lock = lock_end(fl, 2.0, 6.0)
    # A(f) = 1: f = sqrt(mu_s N / (M eta0)) / (2 pi)
    assert f_lock == pytest.approx(math.sqrt(Y25.static_friction / (Y25.M * 2e-3)) / (2 * math.pi), rel=1e-12)


def test_a_flat_base_track_is_refused():
    with pytest.raises(hbfric.ValidationError):
        AmplitudeLens(Y25, Track.flat())

"""Tests of :mod:`hbfric.continuation.events`: the switch of a topology at an event,
and the location of a monitor's zero (the no-stick threshold) against Den Hartog."""

from __future__ import annotations

import numpy as np
import pytest

import hbfric
from hbfric.continuation import AmplitudeLens, EventHBProblem
from hbfric.continuation.events import locate_monitor, switch_event
from hbfric.continuation.options import DEFAULT_HB
from hbfric.harmonic_balance import Topology, guess_from_steady_state
from hbfric.harmonic_balance.events import REVERSAL, STICK_EVENT
from hbfric.timedomain import steady_state

from den_hartog import no_stick_threshold_amplitude

Y25 = hbfric.preset("y25-empty")


def test_switch_event_both_ways():
    two = Topology.two_stick()  # stick -> slip-, stick -> slip+
    z = np.array([1.0, 1.5, 0.3, 4.0, 4.6, -0.3])
    t, zz = switch_event(two, z, 1)
    assert t.events == ((STICK_EVENT, -1), (REVERSAL, 1))
    assert list(zz) == [1.0, 1.5, 0.3, 4.0]
    back, zb = switch_event(t, zz, 1, x_at=-0.25)
    assert back.events == two.events
    assert list(zb) == [1.0, 1.5, 0.3, 4.0, 4.0, -0.25]  # a zero-length stick at x_at
    # a stick inside a slip of one direction disappears altogether
    one_way = Topology(((STICK_EVENT, 1), (REVERSAL, -1), (STICK_EVENT, -1), (STICK_EVENT, 1)))
    t, zz = switch_event(one_way, np.arange(10.0), 2)
    assert t.events == ((STICK_EVENT, 1), (REVERSAL, -1), (STICK_EVENT, 1))
    assert list(zz) == [0, 1, 2, 3, 7, 8, 9]


def test_located_stick_length_zero_is_den_hartogs_threshold():
    """The stick-length monitor's zero between two stick-slip points at 6 Hz: the
    closed-form no-stick threshold (the tailed HB is exact at the located pure-slip
    point: 1e-9 relative)."""
    f = 6.0
    lens = AmplitudeLens(Y25, hbfric.Track.harmonic(Y25.amplitude_for_ratio(1.0, f), f))
    A_star = Y25.amplitude_ratio(no_stick_threshold_amplitude(Y25.M, Y25.k, Y25.mu_s, Y25.mu_k, Y25.N, f), f)
    ss = steady_state(Y25, lens.track(1.40))
    topo, z = guess_from_steady_state(ss)
    prob = EventHBProblem(Y25, lens, topo, DEFAULT_HB, 1.0)
    z0, ok = prob.correct(z, 1.40)
    assert ok
    z1, ok = prob.correct(z0, 1.45)  # still stick-slip just below A* = 1.4569
    assert ok
    m0, m1 = prob.monitors(z0, 1.40), prob.monitors(z1, 1.45)
    assert np.all(m0 > 0) and np.all(m1 > 0)
    # extrapolate past the threshold along the chord: the stick length changes sign
    z2 = z1 + (z1 - z0) * 0.4
    y0, y2 = np.concatenate([z0, [1.40]]), np.concatenate([z2, [1.47]])
    lam, zc = locate_monitor(prob, y0, y2, 0)
    assert lam == pytest.approx(A_star, rel=1e-9)
    assert abs(prob.monitors(zc, lam)[0]) < 1e-12

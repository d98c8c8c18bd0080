"""Tests of :mod:`hbfric.continuation.problem`: the event-HB problem's Jacobians
against central differences of its residual, the protocol, and the record as a
PeriodicSolution against the exact steady state."""

from __future__ import annotations

import numpy as np
import pytest

import hbfric
from hbfric.continuation import AmplitudeLens, ContinuationProblem, EventHBProblem, FrequencyLens
from hbfric.continuation.options import DEFAULT_HB
from hbfric.continuation.shooting import ShootingProblem
from hbfric.harmonic_balance import guess_from_steady_state
from hbfric.solution import Method, PeriodicSolution
from hbfric.timedomain import steady_state

Y25 = hbfric.preset("y25-empty")
BASE = hbfric.Track.harmonic(Y25.amplitude_for_ratio(1.3, 6.0), 6.0)


def _problem(lens_cls, lam):
    lens = lens_cls(Y25, BASE)
    ss = steady_state(Y25, lens.track(lam))
    topo, z = guess_from_steady_state(ss)
    prob = EventHBProblem(Y25, lens, topo, DEFAULT_HB, 1.0)
    z, ok = prob.correct(z, lam)
    assert ok
    return prob, z, ss


@pytest.mark.parametrize("lens_cls, lam", [(AmplitudeLens, 1.3), (FrequencyLens, 6.0)])
def test_jacobians_against_central_differences(lens_cls, lam):
    """dR/dz and dR/dlambda (casadi, exact) against central differences (h = 1e-6:
    truncation ~1e-12, rounding ~1e-10 of the residual's scale); 1e-6 asserted."""
    prob, z, _ = _problem(lens_cls, lam)
    r, Jz, Jl = prob.jacobians(z, lam)
    h = 1e-6
    fd = np.column_stack([(prob.jacobians(z + h * e, lam)[0] - prob.jacobians(z - h * e, lam)[0]) / (2 * h)
                          for e in np.eye(len(z))])
    assert np.max(np.abs(Jz - fd)) <= 1e-6 * max(1.0, np.max(np.abs(fd)))
    hl = 1e-6 * lam
    fl = (prob.jacobians(z, lam + hl)[0] - prob.jacobians(z, lam - hl)[0]) / (2 * hl)
    assert np.max(np.abs(Jl - fl)) <= 1e-6 * max(1.0, np.max(np.abs(fl)))


def test_record_is_a_periodic_solution_matching_the_exact_steady_state():
    prob, z, ss = _problem(AmplitudeLens, 1.3)
    sol = prob.record(z, 1.3)
    assert isinstance(sol, PeriodicSolution) and sol.method is Method.EVENTS and sol.success
    assert sol.topology.label == "stick-slip(2)"
    assert sol.rms_acc == pytest.approx(ss.rms_acc, rel=1e-7)  # the HB's error at H = 25 (~3e-9)
    assert sol.stick_fraction == pytest.approx(ss.stick_fraction, abs=1e-7)
    assert sol.max_abs_multiplier == pytest.approx(ss.max_abs_multiplier, abs=1e-6)
    assert [e.kind.value for e in sol.events].count("stick") == 2


def test_both_problems_follow_the_protocol():
    lens = AmplitudeLens(Y25, BASE)
    prob, _, _ = _problem(AmplitudeLens, 1.3)
    assert isinstance(prob, ContinuationProblem)
    assert isinstance(ShootingProblem(Y25, lens, 1.0), ContinuationProblem)

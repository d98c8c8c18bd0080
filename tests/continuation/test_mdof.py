"""The N-DOF DLFT branch (hbfric.continuation.mdof) through the generic algorithm.

Each branch point is a zero of the balance at its parameter: the same root a pointwise
solve from the default guess reaches (two converged solves of one balance, residual
<= 1e-9 in units of mu_s N each; measured max relative difference of the contact
harmonics 5e-11 over the 15 points of the amplitude branch). A located topology change lies between two pointwise solves of the
two topologies; the breakaway from the locked state is where the holding ratio of the
stuck structure reaches 1.
"""

from __future__ import annotations

import numpy as np
import pytest

import hbfric
from hbfric.continuation import ContinuationOptions
from hbfric.continuation.mdof import (StructureDLFTProblem, continue_structure_amplitude,
                                      continue_structure_frequency)
from hbfric.continuation.problem import ContinuationProblem
from hbfric.errors import ValidationError
from hbfric.harmonic_balance import DLFTOptions, solve_structure_dlft
from hbfric.harmonic_balance.mdof import holding_ratio
from hbfric.structure import structure_preset

Y2 = structure_preset("y25-2dof")

DLFT = DLFTOptions(harmonics=15)
OPTS = ContinuationOptions(max_parameter_step=0.1)


def _rel(a, b):
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / np.max(np.abs(b)))


@pytest.fixture(scope="module")
def amplitude_branch():
    return continue_structure_amplitude(Y2, 6.0, 2.5, 3.6, OPTS, dlft=DLFT)


def test_amplitude_branch_points_are_pointwise_solutions(amplitude_branch):
    br = amplitude_branch
    assert br.stop_reason == "end of range" and br.parameter_values[-1] == pytest.approx(3.6, abs=1e-12)
    assert len(br) >= 11  # at most 10 % of the range per step
    amp = Y2.amplitude_for_ratio(1.0, 6.0)
    for i in (1, len(br) // 2, len(br) - 1):
        A = br.parameter_values[i]
        ref = solve_structure_dlft(Y2, hbfric.Track.harmonic(amp * A, 6.0), DLFT)
        assert ref.success
        assert _rel(br.u_harmonics[i], ref.u_harmonics) < 1e-8, (i, A)
        assert br.columns["topology"][i] == ref.topology.label
        assert abs(br.columns["rms_acc_m_s2"][i] - ref.rms_acc) < 1e-8 * ref.rms_acc


def test_amplitude_branch_records_the_contact_topology_change(amplitude_branch):
    br = amplitude_branch
    changes = [s for s in br.special if s.kind == "topology change"]
    assert len(changes) == 1 and "lenoir" in changes[0].detail
    assert "stick-slip(2) -> slip" in changes[0].detail
    A_c = changes[0].parameter
    amp = Y2.amplitude_for_ratio(1.0, 6.0)
    # bracketed by pointwise solves 1e-3 on either side (the bisection's bracket is
    # 1/4096 of the step)
    lo = solve_structure_dlft(Y2, hbfric.Track.harmonic(amp * (A_c - 1e-3), 6.0), DLFT)
    hi = solve_structure_dlft(Y2, hbfric.Track.harmonic(amp * (A_c + 1e-3), 6.0), DLFT)
    assert lo.topology.label == "stick-slip(2)" and hi.topology.label == "slip"
    assert br.meta["contacts"] == ["lenoir"] and len(br.meta["contact_topology"]) == len(br)
    # the stability columns: the exact N-DOF monodromy along the DLFT's events; every
    # point of this stretch is stable (measured max |lambda| 0.75 .. 0.90)
    assert np.all(np.isfinite(br.columns["max_abs_multiplier"]))
    assert np.all(br.columns["stable"])


def test_frequency_branch_from_the_locked_state():
    br = continue_structure_frequency(Y2, 566e-6, 5.0, 5.45, OPTS, dlft=DLFT)
    assert br.stop_reason == "end of range"
    brk = [s for s in br.special if s.kind == "breakaway"]
    assert len(brk) == 1
    f_b = brk[0].parameter
    # the holding ratio of the stuck structure reaches 1 there (bisection to 1e-13 of the range)
    assert holding_ratio(Y2, hbfric.Track.harmonic(566e-6, f_b - 1e-9)) <= 1.0
    assert holding_ratio(Y2, hbfric.Track.harmonic(566e-6, f_b + 1e-9)) > 1.0
    locked = br.parameter_values <= f_b  # the last locked point is the breakaway itself
    assert locked.sum() == OPTS.locked_points
    assert np.all(br.columns["stick_fraction"][locked] == 1.0)
    assert np.all(br.columns["topology"][~locked] == "stick-slip(2)")
    i = len(br) - 2
    ref = solve_structure_dlft(Y2, hbfric.Track.harmonic(566e-6, br.parameter_values[i]), DLFT)
    assert _rel(br.u_harmonics[i], ref.u_harmonics) < 1e-8


def test_problem_implements_the_protocol():
    from hbfric.continuation.lenses import AmplitudeLens

    lens = AmplitudeLens(Y2, hbfric.Track.harmonic(Y2.amplitude_for_ratio(1.0, 6.0), 6.0))
    prob = StructureDLFTProblem(Y2, lens, DLFT, 1.0)
    assert isinstance(prob, ContinuationProblem)
    sol = solve_structure_dlft(Y2, lens.track(3.0), DLFT)
    r, Jz, Jl = prob.jacobians(sol.detail.z, 3.0)
    assert np.max(np.abs(r)) <= DLFT.tol
    assert Jz.shape == (prob.balance.n_unknowns,) * 2 and Jl.shape == (prob.balance.n_unknowns,)
    # dR/dA by the central difference against a wider one (smooth away from switching samples)
    h = 1e-4
    wide = (prob.residual(sol.detail.z, 3.0 + h) - prob.residual(sol.detail.z, 3.0 - h)) / (2 * h)
    assert np.max(np.abs(Jl - wide)) < 1e-5 * np.max(np.abs(Jl))


def test_bad_ranges_are_validation_errors():
    with pytest.raises(ValidationError, match="A_to"):
        continue_structure_amplitude(Y2, 6.0, 2.0, 2.0)
    with pytest.raises(ValidationError, match="f_from"):
        continue_structure_frequency(Y2, 1e-3, -1.0, 5.0)
    with pytest.raises(ValidationError, match="dlft"):
        continue_structure_amplitude(Y2, 6.0, 2.0, 3.0, dlft={"harmonics": 5})

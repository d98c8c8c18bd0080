"""The balances as problems R(z; p) = 0 (hbfric.harmonic_balance.problem).

Verification: the exact casadi Jacobians against central differences of the residual
(an independent derivative), and the problem's Newton and record against the solvers
that use the same balance (solve_hb, solve_dlft) -- the same zero, the same metrics.
"""

import numpy as np
import pytest

import hbfric
from hbfric.errors import ValidationError
from hbfric.harmonic_balance import DLFTBalance, DLFTOptions, EventBalance, HBOptions, solve_dlft, solve_hb
from hbfric.solution import Status

Y25 = hbfric.preset("y25-empty")
STICK = hbfric.Track.harmonic(566e-6, 6.0)
SLIP = hbfric.Track.harmonic(1e-3, 6.0)


def _central(f, x, h):
    return np.array([(f(x + h * e) - f(x - h * e)) / (2 * h) for e in np.eye(len(x))]).T


@pytest.fixture(scope="module")
def stick_hb():
    sol = solve_hb(Y25, STICK, HBOptions(harmonics=13))
    return sol, EventBalance(Y25, sol.topology, sol.detail.options, STICK)


def test_event_balance_jacobians_match_central_differences(stick_hb):
    sol, pb = stick_hb
    z, p = sol.detail.z, pb.parameters(STICK)
    assert pb.n_unknowns == len(z) == 6 and pb.n_parameters == len(p) == 5
    assert np.max(np.abs(pb.residual(z, p))) <= 1e-12
    Jz, Jp = pb.jacobian(z, p)
    # central differences at h = 1e-6 are good to ~h^2 |R'''| + eps |R| / h ~ 1e-10
    # relative; measured 8e-10 (J_z) and 1.4e-9 (J_p)
    fz = _central(lambda v: pb.residual(v, p), z, 1e-6)
    fp = _central(lambda v: pb.residual(z, v), p, 1e-6)
    assert np.max(np.abs(fz - Jz)) <= 1e-8 * np.max(np.abs(Jz))
    assert np.max(np.abs(fp - Jp)) <= 1e-8 * np.max(np.abs(Jp))


def test_event_balance_newton_and_record_reproduce_solve_hb(stick_hb):
    sol, pb = stick_hb
    p = pb.parameters(STICK)
    r = pb.newton(sol.detail.z + 0.01, p)
    assert r.converged and r.iterations >= 2 and r.evaluations >= r.iterations
    np.testing.assert_allclose(r.z, sol.detail.z, rtol=0, atol=1e-10)
    rec = pb.solution(r.z, STICK, residual=r.residual, iterations=r.iterations, evaluations=r.evaluations)
    assert rec.success and rec.topology == sol.topology
    for key in ("u1_amplitude", "rms_acc", "peak_dq", "stick_fraction"):
        assert getattr(rec, key) == pytest.approx(getattr(sol, key), rel=1e-9, abs=1e-15), key
    # the monitors: two sticks of positive length, no violation, ordered
    assert np.all(pb.monitors(r.z, p) > 0) and pb.violations(r.z, p) == () and pb.ordered(r.z, p)
    # a failed solve is recorded as such
    bad = pb.solution(r.z, STICK, converged=False, message="stopped")
    assert bad.status is Status.NOT_CONVERGED and bad.floquet is None


def test_event_balance_refuses_a_track_of_other_orders(stick_hb):
    _, pb = stick_hb
    two = hbfric.Track((hbfric.Harmonic(566e-6, 6.0), hbfric.Harmonic(1e-5, 12.0)))
    with pytest.raises(ValidationError) as ei:
        pb.parameters(two)
    assert ei.value.field == "track"


def test_event_balance_slip_lengths_and_monitors(stick_hb):
    sol, pb = stick_hb
    z, p = sol.detail.z, pb.parameters(STICK)
    # two sticks [z0, z1] and [z3, z4]: the slips run z1 -> z3 and z4 -> z0 + 2 pi
    assert [k.value for k, _ in sol.topology.events] == ["stick", "stick"]
    np.testing.assert_allclose(pb.slip_lengths(z), [z[3] - z[1], z[0] + 2 * np.pi - z[4]], rtol=0, atol=1e-15)
    assert np.all(pb.slip_lengths(z) > 0) and np.sum(pb.slip_lengths(z)) + (z[1] - z[0]) + (z[4] - z[3]) == \
        pytest.approx(2 * np.pi, abs=1e-14)
    crossed = np.array(z, float)
    crossed[3] = crossed[1] - 1e-3  # the second stick starts before the first ends
    assert pb.slip_lengths(crossed)[0] == pytest.approx(-1e-3, abs=1e-15)
    # the stick monitors are the stick lengths
    np.testing.assert_array_equal(pb.monitors(z, p), [z[1] - z[0], z[4] - z[3]])


def test_event_balance_reversal_monitors_use_the_given_response():
    sol = solve_hb(Y25, SLIP, HBOptions(harmonics=13))
    pb = EventBalance(Y25, sol.topology, sol.detail.options, SLIP)
    z, p = sol.detail.z, pb.parameters(SLIP)
    assert [k.value for k, _ in sol.topology.events] == ["reversal", "reversal"]
    x = pb.response(z, p)(z, 0)
    hold = np.abs(x - pb.forcing(z, p)) - 1.0
    mon = pb.monitors(z, p)
    np.testing.assert_allclose(mon, hold, rtol=0, atol=1e-14)
    assert np.all(mon > 0)  # a slip orbit: the reversals do not stick
    np.testing.assert_array_equal(pb.monitors(z, p, response=pb.response(z, p)), mon)
    # a response given by the caller is the one evaluated (here x = 0 everywhere)
    np.testing.assert_allclose(pb.monitors(z, p, response=lambda tau, d: np.zeros_like(tau)),
                               np.abs(pb.forcing(z, p)) - 1.0, rtol=0, atol=1e-15)


def test_dlft_balance_jacobians_newton_and_record():
    opts = DLFTOptions(harmonics=7)
    sol = solve_dlft(Y25, SLIP, opts)
    pb = DLFTBalance(Y25, opts, SLIP)
    p, z = pb.parameters(SLIP), sol.detail.z
    assert pb.n_unknowns == 15 and pb.n_parameters == 19
    assert np.max(np.abs(pb.residual(z, p))) <= opts.tol
    Jz, Jp = pb.jacobian(z, p)
    # pure sliding: R is smooth at this point (no sample switches under a 1e-7 step)
    fz = _central(lambda v: pb.residual(v, p), z, 1e-7)
    fp = _central(lambda v: pb.residual(z, v), p, 1e-7)
    assert np.max(np.abs(fz - Jz)) <= 1e-6 * np.max(np.abs(Jz))
    assert np.max(np.abs(fp - Jp)) <= 1e-6 * np.max(np.abs(Jp))
    r = pb.newton(1.01 * z, p)
    assert r.converged and r.evaluations > 0
    rec = pb.solution(r.z, SLIP, residual=r.residual, iterations=r.iterations, evaluations=r.evaluations)
    assert rec.success and rec.topology.label == "slip"
    assert rec.u1_amplitude == pytest.approx(sol.u1_amplitude, rel=1e-8)

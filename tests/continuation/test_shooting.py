"""Tests of :mod:`hbfric.continuation.shooting` (the exact branch by shooting).

References: the exact time-domain steady state (:func:`hbfric.timedomain.steady_state`,
Newton shooting on its own event map, started from rest), a central difference of the
period map for the exact ``dR/dz``, Den Hartog's closed form in pure slip, and the
harmonic-balance branch (a second method)."""

from __future__ import annotations

import numpy as np
import pytest

import hbfric
from hbfric.continuation import AmplitudeLens, FrequencyLens, continue_amplitude
from hbfric.continuation.shooting import ShootingProblem, continue_shooting, section_of
from hbfric.timedomain import steady_state

from den_hartog import for_model

Y25 = hbfric.preset("y25-empty")


@pytest.fixture(scope="module")
def branch():
    lens = AmplitudeLens(Y25, hbfric.Track.harmonic(Y25.amplitude_for_ratio(1.0, 6.0), 6.0))
    return continue_shooting(Y25, lens, 1.2, 2.0)


def test_shooting_branch_matches_the_exact_steady_state(branch):
    """Both are the exact time domain (two Newton solves of the same period map to
    1e-11): measured <= 3e-12 relative in rms z'' and |X_1(u)|; 1e-9 asserted."""
    b = branch
    assert b.stop_reason == "end of range" and b["A"][-1] == pytest.approx(2.0, rel=1e-12)
    assert np.all(np.diff(b["A"]) > 0)
    assert set(b["topology"]) == {"stick-slip(2)", "slip"}  # through the no-stick threshold
    for i in (0, len(b) // 2, len(b) - 1):
        ss = steady_state(Y25, hbfric.Track.harmonic(float(b["amp_m"][i]), 6.0))
        assert ss.success
        assert b["rms_acc_m_s2"][i] == pytest.approx(ss.rms_acc, rel=1e-9)
        assert b["rms_dq_N"][i] == pytest.approx(ss.rms_dq, rel=1e-9)
        assert b["u1_amplitude_m"][i] == pytest.approx(ss.u1_amplitude, rel=1e-9)
        assert b["stick_fraction"][i] == pytest.approx(ss.stick_fraction, abs=1e-9)
        assert b["max_abs_multiplier"][i] == pytest.approx(ss.max_abs_multiplier, abs=1e-9)


def test_shooting_branch_in_pure_slip_is_den_hartog(branch):
    b = branch
    slip = np.flatnonzero(b["topology"] == "slip")
    assert len(slip) >= 3
    for i in slip:
        dh = for_model(Y25, float(b["amp_m"][i]), 6.0)
        assert dh is not None and dh.is_nonstop()
        assert b["peak_u_m"][i] == pytest.approx(dh.U, rel=1e-9)


def test_shooting_and_harmonic_balance_branches_agree(branch):
    """The HB branch (tailed, H = 25) against the exact branch: the HB's error in
    stick-slip at H = 25 is <= 3e-9 (test_response.py), so 1e-7 holds at every HB point
    (the shooting branch solved at the HB's parameter values)."""
    hb = continue_amplitude(Y25, 6.0, 1.2, 2.0)
    lens = AmplitudeLens(Y25, hbfric.Track.harmonic(Y25.amplitude_for_ratio(1.0, 6.0), 6.0))
    prob = ShootingProblem(Y25, lens, 0.8)
    A_sh = branch["A"]
    for i in range(0, len(hb), 5):
        A = float(hb["A"][i])
        j = int(np.argmin(np.abs(A_sh - A)))
        seed = _section(branch, j)  # the nearest exact point seeds the Newton
        z, ok = prob.correct(seed, A)
        assert ok
        sol = prob.record(z, A)
        assert hb["rms_acc_m_s2"][i] == pytest.approx(sol.rms_acc, rel=1e-7)
        assert hb["u1_amplitude_m"][i] == pytest.approx(sol.u1_amplitude, rel=1e-6)


def _section(b, j):
    """A section guess (phase, x) of point ``j`` of a branch: its first slip end, ``u``
    there from the harmonics (a guess for Newton: the series' truncation, ~1e-5)."""
    kinds, phases = b.event_kind[j], b.event_tau[j]
    k = [i for i, kk in enumerate(kinds) if kk in ("stick", "reversal")][0]
    uh = b.u_harmonics[j]
    u = float(np.real(np.sum(uh * np.exp(1j * np.arange(len(uh)) * phases[k]))))
    return np.array([phases[k], u / Y25.lock_zone])


@pytest.mark.parametrize("lens_kind, lam", [("A", 1.5), ("freq_hz", 6.0)])
def test_exact_jacobian_against_central_differences(lens_kind, lam):
    """dR/dz (exact monodromy) against central differences of the period map: the map
    is smooth away from events, truncation O(h^2) ~1e-10 at h = 1e-6; measured 2e-8
    relative (the rounding of the event location), 1e-6 asserted."""
    base = hbfric.Track.harmonic(Y25.amplitude_for_ratio(1.5, 6.0), 6.0)
    lens = AmplitudeLens(Y25, base) if lens_kind == "A" else FrequencyLens(Y25, base)
    prob = ShootingProblem(Y25, lens, 1.0)
    z, ok = section_of(prob, steady_state(Y25, lens.track(lam)), lam)
    assert ok
    # perturb off the orbit so that R != 0 and the Jacobian is read in general position
    z = z + np.array([1e-3, 1e-3])
    r, Jz, Jl = prob.jacobians(z, lam)
    h = 1e-6
    fd = np.column_stack([(prob.residual(z + h * e, lam) - prob.residual(z - h * e, lam)) / (2 * h)
                          for e in np.eye(2)])
    assert np.max(np.abs(Jz - fd)) <= 1e-6 * max(1.0, np.max(np.abs(fd)))

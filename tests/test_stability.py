"""Verification of the exact monodromy (hbfric.stability).

References, independent of the saltation-matrix product under test:

* central differences of the exact time-domain period map (``timedomain.simulate``
  from perturbed initial states): the map is piecewise smooth, so the difference
  quotient converges as ``h^2``; at ``h = 1e-5`` (relative to the lock zone and its
  velocity scale) its truncation error is below ~1e-8 of the scaled Jacobian, and its
  rounding error (``~1e-13 / h``) about as large;
* the same differences on the independent ``solve_ivp`` path (``ivp.simulate_ivp``,
  DOP853 at rtol 1e-12), at ``h = 1e-4`` (its noise is larger);
* algebra: the square of the half-period Jacobian of a symmetric orbit has the
  multipliers of the full-period monodromy.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import hbfric
from hbfric import stability as st
from hbfric.ivp import simulate_ivp
from hbfric.model import Harmonic, Track
from hbfric.steady import SteadyOptions, steady_state
from hbfric.timedomain import simulate

Y25 = hbfric.preset("y25-empty")
W31 = Y25.with_(mu_s=0.3, mu_k=0.1)  # mu_s / mu_k = 3

CASES = {
    "stick-slip 6 Hz 566 um": (Y25, Track.harmonic(566e-6, 6.0)),
    "pure slip 6 Hz 2 mm": (Y25, Track.harmonic(2e-3, 6.0)),
    "damped pure slip 4.5 Hz": (Y25.with_(c=1757.156794369814), Track.harmonic(0.00300485946430386, 4.5)),
    "asymmetric 1.5 Hz A=3": (Y25, Track.harmonic(0.027043735178734735, 1.5)),
    "two sticks mu 0.3/0.1 1.2 Hz": (W31, Track.harmonic(0.031070467806450754, 1.2)),
    "period-3 mu 0.3/0.1 0.5 Hz A=5": (W31, Track.harmonic(W31.amplitude_for_ratio(5.0, 0.5), 0.5)),
    "two-harmonic track 4 Hz": (Y25, Track((Harmonic(1e-3, 4.0), Harmonic(2e-4, 8.0, 0.3)))),
}


def _orbit_mid_slip(model, track):
    """The attractor from rest and a time inside its longest slip phase (where the
    stroboscopic map is differentiable in both components)."""
    ss = steady_state(model, track)
    assert ss.success and ss.stable, ss.message
    P = ss.period
    tr = ss.detail.trajectory
    lengths = np.where(tr.seg_phase != 0, tr.seg_t1 - tr.seg_t0, 0.0)
    i = int(np.argmax(lengths))
    t0 = 0.5 * (tr.seg_t0[i] + tr.seg_t1[i])
    e = tr.evaluate([t0])
    return ss, P, t0, np.array([e.u[0], e.v[0]])


def _fd_monodromy(model, track, t0, x0, P, sim, rel):
    zl = model.lock_zone
    vs = zl * track.primary.omega
    J = np.zeros((2, 2))
    for j, sc in enumerate((zl, vs)):
        dx = np.zeros(2)
        dx[j] = rel * sc

        def end(x):
            r = sim(model, track, P, u0=x[0], v0=x[1], t0=t0)
            return np.array([r.final_u, r.final_v])

        J[:, j] = (end(x0 + dx) - end(x0 - dx)) / (2 * rel * sc)
    return J, np.diag([1 / zl, 1 / vs])


def _monodromy_against_differences(name, sim, rel):
    """The exact monodromy at a time inside a slip, the central-difference Jacobian of
    ``sim``'s period map there, and their largest scaled difference."""
    model, track = CASES[name]
    ss, P, t0, x0 = _orbit_mid_slip(model, track)
    traj = simulate(model, track, P, u0=x0[0], v0=x0[1], t0=t0)
    fl = st.floquet_of_trajectory(traj, t0, P)
    J, S = _fd_monodromy(model, track, t0, x0, P, sim, rel)
    Si = np.linalg.inv(S)
    return fl, J, float(np.max(np.abs(S @ J @ Si - S @ fl.monodromy @ Si)))


@pytest.mark.parametrize("name", list(CASES))
def test_monodromy_matches_central_differences_of_the_exact_period_map(name):
    fl, J, err = _monodromy_against_differences(name, simulate, 1e-5)
    # measured 2e-10 .. 1.8e-8 over these cases (h^2 truncation and 1e-13/h rounding)
    assert err < 1e-7, err
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(J)), np.sort_complex(fl.multipliers), atol=1e-7)


@pytest.mark.parametrize("name", ["stick-slip 6 Hz 566 um", "pure slip 6 Hz 2 mm", "asymmetric 1.5 Hz A=3",
                                  "period-3 mu 0.3/0.1 0.5 Hz A=5"])
def test_monodromy_matches_central_differences_of_the_solve_ivp_period_map(name):
    _, _, err = _monodromy_against_differences(name, simulate_ivp, 1e-4)
    # measured 4e-10 .. 9e-7 (the h^2 term at h = 1e-4 dominates in stick-slip)
    assert err < 3e-6


def test_the_section_does_not_change_the_multipliers():
    model, track = CASES["stick-slip 6 Hz 566 um"]
    ss = steady_state(model, track)
    T = ss.excitation_period
    long = simulate(model, track, 3 * T, u0=ss.detail.trajectory.seg_u0[0], t0=ss.detail.t_section)
    ref = st.floquet_of_trajectory(ss.detail.trajectory, ss.detail.t_section, T).multipliers
    for frac in (0.1, 0.37, 0.8):
        fl = st.floquet_of_trajectory(long, ss.detail.t_section + frac * T, T)
        np.testing.assert_allclose(np.sort_complex(fl.multipliers), np.sort_complex(ref), atol=1e-12)


@pytest.mark.parametrize("name", ["stick-slip 6 Hz 566 um", "pure slip 6 Hz 2 mm", "damped pure slip 4.5 Hz"])
def test_half_period_jacobian_squares_to_the_monodromy(name):
    model, track = CASES[name]
    ss = steady_state(model, track)
    fl = ss.floquet
    assert fl.symmetric
    np.testing.assert_allclose(np.sort_complex(fl.half_multipliers**2), np.sort_complex(fl.multipliers), atol=1e-13)


def test_orbits_with_a_stick_phase_have_a_zero_multiplier_and_the_trace():
    fl = steady_state(*CASES["stick-slip 6 Hz 566 um"]).floquet
    assert abs(fl.multipliers[1]) < 1e-14
    assert fl.multipliers[0].real == pytest.approx(np.trace(fl.monodromy), abs=1e-14)


def test_locked_state_is_neutral():
    ss = steady_state(Y25, Track.harmonic(500e-6, 6.0))
    assert ss.locked and ss.stable and ss.floquet.neutral
    assert ss.max_abs_multiplier == 1.0


def test_unstable_symmetric_orbit_breaks_symmetry():
    # below f0/2 at A = 3 the symmetric two-stick orbit closes but repels: its
    # half-period multiplier is below -1 (a symmetry-breaking instability)
    ss = steady_state(*CASES["asymmetric 1.5 Hz A=3"], SteadyOptions(attractor=False))
    assert ss.success and ss.detail.symmetric and not ss.stable
    mu = ss.floquet.half_multipliers
    assert mu[0].real < -1.0 and abs(mu[0].imag) < 1e-12
    assert ss.floquet.critical() is st.Bifurcation.SYMMETRY_BREAKING
    tf = ss.floquet.test_functions()
    assert tf[st.Bifurcation.SYMMETRY_BREAKING] < 0 < tf[st.Bifurcation.FOLD]


def test_summary_is_json_ready():
    import json

    fl = steady_state(*CASES["pure slip 6 Hz 2 mm"]).floquet
    s = fl.summary()
    json.dumps(s)
    assert len(s["floquet_multipliers"]) == 2 and s["stable"] is True
    assert s["max_abs_multiplier"] == pytest.approx(max(math.hypot(*z) for z in s["floquet_multipliers"]))


def test_bad_segments_are_refused():
    from hbfric.errors import ValidationError

    with pytest.raises(ValidationError, match="segments"):
        st.floquet_from_segments(Y25, Track.harmonic(1e-3, 6.0), [], period=1 / 6)
    with pytest.raises(ValidationError, match="period"):
        st.floquet_from_segments(Y25, Track.harmonic(1e-3, 6.0), [st.Segment(1, 0, 0.1, 0.0)], period=-1.0)

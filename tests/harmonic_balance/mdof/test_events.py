"""The event balance of an N-DOF structure (hbfric.harmonic_balance.mdof.events).

References, all independent of the balance:

- the 1-DOF event balance (``solve_hb``) on ``y25-empty``: identical equations in pure
  slip, so equal to rounding; in stick-slip its own tail is asymptotic (converges as
  ``H^-5``), so it approaches this balance as ``H`` grows;
- the exact time-domain steady state (shooting on the closed-form phases,
  ``steady_state_structure``) on ``y25-2dof``: pure slip and stick-slip;
- the ``solve_ivp`` path: one period from the balance's state closes on itself;
- central differences of the residual for the analytic Jacobian.
"""

import math

import numpy as np
import pytest

from hbfric.errors import ValidationError
from hbfric.harmonic_balance.events import HBOptions, solve_hb
from hbfric.harmonic_balance.mdof import events as E
from hbfric.model import Track, preset
from hbfric.solution import Method, Status
from hbfric.structure import presets
from hbfric.structure.system import Contact, Structure, TrackInput
from hbfric.timedomain.mdof.shooting import steady_state_structure

#: y25-2dof / y25-empty points: pure slip, stick-slip
SLIP = (5e-3, 10.0)
STICK_SLIP = (566e-6, 6.0)


def chain_structure(n: int, *, mass_kg: float = 2000.0, stiffness_n_m: float = 1.0e6, beta_s: float = 2e-4,
                    mu_s: float = 0.2, mu_k: float = 0.17, normal_n=(4000.0, 3000.0),
                    lumped_kg=(300.0, 300.0)) -> Structure:
    """A uniform chain of ``n`` masses (``mass_kg`` in all) joined by ``n`` springs whose
    series stiffness is ``stiffness_n_m`` (the first spring on the track, the last mass
    free), stiffness-proportional damping ``C = beta_s K``; friction to the ground at the
    middle mass and at the last one, each carrying a lumped mass ``lumped_kg`` (the parts
    that rub: without their inertia a light node of a fine chain is held at every
    reversal by its springs alone, so it could never slip through one). The same
    continuum for every ``n`` (a discretised rod), so the low modes barely move with
    ``n`` while the highest grows like ``n``."""
    if n < 2:
        raise ValueError("the chain needs at least two masses")
    m = mass_kg / n
    k = stiffness_n_m * n
    K = np.zeros((n, n))
    for i in range(n - 1):
        K[i, i] += k
        K[i + 1, i + 1] += k
        K[i, i + 1] -= k
        K[i + 1, i] -= k
    b = np.zeros(n)
    b[0] = 1.0
    cm, ce = np.zeros(n), np.zeros(n)
    cm[(n - 1) // 2] = 1.0
    ce[n - 1] = 1.0
    M = np.eye(n) * m + np.diag(lumped_kg[0] * cm + lumped_kg[1] * ce)
    return Structure(dofs=tuple(f"m{i}" for i in range(n)), M=M, K=K, C=beta_s * K,
                     contacts=(Contact("middle", tuple(cm), mu_s, mu_k, normal_n[0]),
                               Contact("end", tuple(ce), mu_s, mu_k, normal_n[1])),
                     inputs=(TrackInput("track", tuple(b), k, beta_s * k),), name=f"chain-{n}",
                     reference_mass=mass_kg)


def _phases(sol):
    return np.array([e.phase for e in sol.events])


@pytest.fixture(scope="module")
def y25_2dof():
    return presets.structure_preset("y25-2dof")


@pytest.fixture(scope="module")
def shooting_2dof(y25_2dof):
    out = {}
    for key, (amp, f) in (("slip", SLIP), ("stick", STICK_SLIP)):
        ss = steady_state_structure(y25_2dof, Track.harmonic(amp, f))
        assert ss.success, ss.message
        out[key] = ss
    return out


# ----------------------------------------------------------------------------------
# y25-empty through the general path
# ----------------------------------------------------------------------------------
def test_y25_empty_pure_slip_equals_the_1dof_balance():
    osc, st = preset("y25-empty"), presets.structure_preset("y25-empty")
    tr = Track.harmonic(2e-3, 8.0)
    s1 = solve_hb(osc, tr, HBOptions(harmonics=25))
    topo = (s1.topology,)
    z = np.asarray(s1.detail.z, float)  # the 1-DOF's events in its topology's order
    s2 = E.solve_structure_hb(st, tr, E.StructureEventsOptions(harmonics=25), topologies=topo, guess=z + 1e-3)
    assert s2.success and s2.method is Method.EVENTS
    # the same equations: rounding only (measured 4e-16 rad, 2e-16 relative)
    assert np.max(np.abs(_phases(s2) - _phases(s1))) < 1e-12
    scale = np.max(np.abs(s1.u_harmonics))
    assert np.max(np.abs(s2.u_harmonics - s1.u_harmonics)) < 1e-12 * scale
    assert np.max(np.abs(s2.F_harmonics - s1.F_harmonics)) < 1e-12 * np.max(np.abs(s1.F_harmonics))
    assert np.max(np.abs(s2.acc_harmonics - s1.acc_harmonics)) < 1e-11 * np.max(np.abs(s1.acc_harmonics))
    assert np.max(np.abs(s2.dq_harmonics - s1.dq_harmonics)) < 1e-11 * np.max(np.abs(s1.dq_harmonics))
    assert abs(s2.max_abs_multiplier - s1.max_abs_multiplier) < 1e-10


def test_y25_empty_stick_slip_near_the_1dof_balance():
    osc, st = preset("y25-empty"), presets.structure_preset("y25-empty")
    tr = Track.harmonic(*STICK_SLIP)
    s2 = E.solve_structure_hb(st, tr, E.StructureEventsOptions(harmonics=25))
    assert s2.success, s2.message
    assert s2.detail.stick_modes_dropped == 0
    s1 = solve_hb(osc, tr, HBOptions(harmonics=25))
    # the 1-DOF balance's asymptotic tail at H = 25: measured 1.3e-8 rad from this one
    assert np.max(np.abs(_phases(s1) - _phases(s2))) < 3e-8


@pytest.mark.slow
def test_y25_empty_stick_slip_is_the_limit_of_the_1dof_balance():
    osc, st = preset("y25-empty"), presets.structure_preset("y25-empty")
    tr = Track.harmonic(*STICK_SLIP)
    s2 = E.solve_structure_hb(st, tr, E.StructureEventsOptions(harmonics=25))
    errs = []
    for H in (25, 50, 100):
        s1 = solve_hb(osc, tr, HBOptions(harmonics=H))
        errs.append(float(np.max(np.abs(_phases(s1) - _phases(s2)))))
    # measured 1.3e-8, 4.4e-10, 1.0e-11 rad: the 1-DOF tail's H^-5 towards this balance
    assert errs[0] < 3e-8 and errs[2] < 3e-11
    assert errs[0] > 10 * errs[1] > 100 * errs[2]
    assert abs(s2.max_abs_multiplier - solve_hb(osc, tr, HBOptions(harmonics=100)).max_abs_multiplier) < 1e-8


# ----------------------------------------------------------------------------------
# y25-2dof against the exact steady state
# ----------------------------------------------------------------------------------
@pytest.mark.parametrize("key, H, tol", [("slip", 7, 1e-10), ("stick", 25, 1e-6), ("stick", 7, 1e-6)])
def test_y25_2dof_against_shooting(y25_2dof, shooting_2dof, key, H, tol):
    ss = shooting_2dof[key]
    topo, z = E.guess_from_steady_state(ss)
    sol = E.solve_structure_hb(y25_2dof, ss.track, E.StructureEventsOptions(harmonics=H), topologies=topo,
                               guess=z)
    assert sol.success, sol.message
    assert str(sol.topology) == str(ss.topology)
    # events (rad) and harmonics of every DOF relative to their largest; measured
    # 1e-13 (slip) and 3e-13 (stick-slip) on the events
    assert np.max(np.abs(_phases(sol) - _phases(ss))) < tol
    for a, b in zip(sol.response.dofs, ss.response.dofs):
        n = min(len(a.x_harmonics), len(b.x_harmonics))
        assert np.max(np.abs(a.x_harmonics[:n] - b.x_harmonics[:n])) < tol * np.max(np.abs(b.x_harmonics))
    ca, cb = sol.response.contacts[0], ss.response.contacts[0]
    n = min(len(ca.f_harmonics), len(cb.f_harmonics))
    assert np.max(np.abs(ca.f_harmonics[:n] - cb.f_harmonics[:n])) < tol * np.max(np.abs(cb.f_harmonics))
    assert abs(ca.stick_fraction - cb.stick_fraction) < tol
    assert abs(sol.max_abs_multiplier - ss.max_abs_multiplier) < 1e-6


def test_y25_2dof_period_closes_in_the_ivp_path(y25_2dof, shooting_2dof):
    from hbfric.timedomain.mdof.ivp import simulate_structure_ivp

    ss = shooting_2dof["stick"]
    topo, z = E.guess_from_steady_state(ss)
    sol = E.solve_structure_hb(y25_2dof, ss.track, E.StructureEventsOptions(), topologies=topo, guess=z)
    d = sol.detail
    a, b, _ = [iv for iv in E._intervals(d, 0) if iv[2] != 0][0]
    tm = 0.5 * (a + b)
    x, v = d.state([tm])
    T = sol.period
    tr = simulate_structure_ivp(y25_2dof, ss.track, tm + T, t0=tm, x0=x[0], v0=v[0])
    # DOP853 at rtol 1e-12: measured 1.2e-12 (x) and 2.4e-12 (v) relative
    assert np.max(np.abs(tr.final_x - x[0])) < 1e-10 * np.max(np.abs(x))
    assert np.max(np.abs(tr.final_v - v[0])) < 1e-10 * np.max(np.abs(v))


def test_truncated_balance_converges_algebraically(y25_2dof, shooting_2dof):
    ss = shooting_2dof["slip"]
    topo, z = E.guess_from_steady_state(ss)
    errs = []
    for H in (25, 100):
        sol = E.solve_structure_hb(y25_2dof, ss.track, E.StructureEventsOptions(harmonics=H, tail=False),
                                   topologies=topo, guess=z)
        assert sol.status in (Status.CONVERGED, Status.INCONSISTENT)
        errs.append(float(np.max(np.abs(np.asarray(sol.detail.z) - z))))
    # measured 4.8e-3 and 1.25e-3 rad: about 1/H, where the full balance is exact
    assert 2.5 < errs[0] / errs[1] < 6
    assert errs[1] > 1e-4


# ----------------------------------------------------------------------------------
# the Jacobian, the response, the inputs
# ----------------------------------------------------------------------------------
def test_analytic_jacobian_matches_central_differences(y25_2dof, shooting_2dof):
    ss = shooting_2dof["stick"]
    topo, z = E.guess_from_steady_state(ss)
    bal = E._Balance(y25_2dof, ss.track, topo, E.StructureEventsOptions())
    z = z + 1e-3 * np.cos(np.arange(z.size))
    _, J = bal.residual(z)
    Jf = np.empty_like(J)
    for i in range(z.size):
        h = 1e-6 * max(1.0, abs(z[i]))
        zp, zm = z.copy(), z.copy()
        zp[i] += h
        zm[i] -= h
        Jf[:, i] = (bal.residual(zp, False)[0] - bal.residual(zm, False)[0]) / (2 * h)
    # central differences: O(h^2) ~ 1e-12 plus rounding / h ~ 1e-10
    assert np.max(np.abs(J - Jf)) < 1e-7 * np.max(np.abs(J))


def test_response_is_consistent(y25_2dof, shooting_2dof):
    ss = shooting_2dof["stick"]
    topo, z = E.guess_from_steady_state(ss)
    sol = E.solve_structure_hb(y25_2dof, ss.track, E.StructureEventsOptions(harmonics=25), topologies=topo, guess=z)
    r = sol.response
    assert [d.name for d in r.dofs] == ["carbody", "frame"]
    assert r.contacts[0].topology == sol.topology and r.contacts[0].stick_fraction > 0
    # the reconstruction in time has the harmonics of the result
    T = sol.period
    t = np.linspace(0, T, 4096, endpoint=False)
    ev = sol.detail.evaluate(t)
    X = np.fft.rfft(ev["x"], axis=0) / t.size
    X[1:] *= 2
    for i, d in enumerate(r.dofs):
        assert np.max(np.abs(X[:6, i] - d.x_harmonics[:6])) < 1e-6 * np.max(np.abs(d.x_harmonics))
    # stuck: g' = 0 on the stick intervals, |f| <= mu_s N
    st = ev["phase"][:, 0] == 0
    assert np.max(np.abs(ev["gdot"][st, 0])) < 1e-9 * sol.detail.balance.vref[0]
    assert np.max(np.abs(ev["f"][st, 0])) <= y25_2dof.contacts[0].static_friction * (1 + 1e-9)


def test_bad_inputs():
    st = presets.structure_preset("y25-2dof")
    with pytest.raises(ValidationError, match="harmonics"):
        E.StructureEventsOptions(harmonics=0)
    with pytest.raises(ValidationError, match="stick_modes"):
        E.StructureEventsOptions(stick_modes=-1)
    with pytest.raises(ValidationError, match="track"):
        E.solve_structure_hb(st, Track.flat())
    topo, z = E.slip_guess(st, Track.harmonic(*SLIP))
    with pytest.raises(ValidationError, match="guess"):
        E.solve_structure_hb(st, Track.harmonic(*SLIP), topologies=topo, guess=z[:1])


# ----------------------------------------------------------------------------------
# the chain: two contacts, the DOF count
# ----------------------------------------------------------------------------------
def test_chain_pure_slip_against_shooting():
    st = chain_structure(6, normal_n=(300.0, 200.0))
    tr = Track.harmonic(2e-3, 3.0)
    ss = steady_state_structure(st, tr)
    assert ss.success, ss.message
    topo, z = E.slip_guess(st, tr)
    sol = E.solve_structure_hb(st, tr, E.StructureEventsOptions(harmonics=15), topologies=topo, guess=z)
    assert sol.success, sol.message
    assert [str(c.topology) for c in sol.response.contacts] == ["slip", "slip"]
    for a, b in zip(sol.response.contacts, ss.response.contacts):
        pa, pb = np.sort([e.phase for e in a.events]), np.sort([e.phase for e in b.events])
        assert np.max(np.abs(pa - pb)) < 1e-9

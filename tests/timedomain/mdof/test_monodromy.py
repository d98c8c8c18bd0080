"""Tests of the exact monodromy of N-DOF stick/slip motions
(:mod:`hbfric.timedomain.mdof.monodromy`) against independent results: central
differences of the exact flow map (:func:`simulate_structure` from perturbed initial
states, Richardson-extrapolated), the transition matrices of the closed-form phases
(:meth:`PhaseFlow.transition`, an eigen-decomposition of the reduced system, where the
monodromy uses ``expm`` of the full one), and the 1-DOF Floquet analysis of
:mod:`hbfric.stability` (its own formulas).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from hbfric.model import Track, preset
from hbfric.solution import EventKind, Phase
from hbfric.structure import Contact, Structure, y25_2dof
from hbfric.timedomain import steady_state
from hbfric.timedomain.mdof.monodromy import ModeMatrices, MonodromyBuilder
from hbfric.timedomain.mdof.phases import forcing_of, phase_system
from hbfric.timedomain.mdof.shooting import _tangent_basis, steady_state_structure
from hbfric.timedomain.mdof.switching import simulate_structure

from .systems import chain3, two_track


def two_copies() -> Structure:
    """Two identical decoupled copies of the seed model: every event of one contact
    happens at the same instant as the other's."""
    o = preset("y25-empty")
    return Structure(dofs=("u1", "u2"), M=np.diag([o.M, o.M]), K=np.diag([o.k, o.k]),
                     contacts=(Contact("a", (1.0, 0.0), o.mu_s, o.mu_k, o.N), Contact("b", (0.0, 1.0), o.mu_s, o.mu_k, o.N)),
                     inertial=(1.0, 1.0), reference_mass=o.M, name="two-copies")


def _flow_map(S, tr, ta, tb, z, mode0):
    n = S.n_dofs
    tj = simulate_structure(S, tr, tb, t0=ta, x0=z[:n], v0=z[n:], mode0=mode0)
    return np.r_[tj.final_x, tj.final_v], tj


def _fd_error(S, tr, ta, tb, x0, v0, mode0, U, h=2e-4):
    """Max scaled difference between the monodromy over ``[ta, tb]`` and the
    Richardson-extrapolated central differences (steps ``h`` and ``h/2`` of the scaled
    state, along the tangent space of the stick manifold), relative to the largest
    scaled entry; and the trajectory."""
    n = S.n_dofs
    D = np.r_[np.full(n, U), np.full(n, U * tr.primary.omega)]
    z0 = np.r_[x0, v0]
    _, traj = _flow_map(S, tr, ta, tb, z0, mode0)
    Phi = MonodromyBuilder(S, forcing_of(S, tr)).product(traj.segments, ta, tb)
    B = _tangent_basis(S, mode0)
    ex = (Phi @ (D[:, None] * B)) / D[:, None]

    def cd(step):
        out = np.zeros_like(ex)
        for c in range(B.shape[1]):
            d = D * B[:, c] * step
            out[:, c] = (_flow_map(S, tr, ta, tb, z0 + d, mode0)[0] - _flow_map(S, tr, ta, tb, z0 - d, mode0)[0]) \
                / (2 * step) / D
        return out

    fd = (4.0 * cd(0.5 * h) - cd(h)) / 3.0
    return float(np.max(np.abs(ex - fd)) / np.max(np.abs(ex))), traj, Phi


def _kinds(traj, ta, tb):
    return {(e.contact, e.kind) for e in traj.events if ta < e.t < tb}


# measured at h = 2e-4 of the scaled state (Richardson of h and h/2): 2.9e-11 (y25-2dof
# stick-slip), 5.7e-11 (pure slip), 5.1e-11 / 4.8e-11 (chain3 stick-slip, damped /
# undamped), 6.3e-11 (chain3 pure slip), 5.7e-10 (decoupled copies). The error grows as
# 1/h (at h = 1e-3: 6.8e-12 on y25-2dof stick-slip; at 4e-5: 1.3e-10): it is the
# rounding of the differences, not of the monodromy. 1e-9 is above the largest.
FD_TOL = 1e-9


@pytest.mark.parametrize("amp, f, topo", [(1e-3, 6.0, "stick-slip(2)"), (1e-2, 6.0, "slip")])
def test_y25_2dof_orbit_monodromy_equals_finite_differences(amp, f, topo):
    S = y25_2dof()
    tr = Track.harmonic(amp, f)
    sol = steady_state_structure(S, tr)
    assert sol.success and sol.topology.label == topo
    d = sol.detail
    seg = d.trajectory.segments[0]
    err, traj, Phi = _fd_error(S, tr, d.t_section, d.t_section + d.period, seg.x0, seg.v0, seg.mode,
                               float(np.max(np.abs(seg.x0))))
    assert err < FD_TOL
    kinds = _kinds(traj, d.t_section, d.t_section + d.period)
    if topo == "slip":
        assert kinds == {(0, EventKind.REVERSAL)}
    else:
        assert kinds == {(0, EventKind.STICK), (0, EventKind.BREAKAWAY)}
    # the solution's multipliers are this monodromy's eigenvalues
    np.testing.assert_allclose(np.sort(np.abs(np.linalg.eigvals(Phi))), np.sort(np.abs(sol.floquet_multipliers)),
                               rtol=0, atol=1e-12)


@pytest.mark.parametrize("damped", [True, False], ids=["damped", "undamped"])
def test_two_contacts_stick_slip_monodromy_equals_finite_differences(damped):
    """chain3 at 1 Hz: both contacts stick and break away (contact b against the delayed
    track), over one period of a transient (the monodromy of any window is the Jacobian
    of the flow map)."""
    S = chain3(damped=damped)
    tr = two_track(1.0, 0.01)
    run = simulate_structure(S, tr, 2.0)
    ta, tb = 2.0, 3.0
    x0, v0 = run.final_x, run.final_v
    err, traj, _ = _fd_error(S, tr, ta, tb, x0, v0, run.final_mode, 0.01)
    kinds = _kinds(traj, ta, tb)
    assert {(0, EventKind.STICK), (0, EventKind.BREAKAWAY), (1, EventKind.STICK), (1, EventKind.BREAKAWAY)} <= kinds
    assert err < FD_TOL


def test_two_contacts_pure_slip_monodromy_equals_finite_differences():
    S = chain3()
    tr = two_track()
    run = simulate_structure(S, tr, 2.0)
    err, traj, _ = _fd_error(S, tr, 2.0, 2.0 + 1 / 2.1, run.final_x, run.final_v, run.final_mode, 0.02)
    assert _kinds(traj, 2.0, 2.0 + 1 / 2.1) == {(0, EventKind.REVERSAL), (1, EventKind.REVERSAL)}
    assert err < FD_TOL


def test_simultaneous_events_of_decoupled_copies():
    """Two decoupled copies switch at the same instants (zero-length segments between
    the two contacts' events): the monodromy is block-diagonal, each block the 1-DOF
    one, and equals the central differences."""
    S = two_copies()
    tr = Track.harmonic(566e-6, 6.0)
    one = steady_state(preset("y25-empty"), tr)
    t0 = one.detail.t_section + 0.01
    e = one.detail.trajectory.evaluate([t0])
    x0 = np.array([e.u[0], e.u[0]])
    v0 = np.array([e.v[0], e.v[0]])
    mode = (int(e.phase[0]),) * 2
    err, traj, Phi = _fd_error(S, tr, t0, t0 + 1 / 6.0, x0, v0, mode, 2e-5)
    times = [ev.t for ev in traj.events]
    assert len(times) >= 8 and all(abs(a - b) < 1e-12 for a, b in zip(times[::2], times[1::2]))
    assert err < FD_TOL
    blk = Phi[np.ix_([0, 2], [0, 2])]
    np.testing.assert_allclose(Phi[np.ix_([0, 2], [1, 3])], 0.0, atol=1e-12 * np.max(np.abs(Phi)))
    np.testing.assert_allclose(np.sort(np.abs(np.linalg.eigvals(blk))), np.sort(np.abs(one.floquet_multipliers)),
                               rtol=0, atol=1e-12)


def test_mode_transition_equals_the_closed_form_phases():
    """``expm(A tau)`` of the full-space mode equals the phases' eigen-decomposition of the
    reduced system on the tangent space of the stick manifold (every mode of chain3 and
    y25-2dof); measured 3e-14 relative."""
    rng = np.random.default_rng(3)
    for S, tr in ((chain3(), two_track()), (y25_2dof(), Track.harmonic(1e-3, 6.0))):
        fo = forcing_of(S, tr)
        for mode in itertools.product((-1, 0, 1), repeat=S.n_contacts):
            flow = phase_system(S, fo, mode).start(0.3, rng.random(S.n_dofs) * 1e-3, rng.random(S.n_dofs) * 1e-2)
            P1 = flow.transition(0.3 + 0.123)
            P2 = ModeMatrices(S, mode).transition(0.123)
            B = _tangent_basis(S, mode)
            assert np.max(np.abs((P1 - P2) @ B)) <= 1e-12 * np.max(np.abs(P2))


def test_one_dof_monodromy_equals_the_seed_floquet():
    """y25-empty through the general monodromy vs :mod:`hbfric.stability` (closed-form
    2 x 2 phase and saltation matrices), at a stick-slip and a pure-slip orbit, from a
    section inside a phase."""
    osc = preset("y25-empty")
    S = Structure.from_oscillator(osc)
    for amp in (566e-6, 1e-3):
        tr = Track.harmonic(amp, 6.0)
        one = steady_state(osc, tr)
        t0 = one.detail.t_section + 0.013
        tj = simulate_structure(S, tr, t0 + one.period, t0=t0,
                                x0=one.detail.trajectory.evaluate([t0]).u,
                                v0=one.detail.trajectory.evaluate([t0]).v)
        Phi = MonodromyBuilder(S, forcing_of(S, tr)).product(tj.segments, t0, t0 + one.period)
        lam = np.linalg.eigvals(Phi)
        np.testing.assert_allclose(np.sort_complex(lam), np.sort_complex(one.floquet_multipliers), rtol=0,
                                   atol=1e-12)


def test_saltation_into_stick_collapses_onto_the_manifold():
    S = y25_2dof()
    tr = Track.harmonic(1e-3, 6.0)
    B = MonodromyBuilder(S, forcing_of(S, tr))
    x, v = np.array([1e-4, 2e-4]), np.array([0.01, 0.0])
    Sm = B.saltation((Phase.SLIP_POSITIVE,), (Phase.STICK,), x, v, 0.1)
    w = np.asarray(S.W)[:, 0]
    # w^T dv after is 0 for any perturbation
    np.testing.assert_allclose(w @ Sm[2:], 0.0, atol=1e-12)
    assert np.allclose(Sm[:2], np.eye(4)[:2])


def test_floquet_test_functions_of_a_4x4_monodromy():
    """:meth:`Floquet.test_functions` on the 4 x 4 half-period Jacobian of a symmetric
    y25-2dof orbit equals the products over its multipliers ``mu``: ``det(I - J) =
    prod(1 - mu)``, ``det(I + J) = prod(1 + mu)``, and the Neimark-Sacker function
    ``prod_{i<j} (mu_i mu_j - 1)`` (this orbit has a complex pair)."""
    from hbfric.stability import Bifurcation

    sol = steady_state_structure(y25_2dof(), Track.harmonic(1e-3, 6.0))
    fl = sol.floquet
    assert fl.symmetric  # the functions are those of the half-period map J_h
    lam = np.linalg.eigvals(fl.half_jacobian)
    assert np.any(np.abs(lam.imag) > 1e-3)
    # the full-period monodromy (its own product over the whole period) has mu^2
    np.testing.assert_allclose(np.sort_complex(lam**2), np.sort_complex(fl.multipliers), rtol=0, atol=1e-12)
    tf = fl.test_functions()
    assert tf[Bifurcation.FOLD] == pytest.approx(np.prod(1 - lam).real, rel=1e-12)
    flip = Bifurcation.SYMMETRY_BREAKING if fl.symmetric else Bifurcation.PERIOD_DOUBLING
    assert tf[flip] == pytest.approx(np.prod(1 + lam).real, rel=1e-12)
    i, j = np.triu_indices(4, 1)
    assert tf[Bifurcation.NEIMARK_SACKER] == pytest.approx(np.prod(lam[i] * lam[j] - 1).real, rel=1e-12)
    # stable orbit: every multiplier inside the circle, so no crossing has happened
    assert tf[Bifurcation.FOLD] > 0 and fl.critical() is Bifurcation.NEIMARK_SACKER

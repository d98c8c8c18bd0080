"""The N-DOF DLFT (hbfric.harmonic_balance.mdof.dlft) against independent answers.

- ``y25-empty`` through the general path against the 1-DOF :func:`solve_dlft` at the
  same options: from the same guess the two take the same iterates up to rounding
  (measured max relative difference of the harmonics 1e-14, of the metrics 8e-16);
  the bound 1e-12 is the project's target for the general path. From their own default
  guesses they reach the same root (measured 8e-15).
- two decoupled seed copies with different normal forces: each contact carries its own
  1-DOF answer (the coupling matrices are block diagonal; measured 8e-15).
- a locked structure gives the linear answer of the stuck structure, computed here by
  the constrained (Lagrange multiplier) system per harmonic (measured 1e-15).
- a contact that never slips while another slips: the same as the structure with that
  contact replaced by its constraint (a smaller model solved by the same DLFT).
- every DOF's reconstruction satisfies the equations of motion per harmonic.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import hbfric
from hbfric.errors import ValidationError
from hbfric.harmonic_balance import DLFTOptions, solve_dlft
from hbfric.harmonic_balance.mdof import StructureSystem, solve_structure_dlft
from hbfric.model import Oscillator, preset
from hbfric.solution import Method, Status
from hbfric.structure import Contact, Receptance, Structure, TrackInput, structure_preset

from .systems import chain, decoupled_copies

OSC = preset("y25-empty")
OPTS = DLFTOptions(harmonics=25)


def _rel(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b)) / max(float(np.max(np.abs(b))), 1e-300))


def _guess(amp, freq):
    """A first-harmonic guess of u (m) both solvers accept: the frictionless response
    scaled down (not the answer; both solvers iterate from it)."""
    w = 2 * math.pi * freq
    X1 = (OSC.M * w * w * (-1j * amp)) / (OSC.k - OSC.M * w * w) * 0.5
    X = np.zeros(OPTS.harmonics + 1, complex)
    X[1] = X1
    return X


SCALARS = ("u1_amplitude", "peak_u", "rms_acc", "peak_acc", "rms_dq", "peak_dq", "dq_over_q0")
HARMONICS = ("u_harmonics", "F_harmonics", "acc_harmonics", "dq_harmonics")


@pytest.mark.parametrize("amp,freq", [(2e-3, 6.0), (566e-6, 6.0), (300e-6, 9.0)])
def test_y25_empty_general_path_equals_1dof_from_the_same_guess(amp, freq):
    tr = hbfric.Track.harmonic(amp, freq)
    g = _guess(amp, freq)
    a = solve_dlft(OSC, tr, OPTS, guess=g)
    b = solve_structure_dlft(structure_preset("y25-empty"), tr, OPTS, guess=g)
    assert a.status is Status.CONVERGED and b.status is Status.CONVERGED, (a.message, b.message)
    assert b.method is Method.DLFT
    for key in HARMONICS:
        assert _rel(getattr(b, key), getattr(a, key)) < 1e-12, key
    for key in SCALARS:
        assert abs(getattr(b, key) - getattr(a, key)) <= 1e-12 * abs(getattr(a, key)), key
    assert abs(b.stick_fraction - a.stick_fraction) < 1e-12
    assert b.topology == a.topology
    assert len(b.events) == len(a.events)
    # event phases interpolate the same samples: rounding of the series
    for ea, eb in zip(a.events, b.events):
        assert ea.kind == eb.kind and abs(ea.phase - eb.phase) < 1e-10
    np.testing.assert_allclose(b.stick_intervals, a.stick_intervals, rtol=0, atol=1e-10)
    # the response holds the same numbers under the structure's names
    assert b.response.contact("suspension").g_harmonics is not None
    assert _rel(b.response.dof("u").acc_harmonics, a.acc_harmonics) < 1e-12
    assert abs(b.response.wheel("wheel").peak_dq - a.peak_dq) <= 1e-12 * a.peak_dq


@pytest.mark.parametrize("amp,freq", [(2e-3, 6.0), (300e-6, 9.0)])
def test_y25_empty_default_guesses_reach_the_same_root(amp, freq):
    tr = hbfric.Track.harmonic(amp, freq)
    a = solve_dlft(OSC, tr, OPTS)
    b = solve_structure_dlft(structure_preset("y25-empty"), tr, OPTS)
    assert a.success and b.success
    # different guesses, one root: the difference is that of two converged solves
    # (residual <= 1e-9 each); measured 3e-15
    assert _rel(b.u_harmonics, a.u_harmonics) < 1e-10


def test_y25_empty_locked_equals_1dof():
    tr = hbfric.Track.harmonic(100e-6, 3.0)
    a = solve_dlft(OSC, tr, OPTS)
    b = solve_structure_dlft(structure_preset("y25-empty"), tr, OPTS)
    assert a.locked and b.locked and b.success
    # x = H (P - W f) with f = G^-1 g_lin: cancellation to the rounding of H; measured 8e-14
    assert _rel(b.acc_harmonics, a.acc_harmonics) < 1e-12
    assert _rel(b.F_harmonics, a.F_harmonics) < 1e-12


def test_decoupled_copies_carry_their_own_1dof_answers():
    osc_b = Oscillator(M=2325.0, m=650.0, k=830e3, mu_s=0.204, mu_k=0.17, N=7000.0, name="lighter")
    st = decoupled_copies(OSC, osc_b)
    tr = hbfric.Track.harmonic(300e-6, 9.0)  # stick-slip for contact a, pure slip for b
    sol = solve_structure_dlft(st, tr, OPTS)
    assert sol.success, sol.message
    for name, osc in (("a", OSC), ("b", osc_b)):
        ref = solve_dlft(osc, tr, OPTS)
        c = sol.response.contact(name)
        # two converged solves of the same decoupled balance (measured 1e-14)
        assert _rel(c.g_harmonics, ref.u_harmonics) < 1e-9, name
        assert _rel(c.f_harmonics, ref.F_harmonics) < 1e-9, name
        assert c.topology == ref.topology
        assert abs(c.stick_fraction - ref.stick_fraction) < 1e-9
        assert abs(sol.response.wheel(f"wheel_{name}").peak_dq - ref.peak_dq) < 1e-9 * ref.peak_dq


def _constrained_linear(st: Structure, system: StructureSystem, h: int):
    """Every contact stuck at rest: ``[[Z, W], [W^T, 0]] [x; f] = [P; S]`` at ``h omega``."""
    w = h * system.omega
    Z = st.stiffness - w * w * st.M + 1j * w * st.damping
    W = st.W
    n, m = W.shape
    A = np.block([[Z, W], [W.T, np.zeros((m, m))]])
    sol = np.linalg.solve(A, np.concatenate([system.P[h], system.S[h]]))
    return sol[:n], sol[n:]


def test_locked_structure_is_the_constrained_linear_answer():
    st = structure_preset("y25-2dof")
    tr = hbfric.Track.harmonic(2e-3, 3.0)
    sol = solve_structure_dlft(st, tr, OPTS)
    assert sol.success and sol.locked and sol.response.contact("lenoir").topology.locked
    system = sol.detail.system
    x_ref, f_ref = _constrained_linear(st, system, 1)
    xh = np.stack([d.x_harmonics for d in sol.response.dofs], axis=1)
    fh = sol.response.contact("lenoir").f_harmonics
    # measured 1e-15 relative (rounding of the two factorisations)
    assert _rel(xh[1], x_ref) < 1e-12
    assert _rel(fh[1:2], f_ref) < 1e-12
    assert np.all(sol.response.contact("lenoir").g_harmonics == 0)
    assert sol.stick_fraction == 1.0


def test_a_contact_that_never_slips_is_its_constraint():
    """On the 2-mass chain at 0.8 mm, 4 Hz the base contact never slips while the tip
    slides: the answer must be that of the one-mass structure in which the first mass
    follows the track (``x_0 = eta``, the constraint of the stuck base contact)."""
    st = chain(2)
    tr = hbfric.Track.harmonic(800e-6, 4.0)
    opts = DLFTOptions(harmonics=7)
    sol = solve_structure_dlft(st, tr, opts)
    assert sol.success, sol.message
    base, tip = sol.response.contact("base"), sol.response.contact("tip")
    assert base.topology.locked and not tip.topology.locked
    # the stuck contact is at rest: no motion at all (its mean pinned to zero)
    assert np.max(np.abs(base.g_harmonics)) < 1e-12 * np.max(np.abs(tip.g_harmonics))
    m1 = st.M[1, 1]
    kc, cc = -st.K[0, 1], -st.C[0, 1]
    tc = st.contacts[1]
    reduced = Structure(dofs=("m1",), M=[[m1]], K=[[0.0]], C=[[0.0]],
                        contacts=(Contact("tip", (1.0,), tc.mu_s, tc.mu_k, tc.N),),
                        inputs=(TrackInput("chain", (1.0,), kc, cc),), reference_mass=st.reference_mass)
    # the same Dynamic Lagrangian in physical units: eps scales the velocity in lock
    # zones, and the reduced model's lock zone (base held) is smaller
    zl_full = sol.detail.system.lock_zone[1]
    zl_red = StructureSystem(reduced, tr, opts.harmonics).lock_zone[0]
    ref = solve_structure_dlft(reduced, tr, DLFTOptions(harmonics=opts.harmonics,
                                                        epsilon=opts.epsilon * zl_red / zl_full))
    assert ref.success, ref.message
    rt = ref.response.contact("tip")
    # two converged DLFT solves (residual <= 1e-9 in units of mu_s N), measured 1e-12
    assert _rel(tip.g_harmonics, rt.g_harmonics) < 1e-8
    assert _rel(tip.f_harmonics, rt.f_harmonics) < 1e-8
    assert _rel(sol.response.dof("m1").x_harmonics, ref.response.dof("m1").x_harmonics) < 1e-8


def test_reconstruction_satisfies_the_equations_of_motion():
    st = chain(20)  # modal receptances (n >= 12)
    rec = Receptance(st)
    assert rec.modal
    tr = hbfric.Track.harmonic(600e-6, 6.0)
    sol = solve_structure_dlft(st, tr, DLFTOptions(harmonics=15), receptance=rec)
    assert sol.success, sol.message
    system = sol.detail.system
    xh = np.stack([d.x_harmonics for d in sol.response.dofs], axis=1)
    fh = np.stack([c.f_harmonics for c in sol.response.contacts], axis=1)
    gh = np.stack([c.g_harmonics for c in sol.response.contacts], axis=1)
    W = st.W
    for h in range(16):
        w = h * system.omega
        Z = st.stiffness - w * w * st.M + 1j * w * st.damping
        load = system.P[h] - W @ fh[h]
        scale = float(np.max(np.abs(system.P[1]))) + float(np.max(np.abs(W @ fh[h])))
        # modal receptance: rounding of the eigenvector basis (measured 1e-13)
        assert np.max(np.abs(Z @ xh[h] - load)) < 1e-9 * scale, h
        # the contact coordinates of the DOFs are the balanced unknowns: to the balance's
        # tolerance (1e-9 of the force, times the receptance: measured 1e-12 of g)
        assert np.max(np.abs(W.T @ xh[h] - system.S[h] - gh[h])) < 1e-7 * np.max(np.abs(gh)), h
    assert sol.response.contact("base").topology.n_stick >= 1
    assert sol.rms_acc == sol.response.dof("m19").rms_acc


def test_bad_input_is_a_validation_error():
    st = structure_preset("y25-2dof")
    tr = hbfric.Track.harmonic(1e-3, 6.0)
    with pytest.raises(ValidationError, match="options"):
        solve_structure_dlft(st, tr, {"harmonics": 5})
    with pytest.raises(ValidationError, match="structure"):
        solve_structure_dlft(OSC, tr, OPTS)
    with pytest.raises(ValidationError, match="track"):
        solve_structure_dlft(st, hbfric.Track((hbfric.Harmonic(1e-3, 6.0), hbfric.Harmonic(1e-4, 9.0))), OPTS)
    with pytest.raises(ValidationError, match="harmonics"):
        solve_structure_dlft(st, hbfric.Track((hbfric.Harmonic(1e-3, 6.0), hbfric.Harmonic(1e-4, 18.0))),
                             DLFTOptions(harmonics=2))
    with pytest.raises(ValidationError, match="guess"):
        solve_structure_dlft(st, tr, OPTS, guess=np.zeros(7))





def test_floquet_of_y25_empty_equals_the_1dof_in_pure_slip():
    """The same events, the same exact monodromy (1-DOF closed form vs the N-DOF modes):
    measured 1e-12. In stick-slip the two read the state at a breakaway differently (the
    1-DOF takes the stuck deflection, the N-DOF the series there): measured 3.6e-3 at
    566 um, 6 Hz, inside the DLFT's own error of its events."""
    from hbfric.harmonic_balance.dlft import floquet_of_dlft

    tr = hbfric.Track.harmonic(2e-3, 6.0)
    a = solve_dlft(OSC, tr, OPTS)
    b = solve_structure_dlft(structure_preset("y25-empty"), tr, OPTS)
    fa = floquet_of_dlft(a)
    assert b.floquet is not None and b.floquet.multipliers.shape == (2,)
    assert np.max(np.abs(np.sort_complex(b.floquet.multipliers) - np.sort_complex(fa.multipliers))) < 1e-8
    tr = hbfric.Track.harmonic(566e-6, 6.0)
    a = solve_dlft(OSC, tr, OPTS)
    b = solve_structure_dlft(structure_preset("y25-empty"), tr, OPTS)
    assert abs(b.max_abs_multiplier - a.max_abs_multiplier) < 1e-2


def test_floquet_of_a_locked_structure_is_neutral():
    sol = solve_structure_dlft(structure_preset("y25-2dof"), hbfric.Track.harmonic(2e-3, 3.0), OPTS)
    assert sol.locked and sol.floquet.neutral and sol.stable
    assert np.isclose(sol.max_abs_multiplier, 1.0, rtol=0, atol=1e-12)
    # the stuck value neutral (1), its velocity collapsed (0): the 1-DOF's locked state
    tr = hbfric.Track.harmonic(100e-6, 3.0)
    a = solve_dlft(OSC, tr, OPTS)
    b = solve_structure_dlft(structure_preset("y25-empty"), tr, OPTS)
    assert b.floquet.neutral and np.max(np.abs(b.floquet.multipliers - a.floquet.multipliers)) < 1e-12


def test_without_stability_no_floquet():
    sol = solve_structure_dlft(structure_preset("y25-2dof"), hbfric.Track.harmonic(2e-3, 3.0), OPTS, stability=False)
    assert sol.floquet is None and sol.stable is None


@pytest.mark.parametrize("subsample", [True, False])
def test_banded_jacobian_is_the_derivative_of_the_graph(subsample):
    """The Jacobian assembled from the sampled law's local derivatives equals casadi's
    forward AD of the whole graph (measured 3e-16 relative), on the chain's two contacts
    in stick-slip and slip, at the solution and away from it."""
    from hbfric.harmonic_balance.mdof.dlft import _graph

    st = chain(2)
    opts = DLFTOptions(harmonics=7, subsample=subsample)
    sol = solve_structure_dlft(st, hbfric.Track.harmonic(600e-6, 6.0), opts, stability=False)
    assert sol.success
    sy = sol.detail.system
    funs, _ = _graph(7, opts.n_samples, 2, 2, True, subsample)
    G, P = sy.gamma_real(), sy.parameters(opts.epsilon)
    rng = np.random.default_rng(1)
    for z in (sol.detail.z, sol.detail.z * (1 + 0.05 * rng.standard_normal(sol.detail.z.size))):
        _, J = funs[0](z, G, P)
        _, J_ad = funs[4](z, G, P)
        J_ad = np.asarray(J_ad)
        assert np.max(np.abs(J - J_ad)) < 1e-13 * np.max(np.abs(J_ad))


def test_a_singular_linear_part_is_a_solver_error():
    """An undamped structure excited exactly at a natural frequency of its free
    (slipping) structure: G(omega) is not finite, the balance cannot be written."""
    from hbfric.errors import SolverError

    st = Structure(dofs=("u",), M=[[1.0]], K=[[(2 * math.pi) ** 2]], contacts=(Contact("c", (1.0,), 0.2, 0.1, 1.0),),
                   inertial=(1.0,))
    with pytest.raises(SolverError, match="singular"):
        solve_structure_dlft(st, hbfric.Track.harmonic(1e-2, 1.0), DLFTOptions(harmonics=3))

"""Load-proportional (Lenoir) normal force in the exact multi-DOF time domain."""

from __future__ import annotations

import cmath
import math

import numpy as np
import pytest

from hbfric.errors import SolverError, ValidationError
from hbfric.model import Harmonic, Track, preset
from hbfric.solution import Phase
from hbfric.structure import Structure
from hbfric.structure.system import lenoir_normal_force
from hbfric.timedomain.mdof.phases import forcing_of, phase_system
from hbfric.timedomain.mdof.switching import simulate_structure

ALPHA = math.radians(21.0 + 43.0 / 60.0)


def seed_lenoir(dynamic: bool = True) -> Structure:
    """The seed with ``N(t) = tan(alpha) (Q_s + k u)``, ``Q_s = N / tan(alpha)``."""
    osc = preset("y25-empty")
    return lenoir_normal_force(Structure.from_oscillator(osc), 0, ALPHA, (osc.k,), dynamic=dynamic)


def test_model_law_and_validation():
    st = seed_lenoir()
    c = st.contacts[0]
    osc = preset("y25-empty")
    assert st.state_dependent_normal_force
    assert c.N == pytest.approx(osc.N, rel=1e-15)
    assert c.normal_gain == pytest.approx((math.tan(ALPHA) * osc.k,), rel=1e-15)
    assert not seed_lenoir(dynamic=False).state_dependent_normal_force
    assert not Structure.from_oscillator(osc).state_dependent_normal_force
    with pytest.raises(ValidationError, match="alpha_rad"):
        lenoir_normal_force(st, 0, 2.0, (osc.k,))
    with pytest.raises(ValidationError, match="contact"):
        lenoir_normal_force(st, 1, ALPHA, (osc.k,))
    with pytest.raises(ValidationError, match="spring_x"):
        lenoir_normal_force(st, 0, ALPHA, (osc.k, 1.0))


def _slip_closed_form(osc, s, t, u0, v0, a, w):
    """Hand solution of ``M u'' + c u' + k u + s mu_k tan(alpha)(M_g + k u) = -M eta''``,
    ``eta = a sin(w t)``, ``M_g = N / tan(alpha)``: effective stiffness
    ``k (1 + s mu_k tan alpha)`` and the constant load ``-s mu_k N``."""
    ta = math.tan(ALPHA)
    ke = osc.k * (1.0 + s * osc.mu_k * ta)
    F0 = -s * osc.mu_k * osc.N
    X = osc.M * w * w * (-1j * a) / (ke - osc.M * w * w + 1j * w * osc.c)  # Re X e^{iwt}
    up = lambda tt: F0 / ke + (X * np.exp(1j * w * tt)).real  # noqa: E731
    vp = lambda tt: (1j * w * X * np.exp(1j * w * tt)).real  # noqa: E731
    disc = cmath.sqrt(osc.c**2 - 4 * osc.M * ke)
    l1, l2 = (-osc.c + disc) / (2 * osc.M), (-osc.c - disc) / (2 * osc.M)
    du, dv = u0 - up(0.0), v0 - vp(0.0)
    c2 = (dv - l1 * du) / (l2 - l1)
    c1 = du - c2
    return up(t) + (c1 * np.exp(l1 * t) + c2 * np.exp(l2 * t)).real


@pytest.mark.parametrize("s", [1, -1])
def test_seed_slip_phase_effective_stiffness(s):
    osc = preset("y25-empty")
    st = seed_lenoir()
    tr = Track((Harmonic(0.02, 3.0),))
    fo = forcing_of(st, tr)
    mode = (Phase.SLIP_POSITIVE if s > 0 else Phase.SLIP_NEGATIVE,)
    flow = phase_system(st, fo, mode).start(0.0, [0.002], [0.3 * s])
    t = np.linspace(0.0, 0.01, 11)
    u = flow.state(t)[0][:, 0]
    ref = _slip_closed_form(osc, s, t, 0.002, 0.3 * s, 0.02, 2 * math.pi * 3.0)
    # closed forms of one linear ODE: agreement at rounding of the modal sums (~1e-16 m)
    assert np.max(np.abs(u - ref)) < 1e-13
    # slip force sigma mu_k tan(alpha) (M_g + k u)
    f = flow.contact_force(t)[:, 0]
    assert np.allclose(f, s * osc.mu_k * (osc.N + math.tan(ALPHA) * osc.k * u), rtol=1e-13, atol=1e-9)


def test_constant_law_is_the_seed_bit_for_bit():
    osc = preset("y25-empty")
    a = Structure.from_oscillator(osc)
    b = seed_lenoir(dynamic=False)
    tr = Track((Harmonic(0.004, 3.0),))
    ra = simulate_structure(a, tr, 2.0)
    rb = simulate_structure(b, tr, 2.0)
    assert np.array_equal(ra.final_x, rb.final_x) and np.array_equal(ra.final_v, rb.final_v)
    assert [e.t for e in ra.events] == [e.t for e in rb.events]


def test_stick_limit_follows_normal_force():
    """A run with the load-proportional law: every stuck stretch holds |f| <= mu_s N(t)
    and every slip stretch has |f| = mu_k N(t) (checked on a dense grid)."""
    osc = preset("y25-empty")
    st = seed_lenoir()
    tr = Track((Harmonic(0.01, 2.0),))
    run = simulate_structure(st, tr, 3.0)
    kinds = {e.kind for e in run.events}
    assert len(kinds) >= 2  # both sticks and slips
    for seg in run.segments:
        if seg.t1 <= seg.t0:
            continue
        t = np.linspace(seg.t0, seg.t1, 40)
        x = seg.flow.state(t)[0][:, 0]
        N = osc.N + math.tan(ALPHA) * osc.k * x
        f = seg.flow.contact_force(t)[:, 0]
        if seg.mode[0] == Phase.STICK:
            assert np.all(np.abs(f) <= osc.mu_s * N * (1 + 1e-12) + 1e-9)
        else:
            assert np.allclose(np.abs(f), osc.mu_k * N, rtol=1e-12)


def test_lift_off_is_a_solver_error():
    """A normal force driven through zero stops the run with the contact and the time."""
    osc = preset("y25-empty")
    st = lenoir_normal_force(Structure.from_oscillator(osc), 0, ALPHA, (10.0 * osc.k,))
    tr = Track((Harmonic(0.05, 3.0, math.pi),))  # u decreases first: N falls in slip
    with pytest.raises(SolverError, match="suspension.*reaches 0 at t ="):
        simulate_structure(st, tr, 3.0)


# ----------------------------------------------------------------------------------
# cross-checks: the independent solve_ivp path, the monodromy, the energy balance
# ----------------------------------------------------------------------------------
from hbfric.structure import y25_2dof  # noqa: E402
from hbfric.timedomain.mdof.energy import energy_balance  # noqa: E402
from hbfric.timedomain.mdof.ivp import simulate_structure_ivp  # noqa: E402
from hbfric.timedomain.mdof.monodromy import MonodromyBuilder  # noqa: E402
from hbfric.timedomain.mdof.shooting import _tangent_basis  # noqa: E402


def y25_2dof_lenoir() -> Structure:
    """y25-2dof with ``N(t) = tan(alpha) (Q_s - k (x_frame - eta))`` (the spring's load
    falls as the suspension extends, the sign of its WheelLoad): both a DOF gain and a
    track gain."""
    k = 830e3
    return lenoir_normal_force(y25_2dof(), 0, ALPHA, (0.0, -k), spring_track=k)


LENOIR_CASES = {
    "seed-stick-slip": (seed_lenoir, Track((Harmonic(0.01, 2.0),)), 3.0),
    "seed-two-tone": (seed_lenoir, Track((Harmonic(0.004, 2.2), Harmonic(0.0005, 7.0, 0.4))), 2.0),
    "2dof-stick-slip": (y25_2dof_lenoir, Track((Harmonic(1.5e-3, 6.0),)), 2.0),
    "2dof-slip": (y25_2dof_lenoir, Track((Harmonic(6e-3, 6.0),)), 1.5),
}


@pytest.mark.parametrize("name", sorted(LENOIR_CASES))
def test_closed_form_equals_ivp(name):
    """Event times within 1e-9 of the shortest period and states within 1e-9 of their
    largest value (DOP853 at rtol 1e-12 reaches ~1e-11, the constant-N cases' figure)."""
    build, tr, T = LENOIR_CASES[name]
    st = build()
    cf = simulate_structure(st, tr, T)
    iv = simulate_structure_ivp(st, tr, T)
    ec = [(e.contact, e.kind) for e in cf.events]
    ei = [(e.contact, e.kind) for e in iv.events]
    assert ec == ei and len(ec) >= 2
    period = 2 * math.pi / max([2 * math.pi * float(st.natural_frequencies_hz[-1])] +
                               [c.omega for c in tr.components])
    dt = np.abs(np.array([e.t for e in cf.events]) - np.array([e.t for e in iv.events]))
    assert np.max(dt) < 1e-9 * period
    t = np.linspace(0.0, T, 801)
    a, b = cf.evaluate(t), iv.evaluate(t)
    for key in ("x", "v", "f"):
        scale = np.max(np.abs(a[key]))
        assert np.max(np.abs(a[key] - b[key])) < 1e-9 * scale, key


@pytest.mark.parametrize("name", sorted(LENOIR_CASES))
def test_energy_balance(name):
    """Delta E = W_in - D_f - D_c with the friction power f g' of the varying N, to 1e-9
    of the input work (the quadrature's own error is ~1e-13)."""
    build, tr, T = LENOIR_CASES[name]
    run = simulate_structure(build(), tr, T)
    eb = energy_balance(run)
    scale = abs(eb.input_work) + float(np.sum(eb.friction_loss)) + eb.damping_loss
    assert abs(eb.delta_energy - (eb.input_work - np.sum(eb.friction_loss) - eb.damping_loss)) < 1e-9 * scale
    assert np.all(eb.friction_loss >= 0.0)


def _fd_error(S, tr, ta, tb, x0, v0, mode0, U, h=2e-4):
    """As in test_monodromy: the monodromy over ``[ta, tb]`` against Richardson-
    extrapolated central differences of the exact flow map on the stick manifold's
    tangent space, relative to the largest scaled entry."""
    n = S.n_dofs
    D = np.r_[np.full(n, U), np.full(n, U * tr.primary.omega)]
    z0 = np.r_[x0, v0]

    def fmap(z):
        tj = simulate_structure(S, tr, tb, t0=ta, x0=z[:n], v0=z[n:], mode0=mode0)
        return np.r_[tj.final_x, tj.final_v], tj

    _, traj = fmap(z0)
    Phi = MonodromyBuilder(S, forcing_of(S, tr)).product(traj.segments, ta, tb)
    B = _tangent_basis(S, mode0)
    ex = (Phi @ (D[:, None] * B)) / D[:, None]

    def cd(step):
        out = np.zeros_like(ex)
        for c in range(B.shape[1]):
            d = D * B[:, c] * step
            out[:, c] = (fmap(z0 + d)[0] - fmap(z0 - d)[0]) / (2 * step) / D
        return out

    fd = (4.0 * cd(0.5 * h) - cd(h)) / 3.0
    return float(np.max(np.abs(ex - fd)) / np.max(np.abs(ex))), traj


@pytest.mark.parametrize("name", sorted(LENOIR_CASES))
def test_monodromy_equals_finite_differences(name):
    """Over one forcing period of a transient, containing sticks and breakaways (or
    reversals): the saltations with the varying limits and the slip stiffness. 1e-9 as
    in test_monodromy (the differences' rounding is ~1e-10)."""
    build, tr, T = LENOIR_CASES[name]
    S = build()
    run = simulate_structure(S, tr, 1.0)
    ta, tb = 1.0, 1.0 + 1.0 / tr.primary.freq_hz
    err, traj = _fd_error(S, tr, ta, tb, run.final_x, run.final_v, run.final_mode,
                          float(np.max(np.abs(run.final_x))) or 1e-3)
    assert any(ta < e.t < tb for e in traj.events)
    assert err < 1e-9


@pytest.mark.parametrize("A", [1.27, 3.0])
def test_shooting_orbit_closes_under_the_ivp_path(A):
    """The seed with the physical Lenoir sign (``N = tan(alpha)(Q_s - k u)``) at 6 Hz:
    the shooting orbit (full-period map: the law breaks the half-period symmetry),
    integrated over one period by the independent solve_ivp path, returns to its start
    within 1e-9 of its state scale."""
    from hbfric.timedomain.mdof.shooting import steady_state_structure

    osc = preset("y25-empty")
    st = lenoir_normal_force(Structure.from_oscillator(osc), 0, ALPHA, (-osc.k,))
    tr = Track.harmonic(st.amplitude_for_ratio(A, 6.0), 6.0)
    sol = steady_state_structure(st, tr)
    assert sol.status.name == "CONVERGED" and not sol.detail.symmetric
    d = sol.detail
    seg = d.trajectory.segments[0]
    iv = simulate_structure_ivp(st, tr, seg.t0 + d.period, t0=seg.t0, x0=seg.x0, v0=seg.v0)
    scale = np.r_[np.abs(seg.x0), np.abs(seg.v0) / tr.primary.omega].max()
    err = np.r_[iv.final_x - seg.x0, (iv.final_v - seg.v0) / tr.primary.omega]
    assert np.max(np.abs(err)) < 1e-9 * scale
    assert sol.floquet is not None and sol.floquet.stable

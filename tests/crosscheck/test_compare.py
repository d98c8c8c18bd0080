"""Tests of :mod:`hbfric.crosscheck.compare` (the verdict at one point) against its
docstrings and against physics that does not depend on it.

References
----------
* The exact time-domain steady state (:func:`hbfric.steady.steady_state`): compared
  with itself it is ``valid`` with zero differences, and each field moved off it by a
  stated amount moves the verdict at the stated tolerance.
* Long runs of the exact switching solver from rest and from deflected starts
  (:func:`hbfric.timedomain.simulate`, read without :mod:`hbfric.steady`): the
  attractor each reproducer's exact side reports (``long_runs.py``).

Measured when these tests were written (y25-empty unless named):

* eta0 = 27.04 mm at 1.5 Hz (A = 3): the run from rest repeats after one period to
  1e-12 (scaled) after 200 periods, with one stick and one reversal per period; the
  symmetric two-stick orbit has max |multiplier| 1.489, and a run started 1e-9 z_l off
  it leaves it, the distance growing by that factor per period;
* mu_s = 0.3, mu_k = 0.1, 1.2 Hz, A = 4: the period-2 balance differs from the exact
  orbit by 6e-10 rad (u1 phase) and 1.8e-8 rad (events).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from hbfric import crosscheck as cc
from hbfric.crosscheck.branch import PointJob, check_point
from hbfric.crosscheck.compare import distinct_attractors, equivalent_orbits, exact_topology
from hbfric.crosscheck.exact import initial_states
from hbfric.errors import ValidationError
from hbfric.harmonic_balance import HBOptions, guess_from_steady_state, solve_hb
from hbfric.model import Track, preset
from hbfric.solution import Event, EventKind, Status, Topology
from hbfric.steady import SteadyOptions, steady_state
from hbfric.timedomain import simulate

from .long_runs import MU3, TRACK_15, strobe_repeat

MODEL = preset("y25-empty")


# ----------------------------------------------------------------------------------
# compare(): the three flags and their reasons
# ----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def ss_stick():
    """An exact stick-slip steady state (6 Hz, A = 1.2: two stick sequences)."""
    ss = steady_state(MODEL, Track.harmonic(MODEL.amplitude_for_ratio(1.2, 6.0), 6.0))
    assert ss.success and ss.stick_intervals_per_period == 2
    return ss


#: the protocol fields of the compared quantities
FIELD = {"u1_amplitude_m": "u1_amplitude", "rms_acc_m_s2": "rms_acc", "peak_acc_m_s2": "peak_acc",
         "rms_dq_N": "rms_dq", "peak_dq_N": "peak_dq"}


def _with_u1_phase(ss, dphi):
    """``ss`` with its harmonic at the excitation frequency turned by ``dphi`` rad."""
    X = np.array(ss.u_harmonics)
    X[ss.period_multiple] *= np.exp(1j * dphi)
    return replace(ss, u_harmonics=X)


def test_compare_exact_values_are_valid(ss_stick):
    # the approximation that is the exact solution itself
    pc = cc.compare(ss_stick, ss_stick, cc.Tolerances(), label="hb")
    assert pc.flag == cc.VALID and pc.reasons == ()
    assert pc.td_topology == "stick-slip(2)" and pc.method == "hb"
    assert all(pc.diffs[k] == 0.0 for k in cc.QUANTITIES)
    assert pc.diffs["events_rad"] == 0.0


@pytest.mark.parametrize("key", cc.QUANTITIES)
def test_compare_relative_quantity_within_and_beyond(ss_stick, key):
    tol = cc.Tolerances(rel=1e-3)
    exact = getattr(ss_stick, FIELD[key])
    # half the tolerance: valid (0.5e-3 is far from the 1e-3 limit, rounding is 1e-16)
    pc = cc.compare(replace(ss_stick, **{FIELD[key]: exact * (1 + 0.5e-3)}), ss_stick, tol)
    assert pc.flag == cc.VALID, pc.reasons
    assert pc.diffs[key] == pytest.approx(0.5e-3, rel=1e-9)  # relative to the exact value
    # twice the tolerance: same topology, so inaccurate, and the reason names the quantity
    pc = cc.compare(replace(ss_stick, **{FIELD[key]: exact * (1 + 2e-3)}), ss_stick, tol)
    assert pc.flag == cc.INACCURATE
    assert len(pc.reasons) == 1 and key in pc.reasons[0], pc.reasons


def test_compare_phase_stick_fraction_and_events(ss_stick):
    tol = cc.Tolerances(rel=1e-3, phase_rad=1e-3, stick_fraction=1e-3)
    pc = cc.compare(_with_u1_phase(ss_stick, 2e-3), ss_stick, tol)
    assert pc.flag == cc.INACCURATE and any("u1_phase_rad" in r for r in pc.reasons)
    # a phase difference across the +-pi cut is the small difference, not 2 pi
    to_pi = math.pi - float(np.angle(ss_stick.u_harmonics[1]))
    v = _with_u1_phase(ss_stick, to_pi + 0.25e-3)  # just past +pi: its angle reads -pi + 0.25e-3
    w = _with_u1_phase(ss_stick, to_pi - 0.25e-3)  # just below +pi
    assert cc.compare(v, w, tol).diffs["u1_phase_rad"] == pytest.approx(0.5e-3, rel=1e-6)
    assert cc.compare(v, w, tol).flag == cc.VALID
    pc = cc.compare(replace(ss_stick, stick_fraction=ss_stick.stick_fraction + 2e-3), ss_stick, tol)
    assert pc.flag == cc.INACCURATE and any("stick fraction" in r for r in pc.reasons)
    shifted = replace(ss_stick, events=tuple(Event(e.phase + 2e-3, e.kind) for e in ss_stick.events))
    pc = cc.compare(shifted, ss_stick, tol)
    assert pc.flag == cc.INACCURATE and any("events_rad" in r for r in pc.reasons)
    assert pc.diffs["events_rad"] == pytest.approx(2e-3, rel=1e-6)
    # a looser stated tolerance accepts the same differences
    assert cc.compare(shifted, ss_stick, cc.Tolerances(phase_rad=3e-3)).flag == cc.VALID


FOUR_STICKS = Topology(tuple((EventKind.STICK, s) for s in (-1, 1, -1, 1)))


@pytest.mark.parametrize("approx, label", [
    (dict(topology=Topology.pure_slip()), "slip"),
    (dict(topology=Topology(())), "locked"),
    (dict(topology=FOUR_STICKS), "stick-slip(4)"),
    (dict(status=Status.NOT_CONVERGED), "not converged"),
])
def test_compare_different_topology_is_invalid(ss_stick, approx, label):
    pc = cc.compare(replace(ss_stick, **approx), ss_stick, cc.Tolerances(), label="slip-only")
    # the values are exact, yet the topology decides: invalid, naming both topologies
    assert pc.flag == cc.INVALID and pc.topology == label
    assert len(pc.reasons) == 1 and label in pc.reasons[0] and "stick-slip(2)" in pc.reasons[0], pc.reasons
    assert pc.row()["flag"] == cc.INVALID and pc.row()["method"] == "slip-only"


def test_compare_missing_value_is_not_valid(ss_stick):
    # the approximation does not provide it (nan): that is no agreement
    pc = cc.compare(replace(ss_stick, rms_dq=math.nan), ss_stick, cc.Tolerances())
    assert pc.flag == cc.INACCURATE and any("rms_dq_N" in r for r in pc.reasons)


def test_exact_failure_is_the_verdict(ss_stick):
    for status, flag in ((Status.UNBOUNDED, cc.UNBOUNDED), (Status.NO_ATTRACTOR, cc.NO_ATTRACTOR),
                         (Status.FAILED, cc.EXACT_FAILED)):
        failed = replace(ss_stick, status=status, message="from the test")
        pc = cc.compare(ss_stick, failed, cc.Tolerances())
        assert pc.flag == flag and pc.td_topology == flag and pc.reasons == ("exact: from the test",)
    with pytest.raises(ValidationError, match="exact"):
        cc.compare(ss_stick, [], cc.Tolerances())


# ----------------------------------------------------------------------------------
# Tolerances
# ----------------------------------------------------------------------------------
def test_tolerances_defaults():
    t = cc.Tolerances()
    assert (t.rel, t.phase_rad, t.stick_fraction) == (1e-3, 1e-3, 1e-3)


@pytest.mark.parametrize("field", ["rel", "phase_rad", "stick_fraction"])
@pytest.mark.parametrize("bad", [0, -1e-3, math.inf, math.nan, "1e-3", None])
def test_tolerances_reject_bad_values(field, bad):
    with pytest.raises(ValidationError) as ei:
        cc.Tolerances(**{field: bad})
    assert ei.value.field == field and field in str(ei.value)

def test_compare_zero_length_sticks_are_reversals():
    # pure sliding (6 Hz, A = 2 > A* = 1.457): two reversals per period
    ss = steady_state(MODEL, Track.harmonic(MODEL.amplitude_for_ratio(2.0, 6.0), 6.0))
    assert ss.success and ss.stick_intervals_per_period == 0 and len(ss.events) == 2
    # the same motion reported as stick-slip with two sticks of zero length: each stick
    # lists its start and end at one instant (4 events); that is the same motion
    doubled = tuple(Event(e.phase, k) for e in ss.events for k in (EventKind.STICK, EventKind.BREAKAWAY))
    v4 = replace(ss, topology=Topology.two_stick(), stick_fraction=0.0, events=doubled)
    pc = cc.compare(v4, ss, cc.Tolerances())
    assert pc.flag == cc.VALID, pc.reasons
    # a stick of real length is not a reversal: stick fraction 0.01 > 1e-3 -> invalid
    assert cc.compare(replace(v4, stick_fraction=0.01), ss, cc.Tolerances()).flag == cc.INVALID


@pytest.fixture(scope="module")
def symmetric_hb_15():
    """The HB on the symmetric two-stick orbit at 1.5 Hz, A = 3 (seeded from the first
    periodic orbit the exact search finds, which is that symmetric one)."""
    first = steady_state(MODEL, TRACK_15, SteadyOptions(attractor=False))
    assert first.success and first.stick_intervals_per_period == 2
    topo, z = guess_from_steady_state(first)
    sol = solve_hb(MODEL, TRACK_15, HBOptions(harmonics=25), topology=topo, guess=z)
    assert sol.success and sol.topology.label == "stick-slip(2)"
    return sol, first


def test_unstable_symmetric_hb_is_invalid_reason_unstable(symmetric_hb_15):
    sol, first = symmetric_hb_15
    ss = steady_state(MODEL, TRACK_15)
    pc = cc.compare(sol, ss, cc.Tolerances(), label="hb")
    assert pc.flag == cc.INVALID
    assert any(r.startswith("unstable") for r in pc.reasons), pc.reasons
    assert any(r.startswith("asymmetric") for r in pc.reasons), pc.reasons
    assert pc.td_topology == "stick-slip(1)" and pc.attractor == "stick-slip"
    assert pc.values["stable"] is False and pc.values["max_abs_multiplier"] > 1.0
    assert pc.td_values["stable"] is True and pc.td_values["symmetric"] is False
    # independent: the long run from rest settles on a period-T orbit with one stick
    # and one reversal per period (not the two sticks the HB assumes)
    d, run = strobe_repeat(MODEL, TRACK_15, 200)
    assert d[0] < 1e-9, d
    T = 1 / 1.5
    last = run.events.t > run.t_end - T
    kinds = [k for k, m in zip(run.events.kind, last) if m]
    assert kinds.count("stick") == 1 and kinds.count("reversal") == 1, kinds
    # the exact values compared are those of that orbit (its u1 to 1e-6: the run
    # repeats to 1e-9, and one period of it is the orbit up to that)
    assert pc.td_values["u1_amplitude_m"] == pytest.approx(ss.u1_amplitude, rel=1e-12)


def test_symmetric_orbit_is_left_by_the_motion(symmetric_hb_15):
    """Independent of the monodromy: a run started 1e-9 z_l off the symmetric orbit
    leaves it, the distance growing per period by the HB's max |multiplier|."""
    sol, first = symmetric_hb_15
    T = first.excitation_period
    t0, u0 = first.detail.t_section, float(first.detail.trajectory.seg_u0[0])
    run = simulate(MODEL, TRACK_15, 60 * T, u0=u0 + 1e-9 * MODEL.lock_zone, v0=0.0, t0=t0)
    e = run.evaluate(t0 + T * np.arange(61))
    dist = np.abs(e.u - u0) / MODEL.lock_zone
    rate = (dist[20] / dist[10]) ** 0.1  # linear regime: 1e-9 * 1.49^20 ~ 3e-6
    lam = sol.max_abs_multiplier
    # 1e-3: the growth read from two samples of a 1e-9 perturbation (rounding 1e-15)
    assert rate == pytest.approx(lam, rel=1e-3)
    assert dist[-1] > 1e-2  # gone: the motion does not return to the symmetric orbit


@pytest.fixture(scope="module")
def two_attractors_04():
    """y25-empty at 0.4 Hz, A = 1.5: from rest four sticks per period; from a deflected
    start two sticks per period (both period T)."""
    track = Track.harmonic(MODEL.amplitude_for_ratio(1.5, 0.4), 0.4)
    return track, cc.exact_attractors(MODEL, track, 5)


def test_coexisting_attractors_found_and_matched(two_attractors_04):
    track, states = two_attractors_04
    assert [exact_topology(s) for s in states] == ["stick-slip(4)", "stick-slip(2)"]
    assert cc.classify_attractors(states) == "several attractors"
    assert cc.classify_attractors(states[:1]) == "stick-slip"
    # an HB on the second attractor: invalid against the one from rest alone, valid
    # against the set (matched_attractor 1)
    topo, z = guess_from_steady_state(states[1])
    sol = solve_hb(MODEL, track, HBOptions(harmonics=25), topology=topo, guess=z)
    assert cc.compare(sol, states[0], cc.Tolerances()).flag == cc.INVALID
    pc = cc.compare(sol, states, cc.Tolerances())
    assert pc.flag == cc.VALID and pc.matched_attractor == 1 and pc.n_attractors == 2
    assert pc.attractor == "several attractors" and pc.row()["matched_attractor"] == 1
    # independent: long runs from rest and from the four deflected starts settle on
    # period-T orbits with four (from rest) and two stick intervals per period
    T = 2.5
    counts = []
    for u0, v0 in [(0.0, 0.0)] + initial_states(MODEL, track, 4):
        run = simulate(MODEL, track, 200 * T, u0=u0, v0=v0)
        last = run.events.t > run.t_end - T
        counts.append([k for k, m in zip(run.events.kind, last) if m].count("stick"))
        e = run.evaluate([run.t_end - T, run.t_end])
        assert abs(e.u[1] - e.u[0]) < 1e-9 * MODEL.lock_zone  # periodic by then
    assert counts[0] == 4 and 2 in counts[1:], counts


def test_mirror_image_and_locked_states_count_once():
    # the asymmetric 1.5 Hz orbit and its mirror -u(t + T/2): one attractor
    states = cc.exact_attractors(MODEL, TRACK_15, 5)
    assert len(states) == 2 and equivalent_orbits(states[0], states[1])
    assert distinct_attractors(states) == 1 and cc.classify_attractors(states) == "stick-slip"
    # below breakaway every start stays stuck where it is: the locked continuum, once
    track = Track.harmonic(MODEL.amplitude_for_ratio(0.5, 6.0), 6.0)
    states = cc.exact_attractors(MODEL, track, 5)
    assert all(s.locked for s in states) and cc.classify_attractors(states) == "locked"


def test_stick_slip_coexists_with_the_locked_state_below_breakaway():
    """mu_s/mu_k = 3, 2.417 Hz, A = 0.5: from rest the suspension stays locked, but a
    motion started deflected keeps sticking and slipping (kinetic friction is a third of
    static): 'several attractors'. Confirmed by 500-period runs from the same starts."""
    f, A = 2.417, 0.5
    track = Track.harmonic(MU3.amplitude_for_ratio(A, f), f)
    states = cc.exact_attractors(MU3, track, 5)
    assert states[0].locked and cc.classify_attractors(states) == "several attractors"
    assert any(s.success and not s.locked and s.stick_intervals_per_period == 2 for s in states)
    n_events = []
    for u0, v0 in [(0.0, 0.0)] + initial_states(MU3, track, 4):
        run = simulate(MU3, track, 500 / f, u0=u0, v0=v0)
        n_events.append(int(np.sum(run.events.t > run.t_end - 1 / f)))
    assert n_events[0] == 0 and max(n_events) == 4, n_events


def test_period2_orbit_compared_at_its_base_frequency():
    """A period-2 orbit (mu_s = 0.3, mu_k = 0.1, 1.2 Hz, A = 4; the attractor from
    rest): its balance (period_multiple 2) is ``valid`` against the exact steady state,
    the u1 phase compared at the excitation frequency (harmonic 2 of omega / 2) and the
    events in rad of (omega / 2) t (measured: 6e-10 rad, 1.8e-8 rad); the point checker
    balances the period-2 orbit itself; a period-1 claim is ``invalid`` with the reason."""
    model = preset("y25-empty").with_(mu_s=0.3, mu_k=0.1)
    track = Track.harmonic(model.amplitude_for_ratio(4.0, 1.2), 1.2)
    ss = steady_state(model, track)
    assert ss.success and ss.period_multiple == 2
    sol = solve_hb(model, track, HBOptions(harmonics=50, period_multiple=2))
    pc = cc.compare(sol, ss, cc.Tolerances(), label="hb")
    assert pc.flag == cc.VALID, pc.reasons
    assert pc.diffs["u1_phase_rad"] < 1e-7 and pc.diffs["events_rad"] < 1e-7
    pc = check_point(PointJob(model, track, "hb", 25, True, cc.Tolerances()))
    assert pc.flag == cc.VALID, pc.reasons
    pc = cc.compare(replace(sol, period_multiple=1), ss, cc.Tolerances())
    assert pc.flag == cc.INVALID and pc.reasons[0].startswith("subharmonic")


def test_point_rows_flag_wheel_unloading():
    # the cross-check CSV says where the exact orbit lifts the wheel off (dQ/Q0 >= 1)
    track = Track.harmonic(MODEL.amplitude_for_ratio(300.0, 6.0), 6.0)
    pc = check_point(PointJob(MODEL, track, "describing", 25, True, cc.Tolerances()))
    assert pc.row()["td_wheel_unloading"] is True
    pc = check_point(PointJob(MODEL, Track.harmonic(1e-3, 6.0), "describing", 25, True, cc.Tolerances()))
    assert pc.row()["td_wheel_unloading"] is False



def test_the_crosscheck_imports_only_public_names():
    """The subpackage reads other modules through their public names, and ``compare``
    reads only the protocol (it runs no solver)."""
    import ast
    from pathlib import Path

    folder = Path(cc.__file__).parent
    for path in folder.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level >= 2:
                assert not any(a.name.startswith("_") for a in node.names), (path.name, node.lineno)
                assert not (node.module or "").split(".")[-1].startswith("_"), (path.name, node.lineno)
    tree = ast.parse((folder / "compare.py").read_text())
    modules = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.level >= 2}
    assert modules == {"errors", "solution"}, modules

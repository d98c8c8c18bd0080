"""The verification battery of the N-DOF time domain: the closed-form path
(:mod:`hbfric.timedomain.mdof.phases`, :func:`hbfric.timedomain.mdof.switching.simulate_structure`)
against the independent ``solve_ivp`` path
(:func:`hbfric.timedomain.mdof.ivp.simulate_structure_ivp`) on the systems of
:data:`systems.CASES`:

==========================  =========================================================
two-mass-between            2 DOF, the contact between the masses
ground-contact              2 DOF, the contact to the ground
three-dof-two-contacts      3 DOF, two contacts (between masses, to the ground)
damped-nonproportional      2 DOF, damping not proportional to M or K, contact on the track
near-simultaneous           2 contacts whose changes are 2e-7 s apart (delayed input)
delayed-inputs              pitch and bounce on two axles, the rear one delayed
y25-2dof-stick-slip         the ``y25-2dof`` preset at 6 Hz, 566 um (stick-slip)
decoupled-seeds             two uncoupled seeds: both contacts change at the same instants
symmetric-pair              two coupled equal masses driven alike: the same, with coupling
==========================  =========================================================

Three comparisons:

* **phase by phase**: every phase of the ``solve_ivp`` run restarted in closed form
  from the same initial state, mode and time: its end state and its first event
  (the certified search of the closed form) against the ``solve_ivp`` values; this
  checks the integration and the event location of each mode alone;
* **whole runs**: the event sequences (time, contact, kind) and the states of the two
  independent paths, each with its own switching;
* **the decision rule**: the two implementations of the complementarity rule on random
  states (they must pick the same mode).

Tolerance (the issue's target): event times to 1e-9 of the shortest period of the
motion, states and forces to 1e-9 of their largest value on the span. With DOP853 at
``rtol = 1e-12`` the differences are below 2e-11 on every system, phase by phase and
over whole runs (reprint them with
``PYTHONPATH=src:. python -m tests.timedomain.mdof.test_ivp_battery``), a margin of 50,
while a wrong decision, a missed event or a sign error is O(1). Events within 1e-12 of
the shortest period count as one instant: the closed form may spread simultaneous
changes over a few ulp of time.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hbfric.solution import EventKind, Phase
from hbfric.structure import Forcing
from hbfric.errors import SolverError
from hbfric.timedomain.mdof.phases import phase_system
from hbfric.timedomain.mdof.ivp import mode_at, simulate_structure_ivp
from hbfric.timedomain.mdof.switching import resolve_mode as switching_resolve
from hbfric.timedomain.mdof.switching import simulate_structure

from .systems import CASES, ivp_run

REL = 1e-9


def _period_min(structure, track) -> float:
    w = [2 * math.pi * structure.natural_frequencies_hz[-1]] + [c.omega for c in track.components]
    return 2 * math.pi / max(w)


@pytest.fixture
def ivp_runs(solved):
    return lambda name: solved(ivp_run, name)


def _phase_errors(case, traj):
    """Largest differences, over the phases of ``traj``, between the ``solve_ivp``
    phase and the closed-form flow of the same mode from the same start: (event time
    / shortest period, end state / state scale, force / mu_s N)."""
    st, tr = case.structure, case.track
    forcing = st.forcing(tr)
    T = _period_min(st, tr)
    grid = traj.evaluate(np.linspace(traj.t0, traj.t_end, 401))
    xs, vs = np.max(np.abs(grid["x"])), np.max(np.abs(grid["v"]))
    e_t = e_x = e_v = e_f = 0.0
    n_checked = 0
    for i, seg in enumerate(traj.segments):
        if not seg.t1 > seg.t0:
            continue
        flow = phase_system(st, forcing, seg.mode).start(seg.t0, seg.x0, seg.v0)
        # the phase's first event; the contacts that entered a slip at this instant
        # (breakaway, reversal) start on the zero of their event function g' = 0
        at_boundary = tuple(e.contact for e in traj.events if e.t == seg.t0 and e.kind is not EventKind.STICK)
        ev = flow.next_event(case.t_end, started_at_boundary=at_boundary)
        if i < len(traj.segments) - 1 and traj.segments[i + 1].t0 == seg.t1 and seg.t1 < case.t_end:
            assert ev is not None, f"phase {i} ({seg.mode}) ends at {seg.t1} s in solve_ivp, never in closed form"
            e_t = max(e_t, abs(ev.t - seg.t1) / T)
        # inside the phase (at its ends the dense output belongs to the neighbours)
        ts = np.linspace(seg.t0, seg.t1, 7)[1:-1]
        x, v = flow.state(ts)
        got = traj.evaluate(ts)
        e_x = max(e_x, np.max(np.abs(got["x"] - x)) / xs)
        e_v = max(e_v, np.max(np.abs(got["v"] - v)) / vs)
        e_f = max(e_f, np.max(np.abs(got["f"] - flow.contact_force(ts)) / st.static_friction))
        n_checked += 1
    return n_checked, e_t, e_x, e_v, e_f


@pytest.mark.parametrize("name", sorted(CASES))
def test_each_phase_against_its_closed_form(name, ivp_runs):
    case = CASES[name]
    traj = ivp_runs(name)
    n, e_t, e_x, e_v, e_f = _phase_errors(case, traj)
    assert n >= 10
    assert e_t < REL, f"event time {e_t:.3g} of the shortest period"
    assert e_x < REL and e_v < REL, f"state {e_x:.3g} / {e_v:.3g}"
    assert e_f < REL, f"force {e_f:.3g} of mu_s N"


def _by_instant(events, tol: float) -> list:
    """``(t, contact, kind)`` of the events in time order, those within ``tol`` (s) of
    each other counted as one instant and put in contact order (the order in which a
    path resolves simultaneous changes, and their rounding-level spread, carry no
    meaning)."""
    evs = sorted((float(e.t), int(e.contact), EventKind(e.kind)) for e in events)
    instant, last, keyed = -1, -math.inf, []
    for e in evs:
        if e[0] - last > tol:
            instant += 1
        last = e[0]
        keyed.append(((instant, e[1]), e))
    return [e for _, e in sorted(keyed, key=lambda k: k[0])]


def _run_errors(case, ivp, ref):
    """(event count difference, event time / shortest period, state / scale, force / mu_s N)."""
    st = case.structure
    T = _period_min(st, case.track)
    ev_i, ev_r = _by_instant(ivp.events, 1e-12 * T), _by_instant(ref.events, 1e-12 * T)
    same = [(a[1], a[2]) for a in ev_i] == [(b[1], b[2]) for b in ev_r]
    e_t = max((abs(a[0] - b[0]) for a, b in zip(ev_i, ev_r)), default=0.0) / T
    ts = np.linspace(case.t0 if hasattr(case, "t0") else 0.0, case.t_end, 401)
    a, b = ivp.evaluate(ts), ref.evaluate(ts)
    e_x = np.max(np.abs(a["x"] - b["x"])) / np.max(np.abs(b["x"]))
    e_v = np.max(np.abs(a["v"] - b["v"])) / np.max(np.abs(b["v"]))
    e_f = np.max(np.abs(a["f"] - b["f"]) / st.static_friction)
    return same, len(ev_i), len(ev_r), e_t, e_x, e_v, e_f


@pytest.mark.parametrize("name", sorted(CASES))
def test_closed_form_and_solve_ivp_runs_agree(name, ivp_runs):
    case = CASES[name]
    ref = simulate_structure(case.structure, case.track, case.t_end, x0=case.x0, v0=case.v0)
    same, n_i, n_r, e_t, e_x, e_v, e_f = _run_errors(case, ivp_runs(name), ref)
    assert same, f"event sequences differ ({n_i} solve_ivp, {n_r} closed form)"
    assert n_i >= 10
    assert e_t < REL and e_x < REL and e_v < REL and e_f < REL, (e_t, e_x, e_v, e_f)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["three-dof-two-contacts", "y25-2dof-stick-slip"])
def test_long_runs_agree(name):
    """Five seconds (~240 and ~120 events): the differences do not grow with the events
    (measured 1e-12 as over one second)."""
    case = CASES[name]._replace(t_end=5.0)
    ivp = simulate_structure_ivp(case.structure, case.track, case.t_end, x0=case.x0, v0=case.v0)
    ref = simulate_structure(case.structure, case.track, case.t_end, x0=case.x0, v0=case.v0)
    same, n_i, n_r, e_t, e_x, e_v, e_f = _run_errors(case, ivp, ref)
    assert same and n_i > 100
    assert e_t < REL and e_x < REL and e_v < REL and e_f < REL, (e_t, e_x, e_v, e_f)


@pytest.mark.parametrize("name", ["three-dof-two-contacts", "delayed-inputs", "near-simultaneous"])
def test_the_two_decision_rules_agree_on_random_states(name):
    """The mode entered from random states (candidates at g' = 0, the other contacts
    slipping either way), by the ``solve_ivp`` path's rule
    (:func:`~hbfric.timedomain.mdof.ivp.mode_at`) and by the closed form's
    (:func:`~hbfric.timedomain.mdof.switching.resolve_mode`): the same on every state;
    the states are scaled so that both stick sets and releases occur."""
    case = CASES[name]
    st, tr = case.structure, case.track
    forcing = st.forcing(tr)
    rng = np.random.default_rng(12)
    m = st.n_contacts
    z = float(np.max(st.static_friction)) / float(np.linalg.eigvalsh(st.stiffness)[0])
    w = 2 * math.pi * st.natural_frequencies_hz[-1]
    kinds = set()
    for _ in range(120):
        t = float(rng.uniform(0.0, 1.0))
        x = rng.normal(size=st.n_dofs) * z
        v = rng.normal(size=st.n_dofs) * z * w
        zero = [j for j in range(m) if rng.random() < 0.7] or [0]
        # put the candidates at zero relative velocity (least-squares correction)
        WZ = st.W[:, zero]
        sdot = Forcing.signal(forcing.omegas, forcing.S[:, zero], t, 1)
        v = v - np.linalg.pinv(WZ.T) @ (WZ.T @ v - sdot)
        moving = {j: Phase(1 if rng.random() < 0.5 else -1) for j in range(m) if j not in zero}
        base = tuple(moving.get(j, Phase.STICK) for j in range(m))
        mine = mode_at(st, tr, t, x, v, moving, zero)
        theirs, _, _ = switching_resolve(st, forcing, t, x, v, base, zero)
        assert mine == theirs, (t, x, v, zero)
        kinds |= {"stick" if mine[j] == Phase.STICK else "release" for j in zero}
    assert kinds == {"stick", "release"}


if __name__ == "__main__":  # reprint the measured differences
    import time

    from hbfric.timedomain.mdof.ivp import simulate_structure_ivp as _sim

    for name, case in CASES.items():
        t = time.perf_counter()
        tr = _sim(case.structure, case.track, case.t_end, x0=case.x0, v0=case.v0)
        t_ivp = time.perf_counter() - t
        n, e_t, e_x, e_v, e_f = _phase_errors(case, tr)
        line = f"{name:26s} {len(tr.events):3d} events  ivp {t_ivp:5.2f} s  per phase: t {e_t:.1e} x {e_x:.1e} " \
               f"v {e_v:.1e} f {e_f:.1e}"
        t = time.perf_counter()
        try:
            ref = simulate_structure(case.structure, case.track, case.t_end, x0=case.x0, v0=case.v0)
        except SolverError as exc:
            print(line + f" | closed form: {exc}")
            continue
        t_cf = time.perf_counter() - t
        same, n_i, n_r, e_t, e_x, e_v, e_f = _run_errors(case, tr, ref)
        print(line + f" | runs (closed form {t_cf:5.2f} s): same events {same} ({n_i}/{n_r}) t {e_t:.1e} "
              f"x {e_x:.1e} v {e_v:.1e} f {e_f:.1e}")

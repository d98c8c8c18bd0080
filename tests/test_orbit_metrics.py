"""Tests of :mod:`hbfric.orbit_metrics` (metrics of an orbit from its closed-form pieces).

References
----------
* The exact time-domain steady state (:func:`hbfric.timedomain.steady_state`): its metrics
  are the sampled implementation (:mod:`hbfric.metrics`: composite 20-point
  Gauss-Legendre on every smooth piece, a zoomed grid search for the peaks whose
  samples sit 1e-12 s inside each piece), an independent reduction of the same orbit.
  Its segment list over one orbit period is what :func:`orbit_metrics` takes.
* The trajectory's own closed form evaluated exactly at an event (the one-sided value
  the peak must equal when the peak sits at a jump).
* The harmonic balance's sampled metrics and consistency check
  (``harmonic_balance.check_solution``, 360 samples per period), and the exact steady
  state at the same point (the balance's own accuracy bounds what an orbit assembled
  from its events can reach).

Measured (relative; this file's cases, when it was written):

* shooting orbits, both ways: harmonics of u, F, z'', dQ and rms within 1.5e-14; peaks
  within 1.3e-14, except where the peak sits at a jump (stick-slip, period-2: 6.6e-12,
  2.8e-12), where the sampled search stops 1e-12 s before the event and under-reads by
  |x'| 1e-12 s; the closed form there equals the trajectory's one-sided value to 1e-14;
* closed-form integrals against the certified Gauss-Legendre path: within 1.5e-14;
* harmonic balance, pure sliding (H = 21): every metric within 4e-15 of the sampled
  one; stick-slip (6 Hz, 566 um, H = 25): against the exact steady state rms z''
  9.9e-10 (sampled 2.5e-9), rms dQ 6.4e-10 (1.9e-9), peak z'' 1.1e-9 (2.2e-10), u1 9e-8
  (3.2e-8 from the balance's own coefficients); period-2 (MU3, 1.2 Hz, A = 4, H = 16):
  rms z'' 5.9e-7 (sampled 8.6e-8), peaks 3.7e-7 (1.2e-6). Either reduction carries the
  balance's own error; neither is uniformly the closer.
"""

from __future__ import annotations

import math

import re

import numpy as np
import pytest

import hbfric
from hbfric.harmonic_balance import HBOptions, Topology, check_solution, solve_hb
from hbfric.model import Harmonic
from hbfric.orbit_metrics import _Pieces, nondimensional_system, orbit_metrics, segments_of_hb
from hbfric.stability import Segment, segments_of_trajectory
from hbfric.timedomain import steady_state

Y25 = hbfric.preset("y25-empty")
MU3 = Y25.with_(mu_s=0.3, mu_k=0.1)

#: harmonics and rms both ways: measured <= 1.5e-14 (rounding of sums over ~25 terms)
TOL_INTEGRALS = 1e-13
#: peaks against the sampled search: its own stated error (1e-12 s inside a jump)
TOL_PEAKS_SAMPLED = 2e-11

CASES = {
    "stick-slip": (Y25, hbfric.Track.harmonic(566e-6, 6.0)),
    "slip": (Y25, hbfric.Track.harmonic(2e-3, 6.0)),
    "locked": (Y25, hbfric.Track.harmonic(400e-6, 6.0)),
    "period-2": (MU3, hbfric.Track.harmonic(MU3.amplitude_for_ratio(4.0, 1.2), 1.2)),
    "two-harmonic": (Y25, hbfric.Track((Harmonic(700e-6, 6.0), Harmonic(60e-6, 18.0, 0.4)))),
    "near-resonant": (Y25, hbfric.Track.harmonic(Y25.amplitude_for_ratio(1.5, 2.6), 2.6)),
}


def _rel(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b)) / max(float(np.max(np.abs(b))), 1e-300))


@pytest.fixture(scope="module")
def shooting():
    """name -> (steady state, its segments over one orbit period, the orbit period)."""
    out = {}
    for name, (model, track) in CASES.items():
        ss = steady_state(model, track)
        assert ss.success, ss.message
        P = ss.detail.period
        out[name] = (ss, segments_of_trajectory(ss.detail.trajectory, ss.detail.t_section, P), P)
    return out


@pytest.mark.parametrize("name", list(CASES))
def test_shooting_orbit_metrics_match_the_sampled_reduction(shooting, name):
    ss, segs, P = shooting[name]
    model, track = CASES[name]
    H = len(ss.u_harmonics) - 1
    om = orbit_metrics(model, track, segs, P, H)
    for key in ("u_harmonics", "F_harmonics", "acc_harmonics", "dq_harmonics", "rms_acc", "rms_dq"):
        assert _rel(getattr(om, key), getattr(ss, key)) < TOL_INTEGRALS, key
    for key in ("peak_u", "peak_acc", "peak_dq"):
        assert _rel(getattr(om, key), getattr(ss, key)) < TOL_PEAKS_SAMPLED, key
    assert om.dq_over_q0 == pytest.approx(om.peak_dq / model.Q0, rel=1e-15)
    assert om.stick_fraction == pytest.approx(ss.stick_fraction, abs=1e-14)
    # an exact orbit closes (every piece ends where the next starts) and is consistent
    assert om.violations == ()
    assert om.closure_u_m < 1e-12 * model.lock_zone
    assert om.closure_v_m_s < 1e-12 * model.lock_zone * track.primary.omega


def test_the_cases_cover_the_orbit_kinds(shooting):
    kinds = {name: sorted({s.phase for s in segs}) for name, (_, segs, _) in shooting.items()}
    assert kinds["locked"] == [0] and kinds["slip"] == [-1, 1] and 0 in kinds["stick-slip"]
    assert shooting["period-2"][0].period_multiple == 2
    ss, segs, _ = shooting["near-resonant"]
    assert _Pieces(*CASES["near-resonant"], segs).special  # the resonance-exact terms are exercised
    assert not _Pieces(*CASES["stick-slip"], shooting["stick-slip"][1]).special


@pytest.mark.parametrize("name", ["stick-slip", "slip", "locked", "period-2", "two-harmonic"])
def test_closed_form_integrals_match_gauss_legendre(shooting, name):
    ss, segs, P = shooting[name]
    model, track = CASES[name]
    a = orbit_metrics(model, track, segs, P, 25)
    b = orbit_metrics(model, track, segs, P, 25, quadrature=True)
    assert a.quadrature_nodes == 0 and b.quadrature_nodes > 0
    for key in ("u_harmonics", "F_harmonics", "acc_harmonics", "dq_harmonics", "rms_acc", "rms_dq"):
        assert _rel(getattr(a, key), getattr(b, key)) < TOL_INTEGRALS, key


@pytest.mark.parametrize("name", ["stick-slip", "period-2"])
def test_a_peak_at_a_jump_is_the_one_sided_value_at_the_event(shooting, name):
    # the largest |z''| of these orbits sits at an event where z'' jumps (a breakaway at
    # 6 Hz, 566 um: (mu_s - mu_k) N / M; a reversal on the period-2 orbit: 2 mu_k N / M),
    # reached from the piece that ends there: the trajectory's closed form at the event
    # instant itself is that one-sided limit
    ss, segs, P = shooting[name]
    model, track = CASES[name]
    om = orbit_metrics(model, track, segs, P, 25)
    ends = np.array([s.t1 for s in segs if s.t1 > s.t0])
    at_events = np.abs(ss.detail.trajectory.evaluate(ends).z_acc)
    assert om.peak_acc == pytest.approx(float(np.max(at_events)), rel=1e-13)
    assert om.peak_acc >= ss.peak_acc  # the sampled search reads just inside the piece


def _hb_pieces(model, track, H, **kw):
    sol = solve_hb(model, track, HBOptions(harmonics=H), **kw)
    return sol, orbit_metrics(model, track, segments_of_hb(sol), sol.period, H)


@pytest.mark.parametrize("amp", [1e-3, 2e-3, 5e-3])
def test_hb_pure_slip_metrics_match_the_sampled_ones(amp):
    # pure sliding: the tailed balance is exact, so both reductions of it agree to rounding
    tr = hbfric.Track.harmonic(amp, 6.0)
    sol, om = _hb_pieces(Y25, tr, 21)
    for key in ("u_harmonics", "F_harmonics", "acc_harmonics", "dq_harmonics", "rms_acc", "rms_dq",
                "peak_u", "peak_acc", "peak_dq"):
        assert _rel(getattr(om, key), getattr(sol, key)) < TOL_INTEGRALS, key
    assert om.violations == () and om.closure_u_m < 1e-12 * Y25.lock_zone


def test_hb_stick_slip_metrics_are_as_close_to_the_exact_orbit_as_the_balance():
    # the orbit assembled from the balance's events carries the balance's error: at
    # H = 25 on 6 Hz, 566 um the README quotes 2.5e-9 for rms z''; measured 9.9e-10 (rms),
    # 1.1e-9 (peaks), 9e-8 (u1); tolerances ~4x the measured values
    tr = hbfric.Track.harmonic(566e-6, 6.0)
    ss = steady_state(Y25, tr)
    sol, om = _hb_pieces(Y25, tr, 25)
    assert om.violations == ()
    for key, tol in (("rms_acc", 4e-9), ("rms_dq", 4e-9), ("peak_acc", 5e-9), ("peak_dq", 5e-9),
                     ("acc_harmonics", 1e-8), ("dq_harmonics", 1e-8), ("F_harmonics", 1e-8)):
        assert _rel(getattr(om, key), getattr(ss, key)) < tol, key
    assert _rel(abs(om.u_harmonics[1]), ss.u1_amplitude) < 4e-7
    assert om.stick_fraction == pytest.approx(ss.stick_fraction, abs=1e-8)
    # the pieces close up to the balance's error (1.6e-9 z_l measured)
    assert om.closure_u_m < 1e-8 * Y25.lock_zone


def test_hb_period_two_metrics_match_the_exact_period_two_orbit(shooting):
    # H = 16 at base frequency omega / 2: the balance's own (sampled) metrics are within
    # 1.2e-6 of the exact period-2 orbit; the orbit from its events within 5.9e-7 (measured)
    ss, _, _ = shooting["period-2"]
    model, track = CASES["period-2"]
    sol = solve_hb(model, track, HBOptions(harmonics=16, period_multiple=2))
    om = orbit_metrics(model, track, segments_of_hb(sol), sol.period, 16)
    assert om.violations == ()
    for key in ("rms_acc", "rms_dq", "peak_acc", "peak_dq", "peak_u"):
        assert _rel(getattr(om, key), getattr(ss, key)) < 2e-6, key
    # the balance's event instants at H = 16: 2.7e-6 of the period (measured)
    assert om.stick_fraction == pytest.approx(ss.stick_fraction, abs=1e-5)
    assert om.stick_fraction == pytest.approx(sol.stick_fraction, abs=1e-14)


def _verdict_pairs():
    """(solution, closed-form violations, sampled violations) of inconsistent and
    consistent balances."""
    ref = _unknowns(solve_hb(Y25, hbfric.Track.harmonic(900e-6, 6.0), HBOptions(harmonics=21)))[0]
    two_sol = solve_hb(Y25, hbfric.Track.harmonic(566e-6, 6.0), HBOptions(harmonics=21))
    two_z = _unknowns(two_sol)[0]
    out = []
    for amp, topo, guess in ((800e-6, Topology.pure_slip(), ref),          # a reversal that would stick
                             (700e-6, Topology(()), [0.0]),                # locked above breakaway
                             (700e-6, two_sol.topology, two_z),            # consistent stick-slip
                             (900e-6, two_sol.topology, two_z),            # stick intervals out of order
                             (1.5e-3, Topology.pure_slip(), ref)):         # consistent slip
        tr = hbfric.Track.harmonic(amp, 6.0)
        s = solve_hb(Y25, tr, HBOptions(harmonics=21), topology=topo, guess=guess)
        assert s.residual < 1e-10
        om = orbit_metrics(Y25, tr, segments_of_hb(s), s.period, 21)
        z, nd = _unknowns(s)
        out.append((s, om.violations, check_solution(s.topology, z, nd, 21, True)))
    return out


def test_consistency_verdicts_match_the_sampled_check():
    pairs = _verdict_pairs()
    assert [bool(a) for _, a, _ in pairs] == [True, True, False, True, False]
    for _, a, b in pairs:
        # the same assumptions fail, named in the same words and order; a piece is
        # numbered from where each construction starts the cycle (the solution's segment
        # list and the balance's piece table may start at different events)
        assert [re.sub(r"piece \d+", "piece #", v) for v in a] == [re.sub(r"piece \d+", "piece #", v) for v in b]


def test_a_wrong_slip_direction_is_reported():
    # the exact pure-slip orbit with the direction labels swapped: every slip then
    # starts at rest and moves against its label
    tr = hbfric.Track.harmonic(2e-3, 6.0)
    ss = steady_state(Y25, tr)
    P = ss.detail.period
    segs = segments_of_trajectory(ss.detail.trajectory, ss.detail.t_section, P)
    om = orbit_metrics(Y25, tr, segs, P, 7)
    assert om.violations == ()
    bad = [Segment(-s.phase, s.t0, s.t1, s.u0) for s in segs]
    om = orbit_metrics(Y25, tr, bad, P, 7)
    assert any(v.startswith("slip") and "wrong sign" in v for v in om.violations), om.violations


def test_out_of_order_pieces_give_no_metrics():
    tr = hbfric.Track.harmonic(2e-3, 6.0)
    P = 1 / 6.0
    om = orbit_metrics(Y25, tr, [Segment(1, 0.0, 0.1, 0.0), Segment(-1, 0.1, 0.05, 0.0)], P, 5)
    assert om.violations[0].startswith("events out of order")
    assert math.isnan(om.rms_acc) and np.all(np.isnan(om.u_harmonics))


def _unknowns(sol):
    """(z, nondimensional parameters) of an event-HB solution."""
    d = getattr(sol, "detail", None)
    if d is not None and hasattr(d, "nondim"):
        return d.z, d.nondim
    return sol.z, sol._nd


def test_the_check_in_the_balances_own_units_is_the_si_check():
    # nondimensional_system: time tau, x in z_l, forces in mu_s N; the same orbit, so
    # the same verdicts in the same words (tau and the force ratios are unit-free)
    for s, si, _ in _verdict_pairs():
        z, nd = _unknowns(s)
        segs = segments_of_hb(s)
        w = s.omega_base
        model, track = nondimensional_system(nd.Omega, nd.zeta, nd.r, nd.p, nd.alpha, nd.beta)
        assert model.lock_zone == 1.0 and model.omega0 == pytest.approx(1.0 / nd.Omega, rel=1e-15)
        nseg = [Segment(g.phase, g.t0 * w, g.t1 * w, g.u0 / Y25.lock_zone) for g in segs]
        assert orbit_metrics(model, track, nseg, 2 * math.pi, 1, integrals=False).violations == si

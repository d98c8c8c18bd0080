"""Tests of :mod:`hbfric.crosscheck.branch` (a branch checked point by point) against
its docstrings and against physics that does not depend on it.

References
----------
* The exact time-domain steady state at each point, whose *classification* (locked /
  stick-slip / slip) is the truth the flags must follow.
* The stick law: locked for ``A <= 1``.
* Long runs of the exact switching solver (``long_runs.py``).

Measured when this file was written (Y25 empty, H = 25, tailed, default tolerances):

* default 6 Hz branch (A 0..5): all 50 checked points ``valid``; the largest
  differences (stick-slip near breakaway) are ~4e-8 relative (u1 amplitude) and
  ~1e-8 rad (events), far inside the 1e-3 defaults;
* slip-only HB along the same branch: ``invalid`` at every locked and stick-slip point
  (not converged up to A ~ 1.29, pure sliding above), ``valid`` in pure slip and at the
  located topology change A* = 1.45689 (exact stick fraction 1e-12).

Regressions: the topology-change point (zero-length stick, four coincident events
against two reversals) is ``valid``; the breakaway point ``A == 1.0`` is locked in both
(a holding force above mu_s N by rounding only does not break a stick).
"""

from __future__ import annotations

import csv
import dataclasses
import json

import numpy as np
import pytest

from hbfric import crosscheck as cc
from hbfric.cli import main
from hbfric.continuation import Branch, continue_amplitude
from hbfric.crosscheck.branch import PointJob, branch_point, check_point
from hbfric.errors import ValidationError
from hbfric.io import save_result
from hbfric.model import Track, preset
from hbfric.steady import steady_state
from hbfric.timedomain import simulate

from .long_runs import MU3, strobe_repeat

MODEL = preset("y25-empty")

#: a zero-length stick (stick fraction at rounding level) marks a located topology
#: change: the exact stick fractions there are ~5e-13 (compare.ZERO_STICK_FRACTION)
BOUNDARY_SF = 1e-9


def _sticks(topology: str) -> bool:
    return topology == "locked" or topology.startswith("stick-slip")


def _is_boundary(p) -> bool:
    """A located topology change: the exact motion has stick intervals of zero length."""
    return p.td_topology.startswith("stick-slip") and p.td_values["stick_fraction"] <= BOUNDARY_SF


# ----------------------------------------------------------------------------------
# the branch cross-check against the exact classification
# ----------------------------------------------------------------------------------
def test_hb_branch_6hz_flags_follow_exact_classification(branch6, checks6):
    c = checks6["hb"]
    assert c.method == "hb"
    # every point with a track (A = 0 is a flat track and is skipped) is checked once
    assert len(c.points) == int(np.sum(branch6["amp_m"] > 0))
    pts = [p for p in c.points if p.A >= 1.0 - 1e-9]  # A in [1, 5], the breakaway point included
    assert len(pts) >= 40
    kinds = {p.td_topology for p in pts}
    assert {"slip", "stick-slip(2)"} <= kinds  # the range really crosses the stick-slip region
    for p in pts:
        ctx = (p.A, p.topology, p.td_topology, p.reasons)
        assert _sticks(p.topology) == _sticks(p.td_topology), ctx
        assert p.flag == cc.VALID, ctx
        assert p.reasons == (), ctx
    # and the locked stretch below breakaway is valid too (exact in both)
    below = [p for p in c.points if p.A < 1.0 - 1e-9]
    assert below and all(p.td_topology == "locked" and p.flag == cc.VALID for p in below)


def test_hb_branch_differences_are_small_not_just_flagged(checks6):
    # the flag says "within 1e-3"; the event HB is exact up to the Newton tolerance, so
    # the differences are far smaller: 1e-6 leaves 25x margin on the measured 4e-8
    for p in checks6["hb"].points:
        for k in cc.QUANTITIES:
            assert p.diffs[k] <= 1e-6, (p.A, k, p.diffs[k])
        assert p.diffs["stick_fraction"] <= 1e-6, p.A


def test_slip_only_invalid_exactly_where_time_domain_sticks(checks6):
    c = checks6["slip-only"]
    interior = [p for p in c.points if not _is_boundary(p)]
    n_stick = sum(p.td_topology != "slip" for p in interior)
    n_slip = sum(p.td_topology == "slip" for p in interior)
    assert n_stick >= 10 and n_slip >= 10  # both regimes are represented
    for p in interior:
        ctx = (p.A, p.topology, p.td_topology, p.flag, p.reasons)
        if p.td_topology != "slip":
            assert p.flag == cc.INVALID, ctx
            assert any("topology" in r for r in p.reasons), ctx
        else:
            # pure sliding: the slip-only assumption is right and the tailed HB exact
            assert p.flag == cc.VALID, ctx
    # at the located topology change (zero-length stick) either side is right (compare()
    # docstring): the slip-only reversals are the exact motion there, so valid
    bnd = [p for p in c.points if _is_boundary(p)]
    assert bnd, "the branch locates the topology change at A* = 1.457"
    for p in bnd:
        assert p.flag == cc.VALID, (p.A, p.reasons)


def test_describing_function_not_valid_in_stick_slip(checks6):
    c = checks6["describing"]
    ss_pts = [p for p in c.points if p.td_topology.startswith("stick-slip") and not _is_boundary(p)]
    assert len(ss_pts) >= 10
    for p in ss_pts:
        assert p.flag in (cc.INACCURATE, cc.INVALID), (p.A, p.topology, p.reasons)
        assert p.reasons, p.A  # a non-valid flag always says why
    # in the locked state the describing function is exact (u = 0): valid there
    locked = [p for p in c.points if p.td_topology == "locked"]
    assert locked and all(p.flag == cc.VALID for p in locked)
    # and its values at stick-slip are far off (the paper's point), not marginally:
    # the measured u1 error near breakaway is > 100 %
    assert max(p.diffs["u1_amplitude_m"] for p in ss_pts) > 0.5


def test_crosscheck_branch_indices_and_validation(branch6):
    n = len(branch6)
    sub = cc.crosscheck_branch(branch6, MODEL, indices=[n - 1, n - 2], workers=1)
    assert [p.A for p in sub.points] == pytest.approx([branch6["A"][n - 1], branch6["A"][n - 2]], rel=0, abs=0)
    with pytest.raises(ValidationError, match="method"):
        cc.crosscheck_branch(branch6, MODEL, method="nope")
    with pytest.raises(ValidationError, match="indices"):
        cc.crosscheck_branch(branch6, MODEL, indices=[n])

# ----------------------------------------------------------------------------------
# files
# ----------------------------------------------------------------------------------
def _read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_crosscheck_save_csv_and_sidecar(checks6, tmp_path):
    c = checks6["slip-only"]
    p_csv, p_json = save_result(c, tmp_path / "cc.csv")
    rows = _read_csv(p_csv)
    assert len(rows) == len(c.points)
    head = list(rows[0])
    for k in ("freq_hz", "amp_m", "A", "topology", "td_topology", "flag", "reasons"):
        assert k in head, k
    for k in cc.QUANTITIES + ("u1_phase_rad", "stick_fraction"):
        assert k in head and "td_" + k in head and "diff_" + k in head, k
    assert "diff_events_rad" in head
    # the rows carry the flags of the objects, in order
    assert [r["flag"] for r in rows] == list(c.flags)
    assert float(rows[-1]["td_rms_acc_m_s2"]) == pytest.approx(c.points[-1].td_values["rms_acc_m_s2"], rel=1e-12)
    side = json.loads(p_json.read_text())
    assert side["method"] == "slip-only"
    assert side["tolerances"] == {"rel": 1e-3, "phase_rad": 1e-3, "stick_fraction": 1e-3}
    assert sum(side["flags"].values()) == len(c.points)
    assert side["flags"]["invalid"] == int(np.sum(c.flags == cc.INVALID))

# ----------------------------------------------------------------------------------
# CLI
# ----------------------------------------------------------------------------------
def test_cli_crosscheck_on_saved_branch(tmp_path, capsys):
    br = continue_amplitude(MODEL, 6.0, 1.2, 1.8)  # across the no-stick boundary A* = 1.457
    br_csv, _ = br.save(tmp_path / "branch.csv")
    assert Branch.load(br_csv).meta["model"]["name"] == "y25-empty"
    out = tmp_path / "cc.csv"
    code = main(["crosscheck", "--branch", str(br_csv), "--method", "slip-only", "--workers", "1",
                 "--csv", str(out)])
    o, e = capsys.readouterr()
    assert code == 0, e
    assert "slip-only" in o and str(out) in o
    rows = _read_csv(out)
    assert len(rows) == len(br)
    head = list(rows[0])
    for k in ("u1_amplitude_m", "td_u1_amplitude_m", "diff_u1_amplitude_m", "rms_dq_N", "td_rms_dq_N",
              "diff_rms_dq_N", "flag"):
        assert k in head, k
    for r in rows:
        if r["td_topology"] == "slip":
            assert r["flag"] == "valid", r
        elif float(r["td_stick_fraction"]) > BOUNDARY_SF:
            assert r["flag"] == "invalid", r
    assert {"valid", "invalid"} <= {r["flag"] for r in rows}
    side = json.loads((tmp_path / "cc.csv.json").read_text())
    assert side["tolerances"]["rel"] == 1e-3 and side["method"] == "slip-only"


def test_cli_crosscheck_tolerance_options_reach_the_output(tmp_path, capsys):
    br = continue_amplitude(MODEL, 6.0, 2.0, 2.2)
    br_csv, _ = br.save(tmp_path / "b.csv")
    out = tmp_path / "cc.csv"
    code = main(["crosscheck", "--branch", str(br_csv), "--method", "describing", "--rtol", "0.5",
                 "--phase-tol", "0.5", "--workers", "1", "--csv", str(out)])
    assert code == 0, capsys.readouterr().err
    side = json.loads((tmp_path / "cc.csv.json").read_text())
    assert side["tolerances"] == {"rel": 0.5, "phase_rad": 0.5, "stick_fraction": 1e-3}
    # in pure slip at A ~ 2 the describing function is off by ~8 %: valid at 50 %
    assert {r["flag"] for r in _read_csv(out)} == {"valid"}


def test_topology_change_point_is_valid_either_side():
    br = continue_amplitude(MODEL, 9.0, 1.5, 1.62)  # across A* = 1.5604 at 9 Hz
    c = cc.crosscheck_branch(br, MODEL, workers=1)
    assert [p.flag for p in c.points] == [cc.VALID] * len(c.points), [(p.A, p.flag, p.reasons) for p in c.points]


def test_breakaway_point_of_branch_started_at_one_is_valid():
    br = continue_amplitude(MODEL, 6.0, 1.0, 1.05)
    assert br["A"][0] == 1.0 and br["topology"][0] == "locked"
    c = cc.crosscheck_branch(br, MODEL, indices=[0], workers=1)
    assert c.points[0].flag == cc.VALID, c.points[0].reasons

def test_subharmonic_attractor_makes_period_one_approximations_invalid():
    # the describing function is period-T by construction: invalid; the event-based HB
    # balances the period-3 orbit the motion settles on (period_multiple 3): valid
    f, A = 0.5, 5.0
    track = Track.harmonic(MU3.amplitude_for_ratio(A, f), f)
    pc = check_point(PointJob(MU3, track, "describing", 25, True, cc.Tolerances()))
    assert pc.flag == cc.INVALID and pc.attractor == "subharmonic 3", pc.reasons
    assert pc.reasons[0].startswith("subharmonic") and "3 T" in pc.reasons[0]
    assert pc.td_values["period_multiple"] == 3 and pc.td_topology.endswith("period 3")
    hb = check_point(PointJob(MU3, track, "hb", 25, True, cc.Tolerances()))
    assert hb.flag == cc.VALID and hb.attractor == "subharmonic 3", hb.reasons
    assert hb.values["period_multiple"] == 3
    # the harmonic compared is the one at the excitation frequency: X_3 of the 3 T orbit
    ss = steady_state(MU3, track)
    assert pc.td_values["u1_amplitude_m"] == abs(ss.u_harmonics[3])
    # independent: the run from rest repeats after 3 periods, not after 1 or 2
    d, _ = strobe_repeat(MU3, track, 300)
    assert d[2] < 1e-8 and d[0] > 0.1 and d[1] > 0.1, d


def test_branch_crosscheck_with_attractors_on_a_locked_and_slip_branch(branch6):
    c = cc.crosscheck_branch(branch6, MODEL, method="hb", indices=[0, 10, len(branch6) - 1], attractors=True,
                             n_starts=3)
    assert all(p.flag == cc.VALID for p in c.points), [p.reasons for p in c.points]
    assert c.meta["exact_side"].startswith("the orbit reached from rest and")


def test_branch_on_the_unstable_symmetric_family_is_flagged_unstable():
    """The continuation reproducer (mu_s/mu_k = 3, 1.5 Hz, A = 1..2: every point
    'consistent stick-slip(2)'): the branch file keeps no stability, so the cross-check
    re-solves each point from its own events and forms its monodromy."""
    br = continue_amplitude(MU3, 1.5, 1.0, 2.0)
    assert set(br["topology"]) <= {"locked", "stick-slip(2)"}
    idx = [int(np.argmin(np.abs(br["A"] - a))) for a in (1.0, 1.5, 1.95)]
    c = cc.crosscheck_branch(br, MU3, method="hb", indices=idx, workers=1)
    locked, mid, top = c.points
    assert locked.flag == cc.VALID and locked.values["stable"] is True
    for p in (mid, top):
        assert p.flag == cc.INVALID and p.values["stable"] is False and p.values["symmetric"] is True
        assert any(r.startswith("unstable") for r in p.reasons) and p.td_topology == "stick-slip(1)"
        # independent: the long run from rest at that point has one stick per period
        track = Track.harmonic(p.amp_m, p.freq_hz)
        run = simulate(MU3, track, 200 / 1.5)
        last = run.events.t > run.t_end - 1 / 1.5
        assert [k for k, m in zip(run.events.kind, last) if m].count("stick") == 1
    # a branch without stability columns (a file written without them): the cross-check
    # re-solves the balance at each point's own events; its multipliers agree with the
    # continuation's (1e-6: both from the tailed balance, exact to ~1e-9)
    cols = {k: v for k, v in br.columns.items() if k not in ("stable", "max_abs_multiplier")}
    bare = dataclasses.replace(br, columns=cols)
    c2 = cc.crosscheck_branch(bare, MU3, method="hb", indices=idx, workers=1)
    for p, q in zip(c.points, c2.points):
        assert q.flag == p.flag and q.values["stable"] == p.values["stable"]
        if p.values["stable"] is False:
            assert q.values["max_abs_multiplier"] == pytest.approx(p.values["max_abs_multiplier"], rel=1e-6)




def test_branch_point_is_the_branch_row(branch6):
    """A branch row read as a periodic solution keeps the row's values, events and
    stability; its topology is rebuilt from the events (the label of the row)."""
    for i in (5, 20, len(branch6) - 1):
        sol, seed = branch_point(branch6, i, MODEL)
        assert sol.topology.label == branch6["topology"][i]
        assert sol.u1_amplitude == branch6["u1_amplitude_m"][i] and sol.rms_dq == branch6["rms_dq_N"][i]
        assert sol.u1_phase == pytest.approx(branch6["u1_phase_rad"][i], abs=1e-15)
        assert [e.phase for e in sol.events] == pytest.approx(sorted(branch6.event_tau[i]), abs=0)
        assert sol.stable == bool(branch6["stable"][i])
        assert (seed is None) == sol.locked

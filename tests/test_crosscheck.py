"""Tests of :mod:`hbfric.crosscheck` (the verdict on an approximation) against its
docstrings and against physics that does not depend on it.

References
----------
* The exact time-domain steady state (:func:`hbfric.steady.steady_state`), which the
  module runs itself; here its *classification* (locked / stick-slip / slip) is the
  truth the flags must follow.
* Den Hartog's closed-form non-stop solution and its no-stick threshold
  (``tests/den_hartog.py``, a colleague's derivation that does not import the
  package): the closed-form boundary of the map and the bisection on the exact steady
  state must both agree with it.
* The stick law of READING-NOTES.md: locked for ``A <= 1``.

Measured when this file was written (Y25 empty, H = 25, tailed, default tolerances):

* default 6 Hz branch (A 0..5): all 50 checked points ``valid``; the largest
  differences (stick-slip near breakaway) are ~4e-8 relative (u1 amplitude) and
  ~1e-8 rad (events), far inside the 1e-3 defaults;
* slip-only HB along the same branch: ``invalid`` at every locked and stick-slip point
  (not converged up to A ~ 1.29, pure sliding above), ``valid`` in pure slip and at the
  located topology change A* = 1.45689 (exact stick fraction 1e-12);
* computed vs closed-form no-stick boundary on the map: <= 3.7e-10 relative (the
  bisection runs to 1e-9 in amplitude); closed form vs den_hartog.py: bit-identical.

Regressions at the end, for three defects found by these tests and fixed in the code:
the topology-change point (zero-length stick, four coincident events against two
reversals) is ``valid``; the breakaway point ``A == 1.0`` is locked in both (a holding
force above mu_s N by rounding only does not break a stick); a malformed
``--scheduler`` address is one error line.
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from den_hartog import for_model, no_stick_threshold_amplitude
from hbfric import crosscheck as cc
from hbfric.cli import main
from hbfric.continuation import Branch, continue_amplitude
from hbfric.errors import ValidationError
from hbfric.model import Track, preset
from hbfric.steady import steady_state

MODEL = preset("y25-empty")

#: a zero-length stick (stick fraction at rounding level) marks a located topology
#: change: the exact stick fractions there are ~5e-13, the compare() docstring uses 1e-9
BOUNDARY_SF = 1e-9
#: the issue asks the map's no-stick boundary to agree with the closed form to 1e-6
RTOL_BOUNDARY = 1e-6
#: closed form in crosscheck vs the same formula coded independently in den_hartog.py:
#: a few rounding errors of a dozen flops
RTOL_CLOSED = 1e-12


def _sticks_td(td_topology: str) -> bool:
    return td_topology == "locked" or td_topology.startswith("stick-slip")


def _sticks_approx(topology: str) -> bool:
    return topology == "locked" or topology.startswith("stick-slip")


def _is_boundary(p) -> bool:
    """A located topology change: the exact motion has stick intervals of zero length."""
    return p.td_topology.startswith("stick-slip") and p.td_values["stick_fraction"] <= BOUNDARY_SF


# ----------------------------------------------------------------------------------
# fixtures: the default 6 Hz branch and its three cross-checks
# ----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def branch6():
    return continue_amplitude(MODEL, 6.0, 0.0, 5.0)


@pytest.fixture(scope="module")
def checks6(branch6):
    return {m: cc.crosscheck_branch(branch6, MODEL, method=m, workers=1) for m in ("hb", "slip-only", "describing")}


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
        assert _sticks_approx(p.topology) == _sticks_td(p.td_topology), ctx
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
# compare(): the three flags and their reasons
# ----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def ss_stick():
    """An exact stick-slip steady state (6 Hz, A = 1.2: two stick sequences)."""
    ss = steady_state(MODEL, Track.harmonic(MODEL.amplitude_for_ratio(1.2, 6.0), 6.0))
    assert ss.success and ss.stick_intervals_per_period == 2
    return ss


def _exact_values(ss) -> dict:
    """The approximation that is the exact solution itself."""
    return {
        "topology": f"stick-slip({ss.stick_intervals_per_period})" if ss.stick_intervals_per_period else "slip",
        "u1_amplitude_m": ss.u1_amplitude, "u1_phase_rad": float(np.angle(ss.u_harmonics[1])),
        "rms_acc_m_s2": ss.rms_acc, "peak_acc_m_s2": ss.peak_acc, "rms_dq_N": ss.rms_dq, "peak_dq_N": ss.peak_dq,
        "stick_fraction": ss.stick_fraction,
        "event_phases_rad": [e.phase for e in ss.events],
    }


def test_compare_exact_values_are_valid(ss_stick):
    pc = cc.compare(_exact_values(ss_stick), ss_stick, cc.Tolerances(), "hb")
    assert pc.flag == cc.VALID and pc.reasons == ()
    assert pc.td_topology == "stick-slip(2)"
    assert all(pc.diffs[k] == 0.0 for k in cc.QUANTITIES)
    assert pc.diffs["events_rad"] == 0.0


@pytest.mark.parametrize("key", cc.QUANTITIES)
def test_compare_relative_quantity_within_and_beyond(ss_stick, key):
    tol = cc.Tolerances(rel=1e-3)
    v = _exact_values(ss_stick)
    # half the tolerance: valid (0.5e-3 is far from the 1e-3 limit, rounding is 1e-16)
    v[key] *= 1 + 0.5e-3
    pc = cc.compare(v, ss_stick, tol, "hb")
    assert pc.flag == cc.VALID, pc.reasons
    assert pc.diffs[key] == pytest.approx(0.5e-3, rel=1e-9)  # relative to the exact value
    # twice the tolerance: same topology, so inaccurate, and the reason names the quantity
    v[key] = _exact_values(ss_stick)[key] * (1 + 2e-3)
    pc = cc.compare(v, ss_stick, tol, "hb")
    assert pc.flag == cc.INACCURATE
    assert len(pc.reasons) == 1 and key in pc.reasons[0], pc.reasons


def test_compare_phase_stick_fraction_and_events(ss_stick):
    tol = cc.Tolerances(rel=1e-3, phase_rad=1e-3, stick_fraction=1e-3)
    base = _exact_values(ss_stick)
    v = dict(base, u1_phase_rad=base["u1_phase_rad"] + 2e-3)
    pc = cc.compare(v, ss_stick, tol, "hb")
    assert pc.flag == cc.INACCURATE and any("u1_phase_rad" in r for r in pc.reasons)
    # a phase difference across the +-pi cut is the small difference, not 2 pi
    v = dict(base, u1_phase_rad=base["u1_phase_rad"] + 2 * math.pi + 0.5e-3)
    assert cc.compare(v, ss_stick, tol, "hb").flag == cc.VALID
    v = dict(base, stick_fraction=base["stick_fraction"] + 2e-3)
    pc = cc.compare(v, ss_stick, tol, "hb")
    assert pc.flag == cc.INACCURATE and any("stick fraction" in r for r in pc.reasons)
    v = dict(base, event_phases_rad=[e + 2e-3 for e in base["event_phases_rad"]])
    pc = cc.compare(v, ss_stick, tol, "hb")
    assert pc.flag == cc.INACCURATE and any("events_rad" in r for r in pc.reasons)
    assert pc.diffs["events_rad"] == pytest.approx(2e-3, rel=1e-6)
    # a looser stated tolerance accepts the same differences
    assert cc.compare(v, ss_stick, cc.Tolerances(phase_rad=3e-3), "hb").flag == cc.VALID


@pytest.mark.parametrize("topology", ["slip", "locked", "stick-slip(4)", "not converged"])
def test_compare_different_topology_is_invalid(ss_stick, topology):
    v = dict(_exact_values(ss_stick), topology=topology)
    pc = cc.compare(v, ss_stick, cc.Tolerances(), "slip-only")
    # the values are exact, yet the topology decides: invalid, naming both topologies
    assert pc.flag == cc.INVALID
    assert len(pc.reasons) == 1 and topology in pc.reasons[0] and "stick-slip(2)" in pc.reasons[0]
    assert pc.row()["flag"] == cc.INVALID and pc.row()["method"] == "slip-only"


def test_compare_missing_value_is_not_valid(ss_stick):
    v = _exact_values(ss_stick)
    del v["rms_dq_N"]  # the approximation does not provide it: that is no agreement
    pc = cc.compare(v, ss_stick, cc.Tolerances(), "hb")
    assert pc.flag == cc.INACCURATE and any("rms_dq_N" in r for r in pc.reasons)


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


# ----------------------------------------------------------------------------------
# files
# ----------------------------------------------------------------------------------
def _read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_crosscheck_save_csv_and_sidecar(checks6, tmp_path):
    c = checks6["slip-only"]
    p_csv, p_json = c.save(tmp_path / "cc.csv")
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
# closed-form no-stick threshold and the stick-slip map
# ----------------------------------------------------------------------------------
@pytest.mark.parametrize("freq", [2.0, 4.0, 6.0, 9.0, 12.0])
def test_no_stick_threshold_closed_form_vs_den_hartog(freq):
    a = cc.no_stick_threshold(MODEL, freq)
    ref = no_stick_threshold_amplitude(MODEL.M, MODEL.k, MODEL.mu_s, MODEL.mu_k, MODEL.N, freq)
    assert a == pytest.approx(ref, rel=RTOL_CLOSED)
    # the physics behind it, from den_hartog's own non-stop solution: at eta0* the hold
    # force at a reversal is exactly mu_s N (1e-9: sqrt/tan of a rounding-level U^2)
    dh = for_model(MODEL, a, freq)
    assert dh is not None and dh.is_nonstop()
    assert dh.reversal_hold_force == pytest.approx(MODEL.mu_s * MODEL.N, rel=1e-9)


def test_no_stick_threshold_refuses_outside_validity():
    with pytest.raises(ValidationError, match="c"):
        cc.no_stick_threshold(MODEL.with_(c=100.0), 6.0)
    with pytest.raises(ValidationError, match="freq_hz"):
        cc.no_stick_threshold(MODEL, 1.0)  # Omega = 0.33 < 0.5


MAP_F = (4.0, 6.0, 9.0, 12.0)
#: A* (closed form) = 1.251, 1.457, 1.560, 1.598 at these frequencies: 1.2 sticks, 1.7 slides
MAP_A = (0.8, 1.2, 1.7, 2.5)


@pytest.fixture(scope="module")
def smap():
    return cc.stick_slip_map(MODEL, MAP_F, MAP_A, methods=("hb", "slip-only"), workers=1)


def test_map_no_stick_boundary_matches_closed_form(smap):
    closed = np.array([MODEL.amplitude_ratio(
        no_stick_threshold_amplitude(MODEL.M, MODEL.k, MODEL.mu_s, MODEL.mu_k, MODEL.N, f), f) for f in MAP_F])
    assert np.all(np.isfinite(smap.no_stick_computed_A))  # every column brackets the boundary
    np.testing.assert_allclose(smap.no_stick_closed_form_A, closed, rtol=RTOL_CLOSED)
    np.testing.assert_allclose(smap.no_stick_computed_A, smap.no_stick_closed_form_A, rtol=RTOL_BOUNDARY)
    np.testing.assert_allclose(smap.no_stick_computed_A, closed, rtol=RTOL_BOUNDARY)


def test_map_topology_and_flags(smap):
    assert smap.td_topology.shape == (len(MAP_A), len(MAP_F))
    A = np.asarray(MAP_A)
    for j, f in enumerate(MAP_F):
        a_star = smap.no_stick_closed_form_A[j]
        for i, a in enumerate(A):
            t = smap.td_topology[i, j]
            # the exact classification follows the two boundaries: A = 1 and A*
            if a <= 1.0:
                assert t == "locked", (f, a, t)
            elif a < a_star:
                assert t.startswith("stick-slip"), (f, a, t)
            else:
                assert t == "slip", (f, a, t)
            # the event HB (seeded from the exact topology) is valid everywhere;
            # the slip-only HB is invalid exactly where the motion sticks
            assert smap.flags["hb"][i, j] == cc.VALID, (f, a)
            assert (smap.flags["slip-only"][i, j] == cc.INVALID) == (t != "slip"), (f, a, t)
    assert np.all(smap.td_stick_fraction[A <= 1.0] == 1.0)


def test_map_validation():
    with pytest.raises(ValidationError, match="methods"):
        cc.stick_slip_map(MODEL, [6.0], [1.2], methods=("nope",))
    with pytest.raises(ValidationError, match="freq_hz"):
        cc.stick_slip_map(MODEL, [0.0], [1.2], methods=("hb",))
    with pytest.raises(ValidationError, match="A"):
        cc.stick_slip_map(MODEL, [6.0], [-1.0], methods=("hb",))
    with pytest.raises(ValidationError, match="grid"):
        cc.stick_slip_map(MODEL, [], [1.2], methods=("hb",))


def test_map_save_csv_and_sidecar(smap, tmp_path):
    p_csv, p_json = smap.save(tmp_path / "map.csv")
    rows = _read_csv(p_csv)
    assert len(rows) == len(MAP_F) * len(MAP_A)
    head = list(rows[0])
    for k in ("freq_hz", "A", "td_topology", "td_stick_fraction", "flag_hb", "flag_slip-only"):
        assert k in head, k
    # row order: A outer, frequency inner (meshgrid(freq, A).ravel())
    assert [float(r["freq_hz"]) for r in rows[: len(MAP_F)]] == list(MAP_F)
    assert [r["flag_slip-only"] for r in rows] == list(smap.flags["slip-only"].ravel())
    side = json.loads(p_json.read_text())
    assert side["tolerances"] == {"rel": 1e-3, "phase_rad": 1e-3, "stick_fraction": 1e-3}
    b = side["no_stick_boundary"]
    assert b["freq_hz"] == list(MAP_F)
    np.testing.assert_allclose(b["computed_A"], smap.no_stick_computed_A, rtol=1e-15)
    np.testing.assert_allclose(b["closed_form_A"], smap.no_stick_closed_form_A, rtol=1e-15)


# ----------------------------------------------------------------------------------
# executors: serial, process pool, Dask
# ----------------------------------------------------------------------------------
#: a tiny grid for the executor paths: 6 Hz and 9 Hz, locked / stick-slip / slip
EX_F, EX_A = (6.0, 9.0), (0.9, 1.3, 2.0)
EX_KW = dict(methods=("hb", "slip-only"), boundary_rtol=1e-6)


@pytest.fixture(scope="module")
def serial_small():
    return cc.stick_slip_map(MODEL, EX_F, EX_A, workers=1, **EX_KW)


def _assert_same_map(a, b):
    # same code on the same inputs in another process: identical strings, and floats
    # equal to rounding (1e-12; in practice bit-identical)
    assert (a.td_topology == b.td_topology).all()
    for m in a.flags:
        assert (a.flags[m] == b.flags[m]).all(), m
    np.testing.assert_allclose(a.td_stick_fraction, b.td_stick_fraction, rtol=1e-12, atol=0)
    np.testing.assert_allclose(a.no_stick_computed_A, b.no_stick_computed_A, rtol=1e-12)


def _rows(points):
    return [{k: v for k, v in p.row().items()} for p in points]


def _assert_same_points(a, b):
    assert len(a) == len(b)
    for ra, rb in zip(_rows(a), _rows(b)):
        assert ra.keys() == rb.keys()
        for k in ra:
            if isinstance(ra[k], float):
                assert ra[k] == pytest.approx(rb[k], rel=1e-12, nan_ok=True), k
            else:
                assert ra[k] == rb[k], k


def test_parallel_map_serial_order_and_progress():
    seen = []
    out = cc.parallel_map(abs, [-3, 2, -1], workers=1, progress=lambda d, n: seen.append((d, n)))
    assert out == [3, 2, 1] and seen == [(1, 3), (2, 3), (3, 3)]


def test_process_pool_matches_serial(serial_small, branch6):
    seen = []
    out = cc.parallel_map(abs, list(range(-10, 0)), workers=2, progress=lambda d, n: seen.append(d))
    assert out == list(range(10, 0, -1))  # the order of the items, not of completion
    assert sorted(seen) == list(range(1, 11))
    sm = cc.stick_slip_map(MODEL, EX_F, EX_A, workers=2, **EX_KW)
    _assert_same_map(serial_small, sm)
    idx = [5, 20, len(branch6) - 1]
    _assert_same_points(cc.crosscheck_branch(branch6, MODEL, indices=idx, workers=1).points,
                        cc.crosscheck_branch(branch6, MODEL, indices=idx, workers=2).points)


def test_concurrent_futures_executor_is_used(serial_small):
    import concurrent.futures as cf

    with cf.ThreadPoolExecutor(max_workers=2) as ex:
        sm = cc.stick_slip_map(MODEL, EX_F, EX_A, executor=ex, **EX_KW)
    _assert_same_map(serial_small, sm)


@pytest.fixture(scope="module")
def dask_client():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    client = distributed.Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()


def test_dask_client_matches_serial(dask_client, serial_small, branch6):
    seen = []
    out = cc.parallel_map(abs, [-3, 2, -1], executor=dask_client, progress=lambda d, n: seen.append((d, n)))
    assert out == [3, 2, 1] and seen[-1] == (3, 3)
    sm = cc.stick_slip_map(MODEL, EX_F, EX_A, executor=dask_client, **EX_KW)
    _assert_same_map(serial_small, sm)
    # the work really ran in the cluster's worker processes (they imported the module)
    ran = dask_client.run(lambda: "hbfric.crosscheck" in __import__("sys").modules)
    assert len(ran) == 2 and any(ran.values()), ran
    idx = [5, 20, len(branch6) - 1]
    _assert_same_points(cc.crosscheck_branch(branch6, MODEL, indices=idx, workers=1).points,
                        cc.crosscheck_branch(branch6, MODEL, indices=idx, executor=dask_client).points)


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


def test_cli_map_tiny_grid(tmp_path, capsys):
    out, png = tmp_path / "map.csv", tmp_path / "map.png"
    code = main(["map", "--freq-from", "6", "--freq-to", "9", "--n-freq", "2", "--A-from", "0.8", "--A-to", "2",
                 "--n-A", "2", "--methods", "slip-only", "--workers", "1", "--csv", str(out), "--plot", str(png)])
    o, e = capsys.readouterr()
    assert code == 0, e
    rows = _read_csv(out)
    assert len(rows) == 4
    assert list(rows[0]) == ["freq_hz", "A", "td_topology", "td_stick_fraction", "attractor", "td_period_multiple",
                             "td_symmetric", "n_attractors", "td_wheel_unloading", "flag_slip-only",
                             "reasons_slip-only"]
    assert [r["td_wheel_unloading"] for r in rows] == ["False"] * 4
    assert [r["attractor"] for r in rows] == ["locked", "locked", "slip", "slip"]
    assert [r["td_topology"] for r in rows] == ["locked", "locked", "slip", "slip"]
    assert [r["flag_slip-only"] for r in rows] == ["invalid", "invalid", "valid", "valid"]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert json.loads((tmp_path / "map.csv.json").read_text())["methods"] == ["slip-only"]


def test_cli_map_unreachable_scheduler_one_error_line(tmp_path, capsys):
    # port 1 on localhost refuses: the client gives up after its 10 s timeout
    code = main(["map", "--n-freq", "1", "--n-A", "1", "--csv", str(tmp_path / "m.csv"),
                 "--plot", str(tmp_path / "m.png"), "--scheduler", "tcp://127.0.0.1:1"])
    o, e = capsys.readouterr()
    assert code == 2
    lines = e.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("hbfric: error: --scheduler"), e
    assert "Traceback" not in e
    assert not (tmp_path / "m.csv").exists()  # nothing half-written


# ----------------------------------------------------------------------------------
# regressions: malformed inputs and edge cases of the cross-check
# ----------------------------------------------------------------------------------
@pytest.mark.parametrize("address", ["nonsense://x", "not an address"])
def test_cli_malformed_scheduler_address_one_error_line(tmp_path, capsys, address):
    # distributed raises ValueError here (unknown scheme / missing port), not OSError
    code = main(["map", "--n-freq", "1", "--n-A", "1", "--csv", str(tmp_path / "m.csv"),
                 "--plot", str(tmp_path / "m.png"), "--scheduler", address])
    e = capsys.readouterr().err
    assert code == 2 and e.startswith("hbfric: error: --scheduler")
    assert len(e.strip().splitlines()) == 1 and "Traceback" not in e


def test_compare_zero_length_sticks_are_reversals():
    # pure sliding (6 Hz, A = 2 > A* = 1.457): two reversals per period
    ss = steady_state(MODEL, Track.harmonic(MODEL.amplitude_for_ratio(2.0, 6.0), 6.0))
    assert ss.success and ss.stick_intervals_per_period == 0
    v = _exact_values(ss)
    assert len(v["event_phases_rad"]) == 2
    # the same motion reported as stick-slip with two sticks of zero length: each stick
    # lists its start and end at one instant (4 events); that is the same motion
    v4 = dict(v, topology="stick-slip(2)", stick_fraction=0.0,
              event_phases_rad=[e for e in v["event_phases_rad"] for _ in (0, 1)])
    pc = cc.compare(v4, ss, cc.Tolerances(), "hb")
    assert pc.flag == cc.VALID, pc.reasons
    # a stick of real length is not a reversal: stick fraction 0.01 > 1e-3 -> invalid
    v5 = dict(v4, stick_fraction=0.01)
    assert cc.compare(v5, ss, cc.Tolerances(), "hb").flag == cc.INVALID


def test_topology_change_point_is_valid_either_side():
    br = continue_amplitude(MODEL, 9.0, 1.5, 1.62)  # across A* = 1.5604 at 9 Hz
    c = cc.crosscheck_branch(br, MODEL, workers=1)
    assert [p.flag for p in c.points] == [cc.VALID] * len(c.points), [(p.A, p.flag, p.reasons) for p in c.points]


def test_breakaway_point_of_branch_started_at_one_is_valid():
    br = continue_amplitude(MODEL, 6.0, 1.0, 1.05)
    assert br["A"][0] == 1.0 and br["topology"][0] == "locked"
    c = cc.crosscheck_branch(br, MODEL, indices=[0], workers=1)
    assert c.points[0].flag == cc.VALID, c.points[0].reasons


# ----------------------------------------------------------------------------------
# the exact side is the attractor reached from rest
# ----------------------------------------------------------------------------------
# Each reproducer's attractor is confirmed by an independent long run of the exact
# switching solver from rest (hbfric.timedomain.simulate), read without hbfric.steady:
# stroboscopic samples x(t_end - j T) and the event kinds of the last period.
#
# Measured when these tests were written:
# * y25-empty, eta0 = 27.04 mm at 1.5 Hz (A = 3): the run from rest repeats after one
#   period to 1e-12 (scaled) after 200 periods, with one stick and one reversal per
#   period; the symmetric two-stick orbit has max |multiplier| 1.489, and a run started
#   1e-9 z_l off it leaves it, the distance growing by that factor per period;
# * mu_s = 0.3, mu_k = 0.1, 0.5 Hz, A = 5: after 300 periods the stroboscopic samples
#   repeat after 3 periods to 1e-11 and differ after 1 or 2 by 4.3 (scaled);
# * same wagon, 0.9 Hz, A = 2: after 2000 periods the samples repeat with no k <= 8
#   (smallest scaled difference 0.025, at k = 1); over 500..16000 periods that
#   difference wanders between 0.04 and 3.8 with no sign of settling; peak |u| stays
#   below 2.9 z_l.
from hbfric.harmonic_balance import HBOptions, guess_from_steady_state, solve_hb  # noqa: E402
from hbfric.steady import SteadyOptions  # noqa: E402
from hbfric.timedomain import simulate  # noqa: E402

import dataclasses  # noqa: E402

MU3 = dataclasses.replace(MODEL, mu_s=0.3, mu_k=0.1)
TRACK_15 = Track.harmonic(0.027043735178734735, 1.5)


def _strobe_repeat(model, track, periods, kmax=8, n=8):
    """Scaled max difference of the stroboscopic states x(t_end - j T) (j < n) from
    x(t_end - (j + k) T), for k = 1..kmax, of a run from rest over ``periods``."""
    T = 1.0 / track.primary.freq_hz
    run = simulate(model, track, periods * T)
    st = run.evaluate(run.t_end - T * np.arange(n + kmax))
    U = float(np.max(np.abs(st.u)))
    w = 2 * math.pi / T
    d = [max(np.max(np.abs(st.u[:n] - st.u[k:n + k])) / U, np.max(np.abs(st.v[:n] - st.v[k:n + k])) / (U * w))
         for k in range(1, kmax + 1)]
    return np.array(d), run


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
    pc = cc.compare(cc.hb_values(sol), ss, cc.Tolerances(), "hb")
    assert pc.flag == cc.INVALID
    assert any(r.startswith("unstable") for r in pc.reasons), pc.reasons
    assert any(r.startswith("asymmetric") for r in pc.reasons), pc.reasons
    assert pc.td_topology == "stick-slip(1)" and pc.attractor == "stick-slip"
    assert pc.values["stable"] is False and pc.values["max_abs_multiplier"] > 1.0
    assert pc.td_values["stable"] is True and pc.td_values["symmetric"] is False
    # independent: the long run from rest settles on a period-T orbit with one stick
    # and one reversal per period (not the two sticks the HB assumes)
    d, run = _strobe_repeat(MODEL, TRACK_15, 200)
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
    lam = cc.hb_values(sol)["max_abs_multiplier"]
    # 1e-3: the growth read from two samples of a 1e-9 perturbation (rounding 1e-15)
    assert rate == pytest.approx(lam, rel=1e-3)
    assert dist[-1] > 1e-2  # gone: the motion does not return to the symmetric orbit


def test_subharmonic_attractor_makes_period_one_approximations_invalid():
    # the describing function is period-T by construction: invalid; the event-based HB
    # balances the period-3 orbit the motion settles on (period_multiple 3): valid
    f, A = 0.5, 5.0
    track = Track.harmonic(MU3.amplitude_for_ratio(A, f), f)
    pc = cc._check_point((MU3, track, "describing", 25, True, cc.Tolerances(), None, 1))
    assert pc.flag == cc.INVALID and pc.attractor == "subharmonic 3", pc.reasons
    assert pc.reasons[0].startswith("subharmonic") and "3 T" in pc.reasons[0]
    assert pc.td_values["period_multiple"] == 3 and pc.td_topology.endswith("period 3")
    hb = cc._check_point((MU3, track, "hb", 25, True, cc.Tolerances(), None, 1))
    assert hb.flag == cc.VALID and hb.attractor == "subharmonic 3", hb.reasons
    assert hb.values["period_multiple"] == 3
    # the harmonic compared is the one at the excitation frequency: X_3 of the 3 T orbit
    ss = steady_state(MU3, track)
    assert pc.td_values["u1_amplitude_m"] == abs(ss.u_harmonics[3])
    # independent: the run from rest repeats after 3 periods, not after 1 or 2
    d, _ = _strobe_repeat(MU3, track, 300)
    assert d[2] < 1e-8 and d[0] > 0.1 and d[1] > 0.1, d


def test_no_periodic_attractor_is_its_own_verdict_and_the_map_goes_on():
    f, A = 0.9, 2.0
    sm = cc.stick_slip_map(MU3, [f, 6.0], [A], methods=("hb", "describing"), workers=1)
    assert sm.attractor[0, 0] == "no periodic attractor"
    assert sm.flags["hb"][0, 0] == cc.NO_ATTRACTOR and sm.flags["describing"][0, 0] == cc.NO_ATTRACTOR
    assert "no periodic attractor within" in sm.reasons["hb"][0, 0]
    assert sm.attractor[0, 1] == "slip" and sm.flags["hb"][0, 1] == cc.VALID
    assert sm.td_period_multiple[0, 0] == 0 and sm.td_period_multiple[0, 1] == 1
    # independent: after 2000 periods from rest the stroboscopic samples repeat with
    # no period up to 8 T, and the motion stays bounded
    d, run = _strobe_repeat(MU3, Track.harmonic(MU3.amplitude_for_ratio(A, f), f), 2000)
    assert np.min(d) > 1e-2, d
    assert float(np.max(np.abs(run.events.u))) < 10 * MU3.lock_zone * A


def test_unbounded_cell_gets_its_verdict_and_the_map_goes_on():
    """At the primary resonance with too little friction (3.007 Hz, 5 mm) the exact
    response grows without bound: that cell says so and its neighbour is computed."""
    A = MODEL.amplitude_ratio(5e-3, 3.007)
    sm = cc.stick_slip_map(MODEL, [2.0, 3.007], [A], methods=("hb",), workers=1)
    assert sm.attractor[0, 1] == "unbounded" and sm.flags["hb"][0, 1] == cc.UNBOUNDED
    assert sm.attractor[0, 0] == "slip" and sm.flags["hb"][0, 0] == cc.VALID
    # independent: the run from rest grows period after period (peak |u| over 8
    # periods at the end is more than twice that 8 periods in)
    T = 1 / 3.007
    run = simulate(MODEL, Track.harmonic(5e-3, 3.007), 40 * T)
    e = run.evaluate(np.linspace(0, 40 * T, 4001))
    assert np.max(np.abs(e.u[-800:])) > 2 * np.max(np.abs(e.u[800:1600]))


@pytest.fixture(scope="module")
def two_attractors_04():
    """y25-empty at 0.4 Hz, A = 1.5: from rest four sticks per period; from a deflected
    start two sticks per period (both period T)."""
    track = Track.harmonic(MODEL.amplitude_for_ratio(1.5, 0.4), 0.4)
    return track, cc.exact_attractors(MODEL, track, 5)


def test_coexisting_attractors_found_and_matched(two_attractors_04):
    track, states = two_attractors_04
    assert [cc._td_topology(s) for s in states] == ["stick-slip(4)", "stick-slip(2)"]
    assert cc.classify_attractors(states) == "several attractors"
    assert cc.classify_attractors(states[:1]) == "stick-slip"
    # an HB on the second attractor: invalid against the one from rest alone, valid
    # against the set (matched_attractor 1)
    topo, z = guess_from_steady_state(states[1])
    sol = solve_hb(MODEL, track, HBOptions(harmonics=25), topology=topo, guess=z)
    vals = cc.hb_values(sol)
    assert cc.compare(vals, states[0], cc.Tolerances(), "hb").flag == cc.INVALID
    pc = cc.compare(vals, states, cc.Tolerances(), "hb")
    assert pc.flag == cc.VALID and pc.matched_attractor == 1 and pc.n_attractors == 2
    assert pc.attractor == "several attractors" and pc.row()["matched_attractor"] == 1
    # independent: long runs from rest and from the four deflected starts settle on
    # period-T orbits with four (from rest) and two stick intervals per period
    T = 2.5
    counts = []
    for u0, v0 in [(0.0, 0.0)] + cc._spread_states(MODEL, track, 4):
        run = simulate(MODEL, track, 200 * T, u0=u0, v0=v0)
        last = run.events.t > run.t_end - T
        counts.append([k for k, m in zip(run.events.kind, last) if m].count("stick"))
        e = run.evaluate([run.t_end - T, run.t_end])
        assert abs(e.u[1] - e.u[0]) < 1e-9 * MODEL.lock_zone  # periodic by then
    assert counts[0] == 4 and 2 in counts[1:], counts


def test_mirror_image_and_locked_states_count_once():
    # the asymmetric 1.5 Hz orbit and its mirror -u(t + T/2): one attractor
    states = cc.exact_attractors(MODEL, TRACK_15, 5)
    assert len(states) == 2 and cc._equivalent(states[0], states[1])
    assert cc.distinct_attractors(states) == 1 and cc.classify_attractors(states) == "stick-slip"
    # below breakaway every start stays stuck where it is: the locked continuum, once
    track = Track.harmonic(MODEL.amplitude_for_ratio(0.5, 6.0), 6.0)
    states = cc.exact_attractors(MODEL, track, 5)
    assert all(s.locked for s in states) and cc.classify_attractors(states) == "locked"


def test_map_attractor_field_saved(tmp_path):
    sm = cc.stick_slip_map(MODEL, [6.0], [0.8, 1.2, 2.0], methods=("hb",), workers=1, attractors=True,
                           n_starts=3)
    assert sm.attractor.tolist() == [["locked"], ["stick-slip"], ["slip"]]
    assert sm.meta["attractor_search_initial_states"] == 3
    p_csv, p_json = sm.save(tmp_path / "m.csv")
    rows = _read_csv(p_csv)
    assert [r["attractor"] for r in rows] == ["locked", "stick-slip", "slip"]
    assert [r["td_period_multiple"] for r in rows] == ["1", "1", "1"]
    side = json.loads(p_json.read_text())
    assert side["attractor"]["grid"] == [["locked"], ["stick-slip"], ["slip"]]
    assert side["attractor"]["counts"] == {"locked": 1, "stick-slip": 1, "slip": 1}
    with pytest.raises(ValidationError, match="n_starts"):
        cc.stick_slip_map(MODEL, [6.0], [1.2], methods=("hb",), attractors=True, n_starts=0)
    with pytest.raises(ValidationError, match="attractors"):
        cc.stick_slip_map(MODEL, [6.0], [1.2], methods=("hb",), attractors="yes")


def test_branch_crosscheck_with_attractors_on_a_locked_and_slip_branch(branch6):
    c = cc.crosscheck_branch(branch6, MODEL, method="hb", indices=[0, 10, len(branch6) - 1], attractors=True,
                             n_starts=3)
    assert all(p.flag == cc.VALID for p in c.points), [p.reasons for p in c.points]
    assert c.meta["exact_side"].startswith("the orbit reached from rest and")


def test_cli_map_attractors_option(tmp_path, capsys):
    out = tmp_path / "m.csv"
    code = main(["map", "--freq-from", "6", "--freq-to", "6", "--n-freq", "1", "--A-from", "1.2", "--A-to", "1.2",
                 "--n-A", "1", "--methods", "hb", "--workers", "1", "--attractors", "--csv", str(out), "--plot",
                 str(tmp_path / "m.png")])
    o, e = capsys.readouterr()
    assert code == 0, e
    assert [r["attractor"] for r in _read_csv(out)] == ["stick-slip"]
    assert "from rest: 1 stick-slip" in o
    side = json.loads((tmp_path / "m.csv.json").read_text())
    assert side["attractor_search_initial_states"] == 5 and side["attractor"]["counts"] == {"stick-slip": 1}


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
    for u0, v0 in [(0.0, 0.0)] + cc._spread_states(MU3, track, 4):
        run = simulate(MU3, track, 500 / f, u0=u0, v0=v0)
        n_events.append(int(np.sum(run.events.t > run.t_end - 1 / f)))
    assert n_events[0] == 0 and max(n_events) == 4, n_events


def test_period2_orbit_compared_at_its_base_frequency():
    """A period-2 orbit (mu_s = 0.3, mu_k = 0.1, 1.2 Hz, A = 4; the attractor from
    rest): its balance (period_multiple 2) is ``valid`` against the exact steady state,
    the u1 phase compared at the excitation frequency (harmonic 2 of omega / 2) and the
    events in rad of (omega / 2) t (measured: 6e-10 rad, 1.8e-8 rad); the point checker
    balances the period-2 orbit itself; a period-1 claim is ``invalid`` with the reason."""
    from hbfric.harmonic_balance import HBOptions, solve_hb

    model = preset("y25-empty").with_(mu_s=0.3, mu_k=0.1)
    track = Track.harmonic(model.amplitude_for_ratio(4.0, 1.2), 1.2)
    ss = steady_state(model, track)
    assert ss.success and ss.period_multiple == 2
    sol = solve_hb(model, track, HBOptions(harmonics=50, period_multiple=2))
    pc = cc.compare(cc.hb_values(sol), ss, cc.Tolerances(), "hb")
    assert pc.flag == cc.VALID, pc.reasons
    assert pc.diffs["u1_phase_rad"] < 1e-7 and pc.diffs["events_rad"] < 1e-7
    pc = cc._check_point((model, track, "hb", 25, True, cc.Tolerances(), None, 1))
    assert pc.flag == cc.VALID, pc.reasons
    claim = dict(cc.hb_values(sol), period_multiple=1)
    pc = cc.compare(claim, ss, cc.Tolerances(), "hb")
    assert pc.flag == cc.INVALID and pc.reasons[0].startswith("subharmonic")


def test_point_rows_flag_wheel_unloading():
    # the cross-check CSV says where the exact orbit lifts the wheel off (dQ/Q0 >= 1)
    track = Track.harmonic(MODEL.amplitude_for_ratio(300.0, 6.0), 6.0)
    pc = cc._check_point((MODEL, track, "describing", 25, True, cc.Tolerances(), None, 1))
    assert pc.row()["td_wheel_unloading"] is True
    pc = cc._check_point((MODEL, Track.harmonic(1e-3, 6.0), "describing", 25, True, cc.Tolerances(), None, 1))
    assert pc.row()["td_wheel_unloading"] is False

"""Tests of :mod:`hbfric.crosscheck.stick_slip_map` (the map and the no-stick
threshold) against its docstrings and against physics that does not depend on it.

References
----------
* Den Hartog's closed-form non-stop solution and its no-stick threshold
  (``tests/den_hartog.py``, a derivation that does not import the package): the
  closed-form boundary of the map and the bisection on the exact steady state must both
  agree with it.
* The stick law: locked for ``A <= 1``.
* Long runs of the exact switching solver (``long_runs.py``).

Measured when this file was written: computed vs closed-form no-stick boundary on the
map <= 3.7e-10 relative (the bisection runs to 1e-9 in amplitude); closed form vs
den_hartog.py: bit-identical. The executors (process pool, a thread pool, Dask) give
the serial map and branch check to rounding. Regression: a malformed ``--scheduler``
address is one error line.
"""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from den_hartog import for_model, no_stick_threshold_amplitude
from hbfric import crosscheck as cc
from hbfric.cli import main
from hbfric.errors import ValidationError
from hbfric.io import save_result
from hbfric.model import Track, preset
from hbfric.parallel import parallel_map
from hbfric.timedomain import simulate

from .long_runs import MU3, strobe_repeat

MODEL = preset("y25-empty")

#: the map's no-stick boundary agrees with the closed form to 1e-6
RTOL_BOUNDARY = 1e-6
#: closed form in crosscheck vs the same formula coded independently in den_hartog.py:
#: a few rounding errors of a dozen flops
RTOL_CLOSED = 1e-12


def _read_csv(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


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
    p_csv, p_json = save_result(smap, tmp_path / "map.csv")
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


def test_process_pool_matches_serial(serial_small, branch6):
    seen = []
    out = parallel_map(abs, list(range(-10, 0)), workers=2, progress=lambda d, n: seen.append(d))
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


def test_dask_client_matches_serial(dask_client, serial_small, branch6):
    seen = []
    out = parallel_map(abs, [-3, 2, -1], executor=dask_client, progress=lambda d, n: seen.append((d, n)))
    assert out == [3, 2, 1] and seen[-1] == (3, 3)
    sm = cc.stick_slip_map(MODEL, EX_F, EX_A, executor=dask_client, **EX_KW)
    _assert_same_map(serial_small, sm)
    # the work really ran in the cluster's worker processes (they imported the module)
    ran = dask_client.run(lambda: "hbfric.crosscheck" in __import__("sys").modules)
    assert len(ran) == 2 and any(ran.values()), ran
    idx = [5, 20, len(branch6) - 1]
    _assert_same_points(cc.crosscheck_branch(branch6, MODEL, indices=idx, workers=1).points,
                        cc.crosscheck_branch(branch6, MODEL, indices=idx, executor=dask_client).points)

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
    d, run = strobe_repeat(MU3, Track.harmonic(MU3.amplitude_for_ratio(A, f), f), 2000)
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


def test_map_attractor_field_saved(tmp_path):
    sm = cc.stick_slip_map(MODEL, [6.0], [0.8, 1.2, 2.0], methods=("hb",), workers=1, attractors=True,
                           n_starts=3)
    assert sm.attractor.tolist() == [["locked"], ["stick-slip"], ["slip"]]
    assert sm.meta["attractor_search_initial_states"] == 3
    p_csv, p_json = save_result(sm, tmp_path / "m.csv")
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



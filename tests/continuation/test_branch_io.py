"""Tests of :mod:`hbfric.continuation.branch` and :mod:`~.branch_io`: the row of a
point is its PeriodicSolution's row, and a branch survives the file round trip."""

from __future__ import annotations

import numpy as np
import pytest

import hbfric
from hbfric.continuation import COLUMNS, continue_amplitude, load_branch, save_branch

Y25 = hbfric.preset("y25-empty")


@pytest.fixture(scope="module")
def branch():
    return continue_amplitude(Y25, 6.0, 1.2, 1.6)


def test_branch_rows_are_the_solutions_rows(branch):
    """Derived once: every column of a branch point equals the one its
    PeriodicSolution reports (the solution kept on the row by the builder)."""
    from hbfric.harmonic_balance import HBOptions, solve_hb

    i = len(branch) // 2
    # an independent solve at the same amplitude (solve_hb, not the continuation)
    tr = hbfric.Track.harmonic(float(branch["amp_m"][i]), 6.0)
    sol = solve_hb(Y25, tr, HBOptions(harmonics=25))
    assert sol.success
    assert branch["rms_acc_m_s2"][i] == pytest.approx(sol.rms_acc, rel=1e-9)
    assert branch["u1_amplitude_m"][i] == pytest.approx(sol.u1_amplitude, rel=1e-8)
    assert branch["topology"][i] == sol.topology.label


def test_round_trip_keeps_every_column(branch, tmp_path):
    csv_path, json_path = save_branch(branch, tmp_path / "b.csv")
    back = load_branch(csv_path)
    assert len(back) == len(branch)
    for k in COLUMNS:
        if k == "topology":
            assert list(back[k]) == list(branch[k])
        else:
            assert np.array_equal(np.asarray(back[k], float), np.asarray(branch[k], float)), k
    assert np.array_equal(back.u_harmonics, branch.u_harmonics)
    assert back.special == branch.special
    assert "versions" in back.meta  # recorded by the writer


def test_a_damaged_file_is_refused(branch, tmp_path):
    csv_path, _ = save_branch(branch, tmp_path / "b.csv")
    csv_path.write_text(csv_path.read_text()[:-40])
    with pytest.raises(hbfric.ValidationError):
        load_branch(csv_path)


def test_structure_branch_keeps_its_named_columns(tmp_path):
    """A multi-DOF branch's per-DOF, per-contact and per-wheel columns (from each point's
    response, :func:`row_of`) go to the CSV and come back by name."""
    import math

    import numpy as np

    from hbfric import Track
    from hbfric.continuation import Branch, load_branch, save_branch
    from hbfric.continuation.branch import COLUMNS, named_columns, rest_row, row_of
    from hbfric.harmonic_balance import DLFTOptions
    from hbfric.harmonic_balance.mdof.dlft import solve_structure_dlft
    from hbfric.structure import y25_2dof

    s = y25_2dof()
    sols = [solve_structure_dlft(s, Track.harmonic(s.amplitude_for_ratio(A, 6.0), 6.0), DLFTOptions(harmonics=7))
            for A in (0.5, 2.0)]
    rows = [rest_row(6.0, 7, None)] + [row_of(x) for x in sols]
    cols = {k: np.array([r[k] for r in rows], dtype=object if k == "topology" else None) for k in COLUMNS}
    named = named_columns(rows)
    assert {"rms_acc_m_s2[carbody]", "rms_acc_m_s2[frame]", "stick_fraction[lenoir]", "topology[lenoir]",
            "dq_over_q0[wheelset]", "wheel_unloading[wheelset]"} <= set(named)
    assert math.isnan(named["rms_acc_m_s2[carbody]"][0])  # the rest row has no response
    cols.update(named)
    br = Branch("A", cols, tuple(r["_events"] for r in rows), tuple(r["_kinds"] for r in rows),
                np.array([r["_uh"] for r in rows]), (), "end of range", "", {"model": s.as_dict()})
    save_branch(br, tmp_path / "b.csv")
    back = load_branch(tmp_path / "b.csv")
    for k, v in named.items():
        if v.dtype == object:
            assert list(back[k]) == list(v), k
        else:
            assert np.array_equal(np.asarray(back[k]), v, equal_nan=True), k
    assert back["rms_acc_m_s2[frame]"][2] == sols[1].response.dof("frame").rms_acc

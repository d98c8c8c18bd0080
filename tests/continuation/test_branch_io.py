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

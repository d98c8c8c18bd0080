"""The example scripts run and produce what they say (examples/)."""

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _run(name, *args, cwd):
    r = subprocess.run([sys.executable, str(EXAMPLES / name), *args], cwd=cwd, capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_custom_oscillator_tailed_hb_is_exact(tmp_path):
    out = _run("custom_oscillator.py", cwd=tmp_path)
    # the tailed line reports a relative error; pure sliding: the tail makes it exact
    line = next(ln for ln in out.splitlines() if "tailed" in ln)
    err = float(line.split("rel. error ")[1].split(")")[0])
    assert err < 1e-9


@pytest.mark.slow
def test_response_curves_writes_branches_and_figures(tmp_path):
    out = _run("response_curves.py", "rc", cwd=tmp_path)
    for f in ("amplitude_6Hz.csv", "amplitude_6Hz.csv.json", "amplitude_6Hz.png", "frequency_1mm.csv",
              "frequency_1mm.png"):
        assert (tmp_path / "rc" / f).stat().st_size > 0, f
    assert out.count("stop: end of range") == 2


@pytest.mark.slow
@pytest.mark.parametrize("name", ["crosscheck.py"])
def test_crosscheck_example(tmp_path, name):
    out = _run(name, "cx", cwd=tmp_path)
    assert "hb          {'valid'" in out
    for f in ("crosscheck.png", "map.png", "map.csv", "crosscheck_hb.csv"):
        assert (tmp_path / "cx" / f).stat().st_size > 0, f


@pytest.mark.slow
def test_stability_example_locates_the_symmetry_breaking_and_the_attractor(tmp_path):
    out = _run("stability.py", "st", cwd=tmp_path)
    (sb_line,) = [ln for ln in out.splitlines() if ln.startswith("symmetry-breaking  A = ")]
    A_sb = float(sb_line.split()[3])
    # regression value, not a confirmation: the located A of tests/regression/golden.json
    # (its own branch runs to A = 5, this one to 4: the same point within the 1e-8 it is
    # located to); tests/test_continuation.py confirms it with the exact time domain
    from regression.make_golden import load

    golden = load()["continuation.symmetry_breaking_A_y25_1p5Hz"]
    assert A_sb == pytest.approx(golden["value"], rel=golden["rel"])
    lines = [ln for ln in out.splitlines() if ln.startswith("from rest")]
    assert "2 stick interval(s)" in lines[0] and "1 stick interval(s)" in lines[1]
    for f in ("branch_1.5Hz.csv", "branch_1.5Hz_asym.csv", "response_1.5Hz.png", "multipliers_1.5Hz.png"):
        assert (tmp_path / "st" / f).stat().st_size > 0, f


@pytest.mark.slow
def test_stability_map_example_small_grid(tmp_path):
    out = _run("stability_map.py", "sm", cwd=tmp_path)
    for name in ("y25-empty", "mu-ratio-3"):
        for ext in (".csv", ".csv.json", ".png"):
            assert (tmp_path / "sm" / f"map_{name}{ext}").stat().st_size > 0, (name, ext)
        assert f"{name}: 4 x 4 cells; attractor from rest:" in out
    # the attractor field is in the CSV, one known value per cell
    import csv

    rows = list(csv.DictReader(open(tmp_path / "sm" / "map_y25-empty.csv")))
    assert len(rows) == 16
    assert all(r["attractor"] in ("locked", "stick-slip", "slip", "several attractors", "no periodic attractor",
                                  "unbounded") or r["attractor"].startswith("subharmonic ") for r in rows)

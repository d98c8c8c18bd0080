"""Tests of :mod:`hbfric.io.study` (TOML study files) against its docstring and the rule
"study-file errors (unknown key, wrong type) give a clear message naming the key".

Every error is an :class:`hbfric.ValidationError` whose ``field`` is the key as the
file spells it (``section.key``, ``branch[i].key``), and whose message contains it.
"""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

import hbfric
from hbfric.continuation import continue_amplitude, continue_frequency
from hbfric.io.study import default_study, load_study, parse_study, run_branch

GOOD_BRANCH = {"freq_hz": 6.0, "A_from": 0.0, "A_to": 1.0}


def _with(**sections):
    d = {"branch": [dict(GOOD_BRANCH)]}
    d.update(sections)
    return d


def _error(data) -> hbfric.ValidationError:
    with pytest.raises(hbfric.ValidationError) as e:
        parse_study(data)
    err = e.value
    assert err.field in str(err)  # the message names the key
    return err


# --------------------------------------------------------------------------------
# unknown keys
# --------------------------------------------------------------------------------
@pytest.mark.parametrize("data, field", [
    (_with(foo=1), "foo"),
    (_with(model={"mass": 2325.0}), "model.mass"),
    (_with(options={"harmonic": 25}), "options.harmonic"),
    (_with(output={"directory": "x"}), "output.directory"),
    ({"branch": [dict(GOOD_BRANCH, colour="red")]}, "branch[0].colour"),
    ({"branch": [dict(GOOD_BRANCH), dict(GOOD_BRANCH, A_too=2.0)]}, "branch[1].A_too"),
])
def test_unknown_key_is_named(data, field):
    err = _error(data)
    assert err.field == field
    assert "unknown key" in err.rule


# --------------------------------------------------------------------------------
# wrong types
# --------------------------------------------------------------------------------
@pytest.mark.parametrize("data, field", [
    (_with(model={"M": "heavy"}), "model.M"),
    (_with(model={"k": True}), "model.k"),  # a bool is not a number
    (_with(options={"harmonics": 25.5}), "options.harmonics"),
    (_with(options={"harmonics": 25.0}), "options.harmonics"),  # an integer option
    (_with(options={"tail": 1}), "options.tail"),
    (_with(options={"step_init": "small"}), "options.step_init"),
    (_with(output={"dir": 3}), "output.dir"),
    (_with(output={"plot": False}), "output.plot"),
    ({"branch": [dict(GOOD_BRANCH, freq_hz="6")]}, "branch[0].freq_hz"),
    ({"branch": [dict(GOOD_BRANCH, A_to=float("inf"))]}, "branch[0].A_to"),
    (_with(options="fast"), "options"),  # a section must be a table
    ({"branch": ["6 Hz"]}, "branch[0]"),
])
def test_wrong_type_is_named(data, field):
    assert _error(data).field == field


# --------------------------------------------------------------------------------
# missing or inconsistent branch ranges
# --------------------------------------------------------------------------------
@pytest.mark.parametrize("branch, field", [
    ({"freq_hz": 6.0, "A_from": 0.0}, "branch[0].A_to"),
    ({"freq_hz": 6.0, "A_to": 5.0}, "branch[0].A_to"),
    ({"freq_hz": 6.0}, "branch[0].A_to"),
    ({"freq_hz": 6.0, "amp_from_m": 1e-4}, "branch[0].amp_to_m"),
    ({"amp_m": 1e-3, "freq_from_hz": 2.0}, "branch[0].freq_to_hz"),
    ({"amp_m": 1e-3}, "branch[0].freq_to_hz"),
    ({"A_from": 0.0, "A_to": 1.0}, "branch[0]"),  # neither freq_hz nor amp_m
])
def test_missing_branch_range_is_named(branch, field):
    assert _error({"branch": [branch]}).field == field


def test_no_branch_is_an_error():
    assert _error({}).field == "branch"
    assert _error({"branch": []}).field == "branch"


def test_model_override_and_preset_errors_name_the_key():
    # the model's own validation names its field (mu_s must be >= mu_k = 0.17)
    err = _error(_with(model={"mu_s": 0.1}))
    assert err.field.endswith("mu_s")
    err = _error(_with(model={"preset": "y25-loaded-with-gold"}))
    assert err.field.endswith("preset")


# --------------------------------------------------------------------------------
# files
# --------------------------------------------------------------------------------
def test_load_study_file_errors(tmp_path):
    with pytest.raises(hbfric.ValidationError) as e:
        load_study(tmp_path / "missing.toml")
    assert e.value.field == "study"
    bad = tmp_path / "bad.toml"
    bad.write_text("[model\npreset = 'y25-empty'\n")
    with pytest.raises(hbfric.ValidationError) as e:
        load_study(bad)
    assert e.value.field == "study" and "TOML" in e.value.rule
    typo = tmp_path / "typo.toml"
    typo.write_text("[options]\nharmonics = 25\ntial = true\n\n[[branch]]\nfreq_hz = 6.0\nA_from = 0.0\nA_to = 1.0\n")
    with pytest.raises(hbfric.ValidationError) as e:
        load_study(typo)
    assert e.value.field == "options.tial"


def test_study_file_as_documented_parses_and_runs(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(textwrap.dedent("""
        [model]
        preset = "y25-empty"
        c = 500.0

        [options]
        harmonics = 13
        tail = true
        locked_points = 5

        [[branch]]
        freq_hz = 6.0
        A_from = 0.0
        A_to = 0.9

        [[branch]]
        name = "by amplitude"
        freq_hz = 9.0
        amp_from_m = 0.0
        amp_to_m = 200e-6

        [[branch]]
        amp_m = 1e-3
        freq_from_hz = 2.0
        freq_to_hz = 4.0

        [output]
        dir = "out"
        plot = ""
    """))
    s = load_study(p)
    assert s.model.c == 500.0 and s.model.M == hbfric.preset("y25-empty").M
    assert s.options.harmonics == 13 and s.options.locked_points == 5
    assert [b.kind for b in s.branches] == ["amplitude", "amplitude", "frequency"]
    assert s.branches[1].A_to == pytest.approx(s.model.amplitude_ratio(200e-6, 9.0), rel=1e-15)
    assert s.branches[1].label == "by amplitude"
    assert s.out_dir == str(tmp_path / "out")  # relative to the file
    assert s.plot == ""
    # locked-only branches (A <= 1 throughout): exact, no HB solve, cheap
    b = run_branch(s, s.branches[0])
    ref = continue_amplitude(s.model, 6.0, 0.0, 0.9, s.options)
    assert b.stop_reason == "end of range"
    assert np.array_equal(b["A"], ref["A"]) and np.all(b["topology"] == "locked")
    b = run_branch(s, s.branches[2])  # A(4 Hz, 1 mm) = 0.79 < 1: locked
    ref = continue_frequency(s.model, 1e-3, 2.0, 4.0, s.options)
    assert np.array_equal(b["freq_hz"], ref["freq_hz"]) and np.all(b["topology"] == "locked")


def test_default_study_is_fig8():
    s = default_study()
    assert s.model == hbfric.preset("y25-empty")
    assert [(b.kind, b.freq_hz, b.A_from, b.A_to) for b in s.branches] == [
        ("amplitude", 6.0, 0.0, 5.0), ("amplitude", 9.0, 0.0, 5.0)]
    # the empty study file is the default study's options
    assert parse_study({"branch": [{"freq_hz": 6.0, "A_from": 0.0, "A_to": 5.0}]}).options == s.options


# --------------------------------------------------------------------------------
# hardening: damaged study files, huge numbers, conflicts, duplicate names
# --------------------------------------------------------------------------------
@pytest.mark.parametrize("raw, needle", [
    (b"\x00\x01\x02\xff\xfe binary", "UTF-8"),
    ("[model]\npreset = 'y25-empty'\n".encode("utf-16"), "UTF-8"),
    (b"[model\n", "TOML"),
])
def test_unreadable_study_files_are_named(tmp_path, raw, needle):
    p = tmp_path / "s.toml"
    p.write_bytes(raw)
    with pytest.raises(hbfric.ValidationError) as e:
        load_study(p)
    assert e.value.field == "study" and needle in str(e.value)


def test_huge_numbers_in_a_study_name_the_dotted_key():
    e = _error(_with(options={"harmonics": 1000000000000000000}))
    assert e.field == "options.harmonics" and "<= 200" in e.rule
    e = _error({"branch": [{"freq_hz": 6.0, "A_from": 0.0, "A_to": int("9" * 400)}]})
    assert e.field == "branch[0].A_to" and len(str(e)) < 200
    e = _error({"branch": [{"freq_hz": 6.0, "A_from": 0.0, "A_to": 5000.0}]})
    assert e.field == "branch[0].A_to"
    e = _error({"branch": [{"freq_hz": 1e-6, "A_from": 0.0, "A_to": 1.0}]})
    assert e.field == "branch[0].freq_hz" and "Omega" in e.rule


def test_model_errors_in_a_study_name_the_dotted_key_not_a_flag():
    e = _error(_with(model={"mu_k": 0.3}))
    assert e.field == "model.mu_s" and "--" not in str(e)
    e = _error(_with(model={"M": 1e-308}))
    assert e.field == "model.M"


def test_branch_with_both_freq_and_amp_is_refused():
    e = _error({"branch": [{"freq_hz": 6.0, "amp_m": 1e-3, "A_from": 0.0, "A_to": 1.0,
                            "freq_from_hz": 2.0, "freq_to_hz": 4.0}]})
    assert e.field == "branch[0].amp_m"


def test_duplicate_branch_files_are_refused():
    e = _error({"branch": [dict(GOOD_BRANCH, name="a"), dict(GOOD_BRANCH, A_to=2.0, name="a")]})
    assert e.field == "branch[1].name"
    e = _error({"branch": [dict(GOOD_BRANCH), dict(GOOD_BRANCH, A_to=2.0)]})  # both branch_6Hz.csv
    assert e.field == "branch[1].name"


def test_switch_branches_is_a_study_option():
    from hbfric.io.study import parse_study

    st = parse_study({"options": {"switch_branches": False}, "branch": [{"freq_hz": 6.0, "A_from": 0.0, "A_to": 1.0}]})
    assert st.options.switch_branches is False
    assert _error({"options": {"switch_branches": 1}, "branch": [{"freq_hz": 6.0, "A_from": 0.0, "A_to": 1.0}]}).field \
        == "options.switch_branches"

"""Atomic result files (hbfric.io.files)."""

import json
import os

import numpy as np
import pytest

from hbfric import ValidationError
from hbfric.io.files import csv_text, ensure_dir, to_json, write_atomic, write_csv, write_json


def test_write_atomic_replaces_and_leaves_no_temp(tmp_path):
    p = tmp_path / "a.txt"
    write_atomic(p, "one")
    write_atomic(p, "two")
    assert p.read_text() == "two"
    assert sorted(os.listdir(tmp_path)) == ["a.txt"]


def test_write_atomic_failure_keeps_old_file(tmp_path, monkeypatch):
    p = tmp_path / "a.txt"
    p.write_text("old")

    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError):
        write_atomic(p, "new")
    assert p.read_text() == "old"
    assert sorted(os.listdir(tmp_path)) == ["a.txt"]


def test_unwritable_paths_name_the_field(tmp_path):
    with pytest.raises(ValidationError, match="--json"):
        write_json(tmp_path / "missing" / "x.json", {}, field="--json")
    with pytest.raises(ValidationError, match="directory"):
        write_atomic(tmp_path, "x")


def test_json_converts_numpy_and_nonfinite():
    d = json.loads(to_json({"a": np.float64(1.5), "b": np.arange(3), "c": float("nan"), "d": np.bool_(True)}))
    assert d == {"a": 1.5, "b": [0, 1, 2], "c": None, "d": True}


def test_csv_round_trip_exact_floats(tmp_path):
    x = np.array([0.1, 1 / 3, 2e-300])
    p = write_csv(tmp_path / "t.csv", {"x": x, "k": ["a", "b", "c"]})
    rows = p.read_text().splitlines()
    assert rows[0] == "x,k"
    assert np.array_equal([float(r.split(",")[0]) for r in rows[1:]], x)  # repr round-trips


def test_csv_rejects_ragged_columns():
    with pytest.raises(ValidationError, match="rows"):
        csv_text({"a": [1, 2], "b": [1]})


def test_ensure_dir_creates(tmp_path):
    d = ensure_dir(tmp_path / "x" / "y")
    assert d.is_dir()


# --------------------------------------------------------------------------------
# hardening: modes, symlinks, path rules, verifiable CSV + sidecar pairs
# --------------------------------------------------------------------------------
from hbfric.io.files import check_writable, read_pair, write_pair  # noqa: E402


def test_new_files_follow_the_umask_and_existing_files_keep_their_mode(tmp_path):
    old = os.umask(0o022)
    try:
        p = write_atomic(tmp_path / "a.txt", "x")
        assert (os.stat(p).st_mode & 0o777) == 0o644
        os.chmod(p, 0o640)
        write_atomic(p, "y")
        assert (os.stat(p).st_mode & 0o777) == 0o640 and p.read_text() == "y"
        os.umask(0o077)
        q = write_atomic(tmp_path / "b.txt", "x")
        assert (os.stat(q).st_mode & 0o777) == 0o600
    finally:
        os.umask(old)


def test_a_symlink_keeps_pointing_at_its_rewritten_target(tmp_path):
    target = tmp_path / "real.csv"
    target.write_text("old")
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    write_atomic(link, "new")
    assert link.is_symlink() and target.read_text() == "new"


@pytest.mark.parametrize("path, needle", [("", "empty"), ("-", "stdout"), ("newdir/", "folder"),
                                          ("/proc/x.csv", "not writable")])
def test_bad_output_paths_are_refused_before_the_work(path, needle):
    with pytest.raises(ValidationError) as e:
        check_writable(path, "--csv")
    assert e.value.field == "--csv" and needle in str(e.value)


def test_pair_round_trip_and_every_kind_of_damage(tmp_path):
    p = tmp_path / "b.csv"
    write_pair(p, "a,b\n1,2\n3,4\n", {"x": 1})
    text, side = read_pair(p)
    assert text.endswith("3,4\n") and side == {"x": 1}
    js = tmp_path / "b.csv.json"
    good_side = js.read_text()

    def damaged(csv=None, side=None):
        p.write_bytes(csv if csv is not None else b"a,b\n1,2\n3,4\n")
        js.write_text(side if side is not None else good_side)
        with pytest.raises(ValidationError) as e:
            read_pair(p)
        return str(e.value)

    assert "sidecar is not JSON" in damaged(side="{not json")
    assert "JSON object" in damaged(side="[1, 2]")
    assert "csv_check" in damaged(side='{"x": 1}')
    assert "does not match" in damaged(csv=b"a,b\n1,2\n")          # truncated
    assert "does not match" in damaged(csv=b"a,b\n1,2\n3,5\n")     # same size, edited
    assert "does not match" in damaged(csv=b"\x00\xff\xfe binary")  # binary
    assert "does not match" in damaged(csv=b"")                    # empty


def test_a_writer_killed_between_the_renames_leaves_a_pair_no_reader_accepts(tmp_path, monkeypatch):
    p = tmp_path / "b.csv"
    write_pair(p, "a\n1\n", {"run": 1})
    real_replace = os.replace
    calls = []

    def replace_then_die(src, dst):
        calls.append(dst)
        if len(calls) == 2:  # the sidecar's rename: the process is killed here
            raise KeyboardInterrupt
        return real_replace(src, dst)

    monkeypatch.setattr(os, "replace", replace_then_die)
    with pytest.raises(KeyboardInterrupt):
        write_pair(p, "a\n1\n2\n", {"run": 2})
    monkeypatch.setattr(os, "replace", real_replace)
    assert p.read_text() == "a\n1\n2\n"  # the new CSV beside the old sidecar
    with pytest.raises(ValidationError, match="does not match"):
        read_pair(p)
    assert not [f for f in os.listdir(tmp_path) if f.endswith(".tmp")]


def test_concurrent_writers_of_one_pair_leave_a_consistent_pair(tmp_path):
    import threading

    p = tmp_path / "b.csv"
    texts = [f"a\n{i}\n" + "x\n" * i for i in range(8)]
    threads = [threading.Thread(target=write_pair, args=(p, t, {"i": i})) for i, t in enumerate(texts)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    text, side = read_pair(p)
    assert text == texts[side["i"]]


def test_versions_from_metadata_without_importing_the_packages():
    import subprocess
    import sys
    from importlib import metadata

    from hbfric.io import files

    code = ("import sys; from hbfric.io import versions; v = versions(); "
            "print(sorted(m for m in ('scipy', 'sympy', 'matplotlib') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
    for name in files.VERSIONED_PACKAGES:  # the independent reference: importlib.metadata
        assert files.installed_version(name) == metadata.version(name)
    assert files.installed_version("no-such-distribution-hbfric") is None


# --------------------------------------------------------------------------------
# tables: a result's columns and sidecar as one verified pair
# --------------------------------------------------------------------------------
from hbfric.io import read_table, save_result, write_table  # noqa: E402


def test_write_table_round_trips_columns_and_sidecar(tmp_path):
    x = np.array([0.1, 1 / 3, -2e-300])
    csv_p, json_p = write_table(tmp_path / "t.csv", {"x": x, "k": ["a", "b", "c"]}, {"note": np.float64(2.5)})
    assert json_p == tmp_path / "t.csv.json"
    rows, side = read_table(csv_p)
    assert [r["k"] for r in rows] == ["a", "b", "c"]
    assert np.array_equal([float(r["x"]) for r in rows], x)  # repr round-trips exactly
    assert side == {"note": 2.5}  # the pair record is checked and removed


def test_read_table_refuses_a_csv_edited_after_writing(tmp_path):
    csv_p, _ = write_table(tmp_path / "t.csv", {"x": [1.0, 2.0]}, {})
    csv_p.write_text(csv_p.read_text().replace("2.0", "3.0"))
    with pytest.raises(ValidationError, match="does not match its sidecar"):
        read_table(csv_p, field="table")


def test_save_result_writes_what_the_result_gives(tmp_path):
    class Result:
        def columns(self):
            return {"a": [1, 2]}

        def sidecar(self):
            return {"what": "test"}

    csv_p, json_p = save_result(Result(), tmp_path / "r.csv", tmp_path / "side.json")
    rows, side = read_table(csv_p, json_p)
    assert [r["a"] for r in rows] == ["1", "2"] and side == {"what": "test"}

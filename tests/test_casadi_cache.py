"""The disk cache of casadi Functions: a loaded Function computes what the built one
computes (bitwise), and a missing, corrupt, foreign or unwritable cache only means a
build."""

import os

import casadi as ca
import numpy as np
import pytest

from hbfric import casadi_cache
from hbfric import harmonic_balance as hbm


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv(casadi_cache.ENV_DIR, str(folder))
    return folder


def _small():
    x = ca.SX.sym("x", 2)
    p = ca.SX.sym("p")
    r = ca.vertcat(ca.sin(p * x[0]) + x[1] ** 3, ca.exp(-x[0] * x[1]) - p)
    return ca.Function("small", [x, p], [r, ca.jacobian(r, x), ca.jacobian(r, p)])


def _outputs(fun, *args):
    return [np.array(v) for v in fun.call(list(args))]


def _entries(folder):
    return sorted(folder.glob(f"*{casadi_cache.SUFFIX}")) if folder.exists() else []


def test_round_trip_is_bitwise_and_select_keeps_the_expressions(cache):
    built = _small()
    assert casadi_cache.store("small", (1, "a"), built)
    loaded = casadi_cache.load("small", (1, "a"))
    assert loaded is not None
    rng = np.random.default_rng(3)
    for _ in range(5):
        x, p = rng.normal(size=2), float(rng.normal())
        for a, b in zip(_outputs(built, x, p), _outputs(loaded, x, p)):
            assert np.array_equal(a, b)
        sub = casadi_cache.select(loaded, (0, 2), "sub")
        got = _outputs(sub, x, p)
        ref = _outputs(built, x, p)
        assert np.array_equal(got[0], ref[0]) and np.array_equal(got[1], ref[2])
    assert not list(cache.glob("*.tmp")), "the atomic write leaves no temporary file"


def test_function_builds_once_then_loads(cache):
    calls = []

    def build():
        calls.append(1)
        return _small()

    f1, _, hit1 = casadi_cache.function("small", (2,), build)
    f2, _, hit2 = casadi_cache.function("small", (2,), build)
    assert (hit1, hit2, len(calls)) == (False, True, 1)
    assert casadi_cache.load("small", (3,)) is None  # another key is another entry


@pytest.mark.parametrize("damage", ["flip", "truncate", "empty", "garbage"])
def test_a_damaged_entry_is_never_used_and_is_removed(cache, damage):
    casadi_cache.store("small", (4,), _small())
    (path,) = _entries(cache)
    raw = path.read_bytes()
    if damage == "flip":
        i = len(raw) - 100
        raw = raw[:i] + bytes([raw[i] ^ 0x01]) + raw[i + 1:]
    elif damage == "truncate":
        raw = raw[: len(raw) // 2]
    elif damage == "empty":
        raw = b""
    else:
        raw = os.urandom(256)
    path.write_bytes(raw)
    assert casadi_cache.load("small", (4,)) is None
    assert not path.exists()
    fun, _, hit = casadi_cache.function("small", (4,), _small)
    assert not hit and _entries(cache)


def test_an_entry_under_another_key_is_refused(cache):
    casadi_cache.store("small", (5,), _small())
    (path,) = _entries(cache)
    other = casadi_cache.entry_path(cache, "small", (6,))
    path.rename(other)  # the right name, the wrong content
    assert casadi_cache.load("small", (6,)) is None


def test_the_key_holds_versions_and_the_sources(cache, monkeypatch):
    casadi_cache.store("small", (7,), _small())
    assert casadi_cache.load("small", (7,)) is not None
    monkeypatch.setattr(casadi_cache, "source_fingerprint", lambda: "edited sources")
    assert casadi_cache.load("small", (7,)) is None
    monkeypatch.setattr(ca, "__version__", "0.0.0")
    assert "0.0.0" in casadi_cache.full_key("small", (7,))


def test_unwritable_or_disabled_cache_only_builds(tmp_path, monkeypatch):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    monkeypatch.setenv(casadi_cache.ENV_DIR, str(blocker / "cache"))  # cannot be created
    assert casadi_cache.store("small", (8,), _small()) is False
    fun, _, hit = casadi_cache.function("small", (8,), _small)
    assert not hit and isinstance(fun, ca.Function)
    for off in ("", "0", "off"):
        monkeypatch.setenv(casadi_cache.ENV_DIR, off)
        assert casadi_cache.cache_dir() is None
        assert casadi_cache.store("small", (8,), _small()) is False


def test_a_function_too_large_to_gain_is_not_stored(cache, monkeypatch):
    fun = _small()
    monkeypatch.setattr(casadi_cache, "MAX_INSTRUCTIONS", fun.n_instructions() - 1)
    assert casadi_cache.store("small", (9,), fun) is False
    assert not _entries(cache)


def test_default_folder_follows_xdg(tmp_path, monkeypatch):
    monkeypatch.delenv(casadi_cache.ENV_DIR, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert casadi_cache.cache_dir() == tmp_path / "xdg" / "hbfric"
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/not/allowed")
    assert casadi_cache.cache_dir() == casadi_cache.Path.home() / ".cache" / "hbfric"


def test_prune_removes_the_least_recently_used(cache):
    for k in range(3):
        casadi_cache.store("small", (10 + k,), _small())
    paths = [casadi_cache.entry_path(cache, "small", (10 + k,)) for k in range(3)]
    for age, p in zip((300, 200, 100), paths):
        t = p.stat().st_mtime - age
        os.utime(p, (t, t))
    casadi_cache.load("small", (10,))  # used now: the newest
    size = paths[0].stat().st_size
    casadi_cache.prune(cache, max_bytes=2 * size)
    assert [p.exists() for p in paths] == [True, False, True]


def test_event_balance_functions_from_the_cache_compute_what_a_build_computes(cache):
    topo, H = hbm.Topology.pure_slip(), 5
    hbm._compiled.cache_clear()
    built, _ = hbm._compiled(topo, H, (1,), True)  # a build, stored
    assert len(_entries(cache)) == 1
    hbm._compiled.cache_clear()
    loaded, _ = hbm._compiled(topo, H, (1,), True)  # from the cache
    hbm._compiled.cache_clear()
    z = np.array([0.3, 3.5])
    P = np.array([0.8, 0.05, 1.7, 0.0, 1.0])[: built[2].size1_in(1)]
    for fb, fl in zip(built, loaded):
        for a, b in zip(_outputs(fb, z, P), _outputs(fl, z, P)):
            assert np.array_equal(a, b)

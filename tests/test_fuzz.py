"""Fuzz of the command line and the public constructors (hypothesis).

The promise under test (README, "Every command that computes a steady state reports
failure honestly"): whatever the input, the outcome is one of

* exit 2 with exactly one line on stderr (``hbfric: error: ...``), a user mistake;
* exit 3 with a reason on stderr, a failed solve;
* exit 0 with finite results;

never a traceback (an exception escaping ``main``) and never a hang. The CLI runs in
this process (``main(argv)``), the examples are bounded (``max_examples``) and every
example has a deadline, so the whole file stays within about a minute.
"""

from __future__ import annotations

import json
import sys
import math

import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from hbfric.cli import main  # noqa: E402
from hbfric.errors import ValidationError  # noqa: E402

# numbers as a user types them: ordinary, edge, extreme and not numbers at all
_WORDS = st.sampled_from(["0", "-1", "1", "1e-308", "1e308", "1e400", "nan", "inf", "-inf", "abc", "",
                          "5e-324", "0.17", "0.204", "3.0071", "1e-15", "1e15", "100000000000000000000"])
_NUM = st.one_of(_WORDS, st.floats(min_value=-1e6, max_value=1e6, allow_nan=False).map(repr),
                 st.floats(min_value=1e-12, max_value=1e12).map(lambda x: f"{x:.6g}"))

_MODEL_FLAGS = ["--M", "--m", "--k", "--c", "--mu-s", "--mu-k", "--N"]
_FINITE_KEYS = ("A", "rms_acc_m_s2", "peak_acc_m_s2", "rms_dq_N", "peak_dq_N", "dq_over_q0", "u1_amplitude_m")


_PRESET = {"--M": 2325.0, "--m": 650.0, "--k": 830e3, "--c": 0.0, "--mu-s": 0.204, "--mu-k": 0.17, "--N": 9126.0}


def _near(x):
    """A value within a factor 3 of the preset's (most examples should solve)."""
    if x == 0.0:
        return st.floats(min_value=0.0, max_value=2000.0).map(repr)
    return st.floats(min_value=x / 3, max_value=x * 3).map(repr)


def _often(good, bad):
    """``good`` six times as often as ``bad``."""
    return st.one_of(good, good, good, good, good, good, bad)


@st.composite
def _model_flags(draw):
    out = []
    for flag in draw(st.lists(st.sampled_from(_MODEL_FLAGS), max_size=3, unique=True)):
        out += [flag, draw(_often(_near(_PRESET[flag]), _NUM))]
    return out


@st.composite
def _steady_like(draw):
    cmd = draw(st.sampled_from(["steady", "hb"]))
    argv = [cmd, "--json", "-"]
    # frequency near the Y25 range most of the time, anything some of the time
    argv += ["--freq", draw(_often(st.floats(min_value=0.5, max_value=20).map(repr), _NUM))]
    argv += ["--amp", draw(_often(st.floats(min_value=1e-5, max_value=5e-3).map(repr), _NUM))]
    argv += draw(_model_flags())
    if cmd == "hb":
        argv += ["--harmonics", draw(st.sampled_from(["1", "7", "25", "25", "25", "0", "-3", "201", "x", "1e3"]))]
        if draw(st.booleans()):
            argv.append("--no-tail")
    return argv


@st.composite
def _simulate(draw):
    argv = ["simulate", "--json", "-", "--duration", draw(_often(st.sampled_from(["0.2", "0.5"]), _NUM))]
    argv += ["--u0", draw(_often(st.floats(min_value=-0.05, max_value=0.05).map(repr), _NUM))]
    if draw(st.booleans()):
        argv += ["--freq", draw(st.floats(min_value=0.5, max_value=20).map(repr)),
                 "--amp", draw(st.floats(min_value=0, max_value=2e-3).map(repr))]
    argv += draw(_model_flags())
    return argv


@st.composite
def _refusals(draw):
    """Commands whose full run is long (continue, map, crosscheck, paper), each with at
    least one flag that must be refused before any work: the validation layer."""
    cmd = draw(st.sampled_from(["continue", "map", "crosscheck", "paper"]))
    bad = draw(st.sampled_from([
        ["--M", "1e-308"], ["--k", "1e308"], ["--mu-k", "0.5"], ["--harmonics", "0"], ["--harmonics", "nan"],
        ["--workers", "-1"], ["--workers", "0"], ["--csv", ""], ["--csv", "nodir/"], ["--plot", "-"],
        ["--plot", "x.txt"], ["--A-to", "1e4"], ["--freq", "1e-9"], ["--n-freq", "0"], ["--n-A", "1e9"],
        ["--freq-from", "1e-308"], ["--dither-freq", "90"], ["--preset", "nope"], ["--study", "missing.toml"],
    ]))
    argv = [cmd] + bad + draw(_model_flags())
    if cmd == "continue" and draw(st.booleans()):
        argv += ["--freq", draw(_NUM), "--A-from", draw(_NUM), "--A-to", draw(_NUM)]
    return argv


def argv_kind(strategy) -> str:
    return getattr(strategy, "function", None).__name__ if hasattr(strategy, "function") else str(strategy)[:30]


def _check_outcome(code, out, err, argv):
    lines = [ln for ln in err.splitlines() if ln.strip() and not ln.startswith("hbfric: warning:")]
    assert code in (0, 2, 3), (argv, code, err)
    if code == 2:
        assert len(lines) == 1 and lines[0].startswith("hbfric: error:"), (argv, err)
        assert "np.float64" not in lines[0] and "Traceback" not in err, (argv, err)
    elif code == 3:
        assert any(ln.startswith("hbfric: error:") and len(ln) > 20 for ln in lines), (argv, err)
    else:
        d = json.loads(out)
        for k in _FINITE_KEYS:
            if k in d:
                assert d[k] is not None and math.isfinite(d[k]), (argv, k, d[k])


DEBUG = False
# the deadline guards against a hang, it is not a timing test: an example takes well under
# a second on a quiet machine, but the first one also builds the casadi functions, which
# took 31 s on two cores shared with eight other jobs
_FUZZ = settings(max_examples=200, deadline=120_000, derandomize=True,
                 suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


@pytest.mark.parametrize("strategy, n", [(_steady_like(), 400), (_simulate(), 200), (_refusals(), 200)],
                         ids=["steady-hb", "simulate", "refusals"])
def test_cli_outcomes_are_clean(strategy, n, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    seen = {0: 0, 2: 0, 3: 0}

    @settings(_FUZZ, max_examples=n)
    @given(strategy)
    def run(argv):
        if DEBUG:
            print("RUN", argv, file=sys.__stderr__, flush=True)
        code = main(argv)
        out, err = capsys.readouterr()
        _check_outcome(code, out, err, argv)
        if code == 2 and DEBUG:
            print(argv, err.strip(), file=sys.__stderr__)
        seen[code] = seen.get(code, 0) + 1

    run()
    print(f"fuzz {argv_kind(strategy)}: outcomes {seen}")
    assert sum(seen.values()) >= n // 2  # the examples did run


# -- the public constructors -----------------------------------------------------------
_ANY = st.one_of(st.none(), st.booleans(), st.text(max_size=4), st.integers(min_value=-10, max_value=10**400),
                 st.floats(allow_nan=True, allow_infinity=True), st.just(10**400), st.lists(st.integers(), max_size=2))


@_FUZZ
@given(M=_ANY, k=_ANY, mu_s=_ANY, N=_ANY)
def test_oscillator_is_built_or_refused_with_validation_error(M, k, mu_s, N):
    from hbfric import Oscillator

    try:
        o = Oscillator(M=M, m=650.0, k=k, mu_s=mu_s, mu_k=0.17, N=N)
    except ValidationError as exc:
        assert exc.field in ("M", "m", "k", "mu_s", "mu_k", "N", "c", "g")
        assert len(str(exc)) < 400
    else:
        assert all(math.isfinite(x) for x in (o.M, o.k, o.mu_s, o.N, o.omega0, o.lock_zone))


@_FUZZ
@given(h=_ANY, tol=_ANY, tail=_ANY, which=st.sampled_from(["hb", "steady", "continuation", "dlft", "harmonic",
                                                            "track", "preset"]))
def test_options_and_inputs_are_built_or_refused_with_validation_error(h, tol, tail, which):
    from hbfric import Harmonic, Track, preset
    from hbfric.continuation import ContinuationOptions
    from hbfric.dlft import DLFTOptions
    from hbfric.harmonic_balance import HBOptions
    from hbfric.steady import SteadyOptions

    make = {
        "hb": lambda: HBOptions(harmonics=h, tol=tol, tail=tail),
        "steady": lambda: SteadyOptions(n_harmonics=h, tol=tol),
        "continuation": lambda: ContinuationOptions(harmonics=h, tail=tail),
        "dlft": lambda: DLFTOptions(harmonics=h, tol=tol),
        "harmonic": lambda: Harmonic(h, tol),
        "track": lambda: Track(components=h),
        "preset": lambda: preset(h),
    }[which]
    try:
        make()
    except ValidationError as exc:
        assert len(str(exc)) < 400

"""Write ``tests/regression/golden.json``: the suite's regression values.

A regression value is a number the package computed itself and that a test pins, so
that an unintended change of the result shows up. It is *not* a confirmation: nothing
independent of the package produced it. The verification tests (closed forms, Den
Hartog's solution, the exact solver against a second method, convergence studies,
brute-force sums) live beside the modules they test; the values below are what is left
once those have checked what can be checked independently (e.g. a located
symmetry-breaking point is confirmed by the time domain to 1e-8, and pinned here to
the digits the continuation reproduces).

This script RECOMPUTES every value with the current code and overwrites golden.json.
Run it only after a change that is meant to move a value, and say in the commit which
values moved and why::

    PYTHONPATH=src python tests/regression/make_golden.py           # rewrite golden.json
    PYTHONPATH=src python tests/regression/make_golden.py --check   # compare, write nothing

``tests/regression/test_*.py`` compare the current code against the stored values at
the tolerance stored with each (``rel`` or ``abs``), the reproducibility the case's
``why`` states, not an accuracy.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import math
import platform
import shutil
import sys
from pathlib import Path
from typing import Callable

HERE = Path(__file__).resolve().parent
GOLDEN = HERE / "golden.json"
sys.path.insert(0, str(HERE.parent))  # tests/: shared_runs, as under pytest

import numpy as np  # noqa: E402

import hbfric  # noqa: E402
from hbfric.continuation import continue_amplitude  # noqa: E402
from hbfric.timedomain import steady_state  # noqa: E402
from hbfric.timedomain import simulate  # noqa: E402

from shared_runs import period_doubling_run  # noqa: E402

Y25 = hbfric.preset("y25-empty")


@dataclasses.dataclass(frozen=True)
class Case:
    """One regression value: ``compute(get)`` with ``get(fn, *args, **kw)`` a memo of
    ``fn(*args, **kw)`` (the ``solved`` fixture under pytest), compared at ``rel`` or
    ``abs``."""

    name: str
    group: str
    compute: Callable
    why: str
    rel: float | None = None
    abs: float | None = None
    slow: bool = False  # over ~3 s when no verification test has made its run yet


# ---- the calls below are the same (function, arguments) as in the verification tests,
# ---- so that under pytest the session memo computes each run once
def _dither_run(get):
    track = hbfric.Track.harmonic(dither_amp_m=1.75e-6, dither_freq_hz=90.0)
    return get(simulate, Y25, track, 12.0, u0=14 * Y25.lock_zone)  # tests/paper/test_claims.py::_run


def _steady_566um(get):
    return get(steady_state, Y25, hbfric.Track.harmonic(566e-6, 6.0))  # tests/paper/test_claims.py::_steady


def _symmetry_breaking_A(freq):
    def compute(get):
        b = get(continue_amplitude, Y25, freq, 1.0, 5.0)  # tests/test_continuation.py::_preset_branch
        (sb,) = [s for s in b.special if s.kind == "symmetry-breaking"]
        return float(sb.A)

    return compute


def _period_doubling_freq(get):
    _, b = get(period_doubling_run)  # the pd_run fixture of tests/conftest.py
    (pd,) = [s for s in b.special if s.kind == "period-doubling" and "jumps" not in s.detail]
    return float(pd.parameter)


def _describing_ratio(get):
    from hbfric.harmonic_balance import describing

    ex = get(steady_state, Y25, hbfric.Track.harmonic(2e-3, 6.0))
    return float(describing.describing_response(Y25, 6.0, 2e-3).amplitude_m / ex.u1_amplitude - 1.0)


_TD = ("the exact steady state is converged to a scaled residual of 1e-11 and is good to "
       "~1e-11 relative (tests/test_steady.py); 1e-9 leaves a factor 100 for a change of "
       "its section or Newton path that does not change the orbit")
_LOC = ("located by the continuation's secant on the multiplier at the location target "
        "1e-8 (the corrector's acceptance at the rounding floor moves it by ~1e-9); "
        "confirmed independently by the time domain to 1e-8 in tests/test_continuation.py")

CASES = (
    Case("paper.claim3_dither_1p75um_stop_time_s", "paper",
         lambda get: float(_dither_run(get).stop_time),
         "t of the last stick of a 12 s run (~1260 events, each polished to rounding; the "
         "README quotes 9.188 s)", rel=1e-6),
    Case("paper.claim3_dither_1p75um_final_u_m", "paper",
         lambda get: float(abs(_dither_run(get).final_u)),
         "u at that stick (README: 0.6754 mm); verification: below the closed-form "
         "dither-reduced lock zone, tests/paper/test_claims.py", rel=1e-6),
    Case("paper.claim4_566um_stick_fraction", "paper",
         lambda get: float(_steady_566um(get).stick_fraction), _TD + " (README: 0.588)", abs=1e-9),
    Case("paper.claim4_566um_peak_acc_m_s2", "paper",
         lambda get: float(_steady_566um(get).peak_acc), _TD + " (README: 0.7924 m/s^2)", rel=1e-9),
    Case("paper.claim4_566um_peak_dq_N", "paper",
         lambda get: float(_steady_566um(get).peak_dq), _TD + " (README: 2357 N)", rel=1e-9),
    Case("continuation.symmetry_breaking_A_y25_1p5Hz", "continuation", _symmetry_breaking_A(1.5),
         _LOC + " (printed by examples/stability.py)", rel=1e-8),
    Case("continuation.symmetry_breaking_A_y25_1p6Hz", "continuation", _symmetry_breaking_A(2.0 * 0.8),
         _LOC, rel=1e-8),
    Case("continuation.period_doubling_freq_hz", "continuation", _period_doubling_freq,
         "shared_runs.PD_ARGS at H = 50, located to |lambda + 1| < 1e-9; the exact period-1 "
         "orbit's multiplier crosses -1 within 1e-8 Hz of it (tests/test_continuation.py)", rel=1e-9,
         slow=True),
    Case("describing.pure_slip_6Hz_2mm_u1_ratio_minus_1", "describing", _describing_ratio,
         "the describing function's first harmonic over the exact one, minus 1, at 6 Hz, 2 mm "
         "(a closed form over a converged steady state: 1e-9 absolute)", abs=1e-9),
)


def load() -> dict:
    """The stored values: ``{name: {"value", "rel" | "abs", "why"}}``."""
    return json.loads(GOLDEN.read_text())["values"]


def compare(case: Case, got: float, stored: dict) -> str | None:
    """``None`` if ``got`` is within the stored tolerance of the stored value, else why not."""
    want = stored["value"]
    if not math.isfinite(got):
        return f"{case.name}: got {got!r}"
    if "rel" in stored:
        ok, tol = abs(got - want) <= stored["rel"] * abs(want), f"rel {stored['rel']:g}"
    else:
        ok, tol = abs(got - want) <= stored["abs"], f"abs {stored['abs']:g}"
    return None if ok else f"{case.name}: {got!r} vs stored {want!r} ({tol})"


def _memo():
    cache = {}

    def get(fn, *args, **kwargs):
        key = (fn, args, tuple(sorted(kwargs.items())))
        if key not in cache:
            cache[key] = fn(*args, **kwargs)
        return cache[key]

    return get, cache


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--check", action="store_true", help="compare with golden.json, write nothing")
    args = p.parse_args(argv)
    get, cache = _memo()
    values = {}
    try:
        for c in CASES:
            with contextlib.redirect_stdout(sys.stderr):  # the CLI runs print their summaries
                v = c.compute(get)
            tol = {"rel": c.rel} if c.rel is not None else {"abs": c.abs}
            values[c.name] = {"value": v, **tol, "why": c.why}
            print(f"{c.name:50s} {v!r}", file=sys.stderr)
    finally:
        for key, res in cache.items():
            if key[0] is period_doubling_run:
                shutil.rmtree(res[0].parent, ignore_errors=True)
    if args.check:
        stored = load()
        bad = [m for c in CASES if (m := compare(c, values[c.name]["value"], stored[c.name]))]
        print("\n".join(bad) or f"all {len(CASES)} regression values reproduced")
        return 1 if bad else 0
    doc = {
        "_": "regression values, not confirmations: written by tests/regression/make_golden.py, "
             "which recomputes them with the current code; do not edit by hand",
        "written_with": {"hbfric": hbfric.__version__, "python": platform.python_version(),
                         "numpy": np.__version__, "machine": platform.machine()},
        "values": values,
    }
    GOLDEN.write_text(json.dumps(doc, indent=1) + "\n")
    print(f"wrote {len(values)} values to {GOLDEN}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

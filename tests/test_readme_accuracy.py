"""The README's accuracy table ("Accuracy and speed"), asserted at the figures it quotes.

Reference: the exact time-domain steady state (:func:`hbfric.timedomain.steady_state`, good
to ~1e-11 relative, tests/test_steady.py), against which the harmonic balance's error
is measured by ``benchmarks/hb.py --accuracy-table``. Each figure in the README is that
error rounded up to its last digit, so a figure ``q`` with last-digit unit ``d`` claims
``q - d < error <= q`` (``< 1e-14``: ``error < 1e-14``). The test reads the figures from
the README and asserts exactly that claim, and that the README's table is the
benchmark's output character for character (one source for the numbers).
"""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _bench():
    spec = importlib.util.spec_from_file_location("benchmarks_hb", ROOT / "benchmarks" / "hb.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _readme_table() -> str:
    text = (ROOT / "README.md").read_text()
    start = text.index("| point | variant | H = 7 | H = 25 |")
    return text[start:text.index("\n\n", start)]


@pytest.fixture(scope="module")
def bench():
    return _bench()


@pytest.fixture(scope="module")
def errors(bench):
    return bench.accuracy_errors()


def _claim(figure: str):
    """``(low, high)`` such that the figure claims ``low < error <= high``."""
    if figure.startswith("<"):
        return 0.0, float(figure[1:])
    m = re.fullmatch(r"(\d)\.(\d)e(-?\d+)", figure)
    assert m, f"unexpected figure {figure!r}"
    q, unit = float(figure), 10.0 ** (int(m.group(3)) - 1)
    return q - unit, q


@pytest.mark.slow
def test_readme_table_is_the_benchmark_output(bench, errors):
    assert _readme_table() == bench.accuracy_table(errors)


@pytest.mark.slow
def test_readme_figures_hold_at_the_accuracy_they_quote(bench, errors):
    rows = [ln.strip("|").split("|") for ln in _readme_table().splitlines()[2:]]
    label = None
    checked = 0
    for cells in rows:
        cells = [c.strip() for c in cells]
        label = cells[0] or label
        for H, figure in zip(bench.ACCURACY_HS, cells[2:]):
            low, high = _claim(figure)
            err = errors[(label, cells[1], H)]
            assert low < err <= high or (low == 0.0 and err < high), (label, cells[1], H, figure, err)
            checked += 1
    assert checked == len(bench.ACCURACY_ROWS) * len(bench.ACCURACY_VARIANTS) * len(bench.ACCURACY_HS)


@pytest.mark.parametrize("err, figure", [(9.527e-7, "9.6e-7"), (9.5e-7, "9.5e-7"), (9.93e-3, "1.0e-2"),
                                         (0.27085, "2.8e-1"), (1.3e-15, "< 1e-14"), (4.2e-3, "4.2e-3")])
def test_quote_rounds_up_to_two_digits(bench, err, figure):
    assert bench.quote_error(err) == figure
    low, high = _claim(figure)
    assert low < err <= high

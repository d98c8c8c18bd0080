"""The comparison every ``tests/regression/test_*.py`` makes: recompute a case of
:mod:`regression.make_golden` (through the session's ``solved`` memo, so the runs the
verification tests already made are reused) and compare it with ``golden.json``."""

from __future__ import annotations

import pytest

from regression.make_golden import CASES, compare, load

STORED = load()


def cases(group):
    """The cases of ``group``, as pytest parameters named by the value."""
    return [pytest.param(c, id=c.name.split(".", 1)[1], marks=[pytest.mark.slow] if c.slow else [])
            for c in CASES if c.group == group]


def check(case, solved):
    """Assert the current code reproduces the stored regression value of ``case``."""
    assert case.name in STORED, f"{case.name} is not in golden.json: run tests/regression/make_golden.py"
    msg = compare(case, case.compute(solved), STORED[case.name])
    assert msg is None, msg

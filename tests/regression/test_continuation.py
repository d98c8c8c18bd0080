"""Regression values, not confirmations: the located special points of the continuation
(tests/test_continuation.py confirms each with the exact time domain).

The values are in golden.json, written by make_golden.py with the code that produced
them; a failure means the code now computes a different number, which is a bug unless
the change was meant (then rerun make_golden.py and say why in the commit).
"""

from __future__ import annotations

import pytest

from regression._check import cases, check


@pytest.mark.parametrize("case", cases("continuation"))
def test_regression_value_not_a_confirmation(case, solved, request):
    if "period_doubling" in case.name:
        request.getfixturevalue("pd_run")  # the run and the removal of its folder at the end
    check(case, solved)

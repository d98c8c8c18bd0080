"""Regression values, not confirmations: the paper's claims as the exact model gives
them (tests/paper/test_claims.py verifies what is independent of these numbers).

The values are in golden.json, written by make_golden.py with the code that produced
them; a failure means the code now computes a different number, which is a bug unless
the change was meant (then rerun make_golden.py and say why in the commit).
"""

from __future__ import annotations

import pytest

from regression._check import cases, check


@pytest.mark.parametrize("case", cases("paper"))
def test_regression_value_not_a_confirmation(case, solved):
    check(case, solved)

"""Tests of :mod:`hbfric.continuation.options`: the HB options nested, the flat keys of
study files and the CLI mapped onto them and back."""

from __future__ import annotations

import pytest

import hbfric
from hbfric.continuation import ContinuationOptions
from hbfric.harmonic_balance import HBOptions


def test_flat_keys_round_trip_into_the_nested_hb_options():
    o = ContinuationOptions.from_flat(harmonics=13, tail=False, tol=1e-10, step_max=0.1, locked_points=5)
    assert o.hb == HBOptions(harmonics=13, tail=False, tol=1e-10)
    assert o.step_max == 0.1 and o.locked_points == 5
    assert ContinuationOptions.from_flat(**o.flat()) == o
    # the study file's [options] keys: every field once, the HB ones included
    keys = ContinuationOptions.flat_keys()
    assert {"harmonics", "tail", "tol", "jit", "step_init", "switch_branches", "locate_tol"} <= set(keys)
    assert "hb" not in keys and keys["harmonics"] is int and keys["tail"] is bool


def test_defaults_and_the_balance_of_a_period_multiple():
    o = ContinuationOptions()
    assert o.hb.harmonics == 25 and o.hb.tail and o.hb.tol == 1e-11
    hb2 = o.hb_options(period_multiple=2, harmonics=50)
    assert hb2.period_multiple == 2 and hb2.harmonics == 50 and hb2.tol == o.hb.tol


@pytest.mark.parametrize("kw, field", [(dict(hb=25), "hb"), (dict(step_init=0.5), "step_init"),
                                       (dict(max_corrector=0), "max_corrector")])
def test_validation_names_the_field(kw, field):
    with pytest.raises(hbfric.ValidationError) as e:
        ContinuationOptions(**kw)
    assert e.value.field == field


def test_an_unknown_flat_key_is_named():
    with pytest.raises(hbfric.ValidationError) as e:
        ContinuationOptions.from_flat(harmonic=3)
    assert e.value.field == "harmonic"

"""Tests of :mod:`hbfric.parallel` against its docstring: results in the order of the
jobs whatever the completion order, progress once per result, an error or Ctrl-C in
the caller cancelling the rest and stopping the own pool's workers at once. (The Dask
client is exercised with the map and the branch cross-check in
``tests/crosscheck/``, which start one cluster for all their tests.)"""

from __future__ import annotations

import concurrent.futures as cf
import os
import time

import pytest

from hbfric.errors import ValidationError
from hbfric.parallel import parallel_map


def _sleep_then_negate(x):
    """A job whose completion order is the reverse of its order (later jobs are quicker)."""
    time.sleep(0.05 * (3 - x) if x < 3 else 0.0)
    return -x


def _slow_unless_first(x):
    if x:
        time.sleep(60.0)
    return os.getpid()


def _fail_on_two(x):
    if x == 2:
        raise ArithmeticError("job 2")
    return x


def test_serial_order_and_progress():
    seen = []
    out = parallel_map(abs, [-3, 2, -1], workers=1, progress=lambda d, n: seen.append((d, n)))
    assert out == [3, 2, 1] and seen == [(1, 3), (2, 3), (3, 3)]


def test_process_pool_keeps_the_order_of_the_jobs():
    seen = []
    out = parallel_map(_sleep_then_negate, range(4), workers=2, progress=lambda d, n: seen.append((d, n)))
    assert out == [0, -1, -2, -3]
    assert seen == [(1, 4), (2, 4), (3, 4), (4, 4)]


def test_executor_is_used_and_left_open():
    with cf.ThreadPoolExecutor(max_workers=2) as ex:
        assert parallel_map(_sleep_then_negate, range(4), executor=ex) == [0, -1, -2, -3]
        assert ex.submit(abs, -1).result() == 1  # the caller's executor is not shut down


def test_an_error_in_a_job_reaches_the_caller():
    with pytest.raises(ArithmeticError, match="job 2"):
        parallel_map(_fail_on_two, range(4), workers=2)


def test_interrupt_stops_the_own_pool_at_once():
    def interrupt(done, total):
        raise KeyboardInterrupt

    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        parallel_map(_slow_unless_first, [0, 1, 1, 1], workers=2, progress=interrupt)
    # the queued and running 60 s jobs are cancelled / terminated, not waited for
    assert time.monotonic() - t0 < 3.0


@pytest.mark.parametrize("bad", [0, -1, 1.5, "2", True])
def test_workers_must_be_a_positive_integer(bad):
    with pytest.raises(ValidationError, match="workers"):
        parallel_map(abs, [1, 2], workers=bad)

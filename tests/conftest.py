"""Fixtures shared by the whole test suite.

Expensive results that several tests read (an exact steady state, a branch, a long
time-domain run) are computed once per session through the ``solved`` fixture, and not
through module-level caches: pytest owns their lifetime, a test that needs a result
says so in its signature, and a ``-k``/``-m`` selection computes only what the selected
tests use. Regression tests (tests/regression) read the same memo, so a run that the
verification tests made is not repeated for its pinned value.

The results are treated as read-only by every test (they are frozen result objects or
arrays nobody writes to); a test that wants to change one copies it first.
"""

from __future__ import annotations

import os
import shutil
import tempfile

import pytest

from shared_runs import period_doubling_run

_CACHE_ENV = "HBFRIC_CACHE_DIR"


def pytest_configure(config):
    # the casadi functions the suite compiles are cached in a folder of this run, not in
    # the user's cache (tests that study the cache set their own folder)
    if _CACHE_ENV not in os.environ:
        os.environ[_CACHE_ENV] = tempfile.mkdtemp(prefix="hbfric-test-cache-")
        config._hbfric_cache = os.environ[_CACHE_ENV]


def pytest_unconfigure(config):
    folder = getattr(config, "_hbfric_cache", None)
    if folder:
        shutil.rmtree(folder, ignore_errors=True)
        os.environ.pop(_CACHE_ENV, None)


class Solved:
    """``solved(fn, *args, **kwargs)``: ``fn(*args, **kwargs)``, computed once per
    session for equal ``(fn, args, kwargs)`` (the arguments must be hashable: floats,
    strings, tuples, the package's frozen models, tracks and options)."""

    def __init__(self):
        self._results = {}

    def __call__(self, fn, *args, **kwargs):
        key = (fn, args, tuple(sorted(kwargs.items())))
        if key not in self._results:
            self._results[key] = fn(*args, **kwargs)
        return self._results[key]


@pytest.fixture(scope="session")
def solved():
    """The session's memo of expensive results (see :class:`Solved`)."""
    return Solved()


@pytest.fixture(scope="session")
def pd_run(solved):
    """The period-doubling continuation of ``shared_runs.PD_ARGS`` written by the CLI:
    ``(path of its CSV, Branch)``; its folder is removed at the end of the session."""
    path, branch = solved(period_doubling_run)
    yield path, branch
    shutil.rmtree(path.parent, ignore_errors=True)

"""Runs that verification tests and the regression values (``tests/regression``) both
read; plain functions, memoized per session by the ``solved`` fixture of
``tests/conftest.py`` and called directly by ``tests/regression/make_golden.py``."""

from __future__ import annotations

import tempfile
from pathlib import Path

#: mu_s = 0.3, mu_k = 0.1, eta0 = 0.25 m, continued over 0.6..0.7 Hz: the asymmetric
#: three-stick orbit (reached past a non-smooth fold at 0.6136 Hz) loses stability at a
#: period doubling, where a stable period-2 branch with six sticks per 2 T starts
#: (supercritical). H = 50: at H = 25 the balance's truncation moves the located point
#: by 1.5e-8 Hz from the exact one, at H = 50 by 1.2e-10 Hz.
PD_ARGS = ("--mu-s", "0.3", "--mu-k", "0.1", "--amp", "0.25", "--freq-from", "0.6", "--freq-to", "0.7",
           "--harmonics", "50")


def period_doubling_run():
    """``hbfric continue`` with :data:`PD_ARGS` (and a figure) into a new temporary
    folder: ``(path of pd.csv, Branch loaded from it)``."""
    from hbfric.cli import main
    from hbfric.continuation import load_branch

    out = Path(tempfile.mkdtemp(prefix="hbfric-pd-"))
    path = out / "pd.csv"
    rc = main(["continue", *PD_ARGS, "--csv", str(path), "--plot", str(out / "pd.png")])
    assert rc == 0
    return path, load_branch(path)

"""Fixtures of the cross-check tests: the default 6 Hz branch, its three cross-checks,
and one Dask cluster for every test that runs through a Dask client."""

from __future__ import annotations

import pytest

from hbfric import crosscheck as cc
from hbfric.continuation import continue_amplitude
from hbfric.model import preset

MODEL = preset("y25-empty")


@pytest.fixture(scope="package")
def branch6():
    """The default 6 Hz amplitude branch, A from 0 to 5 (H = 25, tailed)."""
    return continue_amplitude(MODEL, 6.0, 0.0, 5.0)


@pytest.fixture(scope="package")
def checks6(branch6):
    """That branch checked as the HB itself, the slip-only HB and the describing function."""
    return {m: cc.crosscheck_branch(branch6, MODEL, method=m, workers=1) for m in ("hb", "slip-only", "describing")}


@pytest.fixture(scope="package")
def dask_client():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    client = distributed.Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()

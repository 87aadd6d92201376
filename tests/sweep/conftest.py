"""One two-worker LocalCluster on 127.0.0.1 for the sweep tests of a pytest process."""

from __future__ import annotations

import logging

import pytest

from allattitude.examples import example_text

#: the dispersion scenario shipped as `allattitude config example sweep` (one copy, also the benchmark's)
SCENARIO = example_text("sweep")

#: the cheapest reversal solve that still converges and re-simulates within tolerance
FAST_SOLVER = {"nodes": 12, "refine": 0}


@pytest.fixture(scope="session")
def cluster():
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None, worker_dashboard_address=None, silence_logs=logging.CRITICAL) as lc:
        yield lc


@pytest.fixture()
def client(cluster):
    from distributed import Client

    with Client(cluster) as c:
        c.wait_for_workers(2, timeout=60)
        yield c


@pytest.fixture()
def scenario_file(tmp_path):
    p = tmp_path / "dispersed.toml"
    p.write_text(SCENARIO)
    return p

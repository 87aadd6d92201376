"""One two-worker LocalCluster on 127.0.0.1 for the sweep tests of a pytest process."""

from __future__ import annotations

import logging

import pytest

SCENARIO = """
title = "dispersed roll"
aircraft = "f4"
[initial]
h_m = 3000.0
speed_mps = 200.0
heading_deg = 0.0
flight_path_deg = 0.0
[controls]
t_s = [0.0, 0.5, 1.0, 1.5]
lift_coefficient = [0.3, 0.3, 0.3, 0.3]
throttle = [1.0, 1.0, 1.0, 1.0]
roll_rate_dps = [0.0, 90.0, 0.0, 0.0]
[run]
formulation = "quaternion"
duration_s = 1.5
step_s = 0.01
[dispersions]
mass_kg = { dist = "normal", sigma = 400.0 }
thrust_factor = { dist = "uniform", low = -0.05, high = 0.05 }
speed_mps = { dist = "normal", sigma = 5.0 }
h_m = { dist = "normal", sigma = 50.0 }
bank_deg = { dist = "normal", sigma = 2.0 }
control_delay_s = { dist = "uniform", low = 0.0, high = 0.3 }
"""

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

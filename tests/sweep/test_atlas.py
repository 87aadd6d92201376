"""The maneuver atlas on a two-worker LocalCluster: equal to one-by-one solves, fault tolerant, resumable."""

from __future__ import annotations

import json
import math
import os
import signal

import pyarrow.parquet as pq
import pytest

from allattitude.errors import ConfigError
from allattitude.optimize import solve
from allattitude.sweep import atlas, parse_grid
from allattitude.sweep.atlas import ROW_COLUMNS, case_problem

from .conftest import FAST_SOLVER

GRID = ["speed_mps=200,250", "h_m=4000,5000"]


def test_parse_grid_ranges_lists_and_errors():
    axes = parse_grid(["speed_mps=150:350:5", "h_m=1000,9000"])
    assert [a.name for a in axes] == ["speed_mps", "h_m"]
    assert axes[0].values == (150.0, 200.0, 250.0, 300.0, 350.0)
    assert axes[1].values == (1000.0, 9000.0)
    for bad, needle in (("speed_mps", "expected NAME="), ("speed_mps=1:2", "three fields"),
                        ("speed_mps=1:2:0", "COUNT must be >= 1"), ("speed_mps=a,b", "numbers"),
                        ("speed_mps=1:2:x", "integer"), ("speed_mps=1,nan", "finite"), ("speed_mps=1,1", "repeated"),
                        ("3x=1,2", "not a parameter name")):
        with pytest.raises(ConfigError, match=needle):
            parse_grid([bad])
    with pytest.raises(ConfigError, match="given twice"):
        parse_grid(["h_m=1,2", "h_m=3,4"])


def test_unknown_parameter_and_refused_value_before_any_task():
    with pytest.raises(ConfigError, match="unknown parameter 'foo'.*valid: speed_mps, h_m, floor_m"):
        atlas("min-time-reversal", ["foo=1,2"], client=object())
    with pytest.raises(ConfigError, match="unknown option 'nodez'"):
        atlas("min-time-reversal", ["h_m=1000"], solver={"nodez": 3}, client=object())


def test_builder_parameters_move_derived_conditions():
    # the reversal's altitude floor follows h_m (rebuilt by its builder, not only a new initial state)
    pr = case_problem("min-time-reversal", {"h_m": 7000.0, "speed_mps": 300.0, "mass_kg": 18000.0})
    assert pr.initial.h_m == 7000.0 and pr.initial.speed_mps == 300.0 and pr.initial.mass_kg == 18000.0
    assert pr.final["h_m"][0] == 6000.0


def test_atlas_equals_cases_solved_one_by_one(client, tmp_path):
    table = atlas("min-time-reversal", GRID, solver=FAST_SOLVER, client=client, out=tmp_path)
    assert table.num_rows == 4
    assert table.column_names == ["speed_mps", "h_m", *ROW_COLUMNS]
    assert pq.read_table(tmp_path / "atlas.parquet").drop(["worker"]).equals(table.drop(["worker"]))
    rows = table.to_pylist()
    local: dict[tuple[float, float], object] = {}
    for r in rows:  # the same guess schedule, in this process: seeds cold, h_m = 5000 warm from h_m = 4000
        pr = case_problem("min-time-reversal", {"speed_mps": r["speed_mps"], "h_m": r["h_m"]})
        parent = local.get((r["speed_mps"], 4000.0)) if r["h_m"] == 5000.0 else None
        sol = solve(pr, guess=parent, **FAST_SOLVER)
        local[(r["speed_mps"], r["h_m"])] = sol
        assert r["guess"] == ("warm" if parent is not None else "cold")
        assert r["status"] == sol.status == "solved"
        assert math.isclose(r["final_time_s"], sol.final_time_s, rel_tol=1e-9, abs_tol=0.0)
        assert r["iterations"] == sol.iterations
        assert r["shape"] and not r["reused"]
        case = tmp_path / r["case_dir"]
        assert json.loads((case / "solution.json").read_text())["final_time_s"] == pytest.approx(sol.final_time_s,
                                                                                                 rel=1e-12)
        assert (case / "trajectory.csv").stat().st_size > 0
    assert len({r["key"] for r in rows}) == 4


def test_a_failing_case_is_a_row_with_its_reason(client):
    table = atlas("min-time-reversal", ["speed_mps=200", "h_m=4000"], solver={**FAST_SOLVER, "max_iter": 2},
                  client=client)
    (row,) = table.to_pylist()
    assert row["status"] == "budget exhausted"
    assert "IPOPT" in row["reason"] and math.isnan(row["gamma_min_deg"])


class _Interrupt(Exception):
    pass


def test_resume_solves_only_the_missing_cases(client, tmp_path):
    grid = ["speed_mps=200", "h_m=4000,4500,5000"]  # one warm chain: resumed children start from cached parents

    def stop_after_first(p):
        if p.done - p.reused >= 1:
            raise _Interrupt

    with pytest.raises(_Interrupt):
        atlas("min-time-reversal", grid, solver=FAST_SOLVER, client=client, out=tmp_path, progress=stop_after_first)
    finished = {d: os.stat(tmp_path / "cases" / d / "row.json").st_mtime_ns
                for d in os.listdir(tmp_path / "cases") if (tmp_path / "cases" / d / "row.json").exists()}
    assert 1 <= len(finished) < 3
    table = atlas("min-time-reversal", grid, solver=FAST_SOLVER, client=client, out=tmp_path)
    rows = table.to_pylist()
    assert [r["case"] for r in rows] == [0, 1, 2]
    assert all(r["status"] == "solved" for r in rows)
    reused = {r["case_dir"].split(os.sep)[-1] for r in rows if r["reused"]}
    assert reused == set(finished)  # exactly the finished ones were reused, the others solved
    for d, mtime in finished.items():
        assert os.stat(tmp_path / "cases" / d / "row.json").st_mtime_ns == mtime
    assert [r["guess"] for r in rows] == ["cold", "warm", "warm"]
    again = atlas("min-time-reversal", grid, solver=FAST_SOLVER, client=client, out=tmp_path)
    assert all(again.column("reused").to_pylist())


@pytest.mark.filterwarnings("ignore:Port 8787 is already in use")  # the restarted worker's HTTP port
def test_killing_a_worker_mid_sweep_loses_and_duplicates_nothing(client, tmp_path):
    killed: dict[str, object] = {}

    def kill_one(p):
        if killed or p.done < 1:
            return
        busy = [w for w, tasks in client.processing().items() if tasks]
        assert busy, "no worker was busy when one finished: the sweep is too short to test the kill"
        addr = busy[0]
        pid = client.run(os.getpid, workers=[addr])[addr]
        killed.update(addr=addr, tasks=set(client.processing()[addr]))
        os.kill(pid, signal.SIGKILL)

    table = atlas("min-time-reversal", ["speed_mps=200,225,250,275,300"], solver=FAST_SOLVER, warm_start=False,
                  client=client, out=tmp_path, progress=kill_one)
    assert killed
    rows = table.to_pylist()
    assert sorted(r["case"] for r in rows) == [0, 1, 2, 3, 4]  # every case exactly once
    assert all(r["status"] == "solved" for r in rows)
    stolen = [r for r in rows if f"atlas-case-{r['key']}" in killed["tasks"]]
    assert stolen and all(r["worker"] != killed["addr"] for r in stolen)  # retried on another worker
    assert pq.read_table(tmp_path / "atlas.parquet").num_rows == 5
    assert len(os.listdir(tmp_path / "cases")) == 5


def test_a_non_numeric_builder_argument_is_no_grid_axis(monkeypatch):
    """``formulation=1,2`` reached the builder as a float (and every case failed on the cluster)."""
    import importlib

    atlas_mod = importlib.import_module("allattitude.sweep.atlas")  # the package's `atlas` is the function

    def no_cluster(*a, **k):
        raise AssertionError("a cluster was started")

    monkeypatch.setattr(atlas_mod, "open_client", no_cluster)
    with pytest.raises(ConfigError) as exc:
        atlas_mod.atlas("min-time-reversal", ["formulation=1,2"])
    msg = str(exc.value)
    assert "'formulation'" in msg and "not a numeric parameter" in msg and "speed_mps" in msg, msg
    assert msg.count("grid:") == 1, msg  # the prefix once (the case loop wrapped it again)

"""``allattitude guide``: files, guidance.json's keys, exit status 0 / 1 / 2."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from allattitude.cli import main
from allattitude.guidance import loop as loop_module

DISTURBED = ["--thrust-factor", "0.85", "--initial-error", "speed_mps=5,heading_deg=3"]


def test_guide_writes_its_files_and_exits_0_when_the_conditions_hold(tmp_path, capsys):
    out = tmp_path / "g"
    rc = main(["guide", "min-time-reversal", "--rate", "5", "--mode", "rti", "--deadline", "count", *DISTURBED,
               "--out", str(out)])
    assert rc == 0, capsys.readouterr()
    for name in ("trajectory.csv", "open_loop.csv", "plans.parquet", "guidance.json", "planned_vs_flown.png",
                 "solve_times.png", "path3d.png"):
        assert (out / name).is_file(), name
    doc = json.loads((out / "guidance.json").read_text())
    assert doc["period_s"] == pytest.approx(0.2) and doc["ok"] is True and doc["open_loop_ok"] is False
    assert set(doc["terminal_miss"]) == set(doc["open_loop_terminal_miss"]) == {"heading_deg", "flight_path_deg",
                                                                               "bank_deg", "h_m"}
    assert doc["open_loop_terminal_miss"]["heading_deg"] > 10 * doc["terminal_miss"]["heading_deg"]
    assert isinstance(doc["late_cycles"], int) and doc["cycles"]
    assert {"t_s", "solve_s", "status", "iterations"} <= set(doc["cycles"][0])
    plans = pq.read_table(out / "plans.parquet").to_pydict()
    assert max(plans["plan"]) == len(doc["cycles"])  # plan 0 and one per flown cycle
    assert {"t_s", "h_m", "q0", "roll_rate_rps", "heading_rad"} <= set(plans)


def test_guide_exits_1_when_the_guided_flight_misses(tmp_path, monkeypatch, capsys):
    clock = itertools.count(0.0, 1.0)  # every cycle late: the first plan is flown open loop and misses
    monkeypatch.setattr(loop_module, "_clock", lambda: next(clock))
    rc = main(["guide", "min-time-reversal", "--rate", "2", *DISTURBED, "--out", str(tmp_path / "g"), "--no-figures"])
    assert rc == 1
    assert "OUTSIDE" in capsys.readouterr().out
    doc = json.loads((tmp_path / "g" / "guidance.json").read_text())
    assert doc["ok"] is False and doc["late_cycles"] >= len(doc["cycles"]) - 3


@pytest.mark.parametrize("args, message", [
    (["no-such-problem"], "unknown problem"),
    (["min-time-reversal", "--rate", "0"], "rate_hz"),
    (["min-time-reversal", "--rate", "nan"], "rate_hz"),
    (["min-time-reversal", "--initial-error", "speed_mps"], "--initial-error"),
    (["min-time-reversal", "--initial-error", "speed_mps=fast"], "--initial-error"),
    (["min-time-reversal", "--initial-sigma", "wind=3"], "unknown key"),
    (["min-time-reversal", "--thrust-factor", "-1"], "thrust_factor"),
    (["min-time-reversal", "--mode", "fast"], "mode"),
    (["vertical-roll"], "interior point"),
    (["min-time-reversal", "--turbulence", "strong"], "intensity"),
    ([], "give a problem"),
])
def test_guide_bad_input_exits_2_with_one_line(tmp_path, capsys, args, message):
    rc = main(["guide", *args, "--out", str(tmp_path / "g")])
    err = capsys.readouterr().err
    assert rc == 2
    assert len(err.strip().splitlines()) == 1 and message in err
    assert not (tmp_path / "g").exists()


def test_guide_takes_a_problem_file_in_another_formulation(tmp_path, capsys):
    # the vertical-plane climb of the optimize CLI tests: 5 % less thrust, 5 m/s fast; 1 Hz
    f = tmp_path / "climb.toml"
    f.write_text((Path(__file__).parents[1] / "data" / "climb_5km.toml").read_text(encoding="utf-8"))
    out = tmp_path / "g"
    rc = main(["guide", str(f), "--rate", "1", "--mode", "full", "--thrust-factor", "0.95", "--initial-error",
               "speed_mps=5",
               "--deadline", "count", "--out", str(out), "--no-figures"])
    assert rc == 0, capsys.readouterr()
    doc = json.loads((out / "guidance.json").read_text())
    assert doc["problem"] == "climb-5km" and doc["formulation"] == "vertical_plane"
    # measured: speed 0.79 m/s off (open loop 6.5 m/s, tolerance 2), altitude 0.05 m (open loop 71 m)
    assert doc["ok"] and not doc["open_loop_ok"]
    assert doc["terminal_miss"]["h_m"] < doc["open_loop_terminal_miss"]["h_m"]
    assert doc["terminal_miss"]["speed_mps"] < doc["open_loop_terminal_miss"]["speed_mps"]
    assert "heading_rad" not in pq.read_table(out / "plans.parquet").column_names


@pytest.mark.parametrize("spec, message", [
    ("model=uniform", "speed_mps"),
    ("model=breeze,speed_mps=3", "model"),
    ("speed_mps", "--wind"),
    ("missing.toml", "missing.toml"),
])
def test_bad_wind_exits_2(tmp_path, capsys, spec, message):
    rc = main(["guide", "min-time-reversal", "--wind", spec, "--out", str(tmp_path / "g")])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1 and message in err


def test_guided_through_a_lateral_gust(tmp_path, capsys):
    """A 1-cosine gust from the east (15 m/s over 300 m, from t = 3 s): the plans are still-air ones, the
    plant flies the gust; measured: guided heading miss 0.0002 deg, open loop 5.2 deg (bank 2.8 deg)."""
    out = tmp_path / "g"
    rc = main(["guide", "min-time-reversal", "--rate", "5", "--mode", "rti", "--deadline", "count",
               "--wind", "model=gust,start_s=3,length_m=300,amplitude_mps=15,from_deg=90", "--out", str(out),
               "--no-figures"])
    assert rc == 0, capsys.readouterr()
    doc = json.loads((out / "guidance.json").read_text())
    assert doc["ok"] and not doc["open_loop_ok"]
    worst = max(r["error"] / r["tolerance"] for r in doc["terminal"].values())
    worst_open = max(r["error"] / r["tolerance"] for r in doc["open_loop_terminal"].values())
    assert worst * 5 < worst_open
    assert "DiscreteGust" in doc["settings"]["disturbance"]["simulate_options"]["wind"]
    head = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert "wind_e_mps" in head  # the plant flew the wind

"""`allattitude optimize`: exit 0 when solved, 1 when not, 2 for bad input (one stderr line)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

from allattitude.cli import main

#: a small problem file shared by the CLI tests (optimize, exports)
FILE = (Path(__file__).parent / "data" / "climb_5km.toml").read_text(encoding="utf-8")


def test_optimize_file_writes_solution_and_trajectory(tmp_path, capsys):
    f = tmp_path / "climb.toml"
    f.write_text(FILE)
    rc = main(["optimize", str(f), "--out", str(tmp_path / "out"), "--no-figures"])
    out = capsys.readouterr().out
    assert rc == 0, out
    sol = json.loads((tmp_path / "out" / "solution.json").read_text())
    assert sol["status"] == "solved" and sol["problem"] == "climb-5km" and sol["method"] == "collocation"
    for key in ("final_time_s", "objective", "iterations", "solve_time_s", "max_constraint_violation",
                "resimulation", "mesh_history"):
        assert key in sol
    pts = sol["points"]
    assert pts["kind"] == "collocation points"
    assert len(pts["t_s"]) == 2 * sol["mesh_history"][-1]["intervals"] + 1 == len(pts["states"]["h_m"])
    rows = list(csv.reader(open(tmp_path / "out" / "trajectory.csv")))
    head = rows[0]
    for col in ("t_s", "h_m", "lift_coefficient", "throttle", "alpha_rad"):
        assert col in head
    t = [float(r[0]) for r in rows[1:]]
    assert max(b - a for a, b in zip(t, t[1:])) <= 0.1 + 1e-9
    assert t[-1] == sol["final_time_s"]


def test_optimize_infeasible_exits_1(tmp_path, capsys):
    rc = main(["optimize", str(_write(tmp_path, FILE.replace("duration_s = [5, 300]", "duration_s = [1, 2]"))),
               "--out", str(tmp_path / "o")])  # figures on: an answer proved infeasible has none to draw
    out = capsys.readouterr().out
    assert rc == 1
    assert "infeasible" in out and "t_f" not in out
    assert json.loads((tmp_path / "o" / "solution.json").read_text())["status"] == "infeasible"


def _write(tmp_path, text):
    f = tmp_path / "p.toml"
    f.write_text(text)
    return f


def test_optimize_bad_input_exits_2_with_one_line(tmp_path, capsys):
    cases = [
        FILE.replace("[solver]", "[solver]\nspeed = 3"),
        FILE.replace("alpha_deg = [-20, 20]", "alpha_deg = [20, -20]"),
    ]
    for text in cases:
        rc = main(["optimize", str(_write(tmp_path, text)), "--out", str(tmp_path / "o2")])
        err = capsys.readouterr().err
        assert rc == 2
        assert len(err.strip().splitlines()) == 1 and "p.toml" in err and "Traceback" not in err
    assert main(["optimize", "no-such-problem"]) == 2
    assert "unknown problem" in capsys.readouterr().err
    assert main(["optimize", "min-time-climb", "--method", "shootin"]) == 2
    assert main(["optimize"]) == 2


def test_optimize_list(capsys):
    assert main(["optimize", "--list"]) == 0
    assert "min-time-climb" in capsys.readouterr().out


def test_optimize_max_time_ends_budget_exhausted(tmp_path, capsys):
    """--max-time S: shooting from the straight guess stopped by its wall-time budget exits 1 with
    the status in the JSON; a non-positive budget is bad input (exit 2)."""
    f = _write(tmp_path, FILE)
    rc = main(["optimize", str(f), "--method", "shooting", "--nodes", "6", "--guess", "straight", "--max-time",
               "0.01", "--no-compile", "--out", str(tmp_path / "b"), "--no-figures"])
    out = capsys.readouterr().out
    assert rc == 1 and "budget exhausted" in out
    assert json.loads((tmp_path / "b" / "solution.json").read_text())["status"] == "budget exhausted"
    rc = main(["optimize", str(f), "--max-time", "0", "--out", str(tmp_path / "c")])
    assert rc == 2 and "max_time_s" in capsys.readouterr().err

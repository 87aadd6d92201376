"""`allattitude fly`: happy paths write the files; bad input exits 2 with one stderr line, no traceback."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import pytest

from allattitude.cli import main
from allattitude.maneuvers import list_maneuvers

COLUMNS = ["t_s", "x_m", "y_m", "h_m", "speed_mps", "heading_rad", "flight_path_rad", "bank_rad", "q0", "q1", "q2",
           "q3", "mass_kg"]
FILES = ["trajectory.csv", "summary.json", "time_histories.png", "path_3d.png", "path_3d.html"]

SCENARIO = """
title = "short level roll"
[aircraft]
mass_kg = 15000.0
wing_area_m2 = 50.0
cl_alpha_per_rad = 3.5
cd0 = 0.02
k_induced = 0.1
thrust_max_n = 60000.0
thrust_incidence_deg = 0.0
isp_s = 1600.0
[initial]
x_m = 0.0
y_m = 0.0
h_m = 3000.0
speed_mps = 200.0
heading_deg = 0.0
flight_path_deg = 0.0
bank_deg = 0.0
[controls]
t_s = [0.0, 1.0, 2.0]
lift_coefficient = [0.3, 0.3, 0.3]
throttle = [1.0, 1.0, 1.0]
roll_rate_dps = [0.0, 90.0, 0.0]
[run]
formulation = "quaternion"
duration_s = 2.0
step_s = 0.02
"""


def _check_outputs(out, formulation):
    for f in FILES:
        assert (out / f).is_file() and (out / f).stat().st_size > 0, f
    with open(out / "trajectory.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0][: len(COLUMNS)] == COLUMNS
    assert len(rows) > 10
    s = json.loads((out / "summary.json").read_text())
    for k in ("formulation", "status", "reason", "final_state", "epsilon_max"):
        assert k in s, k
    assert s["formulation"] == formulation
    for k in ("x_m", "h_m", "speed_mps", "heading_rad"):
        assert k in s["final_state"]
    return s


def test_fly_list(capsys):
    assert main(["fly", "--list"]) == 0
    out = capsys.readouterr().out
    for n in list_maneuvers():
        assert n in out
    assert "quaternion" in out


def test_fly_maneuver_quaternion(tmp_path, capsys):
    out = tmp_path / "roll"
    assert main(["fly", "aileron_roll", "--out", str(out)]) == 0
    s = _check_outputs(out, "quaternion")
    assert s["status"] == "completed"
    assert s["epsilon_max"] is not None and s["epsilon_max"] < 1e-6
    assert s["end_conditions_met"] is True
    assert "completed" in capsys.readouterr().out


def test_fly_maneuver_bank_formulation(tmp_path):
    out = tmp_path / "r180"
    assert main(["fly", "roll_180", "--formulation", "euler", "--out", str(out)]) == 0
    s = _check_outputs(out, "euler")
    assert s["epsilon_max"] is None  # ε is defined for the quaternion formulation only
    assert s["end_conditions_met"] is True


def test_fly_maneuver_reports_a_formulation_failure_without_error(tmp_path):
    out = tmp_path / "loop_euler"
    # a failed flight is no usage error: its files are written, and exit status 3 says it did not complete
    assert main(["fly", "loop", "--formulation", "euler", "--out", str(out)]) == 3
    s = _check_outputs(out, "euler")
    assert s["status"] == "failed" and "singular" in s["reason"]


def test_fly_scenario(tmp_path):
    sc = tmp_path / "s.toml"
    sc.write_text(SCENARIO)
    out = tmp_path / "sc"
    assert main(["fly", "--scenario", str(sc), "--out", str(out)]) == 0
    s = _check_outputs(out, "quaternion")
    assert s["status"] == "completed"


@pytest.mark.parametrize(
    "argv_tail, needle",
    [
        (["no_such_maneuver"], "unknown maneuver"),
        (["loop", "--formulation", "nope"], "unknown formulation"),
        ([], "missing MANEUVER"),
    ],
)
def test_fly_errors_in_process(argv_tail, needle, capsys, tmp_path):
    assert main(["fly", *argv_tail, "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]


def test_fly_bad_scenario_files(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(SCENARIO.replace("cd0 = 0.02", "cd0 = 0.02\nwingspan_m = 11.0"))
    assert main(["fly", "--scenario", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "wingspan_m" in err[0]
    assert main(["fly", "--scenario", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "missing.toml" in err[0]
    garbage = tmp_path / "garbage.toml"
    garbage.write_text("this is [not toml")
    assert main(["fly", "--scenario", str(garbage), "--out", str(tmp_path / "o")]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_fly_error_subprocess_has_no_traceback(tmp_path):
    p = subprocess.run([sys.executable, "-m", "allattitude", "fly", "barrel_roll", "--out", str(tmp_path)],
                       capture_output=True, text=True)
    assert p.returncode == 2
    assert "Traceback" not in p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "barrel_roll" in lines[0] and "aileron_roll" in lines[0]


@pytest.mark.slow
def test_fly_matrix_quick(tmp_path, capsys, shared_quick_matrix):
    # the CLI's part (output folder, figures, summary line); the matrix itself is the session's one
    # quick run (tests/conftest.py), checked in tests/maneuvers/test_capability_matrix.py
    out = tmp_path / "m"
    assert main(["fly", "matrix", "--out", str(out), "--quick"]) == 0
    assert (out / "matrix.json").is_file() and (out / "matrix.md").is_file()
    assert "capability matrix" in capsys.readouterr().out


def test_fly_scenario_with_an_incompatible_formulation_is_a_user_error(tmp_path, capsys):
    sc = tmp_path / "s.toml"
    sc.write_text(SCENARIO)  # roll-rate controls: a bank formulation cannot fly them
    assert main(["fly", "--scenario", str(sc), "--formulation", "euler", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bank" in err[0]
    assert str(sc) in err[0] and "--formulation" in err[0]  # names the file and the option


@pytest.mark.parametrize("target", ["a_file", "a_file/sub"])
def test_fly_unusable_out_directory_is_a_user_error_before_flying(tmp_path, capsys, target):
    (tmp_path / "a_file").write_text("not a directory")
    for argv in (["fly", "aileron_roll"], ["fly", "matrix", "--quick"]):
        assert main([*argv, "--out", str(tmp_path / target)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "--out" in err[0] and "a_file" in err[0]

"""User errors of the ``allattitude`` command line: exit status 2, exactly one stderr line, no traceback.

Every case fails before any real work starts (bad option values, unusable paths).  The cases run
in-process (``allattitude.cli.main`` with stdout and stderr captured); one case runs the real
``python -m allattitude`` process, whose exit status and stderr are what a script sees.
"""

from __future__ import annotations

import contextlib
import io
import subprocess
import sys
from pathlib import Path

import pytest

from allattitude.cli import main

SCENARIO = Path(__file__).resolve().parents[1] / "src/allattitude/flight/data/scenario_user_level_turn.toml"


def _run(*args: str) -> subprocess.CompletedProcess:
    """``allattitude ARGS`` in-process: exit status and the text written to stdout and stderr."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(list(args))
    return subprocess.CompletedProcess(["allattitude", *args], rc, out.getvalue(), err.getvalue())


def _run_process(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "allattitude", *args], capture_output=True, text=True,
                          timeout=timeout)


def _one_line_error(p: subprocess.CompletedProcess, needle: str = "") -> str:
    assert "Traceback" not in p.stderr, p.stderr
    assert p.returncode == 2, (p.returncode, p.stderr)
    lines = p.stderr.splitlines()
    assert len(lines) == 1, repr(p.stderr)  # exactly one line: no blank lines, no usage block
    assert needle in lines[0], lines[0]
    return lines[0]


# --- usage errors (the parser's own) -------------------------------------------------------------

@pytest.mark.parametrize("args, needle", [
    (("no-such-command",), "no-such-command"),
    (("--bogus",), "--bogus"),
    (("study",), "name"),
    (("study", "shin2006", "--bogus"), "--bogus"),
    (("study", "shin2006", "--out", "x", "--duration", "abc"), "--duration"),
    (("fly", "--formulation"), "--formulation"),
])
def test_usage_errors_are_one_line(args, needle):
    line = _one_line_error(_run(*args), needle)
    assert "--help" in line  # still points at the help


def test_usage_error_of_the_real_process_is_one_line():
    """The same through ``python -m allattitude``: what a shell script sees."""
    line = _one_line_error(_run_process("study", "shin2006", "--bogus"), "--bogus")
    assert "--help" in line


def test_bare_command_prints_help_without_stderr_noise():
    p = _run()
    assert "Traceback" not in p.stderr
    assert p.stderr == "", repr(p.stderr)
    assert "Usage" in p.stdout and "study" in p.stdout
    assert p.returncode == 0


# --- study ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("duration, needle", [
    ("0", "duration_s"), ("-1", "duration_s"), ("nan", "duration_s"), ("inf", "duration_s"),
    ("0.033", "multiple"), ("1e9", "duration_s"), ("1e-300", "duration_s"),
])
def test_study_bad_duration(tmp_path, duration, needle):
    p = _run("study", "shin2006", "--out", str(tmp_path / "o"), "--duration", duration, "--no-progress")
    _one_line_error(p, needle)


def test_study_progress_bar_leaves_no_blank_line_on_error(tmp_path):
    # the default (--progress) path: the error must still be the only stderr line
    p = _run("study", "shin2006", "--out", str(tmp_path / "o"), "--duration", "-1")
    _one_line_error(p, "duration_s")


def test_study_out_is_a_file(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    _one_line_error(_run("study", "shin2006", "--out", str(f)), "not a directory")


# --- report --------------------------------------------------------------------------------------

def test_report_unknown_part(tmp_path):
    _one_line_error(_run("report", "--part", "nope", "--out", str(tmp_path / "r")), "nope")


@pytest.mark.parametrize("sub", ["", "sub"])
def test_report_out_is_a_file(tmp_path, sub):
    f = tmp_path / "afile"
    f.write_text("x")
    out = f / sub if sub else f
    _one_line_error(_run("report", "--part", "shin2006", "--out", str(out)), "--out")


# --- fly -----------------------------------------------------------------------------------------

def test_fly_unknown_maneuver(tmp_path):
    _one_line_error(_run("fly", "nope", "--out", str(tmp_path / "o")), "aileron_roll")


def test_fly_unknown_formulation_with_scenario(tmp_path):
    _one_line_error(_run("fly", "--scenario", str(SCENARIO), "--formulation", "xx", "--out", str(tmp_path / "o")),
                    "quaternion")


def test_fly_matrix_formulation(tmp_path):
    _one_line_error(_run("fly", "matrix", "--formulation", "x", "--out", str(tmp_path / "o")), "--formulation")


def test_fly_quick_without_matrix(tmp_path):
    # --quick is matrix-only; silently ignoring it would fly the full maneuver
    _one_line_error(_run("fly", "loop", "--quick", "--out", str(tmp_path / "o")), "--quick")


def test_fly_out_is_a_file(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    _one_line_error(_run("fly", "loop", "--out", str(f)), "--out")


def test_fly_scenario_missing_and_directory(tmp_path):
    _one_line_error(_run("fly", "--scenario", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "o")),
                    "not found")
    _one_line_error(_run("fly", "--scenario", str(tmp_path), "--out", str(tmp_path / "o")), "directory")


@pytest.mark.parametrize("old, new, needle", [
    ("speed_mps = 200.0", "speed_mps = nan", "initial.speed_mps"),
    ("speed_mps = 200.0", 'speed_mps = "fast"', "initial.speed_mps"),
    ("speed_mps = 200.0", "speed_mps = 200.0\nbogus = 1", "initial.bogus"),
    ("step_s = 0.01", "step_s = true", "run.step_s"),
    ("mass_kg = 15000.0", "mass_kg = -1", "aircraft.mass_kg"),
    ("[run]", "[run", "invalid TOML"),
])
def test_fly_bad_scenario(tmp_path, old, new, needle):
    text = SCENARIO.read_text()
    assert old in text
    f = tmp_path / "s.toml"
    f.write_text(text.replace(old, new, 1))
    _one_line_error(_run("fly", "--scenario", str(f), "--out", str(tmp_path / "o")), needle)


# --- help ----------------------------------------------------------------------------------------

def test_study_help_shows_units():
    p = _run("study", "--help")
    assert p.returncode == 0
    assert "[s]" in p.stdout  # rich markup must not eat the unit


def test_report_help_part_metavar():
    p = _run("report", "--help")
    assert p.returncode == 0
    assert "list[str]" not in p.stdout
    assert "maneuver gallery" in " ".join(p.stdout.replace("│", " ").split())  # every part is named


def test_fly_output_file_unwritable(tmp_path):
    # an OS error while writing the outputs (here: a directory where trajectory.csv goes)
    out = tmp_path / "o"
    (out / "trajectory.csv").mkdir(parents=True)
    _one_line_error(_run("fly", "aileron_roll", "--out", str(out)), "trajectory.csv")

"""CLI errors of ``allattitude study``: exit status 2 and exactly one line on stderr."""

from __future__ import annotations

import subprocess
import sys


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "allattitude", "study", *args], capture_output=True, text=True,
                          timeout=120)


def _one_line_error(p: subprocess.CompletedProcess, needle: str) -> None:
    assert p.returncode == 2, (p.returncode, p.stderr)
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, p.stderr
    assert "Traceback" not in p.stderr
    assert needle in lines[0]


def test_unknown_study_name(tmp_path):
    p = _run("nope", "--out", str(tmp_path / "o"))
    _one_line_error(p, "shin2006")  # the message lists the valid names


def test_out_is_an_existing_file(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    p = _run("shin2006", "--out", str(f), "--no-progress")
    _one_line_error(p, "not a directory")


def test_out_cannot_be_created(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    p = _run("shin2006", "--out", str(f / "sub"), "--no-progress")
    _one_line_error(p, "not a directory")


def test_bad_duration(tmp_path):
    p = _run("shin2006", "--out", str(tmp_path / "o"), "--duration", "-1", "--no-progress")
    _one_line_error(p, "duration")
    p = _run("shin2006", "--out", str(tmp_path / "o"), "--duration", "1.03", "--no-progress")
    _one_line_error(p, "multiple")

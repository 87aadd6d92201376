"""Issue 20 item 8: small input faults of the CLI are one line naming the fault (exit 2), never a
silent choice; help shows its literal text."""

from __future__ import annotations

from pathlib import Path

import pytest

from allattitude.cli import main

DATA = Path(__file__).resolve().parents[1] / "data"


def _one_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = err.splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def test_a_repeated_config_is_an_error(tmp_path, capsys):
    a = tmp_path / "a.toml"
    a.write_text("workers = 1\n")
    b = tmp_path / "b.toml"
    b.write_text("workers = 2\n")
    # the problem name is checked later: the repeat is the first fault found, before any work
    rc = main(["sweep", "atlas", "no-such-problem", "--grid", "h_m=1000", "--config", str(a), "--config", str(b),
               "--out", str(tmp_path / "out")])
    line = _one_line(capsys)
    assert rc == 2 and "--config" in line and "given twice" in line, line
    assert not (tmp_path / "out").exists()


def test_a_repeated_format_is_an_error_not_the_last_one_silently(tmp_path, capsys):
    """``--format acmi --format kml`` wrote only kml: a repeated single-valued option is refused."""
    rc = main(["optimize", "no-such-problem", "--format", "acmi", "--format", "kml", "--out", str(tmp_path / "out")])
    line = _one_line(capsys)
    assert rc == 2 and "--format" in line and "given twice" in line and "'acmi'" in line and "'kml'" in line, line
    assert not (tmp_path / "out").exists()


def test_repeatable_options_and_equals_values_still_work(tmp_path, capsys):
    """``--grid`` may be repeated, and ``--out=X`` is one use of --out: the run gets to the grid check."""
    rc = main(["sweep", "atlas", "min-time-reversal", "--grid", "mach=1", "--grid", "h_m=1000",
               f"--out={tmp_path / 'o'}"])
    line = _one_line(capsys)
    assert rc == 2 and "unknown parameter 'mach'" in line, line


def test_dispersions_help_shows_the_table_name(capsys):
    assert main(["sweep", "dispersions", "--help"]) == 0
    assert "[dispersions]" in capsys.readouterr().out


def test_no_message_repeats_its_prefix(tmp_path, capsys):
    text = (DATA / "climb_5km.toml").read_text()
    p = tmp_path / "p.toml"
    p.write_text('aircraft = "nope"\n' + text)
    assert main(["optimize", str(p), "--out", str(tmp_path / "out")]) == 2
    line = _one_line(capsys)
    assert "aircraft: unknown aircraft 'nope'" in line and "aircraft: aircraft:" not in line, line


@pytest.mark.parametrize("spec, needle", [
    ("h_m=0:inf:3", "STOP 'inf' is not a finite number"),
    ("h_m=-inf:3:3", "START '-inf' is not a finite number"),
    ("h_m=nan:3:3", "START 'nan' is not a finite number"),
    ("h_m=1000,inf", "value 'inf' is not a finite number"),
])
def test_a_non_finite_grid_value_is_named(spec, needle, tmp_path, capsys):
    assert main(["sweep", "atlas", "min-time-reversal", "--grid", spec, "--out", str(tmp_path / "o")]) == 2
    line = _one_line(capsys)
    assert needle in line and spec in line, line

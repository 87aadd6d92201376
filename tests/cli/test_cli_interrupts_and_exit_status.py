"""Issue 13 items 8 (the CLI part) and 9: interrupts, non-regular files, flag help, fly's exit status.

Before the fixes: Ctrl-C exited 130 with nothing on stderr (typer turns KeyboardInterrupt into
Exit(130) before the CLI's handler); ``--scenario /dev/null`` said "file not found"; ``--help``
showed ``<bool>`` beside every flag; ``fly`` exited 0 for a failed flight or one stopped at t = 0.
"""

from __future__ import annotations

from importlib import resources

import pytest

from allattitude.cli import main

BASE = resources.files("allattitude.flight").joinpath("data/scenario_user_level_turn.toml").read_text("utf-8")


def test_ctrl_c_says_what_was_interrupted_and_what_was_kept(tmp_path, monkeypatch, capsys):
    out = tmp_path / "o"
    assert main(["fly", "aileron_roll", "--out", str(out)]) == 0
    before = sorted(p.name for p in out.iterdir())
    capsys.readouterr()

    import allattitude.report.flight_outputs as fo

    def interrupt(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(fo, "write_flight_outputs", interrupt)
    assert main(["fly", "aileron_roll", "--out", str(out)]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert "fly" in err[0] and "interrupted" in err[0] and str(out) in err[0] and "as it was" in err[0]
    assert sorted(p.name for p in out.iterdir()) == before
    fresh = tmp_path / "fresh"
    assert main(["fly", "aileron_roll", "--out", str(fresh)]) == 130
    err = capsys.readouterr().err
    assert "nothing was written" in err and not fresh.exists()


def test_a_scenario_that_is_not_a_regular_file(tmp_path, capsys):
    assert main(["fly", "--scenario", "/dev/null", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "not a regular file" in err and "not found" not in err
    from allattitude.errors import ConfigError
    from allattitude.flight.scenario import load_scenario

    with pytest.raises(ConfigError, match="not a regular file"):
        load_scenario("/dev/null")


@pytest.mark.parametrize("command", [[], ["fly"], ["study"], ["optimize"], ["report"], ["codegen"], ["sweep"],
                                     ["sweep", "atlas"], ["sweep", "dispersions"]])
def test_help_shows_no_bool_beside_flags(command, capsys):
    assert main([*command, "--help"]) == 0
    text = capsys.readouterr().out
    assert "<bool>" not in text
    assert "--help" in text


def test_flags_still_parse(tmp_path, capsys):
    assert main(["fly", "--list"]) == 0
    assert "aileron_roll" in capsys.readouterr().out


# ---------------------------------------------------------------------------------------------- item 9

def test_fly_exit_status_says_whether_the_flight_completed(tmp_path, capsys):
    sc = tmp_path / "s.toml"
    sc.write_text(BASE.replace("step_s = 0.01", "step_s = 0.1"))
    assert main(["fly", "--scenario", str(sc), "--out", str(tmp_path / "ok")]) == 0
    # stopped at t = 0: the start is below the speed limit
    sc.write_text(BASE.replace("speed_mps = 200.0", "speed_mps = 20.0"))
    assert main(["fly", "--scenario", str(sc), "--out", str(tmp_path / "t0")]) == 3
    import json

    s = json.loads((tmp_path / "t0" / "summary.json").read_text())
    assert s["status"] == "stopped" and s["t_end_s"] == 0.0  # the files are written all the same
    assert "stopped" in capsys.readouterr().out


def test_fly_help_documents_the_exit_status(capsys):
    assert main(["fly", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.replace("│", " ").split())
    assert "Exit status 0 when the flight completed" in text and "3 when it failed or stopped early" in text

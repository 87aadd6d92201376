"""Issue 13 item 4 (the CLI): ``fly`` refuses a runaway scenario in one line on stderr, exit status 2."""

from __future__ import annotations


def test_fly_cli_refuses_a_runaway_scenario_in_one_line(tmp_path, capsys):
    from allattitude.cli import main
    from importlib import resources

    text = resources.files("allattitude.flight").joinpath("data/scenario_user_level_turn.toml").read_text("utf-8")
    sc = tmp_path / "s.toml"
    sc.write_text(text.replace("step_s = 0.01", "step_s = 1e-300"))
    assert main(["fly", "--scenario", str(sc), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "steps" in err and "Traceback" not in err

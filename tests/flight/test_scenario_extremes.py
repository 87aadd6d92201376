"""Issue 13 item 5: extreme scenario values are refused at input with a ConfigError naming the key.

Before the fix a 401-digit ``mass_kg`` raised OverflowError in ``scenario._to_float``, and
``x_m = 1e308`` flew, then ``plot_path_3d`` raised ValueError after ``trajectory.csv`` was written.
"""

from __future__ import annotations

from importlib import resources

import pytest

from allattitude.errors import ConfigError
from allattitude.flight.scenario import load_scenario_text

BASE = resources.files("allattitude.flight").joinpath("data/scenario_user_level_turn.toml").read_text("utf-8")


# ---------------------------------------------------------------------------------------------- item 5

def test_a_huge_integer_is_a_config_error_naming_the_key():
    with pytest.raises(ConfigError, match=r"aircraft\.mass_kg: 401-digit integer is too large"):
        load_scenario_text(BASE.replace("mass_kg = 15000.0", "mass_kg = 1" + "0" * 400), "s.toml")
    with pytest.raises(ConfigError, match=r"controls\.throttle: 401-digit integer at index \[1\]"):
        load_scenario_text(BASE.replace("throttle         = [1.0,   1.0,   1.0]",
                                        "throttle = [1.0, 1" + "0" * 400 + ", 1.0]"), "s.toml")


@pytest.mark.parametrize("key", ["x_m", "y_m"])
def test_an_absurd_position_is_refused_at_input(key):
    with pytest.raises(ConfigError, match=rf"initial\.{key}: must be within"):
        load_scenario_text(BASE.replace("h_m = 3000.0", f"h_m = 3000.0\n{key} = 1e308"), "s.toml")
    sc = load_scenario_text(BASE.replace("h_m = 3000.0", f"h_m = 3000.0\n{key} = -1e7"), "s.toml")
    assert getattr(sc.initial, key) == -1e7


def test_fly_with_an_absurd_position_exits_2_and_writes_nothing(tmp_path, capsys):
    from allattitude.cli import main

    sc = tmp_path / "s.toml"
    sc.write_text(BASE.replace("h_m = 3000.0", "h_m = 3000.0\nx_m = 1e308"))
    out = tmp_path / "o"
    assert main(["fly", "--scenario", str(sc), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "initial.x_m" in err and err.count("\n") == 1
    assert not (out / "trajectory.csv").exists()  # no partial output (item 7: no folder at all)

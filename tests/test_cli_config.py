"""`allattitude config example KIND`: prints the shipped file exactly; each example loads through the
loader of the user's own files; an unknown kind is one stderr line, exit 2."""

from __future__ import annotations

import dataclasses
import tomllib
from importlib import resources

import pytest

from allattitude.cli import main
from allattitude.examples import EXAMPLES, example_text, list_examples, load_example

KINDS = ["scenario", "aircraft", "problem", "sweep", "wind"]


def test_the_kinds_and_their_files_are_package_data():
    assert list_examples() == KINDS
    for kind, (name, _) in EXAMPLES.items():
        f = resources.files("allattitude.examples") / name
        assert f.is_file(), name
        text = f.read_text(encoding="utf-8")
        assert text == example_text(kind) and text.lstrip().startswith("#"), kind  # commented
        assert text.endswith("\n") and "\r" not in text


@pytest.mark.parametrize("kind", KINDS)
def test_cli_prints_exactly_the_file(kind, capsys):
    assert main(["config", "example", kind]) == 0
    cap = capsys.readouterr()
    assert cap.out == example_text(kind) and cap.err == ""


@pytest.mark.parametrize("args", [["config", "example", "bogus"], ["config", "example", "Scenario"]])
def test_unknown_kind_is_one_line_exit_2(args, capsys):
    assert main(args) == 2
    cap = capsys.readouterr()
    assert cap.out == ""
    assert cap.err.splitlines() == [f"allattitude: error: config example: unknown example kind {args[-1]!r}; "
                                    "valid: aircraft, atlas, problem, scenario, sweep, wind"]


def test_missing_kind_is_a_usage_error(capsys):
    assert main(["config", "example"]) == 2
    assert len(capsys.readouterr().err.splitlines()) == 1


def test_scenario_example_loads_and_flies(tmp_path, capsys):
    from allattitude.flight.scenario import load_scenario
    from allattitude.flight.simulate import simulate

    f = tmp_path / "s.toml"
    assert main(["config", "example", "scenario"]) == 0
    f.write_text(capsys.readouterr().out)  # what a user gets with `> s.toml`
    sc = load_scenario(f)
    assert sc.run.formulation == "quaternion" and sc.title == "F-4 aileron roll at 3 km"
    traj = simulate(**sc.simulate_kwargs())
    assert traj.status == "completed"
    # the comments promise a full roll: 360 deg of roll angle, ending wings level
    import numpy as np

    p = np.asarray(traj.extras["roll_rate_rps"])
    assert np.degrees(np.trapezoid(p, traj.t_s)) == pytest.approx(360.0, abs=0.5)
    assert abs(np.degrees(traj.bank_rad[-1])) < 1.0
    assert main(["fly", "--scenario", str(f), "--out", str(tmp_path / "o")]) == 0


def test_aircraft_example_loads_alone_and_inside_scenario_and_problem_files():
    from allattitude.flight.aircraft import TableAircraft
    from allattitude.flight.scenario import load_scenario_text
    from allattitude.optimize.problem_file import load_problem_text

    ac = load_example("aircraft")
    assert isinstance(ac, TableAircraft) and ac.name == "example-jet" and ac.mass_kg == 15000.0
    table = example_text("aircraft")
    scenario = example_text("scenario").replace('aircraft = "f4"\n', "")
    sc = load_scenario_text(scenario + "\n" + table, "with-aircraft.toml")
    assert sc.aircraft.name == "example-jet"
    problem = example_text("problem").replace('aircraft = "f4"', "#")
    pr = load_problem_text(problem + "\n" + table, "with-aircraft.toml")
    assert pr.aircraft.name == "example-jet"


def test_problem_example_is_the_registered_reversal():
    from allattitude.optimize import get_problem
    from allattitude.optimize.problem import DEFAULT_TOLERANCES

    ex, reg = load_example("problem"), get_problem("min-time-reversal")
    for f in dataclasses.fields(ex):
        if f.name in ("name", "description", "tolerances", "aircraft"):
            continue
        assert getattr(ex, f.name) == getattr(reg, f.name), f.name
    assert ex.tolerances == DEFAULT_TOLERANCES and reg.tolerances == {}
    assert type(ex.aircraft) is type(reg.aircraft)


def test_sweep_example_is_a_dispersion_scenario():
    ds = load_example("sweep")
    assert set(ds.dispersions) == {"mass_kg", "thrust_factor", "speed_mps", "h_m", "bank_deg", "control_delay_s"}
    assert ds.scenario.run.formulation == "quaternion" and not ds.scenario.run.adaptive
    # [dispersions] is the last table: a line appended to the file lands in it
    assert list(tomllib.loads(example_text("sweep")))[-1] == "dispersions"


def test_wind_example_loads_and_flies_in_the_scenario_example():
    from allattitude.flight.scenario import load_scenario_text

    w = load_example("wind")
    assert w.name == "power" and w.speed_mps == 12.0
    sc = load_scenario_text(example_text("scenario") + "\n" + example_text("wind"), "s.toml")
    assert sc.wind == w


def test_every_example_is_strict_toml_the_loader_checks():
    """An unknown key in any example is refused by its loader (the loaders are the real ones)."""
    from allattitude.errors import ConfigError
    from allattitude.flight.scenario import aircraft_from_mapping, load_scenario_text
    from allattitude.optimize.problem_file import load_problem_text
    from allattitude.sweep.dispersions import load_dispersion_scenario_text

    with pytest.raises(ConfigError, match="run.colour: unknown key"):
        load_scenario_text(example_text("scenario") + 'colour = "red"\n', "s.toml")
    with pytest.raises(ConfigError, match="aircraft.colour: unknown key"):
        aircraft_from_mapping({**tomllib.loads(example_text("aircraft"))["aircraft"], "colour": 1}, "a.toml")
    with pytest.raises(ConfigError, match="tolerances.colour: unknown key"):
        load_problem_text(example_text("problem") + "colour = 1.0\n", "p.toml")
    with pytest.raises(ConfigError, match="dispersions.colour: unknown dispersed input"):
        load_dispersion_scenario_text(example_text("sweep") + 'colour = { dist = "normal", sigma = 1.0 }\n', "d.toml")

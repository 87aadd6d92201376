"""The maneuver library is data: one scenario file per maneuver (package data) with its end conditions."""

from __future__ import annotations

import fnmatch
import json
import tomllib
from pathlib import Path

import pytest

from allattitude.cli import main
from allattitude.errors import ConfigError
from allattitude.flight.scenario import scenario_from_mapping
from allattitude.maneuvers import get_maneuver, list_maneuvers
from allattitude.maneuvers.library import DATA_DIR, maneuver_file, maneuver_from_mapping

ROOT = Path(__file__).resolve().parents[2]


def _doc(name: str) -> dict:
    return tomllib.loads(maneuver_file(name).read_text(encoding="utf-8"))


def test_one_data_file_per_maneuver_shipped_as_package_data():
    files = sorted(p.stem for p in DATA_DIR.glob("*.toml"))
    assert files == sorted(list_maneuvers())
    globs = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]["allattitude"]
    pkg = DATA_DIR.parents[1]  # src/allattitude
    for p in DATA_DIR.glob("*.toml"):
        rel = p.relative_to(pkg).as_posix()
        assert any(fnmatch.fnmatch(rel, g) for g in globs), rel


@pytest.mark.parametrize("name", list_maneuvers())
def test_each_file_is_a_scenario_plus_a_maneuver_table(name):
    doc = _doc(name)
    man = doc.pop("maneuver")
    sc = scenario_from_mapping(doc, name)  # the scenario schema, strictly checked
    m = get_maneuver(name)
    assert (sc.run.formulation, sc.run.duration_s, sc.run.step_s) == ("quaternion", m.duration_s, m.step_s)
    assert sc.initial == m.initial and sc.title == m.title
    assert man["trajectory_class"] == m.trajectory_class and len(man["expected"]) == len(m.expected)


def test_fly_scenario_flies_a_maneuver_file_and_checks_its_end_conditions(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["fly", "--scenario", str(maneuver_file("aileron_roll")), "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "completed" and s["end_conditions_met"] is True
    assert [c["quantity"] for c in s["end_checks"]] == [c.quantity for c in get_maneuver("aileron_roll").expected]


@pytest.mark.parametrize("edit, key", [
    (lambda m: m.update(trajectory_class=5), "maneuver.trajectory_class"),
    (lambda m: m.update(colour="red"), "maneuver.colour"),
    (lambda m: m["expected"][0].update(quantity="mach"), "maneuver.expected[0].quantity"),
    (lambda m: m["expected"][0].update(target=0.0), "maneuver.expected[0].target"),
    (lambda m: m["expected"][0].update(tolerance_deg=-1.0), "maneuver.expected[0].tolerance_deg"),
    (lambda m: m["expected"][0].pop("description"), "maneuver.expected[0].description"),
    (lambda m: m.update(expected=[]), "maneuver.expected"),
])
def test_bad_maneuver_table_names_the_file_and_key(edit, key):
    doc = _doc("aileron_roll")  # first end condition: bank_rad, an angle (target_deg, tolerance_deg)
    edit(doc["maneuver"])
    with pytest.raises(ConfigError) as ei:
        maneuver_from_mapping(doc, "aileron_roll", "x.toml")
    assert str(ei.value).startswith(f"x.toml: {key}:"), str(ei.value)


def test_a_maneuver_file_still_obeys_the_scenario_schema():
    doc = _doc("loop")
    doc["initial"]["speed_mps"] = -5.0
    with pytest.raises(ConfigError, match=r"x.toml: initial.speed_mps"):
        maneuver_from_mapping(doc, "loop", "x.toml")
    doc = _doc("loop")
    del doc["maneuver"]
    with pytest.raises(ConfigError, match=r"x.toml: maneuver"):
        maneuver_from_mapping(doc, "loop", "x.toml")

"""Scenario TOML: happy paths, example files, and one test per error kind (key + file named)."""

import math
import re
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from allattitude.errors import ConfigError
from allattitude.flight.aircraft import F4, ConstantCoefficientAircraft, TableAircraft
from allattitude.flight.scenario import aircraft_from_mapping
from allattitude.flight.scenario import load_scenario, load_scenario_text

ISSUE_EXAMPLE = """\
[aircraft]          # or: aircraft = "f4"
mass_kg = 15000.0
wing_area_m2 = 50.0
cl_alpha_per_rad = 3.5
cd0 = 0.02
k_induced = 0.1     # CD = cd0 + k_induced * CL^2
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
t_s = [0.0, 10.0]
lift_coefficient = [0.3, 0.3]
throttle = [1.0, 1.0]
roll_rate_dps = [0.0, 0.0]
[run]
formulation = "quaternion"
duration_s = 10.0
step_s = 0.01
"""


def write(tmp_path: Path, text: str, name: str = "scen.toml") -> Path:
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def replace_line(text: str, key: str, new: str | None) -> str:
    """Replace the line starting with ``key =`` (first occurrence) by ``new`` (None deletes)."""
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if re.match(rf"^{re.escape(key)}\s*=", line):
            if new is None:
                del lines[i]
            else:
                lines[i] = new
            return "\n".join(lines) + "\n"
    raise AssertionError(f"{key} not in text")


def expect_error(tmp_path: Path, text: str, key: str) -> ConfigError:
    p = write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_scenario(p)
    msg = str(info.value)
    assert str(p) in msg, msg
    assert key in msg, msg
    return info.value


# ---------------------------------------------------------------- happy paths


def test_issue_example_loads(tmp_path):
    s = load_scenario(write(tmp_path, ISSUE_EXAMPLE))
    ac = s.aircraft
    assert isinstance(ac, ConstantCoefficientAircraft)
    assert (ac.mass_kg, ac.wing_area_m2, ac.cl_alpha_per_rad, ac.cd0_value, ac.k_induced) == (
        15000.0, 50.0, 3.5, 0.02, 0.1)
    assert ac.thrust_max_value_n == 60000.0 and ac.isp_s == 1600.0 and ac.thrust_incidence_rad == 0.0
    i = s.initial
    assert (i.x_m, i.y_m, i.h_m, i.speed_mps) == (0.0, 0.0, 3000.0, 200.0)
    assert i.mass_kg is None and i.resolved_mass_kg(ac) == 15000.0
    c = s.controls
    assert c.has_roll_rate and not c.has_bank and c.interpolation == "linear"
    assert c.t_end_s == 10.0 and c.lift_coefficient(5.0) == pytest.approx(0.3)
    assert (s.run.formulation, s.run.duration_s, s.run.step_s) == ("quaternion", 10.0, 0.01)
    assert s.source == str(tmp_path / "scen.toml")
    kw = s.simulate_kwargs()
    assert kw["formulation"] == "quaternion" and kw["aircraft"] is ac and kw["step_s"] == 0.01


def test_byte_order_mark_is_accepted_and_bad_bytes_are_not(tmp_path):
    """Some editors write a UTF-8 byte-order mark (issue 13 item 8): it is dropped, not an error."""
    p = tmp_path / "bom.toml"
    p.write_bytes(b"\xef\xbb\xbf" + ISSUE_EXAMPLE.encode("utf-8"))
    assert load_scenario(p).initial.speed_mps == load_scenario(write(tmp_path, ISSUE_EXAMPLE)).initial.speed_mps
    p.write_bytes(b"\xff\xfe" + ISSUE_EXAMPLE.encode("utf-16-le"))
    with pytest.raises(ConfigError, match="not UTF-8 text"):
        load_scenario(p)


def test_degrees_converted_and_builtin_aircraft(tmp_path):
    text = ISSUE_EXAMPLE.split("[initial]")[1]
    text = 'aircraft = "f4"\n[initial]' + text
    text = replace_line(text, "heading_deg", "heading_deg = 90")  # TOML integer is fine
    text = replace_line(text, "flight_path_deg", "flight_path_deg = -30.0")
    text = replace_line(text, "roll_rate_dps", "roll_rate_dps = [0.0, 45.0]")
    text = replace_line(text, "bank_deg", "bank_deg = 180.0")
    s = load_scenario(write(tmp_path, text))
    assert isinstance(s.aircraft, F4)
    assert s.initial.heading_rad == pytest.approx(math.pi / 2)
    assert s.initial.flight_path_rad == pytest.approx(-math.pi / 6)
    assert s.initial.bank_rad == pytest.approx(math.pi)
    assert s.controls.roll_rate_rps(10.0) == pytest.approx(math.pi / 4)


def test_builtin_with_options_and_mach_table(tmp_path):
    text = ISSUE_EXAMPLE.split("[initial]")[1]
    s = load_scenario(write(tmp_path, '[aircraft]\nbuiltin = "f4"\nbeyond_table = "raise"\n[initial]' + text))
    assert isinstance(s.aircraft, F4) and s.aircraft.beyond_table == "raise"
    table = """[aircraft]
mass_kg = 9000
wing_area_m2 = 30.0
mach = [0.0, 0.8, 1.2]
cl_alpha_per_rad = [4.0, 4.2, 3.5]
cd0 = [0.02, 0.02, 0.04]
k_induced = [0.1, 0.1, 0.2]
thrust_max_n = [40000.0, 45000.0, 50000.0]
[initial]""" + text
    s = load_scenario(write(tmp_path, table))
    assert isinstance(s.aircraft, TableAircraft)
    assert s.aircraft.isp_s is None
    # constant thrust with tables is allowed too
    s2 = load_scenario(write(tmp_path, replace_line(table, "thrust_max_n", "thrust_max_n = 42000.0")))
    assert s2.aircraft.forces(1000.0, 100.0, 0.3, 1.0).thrust_n == 42000.0


def test_bank_controls_and_cubic(tmp_path):
    text = replace_line(ISSUE_EXAMPLE, "roll_rate_dps", 'bank_deg = [0.0, 90.0]\ninterpolation = "cubic"')
    text = replace_line(text, "formulation", 'formulation = "euler"')
    s = load_scenario(write(tmp_path, text))
    assert s.controls.has_bank and s.controls.interpolation == "cubic"
    assert s.controls.bank_rad(5.0) == pytest.approx(math.pi / 4)


def test_optional_run_and_limit_keys(tmp_path):
    text = ISSUE_EXAMPLE.replace("step_s = 0.01", 'step_s = 0.01\nintegrator = "rk45"\nadaptive = true\n'
                                                  "normalize = false\nrtol = 1e-9\natol = 1e-12")
    text = text.replace("isp_s = 1600.0", "isp_s = 1600.0\nalpha_max_deg = 15.0\ncl_max = 0.9\n"
                                          "load_factor_max = 9.0\nspeed_min_mps = 60.0")
    s = load_scenario(write(tmp_path, text))
    assert s.run.adaptive is True and s.run.normalize is False and s.run.rtol == 1e-9
    lim = s.aircraft.limits
    assert (lim.alpha_max_rad, lim.cl_max, lim.load_factor_max, lim.speed_min_mps) == (
        pytest.approx(math.radians(15.0)), 0.9, 9.0, 60.0)


def test_example_files_in_package_data_load():
    files = sorted(p for p in resources.files("allattitude.flight").joinpath("data").iterdir()
                   if p.name.startswith("scenario_") and p.name.endswith(".toml"))
    assert len(files) >= 3
    kinds = set()
    for f in files:
        s = load_scenario(str(f))
        kinds.add(type(s.aircraft).__name__)
        assert s.title
    assert kinds == {"F4", "ConstantCoefficientAircraft", "TableAircraft"}


def test_aircraft_from_mapping_names_source():
    ac = aircraft_from_mapping({"builtin": "f4"}, "cli")
    assert isinstance(ac, F4)
    with pytest.raises(ConfigError, match=r"cli: aircraft\.mass_kg"):
        aircraft_from_mapping({"wing_area_m2": 1.0}, "cli")


# ---------------------------------------------------------------- error kinds


def test_invalid_toml_names_file_and_line(tmp_path):
    text = ISSUE_EXAMPLE.replace("speed_mps = 200.0", "speed_mps = = 200.0")
    err = expect_error(tmp_path, text, "line 14")
    assert "invalid TOML" in str(err)


def test_unreadable_file():
    with pytest.raises(ConfigError, match="no_such_file.toml"):
        load_scenario("/nonexistent/no_such_file.toml")


@pytest.mark.parametrize("where, key", [
    ("[aircraft]", "aircraft.wingspan_m"),
    ("[initial]", "initial.wingspan_m"),
    ("[controls]", "controls.wingspan_m"),
    ("[run]", "run.wingspan_m"),
])
def test_unknown_key(tmp_path, where, key):
    expect_error(tmp_path, ISSUE_EXAMPLE.replace(where, where + "\nwingspan_m = 10.0"), key)


def test_unknown_top_level_table(tmp_path):
    expect_error(tmp_path, ISSUE_EXAMPLE + "[weather]\nwind_mps = 3.0\n", "weather")


@pytest.mark.parametrize("key, dotted", [
    ("mass_kg", "aircraft.mass_kg"), ("cd0", "aircraft.cd0"), ("thrust_max_n", "aircraft.thrust_max_n"),
    ("h_m", "initial.h_m"), ("speed_mps", "initial.speed_mps"), ("heading_deg", "initial.heading_deg"),
    ("t_s", "controls.t_s"), ("throttle", "controls.throttle"), ("lift_coefficient", "controls.lift_coefficient"),
    ("formulation", "run.formulation"), ("duration_s", "run.duration_s"), ("step_s", "run.step_s"),
])
def test_missing_key(tmp_path, key, dotted):
    err = expect_error(tmp_path, replace_line(ISSUE_EXAMPLE, key, None), dotted)
    assert "missing" in str(err)


def test_missing_section(tmp_path):
    text = ISSUE_EXAMPLE.split("[run]")[0]
    expect_error(tmp_path, text, "run")


@pytest.mark.parametrize("line, dotted", [
    ("mass_kg = true", "aircraft.mass_kg"),                 # bool is not a number
    ('speed_mps = "200"', "initial.speed_mps"),
    ("heading_deg = [0.0]", "initial.heading_deg"),
    ("t_s = 10.0", "controls.t_s"),
    ("throttle = [1.0, true]", "controls.throttle"),
    ("formulation = 3", "run.formulation"),
    ('step_s = "fine"', "run.step_s"),
])
def test_wrong_type(tmp_path, line, dotted):
    key = line.split("=")[0].strip()
    err = expect_error(tmp_path, replace_line(ISSUE_EXAMPLE, key, line), dotted)
    assert "expected" in str(err)


def test_adaptive_must_be_bool(tmp_path):
    expect_error(tmp_path, ISSUE_EXAMPLE.replace("step_s = 0.01", "step_s = 0.01\nadaptive = 1"), "run.adaptive")


def test_aircraft_wrong_type(tmp_path):
    expect_error(tmp_path, 'aircraft = 3\n' + ISSUE_EXAMPLE.split("isp_s = 1600.0\n")[1], "aircraft")
    expect_error(tmp_path, 'aircraft = "f16"\n' + ISSUE_EXAMPLE.split("isp_s = 1600.0\n")[1], "aircraft")


@pytest.mark.parametrize("line, dotted", [
    ("mass_kg = -15000.0", "aircraft.mass_kg"),
    ("mass_kg = 0.0", "aircraft.mass_kg"),
    ("wing_area_m2 = 0", "aircraft.wing_area_m2"),
    ("cl_alpha_per_rad = -3.5", "aircraft.cl_alpha_per_rad"),
    ("cd0 = -0.01", "aircraft.cd0"),
    ("isp_s = 0.0", "aircraft.isp_s"),
    ("speed_mps = 0.0", "initial.speed_mps"),
    ("speed_mps = -5.0", "initial.speed_mps"),
    ("h_m = -10000.0", "initial.h_m"),
    ("flight_path_deg = 90.5", "initial.flight_path_deg"),
    ("flight_path_deg = -91.0", "initial.flight_path_deg"),
    ("throttle = [1.0, 1.5]", "controls.throttle"),
    ("duration_s = 0.0", "run.duration_s"),
    ("step_s = 0.0", "run.step_s"),
    ("step_s = -0.01", "run.step_s"),
    ("step_s = 20.0", "run.step_s"),
])
def test_impossible_values(tmp_path, line, dotted):
    key = line.split("=")[0].strip()
    expect_error(tmp_path, replace_line(ISSUE_EXAMPLE, key, line), dotted)


@pytest.mark.parametrize("line, dotted", [
    ("mass_kg = nan", "aircraft.mass_kg"),
    ("speed_mps = inf", "initial.speed_mps"),
    ("h_m = -inf", "initial.h_m"),
    ("lift_coefficient = [0.3, nan]", "controls.lift_coefficient"),
    ("duration_s = nan", "run.duration_s"),
])
def test_nan_and_inf(tmp_path, line, dotted):
    key = line.split("=")[0].strip()
    err = expect_error(tmp_path, replace_line(ISSUE_EXAMPLE, key, line), dotted)
    assert "finite" in str(err)


@pytest.mark.parametrize("line, dotted", [
    ("lift_coefficient = [0.3, 0.3, 0.3]", "controls.lift_coefficient"),
    ("throttle = [1.0]", "controls.throttle"),
    ("roll_rate_dps = [0.0, 0.0, 1.0]", "controls.roll_rate_dps"),
])
def test_mismatched_control_lengths(tmp_path, line, dotted):
    key = line.split("=")[0].strip()
    err = expect_error(tmp_path, replace_line(ISSUE_EXAMPLE, key, line), dotted)
    assert "one per node" in str(err)


@pytest.mark.parametrize("ts", ["[0.0, 0.0]", "[10.0, 0.0]"])
def test_non_increasing_t_s(tmp_path, ts):
    err = expect_error(tmp_path, replace_line(ISSUE_EXAMPLE, "t_s", f"t_s = {ts}"), "controls.t_s")
    assert "increasing" in str(err)


def test_empty_t_s(tmp_path):
    text = replace_line(ISSUE_EXAMPLE, "t_s", "t_s = []")
    expect_error(tmp_path, text, "controls.t_s")


def test_bank_and_roll_rate_both_or_neither(tmp_path):
    both = replace_line(ISSUE_EXAMPLE, "roll_rate_dps", "roll_rate_dps = [0.0, 0.0]\nbank_deg = [0.0, 0.0]")
    err = expect_error(tmp_path, both, "controls.bank_deg")
    assert "not both" in str(err)
    neither = replace_line(ISSUE_EXAMPLE, "roll_rate_dps", None)
    err = expect_error(tmp_path, neither, "controls.bank_deg")
    assert "roll_rate_dps" in str(err)


def test_unknown_choice_values(tmp_path):
    expect_error(tmp_path, replace_line(ISSUE_EXAMPLE, "formulation", 'formulation = "quaternions"'),
                 "run.formulation")
    expect_error(tmp_path, replace_line(ISSUE_EXAMPLE, "roll_rate_dps",
                                        'roll_rate_dps = [0.0, 0.0]\ninterpolation = "spline"'),
                 "controls.interpolation")


def test_mach_table_errors(tmp_path):
    base = """[aircraft]
mass_kg = 9000
wing_area_m2 = 30.0
mach = [0.0, 0.8, 1.2]
cl_alpha_per_rad = [4.0, 4.2, 3.5]
cd0 = [0.02, 0.02, 0.04]
k_induced = [0.1, 0.1, 0.2]
thrust_max_n = 40000.0
[initial]""" + ISSUE_EXAMPLE.split("[initial]")[1]
    expect_error(tmp_path, replace_line(base, "mach", "mach = [0.0, 1.2, 0.8]"), "aircraft.mach")
    expect_error(tmp_path, replace_line(base, "mach", "mach = [0.5]"), "aircraft.mach")
    expect_error(tmp_path, replace_line(base, "cd0", "cd0 = [0.02, 0.02]"), "aircraft.cd0")
    expect_error(tmp_path, replace_line(base, "cl_alpha_per_rad", "cl_alpha_per_rad = 4.0"),
                 "aircraft.cl_alpha_per_rad")
    expect_error(tmp_path, replace_line(base, "thrust_max_n", "thrust_max_n = [1.0, 2.0]"),
                 "aircraft.thrust_max_n")


def test_builtin_table_rejects_user_keys(tmp_path):
    text = '[aircraft]\nbuiltin = "f4"\nmass_kg = 1.0\n[initial]' + ISSUE_EXAMPLE.split("[initial]")[1]
    expect_error(tmp_path, text, "aircraft.mass_kg")


def test_string_source_label():
    with pytest.raises(ConfigError, match=r"^<string>: run\.step_s"):
        load_scenario_text(replace_line(ISSUE_EXAMPLE, "step_s", "step_s = -1.0"))
    np.testing.assert_equal(load_scenario_text(ISSUE_EXAMPLE).controls.t_s, [0.0, 10.0])


def test_integrator_checked_at_load_against_the_driver(tmp_path):
    # an unknown integrator, or a fixed-step one with adaptive = true, is a file error, not a run-time one
    expect_error(tmp_path, replace_line(ISSUE_EXAMPLE, "step_s", 'step_s = 0.01\nintegrator = "rk5"'),
                 "run.integrator")
    expect_error(tmp_path, replace_line(ISSUE_EXAMPLE, "step_s", 'step_s = 0.01\nintegrator = "euler"\nadaptive = true'),
                 "run.integrator")
    expect_error(tmp_path, replace_line(ISSUE_EXAMPLE, "step_s", 'step_s = 0.01\nintegrator = "dop853"'),
                 "run.integrator")
    ok = load_scenario(write(tmp_path, replace_line(ISSUE_EXAMPLE, "step_s",
                                                    'step_s = 0.01\nintegrator = "dop853"\nadaptive = true')))
    assert ok.run.integrator == "dop853" and ok.run.adaptive


def test_formulation_must_match_the_kind_of_roll_control(tmp_path):
    # roll_rate_dps controls fly the quaternion only; a bank formulation needs bank_deg (and vice versa)
    err = expect_error(tmp_path, replace_line(ISSUE_EXAMPLE, "formulation", 'formulation = "euler"'),
                       "run.formulation")
    assert "bank_deg" in str(err)
    banked = replace_line(ISSUE_EXAMPLE, "roll_rate_dps", "bank_deg = [0.0, 0.0]")
    err = expect_error(tmp_path, banked, "run.formulation")
    assert "roll_rate_dps" in str(err)
    assert load_scenario(write(tmp_path, replace_line(banked, "formulation", 'formulation = "two_system"'))
                         ).run.formulation == "two_system"

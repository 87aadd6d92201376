"""Optimization in a deterministic wind (issue 21 item 3): the problem's wind, its file table, the
collocation dynamics and re-simulation in it, the refusal by shooting, and the memory keys."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from allattitude.air.models import NoWind, PowerLawShear, UniformWind
from allattitude.errors import ConfigError
from allattitude.optimize import get_problem, solve
from allattitude.optimize.memo import fingerprint
from allattitude.optimize.problem_file import load_problem_text
from allattitude.optimize.problem_setup import ProblemSetup

from .test_problem_config import CLIMB


def test_wind_table_parses_and_is_checked():
    pr = load_problem_text(CLIMB + "[wind]\nmodel = \"power\"\nspeed_mps = 20\nfrom_deg = 0\nreference_h_m = 1000\n",
                           "climb.toml")
    assert isinstance(pr.wind, PowerLawShear)
    assert pr.wind.speed_mps == 20.0 and pr.wind.reference_h_m == 1000.0
    assert load_problem_text(CLIMB, "climb.toml").wind is None
    assert load_problem_text(CLIMB + "[wind]\nmodel = \"none\"\n", "climb.toml").wind is None  # still air
    with pytest.raises(ConfigError, match=r"climb.toml: wind.speed: unknown key"):
        load_problem_text(CLIMB + "[wind]\nmodel = \"uniform\"\nspeed_mps = 3\nspeed = 3\n", "climb.toml")
    with pytest.raises(ConfigError, match=r"wind: expected a wind model"):
        replace(get_problem("min-time-climb"), wind=20.0)


def test_vertical_plane_refuses_a_shear_across_its_plane():
    pr = replace(get_problem("min-time-climb"), wind=PowerLawShear(20.0, math.radians(90.0), 1000.0))
    with pytest.raises(ConfigError, match="vertical_plane"):
        ProblemSetup(pr, "vertical_plane", "collocation")


@pytest.mark.parametrize("method", ["shooting", "multiple-shooting"])
def test_shooting_refuses_wind(method):
    with pytest.raises(ConfigError, match="collocation"):
        solve("min-time-reversal", method=method, wind=UniformWind(20.0, math.radians(90.0)), check_only=True)


def test_memory_keys_include_the_wind():
    pr = get_problem("min-time-reversal")
    windy = replace(pr, wind=UniformWind(20.0, math.radians(90.0)))
    still, moved = ProblemSetup(pr, "quaternion", "collocation"), ProblemSetup(windy, "quaternion", "collocation")
    assert still.f_wind is None and moved.f_wind is not None
    assert fingerprint("model", "quaternion", still.p) != fingerprint("model", "quaternion", moved.p)
    assert fingerprint("collocation", pr) != fingerprint("collocation", windy)
    assert fingerprint("collocation", pr) == fingerprint("collocation", replace(pr, wind=NoWind()))


def test_still_air_dynamics_unchanged_by_a_zero_wind_path():
    """The wind path (time as an input) with a zero wind gives the still-air derivatives."""
    pr = get_problem("min-time-reversal")
    still = ProblemSetup(pr, "quaternion", "collocation")
    zero = ProblemSetup(replace(pr, wind=UniformWind(0.0, 0.0)), "quaternion", "collocation")
    x = np.array(still._initial_state())
    u = np.array([0.5, 1.0, 0.2])
    np.testing.assert_array_equal(np.array(still.f(x, u)), np.array(zero.f_wind(x, u, 3.0)))


@pytest.mark.slow
def test_reversal_in_a_uniform_crosswind_is_the_still_air_one_carried_along():
    """Uniform air: the air-relative optimum is the still-air one; the ground path drifts by W t_f."""
    w = UniformWind(20.0, math.radians(90.0))  # from the east: carries the aircraft west (y decreases)
    s0 = solve("min-time-reversal")
    s1 = solve("min-time-reversal", wind=w)
    assert s0.status == s1.status == "solved"
    assert s1.final_time_s == pytest.approx(s0.final_time_s, rel=1e-6)
    drift = s1.trajectory.y_m[-1] - s0.trajectory.y_m[-1]
    assert drift == pytest.approx(-20.0 * s1.final_time_s, abs=1.0)


@pytest.mark.slow
def test_cli_optimize_flies_the_wind_and_refuses_it_for_shooting(tmp_path, capsys):
    """``optimize FILE --wind ...``: a headwind shear along the plane (from the heading, 30 deg) is solved
    and re-flown in it (the wind columns of trajectory.csv); shooting with a wind is bad input (exit 2)."""
    import csv
    from pathlib import Path

    from allattitude.cli import main

    f = Path(__file__).parents[1] / "data" / "climb_5km.toml"
    shear = "model=power,speed_mps=20,from_deg=30,reference_h_m=1000"
    rc = main(["optimize", str(f), "--wind", shear, "--out", str(tmp_path / "o"), "--no-figures"])
    out = capsys.readouterr().out
    assert rc == 0, out
    rows = list(csv.DictReader(open(tmp_path / "o" / "trajectory.csv")))
    north = np.array([float(r["wind_n_mps"]) for r in rows])
    h = np.array([float(r["h_m"]) for r in rows])
    # from 30 deg: blows toward 210 deg, its north component -20 cos(30 deg) (h / 1000)^(1/7)
    np.testing.assert_allclose(north, -20.0 * math.cos(math.radians(30.0)) * (h / 1000.0) ** (1 / 7), rtol=1e-9)
    rc = main(["optimize", str(f), "--method", "shooting", "--wind", shear, "--out", str(tmp_path / "s")])
    err = capsys.readouterr().err
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "collocation" in err


@pytest.mark.slow
def test_climb_in_a_headwind_shear_solves_and_refies_faster_than_in_still_air():
    """A 1/7 power-law headwind (20 m/s at 1000 m, linear below it) feeds the airspeed as the climb gains
    height: solved and re-flown in it on the first mesh (refine=0; refined meshes see the profile's
    kink at h = 0, where the optimum rides the h >= 0 bound, and do not converge in 1000 iterations)."""
    w = PowerLawShear(20.0, 0.0, 1000.0, 1.0 / 7.0, 1000.0)  # from north = the heading: a headwind
    s0 = solve("min-time-climb", refine=0)
    s1 = solve("min-time-climb", wind=w, refine=0)
    assert s0.status == s1.status == "solved"
    assert s1.final_time_s < s0.final_time_s - 1.0
    assert s1.trajectory.x_m[-1] < s0.trajectory.x_m[-1]  # over the ground: held back by the headwind


@pytest.mark.slow
def test_reversal_through_a_crosswind_gust_at_a_known_time():
    """A time-dependent wind: the collocation points see it at t0 + tau t_f and the re-simulation flies the
    same gust (1-cosine, 15 m/s from the east over 300 m at 200 m/s, from t = 3 s): solved, and the turn
    into the gust is faster than in still air (measured 12.587 s against 13.085 s)."""
    from allattitude.air.models import DiscreteGust

    gust = DiscreteGust(3.0, 300.0, 15.0, 200.0, from_rad=math.radians(90.0))
    s0 = solve("min-time-reversal")
    s1 = solve("min-time-reversal", wind=gust)
    assert s0.status == s1.status == "solved"
    assert s1.final_time_s < s0.final_time_s - 0.2
    east = s1.trajectory.y_m[-1] - s0.trajectory.y_m[-1]
    assert east < -100.0  # carried west by the gust's steady part, after 3 s, for most of the turn


def test_the_problem_example_wind_table_parses_uncommented():
    from importlib import resources

    text = (resources.files("allattitude.examples") / "problem.toml").read_text(encoding="utf-8")
    assert load_problem_text(text, "problem.toml").wind is None  # commented out: still air
    on = text.replace("# [wind]", "[wind]").replace('# model = "uniform"', 'model = "uniform"') \
        .replace("# speed_mps = 20.0", "speed_mps = 20.0").replace("# from_deg = 90.0", "from_deg = 90.0")
    w = load_problem_text(on, "problem.toml").wind
    assert isinstance(w, UniformWind) and w.speed_mps == 20.0 and w.from_rad == pytest.approx(math.pi / 2)

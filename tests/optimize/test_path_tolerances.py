"""Issue 20 item 5: path-bound tolerances are absolute per bound, not a fraction of the bound's range
(a load-factor range of [-2000, 3.5] gave a 40 g tolerance on the 3.5 g limit)."""

from __future__ import annotations

import pytest

from allattitude.errors import ConfigError
from allattitude.flight.aircraft import F4
from allattitude.flight.controls import ControlSchedule
from allattitude.flight.state import InitialState
from allattitude.optimize import Problem
from allattitude.optimize.problem import DEFAULT_TOLERANCES
from allattitude.optimize.resimulate import resimulate


def _pull_up(n_range: tuple[float, float], **tolerances: float) -> Problem:
    return Problem(name="pull-up", formulation="vertical_plane",
                   initial=InitialState(h_m=5000.0, speed_mps=200.0, heading_rad=0.0, flight_path_rad=0.0),
                   final={"h_m": (0.0, 20000.0)}, controls={"bank_deg": 0.0, "throttle": 1.0},
                   bounds={"duration_s": (1.0, 10.0), "load_factor": n_range}, tolerances=tolerances)


def _fly(pr: Problem) -> dict:
    # CL 1.2 at 200 m/s, 5000 m: about 4.6 g at the start, above a 3.5 g limit
    sched = ControlSchedule([0.0, 2.0], [1.2, 1.2], [1.0, 1.0], bank_rad=[0.0, 0.0])
    return resimulate(pr, "vertical_plane", sched, 2.0, F4().params())[1]


def test_a_wide_bound_range_does_not_widen_the_tolerance():
    report = _fly(_pull_up((-2000.0, 3.5)))
    row = report["path"]["load_factor"]
    assert row["excess"] > 0.5, row
    assert row["tolerance"] == DEFAULT_TOLERANCES["load_factor"] == 0.2, row
    assert not report["ok"]
    # the same tolerance whatever the other end of the range
    assert _fly(_pull_up((-3.0, 3.5)))["path"]["load_factor"]["tolerance"] == 0.2


def test_each_bound_has_its_own_absolute_tolerance():
    report = _fly(_pull_up((-2000.0, 3.5), load_factor=3.0))
    assert report["path"]["load_factor"]["tolerance"] == 3.0 and report["ok"], report["path"]
    pr = _pull_up((-3.0, 7.0))
    assert pr.path_tolerance("alpha_deg") == pr.tolerance("angle_deg") == 1.0
    assert pr.path_tolerance("mach") == 0.01 and pr.path_tolerance("h_m") == 50.0
    assert pr.path_tolerance("lift_coefficient") == 0.05 and pr.path_tolerance("roll_rate_dps") == 5.0


def test_the_old_fractional_key_is_refused_with_the_new_keys():
    with pytest.raises(ConfigError) as exc:
        _pull_up((-3.0, 7.0), path=0.02)
    msg = str(exc.value)
    assert "tolerances.path" in msg and "absolute" in msg and "load_factor" in msg, msg

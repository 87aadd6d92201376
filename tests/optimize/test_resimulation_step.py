"""The re-simulation's step: a coarser flight is accepted only when step doubling shows its checked
values within a small fraction of their tolerances, and agrees with the finest flight; control
bounds are checked at the schedule's nodes; a solve repeated in one process gives the same answer
from its remembered NLP and solver."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from allattitude.flight.controls import ControlSchedule
import allattitude.optimize.resimulate as resim_module
from allattitude.optimize import get_problem, memo, solve
from allattitude.optimize.resimulate import STEP_CHECK_FRACTION, control_schedule, resimulate


@pytest.fixture(scope="module")
def climb18():
    return solve("min-time-climb", nodes=18, refine=0)


def _flight(sol, **kw):
    pr = get_problem("min-time-climb")
    sched = control_schedule(sol.t_s, sol.controls, sol.control_names)
    return pr, sched, resimulate(pr, "vertical_plane", sched, sol.final_time_s, pr.aircraft.params(), **kw)[1]


def test_long_flight_is_accepted_at_a_coarser_step_that_agrees_with_the_finest(climb18, monkeypatch):
    assert climb18.status == "solved", climb18.message
    rep = climb18.resimulation
    check = rep["step_check"]
    assert check["accepted_by"] == "step doubling" and rep["step_s"] > 0.05
    assert check["worst_fraction"] <= STEP_CHECK_FRACTION
    assert check["compared_step_s"] == pytest.approx(2 * rep["step_s"])
    # the same controls flown at the finest step (0.01 s, every step level refused): the same verdict,
    # and every checked value within the acceptance fraction of its tolerance
    monkeypatch.setattr(resim_module, "MIN_STEPS", 10**9)
    pr, _, fine = _flight(climb18)
    assert fine["step_check"]["accepted_by"] == "finest step" and fine["step_s"] <= 0.01
    assert fine["ok"] == rep["ok"]
    for key, row in rep["terminal"].items():
        assert abs(row["value"] - fine["terminal"][key]["value"]) <= STEP_CHECK_FRACTION * row["tolerance"], key
    for key, row in rep["path"].items():
        for end in ("min", "max"):
            assert abs(row[end] - fine["path"][key][end]) <= STEP_CHECK_FRACTION * row["tolerance"], key


def test_a_refused_step_halves_down_to_the_finest(climb18, monkeypatch):
    monkeypatch.setattr(resim_module, "STEP_CHECK_FRACTION", 0.0)  # no difference is small enough
    _, _, rep = _flight(climb18)
    assert rep["step_check"]["accepted_by"] == "finest step"
    assert rep["step_s"] <= 0.01 and rep["step_check"]["compared_step_s"] == pytest.approx(0.02, rel=1e-3)
    assert rep["ok"] == climb18.resimulation["ok"]


def test_short_flight_keeps_the_finest_step():
    pr = get_problem("min-time-climb")
    sched = ControlSchedule([0.0, 20.0], [0.1, 0.1], [1.0, 1.0], bank_rad=[0.0, 0.0])
    _, rep = resimulate(pr, "vertical_plane", sched, 20.0, pr.aircraft.params())
    assert rep["step_s"] == pytest.approx(0.01) and rep["step_check"]["accepted_by"] == "finest step"


def test_control_bound_is_checked_at_the_schedule_nodes():
    """A lift coefficient above its bound only at a node between two samples is seen at any step."""
    pr = get_problem("min-time-climb")
    pr = replace(pr, bounds={**pr.bounds, "lift_coefficient": (-1.0, 0.5)})
    t = [0.0, 10.0, 10.005, 10.01, 40.0]  # 10.005 s lies between the samples at 10.00 and 10.01 s
    sched = ControlSchedule(t, [0.1, 0.1, 0.9, 0.1, 0.1], [1.0] * 5, bank_rad=[0.0] * 5)
    _, rep = resimulate(pr, "vertical_plane", sched, 40.0, pr.aircraft.params())
    assert rep["path"]["lift_coefficient"]["max"] == pytest.approx(0.9)
    assert rep["path"]["lift_coefficient"]["excess"] == pytest.approx(0.4) and not rep["ok"]


def test_repeated_solve_reuses_the_nlp_and_gives_the_same_answer():
    memo.clear()
    a = solve("min-time-climb", nodes=12, refine=0)
    assert len(memo.SOLVERS) == 1 and len(memo.GRAPHS) == 1 and len(memo.GUESSES) == 1
    b = solve("min-time-climb", nodes=12, refine=0)
    assert b.final_time_s == a.final_time_s and b.iterations == a.iterations
    assert np.array_equal(b.states, a.states) and np.array_equal(b.controls, a.controls)
    assert b.resimulation == a.resimulation
    # another bound is another NLP: a new entry, another answer
    pr = get_problem("min-time-climb")
    c = solve(replace(pr, final={**pr.final, "h_m": (19000.0, 19000.0)}), nodes=12, refine=0)
    assert len(memo.SOLVERS) == 2 and c.final_time_s != a.final_time_s


def test_fingerprint_sees_a_changed_table_value():
    pr = get_problem("min-time-climb")
    key = memo.fingerprint(pr)
    assert key is not None and key == memo.fingerprint(get_problem("min-time-climb"))
    other = get_problem("min-time-climb")
    other.aircraft.table_cd0[3] *= 1.0 + 1e-12
    assert memo.fingerprint(other) != key
    assert memo.fingerprint(object()) is None  # (no __dict__: nothing is remembered for it)


def test_fingerprint_refuses_closures_and_lambdas():
    # two closures of one name computing different things must never share a key
    def scaled(k):
        def f(x):
            return k * x
        return f

    assert memo.fingerprint(scaled(1.0)) is None and memo.fingerprint(lambda x: x) is None
    assert memo.fingerprint(math.sqrt) is not None and memo.fingerprint(memo.clear) is not None

"""Budgets (issue 19, item 2): an iteration or wall-time budget that stops collocation ends in
"budget exhausted" with what was reached, never "not converged"."""

from __future__ import annotations

import pytest

from allattitude.errors import ConfigError
from allattitude.optimize import STATUSES, solve


def test_iteration_budget_is_budget_exhausted_with_what_was_reached():
    sol = solve("min-time-climb", nodes=12, refine=0, max_iter=3)
    assert sol.status == "budget exhausted" and sol.status in STATUSES
    assert sol.iterations == 3
    assert "Maximum_Iterations_Exceeded" in sol.message and "after 3 iterations" in sol.message
    assert "constraint violation" in sol.message and sol.max_constraint_violation > 0
    assert sol.resimulation is None


def test_wall_time_budget_stops_ipopt():
    sol = solve("min-time-climb", nodes=12, refine=0, max_time_s=1e-3)
    assert sol.status == "budget exhausted", sol.message
    assert "Maximum_WallTime_Exceeded" in sol.message and "max_time_s 0.001" in sol.message


@pytest.mark.parametrize("left_s", [-1.0, 100.0])
def test_time_budget_during_refinement_keeps_the_last_converged_pass(monkeypatch, left_s):
    """The clock jumps after the first mesh's solve to ``left_s`` before the deadline: spent (no new
    pass is started), or not (the pass gets what is left as IPOPT's max_wall_time; here 1 us of
    it, so that IPOPT's wall-time stop is what ends the pass)."""
    from allattitude.optimize import collocation

    real = collocation._clock
    clock = {"jump": 0.0, "first": None}
    original = collocation.solve_once

    def now() -> float:
        t = real() + clock["jump"]
        if clock["first"] is None:
            clock["first"] = t  # solve_collocation's start: the deadline is 600 s after it
        return t

    given = []

    def first_then_late(*args, **kw):
        given.append(kw["max_wall_time_s"])
        if len(given) > 1:
            kw["max_wall_time_s"] = 1e-6
        out = original(*args, **kw)
        if clock["jump"] == 0.0:  # after the first solve: the clock shows left_s before the deadline
            clock["jump"] = clock["first"] + 600.0 - left_s - real()
        return out

    monkeypatch.setattr(collocation, "_clock", now)
    monkeypatch.setattr(collocation, "solve_once", first_then_late)
    sol = solve("min-time-climb", nodes=12, refine=3, refine_tol=1e-12, max_time_s=600.0)
    assert sol.details["mesh_refinement"] == "time budget", sol.details
    assert sol.details["intervals"] == 12  # the first, converged mesh is the answer
    assert sol.mesh_history[0]["status"] == "converged"
    assert 0 < given[0] <= 600.0
    if left_s > 0:  # the refinement pass was started with what was left, and stopped by IPOPT's wall-time limit
        assert len(given) == 2 and 0 < given[1] <= left_s
        assert sol.mesh_history[-1]["ipopt_status"] == "Maximum_WallTime_Exceeded"
        assert sol.mesh_history[-1]["status"] == "budget exhausted"
    else:
        assert len(sol.mesh_history) == 1
    # 12 intervals do not meet the re-simulation's tolerances: that is what the budget reached
    assert sol.status in ("solved", "budget exhausted")
    assert "time budget" in sol.message


@pytest.mark.parametrize("bad", [0, -1.0, float("inf"), True, "10"])
def test_bad_time_budget_is_refused(bad):
    with pytest.raises(ConfigError, match="max_time_s"):
        solve("min-time-climb", max_time_s=bad)

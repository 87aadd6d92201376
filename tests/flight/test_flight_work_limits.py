"""Issue 13 item 4 (flights): runaway work is refused before it starts, with a typed error saying how much.

Before the fix ``simulate_batch`` with an overflowing duration / step raised OverflowError and a
1e-300 s step hung; the limit is ``allattitude._validate.check_work`` (tests/attitude/test_attitude_work_limits.py).
"""

from __future__ import annotations

import re

import pytest

from allattitude.errors import WorkLimitError
from allattitude.flight.simulate import simulate, simulate_batch
from allattitude.maneuvers import get_maneuver


@pytest.mark.parametrize("duration, step, amount", [(1e308, 0.02, "overflows"), (35.0, 1e-300, "3.5e+301 steps"),
                                                    (35.0, 1e-7, "3.5e+08 steps")])
def test_flights_refuse_runaway_step_counts(duration, step, amount):
    m = get_maneuver("loop")
    with pytest.raises(WorkLimitError, match=re.escape(amount)):
        simulate("quaternion", m.aircraft(), m.initial, m.controls, duration, step)
    with pytest.raises(WorkLimitError, match=re.escape(amount)):  # was OverflowError (1e308) or a hang (1e-300)
        simulate_batch("quaternion", m.aircraft(), [m.initial] * 2, m.controls, duration, step)


def test_flight_batch_with_a_budget_and_an_overflowing_duration_runs_to_the_budget():
    m = get_maneuver("loop")
    b = simulate_batch("quaternion", m.aircraft(), [m.initial], m.controls, 1e308, 0.02, max_steps=10, keep="all")
    assert b.status[0] == "failed" and "budget" in b.reason[0]


def test_flight_output_memory_is_checked_even_with_a_budget(monkeypatch):
    m = get_maneuver("loop")
    monkeypatch.setenv("ALLATTITUDE_MAX_OUTPUT_BYTES", "100000")
    with pytest.raises(WorkLimitError, match="GB"):
        simulate("quaternion", m.aircraft(), m.initial, m.controls, 350.0, 0.001, max_steps=10**6)

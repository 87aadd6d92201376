"""Issue 13 item 4: runaway work is refused before it starts, with a typed error saying how much and why.

One limit (``allattitude._validate.check_work``): 10^7 steps per run and 4 GB of output by default,
raised per call with ``max_steps`` or for a process with ALLATTITUDE_MAX_STEPS /
ALLATTITUDE_MAX_OUTPUT_BYTES.  Before the fix ``propagate("shin2006", 1e308, 1e-308)`` raised
OverflowError, ``propagate("shin2006", 1e7, 0.01)`` MemoryError after trying 29.8 GiB, and
``simulate_batch`` with an overflowing duration / step OverflowError.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from allattitude import propagate, propagate_batch
from allattitude.errors import InputError, StepSizeError, WorkLimitError
from allattitude.flight.simulate import simulate, simulate_batch
from allattitude.maneuvers import get_maneuver

Q0 = np.array([[1.0, 0.0, 0.0, 0.0]] * 2)


@pytest.mark.parametrize("duration, step, amount", [
    (1e308, 1e-308, "overflows"),
    (1e7, 0.01, "1e+09 steps"),
    (1e308, 1.0, "1e+308 steps"),
])
def test_propagate_refuses_runaway_step_counts(duration, step, amount):
    with pytest.raises(WorkLimitError, match=re.escape(amount)) as exc:
        propagate("shin2006", duration, step)
    msg = str(exc.value)
    assert "propagate" in msg and "1e+07" in msg and "ALLATTITUDE_MAX_STEPS" in msg and "max_steps" in msg
    with pytest.raises(WorkLimitError, match=re.escape(amount)):
        propagate_batch("shin2006", duration, step, Q0)


def test_propagate_says_how_much_memory():
    with pytest.raises(WorkLimitError, match=r"41 GB"):
        propagate("shin2006", 1e7, 0.01)


def test_the_limit_is_overridable(monkeypatch):
    # (runs of at most 1e5 steps and 100 MB always go, without an environment lookup)
    monkeypatch.setenv("ALLATTITUDE_MAX_STEPS", "150000")
    with pytest.raises(WorkLimitError, match="ALLATTITUDE_MAX_STEPS"):
        propagate("shin2006", 2000.0, 0.01)  # 2e5 steps
    assert propagate("shin2006", 2000.0, 0.01, max_steps=200_000).t.size == 200_001  # the keyword wins
    with pytest.raises(WorkLimitError, match="max_steps"):
        propagate("shin2006", 1.0, 0.01, max_steps=99)
    monkeypatch.setenv("ALLATTITUDE_MAX_STEPS", "1e8")
    assert propagate("shin2006", 2000.0, 0.01).t.size == 200_001
    monkeypatch.delenv("ALLATTITUDE_MAX_STEPS")
    monkeypatch.setenv("ALLATTITUDE_MAX_OUTPUT_BYTES", "1000000")
    with pytest.raises(WorkLimitError, match="ALLATTITUDE_MAX_OUTPUT_BYTES"):
        propagate("shin2006", 2000.0, 0.01)
    with pytest.raises(WorkLimitError, match="ALLATTITUDE_MAX_OUTPUT_BYTES"):
        propagate_batch("shin2006", 2000.0, 0.01, Q0, keep="all")
    monkeypatch.setenv("ALLATTITUDE_MAX_OUTPUT_BYTES", "many")
    with pytest.raises(InputError, match="ALLATTITUDE_MAX_OUTPUT_BYTES"):
        propagate("shin2006", 2000.0, 0.01)


def test_bad_max_steps_is_a_typed_error():
    for bad in (0, 1.5, "x", float("nan")):
        with pytest.raises(StepSizeError, match="max_steps"):
            propagate("shin2006", 1.0, 0.01, max_steps=bad)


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


def test_fly_cli_refuses_a_runaway_scenario_in_one_line(tmp_path, capsys):
    from allattitude.cli import main
    from importlib import resources

    text = resources.files("allattitude.flight").joinpath("data/scenario_user_level_turn.toml").read_text("utf-8")
    sc = tmp_path / "s.toml"
    sc.write_text(text.replace("step_s = 0.01", "step_s = 1e-300"))
    assert main(["fly", "--scenario", str(sc), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "steps" in err and "Traceback" not in err

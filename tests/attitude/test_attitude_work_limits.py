"""Issue 13 item 4 (propagate): runaway work is refused before it starts, with a typed error saying how much and why.

One limit (``allattitude._validate.check_work``): 10^7 steps per run and 4 GB of output by default,
raised per call with ``max_steps`` or for a process with ALLATTITUDE_MAX_STEPS /
ALLATTITUDE_MAX_OUTPUT_BYTES.  Before the fix ``propagate("shin2006", 1e308, 1e-308)`` raised
OverflowError, ``propagate("shin2006", 1e7, 0.01)`` MemoryError after trying 29.8 GiB, and
``simulate_batch`` with an overflowing duration / step OverflowError.
(Flights: tests/flight/test_flight_work_limits.py; the CLI: tests/cli/test_cli_work_limits.py.)
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from allattitude import propagate, propagate_batch
from allattitude.errors import InputError, StepSizeError, WorkLimitError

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

"""One rule for scalar arguments at every entry point: a real number, never a string.

Before issue 18 the package had three ``finite_float`` checks that disagreed:
``simulate(t0_s="1.5")`` and ``propagate(step_s="0.01")`` ran (``float("1.5")``) where
``propagate(t0_s="1.5")`` refused. Now every entry point reads its scalars through
:func:`allattitude._validate.finite_float` / ``positive_float``: a string is not a number, even one
that spells a number, and the typed error names the argument and what was passed.
"""

from __future__ import annotations

import numpy as np
import pytest

from allattitude import propagate
from allattitude._validate import finite_float, positive_float
from allattitude.errors import ConfigError, InputError, NonFiniteError, StepSizeError
from allattitude.flight.controls import ControlSchedule
from allattitude.flight.simulate import simulate, simulate_batch
from allattitude.maneuvers.library import get_maneuver

NOT_NUMBERS = ["1.5", b"1.5", True, None, 1 + 2j, [1.0, 2.0], np.array([0.5, 0.5]), object()]


@pytest.fixture(scope="module")
def flight():
    loop = get_maneuver("loop")
    ctl = ControlSchedule([0.0, 5.0], [0.1, 0.1], [1.0, 1.0], bank_rad=[0.0, 0.0])
    return loop.aircraft(), loop.initial, ctl


@pytest.mark.parametrize("bad", NOT_NUMBERS, ids=lambda v: type(v).__name__)
def test_finite_float_and_positive_float_refuse_what_is_not_a_real_number(bad):
    for check in (finite_float, positive_float):
        with pytest.raises(InputError, match=r"^width_m: expected") as info:
            check(bad, "width_m")
        assert type(bad).__name__ in str(info.value)  # says what was passed


@pytest.mark.parametrize("good, value", [(1, 1.0), (np.float32(0.5), 0.5), (np.int64(3), 3.0), (np.array(2.5), 2.5),
                                         (np.array([2.5])[0], 2.5)])
def test_real_numbers_of_any_kind_are_read(good, value):
    assert finite_float(good, "x") == value and positive_float(good, "x") == value


def test_non_finite_and_huge_values_name_the_argument():
    with pytest.raises(NonFiniteError, match="^t0_s: must be finite"):
        finite_float(float("nan"), "t0_s")
    with pytest.raises(StepSizeError, match="^step_s: must be finite"):
        positive_float(float("inf"), "step_s", StepSizeError)
    with pytest.raises(InputError, match="^t0_s: a 400-digit integer .* too large"):
        finite_float(10**399, "t0_s")


@pytest.mark.parametrize("key", ["t0_s", "step", "duration"])
def test_propagate_refuses_a_string_number(key):
    kw = {"duration": 1.0, "step": 0.01, "t0_s": 0.0}
    kw[key] = "1.5"
    with pytest.raises(InputError, match=rf"{key}: expected a (positive )?number, got str '1.5'"):
        propagate("shin2006", **kw)


@pytest.mark.parametrize("key", ["t0_s", "gravity_mps2", "thrust_sideslip_rad", "thrust_factor", "step_s",
                                 "max_steps"])
def test_simulate_refuses_a_string_number(flight, key):
    ac, init, ctl = flight
    kw = {"step_s": 0.05}
    kw[key] = "1.5"
    step = kw.pop("step_s")
    with pytest.raises(InputError, match=rf"{key}: expected a (positive )?number, got str '1.5'"):
        simulate("euler", ac, init, ctl, 1.0, step, **kw)


@pytest.mark.parametrize("key", ["t0_s", "gravity_mps2", "step_s", "max_steps"])
def test_simulate_batch_refuses_a_string_number(flight, key):
    ac, init, ctl = flight
    kw = {"step_s": 0.05}
    kw[key] = "1.5"
    step = kw.pop("step_s")
    with pytest.raises(InputError, match=rf"{key}: expected a (positive )?number, got str '1.5'"):
        simulate_batch("euler", ac, [init], ctl, 1.0, step, **kw)


def test_string_numbers_were_the_only_change(flight):
    """The same run with numbers of other real types is the run with floats, to the bit."""
    ac, init, ctl = flight
    a = simulate("euler", ac, init, ctl, 1.0, 0.05, t0_s=0.0)
    b = simulate("euler", ac, init, ctl, np.float32(1.0), np.array(0.05, dtype=np.float64), t0_s=np.int64(0))
    assert np.array_equal(a.t_s, b.t_s) and np.array_equal(a.h_m, b.h_m)


@pytest.mark.parametrize("key", ["tol", "refine_tol", "resim_step_s", "smoothing"])
def test_solve_refuses_a_string_number(key):
    from allattitude.optimize import solve

    with pytest.raises(ConfigError, match=rf"{key}.*'1e-6'"):
        solve("min-time-climb", **{key: "1e-6"})

"""ControlSchedule: nodal interpolation (linear / cubic), end hold, rates, validation."""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from allattitude.errors import InputError, NonFiniteError, ShapeError, UnknownNameError
from allattitude.flight.controls import ControlSchedule

T = [0.0, 2.0, 5.0, 6.0]
CL = [0.2, 0.8, 0.4, 0.5]
THR = [1.0, 0.5, 0.7, 1.0]
MU = [0.0, 1.0, 3.0, 2.0]


def test_linear_interpolation_by_hand():
    c = ControlSchedule(T, CL, THR, bank_rad=MU)
    assert c.lift_coefficient(1.0) == pytest.approx(0.5)
    assert c.lift_coefficient(3.5) == pytest.approx(0.6)
    assert c.throttle(5.5) == pytest.approx(0.85)
    assert c.bank_rad(4.0) == pytest.approx(1.0 + 2.0 * 2.0 / 3.0)
    assert isinstance(c.bank_rad(4.0), float)
    np.testing.assert_allclose(c.lift_coefficient(np.array(T)), CL)  # nodes exactly
    assert c.has_bank and not c.has_roll_rate
    assert (c.t_start_s, c.t_end_s) == (0.0, 6.0)


def test_end_hold_both_sides():
    for kind in ("linear", "cubic"):
        c = ControlSchedule(T, CL, THR, roll_rate_rps=MU, interpolation=kind)
        t = np.array([-10.0, -1e-9, 6.0 + 1e-9, 100.0])
        np.testing.assert_allclose(c.roll_rate_rps(t), [0.0, 0.0, 2.0, 2.0], atol=1e-12)
        np.testing.assert_allclose(c.lift_coefficient(t), [0.2, 0.2, 0.5, 0.5], atol=1e-12)
        np.testing.assert_allclose(c.rate("roll_rate_rps", np.array([-1.0, 7.0])), 0.0)


def test_cubic_is_not_a_knot_spline_through_nodes():
    c = ControlSchedule(T, CL, THR, bank_rad=MU, interpolation="cubic")
    ref = CubicSpline(T, MU, bc_type="not-a-knot")
    tq = np.linspace(0.0, 6.0, 97)
    np.testing.assert_allclose(c.bank_rad(tq), ref(tq), rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(c.rate("bank_rad", tq), ref(tq, 1), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(c.bank_rad(np.array(T)), MU, atol=1e-14)
    # it differs from linear between the nodes
    lin = ControlSchedule(T, CL, THR, bank_rad=MU)
    assert abs(c.bank_rad(1.0) - lin.bank_rad(1.0)) > 1e-3


def test_cubic_three_nodes_is_the_parabola():
    c = ControlSchedule([0.0, 1.0, 2.0], [0.0, 1.0, 4.0], [1, 1, 1], interpolation="cubic")
    tq = np.linspace(0, 2, 11)
    np.testing.assert_allclose(c.lift_coefficient(tq), tq**2, atol=1e-13)


def test_cubic_throttle_overshoot_is_clipped():
    c = ControlSchedule([0, 1, 2, 3], [0.3] * 4, [0.0, 1.0, 1.0, 0.0], interpolation="cubic")
    tq = np.linspace(0, 3, 301)
    v = c.throttle(tq)
    assert v.max() == 1.0 and v.min() >= 0.0
    raw = CubicSpline([0, 1, 2, 3], [0.0, 1.0, 1.0, 0.0])(tq)
    assert raw.max() > 1.0  # so the clip matters


def test_linear_rate_is_segment_slope():
    c = ControlSchedule(T, CL, THR, bank_rad=MU)
    np.testing.assert_allclose(c.rate("bank_rad", np.array([0.0, 1.0, 2.0, 5.5, 6.0])),
                               [0.5, 0.5, 2.0 / 3.0, -1.0, -1.0])


def test_single_node_is_constant():
    c = ControlSchedule([0.0], [0.4], [0.9], bank_rad=[0.5], interpolation="cubic")
    assert c.lift_coefficient(3.0) == 0.4
    np.testing.assert_array_equal(c.bank_rad(np.array([-1.0, 5.0])), [0.5, 0.5])
    assert c.rate("bank_rad", 1.0) == 0.0


def test_call_returns_all_controls():
    c = ControlSchedule(T, CL, THR, roll_rate_rps=MU)
    assert set(c(1.0)) == {"lift_coefficient", "throttle", "roll_rate_rps"}


@pytest.mark.parametrize(
    "kwargs, err, word",
    [
        (dict(t_s=[0, 1, 1], lift_coefficient=[0, 0, 0], throttle=[1, 1, 1]), InputError, "t_s"),
        (dict(t_s=[0, 2, 1], lift_coefficient=[0, 0, 0], throttle=[1, 1, 1]), InputError, "t_s"),
        (dict(t_s=[0, 1], lift_coefficient=[0, 0, 0], throttle=[1, 1]), ShapeError, "lift_coefficient"),
        (dict(t_s=[0, 1], lift_coefficient=[0, 0], throttle=[1, 1], bank_rad=[0]), ShapeError, "bank_rad"),
        (dict(t_s=[0, 1], lift_coefficient=[0, np.nan], throttle=[1, 1]), NonFiniteError, "lift_coefficient"),
        (dict(t_s=[0, 1], lift_coefficient=[0, 0], throttle=[1, 1.2]), InputError, "throttle"),
        (dict(t_s=[], lift_coefficient=[], throttle=[]), ShapeError, "t_s"),
        (dict(t_s=[0, 1], lift_coefficient=[0, 0], throttle=[1, 1], interpolation="spline"),
         UnknownNameError, "interpolation"),
    ],
)
def test_validation(kwargs, err, word):
    with pytest.raises(err, match=word):
        ControlSchedule(**kwargs)


def test_missing_history_raises():
    c = ControlSchedule(T, CL, THR, bank_rad=MU)
    with pytest.raises(InputError, match="roll_rate_rps"):
        c.roll_rate_rps(1.0)
    with pytest.raises(UnknownNameError):
        c.rate("alpha", 1.0)


def test_from_degrees():
    c = ControlSchedule.from_degrees([0, 1], [0.3, 0.3], [1, 1], bank_deg=[0.0, 180.0])
    assert c.bank_rad(1.0) == pytest.approx(np.pi)
    r = ControlSchedule.from_degrees([0, 1], [0.3, 0.3], [1, 1], roll_rate_dps=[90.0, 90.0], interpolation="cubic")
    assert r.roll_rate_rps(0.5) == pytest.approx(np.pi / 2) and r.interpolation == "cubic"
    with pytest.raises(NonFiniteError, match="bank_deg"):
        ControlSchedule.from_degrees([0, 1], [0.3, 0.3], [1, 1], bank_deg=[0.0, np.nan])


def test_scalar_fast_path_equals_the_array_path_exactly():
    rng = np.random.default_rng(11)
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.01, 1.0, 40))])
    s = ControlSchedule(t, rng.normal(size=41), rng.uniform(0, 1, 41), bank_rad=rng.normal(size=41),
                        roll_rate_rps=rng.normal(size=41))
    xs = np.concatenate([rng.uniform(-1.0, t[-1] + 1.0, 2000), t])
    for name in ("lift_coefficient", "throttle", "bank_rad", "roll_rate_rps"):
        f = getattr(s, name)
        np.testing.assert_array_equal([f(float(x)) for x in xs], f(xs))
        np.testing.assert_array_equal([s.rate(name, float(x)) for x in xs], s.rate(name, xs))

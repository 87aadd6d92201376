"""simulate_batch: rows bit-identical to single compiled runs; per-row status; keep modes; bad input."""

import dataclasses

import numpy as np
import pytest

from allattitude.errors import InputError, ShapeError, UnknownNameError
from allattitude.flight.aircraft import F4
from allattitude.flight.controls import ControlSchedule
from allattitude.flight.simulate import simulate, simulate_batch
from allattitude.flight.state import InitialState
from allattitude.maneuvers.library import get_maneuver
from allattitude.maneuvers.matrix import controls_for


@pytest.fixture(scope="module")
def loop():
    return get_maneuver("loop")


def _single(formulation, ac, init, ctl, dur, step, mass=None, tf=1.0, **kw):
    if mass is not None:
        init = dataclasses.replace(init, mass_kg=float(mass))
    return simulate(formulation, ac, init, ctl, dur, step, thrust_factor=tf, **kw)


@pytest.mark.parametrize("formulation", ["quaternion", "euler", "vertical_plane"])
def test_rows_are_bit_identical_to_single_runs(formulation, loop):
    ac = loop.aircraft()
    rng = np.random.default_rng(3)
    n = 6
    inits = [dataclasses.replace(loop.initial, speed_mps=float(v), h_m=float(h))
             for v, h in zip(rng.uniform(235, 255, n), rng.uniform(1000, 4000, n))]
    mass = rng.uniform(15000, 19000, n)
    tf = rng.uniform(0.8, 1.1, n)
    ctl = controls_for(loop, formulation)
    b = simulate_batch(formulation, ac, inits, ctl, 30.0, 0.02, keep="all", mass_kg=mass, thrust_factor=tf)
    assert len(b) == n
    for r in range(n):
        s = _single(formulation, ac, inits[r], ctl, 30.0, 0.02, mass=mass[r], tf=tf[r])
        k = int(b.valid[r].sum())
        assert s.status == b.status[r]
        assert len(s) == k
        np.testing.assert_array_equal(s.states, b.states[r, :k])
        np.testing.assert_array_equal(s.t_s, b.t_s[r, :k])
        np.testing.assert_array_equal(s.states[-1], b.final_states[r])
        assert s.t_s[-1] == b.final_t_s[r]
        if s.epsilon is not None:
            np.testing.assert_array_equal(s.epsilon, b.epsilon[r, :k])
        assert np.all(np.isnan(b.states[r, k:]))


def test_per_row_status_event_location_and_keep_modes():
    f4 = F4()
    # a climb and three dives of growing steepness: the dives reach the ground within 20 s
    inits = [InitialState(h_m=1500.0, speed_mps=180.0, flight_path_rad=-g) for g in (-0.3, 0.4, 0.6, 0.8)]
    ctl = ControlSchedule([0.0, 20.0], [0.05, 0.05], [0.6, 0.6], roll_rate_rps=[0.0, 0.0])
    b = simulate_batch("quaternion", f4, inits, ctl, 20.0, 0.05, keep="all", events=("ground",))
    assert list(b.status) == ["completed", "stopped", "stopped", "stopped"]
    assert list(b.reason[1:]) == ["ground"] * 3
    np.testing.assert_allclose(b.final("h_m")[1:], 0.0, atol=1e-6)
    assert np.all(np.diff(b.final_t_s[1:]) < 0.0)  # steeper dives land sooner
    for r in range(4):
        s = simulate("quaternion", f4, inits[r], ctl, 20.0, 0.05, events=("ground",))
        np.testing.assert_array_equal(s.states[-1], b.final_states[r])
        assert s.status == b.status[r]
    every5 = simulate_batch("quaternion", f4, inits, ctl, 20.0, 0.05, keep=5, events=("ground",))
    np.testing.assert_array_equal(every5.states[0, 1], b.states[0, 5])
    np.testing.assert_array_equal(every5.final_states, b.final_states)
    final = simulate_batch("quaternion", f4, inits, ctl, 20.0, 0.05, keep="final", events=("ground",))
    assert final.states.shape[1] == 1
    np.testing.assert_array_equal(final.final_states, b.final_states)


def test_start_beyond_an_event_is_a_row_status():
    f4 = F4()
    inits = [InitialState(h_m=3000.0, speed_mps=220.0, flight_path_rad=g) for g in (0.0, 1.5707)]
    ctl = ControlSchedule([0.0, 5.0], [0.1, 0.1], [1.0, 1.0], bank_rad=[0.0, 0.0])
    b = simulate_batch("euler", f4, inits, ctl, 5.0, 0.02)
    assert list(b.status) == ["completed", "failed"]
    assert b.reason[1] == "singularity (at start)"


def test_bad_batch_input():
    f4 = F4()
    m = get_maneuver("loop")
    with pytest.raises(UnknownNameError, match="batch formulation"):
        simulate_batch("two_system", f4, m.initial, m.controls, 1.0, 0.02)
    with pytest.raises(ShapeError, match="mass_kg"):
        simulate_batch("quaternion", f4, [m.initial] * 3, m.controls, 1.0, 0.02, mass_kg=[1.0, 2.0])
    with pytest.raises(InputError, match="thrust_factor"):
        simulate_batch("quaternion", f4, m.initial, m.controls, 1.0, 0.02, thrust_factor=[-1.0])
    with pytest.raises(InputError, match="keep"):
        simulate_batch("quaternion", f4, m.initial, m.controls, 1.0, 0.02, keep="some")
    other = ControlSchedule([0.0, 1.0, 2.0], [0.1, 0.1, 0.1], [1.0, 1.0, 1.0], roll_rate_rps=[0.0, 0.0, 0.0])
    with pytest.raises(InputError, match="same nodes"):
        simulate_batch("quaternion", f4, m.initial, [m.controls, other], 1.0, 0.02)

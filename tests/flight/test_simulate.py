"""simulate(): drivers, events, statuses, output (CSV/summary), input errors."""

import csv
import json

import numpy as np
import pytest

from allattitude.errors import InputError, StepSizeError, UnknownNameError
from flight_standin import StandInAircraft, StandInInitial, StandInLimits, StandInSchedule
from allattitude.flight.simulate import CSV_COLUMNS, list_formulations, simulate

AC = StandInAircraft()


def sched(cl=0.3, thr=0.8, bank=0.0, p=0.0, t_end=30.0):
    return StandInSchedule([0.0, t_end], [cl, cl], [thr, thr], bank_rad=[bank, bank], roll_rate_rps=[p, p])


def test_formulation_list_contains_the_first_two():
    names = list_formulations()
    assert "euler" in names and "quaternion" in names


def test_completed_run_states_reason():
    tr = simulate("quaternion", AC, StandInInitial(), sched(), 10.0, 0.05)
    assert tr.status == "completed"
    assert "duration" in tr.reason
    assert tr.t_s[-1] == pytest.approx(10.0)
    assert np.allclose(np.diff(tr.t_s), 0.05)


def test_ground_contact_stops_and_is_located():
    ini = StandInInitial(h_m=500.0, flight_path_rad=-0.5)
    res = []
    for step in (0.1, 0.01):
        tr = simulate("euler", AC, ini, sched(cl=0.0, thr=0.0), 30.0, step)
        assert tr.status == "stopped" and tr.events[-1].kind == "ground"
        assert abs(tr.h_m[-1]) < 1e-6
        res.append(tr.t_end_s)
    assert abs(res[0] - res[1]) < 1e-6  # RK4 + root location: step-independent to 1e-6 s


def test_limit_events_stop_the_run():
    lim = StandInLimits(load_factor_max=2.0)
    ac = StandInAircraft(limits=lim)
    sch = StandInSchedule([0.0, 5.0], [0.2, 1.2], [1.0, 1.0], bank_rad=[0, 0], roll_rate_rps=[0, 0])
    tr = simulate("quaternion", ac, StandInInitial(), sch, 5.0, 0.01)
    assert tr.status == "stopped" and tr.events[-1].kind == "load_factor"
    assert tr.extras["load_factor"][-1] == pytest.approx(2.0, abs=1e-6)
    # cl_max exceeded by the schedule, speed_min reached in a zero-thrust climb
    sch2 = StandInSchedule([0.0, 5.0], [0.2, 2.0], [1.0, 1.0], bank_rad=[0, 0], roll_rate_rps=[0, 0])
    tr2 = simulate("euler", StandInAircraft(), StandInInitial(), sch2, 5.0, 0.01, events=("lift_coefficient",))
    assert tr2.events[-1].kind == "lift_coefficient"
    assert tr2.extras["lift_coefficient"][-1] == pytest.approx(1.6, abs=1e-6)
    tr3 = simulate("quaternion", AC, StandInInitial(flight_path_rad=1.2, speed_mps=60), sched(cl=0.1, thr=0), 60,
                   0.02)
    assert tr3.events[-1].kind == "speed_min" and tr3.speed_mps[-1] == pytest.approx(40.0, abs=1e-6)


def test_adaptive_agrees_with_fixed_step():
    ini = StandInInitial()
    s = sched(cl=0.5, thr=1.0, p=0.05)
    a = simulate("quaternion", AC, ini, s, 20.0, 0.1, adaptive=True, integrator="dop853", rtol=1e-11, atol=1e-9)
    f = simulate("quaternion", AC, ini, s, 20.0, 0.01)
    assert a.status == f.status == "completed"
    for k in ("x_m", "y_m", "h_m"):
        assert getattr(a, k)[-1] == pytest.approx(getattr(f, k)[-1], abs=1e-3)
    assert a.t_s[-1] == pytest.approx(20.0)


def test_csv_and_summary(tmp_path):
    tr = simulate("quaternion", AC, StandInInitial(), sched(p=0.1), 2.0, 0.1)
    path = tmp_path / "t.csv"
    tr.to_csv(path)
    with open(path) as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0][: len(CSV_COLUMNS)]) == CSV_COLUMNS
    assert len(rows) == len(tr) + 1
    assert float(rows[-1][0]) == pytest.approx(2.0)
    s = tr.summary()
    json.dumps(s)
    assert s["formulation"] == "quaternion" and s["status"] == "completed"
    assert s["epsilon_max_abs"] is not None and s["epsilon_max_abs"] < 1e-12
    assert set(("x_m", "h_m", "heading_rad", "q0")) <= set(s["final"])
    e = simulate("euler", AC, StandInInitial(), sched(), 1.0, 0.1).summary()
    assert e["epsilon_max_abs"] is None


def test_input_errors():
    with pytest.raises(UnknownNameError):
        simulate("nope", AC, StandInInitial(), sched(), 1.0, 0.1)
    with pytest.raises(StepSizeError):
        simulate("euler", AC, StandInInitial(), sched(), 1.0, 0.0)
    with pytest.raises(StepSizeError):
        simulate("euler", AC, StandInInitial(), sched(), -1.0, 0.1)
    with pytest.raises(InputError):
        simulate("euler", AC, StandInInitial(), sched(), 1.0, 0.1, no_such_option=1)
    with pytest.raises(UnknownNameError):
        simulate("euler", AC, StandInInitial(), sched(), 1.0, 0.1, integrator="magic")
    with pytest.raises(InputError):
        simulate("euler", AC, StandInInitial(speed_mps=-3), sched(), 1.0, 0.1)
    only_bank = StandInSchedule([0, 1], [0.3, 0.3], [1, 1], bank_rad=[0, 0])
    with pytest.raises(InputError, match="roll-rate"):
        simulate("quaternion", AC, StandInInitial(), only_bank, 1.0, 0.1)
    only_p = StandInSchedule([0, 1], [0.3, 0.3], [1, 1], roll_rate_rps=[0, 0])
    with pytest.raises(InputError, match="bank"):
        simulate("euler", AC, StandInInitial(), only_p, 1.0, 0.1)


class _Ceiling(StandInAircraft):
    def forces(self, h_m, speed_mps, lift_coefficient, throttle):
        if np.any(np.asarray(h_m) > 3100.0):
            raise InputError(f"h_m: {float(np.max(h_m)):.1f} m above the model's range")
        return super().forces(h_m, speed_mps, lift_coefficient, throttle)


def test_force_model_error_fails_the_run_with_its_message():
    tr = simulate("quaternion", _Ceiling(), StandInInitial(flight_path_rad=0.3), sched(), 30.0, 0.05)
    assert tr.status == "failed"
    assert tr.events[-1].kind == "integration_failure"
    assert "above the model's range" in tr.reason
    assert tr.h_m[-1] <= 3100.0
    assert not [e for e in tr.events if e.kind == "ground"]


@pytest.mark.parametrize("name, tol", [("quaternion", 1e-3), ("regularized", 1e-2), ("two_system", 1e-2),
                                       ("inertial", 1e-2)])
def test_adaptive_driver_flies_the_loop(name, tol):
    """Adaptive (DOP853) through the vertical (inertial: event at cos(gamma) = 1e-3, then step reduction)."""
    loop = StandInSchedule([0.0, 60.0], [1.2, 1.2], [1.0, 1.0], bank_rad=[0.0, 0.0], roll_rate_rps=[0.0, 0.0])
    ref = simulate("quaternion", AC, StandInInitial(), loop, 20.0, 0.005)
    tr = simulate(name, AC, StandInInitial(), loop, 20.0, 0.05, adaptive=True, integrator="dop853")
    assert tr.status == "completed" and tr.t_s[-1] == pytest.approx(20.0)
    assert abs(tr.x_m[-1] - ref.x_m[-1]) < tol and abs(tr.h_m[-1] - ref.h_m[-1]) < tol
    if name != "quaternion":
        assert [e.kind for e in tr.events].count("vertical_crossing") == 2


@pytest.mark.parametrize("name", ["euler", "regularized", "inertial", "two_system"])
def test_formulations_that_cannot_start_at_the_vertical_say_so(name):
    from allattitude.errors import SingularityError

    with pytest.raises(SingularityError):
        simulate(name, AC, StandInInitial(flight_path_rad=np.pi / 2), sched(), 1.0, 0.01)


@pytest.mark.parametrize("name", ["two_system_phi", "two_system_rpy", "quaternion", "vertical_plane"])
def test_formulations_that_can_start_at_the_vertical(name):
    tr = simulate(name, AC, StandInInitial(flight_path_rad=np.pi / 2), sched(cl=0.0), 3.0, 0.01)
    assert tr.status == "completed"
    assert tr.h_m[-1] > tr.h_m[0] + 100.0


@pytest.mark.parametrize("kw, name", [
    ({"thrust_sideslip_rad": float("nan")}, "thrust_sideslip_rad"),
    ({"gravity_mps2": float("nan")}, "gravity_mps2"),
    ({"gravity_mps2": -9.8}, "gravity_mps2"),
    ({"t0_s": float("nan")}, "t0_s"),
    ({"t0_s": float("inf")}, "t0_s"),
    ({"adaptive": True, "rtol": float("nan")}, "rtol"),
    ({"adaptive": True, "atol": -1.0}, "atol"),
    ({"max_steps": float("nan")}, "max_steps"),
    ({"max_steps": 0}, "max_steps"),
])
def test_non_finite_or_impossible_run_arguments_are_input_errors(kw, name):
    # before: NaN gravity or t0 "stopped: load factor limit exceeded (at start)", NaN sideslip "failed:
    # state became non-finite", NaN rtol ground through 960000 evaluations, atol < 0 / max_steps NaN
    # leaked SciPy's / int()'s ValueError
    with pytest.raises(InputError, match=name):
        simulate("quaternion", AC, StandInInitial(), sched(), 2.0, 0.01, **kw)


def test_initial_state_outside_the_force_model_is_an_input_error_not_a_limit_stop():
    from allattitude.flight.aircraft import get_aircraft

    # 90 km is above the standard atmosphere: before, the run "stopped: load factor limit exceeded (at start)"
    with pytest.raises(InputError, match="h_m"):
        simulate("quaternion", get_aircraft("f4"), StandInInitial(h_m=90_000.0), sched(), 2.0, 0.01)


@pytest.mark.parametrize("name", ["euler", "regularized"])
def test_chi_gamma_mu_formulations_refuse_flight_path_beyond_90_deg(name):
    # gamma0 = 2 rad is the attitude (chi + 180, 180 deg - gamma, mu + 180); regularized flew it with
    # dt/dtau = cos(gamma) < 0, i.e. backwards in time ("failed at t = -3.9 s")
    with pytest.raises(InputError, match="flight_path_rad"):
        simulate(name, AC, StandInInitial(flight_path_rad=2.0), sched(), 2.0, 0.01)


def test_a_single_event_name_is_not_split_into_letters():
    # events="ground" used to fail with "unknown event 'g'"
    tr = simulate("euler", AC, StandInInitial(h_m=200.0, flight_path_rad=-0.5), sched(cl=0.0, thr=0.0), 30.0, 0.05,
                  events="ground")
    assert tr.status == "stopped" and tr.events[-1].kind == "ground"

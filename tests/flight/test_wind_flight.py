"""Flying in wind (issue 21): uniform wind against still air, shear and gusts against an independent truth.

* Uniform wind, every formulation (the still-air cases of ``still_air_cases.py``, compiled and Python
  paths): the air-relative columns (speed, angles, quaternion, mass, every state but x/y/h) equal
  the still-air run's bit for bit, and the positions differ by W (t - t0) to rounding.
* Shear (power, log, table) and a gust: each formulation against ``wind_truth.fly_truth``, a
  solve_ivp of the inertial velocity with the frames built independently (bank control: euler,
  regularized, inertial, two_system through set 2, vertical_plane; roll rate: quaternion).
"""

import math

import numpy as np
import pytest

import still_air_cases as S
from allattitude.air import DiscreteGust, LogShear, PowerLawShear, TabulatedWind, UniformWind
from allattitude.errors import InputError
from allattitude.flight.aircraft import get_aircraft
from allattitude.flight.controls import ControlSchedule
from allattitude.flight.simulate import simulate, simulate_batch
from allattitude.flight.state import InitialState
from wind_truth import fly_truth, truth_airspeed

F4 = get_aircraft("f4")
UNIFORM = UniformWind(speed_mps=25.0, from_rad=math.radians(230.0))
W_UNIFORM = np.array([float(c) for c in UNIFORM.evaluate(0.0, 0.0, 0.0, 0.0)[0]])
AIR_COLUMNS = ("t_s", "speed_mps", "heading_rad", "flight_path_rad", "bank_rad", "q0", "q1", "q2", "q3", "mass_kg",
               "epsilon", "lift_coefficient", "throttle", "load_factor")
FIXED = [c for c in S.cases() if not c[4].get("adaptive")]


@pytest.mark.parametrize("case", FIXED, ids=[c[0] for c in FIXED])
def test_uniform_wind_is_still_air_carried_along(case):
    name, f, ini, ctl, kw = case
    still = S.fly(name, f, ini, ctl, kw)
    windy = S.fly(name, f, ini, ctl, kw, wind=UNIFORM)
    assert windy.status == still.status and len(windy) == len(still)
    a, b = still.columns(), windy.columns()
    for col in AIR_COLUMNS:
        np.testing.assert_array_equal(b[col], a[col], err_msg=col)
    pos = [still.state_names.index(k) for k in ("x_m", "y_m", "h_m")]
    rest = [i for i in range(still.states.shape[1]) if i not in pos]
    np.testing.assert_array_equal(windy.states[:, rest], still.states[:, rest])
    t = still.t_s - still.t_s[0]
    shift = np.c_[b["x_m"] - a["x_m"], b["y_m"] - a["y_m"], b["h_m"] - a["h_m"]]
    expected = np.c_[W_UNIFORM[0] * t, W_UNIFORM[1] * t, 0.0 * t]
    # rounding only: the positions are sums of ~10^3 steps of a few hundred metres (measured <= 3e-12 m)
    assert np.max(np.abs(shift - expected)) < 1e-10
    np.testing.assert_allclose(b["wind_n_mps"], W_UNIFORM[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(b["wind_e_mps"], W_UNIFORM[1], rtol=0, atol=1e-12)
    assert windy.settings["wind"] == "uniform"


def test_uniform_wind_adaptive_agrees_to_its_tolerance():
    """The adaptive driver's error norm sees the shifted positions, so its steps differ: not bit for bit.
    Both runs (rtol 1e-8) are within their integration error of a tight still-air reference (rtol 1e-12)
    carried along by W t (measured: airspeed 1.0e-5 m/s still, 1.0e-6 m/s windy; they differ by 1.1e-5)."""
    name, f, ini, ctl, kw = next(c for c in S.cases() if c[4].get("adaptive"))
    ref = S.fly(name, f, ini, ctl, dict(kw, rtol=1e-12, atol=1e-12))
    t = ref.t_s - ref.t_s[0]
    for wind in (None, UNIFORM):
        tr = S.fly(name, f, ini, ctl, kw, wind=wind)
        np.testing.assert_array_equal(tr.t_s, ref.t_s)
        assert np.max(np.abs(tr.speed_mps - ref.speed_mps)) < 5e-5
        w = W_UNIFORM if wind is not None else 0.0 * W_UNIFORM
        assert np.max(np.abs(np.c_[tr.x_m - ref.x_m - w[0] * t, tr.y_m - ref.y_m - w[1] * t])) < 2e-3


# ---------------------------------------------------------------------------------------------------------
# shear and gust against the independent integration

SHEARS = {
    "power": PowerLawShear(speed_mps=15.0, from_rad=math.radians(250.0), reference_h_m=10.0, exponent=0.2),
    "log": LogShear(speed_mps=12.0, from_rad=math.radians(200.0), reference_h_m=10.0, roughness_m=0.1),
    "table": TabulatedWind(h_m=(0.0, 400.0, 1200.0, 3000.0), speed_mps=(5.0, 25.0, 35.0, 10.0),
                           from_rad=tuple(math.radians(a) for a in (270.0, 240.0, 300.0, 330.0))),
    "gust": DiscreteGust(start_s=2.0, length_m=250.0, amplitude_mps=15.0, airspeed_mps=200.0, speed_mps=8.0,
                         from_rad=math.radians(60.0), up_rad=math.radians(30.0), shape="pulse"),
}
CLIMB = InitialState(x_m=0.0, y_m=0.0, h_m=300.0, speed_mps=200.0, heading_rad=0.4, flight_path_rad=0.35,
                     bank_rad=0.3)
TURN = ControlSchedule([0.0, 3.0, 8.0], [0.25, 0.4, 0.3], [1.0, 1.0, 1.0], bank_rad=[0.3, 0.9, 0.5])
# two_system starts in set 2 (|gamma| > 60 deg) and stays there
STEEP = InitialState(x_m=0.0, y_m=0.0, h_m=300.0, speed_mps=220.0, heading_rad=0.4, flight_path_rad=1.25,
                     bank_rad=0.2)
PUSH = ControlSchedule([0.0, 8.0], [0.05, 0.1], [1.0, 1.0], bank_rad=[0.2, 0.4])
ROLL = ControlSchedule([0.0, 1.0, 1.2, 4.0, 4.2, 8.0], [0.3] * 6, [1.0] * 6,
                       roll_rate_rps=[0.0, 0.0, 0.8, 0.8, 0.0, 0.0])


def _compare(tr, sol, wind):
    Y = sol.sol(tr.t_s)
    pos = np.max(np.abs(np.c_[tr.x_m - Y[0], tr.y_m - Y[1], tr.h_m + Y[2]]))
    speed = np.max(np.abs(tr.speed_mps - truth_airspeed(wind, tr.t_s, Y)))
    return pos, speed


#: rk4 at 0.01 s against DOP853 at rtol 1e-11 over 8 s (~1.7 km), measured: position <= 3.5e-5 m and airspeed
#: <= 2.2e-6 m/s (the table's PCHIP, whose second derivative jumps at the nodes; the rest <= 3.7e-6 m; still
#: air 1.0e-7 m); regularized <= 2.4e-4 m and 3.3e-5 m/s (its tau grid misses the control and gust corners:
#: still air 2.7e-5 m).  Bounds about 10x those; a wrong wind term is off by metres.
POS_TOL, SPEED_TOL = 4e-4, 3e-5
REG_POS_TOL, REG_SPEED_TOL = 3e-3, 4e-4


@pytest.mark.parametrize("wind", list(SHEARS))
@pytest.mark.parametrize("formulation", ["euler", "regularized", "inertial", "two_system", "two_system_phi",
                                         "two_system_rpy"])
def test_shear_and_gust_against_the_inertial_truth(formulation, wind):
    model = SHEARS[wind]
    tr = simulate(formulation, F4, CLIMB, TURN, 8.0, 0.01, wind=model)
    assert tr.status == "completed" and np.degrees(tr.flight_path_rad.max()) < 59.0  # set 1 throughout
    pos, speed = _compare(tr, fly_truth(F4, CLIMB, TURN, model, 8.0), model)
    reg = formulation == "regularized"
    assert pos < (REG_POS_TOL if reg else POS_TOL) and speed < (REG_SPEED_TOL if reg else SPEED_TOL), (pos, speed)
    if reg:
        assert tr.t_s[-1] == pytest.approx(8.0, abs=1e-9)


@pytest.mark.parametrize("wind", list(SHEARS))
def test_two_system_set2_against_the_inertial_truth(wind):
    model = SHEARS[wind]
    tr = simulate("two_system", F4, STEEP, PUSH, 8.0, 0.01, wind=model)
    assert tr.status == "completed" and np.all(tr.extras["set_index"] == 2.0)  # set 2 throughout
    pos, speed = _compare(tr, fly_truth(F4, STEEP, PUSH, model, 8.0), model)
    assert pos < POS_TOL and speed < SPEED_TOL, (pos, speed)


@pytest.mark.parametrize("wind", list(SHEARS))
def test_quaternion_against_the_inertial_truth(wind):
    model = SHEARS[wind]
    ini = InitialState(x_m=0.0, y_m=0.0, h_m=300.0, speed_mps=200.0, heading_rad=0.4, flight_path_rad=0.35,
                       bank_rad=0.3)
    tr = simulate("quaternion", F4, ini, ROLL, 8.0, 0.01, wind=model)
    assert tr.status == "completed"
    pos, speed = _compare(tr, fly_truth(F4, ini, ROLL, model, 8.0, roll_rate=True), model)
    assert pos < POS_TOL and speed < SPEED_TOL, (pos, speed)


@pytest.mark.parametrize("wind", ["power", "gust"])
def test_vertical_plane_in_plane_wind_against_the_truth(wind):
    heading = 0.4
    model = (PowerLawShear(15.0, heading + math.pi, 10.0, 0.2) if wind == "power" else
             DiscreteGust(2.0, 250.0, 15.0, 200.0, speed_mps=8.0, from_rad=heading, up_rad=math.radians(30.0)))
    ini = InitialState(x_m=0.0, y_m=0.0, h_m=300.0, speed_mps=200.0, heading_rad=heading, flight_path_rad=0.35)
    ctl = ControlSchedule([0.0, 8.0], [0.4, 0.5], [1.0, 1.0], bank_rad=[0.0, 0.0])
    tr = simulate("vertical_plane", F4, ini, ctl, 8.0, 0.01, wind=model)
    assert tr.status == "completed"
    pos, speed = _compare(tr, fly_truth(F4, ini, ctl, model, 8.0), model)
    assert pos < POS_TOL and speed < SPEED_TOL, (pos, speed)


def test_python_path_and_batch_equal_the_compiled_kernel_in_wind():
    model = SHEARS["table"]
    a = simulate("euler", F4, CLIMB, TURN, 8.0, 0.01, wind=model)
    b = simulate("euler", F4, CLIMB, TURN, 8.0, 0.01, wind=model, backend="python")
    assert a.settings["backend"] == "compiled" and b.settings["backend"] == "python"
    np.testing.assert_array_equal(a.states, b.states)
    batch = simulate_batch("euler", F4, [CLIMB, CLIMB], TURN, 8.0, 0.01, keep="all", wind=model)
    np.testing.assert_array_equal(batch.states[0, :len(a)], a.states)
    np.testing.assert_array_equal(batch.final_states[1], a.states[-1])


def test_wind_columns_and_ground_speed():
    model = SHEARS["gust"]
    tr = simulate("euler", F4, CLIMB, TURN, 8.0, 0.01, wind=model)
    c = tr.columns()
    w = np.array([[float(v) for v in model.evaluate(x, y, h, t)[0]] for x, y, h, t in
                  zip(tr.x_m, tr.y_m, tr.h_m, tr.t_s)])
    np.testing.assert_allclose(np.c_[c["wind_n_mps"], c["wind_e_mps"], -c["wind_up_mps"]], w, rtol=0, atol=1e-12)
    assert np.max(c["wind_up_mps"]) > 3.0  # the gust blows 30 deg up
    v = np.gradient(np.c_[tr.x_m, tr.y_m, tr.h_m], tr.t_s, axis=0)
    np.testing.assert_allclose(c["ground_speed_mps"][1:-1], np.linalg.norm(v, axis=1)[1:-1], rtol=1e-4)


# ---------------------------------------------------------------------------------------------------------
# bad input

def test_bad_wind_inputs_raise_typed_errors():
    with pytest.raises(InputError, match="wind: expected a wind model"):
        simulate("euler", F4, CLIMB, TURN, 1.0, 0.01, wind={"model": "uniform"})
    with pytest.raises(InputError, match="UniformWind.speed_mps"):
        UniformWind(speed_mps=float("nan"))
    with pytest.raises(InputError, match="vertical_plane"):
        simulate("vertical_plane", F4, CLIMB, ControlSchedule([0.0, 1.0], [0.3, 0.3], [1.0, 1.0], bank_rad=[0.0, 0.0]),
                 1.0, 0.01, wind=PowerLawShear(10.0, CLIMB.heading_rad + 0.5, 10.0))
    with pytest.raises(InputError, match="vertical_plane"):
        simulate_batch("vertical_plane", F4, CLIMB, ControlSchedule([0.0, 1.0], [0.3, 0.3], [1.0, 1.0],
                                                                    bank_rad=[0.0, 0.0]),
                       1.0, 0.01, wind=SHEARS["table"])
    # a uniform crosswind only carries the plane along: flown
    tr = simulate("vertical_plane", F4, CLIMB, ControlSchedule([0.0, 1.0], [0.3, 0.3], [1.0, 1.0],
                                                               bank_rad=[0.0, 0.0]), 1.0, 0.01, wind=UNIFORM)
    assert tr.status == "completed"


# ---------------------------------------------------------------------------------------------------------
# scenario files

SCENARIO = """
aircraft = "f4"
[initial]
h_m = 1000.0
speed_mps = 210.0
heading_deg = 30.0
flight_path_deg = 5.0
[controls]
t_s = [0.0, 6.0]
lift_coefficient = [0.2, 0.2]
throttle = [1.0, 1.0]
bank_deg = [20.0, 20.0]
[run]
formulation = "euler"
duration_s = 6.0
step_s = 0.02
"""


def test_scenario_wind_table_is_flown(tmp_path):
    from allattitude.errors import ConfigError
    from allattitude.flight.scenario import load_scenario_text
    from allattitude.maneuvers.fly import fly_scenario

    text = SCENARIO + '[wind]\nmodel = "gust"\nstart_s = 1.0\nlength_m = 210.0\namplitude_mps = 10.0\nup_deg = 90.0\n'
    sc = load_scenario_text(text, "s.toml")
    assert sc.wind.name == "gust" and sc.wind.airspeed_mps == 210.0 and sc.wind.rise_s == pytest.approx(1.0)
    tr = simulate(**sc.simulate_kwargs())
    assert tr.settings["wind"] == "gust" and np.max(tr.extras["wind_up_mps"]) == pytest.approx(10.0)
    f = tmp_path / "s.toml"
    f.write_text(text, encoding="utf-8")
    flown = fly_scenario(f, None)
    np.testing.assert_array_equal(flown.trajectory.states, tr.states)
    assert load_scenario_text(SCENARIO + '[wind]\nmodel = "none"\n').wind is None
    with pytest.raises(ConfigError, match=r"s.toml: wind.speed_mps"):
        load_scenario_text(SCENARIO + '[wind]\nmodel = "uniform"\nspeed_mps = -1.0\n', "s.toml")
    with pytest.raises(ConfigError, match=r"wind.colour"):
        load_scenario_text(SCENARIO + '[wind]\nmodel = "uniform"\nspeed_mps = 1.0\ncolour = 3\n', "s.toml")
    with pytest.raises(ConfigError, match=r"s.toml: wind"):
        load_scenario_text(SCENARIO.replace("[initial]", 'wind = "strong"\n[initial]'), "s.toml")


@pytest.mark.parametrize("formulation", ["quaternion", "euler"])
def test_implied_rates_include_the_wind(formulation):
    """The recorded implied bank rate (roll-rate control) / roll rate (bank control) carry the wind's turn of
    the wind axes: against the flown bank's own slope (quaternion; measured 6.6e-6 rad/s) and the bank ->
    roll-rate round trip (euler, flown again as a quaternion: as close as the same round trip in still air,
    0.33 m against 0.32 m, the linear interpolation of the rate between samples)."""
    model = SHEARS["table"]
    if formulation == "quaternion":
        tr = simulate("quaternion", F4, CLIMB, ROLL, 8.0, 0.01, wind=model)
        slope = np.gradient(np.unwrap(tr.bank_rad), tr.t_s)
        rate = tr.extras["implied_bank_rate_rps"]
        inner = (tr.t_s > 0.2) & (tr.t_s < 7.8) & (np.abs(tr.t_s - 1.1) > 0.2) & (np.abs(tr.t_s - 4.1) > 0.2)
        assert np.max(np.abs(slope - rate)[inner]) < 1e-4
        return

    def round_trip(wind):
        tr = simulate("euler", F4, CLIMB, TURN, 8.0, 0.01, wind=wind)
        ctl = ControlSchedule(tr.t_s, tr.extras["lift_coefficient"], tr.extras["throttle"],
                              roll_rate_rps=tr.extras["implied_roll_rate_rps"])
        q = simulate("quaternion", F4, CLIMB, ctl, 8.0, 0.01, wind=wind)
        return np.max(np.abs(np.c_[q.x_m - tr.x_m, q.y_m - tr.y_m, q.h_m - tr.h_m]))

    assert round_trip(model) < 1.5 * round_trip(None)


def test_dispersion_scenario_flies_its_wind():
    """``sweep dispersions`` takes the scenario's [wind]: a row with no dispersion is the single run in that wind."""
    from allattitude.sweep.dispersions import draw_inputs, fly_chunk, load_dispersion_scenario_text

    text = (SCENARIO + '[wind]\nmodel = "uniform"\nspeed_mps = 20.0\nfrom_deg = 90.0\n'
            + '[dispersions]\nmass_kg = { dist = "normal", sigma = 1e-300 }\n')
    ds = load_dispersion_scenario_text(text, "d.toml")
    cols = fly_chunk(ds, 0, draw_inputs(ds, 2, seed=1))
    single = simulate(**ds.scenario.simulate_kwargs())
    assert cols["final_y_m"][0] == pytest.approx(single.y_m[-1], abs=1e-6)
    still = simulate(**{**ds.scenario.simulate_kwargs(), "wind": None})
    assert single.y_m[-1] == pytest.approx(still.y_m[-1] - 20.0 * 6.0, abs=1e-6)

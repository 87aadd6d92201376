"""Dryden turbulence in simulate: the spectra and sigma of a long seeded simulated run's wind columns
(Welch, over the distance flown) against the model, seeds and runtimes, the wind added to the base
wind, and bad input (docs/air.md, Flying in turbulence)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.signal import welch

from allattitude.air import DrydenTurbulence, UniformWind
from allattitude.air.turbulence import DrydenParameters, dryden_psd
from allattitude.errors import InputError
from allattitude.flight.aircraft import get_aircraft
from allattitude.flight.controls import ControlSchedule
from allattitude.flight.simulate import simulate
from allattitude.flight.state import InitialState
from allattitude.flight.turbulence import path_of

F4 = get_aircraft("f4")
START = InitialState(x_m=0.0, y_m=0.0, h_m=1000.0, speed_mps=200.0, heading_rad=0.3, flight_path_rad=0.0)
TURN = ControlSchedule([0.0, 6.0], [0.3, 0.3], [1.0, 1.0], bank_rad=[0.5, 0.5])
MODERATE = DrydenTurbulence(intensity="moderate", seed=3)
COLS = ("wind_n_mps", "wind_e_mps", "wind_up_mps")

# the long run: straight flight at about 200 m/s (no gravity, no lift: no phugoid to leave the
# atmosphere) through a field of L = 50 m for 5000 s = about 20 000 L, 4 m per step (L / 12.5)
SIGMA, SCALE, STEP_S, DURATION_S = 1.5, 50.0, 0.02, 5000.0


def uvw(traj):
    """The wind columns in the path axes (u along the heading, v to its right, w down)."""
    chi = traj.heading_rad
    wn, we, wd = traj.extras["wind_n_mps"], traj.extras["wind_e_mps"], -traj.extras["wind_up_mps"]
    return np.column_stack([wn * np.cos(chi) + we * np.sin(chi), -wn * np.sin(chi) + we * np.cos(chi), wd])


@pytest.fixture(scope="module")
def long_run():
    start = InitialState(x_m=0.0, y_m=0.0, h_m=5000.0, speed_mps=200.0, heading_rad=0.0, flight_path_rad=0.0)
    coast = ControlSchedule([0.0, 1.0], [0.0, 0.0], [0.105, 0.105], bank_rad=[0.0, 0.0])
    traj = simulate("euler", F4, start, coast, DURATION_S, STEP_S, gravity_mps2=0.0, events=(),
                    turbulence=DrydenTurbulence(sigma_mps=SIGMA, scale_m=SCALE, seed=2026), turbulence_passes=1)
    assert traj.status == "completed"
    _, s, _ = path_of(traj.t_s, traj.speed_mps, traj.heading_rad, float(traj.t_s[-1]))
    ds = 4.0
    grid = np.arange(0.0, s[-1], ds)
    cols = uvw(traj)
    return ds, np.column_stack([np.interp(grid, s, cols[:, k]) for k in range(3)])


def test_simulated_spectra_match_the_model(long_run):
    """Welch (8192-sample Hann segments of 4 m, ~60 averages) of the wind columns over the distance
    flown, against Phi(Omega), averaged over log bands (5 a decade) of 0.25 <= Omega L <= 10.  Below
    0.25 / L a run of 20 000 L scatters by 10-20 % (measured on seeds 7 and 2026; the stream alone is
    checked down to 0.1 / L on 10^5 L in tests/air/test_turbulence.py).  Measured: worst band 8.4 %
    (seed 2026; sigma -2.0 to -2.8 %), the high end -1 to -9 % from sampling at the 4 m
    step (L / 12.5)."""
    ds, x = long_run
    f, pxx = welch(x, fs=1.0 / ds, nperseg=8192, axis=0)
    omega = 2.0 * np.pi * f
    model = dryden_psd(DrydenParameters(SIGMA, SIGMA, SIGMA, SCALE, SCALE, SCALE), omega)
    edges = np.logspace(math.log10(0.25), 1.0, 9) / SCALE
    worst = 0.0
    for k in range(3):
        est = pxx[:, k] / (2.0 * np.pi)  # per (rad/m)
        for lo, hi in zip(edges[:-1], edges[1:]):
            sel = (omega >= lo) & (omega < hi)
            ratio = est[sel].mean() / model[k, sel].mean()
            worst = max(worst, abs(ratio - 1.0))
            assert abs(ratio - 1.0) < 0.10, (k, lo * SCALE, ratio)
    print(f'worst band {worst:.4f}')
    assert worst > 0.0


def test_simulated_sigma_within_five_percent(long_run):
    _, x = long_run
    rel = x.std(axis=0) / SIGMA - 1.0
    print('sigma', rel)
    assert np.all(np.abs(rel) < 0.05), rel


def test_same_seed_same_series_on_both_runtimes_other_seeds_and_rows_differ():
    a = simulate("euler", F4, START, TURN, 6.0, 0.01, turbulence=MODERATE, turbulence_passes=2)
    b = simulate("euler", F4, START, TURN, 6.0, 0.01, turbulence=MODERATE, turbulence_passes=2, backend="python")
    assert a.settings["backend"] == "compiled" and b.settings["backend"] == "python"
    for k in COLS + ("ground_speed_mps",):
        assert np.array_equal(a.extras[k], b.extras[k])
    assert np.array_equal(a.x_m, b.x_m) and np.array_equal(a.speed_mps, b.speed_mps)
    again = simulate("euler", F4, START, TURN, 6.0, 0.01, turbulence=MODERATE, turbulence_passes=2)
    assert np.array_equal(again.extras["wind_n_mps"], a.extras["wind_n_mps"])
    other = simulate("euler", F4, START, TURN, 6.0, 0.01, turbulence=DrydenTurbulence(intensity="moderate", seed=4),
                     turbulence_passes=2)
    row1 = simulate("euler", F4, START, TURN, 6.0, 0.01, turbulence=MODERATE, turbulence_passes=2, turbulence_row=1)
    for c in (other, row1):
        assert np.max(np.abs(c.extras["wind_n_mps"] - a.extras["wind_n_mps"])) > 0.1
    rec = a.settings["turbulence"]
    assert rec["seed"] == 3 and rec["passes"] == 2 and rec["intensity"] == "moderate"
    assert "wind" not in a.settings  # no base wind


def test_passes_converge_and_the_approximation_is_reported():
    """path_change_mps: the series' largest change when resampled along the flown path.  Measured in
    this 6 s turn: it falls by more than 10x a pass."""
    change = [simulate("euler", F4, START, TURN, 6.0, 0.01, turbulence=MODERATE, turbulence_passes=p)
              .settings["turbulence"]["path_change_mps"] for p in (1, 2, 3)]
    assert change[0] > 10.0 * change[1] > 100.0 * change[2] > 0.0


def test_turbulence_adds_to_a_uniform_wind():
    """A uniform wind leaves the air-relative path as it is, so the same field is sampled: the wind
    columns are the wind plus the still-air run's turbulence."""
    w = UniformWind(20.0, math.radians(90.0))
    still = simulate("quaternion", F4, START, ControlSchedule([0.0, 6.0], [0.3, 0.3], [1.0, 1.0],
                                                             roll_rate_rps=[0.1, 0.1]), 6.0, 0.01,
                     turbulence=MODERATE)
    windy = simulate("quaternion", F4, START, ControlSchedule([0.0, 6.0], [0.3, 0.3], [1.0, 1.0],
                                                             roll_rate_rps=[0.1, 0.1]), 6.0, 0.01,
                     turbulence=MODERATE, wind=w)
    assert windy.settings["wind"] == "uniform"
    assert np.allclose(windy.extras["wind_e_mps"], still.extras["wind_e_mps"] - 20.0, atol=1e-9)
    assert np.allclose(windy.extras["wind_n_mps"], still.extras["wind_n_mps"], atol=1e-9)
    assert np.allclose(windy.speed_mps, still.speed_mps, atol=1e-9)
    assert np.std(still.extras["wind_up_mps"]) > 0.3


def test_no_turbulence_is_the_run_without_it():
    a = simulate("euler", F4, START, TURN, 6.0, 0.01)
    b = simulate("euler", F4, START, TURN, 6.0, 0.01, turbulence=None)
    assert np.array_equal(a.x_m, b.x_m) and "turbulence" not in b.settings


@pytest.mark.parametrize("kw, text", [
    (dict(turbulence="moderate"), "turbulence: expected"),
    (dict(turbulence=MODERATE, turbulence_passes=0), "turbulence_passes"),
    (dict(turbulence=MODERATE, turbulence_row=-1), "turbulence_row"),
    (dict(turbulence=MODERATE, turbulence_start_m=-5.0), "turbulence_start_m"),
    (dict(turbulence=MODERATE, turbulence_start_m=float("nan")), "turbulence_start_m"),
])
def test_bad_input_raises_typed_errors(kw, text):
    with pytest.raises(InputError, match=text):
        simulate("euler", F4, START, TURN, 1.0, 0.01, **kw)


def test_vertical_plane_refuses_the_lateral_component():
    pull = ControlSchedule([0.0, 2.0], [0.3, 0.3], [1.0, 1.0], bank_rad=[0.0, 0.0])
    with pytest.raises(InputError, match="lateral gust"):
        simulate("vertical_plane", F4, START, pull, 2.0, 0.01, turbulence=MODERATE)


def test_batch_rows_are_independent_streams_equal_to_single_runs():
    """Row r of simulate_batch flies stream r: the same states as simulate(..., turbulence_row=r)
    (compiled), bit for bit; rows differ."""
    from allattitude.flight.simulate import simulate_batch

    ctl = ControlSchedule([0.0, 4.0], [0.3, 0.3], [1.0, 1.0], roll_rate_rps=[0.2, 0.2])
    batch = simulate_batch("quaternion", F4, START, ctl, 4.0, 0.01, keep="all", thrust_factor=[1.0, 1.0, 1.0],
                           turbulence=MODERATE)
    assert list(batch.status) == ["completed"] * 3
    assert batch.settings["turbulence"]["seed"] == 3
    for r in (0, 2):
        one = simulate("quaternion", F4, START, ctl, 4.0, 0.01, turbulence=MODERATE, turbulence_row=r)
        ok = batch.valid[r]
        assert np.array_equal(batch.states[r, ok, 0], one.x_m) and np.array_equal(batch.states[r, ok, 3], one.speed_mps)
    assert np.nanmax(np.abs(batch.states[0, :, 3] - batch.states[1, :, 3])) > 1e-3
    final = simulate_batch("quaternion", F4, START, ctl, 4.0, 0.01, thrust_factor=[1.0, 1.0, 1.0],
                           turbulence=MODERATE)
    assert np.array_equal(final.final_states, batch.final_states)


SCENARIO = """
aircraft = "f4"
[initial]
h_m = 1000.0
speed_mps = 210.0
heading_deg = 30.0
flight_path_deg = 5.0
[controls]
t_s = [0.0, 4.0]
lift_coefficient = [0.2, 0.2]
throttle = [1.0, 1.0]
bank_deg = [20.0, 20.0]
[run]
formulation = "euler"
duration_s = 4.0
step_s = 0.02
"""
TURB = '[turbulence]\nmodel = "dryden"\nintensity = "moderate"\nseed = 42\n'


def test_scenario_turbulence_table_is_flown_by_fly(tmp_path):
    from allattitude.errors import ConfigError
    from allattitude.flight.scenario import load_scenario_text
    from allattitude.maneuvers.fly import fly_scenario

    text = SCENARIO + '[wind]\nmodel = "uniform"\nspeed_mps = 10.0\n' + TURB
    sc = load_scenario_text(text, "s.toml")
    assert sc.turbulence == DrydenTurbulence(intensity="moderate", seed=42)
    tr = simulate(**sc.simulate_kwargs())
    assert tr.settings["turbulence"]["seed"] == 42 and tr.settings["wind"] == "uniform"
    assert np.std(tr.extras["wind_up_mps"]) > 0.1
    f = tmp_path / "s.toml"
    f.write_text(text, encoding="utf-8")
    np.testing.assert_array_equal(fly_scenario(f, None).trajectory.states, tr.states)
    with pytest.raises(ConfigError, match=r"s.toml: turbulence.intensity"):
        load_scenario_text(SCENARIO + TURB.replace("moderate", "gale"), "s.toml")
    with pytest.raises(ConfigError, match=r"s.toml: turbulence"):
        load_scenario_text(SCENARIO.replace("[initial]", 'turbulence = 3\n[initial]'), "s.toml")


def test_dispersion_rows_fly_their_sample_streams():
    """``sweep dispersions`` flies the [turbulence]: sample k in stream k, however the samples are chunked
    (sample 1 flown as the first row of a second chunk = sample 1 of the first chunk)."""
    from allattitude.sweep.dispersions import draw_inputs, fly_chunk, load_dispersion_scenario_text

    text = SCENARIO + TURB + '[dispersions]\nmass_kg = { dist = "normal", sigma = 1e-300 }\n'
    ds = load_dispersion_scenario_text(text, "d.toml")
    inputs = draw_inputs(ds, 2, seed=1)
    both = fly_chunk(ds, 0, inputs)
    second = fly_chunk(ds, 1, {k: v[1:] for k, v in inputs.items()})
    assert second["final_x_m"][0] == both["final_x_m"][1]
    single = simulate(**ds.scenario.simulate_kwargs(), turbulence_row=1)
    assert both["final_x_m"][1] == pytest.approx(single.x_m[-1], abs=1e-6)
    assert abs(both["final_x_m"][0] - both["final_x_m"][1]) > 1e-3

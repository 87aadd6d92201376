"""Direct collocation: the registered problems solve and re-simulate; the transcription has its order;
the honesty checks can fail."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from allattitude.flight.aircraft import F4
from allattitude.flight.controls import ControlSchedule
from allattitude.flight.simulate import simulate
from allattitude.flight.state import InitialState
from allattitude.optimize import get_problem, solve
from allattitude.optimize.collocation import Transcription, refine_mesh
from allattitude.optimize.problem import Problem
from allattitude.optimize.resimulate import control_schedule, resimulate

# Published optimum of the F-4 minimum time to climb with the same data (YAPSS, Gauss pseudospectral;
# Dymos's and PSOPT's beside it in the module): the target is within 1 %.
from allattitude.optimize.published import MIN_TIME_CLIMB_REFERENCE_S as BRYSON_TF_S


@pytest.fixture(scope="module")
def climb():
    return solve("min-time-climb")


def test_min_time_climb_solves_within_one_percent(climb):
    assert climb.status == "solved", climb.message
    assert abs(climb.final_time_s - BRYSON_TF_S) / BRYSON_TF_S < 0.01
    assert climb.max_constraint_violation < 1e-6
    assert climb.resimulation["ok"] and climb.resimulation["status"] == "completed"
    for key, row in climb.resimulation["terminal"].items():
        assert row["error"] <= row["tolerance"], key
    # the re-simulated trajectory ends where the problem says
    fin = climb.trajectory.final()
    assert fin["h_m"] == pytest.approx(65600 * 0.3048, abs=50)
    assert fin["speed_mps"] == pytest.approx(968.148 * 0.3048, abs=2)
    # the optimal shape (YAPSS; Bryson 1969): a dive through the transonic region after the first climb
    h = climb.trajectory.h_m
    k = int(np.argmax(h > 9000))
    assert np.min(h[k:]) < np.max(h[:k + 200]) - 500


def test_mesh_refinement_lowers_the_error_estimate(climb):
    hist = climb.mesh_history
    assert len(hist) >= 2
    errs = [h["max_interval_error"] for h in hist]
    assert errs[-1] < 0.1 * errs[0]
    assert hist[-1]["intervals"] > hist[0]["intervals"]


def test_resimulation_detects_wrong_controls(climb):
    pr = get_problem("min-time-climb")
    tr_names = climb.control_names
    u = climb.controls.copy()
    u[:, tr_names.index("lift_coefficient")] += 0.01
    sched = control_schedule(climb.t_s, u, tr_names)
    _, report = resimulate(pr, "vertical_plane", sched, climb.final_time_s, F4().params())
    assert not report["ok"]
    assert any(r["error"] > r["tolerance"] for r in report["terminal"].values())


def test_energy_infeasible_problem_is_reported_without_a_solve():
    pr = get_problem("min-time-climb")
    bad = replace(pr, name="too-fast", bounds={**pr.bounds, "duration_s": (10.0, 30.0)})
    sol = solve(bad)
    assert sol.status == "infeasible" and not sol.solved
    assert "energy" in sol.message and sol.iterations == 0
    assert sol.trajectory is None


def test_straight_guess_also_solves_a_short_climb():
    pr = Problem(name="climb-10km", formulation="vertical_plane",
                 initial=InitialState(h_m=0.0, speed_mps=200.0, heading_rad=0.0, flight_path_rad=0.0),
                 final={"h_m": 10000.0, "mach": 0.9, "flight_path_deg": 0.0},
                 bounds={"alpha_deg": (-20, 20), "h_m": (0, 21000), "mach": (0.1, 1.8), "duration_s": (20, 400)},
                 controls={"throttle": 1.0, "bank_deg": 0.0}, guess="straight", nodes=20)
    a = solve(pr)
    b = solve(pr, guess="energy")
    assert a.status == "solved" and b.status == "solved"
    assert a.final_time_s == pytest.approx(b.final_time_s, rel=1e-4)


def test_refine_mesh_splits_only_bad_intervals():
    mesh = np.linspace(0, 1, 5)
    out = refine_mesh(mesh, np.array([1e-7, 1e-3, 1e-7, 2e-5]), 1e-5)
    assert np.allclose(out, [0, 0.25, 0.3125, 0.375, 0.4375, 0.5, 0.75, 0.875, 1.0])


def _flown(n_intervals: int, duration: float = 20.0, step: float = 1e-3):
    ini = InitialState(h_m=3000.0, speed_mps=200.0, heading_rad=0.3, flight_path_rad=0.2)
    sched = ControlSchedule([0.0, duration], [0.45, 0.2], [1.0, 0.6], bank_rad=[0.0, 0.0])
    traj = simulate("vertical_plane", F4(), ini, sched, duration, step)
    pr = Problem(name="order", formulation="vertical_plane", initial=ini, final={"h_m": 0.0},
                 bounds={"duration_s": (1.0, 100.0), "lift_coefficient": (-2, 2)}, controls={"bank_deg": 0.0})
    tr = Transcription(pr, "vertical_plane", np.linspace(0.0, 1.0, n_intervals + 1))
    t = tr.point_fractions() * duration
    idx = np.rint(t / step).astype(int)
    assert np.allclose(traj.t_s[idx], t, atol=1e-9)
    tr.scales = np.array([1e4, 1e4, 1e4, 1e2, 1.0, 1e4])
    tr.t_scale = duration
    u = np.vstack([sched.lift_coefficient(t), sched.throttle(t)])
    return tr, tr.pack(traj.states[idx], u, duration)


def test_hermite_simpson_defects_have_their_order():
    """The NLP's defects at an exact (finely flown) trajectory fall like h^5 (Simpson) and h^4 (Hermite
    midpoint, a cubic interpolation error), measured on our own constraint function."""
    import casadi as ca

    hs, simpson, hermite = [], [], []
    for n in (4, 8, 16):
        tr, w = _flown(n)
        nlp = tr.build()
        g = np.asarray(ca.Function("g", [nlp["nlp"]["x"]], [nlp["nlp"]["g"]])(w)).ravel()
        d = g[:2 * tr.n_x * n].reshape(n, 2, tr.n_x)
        hs.append(20.0 / n)
        simpson.append(np.max(np.abs(d[:, 0, :])))
        hermite.append(np.max(np.abs(d[:, 1, :])))
    s1 = np.polyfit(np.log(hs), np.log(simpson), 1)[0]
    s2 = np.polyfit(np.log(hs), np.log(hermite), 1)[0]
    assert 4.5 < s1 < 5.6, (s1, simpson)
    assert 3.6 < s2 < 4.6, (s2, hermite)


def test_collocation_refuses_what_it_cannot_do():
    from allattitude.errors import ConfigError

    pr = get_problem("min-time-climb")
    with pytest.raises(ConfigError, match="independent variable is tau"):
        solve(pr, formulation="regularized")
    with pytest.raises(ConfigError, match="two equation sets"):
        solve(pr, formulation="two_system")
    with pytest.raises(ConfigError, match="vertical plane needs controls.bank_deg fixed"):
        solve(replace(pr, controls={"throttle": 1.0}))
    with pytest.raises(ConfigError, match="nodes must be an integer from 2 to 10000"):
        solve(pr, nodes=1)
    with pytest.raises(ConfigError, match="nodes must be an integer from 2 to 10000"):
        solve(pr, nodes=100_000_000)
    with pytest.raises(ConfigError, match="applies to the shooting method"):
        solve(pr, interpolation="cubic")
    with pytest.raises(ConfigError, match="controls.bank_deg is held at 0 by the problem"):
        solve(pr, formulation="quaternion")  # wings level cannot be dropped silently
    with pytest.raises(ConfigError, match="initial h_m = 0 lies outside bounds.h_m"):
        solve(replace(pr, bounds={**pr.bounds, "h_m": (100.0, 21000.0)}))


def test_interior_conditions_must_hold_at_one_instant(climb):
    """Two interior conditions each met somewhere, but never together, are not passed."""
    pr = get_problem("min-time-climb")
    tr = climb.trajectory
    h64 = float(np.interp(64.0, tr.t_s, tr.h_m))
    v257 = float(np.interp(257.0, tr.t_s, tr.speed_mps))
    odd = replace(pr, interior={"h_m": (h64 - 10, h64 + 10), "speed_mps": (v257 - 1, v257 + 1)})
    sched = control_schedule(climb.t_s, climb.controls, climb.control_names)
    _, report = resimulate(odd, "vertical_plane", sched, climb.final_time_s, F4().params())
    assert not report["ok"]
    assert report["interior"]["h_m"]["t_s"] == report["interior"]["speed_mps"]["t_s"]


def test_flown_controls_are_checked_against_their_bounds(climb):
    pr = get_problem("min-time-climb")
    tight = replace(pr, bounds={**pr.bounds, "lift_coefficient": (-0.1, 0.1)})
    sched = control_schedule(climb.t_s, climb.controls, climb.control_names)
    _, report = resimulate(tight, "vertical_plane", sched, climb.final_time_s, F4().params())
    assert not report["ok"] and report["path"]["lift_coefficient"]["excess"] > 0.1
    _, report = resimulate(pr, "vertical_plane", sched, climb.final_time_s, F4().params())
    # altitude along the path has the absolute altitude tolerance, not 2 % of a 21 km range
    assert report["path"]["h_m"]["tolerance"] == pr.tolerance("h_m")


def test_warm_start_from_a_problem_with_other_constraints(climb):
    """The earlier answer's point is used; its multipliers (other constraints) are not."""
    pr = get_problem("min-time-climb")
    more = replace(pr, bounds={**pr.bounds, "load_factor": (-3.0, 7.0)})
    sol = solve(more, guess=climb, refine=0)
    assert sol.status == "solved", sol.message

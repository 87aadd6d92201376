"""The parametric NLP (optimize/parametric.py): built once, the initial state as its parameter."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from allattitude.errors import ConfigError
from allattitude.flight.simulate import simulate
from allattitude.optimize import get_problem, solve
from allattitude.optimize.parametric import ParametricNLP
from allattitude.optimize.resimulate import control_schedule, terminal_errors


@pytest.fixture(scope="module")
def reversal():
    pr = get_problem("min-time-reversal")
    sol = solve(pr, compile=True)
    assert sol.solved
    return pr, sol, ParametricNLP(pr, sol, compile=True)


def _nlp_objective(sol, pn):
    """The ordinary NLP's objective at its answer: t_f / t_scale plus the regularization."""
    return sol.final_time_s / pn.tr.t_scale + sol.details["regularization"]["penalty"]


def _nominal_state(pr, sol, pn, **changes):
    ini = replace(pr.initial, bank_rad=sol.details["parameters"]["initial_bank_rad"], mass_kg=pr.mass_kg)
    return pn.state_vector(replace(ini, **changes))


def test_nominal_state_reproduces_the_optimum(reversal):
    pr, sol, pn = reversal
    x0 = _nominal_state(pr, sol, pn)
    assert np.allclose(x0, sol.states[0], rtol=0, atol=1e-9)  # the same start as the ordinary answer's
    plan = pn.solve(x0, 0.0, pn.start_from_solution(sol))
    assert plan.status == "converged"
    # measured: t_f 13.084834 vs 13.084823 (8e-7 relative), NLP objective 8e-7 relative; at tol 1e-10 the
    # parametric one is 6e-8 *below* the ordinary one: both are optima of the same NLP within IPOPT's tol
    assert abs(plan.duration_s - sol.final_time_s) <= 5e-6 * sol.final_time_s
    assert abs(plan.nlp_objective - _nlp_objective(sol, pn)) <= 5e-6 * _nlp_objective(sol, pn)
    # the state is a parameter indeed: wings level at the start (not the optimal initial bank) is another
    # optimum, more than the tolerance above away
    level = pn.solve(_nominal_state(pr, sol, pn, bank_rad=0.0), 0.0, pn.start_from_solution(sol))
    assert level.status == "converged"
    assert level.duration_s - sol.final_time_s > 1e-3


def test_compiled_once_for_every_state(reversal):
    pr, sol, pn = reversal
    assert pn.compiled is not None
    again = ParametricNLP(pr, sol, compile=True)
    assert again.compiled["shared_object"] == pn.compiled["shared_object"] and again.compiled["was_cached"]


def test_perturbed_state_resolve_meets_the_terminal_conditions(reversal):
    pr, sol, pn = reversal
    bank0 = sol.details["parameters"]["initial_bank_rad"]
    ini = replace(pr.initial, bank_rad=bank0, mass_kg=pr.mass_kg, speed_mps=pr.initial.speed_mps + 8.0,
                  heading_rad=math.radians(4.0), h_m=pr.initial.h_m - 40.0)
    nominal_plan = pn.solve(_nominal_state(pr, sol, pn), 0.0, pn.start_from_solution(sol))
    w0, lam_x, lam_g = pn.shifted_start(nominal_plan, 0.0)
    plan = pn.solve(pn.state_vector(ini), 0.0, w0, lam_x0=lam_x, lam_g0=lam_g)
    assert plan.status == "converged"
    sched = control_schedule(plan.t_s, plan.controls, pn.tr.ct.names, bounds=pn.tr.control_bounds_si())
    n = math.ceil(plan.duration_s / 0.01)
    traj = simulate(pn.formulation, pr.aircraft, ini, sched, plan.duration_s, plan.duration_s / n, events=("mass",))
    fin = traj.final()
    rows = terminal_errors(pr, fin, 0.0)
    assert traj.status == "completed"
    for key, row in rows.items():
        assert row["error"] <= row["tolerance"], (key, row)
    # and the nominal controls flown from that state miss the heading (so the check can fail)
    nom = control_schedule(sol.t_s, sol.controls, pn.tr.ct.names, bounds=pn.tr.control_bounds_si())
    m = math.ceil(sol.final_time_s / 0.01)
    ol = simulate(pn.formulation, pr.aircraft, ini, nom, sol.final_time_s, sol.final_time_s / m, events=("mass",))
    assert terminal_errors(pr, ol.final(), 0.0)["heading_deg"]["error"] > 2.0


def test_shift_moves_the_plan_in_normalized_time(reversal):
    pr, sol, pn = reversal
    plan = pn.solve(_nominal_state(pr, sol, pn), 0.0, pn.start_from_solution(sol))
    dt = 0.25 * plan.duration_s
    w0, lam_x, lam_g = pn.shifted_start(plan, dt)
    X, U, tf = pn.tr.unpack(w0)
    assert tf == pytest.approx(0.75 * plan.duration_s, rel=1e-12)
    # the shifted first point is the old plan at t = dt
    for i in range(pn.tr.n_x):
        assert X[0, i] == pytest.approx(np.interp(dt, plan.t_s, plan.states[:, i]), rel=1e-12, abs=1e-12)
    assert lam_x.shape == plan.lam_x.shape and lam_g.shape == plan.lam_g.shape


def test_bad_inputs_are_typed_errors(reversal):
    pr, sol, pn = reversal
    w0 = pn.start_from_solution(sol)
    x0 = sol.states[0].copy()
    x0[3] = float("nan")
    with pytest.raises(ConfigError, match="finite"):
        pn.solve(x0, 0.0, w0)
    with pytest.raises(ConfigError, match="9 finite numbers"):
        pn.solve(sol.states[0][:5], 0.0, w0)
    with pytest.raises(ConfigError, match="interior point"):
        ParametricNLP(get_problem("vertical-roll"), sol)


@pytest.mark.slow
def test_split_s_through_the_vertical():
    """The Split-S (its optimum dives through gamma = -90 deg): the parametric NLP reproduces the optimum,
    and one-iteration re-plans (rti) from a disturbed start meet the terminal conditions the open loop misses."""
    from allattitude.guidance import Disturbance, fly_guided

    pr = get_problem("split-s")
    sol = solve(pr, compile=True)
    assert sol.solved and min(np.degrees(sol.trajectory.flight_path_rad)) < -85.0
    pn = ParametricNLP(pr, sol, compile=True)
    plan = pn.solve(_nominal_state(pr, sol, pn), 0.0, pn.start_from_solution(sol))
    # measured: 13.535124 vs 13.535108 s (1.2e-6 relative)
    assert plan.status == "converged" and abs(plan.duration_s - sol.final_time_s) <= 5e-6 * sol.final_time_s
    g = fly_guided(pr, rate_hz=10, mode="rti", deadline="count", nominal=sol,
                   disturbance=Disturbance(thrust_factor=0.85, initial_offset={"speed_mps": 5.0, "heading_deg": 3.0}))
    assert g.ok and not g.open_loop_ok
    assert min(np.degrees(g.trajectory.flight_path_rad)) < -85.0  # the guided flight dives through the vertical too
    worst = max(r["error"] / r["tolerance"] for r in g.terminal.values())
    worst_open = max(r["error"] / r["tolerance"] for r in g.open_loop_terminal.values())
    assert worst * 5 < worst_open  # measured: 0.037 deg vs 3.0 deg heading

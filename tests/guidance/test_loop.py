"""Closed-loop guidance (guidance/loop.py): the physics of re-planning, the late/failed rule, bad input."""

from __future__ import annotations

import itertools
import math
from dataclasses import replace

import numpy as np
import pytest

from allattitude.errors import ConfigError, UnknownNameError
from allattitude.guidance import Disturbance, fly_guided
from allattitude.guidance import loop as loop_module
from allattitude.optimize import solve

#: 15 % less thrust than the model, 5 m/s fast and 3 deg off heading at the start
DISTURBED = Disturbance(thrust_factor=0.85, initial_offset={"speed_mps": 5.0, "heading_deg": 3.0})


@pytest.fixture(scope="module")
def nominal():
    sol = solve("min-time-reversal", compile=True)
    assert sol.solved
    return sol


def _worst(rows):
    return max(r["error"] / r["tolerance"] for r in rows.values())


def test_closed_loop_beats_open_loop_in_the_same_disturbance(nominal):
    g = fly_guided("min-time-reversal", rate_hz=5, disturbance=DISTURBED, mode="full", deadline="count",
                   nominal=nominal)
    assert g.trajectory.status == "completed" and g.ok
    assert not g.open_loop_ok  # measured: heading 2.3 deg, flight path 1.1 deg off (tolerance 1 deg)
    for key in g.terminal_miss:
        assert g.terminal_miss[key] <= g.open_loop_terminal_miss[key], key
    assert _worst(g.terminal) * 5 < _worst(g.open_loop_terminal)
    assert g.failed_cycles == 0 and all(c.used for c in g.cycles)
    # the flight is continuous and ends where the last plan ends
    assert g.trajectory.t_s[-1] == pytest.approx(g.plans[-1].end_s, abs=1e-9)
    assert len(g.plans) == len(g.cycles) + 1
    assert [c.flown_plan for c in g.cycles] == list(range(1, len(g.plans)))
    assert all(b > a for a, b in zip(g.trajectory.t_s[:-1], g.trajectory.t_s[1:]))


def test_real_time_iteration_one_iteration_per_cycle(nominal):
    g = fly_guided("min-time-reversal", rate_hz=10, disturbance=DISTURBED, mode="rti", deadline="count",
                   nominal=nominal)
    assert all(c.iterations == 1 for c in g.cycles)
    assert g.ok and _worst(g.terminal) * 5 < _worst(g.open_loop_terminal)


def test_without_disturbance_the_loop_flies_the_optimum(nominal):
    g = fly_guided("min-time-reversal", rate_hz=5, mode="full", deadline="count", nominal=nominal)
    assert g.ok and g.open_loop_ok
    assert g.trajectory.t_s[-1] == pytest.approx(nominal.final_time_s, abs=0.02)
    assert g.initial_error == {}


def test_a_late_re_solve_keeps_the_previous_plan(nominal, monkeypatch):
    clock = itertools.count(0.0, 1.0)  # every reading one second later: every cycle is late
    monkeypatch.setattr(loop_module, "_clock", lambda: next(clock))
    g = fly_guided("min-time-reversal", rate_hz=2, disturbance=DISTURBED, nominal=nominal)
    assert g.cycles and not any(c.used for c in g.cycles) and len(g.plans) == 1
    assert all(c.flown_plan == 0 for c in g.cycles)
    # late, or failed (a re-solve that did not converge is "failed" whatever its time): flown from the
    # first plan, the state drifts until some late re-solves near the end cannot reach the conditions
    assert g.late_cycles + g.failed_cycles == len(g.cycles) and g.late_cycles >= len(g.cycles) - 3
    assert g.trajectory.t_s[-1] == pytest.approx(g.plans[0].end_s, abs=1e-9)
    assert not g.ok  # the first plan flown open loop misses, as the nominal does


def test_a_failed_re_solve_is_counted_and_not_flown(nominal, monkeypatch):
    real = loop_module.ParametricNLP.solve
    calls = {"n": 0}

    def failing(self, *args, **kwargs):
        plan = real(self, *args, **kwargs)
        calls["n"] += 1
        return plan if calls["n"] == 1 else replace(plan, status="not converged")  # the first: plan 0

    monkeypatch.setattr(loop_module.ParametricNLP, "solve", failing)
    g = fly_guided("min-time-reversal", rate_hz=2, disturbance=DISTURBED, mode="full", deadline="count",
                   nominal=nominal)
    assert g.failed_cycles == len(g.cycles) > 0 and len(g.plans) == 1


@pytest.mark.parametrize("rate", [0, -1.0, float("nan"), float("inf"), "10", True, 1e6])
def test_bad_rate(rate):
    with pytest.raises(ConfigError, match="rate_hz"):
        fly_guided("min-time-reversal", rate_hz=rate)


def test_bad_arguments(nominal):
    with pytest.raises(ConfigError, match="nominal"):
        fly_guided("split-s", nominal=nominal)
    with pytest.raises(UnknownNameError, match="unknown problem"):
        fly_guided("no-such-problem")
    with pytest.raises(UnknownNameError, match="mode"):
        fly_guided("min-time-reversal", mode="fast")
    with pytest.raises(ConfigError, match="seed"):
        fly_guided("min-time-reversal", seed=-1)
    with pytest.raises(ConfigError, match="interior point"):
        fly_guided("vertical-roll")
    with pytest.raises(ConfigError, match="thrust_factor"):
        Disturbance(thrust_factor=float("nan"))
    with pytest.raises(ConfigError, match="initial_offset.speed_mps"):
        Disturbance(initial_offset={"speed_mps": float("nan")})
    with pytest.raises(ConfigError, match="unknown key"):
        Disturbance(initial_sigma={"speed": 1.0})
    with pytest.raises(ConfigError, match="initial_sigma.h_m"):
        Disturbance(initial_sigma={"h_m": 0.0})
    with pytest.raises(ConfigError, match="no keyword 'windy'"):
        Disturbance(simulate_options={"windy": 1})


def test_seeded_initial_error_is_reproducible():
    d = Disturbance(initial_sigma={"speed_mps": 3.0, "heading_deg": 2.0})
    from allattitude.flight.state import InitialState

    ini = InitialState(h_m=5000.0, speed_mps=200.0, mass_kg=18000.0)
    a, ea = d.initial_state(ini, 7)
    b, eb = d.initial_state(ini, 7)
    c, ec = d.initial_state(ini, 8)
    assert a == b and ea == eb and ec != ea
    assert a.speed_mps == pytest.approx(200.0 + ea["speed_mps"]) and a.heading_rad == pytest.approx(
        math.radians(ea["heading_deg"]))


@pytest.mark.slow
def test_turbulence_is_one_field_flown_period_by_period(nominal):
    from allattitude.air import DrydenTurbulence

    turb = DrydenTurbulence(intensity="moderate", seed=1)
    g = fly_guided("min-time-reversal", rate_hz=10, disturbance=Disturbance(simulate_options={"turbulence": turb}),
                   mode="rti", deadline="count", nominal=nominal)
    # measured (seed 1): guided worst miss 0.20 deg heading, open loop 2.4 deg heading, 2.0 deg flight path
    assert g.trajectory.status == "completed" and not g.open_loop_ok
    assert _worst(g.terminal) * 2 < _worst(g.open_loop_terminal)
    # the guided flight meets the same field as the open loop at the same air distance: at the start
    # both fly the same first period from the same state, so their winds agree there up to the
    # sampling on their different step grids (measured 2.4e-5 m/s; the field itself is ~0.1 m/s there
    # and the next period's piece continues it, not a new field from zero)
    w_g = g.trajectory.extras["wind_n_mps"][:5]
    w_o = g.open_loop.extras["wind_n_mps"][:5]
    assert abs(float(w_g[1])) > 1e-2 and w_g == pytest.approx(w_o, abs=1e-3)
    t_o = g.open_loop.t_s
    later = (t_o > 5.0) & (t_o < 5.5)  # 50 periods on: still the open loop's field, not a restarted one
    t_g = g.trajectory.t_s
    w_g_later = np.interp(t_o[later], t_g, g.trajectory.extras["wind_n_mps"])
    assert np.max(np.abs(w_g_later - g.open_loop.extras["wind_n_mps"][later])) < 0.5 * np.std(
        g.open_loop.extras["wind_n_mps"])
    with pytest.raises(ConfigError, match="set by the loop"):
        Disturbance(simulate_options={"turbulence_start_m": 10.0})

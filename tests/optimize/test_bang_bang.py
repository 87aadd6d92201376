"""Minimum-time problems whose optimal controls saturate (issue 19, item 7): problem files with a
bang-bang roll rate, the lift at its bound and no ``smoothing`` key solve with default settings;
the re-flown controls stay within their bounds; mesh refinement does not grow without bound
around a switch."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from allattitude.optimize import load_problem, solve
from allattitude.optimize.collocation import DEFAULT_REGULARIZATION
from allattitude.optimize.mesh import refine_mesh
from allattitude.optimize.resimulate import control_schedule

DATA = Path(__file__).parent / "data"
REVERSALS = sorted(DATA.glob("reversal_*.toml"))


def test_there_are_three_reversal_variants_without_smoothing():
    assert len(REVERSALS) >= 3
    for path in REVERSALS:
        assert "smoothing" not in load_problem(path).solver, path.name


@pytest.mark.slow
@pytest.mark.parametrize("path", REVERSALS, ids=lambda p: p.stem)
def test_saturating_reversal_solves_with_default_settings(path):
    pr = load_problem(path)
    sol = solve(path)
    assert sol.status == "solved", sol.message
    reg = sol.details["regularization"]
    # the default regularization, reported beside the objective (and not part of it)
    assert reg["source"].startswith("default (free") and reg["weight"] == DEFAULT_REGULARIZATION
    assert reg["kind"] == "rate" and reg["penalty"] > 0
    assert "control-rate regularization" in sol.message
    assert sol.objective == sol.final_time_s
    # the roll rate does saturate: it is at its bound somewhere (within 1 %), so this is the case at issue
    lo, hi = np.radians(pr.bounds["roll_rate_dps"])
    p_w = sol.controls[:, sol.control_names.index("roll_rate_rps")]
    assert np.max(np.abs(p_w)) >= 0.99 * hi
    # the flown controls never leave their bounds (the quadratic's overshoot is not flown)
    for key in ("roll_rate_dps", "lift_coefficient"):
        row = sol.resimulation["path"][key]
        assert row["bound"][0] - 1e-9 <= row["min"] and row["max"] <= row["bound"][1] + 1e-9, (key, row)
    assert sol.details["mesh_refinement"] in ("tolerance met", "control switches", "pass limit")
    assert sol.mesh_history[-1]["intervals"] <= 4 * sol.mesh_history[0]["intervals"]


def test_flown_schedule_is_clipped_to_the_control_bounds():
    # one interval whose quadratic (0 at its start, 1 at its midpoint and its end) overshoots 1 in between
    t = np.array([0.0, 0.5, 1.0])
    u = np.column_stack([[0.5, 0.5, 0.5], [1.0, 1.0, 1.0], [0.0, 1.0, 1.0]])
    names = ("lift_coefficient", "throttle", "roll_rate_rps")
    free = control_schedule(t, u, names, samples_per_interval=8)
    clipped = control_schedule(t, u, names, samples_per_interval=8, bounds={"roll_rate_rps": (-1.0, 1.0)})
    ts = np.linspace(0.0, 1.0, 101)
    assert np.max(free.roll_rate_rps(ts)) > 1.05  # the quadratic: 1.125 at s = 3/4
    assert np.max(clipped.roll_rate_rps(ts)) == pytest.approx(1.0, abs=1e-12)
    assert clipped.roll_rate_rps(0.25) == pytest.approx(free.roll_rate_rps(0.25))  # inside the bounds: unchanged


def test_a_switch_interval_is_only_halved_and_stops_at_its_smallest_width():
    mesh = np.linspace(0.0, 1.0, 5)
    errors = np.array([1e-2, 1e-2, 1e-9, 1e-9])
    switches = np.array([True, False, False, False])
    new = refine_mesh(mesh, errors, 1e-5, switches=switches, min_width=0.1)
    # interval 0 (a switch) in 2, interval 1 (smooth, error 1e3 x tol) in 4 (the most), the rest kept
    assert np.allclose(new, [0, 0.125, 0.25, 0.3125, 0.375, 0.4375, 0.5, 0.75, 1.0])
    narrow = refine_mesh(mesh, errors, 1e-5, switches=switches, min_width=0.2)
    assert np.allclose(narrow[:2], [0.0, 0.25])  # halving would go below the smallest width: not split

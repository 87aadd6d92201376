"""The README's Python examples run as written and give what the README says they give.

Each block is executed as it stands; the quick-start blocks are then checked against the numbers
their comments promise, read from the README text itself (so an edited promise is checked as
edited): the pull-up's attitude error (~1e-15 rad), finite Euler angles at 90 deg, the batch shape;
the flight model's shapes and the batch's per-row status; the F-4 climb's status and 321.08 s.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
TEXT = README.read_text(encoding="utf-8")
BLOCKS = re.findall(r"```python\n(.*?)```", TEXT, re.S)


def _block(marker: str) -> int:
    """Index of the one Python block containing ``marker``."""
    hits = [i for i, b in enumerate(BLOCKS) if marker in b]
    assert len(hits) == 1, f"README: expected one python block with {marker!r}, found {len(hits)}"
    return hits[0]


ATTITUDE, FLIGHT, OPTIMIZE = _block("aa.propagate_batch("), _block("simulate_batch("), _block("solve(")


def _run(index: int) -> dict:
    ns: dict = {}
    exec(compile(BLOCKS[index], f"README.md python block {index}", "exec"), ns)
    return ns


def _promise(block: int, pattern: str) -> re.Match:
    m = re.search(pattern, BLOCKS[block])
    assert m, f"README python block {block} no longer promises {pattern!r}"
    return m


@pytest.fixture
def in_tmp(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the examples may write output directories
    return tmp_path


def test_every_other_readme_python_block_runs(in_tmp):
    for index in range(len(BLOCKS)):
        if index not in (ATTITUDE, FLIGHT, OPTIMIZE):
            _run(index)


def test_attitude_quick_start_keeps_its_promises(in_tmp):
    ns = _run(ATTITUDE)
    aa, traj = ns["aa"], ns["traj"]
    # the pull-up: "attitude_error(...)   # ~1e-15 rad" -> below 10x the promised size
    promised = float(_promise(ATTITUDE, r"attitude_error\(.*#\s*~([0-9.e+-]+) rad").group(1))
    err = ns["attitude_error"](traj.quat[-1], ns["quat_from_euler"](0.0, np.pi / 2, 0.0))
    assert err < 10 * promised, f"pull-up attitude error {err:.3g} rad, the README says ~{promised:g}"
    # "never NaN at ±90°": the final attitude is exactly vertical and its Euler angles are finite
    _promise(ATTITUDE, r"never NaN at ±90°")
    assert all(math.isfinite(float(a)) for a in (ns["yaw"], ns["pitch"], ns["roll"]))
    assert float(ns["pitch"]) == pytest.approx(np.pi / 2, abs=1e-7)
    # the batch: "batch.quat.shape   # (10000, 4)"
    shape = tuple(int(v) for v in _promise(ATTITUDE, r"batch\.quat\.shape\s*#\s*\((\d+), (\d+)\)").groups())
    assert ns["batch"].quat.shape == shape
    assert np.allclose(np.linalg.norm(ns["batch"].quat, axis=1), 1.0, atol=1e-9)
    # the 2006 profile's dual-Euler run: no failures, 10 s at 0.01 s
    shin = aa.propagate("shin2006", duration=10.0, step=0.01, method="dual_euler", integrator="rk4")
    assert shin.t.shape == (1001,) and shin.quat.shape == (1001, 4) and len(shin.failures) == 0


def test_flight_quick_start_keeps_its_promises(in_tmp):
    ns = _run(FLIGHT)
    model, xdot = ns["model"], ns["xdot"]
    assert xdot.shape == (len(model.state),) and np.all(np.isfinite(xdot))
    assert type(ns["f"]).__name__ == "Function"  # "casadi.Function (x, u) -> xdot"
    assert np.allclose(np.asarray(ns["f"]([0, 0, 3000, 250, 1, 0, 0, 0, 19000], [0.3, 1.0, 0.0])).ravel(), xdot,
                       rtol=1e-12, atol=1e-12)
    traj, batch = ns["traj"], ns["batch"]
    assert traj.status == "completed" and traj.t_s[-1] == pytest.approx(35.0)
    # "in parallel, per-row status": 100 rows, each with its own status and reason
    assert len(batch) == 100 and batch.status.shape == (100,) and batch.reason.shape == (100,)
    assert "completed" in set(batch.status) and set(batch.status) <= {"completed", "stopped", "failed"}


@pytest.mark.slow
def test_optimization_quick_start_keeps_its_promises(in_tmp):
    ns = _run(OPTIMIZE)
    # "sol.status 'solved', 321.08 s"
    status, t_f = _promise(OPTIMIZE, r"sol\.status '(\w+)', ([0-9.]+) s").groups()
    sol = ns["sol"]
    assert sol.status == status
    assert round(sol.final_time_s, 2) == float(t_f), f"t_f = {sol.final_time_s:.4f} s, the README says {t_f} s"
    assert ns["rev"].status == "solved" and ns["rev"].formulation == "quaternion"
    # "solution.json, trajectory.csv"
    assert (in_tmp / "out" / "climb" / "solution.json").is_file()
    assert (in_tmp / "out" / "climb" / "trajectory.csv").is_file()

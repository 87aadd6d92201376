"""The result of :func:`allattitude.optimize.solve`, with an honest status."""

from __future__ import annotations

import dataclasses
import json
import math
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._jsonutil import to_jsonable

__all__ = ["Solution", "STATUSES"]

#: "solved" only when IPOPT converged and the re-simulated controls meet every terminal condition
#: and path constraint within the problem's tolerances.
#: "budget exhausted": an iteration or wall-time budget stopped it (the message says what was reached).
STATUSES = ("solved", "re-simulation mismatch", "infeasible", "budget exhausted", "iteration limit", "not converged")


@dataclass
class Solution:
    """An optimal-control answer and how far it can be trusted.

    Attributes
    ----------
    problem : str
    method : str
    formulation : str
    status : str
        One of :data:`STATUSES`.
    message : str
        One sentence: why this status (IPOPT's return status, the worst re-simulation error).
    final_time_s, objective : float
        Of the last NLP solve (objective: t_f in s for min_time, fuel used in kg for min_fuel).
    iterations : int
        IPOPT iterations, summed over the mesh passes.
    solve_time_s : float
        Wall time from problem set-up to the last solve's end (all mesh passes; without the
        re-simulation).
    max_constraint_violation : float
        Largest violation of the (scaled) NLP constraints and bounds at the answer.
    resimulation : dict or None
        :func:`~allattitude.optimize.resimulate.resimulate`'s report (None when the NLP did not
        converge).
    trajectory : FlightTrajectory or None
        The re-simulated flight.
    mesh_history : list of dict
        One entry per solve (intervals, status, iterations, t_f, times, max interval error).
    t_s, states, controls : ndarray
        The collocation solution at its points; ``state_names``, ``control_names`` name the columns.
    """

    problem: str
    method: str
    formulation: str
    status: str
    message: str
    final_time_s: float
    objective: float
    iterations: int
    solve_time_s: float
    max_constraint_violation: float
    resimulation: dict[str, Any] | None
    trajectory: Any
    mesh_history: list[dict[str, Any]]
    t_s: np.ndarray
    states: np.ndarray
    controls: np.ndarray
    state_names: tuple[str, ...]
    control_names: tuple[str, ...]
    guess: dict[str, Any] = field(default_factory=dict)
    details: dict[str, Any] = field(default_factory=dict)
    #: collocation only: the final mesh, NLP point and multipliers, for warm starts (not written out)
    warm_start: dict[str, Any] | None = field(default=None, repr=False)

    @property
    def solved(self) -> bool:
        return self.status == "solved"

    def as_dict(self) -> dict[str, Any]:
        """The JSON content of ``solution.json`` (no arrays but the optimizer's own points)."""
        return to_jsonable({
            "problem": self.problem, "method": self.method, "formulation": self.formulation,
            "status": self.status, "message": self.message, "final_time_s": self.final_time_s,
            "objective": self.objective, "iterations": self.iterations, "solve_time_s": self.solve_time_s,
            "max_constraint_violation": self.max_constraint_violation, "resimulation": self.resimulation,
            "mesh_history": self.mesh_history, "guess": self.guess, "details": self.details,
            # the optimizer's own discretization: collocation points, or the shooting method's RK4 grid
            "points": {"kind": "collocation points" if self.method == "collocation" else "shooting RK4 grid",
                       "t_s": self.t_s.tolist(),
                       "states": {n: self.states[:, i].tolist() for i, n in enumerate(self.state_names)},
                       "controls": {n: self.controls[:, i].tolist() for i, n in enumerate(self.control_names)}},
        })

    def sampled_trajectory(self, output_step_s: float = 0.1) -> Any:
        """The re-simulated trajectory thinned to an output step of at most ``output_step_s``
        (the last sample kept)."""
        traj = self.trajectory
        if traj is None:
            return None
        dt = float(np.median(np.diff(traj.t_s))) if len(traj) > 1 else output_step_s
        k = max(1, int(math.floor(output_step_s / dt + 1e-9)))
        idx = np.arange(0, len(traj), k)
        if idx[-1] != len(traj) - 1:
            idx = np.append(idx, len(traj) - 1)
        arrays = {}
        for f in dataclasses.fields(traj):
            v = getattr(traj, f.name)
            if isinstance(v, np.ndarray) and v.ndim >= 1 and v.shape[0] == len(traj):
                arrays[f.name] = v[idx]
        extras = {k2: np.asarray(v)[idx] for k2, v in traj.extras.items()}
        return dataclasses.replace(traj, extras=extras, **arrays)

    def to_dir(self, path: str | os.PathLike[str]) -> dict[str, str]:
        """Write ``solution.json`` and ``trajectory.csv`` (re-simulated, output step <= 0.1 s)
        into ``path`` (created); returns {name: file path}."""
        os.makedirs(path, exist_ok=True)
        out = {"solution.json": os.path.join(path, "solution.json")}
        with open(out["solution.json"], "w") as fh:
            json.dump(self.as_dict(), fh, indent=1)
            fh.write("\n")
        sampled = self.sampled_trajectory()
        if sampled is not None:
            out["trajectory.csv"] = os.path.join(path, "trajectory.csv")
            sampled.to_csv(out["trajectory.csv"])
        return out

"""The outcome of a guided flight (:func:`~allattitude.guidance.fly_guided`) and its files."""

from __future__ import annotations

import dataclasses
import json
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._jsonutil import to_jsonable

__all__ = ["Cycle", "GuidedFlight", "join_segments"]


@dataclass(frozen=True)
class Cycle:
    """One guidance cycle.

    ``t_s`` is the time the state was measured, ``plan_start_s`` the time the new plan starts (one
    period later: the re-solve runs while the previous plan is flown); ``solve_s`` / ``cpu_s`` the
    wall and CPU time of the IPOPT call, ``cycle_s`` the wall time of the whole cycle's computing
    (prediction, shift, solve) that is held against the period, ``cycle_cpu_s`` its CPU time; ``status`` the solver's
    ("converged", "budget exhausted", "not converged"); ``used`` whether its plan was flown, else
    ``reason`` says why not ("late", "failed") and the previous plan was flown on; ``flown_plan`` is the
    index (in :attr:`GuidedFlight.plans`) of the plan flown from ``plan_start_s``, ``planned_end_s`` its end.
    """

    t_s: float
    plan_start_s: float
    solve_s: float
    cpu_s: float
    cycle_s: float
    cycle_cpu_s: float
    status: str
    ipopt_status: str
    iterations: int
    used: bool
    reason: str
    planned_end_s: float
    flown_plan: int

    def as_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


@dataclass
class GuidedFlight:
    """A closed-loop flight, its plans, and the open-loop flight of the nominal optimum in the same air.

    Attributes
    ----------
    problem, formulation, mode : str
        ``mode`` "full" (each re-solve to convergence) or "rti" (a fixed iteration budget per cycle).
    period_s : float
    trajectory : FlightTrajectory
        The flown (plant) trajectory, start to the end of the last plan.
    open_loop : FlightTrajectory
        The nominal optimum's controls flown from the same initial state in the same disturbance.
    plans : list of Plan
        The nominal plan first, then every plan that was flown.
    cycles : list of Cycle
    terminal, open_loop_terminal : dict
        Per terminal condition ``{"value", "target", "error", "tolerance"}`` (the problem's units).
    ok : bool
        The guided flight completed and meets every terminal condition within its tolerance.
    nominal_final_time_s : float
    initial_error : dict
        The initial-state error the plant started with (user units).
    state_names, control_names : tuple of str
        The columns of the plans' ``states`` and ``controls``.
    settings : dict
        The loop's options and the disturbance.
    """

    problem: str
    formulation: str
    mode: str
    period_s: float
    trajectory: Any
    open_loop: Any
    plans: list[Any]
    cycles: list[Cycle]
    terminal: dict[str, dict[str, Any]]
    open_loop_terminal: dict[str, dict[str, Any]]
    ok: bool
    open_loop_ok: bool
    nominal_final_time_s: float
    initial_error: dict[str, float]
    state_names: tuple[str, ...] = ()
    control_names: tuple[str, ...] = ()
    settings: dict[str, Any] = field(default_factory=dict)

    @property
    def terminal_miss(self) -> dict[str, float]:
        """Condition -> miss (0 within the target range), the problem's units."""
        return {k: float(v["error"]) for k, v in self.terminal.items()}

    @property
    def open_loop_terminal_miss(self) -> dict[str, float]:
        return {k: float(v["error"]) for k, v in self.open_loop_terminal.items()}

    @property
    def late_cycles(self) -> int:
        return sum(1 for c in self.cycles if c.reason == "late")

    @property
    def failed_cycles(self) -> int:
        return sum(1 for c in self.cycles if c.reason == "failed")

    def solve_time_summary(self) -> dict[str, float | None]:
        """Median and max [s] of the cycles' wall time (``cycle``), of the re-solves' CPU time (``cpu``) and of
        the cycles' CPU time (``cycle_cpu``); None without cycles."""
        if not self.cycles:
            return {k: None for k in ("median_cycle_s", "max_cycle_s", "median_cpu_s", "max_cpu_s",
                                      "median_cycle_cpu_s", "max_cycle_cpu_s")}
        cyc = np.array([c.cycle_s for c in self.cycles])
        cpu = np.array([c.cpu_s for c in self.cycles])
        ccpu = np.array([c.cycle_cpu_s for c in self.cycles])
        return {"median_cycle_s": float(np.median(cyc)), "max_cycle_s": float(np.max(cyc)),
                "median_cpu_s": float(np.median(cpu)), "max_cpu_s": float(np.max(cpu)),
                "median_cycle_cpu_s": float(np.median(ccpu)), "max_cycle_cpu_s": float(np.max(ccpu))}

    def as_dict(self) -> dict[str, Any]:
        """The content of ``guidance.json``."""
        return to_jsonable({
            "problem": self.problem, "formulation": self.formulation, "mode": self.mode, "period_s": self.period_s,
            "ok": self.ok, "open_loop_ok": self.open_loop_ok,
            "terminal_miss": self.terminal_miss, "open_loop_terminal_miss": self.open_loop_terminal_miss,
            "terminal": self.terminal, "open_loop_terminal": self.open_loop_terminal,
            "late_cycles": self.late_cycles, "failed_cycles": self.failed_cycles,
            "final_time_s": float(self.trajectory.t_s[-1]), "nominal_final_time_s": self.nominal_final_time_s,
            "flight_status": self.trajectory.status, "initial_error": self.initial_error,
            "solve_time": self.solve_time_summary(), "settings": self.settings,
            "cycles": [c.as_dict() for c in self.cycles],
        })

    def plan_columns(self) -> dict[str, np.ndarray]:
        """Every plan's collocation points as columns (``plan``, ``plan_start_s``, ``t_s``, the state and
        control entries, and ``heading_rad``, ``flight_path_rad``, ``bank_rad`` of a quaternion state):
        the content of ``plans.parquet``."""
        rows = []
        for i, p in enumerate(self.plans):
            n = p.t_s.size
            rows.append(np.column_stack([np.full(n, i), np.full(n, p.start_s), p.t_s, p.states, p.controls]))
        data = np.vstack(rows)
        names = self.state_names
        keys = ("plan", "plan_start_s", "t_s") + tuple(names) + tuple(self.control_names)
        cols = {k: data[:, j] for j, k in enumerate(keys)}
        if all(q in names for q in ("q0", "q1", "q2", "q3")):
            from ..rotation.euler import euler_from_quat

            q = np.column_stack([cols[n] for n in ("q0", "q1", "q2", "q3")])
            chi, gamma, mu = euler_from_quat(q / np.linalg.norm(q, axis=1)[:, None])
            cols.update(heading_rad=np.asarray(chi), flight_path_rad=np.asarray(gamma), bank_rad=np.asarray(mu))
        return cols

    def to_dir(self, path: str | os.PathLike[str]) -> dict[str, str]:
        """Write ``trajectory.csv`` (the guided flight), ``open_loop.csv``, ``plans.parquet`` and
        ``guidance.json`` into ``path`` (created); returns {name: path}."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        from ..export.parquet import unit_of

        os.makedirs(path, exist_ok=True)
        out = {n: os.path.join(path, n) for n in ("trajectory.csv", "open_loop.csv", "plans.parquet", "guidance.json")}
        self.trajectory.to_csv(out["trajectory.csv"])
        self.open_loop.to_csv(out["open_loop.csv"])
        cols = self.plan_columns()
        fields = [pa.field(k, pa.float64(), metadata={"unit": unit_of(k)}) for k in cols]
        pq.write_table(pa.Table.from_arrays([pa.array(v, type=pa.float64()) for v in cols.values()],
                                            schema=pa.schema(fields)), out["plans.parquet"])
        with open(out["guidance.json"], "w") as fh:
            json.dump(self.as_dict(), fh, indent=1)
            fh.write("\n")
        return out


def join_segments(segments: list[Any]) -> Any:
    """One :class:`~allattitude.flight.sim.trajectory.FlightTrajectory` from consecutive flights (each
    starting where the previous ended; the repeated first sample of each later one dropped)."""
    first = segments[0]
    n_of = [len(s) for s in segments]
    keep = [slice(0, None)] + [slice(1, None)] * (len(segments) - 1)

    def cat(arrays: list[Any]) -> Any:
        return np.concatenate([np.asarray(a)[k] for a, k in zip(arrays, keep)], axis=0)

    arrays: dict[str, Any] = {}
    for f in dataclasses.fields(first):
        v = getattr(first, f.name)
        if isinstance(v, np.ndarray) and v.ndim >= 1 and v.shape[0] == n_of[0]:
            arrays[f.name] = cat([getattr(s, f.name) for s in segments])
    extras = {k: cat([s.extras[k] for s in segments]) for k in first.extras if all(k in s.extras for s in segments)}
    last = segments[-1]
    return dataclasses.replace(first, status=last.status, reason=last.reason, t_end_s=last.t_end_s,
                               events=[e for s in segments for e in s.events], extras=extras, **arrays)

"""One optimization of the study as a task, its record, and the map over a Dask client."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ...errors import AllAttitudeError
from .cases import THESIS_NAMES

__all__ = ["MAX_SLOWDOWN", "Task", "execute", "failed", "map_tasks", "record", "slowdown"]


def record(sol: Any, case: str, cls: str, formulation: str, method: str, guess: str, wall: float) -> dict[str, Any]:
    d = sol.details or {}
    pen = d.get("final_penalties") or {}
    resim = sol.resimulation or {}
    worst = None
    if resim:
        ratios = [row["error"] / row["tolerance"] for part in ("terminal", "interior")
                  for row in (resim.get(part) or {}).values() if row.get("tolerance")]
        worst = max(ratios + [resim.get("max_path_error", 0.0)], default=None)
    return {"case": case, "trajectory_class": cls, "formulation": formulation, "thesis_name": THESIS_NAMES[formulation],
            "method": method, "guess": guess, "status": sol.status, "message": sol.message,
            "final_time_s": _num(sol.final_time_s), "objective": _num(sol.objective), "iterations": sol.iterations,
            "function_evaluations": d.get("function_evaluations"), "gradient_evaluations": d.get("gradient_evaluations"),
            "wall_time_s": wall, "nodal_points": d.get("nodal_points"), "rk4_steps": d.get("rk4_steps"),
            "final_penalties": pen, "max_final_penalty": max(pen.values()) if pen else None,
            "penalty_history": [{"weight": h.get("penalty_weight"), "max_penalty": h.get("max_penalty"),
                                 "status": h.get("status")} for h in (sol.mesh_history or []) if "penalty_weight" in h],
            "resimulation_ok": bool(resim.get("ok")) if resim else None, "resimulation_worst_ratio": worst,
            "events": d.get("events"), "compiled": bool(d.get("compiled")),
            "max_abs_flight_path_deg": _max_gamma(sol)}


def _num(v: Any) -> float | None:
    return float(v) if v is not None and math.isfinite(float(v)) else None


def _max_gamma(sol: Any) -> float | None:
    tr = sol.trajectory
    if tr is None:
        return None
    g = np.asarray(tr.flight_path_rad, dtype=float)
    return float(np.degrees(np.nanmax(np.abs(g)))) if g.size else None


def failed(case: str, cls: str, formulation: str, method: str, guess: str, err: Exception, wall: float) -> dict:
    return {"case": case, "trajectory_class": cls, "formulation": formulation, "thesis_name": THESIS_NAMES[formulation],
            "method": method, "guess": guess, "status": _failure_status(err), "message": f"{type(err).__name__}: {err}",
            "final_time_s": None, "objective": None, "iterations": 0, "function_evaluations": None,
            "gradient_evaluations": None, "wall_time_s": wall, "nodal_points": None, "rk4_steps": None,
            "final_penalties": {}, "max_final_penalty": None, "penalty_history": [], "resimulation_ok": None,
            "resimulation_worst_ratio": None, "events": None, "max_abs_flight_path_deg": None}


def _failure_status(err: Exception) -> str:
    """"not set up" when the formulation cannot state the problem (the set-up's refusal), else
    "error" (a failure while solving, e.g. a non-finite state in the re-flight)."""
    from ...errors import ConfigError, SingularityError

    return "not set up" if isinstance(err, (ConfigError, SingularityError)) else "error"




@dataclass(frozen=True)
class Task:
    """One optimization of the study (what a worker needs; picklable)."""

    case: str
    trajectory_class: str
    problem: Any
    formulation: str
    method: str
    guess_name: str          # "default", "collocation optimum" (the case's reference solution), NEAR or MANEUVER
    nodes: int | None
    steps: int | None
    #: the run's wall-time budget (s; None: none)
    max_time_s: float | None = None
    #: the run's iteration budget per solve (None: the solver's; collocation: at most the problem's max_iter)
    max_iter: int | None = None

    @property
    def label(self) -> str:
        n = f", {self.nodes} nodes" if self.method == "shooting" else ""
        return f"{self.case}: {self.method} {self.formulation}{n} ({self.guess_name} guess)"


def execute(task: Task, guess: Any = None) -> tuple[dict[str, Any], Any]:
    """Run one task: its record, and the Solution (None when the formulation cannot state it)."""
    from ...optimize import solve

    t0 = time.perf_counter()
    kw: dict[str, Any] = {"method": task.method, "formulation": task.formulation, "guess": guess,
                          "max_time_s": task.max_time_s}
    if task.method == "shooting":
        kw.update(nodes=task.nodes, steps=task.steps)
    elif task.max_iter is not None:
        kw["max_iter"] = min(int(task.problem.solver_option("max_iter")), task.max_iter)
    try:
        sol = solve(task.problem, **kw)
    except AllAttitudeError as err:
        return failed(task.case, task.trajectory_class, task.formulation, task.method, task.guess_name, err,
                       time.perf_counter() - t0), None
    return record(sol, task.case, task.trajectory_class, task.formulation, task.method, task.guess_name,
                   time.perf_counter() - t0), sol


#: the longest a run's wall-time budget is stretched for a slow (shared) machine: budget x at most this
MAX_SLOWDOWN = 4.0
#: (CPU s, wall s) of this process's previous run: the share of a core it got (see :func:`slowdown`)
_LAST_SHARE: list[tuple[float, float]] = []


def slowdown() -> float:
    """How much slower than a core of its own this process runs now: wall / CPU time of its
    previous run (of a 0.2 s busy loop before its first), between 1 and :data:`MAX_SLOWDOWN`.

    1.0 when the process has a core to itself (the study's 2 workers on 2 free cores); about 4
    at a load average of 8 on 2 cores.  The runs are single-threaded and CPU-bound, so this is
    the factor by which other processes stretch a run's wall time."""
    if _LAST_SHARE:
        cpu, wall = _LAST_SHARE[-1]
    else:
        c0, t0 = time.process_time(), time.perf_counter()
        x = 0.0
        while time.perf_counter() - t0 < 0.2:
            for i in range(2000):
                x += i * 1e-9
        cpu, wall = time.process_time() - c0, time.perf_counter() - t0
    return float(min(max(wall / max(cpu, 1e-6), 1.0), MAX_SLOWDOWN))


def _worker(task: Task, guess: Any, keep_solution: bool) -> tuple[dict[str, Any], Any]:
    """One run, its wall-time budget stretched by this process's :func:`slowdown`, so that a run
    gets the same computing time on a loaded machine as on 2 free cores (the verdicts then do not
    depend on what else the machine runs); the record keeps the budget, the factor and the CPU time."""
    slow = slowdown()
    nominal = task.max_time_s
    run = replace(task, max_time_s=None if nominal is None else nominal * slow)
    c0, t0 = time.process_time(), time.perf_counter()
    rec, sol = execute(run, guess)
    cpu, wall = time.process_time() - c0, time.perf_counter() - t0
    if wall > 0.5:  # a refusal (microseconds) says nothing about the machine
        _LAST_SHARE[:] = [(cpu, wall)]
    rec["cpu_time_s"] = cpu
    rec["budget"] = {"max_time_s": run.max_time_s, "nominal_max_time_s": nominal, "slowdown": slow,
                     "max_iter": task.max_iter}
    return rec, (sol if keep_solution else None)


def map_tasks(tasks: list[Task], guesses: list[Any], keep: bool, client: Any, progress: Callable[..., None] | None,
         counter: list[int], total: int) -> list[tuple[dict[str, Any], Any]]:
    """Every task, in order: on the Dask client, or here when there is none."""
    out: list[Any] = [None] * len(tasks)
    if client is None:
        for i, (t, g) in enumerate(zip(tasks, guesses)):
            out[i] = _worker(t, g, keep)
            counter[0] += 1
            if progress is not None:
                progress(counter[0], total, f"{t.label}: {out[i][0]['status']}")
        return out
    from distributed import as_completed

    futs = [client.submit(_worker, t, g, keep, pure=False) for t, g in zip(tasks, guesses)]
    index = {f.key: i for i, f in enumerate(futs)}
    for fut in as_completed(futs):
        i = index[fut.key]
        out[i] = fut.result()
        counter[0] += 1
        if progress is not None:
            progress(counter[0], total, f"{tasks[i].label}: {out[i][0]['status']}")
    return out



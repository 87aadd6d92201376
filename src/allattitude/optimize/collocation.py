"""Direct collocation: Hermite-Simpson (separated form) on CasADi and IPOPT: the refinement loop.

The NLP of one mesh is :class:`~allattitude.optimize.transcription.Transcription`, its solve
:func:`~allattitude.optimize.nlpsolve.solve_once`, the error estimate and the refined mesh
:mod:`~allattitude.optimize.mesh`.  This module runs the refinement loop.

Mesh refinement: after a solve each interval is flown again from its collocated start state by
RK4 (8 steps, the quadratic control) and the largest scaled difference at its end is the
interval's error estimate; intervals above ``refine_tol`` are split (into 2-4 parts, by how far
above) and the problem is solved again from the interpolated solution, up to ``refine`` passes.
"""

from __future__ import annotations

import time
from typing import Any, Callable

import numpy as np

from ..flight.eom import get_model
from .guess import Guess
from .mesh import interval_errors, refine_mesh
from .nlpsolve import IPOPT_STATUS, CollocationResult, solve_once
from .problem import Problem
from .transcription import Transcription

__all__ = ["CollocationResult", "Transcription", "solve_collocation", "refine_mesh"]

_IPOPT_STATUS = IPOPT_STATUS  # (the shooting method's IPOPT runs read the same map)


def solve_collocation(problem: Problem, formulation: str, nodes: int | None, guess: Guess, *, refine: int = 2,
                      refine_tol: float = 1e-5, tol: float = 1e-8, max_iter: int = 1000, smoothing: float = 0.0,
                      progress: Callable[..., None] | None = None,
                      compile: bool = False) -> tuple[CollocationResult, list[dict[str, Any]]]:
    """Solve on a uniform mesh of ``nodes`` intervals, then refine (see module).

    With ``nodes=None`` and a guess from an earlier solution in the same formulation, the solve
    starts on that solution's final mesh from its NLP point and multipliers (IPOPT warm start).

    Returns the last result and the mesh history (one dict per solve: intervals, iterations,
    status, t_f, solve time, the largest interval error estimate).
    """
    t_start = time.perf_counter()
    warm = None
    if nodes is None and guess.warm is not None and guess.warm.get("formulation") == formulation:
        # a warm start on the earlier answer's own mesh, from its NLP point and multipliers
        mesh = np.asarray(guess.warm["mesh"], float)
        warm = guess.warm
        boundary_tau = warm.get("boundary_tau")
    else:
        boundary_tau = None
    if warm is None:
        mesh = np.linspace(0.0, 1.0, int(nodes if nodes is not None else problem.nodes) + 1)
    scales = guess.scales if guess.scales is not None and len(guess.scales) == len(get_model(formulation).state) \
        else None
    tr = Transcription(problem, formulation, mesh, scales=scales, boundary_tau=boundary_tau)
    if scales is not None:
        tr.t_scale = float(guess.t_scale)  # a warm start keeps the earlier scaling (and so its compiled NLP)
    tr.smoothing = float(smoothing)
    w0 = tr.initial_vector(guess)
    history: list[dict[str, Any]] = []
    mult = None
    if warm is not None and warm["nlp_vector"].size == w0.size and scales is not None:
        w0 = warm["nlp_vector"]
        mult = warm["multipliers"]  # used by solve_once only if the constraints are the same
    res = solve_once(tr, w0, tol=tol, max_iter=max_iter, progress=progress, setup_start=t_start, compile=compile,
                     warm=mult)
    for pass_no in range(refine + 1):
        if res.status != "converged":
            history.append(_entry(res, None))
            break
        errs = interval_errors(tr, res.states, res.controls, res.final_time_s,
                                  tr.params_of(res.nlp_vector).get("phase_fraction"))
        res.interval_errors = errs
        history.append(_entry(res, float(np.max(errs))))
        if pass_no == refine or float(np.max(errs)) <= refine_tol:
            break
        new_mesh = refine_mesh(tr.mesh, errs, refine_tol)
        tr_new = Transcription(problem, formulation, new_mesh, scales=tr.scales, boundary_tau=tr.boundary_tau)
        tr_new.t_scale = tr.t_scale
        tr_new.smoothing = tr.smoothing
        s_old = tr.point_fractions()
        s_new = tr_new.point_fractions()
        X = np.column_stack([np.interp(s_new, s_old, res.states[:, i]) for i in range(tr.n_x)])
        U = np.array([np.interp(s_new, s_old, res.controls[:, i]) for i in tr.free]).reshape(tr.n_u, -1)
        par = list(tr.params_of(res.nlp_vector).values())
        tr = tr_new
        res = solve_once(tr, tr.pack(X, U, res.final_time_s, par), tol=tol, max_iter=max_iter, progress=progress,
                         mu_init=1e-3, compile=compile)
    return res, history


def _entry(res: CollocationResult, err: float | None) -> dict[str, Any]:
    return {"compiled": res.compiled, "intervals": int(res.mesh.size - 1), "status": res.status, "ipopt_status": res.ipopt_status,
            "iterations": res.iterations, "final_time_s": res.final_time_s, "objective": res.objective,
            "solve_time_s": res.solve_time_s, "setup_time_s": res.setup_time_s,
            "max_constraint_violation": res.max_constraint_violation, "max_interval_error": err}

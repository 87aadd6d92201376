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
from .mesh import interval_errors, refine_mesh, switch_intervals
from .nlpsolve import IPOPT_STATUS, CollocationResult, solve_once
from .problem import Problem
from .transcription import Transcription

__all__ = ["CollocationResult", "Transcription", "solve_collocation", "refine_mesh", "DEFAULT_REGULARIZATION",
           "regularization_weight"]

_IPOPT_STATUS = IPOPT_STATUS  # (the shooting method's IPOPT runs read the same map)
_clock = time.perf_counter  # the wall clock of the time budget (one name, so that a test can move it)


#: Weight of the control-rate regularization (``smoothing``) that a minimum-time problem gets when it
#: sets none and one of its free controls enters the dynamics linearly (roll rate, throttle): such a
#: control is bang-bang or singular at the optimum, and without a penalty on its change it chatters
#: between its bounds on every mesh (a reversal at +/-180 deg/s: 268 intervals, no answer in 279 s).
DEFAULT_REGULARIZATION = 1e-5
#: Controls that enter the equations of motion linearly (the Hamiltonian is linear in them).
LINEAR_CONTROLS = ("roll_rate_rps", "throttle")


def regularization_weight(problem: Problem, tr: Transcription, smoothing: float | None) -> tuple[float, str]:
    """(weight, source): ``smoothing`` when given ("set"), else the default for a minimum-time problem
    with a free control that enters linearly ("default (free roll_rate_rps)"), else 0 ("none")."""
    if smoothing is not None:
        return float(smoothing), "set"
    linear = [tr.ct.names[i] for i in tr.free if tr.ct.names[i] in LINEAR_CONTROLS]
    if problem.objective == "min_time" and linear:
        return DEFAULT_REGULARIZATION, f"default (free {', '.join(linear)})"
    return 0.0, "none"


def solve_collocation(problem: Problem, formulation: str, nodes: int | None, guess: Guess, *, refine: int = 2,
                      refine_tol: float = 1e-5, tol: float = 1e-8, max_iter: int = 1000,
                      smoothing: float | None = None, progress: Callable[..., None] | None = None,
                      compile: bool = False,
                      max_time_s: float | None = None) -> tuple[CollocationResult, list[dict[str, Any]]]:
    """Solve on a uniform mesh of ``nodes`` intervals, then refine (see module).

    With ``nodes=None`` and a guess from an earlier solution in the same formulation, the solve
    starts on that solution's final mesh from its NLP point and multipliers (IPOPT warm start).
    ``smoothing=None`` is the default regularization (:func:`regularization_weight`).
    ``max_time_s`` bounds the wall time of all passes (IPOPT's ``max_wall_time`` with what is left,
    and no new pass once it is spent); a solve stopped by it or by ``max_iter`` is "budget exhausted",
    and a refinement pass stopped by it leaves the last converged pass as the answer.

    Returns the last result (``refinement`` says why refinement stopped: "tolerance met", "pass
    limit", "control switches", "time budget" or "not converged"; ``regularization`` the weight, its
    source and its value at the answer) and the mesh history (one dict per solve: intervals,
    iterations, status, t_f, solve time, the largest interval error estimate, switch intervals).
    """
    t_start = _clock()
    deadline = None if max_time_s is None else t_start + float(max_time_s)

    def left() -> float | None:
        return None if deadline is None else deadline - _clock()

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
        assert guess.t_scale is not None  # (a guess with scales carries its time scale)
        tr.t_scale = float(guess.t_scale)  # a warm start keeps the earlier scaling (and so its compiled NLP)
    weight, source = regularization_weight(problem, tr, smoothing)
    tr.smoothing, tr.smoothing_kind = weight, ("points" if smoothing is not None else "rate")
    kind = tr.smoothing_kind if weight > 0 else "none"
    # a switch interval is not split below a quarter of the first mesh's smallest interval
    min_width = 0.25 * float(np.min(np.diff(mesh)))
    w0 = tr.initial_vector(guess)
    history: list[dict[str, Any]] = []
    mult = None
    if warm is not None and warm["nlp_vector"].size == w0.size and scales is not None:
        w0 = warm["nlp_vector"]
        mult = warm["multipliers"]  # used by solve_once only if the constraints are the same
    res = solve_once(tr, w0, tol=tol, max_iter=max_iter, progress=progress, setup_start=t_start, compile=compile,
                     warm=mult, max_wall_time_s=left())
    stop = "not converged"
    for pass_no in range(refine + 1):
        if res.status != "converged":
            history.append(_entry(res, None, 0))
            break
        assert res.nlp_vector is not None  # (a converged solve has its point)
        t_err = time.perf_counter()
        errs = interval_errors(tr, res.states, res.controls, res.final_time_s,
                               tr.params_of(res.nlp_vector).get("phase_fraction"))
        res.timings["interval_errors_s"] = time.perf_counter() - t_err
        res.interval_errors = errs
        # a switch limits refinement unless a problem's own smoothing makes its arcs ramps the mesh can
        # resolve (the registered problems: their meshes are as before)
        switches = switch_intervals(tr, res.controls) if tr.smoothing_kind == "rate" or tr.smoothing == 0 \
            else np.zeros(tr.n_int, dtype=bool)
        history.append(_entry(res, float(np.max(errs)), int(np.sum(switches))))
        if float(np.max(errs)) <= refine_tol:
            stop = "tolerance met"
            break
        if pass_no == refine:
            stop = "pass limit"
            break
        new_mesh = refine_mesh(tr.mesh, errs, refine_tol, switches=switches, min_width=min_width)
        if new_mesh.size == tr.mesh.size:
            stop = "control switches"  # the intervals still above tolerance hold a switch, at its smallest width
            break
        remaining = left()
        if remaining is not None and remaining <= 0:
            stop = "time budget"
            break
        tr_new = Transcription(problem, formulation, new_mesh, scales=tr.scales, boundary_tau=tr.boundary_tau)
        tr_new.t_scale = tr.t_scale
        tr_new.smoothing, tr_new.smoothing_kind = tr.smoothing, tr.smoothing_kind
        s_old = tr.point_fractions()
        s_new = tr_new.point_fractions()
        X = np.column_stack([np.interp(s_new, s_old, res.states[:, i]) for i in range(tr.n_x)])
        U = np.array([np.interp(s_new, s_old, res.controls[:, i]) for i in tr.free]).reshape(tr.n_u, -1)
        par = list(tr.params_of(res.nlp_vector).values())
        nxt = solve_once(tr_new, tr_new.pack(X, U, res.final_time_s, par), tol=tol, max_iter=max_iter,
                         progress=progress, mu_init=1e-3, compile=compile, max_wall_time_s=remaining)
        if nxt.status == "budget exhausted" and nxt.ipopt_status == "Maximum_WallTime_Exceeded":
            history.append(_entry(nxt, None, 0))
            stop = "time budget"  # the last converged pass stays the answer
            break
        tr, res = tr_new, nxt
    res.refinement = stop
    res.regularization = {"weight": weight, "kind": kind, "source": source,
                          "penalty": res.regularization_penalty}
    return res, history


def _entry(res: CollocationResult, err: float | None, switches: int) -> dict[str, Any]:
    return {"compiled": res.compiled, "intervals": int(res.mesh.size - 1), "status": res.status,
            "ipopt_status": res.ipopt_status, "iterations": res.iterations, "final_time_s": res.final_time_s,
            "objective": res.objective, "solve_time_s": res.solve_time_s, "setup_time_s": res.setup_time_s,
            "max_constraint_violation": res.max_constraint_violation, "max_interval_error": err,
            "switch_intervals": switches, "regularization_penalty": res.regularization_penalty,
            "timings_s": res.timings}

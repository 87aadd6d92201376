"""One IPOPT solve of a collocation NLP (virtual machine or compiled), and its result."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from .transcription import Transcription

__all__ = ["CollocationResult", "solve_once", "IPOPT_STATUS"]

# IPOPT's "Infeasible_Problem_Detected" is local infeasibility (it converged to a point that
# minimizes the violation), not a proof: a feasible problem can end there from a poor start, so it
# is "not converged"; "infeasible" is kept for the energy-bound proof.
# An iteration or time limit is a budget stop: "budget exhausted", never "not converged".
IPOPT_STATUS = {"Solve_Succeeded": "converged", "Solved_To_Acceptable_Level": "converged",
                "Maximum_Iterations_Exceeded": "budget exhausted", "Maximum_CpuTime_Exceeded": "budget exhausted",
                "Maximum_WallTime_Exceeded": "budget exhausted"}


@dataclass
class CollocationResult:
    """One NLP solve on one mesh (SI arrays at the 2N+1 collocation points)."""

    status: str               # "converged", "budget exhausted", "not converged"
    ipopt_status: str
    iterations: int
    solve_time_s: float
    setup_time_s: float
    final_time_s: float
    objective: float
    t_s: np.ndarray           # (2N+1,)
    states: np.ndarray        # (2N+1, n)
    controls: np.ndarray      # (2N+1, m) full control vectors (fixed ones included)
    mesh: np.ndarray          # (N+1,) fractions of t_f
    max_constraint_violation: float   # scaled NLP constraints and bounds
    interval_errors: np.ndarray | None = None
    nlp_vector: np.ndarray | None = field(default=None, repr=False)
    multipliers: dict[str, np.ndarray] | None = field(default=None, repr=False)
    transcription: "Transcription | None" = field(default=None, repr=False)
    compiled: dict[str, Any] | None = None
    #: the control-rate regularization's value at the answer (it is in the NLP objective, not in ``objective``)
    regularization_penalty: float = 0.0
    #: why mesh refinement stopped, and the regularization (set by the refinement loop)
    refinement: str | None = None
    regularization: dict[str, Any] | None = None
    #: wall times of this solve's parts (s): set-up before the NLP graph, the graph, the solver, IPOPT
    timings: dict[str, float] = field(default_factory=dict)



class _Progress:
    """An IPOPT iteration callback that reports (iteration, objective, infeasibility)."""

    def __new__(cls, tr: Transcription, lbg: np.ndarray, ubg: np.ndarray, report: Callable[..., object]):  # a true return stops IPOPT
        import casadi as ca

        class Callback(ca.Callback):
            def __init__(self) -> None:
                ca.Callback.__init__(self)
                self.n = 0
                self.construct("progress", {})

            def get_n_in(self) -> int:
                return ca.nlpsol_n_out()

            def get_n_out(self) -> int:
                return 1

            def get_name_in(self, i: int) -> str:
                return ca.nlpsol_out(i)

            def get_name_out(self, i: int) -> str:
                return "ret"

            def get_sparsity_in(self, i: int) -> Any:
                name = ca.nlpsol_out(i)
                if name == "f":
                    return ca.Sparsity.scalar()
                if name in ("x", "lam_x"):
                    return ca.Sparsity.dense(tr.n_w)
                if name in ("g", "lam_g"):
                    return ca.Sparsity.dense(lbg.size)
                return ca.Sparsity(0, 0)

            def eval(self, arg: Any) -> list:
                gv = np.asarray(arg[ca.nlpsol_out().index("g")]).ravel()
                viol = float(np.max(np.maximum(lbg - gv, gv - ubg), initial=0.0))
                stop = report(self.n, float(arg[ca.nlpsol_out().index("f")]), viol)
                self.n += 1
                return [1 if stop else 0]  # non-zero: IPOPT stops (user requested stop)

        return Callback()


def _violation(w: np.ndarray, g: np.ndarray, nlp: dict[str, Any]) -> float:
    return float(max(np.max(np.maximum(nlp["lbg"] - g, g - nlp["ubg"]), initial=0.0),
                     np.max(np.maximum(nlp["lbx"] - w, w - nlp["ubx"]), initial=0.0)))


def solve_once(tr: Transcription, w0: np.ndarray, *, tol: float = 1e-8, max_iter: int = 1000,
               progress: Callable[..., None] | None = None, warm: dict[str, np.ndarray] | None = None,
               setup_start: float | None = None, mu_init: float | None = None,
               compile: bool = False, max_wall_time_s: float | None = None) -> CollocationResult:
    """Build and solve the NLP of ``tr`` from the scaled start ``w0`` (``compile``: with the NLP's
    functions compiled to C and cached, :mod:`allattitude.optimize.compiled`; ``max_wall_time_s``:
    IPOPT's ``max_wall_time``, a stop there is "budget exhausted")."""
    import casadi as ca

    from .memo import GRAPHS, SOLVERS, fingerprint

    t_setup = time.perf_counter() if setup_start is None else setup_start
    t_build = time.perf_counter()
    # the same transcription: its NLP from memory, and with the same options its solver object (a
    # solve with a progress callback builds its own: the callback is one of the options)
    graph_key = fingerprint("collocation", tr.problem, tr.formulation, tr.mesh, tr.scales, tr.t_scale, tr.smoothing,
                            tr.smoothing_kind, tr.boundary_tau)
    nlp = GRAPHS.get(graph_key, tr.build)
    t_built = time.perf_counter()
    if warm is not None and (warm["lam_g0"].size != nlp["lbg"].size or warm["lam_x0"].size != w0.size):
        warm = None  # another problem's constraints: start from the point alone
    opts: dict[str, Any] = {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes",
                            "ipopt.max_iter": int(max_iter), "ipopt.tol": float(tol)}
    if warm is not None:
        # the start is an earlier optimum with its multipliers: a small initial barrier lets IPOPT
        # stay near it (reversal +2 % speed: mu_init 1e-4 -> 12 iterations, 1e-6 -> 6, same answer)
        opts.update({"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-6,
                     "ipopt.warm_start_bound_push": 1e-6, "ipopt.warm_start_mult_bound_push": 1e-6})
    if max_wall_time_s is not None:
        opts["ipopt.max_wall_time"] = max(float(max_wall_time_s), 1e-6)
    if mu_init is not None and warm is None:  # a start near the answer: begin with a small barrier
        opts["ipopt.mu_init"] = float(mu_init)
    solver_key = None if graph_key is None else fingerprint(graph_key, compile, opts)
    if progress is not None:
        cb = _Progress(tr, nlp["lbg"], nlp["ubg"], progress)
        opts["iteration_callback"] = cb
        solver_key = None
    hit = SOLVERS.take(solver_key)  # (taken out while it runs: never shared by two threads)
    if hit is not None:
        solver, compiled_from = hit
    elif compile:
        from .compiled import compiled_nlp_path

        so, cached = compiled_nlp_path(nlp["nlp"], lambda: ca.nlpsol("collocation", "ipopt", nlp["nlp"], opts))
        solver = ca.nlpsol("collocation", "ipopt", str(so), opts)
        compiled_from = {"shared_object": str(so), "was_cached": cached}
    else:
        solver, compiled_from = ca.nlpsol("collocation", "ipopt", nlp["nlp"], opts), None
    args = {"x0": w0, "lbx": nlp["lbx"], "ubx": nlp["ubx"], "lbg": nlp["lbg"], "ubg": nlp["ubg"]}
    if warm is not None:
        args.update(warm)
    t0 = time.perf_counter()
    out = solver(**args)
    t1 = time.perf_counter()
    stats = solver.stats()
    SOLVERS.put(solver_key, (solver, None if compiled_from is None else {**compiled_from, "was_cached": True}))
    # where the time went: the NLP graph, the solver object (a compiled one: key, compile or load),
    # and IPOPT's own split of its wall time between the function evaluations and the rest
    timings = {"before_build_s": t_build - t_setup, "build_s": t_built - t_build, "create_solver_s": t0 - t_built,
               "ipopt_s": t1 - t0}
    for name in ("nlp_f", "nlp_g", "nlp_grad_f", "nlp_jac_g", "nlp_hess_l"):
        if f"t_wall_{name}" in stats:
            timings[f"ipopt_{name}_s"] = float(stats[f"t_wall_{name}"])
    w = np.asarray(out["x"]).ravel()
    g = np.asarray(out["g"]).ravel()
    X, U, tf = tr.unpack(w)
    ipopt = str(stats.get("return_status", "unknown"))
    status = IPOPT_STATUS.get(ipopt, "not converged")
    if not np.all(np.isfinite(w)):
        status = "not converged"
    res = CollocationResult(status=status, ipopt_status=ipopt, iterations=int(stats.get("iter_count", -1)),
                            solve_time_s=t1 - t0, setup_time_s=t0 - t_setup, final_time_s=tf,
                            objective=(tf if tr.problem.objective == "min_time"
                                       else float(X[0, tr.st.index("mass_kg")] - X[-1, tr.st.index("mass_kg")])),
                            t_s=tr.point_times(tf, tr.params_of(w).get("phase_fraction")), states=X, controls=U,
                            mesh=tr.mesh.copy(),
                            max_constraint_violation=_violation(w, g, nlp), nlp_vector=w)
    res.multipliers = {"lam_x0": np.asarray(out["lam_x"]).ravel(), "lam_g0": np.asarray(out["lam_g"]).ravel()}
    res.compiled = compiled_from
    res.regularization_penalty = tr.regularization_value(w)
    res.transcription = tr
    res.timings = timings
    return res

"""SQP on the shooting map (:mod:`allattitude.optimize.shooting`): the penalty-weight runs, budgets.

SLSQP (SciPy) gets the map's values alone at its line-search points and values with the exact
reverse-mode Jacobian, from one evaluation, at its iterates (:class:`_Evaluator`, memoized by z);
IPOPT (``solver="ipopt"``) takes the same graph.  Every run has an iteration budget (per penalty
weight) and may have a wall-time budget: a run that uses one up ends "budget exhausted" with
what it reached.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from ..errors import ConfigError
from .blas import single_threaded_blas
from .guess import Guess
from .problem import Problem
from .shooting import SOLVERS, Shooting, ShootingResult

__all__ = ["BUDGET_EXHAUSTED", "PENALTY_WEIGHTS", "close_weight", "final_status", "solve_shooting"]


def _violation(g: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float:
    return float(np.max(np.maximum(lo - g, g - hi), initial=0.0))


class _BudgetExhausted(Exception):
    """Raised inside SLSQP's callbacks when the wall-time budget is used up."""


#: the status of a run stopped by its iteration or wall-time budget
BUDGET_EXHAUSTED = "budget exhausted"

#: The penalty weights, raised tenfold while a penalty is above its tolerance.  The schedule starts
#: at 1e3: from a guess that (nearly) meets the path bounds, a lower first weight lets SLSQP trade
#: bound violation for objective and then climb back, measured (one BLAS thread, CPU) on the
#: min-time climb from its collocation optimum, 21 nodal points: from 10, 465 iterations, 8.0 s,
#: 321.2979 s; from 1e3, 55 iterations, 1.2 s, 321.2979 s.  Vertical roll (quaternion, 17): from 10,
#: 156 iterations, 6.8 s; from 1e3, 114, 4.5 s, both 12.8994 s.  From flown maneuvers (200 steps)
#: either start converges to the same t_f: split-s 9/9 iterations, zoom-climb 70/132, vertical
#: roll (push-over scenario) 155/142.
PENALTY_WEIGHTS = (1e3, 1e4, 1e5, 1e6)


def close_weight(history: list[dict[str, Any]], info: dict[str, Any], b: dict[str, Any], z: np.ndarray, w: float,
                 t_scale: float, penalty_tol: float, deadline: float | None,
                 **extra: Any) -> tuple[dict[str, Any], bool]:
    """Record one penalty-weight run in ``history``; (info, whether to stop the weight schedule).

    The schedule stops when the run did not converge, when its penalties are below ``penalty_tol``,
    or when the wall-time deadline has passed (then the status is "budget exhausted").  ``extra``
    entries (e.g. multiple shooting's continuity defect) join the record.
    """
    pen = np.asarray(b["penalties"](z)).ravel()
    g = np.asarray(b["constraints"](z)[0]).ravel()
    history.append({"penalty_weight": w, "status": info["status"], "message": info["message"],
                    "iterations": info["iterations"], "final_time_s": float(z[-1] * t_scale),
                    "max_penalty": float(np.max(pen, initial=0.0)),
                    "max_constraint_violation": _violation(g, b["lbg"], b["ubg"]), **extra})
    if info["status"] != "converged" or float(np.max(pen, initial=0.0)) <= penalty_tol:
        return info, True
    if deadline is not None and time.perf_counter() > deadline:
        history[-1]["status"] = BUDGET_EXHAUSTED
        return {**info, "status": BUDGET_EXHAUSTED, "message": "wall-time budget used up"}, True
    return info, False


def final_status(info: dict[str, Any], b: dict[str, Any], z: np.ndarray, tf: float, *, solver: str, iterations: int,
                 t0: float, max_iter: int, max_time_s: float | None, history: list[dict[str, Any]],
                 penalty_tol: float) -> tuple[str, str, np.ndarray, np.ndarray]:
    """(status, solver text, penalties, constraints) at the end of a shooting solve (single or multiple).

    A run the solver calls converged whose penalties are still above ``penalty_tol`` is "not
    converged"; a budget stop says what was reached (``solver`` names the iterations: "SQP", "IPOPT").
    """
    pen = np.asarray(b["penalties"](z)).ravel()
    g = np.asarray(b["constraints"](z)[0]).ravel()
    status = info["status"]
    if status == "converged" and float(np.max(pen, initial=0.0)) > penalty_tol:
        status = "not converged"  # the penalties never fell below their tolerance
    text = info["message"]
    if status == BUDGET_EXHAUSTED:  # what was reached: the last accepted iterate
        budget = f"{max_time_s:g} s" if max_time_s is not None else "none"
        text = (f"{info['message']} after {iterations} {solver} iterations and {time.perf_counter() - t0:.3g} s "
                f"(budget: {max_iter} iterations per penalty weight, wall time {budget}; reached "
                f"t_f {float(tf):.6g} s, constraint violation {_violation(g, b['lbg'], b['ubg']):.2g}, "
                f"largest penalty {float(np.max(pen, initial=0.0)):.2g} at weight "
                f"{history[-1]['penalty_weight']:g})")
    return status, text, pen, g


class _Evaluator:
    """The shooting map for SLSQP, memoized by z: the values alone at a new point (a line-search
    trial), values and Jacobian together when a derivative is asked for (an accepted iterate);
    nothing is evaluated twice at the same z.  Past ``deadline`` (``time.perf_counter()``) a new
    evaluation raises :class:`_BudgetExhausted`."""

    def __init__(self, b: dict[str, Any], deadline: float | None):
        self.values_fn, self.all_fn = b["values"], b["all"]
        self.deadline = deadline
        self.key: bytes | None = None
        self.v = np.zeros(0)
        self.J: np.ndarray | None = None
        self.n_values = 0       # points evaluated (values, with or without the Jacobian)
        self.n_jacobians = 0    # of them with the Jacobian

    def _check(self) -> None:
        if self.deadline is not None and time.perf_counter() > self.deadline:
            raise _BudgetExhausted

    def values(self, z: np.ndarray) -> np.ndarray:
        key = z.tobytes()
        if key != self.key:
            self._check()
            self.v = np.asarray(self.values_fn(z)).ravel()
            self.key, self.J = key, None
            self.n_values += 1
        return self.v

    def jacobian(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        key = z.tobytes()
        if key != self.key or self.J is None:
            self._check()
            v, jac = self.all_fn(z)
            if key != self.key:
                self.n_values += 1
            self.key, self.v = key, np.asarray(v).ravel()
            self.J = np.asarray(jac.full() if hasattr(jac, "full") else jac)
            self.n_jacobians += 1
        return self.v, self.J


def _run_slsqp(b: dict[str, Any], z0: np.ndarray, w: float, tol: float, max_iter: int,
               progress: Callable[..., None] | None, it0: int,
               deadline: float | None = None) -> tuple[np.ndarray, dict[str, Any]]:
    from scipy.optimize import Bounds, minimize

    ev = _Evaluator(b, deadline)
    lo, hi = b["lbg"], b["ubg"]
    eq = np.isclose(lo, hi)
    low = ~eq & np.isfinite(lo)
    up = ~eq & np.isfinite(hi)
    constraints = []
    if np.any(eq):
        constraints.append({"type": "eq", "fun": lambda z: ev.values(z)[2:][eq] - lo[eq],
                            "jac": lambda z: ev.jacobian(z)[1][2:][eq]})
    if np.any(low):
        constraints.append({"type": "ineq", "fun": lambda z: ev.values(z)[2:][low] - lo[low],
                            "jac": lambda z: ev.jacobian(z)[1][2:][low]})
    if np.any(up):
        constraints.append({"type": "ineq", "fun": lambda z: hi[up] - ev.values(z)[2:][up],
                            "jac": lambda z: -ev.jacobian(z)[1][2:][up]})
    state: dict[str, Any] = {"n": it0, "z": np.asarray(z0, dtype=float)}

    def callback(z: np.ndarray) -> None:
        state["z"] = np.array(z, dtype=float)  # the last accepted iterate: what a budget stop reports
        if progress is not None:
            v = ev.values(z)
            progress(state["n"], float(v[0]), _violation(v[2:], lo, hi))
        state["n"] += 1

    def counts() -> dict[str, int]:
        return {"f_evals": ev.n_values, "g_evals": ev.n_jacobians}

    try:
        res = minimize(lambda z: float(ev.values(z)[0] + w * ev.values(z)[1]), z0,
                       jac=lambda z: ev.jacobian(z)[1][0] + w * ev.jacobian(z)[1][1], method="SLSQP",
                       bounds=Bounds(b["lbz"], b["ubz"]), constraints=constraints,
                       options={"maxiter": int(max_iter), "ftol": float(tol)}, callback=callback)
    except _BudgetExhausted:
        return state["z"], {"status": BUDGET_EXHAUSTED, "message": "wall-time budget used up",
                            "iterations": state["n"] - it0, **counts()}
    # SLSQP's mode 4 ("inequality constraints incompatible") is a failed linearized subproblem, not
    # a proof of infeasibility (the energy bound gives that status): "not converged", with its message
    status = {0: "converged", 9: BUDGET_EXHAUSTED, 8: "not converged"}.get(int(res.status), "not converged")
    message = str(res.message) if status != BUDGET_EXHAUSTED else f"iteration budget ({max_iter}) used up"
    return np.asarray(res.x), {"status": status, "message": message, "iterations": int(res.nit), **counts()}


def _run_ipopt(b: dict[str, Any], z0: np.ndarray, w: float, tol: float, max_iter: int,
               deadline: float | None = None) -> tuple[np.ndarray, dict]:
    import casadi as ca

    from .collocation import _IPOPT_STATUS

    opts: dict[str, Any] = {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes", "ipopt.max_iter": int(max_iter),
            "ipopt.tol": float(tol)}
    if deadline is not None:
        opts["ipopt.max_wall_time"] = max(deadline - time.perf_counter(), 1e-3)
    nlp = {"x": b["z"], "f": b["obj"] + w * b["pen"], "g": b["g"]}
    s = ca.nlpsol("shooting", "ipopt", nlp, opts)
    out = s(x0=z0, lbx=b["lbz"], ubx=b["ubz"], lbg=b["lbg"], ubg=b["ubg"])
    st = s.stats()
    ret = str(st.get("return_status"))
    status = BUDGET_EXHAUSTED if ret.startswith("Maximum_") else _IPOPT_STATUS.get(ret, "not converged")
    return np.asarray(out["x"]).ravel(), {"status": status, "message": ret,
                                          "iterations": int(st.get("iter_count", -1)),
                                          "f_evals": int(st.get("n_call_nlp_f", 0)),
                                          "g_evals": int(st.get("n_call_nlp_jac_g", 0))}


def solve_shooting(problem: Problem, formulation: str, nodes: int, guess: Guess, *, steps: int = 400,
                   interpolation: str = "linear", solver: str = "slsqp", tol: float = 1e-9, max_iter: int = 500,
                   penalty_weights: tuple[float, ...] = PENALTY_WEIGHTS,
                   penalty_tol: float = 1e-7, compile: bool | None = False, max_time_s: float | None = None,
                   progress: Callable[..., None] | None = None) -> ShootingResult:
    """Optimize the nodal controls of ``problem`` by SQP on the RK4 shooting map (see module).

    ``compile``: the RK4 step and its reverse derivatives as C compiled by the system compiler
    and cached on disk (:meth:`Shooting.build`; True, False, or None: where it pays).  The
    Jacobian is exact reverse-mode AD through the integration (one adjoint direction per
    constraint row: a handful, against one forward direction per nodal value); SLSQP gets the
    values alone at its line-search points and values with the Jacobian, from one evaluation,
    at its iterates.

    Budgets: ``max_iter`` SQP iterations per penalty weight and ``max_time_s`` seconds of wall
    time in all; a run that uses either up ends with the status "budget exhausted", reporting the
    last accepted iterate (its t_f, constraint violation and penalties).
    """
    if solver not in SOLVERS:
        raise ConfigError(f"shooting: solver {solver!r} unknown; valid: {', '.join(SOLVERS)}")
    if compile and solver != "slsqp":
        raise ConfigError("shooting: compile applies to the SLSQP evaluations (IPOPT builds its own functions)")
    t0 = time.perf_counter()
    deadline = None if max_time_s is None else t0 + float(max_time_s)
    sh = Shooting(problem, formulation, nodes, steps, interpolation)
    z = sh.initial_vector(guess)
    b = sh.build(compile=(False if solver != "slsqp" else compile))
    compiled_from = b["compiled"]
    history: list[dict[str, Any]] = []
    info: dict[str, Any] = {}
    its = fe = ge = 0
    with single_threaded_blas():  # SLSQP's small QPs: OpenBLAS's idle threads cost more than they give
        for w in penalty_weights:
            if solver == "slsqp":
                z, info = _run_slsqp(b, z, w, tol, max_iter, progress, its, deadline)
            else:
                z, info = _run_ipopt(b, z, w, tol, max_iter, deadline)
            its += max(info["iterations"], 0)
            fe += info["f_evals"]
            ge += info["g_evals"]
            info, done = close_weight(history, info, b, z, w, sh.t_scale, penalty_tol, deadline)
            if done:
                break
    X, U, tf = b["trajectory"](z)
    params = sh.params_of(z)
    t = sh.times(float(tf), params.get("phase_fraction"))
    status, solver_status, pen, g = final_status(info, b, z, float(tf), solver="SQP", iterations=its, t0=t0,
                                                 max_iter=max_iter, max_time_s=max_time_s, history=history,
                                                 penalty_tol=penalty_tol)
    Xn = np.asarray(X).T
    Un = np.asarray(U).T
    events: list[dict[str, Any]] = []
    bank = None
    if sh.spec is not None:
        V, A = (np.asarray(a) for a in b["view"](z))
        Xn, bank = V[:-1].T, V[-1]
        events = _events(sh.spec.aux_names, A, t)
    node_idx = np.searchsorted(sh.tau, sh.tau_nodes)
    return ShootingResult(status=status, solver_status=solver_status, iterations=its, function_evaluations=fe,
                          gradient_evaluations=ge, solve_time_s=time.perf_counter() - t0, final_time_s=float(tf),
                          objective=float(tf) if problem.objective == "min_time"
                          else float(Xn[0, sh.st.index("mass_kg")] - Xn[-1, sh.st.index("mass_kg")]),
                          t_s=t, states=Xn, controls=Un, max_constraint_violation=_violation(g, b["lbg"], b["ubg"]),
                          penalties={k: float(v) for k, v in zip(sh.path_keys, pen)}, parameters=params,
                          node_times_s=t[node_idx], node_values=Un[node_idx], history=history, setup=sh,
                          events=events, bank_rad=bank, compiled=compiled_from)


def _events(names: tuple[str, ...], aux: np.ndarray, t: np.ndarray) -> list[dict[str, Any]]:
    """The events of a hybrid run, read from its aux rows: set changes and bank-offset flips, each
    with the grid interval it lies in."""
    out = []
    im = names.index("mode") if "mode" in names else None
    io = names.index("bank_offset_rad")
    for k in range(aux.shape[1] - 1):
        if im is not None and round(aux[im, k]) != round(aux[im, k + 1]):
            out.append({"event": f"set {round(aux[im, k])} -> set {round(aux[im, k + 1])}",
                        "t_s": [float(t[k]), float(t[k + 1])]})
        jump = float(np.remainder(aux[io, k + 1] - aux[io, k] + np.pi, 2 * np.pi) - np.pi)
        if abs(jump) > 1e-9:
            out.append({"event": "dummy-control offset " + f"{np.degrees(jump):+.4g} deg",
                        "t_s": [float(t[k]), float(t[k + 1])]})
    return out

"""Multiple shooting: the thesis's parameter optimization with the state continued across segments.

The same nodal-point controls, normalized time, penalty states and terminal conditions as the
single shooting of :mod:`allattitude.optimize.shooting` (and the same RK4 step on the same
grid: :meth:`Shooting.integrate <allattitude.optimize.shooting.Shooting.integrate>` is the one
thing replaced), but the grid of K RK4 steps is cut into ``segments`` pieces and each piece
starts from its own state, a decision variable:

* segment j covers grid steps [k_j, k_{j+1}) with k_j = round(j K / segments); its initial
  state s_j (scaled by the state scales of the guess, as collocation scales its states) is a
  variable for j >= 1; segment 0 starts from the problem's initial state;
* the continuity of the state is a set of equality constraints, (x_j(end) - s_{j+1}) / scale
  = 0; the penalty states are not variables: each segment integrates its own from zero and the
  totals are carried forward by addition (they never feed back into the state);
* the variables s_j start from the guess's states at the segment boundaries, so a guess that
  reaches the terminal conditions (the straight guess does, by construction) gives IPOPT a start
  that is feasible in the terminal conditions and infeasible only in the continuity, where the
  single-shooting map from the same controls would have flown far from them;
* the NLP -- variables, objective t_f + w * penalty, continuity and terminal constraints -- is one
  CasADi graph; IPOPT (``nlpsol``) gets the exact Jacobian and Hessian of the Lagrangian by AD,
  and the constraint Jacobian is block-sparse (a segment's continuity rows read its own initial
  state and the nodal values of its own stretch of time, t_f and the parameters);
* the penalty weight w is a parameter of that NLP, raised tenfold between IPOPT runs (each warm
  from the last) until every penalty is below ``penalty_tol``, as in single shooting.

``segments=1`` is single shooting solved by IPOPT.  The formulations whose state or bank jumps
during flight (the mu-controlled inertial and two-system methods with their dummy control and
located events) are refused: a segment starting past a jump would need the discrete mode as a
variable.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from ..errors import ConfigError
from .blas import single_threaded_blas
from .guess import Guess
from .hybrid import HYBRID_FORMULATIONS
from .problem import Problem
from .problem_setup import _SCALE_FLOOR
from .shooting import Shooting, ShootingResult
from .sqp import BUDGET_EXHAUSTED, PENALTY_WEIGHTS, close_weight, final_status

__all__ = ["DEFAULT_SEGMENTS", "MultipleShooting", "check_multiple_shooting", "check_segments", "solve_multiple_shooting"]

#: Segments when none is asked for (at most the nodal points); see docs/optimization.md for the measurement.
DEFAULT_SEGMENTS = 8


def check_multiple_shooting(formulation: str) -> None:
    """A :class:`ConfigError` for the formulations multiple shooting does not take (see module)."""
    if formulation in HYBRID_FORMULATIONS:
        raise ConfigError(f"multiple shooting: formulation {formulation!r} flies the dummy control, whose bank "
                          "offset (and equation set) jump during flight; multiple shooting takes the single-set "
                          "formulations (quaternion, euler, vertical_plane); method shooting takes this one")


def check_segments(segments: Any, n_nodes: int) -> int:
    """``segments`` if it is an integer from 1 to ``n_nodes``, else a :class:`ConfigError` naming it."""
    if isinstance(segments, bool) or not isinstance(segments, (int, np.integer)) or not 1 <= segments <= n_nodes:
        raise ConfigError(f"segments {segments!r}: multiple shooting's segments must be an integer from 1 to the "
                          f"nodal points per control ({n_nodes})")
    return int(segments)


class MultipleShooting(Shooting):
    """The multiple-shooting NLP of ``problem`` in ``formulation`` (see module).

    Parameters
    ----------
    n_nodes, steps, interpolation
        As :class:`~allattitude.optimize.shooting.Shooting`.
    segments : int
        Shooting segments, 1 to ``n_nodes`` (and at most the RK4 steps).
    """

    def __init__(self, problem: Problem, formulation: str, n_nodes: int, segments: int, steps: int = 400,
                 interpolation: str = "linear"):
        check_multiple_shooting(formulation)
        super().__init__(problem, formulation, n_nodes, steps, interpolation)
        self.segments = check_segments(segments, n_nodes)
        if self.segments > self.K:
            raise ConfigError(f"segments {segments}: more segments than RK4 steps ({self.K}); raise steps")
        #: grid index of each segment's start, and K at the end
        self.bounds_k = [round(j * self.K / self.segments) for j in range(self.segments + 1)]
        self.scales = np.ones(self.n_x)

    second_order = True  # compiled: IPOPT's exact Hessian through the compiled step

    @property
    def n_free_states(self) -> int:
        """The segments' initial states that are variables (all but the first segment's)."""
        return (self.segments - 1) * self.n_x

    @property
    def n_z(self) -> int:
        # [nodal values, parameters, segment states, t_f]: t_f stays last, as the shooting graph reads it
        return super().n_z + self.n_free_states

    @property
    def n_w(self) -> int:
        """The NLP's variables (the name IPOPT's progress callback reads)."""
        return self.n_z

    def _state_slice(self) -> slice:
        k = len(self.free) * self.n_nodes + len(self.par_names)
        return slice(k, k + self.n_free_states)

    # -- the start -----------------------------------------------------------------------------
    def initial_vector(self, guess: Guess) -> np.ndarray:
        """The single-shooting start of the guess's controls, and its states at the segment starts
        (the states also set the scales)."""
        from .quantities import state_from_quantities

        zs = super().initial_vector(guess)
        X = state_from_quantities(self.st, guess.quantities)       # sign-continuous quaternions along the guess
        floors = np.array([_SCALE_FLOOR.get(u, 1.0) for u in self.st.units])
        self.scales = np.maximum(np.max(np.abs(X), axis=0), floors)
        t = self.tau[self.bounds_k[1:-1]] * guess.final_time_s      # the guess's interior point is at tau = 1/2
        s = np.array([np.interp(t, guess.t_s, X[:, i]) for i in range(self.n_x)]).T   # (segments-1, nx)
        return np.concatenate([zs[:-1], (s / self.scales).ravel(), zs[-1:]])

    def _bounds(self) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = super()._bounds()
        slo = np.full((self.segments - 1, self.n_x), -np.inf)
        shi = np.full((self.segments - 1, self.n_x), np.inf)
        pr = self.problem
        for key in ("h_m", "speed_mps"):
            if key in pr.bounds and key in self.st.names:
                slo[:, self.st.index(key)], shi[:, self.st.index(key)] = pr.bounds[key]
        if "mass_kg" in self.st.names:
            slo[:, self.st.index("mass_kg")] = 1e-3 * pr.mass_kg
        return (np.concatenate([lo[:-1], (slo / self.scales).ravel(), lo[-1:]]),
                np.concatenate([hi[:-1], (shi / self.scales).ravel(), hi[-1:]]))

    # -- the graph -----------------------------------------------------------------------------
    def integrate(self, step: Any, z: Any, xa0: Any, U: Any, Um: Any, facs: Any) -> tuple[Any, list, list, list]:
        """The grid trajectory segment by segment, and the continuity rows (see module)."""
        ca = self._ca
        nx, npen = self.n_x, len(self.path_keys)
        S = ca.reshape(z[self._state_slice()], nx, self.segments - 1) if self.segments > 1 else None
        sc = ca.DM(self.scales)
        dtau = ca.DM(np.diff(self.tau)).T
        acc: dict[int, Any] = {}
        cols, cons = [xa0], []
        start, pen = xa0, ca.DM.zeros(npen)
        for j in range(self.segments):
            a, b = self.bounds_k[j], self.bounds_k[j + 1]
            if b - a not in acc:
                acc[b - a] = step.mapaccum(f"segment{b - a}", b - a)
            Xj = acc[b - a](start, U[:, a:b], Um[:, a:b], U[:, a + 1:b + 1], facs[:, a:b], dtau[:, a:b])
            if npen:
                Xj = ca.vertcat(Xj[:nx, :], Xj[nx:, :] + ca.repmat(pen, 1, b - a))
                pen = Xj[nx:, -1]
            cols.append(Xj)
            if S is not None and j + 1 < self.segments:
                s_next = S[:, j] * sc
                cons.append((Xj[:nx, -1] - s_next) / sc)
                start = ca.vertcat(s_next, ca.DM.zeros(npen))
        g = [cons[j][i] for j in range(len(cons)) for i in range(nx)]
        zeros = [0.0] * len(g)
        return ca.horzcat(*cols), g, zeros, list(zeros)

    def continuity_defects(self, z: np.ndarray, b: dict[str, Any]) -> float:
        """Largest scaled continuity defect at ``z``."""
        g = np.asarray(b["constraints"](z)[0]).ravel()[:self.n_free_states]
        return float(np.max(np.abs(g), initial=0.0))


def solve_multiple_shooting(problem: Problem, formulation: str, nodes: int, guess: Guess, *,
                            segments: int = DEFAULT_SEGMENTS, steps: int = 400, interpolation: str = "linear",
                            tol: float = 1e-8, max_iter: int = 1000,
                            penalty_weights: tuple[float, ...] = PENALTY_WEIGHTS,
                            penalty_tol: float = 1e-7, max_time_s: float | None = None, compile: bool | None = False,
                            progress: Callable[..., Any] | None = None) -> ShootingResult:
    """Optimize the nodal controls of ``problem`` by multiple shooting and IPOPT (see module).

    Budgets: ``max_iter`` IPOPT iterations per penalty weight and ``max_time_s`` seconds of wall
    time in all (IPOPT's ``max_wall_time``); a run that uses either up ends "budget exhausted",
    reporting the point it reached.

    ``compile``: the RK4 step with its first and second derivatives as compiled C (cached,
    :func:`~allattitude.optimize.compiled.compiled_with_derivatives`); IPOPT then gets the exact
    constraint Jacobian (0.11 s against 0.36 s on the virtual machine, zoom-climb, 8 segments) and
    the exact Hessian of the Lagrangian through the compiled step (0.87 s against 2.0 s).  Default (False):
    CasADi's virtual machine, exact Jacobian and exact Hessian of the Lagrangian.
    """
    import casadi as ca

    from .nlpsolve import IPOPT_STATUS, _Progress
    from .sqp import _violation

    t0 = time.perf_counter()
    deadline = None if max_time_s is None else t0 + float(max_time_s)
    ms = MultipleShooting(problem, formulation, nodes, segments, steps, interpolation)
    z = ms.initial_vector(guess)
    b = ms.build(compile=compile)  # None: where a C compiler is found (every formulation taken here is single-set)
    w_sym = ca.MX.sym("penalty_weight")
    nlp = {"x": b["z"], "p": w_sym, "f": b["obj"] + w_sym * b["pen"], "g": b["g"]}
    opts: dict[str, Any] = {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes",
                            "ipopt.max_iter": int(max_iter), "ipopt.tol": float(tol)}
    if b["compiled"] is not None:
        # the constraint Jacobian alone (with the objective's dense rows sliced off a joint Jacobian it
        # cost 0.79 s, alone 0.11 s: zoom-climb, 8 segments); the gradient by one reverse sweep; the
        # Hessian of the Lagrangian exact, through the step's compiled second derivatives
        f_expr = b["obj"] + w_sym * b["pen"]
        opts["jac_g"] = ca.Function("nlp_jac_g", [b["z"], w_sym], [b["g"], ca.jacobian(b["g"], b["z"])],
                                    ["x", "p"], ["g", "jac_g_x"])
        opts["grad_f"] = ca.Function("nlp_grad_f", [b["z"], w_sym], [f_expr, ca.gradient(f_expr, b["z"])],
                                     ["x", "p"], ["f", "grad_f_x"], {"ad_weight": 1.0})
    if deadline is not None:
        opts["ipopt.max_wall_time"] = deadline - t0  # and the callback below stops a later run at the deadline

    def report(it: int, obj: float, inf: float) -> bool:
        stop = bool(progress(it, obj, inf)) if progress is not None else False
        return stop or (deadline is not None and time.perf_counter() > deadline)

    if progress is not None or deadline is not None:
        opts["iteration_callback"] = _Progress(ms, b["lbg"], b["ubg"], report)  # type: ignore[arg-type]
    # one solver from the guess, one warm from the previous weight's optimum and multipliers
    solvers = {"cold": lambda: ca.nlpsol("multiple_shooting", "ipopt", nlp, opts),
               "warm": lambda: ca.nlpsol("multiple_shooting", "ipopt", nlp, {
                   **opts, "ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-6,
                   "ipopt.warm_start_bound_push": 1e-6, "ipopt.warm_start_mult_bound_push": 1e-6})}
    made: dict[str, Any] = {}
    history: list[dict[str, Any]] = []
    info: dict[str, Any] = {"status": "not converged", "message": "no IPOPT run"}
    its = fe = ge = 0
    lam: dict[str, np.ndarray] = {}
    for w in penalty_weights:
        kind = "warm" if lam else "cold"
        if kind not in made:
            made[kind] = solvers[kind]()
        solver = made[kind]
        with single_threaded_blas():
            out = solver(x0=z, p=w, lbx=b["lbz"], ubx=b["ubz"], lbg=b["lbg"], ubg=b["ubg"], **lam)
        st = solver.stats()
        ret = str(st.get("return_status"))
        z = np.asarray(out["x"]).ravel()
        lam = {"lam_x0": np.asarray(out["lam_x"]).ravel(), "lam_g0": np.asarray(out["lam_g"]).ravel()}
        status = IPOPT_STATUS.get(ret, "not converged")
        if ret == "User_Requested_Stop" and deadline is not None and time.perf_counter() > deadline:
            status, ret = BUDGET_EXHAUSTED, "Maximum_WallTime_Exceeded (stopped at the deadline)"
        if not np.all(np.isfinite(z)):
            status = "not converged"
        info = {"status": status, "message": ret, "iterations": int(st.get("iter_count", -1))}
        its += max(info["iterations"], 0)
        fe += int(st.get("n_call_nlp_f", 0))
        ge += int(st.get("n_call_nlp_jac_g", 0))
        info, done = close_weight(history, info, b, z, w, ms.t_scale, penalty_tol, deadline,
                                  max_continuity_defect=ms.continuity_defects(z, b))
        if done:
            break
    X, U, tf = b["trajectory"](z)
    tf = float(tf)
    params = ms.params_of(z)
    t = ms.times(tf, params.get("phase_fraction"))
    status, solver_status, pen, g = final_status(info, b, z, tf, solver="IPOPT", iterations=its, t0=t0,
                                                 max_iter=max_iter, max_time_s=max_time_s, history=history,
                                                 penalty_tol=penalty_tol)
    Xn, Un = np.asarray(X).T, np.asarray(U).T
    node_idx = np.searchsorted(ms.tau, ms.tau_nodes)
    im = ms.st.index("mass_kg")
    return ShootingResult(compiled=b["compiled"], status=status, solver_status=solver_status, iterations=its, function_evaluations=fe,
                          gradient_evaluations=ge, solve_time_s=time.perf_counter() - t0, final_time_s=tf,
                          objective=tf if problem.objective == "min_time" else float(Xn[0, im] - Xn[-1, im]),
                          t_s=t, states=Xn, controls=Un, max_constraint_violation=_violation(g, b["lbg"], b["ubg"]),
                          penalties={k: float(v) for k, v in zip(ms.path_keys, pen)}, parameters=params,
                          node_times_s=t[node_idx], node_values=Un[node_idx], history=history, setup=ms)

"""The collocation NLP built and compiled once, with the initial state as a CasADi parameter.

Closed-loop guidance (:mod:`allattitude.guidance`) re-solves the remaining problem from a measured
state many times a second.  Rebuilding the Hermite-Simpson NLP for each state would rebuild (and,
compiled, re-key) its graph every time; here the graph is built once, on the final mesh of the
nominal optimum and with its scaling, and the state at the start of the plan is the NLP parameter
``p`` (scaled like the states) tied to the first collocation point by ``x_0 - p = 0``.  What changes
from one re-solve to the next is only numbers passed at the call: ``p``, and the bounds of the
remaining duration (the problem's ``duration_s`` minus the elapsed time).  The compiled shared object
(:mod:`~allattitude.optimize.compiled`, keyed on the graph with its parameter) is therefore made or
loaded once.

A re-solve starts from the previous plan shifted in normalized time (the part still ahead, stretched
over [0, 1]; its multipliers moved the same way) with IPOPT's warm-start options (a small initial
barrier, small bound pushes): :meth:`ParametricNLP.shifted_start`.

The problem is re-solved with its initial bank no longer open (a measured state has its attitude);
its interior point, if any, is not supported (the phase boundary would have to move with the
horizon).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..errors import ConfigError
from .nlpsolve import IPOPT_STATUS
from .problem import Problem
from .solution import Solution
from .transcription import Transcription

__all__ = ["ParametricNLP", "ParametricTranscription", "Plan", "WARM_OPTIONS"]

#: IPOPT options of a warm re-solve from a shifted plan with its multipliers: a small initial barrier
#: and small pushes keep IPOPT near the start (the same values as a warm-started ``solve``).
WARM_OPTIONS = {"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-6, "ipopt.warm_start_bound_push": 1e-6,
                "ipopt.warm_start_mult_bound_push": 1e-6, "ipopt.warm_start_slack_bound_push": 1e-6}
#: The shortest remaining duration a re-solve may be given [s] (the problem's lower bound minus the
#: elapsed time can fall to zero or below).
MIN_REMAINING_S = 1e-2


class ParametricTranscription(Transcription):
    """:class:`Transcription` whose first collocation point is the parameter ``p`` (scaled state)."""

    def build(self) -> dict[str, Any]:
        out = super().build()
        ca = self._ca
        nx = self.n_x
        w = out["nlp"]["x"]
        p = ca.MX.sym("x0", nx)
        g = ca.vertcat(out["nlp"]["g"], w[:nx] - p)
        lbx, ubx = out["lbx"].copy(), out["ubx"].copy()
        # the first point is held by the parameter, not by bounds: a measured state slightly outside a
        # path bound (h, V) must not make the re-plan infeasible at t = 0
        lbx[:nx], ubx[:nx] = -np.inf, np.inf
        return {"nlp": {"x": w, "p": p, "f": out["nlp"]["f"], "g": g}, "lbx": lbx, "ubx": ubx,
                "lbg": np.concatenate([out["lbg"], np.zeros(nx)]), "ubg": np.concatenate([out["ubg"], np.zeros(nx)])}


@dataclass
class Plan:
    """One solve of the remaining problem: the plan from ``start_s`` (absolute time) on.

    ``t_s`` are absolute times of the 2N+1 collocation points, ``states`` (2N+1, n) and
    ``controls`` (2N+1, m, full control vectors) SI; ``duration_s`` the planned remaining time;
    ``status`` "converged", "budget exhausted" or "not converged"; ``solve_s`` / ``cpu_s`` the wall
    and CPU time of the IPOPT call.
    """

    start_s: float
    t_s: np.ndarray
    states: np.ndarray
    controls: np.ndarray
    duration_s: float
    status: str
    ipopt_status: str
    iterations: int
    solve_s: float
    cpu_s: float
    max_constraint_violation: float
    #: the NLP's objective at the answer (scaled: t_f / t_scale or fuel / mass scale, plus the regularization)
    nlp_objective: float
    nlp_vector: np.ndarray = field(repr=False)
    lam_x: np.ndarray = field(repr=False)
    lam_g: np.ndarray = field(repr=False)

    @property
    def end_s(self) -> float:
        return self.start_s + self.duration_s


class ParametricNLP:
    """The remaining problem of ``problem`` as one compiled NLP with its initial state as parameter.

    Parameters
    ----------
    problem : Problem
        Without an interior point.  Its initial bank is fixed (not open) in the re-solves.
    nominal : Solution
        A collocation solution of ``problem`` (its final mesh, scaling and regularization are used).
    compile : bool
        The NLP's functions compiled to C and cached (:mod:`~allattitude.optimize.compiled`).
    tol : float, optional
        IPOPT's tolerance (default the problem's).

    Raises
    ------
    ConfigError
        An interior point, or a nominal solution that is not a collocation answer of this formulation.
    """

    def __init__(self, problem: Problem, nominal: Solution, *, compile: bool = True, tol: float | None = None):
        if problem.interior:
            raise ConfigError(f"problem {problem.name!r}: re-planning a problem with an interior point is not "
                              "supported (its phase boundary would move with the horizon)")
        ws = nominal.warm_start
        if nominal.method != "collocation" or ws is None or ws.get("formulation") != nominal.formulation:
            raise ConfigError(f"problem {problem.name!r}: the parametric NLP needs a collocation solution "
                              f"(got method {nominal.method!r} without its NLP point)")
        self.problem = replace(problem, open_initial=())
        self.formulation = nominal.formulation
        tr = ParametricTranscription(self.problem, self.formulation, np.asarray(ws["mesh"], float),
                                     scales=np.asarray(nominal.details["scales"], float))
        tr.t_scale = float(nominal.details["t_scale"])
        reg = nominal.details.get("regularization") or {}
        tr.smoothing = float(reg.get("weight", 0.0))
        tr.smoothing_kind = reg.get("kind", "none") if tr.smoothing > 0 else "points"
        self.tr = tr
        self.tol = float(problem.solver_option("tol") if tol is None else tol)
        t0 = time.perf_counter()
        self.nlp = tr.build()
        self.build_s = time.perf_counter() - t0
        self.compile = bool(compile)
        self.compiled: dict[str, Any] | None = None
        self._solvers: dict[tuple[Any, ...], Any] = {}
        self._source: Any = self.nlp["nlp"]
        if self.compile:
            import casadi as ca

            from .compiled import compiled_nlp_path

            so, cached = compiled_nlp_path(self.nlp["nlp"], lambda: ca.nlpsol("parametric", "ipopt", self.nlp["nlp"],
                                                                                self._options(False, 10, None)))
            self._source = str(so)
            self.compiled = {"shared_object": str(so), "was_cached": cached}
        self.setup_s = time.perf_counter() - t0
        self._n_path = len(tr.path_function()[1])
        q = [tr.st.names.index(n) for n in ("q0", "q1", "q2", "q3") if n in tr.st.names]
        self._quat = q if len(q) == 4 else None

    # -- the solver objects (IPOPT's options are fixed at creation: one object per option set) --------
    def _options(self, warm: bool, max_iter: int, max_wall_time_s: float | None) -> dict[str, Any]:
        opts: dict[str, Any] = {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes",
                                "ipopt.max_iter": int(max_iter), "ipopt.tol": self.tol}
        if warm:
            opts.update(WARM_OPTIONS)
        if max_wall_time_s is not None:
            opts["ipopt.max_wall_time"] = max(float(max_wall_time_s), 1e-6)
        return opts

    def _solver(self, warm: bool, max_iter: int, max_wall_time_s: float | None) -> Any:
        import casadi as ca

        key = (warm, int(max_iter), max_wall_time_s)
        if key not in self._solvers:
            self._solvers[key] = ca.nlpsol("parametric", "ipopt", self._source,
                                           self._options(warm, max_iter, max_wall_time_s))
        return self._solvers[key]

    # -- states and starts -----------------------------------------------------------------------------
    def state_vector(self, initial: Any) -> np.ndarray:
        """The formulation's state vector (SI) of an :class:`~allattitude.flight.state.InitialState`
        (the simulator's own initial-state code, so the plant and the plan start alike)."""
        from ..flight.controls import ControlSchedule
        from ..flight.eom import Env, get_formulation

        env = Env(aircraft=self.problem.aircraft,
                  controls=ControlSchedule([0.0], [0.0], [1.0], bank_rad=[float(initial.bank_rad)]))
        y0, _ = get_formulation(self.formulation).initial(initial, initial.resolved_mass_kg(self.problem.aircraft),
                                                          env, 0.0)
        return np.asarray(y0, dtype=float)

    def start_from_solution(self, sol: Solution) -> np.ndarray:
        """The scaled NLP point of a collocation solution on this mesh (its states, free controls, t_f)."""
        tr = self.tr
        if sol.states.shape[0] != tr.n_pts:
            raise ConfigError(f"start: the solution has {sol.states.shape[0]} points, the NLP {tr.n_pts}")
        return tr.pack(sol.states, sol.controls[:, tr.free].T, sol.final_time_s)

    def shifted_start(self, plan: Plan, start_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(w0, lam_x0, lam_g0)``: ``plan`` from ``start_s`` on, stretched over normalized [0, 1].

        Point values (states, controls and their bound multipliers, path-constraint multipliers) are
        interpolated at the shifted point fractions, defect multipliers at the shifted interval
        midpoints; the terminal and initial-state multipliers are kept; t_f is what remains.
        """
        tr = self.tr
        nx, nu, M, N = tr.n_x, tr.n_u, tr.n_pts, tr.n_int
        a = min(max((start_s - plan.start_s) / plan.duration_s, 0.0), 1.0 - 1e-9)
        s_pts = tr.point_fractions()
        s_mid = 0.5 * (tr.mesh[:-1] + tr.mesh[1:])

        def at(cols: np.ndarray, s_old: np.ndarray) -> np.ndarray:  # rows sampled at s_old, moved by the shift
            s_new = a + (1.0 - a) * s_old
            return np.column_stack([np.interp(s_new, s_old, cols[:, j]) for j in range(cols.shape[1])]) \
                if cols.shape[1] else cols

        def points(v: np.ndarray) -> np.ndarray:
            nxm, num = nx * M, nu * M
            xs = at(v[:nxm].reshape(M, nx), s_pts).ravel()
            us = at(v[nxm:nxm + num].reshape(M, nu), s_pts).ravel()
            return np.concatenate([xs, us])

        remaining = plan.duration_s - (start_s - plan.start_s)
        w0 = np.concatenate([points(plan.nlp_vector), [max(remaining, MIN_REMAINING_S) / tr.t_scale]])
        lam_x = np.concatenate([points(plan.lam_x), plan.lam_x[-1:]])
        nd, npath = 2 * nx * N, self._n_path * M
        lg = plan.lam_g
        defects = at(lg[:nd].reshape(N, 2 * nx), s_mid).ravel()
        path = at(lg[nd:nd + npath].reshape(M, self._n_path), s_pts).ravel() if npath else lg[nd:nd]
        lam_g = np.concatenate([defects, path, lg[nd + npath:]])
        return w0, lam_x, lam_g

    # -- one solve ----------------------------------------------------------------------------------------
    def duration_bounds(self, elapsed_s: float) -> tuple[float, float]:
        """Bounds of the remaining duration after ``elapsed_s`` of flight [s]."""
        lo, hi = self.problem.bounds["duration_s"]
        return max(lo - elapsed_s, MIN_REMAINING_S), max(hi - elapsed_s, 2 * MIN_REMAINING_S)

    def solve(self, x0: np.ndarray, start_s: float, w0: np.ndarray, *, lam_x0: np.ndarray | None = None,
              lam_g0: np.ndarray | None = None, max_iter: int | None = None,
              max_wall_time_s: float | None = None) -> Plan:
        """Solve the remaining problem from the SI state ``x0`` at absolute time ``start_s`` (the elapsed
        time), starting IPOPT at the scaled point ``w0`` (with multipliers: a warm start)."""
        tr = self.tr
        assert tr.scales is not None  # (set from the nominal at construction)
        x0 = np.array(x0, dtype=float)
        if x0.shape != (tr.n_x,) or not np.all(np.isfinite(x0)):
            raise ConfigError(f"re-plan: the state must be {tr.n_x} finite numbers ({', '.join(tr.st.names)}), "
                              f"got {x0!r:.80}")
        if self._quat is not None and float(x0[self._quat] @ (w0[self._quat] * tr.scales[self._quat])) < 0:
            x0[self._quat] = -x0[self._quat]  # the same attitude, on the plan's side of the quaternion sphere
        warm = lam_x0 is not None and lam_g0 is not None
        solver = self._solver(warm, int(self.problem.solver_option("max_iter") if max_iter is None else max_iter),
                              max_wall_time_s)
        lbx, ubx = self.nlp["lbx"].copy(), self.nlp["ubx"].copy()
        lo, hi = self.duration_bounds(start_s)
        lbx[-1], ubx[-1] = lo / tr.t_scale, hi / tr.t_scale
        w0 = np.clip(w0, lbx, ubx)
        args: dict[str, Any] = {"x0": w0, "p": x0 / tr.scales, "lbx": lbx, "ubx": ubx, "lbg": self.nlp["lbg"],
                                "ubg": self.nlp["ubg"]}
        if warm:
            args.update(lam_x0=lam_x0, lam_g0=lam_g0)
        c0, t0 = time.process_time(), time.perf_counter()
        out = solver(**args)
        solve_s, cpu_s = time.perf_counter() - t0, time.process_time() - c0
        stats = solver.stats()
        w = np.asarray(out["x"]).ravel()
        g = np.asarray(out["g"]).ravel()
        ipopt = str(stats.get("return_status", "unknown"))
        status = IPOPT_STATUS.get(ipopt, "not converged") if np.all(np.isfinite(w)) else "not converged"
        X, U, tf = tr.unpack(w)
        viol = float(max(np.max(np.maximum(self.nlp["lbg"] - g, g - self.nlp["ubg"]), initial=0.0),
                         np.max(np.maximum(lbx - w, w - ubx), initial=0.0)))
        return Plan(start_s=float(start_s), t_s=float(start_s) + tr.point_times(tf), states=X, controls=U,
                    duration_s=tf, status=status, ipopt_status=ipopt, iterations=int(stats.get("iter_count", -1)),
                    solve_s=solve_s, cpu_s=cpu_s, max_constraint_violation=viol,
                    nlp_objective=float(out["f"]), nlp_vector=w,
                    lam_x=np.asarray(out["lam_x"]).ravel(), lam_g=np.asarray(out["lam_g"]).ravel())

    def schedule(self, plan: Plan) -> Any:
        """The plan's controls as a :class:`~allattitude.flight.controls.ControlSchedule` on absolute time
        (the quadratics sampled and clipped to their bounds, as the re-simulation flies them)."""
        from .resimulate import control_schedule

        return control_schedule(plan.t_s, plan.controls, self.tr.ct.names, bounds=self.tr.control_bounds_si())

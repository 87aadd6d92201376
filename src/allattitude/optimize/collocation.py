"""Direct collocation: Hermite-Simpson (separated form) on CasADi and IPOPT.

Transcription
-------------
The time interval [0, t_f] (t_f free) is cut into N mesh intervals at fractions
``0 = s_0 < ... < s_N = 1`` of t_f; each interval k has its end points and its midpoint as
collocation points (2N + 1 in all), with the state x and the free controls u as NLP variables
at every point.  On interval k, with h_k = t_f (s_{k+1} - s_k) and f = state_derivatives::

    x_{k+1} - x_k - h_k / 6 (f_k + 4 f_{k+1/2} + f_{k+1}) = 0           (Simpson quadrature)
    x_{k+1/2} - (x_k + x_{k+1}) / 2 - h_k / 8 (f_k - f_{k+1}) = 0       (Hermite midpoint)

i.e. the state is a cubic Hermite polynomial through the interval, collocated at its ends and
midpoint, and the control is quadratic through its three values (which is how the
re-simulation flies it).  Hermite-Simpson is chosen over a Legendre-Gauss-Radau pseudospectral
method because the dynamics are only C^1 in the state: every table (thrust, aerodynamics,
atmosphere) is a piecewise cubic with jumps in its second derivative, so a high polynomial
degree per interval buys little, while a fourth-order local method with many short intervals
converges at its order and lets mesh refinement place the intervals.

Scaling: every state entry is divided by a scale taken from the initial guess (its largest
magnitude, floored by unit: 10^3 m, 10^2 m/s, 1 rad, 10^3 kg), t_f by the guessed t_f; the
defects are divided by the state scales, path constraints by the size of their bounds.

Path constraints (``Problem.bounds``) hold at every collocation point: controls as variable
bounds, ``h_m``/``speed_mps`` as variable bounds where the state carries them, and angle of
attack, Mach, load factor L / (m g0) and dynamic pressure as nonlinear constraints from the
same force law (:func:`~allattitude.flight.model.forces.aero_forces`).

Mesh refinement: after a solve each interval is flown again from its collocated start state by
RK4 (8 steps, the quadratic control) and the largest scaled difference at its end is the
interval's error estimate; intervals above ``refine_tol`` are split (into 2-4 parts, by how far
above) and the problem is solved again from the interpolated solution, up to ``refine`` passes.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from ..errors import ConfigError
from ..flight.eom import get_model
from ..integrate.explicit import rk_step
from ..integrate.tableaus import get_tableau
from .guess import Guess
from .problem import Problem
from .quantities import terminal_constraints
from .setup import _SCALE_FLOOR, CONTROL_KEYS_BY_ENTRY, ProblemSetup

__all__ = ["CollocationResult", "Transcription", "solve_collocation"]

# IPOPT's "Infeasible_Problem_Detected" is local infeasibility (it converged to a point that
# minimizes the violation), not a proof: a feasible problem can end there from a poor start, so it
# is "not converged"; "infeasible" is kept for the energy-bound proof.
_IPOPT_STATUS = {"Solve_Succeeded": "converged", "Solved_To_Acceptable_Level": "converged", "Maximum_Iterations_Exceeded": "iteration limit",
                 "Maximum_CpuTime_Exceeded": "iteration limit", "Maximum_WallTime_Exceeded": "iteration limit"}


@dataclass
class CollocationResult:
    """One NLP solve on one mesh (SI arrays at the 2N+1 collocation points)."""

    status: str               # "converged", "infeasible", "iteration limit", "not converged"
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


class Transcription(ProblemSetup):
    """The Hermite-Simpson NLP of ``problem`` in ``formulation`` on the mesh ``mesh`` (fractions).

    Parameters
    ----------
    problem : Problem
    formulation : str
    mesh : array (N+1,)
        Strictly increasing from 0 to 1.
    scales : array (n,), optional
        State scales (default from the guess at :meth:`initial_vector`).
    """

    def __init__(self, problem: Problem, formulation: str, mesh: np.ndarray, scales: np.ndarray | None = None,
                 boundary_tau: float | None = None):
        super().__init__(problem, formulation, "collocation")
        mesh = np.asarray(mesh, dtype=float)
        if mesh.ndim != 1 or mesh.size < 3 or mesh[0] != 0.0 or mesh[-1] != 1.0 or np.any(np.diff(mesh) <= 0):
            raise ConfigError("collocation mesh: fractions must increase strictly from 0 to 1 (at least 2 intervals)")
        self.mesh = mesh
        self.n_int = mesh.size - 1
        self.n_pts = 2 * self.n_int + 1
        self.scales = scales
        self.smoothing = 0.0
        self.interior = dict(problem.interior)
        #: normalized time of the interior point (a mesh node): the middle unless given
        self.boundary_tau = 0.5 if boundary_tau is None else float(boundary_tau)
        if self.interior:
            j = int(np.argmin(np.abs(mesh - self.boundary_tau)))
            self.boundary_tau = float(mesh[j])
            if not 0 < j < self.n_int:
                raise ConfigError("collocation mesh: the interior point needs a node inside the mesh")

    # -- layout of the NLP vector --------------------------------------------------------------
    @property
    def n_u(self) -> int:
        return len(self.free)

    @property
    def par_names(self) -> tuple[str, ...]:
        """Static parameters: ``initial_bank_rad`` when the initial bank is left open in the
        quaternion state, ``phase_fraction`` (t_1 / t_f) when the problem has an interior point."""
        return (("initial_bank_rad",) if self.open_bank else ()) + (("phase_fraction",) if self.interior else ())

    @property
    def n_par(self) -> int:
        return len(self.par_names)

    # -- time: one phase, or two joined at the interior point --------------------------------------
    def _phase_factors(self, sigma: Any) -> list[Any]:
        """Per interval: physical length = t_f * (mesh step) * factor."""
        if not self.interior:
            return [1.0] * self.n_int
        tb = self.boundary_tau
        return [sigma / tb if self.mesh[k + 1] <= tb + 1e-15 else (1 - sigma) / (1 - tb) for k in range(self.n_int)]

    def interval_lengths(self, tf: float, sigma: float | None = None) -> np.ndarray:
        return np.diff(self.mesh) * tf * np.array(self._phase_factors(sigma), dtype=float)

    def point_times(self, tf: float, sigma: float | None = None) -> np.ndarray:
        """Physical times of the 2N+1 points."""
        h = self.interval_lengths(tf, sigma)
        t = np.empty(self.n_pts)
        nodes = np.concatenate([[0.0], np.cumsum(h)])
        nodes[-1] = tf  # exactly (the re-simulation flies to t_s[-1])
        t[0::2] = nodes
        t[1::2] = nodes[:-1] + 0.5 * h
        return t

    @property
    def boundary_index(self) -> int:
        """Mesh node of the interior point."""
        return int(np.argmin(np.abs(self.mesh - self.boundary_tau)))

    @property
    def n_w(self) -> int:
        return (self.n_x + self.n_u) * self.n_pts + self.n_par + 1

    def _split(self, w: Any) -> tuple[Any, Any, Any, Any]:
        nx, nu, M = self.n_x, self.n_u, self.n_pts
        X = self._ca.reshape(w[:nx * M], nx, M)
        U = self._ca.reshape(w[nx * M:nx * M + nu * M], nu, M)
        return X, U, w[nx * M + nu * M:nx * M + nu * M + self.n_par], w[-1]

    def point_fractions(self) -> np.ndarray:
        s = np.empty(self.n_pts)
        s[0::2] = self.mesh
        s[1::2] = 0.5 * (self.mesh[:-1] + self.mesh[1:])
        return s

    # -- the guess -----------------------------------------------------------------------------
    def initial_vector(self, guess: Guess) -> np.ndarray:
        """NLP starting point (scaled) from a :class:`Guess` (sets the scales if unset)."""
        from .quantities import state_from_quantities

        tf = guess.final_time_s
        t = self.point_fractions() * tf  # the guess puts the interior point at boundary_tau * t_f
        q = {k: np.interp(t, guess.t_s, v) for k, v in guess.quantities.items()}
        x = state_from_quantities(self.st, q)
        if self.scales is None:
            floors = np.array([_SCALE_FLOOR.get(u, 1.0) for u in self.st.units])
            self.scales = np.maximum(np.max(np.abs(x), axis=0), floors)
            self.t_scale = tf
        u = np.array([np.interp(t, guess.t_s, np.broadcast_to(guess.controls[self.ct.names[i]], guess.t_s.shape))
                      for i in self.free]).reshape(self.n_u, -1)
        par = ([float(guess.quantities["bank_rad"][0])] if self.open_bank else []) + (
            [self.boundary_tau] if self.interior else [])
        return self.pack(x, u, tf, par)

    def pack(self, states: np.ndarray, free_controls: np.ndarray, tf: float, params: Any = ()) -> np.ndarray:
        """Scaled NLP vector from states (M, n), free controls (m_free, M), t_f and the parameters."""
        xs = (states / self.scales).T
        us = free_controls / self.control_scales()[:, None]
        params = list(params)
        if len(params) != self.n_par:
            raise ValueError(f"expected {self.n_par} parameter(s), got {len(params)}")
        return np.concatenate([xs.ravel(order="F"), us.ravel(order="F"), params, [tf / self.t_scale]])

    def params_of(self, w: np.ndarray) -> dict[str, float]:
        """Static parameters by name (``initial_bank_rad`` when the initial bank is open)."""
        k = (self.n_x + self.n_u) * self.n_pts
        return {n: float(w[k + i]) for i, n in enumerate(self.par_names)}

    def unpack(self, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        """(states (M, n), full controls (M, m), t_f) in SI from the scaled NLP vector."""
        nx, nu, M = self.n_x, self.n_u, self.n_pts
        X = w[:nx * M].reshape(M, nx) * self.scales
        U = w[nx * M:nx * M + nu * M].reshape(M, nu) * self.control_scales()
        full = np.empty((M, len(self.ct)))
        for j, i in enumerate(self.free):
            full[:, i] = U[:, j]
        for i, v in self.fixed.items():
            full[:, i] = v
        return X, full, float(w[-1] * self.t_scale)

    # -- the NLP -------------------------------------------------------------------------------
    def build(self) -> dict[str, Any]:
        """``{"nlp": ..., "lbx", "ubx", "lbg", "ubg"}`` for ``casadi.nlpsol``."""
        ca = self._ca
        pr = self.problem
        nx, nu, M, N = self.n_x, self.n_u, self.n_pts, self.n_int
        sx, su = self.scales, self.control_scales()
        w = ca.MX.sym("w", self.n_w)
        Xs, Us, par, tfs = self._split(w)
        tf = tfs * self.t_scale
        X = ca.diag(ca.DM(sx)) @ Xs
        rows = []
        for i in range(len(self.ct)):
            if i in self.fixed:
                rows.append(ca.DM.ones(1, M) * self.fixed[i])
            else:
                j = self.free.index(i)
                rows.append(su[j] * Us[j, :])
        U = ca.vertcat(*rows)
        F = self.f.map(M, "serial")(X, U)
        a, b, c = slice(0, M - 1, 2), slice(1, M, 2), slice(2, M, 2)
        sigma = par[self.par_names.index("phase_fraction")] if self.interior else None
        h = ca.horzcat(*[float(d) * tf * fk for d, fk in zip(np.diff(self.mesh), self._phase_factors(sigma))])
        inv = ca.diag(ca.DM(1.0 / sx))
        hh = ca.repmat(h, nx, 1)
        simpson = inv @ (X[:, c] - X[:, a] - hh / 6 * (F[:, a] + 4 * F[:, b] + F[:, c]))
        hermite = inv @ (X[:, b] - 0.5 * (X[:, a] + X[:, c]) - hh / 8 * (F[:, a] - F[:, c]))
        g = [ca.vec(ca.vertcat(simpson, hermite))]
        lbg = [np.zeros(2 * nx * N)]
        ubg = [np.zeros(2 * nx * N)]
        # path constraints from the force law
        path_fn, path_keys, path_lo, path_hi, path_scale = self.path_function()
        if path_keys:
            P = path_fn.map(M, "serial")(X, U)
            g.append(ca.vec(P / ca.repmat(ca.DM(path_scale), 1, M)))
            lbg.append(np.tile(path_lo / path_scale, M))
            ubg.append(np.tile(path_hi / path_scale, M))
        # terminal conditions (sign-invariant in q; headings and banks as directions)
        xf = [X[i, M - 1] for i in range(nx)]
        bank_f = U[self.ct.names.index("bank_rad"), M - 1] if "bank_rad" in self.ct.names else None
        for key, (lo, hi) in pr.final.items():
            for expr, clo, chi, sc in terminal_constraints(self.st, key, lo, hi, xf, self.p, bank=bank_f):
                g.append(expr / sc)
                lbg.append(np.array([clo / sc]))
                ubg.append(np.array([chi / sc]))
        # the interior point (two phases joined at the mesh node nearest boundary_tau)
        kb = 2 * self.boundary_index
        xb = [X[i, kb] for i in range(nx)]
        bank_b = U[self.ct.names.index("bank_rad"), kb] if "bank_rad" in self.ct.names else None
        for key, (lo, hi) in self.interior.items():
            for expr, clo, chi, sc in terminal_constraints(self.st, key, lo, hi, xb, self.p, bank=bank_b):
                g.append(expr / sc)
                lbg.append(np.array([clo / sc]))
                ubg.append(np.array([chi / sc]))
        # the open initial bank: q(0) = q(chi0, gamma0, mu0) with mu0 free (thesis IV.5)
        if self.open_bank:
            from ..rotation.euler import quat_parts_from_euler

            ini = pr.initial
            q_open = quat_parts_from_euler(ini.heading_rad, ini.flight_path_rad, par[0])
            for name, qe in zip(("q0", "q1", "q2", "q3"), q_open):
                g.append(X[self.st.index(name), 0] - qe)
                lbg.append(np.zeros(1))
                ubg.append(np.zeros(1))
        # variable bounds
        lbx, ubx = self._variable_bounds()
        if pr.objective == "min_time":
            obj = tfs
        else:
            im = self.st.index("mass_kg")
            obj = (X[im, 0] - X[im, M - 1]) / sx[im]
        if self.smoothing > 0 and nu > 0:
            # a small penalty on the change of the free controls between neighbouring points (scaled):
            # it keeps bang-bang arcs from chattering; the reported objective excludes it
            du = Us[:, 1:] - Us[:, :-1]
            obj = obj + self.smoothing * ca.sumsqr(du) / M
        nlp = {"x": w, "f": obj, "g": ca.vertcat(*g)}
        return {"nlp": nlp, "lbx": lbx, "ubx": ubx, "lbg": np.concatenate(lbg), "ubg": np.concatenate(ubg)}

    def _variable_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        pr = self.problem
        nx, nu, M = self.n_x, self.n_u, self.n_pts
        xlo = np.full((M, nx), -np.inf)
        xhi = np.full((M, nx), np.inf)
        for key in ("h_m", "speed_mps"):
            if key in pr.bounds and key in self.st.names:
                xlo[:, self.st.index(key)], xhi[:, self.st.index(key)] = pr.bounds[key]
        if "mass_kg" in self.st.names:
            empty = float(getattr(pr.aircraft, "empty_mass_kg", 0.0) or 0.0)
            xlo[:, self.st.index("mass_kg")] = max(empty, 1e-3 * pr.mass_kg)
        x0 = self._initial_state()
        xlo[0], xhi[0] = x0, x0
        ulo = np.full((M, nu), -np.inf)
        uhi = np.full((M, nu), np.inf)
        for j, i in enumerate(self.free):
            key, fac = CONTROL_KEYS_BY_ENTRY[self.ct.names[i]]
            if key in self.control_bounds:
                ulo[:, j], uhi[:, j] = self.control_bounds[key][0] * fac, self.control_bounds[key][1] * fac
            elif key == "throttle":
                ulo[:, j], uhi[:, j] = 0.0, 1.0
        su = self.control_scales()
        dlo, dhi = pr.bounds["duration_s"]
        if self.open_bank:  # q(0) is set by the constraint on the open bank, within (-180, 180] deg
            for name in ("q0", "q1", "q2", "q3"):
                xlo[0, self.st.index(name)], xhi[0, self.st.index(name)] = -np.inf, np.inf
        par_lo, par_hi = ([-math.pi], [math.pi]) if self.open_bank else ([], [])
        if self.interior:
            par_lo, par_hi = par_lo + [0.02], par_hi + [0.98]
        lbx = np.concatenate([(xlo / self.scales).ravel(), (ulo / su).ravel(), par_lo, [dlo / self.t_scale]])
        ubx = np.concatenate([(xhi / self.scales).ravel(), (uhi / su).ravel(), par_hi, [dhi / self.t_scale]])
        return lbx, ubx

    # -- error estimate ------------------------------------------------------------------------
    def interval_errors(self, states: np.ndarray, controls: np.ndarray, tf: float, sigma: float | None = None,
                        substeps: int = 8) -> np.ndarray:
        """Scaled end-of-interval difference between collocation and an RK4 flight of each interval."""
        N = self.n_int
        h = self.interval_lengths(tf, sigma)         # (N,)
        ua, ub, uc = controls[0:-1:2], controls[1::2], controls[2::2]   # (N, m)

        def u_at(theta: Any) -> np.ndarray:          # quadratic through (0, 1/2, 1)
            th = np.asarray(theta)[..., None]
            return (ua * (2 * th - 1) * (th - 1) + ub * 4 * th * (1 - th) + uc * th * (2 * th - 1))

        fmap = self.f.map(N)  # the NLP's own derivative function, all intervals in one call

        def rhs(theta: Any, y: np.ndarray) -> np.ndarray:
            return np.asarray(fmap(y.T, u_at(theta).T)).T * h[:, None]

        rk4 = get_tableau("rk4")
        y = states[0:-1:2].copy()
        d = 1.0 / substeps
        theta = np.zeros(N)
        for _ in range(substeps):
            y = rk_step(rhs, theta, y, d, rk4)
            theta = theta + d
        return np.max(np.abs(y - states[2::2]) / self.scales, axis=1)


def refine_mesh(mesh: np.ndarray, errors: np.ndarray, tol: float, max_split: int = 4) -> np.ndarray:
    """Split every interval whose error exceeds ``tol`` into 2..max_split equal parts.

    A fourth-order method's interval error falls like (1/k)^4 when the interval is cut in k
    parts; k = ceil((error / tol)^(1/4)), clipped to [2, max_split].
    """
    out = [mesh[0]]
    for k, e in enumerate(errors):
        a, b = mesh[k], mesh[k + 1]
        parts = 1
        if e > tol:
            parts = int(min(max_split, max(2, math.ceil((e / tol) ** 0.25))))
        for j in range(1, parts + 1):
            out.append(a + (b - a) * j / parts)
    return np.asarray(out)


class _Progress:
    """An IPOPT iteration callback that reports (iteration, objective, infeasibility)."""

    def __new__(cls, tr: Transcription, lbg: np.ndarray, ubg: np.ndarray, report: Callable[..., None]):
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
                report(self.n, float(arg[ca.nlpsol_out().index("f")]), viol)
                self.n += 1
                return [0]

        return Callback()


def _violation(w: np.ndarray, g: np.ndarray, nlp: dict[str, Any]) -> float:
    return float(max(np.max(np.maximum(nlp["lbg"] - g, g - nlp["ubg"]), initial=0.0),
                     np.max(np.maximum(nlp["lbx"] - w, w - nlp["ubx"]), initial=0.0)))


def solve_once(tr: Transcription, w0: np.ndarray, *, tol: float = 1e-8, max_iter: int = 1000,
               progress: Callable[..., None] | None = None, warm: dict[str, np.ndarray] | None = None,
               setup_start: float | None = None, mu_init: float | None = None,
               compile: bool = False) -> CollocationResult:
    """Build and solve the NLP of ``tr`` from the scaled start ``w0`` (``compile``: with the NLP's
    functions compiled to C and cached, :mod:`allattitude.optimize.compiled`)."""
    import casadi as ca

    t_setup = time.perf_counter() if setup_start is None else setup_start
    if compile:
        # a model function of its own: a shared one carries derivative functions cached by earlier
        # solves into the serialized graph, and the cache key would depend on the process's history
        tr.f = tr.model.casadi_function(tr.p, kind="MX", cached=False)
    nlp = tr.build()
    if warm is not None and (warm["lam_g0"].size != nlp["lbg"].size or warm["lam_x0"].size != w0.size):
        warm = None  # another problem's constraints: start from the point alone
    opts: dict[str, Any] = {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes",
                            "ipopt.max_iter": int(max_iter), "ipopt.tol": float(tol)}
    if warm is not None:
        # the start is an earlier optimum with its multipliers: a small initial barrier lets IPOPT
        # stay near it (reversal +2 % speed: mu_init 1e-4 -> 12 iterations, 1e-6 -> 6, same answer)
        opts.update({"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-6,
                     "ipopt.warm_start_bound_push": 1e-6, "ipopt.warm_start_mult_bound_push": 1e-6})
    if mu_init is not None and warm is None:  # a start near the answer: begin with a small barrier
        opts["ipopt.mu_init"] = float(mu_init)
    if progress is not None:
        cb = _Progress(tr, nlp["lbg"], nlp["ubg"], progress)
        opts["iteration_callback"] = cb
    compiled_from = None
    if compile:
        from .compiled import compiled_nlp_path

        so, cached = compiled_nlp_path(nlp["nlp"], lambda: ca.nlpsol("collocation", "ipopt", nlp["nlp"], opts))
        solver = ca.nlpsol("collocation", "ipopt", str(so), opts)
        compiled_from = {"shared_object": str(so), "was_cached": cached}
    else:
        solver = ca.nlpsol("collocation", "ipopt", nlp["nlp"], opts)
    args = {"x0": w0, "lbx": nlp["lbx"], "ubx": nlp["ubx"], "lbg": nlp["lbg"], "ubg": nlp["ubg"]}
    if warm is not None:
        args.update(warm)
    t0 = time.perf_counter()
    out = solver(**args)
    t1 = time.perf_counter()
    stats = solver.stats()
    w = np.asarray(out["x"]).ravel()
    g = np.asarray(out["g"]).ravel()
    X, U, tf = tr.unpack(w)
    ipopt = str(stats.get("return_status", "unknown"))
    status = _IPOPT_STATUS.get(ipopt, "not converged")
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
    res.transcription = tr
    return res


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
        errs = tr.interval_errors(res.states, res.controls, res.final_time_s,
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

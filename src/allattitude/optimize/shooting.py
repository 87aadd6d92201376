"""The thesis's parameter optimization (sections II.3, IV.5): nodal-point controls, penalty states, SQP.

Set-up, as the thesis has it:

* normalized time tau = t / t_f with t_f a parameter; every free control is given by its values
  at ``n_nodes`` equally spaced nodal points in tau, interpolated linearly (or by a not-a-knot
  cubic spline, ``interpolation="cubic"``) -- the parameter vector is those nodal values, t_f,
  and the initial bank mu0 where the quaternion formulation leaves it open (a problem with an
  interior point adds the share of t_f before it);
* the state equations are integrated by fixed-step RK4 in tau (``steps`` steps, a multiple of
  the node spacing, so that every nodal point is a step boundary) on the formulation's symbolic
  ``state_derivatives``, inside one CasADi graph: the gradients of the shooting map are exact
  (algorithmic differentiation through the integration, not finite differences);
* every path constraint c in [lo, hi] (angle of attack, Mach, load factor, dynamic pressure,
  altitude, speed) is a *penalty state* P' = t_f max(0, (lo - c)/s, (c - hi)/s)^2 (thesis eqs.
  2.25-2.27, a Fletcher-type exterior penalty, s the bound's size), added to the objective with
  a weight w that is raised tenfold between outer SQP runs until every P(t_f) is below
  ``penalty_tol``; the final penalty values are reported;
* terminal (and interior) conditions are equality and inequality constraints of the SQP
  (SciPy's SLSQP, or IPOPT with ``solver="ipopt"``), in the same sign-invariant form as the
  collocation (:func:`~allattitude.optimize.quantities.terminal_constraints`);
* control bounds are bounds on the nodal values (exact for linear interpolation; a cubic may
  overshoot between nodes, which the re-simulation check then sees).

The SQP runs on this map (SLSQP or IPOPT, the penalty weights, the budgets) are in
:mod:`allattitude.optimize.sqp` (:func:`~allattitude.optimize.sqp.solve_shooting`).

Formulations: every time formulation.  The single-set ones (quaternion with p_w, euler,
vertical_plane) take one RK4 step per grid interval; the mu-controlled inertial and two-system
methods are optimized over the thesis's continuous dummy control mu*, their set switches and
bank flips located inside the steps of the same graph (:mod:`allattitude.optimize.hybrid`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ConfigError
from .guess import Guess
from ..integrate import get_tableau
from ..integrate.explicit import explicit_rk
from .hybrid import hybrid_spec, hybrid_step, stage_control
from .problem import Problem
from .quantities import terminal_constraints
from .problem_setup import CONTROL_KEYS_BY_ENTRY, ProblemSetup

__all__ = ["INTERPOLATIONS", "SOLVERS", "Shooting", "ShootingResult", "dummy_control"]

INTERPOLATIONS = ("linear", "cubic")
SOLVERS = ("slsqp", "ipopt")


@dataclass
class ShootingResult:
    """One shooting optimization (SI arrays on the RK4 grid)."""

    status: str
    solver_status: str
    iterations: int
    function_evaluations: int
    gradient_evaluations: int
    solve_time_s: float
    final_time_s: float
    objective: float
    t_s: np.ndarray
    states: np.ndarray
    controls: np.ndarray
    max_constraint_violation: float
    penalties: dict[str, float]
    parameters: dict[str, float]
    node_times_s: np.ndarray
    node_values: np.ndarray          # (n_nodes, m) full controls at the nodal points
    history: list[dict[str, Any]] = field(default_factory=list)
    #: hybrid formulations: the located events (set switches, dummy-control flips) between grid points
    events: list[dict[str, Any]] = field(default_factory=list)
    #: hybrid formulations: the real bank mu = mu* + offset on the grid (states are then the set-1 view)
    bank_rad: np.ndarray | None = None
    #: with compile=True: the shared object of the compiled map and whether it came from the cache
    compiled: dict[str, Any] | None = None
    setup: Shooting | None = field(default=None, repr=False)


def dummy_control(bank_rad: np.ndarray) -> np.ndarray:
    """A continuous dummy control mu* from a bank history: jumps of 180 deg (a vertical crossing,
    thesis Fig. 12) and of 360 deg (wrapping) between samples are removed."""
    d = np.diff(bank_rad)
    d = d - np.pi * np.round(d / np.pi)
    return np.concatenate([[bank_rad[0]], bank_rad[0] + np.cumsum(d)])


def _interp_matrix(tau_nodes: np.ndarray, tau: np.ndarray, kind: str) -> np.ndarray:
    """W with ``u(tau) = W @ u_nodes`` (interpolation is linear in the nodal values)."""
    n = tau_nodes.size
    eye = np.eye(n)
    if kind == "linear" or n < 3:
        return np.column_stack([np.interp(tau, tau_nodes, eye[j]) for j in range(n)])
    from scipy.interpolate import CubicSpline

    return np.column_stack([CubicSpline(tau_nodes, eye[j], bc_type="not-a-knot")(tau) for j in range(n)])


class Shooting(ProblemSetup):
    """The parameter-optimization problem of ``problem`` in ``formulation`` (see module).

    Parameters
    ----------
    n_nodes : int
        Nodal points per free control (>= 2).
    steps : int
        RK4 steps over [0, 1] in tau (rounded up to a multiple of the node spacing).
    interpolation : {"linear", "cubic"}
    """

    def __init__(self, problem: Problem, formulation: str, n_nodes: int, steps: int = 400,
                 interpolation: str = "linear"):
        super().__init__(problem, formulation, "shooting")
        if isinstance(n_nodes, bool) or not isinstance(n_nodes, int) or n_nodes < 2:
            raise ConfigError(f"shooting: nodes (nodal points per control) must be an integer >= 2, got {n_nodes!r}")
        if interpolation not in INTERPOLATIONS:
            raise ConfigError(f"shooting: interpolation {interpolation!r} unknown; valid: {', '.join(INTERPOLATIONS)}")
        if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
            raise ConfigError(f"shooting: steps must be a positive integer, got {steps!r}")
        self.n_nodes = n_nodes
        self.interpolation = interpolation
        per = max(1, math.ceil(steps / (n_nodes - 1)))
        if problem.interior and (per * (n_nodes - 1)) % 2:
            per += 1  # an even K keeps the interior point (tau = 1/2) on a step boundary
        self.K = per * (n_nodes - 1)
        self.tau_nodes = np.linspace(0.0, 1.0, n_nodes)
        self.tau = np.linspace(0.0, 1.0, self.K + 1)
        tau_mid = 0.5 * (self.tau[:-1] + self.tau[1:])
        self.W = _interp_matrix(self.tau_nodes, self.tau, interpolation)        # (K+1, n_nodes)
        self.Wm = _interp_matrix(self.tau_nodes, tau_mid, interpolation)        # (K, n_nodes)
        self.interior = dict(problem.interior)
        self.boundary_tau = 0.5
        self.boundary_step = self.K // 2
        self.path_fn, self.path_keys, self.path_lo, self.path_hi, self.path_scale = self.path_function(
            state_bounds=True)
        self.t_scale = 1.0
        #: the dummy-control integration of a mu-controlled formulation (None: a plain RK4 step)
        self.spec = hybrid_spec(formulation, self.p) if self.hybrid else None

    #: build(compile=True) also compiles the step's second derivatives (an exact Hessian by AD)
    second_order = False

    # -- parameters ----------------------------------------------------------------------------
    @property
    def par_names(self) -> tuple[str, ...]:
        return (("initial_bank_rad",) if self.open_bank else ()) + (("phase_fraction",) if self.interior else ())

    @property
    def n_z(self) -> int:
        return len(self.free) * self.n_nodes + len(self.par_names) + 1

    def pack(self, nodal_free: np.ndarray, tf: float, params: Any = ()) -> np.ndarray:
        """Scaled parameter vector from nodal values (m_free, n_nodes), t_f and the parameters."""
        su = self.control_scales()
        return np.concatenate([(nodal_free / su[:, None]).ravel(), list(params), [tf / self.t_scale]])

    def initial_vector(self, guess: Guess) -> np.ndarray:
        tf = guess.final_time_s
        self.t_scale = tf
        t = self.tau_nodes * tf

        def history(name: str) -> np.ndarray:
            v = np.array(np.broadcast_to(guess.controls[name], guess.t_s.shape), dtype=float)
            if self.hybrid and name == "bank_rad" and v.size > 1:
                v = dummy_control(v)
            return v

        nodal = np.array([np.interp(t, guess.t_s, history(self.ct.names[i]))
                          for i in self.free]).reshape(len(self.free), self.n_nodes)
        par = ([float(guess.quantities["bank_rad"][0])] if self.open_bank else []) + (
            [self.boundary_tau] if self.interior else [])
        return self.pack(nodal, tf, par)

    def params_of(self, z: np.ndarray) -> dict[str, float]:
        k = len(self.free) * self.n_nodes
        return {n: float(z[k + i]) for i, n in enumerate(self.par_names)}

    def _step_factors(self, sigma: Any) -> list[Any]:
        if not self.interior:
            return [1.0] * self.K
        return [sigma / self.boundary_tau if k < self.boundary_step else (1 - sigma) / (1 - self.boundary_tau)
                for k in range(self.K)]

    def times(self, tf: float, sigma: float | None = None) -> np.ndarray:
        """Physical times of the K+1 grid points."""
        h = np.diff(self.tau) * tf * np.array(self._step_factors(sigma), dtype=float)
        t = np.concatenate([[0.0], np.cumsum(h)])
        t[-1] = tf
        return t

    # -- the shooting map ----------------------------------------------------------------------
    def build(self, compile: bool | None = False) -> dict[str, Any]:
        """CasADi functions of the scaled parameters z: the objective parts, the constraints, the
        trajectory; and the bounds.

        ``compile``: True evaluates the RK4 step (and its reverse derivatives) as compiled C,
        cached by graph (:func:`~allattitude.optimize.compiled.compiled_with_derivatives`); None
        does so where it pays, for the single-set formulations' step when a C compiler is on
        PATH (a hybrid step's located events make C that compiles for minutes); False: CasADi's
        virtual machine.  Either way the numbers are the same (exact AD, tested bit for bit).
        ``b["compiled"]`` says what was used.
        """
        m, npen = len(self.ct), len(self.path_keys)
        nx = len(self.st)
        spec = self.spec
        if spec is not None:
            step = hybrid_step(spec, nx, npen, m, self.path_fn, (self.path_lo, self.path_hi, self.path_scale))
        else:
            step = self._plain_step(nx, npen, m)
        b = self._graph(step)
        b["compiled"] = None
        if compile is None:
            import shutil

            from .compiled import compiler

            compile = spec is None and shutil.which(compiler()) is not None
        if compile:
            from .compiled import compiled_with_derivatives

            # reverse mode: one adjoint direction per output row that reads the trajectory (a handful),
            # cheaper than one forward direction per parameter (n_z of them).  CasADi drops a row whose
            # seed on the trajectory is structurally zero, so it may ask for one direction fewer than
            # counted (the vertical roll: 8 of 9): both are compiled (a missing count still works, by
            # single directions, measured 2.6x slower)
            r = b["n_adjoint"]
            fast, so, cached = compiled_with_derivatives(step, (1, max(r - 1, 1), r), self.second_order)
            bc = self._graph(fast)
            for key in ("all", "values", "penalties", "constraints", "trajectory", "view"):
                b[key] = bc[key]
            b["compiled"] = {"shared_object": str(so), "was_cached": cached, "what": "the RK4 step and its reverse "
                             f"derivatives ({max(r - 1, 1)} or {r} adjoint directions)"}
        return b

    def _graph(self, step: Any) -> dict[str, Any]:
        """The shooting map around one RK4 step function (see :meth:`build`)."""
        ca = self._ca
        pr = self.problem
        nx, m, K, nn = len(self.st), len(self.ct), self.K, self.n_nodes
        mf = len(self.free)
        z = ca.MX.sym("z", self.n_z)
        su = self.control_scales()
        nodes = ca.reshape(z[:mf * nn], nn, mf).T if mf else ca.MX(0, nn)    # (mf, nn), scaled
        par = z[mf * nn:mf * nn + len(self.par_names)]
        tf = z[-1] * self.t_scale
        sigma = par[self.par_names.index("phase_fraction")] if self.interior else None

        def full(W: np.ndarray) -> Any:
            rows = []
            for i in range(m):
                if i in self.fixed:
                    rows.append(ca.DM.ones(1, W.shape[0]) * self.fixed[i])
                else:
                    j = self.free.index(i)
                    # sparse: a grid point reads only the nodal values around it, so the Jacobian and
                    # Hessian of a multiple-shooting segment are block-sparse (dense W: every row read
                    # every nodal value)
                    rows.append(su[j] * (nodes[j, :] @ ca.sparsify(ca.DM(W.T))))
            return ca.vertcat(*rows)

        U = full(self.W)          # (m, K+1)
        Um = full(self.Wm)        # (m, K)
        npen = len(self.path_keys)
        spec = self.spec
        x0 = ca.DM(self._initial_state())
        if self.open_bank:
            from ..rotation.euler import quat_parts_from_euler

            ini = pr.initial
            q = quat_parts_from_euler(ini.heading_rad, ini.flight_path_rad, par[0])
            x0 = ca.vertcat(*[q[("q0", "q1", "q2", "q3").index(n)] if n in ("q0", "q1", "q2", "q3") else x0[i]
                              for i, n in enumerate(self.st.names)])
        aux0 = ca.DM(spec.aux0(np.asarray(x0).ravel())) if spec is not None else ca.DM(0, 1)
        xa0 = ca.vertcat(x0, ca.DM.zeros(npen), aux0)
        facs = ca.horzcat(*[tf * fk for fk in self._step_factors(sigma)])
        X, cons, lo_c, hi_c = self.integrate(step, z, xa0, U, Um, facs)
        ib = self.ct.names.index("bank_rad") if "bank_rad" in self.ct.names else None

        def at(k: int) -> tuple[list, Any]:
            # the state the conditions read at grid point k, and the real bank there
            if spec is None:
                return [X[i, k] for i in range(nx)], (U[ib, k] if ib is not None else None)
            qx, bank = spec.view(X[:nx, k], X[nx + npen:, k], U[:, k])
            return list(qx), bank

        def add(conds: Any, k: int) -> None:
            x_at, bank_at = at(k)
            for key, (lo, hi) in conds.items():
                for expr, clo, chi, scl in terminal_constraints(self.qst, key, lo, hi, x_at, self.p, bank=bank_at):
                    cons.append(expr / scl)
                    lo_c.append(clo / scl)
                    hi_c.append(chi / scl)

        add(pr.final, K)
        if self.interior:
            add(self.interior, self.boundary_step)
        pen = X[nx:nx + npen, K] if npen else ca.MX(0, 1)
        if pr.objective == "min_time":
            obj = z[-1]
        else:
            im = self.st.index("mass_kg")
            obj = (X[im, 0] - X[im, K]) / max(pr.mass_kg, 1.0)
        gvec = ca.vertcat(*cons) if cons else ca.MX(0, 1)
        psum = ca.sum1(pen) if npen else ca.MX(0.0)
        allv = ca.vertcat(obj, psum, gvec)
        fns = {
            # at an SQP iterate: values and the Jacobian of [objective; penalty; constraints] in one call
            "all": ca.Function("all", [z], [allv, ca.jacobian(allv, z)]),
            # at a line-search point: the values alone
            "values": ca.Function("values", [z], [allv]),
            # the output rows that read the trajectory: the adjoint directions of the Jacobian
            "n_adjoint": len(cons) + (1 if npen else 0) + (0 if pr.objective == "min_time" else 1),
            "objective": ca.Function("J", [z], [obj, ca.gradient(obj, z)]),
            "penalty": ca.Function("P", [z], [ca.sum1(pen) if npen else ca.MX(0.0),
                                              ca.gradient(ca.sum1(pen), z) if npen else ca.MX.zeros(self.n_z)]),
            "penalties": ca.Function("Pv", [z], [pen]),
            "constraints": ca.Function("G", [z], [gvec, ca.jacobian(gvec, z)]),
            "trajectory": ca.Function("traj", [z], [X[:nx, :], U, tf]),
            # hybrid formulations: the set-1 view (x, y, h, V, chi, gamma, m; real bank mu) and the aux rows
            "view": ca.Function("view", [z], [self._view_map(X, U), X[nx + npen:, :]]) if spec is not None else None,
            "z": z, "obj": obj, "pen": ca.sum1(pen) if npen else ca.MX(0.0), "g": gvec,
        }
        lbz, ubz = self._bounds()
        return {**fns, "lbg": np.array(lo_c, dtype=float), "ubg": np.array(hi_c, dtype=float), "lbz": lbz, "ubz": ubz}

    def integrate(self, step: Any, z: Any, xa0: Any, U: Any, Um: Any, facs: Any) -> tuple[Any, list, list, list]:
        """The grid trajectory (nx+npen+na, K+1) from ``xa0`` by ``step`` on every grid interval, and
        the constraint rows the integration itself adds (none here; multiple shooting: the
        continuity of the state between its segments, :mod:`allattitude.optimize.multiple_shooting`)."""
        X = step.mapaccum("shoot", self.K)(xa0, U[:, :-1], Um, U[:, 1:], facs,
                                           self._ca.DM(np.diff(self.tau)).T)     # (nx+npen+na, K)
        return self._ca.horzcat(xa0, X), [], [], []

    def _view_map(self, X: Any, U: Any) -> Any:
        """The hybrid view (set-1 quantities and the real bank) at every grid point: one CasADi function
        mapped over the columns (K + 1 symbolic copies of it made the build O(K): 3 s of a two-system
        build at 400 steps, 40 s at 6400)."""
        ca = self._ca
        spec = self.spec
        assert spec is not None
        nx, npen, m = len(self.st), len(self.path_keys), len(self.ct)
        xs, aux, u = ca.MX.sym("x", nx), ca.MX.sym("aux", len(spec.aux_names)), ca.MX.sym("u", m)
        qx, bank = spec.view(xs, aux, u)
        one = ca.Function("view_at", [xs, aux, u], [ca.vertcat(*qx, bank)])
        return one.map(self.K + 1)(X[:nx, :], X[nx + npen:, :], U)

    def _plain_step(self, nx: int, npen: int, m: int) -> Any:
        """One RK4 step of the state and penalty states (single-set formulations)."""
        ca = self._ca
        xa = ca.MX.sym("xa", nx + npen)
        u = ca.MX.sym("u", m)
        fac = ca.MX.sym("dt_dtau")
        xdot = self.f(xa[:nx], u)
        if npen:
            c = self.path_fn(xa[:nx], u)
            lo, hi, sc = (ca.DM(v) for v in (self.path_lo, self.path_hi, self.path_scale))
            viol = ca.fmax(0, (lo - c) / sc) + ca.fmax(0, (c - hi) / sc)
            rhs = ca.vertcat(xdot, viol ** 2) * fac
        else:
            rhs = xdot * fac
        g = ca.Function("g", [xa, u, fac], [rhs])
        u0, um, u1, dtau = ca.MX.sym("u0", m), ca.MX.sym("um", m), ca.MX.sym("u1", m), ca.MX.sym("dtau")
        x1 = explicit_rk(lambda i, ci, xi: g(xi, stage_control(ci, u0, um, u1), fac), xa, dtau, get_tableau("rk4"))
        return ca.Function("rk4", [xa, u0, um, u1, fac, dtau], [x1])

    def _bounds(self) -> tuple[np.ndarray, np.ndarray]:
        pr = self.problem
        su = self.control_scales()
        lo, hi = [], []
        for j, i in enumerate(self.free):
            key, fac = CONTROL_KEYS_BY_ENTRY[self.ct.names[i]]
            bounds: dict[Any, tuple[float, float]] = dict(self.control_bounds)
            b = bounds.get(key, (0.0, 1.0) if key == "throttle" else (-np.inf, np.inf))
            lo += [b[0] * fac / su[j]] * self.n_nodes
            hi += [b[1] * fac / su[j]] * self.n_nodes
        if self.open_bank:
            lo.append(-math.pi)
            hi.append(math.pi)
        if self.interior:
            lo.append(0.02)
            hi.append(0.98)
        d = pr.bounds["duration_s"]
        lo.append(d[0] / self.t_scale)
        hi.append(d[1] / self.t_scale)
        return np.array(lo), np.array(hi)

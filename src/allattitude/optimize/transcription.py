"""The Hermite-Simpson (separated form) NLP of a problem on one mesh, as a CasADi graph.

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

The solve (IPOPT) is in :mod:`~allattitude.optimize.nlpsolve`, the error estimate and mesh
refinement in :mod:`~allattitude.optimize.mesh`, the refinement loop in
:mod:`~allattitude.optimize.collocation`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..errors import ConfigError
from .guess import Guess
from .problem import Problem
from .quantities import terminal_constraints
from .problem_setup import _SCALE_FLOOR, CONTROL_KEYS_BY_ENTRY, ProblemSetup

__all__ = ["Transcription"]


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
        #: "points" (a problem's smoothing) or "rate" (the default regularization): see _regularization
        self.smoothing_kind = "points"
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
        assert self.scales is not None, "initial_vector sets the scales before the NLP is built"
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
        path_fn, path_keys, path_lo, path_hi, path_scale = self.path_function()
        # the derivatives and the path quantities inlined into one function of this NLP's own, with
        # their common parts (the atmosphere, the aerodynamic tables) once (casadi.cse): a third fewer
        # nodes for the function, its Jacobian and its Hessian; and the graph (so the compiled
        # cache's key) does not depend on derivatives cached on the shared model function
        xs, us = ca.MX.sym("x", nx), ca.MX.sym("u", len(self.ct))
        sigma = par[self.par_names.index("phase_fraction")] if self.interior else None
        h = ca.horzcat(*[float(d) * tf * fk for d, fk in zip(np.diff(self.mesh), self._phase_factors(sigma))])
        if self.f_wind is None:
            parts = [self.f.call([xs, us], True, False)[0]]
            inputs, args = [xs, us], [X, U]
        else:  # the wind depends on time: the points' times t0 + tau t_f (t0 = 0) are inputs too
            ts = ca.MX.sym("t")
            parts = [self.f_wind.call([xs, us, ts], True, False)[0]]
            inputs, args = [xs, us, ts], [X, U, self._point_times_mx(h)]
        if path_keys:
            parts.append(path_fn.call([xs, us], True, False)[0])
        FP = ca.Function("point", inputs, [ca.cse(ca.vertcat(*parts))]).map(M, "serial")(*args)
        F, P = FP[:nx, :], FP[nx:, :]
        a, b, c = slice(0, M - 1, 2), slice(1, M, 2), slice(2, M, 2)
        inv = ca.diag(ca.DM(1.0 / sx))
        hh = ca.repmat(h, nx, 1)
        simpson = inv @ (X[:, c] - X[:, a] - hh / 6 * (F[:, a] + 4 * F[:, b] + F[:, c]))
        hermite = inv @ (X[:, b] - 0.5 * (X[:, a] + X[:, c]) - hh / 8 * (F[:, a] - F[:, c]))
        g = [ca.vec(ca.vertcat(simpson, hermite))]
        lbg = [np.zeros(2 * nx * N)]
        ubg = [np.zeros(2 * nx * N)]
        # path constraints from the force law
        if path_keys:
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
            # it keeps bang-bang and singular arcs from chattering; the reported objective excludes it
            obj = obj + self._regularization(Us)
        nlp = {"x": w, "f": obj, "g": ca.vertcat(*g)}
        return {"nlp": nlp, "lbx": lbx, "ubx": ubx, "lbg": np.concatenate(lbg), "ubg": np.concatenate(ubg)}

    def _point_times_mx(self, h: Any) -> Any:
        """(1, 2N + 1) MX: the points' times from the interval lengths ``h`` (1, N), as :meth:`point_times`."""
        ca = self._ca
        node, row = ca.MX(0.0), []
        for k in range(self.n_int):
            row += [node, node + 0.5 * h[k]]
            node = node + h[k]
        return ca.horzcat(*row, node)

    def _regularization(self, Us: Any) -> Any:
        """The control-rate penalty on the scaled free controls ``Us`` (m_free, 2N + 1).

        ``smoothing_kind`` "points" (a problem's ``smoothing``): w * sum(du^2) / (2N + 1) over
        neighbouring points.  "rate" (the default regularization): w * sum(du^2 / ds), ds the
        normalized time between the points, i.e. w * integral (du/ds)^2 ds: unlike the first it
        does not fade as the mesh is refined, so a control cannot start to chatter on a finer mesh.
        """
        du = Us[:, 1:] - Us[:, :-1]
        sq = du * du
        if self.smoothing_kind == "rate":
            inv_ds = 1.0 / np.diff(self.point_fractions())
            if isinstance(du, np.ndarray):
                return self.smoothing * float((sq * inv_ds).sum())
            return self.smoothing * self._ca.sum2(self._ca.sum1(sq) * self._ca.DM(inv_ds).T)
        return self.smoothing * sq.sum() / self.n_pts if isinstance(du, np.ndarray) else \
            self.smoothing * self._ca.sumsqr(du) / self.n_pts

    def regularization_value(self, w: np.ndarray) -> float:
        """The control-rate regularization at the scaled NLP point ``w`` (0 without smoothing)."""
        if self.smoothing <= 0 or self.n_u == 0:
            return 0.0
        nx, nu, M = self.n_x, self.n_u, self.n_pts
        return float(self._regularization(np.asarray(w)[nx * M:nx * M + nu * M].reshape(M, nu).T))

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

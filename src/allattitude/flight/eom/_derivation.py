"""Derivation checks: a formulation's implied inertial acceleration vs Newton's law (CasADi SX).

For a formulation with raw ``rhs(*state, control, T, D, L, Q, eps, nu, beta, g)``
and ``velocity_ned(*state)`` the implied inertial acceleration is the chain
rule ``a = (d v_ned / d state) . state'`` (divided by dt/ds when the
independent variable is not time). Newton's law gives
``a = C^T (T + A) / m + g k_h`` with the wind DCM ``dcm(*state, control)``.
Both are built symbolically with CasADi (the RHS source is the same numpy
code that runs numerically) and evaluated at given numeric points.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ._physics import newton_acceleration_ned

N_FORCE = 8  # T, D, L, Q, eps, nu, beta, g


def _casadi():
    import casadi as ca

    if hasattr(ca.GlobalOptions, "setNumpyMode"):
        ca.GlobalOptions.setNumpyMode(1)
    return ca


def implied_and_newton(rhs: Callable, velocity_ned: Callable, dcm: Callable, n_state: int, n_control: int = 1,
                       time_rate_index: int | None = None, mass_index: int = -1):
    """CasADi function ``(state, control, forces) -> (a_implied (3), a_newton (3), rhs (n))``."""
    ca = _casadi()
    xs = ca.SX.sym("x", n_state)
    us = ca.SX.sym("u", n_control)
    fs = ca.SX.sym("f", N_FORCE)
    xl = [xs[i] for i in range(n_state)]
    ul = [us[i] for i in range(n_control)]
    fl = [fs[i] for i in range(N_FORCE)]
    f = ca.vertcat(*rhs(*xl, *ul, *fl))
    v = ca.vertcat(*velocity_ned(*xl))
    a_imp = ca.mtimes(ca.jacobian(v, xs), f)
    if time_rate_index is not None:
        a_imp = a_imp / f[time_rate_index]
    c = dcm(*xl, *ul)
    T, D, L, Q, eps, nu, beta, g = fl
    a_new = ca.vertcat(*newton_acceleration_ned(c, xl[mass_index], T, D, L, Q, eps, nu, g))
    return ca.Function("check", [xs, us, fs], [a_imp, a_new, f])


def evaluate(fun, state, control, forces) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    a_imp, a_new, f = fun(np.asarray(state, float), np.atleast_1d(np.asarray(control, float)),
                          np.asarray(forces, float))
    return np.array(a_imp).ravel(), np.array(a_new).ravel(), np.array(f).ravel()

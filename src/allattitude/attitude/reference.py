"""High-accuracy reference attitude: DOP853 on q' = ½ q ⊗ (0, ω(t)), cached.

``scipy.integrate.solve_ivp(method="DOP853", rtol=1e-13, atol=1e-14, dense_output=True)``
on the pure quaternion kinematics (no constraint term: the exact flow keeps |q| = 1).  The
solution is computed once per (rates, duration, q0) and kept in an in-process LRU cache;
:func:`reference_quat` evaluates its dense output (a 7th-order interpolant) on any grid.

Accuracy is checked in ``tests/attitude/test_reference.py`` against two closed forms:
constant rates (q0 ⊗ Exp(ω t)) and coning / torque-free axisymmetric motion
(q0 ⊗ Exp(a x̂ t) ⊗ Exp(ν ẑ t), see :mod:`.rates`); the measured attitude errors are
below 1e-11 rad over 10 s.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np

from .._validate import positive_float
from ..errors import IntegrationError, StepSizeError, UnknownNameError
from .rates import RateProfile, resolve_rates, sample_callable

__all__ = ["reference_solution", "reference_quat", "RTOL", "ATOL"]

RTOL = 1e-13
ATOL = 1e-14


def _rates_fn(obj: Any):
    if isinstance(obj, RateProfile):
        return lambda t: obj(t)
    return lambda t: sample_callable(obj, np.array([t]))[0]


@lru_cache(maxsize=64)
def _solve(rates_key: Any, duration: float, q0: tuple, t0: float):
    from scipy.integrate import solve_ivp

    w = _rates_fn(rates_key)

    def f(t: float, q: np.ndarray) -> np.ndarray:
        p, qq, r = w(t)
        return 0.5 * np.array([
            -(q[1] * p + q[2] * qq + q[3] * r),
            q[0] * p + q[2] * r - q[3] * qq,
            q[0] * qq + q[3] * p - q[1] * r,
            q[0] * r + q[1] * qq - q[2] * p,
        ])

    sol = solve_ivp(f, (t0, t0 + duration), np.array(q0), method="DOP853", rtol=RTOL, atol=ATOL,
                    dense_output=True)
    if not sol.success:  # pragma: no cover - DOP853 on this smooth ODE does not fail
        raise IntegrationError(f"reference: DOP853 failed: {sol.message}")
    return sol


def reference_solution(rates: Any = "shin2006", duration: float = 10.0, q0: Any = None, t0_s: float = 0.0,
                       **profile_params: Any):
    """The cached ``solve_ivp`` result (with ``.sol`` dense output) for these rates.

    Parameters
    ----------
    rates : str, RateProfile, array_like (3,) or callable
        As for :func:`allattitude.propagate`; profile parameters as keyword arguments.
    duration : float
        Horizon [s].
    q0 : array_like (4,), optional
        Initial attitude (identity if omitted).
    """
    opts = dict(profile_params)
    obj = resolve_rates(rates, opts)
    if opts:
        raise UnknownNameError(f"reference_solution: unexpected keyword(s) {sorted(opts)}")
    T = positive_float(duration, "duration", StepSizeError)
    from .options import check_q0 as _check_q0  # same rule as propagate: shape (4,), unit within 1e-6

    q = _check_q0(q0)
    return _solve(obj, T, tuple(float(v) for v in q), float(t0_s))


def reference_quat(t: Any, rates: Any = "shin2006", q0: Any = None, duration: float | None = None,
                   t0_s: float = 0.0, **profile_params: Any) -> np.ndarray:
    """Reference unit quaternions (len(t), 4) at times ``t`` [s].

    ``duration`` defaults to ``max(t) - t0_s``; pass the full horizon to reuse one cached
    solve for several grids.
    """
    t = np.asarray(t, dtype=np.float64)
    T = float(duration) if duration is not None else float(np.max(t) - t0_s)
    sol = reference_solution(rates, T, q0, t0_s, **profile_params)
    q = sol.sol(t).T
    return q / np.linalg.norm(q, axis=-1, keepdims=True)

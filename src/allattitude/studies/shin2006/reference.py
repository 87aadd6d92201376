"""The high-accuracy truth the study's errors are measured against (and the position-quadrature floor)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...errors import AllAttitudeError
from ._util import _f
from .config import STUDY_STEPS_S

__all__ = ["_Reference", "_position_floor", "_reference"]


@dataclass
class _Reference:
    """The library's high-accuracy reference on the study profile, sampled on a grid."""

    t: np.ndarray
    quat: np.ndarray
    euler: np.ndarray
    position: np.ndarray | None
    info: dict[str, Any] = field(default_factory=dict)

    def on(self, t: np.ndarray, step_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """Reference samples at the grid times ``t`` (a prefix of k·step_s) [s]."""
        stride = int(round(step_s / self._h))
        idx = np.rint(np.asarray(t) / self._h).astype(np.int64)
        if stride < 1 or idx[-1] >= self.t.size or not np.allclose(self.t[idx], t, rtol=0, atol=1e-9):
            raise AllAttitudeError(f"shin2006 study: reference grid h={self._h} does not contain step {step_s}")
        pos = None if self.position is None else self.position[idx]
        return self.quat[idx], self.euler[idx], pos

    @property
    def _h(self) -> float:
        return float(self.t[1] - self.t[0])


def _reference(duration_s: float, grid_step_s: float) -> _Reference:
    """Reference solution on the grid k·grid_step_s, k = 0…duration/grid_step.

    Uses the library's reference (:mod:`allattitude.attitude.reference`) when it provides
    one; otherwise (and for the position, which that reference may not carry) integrates
    the quaternion equations of :mod:`allattitude.attitude.quaternion` (k = 0) together with
    ṗ = C(q)ᵀ v_body by DOP853 at rtol = 1e-13 here.
    """
    from scipy.integrate import solve_ivp

    from ...attitude.quaternion import quat_rate
    from ...attitude.rates import shin2006 as shin_profile
    from ...rotation import dcm_from_quat, euler_from_quat

    n = int(round(duration_s / grid_step_s))
    t = np.arange(n + 1) * grid_step_s
    prof = shin_profile()
    v_body = np.array([100.0, 0.0, 0.0])  # the propagator's default body velocity [m/s]

    def rhs(tt: float, x: np.ndarray) -> np.ndarray:
        p, q, r = prof(tt)
        dq = quat_rate(x[0], x[1], x[2], x[3], p, q, r, 0.0)
        C = dcm_from_quat(x[:4] / np.linalg.norm(x[:4]))
        return np.concatenate([dq, C.T @ v_body])

    rtol, atol = 1e-13, 1e-14
    sol = solve_ivp(rhs, (0.0, float(t[-1])), np.array([1.0, 0, 0, 0, 0, 0, 0]), method="DOP853",
                    t_eval=t, rtol=rtol, atol=atol)
    if not sol.success:  # pragma: no cover
        raise AllAttitudeError(f"shin2006 study: reference integration failed: {sol.message}")
    quat = sol.y[:4].T
    quat = quat / np.linalg.norm(quat, axis=1, keepdims=True)
    pos = sol.y[4:].T
    info: dict[str, Any] = {"integrator": "scipy DOP853 on eq. (2) with k = 0 and p' = C(q)^T v_body",
                            "rtol": rtol, "atol": atol, "rhs_evaluations": int(sol.nfev)}
    try:  # the library's own reference, when present, is the one the errors are measured against
        from ...attitude import reference as refmod

        q_lib = np.asarray(refmod.reference_quat(t, rates="shin2006", duration=float(t[-1])))
        from ...rotation import attitude_error

        info["library_reference_vs_local_max_rad"] = float(np.max(attitude_error(q_lib, quat)))
        info["source"] = ("allattitude.attitude.reference.reference_quat (DOP853 rtol 1e-13, dense output); "
                          "position: local DOP853 on [q, p]")
        quat = q_lib
    except (ImportError, AttributeError) as exc:
        info["source"] = "local DOP853 (allattitude.attitude.reference unavailable: " + type(exc).__name__ + ")"
    euler = np.stack(euler_from_quat(quat), axis=-1)  # (N+1, 3): yaw, pitch, roll
    return _Reference(t, quat, euler, pos, info)


def _position_floor(ref: _Reference) -> dict[str, float | None]:
    """Position error [m] that output-grid quadrature alone would give at each study step.

    The propagator integrates ṗ = C(q)ᵀ v_body on its output grid after the run (a cubic-spline
    antiderivative); applying the same quadrature to the *exact* attitude sampled at step h and
    comparing with the DOP853 position shows the floor below which position errors mean nothing.
    """
    from scipy.interpolate import CubicSpline

    from ...rotation import dcm_from_quat

    out: dict[str, float | None] = {}
    v = np.array([100.0, 0.0, 0.0])
    for h in STUDY_STEPS_S:
        stride = int(round(h / ref._h))
        t = ref.t[::stride]
        pdot = np.einsum("nji,j->ni", np.asarray(dcm_from_quat(ref.quat[::stride])), v)
        pos = CubicSpline(t, pdot, axis=0).antiderivative()(t) if t.size >= 4 else None
        out[f"h={h:g}"] = None if pos is None or ref.position is None else _f(
            np.linalg.norm(pos - ref.position[::stride], axis=1).max())
    return out

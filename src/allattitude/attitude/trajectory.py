"""The result of :func:`~.propagate.propagate`: :class:`Trajectory` and its :class:`FailureEvent`.

The integrated state is stored as the method computed it (``native_state``); every derived
array (quaternions, Euler angles, DCMs, position, constraint errors) is computed on first access.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .. import rotation as rot  # the shared rotation library at the boundary (Euler sets → quaternion)
from . import _convert as cv
from .dcm import A13_FAILURE, orthogonality_error
from .dual_euler import reversed_to_ordinary

__all__ = ["FailureEvent", "Trajectory"]


@dataclass(frozen=True)
class FailureEvent:
    """A run-time failure: ``time_s`` [s] and a human-readable ``reason``."""

    time_s: float
    reason: str


def _wrap(a: np.ndarray) -> np.ndarray:
    from ..rotation.angles import wrap_angle

    return np.asarray(wrap_angle(a))


@dataclass
class Trajectory:
    """Result of :func:`propagate` (derived arrays computed lazily on first access).

    Attributes
    ----------
    t : ndarray (N+1,)            sample times [s]
    native_state : ndarray (N+1, n)   integrated state (quaternion 4, dcm 9 row major,
                                  Euler sets 3 = (yaw, pitch, roll) or reversed (ψr, θr, φr))
    euler_set : ndarray (N+1,) int8   dual_euler: 0 ordinary / 1 reversed set per sample
    method, integrator : str
    step_s : float
    options : dict                the options that took effect
    failures : list of FailureEvent
    n_switches : int              dual_euler set switches
    """

    t: np.ndarray
    native_state: np.ndarray
    euler_set: np.ndarray
    method: str
    integrator: str
    step_s: float
    options: dict
    failures: list = field(default_factory=list)
    n_switches: int = 0
    _velocity_body_mps: tuple = (100.0, 0.0, 0.0)
    _position0_m: tuple = (0.0, 0.0, 0.0)

    @classmethod
    def _make(cls, t, native_state, euler_set, method, integrator, step_s, options, failures, n_switches,
              velocity_body_mps, position0_m) -> Trajectory:
        """What ``Trajectory(...)`` does, in a third of its time (the dataclass __init__ with 11 fields was
        ~1.6 us of every propagate call); tests/attitude check the two build the same object."""
        tr = cls.__new__(cls)
        tr.__dict__ = {"t": t, "native_state": native_state, "euler_set": euler_set, "method": method,
                       "integrator": integrator, "step_s": step_s, "options": options, "failures": failures,
                       "n_switches": n_switches, "_velocity_body_mps": velocity_body_mps,
                       "_position0_m": position0_m}
        if method == "dcm":
            tr.__post_init__()
        return tr

    def __post_init__(self) -> None:
        if self.method == "dcm":
            a13 = self.native_state[:, 2]
            bad = np.abs(a13) > A13_FAILURE
            if bad.any():
                # one event per contiguous run of samples with |a13| > 1
                idx = np.flatnonzero(bad)
                starts = idx[np.r_[True, np.diff(idx) > 1]]
                ends = idx[np.r_[np.diff(idx) > 1, True]]
                for s, e in zip(starts, ends):
                    worst = float(np.max(np.abs(a13[s : e + 1])))
                    self.failures.append(FailureEvent(
                        float(self.t[s]),
                        f"dcm: |a13| = {worst:.9g} > 1, pitch = asin(-a13) undefined for "
                        f"t = {self.t[s]:.6g} .. {self.t[e]:.6g} s ({e - s + 1} samples; pitch clipped to ±90°)",
                    ))
            # a matrix far from orthogonal (e.g. the literal cofactor reading collapsing C
            # towards 0) no longer represents an attitude: say so (cheap: first row only)
            with np.errstate(over="ignore", invalid="ignore"):
                r1 = np.sum(self.native_state[:, :3] ** 2, axis=1)
                degenerate = ~(np.abs(r1 - 1.0) <= 0.1)
            if degenerate.any():
                k = int(np.flatnonzero(degenerate)[0])
                self.failures.append(FailureEvent(
                    float(self.t[k]),
                    f"dcm: matrix degenerate (|row 1|^2 = {r1[k]:.6g}, expected 1) from t = {self.t[k]:.6g} s; "
                    "the attitude derived from it is meaningless"))
            self.failures.sort(key=lambda ev: ev.time_s)

    @cached_property
    def quat(self) -> np.ndarray:
        """(N+1, 4) unit quaternions (reference→body) of the computed attitude."""
        x = self.native_state
        if self.method == "quaternion":
            return x / np.linalg.norm(x, axis=1, keepdims=True)
        if self.method == "dcm":
            C = x.reshape(-1, 3, 3)
            with np.errstate(over="ignore", invalid="ignore"):
                return cv.quat_from_dcm(cv.project_to_rotation(C))
        if self.method == "euler321":
            return rot.quat_from_euler(x[:, 0], x[:, 1], x[:, 2])
        q = rot.quat_from_euler(x[:, 0], x[:, 1], x[:, 2])
        rev = self.euler_set == 1
        if rev.any():
            q[rev] = rot.quat_from_reversed_euler(x[rev, 0], x[rev, 1], x[rev, 2])
        return q

    @cached_property
    def euler(self) -> np.ndarray:
        """(N+1, 3) yaw, pitch, roll [rad]; yaw and roll wrapped to [−π, π)."""
        x = self.native_state
        if self.method == "dcm":
            return cv.euler_from_dcm(x.reshape(-1, 3, 3))
        if self.method == "quaternion":
            return cv.euler_from_quat(self.quat)
        e = x.copy()
        if self.method == "dual_euler":
            rev = self.euler_set == 1
            if rev.any():
                e[rev] = np.stack(reversed_to_ordinary(x[rev, 0], x[rev, 1], x[rev, 2]), axis=-1)
        e[:, 0] = _wrap(e[:, 0])
        e[:, 2] = _wrap(e[:, 2])
        return e

    @cached_property
    def dcm(self) -> np.ndarray:
        """(N+1, 3, 3) C_body←ref (dcm method: the integrated matrix itself)."""
        if self.method == "dcm":
            return self.native_state.reshape(-1, 3, 3)
        return cv.dcm_from_quat(self.quat)

    @cached_property
    def position(self) -> np.ndarray:
        """(N+1, 3) position [m] in the reference frame, ṗ = C(q)ᵀ v_body.

        Integrated on access over the output grid with the antiderivative of a cubic
        spline through ṗ(t_n) (error O(h⁴), far below the attitude errors it reflects).
        """
        v = np.asarray(self._velocity_body_mps)
        pdot = np.einsum("nji,j->ni", cv.dcm_from_quat(self.quat), v)
        p0 = np.asarray(self._position0_m)
        if self.t.size < 2:
            return p0[None, :].copy()
        if self.t.size < 4:
            dt = np.diff(self.t)[:, None]
            incr = np.cumsum(0.5 * dt * (pdot[1:] + pdot[:-1]), axis=0)
            return np.vstack([p0, p0 + incr])
        from scipy.interpolate import CubicSpline

        return p0 + CubicSpline(self.t, pdot, axis=0).antiderivative()(self.t)

    @cached_property
    def norm_error(self) -> np.ndarray:
        """(N+1,) |q| − 1 of the integrated quaternion (quaternion method only)."""
        if self.method != "quaternion":
            raise AttributeError("norm_error: only the quaternion method integrates a norm")
        return np.linalg.norm(self.native_state, axis=1) - 1.0

    @cached_property
    def orthogonality_error(self) -> np.ndarray:
        """(N+1,) max|CᵀC − I| of the integrated matrix (dcm method only)."""
        if self.method != "dcm":
            raise AttributeError("orthogonality_error: only the dcm method integrates a matrix")
        return orthogonality_error(self.native_state)

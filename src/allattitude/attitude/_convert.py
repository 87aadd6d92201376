"""Vectorised attitude conversions used at the propagator boundary (NumPy, any leading shape).

Conventions (DESIGN.md §2): q = (q0, q1, q2, q3) Hamilton, scalar first, rotating the
reference frame into the body frame; ``C = dcm_body_from_ref(q)`` so v_body = C v_ref;
Euler 3-2-1 (yaw ψ, pitch θ, roll φ) with C = R_x(φ) R_y(θ) R_z(ψ) (frame rotations);
reversed 3-1-2 set of the 2006 study C = R_y(θr) R_x(φr) R_z(ψr).

The propagator uses :mod:`allattitude.rotation` for Euler-set → quaternion at the
boundary; these local versions remain where they are measurably faster on long arrays
(10⁵ samples: dcm_from_quat 16 vs 52 ms, quat_from_dcm 56 vs 344 ms) or where the input is not
a rotation (the integrated DCM is projected first; ``rotation.quat_from_dcm`` rightly refuses
non-orthogonal matrices).  Euler angles come from the one robust extraction of
:mod:`allattitude.rotation` (a naive local copy split yaw and roll arbitrarily at ±90° pitch).
``tests/attitude/test_convert.py`` checks them against SciPy and :mod:`allattitude.rotation`.
"""

from __future__ import annotations


import numpy as np

__all__ = [
    "dcm_from_quat",
    "quat_from_dcm",
    "euler_from_dcm",
    "quat_from_euler321",
    "quat_from_euler312r",
    "dcm_from_euler321",
    "dcm_from_euler312r",
    "euler_from_quat",
    "project_to_rotation",
]


def dcm_from_quat(q: np.ndarray) -> np.ndarray:
    """C_body←ref of shape (..., 3, 3) from quaternions (..., 4) (not renormalised)."""
    q0, q1, q2, q3 = np.moveaxis(np.asarray(q, dtype=np.float64), -1, 0)
    C = np.empty(q0.shape + (3, 3))
    C[..., 0, 0] = q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3
    C[..., 0, 1] = 2.0 * (q1 * q2 + q0 * q3)
    C[..., 0, 2] = 2.0 * (q1 * q3 - q0 * q2)
    C[..., 1, 0] = 2.0 * (q1 * q2 - q0 * q3)
    C[..., 1, 1] = q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3
    C[..., 1, 2] = 2.0 * (q2 * q3 + q0 * q1)
    C[..., 2, 0] = 2.0 * (q1 * q3 + q0 * q2)
    C[..., 2, 1] = 2.0 * (q2 * q3 - q0 * q1)
    C[..., 2, 2] = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3
    return C


def quat_from_dcm(C: np.ndarray) -> np.ndarray:
    """Unit quaternion (..., 4) from a rotation matrix C_body←ref (..., 3, 3) (Shepperd).

    The branch with the largest diagonal-derived term is used, so the result is accurate
    everywhere; the sign is chosen with q0 ≥ 0 where q0 is the pivot.
    """
    C = np.asarray(C, dtype=np.float64)
    c11, c22, c33 = C[..., 0, 0], C[..., 1, 1], C[..., 2, 2]
    tr = c11 + c22 + c33
    cand = np.stack([tr, c11, c22, c33], axis=-1)
    k = np.argmax(cand, axis=-1)
    out = np.empty(C.shape[:-2] + (4,))
    # differences of off-diagonal elements: d1 = 4 q0 q1, etc. (C = R(q)^T)
    d1 = C[..., 1, 2] - C[..., 2, 1]
    d2 = C[..., 2, 0] - C[..., 0, 2]
    d3 = C[..., 0, 1] - C[..., 1, 0]
    s12 = C[..., 0, 1] + C[..., 1, 0]  # 4 q1 q2
    s13 = C[..., 0, 2] + C[..., 2, 0]  # 4 q1 q3
    s23 = C[..., 1, 2] + C[..., 2, 1]  # 4 q2 q3
    with np.errstate(invalid="ignore", divide="ignore"):
        r0 = np.sqrt(np.maximum(1.0 + tr, 0.0)) * 0.5
        r1 = np.sqrt(np.maximum(1.0 + c11 - c22 - c33, 0.0)) * 0.5
        r2 = np.sqrt(np.maximum(1.0 - c11 + c22 - c33, 0.0)) * 0.5
        r3 = np.sqrt(np.maximum(1.0 - c11 - c22 + c33, 0.0)) * 0.5
        b0 = np.stack([r0, d1 / (4 * r0), d2 / (4 * r0), d3 / (4 * r0)], axis=-1)
        b1 = np.stack([d1 / (4 * r1), r1, s12 / (4 * r1), s13 / (4 * r1)], axis=-1)
        b2 = np.stack([d2 / (4 * r2), s12 / (4 * r2), r2, s23 / (4 * r2)], axis=-1)
        b3 = np.stack([d3 / (4 * r3), s13 / (4 * r3), s23 / (4 * r3), r3], axis=-1)
    out = np.where((k == 0)[..., None], b0, np.where((k == 1)[..., None], b1, np.where((k == 2)[..., None], b2, b3)))
    out /= np.linalg.norm(out, axis=-1, keepdims=True)
    return out


#: cos(pitch) below which a DCM is read as exactly vertical (yaw and roll then share one axis).
_LOCK_COS = 1e-12


def euler_from_dcm(C: np.ndarray) -> np.ndarray:
    """(yaw, pitch, roll) [rad] (..., 3) read off C_body←ref (which may be slightly non-orthogonal):
    θ = asin(−C13) (C13 clipped, so an overshoot of |a13| past 1 reads as ±90°); ψ = atan2(C12, C11),
    φ = atan2(C23, C33); at the vertical (cos θ < 1e-12), where those are 0/0, φ = 0 and
    ψ = atan2(−C21, C22), the defined ψ ∓ φ (the convention of :mod:`allattitude.rotation`)."""
    C = np.asarray(C, dtype=np.float64)
    pitch = np.arcsin(np.clip(-C[..., 0, 2], -1.0, 1.0))
    lock = np.hypot(C[..., 0, 0], C[..., 0, 1]) < _LOCK_COS
    roll = np.where(lock, 0.0, np.arctan2(C[..., 1, 2], C[..., 2, 2]))
    yaw = np.where(lock, np.arctan2(-C[..., 1, 0], C[..., 1, 1]), np.arctan2(C[..., 0, 1], C[..., 0, 0]))
    return np.stack([yaw, pitch, roll], axis=-1)


def euler_from_quat(q: np.ndarray) -> np.ndarray:
    """(yaw, pitch, roll) [rad] (..., 3) from quaternions (..., 4): the robust extraction of
    :mod:`allattitude.rotation` (at ±90° pitch yaw carries the defined yaw∓roll and roll is 0;
    the naive atan2 formulas used here before split them arbitrarily there)."""
    from ..rotation.euler import euler_parts_from_quat

    yaw, pitch, roll, _ = euler_parts_from_quat(np.asarray(q, dtype=np.float64))
    return np.stack([yaw, pitch, roll], axis=-1)


def _axis_quat(angle: np.ndarray, axis: int) -> np.ndarray:
    out = np.zeros(np.shape(angle) + (4,))
    out[..., 0] = np.cos(0.5 * angle)
    out[..., axis + 1] = np.sin(0.5 * angle)
    return out


def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a0, a1, a2, a3 = np.moveaxis(a, -1, 0)
    b0, b1, b2, b3 = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
            a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
            a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1,
            a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0,
        ],
        axis=-1,
    )


def quat_from_euler321(yaw: np.ndarray, pitch: np.ndarray, roll: np.ndarray) -> np.ndarray:
    """q = q_z(ψ) ⊗ q_y(θ) ⊗ q_x(φ), i.e. C(q) = R_x(φ) R_y(θ) R_z(ψ) (the package's one formula)."""
    from ..rotation.euler import quat_parts_from_euler

    return np.stack(quat_parts_from_euler(np.asarray(yaw, float), np.asarray(pitch, float), np.asarray(roll, float)),
                    axis=-1)


def quat_from_euler312r(yaw_r: np.ndarray, pitch_r: np.ndarray, roll_r: np.ndarray) -> np.ndarray:
    """Reversed set: q = q_z(ψr) ⊗ q_x(φr) ⊗ q_y(θr), i.e. C(q) = R_y(θr) R_x(φr) R_z(ψr)."""
    return _qmul(_qmul(_axis_quat(np.asarray(yaw_r, float), 2), _axis_quat(np.asarray(roll_r, float), 0)),
                 _axis_quat(np.asarray(pitch_r, float), 1))


def dcm_from_euler321(yaw: np.ndarray, pitch: np.ndarray, roll: np.ndarray) -> np.ndarray:
    """C_body←ref = R_x(φ) R_y(θ) R_z(ψ) (..., 3, 3)."""
    return dcm_from_quat(quat_from_euler321(yaw, pitch, roll))


def dcm_from_euler312r(yaw_r: np.ndarray, pitch_r: np.ndarray, roll_r: np.ndarray) -> np.ndarray:
    """C_body←ref = R_y(θr) R_x(φr) R_z(ψr) (..., 3, 3)."""
    return dcm_from_quat(quat_from_euler312r(yaw_r, pitch_r, roll_r))


def project_to_rotation(C: np.ndarray) -> np.ndarray:
    """Closest rotation matrix (Frobenius norm; polar factor via SVD) to each C (..., 3, 3)."""
    U, _, Vt = np.linalg.svd(C)
    R = U @ Vt
    neg = np.linalg.det(R) < 0
    if np.any(neg):  # improper input: flip the weakest singular direction
        U = U.copy()
        U[neg, :, 2] *= -1.0
        R = U @ Vt
    return R

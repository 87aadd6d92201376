"""The 2006 study's reversed Euler set (3-1-2): ``C = R_y(θr) R_x(φr) R_z(ψr)``.

With the frame rotation matrices R1, R2, R3 of :mod:`.euler`, the reversed set of the
2006 study (its eq. 6, ``A = [Θr]_y [Φr]_x [Ψr]_z``) is

    C_body<-ref = R2(pitch_r) R1(roll_r) R3(yaw_r)

i.e. yaw ψr about z, then roll φr about the new x, then pitch θr about the new y.  Its
quaternion is ``qz(ψr) ⊗ qx(φr) ⊗ qy(θr)`` and ``sin φr = C23``; it is singular at
``φr = ±π/2`` (where the ordinary pitch θ = 0), and regular at θ = ±90°.

Extraction reuses the robust 3-2-1 code: relabelling the axes by the proper rotation
``M: x -> y, y -> x, z -> -z`` maps ``Rz(ψr) Rx(φr) Ry(θr)`` onto
``Rz(-ψr) Ry(φr) Rx(θr)``, a 3-2-1 sequence, and the quaternion onto
``(q0, q2, q1, -q3)``.  So ``yaw_r = -yaw(q')``, ``roll_r = pitch(q')`` and
``pitch_r = roll(q')`` with the 3-2-1 angles of ``q'``.  At the
singularity (``roll_r`` = ±90° within ~1e-15 rad) ``pitch_r = 0`` and the combination
goes to ``yaw_r`` — the same choice as the 3-2-1 set.  Ranges: yaw_r, pitch_r in
(-π, π], roll_r in [-π/2, π/2].
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._typing import ArrayLike

from .dcm import _quat_from_dcm
from .euler import EULER_SINGULAR_TOL, _wrap, _ypr
from .validate import ROTATION_MATRIX_TOL, _angle_array, _broadcast, _scalar_out, _tolerance, _unit_quat, check_rotation_matrix

__all__ = [
    "quat_from_reversed_euler",
    "reversed_euler_from_quat",
    "dcm_from_reversed_euler",
    "reversed_euler_from_dcm",
    "reversed_euler_singular",
]


def _angles(yaw_r: ArrayLike, pitch_r: ArrayLike, roll_r: ArrayLike) -> tuple[np.ndarray, ...]:
    names = ["yaw_r", "pitch_r", "roll_r"]
    return _broadcast([_angle_array(a, n) for a, n in zip((yaw_r, pitch_r, roll_r), names)], names)


def _quat_312(yaw_r: np.ndarray, pitch_r: np.ndarray, roll_r: np.ndarray) -> np.ndarray:
    cy, sy = np.cos(0.5 * yaw_r), np.sin(0.5 * yaw_r)
    cp, sp = np.cos(0.5 * pitch_r), np.sin(0.5 * pitch_r)
    cr, sr = np.cos(0.5 * roll_r), np.sin(0.5 * roll_r)
    # qz(ψr) ⊗ qx(φr) ⊗ qy(θr) multiplied out.
    return np.stack(
        [
            cy * cr * cp - sy * sr * sp,
            cy * sr * cp - sy * cr * sp,
            cy * cr * sp + sy * sr * cp,
            sy * cr * cp + cy * sr * sp,
        ],
        axis=-1,
    )


def _reversed(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    qp = np.stack([q[..., 0], q[..., 2], q[..., 1], -q[..., 3]], axis=-1)
    y, p, r, margin = _ypr(qp)
    return _wrap(-y), r, p, margin  # yaw_r, pitch_r, roll_r, margin of roll_r from ±90°


def quat_from_reversed_euler(yaw_r: ArrayLike, pitch_r: ArrayLike, roll_r: ArrayLike) -> np.ndarray:
    """Quaternion of the reversed (3-1-2) Euler set, ``qz(ψr) ⊗ qx(φr) ⊗ qy(θr)``.

    Parameters
    ----------
    yaw_r, pitch_r, roll_r : array_like, broadcastable
        ψr, θr, φr in rad.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        Unit quaternion (reference -> body) with ``C(q) = R2(θr) R1(φr) R3(ψr)``.
    """
    return _quat_312(*_angles(yaw_r, pitch_r, roll_r))


def reversed_euler_from_quat(
    q: ArrayLike, return_singular: bool = False, tol: float = EULER_SINGULAR_TOL
) -> tuple[Any, ...]:
    """Reversed-set angles (yaw_r, pitch_r, roll_r) of an attitude quaternion.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit quaternion (within ``UNIT_QUAT_TOL``).
    return_singular : bool
        Also return the flag ``π/2 - |roll_r| <= tol``.
    tol : float
        Singularity tolerance in rad.

    Returns
    -------
    yaw_r, pitch_r, roll_r[, singular] : numpy.ndarray, shape (...)
        Never NaN; at ``roll_r = ±90°`` pitch_r = 0 (see module notes).
    """
    y, p, r, margin = _reversed(_unit_quat(q, "q"))
    out = (_scalar_out(y), _scalar_out(p), _scalar_out(r))
    return out + (_scalar_out(margin <= _tolerance(tol)),) if return_singular else out


def reversed_euler_singular(q: ArrayLike, tol: float = EULER_SINGULAR_TOL) -> Any:
    """True where the reversed set's roll_r is within ``tol`` rad of ±90° (ordinary pitch ≈ 0)."""
    return _scalar_out(_reversed(_unit_quat(q, "q"))[3] <= _tolerance(tol))


def dcm_from_reversed_euler(yaw_r: ArrayLike, pitch_r: ArrayLike, roll_r: ArrayLike) -> np.ndarray:
    """Direction cosine matrix of the reversed set, ``C_body<-ref = R2(θr) R1(φr) R3(ψr)``.

    Parameters
    ----------
    yaw_r, pitch_r, roll_r : array_like, broadcastable
        ψr, θr, φr in rad.

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
        ``[[cθ cψ - sθ sφ sψ, cθ sψ + sθ sφ cψ, -sθ cφ], [-cφ sψ, cφ cψ, sφ],
        [sθ cψ + cθ sφ sψ, sθ sψ - cθ sφ cψ, cθ cφ]]`` (r subscripts dropped).

    References
    ----------
    2006 study, eq. (6).
    """
    y, p, r = _angles(yaw_r, pitch_r, roll_r)
    cy, sy = np.cos(y), np.sin(y)
    cp, sp = np.cos(p), np.sin(p)
    cr, sr = np.cos(r), np.sin(r)
    c = np.empty(y.shape + (3, 3))
    c[..., 0, 0] = cp * cy - sp * sr * sy
    c[..., 0, 1] = cp * sy + sp * sr * cy
    c[..., 0, 2] = -sp * cr
    c[..., 1, 0] = -cr * sy
    c[..., 1, 1] = cr * cy
    c[..., 1, 2] = sr
    c[..., 2, 0] = sp * cy + cp * sr * sy
    c[..., 2, 1] = sp * sy - cp * sr * cy
    c[..., 2, 2] = cp * cr
    return c


def reversed_euler_from_dcm(
    c: ArrayLike, return_singular: bool = False, tol: float = EULER_SINGULAR_TOL
) -> tuple[Any, ...]:
    """Reversed-set angles of a rotation matrix ``C_body<-ref`` (via Shepperd's quaternion).

    Raises
    ------
    ShapeError, NonFiniteError, NotRotationMatrixError
    """
    arr = check_rotation_matrix(c, "C", ROTATION_MATRIX_TOL)
    y, p, r, margin = _reversed(_quat_from_dcm(arr))
    out = (_scalar_out(y), _scalar_out(p), _scalar_out(r))
    return out + (_scalar_out(margin <= _tolerance(tol)),) if return_singular else out

"""Euler angles 3-2-1 (yaw ψ, pitch θ, roll φ) <-> quaternion and DCM.

Definition (thesis eq. 2.4 with χ, γ, μ for wind axes; docs/conventions.md): starting from the
reference frame, rotate about z by yaw, then about the new y by pitch, then about the
new x by roll.  With the frame (passive) rotation matrices

    R1(a) = [[1, 0, 0], [0, cos a, sin a], [0, -sin a, cos a]]
    R2(a) = [[cos a, 0, -sin a], [0, 1, 0], [sin a, 0, cos a]]
    R3(a) = [[cos a, sin a, 0], [-sin a, cos a, 0], [0, 0, 1]]

the attitude is ``C_body<-ref = R1(roll) R2(pitch) R3(yaw)``; ``pitch = asin(-C13)``.
The quaternion is ``q = qz(yaw) ⊗ qy(pitch) ⊗ qx(roll)`` with ``qz(a) = (cos a/2, 0, 0,
sin a/2)`` etc., which is the thesis's eq. (4.39) (checked: tests compare it with the
product and with eq. 4.26).  Ranges returned: yaw, roll in (-π, π], pitch in [-π/2, π/2].

Extraction (robust form, not the thesis's asin/atan2 eqs. 4.41, 4.44, 4.45).  With
``c = cos(θ/2)``, ``s = sin(θ/2)`` eq. (4.39) gives exactly

    q0 - q2 = (c - s) cos((ψ+φ)/2),   q1 + q3 = (c - s) sin((ψ+φ)/2)
    q0 + q2 = (c + s) cos((ψ-φ)/2),   q3 - q1 = (c + s) sin((ψ-φ)/2)

and ``cos θ = (c+s)(c-s)``, ``sin θ = 2 (q0 q2 - q1 q3)``.  So

    θ   = atan2(2 (q0 q2 - q1 q3), |(q0+q2, q3-q1)| · |(q0-q2, q1+q3)|)
    ψ+φ = 2 atan2(q1 + q3, q0 - q2),   ψ-φ = 2 atan2(q3 - q1, q0 + q2).

Every quantity comes from an ``atan2``, so no input gives NaN, and pitch is accurate to
a few ulp even at ±90° (an ``asin`` loses half the digits there).  Near pitch +90° only
ψ-φ is well determined (and near -90° only ψ+φ); the other combination is computed from
numbers of size ``|c ∓ s| ≈ (π/2 - |θ|)/√2`` and has an error of about
``1e-16 / (π/2 - |θ|)`` rad, which cancels when the angles are turned back into an
attitude: the returned angles always reproduce the attitude to about 1e-15 rad.

**Choice at the singularity.**  Where the ill-determined combination is numerically
undefined (``|c ∓ s| <= 2**-50 |q|``, i.e. pitch within about 1e-15 rad of ±90°), roll is
set to 0 and the whole yaw/roll combination is put in yaw:
``yaw = ψ - φ`` at pitch = +90°, ``yaw = ψ + φ`` at pitch = -90°.  Callers learn that they
are at (or near) the singularity from :func:`euler_singular` or
``euler_from_quat(q, return_singular=True)``, flagged where ``π/2 - |pitch| <= tol``
(default :data:`EULER_SINGULAR_TOL` = 1e-6 rad, where the individual yaw and roll values
have lost about six of their sixteen digits).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._typing import ArrayLike, Numeric

from .angles import wrap_angle

from .dcm import _quat_from_dcm
from .quaternion import _canonical_sign
from .validate import (
    ROTATION_MATRIX_TOL,
    _angle_array,
    _broadcast,
    _scalar_out,
    _tolerance,
    _unit_quat,
    check_rotation_matrix,
)

__all__ = [
    "EULER_SINGULAR_TOL",
    "quat_from_euler",
    "euler_from_quat",
    "dcm_from_euler",
    "euler_from_dcm",
    "euler_singular",
]

#: Default distance (rad) of pitch from ±90° below which :func:`euler_singular` is True.
EULER_SINGULAR_TOL = 1e-6
# Relative size of |c -/+ s| below which the ill-determined combination is pure noise.
_EXACT = 2.0**-50


def _wrap(a: np.ndarray) -> np.ndarray:
    """Wrap angles to (-π, π] (the package's one wrap, always an array here)."""
    return np.asarray(wrap_angle(a))


def _quat_321(yaw: np.ndarray, pitch: np.ndarray, roll: np.ndarray) -> np.ndarray:
    """Eq. (4.39) on arrays (no validation), shape (..., 4)."""
    return np.stack(np.broadcast_arrays(*quat_parts_from_euler(yaw, pitch, roll)), axis=-1)


def _ypr(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Robust 3-2-1 extraction on (any-norm, non-zero) quaternion arrays.

    Returns yaw, pitch, roll and the margin ``π/2 - |pitch|`` (rad).
    """
    # Fixing the sign first makes q and -q give bit-identical angles.
    q0, q1, q2, q3 = np.moveaxis(_canonical_sign(q), -1, 0)
    a_c, a_s = q0 - q2, q1 + q3  # (c - s) (cos, sin)((ψ+φ)/2)
    b_c, b_s = q0 + q2, q3 - q1  # (c + s) (cos, sin)((ψ-φ)/2)
    m_minus = np.hypot(a_c, a_s)  # |c - s| |q|
    m_plus = np.hypot(b_c, b_s)  # |c + s| |q|
    nrm = np.sqrt(m_minus**2 + m_plus**2) / np.sqrt(2.0)  # = |q|  (c-s)^2 + (c+s)^2 = 2
    pitch = np.arctan2(2.0 * (q0 * q2 - q1 * q3), m_minus * m_plus)
    at_up = m_minus <= _EXACT * nrm  # pitch = +90°: ψ+φ undefined
    at_down = m_plus <= _EXACT * nrm  # pitch = -90°: ψ-φ undefined
    s = 2.0 * np.arctan2(a_s, a_c)  # ψ + φ
    d = 2.0 * np.arctan2(b_s, b_c)  # ψ - φ
    yaw = np.where(at_up, d, np.where(at_down, s, 0.5 * (s + d)))
    roll = np.where(at_up | at_down, 0.0, 0.5 * (s - d))
    # Pitch exactly ±π/2 when numerically there (atan2 already gives it to an ulp).
    pitch = np.where(at_up, 0.5 * np.pi, np.where(at_down, -0.5 * np.pi, pitch))
    margin = 0.5 * np.pi - np.abs(pitch)
    # "+ 0.0" turns -0.0 into 0.0 so printed angles do not show "-0".
    return _wrap(yaw) + 0.0, pitch + 0.0, _wrap(roll) + 0.0, margin


#: :func:`euler_from_quat`'s extraction without its checks (any-norm quaternions, NaN rows stay NaN),
#: for callers that checked their input: (yaw, pitch, roll, π/2 - |pitch|).
euler_parts_from_quat = _ypr


def _dcm_321(yaw: np.ndarray, pitch: np.ndarray, roll: np.ndarray) -> np.ndarray:
    """Thesis eq. (2.4): C = R1(roll) R2(pitch) R3(yaw) (no validation)."""
    cy, sy = np.cos(yaw), np.sin(yaw)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cr, sr = np.cos(roll), np.sin(roll)
    c = np.empty(np.broadcast_shapes(np.shape(yaw), np.shape(pitch), np.shape(roll)) + (3, 3))
    c[..., 0, 0] = cp * cy
    c[..., 0, 1] = cp * sy
    c[..., 0, 2] = -sp
    c[..., 1, 0] = sr * sp * cy - cr * sy
    c[..., 1, 1] = sr * sp * sy + cr * cy
    c[..., 1, 2] = sr * cp
    c[..., 2, 0] = cr * sp * cy + sr * sy
    c[..., 2, 1] = cr * sp * sy - sr * cy
    c[..., 2, 2] = cr * cp
    return c


def _angles(yaw: ArrayLike, pitch: ArrayLike, roll: ArrayLike, names: tuple[str, str, str]) -> tuple[np.ndarray, ...]:
    arrs = [_angle_array(a, n) for a, n in zip((yaw, pitch, roll), names)]
    return _broadcast(arrs, list(names))


def quat_parts_from_euler(yaw: Numeric, pitch: Numeric, roll: Numeric) -> tuple[Numeric, Numeric, Numeric, Numeric]:
    """(q0, q1, q2, q3) of the 3-2-1 sequence (thesis eq. 4.39), ``C(q) = C_body<-ref``; no validation.

    numpy functions only and a tuple out: the same source runs on floats, arrays and CasADi
    symbols (the one 3-2-1 -> quaternion formula of the package).
    """
    cy, sy = np.cos(0.5 * yaw), np.sin(0.5 * yaw)
    cp, sp = np.cos(0.5 * pitch), np.sin(0.5 * pitch)
    cr, sr = np.cos(0.5 * roll), np.sin(0.5 * roll)
    q0 = cr * cp * cy + sr * sp * sy
    q1 = sr * cp * cy - cr * sp * sy
    q2 = cr * sp * cy + sr * cp * sy
    q3 = cr * cp * sy - sr * sp * cy
    return q0, q1, q2, q3



def quat_from_euler(yaw: ArrayLike, pitch: ArrayLike, roll: ArrayLike) -> np.ndarray:
    """Quaternion of the 3-2-1 Euler angles (thesis eq. 4.39).

    Parameters
    ----------
    yaw, pitch, roll : array_like, broadcastable
        Euler angles ψ, θ, φ in rad (for wind axes: χ, γ, μ).  Any finite values.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        ``q = qz(yaw) ⊗ qy(pitch) ⊗ qx(roll)``, unit, reference -> body, exactly the
        sign given by eq. (4.39) (``q0`` may be negative; use :func:`quat_canonical`
        for ``q0 >= 0``).

    Raises
    ------
    NonFiniteError
        If an angle is NaN or infinite (the message names it).
    """
    y, p, r = _angles(yaw, pitch, roll, ("yaw", "pitch", "roll"))
    return _quat_321(y, p, r)


def euler_from_quat(q: ArrayLike, return_singular: bool = False, tol: float = EULER_SINGULAR_TOL) -> tuple[Any, ...]:
    """3-2-1 Euler angles (yaw, pitch, roll) of an attitude quaternion.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Attitude quaternion (reference -> body); unit within ``UNIT_QUAT_TOL``.
    return_singular : bool
        Also return the singularity flag of :func:`euler_singular`.
    tol : float
        Distance (rad) of pitch from ±90° that counts as singular for the flag.

    Returns
    -------
    yaw, pitch, roll : numpy.ndarray, shape (...)
        Angles in rad; yaw, roll in (-π, π], pitch in [-π/2, π/2].  At pitch = ±90°
        (within about 1e-15 rad) roll = 0 and the yaw/roll combination is in yaw
        (see the module notes).  Never NaN.
    singular : numpy.ndarray of bool, shape (...)
        Only if ``return_singular``: ``π/2 - |pitch| <= tol``.

    Raises
    ------
    ShapeError, NonFiniteError, NotUnitQuaternionError

    References
    ----------
    Thesis eqs. (4.41), (4.44), (4.45) (same angles; different, robust formulas).
    """
    qq = _unit_quat(q, "q")
    y, p, r, margin = _ypr(qq)
    out = (_scalar_out(y), _scalar_out(p), _scalar_out(r))
    if return_singular:
        return out + (_scalar_out(margin <= _tolerance(tol)),)
    return out


def euler_singular(q: ArrayLike, tol: float = EULER_SINGULAR_TOL) -> Any:
    """True where the attitude's 3-2-1 pitch is within ``tol`` rad of ±90°.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Attitude quaternion; unit within ``UNIT_QUAT_TOL``.
    tol : float
        Distance from ±90° in rad.

    Returns
    -------
    numpy.ndarray of bool, shape (...)
    """
    qq = _unit_quat(q, "q")
    return _scalar_out(_ypr(qq)[3] <= _tolerance(tol))


def dcm_from_euler(yaw: ArrayLike, pitch: ArrayLike, roll: ArrayLike) -> np.ndarray:
    """Direction cosine matrix ``C_body<-ref = R1(roll) R2(pitch) R3(yaw)`` (thesis eq. 2.4).

    Parameters
    ----------
    yaw, pitch, roll : array_like, broadcastable
        Euler angles in rad.

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
    """
    y, p, r = _angles(yaw, pitch, roll, ("yaw", "pitch", "roll"))
    return _dcm_321(y, p, r)


def euler_from_dcm(c: ArrayLike, return_singular: bool = False, tol: float = EULER_SINGULAR_TOL) -> tuple[Any, ...]:
    """3-2-1 Euler angles of a direction cosine matrix ``C_body<-ref``.

    Goes through Shepperd's quaternion, so the singular behaviour is exactly that of
    :func:`euler_from_quat` (pitch = asin(-C13) evaluated in a robust atan2 form).

    Parameters
    ----------
    c : array_like, shape (..., 3, 3)
        Rotation matrices, orthogonal within ``ROTATION_MATRIX_TOL``.
    return_singular, tol
        As in :func:`euler_from_quat`.

    Returns
    -------
    yaw, pitch, roll[, singular] : numpy.ndarray, shape (...)

    Raises
    ------
    ShapeError, NonFiniteError, NotRotationMatrixError
    """
    arr = check_rotation_matrix(c, "C", ROTATION_MATRIX_TOL)
    y, p, r, margin = _ypr(_quat_from_dcm(arr))
    out = (_scalar_out(y), _scalar_out(p), _scalar_out(r))
    if return_singular:
        return out + (_scalar_out(margin <= _tolerance(tol)),)
    return out


"""Rotation vector / axis-angle <-> quaternion, and spherical linear interpolation.

A rotation vector ``σ = angle · axis`` and its quaternion are related by the
exponential map (docs/formulations.md, Integrators)::

    q = Exp(σ) = (cos(|σ|/2), sin(|σ|/2) σ/|σ|)

The attitude ``q`` is reached from the reference frame by turning it through ``|σ|``
about ``axis`` (right-handed); the axis has the same components in both frames.  This
is also SciPy's ``Rotation.from_rotvec`` (whose matrix is ``C_body<-ref`` transposed).
A body-frame step ``q_{n+1} = q_n ⊗ Exp(h ω_body)`` is the Lie-group update.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._typing import ArrayLike

from ..errors import InputError, ShapeError
from .quaternion import _conj, _mul
from .validate import _angle_array, _first_index, _robust_norm, _scalar_out, _unit_quat, _vec_array

__all__ = [
    "quat_exp",
    "quat_log",
    "quat_from_rotvec",
    "rotvec_from_quat",
    "quat_from_axis_angle",
    "axis_angle_from_quat",
    "slerp",
]


def _exp(sigma: np.ndarray) -> np.ndarray:
    # scaled norm: sum(σ²) overflows to inf for |σ| > ~1e154 and sin(inf) is NaN
    angle = _robust_norm(sigma)
    half = 0.5 * angle
    # sin(|σ|/2)/|σ| with its series below 1e-6 (error < 1e-25 there; avoids 0/0).
    small = angle < 1e-6
    a_small = np.where(small, angle, 0.0)  # series only where it is used (no overflow warning)
    k = np.where(small, 0.5 - a_small * a_small / 48.0, np.sin(half) / np.where(small, 1.0, angle))
    return np.concatenate([np.cos(half)[..., None], k[..., None] * sigma], axis=-1)


def _log(q: np.ndarray) -> np.ndarray:
    """Rotation vector of unit quaternions, angle in [0, π] (uses the q0 >= 0 sign)."""
    w = q[..., 0]
    v = q[..., 1:]
    sgn = np.where(w < 0.0, -1.0, 1.0)
    w = w * sgn
    v = v * sgn[..., None]
    n = np.sqrt(np.sum(v * v, axis=-1))
    angle = 2.0 * np.arctan2(n, w)  # accurate for small and large angles alike
    k = np.where(n > 0.0, angle / np.where(n > 0.0, n, 1.0), 2.0)
    return k[..., None] * v


def quat_exp(rotvec: ArrayLike) -> np.ndarray:
    """Unit quaternion of a rotation vector, ``Exp(σ) = (cos(|σ|/2), sin(|σ|/2) σ/|σ|)``.

    Parameters
    ----------
    rotvec : array_like, shape (..., 3)
        Rotation vectors ``σ`` in rad (any length; ``|σ| > π`` wraps around).

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        Unit quaternion; accurate for tiny ``|σ|`` (no 0/0 at ``σ = 0``).

    Raises
    ------
    ShapeError, NonFiniteError
    """
    return _exp(_vec_array(rotvec, "rotvec"))


def quat_log(q: ArrayLike) -> np.ndarray:
    """Rotation vector of an attitude quaternion (inverse of :func:`quat_exp`).

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit quaternion (within ``UNIT_QUAT_TOL``).

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        ``σ`` with ``|σ| in [0, π]`` and ``quat_exp(σ) = ±q``; ``q`` and ``-q`` give the
        same ``σ`` (for half turns, ``|σ| = π``, the sign follows the vector part of
        ``q`` as given).  Accurate for tiny angles (``2 atan2(|v|, |q0|)``).
    """
    return _log(_unit_quat(q, "q"))


#: Alias of :func:`quat_exp`.
quat_from_rotvec = quat_exp
#: Alias of :func:`quat_log`.
rotvec_from_quat = quat_log


def quat_from_axis_angle(axis: ArrayLike, angle: ArrayLike) -> np.ndarray:
    """Quaternion of a rotation through ``angle`` about ``axis``.

    Parameters
    ----------
    axis : array_like, shape (..., 3)
        Rotation axis (normalized here; must be non-zero).
    angle : array_like, shape (...)
        Rotation angle in rad (right-handed about ``axis``); broadcasts with ``axis``.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        ``(cos(angle/2), sin(angle/2) axis/|axis|)``.

    Raises
    ------
    ShapeError, NonFiniteError
    InputError
        If ``axis`` is the zero vector.
    """
    ax = _vec_array(axis, "axis")
    ang = _angle_array(angle, "angle")
    n = np.sqrt(np.sum(ax * ax, axis=-1))
    if np.any(n == 0.0):
        raise InputError(f"axis: zero vector at index {_first_index(n == 0.0)} has no direction")
    u = ax / n[..., None]
    half = 0.5 * ang
    try:
        lead = np.broadcast_shapes(half.shape, u.shape[:-1])
    except ValueError:
        raise ShapeError(f"axis, angle: shapes do not broadcast (axis {ax.shape}, angle {ang.shape})") from None
    w = np.broadcast_to(np.cos(half), lead)[..., None]
    vec = np.broadcast_to(np.sin(half)[..., None] * u, lead + (3,))
    return np.concatenate([w, vec], axis=-1)


def axis_angle_from_quat(q: ArrayLike) -> tuple[np.ndarray, Any]:
    """Unit axis and angle of an attitude quaternion.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit quaternion (within ``UNIT_QUAT_TOL``).

    Returns
    -------
    axis : numpy.ndarray, shape (..., 3)
        Unit axis; ``(1, 0, 0)`` for the identity (angle 0), where any axis would do.
    angle : numpy.ndarray, shape (...)
        Angle in [0, π].
    """
    sigma = _log(_unit_quat(q, "q"))
    angle = np.sqrt(np.sum(sigma * sigma, axis=-1))
    zero = angle == 0.0
    axis = np.where(zero[..., None], np.array([1.0, 0.0, 0.0]), sigma / np.where(zero, 1.0, angle)[..., None])
    return axis, _scalar_out(angle)


def slerp(q0: ArrayLike, q1: ArrayLike, s: ArrayLike) -> np.ndarray:
    """Spherical linear interpolation along the shorter arc.

    Parameters
    ----------
    q0, q1 : array_like, shape (..., 4)
        End attitudes (unit within ``UNIT_QUAT_TOL``).
    s : array_like, shape (...)
        Interpolation parameter; 0 gives ``q0``, 1 gives ``q1`` or ``-q1`` (the sign
        that makes the arc shortest).  Values outside [0, 1] extrapolate.  Leading
        dimensions of ``q0``, ``q1`` and ``s`` broadcast.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        ``q0 ⊗ Exp(s · Log(±q0* ⊗ q1))`` with the sign giving a rotation angle <= π.
    """
    a = _unit_quat(q0, "q0")
    b = _unit_quat(q1, "q1")
    t = _angle_array(s, "s")
    try:
        np.broadcast_shapes(a.shape[:-1], b.shape[:-1], t.shape)
    except ValueError:
        raise ShapeError(
            f"q0, q1, s: shapes do not broadcast (q0 {a.shape}, q1 {b.shape}, s {t.shape})"
        ) from None
    d = _mul(_conj(a), b)
    sigma = _log(d)  # _log already picks the d0 >= 0 (shorter) branch
    return _mul(a, _exp(t[..., None] * sigma))

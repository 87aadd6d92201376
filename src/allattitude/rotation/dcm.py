"""Direction cosine matrix <-> quaternion.

``C(q) = C_body<-ref`` is the thesis's eq. (4.26): its rows are the body unit vectors
expressed in the reference frame, so ``v_body = C(q) v_ref``::

    C = [[q0²+q1²-q2²-q3²,  2(q1q2+q0q3),     2(q1q3-q0q2)   ],
         [2(q1q2-q0q3),     q0²-q1²+q2²-q3²,  2(q2q3+q0q1)   ],
         [2(q1q3+q0q2),     2(q2q3-q0q1),     q0²-q1²-q2²+q3²]]

(the same matrix as the 2006 study's eq. 1).  It is the transpose of the usual active
rotation matrix of ``q`` (the matrix SciPy's ``Rotation.as_matrix`` returns).
"""

from __future__ import annotations


import numpy as np

from .._typing import ArrayLike

from .quaternion import _canonical_sign
from .validate import ROTATION_MATRIX_TOL, _robust_norm, _unit_quat, check_rotation_matrix

__all__ = ["dcm_from_quat", "quat_from_dcm"]


def _dcm(q: np.ndarray) -> np.ndarray:
    """Eq. (4.26) on unit-quaternion arrays (no validation)."""
    q0, q1, q2, q3 = np.moveaxis(q, -1, 0)
    c = np.empty(q.shape[:-1] + (3, 3))
    c[..., 0, 0] = q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3
    c[..., 0, 1] = 2.0 * (q1 * q2 + q0 * q3)
    c[..., 0, 2] = 2.0 * (q1 * q3 - q0 * q2)
    c[..., 1, 0] = 2.0 * (q1 * q2 - q0 * q3)
    c[..., 1, 1] = q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3
    c[..., 1, 2] = 2.0 * (q2 * q3 + q0 * q1)
    c[..., 2, 0] = 2.0 * (q1 * q3 + q0 * q2)
    c[..., 2, 1] = 2.0 * (q2 * q3 - q0 * q1)
    c[..., 2, 2] = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3
    return c


def dcm_from_quat(q: ArrayLike) -> np.ndarray:
    """Direction cosine matrix ``C_body<-ref`` of an attitude quaternion (thesis eq. 4.26).

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Attitude quaternion (reference -> body, scalar first); unit within
        ``UNIT_QUAT_TOL`` (it is normalized first, so the result is orthogonal).

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
        ``C`` with ``v_body = C @ v_ref``; ``C(q) = C(-q)``.

    Raises
    ------
    ShapeError, NonFiniteError, NotUnitQuaternionError
    """
    return _dcm(_unit_quat(q, "q"))


def _quat_from_dcm(c: np.ndarray) -> np.ndarray:
    """Shepperd's method on C_body<-ref arrays (no validation); returns unnormalized q."""
    c00, c11, c22 = c[..., 0, 0], c[..., 1, 1], c[..., 2, 2]
    tr = c00 + c11 + c22
    # Differences/sums of off-diagonal pairs of C = R^T (R the active matrix).
    d1 = c[..., 1, 2] - c[..., 2, 1]  # 4 q0 q1
    d2 = c[..., 2, 0] - c[..., 0, 2]  # 4 q0 q2
    d3 = c[..., 0, 1] - c[..., 1, 0]  # 4 q0 q3
    s12 = c[..., 0, 1] + c[..., 1, 0]  # 4 q1 q2
    s13 = c[..., 0, 2] + c[..., 2, 0]  # 4 q1 q3
    s23 = c[..., 1, 2] + c[..., 2, 1]  # 4 q2 q3
    # Shepperd: take the square root of the largest of 4 q_i^2, then divide by it.
    big = np.stack([tr, c00, c11, c22], axis=-1)
    k = np.argmax(big, axis=-1)
    four_sq = np.stack([1.0 + tr, 1.0 + 2.0 * c00 - tr, 1.0 + 2.0 * c11 - tr, 1.0 + 2.0 * c22 - tr], axis=-1)
    r = np.sqrt(np.maximum(np.take_along_axis(four_sq, k[..., None], axis=-1)[..., 0], 0.0))  # 2|q_k|
    half = 0.5 * r
    inv = 0.5 / np.where(r > 0.0, r, 1.0)  # 1 / (4 |q_k|)
    cand = np.stack(
        [
            np.stack([half, d1 * inv, d2 * inv, d3 * inv], axis=-1),
            np.stack([d1 * inv, half, s12 * inv, s13 * inv], axis=-1),
            np.stack([d2 * inv, s12 * inv, half, s23 * inv], axis=-1),
            np.stack([d3 * inv, s13 * inv, s23 * inv, half], axis=-1),
        ],
        axis=-2,
    )
    return np.take_along_axis(cand, k[..., None, None], axis=-2)[..., 0, :]


def quat_from_dcm(c: ArrayLike, tol: float = ROTATION_MATRIX_TOL) -> np.ndarray:
    """Attitude quaternion of a direction cosine matrix ``C_body<-ref`` (Shepperd's method).

    Shepperd's method takes the square root of the largest of ``4 q_i^2`` (from the
    trace and diagonal) and the other components from off-diagonal sums/differences
    divided by it, so it never divides by a small number.

    Parameters
    ----------
    c : array_like, shape (..., 3, 3)
        Rotation matrices ``C_body<-ref``; orthogonal within ``tol``
        (``max |C^T C - I| <= tol``) with ``det > 0``.
    tol : float
        Orthogonality tolerance.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        Unit quaternion with ``dcm_from_quat(q) ≈ C``.  Sign convention: ``q0 >= 0``;
        for half turns (``q0 == 0``) the first non-zero of ``q1, q2, q3`` is positive.

    Raises
    ------
    ShapeError, NonFiniteError, NotRotationMatrixError

    References
    ----------
    S. W. Shepperd, "Quaternion from rotation matrix", J. Guidance and Control 1(3), 1978.
    """
    arr = check_rotation_matrix(c, "C", tol)
    q = _quat_from_dcm(arr)
    q = q / _robust_norm(q)[..., None]
    return _canonical_sign(q)

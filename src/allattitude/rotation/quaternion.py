"""Quaternion algebra (Hamilton product, scalar first) and vector rotation.

Convention (docs/conventions.md): ``q = (q0, q1, q2, q3)`` with ``q0`` the scalar part;
the product is Hamilton's (``i j = k``).  An attitude quaternion rotates the reference
frame into the body frame; its matrix is ``C(q) = C_body<-ref`` (thesis eq. 4.26), so
``v_body = C(q) v_ref = q* (0, v_ref) q`` and ``v_ref = q (0, v_body) q*``.

Composition: if ``q_ab`` turns frame a into frame b (``C(q_ab) = C_b<-a``) and ``q_bc``
turns b into c, then ``q_ac = q_ab ⊗ q_bc`` and ``C_c<-a = C(q_bc) C(q_ab)``.

All functions broadcast over leading batch dimensions.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._typing import ArrayLike

from .validate import (
    _check_batch,
    _nonzero_quat,
    _quat_array,
    _robust_norm,
    _scalar_out,
    _unit_quat,
    _vec_array,
)

__all__ = [
    "quat_mul",
    "quat_compose",
    "quat_conj",
    "quat_norm",
    "quat_inv",
    "quat_normalize",
    "quat_identity",
    "quat_canonical",
    "rotate_ref_to_body",
    "rotate_body_to_ref",
]


def _mul(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Hamilton product on checked arrays (no validation)."""
    p0, p1, p2, p3 = np.moveaxis(p, -1, 0)
    q0, q1, q2, q3 = np.moveaxis(q, -1, 0)
    return np.stack(
        [
            p0 * q0 - p1 * q1 - p2 * q2 - p3 * q3,
            p0 * q1 + p1 * q0 + p2 * q3 - p3 * q2,
            p0 * q2 - p1 * q3 + p2 * q0 + p3 * q1,
            p0 * q3 + p1 * q2 - p2 * q1 + p3 * q0,
        ],
        axis=-1,
    )


def _conj(q: np.ndarray) -> np.ndarray:
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_mul(p: ArrayLike, q: ArrayLike) -> np.ndarray:
    """Hamilton product ``p ⊗ q``.

    Parameters
    ----------
    p, q : array_like, shape (..., 4)
        Quaternions, scalar first; leading dimensions broadcast.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        ``(p0 q0 - p·q, p0 q + q0 p + p × q)``.

    Raises
    ------
    ShapeError, NonFiniteError

    References
    ----------
    Thesis (1982) eq. (4.11).
    """
    a, b = _quat_array(p, "p"), _quat_array(q, "q")
    _check_batch(a, b, ("p", "q"))
    return _mul(a, b)


def quat_compose(q_ab: ArrayLike, q_bc: ArrayLike) -> np.ndarray:
    """Compose frame rotations: ``q_ac = q_ab ⊗ q_bc``.

    Parameters
    ----------
    q_ab : array_like, shape (..., 4)
        Turns frame a into frame b, ``C(q_ab) = C_b<-a``.
    q_bc : array_like, shape (..., 4)
        Turns frame b into frame c, ``C(q_bc) = C_c<-b``.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        ``q_ac`` with ``C(q_ac) = C_c<-a = C(q_bc) C(q_ab)``.
    """
    a, b = _quat_array(q_ab, "q_ab"), _quat_array(q_bc, "q_bc")
    _check_batch(a, b, ("q_ab", "q_bc"))
    return _mul(a, b)


def quat_conj(q: ArrayLike) -> np.ndarray:
    """Conjugate ``q* = (q0, -q1, -q2, -q3)``.

    For an attitude quaternion ``q_ab`` (frame a -> b) the conjugate is ``q_ba`` and
    ``dcm_from_quat(q*) = dcm_from_quat(q).T``.

    Parameters
    ----------
    q : array_like, shape (..., 4)

    Returns
    -------
    numpy.ndarray, shape (..., 4)
    """
    return _conj(_quat_array(q, "q"))


def quat_norm(q: ArrayLike) -> Any:
    """Euclidean norm ``|q|`` over the last axis (overflow/underflow safe).

    Parameters
    ----------
    q : array_like, shape (..., 4)

    Returns
    -------
    numpy.ndarray or numpy.float64, shape (...)
    """
    return _scalar_out(_robust_norm(_quat_array(q, "q")))


def quat_inv(q: ArrayLike) -> np.ndarray:
    """Inverse ``q* / |q|^2`` (equals the conjugate for unit quaternions).

    Raises
    ------
    NotUnitQuaternionError
        If ``q`` is the zero quaternion.
    """
    arr, n = _nonzero_quat(q, "q")
    u = arr / n[..., None]
    return _conj(u) / n[..., None]


def quat_normalize(q: ArrayLike) -> np.ndarray:
    """Unit quaternion ``q / |q|``.

    Raises
    ------
    NotUnitQuaternionError
        If ``q`` is the zero quaternion (it has no direction).
    """
    arr, n = _nonzero_quat(q, "q")
    return arr / n[..., None]


def quat_identity(shape: int | tuple[int, ...] = ()) -> np.ndarray:
    """Identity quaternions ``(1, 0, 0, 0)``.

    Parameters
    ----------
    shape : int or tuple of int
        Batch shape.

    Returns
    -------
    numpy.ndarray, shape ``shape + (4,)``
    """
    shp = (shape,) if isinstance(shape, (int, np.integer)) else tuple(shape)
    out = np.zeros(shp + (4,))
    out[..., 0] = 1.0
    return out


def quat_canonical(q: ArrayLike) -> np.ndarray:
    """Unit quaternion of the same attitude with ``q0 >= 0``.

    Of the two quaternions ``±q`` of one attitude, picks ``q0 > 0``; when ``q0 == 0``
    (half turns) the first non-zero vector component is made positive.

    Raises
    ------
    NotUnitQuaternionError
        Zero quaternion, or norm further than ``UNIT_QUAT_TOL`` from 1.
    """
    return _canonical_sign(_unit_quat(q, "q"))


def _canonical_sign(q: np.ndarray) -> np.ndarray:
    # Sign of the first non-zero component decides (q0 first).
    nz = q != 0.0
    first = np.argmax(nz, axis=-1)
    lead = np.take_along_axis(q, first[..., None], axis=-1)
    return np.where(lead < 0.0, -q, q)


def _rotate_active(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``q (0, v) q*`` for unit ``q``: v + w t + u × t with t = 2 u × v."""
    w = q[..., :1]
    u = q[..., 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def rotate_ref_to_body(q: ArrayLike, v_ref: ArrayLike) -> np.ndarray:
    """Express a reference-frame vector in body axes: ``v_body = C(q) v_ref``.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Attitude quaternion (reference -> body), unit within ``UNIT_QUAT_TOL``
        (normalized before use).
    v_ref : array_like, shape (..., 3)
        Vector components in the reference frame; leading dimensions broadcast with ``q``.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        Components in the body frame, equal to ``q* ⊗ (0, v_ref) ⊗ q``.

    Raises
    ------
    ShapeError, NonFiniteError, NotUnitQuaternionError
    """
    qq = _unit_quat(q, "q")
    v = _vec_array(v_ref, "v_ref")
    _check_batch(qq, v, ("q", "v_ref"))
    return _rotate_active(_conj(qq), v)


def rotate_body_to_ref(q: ArrayLike, v_body: ArrayLike) -> np.ndarray:
    """Express a body-frame vector in reference axes: ``v_ref = C(q)^T v_body``.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Attitude quaternion (reference -> body), unit within ``UNIT_QUAT_TOL``.
    v_body : array_like, shape (..., 3)
        Vector components in the body frame.

    Returns
    -------
    numpy.ndarray, shape (..., 3)
        Components in the reference frame, equal to ``q ⊗ (0, v_body) ⊗ q*``.
    """
    qq = _unit_quat(q, "q")
    v = _vec_array(v_body, "v_body")
    _check_batch(qq, v, ("q", "v_body"))
    return _rotate_active(qq, v)


"""Input checks for the rotation library (each raises a typed error that names the argument).

The public checks :func:`check_unit_quat` and :func:`check_rotation_matrix` are used by
other packages too.  The private helpers convert and check the arguments of the
conversion functions.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._typing import ArrayLike

from .._validate import as_float_array
from ..errors import ConfigError, NotRotationMatrixError, NotUnitQuaternionError, ShapeError

__all__ = [
    "UNIT_QUAT_TOL",
    "ROTATION_MATRIX_TOL",
    "check_unit_quat",
    "check_rotation_matrix",
]

#: Default tolerance on ``| |q| - 1 |`` for a quaternion to count as a unit quaternion.
UNIT_QUAT_TOL = 1e-6
#: Default tolerance on ``max |C^T C - I|`` (and ``|det C - 1|``) for a rotation matrix.
ROTATION_MATRIX_TOL = 1e-6


def _quat_array(q: ArrayLike, name: str) -> np.ndarray:
    """Float array of shape (..., 4), finite (ShapeError / NonFiniteError otherwise)."""
    return as_float_array(q, name, trailing=(4,))


def _vec_array(v: ArrayLike, name: str) -> np.ndarray:
    """Float array of shape (..., 3), finite."""
    return as_float_array(v, name, trailing=(3,))


def _mat_array(c: ArrayLike, name: str) -> np.ndarray:
    """Float array of shape (..., 3, 3), finite."""
    return as_float_array(c, name, trailing=(3, 3))


def _angle_array(a: ArrayLike, name: str) -> np.ndarray:
    """Float array of any shape, finite (angles, interpolation parameters)."""
    return as_float_array(a, name)


def _broadcast(arrays: "list[np.ndarray]", names: "list[str]") -> tuple[np.ndarray, ...]:
    """Broadcast arrays together; ShapeError naming all of them if impossible."""
    try:
        return tuple(np.broadcast_arrays(*arrays))
    except ValueError:
        shapes = ", ".join(f"{n} {a.shape}" for n, a in zip(names, arrays))
        raise ShapeError(f"{', '.join(names)}: shapes do not broadcast ({shapes})") from None


def _check_batch(a: np.ndarray, b: np.ndarray, names: tuple[str, str]) -> None:
    """Leading (batch) dimensions of two arrays must broadcast; ShapeError otherwise."""
    try:
        np.broadcast_shapes(a.shape[:-1], b.shape[:-1])
    except ValueError:
        raise ShapeError(
            f"{names[0]}, {names[1]}: batch shapes do not broadcast ({names[0]} {a.shape}, {names[1]} {b.shape})"
        ) from None


def _first_index(mask: np.ndarray) -> tuple[int, ...]:
    idx = np.argwhere(mask)
    return tuple(int(i) for i in idx[0]) if idx.size else ()


def _robust_norm(q: np.ndarray) -> np.ndarray:
    """Euclidean norm over the last axis without overflow/underflow of the squares."""
    m = np.max(np.abs(q), axis=-1)
    safe = np.where(m > 0.0, m, 1.0)
    return m * np.sqrt(np.sum((q / safe[..., None]) ** 2, axis=-1))


def _tolerance(tol: float) -> float:
    """A tolerance must be a finite number >= 0: with NaN every ``> tol`` test is False, so
    any input would pass the check."""
    try:
        t = float(tol)
    except (TypeError, ValueError):
        raise ConfigError(f"tol: expected a finite number >= 0, got {tol!r}") from None
    if not (np.isfinite(t) and t >= 0.0):
        raise ConfigError(f"tol: expected a finite number >= 0, got {tol!r}")
    return t


def check_unit_quat(q: ArrayLike, name: str = "q", tol: float = UNIT_QUAT_TOL) -> np.ndarray:
    """Check that ``q`` is an array of finite unit quaternions.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions, scalar first.
    name : str
        Argument name used in error messages.
    tol : float
        Accepted deviation of the norm from 1, ``| |q| - 1 | <= tol``.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        ``q`` as a float64 array (not normalized).

    Raises
    ------
    ShapeError
        If the last dimension is not 4.
    NonFiniteError
        If ``q`` contains NaN or infinity.
    NotUnitQuaternionError
        If any norm differs from 1 by more than ``tol`` (zero quaternions included).
    ConfigError
        If ``tol`` is not a finite number >= 0.
    """
    tol = _tolerance(tol)
    arr = _quat_array(q, name)
    n = _robust_norm(arr)
    bad = np.abs(n - 1.0) > tol
    if np.any(bad):
        where = _first_index(bad)
        raise NotUnitQuaternionError(
            f"{name}: not a unit quaternion (norm {float(n[where]):.6g} at index "
            f"{where}; tolerance {tol:g}); normalize it with quat_normalize first if that is intended"
        )
    return arr


def _unit_quat(q: ArrayLike, name: str, tol: float = UNIT_QUAT_TOL) -> np.ndarray:
    """Checked unit quaternion, normalized exactly (removes the accepted ``tol`` deviation)."""
    arr = check_unit_quat(q, name, tol)
    return arr / _robust_norm(arr)[..., None]


def _nonzero_quat(q: ArrayLike, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Quaternion array and its norm; raises NotUnitQuaternionError for zero quaternions."""
    arr = _quat_array(q, name)
    n = _robust_norm(arr)
    zero = n == 0.0
    if np.any(zero):
        raise NotUnitQuaternionError(f"{name}: zero quaternion at index {_first_index(zero)} has no direction")
    return arr, n


def check_rotation_matrix(c: ArrayLike, name: str = "C", tol: float = ROTATION_MATRIX_TOL) -> np.ndarray:
    """Check that ``c`` is an array of proper rotation matrices.

    A matrix passes when ``max |C^T C - I| <= tol`` and ``det C > 0`` (then
    ``|det C - 1|`` is also within about ``1.5 tol``).

    Parameters
    ----------
    c : array_like, shape (..., 3, 3)
        Matrices.
    name : str
        Argument name used in error messages.
    tol : float
        Orthogonality tolerance.

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
        ``c`` as a float64 array (unchanged).

    Raises
    ------
    ShapeError, NonFiniteError
        Wrong trailing shape, or NaN/inf entries.
    NotRotationMatrixError
        If a matrix is not orthogonal within ``tol`` or is a reflection (``det < 0``).
    ConfigError
        If ``tol`` is not a finite number >= 0.
    """
    tol = _tolerance(tol)
    arr = _mat_array(c, name)
    eye = np.eye(3)
    dev = np.max(np.abs(np.swapaxes(arr, -1, -2) @ arr - eye), axis=(-2, -1))
    bad = dev > tol
    if np.any(bad):
        where = _first_index(bad)
        raise NotRotationMatrixError(
            f"{name}: not orthogonal (max |C^T C - I| = {float(dev[where]):.3g} "
            f"at index {where}; tolerance {tol:g})"
        )
    det = np.linalg.det(arr)
    refl = det <= 0.0
    if np.any(refl):
        where = _first_index(refl)
        raise NotRotationMatrixError(
            f"{name}: improper matrix (det = {float(det[where]):.6g} at index "
            f"{where}); a rotation has det = +1"
        )
    return arr


def _scalar_out(x: np.ndarray) -> Any:
    """Return a NumPy scalar for 0-d results, the array itself otherwise."""
    return x[()] if isinstance(x, np.ndarray) and x.ndim == 0 else x

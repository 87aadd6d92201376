"""Attitude error angle between two attitudes."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._typing import ArrayLike

from .quaternion import _conj, _mul
from .validate import _check_batch, _scalar_out, _unit_quat

__all__ = ["attitude_error"]


def attitude_error(qa: ArrayLike, qb: ArrayLike) -> Any:
    """Rotation angle between two attitudes, the angle of ``C_a^T C_b`` (rad).

    Computed as ``2 atan2(|vec(qa* ⊗ qb)|, |scalar(qa* ⊗ qb)|)``, which equals
    ``2 acos |qa · qb|`` but keeps full relative accuracy for tiny angles (the ``acos``
    form's smallest non-zero value is 2.98e-8 rad).  Invariant under ``qa -> -qa`` and
    ``qb -> -qb`` (double cover, exactly) and symmetric in its arguments (to rounding).

    Parameters
    ----------
    qa, qb : array_like, shape (..., 4)
        Attitude quaternions (unit within ``UNIT_QUAT_TOL``); leading dims broadcast.

    Returns
    -------
    numpy.ndarray or numpy.float64, shape (...)
        Angle in [0, π].

    Raises
    ------
    ShapeError, NonFiniteError, NotUnitQuaternionError
    """
    a = _unit_quat(qa, "qa")
    b = _unit_quat(qb, "qb")
    _check_batch(a, b, ("qa", "qb"))
    d = _mul(_conj(a), b)
    vec = np.sqrt(np.sum(d[..., 1:] ** 2, axis=-1))
    return _scalar_out(2.0 * np.arctan2(vec, np.abs(d[..., 0])))

"""Conversion to and from :class:`scipy.spatial.transform.Rotation`.

SciPy's rotation of an attitude is the *active* rotation taking body axes to
reference axes: ``to_scipy(q).as_matrix() = dcm_from_quat(q).T`` (body -> reference),
``to_scipy(q).as_euler('ZYX') = (yaw, pitch, roll)`` (intrinsic z-y-x) and
``to_scipy(q).as_rotvec() = quat_log(q)`` up to the q/-q branch.  The quaternion is
the same Hamilton quaternion; SciPy stores it scalar-last ``(x, y, z, w)``.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from .._typing import ArrayLike
from ..errors import InputError
from .validate import _unit_quat

__all__ = ["to_scipy", "from_scipy"]


def to_scipy(q: ArrayLike) -> Rotation:
    """SciPy ``Rotation`` of an attitude quaternion.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Attitude quaternion (reference -> body, scalar first); unit within
        ``UNIT_QUAT_TOL``.

    Returns
    -------
    scipy.spatial.transform.Rotation
        Single rotation for shape (4,), else a stack of shape (...); its
        ``as_matrix()`` is ``C_body<-ref`` transposed (body -> reference).
    """
    qq = _unit_quat(q, "q")
    return Rotation.from_quat(qq[..., [1, 2, 3, 0]])


def from_scipy(rotation: Rotation) -> np.ndarray:
    """Attitude quaternion (scalar first) of a SciPy ``Rotation``; inverse of :func:`to_scipy`.

    Parameters
    ----------
    rotation : scipy.spatial.transform.Rotation

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        ``q`` with ``dcm_from_quat(q) = rotation.as_matrix().T``; the sign is SciPy's
        stored one, so ``from_scipy(to_scipy(q)) = q`` for unit ``q``.

    Raises
    ------
    InputError
        If ``rotation`` is not a SciPy ``Rotation``.
    """
    if not isinstance(rotation, Rotation):
        raise InputError(f"rotation: expected a scipy.spatial.transform.Rotation, got {type(rotation).__name__}")
    xyzw = np.asarray(rotation.as_quat(), dtype=np.float64)
    return xyzw[..., [3, 0, 1, 2]]

"""Thesis set 1 <-> set 2 Euler angles (vertical reference frame, two-system method).

Frames (thesis §III.2.1, eq. 3.9; docs/conventions.md)
-------------------------------------------------------
* ``h`` — local horizon: x north, y east, z down.
* ``v`` — vertical reference frame: ``i_h = -k_v``, ``j_h = j_v``, ``k_h = i_v``
  (``i_v`` points down, ``k_v`` south).  Hence ``v_v = C_v<-h v_h`` with

      C_v<-h = [[0, 0, 1], [0, 1, 0], [-1, 0, 0]] = R2(-π/2),

  i.e. ``v`` is ``h`` pitched 90° nose-down; the quaternion turning ``h`` into ``v`` is
  ``qy(-π/2) = (1/√2, 0, -1/√2, 0)`` (:data:`Q_H_TO_V`).
* ``w`` — wind axes (x along the velocity).

Angle sets (R1, R2, R3 are the frame rotation matrices of :mod:`.euler`)
------------------------------------------------------------------------
* Set 1 (thesis eq. 2.4): heading χ, flight-path angle γ, bank μ, yaw-pitch-roll from h:
  ``C_w<-h = R1(μ) R2(γ) R3(χ)``; singular at γ = ±90° (vertical flight).
* Set 2, yaw-pitch-roll (eq. 3.8): ψ, θ, φ from v: ``C_w<-v = R1(φ) R2(θ) R3(ψ)``;
  singular at θ = ±90°, i.e. ``sin θ = cos γ cos χ = ±1`` (level flight heading north
  or south).
* Set 2, roll-pitch-yaw (Appendix A, eqs. A.1-A.4): roll φ about ``i_v`` first, then
  pitch θ about ``j_1``, then yaw ψ about ``k_2 = k_w``: ``C_w<-v = R3(ψ) R2(θ) R1(φ)``;
  singular at θ = ±90°, i.e. ``sin θ = cos μ cos γ = ±1`` (wings-level horizontal).
  Its quaternion is ``qx(φ) ⊗ qy(θ) ⊗ qz(ψ)``.

All functions return and take set-2 angles in the order ``(psi, theta, phi)`` (yaw,
pitch, roll as the thesis names them), whatever the rotation order.

Derivation and check
--------------------
The conversions are computed from ``C_w<-v = C_w<-h C_h<-v`` (quaternions:
``q_vw = q_vh ⊗ q_hw``) and the robust extraction of :mod:`.euler`, not from the printed
formulas.  Columns: ``C_w<-v[:, 0] = C_w<-h[:, 2]``, ``C_w<-v[:, 1] = C_w<-h[:, 1]``,
``C_w<-v[:, 2] = -C_w<-h[:, 0]``.  Comparing term by term with the thesis:

* (3.16)-(3.24), (3.28)-(3.33): all agree with the DCM relation (checked by hand and
  numerically in ``tests/rotation``), with the OCR slip noted in docs/formulations.md: the
  excluded point "χ = 180°, γ = 180°" after (3.28)/(3.30) is χ = 180°, γ = 0.
* (A.15)-(A.21): all agree; the sentence before (A.19) means "set 1 angles back from
  the set 2 angles".
* The printed (3.29), (3.32), (A.17), (A.20) use ``arcsin``, which loses about half the
  digits near ±90°; the functions here use atan2 forms (no NaN at the end points).
* Eq. (3.34), set-2 roll from μ, ψ, θ, agrees with the DCM relation too
  (:func:`set2_ypr_roll_from_set1_bank`), away from γ = ±90° where μ is undefined.

At a set's own singular point the extraction makes the same documented choice as
:func:`~allattitude.rotation.euler.euler_from_quat`: the roll angle of the set (μ for
set 1, φ for either set 2) is returned as 0 and the yaw angle (χ or ψ) carries the
whole yaw/roll combination.  ``return_singular=True`` flags angles within ``tol``
(rad) of the set's singularity.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._typing import ArrayLike

from .euler import EULER_SINGULAR_TOL, _quat_321, _wrap, _ypr
from .quaternion import _conj, _mul
from .validate import _angle_array, _broadcast, _scalar_out, _unit_quat

__all__ = [
    "DCM_V_FROM_H",
    "Q_H_TO_V",
    "Q_V_TO_H",
    "quat_from_set2_ypr",
    "set2_ypr_from_quat",
    "quat_from_set2_rpy",
    "set2_rpy_from_quat",
    "set2_ypr_from_set1",
    "set1_from_set2_ypr",
    "set2_rpy_from_set1",
    "set1_from_set2_rpy",
    "set2_ypr_roll_from_set1_bank",
]

_R = np.sqrt(0.5)
#: ``C_v<-h`` (thesis eq. 3.9): ``v_v = DCM_V_FROM_H @ v_h``.
DCM_V_FROM_H = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
DCM_V_FROM_H.setflags(write=False)
#: Quaternion turning h into v: ``dcm_from_quat(Q_H_TO_V) = DCM_V_FROM_H``.
Q_H_TO_V = np.array([_R, 0.0, -_R, 0.0])
Q_H_TO_V.setflags(write=False)
#: Quaternion turning v into h (conjugate of :data:`Q_H_TO_V`).
Q_V_TO_H = np.array([_R, 0.0, _R, 0.0])
Q_V_TO_H.setflags(write=False)


def _three(a: ArrayLike, b: ArrayLike, c: ArrayLike, names: tuple[str, str, str]) -> tuple[np.ndarray, ...]:
    return _broadcast([_angle_array(x, n) for x, n in zip((a, b, c), names)], list(names))


def _quat_123(psi: np.ndarray, theta: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """qx(φ) ⊗ qy(θ) ⊗ qz(ψ) (C = R3(ψ) R2(θ) R1(φ)); the conjugate of the 3-2-1 q of (-ψ, -θ, -φ)."""
    return _conj(_quat_321(-psi, -theta, -phi))


def _rpy(q_vw: np.ndarray) -> tuple[np.ndarray, ...]:
    # C^T = R1(-φ) R2(-θ) R3(-ψ) is the 3-2-1 matrix of conj(q) with angles (-ψ, -θ, -φ).
    y, p, r, margin = _ypr(_conj(q_vw))
    return _wrap(-y), -p, _wrap(-r), margin


def _out(angles: tuple[np.ndarray, ...], margin: np.ndarray, return_singular: bool, tol: float) -> tuple[Any, ...]:
    out = tuple(_scalar_out(a) for a in angles)
    return out + (_scalar_out(margin <= tol),) if return_singular else out


def quat_from_set2_ypr(psi: ArrayLike, theta: ArrayLike, phi: ArrayLike) -> np.ndarray:
    """Attitude quaternion ``q_hw`` (``C(q) = C_w<-h``) of set-2 yaw-pitch-roll angles.

    Parameters
    ----------
    psi, theta, phi : array_like, broadcastable
        Set-2 angles (rad) of ``C_w<-v = R1(φ) R2(θ) R3(ψ)``.

    Returns
    -------
    numpy.ndarray, shape (..., 4)
        ``Q_H_TO_V ⊗ q_vw``: the same attitude relative to the horizon frame.
    """
    p, t, f = _three(psi, theta, phi, ("psi", "theta", "phi"))
    return _mul(Q_H_TO_V, _quat_321(p, t, f))


def set2_ypr_from_quat(q: ArrayLike, return_singular: bool = False, tol: float = EULER_SINGULAR_TOL) -> tuple[Any, ...]:
    """Set-2 yaw-pitch-roll angles (psi, theta, phi) of an attitude ``q_hw`` relative to h.

    Returns
    -------
    psi, theta, phi[, singular] : numpy.ndarray, shape (...)
        psi, phi in (-π, π], theta in [-π/2, π/2]; singular where
        ``π/2 - |theta| <= tol``.
    """
    y, p, r, margin = _ypr(_mul(Q_V_TO_H, _unit_quat(q, "q")))
    return _out((y, p, r), margin, return_singular, tol)


def quat_from_set2_rpy(psi: ArrayLike, theta: ArrayLike, phi: ArrayLike) -> np.ndarray:
    """Attitude quaternion ``q_hw`` of set-2 roll-pitch-yaw angles (``C_w<-v = R3(ψ) R2(θ) R1(φ)``)."""
    p, t, f = _three(psi, theta, phi, ("psi", "theta", "phi"))
    return _mul(Q_H_TO_V, _quat_123(p, t, f))


def set2_rpy_from_quat(q: ArrayLike, return_singular: bool = False, tol: float = EULER_SINGULAR_TOL) -> tuple[Any, ...]:
    """Set-2 roll-pitch-yaw angles (psi, theta, phi) of an attitude ``q_hw`` relative to h.

    Returns
    -------
    psi, theta, phi[, singular] : numpy.ndarray, shape (...)
        psi, phi in (-π, π], theta in [-π/2, π/2]; at theta = ±90° (within ~1e-15 rad)
        phi = 0 and the combination is in psi.
    """
    y, p, r, margin = _rpy(_mul(Q_V_TO_H, _unit_quat(q, "q")))
    return _out((y, p, r), margin, return_singular, tol)


def set2_ypr_from_set1(chi: ArrayLike, gamma: ArrayLike, mu: ArrayLike, return_singular: bool = False, tol: float = EULER_SINGULAR_TOL) -> tuple[Any, ...]:
    """Set-2 yaw-pitch-roll angles from set-1 angles (thesis eqs. 3.28-3.30).

    Parameters
    ----------
    chi, gamma, mu : array_like, broadcastable
        Heading, flight-path angle and bank (rad), ``C_w<-h = R1(μ) R2(γ) R3(χ)``.
    return_singular : bool
        Also return the flag "set-2 theta within ``tol`` of ±90°".
    tol : float
        Singularity tolerance (rad).

    Returns
    -------
    psi, theta, phi[, singular] : numpy.ndarray, shape (...)
        ``C_w<-v = R1(φ) R2(θ) R3(ψ)`` equal to ``C_w<-h C_h<-v``.  Equivalent to
        ψ = atan2(cos γ sin χ, -sin γ), θ = asin(cos γ cos χ),
        φ = atan2(-sin μ sin γ cos χ + cos μ sin χ, -cos μ sin γ cos χ - sin μ sin χ).
    """
    c, g, m = _three(chi, gamma, mu, ("chi", "gamma", "mu"))
    y, p, r, margin = _ypr(_mul(Q_V_TO_H, _quat_321(c, g, m)))
    return _out((y, p, r), margin, return_singular, tol)


def set1_from_set2_ypr(psi: ArrayLike, theta: ArrayLike, phi: ArrayLike, return_singular: bool = False, tol: float = EULER_SINGULAR_TOL) -> tuple[Any, ...]:
    """Set-1 angles (chi, gamma, mu) from set-2 yaw-pitch-roll angles (thesis eqs. 3.31-3.33).

    Returns
    -------
    chi, gamma, mu[, singular] : numpy.ndarray, shape (...)
        Equivalent to χ = atan2(sin ψ cos θ, sin θ), γ = -asin(cos ψ cos θ),
        μ = atan2(sin φ sin θ cos ψ - cos φ sin ψ, cos φ sin θ cos ψ + sin φ sin ψ);
        singular (vertical flight, γ = ±90°) flagged by ``return_singular``, where
        μ = 0 and χ takes the combination.
    """
    p, t, f = _three(psi, theta, phi, ("psi", "theta", "phi"))
    y, g, m, margin = _ypr(_mul(Q_H_TO_V, _quat_321(p, t, f)))
    return _out((y, g, m), margin, return_singular, tol)


def set2_rpy_from_set1(chi: ArrayLike, gamma: ArrayLike, mu: ArrayLike, return_singular: bool = False, tol: float = EULER_SINGULAR_TOL) -> tuple[Any, ...]:
    """Set-2 roll-pitch-yaw angles (psi, theta, phi) from set-1 angles (thesis eqs. A.16-A.18).

    Returns
    -------
    psi, theta, phi[, singular] : numpy.ndarray, shape (...)
        ``C_w<-v = R3(ψ) R2(θ) R1(φ)`` equal to ``C_w<-h C_h<-v``.  Equivalent to
        ψ = atan2(-sin μ cos γ, -sin γ), θ = asin(cos μ cos γ),
        φ = atan2(-cos μ sin γ sin χ + sin μ cos χ, -cos μ sin γ cos χ - sin μ sin χ).
    """
    c, g, m = _three(chi, gamma, mu, ("chi", "gamma", "mu"))
    y, p, r, margin = _rpy(_mul(Q_V_TO_H, _quat_321(c, g, m)))
    return _out((y, p, r), margin, return_singular, tol)


def set1_from_set2_rpy(psi: ArrayLike, theta: ArrayLike, phi: ArrayLike, return_singular: bool = False, tol: float = EULER_SINGULAR_TOL) -> tuple[Any, ...]:
    """Set-1 angles (chi, gamma, mu) from set-2 roll-pitch-yaw angles (thesis eqs. A.19-A.21).

    Returns
    -------
    chi, gamma, mu[, singular] : numpy.ndarray, shape (...)
        Equivalent to χ = atan2(cos ψ sin θ sin φ + sin ψ cos φ, cos ψ sin θ cos φ - sin ψ sin φ),
        γ = -asin(cos ψ cos θ), μ = atan2(-sin ψ cos θ, sin θ).
    """
    p, t, f = _three(psi, theta, phi, ("psi", "theta", "phi"))
    y, g, m, margin = _ypr(_mul(Q_H_TO_V, _quat_123(p, t, f)))
    return _out((y, g, m), margin, return_singular, tol)


def set2_ypr_roll_from_set1_bank(mu: ArrayLike, psi: ArrayLike, theta: ArrayLike) -> Any:
    """Set-2 (yaw-pitch-roll) roll φ from the set-1 bank μ and set-2 ψ, θ (thesis eq. 3.34).

    ``φ = atan2(sin μ cos ψ sin θ + cos μ sin ψ, cos μ cos ψ sin θ - sin μ sin ψ)``, the
    roll for which ``set1_from_set2_ypr(ψ, θ, φ)`` has bank μ.  Undefined where
    ``cos ψ cos θ = ±1`` (vertical flight, where μ itself is undefined): there both
    atan2 arguments vanish and the result is ``atan2(0, 0) = 0``.

    Returns
    -------
    numpy.ndarray, shape (...)
        φ in (-π, π].
    """
    m, p, t = _three(mu, psi, theta, ("mu", "psi", "theta"))
    sm, cm = np.sin(m), np.cos(m)
    sp, cp = np.sin(p), np.cos(p)
    st = np.sin(t)
    return _scalar_out(_wrap(np.arctan2(sm * cp * st + cm * sp, cm * cp * st - sm * sp)))

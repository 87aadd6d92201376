"""The one physics source shared by every point-mass formulation.

Everything here is a plain function over scalars that uses only ``numpy``
functions (``np.sin``, ``np.arctan2`` ...) and tuples in and out, with no
Python ``if`` on values, so the same code runs on floats, on numpy arrays
(a batch of states) and on CasADi ``SX`` symbols (docs/flight-core.md).

Frames (docs/conventions.md): reference = local horizon, NED (x north, y east,
z down, altitude h = -z). Wind axes x along the velocity, z down in the
symmetry plane. Wind attitude = 3-2-1 sequence (heading chi, flight-path
gamma, bank mu). ``C = C_wind<-ref``, rows are the wind unit vectors written in
the reference frame (thesis eq. 2.4), so ``v_wind = C @ v_ref``.

Forces (thesis eqs. 2.7-2.9, 3.1): thrust ``T`` at thrust angle of attack
``eps`` and thrust sideslip ``nu``; aerodynamic force ``-D i_w - Q j_w - L k_w``
(``Q`` = side force, positive toward -y_w); weight ``m g k_h``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba.extending import register_jitable

from ...constants import G0_MPS2  # noqa: F401  (re-exported: one g0 for the package)


def wind_force_components(thrust_n: Any, drag_n: Any, lift_n: Any, side_n: Any, eps_rad: Any, nu_rad: Any) -> Any:
    """Thrust + aerodynamic force in wind axes (no weight), thesis eqs. (2.7)-(2.8).

    Returns
    -------
    (fx, fy, fz) : tuple
        Force components along i_w, j_w, k_w [N]. ``fz`` is negative for
        positive lift (k_w points "down" through the belly).
    """
    fx = thrust_n * np.cos(eps_rad) * np.cos(nu_rad) - drag_n
    fy = thrust_n * np.cos(eps_rad) * np.sin(nu_rad) - side_n
    fz = -(thrust_n * np.sin(eps_rad) + lift_n)
    return fx, fy, fz


def dcm_wind_from_ref_euler(chi: Any, gamma: Any, mu: Any) -> Any:
    """``C_wind<-ref`` from 3-2-1 wind angles, thesis eq. (2.4); 9-tuple row major."""
    cc, sc = np.cos(chi), np.sin(chi)
    cg, sg = np.cos(gamma), np.sin(gamma)
    cm, sm = np.cos(mu), np.sin(mu)
    return (
        cg * cc, cg * sc, -sg,
        sm * sg * cc - cm * sc, sm * sg * sc + cm * cc, sm * cg,
        cm * sg * cc + sm * sc, cm * sg * sc - sm * cc, cm * cg,
    )


@register_jitable
def dcm_wind_from_ref_quat(q0: Any, q1: Any, q2: Any, q3: Any) -> Any:
    """``C_wind<-ref`` from a (unit) quaternion, thesis eq. (4.26); 9-tuple row major."""
    return (
        q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2.0 * (q0 * q3 + q1 * q2), 2.0 * (q1 * q3 - q0 * q2),
        2.0 * (q1 * q2 - q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2.0 * (q0 * q1 + q2 * q3),
        2.0 * (q0 * q2 + q1 * q3), 2.0 * (q2 * q3 - q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3,
    )


def newton_acceleration_ned(dcm: Any, mass_kg: Any, thrust_n: Any, drag_n: Any, lift_n: Any, side_n: Any,
        eps_rad: Any, nu_rad: Any, g: Any) -> Any:
    """Inertial acceleration in NED from Newton's law m a = T + A + W.

    This is the reference every formulation's implied acceleration is tested
    against: ``a = C^T F_wind / m + g k_h``.

    Parameters
    ----------
    dcm : 9-tuple
        ``C_wind<-ref`` row major.
    Returns
    -------
    (a_n, a_e, a_d) : tuple
        Acceleration [m/s^2] in NED (a_d positive down).
    """
    fx, fy, fz = wind_force_components(thrust_n, drag_n, lift_n, side_n, eps_rad, nu_rad)
    c = dcm
    a_n = (c[0] * fx + c[3] * fy + c[6] * fz) / mass_kg
    a_e = (c[1] * fx + c[4] * fy + c[7] * fz) / mass_kg
    a_d = (c[2] * fx + c[5] * fy + c[8] * fz) / mass_kg + g
    return a_n, a_e, a_d


# ----------------------------------------------------------------------------------------------
# Attitude conversions (private versions; allattitude.rotation was not available when written)
# ----------------------------------------------------------------------------------------------

from ...rotation.euler import quat_parts_from_euler as quat_from_euler321  # noqa: E402,F401  (one source)


def euler321_from_dcm(c: Any) -> Any:
    """(yaw, pitch, roll) from a row-major 9-tuple ``C``; pitch = asin(-C13) in [-pi/2, pi/2]."""
    s = np.clip(-c[2], -1.0, 1.0)
    yaw = np.arctan2(c[1], c[0])
    pitch = np.arcsin(s)
    roll = np.arctan2(c[5], c[8])
    return yaw, pitch, roll


def euler321_from_quat(q0: Any, q1: Any, q2: Any, q3: Any) -> Any:
    """(heading, flight path, bank) from a quaternion (thesis eqs. 4.41-4.43, atan2 forms)."""
    return euler321_from_dcm(dcm_wind_from_ref_quat(q0, q1, q2, q3))


# Thesis set-2 vertical frame v: i_h = -k_v, j_h = j_v, k_h = i_v (eq. 3.9).
# C_ref<-v has columns i_v, j_v, k_v written in the horizon frame.
DCM_REF_FROM_VERTICAL = np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])


def dcm_wind_from_vertical_ypr(psi: Any, theta: Any, phi: Any) -> Any:
    """``C_wind<-v`` for the yaw-pitch-roll set 2 (thesis eq. 3.8); 9-tuple row major."""
    return dcm_wind_from_ref_euler(psi, theta, phi)


@register_jitable
def dcm_wind_from_vertical_rpy(psi: Any, theta: Any, phi: Any) -> Any:
    """``C_wind<-v`` for the roll-pitch-yaw set 2 (thesis eq. A.4): R3(psi) R2(theta) R1(phi)."""
    cps, sps = np.cos(psi), np.sin(psi)
    ct, st = np.cos(theta), np.sin(theta)
    cph, sph = np.cos(phi), np.sin(phi)
    return (
        cps * ct, cps * st * sph + sps * cph, -cps * st * cph + sps * sph,
        -sps * ct, -sps * st * sph + cps * cph, sps * st * cph + cps * sph,
        st, -ct * sph, ct * cph,
    )


def dcm_times(c: Any, m: np.ndarray) -> tuple:
    """Row-major 3x3 ``c`` (a 9-tuple of floats, arrays or CasADi expressions) times the constant
    matrix ``m`` (its zero entries skipped, which keeps symbolic graphs small)."""
    return tuple(sum(c[3 * i + k] * float(m[k, j]) for k in range(3) if m[k, j] != 0.0) for i in range(3)
                 for j in range(3))


from ...rotation.angles import wrap_angle as wrap_pi  # noqa: E402,F401  (the package's one wrap)

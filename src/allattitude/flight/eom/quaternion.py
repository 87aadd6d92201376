"""``quaternion`` - quaternion equations of motion with wind-axis roll rate as control (thesis eq. 4.53).

State   : x_m, y_m, h_m, speed_mps, q0, q1, q2, q3, mass_kg
          (q scalar-first, Hamilton, C(q) = C_wind<-ref, eq. 4.26)
Controls: lift coefficient, throttle, wind-axis roll rate p_w (``controls.roll_rate_rps``)
Singular: none in attitude. (speed -> 0 is singular for every formulation.)

Equations (4.53) with the slip fixed (docs/formulations.md: "m-dot V" is m V'):

    x' = V (q0^2 + q1^2 - q2^2 - q3^2)      y' = 2 V (q0 q3 + q1 q2)
    h' = 2 V (q0 q2 - q1 q3)
    m V'   = T cos(eps) cos(nu) - D + 2 m g (q1 q3 - q0 q2)
    m V rw = T cos(eps) sin(nu) - Q + 2 m g (q0 q1 + q2 q3)
    m V qw = T sin(eps) + L - m g (q0^2 - q1^2 - q2^2 + q3^2)
    q'     = 1/2 q (x) (0, p_w, q_w, r_w)          (eq. 4.35)
    m'     = -beta

Options: ``normalize`` (default True) rescales q by 1/|q| between steps (the
thesis prints 1/|q|^2, a slip). The integration-error indicator
epsilon = |q|^2 - 1 of the freshly integrated q (before any normalization) is
reported for every step.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba.extending import register_jitable

from ..._typing import Condition, NumericT, Vector
from ...integrate.select import both, where
from ..model.forces import FlightParams, aero_forces
from ._layout import CL, H_M, MASS, ROLL_RATE, THROTTLE, V, X_M, Y_M, Layout
from ._base import Env, Formulation, Mode, StandardState, initial_angles, initial_position, quat_tuple
from ...rotation.euler import euler_from_quat
from ...rotation.euler import euler_parts_from_quat as _ypr
from ._physics import dcm_wind_from_ref_quat
from .wind import composed, wind_axis_terms

STATE = Layout.of(X_M, Y_M, H_M, V,
                  ("q0", "1", "wind attitude quaternion, scalar part (C(q) = C_wind<-ref, eq. 4.26)"),
                  ("q1", "1", "wind attitude quaternion, x part"),
                  ("q2", "1", "wind attitude quaternion, y part"),
                  ("q3", "1", "wind attitude quaternion, z part"), MASS)
CONTROL = Layout.of(CL, THROTTLE, ROLL_RATE)
STATE_NAMES = STATE.names


@register_jitable
def renormalize(q0: NumericT, q1: NumericT, q2: NumericT, q3: NumericT, normalize: Condition,
        positive: Condition) -> tuple[NumericT, NumericT, NumericT, NumericT, NumericT]:
    """The post-step of a quaternion state (written once: the Python driver and the compiled kernel):
    ``(q0, q1, q2, q3, eps)`` with ``eps = |q|^2 - 1`` before; divided by ``|q|`` where ``normalize``
    (1/|q|, not the printed 1/|q|^2), then negated where ``positive`` and q0 < 0 (thesis Fig. 17)."""
    n2 = q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3
    r = where(normalize, np.sqrt(n2), 1.0)
    q0, q1, q2, q3 = q0 / r, q1 / r, q2 / r, q3 / r
    sign = where(both(positive, q0 < 0.0), -1.0, 1.0)
    return q0 * sign, q1 * sign, q2 * sign, q3 * sign, n2 - 1.0


@register_jitable
def rhs(x: NumericT, y: NumericT, h: NumericT, V: NumericT, q0: NumericT, q1: NumericT, q2: NumericT, q3: NumericT,
        m: NumericT, p_w: NumericT, T: NumericT, D: NumericT, L: NumericT, Q: NumericT, eps: NumericT, nu: float,
        beta: NumericT, g: float) -> tuple[NumericT, ...]:
    """Raw RHS of (4.53): plain scalars in, 9-tuple out (numpy functions only; CasADi-safe)."""
    ce, se = np.cos(eps), np.sin(eps)
    cn, sn = np.cos(nu), np.sin(nu)
    x_dot = V * (q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3)
    y_dot = 2.0 * V * (q0 * q3 + q1 * q2)
    h_dot = 2.0 * V * (q0 * q2 - q1 * q3)
    v_dot = (T * ce * cn - D) / m + 2.0 * g * (q1 * q3 - q0 * q2)
    r_w = (T * ce * sn - Q + 2.0 * m * g * (q0 * q1 + q2 * q3)) / (m * V)
    q_w = (T * se + L - m * g * (q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3)) / (m * V)
    q0_dot = -0.5 * (q1 * p_w + q2 * q_w + q3 * r_w)
    q1_dot = 0.5 * (q0 * p_w + q2 * r_w - q3 * q_w)
    q2_dot = 0.5 * (q0 * q_w + q3 * p_w - q1 * r_w)
    q3_dot = 0.5 * (q0 * r_w + q1 * q_w - q2 * p_w)
    m_dot = -beta + 0.0 * m
    return x_dot, y_dot, h_dot, v_dot, q0_dot, q1_dot, q2_dot, q3_dot, m_dot


@register_jitable
def state_derivatives(x: Vector[NumericT], u: Vector[NumericT], p: FlightParams) -> tuple[NumericT, ...]:
    """dx/dt of (4.53): ``x`` = :data:`STATE`, ``u`` = :data:`CONTROL`, ``p`` = FlightParams; 9-tuple.

    Pure and branch-free: floats, NumPy arrays (entries along the first axis), CasADi, numba.
    """
    T, D, L, Q, eps, beta, _, _ = aero_forces(x[2], x[3], u[0], u[1], p)
    return rhs(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8], u[2], T, D, L, Q, eps,
               p.thrust_sideslip_rad, beta, p.g)


@register_jitable
def air_velocity(x: Vector[NumericT], chi0: float) -> tuple[NumericT, NumericT, NumericT]:
    """The air velocity V times the first row of C(q) [m/s], NED (eqs. 4.46-4.48)."""
    q0, q1, q2, q3 = x[4], x[5], x[6], x[7]
    return (x[3] * (q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3), 2.0 * x[3] * (q0 * q3 + q1 * q2),
            2.0 * x[3] * (q1 * q3 - q0 * q2))


@register_jitable
def wind_terms(x: Vector[NumericT], w: Any, wdot: Any, chi0: float) -> tuple[NumericT, ...]:
    """What the wind adds to (4.53): W to the position rates; -Wdot on the wind axes, i.e. V' and the
    pitch and yaw rates q_w, r_w it implies, into q' = 1/2 q (x) (0, 0, q_w, r_w); 9-tuple."""
    q0, q1, q2, q3 = x[4], x[5], x[6], x[7]
    c = dcm_wind_from_ref_quat(q0, q1, q2, q3)
    dv, q_w, r_w = wind_axis_terms(c, x[3], -wdot[0], -wdot[1], -wdot[2])
    return (w[0], w[1], -w[2], dv, -0.5 * (q2 * q_w + q3 * r_w), 0.5 * (q2 * r_w - q3 * q_w),
            0.5 * (q0 * q_w - q1 * r_w), 0.5 * (q0 * r_w + q1 * q_w), 0.0 * x[8])


wind_terms_at = composed(air_velocity, wind_terms)


def body_rates(V: NumericT, q0: NumericT, q1: NumericT, q2: NumericT, q3: NumericT, m: NumericT, T: NumericT,
        L: NumericT, Q: NumericT, eps: NumericT, nu: float, g: float) -> tuple[NumericT, NumericT]:
    """(q_w, r_w) [rad/s] implied by the forces (eqs. 4.51-4.52)."""
    ce, se = np.cos(eps), np.sin(eps)
    sn = np.sin(nu)
    r_w = (T * ce * sn - Q + 2.0 * m * g * (q0 * q1 + q2 * q3)) / (m * V)
    q_w = (T * se + L - m * g * (q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3)) / (m * V)
    return q_w, r_w


class QuaternionFormulation(Formulation):
    name = "quaternion"
    state_names = STATE_NAMES
    control = "roll_rate"
    singular_set = "none (attitude); q and -q are the same attitude"

    @classmethod
    def option_defaults(cls) -> dict[str, Any]:
        return {"normalize": True, "positive_quaternion": False}

    def initial(self, initial: Any, mass_kg: float, env: Env, t0: float) -> tuple[np.ndarray, Mode]:
        x, y, h, v = initial_position(initial)
        chi, gamma, mu = initial_angles(initial)
        q = quat_tuple(chi, gamma, mu)
        if q[0] < 0.0:
            q = (-q[0], -q[1], -q[2], -q[3])
        return np.array([x, y, h, v, *q, mass_kg]), Mode()

    def deriv(self, s: float, y: np.ndarray, mode: Mode, env: Env) -> np.ndarray:
        T, D, L, Q, eps, beta, *_ = env.forces(s, y[2], y[3])
        return self.with_wind(s, y, mode, env, rhs(y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7], y[8],
                                                   env.roll_rate(s), T, D, L, Q, eps, env.thrust_sideslip_rad,
                                                   beta, env.g))

    def speed_altitude(self, y: np.ndarray, mode: Mode) -> tuple[float, float]:
        return float(y[2]), float(y[3])

    def standard(self, s: float, y: np.ndarray, mode: Mode, env: Env) -> StandardState:
        q = y[4:8]
        n = float(np.sqrt(q @ q))
        qn = q / n
        # allattitude.rotation's robust atan2 extraction (asin(-C13) loses digits near +/-90 deg)
        chi, gamma, mu = (float(a) for a in euler_from_quat(qn))
        return StandardState(float(y[0]), float(y[1]), float(y[2]), float(y[3]), float(chi),
                             float(gamma), float(mu), (float(q[0]), float(q[1]), float(q[2]), float(q[3])),
                             float(y[8]))

    def standard_arrays(self, s: np.ndarray, Y: np.ndarray, mode: Mode, env: Env) -> dict[str, np.ndarray]:
        q = Y[:, 4:8]
        qn = q / np.sqrt(np.einsum("ij,ij->i", q, q))[:, None]
        chi, gamma, mu, _ = _ypr(qn)  # euler_from_quat without its per-call validation (qn is unit)
        return {"x_m": Y[:, 0], "y_m": Y[:, 1], "h_m": Y[:, 2], "speed_mps": Y[:, 3], "heading_rad": chi,
                "flight_path_rad": gamma, "bank_rad": mu, "quat": q.copy(), "mass_kg": Y[:, 8]}

    def post_step(self, s: float, y: np.ndarray, mode: Mode, env: Env) -> tuple[np.ndarray, float | None]:
        *q, eps_err = renormalize(y[4], y[5], y[6], y[7], bool(self.options["normalize"]),
                                  bool(self.options["positive_quaternion"]))
        y = y.copy()
        y[4:8] = q
        return y, float(eps_err)


def velocity_ned(x: NumericT, y: NumericT, h: NumericT, V: NumericT, q0: NumericT, q1: NumericT, q2: NumericT,
        q3: NumericT, m: NumericT) -> tuple[NumericT, NumericT, NumericT]:
    """Velocity [m/s] in NED: V times the first row of C(q) (eqs. 4.46-4.48)."""
    c = dcm_wind_from_ref_quat(q0, q1, q2, q3)
    return V * c[0], V * c[1], V * c[2]


def dcm(x: NumericT, y: NumericT, h: NumericT, V: NumericT, q0: NumericT, q1: NumericT, q2: NumericT, q3: NumericT,
        m: NumericT, p_w: NumericT) -> tuple[NumericT, ...]:
    """``C_wind<-ref`` (row-major 9-tuple) of the state (eq. 4.26)."""
    return dcm_wind_from_ref_quat(q0, q1, q2, q3)

"""``euler`` - the usual chi-gamma-mu point-mass equations (thesis eq. 2.16).

State   : x_m, y_m, h_m, speed_mps, heading chi, flight path gamma, mass_kg
Controls: lift coefficient, throttle, bank mu (``controls.bank_rad``)
Singular: cos(gamma) = 0 (vertical flight). The chi equation divides by
          cos(gamma); gamma is restricted to (-90, 90) deg. The run stops with
          a *failure* event ``singularity`` when cos(gamma) falls to
          ``singular_cos_tol`` (default 1e-3, |gamma| = 89.94 deg).

Equations (2.16), checked against Newton's law in the tests:

    x' = V cos(gamma) cos(chi)            y' = V cos(gamma) sin(chi)
    h' = V sin(gamma)
    m V'     = T cos(eps) cos(nu) - D - m g sin(gamma)
    m V chi' = [T (cos(eps) sin(nu) cos(mu) + sin(eps) sin(mu)) + L sin(mu) - Q cos(mu)] / cos(gamma)
    m V gam' = T (sin(eps) cos(mu) - cos(eps) sin(nu) sin(mu)) + L cos(mu) + Q sin(mu) - m g cos(gamma)
    m'       = -beta
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba.extending import register_jitable

from ..._typing import NumericT, Vector
from ..model.forces import FlightParams, aero_forces
from ._layout import BANK, CHI, CL, GAMMA, H_M, MASS, THROTTLE, V, X_M, Y_M, Layout
from ._base import (Env, EventSpec, Formulation, Mode, StandardState, check_flight_path_range, initial_angles,
                    initial_position, quat_rows, quat_tuple)
from ._physics import dcm_wind_from_ref_euler
from .wind import composed, path_angle_terms

STATE = Layout.of(X_M, Y_M, H_M, V, CHI, GAMMA, MASS)
CONTROL = Layout.of(CL, THROTTLE, BANK)
STATE_NAMES = STATE.names


@register_jitable
def rhs(x: NumericT, y: NumericT, h: NumericT, V: NumericT, chi: NumericT, gamma: NumericT, m: NumericT,
        mu: NumericT, T: NumericT, D: NumericT, L: NumericT, Q: NumericT, eps: NumericT, nu: float, beta: NumericT,
        g: float) -> tuple[NumericT, ...]:
    """Raw RHS of (2.16): plain scalars in, 7-tuple out (numpy functions only; CasADi-safe)."""
    cg, sg = np.cos(gamma), np.sin(gamma)
    cm, sm = np.cos(mu), np.sin(mu)
    ce, se = np.cos(eps), np.sin(eps)
    cn, sn = np.cos(nu), np.sin(nu)
    x_dot = V * cg * np.cos(chi)
    y_dot = V * cg * np.sin(chi)
    h_dot = V * sg
    v_dot = (T * ce * cn - D) / m - g * sg
    chi_dot = (T * (ce * sn * cm + se * sm) + L * sm - Q * cm) / (m * V * cg)
    gamma_dot = (T * (se * cm - ce * sn * sm) + L * cm + Q * sm) / (m * V) - g * cg / V
    m_dot = -beta + 0.0 * m
    return x_dot, y_dot, h_dot, v_dot, chi_dot, gamma_dot, m_dot


@register_jitable
def state_derivatives(x: Vector[NumericT], u: Vector[NumericT], p: FlightParams) -> tuple[NumericT, ...]:
    """dx/dt of (2.16): ``x`` = :data:`STATE`, ``u`` = :data:`CONTROL`, ``p`` = FlightParams; 7-tuple."""
    T, D, L, Q, eps, beta, _, _ = aero_forces(x[2], x[3], u[0], u[1], p)
    return rhs(x[0], x[1], x[2], x[3], x[4], x[5], x[6], u[2], T, D, L, Q, eps, p.thrust_sideslip_rad, beta, p.g)


@register_jitable
def air_velocity(x: Vector[NumericT], chi0: float) -> tuple[NumericT, NumericT, NumericT]:
    """The air velocity V (cos gamma cos chi, cos gamma sin chi, -sin gamma) [m/s], NED."""
    return (x[3] * np.cos(x[5]) * np.cos(x[4]), x[3] * np.cos(x[5]) * np.sin(x[4]),
            -x[3] * np.sin(x[5]))


@register_jitable
def wind_terms(x: Vector[NumericT], w: Any, wdot: Any, chi0: float) -> tuple[NumericT, ...]:
    """What the wind adds to (2.16): W to the position rates, -Wdot on the wind axes (:mod:`.wind`); 7-tuple."""
    dv, a_chi, dgamma = path_angle_terms(x[3], x[4], x[5], -wdot[0], -wdot[1], -wdot[2])
    return w[0], w[1], -w[2], dv, a_chi / (x[3] * np.cos(x[5])), dgamma, 0.0 * x[6]


wind_terms_at = composed(air_velocity, wind_terms)


class EulerFormulation(Formulation):
    name = "euler"
    state_names = STATE_NAMES
    control = "bank"
    singular_set = "cos(gamma) = 0 (vertical flight); run fails there"

    @classmethod
    def option_defaults(cls) -> dict[str, Any]:
        return {"singular_cos_tol": 1e-3}

    def initial(self, initial: Any, mass_kg: float, env: Env, t0: float) -> tuple[np.ndarray, Mode]:
        x, y, h, v = initial_position(initial)
        chi, gamma, _ = initial_angles(initial)
        check_flight_path_range(self.name, gamma)
        return np.array([x, y, h, v, chi, gamma, mass_kg]), Mode()

    def deriv(self, s: float, y: np.ndarray, mode: Mode, env: Env) -> np.ndarray:
        T, D, L, Q, eps, beta, *_ = env.forces(s, y[2], y[3])
        mu = self.bank(s, mode, env)
        return self.with_wind(s, y, mode, env, rhs(y[0], y[1], y[2], y[3], y[4], y[5], y[6],
                                                   mu, T, D, L, Q, eps, env.thrust_sideslip_rad, beta, env.g))

    def speed_altitude(self, y: np.ndarray, mode: Mode) -> tuple[float, float]:
        return float(y[2]), float(y[3])

    def standard(self, s: float, y: np.ndarray, mode: Mode, env: Env) -> StandardState:
        mu = self.bank(s, mode, env)
        return StandardState(float(y[0]), float(y[1]), float(y[2]), float(y[3]), float(y[4]),
                             float(y[5]), mu, quat_tuple(y[4], y[5], mu), float(y[6]))

    def standard_arrays(self, s: np.ndarray, Y: np.ndarray, mode: Mode, env: Env) -> dict[str, np.ndarray]:
        mu = np.asarray(env.controls.bank_rad(s), dtype=float) + mode.bank_offset_rad
        return {"x_m": Y[:, 0], "y_m": Y[:, 1], "h_m": Y[:, 2], "speed_mps": Y[:, 3], "heading_rad": Y[:, 4],
                "flight_path_rad": Y[:, 5], "bank_rad": mu, "quat": quat_rows(Y[:, 4], Y[:, 5], mu),
                "mass_kg": Y[:, 6]}

    def events(self, mode: Mode) -> list[EventSpec]:
        tol = float(self.options["singular_cos_tol"])
        return [EventSpec("singularity", lambda s, y, m, e: float(np.cos(y[5])) - tol, "fail",
                          lambda s, y, m, e: f"cos(flight_path) reached {tol:g} "
                                             f"(flight_path = {np.degrees(y[5]):.4f} deg): chi equation singular")]


def velocity_ned(x: NumericT, y: NumericT, h: NumericT, V: NumericT, chi: NumericT, gamma: NumericT,
        m: NumericT) -> tuple[NumericT, NumericT, NumericT]:
    """Velocity [m/s] in NED implied by the state (eq. 2.6, with v_down = -h')."""
    return V * np.cos(gamma) * np.cos(chi), V * np.cos(gamma) * np.sin(chi), -V * np.sin(gamma)


def dcm(x: NumericT, y: NumericT, h: NumericT, V: NumericT, chi: NumericT, gamma: NumericT, m: NumericT,
        mu: NumericT) -> tuple[NumericT, ...]:
    """``C_wind<-ref`` (row-major 9-tuple) of the state and bank (eq. 2.4)."""
    return dcm_wind_from_ref_euler(chi, gamma, mu)

"""``vertical_plane`` - flight in a vertical plane with gamma unrestricted (thesis 3.35-3.36).

State   : x_m, y_m, h_m, speed_mps, flight path gamma* (any value), mass_kg
Plane   : the vertical plane of the initial heading chi0 (the thesis takes chi0 = 0;
          here x' = V cos(gamma*) cos(chi0), y' = V cos(gamma*) sin(chi0))
Controls: lift coefficient, throttle, bank mu restricted to 0 or 180 deg
          (only cos(mu) enters). A bank with |sin(mu)| above ``bank_sin_tol``
          (default 1e-6, i.e. 5.7e-5 deg) is outside the formulation: the run fails (event
          ``out_of_plane``). Side force and thrust sideslip are ignored (zero).
Singular: none inside the plane; cannot represent three-dimensional flight.

Equations (3.35):
    x' = V cos(gamma*) cos(chi0)      y' = V cos(gamma*) sin(chi0)      h' = V sin(gamma*)
    m V'        = T cos(eps) - D - m g sin(gamma*)
    m V gamma*' = (T sin(eps) + L) cos(mu) - m g cos(gamma*)
    m'          = -beta
Reported angles (3.36): gamma* wrapped to (-180, 180]; where |gamma*| > 90 deg
gamma = sign(gamma*) 180 deg - gamma*, and heading and bank are flipped by 180 deg.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba.extending import register_jitable

from ..._typing import NumericT, Vector
from ..model.forces import FlightParams, aero_forces
from ._layout import CL, H_M, MASS, THROTTLE, V, X_M, Y_M, Layout
from ._base import (Env, EventSpec, Formulation, Mode, StandardState, initial_angles, initial_position, quat_rows,
                    quat_tuple)
from ._physics import dcm_wind_from_ref_euler, wrap_pi
from .wind import composed, path_angle_terms

STATE = Layout.of(X_M, Y_M, H_M, V,
                  ("flight_path_rad", "rad", "unrestricted flight-path angle gamma* in the plane (any value; "
                   "past +/-90 deg the aircraft is inverted, eq. 3.36)"), MASS)
CONTROL = Layout.of(CL, THROTTLE, ("bank_rad", "rad", "bank mu, 0 or 180 deg (only cos(mu) enters)"))
STATE_NAMES = STATE.names


@register_jitable
def rhs(x: NumericT, y: NumericT, h: NumericT, V: NumericT, gamma: NumericT, m: NumericT, mu: NumericT, chi0: float,
        T: NumericT, D: NumericT, L: NumericT, Q: float, eps: NumericT, nu: float, beta: NumericT,
        g: float) -> tuple[NumericT, ...]:
    """Raw RHS of (3.35) (6-tuple); Q and nu are ignored (zero in the plane). CasADi-safe."""
    cg, sg = np.cos(gamma), np.sin(gamma)
    x_d = V * cg * np.cos(chi0)
    y_d = V * cg * np.sin(chi0)
    h_d = V * sg
    v_d = (T * np.cos(eps) - D) / m - g * sg
    gam_d = (T * np.sin(eps) + L) * np.cos(mu) / (m * V) - g * cg / V
    m_d = -beta + 0.0 * m
    return x_d, y_d, h_d, v_d, gam_d, m_d


@register_jitable
def state_derivatives(x: Vector[NumericT], u: Vector[NumericT], p: FlightParams) -> tuple[NumericT, ...]:
    """dx/dt of (3.35) in the plane of heading ``p.plane_heading_rad``; 6-tuple."""
    T, D, L, Q, eps, beta, _, _ = aero_forces(x[2], x[3], u[0], u[1], p)
    return rhs(x[0], x[1], x[2], x[3], x[4], x[5], u[2], p.plane_heading_rad, T, D, L, 0.0, eps, 0.0, beta, p.g)


@register_jitable
def air_velocity(x: Vector[NumericT], chi0: float) -> tuple[NumericT, NumericT, NumericT]:
    """The air velocity V (cos gamma* cos chi0, cos gamma* sin chi0, -sin gamma*) [m/s], NED."""
    return (x[3] * np.cos(x[4]) * np.cos(chi0), x[3] * np.cos(x[4]) * np.sin(chi0),
            -x[3] * np.sin(x[4]))


@register_jitable
def wind_terms(x: Vector[NumericT], w: Any, wdot: Any, chi0: float) -> tuple[NumericT, ...]:
    """What the wind adds to (3.35): W to the position rates, the in-plane part of -Wdot to V' and gamma*'
    (valid for any gamma*); the part across the plane would need a side force, so such winds are refused
    before a run (:func:`allattitude.flight.eom.wind.check_wind_for`); 6-tuple."""
    dv, _, dgamma = path_angle_terms(x[3], chi0, x[4], -wdot[0], -wdot[1], -wdot[2])
    return w[0], w[1], -w[2], dv, dgamma, 0.0 * x[5]


wind_terms_at = composed(air_velocity, wind_terms)


def velocity_ned(x: NumericT, y: NumericT, h: NumericT, V: NumericT, gamma: NumericT,
        m: NumericT) -> tuple[NumericT, NumericT, NumericT]:
    """Velocity in NED for chi0 = 0 (the derivation check's plane)."""
    return V * np.cos(gamma), 0.0 * V, -V * np.sin(gamma)


def dcm(x: NumericT, y: NumericT, h: NumericT, V: NumericT, gamma: NumericT, m: NumericT, mu: NumericT,
        chi0: float) -> tuple[NumericT, ...]:
    """``C_wind<-ref`` with the unrestricted gamma* (a valid 3-2-1 matrix for any gamma*)."""
    return dcm_wind_from_ref_euler(chi0, gamma, mu)


def set1_angles(chi0: float, gamma_star: float, mu: float) -> tuple[float, float, float]:
    """Thesis (3.36): the restricted (chi, gamma, mu) of an unrestricted gamma* (floats)."""
    gs = float(wrap_pi(gamma_star))
    if abs(gs) > np.pi / 2:
        return float(wrap_pi(chi0 + np.pi)), float(np.sign(gs) * np.pi - gs), float(wrap_pi(mu + np.pi))
    return float(wrap_pi(chi0)), gs, float(wrap_pi(mu))


def set1_angles_arrays(chi0: float, gamma_star: np.ndarray, mu: np.ndarray) -> tuple[np.ndarray, ...]:
    """Vectorized :func:`set1_angles` (same formulas, element-wise)."""
    gs = wrap_pi(np.asarray(gamma_star, dtype=float))
    mu = np.asarray(mu, dtype=float) + 0.0 * gs
    inv = np.abs(gs) > np.pi / 2
    chi = np.where(inv, wrap_pi(chi0 + np.pi), wrap_pi(chi0))
    gamma = np.where(inv, np.sign(gs) * np.pi - gs, gs)
    bank = np.where(inv, wrap_pi(mu + np.pi), wrap_pi(mu))
    return chi, gamma, bank


class VerticalPlaneFormulation(Formulation):
    name = "vertical_plane"
    state_names = STATE_NAMES
    control = "bank"
    singular_set = "none in the plane; |sin(mu)| > 0 (out-of-plane bank) is rejected"

    @classmethod
    def option_defaults(cls) -> dict[str, Any]:
        return {"bank_sin_tol": 1e-6}

    def initial(self, initial: Any, mass_kg: float, env: Env, t0: float) -> tuple[np.ndarray, Mode]:
        x, y, h, v = initial_position(initial)
        chi, gamma, _ = initial_angles(initial)
        self.chi0 = chi
        return np.array([x, y, h, v, gamma, mass_kg]), Mode()

    def deriv(self, s: float, y: np.ndarray, mode: Mode, env: Env) -> np.ndarray:
        T, D, L, Q, eps, beta, *_ = env.forces(s, y[2], y[3])
        mu = self.bank(s, mode, env)
        return self.with_wind(s, y, mode, env, rhs(y[0], y[1], y[2], y[3], y[4], y[5], mu, self.chi0, T, D, L, 0.0,
                                                   eps, 0.0, beta, env.g))

    def speed_altitude(self, y: np.ndarray, mode: Mode) -> tuple[float, float]:
        return float(y[2]), float(y[3])

    def standard(self, s: float, y: np.ndarray, mode: Mode, env: Env) -> StandardState:
        mu = self.bank(s, mode, env)
        chi, gamma, mu_r = set1_angles(self.chi0, y[4], mu)
        return StandardState(float(y[0]), float(y[1]), float(y[2]), float(y[3]), chi, gamma, mu_r,
                             quat_tuple(chi, gamma, mu_r), float(y[5]))

    def standard_arrays(self, s: np.ndarray, Y: np.ndarray, mode: Mode, env: Env) -> dict[str, np.ndarray]:
        mu = np.asarray(env.controls.bank_rad(s), dtype=float) + mode.bank_offset_rad
        chi, gamma, mu_r = set1_angles_arrays(self.chi0, Y[:, 4], mu)
        return {"x_m": Y[:, 0], "y_m": Y[:, 1], "h_m": Y[:, 2], "speed_mps": Y[:, 3], "heading_rad": chi,
                "flight_path_rad": gamma, "bank_rad": mu_r, "quat": quat_rows(chi, gamma, mu_r),
                "mass_kg": Y[:, 5]}

    def events(self, mode: Mode) -> list[EventSpec]:
        tol = float(self.options["bank_sin_tol"])
        return [EventSpec("out_of_plane", lambda s, y, m, e: tol - abs(float(np.sin(self.bank(s, m, e)))), "fail",
                          lambda s, y, m, e: f"the bank schedule leaves 0/180 deg (|sin(mu)| passed {tol:g}, "
                                             f"mu = {np.degrees(self.bank(s, m, e)):.4g} deg at the crossing): "
                                             "out of the vertical plane")]

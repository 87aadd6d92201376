"""``regularized`` - chi-gamma-mu equations with the cos(gamma) time transformation (thesis 2.17-2.19).

State   : x_m, y_m, h_m, speed_mps, heading chi, flight path gamma, mass_kg, t_s
Indep.  : tau with dt/dtau = cos(gamma) (eq. 2.19); ``step_s`` is the tau step
Controls: lift coefficient, throttle, bank mu (``controls.bank_rad``, dummy control mu*)
Singular: cos(gamma) = 0 is no longer a division by zero, but it is an invariant
          set of the transformed equations: dgamma/dtau carries a factor
          cos(gamma), so the vertical is approached only asymptotically in tau
          and physical time stalls (thesis: "integrate reasonably close to the
          vertical attitude").

Vertical handling (option ``cross_vertical``, default True): when cos(gamma)
falls to ``cross_cos_tol`` (default 1e-8) the path is reflected through the
vertical - heading and bank flip by 180 deg (the bank through the dummy
control offset of thesis Fig. 12), gamma is kept - which moves the velocity
direction by 2 (90 deg - |gamma|) = 2e-8 rad (default); the detail
of each ``vertical_crossing`` event states the jump. With
``cross_vertical=False`` the run fails there (the thesis's behaviour).

Steps: near the vertical (cos(gamma) < 0.1) the fixed-step driver lengthens the tau step
to min(step / cos(gamma), 0.3 / fastest tau-rate), since all tau-derivatives but
dchi/dtau shrink with cos(gamma) there (otherwise reaching cos(gamma) = 1e-6 costs
~ln(1e5)/q_w tau-seconds of nominal steps).

Equations: every line of (2.16) multiplied by cos(gamma):

    dx/dtau   = V cos^2(gamma) cos(chi)      dy/dtau = V cos^2(gamma) sin(chi)
    dh/dtau   = V sin(gamma) cos(gamma)
    dV/dtau   = cos(gamma) [T cos(eps) cos(nu) - D - m g sin(gamma)] / m
    dchi/dtau = [T (cos(eps) sin(nu) cos(mu) + sin(eps) sin(mu)) + L sin(mu) - Q cos(mu)] / (m V)
    dgam/dtau = cos(gamma) [T (sin(eps) cos(mu) - cos(eps) sin(nu) sin(mu)) + L cos(mu) + Q sin(mu)
                            - m g cos(gamma)] / (m V)
    dm/dtau   = -beta cos(gamma)                                   (eq. 2.18)
    dt/dtau   = cos(gamma)                                         (eq. 2.19)
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba.extending import register_jitable

from ..._typing import NumericT, Vector
from ..model.forces import FlightParams, aero_forces
from ._layout import BANK, CHI, CL, GAMMA, H_M, MASS, THROTTLE, V, X_M, Y_M, Layout
from ...errors import SingularityError
from ._base import (Env, EventSpec, Formulation, Mode, StandardState, check_flight_path_range, initial_angles,
                    initial_position, quat_rows, quat_tuple)
from ._physics import dcm_wind_from_ref_euler
from .euler import air_velocity  # the same V, chi, gamma entries (x[3:6]) as euler's state
from .wind import composed, path_angle_terms

STATE = Layout.of(X_M, Y_M, H_M, V, CHI, GAMMA, MASS,
                  ("t_s", "s", "physical time t (the independent variable is tau, dt/dtau = cos(gamma))"))
CONTROL = Layout.of(CL, THROTTLE, BANK)
STATE_NAMES = STATE.names


@register_jitable
def rhs(x: NumericT, y: NumericT, h: NumericT, V: NumericT, chi: NumericT, gamma: NumericT, m: NumericT,
        t: NumericT, mu: NumericT, T: NumericT, D: NumericT, L: NumericT, Q: NumericT, eps: NumericT, nu: float,
        beta: NumericT, g: float) -> tuple[NumericT, ...]:
    """Raw RHS d/dtau (8-tuple); numpy functions only (CasADi-safe)."""
    cg, sg = np.cos(gamma), np.sin(gamma)
    cm, sm = np.cos(mu), np.sin(mu)
    ce, se = np.cos(eps), np.sin(eps)
    cn, sn = np.cos(nu), np.sin(nu)
    x_d = V * cg * cg * np.cos(chi)
    y_d = V * cg * cg * np.sin(chi)
    h_d = V * sg * cg
    v_d = cg * ((T * ce * cn - D) / m - g * sg)
    chi_d = (T * (ce * sn * cm + se * sm) + L * sm - Q * cm) / (m * V)
    gam_d = cg * ((T * (se * cm - ce * sn * sm) + L * cm + Q * sm) / (m * V) - g * cg / V)
    m_d = -beta * cg + 0.0 * m
    t_d = cg + 0.0 * t
    return x_d, y_d, h_d, v_d, chi_d, gam_d, m_d, t_d  # type: ignore[return-value]  # see NumericT


@register_jitable
def state_derivatives(x: Vector[NumericT], u: Vector[NumericT], p: FlightParams) -> tuple[NumericT, ...]:
    """dx/dtau (2.17)-(2.19): derivatives with respect to tau, controls taken at t = x[7]; 8-tuple."""
    T, D, L, Q, eps, beta, _, _ = aero_forces(x[2], x[3], u[0], u[1], p)
    return rhs(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], u[2], T, D, L, Q, eps, p.thrust_sideslip_rad,
               beta, p.g)


@register_jitable
def tau_step_near_vertical(h: float, cos_gamma: float, gamma_rate: float, heading_rate: float) -> float:
    """The tau step taken near the vertical (cos(gamma) < 0.1): lengthened so the physical step stays
    near ``h``, limited to 0.3 / (fastest tau-rate) for RK4 accuracy; ``h`` elsewhere.

    ``gamma_rate``, ``heading_rate``: dgamma/dtau and dchi/dtau at the step's start.  One rule for
    the Python driver (:meth:`RegularizedFormulation.propose_step`) and the compiled kernel.
    """
    cg = abs(cos_gamma)
    if cg >= 0.1:
        return h
    rate = max(abs(gamma_rate) / max(cg, 1e-300), abs(heading_rate), 1e-9)
    return max(h, min(h / max(cg, 1e-300), 0.3 / rate))


@register_jitable
def wind_terms(x: Vector[NumericT], w: Any, wdot: Any, chi0: float) -> tuple[NumericT, ...]:
    """What the wind adds to the d/dtau equations: euler's terms times dt/dtau = cos(gamma) (the heading's
    1/cos(gamma) cancels, as in its still-air equation); t is x[7]; 8-tuple."""
    cg = np.cos(x[5])
    dv, a_chi, dgamma = path_angle_terms(x[3], x[4], x[5], -wdot[0], -wdot[1], -wdot[2])
    return cg * w[0], cg * w[1], -cg * w[2], cg * dv, a_chi / x[3], cg * dgamma, 0.0 * x[6], 0.0 * x[7]


wind_terms_at = composed(air_velocity, wind_terms)


def velocity_ned(x: NumericT, y: NumericT, h: NumericT, V: NumericT, chi: NumericT, gamma: NumericT, m: NumericT,
        t: NumericT) -> tuple[NumericT, NumericT, NumericT]:
    return V * np.cos(gamma) * np.cos(chi), V * np.cos(gamma) * np.sin(chi), -V * np.sin(gamma)


def dcm(x: NumericT, y: NumericT, h: NumericT, V: NumericT, chi: NumericT, gamma: NumericT, m: NumericT,
        t: NumericT, mu: NumericT) -> tuple[NumericT, ...]:
    return dcm_wind_from_ref_euler(chi, gamma, mu)


class RegularizedFormulation(Formulation):
    name = "regularized"
    state_names = STATE_NAMES
    control = "bank"
    independent = "tau"
    singular_set = "cos(gamma) = 0 approached only asymptotically (time stalls); reflected or failed"

    @classmethod
    def option_defaults(cls) -> dict[str, Any]:
        return {"cross_vertical": True, "cross_cos_tol": 1e-8}

    def initial(self, initial: Any, mass_kg: float, env: Env, t0: float) -> tuple[np.ndarray, Mode]:
        x, y, h, v = initial_position(initial)
        chi, gamma, _ = initial_angles(initial)
        check_flight_path_range(self.name, gamma)
        if abs(np.cos(gamma)) <= float(self.options["cross_cos_tol"]):
            raise SingularityError("formulation 'regularized' cannot start at the vertical "
                                   f"(initial.flight_path_rad = {gamma:.9g}): dt/dtau = cos(gamma) = 0, time would "
                                   "not advance; use 'quaternion', 'two_system_phi' or 'two_system_rpy'")
        return np.array([x, y, h, v, chi, gamma, mass_kg, t0]), Mode()

    def time_of(self, s: float, y: np.ndarray) -> float:
        return float(y[7])

    def deriv(self, s: float, y: np.ndarray, mode: Mode, env: Env) -> np.ndarray:
        t = float(y[7])
        T, D, L, Q, eps, beta, *_ = env.forces(t, y[2], y[3])
        mu = self.bank(t, mode, env)
        return self.with_wind(s, y, mode, env, rhs(y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7],
                                                   mu, T, D, L, Q, eps, env.thrust_sideslip_rad, beta, env.g))

    def speed_altitude(self, y: np.ndarray, mode: Mode) -> tuple[float, float]:
        return float(y[2]), float(y[3])

    def standard(self, s: float, y: np.ndarray, mode: Mode, env: Env) -> StandardState:
        t = float(y[7])
        mu = self.bank(t, mode, env)
        return StandardState(float(y[0]), float(y[1]), float(y[2]), float(y[3]), float(y[4]), float(y[5]), mu,
                             quat_tuple(y[4], y[5], mu), float(y[6]))

    def time_of_arrays(self, s: np.ndarray, Y: np.ndarray) -> np.ndarray:
        return np.asarray(Y[:, 7], dtype=float)

    def standard_arrays(self, s: np.ndarray, Y: np.ndarray, mode: Mode, env: Env) -> dict[str, np.ndarray]:
        mu = np.asarray(env.controls.bank_rad(Y[:, 7]), dtype=float) + mode.bank_offset_rad
        return {"x_m": Y[:, 0], "y_m": Y[:, 1], "h_m": Y[:, 2], "speed_mps": Y[:, 3], "heading_rad": Y[:, 4],
                "flight_path_rad": Y[:, 5], "bank_rad": mu, "quat": quat_rows(Y[:, 4], Y[:, 5], mu),
                "mass_kg": Y[:, 6]}

    def events(self, mode: Mode) -> list[EventSpec]:
        tol = float(self.options["cross_cos_tol"])
        if self.options["cross_vertical"]:
            return [EventSpec("vertical_crossing", lambda s, y, m, e: float(np.cos(y[5])) - tol, "cross",
                              lambda s, y, m, e: f"cos(flight_path) = {tol:g} reached")]
        return [EventSpec("singularity", lambda s, y, m, e: float(np.cos(y[5])) - tol, "fail",
                          lambda s, y, m, e: f"cos(flight_path) = {tol:g}: time stalls at the vertical "
                                             "(dt/dtau = cos(gamma) -> 0)")]

    def propose_step(self, s: float, y: np.ndarray, mode: Mode, env: Env, h: float) -> tuple[float, Mode]:
        # Near the vertical every tau-derivative except dchi/dtau carries a factor cos(gamma): the
        # solution is a slow exponential approach in tau. Lengthen the tau step so the physical
        # step stays near h, limited to 0.3 / (fastest tau-rate) for RK4 accuracy.
        c = float(np.cos(y[5]))
        if abs(c) >= 0.1:
            return h, mode
        d = self.deriv(s, y, mode, env)
        return tau_step_near_vertical(h, c, float(d[5]), float(d[4])), mode

    def handle(self, kind: str, s: float, y: np.ndarray, mode: Mode, env: Env
               ) -> tuple[np.ndarray, Mode, str, str | None]:
        y = y.copy()
        delta = float(np.pi / 2 - abs(y[5]))
        y[4] = y[4] + np.pi
        mode = mode.with_(bank_offset_rad=mode.bank_offset_rad + np.pi, crossings=mode.crossings + 1)
        return y, mode, (f"heading and bank flipped by 180 deg (velocity direction jump {2 * delta:.3g} rad)"), None

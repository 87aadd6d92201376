"""``two_system_rpy`` - two-system method with a roll-pitch-yaw set 2 (thesis App. A, method 3).

Set 1  : the usual equations (2.16); state x, y, h, V, chi, gamma, (unused 0), m.
Set 2  : (A.5)-(A.8), (A.13) in the vertical frame v with the roll-pitch-yaw sequence
         C_w<-v = R3(psi) R2(theta) R1(phi); state x, y, h, V, psi, theta, phi, m.
         Method 3 sets the roll rate p_w = 0 while in set 2 (eq. A.14): bank
         commands are ignored there; for a Split-S or a loop psi = 0 or 180 deg and
         phi stays constant (= chi modulo 180 deg, docs/formulations.md).
Switch : to set 2 at |gamma| = ``switch_to_set2_deg`` (60), back to set 1 at
         |gamma| = ``switch_to_set1_deg`` (45). At the switch back the bank comes
         from the set-2 state (A.21); the dummy-control offset is changed by the
         multiple of 180 deg nearest to mu(set 2) - mu*(t) (thesis: "mu* should
         be changed by +/-180 deg"), and the remaining mismatch is stated in the
         event detail (nonzero if the schedule changed the bank while in set 2).
Singular: set 1 cos(gamma) = 0; set 2 cos(theta) = 0, i.e. cos(mu) cos(gamma) = +/-1
         (wings-level horizontal flight), far from the switching region.

Set-2 equations (A.5)-(A.8), (A.13) (A.14 is p_w = 0; its "m-dot V" is m V'):
    x' = V (cos psi sin th cos phi - sin psi sin phi)
    y' = V (cos psi sin th sin phi + sin psi cos phi)       h' = -V cos psi cos th
    m V'    = T cos(eps) cos(nu) - D + m g cos psi cos th
    m V r_w = T cos(eps) sin(nu) - Q - m g sin psi cos th
    m V q_w = T sin(eps) + L - m g sin th
    psi' = (-p_w sin th cos psi + q_w sin psi sin th + r_w cos th) / cos th
    th'  = q_w cos psi + p_w sin psi
    phi' = (p_w cos psi - q_w sin psi) / cos th
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba.extending import register_jitable

from ..._typing import NumericT, Vector
from ..model.forces import FlightParams, aero_forces
from ._layout import BANK, CHI, CL, GAMMA, H_M, MASS, ROLL_RATE, THROTTLE, V, X_M, Y_M, Layout
from ...errors import InputError
from ...rotation.vertical import quat_from_set2_rpy, set1_from_set2_rpy, set2_rpy_from_set1
from . import euler as _euler
from ._base import (Env, EventSpec, Formulation, Mode, StandardState, initial_angles, initial_position, quat_floats,
                    quat_rows, quat_tuple)
from ._physics import (DCM_REF_FROM_VERTICAL, dcm_times, dcm_wind_from_ref_euler, dcm_wind_from_vertical_rpy,
                       euler321_from_dcm, wrap_pi)
from .wind import composed, wind_axis_terms
from .two_system import (SINGULAR_COS_TOL, SWITCH_TO_SET1_DEG, SWITCH_TO_SET2_DEG, guard_singular, guard_to_set1,
                         guard_to_set2)

STATE = Layout.of(X_M, Y_M, H_M, V, CHI, GAMMA, ("unused", "1", "unused in set 1 (derivative 0)"), MASS)
CONTROL = Layout.of(CL, THROTTLE, BANK)
STATE_SET2 = Layout.of(X_M, Y_M, H_M, V,
                       ("yaw2_rad", "rad", "set-2 psi of C_w<-v = R3(psi) R2(theta) R1(phi)"),
                       ("pitch2_rad", "rad", "set-2 theta"), ("roll2_rad", "rad", "set-2 phi"), MASS)
CONTROL_SET2 = Layout.of(CL, THROTTLE, ROLL_RATE)
#: The driver's slot names (the angle slots change meaning with the set).
STATE_NAMES = ("x_m", "y_m", "h_m", "speed_mps", "angle1_rad", "angle2_rad", "angle3_rad", "mass_kg")


@register_jitable
def rhs_set1(x: NumericT, y: NumericT, h: NumericT, V: NumericT, chi: NumericT, gamma: NumericT, unused: NumericT,
        m: NumericT, mu: NumericT, T: NumericT, D: NumericT, L: NumericT, Q: NumericT, eps: NumericT, nu: float,
        beta: NumericT, g: float) -> tuple[NumericT, ...]:
    """(2.16) on the 8-slot state (slot 7 unused, derivative 0)."""
    d = _euler.rhs(x, y, h, V, chi, gamma, m, mu, T, D, L, Q, eps, nu, beta, g)
    return d[0], d[1], d[2], d[3], d[4], d[5], 0.0 * unused, d[6]


@register_jitable
def rhs_set2(x: NumericT, y: NumericT, h: NumericT, V: NumericT, psi: NumericT, theta: NumericT, phi: NumericT,
        m: NumericT, p_w: NumericT, T: NumericT, D: NumericT, L: NumericT, Q: NumericT, eps: NumericT, nu: float,
        beta: NumericT, g: float) -> tuple[NumericT, ...]:
    """Raw RHS of (A.5)-(A.8), (A.13) with roll rate p_w (8-tuple); CasADi-safe."""
    cps, sps = np.cos(psi), np.sin(psi)
    ct, st = np.cos(theta), np.sin(theta)
    cph, sph = np.cos(phi), np.sin(phi)
    ce, se = np.cos(eps), np.sin(eps)
    cn, sn = np.cos(nu), np.sin(nu)
    x_d = V * (cps * st * cph - sps * sph)
    y_d = V * (cps * st * sph + sps * cph)
    h_d = -V * cps * ct
    v_d = (T * ce * cn - D) / m + g * cps * ct
    r_w = (T * ce * sn - Q) / (m * V) - g * sps * ct / V
    q_w = (T * se + L) / (m * V) - g * st / V
    psi_d = (-p_w * st * cps + q_w * sps * st + r_w * ct) / ct
    th_d = q_w * cps + p_w * sps
    phi_d = (p_w * cps - q_w * sps) / ct
    return x_d, y_d, h_d, v_d, psi_d, th_d, phi_d, -beta + 0.0 * m


@register_jitable
def state_derivatives(x: Vector[NumericT], u: Vector[NumericT], p: FlightParams) -> tuple[NumericT, ...]:
    """Set 1 (2.16) on the 8-slot state: ``x`` = :data:`STATE`, ``u`` = :data:`CONTROL`; 8-tuple."""
    T, D, L, Q, eps, beta, _, _ = aero_forces(x[2], x[3], u[0], u[1], p)
    return rhs_set1(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], u[2], T, D, L, Q, eps, p.thrust_sideslip_rad,
                    beta, p.g)


@register_jitable
def state_derivatives_set2(x: Vector[NumericT], u: Vector[NumericT], p: FlightParams) -> tuple[NumericT, ...]:
    """Set 2 (A.5)-(A.8), (A.13): ``x`` = :data:`STATE_SET2`, ``u`` = :data:`CONTROL_SET2`; 8-tuple."""
    T, D, L, Q, eps, beta, _, _ = aero_forces(x[2], x[3], u[0], u[1], p)
    return rhs_set2(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], u[2], T, D, L, Q, eps, p.thrust_sideslip_rad,
                    beta, p.g)


@register_jitable
def air_velocity(x: Vector[NumericT], chi0: float) -> tuple[NumericT, NumericT, NumericT]:
    """Set 1 (8 slots): euler's air velocity."""
    return _euler.air_velocity(x, chi0)


@register_jitable
def wind_terms(x: Vector[NumericT], w: Any, wdot: Any, chi0: float) -> tuple[NumericT, ...]:
    """Set 1 (8 slots): euler's wind terms, 0 for the unused slot 6; 8-tuple."""
    d = _euler.wind_terms((x[0], x[1], x[2], x[3], x[4], x[5], x[7]), w, wdot, chi0)
    return d[0], d[1], d[2], d[3], d[4], d[5], 0.0 * x[6], d[6]


@register_jitable
def air_velocity_set2(x: Vector[NumericT], chi0: float) -> tuple[NumericT, NumericT, NumericT]:
    """Set 2: the air velocity (first row of C_w<-ref = C_w<-v C_v<-ref, times V) [m/s], NED."""
    cps, sps = np.cos(x[4]), np.sin(x[4])
    ct, st = np.cos(x[5]), np.sin(x[5])
    cph, sph = np.cos(x[6]), np.sin(x[6])
    return (x[3] * (cps * st * cph - sps * sph), x[3] * (cps * st * sph + sps * cph),
            x[3] * cps * ct)


@register_jitable
def wind_terms_set2(x: Vector[NumericT], w: Any, wdot: Any, chi0: float) -> tuple[NumericT, ...]:
    """Set 2: W to the position rates; -Wdot on the wind axes (V', and the q_w, r_w it implies through
    (A.5)-(A.8) with p_w = 0), its components in the vertical frame v being (a_d, a_e, -a_n); 8-tuple."""
    c = dcm_wind_from_vertical_rpy(x[4], x[5], x[6])  # C_w<-v
    dv, q_w, r_w = wind_axis_terms(c, x[3], -wdot[2], -wdot[1], wdot[0])
    cps, sps = np.cos(x[4]), np.sin(x[4])
    ct, st = np.cos(x[5]), np.sin(x[5])
    return (w[0], w[1], -w[2], dv, (q_w * sps * st + r_w * ct) / ct, q_w * cps, -q_w * sps / ct,
            0.0 * x[7])


wind_terms_at = composed(air_velocity, wind_terms)
wind_terms_at_set2 = composed(air_velocity_set2, wind_terms_set2)


def velocity_ned_set2(x: NumericT, y: NumericT, h: NumericT, V: NumericT, psi: NumericT, theta: NumericT,
        phi: NumericT, m: NumericT) -> tuple[NumericT, NumericT, NumericT]:
    return (V * (np.cos(psi) * np.sin(theta) * np.cos(phi) - np.sin(psi) * np.sin(phi)),
            V * (np.cos(psi) * np.sin(theta) * np.sin(phi) + np.sin(psi) * np.cos(phi)),
            V * np.cos(psi) * np.cos(theta))


def dcm_set2(x: NumericT, y: NumericT, h: NumericT, V: NumericT, psi: NumericT, theta: NumericT, phi: NumericT,
        m: NumericT, p_w: NumericT) -> tuple[NumericT, ...]:
    c = dcm_wind_from_vertical_rpy(psi, theta, phi)
    r = DCM_REF_FROM_VERTICAL.T
    return tuple(sum(c[3 * i + k] * r[k, j] for k in range(3)) for i in range(3) for j in range(3))


def set2_from_set1(chi: NumericT, gamma: NumericT, mu: NumericT) -> tuple[NumericT, NumericT, NumericT]:
    """Set-2 roll-pitch-yaw (psi, theta, phi) from set 1: the switch 1 -> 2 through the DCM (thesis A.16-A.18,
    ``C_w<-v = R3(psi) R2(theta) R1(phi)``, A.4); floats, arrays or CasADi symbols (the simulator switches with
    :func:`allattitude.rotation.vertical.set2_rpy_from_set1`)."""
    c = dcm_times(dcm_wind_from_ref_euler(chi, gamma, mu), DCM_REF_FROM_VERTICAL)
    return np.arctan2(-c[3], c[0]), np.arcsin(np.clip(c[6], -1.0, 1.0)), np.arctan2(-c[7], c[8])


def set1_from_set2(psi: NumericT, theta: NumericT, phi: NumericT) -> tuple[NumericT, NumericT, NumericT]:
    """Set-1 (chi, gamma, mu) from set-2 roll-pitch-yaw angles: the switch 2 -> 1 (thesis A.19-A.21)."""
    return euler321_from_dcm(dcm_times(dcm_wind_from_vertical_rpy(psi, theta, phi), DCM_REF_FROM_VERTICAL.T))


class TwoSystemRpyFormulation(Formulation):
    name = "two_system_rpy"
    state_names = STATE_NAMES
    control = "bank"
    singular_set = "set 1: cos(gamma) = 0; set 2: cos(theta) = 0 (wings-level horizontal)"

    @classmethod
    def option_defaults(cls) -> dict[str, Any]:
        return {"switch_to_set2_deg": SWITCH_TO_SET2_DEG, "switch_to_set1_deg": SWITCH_TO_SET1_DEG}

    def __init__(self, **options: Any) -> None:
        super().__init__(**options)
        a2, a1 = float(self.options["switch_to_set2_deg"]), float(self.options["switch_to_set1_deg"])
        if not 0.0 < a1 < a2 < 90.0:
            raise InputError(f"switch angles: need 0 < switch_to_set1_deg ({a1}) < switch_to_set2_deg ({a2}) < 90")
        self.sin2, self.sin1 = np.sin(np.radians(a2)), np.sin(np.radians(a1))

    def initial(self, initial: Any, mass_kg: float, env: Env, t0: float) -> tuple[np.ndarray, Mode]:
        x, y, h, v = initial_position(initial)
        chi, gamma, _ = initial_angles(initial)
        if abs(np.sin(gamma)) < self.sin2:
            return np.array([x, y, h, v, chi, gamma, 0.0, mass_kg]), Mode()
        psi, theta, phi = (float(a) for a in set2_rpy_from_set1(chi, gamma, env.bank_star(t0)))
        return np.array([x, y, h, v, psi, theta, phi, mass_kg]), Mode(set_index=2)

    def deriv(self, s: float, y: np.ndarray, mode: Mode, env: Env) -> np.ndarray:
        T, D, L, Q, eps, beta, *_ = env.forces(s, y[2], y[3])
        nu = env.thrust_sideslip_rad
        if mode.set_index == 1:
            return self.with_wind(s, y, mode, env, rhs_set1(y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7],
                                                            self.bank(s, mode, env), T, D, L, Q, eps, nu, beta,
                                                            env.g))
        return self.with_wind(s, y, mode, env, rhs_set2(y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7],
                                                        0.0, T, D, L, Q, eps, nu, beta, env.g))

    def speed_altitude(self, y: np.ndarray, mode: Mode) -> tuple[float, float]:
        return float(y[2]), float(y[3])

    def standard(self, s: float, y: np.ndarray, mode: Mode, env: Env) -> StandardState:
        if mode.set_index == 1:
            mu = self.bank(s, mode, env)
            return StandardState(float(y[0]), float(y[1]), float(y[2]), float(y[3]), float(y[4]), float(y[5]), mu,
                                 quat_tuple(y[4], y[5], mu), float(y[7]))
        chi, gamma, mu = (float(a) for a in set1_from_set2_rpy(y[4], y[5], y[6]))
        q = quat_floats(quat_from_set2_rpy(y[4], y[5], y[6]))
        return StandardState(float(y[0]), float(y[1]), float(y[2]), float(y[3]), chi, gamma, mu, q, float(y[7]))

    def standard_arrays(self, s: np.ndarray, Y: np.ndarray, mode: Mode, env: Env) -> dict[str, np.ndarray]:
        if mode.set_index == 1:
            mu = np.asarray(env.controls.bank_rad(s), dtype=float) + mode.bank_offset_rad
            chi, gamma = Y[:, 4], Y[:, 5]
            q = quat_rows(chi, gamma, mu)
        else:
            chi, gamma, mu = (np.asarray(a, dtype=float) for a in set1_from_set2_rpy(Y[:, 4], Y[:, 5], Y[:, 6]))
            q = np.asarray(quat_from_set2_rpy(Y[:, 4], Y[:, 5], Y[:, 6]), dtype=float).reshape(-1, 4)
        return {"x_m": Y[:, 0], "y_m": Y[:, 1], "h_m": Y[:, 2], "speed_mps": Y[:, 3], "heading_rad": chi,
                "flight_path_rad": gamma, "bank_rad": mu + 0.0 * chi, "quat": q, "mass_kg": Y[:, 7]}

    def events(self, mode: Mode) -> list[EventSpec]:
        # the rules are method 2's (:mod:`.two_system`): the same slots hold gamma / theta
        if mode.set_index == 1:
            return [EventSpec("set_switch", lambda s, y, m, e: float(guard_to_set2(y, self.sin2)), "switch",
                              lambda s, y, m, e: f"|flight_path| = {self.options['switch_to_set2_deg']:g} deg: "
                                                 "set 1 -> set 2"),
                    EventSpec("singularity", lambda s, y, m, e: float(guard_singular(y)), "fail",
                              lambda s, y, m, e: f"set 1 reached cos(flight_path) = {SINGULAR_COS_TOL:g}")]
        return [EventSpec("set_switch", lambda s, y, m, e: float(guard_to_set1(y, self.sin1)), "switch",
                          lambda s, y, m, e: f"|flight_path| = {self.options['switch_to_set1_deg']:g} deg: "
                                             "set 2 -> set 1"),
                EventSpec("singularity", lambda s, y, m, e: float(guard_singular(y)), "fail",
                          lambda s, y, m, e: f"set 2 reached cos(theta) = {SINGULAR_COS_TOL:g}")]

    def handle(self, kind: str, s: float, y: np.ndarray, mode: Mode, env: Env
               ) -> tuple[np.ndarray, Mode, str, str | None]:
        y = y.copy()
        if mode.set_index == 1:
            mu = self.bank(s, mode, env)
            psi, theta, phi = (float(a) for a in set2_rpy_from_set1(y[4], y[5], mu))
            y[4], y[5], y[6] = psi, theta, phi
            return y, mode.with_(set_index=2), (f"psi = {np.degrees(psi):.6g} deg, theta = {np.degrees(theta):.6g} "
                                                f"deg, phi = {np.degrees(phi):.6g} deg; p_w = 0 while in set 2"), None
        chi, gamma, mu = (float(a) for a in set1_from_set2_rpy(y[4], y[5], y[6]))
        y[4], y[5], y[6] = chi, gamma, 0.0
        diff = float(wrap_pi(mu - env.bank_star(s)))
        k = round(diff / np.pi)
        offset = float(wrap_pi(k * np.pi))
        residual = float(wrap_pi(diff - k * np.pi))
        flips = (k % 2) != (round(float(wrap_pi(mode.bank_offset_rad)) / np.pi) % 2)
        mode = mode.with_(set_index=1, bank_offset_rad=offset, crossings=mode.crossings + (1 if flips else 0))
        return y, mode, (f"chi = {np.degrees(chi):.6g} deg, gamma = {np.degrees(gamma):.6g} deg, mu = "
                         f"{np.degrees(mu):.6g} deg; dummy-control offset {np.degrees(offset):.0f} deg, "
                         f"bank mismatch {np.degrees(residual):.3g} deg"), None

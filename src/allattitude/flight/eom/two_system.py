"""``two_system`` / ``two_system_phi`` - yaw-pitch-roll two-system method (thesis III.2, eqs. 3.8-3.34).

Set 1  : the usual equations (2.16) in the horizon frame, state
         x_m, y_m, h_m, speed_mps, heading chi, flight path gamma, mass_kg.
Set 2  : (3.15) in the vertical frame v (i_h = -k_v, j_h = j_v, k_h = i_v), yaw-pitch-roll
         angles psi, theta, phi; same state slots: x, y, h, V, psi, theta, m.
Switch : to set 2 when |gamma| reaches ``switch_to_set2_deg`` (60), back to set 1 when
         |gamma| falls to ``switch_to_set1_deg`` (45) (events ``set_switch``; the
         angles are converted through the DCM, equivalent to 3.28-3.33).
Singular: set 1 at cos(gamma) = 0, set 2 at cos(theta) = 0, i.e. cos(gamma) cos(chi) = +/-1
         (level flight heading north or south: the thesis's "chi = 0, gamma = 0" and
         "chi = 180 deg, gamma = 0"); the switching keeps each set away from its own.

``two_system`` (thesis method 2): the control is the set-1 bank mu throughout; in set 2
phi is computed from mu, psi, theta by the updating formula (3.34) at every evaluation.
mu is undefined at the vertical and (3.34) is 0/0 there; worse, with the old mu the
pull reverses exactly at the vertical, which becomes an attracting sliding line (the
path sticks to gamma = 90 deg). So the integration stops at the vertical (thesis:
"the integration has to be stopped at the vertical position where mu is changed"):
event ``vertical_crossing`` when the horizontal velocity along its direction at the
switch to set 2 falls to ``vertical_cos_tol`` (1e-6) V. There, if the path is within
``cross_max_miss_deg`` (1 deg) of the vertical, the dummy-control offset flips by
180 deg (mu = mu* +/- 180 deg, Fig. 12) and the horizontal velocity is reversed,
(psi, theta) -> (-psi, -theta), a direction jump of 2e-6 rad stated in the event;
a wider pass (e.g. a steep wingover) is recorded as ``vertical_pass`` without a flip.

``two_system_phi`` (thesis method 4): in set 2 the control is phi itself:
phi(t) = phi_switch + mu*(t) - mu*(t_switch) (phi follows the increments of the bank
schedule from its value at the switch), or ``phi_schedule(t)`` if that option is a
callable. Because phi is regular at the vertical this flies rolls at the vertical
(fourth-class trajectories). At the switch back the bank offset is re-established so
that mu stays continuous.

Set-2 equations (3.15), with the (3.13) slip fixed (T sin(eps), not T sin(nu)):
    x' = V sin(theta)    y' = V cos(theta) sin(psi)    h' = -V cos(theta) cos(psi)
    m V'         = T cos(eps) cos(nu) - D + m g cos(theta) cos(psi)
    m V psi'     = [(T cos(eps) sin(nu) - Q) cos(phi) + (T sin(eps) + L) sin(phi) - m g sin(psi)] / cos(theta)
    m V theta'   = (T sin(eps) + L) cos(phi) - (T cos(eps) sin(nu) - Q) sin(phi) - m g sin(theta) cos(psi)
    m'           = -beta
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np
from numba.extending import register_jitable

from ..._typing import Condition, NumericT, Vector
from ...integrate.select import both, where
from ..model.forces import FlightParams, aero_forces
from ._layout import CL, H_M, MASS, THROTTLE, V, X_M, Y_M, Layout
from ...errors import InputError, SingularityError
from ...rotation.vertical import quat_from_set2_ypr, set1_from_set2_ypr, set2_ypr_from_set1
from . import euler as _euler
from ._base import (Env, EventSpec, Formulation, Mode, StandardState, initial_angles, initial_position, quat_floats,
                    quat_rows, quat_tuple)
from ._physics import (DCM_REF_FROM_VERTICAL, dcm_times, dcm_wind_from_ref_euler, dcm_wind_from_vertical_ypr,
                       euler321_from_dcm, wrap_pi)
from .inertial import APPROACH_LOOKAHEAD, memory_fields
from .wind import composed, path_angle_terms

# -- the hybrid rules, written once (the Python driver, the compiled kernel and the shooting graph
#    call these; numpy functions and :mod:`allattitude.integrate.select` only) ---------------------
#: Default switch angles (options ``switch_to_set2_deg`` / ``switch_to_set1_deg``; also two_system_rpy's).
SWITCH_TO_SET2_DEG = 60.0
SWITCH_TO_SET1_DEG = 45.0
#: A vertical pass farther than this from the vertical flips nothing (option ``cross_max_miss_deg``).
CROSS_MAX_MISS_DEG = 1.0
#: Each set's own singularity event: cos(flight path) in set 1, cos(theta) in set 2, reaches this.
SINGULAR_COS_TOL = 1e-3
#: Method 2's step toward the vertical aims at this fraction of the predicted distance.
APPROACH_STEP_FRACTION = 0.7


@register_jitable
def guard_to_set2(x: Vector[NumericT], sin2: float) -> NumericT:
    """Set 1 -> 2 switch guard (> 0 until |gamma| reaches the switch angle, ``sin2`` its sine)."""
    return sin2 - np.fabs(np.sin(x[5]))  # type: ignore[return-value]  # see NumericT


@register_jitable
def guard_to_set1(x: Vector[NumericT], sin1: float) -> NumericT:
    """Set 2 -> 1 switch guard (> 0 until |gamma| = |asin(cos psi cos theta)| falls to the switch angle)."""
    return np.fabs(np.cos(x[4]) * np.cos(x[5])) - sin1


@register_jitable
def guard_singular(x: Vector[NumericT]) -> NumericT:
    """The set's own singularity (both sets: cos of slot 5, gamma or theta, falls to :data:`SINGULAR_COS_TOL`)."""
    return np.cos(x[5]) - SINGULAR_COS_TOL  # type: ignore[return-value]  # see NumericT


@register_jitable
def along_approach(x: Vector[NumericT], approach_n: NumericT, approach_e: NumericT) -> NumericT:
    """Set 2: the horizontal velocity (fraction of V) along the approach direction (method 2's crossing guard
    is this minus ``vertical_cos_tol``)."""
    return np.sin(x[5]) * approach_n + np.cos(x[5]) * np.sin(x[4]) * approach_e


@register_jitable
def past_vertical(x: Vector[NumericT], approach_n: NumericT, approach_e: NumericT, cos_miss: float) -> Condition:
    """Set 2: past the vertical (horizontal velocity against the approach direction, |gamma| within the
    miss angle of 90 deg, ``cos_miss`` its cosine)."""
    return both(along_approach(x, approach_n, approach_e) < 0.0, np.fabs(np.cos(x[4]) * np.cos(x[5])) >= cos_miss)


def set2_from_set1(chi: NumericT, gamma: NumericT, mu: NumericT) -> tuple[NumericT, NumericT, NumericT]:
    """Set-2 yaw-pitch-roll (psi, theta, phi) from set 1 (chi, gamma, mu): the switch 1 -> 2, through the
    DCM ``C_w<-v = C_w<-h C_h<-v`` (equivalent to thesis eqs. 3.28-3.30); floats, arrays or CasADi
    symbols.  The simulator switches with :func:`allattitude.rotation.vertical.set2_ypr_from_set1`
    (quaternions, the array API); ``tests/optimize/test_hybrid.py`` holds the two together."""
    return euler321_from_dcm(dcm_times(dcm_wind_from_ref_euler(chi, gamma, mu), DCM_REF_FROM_VERTICAL))


def set1_from_set2(psi: NumericT, theta: NumericT, phi: NumericT) -> tuple[NumericT, NumericT, NumericT]:
    """Set-1 (chi, gamma, mu) from set-2 yaw-pitch-roll angles: the switch 2 -> 1 (thesis eqs. 3.31-3.33)."""
    return euler321_from_dcm(dcm_times(dcm_wind_from_vertical_ypr(psi, theta, phi), DCM_REF_FROM_VERTICAL.T))


@register_jitable
def vertical_flip(psi: NumericT, theta: NumericT, offset: NumericT) -> tuple[NumericT, NumericT, NumericT]:
    """Method 2's jump at the vertical: the horizontal velocity reflected through it, (psi, theta) ->
    (-psi, -theta), and the bank offset mu - mu* grown by 180 deg (unwrapped: each runtime wraps it)."""
    return -psi, -theta, offset + np.pi


@register_jitable
def approach_step(f_k: NumericT, f_prev: NumericT, h: NumericT, h_prev: NumericT) -> NumericT:
    """Method 2, set 2: the step toward the vertical (``f`` = :func:`along_approach` now and one step earlier,
    ``h_prev`` the step between): where the last change, extrapolated over ``APPROACH_LOOKAHEAD`` steps, reaches
    the vertical, :data:`APPROACH_STEP_FRACTION` of the predicted distance; else ``h``.  The caller takes it
    where it is in (0, h)."""
    df = f_k - f_prev
    acts = both(df < 0.0, f_k + APPROACH_LOOKAHEAD * df * (h / h_prev) <= 0.0)
    return where(acts, APPROACH_STEP_FRACTION * f_k / where(acts, -df, 1.0) * h_prev, h)


#: Set 1 is the euler formulation (state, control and derivatives).
STATE = _euler.STATE
CONTROL = _euler.CONTROL
state_derivatives = _euler.state_derivatives
#: Set 2 (3.15): yaw-pitch-roll angles of the wind axes relative to the vertical frame v.
STATE_SET2 = Layout.of(X_M, Y_M, H_M, V,
                       ("yaw2_rad", "rad", "set-2 yaw psi (wind axes relative to the vertical frame v)"),
                       ("pitch2_rad", "rad", "set-2 pitch theta"), MASS)
CONTROL_SET2 = Layout.of(CL, THROTTLE, ("roll2_rad", "rad", "set-2 roll phi (method 2: from mu by eq. 3.34; "
                                        "method 4: phi(t))"))
#: The driver's slot names (the angle slots change meaning with the set).
STATE_NAMES = ("x_m", "y_m", "h_m", "speed_mps", "angle1_rad", "angle2_rad", "mass_kg")

rhs_set1 = _euler.rhs
air_velocity = _euler.air_velocity
wind_terms = _euler.wind_terms
wind_terms_at = _euler.wind_terms_at


@register_jitable
def rhs_set2(x: NumericT, y: NumericT, h: NumericT, V: NumericT, psi: NumericT, theta: NumericT, m: NumericT,
        phi: NumericT, T: NumericT, D: NumericT, L: NumericT, Q: NumericT, eps: NumericT, nu: float, beta: NumericT,
        g: float) -> tuple[NumericT, ...]:
    """Raw RHS of (3.15) (7-tuple); numpy functions only (CasADi-safe)."""
    cps, sps = np.cos(psi), np.sin(psi)
    ct, st = np.cos(theta), np.sin(theta)
    cph, sph = np.cos(phi), np.sin(phi)
    ce, se = np.cos(eps), np.sin(eps)
    cn, sn = np.cos(nu), np.sin(nu)
    x_d = V * st
    y_d = V * ct * sps
    h_d = -V * ct * cps
    v_d = (T * ce * cn - D) / m + g * ct * cps
    psi_d = ((T * ce * sn - Q) * cph + (T * se + L) * sph - m * g * sps) / (m * V * ct)
    th_d = ((T * se + L) * cph - (T * ce * sn - Q) * sph) / (m * V) - g * st * cps / V
    return x_d, y_d, h_d, v_d, psi_d, th_d, -beta + 0.0 * m


@register_jitable
def state_derivatives_set2(x: Vector[NumericT], u: Vector[NumericT], p: FlightParams) -> tuple[NumericT, ...]:
    """dx/dt of set 2 (3.15): ``x`` = :data:`STATE_SET2`, ``u`` = :data:`CONTROL_SET2`; 7-tuple."""
    T, D, L, Q, eps, beta, _, _ = aero_forces(x[2], x[3], u[0], u[1], p)
    return rhs_set2(x[0], x[1], x[2], x[3], x[4], x[5], x[6], u[2], T, D, L, Q, eps, p.thrust_sideslip_rad,
                    beta, p.g)


@register_jitable
def air_velocity_set2(x: Vector[NumericT], chi0: float) -> tuple[NumericT, NumericT, NumericT]:
    """Set 2: the air velocity (V sin theta, V cos theta sin psi, V cos theta cos psi) [m/s], NED."""
    return (x[3] * np.sin(x[5]), x[3] * np.cos(x[5]) * np.sin(x[4]),
            x[3] * np.cos(x[5]) * np.cos(x[4]))


@register_jitable
def wind_terms_set2(x: Vector[NumericT], w: Any, wdot: Any, chi0: float) -> tuple[NumericT, ...]:
    """Set 2: W to the position rates, -Wdot on (V, psi, theta) -- set 1's projection in the vertical frame v,
    whose components of a NED vector a are (a_d, a_e, -a_n) (C_v<-ref, eq. 3.9); 7-tuple."""
    dv, a_psi, dtheta = path_angle_terms(x[3], x[4], x[5], -wdot[2], -wdot[1], wdot[0])
    return w[0], w[1], -w[2], dv, a_psi / (x[3] * np.cos(x[5])), dtheta, 0.0 * x[6]


wind_terms_at_set2 = composed(air_velocity_set2, wind_terms_set2)


@register_jitable
def phi_from_mu(mu: NumericT, psi: NumericT, theta: NumericT) -> NumericT:
    """Updating formula (3.34): set-2 roll phi from the set-1 bank mu and set-2 psi, theta."""
    sm, cm = np.sin(mu), np.cos(mu)
    return np.arctan2(sm * np.cos(psi) * np.sin(theta) + cm * np.sin(psi),
                      cm * np.cos(psi) * np.sin(theta) - sm * np.sin(psi))


def velocity_ned_set2(x: NumericT, y: NumericT, h: NumericT, V: NumericT, psi: NumericT, theta: NumericT,
        m: NumericT) -> tuple[NumericT, NumericT, NumericT]:
    return V * np.sin(theta), V * np.cos(theta) * np.sin(psi), V * np.cos(theta) * np.cos(psi)


def dcm_set2(x: NumericT, y: NumericT, h: NumericT, V: NumericT, psi: NumericT, theta: NumericT, m: NumericT,
        phi: NumericT) -> tuple[NumericT, ...]:
    """``C_wind<-ref = C_wind<-v C_v<-ref`` (row-major 9-tuple; numpy/CasADi)."""
    c = dcm_wind_from_vertical_ypr(psi, theta, phi)
    r = DCM_REF_FROM_VERTICAL.T  # C_v<-ref
    return tuple(sum(c[3 * i + k] * r[k, j] for k in range(3)) for i in range(3) for j in range(3))


def _approach(chi: float) -> tuple[float, float]:
    return float(np.cos(chi)), float(np.sin(chi))


def _sin_gamma_set2(y: np.ndarray) -> float:
    return float(-np.cos(y[4]) * np.cos(y[5]))


class TwoSystemFormulation(Formulation):
    name = "two_system"
    state_names = STATE_NAMES
    control = "bank"
    singular_set = "set 1: cos(gamma) = 0; set 2: cos(theta) = 0 (level, heading N/S); 3.34 at the vertical"
    method = 2

    @classmethod
    def option_defaults(cls) -> dict[str, Any]:
        return {"switch_to_set2_deg": SWITCH_TO_SET2_DEG, "switch_to_set1_deg": SWITCH_TO_SET1_DEG,
                "cross_max_miss_deg": CROSS_MAX_MISS_DEG,
                "vertical_cos_tol": 1e-6, "phi_schedule": None}

    def __init__(self, **options: Any) -> None:
        super().__init__(**options)
        a2, a1 = float(self.options["switch_to_set2_deg"]), float(self.options["switch_to_set1_deg"])
        if not 0.0 < a1 < a2 < 90.0:
            raise InputError(f"switch angles: need 0 < switch_to_set1_deg ({a1}) < switch_to_set2_deg ({a2}) < 90")
        self.sin2, self.sin1 = np.sin(np.radians(a2)), np.sin(np.radians(a1))
        if self.options["phi_schedule"] is not None and not callable(self.options["phi_schedule"]):
            raise InputError("phi_schedule: must be a callable phi(t) [rad] or None")

    # -- step reduction toward the vertical (method 2, set 2; thesis III.1.2 idea) -------------
    def _frac(self, y: np.ndarray, mode: Mode) -> float:
        return float(along_approach(y, mode.approach_n, mode.approach_e))

    def propose_step(self, s: float, y: np.ndarray, mode: Mode, env: Env, h: float) -> tuple[float, Mode]:
        # mode.memo_prev: (fraction one step earlier, the step between); mode.memo_value: at the last step
        if self.method != 2 or mode.set_index != 2 or mode.memo_prev is None:
            return h, mode
        f_prev, h_prev = mode.memo_prev
        h_new = float(approach_step(self._frac(y, mode), f_prev, h, h_prev))
        return (h_new if 0.0 < h_new < h else h), mode  # a step never jumps across the vertical

    def after_accept(self, s: float, y: np.ndarray, mode: Mode, env: Env, h: float
                     ) -> tuple[str | None, Mode]:
        if self.method == 2 and mode.set_index == 2:
            return None, mode.with_(**memory_fields(mode, self._frac(y, mode), h))
        return None, mode.with_(memo_prev=None, memo_value=None)

    # -- set-2 bank ---------------------------------------------------------------------------
    def phi(self, t: float, y: np.ndarray, mode: Mode, env: Env) -> float:
        if self.method == 2:
            return float(phi_from_mu(self.bank(t, mode, env), y[4], y[5]))
        sched: Callable[[float], float] | None = self.options["phi_schedule"]
        if sched is not None:
            return float(sched(t))
        return mode.phi_ref_rad + env.bank_star(t) - mode.mu_star_ref_rad

    # -- interface ----------------------------------------------------------------------------
    def initial(self, initial: Any, mass_kg: float, env: Env, t0: float) -> tuple[np.ndarray, Mode]:
        x, y, h, v = initial_position(initial)
        chi, gamma, _ = initial_angles(initial)
        mu = env.bank_star(t0)
        if abs(np.sin(gamma)) < self.sin2:
            return np.array([x, y, h, v, chi, gamma, mass_kg]), Mode()
        if self.method == 2 and abs(np.cos(gamma)) <= 1e-6:
            raise SingularityError("formulation 'two_system' (method 2) cannot start at the vertical: the bank mu "
                                   "and the updating formula (3.34) are undefined there; use 'two_system_phi' or "
                                   "'two_system_rpy' (set-2 start) or 'quaternion'")
        psi, theta, phi = (float(a) for a in set2_ypr_from_set1(chi, gamma, mu))
        un, ue = _approach(chi)
        return (np.array([x, y, h, v, psi, theta, mass_kg]),
                Mode(set_index=2, phi_ref_rad=phi, mu_star_ref_rad=mu, approach_n=un, approach_e=ue))

    def deriv(self, s: float, y: np.ndarray, mode: Mode, env: Env) -> np.ndarray:
        T, D, L, Q, eps, beta, *_ = env.forces(s, y[2], y[3])
        nu = env.thrust_sideslip_rad
        if mode.set_index == 1:
            return self.with_wind(s, y, mode, env, rhs_set1(y[0], y[1], y[2], y[3], y[4], y[5], y[6],
                                                            self.bank(s, mode, env), T, D, L, Q, eps, nu, beta, env.g))
        return self.with_wind(s, y, mode, env, rhs_set2(y[0], y[1], y[2], y[3], y[4], y[5], y[6],
                                                        self.phi(s, y, mode, env), T, D, L, Q, eps, nu, beta, env.g))

    def speed_altitude(self, y: np.ndarray, mode: Mode) -> tuple[float, float]:
        return float(y[2]), float(y[3])

    def standard(self, s: float, y: np.ndarray, mode: Mode, env: Env) -> StandardState:
        if mode.set_index == 1:
            mu = self.bank(s, mode, env)
            return StandardState(float(y[0]), float(y[1]), float(y[2]), float(y[3]), float(y[4]), float(y[5]), mu,
                                 quat_tuple(y[4], y[5], mu), float(y[6]))
        phi = self.phi(s, y, mode, env)
        chi, gamma, mu = (float(a) for a in set1_from_set2_ypr(y[4], y[5], phi))
        q = quat_floats(quat_from_set2_ypr(y[4], y[5], phi))
        return StandardState(float(y[0]), float(y[1]), float(y[2]), float(y[3]), chi, gamma, mu, q, float(y[6]))

    def standard_arrays(self, s: np.ndarray, Y: np.ndarray, mode: Mode, env: Env) -> dict[str, np.ndarray]:
        mu_star = np.asarray(env.controls.bank_rad(s), dtype=float)
        if mode.set_index == 1:
            mu = mu_star + mode.bank_offset_rad
            chi, gamma, q = Y[:, 4], Y[:, 5], quat_rows(Y[:, 4], Y[:, 5], mu)
        else:
            if self.method == 2:
                phi = np.asarray(phi_from_mu(mu_star + mode.bank_offset_rad, Y[:, 4], Y[:, 5]), dtype=float)
            elif self.options["phi_schedule"] is not None:
                phi = np.array([float(self.options["phi_schedule"](float(t))) for t in s])
            else:
                phi = mode.phi_ref_rad + mu_star - mode.mu_star_ref_rad
            chi, gamma, mu = (np.asarray(a, dtype=float) for a in set1_from_set2_ypr(Y[:, 4], Y[:, 5], phi))
            q = np.asarray(quat_from_set2_ypr(Y[:, 4], Y[:, 5], phi), dtype=float).reshape(-1, 4)
        return {"x_m": Y[:, 0], "y_m": Y[:, 1], "h_m": Y[:, 2], "speed_mps": Y[:, 3], "heading_rad": chi,
                "flight_path_rad": gamma, "bank_rad": mu + 0.0 * chi, "quat": q, "mass_kg": Y[:, 6]}

    def events(self, mode: Mode) -> list[EventSpec]:
        if mode.set_index == 1:
            out = [EventSpec("set_switch", lambda s, y, m, e: float(guard_to_set2(y, self.sin2)), "switch",
                             lambda s, y, m, e: f"|flight_path| = {self.options['switch_to_set2_deg']:g} deg: "
                                                "set 1 -> set 2")]
            out.append(EventSpec("singularity", lambda s, y, m, e: float(guard_singular(y)), "fail",
                                 lambda s, y, m, e: f"set 1 reached cos(flight_path) = {SINGULAR_COS_TOL:g}"))
            return out
        out = [EventSpec("set_switch", lambda s, y, m, e: float(guard_to_set1(y, self.sin1)), "switch",
                         lambda s, y, m, e: f"|flight_path| = {self.options['switch_to_set1_deg']:g} deg: "
                                            "set 2 -> set 1"),
               EventSpec("singularity", lambda s, y, m, e: float(guard_singular(y)), "fail",
                         lambda s, y, m, e: f"set 2 reached cos(theta) = {SINGULAR_COS_TOL:g}")]
        if self.method == 2:
            tol = float(self.options["vertical_cos_tol"])
            out.append(EventSpec("vertical_crossing",
                                 lambda s, y, m, e: float(along_approach(y, m.approach_n, m.approach_e)) - tol, "cross",
                                 lambda s, y, m, e: f"horizontal velocity along the approach direction = {tol:g} V"))
        return out

    def handle(self, kind: str, s: float, y: np.ndarray, mode: Mode, env: Env
               ) -> tuple[np.ndarray, Mode, str, str | None]:
        y = y.copy()
        mode = mode.with_(memo_prev=None, memo_value=None)
        if kind == "vertical_crossing":
            miss = float(np.degrees(np.arccos(min(1.0, abs(_sin_gamma_set2(y))))))
            if miss > float(self.options["cross_max_miss_deg"]):
                mode = mode.with_(approach_n=-mode.approach_n, approach_e=-mode.approach_e)
                return y, mode, f"passed {miss:.3g} deg from the vertical: no bank flip", "vertical_pass"
            # reflect the horizontal velocity through the vertical (psi, theta) -> (-psi, -theta) and flip mu
            y[4], y[5], offset = vertical_flip(y[4], y[5], mode.bank_offset_rad)
            mode = mode.with_(bank_offset_rad=float(wrap_pi(offset)),
                              crossings=mode.crossings + 1, approach_n=-mode.approach_n, approach_e=-mode.approach_e)
            return y, mode, (f"{miss:.3g} deg from the vertical: bank flipped by 180 deg (mu = mu* + offset), "
                             f"horizontal velocity reversed (direction jump {2 * np.radians(miss):.3g} rad)"), None
        if mode.set_index == 1:
            mu = self.bank(s, mode, env)
            psi, theta, phi = (float(a) for a in set2_ypr_from_set1(y[4], y[5], mu))
            un, ue = _approach(y[4])
            y[4], y[5] = psi, theta
            mode = mode.with_(set_index=2, phi_ref_rad=phi, mu_star_ref_rad=env.bank_star(s), approach_n=un,
                              approach_e=ue)
            return y, mode, f"psi = {np.degrees(psi):.6g} deg, theta = {np.degrees(theta):.6g} deg, " \
                            f"phi = {np.degrees(phi):.6g} deg", None
        phi = self.phi(s, y, mode, env)
        chi, gamma, mu = (float(a) for a in set1_from_set2_ypr(y[4], y[5], phi))
        y[4], y[5] = chi, gamma
        if self.method == 2:
            mismatch = float(wrap_pi(mu - self.bank(s, mode, env)))
            detail = f"bank consistency |mu(set 2) - mu| = {abs(mismatch):.3g} rad"
            mode = mode.with_(set_index=1)
        else:
            offset = float(wrap_pi(mu - env.bank_star(s)))
            detail = f"bank offset mu - mu* = {np.degrees(offset):.6g} deg"
            mode = mode.with_(set_index=1, bank_offset_rad=offset)
        return y, mode, f"chi = {np.degrees(chi):.6g} deg, gamma = {np.degrees(gamma):.6g} deg; {detail}", None


class TwoSystemPhiFormulation(TwoSystemFormulation):
    name = "two_system_phi"
    method = 4
    singular_set = "set 1: cos(gamma) = 0; set 2: cos(theta) = 0 (level, heading N/S)"

    @classmethod
    def option_defaults(cls) -> dict[str, Any]:
        d = dict(super().option_defaults())
        d.pop("cross_max_miss_deg")
        d.pop("vertical_cos_tol")
        return d

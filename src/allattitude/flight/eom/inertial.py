"""``inertial`` - the inertial-acceleration method (thesis section III.1, eqs. 3.3-3.7).

State   : x_m, y_m, h_m, x' (vn), y' (ve), h' (climb rate), mass_kg
Controls: lift coefficient, throttle, bank mu (``controls.bank_rad`` = dummy control mu*, Fig. 12)
Singular: x' = y' = 0 (vertical flight): sin/cos(chi) = y'/sqrt(x'^2+y'^2), x'/sqrt(...)
          are undefined there, and - worse - the bank mu jumps by 180 deg when
          the vertical is crossed, which a continuous control cannot follow.

Equations (3.3) with (3.4) (sideslip terms kept as the thesis keeps them;
(3.5)/(3.6) are the nu = Q = 0 special case):

    m x'' = (T ce cn - D) cg cc + (T ce sn - Q)(sm sg cc - cm sc) - (T se + L)(cm sg cc + sm sc)
    m y'' = (T ce cn - D) cg sc + (T ce sn - Q)(sm sg sc + cm cc) - (T se + L)(cm sg sc - sm cc)
    m h'' = (T ce cn - D) sg    - (T ce sn - Q) sm cg             + (T se + L) cm cg - m g

with cc = x'/sqrt(x'^2+y'^2), sc = y'/sqrt(x'^2+y'^2), sg = h'/V, cg = sqrt(x'^2+y'^2)/V.

Vertical handling (option ``vertical_handling``):

* ``"flip"`` (default) - thesis III.1.2. Fixed step: step-size reduction toward
  the vertical, dt_{k+1} = C (pi/2 - |gamma_k|) / dgamma_k dt_k when
  |gamma_k| + 2 dgamma_k >= pi/2 (C = ``step_reduction_constant``, 0.7; the factor 2,
  ``APPROACH_LOOKAHEAD``, catches approaches that accelerate within a step); when the
  reduced step falls below ``vertical_min_step_s`` (1e-6 s) or cos(gamma) below
  ``vertical_cos_tol`` (1e-7), the vertical is taken as reached: the bank
  offset flips by 180 deg (mu = mu* +/- 180 deg, Fig. 12) and the signs of x'
  and y' are changed (the heading flips). The flip moves the velocity
  direction by 2 (90 deg - |gamma|), stated in the event detail.
  Adaptive driver: the error-controlled solver stops at cos(gamma) =
  ``vertical_cos_tol_adaptive`` (1e-3) - closer, it crawls in the chatter of
  Fig. 7 next to the discontinuity at x' = y' = 0 (measured: with 1e-5 a 30 s
  loop did not finish in 100 s) - and the approach is then finished with the
  thesis's step reduction (RK4 steps over 70 % of the remaining angle) before
  the flip.
  With ``flip_velocity=False`` only the bank flips: "not changing these two signs makes
  the aircraft come out with the same heading angle it had before entering the vertical
  position, but because mu is changed, a half roll is performed at the vertical".
* ``"none"`` - the unmodified method of Figs. 6-7 (integrates straight on; the
  path stalls near the vertical).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba.extending import register_jitable

from ..._typing import Condition, NumericT, Vector
from ...integrate import get_tableau
from ...integrate.explicit import explicit_rk
from ...integrate.select import both, where
from ..model.forces import FlightParams, aero_forces
from ._layout import BANK, CL, H_M, MASS, THROTTLE, X_M, Y_M, Layout
from ...errors import SingularityError
from ._base import (Env, EventSpec, Formulation, Mode, StandardState, initial_angles, initial_position, quat_rows,
                    quat_tuple)
from ._physics import wrap_pi
from .wind import composed
from ..._validate import choose

#: The step reduction toward the vertical starts when the last step's change, extrapolated over
#: this many steps, would reach the vertical.  With 1 (a plain linear extrapolation) an approach
#: that accelerates within the step (a pull-out starting near the vertical) is stepped across:
#: RK4 stages on both sides of the discontinuity, the path bounces and crosses ~9 ms late
#: (vertical_dive at 0.02 s: 0.9 m off the reference).
APPROACH_LOOKAHEAD = 2.0



# -- the hybrid rules, written once (the Python driver and the compiled kernel call these) ---------
@register_jitable
def abs_flight_path(x: Vector[NumericT]) -> NumericT:
    """|gamma| of the state (the step rule's measure of the approach to the vertical)."""
    return np.fabs(np.arctan2(x[5], np.hypot(x[3], x[4])))  # type: ignore[return-value]  # see NumericT


@register_jitable
def guard_vertical(x: Vector[NumericT], cos_tol: float) -> NumericT:
    """The vertical-crossing guard: cos(gamma) = |(x', y')| / V minus ``cos_tol`` (> 0 before the vertical)."""
    cos_gamma = np.hypot(x[3], x[4]) / np.sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5])
    return cos_gamma - cos_tol  # type: ignore[return-value]  # see NumericT


@register_jitable
def approach_step(g_k: NumericT, g_prev: NumericT, h: NumericT, h_prev: NumericT, c: float) -> NumericT:
    """Thesis III.1.2's step toward the vertical: ``c (pi/2 - |gamma_k|) / d|gamma|_k dt_k`` where
    ``|gamma_k| + APPROACH_LOOKAHEAD d|gamma|_k (h / dt_k)`` reaches pi/2 (``g_prev``: |gamma| one step
    earlier, ``h_prev`` = dt_k the step between), else ``h``.  The caller takes it where it is below ``h``."""
    dg = g_k - g_prev  # increase of |gamma| over the last step (approaching the vertical if > 0)
    acts = both(dg > 0.0, g_k + APPROACH_LOOKAHEAD * dg * (h / h_prev) >= np.pi / 2)
    return where(acts, c * (np.pi / 2 - g_k) / where(acts, dg, 1.0) * h_prev, h)


@register_jitable
def guard_along(x: Vector[NumericT], d_n: NumericT, d_e: NumericT, cos_tol: float) -> NumericT:
    """The shooting graph's crossing guard: the horizontal velocity (fraction of V) along ``d`` (its direction at
    the step's start) minus ``cos_tol``; a signed form of :func:`guard_vertical` (it changes sign through the
    vertical, so that the crossing can be located inside a step)."""
    vn, ve, hd = x[3], x[4], x[5]
    return (vn * d_n + ve * d_e) / np.sqrt(vn * vn + ve * ve + hd * hd) - cos_tol


@register_jitable
def vertical_flip(vn: NumericT, ve: NumericT, offset: NumericT) -> tuple[NumericT, NumericT, NumericT]:
    """The jump at the vertical (thesis III.1.2, Fig. 12): the horizontal velocity reversed (x', y' -> -x', -y':
    the heading flips) and the bank offset mu - mu* grown by 180 deg (unwrapped: each runtime wraps it)."""
    return -vn, -ve, offset + np.pi


@register_jitable
def near_vertical(x: Vector[NumericT], sin2_miss: float) -> Condition:
    """Within the miss angle of the vertical (``sin2_miss``: its sine squared; a wider pass flips nothing)."""
    vn, ve, hd = x[3], x[4], x[5]
    return vn * vn + ve * ve <= sin2_miss * (vn * vn + ve * ve + hd * hd)


@register_jitable
def past_vertical(x: Vector[NumericT], d_n: NumericT, d_e: NumericT, sin2_miss: float) -> Condition:
    """The shooting graph's crossing test inside a step: the horizontal velocity points against ``d`` (its
    direction at the step's start) within the miss angle of the vertical (:func:`near_vertical`)."""
    return both(x[3] * d_n + x[4] * d_e < 0.0, near_vertical(x, sin2_miss))


@register_jitable
def shift_memory(last: NumericT, value: NumericT, h: NumericT) -> tuple[NumericT, NumericT, NumericT]:
    """The step-rule memory after an accepted step of length ``h`` (inertial and two_system):
    ``(last, previous, step between)`` = (value, the old last, h), NaN for "none"."""
    return value, last, where(last == last, h, np.nan)


def memory_fields(mode: Mode, value: float, h: float) -> dict[str, Any]:
    """:func:`shift_memory` on a :class:`Mode`'s ``memo_value`` / ``memo_prev`` (None for "none")."""
    last, prev, h_prev = shift_memory(np.nan if mode.memo_value is None else mode.memo_value, value, h)
    return {"memo_value": float(last), "memo_prev": None if prev != prev else (float(prev), float(h_prev))}


STATE = Layout.of(X_M, Y_M, H_M, ("vn_mps", "m/s", "north velocity x'"), ("ve_mps", "m/s", "east velocity y'"),
                  ("climb_rate_mps", "m/s", "climb rate h' = -z'"), MASS)
CONTROL = Layout.of(CL, THROTTLE, BANK)
STATE_NAMES = STATE.names


@register_jitable
def rhs(x: NumericT, y: NumericT, h: NumericT, vx: NumericT, vy: NumericT, vh: NumericT, m: NumericT, mu: NumericT,
        T: NumericT, D: NumericT, L: NumericT, Q: NumericT, eps: NumericT, nu: float, beta: NumericT,
        g: float) -> tuple[NumericT, ...]:
    """Raw RHS of (3.3)/(3.6) (7-tuple); numpy functions only (CasADi-safe)."""
    vhor = np.sqrt(vx * vx + vy * vy)
    V = np.sqrt(vx * vx + vy * vy + vh * vh)
    cc, sc = vx / vhor, vy / vhor
    sg, cg = vh / V, vhor / V
    cm, sm = np.cos(mu), np.sin(mu)
    ce, se = np.cos(eps), np.sin(eps)
    cn, sn = np.cos(nu), np.sin(nu)
    fx = T * ce * cn - D
    fy = T * ce * sn - Q
    fz = T * se + L
    ax = (fx * cg * cc + fy * (sm * sg * cc - cm * sc) - fz * (cm * sg * cc + sm * sc)) / m
    ay = (fx * cg * sc + fy * (sm * sg * sc + cm * cc) - fz * (cm * sg * sc - sm * cc)) / m
    ah = (fx * sg - fy * sm * cg + fz * cm * cg) / m - g
    return vx, vy, vh, ax, ay, ah, -beta + 0.0 * m


@register_jitable
def state_derivatives(x: Vector[NumericT], u: Vector[NumericT], p: FlightParams) -> tuple[NumericT, ...]:
    """dx/dt of (3.3): V = |(x', y', h')| enters the forces; 7-tuple."""
    speed = np.sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5])
    T, D, L, Q, eps, beta, _, _ = aero_forces(x[2], speed, u[0], u[1], p)
    return rhs(x[0], x[1], x[2], x[3], x[4], x[5], x[6], u[2], T, D, L, Q, eps, p.thrust_sideslip_rad, beta, p.g)


@register_jitable
def air_velocity(x: Vector[NumericT], chi0: float) -> tuple[NumericT, NumericT, NumericT]:
    """The air velocity (x', y', -h') [m/s], NED: the state's rates are air-relative."""
    return x[3], x[4], -x[5]


@register_jitable
def wind_terms(x: Vector[NumericT], w: Any, wdot: Any, chi0: float) -> tuple[NumericT, ...]:
    """What the wind adds to (3.3): W to the position rates, -Wdot to the air-velocity rates; 7-tuple."""
    return w[0], w[1], -w[2], -wdot[0], -wdot[1], wdot[2], 0.0 * x[6]


wind_terms_at = composed(air_velocity, wind_terms)


def velocity_ned(x: NumericT, y: NumericT, h: NumericT, vx: NumericT, vy: NumericT, vh: NumericT,
        m: NumericT) -> tuple[NumericT, NumericT, NumericT]:
    return vx, vy, -vh


def dcm(x: NumericT, y: NumericT, h: NumericT, vx: NumericT, vy: NumericT, vh: NumericT, m: NumericT,
        mu: NumericT) -> tuple[NumericT, ...]:
    vhor = np.sqrt(vx * vx + vy * vy)
    V = np.sqrt(vx * vx + vy * vy + vh * vh)
    cc, sc, sg, cg = vx / vhor, vy / vhor, vh / V, vhor / V
    cm, sm = np.cos(mu), np.sin(mu)
    return (cg * cc, cg * sc, -sg,  # type: ignore[return-value]  # see NumericT
            sm * sg * cc - cm * sc, sm * sg * sc + cm * cc, sm * cg,
            cm * sg * cc + sm * sc, cm * sg * sc - sm * cc, cm * cg)


def _gamma(y: np.ndarray) -> float:
    return float(np.arctan2(y[5], np.hypot(y[3], y[4])))


class InertialFormulation(Formulation):
    name = "inertial"
    state_names = STATE_NAMES
    control = "bank"
    singular_set = "x' = y' = 0 (vertical flight); bank jumps by 180 deg there"

    @classmethod
    def option_defaults(cls) -> dict[str, Any]:
        return {"vertical_handling": "flip", "step_reduction_constant": 0.7, "vertical_min_step_s": 1e-6,
                "vertical_cos_tol": 1e-7, "vertical_cos_tol_adaptive": 1e-3, "flip_velocity": True}

    def __init__(self, **options: Any) -> None:
        super().__init__(**options)
        choose("vertical_handling", self.options["vertical_handling"], ("flip", "none"), "vertical handling")
        c = float(self.options["step_reduction_constant"])
        if not 0.0 < c < 1.0:
            from ...errors import InputError
            raise InputError(f"step_reduction_constant: must be in (0, 1) (thesis: 0.5-0.9), got {c}")

    def initial(self, initial: Any, mass_kg: float, env: Env, t0: float) -> tuple[np.ndarray, Mode]:
        x, y, h, v = initial_position(initial)
        chi, gamma, _ = initial_angles(initial)
        if abs(np.cos(gamma)) <= float(self.options["vertical_cos_tol"]):
            raise SingularityError("formulation 'inertial' cannot start at the vertical (thesis III.4: x' = y' = 0 "
                                   f"makes sin/cos(chi) undefined; initial.flight_path_rad = {gamma:.9g})")
        # (3.7)
        return np.array([x, y, h, v * np.cos(gamma) * np.cos(chi), v * np.cos(gamma) * np.sin(chi),
                         v * np.sin(gamma), mass_kg]), Mode()

    def deriv(self, s: float, y: np.ndarray, mode: Mode, env: Env) -> np.ndarray:
        V = float(np.sqrt(y[3] ** 2 + y[4] ** 2 + y[5] ** 2))
        T, D, L, Q, eps, beta, *_ = env.forces(s, y[2], V)
        mu = self.bank(s, mode, env)
        return self.with_wind(s, y, mode, env, rhs(y[0], y[1], y[2], y[3], y[4], y[5], y[6],
                                                   mu, T, D, L, Q, eps, env.thrust_sideslip_rad, beta, env.g))

    def speed_altitude(self, y: np.ndarray, mode: Mode) -> tuple[float, float]:
        return float(y[2]), float(np.sqrt(y[3] ** 2 + y[4] ** 2 + y[5] ** 2))

    def standard(self, s: float, y: np.ndarray, mode: Mode, env: Env) -> StandardState:
        V = float(np.sqrt(y[3] ** 2 + y[4] ** 2 + y[5] ** 2))
        chi = float(np.arctan2(y[4], y[3]))
        gamma = _gamma(y)
        mu = self.bank(s, mode, env)
        return StandardState(float(y[0]), float(y[1]), float(y[2]), V, chi, gamma, mu, quat_tuple(chi, gamma, mu),
                             float(y[6]))

    def standard_arrays(self, s: np.ndarray, Y: np.ndarray, mode: Mode, env: Env) -> dict[str, np.ndarray]:
        speed = np.sqrt(Y[:, 3] ** 2 + Y[:, 4] ** 2 + Y[:, 5] ** 2)
        chi = np.arctan2(Y[:, 4], Y[:, 3])
        gamma = np.arctan2(Y[:, 5], np.hypot(Y[:, 3], Y[:, 4]))
        mu = np.asarray(env.controls.bank_rad(s), dtype=float) + mode.bank_offset_rad
        return {"x_m": Y[:, 0], "y_m": Y[:, 1], "h_m": Y[:, 2], "speed_mps": speed, "heading_rad": chi,
                "flight_path_rad": gamma, "bank_rad": mu + 0.0 * chi, "quat": quat_rows(chi, gamma, mu),
                "mass_kg": Y[:, 6]}

    # -- vertical handling ---------------------------------------------------------------------
    def events(self, mode: Mode) -> list[EventSpec]:
        if self.options["vertical_handling"] == "none":
            return []
        tol = float(self.options["vertical_cos_tol_adaptive" if self.adaptive else "vertical_cos_tol"])
        return [EventSpec("vertical_crossing", lambda s, y, m, e: float(guard_vertical(y, tol)), "cross", lambda s, y, m, e: f"cos(flight_path) = {tol:g} reached")]

    def propose_step(self, s: float, y: np.ndarray, mode: Mode, env: Env, h: float) -> tuple[float, Mode]:
        # mode.memo_value: |gamma| at the start of this step; mode.memo_prev: (|gamma_{k-1}|, dt_k)
        mode = mode.with_(step_reduced=False,
                          memo_value=float(abs_flight_path(y)) if mode.memo_value is None else mode.memo_value)
        if self.options["vertical_handling"] == "none" or mode.memo_prev is None:
            return h, mode
        g_prev, h_prev = mode.memo_prev
        h_new = float(approach_step(float(abs_flight_path(y)), g_prev, h, h_prev,
                                    float(self.options["step_reduction_constant"])))
        if h_new < h:
            return (max(h_new, 0.0) or h), mode.with_(step_reduced=True)
        return h, mode

    def after_accept(self, s: float, y: np.ndarray, mode: Mode, env: Env, h: float
                     ) -> tuple[str | None, Mode]:
        if self.options["vertical_handling"] == "none":
            return None, mode
        g_k = float(abs_flight_path(y))
        if mode.step_reduced and h < float(self.options["vertical_min_step_s"]):
            return "vertical_crossing", mode.with_(memo_prev=None)
        return None, mode.with_(**memory_fields(mode, g_k, h))  # |gamma_k|; (|gamma_{k-1}|, dt_k)

    def approach(self, kind: str, s: float, y: np.ndarray, mode: Mode, env: Env) -> tuple[float, np.ndarray]:
        """Adaptive driver: from the coarse event (cos(gamma) = 1e-3) finish the approach with the
        thesis's step reduction (RK4 steps covering ``step_reduction_constant`` of the remaining
        angle at the current rate) until the step falls below ``vertical_min_step_s``."""
        c = float(self.options["step_reduction_constant"])
        h_min = float(self.options["vertical_min_step_s"])
        tol = float(self.options["vertical_cos_tol"])
        rk4 = get_tableau("rk4")

        def f(s_, y_):
            with np.errstate(all="ignore"):
                return self.deriv(s_, y_, mode, env)
        for _ in range(500):
            rem = np.pi / 2 - abs(_gamma(y))
            if rem <= tol:
                break
            d = f(s, y)
            vhor = float(np.hypot(y[3], y[4]))
            v2 = float(y[3] ** 2 + y[4] ** 2 + y[5] ** 2)
            dvhor = float((y[3] * d[3] + y[4] * d[4]) / vhor)
            g_rate = abs((vhor * float(d[5]) - float(y[5]) * dvhor) / v2)
            if g_rate <= 0.0:
                break
            h = c * rem / g_rate
            if h < h_min:
                break
            y_new = explicit_rk(lambda i, ci, yi: d if i == 0 else f(s + ci * h, yi), y, h, rk4)
            if not np.all(np.isfinite(y_new)) or abs(_gamma(y_new)) <= abs(_gamma(y)):
                break  # moving away (or overshoot into the chatter): flip here
            s, y = s + h, y_new
        return s, y

    def handle(self, kind: str, s: float, y: np.ndarray, mode: Mode, env: Env
               ) -> tuple[np.ndarray, Mode, str, str | None]:
        y = y.copy()
        delta = float(np.pi / 2 - abs(_gamma(y)))
        flip_v = bool(self.options["flip_velocity"])
        vn, ve, offset = vertical_flip(y[3], y[4], mode.bank_offset_rad)
        if flip_v:
            y[3], y[4] = vn, ve
        mode = mode.with_(bank_offset_rad=float(wrap_pi(offset)), crossings=mode.crossings + 1,
                          memo_prev=None, memo_value=None, step_reduced=False)
        if not flip_v:
            return y, mode, (f"vertical reached within {delta:.3g} rad: bank flipped by 180 deg, velocity signs "
                             "kept (a half roll at the vertical: the path leaves with its old heading)"), None
        return y, mode, (f"vertical reached within {delta:.3g} rad: bank flipped by 180 deg, signs of x' and y' "
                         f"changed (velocity direction jump {2 * delta:.3g} rad)"), None

"""Recording a run: one standardized row per accepted step (or a vectorized block of them)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ...errors import AllAttitudeError
from ..eom import Env, Formulation, Mode, StandardState
from .trajectory import Event, FlightTrajectory

__all__ = ["Recorder", "heading_rate_times_sin_gamma", "wind_columns", "WIND_COLUMNS"]

#: The trajectory columns of the air's motion (in ``FlightTrajectory.extras``, after the others).
WIND_COLUMNS = ("wind_n_mps", "wind_e_mps", "wind_up_mps", "ground_speed_mps")

# ------------------------------------------------------------------------------------------------
# recording

def heading_rate_times_sin_gamma(st: StandardState, f: tuple, env: Env) -> float:
    """chi' sin(gamma) from the force balance: tan(gamma) (q_w sin(mu) + r_w cos(mu)) (eqs. 2.14-2.15).

    At the vertical (|cos γ| < 1e-12) it is 0 when the bracket vanishes (in-plane flight) and
    undefined otherwise: NaN is returned there (the heading rate is unbounded), never a
    made-up finite number.
    """
    T, L, Q, eps = f[0], f[2], f[3], f[4]
    m, V, g = st.mass_kg, st.speed_mps, env.g
    mu, gam = st.bank_rad, st.flight_path_rad
    nu = env.thrust_sideslip_rad
    if m * V == 0.0:  # zero mass (a run stopped by the mass event) or speed: the rates are undefined
        return math.nan
    q_w = (T * math.sin(eps) + L - m * g * math.cos(mu) * math.cos(gam)) / (m * V)
    r_w = (T * math.cos(eps) * math.sin(nu) - Q + m * g * math.sin(mu) * math.cos(gam)) / (m * V)
    num = (q_w * math.sin(mu) + r_w * math.cos(mu)) * math.sin(gam)
    den = math.cos(gam)
    if abs(den) < 1e-12:
        return 0.0 if abs(num) < 1e-9 else math.nan
    return num / den


def _bank_rate(controls: Any, t: float) -> float:
    """d mu*/dt of the schedule (ControlSchedule.rate when available, else a one-sided difference)."""
    rate = getattr(controls, "rate", None)
    if callable(rate):
        try:
            return float(rate("bank_rad", t))
        except AllAttitudeError:
            pass
    d = 1e-7  # one-sided, like ControlSchedule.rate (a central difference halves the slope at the ends)
    t_end = getattr(controls, "t_end_s", None)
    if t_end is not None and t >= float(t_end):
        return float((controls.bank_rad(t) - controls.bank_rad(t - d)) / d)
    return float((controls.bank_rad(t + d) - controls.bank_rad(t)) / d)


def _bank_rate_arrays(controls: Any, t: np.ndarray) -> np.ndarray:
    """:func:`_bank_rate` at many times (one vectorized call where the schedule allows it)."""
    rate = getattr(controls, "rate", None)
    if callable(rate):
        try:
            return np.asarray(rate("bank_rad", t), dtype=float) + 0.0 * t
        except AllAttitudeError:
            pass
    return np.array([_bank_rate(controls, float(v)) for v in t])
# ------------------------------------------------------------------------------------------------

def _heading_rate_times_sin_gamma_arrays(mass, speed, mu, gam, T, L, Q, eps, env: Env) -> np.ndarray:
    """Vectorized :func:`heading_rate_times_sin_gamma` (same formulas and the same vertical rule)."""
    g, nu = env.g, env.thrust_sideslip_rad
    with np.errstate(divide="ignore", invalid="ignore"):  # zero mass or speed: NaN, as the scalar form
        ms = np.where(mass * speed == 0.0, np.nan, mass * speed)
        q_w = (T * np.sin(eps) + L - mass * g * np.cos(mu) * np.cos(gam)) / ms
        r_w = (T * np.cos(eps) * np.sin(nu) - Q + mass * g * np.sin(mu) * np.cos(gam)) / ms
    num = (q_w * np.sin(mu) + r_w * np.cos(mu)) * np.sin(gam)
    den = np.cos(gam)
    vertical = np.abs(den) < 1e-12
    with np.errstate(divide="ignore", invalid="ignore"):
        out = num / den
    return np.where(vertical, np.where(np.abs(num) < 1e-9, 0.0, np.nan), out)


def wind_columns(record: np.ndarray | None, t: np.ndarray, col: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The wind at the aircraft (north, east, up) and the ground speed |v_air + W| per sample [m/s].

    ``col``: the standardized columns (x_m, y_m, h_m, speed_mps, heading_rad, flight_path_rad; the
    speed and angles are air-relative).  Still air (``record`` None): zeros, and the ground speed
    is the airspeed.
    """
    speed = np.asarray(col["speed_mps"], dtype=float)
    if record is None:
        z = np.zeros_like(speed)
        return {"wind_n_mps": z, "wind_e_mps": z.copy(), "wind_up_mps": z.copy(), "ground_speed_mps": speed.copy()}
    from ...air.wind import wind_field

    w, _, _ = wind_field(col["x_m"], col["y_m"], col["h_m"], t, record)
    wn, we, wd = (np.asarray(c, dtype=float) + 0.0 * speed for c in w)
    cg = np.cos(col["flight_path_rad"])
    vn = speed * cg * np.cos(col["heading_rad"]) + wn
    ve = speed * cg * np.sin(col["heading_rad"]) + we
    vd = -speed * np.sin(col["flight_path_rad"]) + wd
    return {"wind_n_mps": wn, "wind_e_mps": we, "wind_up_mps": -wd,
            "ground_speed_mps": np.sqrt(vn * vn + ve * ve + vd * vd)}


def _wind_heading_rate_times_sin_gamma(record: np.ndarray, t: np.ndarray, col: dict[str, np.ndarray]) -> np.ndarray:
    """What -Wdot adds to chi' sin(gamma) = tan(gamma) (q_w sin(mu) + r_w cos(mu)) (eqs. 2.14-2.15): its wind-axis
    components a_y, a_z turn the axes at r_w = a_y / V, q_w = -a_z / V (:mod:`allattitude.flight.eom.wind`);
    NaN at the vertical unless the bracket vanishes, as :func:`heading_rate_times_sin_gamma`."""
    from ...air.wind import wind_field, wind_rate
    from ..eom.euler import dcm

    V = np.asarray(col["speed_mps"], dtype=float)
    chi = np.asarray(col["heading_rad"], dtype=float)
    gam = np.asarray(col["flight_path_rad"], dtype=float)
    mu = np.asarray(col["bank_rad"], dtype=float)
    w, w_t, grad = wind_field(col["x_m"], col["y_m"], col["h_m"], t, record)
    cg = np.cos(gam)
    wd = wind_rate(w_t, grad, V * cg * np.cos(chi) + w[0], V * cg * np.sin(chi) + w[1], -V * np.sin(gam) + w[2])
    z = 0.0 * V  # dcm takes the whole state; only the angles enter
    c = dcm(z, z, z, V, chi, gam, z, mu)  # C_wind<-ref
    with np.errstate(divide="ignore", invalid="ignore"):
        r_w = -(c[3] * wd[0] + c[4] * wd[1] + c[5] * wd[2]) / V
        q_w = (c[6] * wd[0] + c[7] * wd[1] + c[8] * wd[2]) / V
        num = (q_w * np.sin(mu) + r_w * np.cos(mu)) * np.sin(gam)
        out = num / cg
    return np.where(np.abs(cg) < 1e-12, np.where(np.abs(num) < 1e-9, 0.0, np.nan), out)


_STD_KEYS = ("x_m", "y_m", "h_m", "speed_mps", "heading_rad", "flight_path_rad", "bank_rad", "mass_kg")


class Recorder:
    """Samples of a run, column by column (one row per :meth:`add`, a block per :meth:`add_many`)."""

    def __init__(self, form: Formulation, env: Env):
        self.form, self.env = form, env
        self.chunks: dict[str, list[np.ndarray]] = {k: [] for k in (*_STD_KEYS, "quat", "t", "eps", "states")}
        self.extra: dict[str, list[np.ndarray]] = {"lift_coefficient": [], "throttle": [], "load_factor": [],
                                                   "set_index": []}
        if form.control == "roll_rate":
            self.extra["roll_rate_rps"] = []
            self.extra["implied_bank_rate_rps"] = []
        else:
            self.extra["bank_command_rad"] = []
            self.extra["implied_roll_rate_rps"] = []

    def add(self, s: float, y: np.ndarray, mode: Mode, eps: float | None) -> None:
        form, env = self.form, self.env
        t = form.time_of(s, y)
        st = form.standard(s, y, mode, env)
        c = self.chunks
        for k in _STD_KEYS:
            c[k].append(np.array([getattr(st, k)], dtype=float))
        c["quat"].append(np.array([st.quat], dtype=float))
        c["t"].append(np.array([t], dtype=float))
        c["eps"].append(np.array([np.nan if eps is None else float(eps)]))
        c["states"].append(np.array([y], dtype=float))
        chi_dot_sin_gamma = np.nan
        try:
            f = env.forces(t, st.h_m, st.speed_mps)
            cl, thr, lift = f[6], f[7], f[2]
            chi_dot_sin_gamma = heading_rate_times_sin_gamma(st, f, env)
        except AllAttitudeError:
            cl, thr, lift = float(env.controls.lift_coefficient(t)), float(env.controls.throttle(t)), np.nan
        ex = self.extra
        ex["lift_coefficient"].append(np.array([cl], dtype=float))
        ex["throttle"].append(np.array([thr], dtype=float))
        ex["load_factor"].append(np.array([lift / (st.mass_kg * env.g) if st.mass_kg * env.g != 0.0 else np.nan]))
        ex["set_index"].append(np.array([float(mode.set_index)]))
        if form.control == "roll_rate":
            p_w = env.roll_rate(t)
            ex["roll_rate_rps"].append(np.array([p_w]))
            ex["implied_bank_rate_rps"].append(np.array([p_w + chi_dot_sin_gamma]))  # (2.15): mu' = p_w + chi' sin g
        else:
            ex["bank_command_rad"].append(np.array([env.bank_star(t)]))
            ex["implied_roll_rate_rps"].append(np.array([_bank_rate(env.controls, t) - chi_dot_sin_gamma]))

    def add_many(self, s: np.ndarray, Y: np.ndarray, mode: Mode, eps: np.ndarray | None) -> None:
        """Rows ``Y`` (N, n) at ``s`` (N,) -- the same columns as N calls of :meth:`add`, vectorized."""
        form, env = self.form, self.env
        if len(s) == 0:
            return
        std = form.standard_arrays(s, Y, mode, env)
        fr = None
        if std is not None:
            t = form.time_of_arrays(s, Y)
            try:
                cl = np.asarray(env.controls.lift_coefficient(t), dtype=float)
                thr = np.asarray(env.controls.throttle(t), dtype=float)
                fr = env.aircraft.forces(std["h_m"], std["speed_mps"], cl, thr * env.thrust_factor)
            except AllAttitudeError:
                fr = None
        if fr is None:  # no vectorized form, or the block needs the per-row error handling
            for i in range(len(s)):
                self.add(float(s[i]), Y[i], mode, None if eps is None or not np.isfinite(eps[i]) else float(eps[i]))
            return
        assert std is not None  # the forces fr were evaluated from it
        c = self.chunks
        for k in _STD_KEYS:
            c[k].append(np.asarray(std[k], dtype=float))
        c["quat"].append(np.asarray(std["quat"], dtype=float))
        c["t"].append(t)
        c["eps"].append(np.full(len(s), np.nan) if eps is None else np.asarray(eps, dtype=float))
        c["states"].append(np.array(Y, dtype=float))
        mass, speed = std["mass_kg"], std["speed_mps"]
        chi_dot_sin_gamma = _heading_rate_times_sin_gamma_arrays(
            mass, speed, std["bank_rad"], std["flight_path_rad"], fr.thrust_n, fr.lift_n, fr.side_n,
            fr.thrust_aoa_rad, env)
        ex = self.extra
        ex["lift_coefficient"].append(cl)
        ex["throttle"].append(thr)
        with np.errstate(divide="ignore", invalid="ignore"):
            ex["load_factor"].append(np.where(mass * env.g == 0.0, np.nan, fr.lift_n / (mass * env.g)))
        ex["set_index"].append(np.full(len(s), float(mode.set_index)))
        if form.control == "roll_rate":
            p_w = np.asarray(env.controls.roll_rate_rps(t), dtype=float)
            ex["roll_rate_rps"].append(p_w)
            ex["implied_bank_rate_rps"].append(p_w + chi_dot_sin_gamma)
        else:
            ex["bank_command_rad"].append(np.asarray(env.controls.bank_rad(t), dtype=float))
            ex["implied_roll_rate_rps"].append(_bank_rate_arrays(env.controls, t) - chi_dot_sin_gamma)

    def build(self, name: str, status: str, reason: str, events: list[Event], settings: dict) -> FlightTrajectory:
        col = {k: np.concatenate(v) if v else np.zeros(0) for k, v in self.chunks.items() if k not in ("quat", "states")}
        q = np.concatenate(self.chunks["quat"]).reshape(-1, 4)
        if self.form.control != "roll_rate":
            # quaternions computed from Euler angles: keep them sign-continuous for plotting
            flip = np.einsum("ij,ij->i", q[1:], q[:-1]) < 0.0
            sign = np.concatenate([[1.0], np.where(np.cumsum(flip) % 2 == 1, -1.0, 1.0)])
            q = q * sign[:, None]
        eps = col["eps"] if self.form.name == "quaternion" else None

        from ...rotation.angles import wrap_angle as wrap
        t = col["t"]
        extras = {k: np.concatenate(v) if v else np.zeros(0) for k, v in self.extra.items()}
        extras.update(wind_columns(self.env.wind_record, t, col))
        if self.env.wind_record is not None:  # the wind's share of chi' sin(gamma) in the implied rates
            extra = _wind_heading_rate_times_sin_gamma(self.env.wind_record, t, col)
            if self.form.control == "roll_rate":
                extras["implied_bank_rate_rps"] = extras["implied_bank_rate_rps"] + extra
            else:
                extras["implied_roll_rate_rps"] = extras["implied_roll_rate_rps"] - extra
        return FlightTrajectory(
            formulation=name, status=status, reason=reason, t_end_s=float(t[-1]), t_s=t,
            x_m=col["x_m"], y_m=col["y_m"], h_m=col["h_m"], speed_mps=col["speed_mps"],
            heading_rad=wrap(col["heading_rad"]), flight_path_rad=col["flight_path_rad"],
            bank_rad=wrap(col["bank_rad"]), quat=q, mass_kg=col["mass_kg"], epsilon=eps, events=events,
            extras=extras,
            states=np.concatenate(self.chunks["states"]), state_names=tuple(self.form.state_names),
            settings=settings)



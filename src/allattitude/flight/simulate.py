"""Simulate point-mass flight paths with any formulation (fixed-step or adaptive, with events).

``simulate(formulation, aircraft, initial, controls, duration_s, step_s, ...)``
integrates one of the formulations of :mod:`allattitude.flight.eom` and
returns a :class:`FlightTrajectory`. Every run ends with a stated status and
reason:

* ``completed`` - the duration was reached;
* ``stopped``   - a physical/limit event ended the run: ground contact
  (h <= 0), load factor L/(m g) above ``limits.load_factor_max``, lift
  coefficient above ``limits.cl_max``, angle of attack above
  ``limits.alpha_max_rad``, speed below ``limits.speed_min_mps``;
* ``failed``    - the formulation could not continue: its singularity (e.g.
  ``euler`` at cos gamma -> 0), a non-finite state, a force-model error, or
  too many steps.

Events that do not end the run are recorded too: ``set_switch``
(two-system methods), ``vertical_crossing`` (the mu-controlled formulations'
bank flip mu -> mu +/- 180 deg of thesis section III.1.2 and Fig. 12).

Drivers
-------
Fixed step (``adaptive=False``): classical RK4 (``integrator="rk4"``) or
explicit Euler (``"euler"``) on the grid ``s_k = s_0 + k step_s``; an event
is located inside a step by Illinois root finding on the length of one
re-taken step, the event is applied there and the next step re-joins the
grid. Adaptive (``adaptive=True``): :func:`scipy.integrate.solve_ivp`
(``integrator`` "rk45" (also used for "rk4"), "dop853", "rk23", "radau",
"bdf", "lsoda"; ``rtol``/``atol`` options) with terminal events; output is
sampled from the dense output every ``step_s``.

For ``regularized`` the independent variable is tau (dt/dtau = cos gamma,
thesis eq. 2.19): ``step_s`` is the tau step of the fixed-step driver (samples
at the tau grid) and the output interval in physical time of the adaptive
driver; the run completes when t reaches ``duration_s``.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from .._validate import choose, positive_float
from ..errors import (AllAttitudeError, InputError, IntegrationError, NonFiniteError, SingularityError,
                      StepSizeError)
from .eom import get_formulation, list_formulations
from .eom._base import Env, EventSpec, Formulation, Mode, StandardState
from .eom._physics import G0_MPS2

__all__ = ["simulate", "simulate_batch", "FlightBatch", "FlightTrajectory", "Event", "list_formulations", "COMMON_EVENTS", "BACKENDS",
           "FIXED_INTEGRATORS", "ADAPTIVE_INTEGRATORS", "bank_history_to_roll_rate", "roll_rate_history_to_bank"]

FIXED_INTEGRATORS = ("rk4", "euler", "rk2", "heun")  # explicit Butcher tableaux of allattitude.integrate
BACKENDS = ("compiled", "python")
ADAPTIVE_INTEGRATORS = {"rk4": "RK45", "rk45": "RK45", "dop853": "DOP853", "rk23": "RK23",
                        "radau": "Radau", "bdf": "BDF", "lsoda": "LSODA"}
COMMON_EVENTS = ("ground", "load_factor", "lift_coefficient", "alpha", "speed_min", "mass")

CSV_COLUMNS = ("t_s", "x_m", "y_m", "h_m", "speed_mps", "heading_rad", "flight_path_rad", "bank_rad",
               "q0", "q1", "q2", "q3", "mass_kg", "epsilon")


@dataclass(frozen=True)
class Event:
    """Something that happened during a run: time [s], kind, human-readable detail."""

    time_s: float
    kind: str
    detail: str

    def as_dict(self) -> dict[str, Any]:
        return {"time_s": self.time_s, "kind": self.kind, "detail": self.detail}


@dataclass
class FlightTrajectory:
    """Result of :func:`simulate` (all arrays of length N, SI units, rad).

    ``quat`` (N, 4) is the wind attitude C_wind<-ref (scalar first); for the
    Euler-angle formulations it is computed from (heading, flight path, bank)
    and kept sign-continuous. ``epsilon`` = |q|^2 - 1 of the integrated
    quaternion before normalization (quaternion formulation only, else None).
    ``bank_rad`` is the true bank (the schedule value plus any dummy-control
    offset). ``extras`` holds further per-sample columns (lift_coefficient,
    throttle, load_factor, the attitude control, set_index). ``states`` is
    the raw formulation state (N, n) named by ``state_names``.
    """

    formulation: str
    status: str
    reason: str
    t_end_s: float
    t_s: np.ndarray
    x_m: np.ndarray
    y_m: np.ndarray
    h_m: np.ndarray
    speed_mps: np.ndarray
    heading_rad: np.ndarray
    flight_path_rad: np.ndarray
    bank_rad: np.ndarray
    quat: np.ndarray
    mass_kg: np.ndarray
    epsilon: np.ndarray | None
    events: list[Event]
    extras: dict[str, np.ndarray] = field(default_factory=dict)
    states: np.ndarray | None = None
    state_names: tuple[str, ...] = ()
    settings: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.t_s.size)

    def final(self) -> dict[str, float]:
        """Final state as a dict (SI, rad, plus degree copies of the angles)."""
        i = -1
        d = {
            "t_s": float(self.t_s[i]), "x_m": float(self.x_m[i]), "y_m": float(self.y_m[i]),
            "h_m": float(self.h_m[i]), "speed_mps": float(self.speed_mps[i]),
            "heading_rad": float(self.heading_rad[i]), "flight_path_rad": float(self.flight_path_rad[i]),
            "bank_rad": float(self.bank_rad[i]), "mass_kg": float(self.mass_kg[i]),
            "q0": float(self.quat[i, 0]), "q1": float(self.quat[i, 1]), "q2": float(self.quat[i, 2]),
            "q3": float(self.quat[i, 3]),
        }
        for k in ("heading", "flight_path", "bank"):
            d[f"{k}_deg"] = math.degrees(d[f"{k}_rad"])
        return d

    def summary(self) -> dict[str, Any]:
        """JSON-ready summary: formulation, status, reason, final state, epsilon max, events."""
        out: dict[str, Any] = {
            "formulation": self.formulation,
            "status": self.status,
            "reason": self.reason,
            "t_end_s": float(self.t_end_s),
            "n_samples": len(self),
            "final": self.final(),
            "epsilon_max_abs": (float(np.max(np.abs(self.epsilon))) if self.epsilon is not None
                                and self.epsilon.size else None),
            "events": [e.as_dict() for e in self.events],
            "settings": {k: (v if isinstance(v, (int, float, str, bool, type(None))) else repr(v))
                         for k, v in self.settings.items()},
        }
        return out

    def to_csv(self, path: Any) -> None:
        """Write the samples: the contract columns, then the extras (``nan`` where undefined)."""
        eps = self.epsilon if self.epsilon is not None else np.full(len(self), np.nan)
        cols = [self.t_s, self.x_m, self.y_m, self.h_m, self.speed_mps, self.heading_rad,
                self.flight_path_rad, self.bank_rad, self.quat[:, 0], self.quat[:, 1], self.quat[:, 2],
                self.quat[:, 3], self.mass_kg, eps]
        names = list(CSV_COLUMNS)
        for k, v in self.extras.items():
            names.append(k)
            cols.append(np.asarray(v, dtype=float))
        data = np.column_stack(cols)
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(names)
            for row in data:
                w.writerow([repr(float(v)) for v in row])

    def summary_json(self) -> str:
        return json.dumps(self.summary(), indent=2)


# ------------------------------------------------------------------------------------------------
# common events
# ------------------------------------------------------------------------------------------------

def _limit_value(limits: Any, name: str) -> float | None:
    if limits is None:
        return None
    v = getattr(limits, name, None)
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def _common_event_specs(form: Formulation, env: Env, enabled: Sequence[str]) -> list[EventSpec]:
    limits = getattr(env.aircraft, "limits", None)
    specs: list[EventSpec] = []

    def time_of(s, y):
        return form.time_of(s, y)

    if "ground" in enabled:
        specs.append(EventSpec("ground", lambda s, y, m, e: form.speed_altitude(y, m)[0], "stop",
                               lambda s, y, m, e: "ground contact (h_m = 0)"))
    n_max = _limit_value(limits, "load_factor_max")
    if "load_factor" in enabled and n_max is not None:
        def g_n(s, y, m, e, n_max=n_max):
            h, v = form.speed_altitude(y, m)
            f = e.forces(time_of(s, y), h, v)
            return n_max - f[2] / (_mass(form, y) * e.g)
        specs.append(EventSpec("load_factor", g_n, "stop",
                               lambda s, y, m, e, n_max=n_max: f"load factor limit {n_max:g} exceeded"))
    cl_max = _limit_value(limits, "cl_max")
    if "lift_coefficient" in enabled and cl_max is not None:
        specs.append(EventSpec("lift_coefficient",
                               lambda s, y, m, e, c=cl_max: c - float(e.controls.lift_coefficient(time_of(s, y))),
                               "stop", lambda s, y, m, e, c=cl_max: f"lift coefficient above cl_max = {c:g}"))
    a_max = _limit_value(limits, "alpha_max_rad")
    if "alpha" in enabled and a_max is not None:
        def g_a(s, y, m, e, a_max=a_max):
            h, v = form.speed_altitude(y, m)
            return a_max - float(e.forces(time_of(s, y), h, v)[8].alpha_rad)
        specs.append(EventSpec("alpha", g_a, "stop",
                               lambda s, y, m, e, a=a_max: f"angle of attack above {math.degrees(a):.3g} deg"))
    v_min = _limit_value(limits, "speed_min_mps")
    if "speed_min" in enabled and v_min is not None:
        specs.append(EventSpec("speed_min", lambda s, y, m, e, v=v_min: form.speed_altitude(y, m)[1] - v, "stop",
                               lambda s, y, m, e, v=v_min: f"speed below speed_min = {v:g} m/s"))
    if "mass" in enabled:
        floor = mass_floor_kg(env.aircraft)
        specs.append(EventSpec("mass", lambda s, y, m, e, f=floor: _mass(form, y) - f, "stop",
                               lambda s, y, m, e, f=floor: f"mass fell to {f:g} kg (the aircraft's empty mass; "
                                                           "fuel exhausted)" if f > 0.0 else
                               "mass fell to zero (the fuel flow used up the whole mass)"))
    return specs


def mass_floor_kg(aircraft: Any) -> float:
    """The mass below which a run stops: the aircraft's ``empty_mass_kg`` if it has one, else 0."""
    v = getattr(aircraft, "empty_mass_kg", None)
    return 0.0 if v is None else float(v)


def _mass(form: Formulation, y: np.ndarray) -> float:
    return float(y[form.state_names.index("mass_kg")])


# ------------------------------------------------------------------------------------------------
# recording

def heading_rate_times_sin_gamma(st: StandardState, f: tuple, env: Env) -> float:
    """chi' sin(gamma) from the force balance: tan(gamma) (q_w sin(mu) + r_w cos(mu)) (eqs. 2.14-2.15).

    At the vertical (|cos γ| < 1e-12) it is 0 when the bracket vanishes (in-plane flight) and
    undefined otherwise: NaN is returned there (the heading rate is unbounded), never a
    made-up finite number.
    """
    T, D, L, Q, eps = f[0], f[1], f[2], f[3], f[4]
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


_STD_KEYS = ("x_m", "y_m", "h_m", "speed_mps", "heading_rad", "flight_path_rad", "bank_rad", "mass_kg")


class _Recorder:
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
        std = form.standard_arrays(s, Y, mode, env) if form.independent == "time" else None
        fr = None
        if std is not None:
            t = np.asarray(s, dtype=float)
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

        from ..rotation.angles import wrap_angle as wrap
        t = col["t"]
        return FlightTrajectory(
            formulation=name, status=status, reason=reason, t_end_s=float(t[-1]), t_s=t,
            x_m=col["x_m"], y_m=col["y_m"], h_m=col["h_m"], speed_mps=col["speed_mps"],
            heading_rad=wrap(col["heading_rad"]), flight_path_rad=col["flight_path_rad"],
            bank_rad=wrap(col["bank_rad"]), quat=q, mass_kg=col["mass_kg"], epsilon=eps, events=events,
            extras={k: np.concatenate(v) if v else np.zeros(0) for k, v in self.extra.items()},
            states=np.concatenate(self.chunks["states"]), state_names=tuple(self.form.state_names),
            settings=settings)


# ------------------------------------------------------------------------------------------------
# the driver
# ------------------------------------------------------------------------------------------------

def _check_controls(form: Formulation, controls: Any) -> None:
    for name in ("lift_coefficient", "throttle"):
        if not callable(getattr(controls, name, None)):
            raise InputError(f"controls: missing callable {name}(t)")
    if form.control == "roll_rate":
        if not getattr(controls, "has_roll_rate", callable(getattr(controls, "roll_rate_rps", None))):
            raise InputError(f"controls: formulation {form.name!r} needs a roll-rate history "
                             "(controls.roll_rate_rps); convert a bank history with "
                             "allattitude.flight.conversions.bank_to_roll_rate")
    else:
        if not getattr(controls, "has_bank", callable(getattr(controls, "bank_rad", None))):
            raise InputError(f"controls: formulation {form.name!r} needs a bank-angle history "
                             "(controls.bank_rad); convert a roll-rate history with "
                             "allattitude.flight.conversions.roll_rate_to_bank")


def simulate(formulation: str, aircraft: Any, initial: Any, controls: Any, duration_s: float, step_s: float, *,
             integrator: str = "rk4", adaptive: bool = False, normalize: bool = True,
             events: Sequence[str] = COMMON_EVENTS, t0_s: float = 0.0, rtol: float = 1e-9, atol: float = 1e-9,
             max_steps: int | None = None, gravity_mps2: float = G0_MPS2, thrust_sideslip_rad: float = 0.0,
             backend: str = "compiled", thrust_factor: float = 1.0, **options: Any) -> FlightTrajectory:
    """Fly ``controls`` from ``initial`` with one formulation.

    Parameters
    ----------
    formulation : str
        One of :func:`list_formulations`.
    aircraft : Aircraft
        Anything with ``forces(h_m, speed_mps, lift_coefficient, throttle)``
        (FLIGHT_API.md); ``mass_kg`` and ``limits`` are used when present.
    initial : InitialState
        x_m, y_m, h_m, speed_mps, heading_rad, flight_path_rad, bank_rad,
        mass_kg (None -> aircraft.mass_kg). Bank-controlled formulations take
        their bank from the schedule; ``initial.bank_rad`` sets the initial
        attitude of the roll-rate formulation.
    controls : ControlSchedule
        ``lift_coefficient(t)``, ``throttle(t)`` and ``bank_rad(t)`` (bank
        formulations; this is the continuous dummy control mu* of thesis
        Fig. 12) or ``roll_rate_rps(t)`` (quaternion).
    duration_s, step_s : float
        Run length [s] and step (output interval in adaptive mode; tau step
        for ``regularized``). Time-based runs end exactly at ``duration_s``:
        when it is not a multiple of ``step_s`` the last step is shortened, and
        a ``step_s`` longer than ``duration_s`` becomes a single step.
    integrator : str
        Fixed: "rk4", "euler", "rk2" (midpoint), "heun" -- the explicit tableaux of
        :mod:`allattitude.integrate`. Adaptive: see module docstring.
    adaptive : bool
        Use scipy's ``solve_ivp`` with error control.
    normalize : bool
        Quaternion normalization between steps (quaternion formulation only).
    events : sequence of str
        Enabled common events, subset of :data:`COMMON_EVENTS`. The
        formulation's own events (singularity, switching, crossing) are always on.
    rtol, atol : float
        Adaptive tolerances.
    thrust_factor : float
        Multiplies thrust and fuel flow of the scheduled throttle (> 0; default 1). The
        recorded ``throttle`` is the scheduled one.
    backend : {"compiled", "python"}
        Fixed-step runs: ``"compiled"`` (default) takes the steps in which no event is
        pending in compiled code (:mod:`allattitude.flight._kernel`; formulations quaternion,
        euler and vertical_plane with a library aircraft and a ControlSchedule), the rest in
        Python; ``"python"`` takes every step in Python (the reference path). Results agree
        to rounding. ``settings["backend"]`` says which ran.
    The run stops (``mass`` event) where the mass falls to the aircraft's ``empty_mass_kg``
    (0 if it defines none): a negative mass is never integrated.
    **options
        Formulation options (e.g. ``singular_cos_tol``, ``vertical_handling``,
        ``switch_to_set2_deg``); unknown names raise InputError.

    Returns
    -------
    FlightTrajectory
    """
    choose("formulation", formulation, list_formulations(), "formulation")
    duration_s = positive_float(duration_s, "duration_s", StepSizeError)
    step_s = positive_float(step_s, "step_s", StepSizeError)
    t0_s = _finite(t0_s, "t0_s")
    gravity_mps2 = _finite(gravity_mps2, "gravity_mps2")
    if gravity_mps2 < 0.0:
        raise InputError(f"gravity_mps2: must be >= 0 (the weight points down, +z), got {gravity_mps2}")
    thrust_sideslip_rad = _finite(thrust_sideslip_rad, "thrust_sideslip_rad")
    thrust_factor = positive_float(thrust_factor, "thrust_factor")
    if adaptive:
        rtol = positive_float(rtol, "rtol")
        atol = positive_float(atol, "atol")
    if max_steps is not None:
        m_steps = _finite(max_steps, "max_steps")
        if m_steps < 1 or m_steps != int(m_steps):
            raise InputError(f"max_steps: must be a positive integer, got {max_steps!r}")
        max_steps = int(m_steps)
    if step_s > duration_s and formulation != "regularized":
        step_s = duration_s
    if isinstance(events, str):  # one name, not a sequence of one-letter names
        events = (events,)
    for e in events:
        choose("events", e, COMMON_EVENTS, "event")
    choose("backend", backend, BACKENDS, "backend")
    if formulation == "quaternion":
        options.setdefault("normalize", normalize)
    form = get_formulation(formulation, **options)
    form.adaptive = bool(adaptive)
    _check_controls(form, controls)
    if adaptive:
        choose("integrator", integrator, ADAPTIVE_INTEGRATORS, "adaptive integrator")
    else:
        choose("integrator", integrator, FIXED_INTEGRATORS, "fixed-step integrator")
    phi_schedule = options.get("phi_schedule")
    env = Env(aircraft=aircraft, controls=controls, g=float(gravity_mps2),
              thrust_sideslip_rad=float(thrust_sideslip_rad), phi_schedule=phi_schedule,
              thrust_factor=float(thrust_factor))
    mass = getattr(initial, "mass_kg", None)
    if mass is None:
        mass = getattr(aircraft, "mass_kg")
    mass = positive_float(mass, "initial.mass_kg")
    y0, mode0 = form.initial(initial, mass, env, float(t0_s))
    h0, v0 = form.speed_altitude(y0, mode0)
    try:  # a start outside the force model (e.g. above the atmosphere) is bad input, not a limit event
        env.forces(float(t0_s), h0, v0)
    except AllAttitudeError as exc:
        raise type(exc)(f"initial state: {exc}") from None
    settings = {"formulation": formulation, "integrator": integrator, "adaptive": bool(adaptive),
                "step_s": step_s, "duration_s": duration_s, **{k: v for k, v in form.options.items()
                                                               if not callable(v)}}
    if adaptive:
        settings.update(rtol=rtol, atol=atol)
    driver = _Driver(form, env, list(events), duration_s, step_s, float(t0_s), integrator, adaptive,
                     rtol, atol, max_steps)
    if backend == "compiled" and not adaptive:
        from ._fast import FastForward

        driver.fast = FastForward.build(driver)
    settings["backend"] = "compiled" if driver.fast is not None else "python"
    return driver.run(y0, mode0, settings)


def _finite(x: Any, name: str) -> float:
    """``x`` as a finite float, else :class:`NonFiniteError` / :class:`InputError` naming ``name``."""
    if isinstance(x, bool):
        raise InputError(f"{name}: expected a number, got {x!r}")
    try:
        v = float(x)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected a number, got {x!r}") from None
    if not math.isfinite(v):
        raise NonFiniteError(f"{name}: must be finite, got {v}")
    return v


class _Stop(Exception):
    def __init__(self, status: str, reason: str):
        super().__init__(reason)
        self.status, self.reason = status, reason


def _fast_event_kind(index: int, form: Formulation, mode: Mode) -> str:
    from ._fast import EVENT_KINDS

    return EVENT_KINDS[index] if index < len(EVENT_KINDS) else form.events(mode)[0].kind


def _stepper(integrator: str) -> Callable:
    """One explicit RK step of the named tableau (:func:`allattitude.integrate.explicit.rk_step`)."""
    from ..integrate import get_tableau
    from ..integrate.explicit import rk_step

    tab = get_tableau(integrator)
    return lambda f, s, y, h: rk_step(f, s, y, h, tab)


def _safe(fn: Callable, *a: Any) -> float:
    """Evaluate an event function; non-finite or failing evaluations count as 'beyond' (-inf)."""
    try:
        with np.errstate(all="ignore"):
            v = float(fn(*a))
    except (AllAttitudeError, ZeroDivisionError, FloatingPointError, ValueError, OverflowError):
        return -math.inf
    return v if math.isfinite(v) else -math.inf


class _Driver:
    def __init__(self, form, env, events, duration_s, step_s, t0_s, integrator, adaptive, rtol, atol, max_steps):
        self.form, self.env = form, env
        self.enabled = events
        self.duration_s, self.step_s, self.t0_s = duration_s, step_s, t0_s
        self.t_end = t0_s + duration_s
        self.integrator, self.adaptive = integrator, adaptive
        self.rtol, self.atol = rtol, atol
        n_nominal = duration_s / step_s
        self.max_steps = int(max_steps) if max_steps is not None else int(20 * n_nominal + 20000)
        self.events: list[Event] = []
        self.rec = _Recorder(form, env)
        self.time_based = form.independent == "time"
        self.n_evals = 0
        self.fast = None  # compiled fast-forward (allattitude.flight._fast), set by simulate()

    # -- event set for the current mode --------------------------------------------------------
    def specs(self, mode: Mode) -> list[EventSpec]:
        specs = _common_event_specs(self.form, self.env, self.enabled) + self.form.events(mode)
        if not self.time_based:
            specs.append(EventSpec("duration", lambda s, y, m, e: self.t_end - self.form.time_of(s, y), "complete",
                                   lambda s, y, m, e: f"reached duration {self.duration_s:g} s"))
        return specs

    def f(self, mode: Mode) -> Callable:
        form, env = self.form, self.env

        def fun(s, y):
            with np.errstate(all="ignore"):
                return form.deriv(s, y, mode, env)
        return fun

    def _event_text(self, spec: EventSpec, s, y, mode) -> str:
        try:
            return spec.describe(s, y, mode, self.env) if spec.describe else spec.kind
        except Exception as exc:  # the description must never hide the event itself
            return f"{spec.kind} ({exc})"

    def _apply(self, spec: EventSpec, s: float, y: np.ndarray, mode: Mode) -> tuple[np.ndarray, Mode]:
        t = self.form.time_of(s, y)
        detail = self._event_text(spec, s, y, mode)
        if spec.action in ("fail", "stop", "complete"):
            self.events.append(Event(t, spec.kind, detail))
            self.rec.add(s, y, mode, self._eps(s, y, mode))
            status = {"fail": "failed", "stop": "stopped", "complete": "completed"}[spec.action]
            raise _Stop(status, detail if spec.action != "fail" else f"{spec.kind}: {detail}")
        y2, mode2, more, kind = self.form.handle(spec.kind, s, y, mode, self.env)
        self.events.append(Event(t, kind or spec.kind, f"{detail}; {more}" if more else detail))
        return y2, mode2

    def _eps(self, s, y, mode) -> float | None:
        if self.form.name != "quaternion":
            return None
        q = y[4:8]
        return float(q @ q) - 1.0

    # -- run -----------------------------------------------------------------------------------
    def run(self, y0: np.ndarray, mode0: Mode, settings: dict) -> FlightTrajectory:
        s, y, mode = self.t0_s, np.array(y0, dtype=float), mode0
        # events already "beyond" at the start
        for spec in self.specs(mode):
            if spec.kind == "duration":
                continue
            if _safe(spec.fn, s, y, mode, self.env) <= 0.0:
                if spec.action == "fail":
                    raise SingularityError(f"formulation {self.form.name!r} cannot start from this state "
                                           f"({spec.kind}: {self._event_text(spec, s, y, mode)}); "
                                           "use a singularity-free formulation such as 'quaternion'")
                if spec.action in ("stop",):
                    self.rec.add(s, y, mode, self._eps(s, y, mode))
                    detail = self._event_text(spec, s, y, mode)
                    self.events.append(Event(self.form.time_of(s, y), spec.kind, detail + " (at start)"))
                    return self.rec.build(self.form.name, "stopped", detail + " (at start)", self.events, settings)
        self.rec.add(s, y, mode, self._eps(s, y, mode))
        try:
            if self.adaptive:
                status, reason = self._run_adaptive(s, y, mode)
            else:
                status, reason = self._run_fixed(s, y, mode)
        except _Stop as stop:
            status, reason = stop.status, stop.reason
        return self.rec.build(self.form.name, status, reason, self.events, settings)

    def _fail_runtime(self, s, y, mode, text):
        t = self.form.time_of(s, y)
        self.events.append(Event(t, "integration_failure", text))
        raise _Stop("failed", f"integration_failure at t = {t:.6g} s: {text}")

    # -- fixed step ----------------------------------------------------------------------------
    def _run_fixed(self, s, y, mode):
        step = self.step_s
        stepper = _stepper(self.integrator)
        form, env = self.form, self.env
        k_grid = 0  # index of the last grid point reached
        specs = self.specs(mode)
        g_old = [_safe(sp.fn, s, y, mode, env) for sp in specs]
        n = 0
        while True:
            if self.fast is not None:
                # compiled steps up to the next one that needs this loop (event, failure, budget)
                moved, s, y, k_grid, n, event = self.fast.advance(s, y, k_grid, n, mode)
                if event is not None:  # located in compiled code: apply it as the loop below would
                    index, h_e, y_e = event
                    kind = _fast_event_kind(index, form, mode)
                    sp = next(q for q in specs if q.kind == kind)
                    self._apply(sp, s + h_e, y_e, mode)  # every kernel formulation's event ends the run
                    raise AssertionError(f"compiled event {kind!r} did not end the run")  # pragma: no cover
                if moved:
                    g_old = [_safe(sp.fn, s, y, mode, env) for sp in specs]
            if self.time_based and s >= self.t_end - 1e-12 * max(1.0, abs(self.t_end)):
                return "completed", f"reached duration {self.duration_s:g} s"
            n += 1
            if n > self.max_steps:
                self._fail_runtime(s, y, mode, f"more than {self.max_steps} steps")
            s_next_grid = self.t0_s + (k_grid + 1) * step
            if s_next_grid - s <= 1e-9 * step:
                k_grid += 1
                s_next_grid = self.t0_s + (k_grid + 1) * step
            if self.time_based:
                s_next_grid = min(s_next_grid, self.t_end)
            h_nom = s_next_grid - s
            h, mode = form.propose_step(s, y, mode, env, h_nom)
            fun = self.f(mode)
            try:
                y_new = stepper(fun, s, y, h)
            except AllAttitudeError as exc:
                y_new = np.full_like(y, np.nan)
                err = str(exc)
            else:
                err = ""
            g_new = [(_safe(sp.fn, s + h, y_new, mode, env) if np.all(np.isfinite(y_new)) else -math.inf)
                     for sp in specs]
            # earliest triggered event inside this step
            best = None
            for i, sp in enumerate(specs):
                if g_old[i] > 0.0 and g_new[i] <= 0.0:
                    h_e, y_e, genuine = self._locate(stepper, fun, sp, s, y, mode, h, g_old[i])
                    # a "root" bounded only by failed evaluations is the failure itself, not this event
                    if genuine and (best is None or h_e < best[0]):
                        best = (h_e, y_e, sp)
            if best is not None:
                h_e, y_e, sp = best
                y_e, eps_e = form.post_step(s + h_e, y_e, mode, env) if sp.action in ("switch", "cross") else (y_e, None)
                if not np.all(np.isfinite(y_e)):
                    self._fail_runtime(s, y, mode, f"non-finite state while locating event {sp.kind}")
                s = s + h_e
                if sp.action in ("switch", "cross"):
                    self.rec.add(s, y_e, mode, eps_e)
                y, mode = self._apply(sp, s, y_e, mode)
                self.rec.add(s, y, mode, self._eps(s, y, mode))
                specs = self.specs(mode)
                g_old = [_safe(q.fn, s, y, mode, env) for q in specs]
                continue
            if not np.all(np.isfinite(y_new)):
                self._fail_runtime(s, y, mode, err or "state became non-finite")
            y_new, eps = form.post_step(s + h, y_new, mode, env)
            s = s + h
            if abs(s - s_next_grid) <= 1e-9 * step:
                s = s_next_grid
                k_grid += 1
            elif s > s_next_grid:  # a formulation took a longer step (regularized near the vertical)
                k_grid = int(math.floor((s - self.t0_s) / step + 1e-9))
            y = y_new
            kind, mode = form.after_accept(s, y, mode, env, h)
            if kind is not None:
                spec = next((q for q in form.events(mode) if q.kind == kind),
                            EventSpec(kind, lambda *a: 0.0, "cross"))
                self.rec.add(s, y, mode, eps)
                y, mode = self._apply(spec, s, y, mode)
                self.rec.add(s, y, mode, self._eps(s, y, mode))
                specs = self.specs(mode)
                g_old = [_safe(q.fn, s, y, mode, env) for q in specs]
                continue
            self.rec.add(s, y, mode, eps)
            g_old = g_new

    def _locate(self, stepper, fun, spec, s, y, mode, h, g_a):
        """Illinois root finding on the sub-step length; returns (h_e, y_e, genuine) with g(y_e) <= 0.

        ``genuine`` is False when the bracket end is a failed (non-finite) evaluation.
        """
        env = self.env
        a, fa = 0.0, g_a
        b, yb = h, None
        fb = -math.inf
        side = 0
        try:
            y_b = stepper(fun, s, y, h)
        except AllAttitudeError:
            y_b = np.full_like(y, np.nan)
        fb = _safe(spec.fn, s + h, y_b, mode, env) if np.all(np.isfinite(y_b)) else -math.inf
        yb = y_b
        tol = 1e-12 * max(1.0, abs(s)) + 1e-10 * h
        for _ in range(80):
            if b - a <= tol:
                break
            if math.isfinite(fb):
                c = b - fb * (b - a) / (fb - fa)
                if not (a < c < b):
                    c = 0.5 * (a + b)
            else:
                c = 0.5 * (a + b)
            try:
                y_c = stepper(fun, s, y, c)
            except AllAttitudeError:
                y_c = np.full_like(y, np.nan)
            fc = _safe(spec.fn, s + c, y_c, mode, env) if np.all(np.isfinite(y_c)) else -math.inf
            if fc > 0.0:
                a, fa = c, fc
                if side == -1 and math.isfinite(fb):
                    fb *= 0.5
                side = -1
            else:
                b, fb, yb = c, fc, y_c
                if side == 1:
                    fa *= 0.5
                side = 1
            if fc == 0.0:
                break
        genuine = yb is not None and bool(np.all(np.isfinite(yb))) and math.isfinite(fb)
        return b, yb, genuine

    # -- adaptive ------------------------------------------------------------------------------
    def _run_adaptive(self, s, y, mode):
        from scipy.integrate import solve_ivp

        method = ADAPTIVE_INTEGRATORS[self.integrator]
        form, env = self.form, self.env
        step = self.step_s
        next_k = 1
        s_max = self.t_end if self.time_based else self.t0_s + 1e4 * self.duration_s + 1e3 * step
        n_seg = 0
        while True:
            n_seg += 1
            if n_seg > 10000:
                self._fail_runtime(s, y, mode, "more than 10000 event segments")
            specs = self.specs(mode)
            armed, funcs = [], []
            for sp in specs:
                # direction -1: an event that starts <= 0 (just handled) fires only after re-arming (> 0)
                def ev(s_, y_, sp=sp, mode=mode):
                    v = _safe(sp.fn, s_, y_, mode, env)
                    return v if math.isfinite(v) else -1e300
                ev.terminal = True
                ev.direction = -1
                armed.append(sp)
                funcs.append(ev)
            if s >= s_max - 1e-12 * max(1.0, abs(s_max)):
                return "completed", f"reached duration {self.duration_s:g} s"
            fun0 = self.f(mode)
            budget = 40 * self.max_steps

            def fun(s_, y_, fun0=fun0):
                self.n_evals += 1
                if self.n_evals > budget:
                    raise IntegrationError(f"more than {budget} right-hand-side evaluations")
                return fun0(s_, y_)
            try:
                sol = solve_ivp(fun, (s, s_max), y, method=method, events=funcs or None, dense_output=True,
                                rtol=self.rtol, atol=self.atol)
            except AllAttitudeError as exc:
                self._fail_runtime(s, y, mode, str(exc))
            s_stop = float(sol.t[-1])
            # dense samples on the grid inside this segment
            if self.time_based:
                while self.t0_s + next_k * step < s_stop - 1e-12 * step:
                    sk = self.t0_s + next_k * step
                    yk = sol.sol(sk)
                    self.rec.add(sk, yk, mode, self._eps(sk, yk, mode))
                    next_k += 1
            else:
                # independent variable tau: sample on a uniform grid in physical time t = y[time]
                it = len(form.state_names) - 1 if form.state_names[-1] == "t_s" else None
                ts = sol.y[it] if it is not None else sol.t
                while it is not None and self.t0_s + next_k * step < ts[-1] - 1e-12 * step:
                    tk = self.t0_s + next_k * step
                    tau = float(np.interp(tk, ts, sol.t))
                    for _ in range(4):  # Newton on t(tau) = tk, dt/dtau from the RHS
                        yk = sol.sol(tau)
                        rate = float(fun0(tau, yk)[it])
                        if rate <= 0.0:
                            break
                        tau -= (float(yk[it]) - tk) / rate
                    yk = sol.sol(tau)
                    self.rec.add(tau, yk, mode, self._eps(tau, yk, mode))
                    next_k += 1
            if sol.status == -1:
                self._fail_runtime(s_stop, sol.y[:, -1], mode, f"solve_ivp: {sol.message}")
            if sol.status == 1:
                # earliest event
                times = [(te[0], i) for i, te in enumerate(sol.t_events) if len(te)]
                t_e, i = min(times)
                y_e = sol.y_events[i][0]
                sp = armed[i]
                s = float(t_e)
                if sp.action == "cross":
                    s, y_e = form.approach(sp.kind, s, np.array(y_e, dtype=float), mode, env)
                if sp.action in ("switch", "cross"):
                    y_e, _ = form.post_step(s, y_e, mode, env)
                y, mode = self._apply(sp, s, np.array(y_e, dtype=float), mode)
                self.rec.add(s, y, mode, self._eps(s, y, mode))
                continue
            # reached s_max
            s, y = s_stop, sol.y[:, -1]
            y, _ = form.post_step(s, y, mode, env)
            self.rec.add(s, y, mode, self._eps(s, y, mode))
            if self.time_based:
                return "completed", f"reached duration {self.duration_s:g} s"
            self._fail_runtime(s, y, mode, "independent variable range exhausted before the duration was reached")


# ------------------------------------------------------------------------------------------------
# FLIGHT_API.md names for the mu <-> p_w conversions (implemented in flight/conversions.py)
# ------------------------------------------------------------------------------------------------

def bank_history_to_roll_rate(traj: FlightTrajectory) -> tuple[np.ndarray, np.ndarray]:
    """(t_s, p_w) along a trajectory: the exact implied roll rate recorded by simulate().

    For a bank-controlled run this is ``mu*' - chi' sin(gamma)`` from the force balance; for a
    roll-rate run it is the flown p_w. See :mod:`allattitude.flight.conversions`.
    """
    key = "implied_roll_rate_rps" if "implied_roll_rate_rps" in traj.extras else "roll_rate_rps"
    return np.asarray(traj.t_s, dtype=float), np.asarray(traj.extras[key], dtype=float)


def roll_rate_history_to_bank(traj: FlightTrajectory) -> tuple[np.ndarray, np.ndarray]:
    """(t_s, mu*) along a trajectory: the continuous dummy bank (true bank unwrapped by half turns)."""
    from .conversions import unwrap_half_turns

    mu = unwrap_half_turns(traj.bank_rad)
    return np.asarray(traj.t_s, dtype=float), mu - (mu[0] - float(traj.bank_rad[0]))
from .batch import FlightBatch, simulate_batch  # noqa: E402  (lives beside simulate)

"""A tiny stand-in aircraft and control schedule (tests, and use before the real models land).

Duck-type compatible with FLIGHT_API.md's ``Aircraft.forces`` and
``ControlSchedule``. Not a model of any real aircraft.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class StandInLimits:
    alpha_max_rad: float = np.radians(25.0)
    cl_max: float = 1.6
    load_factor_max: float = 9.0
    speed_min_mps: float = 40.0


@dataclass(frozen=True)
class StandInForces:
    lift_n: float
    drag_n: float
    thrust_n: float
    side_n: float
    fuel_flow_kgps: float
    thrust_aoa_rad: float
    alpha_rad: float
    mach: float


class StandInAircraft:
    """Constant-coefficient aircraft, exponential atmosphere rho = 1.225 exp(-h / 9000 m)."""

    def __init__(self, mass_kg=15000.0, wing_area_m2=50.0, cl_alpha_per_rad=3.5, cd0=0.02, k_induced=0.1,
                 thrust_max_n=60000.0, thrust_incidence_rad=0.0, isp_s=None, side_force_n=0.0,
                 limits=StandInLimits()):
        self.name = "standin"
        self.mass_kg = mass_kg
        self.wing_area_m2 = wing_area_m2
        self.cl_alpha = cl_alpha_per_rad
        self.cd0, self.k = cd0, k_induced
        self.thrust_max_n = thrust_max_n
        self.thrust_incidence_rad = thrust_incidence_rad
        self.isp_s = isp_s
        self.side_force_n = side_force_n
        self.limits = limits

    def forces(self, h_m, speed_mps, lift_coefficient, throttle):
        rho = 1.225 * np.exp(-np.asarray(h_m, dtype=float) / 9000.0)
        qbar_s = 0.5 * rho * np.asarray(speed_mps, dtype=float) ** 2 * self.wing_area_m2
        cl = np.asarray(lift_coefficient, dtype=float)
        lift = qbar_s * cl
        drag = qbar_s * (self.cd0 + self.k * cl * cl)
        thrust = np.asarray(throttle, dtype=float) * self.thrust_max_n
        alpha = cl / self.cl_alpha
        fuel = thrust / (self.isp_s * 9.80665) if self.isp_s else 0.0 * thrust
        side = self.side_force_n + 0.0 * thrust
        a = 340.0
        return StandInForces(lift, drag, thrust, side, fuel, alpha + self.thrust_incidence_rad, alpha,
                             np.asarray(speed_mps, dtype=float) / a)


class StandInSchedule:
    """Piecewise-linear nodal-point controls; values held outside [t0, t_end]."""

    def __init__(self, t_s, lift_coefficient, throttle, bank_rad=None, roll_rate_rps=None):
        self.t = np.asarray(t_s, dtype=float)
        self._cl = np.asarray(lift_coefficient, dtype=float)
        self._thr = np.asarray(throttle, dtype=float)
        self._bank = None if bank_rad is None else np.asarray(bank_rad, dtype=float)
        self._p = None if roll_rate_rps is None else np.asarray(roll_rate_rps, dtype=float)
        self.has_bank = self._bank is not None
        self.has_roll_rate = self._p is not None
        self.t_end_s = float(self.t[-1])

    def lift_coefficient(self, t):
        return np.interp(t, self.t, self._cl)

    def throttle(self, t):
        return np.interp(t, self.t, self._thr)

    def bank_rad(self, t):
        if self._bank is None:
            raise AttributeError("no bank history")
        return np.interp(t, self.t, self._bank)

    def roll_rate_rps(self, t):
        if self._p is None:
            raise AttributeError("no roll-rate history")
        return np.interp(t, self.t, self._p)


@dataclass
class StandInInitial:
    x_m: float = 0.0
    y_m: float = 0.0
    h_m: float = 3000.0
    speed_mps: float = 200.0
    heading_rad: float = 0.0
    flight_path_rad: float = 0.0
    bank_rad: float = 0.0
    mass_kg: float | None = None

"""A tiny stand-in aircraft for the flight tests (exponential atmosphere, constant coefficients,
optional side force), duck-type compatible with ``Aircraft.forces``; controls and initial states
are the library's own classes.  Not a model of any real aircraft.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from allattitude.flight.controls import ControlSchedule
from allattitude.flight.state import InitialState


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


def StandInSchedule(t_s, lift_coefficient, throttle, bank_rad=None, roll_rate_rps=None):
    """Piecewise-linear nodal-point controls: the library's ControlSchedule."""
    return ControlSchedule(t_s, lift_coefficient, throttle, bank_rad=bank_rad, roll_rate_rps=roll_rate_rps)


def StandInInitial(**kw):
    """The library's InitialState with the stand-in's defaults (3 km, 200 m/s, level)."""
    return InitialState(**{"h_m": 3000.0, "speed_mps": 200.0, **kw})

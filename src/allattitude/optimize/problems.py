"""Registered problems: each with its defaults written here, in the problem definition.

``min-time-climb``
    Bryson, Desai & Hoffman (1969) F-4 minimum time to climb, as published with the same data
    elsewhere (YAPSS, PSOPT, Dymos's Bryson variant): h 0 -> 19 994.88 m (65 600 ft),
    V 129.314 -> 295.092 m/s (424.26 -> 968.148 ft/s), gamma 0 -> 0, m0 = 19 050.864 kg
    (42 000 lb), full throttle, wings level, in the vertical plane.  Control: the lift
    coefficient (thrust along the body axis at alpha = CL / CL_alpha), bounded through the angle of attack |alpha| <= 20 deg (PSOPT's bound) as a path
    constraint; t_f in [100, 500] s.  Altitude is kept in [0, 21 000] m and Mach in [0.1, 1.8]
    (the range of the aerodynamic tables, so that no table is read beyond its data).
    Published optima: 320.45 s (YAPSS), 321.0 s (Dymos), 318.81 s (PSOPT, trapezoidal).
"""

from __future__ import annotations

from typing import Callable

from ..constants import FT_TO_M, LB_TO_KG
from ..errors import UnknownNameError
from ..flight.state import InitialState
from .problem import Problem

__all__ = ["get_problem", "list_problems", "PROBLEMS"]


def _min_time_climb() -> Problem:
    return Problem(
        name="min-time-climb",
        description="F-4 minimum time to climb (Bryson, Desai & Hoffman 1969): 0 -> 19 995 m, "
                    "Mach 0.38 -> 1 (129.3 -> 295.1 m/s), level at both ends, full throttle",
        formulation="vertical_plane",
        # the published English-unit statement, converted exactly
        initial=InitialState(h_m=0.0, speed_mps=424.26 * FT_TO_M, heading_rad=0.0, flight_path_rad=0.0,
                             bank_rad=0.0, mass_kg=42000.0 * LB_TO_KG),
        final={"h_m": 65600.0 * FT_TO_M, "speed_mps": 968.148 * FT_TO_M, "flight_path_deg": 0.0},
        bounds={"alpha_deg": (-20.0, 20.0), "lift_coefficient": (-2.0, 2.0), "h_m": (0.0, 21000.0),
                "mach": (0.1, 1.8), "duration_s": (100.0, 500.0)},
        controls={"throttle": 1.0, "bank_deg": 0.0},
        objective="min_time",
        nodes=30,
        guess="energy",
        tolerances={"h_m": 50.0, "speed_mps": 2.0, "angle_deg": 1.0},
    )


#: name -> builder (a builder, so that every call returns a fresh Problem).
PROBLEMS: dict[str, Callable[[], Problem]] = {"min-time-climb": _min_time_climb}


def list_problems() -> list[str]:
    return sorted(PROBLEMS)


def get_problem(name: str) -> Problem:
    """The registered problem ``name`` (UnknownNameError listing the names otherwise)."""
    try:
        return PROBLEMS[name]()
    except KeyError:
        raise UnknownNameError(f"unknown problem {name!r}; registered: {', '.join(list_problems())}") from None



"""Initial state of a point-mass flight path (SI, NED flat earth, wind-axis angles)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..errors import InputError, NonFiniteError

__all__ = ["InitialState"]


@dataclass(frozen=True)
class InitialState:
    """Initial point-mass state.

    Attributes
    ----------
    x_m, y_m : float
        North and east position (m).
    h_m : float
        Altitude (m), h = -z.
    speed_mps : float
        Airspeed V (m/s), > 0.
    heading_rad : float
        Heading chi (rad), 3-2-1 wind-axis yaw.
    flight_path_rad : float
        Flight-path angle gamma (rad), |gamma| <= pi/2.
    bank_rad : float
        Bank angle mu (rad), 3-2-1 wind-axis roll.
    mass_kg : float or None
        Initial mass (kg); None means "the aircraft's ``mass_kg``" (see :meth:`resolved_mass_kg`).

    Raises
    ------
    NonFiniteError
        A value is NaN or infinite.
    InputError
        speed_mps <= 0, |flight_path_rad| > pi/2, or mass_kg <= 0.
    """

    x_m: float = 0.0
    y_m: float = 0.0
    h_m: float = 0.0
    speed_mps: float = 100.0
    heading_rad: float = 0.0
    flight_path_rad: float = 0.0
    bank_rad: float = 0.0
    mass_kg: float | None = None

    def __post_init__(self) -> None:
        for name in ("x_m", "y_m", "h_m", "speed_mps", "heading_rad", "flight_path_rad", "bank_rad", "mass_kg"):
            value = getattr(self, name)
            if value is None and name == "mass_kg":
                continue
            if isinstance(value, bool):
                raise InputError(f"{name}: expected a number, got bool {value!r}")
            try:
                v = float(value)
            except (TypeError, ValueError):
                raise InputError(f"{name}: expected a number, got {value!r}") from None
            if not math.isfinite(v):
                raise NonFiniteError(f"{name}: must be finite, got {v}")
            object.__setattr__(self, name, v)
        if self.speed_mps <= 0.0:
            raise InputError(f"speed_mps: must be > 0, got {self.speed_mps}")
        if abs(self.flight_path_rad) > math.pi / 2 + 1e-12:
            raise InputError(f"flight_path_rad: |gamma| must be <= pi/2, got {self.flight_path_rad}")
        if self.mass_kg is not None and self.mass_kg <= 0.0:
            raise InputError(f"mass_kg: must be > 0, got {self.mass_kg}")

    def resolved_mass_kg(self, aircraft: Any) -> float:
        """``mass_kg`` if given, else ``aircraft.mass_kg``."""
        return float(aircraft.mass_kg) if self.mass_kg is None else self.mass_kg

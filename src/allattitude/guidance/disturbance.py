"""What makes the flown aircraft differ from the plan's model: the disturbance source of the loop.

The guidance loop plans in still air with the nominal aircraft; the plant (the simulator) flies
with a :class:`Disturbance`.  Until the flight core takes wind and turbulence (issue 21 items 1-2),
the sources are an initial-state error (given, or drawn from a seed) and a thrust mismatch
(``simulate``'s ``thrust_factor``: thrust and fuel flow times the factor); ``simulate_options`` is
passed through to the plant's ``simulate`` calls as they are, so a wind or turbulence argument can be
given once the simulator has one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Mapping

import numpy as np

from .._validate import finite_float, positive_float
from ..errors import ConfigError
from ..flight.state import InitialState

__all__ = ["Disturbance", "INITIAL_KEYS"]

#: Initial-state entries a disturbance may offset, in user units -> (InitialState field, factor to SI).
INITIAL_KEYS = {"x_m": ("x_m", 1.0), "y_m": ("y_m", 1.0), "h_m": ("h_m", 1.0), "speed_mps": ("speed_mps", 1.0),
                "heading_deg": ("heading_rad", math.pi / 180.0),
                "flight_path_deg": ("flight_path_rad", math.pi / 180.0),
                "bank_deg": ("bank_rad", math.pi / 180.0), "mass_kg": ("mass_kg", 1.0)}


def _checked_map(values: Mapping[str, Any], what: str, *, positive: bool) -> dict[str, float]:
    if not isinstance(values, Mapping):
        raise ConfigError(f"disturbance.{what}: expected a mapping of key -> number, got {type(values).__name__}")
    out = {}
    for k, v in values.items():
        if k not in INITIAL_KEYS:
            raise ConfigError(f"disturbance.{what}.{k}: unknown key (allowed: {', '.join(INITIAL_KEYS)})")
        name = f"disturbance.{what}.{k}"
        out[k] = positive_float(v, name, ConfigError) if positive else finite_float(v, name, ConfigError)
    return out


@dataclass(frozen=True)
class Disturbance:
    """The plant's departure from the planning model.

    Attributes
    ----------
    initial_offset : mapping
        Added to the nominal initial state (keys :data:`INITIAL_KEYS`, user units: m, m/s, deg, kg).
    initial_sigma : mapping
        Standard deviations of a Gaussian initial error drawn from the flight's seed (same keys), added
        to ``initial_offset``.
    thrust_factor : float
        The plant's thrust and fuel flow are this times the model's (> 0; 1 = none).
    simulate_options : mapping
        Further keyword arguments of the plant's ``simulate`` calls (e.g. a wind field once the flight
        core takes one); the planning model never sees them.

    Raises
    ------
    ConfigError
        An unknown key, a non-finite value, a sigma or thrust factor <= 0.
    """

    initial_offset: Mapping[str, float] = field(default_factory=dict)
    initial_sigma: Mapping[str, float] = field(default_factory=dict)
    thrust_factor: float = 1.0
    simulate_options: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "initial_offset", _checked_map(self.initial_offset, "initial_offset", positive=False))
        object.__setattr__(self, "initial_sigma", _checked_map(self.initial_sigma, "initial_sigma", positive=True))
        object.__setattr__(self, "thrust_factor", positive_float(self.thrust_factor, "disturbance.thrust_factor",
                                                                 ConfigError))
        if not isinstance(self.simulate_options, Mapping):
            raise ConfigError("disturbance.simulate_options: expected a mapping of simulate keyword -> value")
        import inspect

        from ..flight.simulate import simulate

        takes = inspect.signature(simulate).parameters
        for k in self.simulate_options:
            if k in ("thrust_factor", "t0_s", "events", "turbulence_start_m"):
                raise ConfigError(f"disturbance.simulate_options.{k}: set by the loop (use thrust_factor)")
            if k not in takes:
                raise ConfigError(f"disturbance.simulate_options.{k}: simulate() has no keyword {k!r}")
        object.__setattr__(self, "simulate_options", dict(self.simulate_options))

    @property
    def is_none(self) -> bool:
        """True when the plant is the model (no offset, no sigma, no mismatch, no options)."""
        return not (self.initial_offset or self.initial_sigma or self.simulate_options) and self.thrust_factor == 1.0

    def initial_state(self, nominal: InitialState, seed: int | None) -> tuple[InitialState, dict[str, float]]:
        """The plant's initial state and the error applied (user units).  The draws follow the sorted
        keys of ``initial_sigma`` from ``numpy.random.default_rng(seed)``; the flight path is kept
        within +/-90 deg and the speed and mass positive."""
        rng = np.random.default_rng(seed)
        error = dict(self.initial_offset)
        for k in sorted(self.initial_sigma):
            error[k] = error.get(k, 0.0) + float(rng.normal(0.0, self.initial_sigma[k]))
        changes: dict[str, float] = {}
        for k, e in error.items():
            attr, fac = INITIAL_KEYS[k]
            base = getattr(nominal, attr)
            if base is None:
                raise ConfigError("disturbance: a mass error needs the initial mass_kg resolved")
            changes[attr] = float(base) + e * fac
        if "flight_path_rad" in changes:
            changes["flight_path_rad"] = float(np.clip(changes["flight_path_rad"], -math.pi / 2, math.pi / 2))
        for attr in ("speed_mps", "mass_kg"):
            if attr in changes and changes[attr] <= 0.0:
                raise ConfigError(f"disturbance: the initial error leaves {attr} = {changes[attr]:g} (must be > 0)")
        return replace(nominal, **changes), error

    def plant_options(self) -> dict[str, Any]:
        """The plant's ``simulate`` keyword arguments."""
        return {"thrust_factor": self.thrust_factor, **self.simulate_options}

    def as_dict(self) -> dict[str, Any]:
        return {"initial_offset": dict(self.initial_offset), "initial_sigma": dict(self.initial_sigma),
                "thrust_factor": self.thrust_factor,
                "simulate_options": {k: repr(v) for k, v in self.simulate_options.items()}}


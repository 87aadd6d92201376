"""Point-mass flight paths: atmosphere, aircraft models, controls, scenarios, formulations.

Submodules (imported lazily; ``import allattitude.flight`` itself is cheap):

* :mod:`.model` -- the one flight model: tables, the ICAO atmosphere (the package's one), the
  aircraft base class and the force law (``FlightParams``), the same source on NumPy, numba and CasADi.
* :mod:`.atmosphere` -- standard atmosphere for users (ambiance's exact ICAO values, the model's).
* :mod:`.aircraft` -- F-4 (Bryson-Desai-Hoffman 1969), constant-coefficient and Mach-table aircraft.
* :mod:`.controls` -- nodal-point control histories.
* :mod:`.state` -- initial state.
* :mod:`.scenario` -- TOML scenario files.
* :mod:`.eom`, :mod:`.simulate` -- formulations (``get_model(name)``: layouts and the pure
  ``state_derivatives(x, u, p)``) and the simulation driver.
"""

from __future__ import annotations

import importlib
from typing import Any

_LAZY = {
    "Aircraft": "aircraft",
    "AircraftLimits": "aircraft",
    "Forces": "aircraft",
    "F4": "aircraft",
    "ConstantCoefficientAircraft": "aircraft",
    "TableAircraft": "aircraft",
    "get_aircraft": "aircraft",
    "aircraft_from_mapping": "scenario",
    "ControlSchedule": "controls",
    "InitialState": "state",
    "Scenario": "scenario",
    "RunConfig": "scenario",
    "load_scenario": "scenario",
    "FlightParams": "model.forces",
    "flight_params": "model.forces",
    "get_model": "eom",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

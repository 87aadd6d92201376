"""Real air: wind fields with their derivatives, and Dryden turbulence (issue 21, docs/air.md).

* :mod:`allattitude.air.wind` -- the wind evaluators, pure and branch-free over floats, NumPy
  arrays, CasADi symbols and numba: ``(w, w_t, grad)`` and ``Wdot = dW/dt + grad(W) . v``;
* :mod:`allattitude.air.models` -- the models as checked frozen dataclasses (SI), each with its
  parameter record;
* :mod:`allattitude.air.turbulence` -- the MIL-F-8785C / MIL-HDBK-1797 Dryden model: parameters
  by altitude and intensity, and seeded, chunkable, frozen-field series along the flown path;
* :mod:`allattitude.air.series` -- a wind time series added to a wind model (how turbulence along
  a flown path reaches the equations of motion);
* :mod:`allattitude.air.config` -- the strict readers of the ``[wind]`` and ``[turbulence]``
  TOML tables.

Flown by :func:`allattitude.flight.simulate.simulate` and ``simulate_batch`` (``wind=``,
``turbulence=``) and the scenario files (``[wind]``, ``[turbulence]``); docs/air.md.
"""

from __future__ import annotations

from .config import turbulence_from_table, wind_from_table
from .models import DiscreteGust, LogShear, NoWind, PowerLawShear, TabulatedWind, UniformWind, WindModel
from .turbulence import DrydenParameters, DrydenStream, DrydenTurbulence, dryden_parameters
from .wind import wind_field, wind_rate

__all__ = [
    "NoWind", "UniformWind", "PowerLawShear", "LogShear", "TabulatedWind", "DiscreteGust", "WindModel",
    "wind_field", "wind_rate",
    "DrydenParameters", "DrydenTurbulence", "DrydenStream", "dryden_parameters",
    "wind_from_table", "turbulence_from_table",
]

"""Published optima of the registered problems: the numbers the package's solutions are held against.

Defined once here; the report (:mod:`allattitude.report.parts`), the tests and the benchmarks
read them from this module.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Mapping

__all__ = ["MIN_TIME_CLIMB_REFERENCE_S", "PUBLISHED_MIN_TIME_CLIMB"]

#: Final time t_f [s] of the F-4 minimum time to climb (problem ``min-time-climb``, the Bryson, Desai &
#: Hoffman 1969 data) as published with the same data, by solver: YAPSS's example, Dymos's example, and
#: PSOPT's (trapezoidal transcription).
PUBLISHED_MIN_TIME_CLIMB: Mapping[str, float] = MappingProxyType({
    "YAPSS (Gauss pseudospectral)": 320.45,
    "Dymos": 321.0,
    "PSOPT (trapezoidal)": 318.81,
})

#: The reference of the three [s] (YAPSS): the target of the default solve is within 1 % of it.
MIN_TIME_CLIMB_REFERENCE_S: float = PUBLISHED_MIN_TIME_CLIMB["YAPSS (Gauss pseudospectral)"]

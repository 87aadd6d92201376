"""Flight quantities (h, V, gamma, heading, Mach, ...) of a formulation's state vector, and back.

Read from the formulation's :class:`~allattitude.flight.eom._layout.Layout` by entry name, so
that the transcription needs no per-formulation code: a state with an entry ``h_m`` gives the
altitude, ``flight_path_rad`` the flight-path angle, and so on.  The functions use NumPy
operations only and run unchanged on floats, arrays and CasADi expressions.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ..errors import ConfigError
from ..flight.model.atmosphere import atmosphere_from_tables

__all__ = ["STATE_QUANTITIES", "has_quantity", "quantity", "state_from_quantities"]

#: Quantities a state may carry directly (layout entry name -> quantity name).
STATE_QUANTITIES = ("x_m", "y_m", "h_m", "speed_mps", "heading_rad", "flight_path_rad", "mass_kg")


def has_quantity(layout: Any, name: str) -> bool:
    """True when ``quantity(layout, name, ...)`` is defined for this state layout."""
    if name == "mach":
        return "speed_mps" in layout.names and "h_m" in layout.names
    return name in layout.names


def quantity(layout: Any, name: str, x: Any, p: Any) -> Any:
    """Quantity ``name`` (SI: m, m/s, rad, kg; ``mach``) of the state ``x`` (indexable by entry).

    Raises
    ------
    ConfigError
        The formulation's state does not carry it.
    """
    if name == "mach":
        _, a, _, _ = atmosphere_from_tables(x[layout.index("h_m")], p.data, p.atm_t_at, p.atm_lnp_at)
        return x[layout.index("speed_mps")] / a
    if name not in layout.names:
        raise ConfigError(f"the state ({', '.join(layout.names)}) has no {name!r}; choose a formulation that carries it")
    return x[layout.index(name)]


def state_from_quantities(layout: Any, q: Mapping[str, Any]) -> np.ndarray:
    """State rows ``(N, n)`` from quantity arrays (each ``(N,)``), for initial guesses.

    Every layout entry must be given by name.
    """
    missing = [n for n in layout.names if n not in q]
    if missing:
        raise ConfigError(f"cannot build a guess for the state entries {', '.join(missing)} "
                          f"(state: {', '.join(layout.names)})")
    cols = np.broadcast_arrays(*[np.asarray(q[n], dtype=float) for n in layout.names])
    return np.stack(cols, axis=-1)

"""Standard atmosphere for users: the exact ICAO 1993 values (via ``ambiance``) and the flight model's.

All functions take *geometric* altitude ``h_m`` (m above mean sea level) within
[``H_MIN_M``, ``H_MAX_M``] = [-5004, 81020] m and return (density kg/m^3, speed of sound m/s,
pressure Pa, temperature K):

* :func:`atmosphere` (and :func:`density`, :func:`speed_of_sound`) -- the ICAO 1993 standard
  atmosphere computed by the ``ambiance`` package (piecewise by layer, floats/arrays only);
* :func:`atmosphere_model` -- the atmosphere the flight model flies, from
  :mod:`allattitude.flight.model.atmosphere` (ICAO tables, the same source on NumPy, numba and
  CasADi; within 1.8e-6 of ambiance below 32 km, 6.3e-5 up to 81 km).

The constants (``R_AIR_JPKGK``, ``KAPPA``, ``R_EARTH_M``, ``G0_MPS2``, ``T0_K``, ``P0_PA``)
and the layer table live in the model module and are re-exported here.

``atmosphere_icao`` and ``atmosphere_smooth`` (a coded ICAO and a smooth expression, used only
as test truths) moved to the tests in issue 18; the names remain as deprecated aliases of
:func:`atmosphere` (the same ICAO model, within 1e-13) and :func:`atmosphere_model`.

References
----------
ICAO Doc 7488/3, *Manual of the ICAO Standard Atmosphere* (1993).
``ambiance`` Python package (https://github.com/airinnova/ambiance).
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from ..constants import G0_MPS2
from .model.atmosphere import (H_MAX_M, H_MIN_M, ICAO_LAYERS, KAPPA, P0_PA, R_AIR_JPKGK, R_EARTH_M, RHO0_KGPM3,
                               T0_K, atmosphere_model, check_altitude)

__all__ = [
    "atmosphere",
    "atmosphere_model",
    "density",
    "speed_of_sound",
    "check_altitude",
    "H_MIN_M",
    "H_MAX_M",
    "G0_MPS2",
    "R_AIR_JPKGK",
    "KAPPA",
    "R_EARTH_M",
    "T0_K",
    "P0_PA",
    "RHO0_KGPM3",
    "ICAO_LAYERS",
]


def _out(x: np.ndarray, scalar: bool) -> Any:
    return float(x) if scalar else x


def atmosphere(h_m: Any) -> tuple[Any, Any, Any, Any]:
    """ICAO standard atmosphere via ``ambiance``.

    Parameters
    ----------
    h_m : float or array_like
        Geometric altitude (m), any shape, within [-5004, 81020] m.

    Returns
    -------
    density_kgpm3, speed_of_sound_mps, pressure_pa, temperature_k : float or ndarray
        Same shape as ``h_m`` (floats for scalar input).

    Raises
    ------
    InputError
        If ``h_m`` is outside ambiance's range (the message names ``h_m``).
    NonFiniteError
        If ``h_m`` contains NaN or infinity.
    """
    from ambiance import Atmosphere  # local import: keep package import light

    h = check_altitude(h_m)
    scalar = h.ndim == 0
    atm = Atmosphere(h.reshape(-1))
    shape = h.shape
    rho = np.asarray(atm.density, dtype=np.float64).reshape(shape)
    a = np.asarray(atm.speed_of_sound, dtype=np.float64).reshape(shape)
    p = np.asarray(atm.pressure, dtype=np.float64).reshape(shape)
    t = np.asarray(atm.temperature, dtype=np.float64).reshape(shape)
    return _out(rho, scalar), _out(a, scalar), _out(p, scalar), _out(t, scalar)


def density(h_m: Any) -> Any:
    """Standard-atmosphere density (kg/m^3) at geometric altitude ``h_m`` (m), via ambiance."""
    return atmosphere(h_m)[0]


def speed_of_sound(h_m: Any) -> Any:
    """Standard-atmosphere speed of sound (m/s) at geometric altitude ``h_m`` (m), via ambiance."""
    return atmosphere(h_m)[1]


_DEPRECATED = {
    "atmosphere_icao": (atmosphere, "atmosphere (the same ICAO model via ambiance, within 1e-13)"),
    "atmosphere_smooth": (atmosphere_model, "atmosphere_model (the flight model's atmosphere; it differs from the "
                                            "smooth expression by up to 4.2e-4 near the tropopause)"),
}


def __getattr__(name: str) -> Any:
    if name in _DEPRECATED:
        func, instead = _DEPRECATED[name]
        warnings.warn(f"allattitude.flight.atmosphere.{name} is deprecated (issue 18: a test truth, moved to the "
                      f"tests); use {instead}", DeprecationWarning, stacklevel=2)
        return func
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

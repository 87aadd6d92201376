"""The flight model's standard atmosphere: ICAO 1993 layers held as tables (one model, every runtime).

This module is the package's one atmosphere: its constants, the ICAO layer table, the altitude
check and the tables every path evaluates.  :mod:`allattitude.flight.atmosphere` is the
user-facing module (the exact ICAO values via ``ambiance``, and these names re-exported).

The numeric, compiled and symbolic paths all evaluate the same two tables over
*geopotential* altitude ``H = r0 h / (r0 + h)`` (r0 = 6 356 766 m):

* temperature ``T(H)``: exactly piecewise linear, breaks at the ICAO layer bases
  (-5, 0, 11, 20, 32, 47, 51, 71 km), so it *is* the ICAO temperature law;
* log pressure ``ln p(H)``: cubic Hermite through the exact ICAO values with the exact
  slopes ``d ln p / dH = -g0 / (R T)``, nodes every 250 m from -5.25 km to 32 km and every
  1000 m to 80.25 km (every layer base is a node).

``rho = p / (R T)`` and ``a = sqrt(kappa R T)``.  Both tables are C0 at the layer bases in T
(the physical kink of the ICAO model) and ``ln p`` is C1 everywhere: the layer-base pressures
are integrated from p0 = 101 325 Pa (ambiance uses ICAO's tabulated, rounded bases, e.g.
22 632.0 Pa at 11 km, which make its pressure jump by up to 2e-6 at each base).

Measured against ``ambiance`` (``tests/flight/test_model_atmosphere.py``, every 0.2 m of
-5004 m to 81 020 m): pressure and density within 1.8e-6 relative below 32 km (the rounding
of the tabulated bases), 6.3e-5 up to 81 km; temperature and speed of sound within 1e-12.

References
----------
ICAO Doc 7488/3, *Manual of the ICAO Standard Atmosphere* (1993).
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

import numpy as np
from numba.extending import register_jitable

from ...constants import G0_MPS2
from ...errors import InputError, NonFiniteError
from .tables import Table1D, hermite, linear, pack_records, table_eval

__all__ = ["atmosphere_tables", "atmosphere_records", "atmosphere_from_tables", "atmosphere_model", "check_altitude",
           "ICAO_LAYERS", "H_MIN_M", "H_MAX_M", "R_EARTH_M", "R_AIR_JPKGK", "KAPPA", "T0_K", "P0_PA", "RHO0_KGPM3"]

# ICAO 1993 constants (as ambiance uses them).
R_AIR_JPKGK = 287.05287  # specific gas constant of air [J/(kg K)]
KAPPA = 1.4  # ratio of specific heats
R_EARTH_M = 6356766.0  # earth radius of the geopotential altitude [m]
T0_K = 288.15  # sea-level temperature [K]
P0_PA = 101325.0  # sea-level pressure [Pa]
#: Sea-level density [kg/m^3], ``P0_PA / (R_AIR_JPKGK T0_K)`` (1.225 kg/m^3 to 4 digits).
RHO0_KGPM3 = P0_PA / (R_AIR_JPKGK * T0_K)

#: Geometric altitude range of the standard atmosphere (ambiance's) [m]; numeric altitudes outside are refused.
H_MIN_M = -5004.0
H_MAX_M = 81020.0

#: ICAO layer table as ambiance uses it: geopotential base [m], base temperature [K],
#: temperature gradient dT/dH [K/m], tabulated base pressure [Pa] (the model integrates its own
#: base pressures from p0, :func:`_continuous_layers`; the tabulated ones are rounded).
ICAO_LAYERS = (
    (-5000.0, 320.65, -6.5e-3, 1.77687e5),
    (0.0, 288.15, -6.5e-3, 1.01325e5),
    (11000.0, 216.65, 0.0, 2.26320e4),
    (20000.0, 216.65, 1.0e-3, 5.47487e3),
    (32000.0, 228.65, 2.8e-3, 8.68014e2),
    (47000.0, 270.65, 0.0, 1.10906e2),
    (51000.0, 270.65, -2.8e-3, 6.69384e1),
    (71000.0, 214.65, -2.0e-3, 3.95639e0),
)


def check_altitude(h_m: Any, lo: float = H_MIN_M, hi: float = H_MAX_M, what: str = "standard-atmosphere"
                   ) -> np.ndarray:
    """``h_m`` [m] as a float array, checked finite and within [lo, hi].

    Raises
    ------
    InputError
        Not numeric, or an altitude outside the range (the message names ``h_m`` and the value).
    NonFiniteError
        NaN or infinity.
    """
    try:
        h = np.asarray(h_m, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"h_m: cannot be read as a float array ({exc})") from None
    if not np.all(np.isfinite(h)):
        raise NonFiniteError("h_m: contains NaN or infinity")
    if h.size and (np.min(h) < lo or np.max(h) > hi):
        bad = float(h.flat[np.argmax((h < lo) | (h > hi))])
        raise InputError(f"h_m: altitude {bad} m is outside the {what} range [{lo}, {hi}] m")
    return h


def _continuous_layers() -> list[tuple[float, float, float, float]]:
    """ICAO layers with base pressures integrated from p0 (continuous pressure)."""
    def p_at(hb: float, tb: float, beta: float, pb: float, hgp: float) -> float:
        if beta == 0.0:
            return pb * math.exp(-G0_MPS2 * (hgp - hb) / (R_AIR_JPKGK * tb))
        return pb * ((tb + beta * (hgp - hb)) / tb) ** (-G0_MPS2 / (beta * R_AIR_JPKGK))

    out = [(0.0, 0.0, 0.0, 0.0)] * len(ICAO_LAYERS)  # every layer is set below
    hb1, tb1, b1, _ = ICAO_LAYERS[1]
    out[1] = (hb1, tb1, b1, P0_PA)
    hb0, tb0, b0, _ = ICAO_LAYERS[0]
    out[0] = (hb0, tb0, b0, p_at(hb1, tb1, b1, P0_PA, hb0))
    for k in range(2, len(ICAO_LAYERS)):
        hb, tb, b, _ = ICAO_LAYERS[k]
        ph, pt, pbeta, ppb = out[k - 1]
        out[k] = (hb, tb, b, p_at(ph, pt, pbeta, ppb, hb))
    return out


@lru_cache(maxsize=1)
def atmosphere_tables() -> tuple[Table1D, Table1D]:
    """``(temperature_k(H), log_pressure(H))`` tables over geopotential altitude H (m)."""
    layers = _continuous_layers()
    bases = np.array([lay[0] for lay in layers])
    h_nodes = np.unique(np.concatenate([np.arange(-5250.0, 32000.0, 250.0), np.arange(32000.0, 80251.0, 1000.0)]))
    t_nodes, lnp_nodes = [], []
    for hgp in h_nodes:
        k = max(0, int(np.searchsorted(bases, hgp, side="right")) - 1)
        hb, tb, beta, pb = layers[k]
        t = tb + beta * (hgp - hb)
        if beta == 0.0:
            lnp = math.log(pb) - G0_MPS2 * (hgp - hb) / (R_AIR_JPKGK * tb)
        else:
            lnp = math.log(pb) - G0_MPS2 / (beta * R_AIR_JPKGK) * math.log(t / tb)
        t_nodes.append(t)
        lnp_nodes.append(lnp)
    t_nodes_a = np.array(t_nodes)
    lnp_tab = hermite(h_nodes, np.array(lnp_nodes), -G0_MPS2 / (R_AIR_JPKGK * t_nodes_a), "atmosphere ln p")
    # temperature: the layer laws themselves (breaks at the bases, plus the table ends)
    t_breaks = np.concatenate([[h_nodes[0]], bases[1:], [h_nodes[-1]]])
    t_vals = []
    for hgp in t_breaks:
        k = max(0, int(np.searchsorted(bases, hgp, side="right")) - 1)
        hb, tb, beta, _ = layers[k]
        t_vals.append(tb + beta * (hgp - hb))
    return linear(t_breaks, np.array(t_vals), "atmosphere T"), lnp_tab


@lru_cache(maxsize=1)
def atmosphere_records() -> tuple[np.ndarray, int, int]:
    """The two tables as one record array: ``(data, offset of T, offset of ln p)``."""
    data, (o_t, o_lnp) = pack_records(list(atmosphere_tables()))
    data.setflags(write=False)
    return data, o_t, o_lnp


@register_jitable
def atmosphere_from_tables(h_m: Any, data: np.ndarray, o_t: int, o_lnp: int) -> Any:
    """(density kg/m^3, speed of sound m/s, pressure Pa, temperature K) at geometric altitude ``h_m``.

    ``data[o_t]`` and ``data[o_lnp]`` hold the temperature and log-pressure records
    (:func:`atmosphere_records`).  Pure and branch-free: floats, NumPy arrays, CasADi
    expressions, numba.  No range check (outside -5.25 ... 80.25 km geopotential the tables
    hold their end values).
    """
    hgp = R_EARTH_M * h_m / (R_EARTH_M + h_m)
    temp = table_eval(hgp, data, o_t)
    pres = np.exp(table_eval(hgp, data, o_lnp))
    return pres / (R_AIR_JPKGK * temp), np.sqrt(KAPPA * R_AIR_JPKGK * temp), pres, temp


def atmosphere_model(h_m: Any) -> tuple[Any, Any, Any, Any]:
    """The flight model's atmosphere at geometric altitude ``h_m`` (m): (rho, a, p, T).

    Numeric input is checked (finite, within ambiance's range [-5004, 81020] m); CasADi
    expressions are evaluated symbolically (bound h in the problem instead).

    Raises
    ------
    NonFiniteError, InputError
    """
    rec = atmosphere_records()
    if type(h_m).__module__.startswith("casadi"):
        import casadi as ca

        ca.GlobalOptions.setNumpyMode(1)
        return atmosphere_from_tables(h_m, *rec)
    h = check_altitude(h_m)
    out = atmosphere_from_tables(h, *rec)
    if h.ndim == 0:
        t_k, p_pa, rho, a = out
        return float(t_k), float(p_pa), float(rho), float(a)
    return out

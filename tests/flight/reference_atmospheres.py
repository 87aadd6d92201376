"""Reference atmospheres, used only as test truths: the ICAO layers coded directly, and a smooth expression.

They left the package (``allattitude.flight.atmosphere``) in issue 18: the flight model has one
atmosphere (:mod:`allattitude.flight.model.atmosphere`), and the exact ICAO values for users
come from ``ambiance`` (:func:`allattitude.flight.atmosphere.atmosphere`).

* :func:`atmosphere_icao` -- the ICAO layers coded directly (same constants and tabulated
  layer-base pressures as ambiance), agreeing with ambiance to ~1e-13 relative
  (``tests/flight/test_atmosphere.py``): a second, independent truth.
* :func:`atmosphere_smooth` -- a smooth expression of the same standard atmosphere, written only
  with numpy functions and arithmetic so the same source runs on floats, numpy arrays and
  CasADi ``SX``/``MX`` symbols (no Python ``if`` on values).

Smooth model
------------
Geopotential altitude ``H = r0 h / (r0 + h)`` with ``r0 = 6 356 766 m`` (as in ICAO/ambiance).
Three layer expressions, each the exact ICAO law of its layer extended analytically:

* troposphere (H < 11 km): ``T = T0 - L H``, ``p = p0 (T/T0)^(g0/(R L))``;
* lower stratosphere (11-20 km): ``T = 216.65 K``, ``p = p11 exp(-g0 (H - 11 km)/(R T11))``;
* upper stratosphere (20-32 km): ``T = 216.65 + 0.001 (H - 20 km)``,
  ``p = p20 (T/T20)^(-g0/(R 0.001))``.

They are blended with logistic (``tanh``) steps of half-width ``BLEND_WIDTH_M`` = 100 m
centred on 11 km and 20 km geopotential.  The layer expressions meet with equal values at
the boundaries (and, for pressure, equal slopes), so the blend only rounds the temperature
kink.  Density is ``p / (R T)`` and speed of sound ``sqrt(1.4 R T)``.

Measured against ``ambiance`` on 0-25 km (every 1 m; ``tests/flight/test_atmosphere.py``):
max relative error of density 4.2e-4 (at 10.96 km) and of the speed of sound 2.1e-4 (at
11.08 km), both at the rounded tropopause kink; pressure 2.8e-6.  Away from the blends the
speed of sound agrees to 1e-14 and density/pressure to 1.8e-6 (ambiance uses the tabulated,
rounded base pressure 22 632.0 Pa at 11 km; the smooth path integrates the troposphere law).

Validity: the smooth expressions are finite for geometric -5 km <= h <= 32 km (the upper end
of the third layer); numeric inputs outside that range raise :class:`InputError`.  Symbolic
inputs cannot be checked -- bound ``h`` in the optimization problem instead.

References
----------
ICAO Doc 7488/3, *Manual of the ICAO Standard Atmosphere* (1993).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from allattitude.constants import G0_MPS2
from allattitude.errors import InputError, NonFiniteError
from allattitude.flight.model.atmosphere import (H_MAX_M, H_MIN_M, ICAO_LAYERS, KAPPA, P0_PA, R_AIR_JPKGK,
                                                  R_EARTH_M, T0_K, check_altitude)

LAPSE_TROPO_KPM = 0.0065
H_TROPOPAUSE_M = 11000.0  # geopotential
H_STRAT2_M = 20000.0  # geopotential
LAPSE_STRAT2_KPM = -0.001  # temperature *rises* 1 K/km, written as lapse rate L = -dT/dH
T11_K = T0_K - LAPSE_TROPO_KPM * H_TROPOPAUSE_M  # 216.65 K
P11_PA = P0_PA * (T11_K / T0_K) ** (G0_MPS2 / (R_AIR_JPKGK * LAPSE_TROPO_KPM))
P20_PA = P11_PA * np.exp(-G0_MPS2 * (H_STRAT2_M - H_TROPOPAUSE_M) / (R_AIR_JPKGK * T11_K))

#: Geometric altitude range where :func:`atmosphere_smooth` is defined (m).
SMOOTH_H_MIN_M = -5000.0
SMOOTH_H_MAX_M = 32000.0
#: Half-width of the tanh blends at the layer boundaries (geopotential m).
BLEND_WIDTH_M = 100.0

_LAYERS = ICAO_LAYERS
_LAYER_BASES = np.array([lay[0] for lay in _LAYERS])
_check_numeric_h = check_altitude


def _out(x: np.ndarray, scalar: bool) -> Any:
    return float(x) if scalar else x


def _icao_layer(hgp: float) -> tuple[float, float]:
    i = 0
    for k in range(len(_LAYERS) - 1, -1, -1):
        if hgp >= _LAYERS[k][0]:
            i = k
            break
    hb, tb, beta, pb = _LAYERS[i]
    t = tb + beta * (hgp - hb)
    if beta == 0.0:
        p = pb * math.exp(-G0_MPS2 * (hgp - hb) / (R_AIR_JPKGK * tb))
    else:
        p = pb * (t / tb) ** (-G0_MPS2 / (beta * R_AIR_JPKGK))
    return p, t


def atmosphere_icao(h_m: Any) -> tuple[Any, Any, Any, Any]:
    """ICAO standard atmosphere coded directly (fast path; same model and constants as ambiance).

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
    InputError, NonFiniteError
        As :func:`allattitude.flight.atmosphere.atmosphere`.
    """
    if isinstance(h_m, (float, int)) and not isinstance(h_m, bool):
        h = float(h_m)
        if not math.isfinite(h):
            raise NonFiniteError("h_m: contains NaN or infinity")
        if h < H_MIN_M or h > H_MAX_M:
            raise InputError(f"h_m: altitude {h} m is outside the standard-atmosphere range [{H_MIN_M}, {H_MAX_M}] m")
        p, t = _icao_layer(R_EARTH_M * h / (R_EARTH_M + h))
        return p / (R_AIR_JPKGK * t), math.sqrt(KAPPA * R_AIR_JPKGK * t), p, t
    h = _check_numeric_h(h_m, H_MIN_M, H_MAX_M, "standard-atmosphere")
    scalar = h.ndim == 0
    hgp = R_EARTH_M * h / (R_EARTH_M + h)
    idx = np.clip(np.searchsorted(_LAYER_BASES, hgp, side="right") - 1, 0, len(_LAYERS) - 1)
    tab = np.array([lay[:4] for lay in _LAYERS])
    hb, tb, beta, pb = (tab[idx, j] for j in range(4))
    t = tb + beta * (hgp - hb)
    iso = beta == 0.0
    safe_beta = np.where(iso, 1.0, beta)
    p_grad = pb * (t / tb) ** (-G0_MPS2 / (safe_beta * R_AIR_JPKGK))
    p_iso = pb * np.exp(-G0_MPS2 * (hgp - hb) / (R_AIR_JPKGK * tb))
    p = np.where(iso, p_iso, p_grad)
    rho = p / (R_AIR_JPKGK * t)
    a = np.sqrt(KAPPA * R_AIR_JPKGK * t)
    return _out(rho, scalar), _out(a, scalar), _out(p, scalar), _out(t, scalar)


def _step(x: Any) -> Any:
    # Logistic step 0 -> 1 written with tanh: bounded, no overflow, works on CasADi symbols.
    return 0.5 * (1.0 + np.tanh(x / BLEND_WIDTH_M))


def atmosphere_smooth(h_m: Any) -> tuple[Any, Any, Any, Any]:
    """Smooth (C-infinity) standard atmosphere, numpy-function only (floats, arrays, CasADi).

    Parameters
    ----------
    h_m : float, array_like or casadi.SX/MX
        Geometric altitude (m).  Numeric input must lie in [-5000, 32000] m.

    Returns
    -------
    density_kgpm3, speed_of_sound_mps, pressure_pa, temperature_k
        Same type/shape as the input (floats for scalar numeric input).

    Notes
    -----
    See the module docstring for the model and the measured error against ambiance.
    Symbolic input switches CasADi's numpy mode on (``casadi.GlobalOptions.setNumpyMode(1)``,
    a global setting) so that numpy functions dispatch to CasADi without FutureWarnings.
    """
    scalar = False
    if isinstance(h_m, (int, float)) and not isinstance(h_m, bool):
        # Fast scalar path: same expressions below, evaluated on a Python float.
        h = float(h_m)
        if not math.isfinite(h):
            raise NonFiniteError("h_m: contains NaN or infinity")
        if h < SMOOTH_H_MIN_M or h > SMOOTH_H_MAX_M:
            raise InputError(f"h_m: altitude {h} m is outside the smooth-atmosphere range "
                             f"[{SMOOTH_H_MIN_M}, {SMOOTH_H_MAX_M}] m")
        scalar = True
    elif isinstance(h_m, (np.ndarray, list, tuple, np.floating, np.integer)):
        h = _check_numeric_h(h_m, SMOOTH_H_MIN_M, SMOOTH_H_MAX_M, "smooth-atmosphere")
        scalar = h.ndim == 0
    else:
        import casadi as ca

        # numpy functions on CasADi symbols need numpy mode (else a FutureWarning per call).
        ca.GlobalOptions.setNumpyMode(1)
        h = h_m  # symbolic: no checks possible
    hgp = R_EARTH_M * h / (R_EARTH_M + h)
    # Layer laws, each extended analytically beyond its own layer.
    t1 = T0_K - LAPSE_TROPO_KPM * hgp
    p1 = P0_PA * (t1 / T0_K) ** (G0_MPS2 / (R_AIR_JPKGK * LAPSE_TROPO_KPM))
    t2 = T11_K + 0.0 * hgp
    p2 = P11_PA * np.exp(-G0_MPS2 * (hgp - H_TROPOPAUSE_M) / (R_AIR_JPKGK * T11_K))
    t3 = T11_K - LAPSE_STRAT2_KPM * (hgp - H_STRAT2_M)
    p3 = P20_PA * (t3 / T11_K) ** (G0_MPS2 / (R_AIR_JPKGK * LAPSE_STRAT2_KPM))
    s1 = _step(hgp - H_TROPOPAUSE_M)
    s2 = _step(hgp - H_STRAT2_M)
    temp = t1 + s1 * (t2 - t1) + s2 * (t3 - t2)
    # Blend log-pressure: keeps the blend well scaled across decades of pressure.
    logp = np.log(p1) + s1 * (np.log(p2) - np.log(p1)) + s2 * (np.log(p3) - np.log(p2))
    pres = np.exp(logp)
    rho = pres / (R_AIR_JPKGK * temp)
    a = np.sqrt(KAPPA * R_AIR_JPKGK * temp)
    if scalar:
        return float(rho), float(a), float(pres), float(temp)
    return rho, a, pres, temp

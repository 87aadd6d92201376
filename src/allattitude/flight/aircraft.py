"""Point-mass aircraft models: lift, drag, side force, thrust and fuel flow.

Models
------
* :class:`F4` -- the Bryson, Desai & Hoffman (1969) F-4 data (``data/f4_bryson1969.toml``),
  converted to SI at load time with exact factors.
* :class:`ConstantCoefficientAircraft` -- user aircraft with constant ``cl_alpha``, ``cd0``,
  ``k_induced`` and ``thrust_max_n``.
* :class:`TableAircraft` -- user aircraft whose coefficients (and optionally maximum thrust)
  are tables against Mach.

All models share one force law, :func:`allattitude.flight.model.forces.aero_forces`::

    q = rho V^2 / 2,  M = |V| / a,  alpha = CL / CL_alpha(M),
    CD = CD0(M) + k(M) CL^2          (F-4: k = eta / CL_alpha, i.e. CD = CD0 + eta CL_alpha alpha^2)
    L = q S CL,  D = q S CD,  Y = 0 (zero sideslip),
    T = throttle * T_max(M, h),  eps = alpha + eps0,
    fuel flow = T / (Isp g0)  (0 if Isp is not given: constant mass).

Interpolation (F-4 and Mach tables)
-----------------------------------
Every table is interpolated by a *monotone piecewise-cubic Hermite* (PCHIP, Fritsch-Carlson
slopes as in :class:`scipy.interpolate.PchipInterpolator`): it reproduces every node exactly,
has a continuous first derivative, and does not overshoot (flat stretches of the data, e.g.
the F-4 coefficients for M <= 0.8, stay flat).  The F-4 thrust table is a tensor-product
bicubic Hermite surface over (Mach, altitude) whose node slopes are PCHIP slopes along each
grid line (cross-derivative: PCHIP slope along altitude of the Mach-slopes); it is C1.

Each table is held once, in piecewise power form (:mod:`allattitude.flight.model.tables`),
and evaluated by one routine on every path: :meth:`Aircraft.forces` (NumPy arrays; floats
through the same source compiled by numba), :meth:`Aircraft.forces_casadi` (CasADi SX/MX)
and the compiled simulation.  Measured: the three agree to 1e-12 relative at random points,
at every node and beyond the table edges (``tests/flight/test_model_tables.py``,
``tests/flight/test_state_derivatives.py``).

Limits for aerobatic use (F-4, :class:`AircraftLimits`; the paper's model is linear and has
no stall, so these are project ASSUMPTIONS, stated in the data file): alpha_max = 20 deg,
CL_max = 1.2 (= 3.44 x 20 deg, subsonic), load factor 7.33 (the usual quoted F-4 limit load
factor, not checked against a primary source), speed_min = 1-g sea-level stall speed at m0
with CL_max (71.8 m/s).  The models do not enforce limits; the simulation reports them.

Beyond the tables
-----------------
F-4 tables cover 0 <= M <= 1.8 and 0 <= h <= 70 000 ft (21 336 m).  ``beyond_table`` selects:

* ``"clamp"`` (default): Mach and altitude are clipped to the table ranges before the table
  look-up (coefficients and maximum thrust held at the edge values); the returned
  :class:`Forces` has ``out_of_table`` True where clipping happened.  The dynamic pressure
  and Mach number themselves are not clipped.
* ``"raise"``: :class:`EnvelopeError` naming the variable, its value and the table range.

Every path clamps the same way (``"raise"`` is checked by :meth:`Aircraft.forces` on numeric
input; in an optimization problem bound Mach and h instead).

Atmosphere: every path uses the ICAO tables of :mod:`allattitude.flight.model.atmosphere`
(within 1.9e-6 of ambiance below 32 km).

Layout: the base class with its force evaluation, :class:`AircraftLimits` and :class:`Forces`
live in :mod:`allattitude.flight.model.aircraft` (re-exported here); this module holds the
aircraft and their registry (:func:`get_aircraft`).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from typing import Any

import numpy as np

from ..constants import FT_TO_M, G0_MPS2, LB_TO_KG, LBF_TO_N
from .._validate import bounded_array, bounded_float
from ..errors import UnknownNameError
from .model import tables as _tables
from .model.aircraft import (BEYOND_TABLE, Aircraft, AircraftLimits, EnvelopeError, Forces, default_limits,
                             stall_speed)

__all__ = [
    "AircraftLimits",
    "Forces",
    "Aircraft",
    "F4",
    "ConstantCoefficientAircraft",
    "TableAircraft",
    "EnvelopeError",
    "BEYOND_TABLE",
    "default_limits",
    "stall_speed",
    "get_aircraft",
    "list_aircraft",
    "FT_TO_M",
    "LB_TO_KG",
    "LBF_TO_N",
    "G0_MPS2",
]

# Exact unit factors and g0 (re-exported from allattitude.constants).

# the base's names as this module gave them before the split (issue 18), for old imports
_BEYOND = BEYOND_TABLE
_default_limits = default_limits
_stall_speed = stall_speed


def _load_f4_data() -> dict[str, Any]:
    text = resources.files("allattitude.flight").joinpath("data/f4_bryson1969.toml").read_text("utf-8")
    return tomllib.loads(text)


class F4(Aircraft):
    """F-4 of Bryson, Desai & Hoffman (1969); tables in ``data/f4_bryson1969.toml``.

    S = 530 ft^2 (49.2386 m^2), Isp = 1600 s, m0 = 42 000 lb (19 050.88 kg); Mach 0-1.8,
    h 0-70 000 ft.  Interpolation, clamping and limits: see the module docstring and the data
    file (limits are project assumptions: alpha_max 20 deg, CL_max 1.2, n_max 7.33).

    Parameters
    ----------
    beyond_table : {"clamp", "raise"}
    atmosphere_model : {"icao", "smooth"}
    thrust_incidence_rad : float
        eps0 (the paper does not give one; default 0).
    """

    def __init__(self, *, beyond_table: str = "clamp", atmosphere_model: str = "icao",
                 thrust_incidence_rad: float = 0.0) -> None:
        self._setup(beyond_table, atmosphere_model)
        d = _load_f4_data()
        self.source = d["source"]
        self.name = "f4"
        self.mass_kg = d["mass_lb"] * LB_TO_KG
        self.wing_area_m2 = d["wing_area_ft2"] * FT_TO_M**2
        self.isp_s = float(d["isp_s"])
        self.thrust_incidence_rad = float(thrust_incidence_rad)
        aero = d["aero"]
        mach_a = np.array(aero["mach"], dtype=float)
        self.aero_mach = mach_a
        self.table_cl_alpha = np.array(aero["cl_alpha_per_rad"], dtype=float)
        self.table_cd0 = np.array(aero["cd0"], dtype=float)
        self.table_eta = np.array(aero["eta"], dtype=float)
        self._cla = _tables.pchip(mach_a, self.table_cl_alpha, "f4_cl_alpha")
        self._cd0 = _tables.pchip(mach_a, self.table_cd0, "f4_cd0")
        self._eta = _tables.pchip(mach_a, self.table_eta, "f4_eta")
        th = d["thrust"]
        self.thrust_mach = np.array(th["mach"], dtype=float)
        self.thrust_altitude_m = np.array(th["altitude_kft"], dtype=float) * 1000.0 * FT_TO_M
        self.table_thrust_n = np.array(th["thrust_klbf"], dtype=float) * 1000.0 * LBF_TO_N
        self.thrust_gap_mask = np.array(th["thrust_gap_mask"], dtype=bool)
        self._thrust = _tables.bicubic_pchip(self.thrust_mach, self.thrust_altitude_m, self.table_thrust_n,
                                             "f4_thrust")
        self.mach_range = (float(min(mach_a[0], self.thrust_mach[0])), float(max(mach_a[-1], self.thrust_mach[-1])))
        self.altitude_range_m = (float(self.thrust_altitude_m[0]), float(self.thrust_altitude_m[-1]))
        lim = d["limits"]
        alpha_max = math.radians(lim["alpha_max_deg"])
        cl_max = float(lim["cl_max"])
        self.limits = AircraftLimits(
            alpha_max_rad=alpha_max,
            cl_max=cl_max,
            load_factor_max=float(lim["load_factor_max"]),
            speed_min_mps=stall_speed(self.mass_kg, self.wing_area_m2, cl_max),
        )

    def cl_alpha(self, mach: Any) -> Any:
        """Interpolated CL_alpha (1/rad) at Mach (clamped to 0-1.8)."""
        return self._cla(mach)

    def cd0(self, mach: Any) -> Any:
        """Interpolated zero-lift drag coefficient at Mach (clamped)."""
        return self._cd0(mach)

    def eta(self, mach: Any) -> Any:
        """Interpolated induced-drag factor eta at Mach (clamped); k = eta / CL_alpha."""
        return self._eta(mach)

    def thrust_max_n(self, mach: Any, h_m: Any) -> Any:
        """Interpolated maximum thrust (N) at (Mach, geometric altitude m), clamped to the table."""
        return self._thrust(mach, h_m)

    def model_tables(self) -> dict[str, Any]:
        return {"cl_alpha": self._cla, "cd0": self._cd0, "k_num": self._eta, "k_den": self._cla,
                "thrust_max": self._thrust}


class ConstantCoefficientAircraft(Aircraft):
    """User aircraft with constant coefficients (SI).

    Parameters
    ----------
    name : str
    mass_kg, wing_area_m2, cl_alpha_per_rad : float
        Positive.
    cd0, k_induced, thrust_max_n : float
        Non-negative; CD = cd0 + k_induced CL^2.  Every value is checked at construction
        (finite, in range; :class:`~allattitude.errors.InputError` naming the parameter).
    thrust_incidence_rad : float
    isp_s : float or None
        None: constant mass.
    limits : AircraftLimits or None
        Default: alpha_max 20 deg, cl_max = cl_alpha * alpha_max, n_max 7.33, stall speed
        at sea level at mass_kg (assumptions, as for the F-4).
    """

    def __init__(self, *, name: str = "user", mass_kg: float, wing_area_m2: float, cl_alpha_per_rad: float,
                 cd0: float, k_induced: float, thrust_max_n: float, thrust_incidence_rad: float = 0.0,
                 isp_s: float | None = None, limits: AircraftLimits | None = None,
                 atmosphere_model: str = "icao") -> None:
        self._setup("clamp", atmosphere_model)
        self.name = name
        self._common(mass_kg, wing_area_m2, thrust_incidence_rad, isp_s)
        self.cl_alpha_per_rad = bounded_float(cl_alpha_per_rad, "cl_alpha_per_rad", gt=0.0)
        self.cd0_value = bounded_float(cd0, "cd0", ge=0.0)
        self.k_induced = bounded_float(k_induced, "k_induced", ge=0.0)
        self.thrust_max_value_n = bounded_float(thrust_max_n, "thrust_max_n", ge=0.0)
        self.limits = limits if limits is not None else default_limits(
            self.mass_kg, self.wing_area_m2, self.cl_alpha_per_rad)

    def model_tables(self) -> dict[str, Any]:
        return {"cl_alpha": _tables.constant(self.cl_alpha_per_rad), "cd0": _tables.constant(self.cd0_value),
                "k_num": _tables.constant(self.k_induced), "k_den": _tables.constant(1.0),
                "thrust_max": _tables.table2d_from_1d(_tables.constant(self.thrust_max_value_n))}


class TableAircraft(Aircraft):
    """User aircraft with coefficients tabulated against Mach (PCHIP, clamped/raised beyond).

    Parameters
    ----------
    mach : array_like, shape (n,)
        Strictly increasing Mach nodes, n >= 2.
    cl_alpha_per_rad, cd0, k_induced : array_like, shape (n,)
    thrust_max_n : float or array_like, shape (n,)
        Constant, or tabulated against the same Mach nodes.
    Other parameters as :class:`ConstantCoefficientAircraft`; ``beyond_table`` as for the F-4
    (only Mach is tabulated).
    """

    def __init__(self, *, name: str = "user", mass_kg: float, wing_area_m2: float, mach: Any,
                 cl_alpha_per_rad: Any, cd0: Any, k_induced: Any, thrust_max_n: Any,
                 thrust_incidence_rad: float = 0.0, isp_s: float | None = None,
                 limits: AircraftLimits | None = None, beyond_table: str = "clamp",
                 atmosphere_model: str = "icao") -> None:
        self._setup(beyond_table, atmosphere_model)
        self.name = name
        self._common(mass_kg, wing_area_m2, thrust_incidence_rad, isp_s)
        m = bounded_array(mach, "mach", ge=0.0, min_length=2, increasing=True)
        n = m.size
        cl_alpha_per_rad = bounded_array(cl_alpha_per_rad, "cl_alpha_per_rad", gt=0.0, length=n)
        cd0 = bounded_array(cd0, "cd0", ge=0.0, length=n)
        k_induced = bounded_array(k_induced, "k_induced", ge=0.0, length=n)
        thrust_max_n = (bounded_float(thrust_max_n, "thrust_max_n", ge=0.0) if np.ndim(thrust_max_n) == 0 else
                        bounded_array(thrust_max_n, "thrust_max_n", ge=0.0, length=n))
        self.table_mach = m
        self._cla = _tables.pchip(m, np.asarray(cl_alpha_per_rad, dtype=float), f"{name}_cl_alpha")
        self._cd0 = _tables.pchip(m, np.asarray(cd0, dtype=float), f"{name}_cd0")
        self._k = _tables.pchip(m, np.asarray(k_induced, dtype=float), f"{name}_k")
        t = np.asarray(thrust_max_n, dtype=float)
        self._thrust = None if t.ndim == 0 else _tables.pchip(m, t, f"{name}_thrust")
        self._thrust_const = float(t) if t.ndim == 0 else None
        self.mach_range = (float(m[0]), float(m[-1]))
        self.limits = limits if limits is not None else default_limits(
            self.mass_kg, self.wing_area_m2, float(np.min(cl_alpha_per_rad)))

    def model_tables(self) -> dict[str, Any]:
        if self._thrust is None:
            assert self._thrust_const is not None  # a single thrust value, not a per-Mach table
            thrust = _tables.constant(self._thrust_const)
        else:
            thrust = self._thrust
        return {"cl_alpha": self._cla, "cd0": self._cd0, "k_num": self._k, "k_den": _tables.constant(1.0),
                "thrust_max": _tables.table2d_from_1d(thrust)}


_BUILTIN = {"f4": F4}


def list_aircraft() -> list[str]:
    """Names of the built-in aircraft."""
    return sorted(_BUILTIN)


def get_aircraft(name: str, **options: Any) -> Aircraft:
    """Built-in aircraft by name (``"f4"``); options go to the constructor.

    Raises
    ------
    UnknownNameError
        Unknown name (the message lists the valid names).
    """
    if not isinstance(name, str) or name.lower() not in _BUILTIN:
        raise UnknownNameError(f"aircraft: unknown aircraft {name!r}; valid: {', '.join(list_aircraft())}")
    return _BUILTIN[name.lower()](**options)

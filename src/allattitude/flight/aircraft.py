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
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from typing import Any

import numpy as np

from ..constants import FT_TO_M, G0_MPS2, LB_TO_KG, LBF_TO_N
from .._validate import bounded_array, bounded_float, finite_float
from ..errors import EnvelopeError, InputError, NonFiniteError, UnknownNameError
from .model import atmosphere as _atm
from .model import tables as _tables
from .model.forces import FlightParams, aero_forces, flight_params

__all__ = [
    "AircraftLimits",
    "Forces",
    "Aircraft",
    "F4",
    "ConstantCoefficientAircraft",
    "TableAircraft",
    "EnvelopeError",
    "get_aircraft",
    "list_aircraft",
    "FT_TO_M",
    "LB_TO_KG",
    "LBF_TO_N",
    "G0_MPS2",
]

# Exact unit factors and g0 (re-exported from allattitude.constants).

_BEYOND = ("clamp", "raise")
_COMPILED_ROWS = 64  # 1-D force evaluations at least this long use the compiled force law
_ATM_MODELS = ("icao",)


@dataclass(frozen=True)
class AircraftLimits:
    """Limits for aerobatic use (SI).

    Attributes
    ----------
    alpha_max_rad : float
        Largest usable angle of attack (rad); the model is symmetric, -alpha_max..alpha_max.
    cl_max : float
        Largest usable lift coefficient (|CL| <= cl_max).
    load_factor_max : float
        Largest load factor L / (m g0).
    speed_min_mps : float
        Minimum speed (m/s) considered flyable (for the F-4: 1-g sea-level stall speed at m0).
    """

    alpha_max_rad: float
    cl_max: float
    load_factor_max: float
    speed_min_mps: float


@dataclass(frozen=True)
class Forces:
    """Forces on the point mass and related quantities (same shape as the inputs).

    Attributes
    ----------
    lift_n, drag_n, thrust_n, side_n : float or ndarray
        Lift, drag, thrust magnitude and side force (N).  Side force is 0 (zero sideslip).
    fuel_flow_kgps : float or ndarray
        Mass flow (kg/s), ``thrust / (isp g0)``; 0 when the aircraft has no Isp.
    thrust_aoa_rad : float or ndarray
        Thrust angle of attack epsilon = alpha + thrust_incidence_rad (rad).
    alpha_rad : float or ndarray
        Angle of attack CL / CL_alpha(M) (rad).
    mach : float or ndarray
        Mach number V / a(h).
    out_of_table : bool or ndarray of bool
        True where Mach or altitude was clipped to the table range (``beyond_table="clamp"``).
    """

    lift_n: Any
    drag_n: Any
    thrust_n: Any
    side_n: Any
    fuel_flow_kgps: Any
    thrust_aoa_rad: Any
    alpha_rad: Any
    mach: Any
    out_of_table: Any = False


# --------------------------------------------------------------------------------------
# Numeric input checks (the force law itself is allattitude.flight.model.forces.aero_forces).
# --------------------------------------------------------------------------------------


def _numeric(x: Any, name: str) -> tuple[Any, bool]:
    if isinstance(x, float) or (isinstance(x, int) and not isinstance(x, bool)):
        v = float(x)
        if not math.isfinite(v):
            raise NonFiniteError(f"{name}: contains NaN or infinity")
        return v, True
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: cannot be read as a float array ({exc})") from None
    if not np.all(np.isfinite(arr)):
        raise NonFiniteError(f"{name}: contains NaN or infinity")
    return arr, arr.ndim == 0


class Aircraft:
    """Base class: a point-mass aircraft model (SI inside).

    Subclasses provide :meth:`model_tables` (the tables of the one force law,
    :func:`allattitude.flight.model.forces.aero_forces`); :meth:`forces` (floats and NumPy
    arrays), :meth:`forces_casadi` (symbols) and the compiled simulation all evaluate it.

    Attributes
    ----------
    name : str
    mass_kg : float
        Initial mass (kg).
    wing_area_m2 : float
    limits : AircraftLimits
    thrust_incidence_rad : float
        eps0 in eps = alpha + eps0 (rad).
    isp_s : float or None
        Specific impulse (s); None means constant mass (fuel flow 0).
    beyond_table : {"clamp", "raise"}
    atmosphere_model : {"icao"}
        The standard atmosphere of every path (the ICAO tables of
        :mod:`allattitude.flight.model.atmosphere`).
    """

    name: str
    mass_kg: float
    wing_area_m2: float
    limits: AircraftLimits
    thrust_incidence_rad: float
    isp_s: float | None
    beyond_table: str
    atmosphere_model: str
    #: Table ranges (lo, hi); None = unbounded.
    mach_range: tuple[float, float] | None = None
    altitude_range_m: tuple[float, float] | None = None

    def _setup(self, beyond_table: str, atmosphere_model: str) -> None:
        if beyond_table not in _BEYOND:
            raise UnknownNameError(f"beyond_table: unknown option {beyond_table!r}; valid: {', '.join(_BEYOND)}")
        if atmosphere_model == "smooth":
            raise UnknownNameError(
                "atmosphere_model: 'smooth' was removed; every path (numeric, compiled, CasADi) now uses the "
                "one ICAO table atmosphere ('icao'), so an optimum re-simulates to the same trajectory")
        if atmosphere_model not in _ATM_MODELS:
            raise UnknownNameError(
                f"atmosphere_model: unknown option {atmosphere_model!r}; valid: {', '.join(_ATM_MODELS)}"
            )
        self.beyond_table = beyond_table
        self.atmosphere_model = atmosphere_model

    def _common(self, mass_kg: Any, wing_area_m2: Any, thrust_incidence_rad: Any, isp_s: Any) -> None:
        """Check and set the data every user aircraft has (InputError naming the parameter)."""
        self.mass_kg = bounded_float(mass_kg, "mass_kg", gt=0.0)
        self.wing_area_m2 = bounded_float(wing_area_m2, "wing_area_m2", gt=0.0)
        self.thrust_incidence_rad = finite_float(thrust_incidence_rad, "thrust_incidence_rad")
        self.isp_s = None if isp_s is None else bounded_float(isp_s, "isp_s", gt=0.0)

    # -- subclass hook -------------------------------------------------------------------
    def model_tables(self) -> dict[str, Any]:
        """Tables of the force law: ``cl_alpha``, ``cd0``, ``k_num``, ``k_den`` (1-D over Mach) and
        ``thrust_max`` (2-D over Mach and geometric altitude, N)."""
        raise NotImplementedError

    def params(self, *, g: float | None = None, thrust_sideslip_rad: float = 0.0,
               plane_heading_rad: float = 0.0) -> FlightParams:
        """The parameter record ``p`` of ``state_derivatives(x, u, p)`` for this aircraft.

        The default record (standard gravity, nu = 0, chi0 = 0) is built once and cached.
        """
        if g is None and thrust_sideslip_rad == 0.0 and plane_heading_rad == 0.0:
            p = self.__dict__.get("_params_default")
            if p is None:
                p = flight_params(self)
                self.__dict__["_params_default"] = p
            return p
        return flight_params(self, g=g, thrust_sideslip_rad=thrust_sideslip_rad,
                             plane_heading_rad=plane_heading_rad)

    # -- public --------------------------------------------------------------------------
    def _clip_flags(self, mach: Any, h_m: Any) -> Any:
        if type(mach) is float and type(h_m) is float:
            mr, hr = self.mach_range, self.altitude_range_m
            out_m = mr is not None and not (mr[0] <= mach <= mr[1])
            out_h = hr is not None and not (hr[0] <= h_m <= hr[1])
            if (out_m or out_h) and self.beyond_table == "raise":
                label, value, rng = ("mach", mach, mr) if out_m else ("h_m", h_m, hr)
                raise EnvelopeError(
                    f"{label}: {value:g} is outside the {self.name} table range [{rng[0]:g}, {rng[1]:g}]")
            return out_m or out_h
        flag = np.zeros(np.broadcast(mach, h_m).shape, dtype=bool)
        for var, rng, label in ((mach, self.mach_range, "mach"), (h_m, self.altitude_range_m, "h_m")):
            if rng is None:
                continue
            bad = (np.asarray(var) < rng[0]) | (np.asarray(var) > rng[1])
            if np.any(bad):
                if self.beyond_table == "raise":
                    value = float(np.asarray(var)[bad].flat[0]) if np.ndim(var) else float(var)
                    raise EnvelopeError(
                        f"{label}: {value:g} is outside the {self.name} table range [{rng[0]:g}, {rng[1]:g}]"
                    )
                flag = flag | bad
        return flag

    def forces(self, h_m: Any, speed_mps: Any, lift_coefficient: Any, throttle: Any) -> Forces:
        """Forces at altitude, speed, lift coefficient and throttle (floats or numpy arrays).

        Parameters
        ----------
        h_m : float or array_like
            Geometric altitude (m).
        speed_mps : float or array_like
            Airspeed V (m/s); the Mach number uses |V| (a signed V, as in the inertial method
            at the vertical, gives the same forces).
        lift_coefficient : float or array_like
            CL (dimensionless); alpha = CL / CL_alpha(M).
        throttle : float or array_like
            Power setting, thrust = throttle * T_max(M, h); normally in [0, 1] (not enforced).

        Returns
        -------
        Forces
            Arrays broadcast from the inputs (floats if all inputs are scalars).

        Raises
        ------
        NonFiniteError, InputError
            Non-finite inputs; altitude outside the atmosphere's range.
        EnvelopeError
            Outside the tables when ``beyond_table="raise"``.
        """
        if type(h_m) is float and type(speed_mps) is float and type(lift_coefficient) is float \
                and type(throttle) is float:
            return self._forces_scalar(h_m, speed_mps, lift_coefficient, throttle)
        h, s1 = _numeric(h_m, "h_m")
        v, s2 = _numeric(speed_mps, "speed_mps")
        cl, s3 = _numeric(lift_coefficient, "lift_coefficient")
        thr, s4 = _numeric(throttle, "throttle")
        if s1 and s2 and s3 and s4:
            return self._forces_scalar(float(h), float(v), float(cl), float(thr))
        _atm.check_altitude(h)
        p = self.params()
        shape = np.broadcast_shapes(np.shape(h), np.shape(v), np.shape(cl), np.shape(thr))
        if len(shape) == 1 and shape[0] >= _COMPILED_ROWS:
            # long 1-D inputs (recording a run): the compiled force law, row by row
            from .model._compiled import aero_forces_rows

            thrust, drag, lift, side, eps, fuel, alpha, mach = aero_forces_rows(
                *np.broadcast_arrays(h, v, cl, thr), p)
        else:
            with np.errstate(divide="ignore", invalid="ignore"):
                thrust, drag, lift, side, eps, fuel, alpha, mach = aero_forces(h, v, cl, thr, p)
        flag = self._clip_flags(mach, h)
        out = [lift, drag, thrust, side, fuel, eps, alpha, mach + 0.0 * lift]
        shape = np.broadcast_shapes(*(np.shape(o) for o in out), np.shape(flag))
        return Forces(*(np.broadcast_to(np.asarray(o, dtype=float), shape).copy() for o in out),
                      out_of_table=np.broadcast_to(flag, shape).copy())

    def _forces_scalar(self, h: float, v: float, cl: float, thr: float) -> Forces:
        """Float fast path: the compiled force law on one point (same function as the array path)."""
        for name, val in (("h_m", h), ("speed_mps", v), ("lift_coefficient", cl), ("throttle", thr)):
            if not math.isfinite(val):
                raise NonFiniteError(f"{name}: contains NaN or infinity")
        if not _atm.H_MIN_M <= h <= _atm.H_MAX_M:
            raise InputError(f"h_m: altitude {h} m is outside the standard-atmosphere range "
                             f"[{_atm.H_MIN_M}, {_atm.H_MAX_M}] m")
        from .model._compiled import aero_forces_scalar

        thrust, drag, lift, side, eps, fuel, alpha, mach = aero_forces_scalar(h, v, cl, thr, self.params())
        flag = self._clip_flags(mach, h)
        return Forces(lift, drag, thrust, 0.0, fuel, eps, alpha, mach, out_of_table=bool(flag))

    def forces_casadi(self, h_m: Any, speed_mps: Any, lift_coefficient: Any, throttle: Any) -> Forces:
        """Same as :meth:`forces` on CasADi expressions (SX or MX): the same tables and atmosphere.

        Returns a :class:`Forces` whose fields are CasADi expressions (``out_of_table`` is
        False: tables hold their edge values, as on every path -- bound Mach and h in the
        problem to stay inside them).
        """
        import casadi as ca

        ca.GlobalOptions.setNumpyMode(1)
        thrust, drag, lift, side, eps, fuel, alpha, mach = aero_forces(h_m, speed_mps, lift_coefficient, throttle,
                                                                       self.params())
        return Forces(lift, drag, thrust, side, fuel, eps, alpha, mach, out_of_table=False)

    def casadi_function(self) -> Any:
        """A cached ``casadi.Function`` ``(h_m, speed_mps, lift_coefficient, throttle) ->
        (lift_n, drag_n, thrust_n, side_n, fuel_flow_kgps, thrust_aoa_rad, alpha_rad, mach)``.

        Built once from :meth:`forces_casadi` on SX scalars.  Calling it with MX arguments
        (or in a ``map``) keeps one shared copy of the table expressions in an NLP instead of
        inlining them at every collocation node.
        """
        fn = getattr(self, "_casadi_fn", None)
        if fn is None:
            import casadi as ca

            syms = [ca.SX.sym(n) for n in ("h_m", "speed_mps", "lift_coefficient", "throttle")]
            fr = self.forces_casadi(*syms)
            names = ("lift_n", "drag_n", "thrust_n", "side_n", "fuel_flow_kgps", "thrust_aoa_rad", "alpha_rad",
                     "mach")
            outs = [ca.SX(getattr(fr, n)) if not isinstance(getattr(fr, n), ca.SX) else getattr(fr, n)
                    for n in names]
            fn = ca.Function(f"{self.name}_forces", syms, outs,
                             ["h_m", "speed_mps", "lift_coefficient", "throttle"], list(names))
            self._casadi_fn = fn
        return fn

    def lift_coefficient_from_alpha(self, alpha_rad: Any, h_m: Any, speed_mps: Any) -> Any:
        """CL = CL_alpha(M) * alpha at the Mach number of (h_m, speed_mps) (numeric inputs)."""
        unit = self.forces(h_m, speed_mps, 1.0, 0.0)  # alpha of CL = 1 is 1 / CL_alpha(M)
        out = np.asarray(alpha_rad, dtype=float) / np.asarray(unit.alpha_rad)
        return float(out) if out.ndim == 0 else out

    def __repr__(self) -> str:
        return (f"{type(self).__name__}(name={self.name!r}, mass_kg={self.mass_kg:g}, "
                f"wing_area_m2={self.wing_area_m2:g}, isp_s={self.isp_s})")


def _stall_speed(mass_kg: float, wing_area_m2: float, cl_max: float) -> float:
    rho0 = _atm.RHO0_KGPM3
    return math.sqrt(2.0 * mass_kg * G0_MPS2 / (rho0 * wing_area_m2 * cl_max))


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
            speed_min_mps=_stall_speed(self.mass_kg, self.wing_area_m2, cl_max),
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
        self.limits = limits if limits is not None else _default_limits(
            self.mass_kg, self.wing_area_m2, self.cl_alpha_per_rad)

    def model_tables(self) -> dict[str, Any]:
        return {"cl_alpha": _tables.constant(self.cl_alpha_per_rad), "cd0": _tables.constant(self.cd0_value),
                "k_num": _tables.constant(self.k_induced), "k_den": _tables.constant(1.0),
                "thrust_max": _tables.table2d_from_1d(_tables.constant(self.thrust_max_value_n))}


def _default_limits(mass_kg: float, wing_area_m2: float, cl_alpha: float) -> AircraftLimits:
    alpha_max = math.radians(20.0)
    cl_max = cl_alpha * alpha_max
    return AircraftLimits(alpha_max, cl_max, 7.33, _stall_speed(mass_kg, wing_area_m2, cl_max))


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
        self.limits = limits if limits is not None else _default_limits(
            self.mass_kg, self.wing_area_m2, float(np.min(cl_alpha_per_rad)))

    def model_tables(self) -> dict[str, Any]:
        thrust = _tables.constant(self._thrust_const) if self._thrust is None else self._thrust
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

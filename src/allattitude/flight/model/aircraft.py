"""The aircraft base of the flight model: :class:`Aircraft`, its :class:`AircraftLimits` and :class:`Forces`.

:class:`Aircraft` evaluates the one force law (:func:`allattitude.flight.model.forces.aero_forces`)
on floats, NumPy arrays (long 1-D inputs through the compiled law) and CasADi symbols, from the
tables a subclass gives (:meth:`Aircraft.model_tables`).  The aircraft themselves (F-4, constant
coefficients, Mach tables), the interpolation, the limits and the ``beyond_table`` rule are
described in :mod:`allattitude.flight.aircraft`, which re-exports every name of this module.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..._validate import bounded_float, finite_float
from ...constants import G0_MPS2
from ...errors import EnvelopeError, InputError, NonFiniteError, UnknownNameError
from . import atmosphere as _atm
from .forces import FlightParams, aero_forces, flight_params

__all__ = ["Aircraft", "AircraftLimits", "Forces", "EnvelopeError", "BEYOND_TABLE", "default_limits", "stall_speed"]

#: The ``beyond_table`` options: clip Mach and altitude to the tables, or raise EnvelopeError.
BEYOND_TABLE = ("clamp", "raise")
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
        if beyond_table not in BEYOND_TABLE:
            raise UnknownNameError(f"beyond_table: unknown option {beyond_table!r}; valid: {', '.join(BEYOND_TABLE)}")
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
               plane_heading_rad: float = 0.0, wind: Any = None) -> FlightParams:
        """The parameter record ``p`` of ``state_derivatives(x, u, p)`` for this aircraft.

        The default record (standard gravity, nu = 0, chi0 = 0, still air) is built once and cached.
        ``wind`` (a :mod:`allattitude.air` model) rides in the record (``p.wind_at``).
        """
        if wind is not None and wind.name == "none":
            wind = None  # still air: the same record as no wind
        if g is None and thrust_sideslip_rad == 0.0 and plane_heading_rad == 0.0 and wind is None:
            p = self.__dict__.get("_params_default")
            if p is None:
                p = flight_params(self)
                self.__dict__["_params_default"] = p
            return p
        return flight_params(self, g=g, thrust_sideslip_rad=thrust_sideslip_rad,
                             plane_heading_rad=plane_heading_rad, wind=wind)

    # -- public --------------------------------------------------------------------------
    def _clip_flags(self, mach: Any, h_m: Any) -> Any:
        if type(mach) is float and type(h_m) is float:
            mr, hr = self.mach_range, self.altitude_range_m
            out_m = mr is not None and not (mr[0] <= mach <= mr[1])
            out_h = hr is not None and not (hr[0] <= h_m <= hr[1])
            if (out_m or out_h) and self.beyond_table == "raise":
                label, value, rng = ("mach", mach, mr) if out_m else ("h_m", h_m, hr)
                assert rng is not None  # out_m / out_h imply their range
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
            from ._compiled import aero_forces_rows

            h_b, v_b, cl_b, thr_b = np.broadcast_arrays(h, v, cl, thr)
            thrust, drag, lift, side, eps, fuel, alpha, mach = aero_forces_rows(h_b, v_b, cl_b, thr_b, p)
        else:
            with np.errstate(divide="ignore", invalid="ignore"):
                thrust, drag, lift, side, eps, fuel, alpha, mach = aero_forces(h, v, cl, thr, p)
        flag = self._clip_flags(mach, h)
        out = [lift, drag, thrust, side, fuel, eps, alpha, mach + 0.0 * lift]
        shape = np.broadcast_shapes(*(np.shape(o) for o in out), np.shape(flag))
        lift, drag, thrust, side, fuel, eps, alpha, mach = (np.broadcast_to(np.asarray(o, dtype=float), shape).copy()
                                                            for o in out)
        return Forces(lift, drag, thrust, side, fuel, eps, alpha, mach, out_of_table=np.broadcast_to(flag, shape).copy())

    def _forces_scalar(self, h: float, v: float, cl: float, thr: float) -> Forces:
        """Float fast path: the compiled force law on one point (same function as the array path)."""
        for name, val in (("h_m", h), ("speed_mps", v), ("lift_coefficient", cl), ("throttle", thr)):
            if not math.isfinite(val):
                raise NonFiniteError(f"{name}: contains NaN or infinity")
        if not _atm.H_MIN_M <= h <= _atm.H_MAX_M:
            raise InputError(f"h_m: altitude {h} m is outside the standard-atmosphere range "
                             f"[{_atm.H_MIN_M}, {_atm.H_MAX_M}] m")
        from ._compiled import aero_forces_scalar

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


def stall_speed(mass_kg: float, wing_area_m2: float, cl_max: float) -> float:
    """1-g sea-level stall speed [m/s] of mass ``mass_kg`` on ``wing_area_m2`` at ``cl_max``."""
    rho0 = _atm.RHO0_KGPM3
    return math.sqrt(2.0 * mass_kg * G0_MPS2 / (rho0 * wing_area_m2 * cl_max))


def default_limits(mass_kg: float, wing_area_m2: float, cl_alpha: float) -> AircraftLimits:
    """The limits a user aircraft gets when it gives none: alpha_max 20 deg, cl_max = cl_alpha alpha_max,
    n_max 7.33, the 1-g sea-level stall speed at cl_max (assumptions, as for the F-4)."""
    alpha_max = math.radians(20.0)
    cl_max = cl_alpha * alpha_max
    return AircraftLimits(alpha_max, cl_max, 7.33, stall_speed(mass_kg, wing_area_m2, cl_max))

"""Point-mass aircraft models: lift, drag, side force, thrust and fuel flow.

Models
------
* :class:`F4` -- the Bryson, Desai & Hoffman (1969) F-4 data (``data/f4_bryson1969.toml``),
  converted to SI at load time with exact factors.
* :class:`ConstantCoefficientAircraft` -- user aircraft with constant ``cl_alpha``, ``cd0``,
  ``k_induced`` and ``thrust_max_n``.
* :class:`TableAircraft` -- user aircraft whose coefficients (and optionally maximum thrust)
  are tables against Mach.

All models share one force law (:func:`_force_law`)::

    q = rho V^2 / 2,  M = V / a,  alpha = CL / CL_alpha(M),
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

Each interpolant is stored as a cubic B-spline with doubled interior knots (the exact
B-spline form of a C1 piecewise-cubic Hermite).  The numeric path evaluates it with SciPy
(``BSpline`` / ``NdBSpline``); the CasADi path hands the *same knots and coefficients* to
``casadi.Function.bspline``.  So :meth:`Aircraft.forces` and :meth:`Aircraft.forces_casadi`
evaluate the same function (to rounding), not merely the same nodes.  The CasADi path
evaluates the pieces in Bernstein form selected by interval indicators, so it works on SX
and MX; scalar float calls use the same Bernstein form in pure Python (5x faster than
SciPy).  Measured: numeric vs CasADi forces agree to 1.9e-15 relative over 2000 random
points; scalar vs SciPy array path to 1.1e-15 (``tests/flight/test_aircraft.py``).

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

The CasADi path always clamps (use bounds in the optimization problem).

Atmosphere: the numeric path uses :func:`~allattitude.flight.atmosphere.atmosphere_icao`
(exact ICAO layers, agrees with ambiance to 1e-14) unless the aircraft was built with
``atmosphere_model="smooth"``; the CasADi path always uses
:func:`~allattitude.flight.atmosphere.atmosphere_smooth`.
"""

from __future__ import annotations

import bisect
import math
import tomllib
from dataclasses import dataclass
from importlib import resources
from typing import Any, Mapping

import numpy as np

from ..errors import InputError, NonFiniteError, UnknownNameError
from . import atmosphere as _atm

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
    "aircraft_from_mapping",
    "FT_TO_M",
    "LB_TO_KG",
    "LBF_TO_N",
    "G0_MPS2",
]

#: Exact unit factors.
FT_TO_M = 0.3048
LB_TO_KG = 0.45359237
G0_MPS2 = 9.80665
LBF_TO_N = LB_TO_KG * G0_MPS2  # 4.4482216152605 N

_BEYOND = ("clamp", "raise")
_ATM_MODELS = ("icao", "smooth")


class EnvelopeError(InputError):
    """A force evaluation left the range of an aircraft's tables (``beyond_table="raise"``)."""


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
# C1 piecewise-cubic Hermite interpolants stored as B-splines (numeric + CasADi).
# --------------------------------------------------------------------------------------


def _pchip_slopes(x: np.ndarray, y: np.ndarray, axis: int = 0) -> np.ndarray:
    from scipy.interpolate import PchipInterpolator

    return PchipInterpolator(x, y, axis=axis).derivative()(x)


def _hermite_knots(x: np.ndarray) -> np.ndarray:
    return np.concatenate([[x[0]] * 4, np.repeat(x[1:-1], 2), [x[-1]] * 4])


def _handle_layout(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For the 2n+2 coefficients of a double-knot cubic: node index, side (-1,0,+1), interval."""
    n = len(x) - 1
    h = np.diff(x)
    node = np.empty(2 * n + 2, dtype=int)
    side = np.empty(2 * n + 2)
    step = np.empty(2 * n + 2)
    node[0], side[0], step[0] = 0, 0.0, 0.0
    node[1], side[1], step[1] = 0, 1.0, h[0]
    for i in range(1, n):
        node[2 * i], side[2 * i], step[2 * i] = i, -1.0, h[i - 1]
        node[2 * i + 1], side[2 * i + 1], step[2 * i + 1] = i, 1.0, h[i]
    node[2 * n], side[2 * n], step[2 * n] = n, -1.0, h[n - 1]
    node[2 * n + 1], side[2 * n + 1], step[2 * n + 1] = n, 0.0, 0.0
    return node, side, step


def _bezier_nets_1d(x: np.ndarray, y: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Bezier control points (n, 4) of the cubic Hermite pieces on [x_i, x_i+1]."""
    h = np.diff(x)
    return np.stack([y[:-1], y[:-1] + h * d[:-1] / 3.0, y[1:] - h * d[1:] / 3.0, y[1:]], axis=1)


def _bernstein3(t: Any) -> tuple[Any, Any, Any, Any]:
    s = 1.0 - t
    return s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t


def _one_hot_interval(x: Any, nodes: np.ndarray) -> list[Any]:
    """Symbolic indicators of the interval containing x (x already clamped to the range)."""
    n = len(nodes) - 1
    ge = [x >= float(nodes[i]) for i in range(1, n)]
    ind = []
    for i in range(n):
        lo = 1.0 if i == 0 else ge[i - 1]
        hi = 0.0 if i == n - 1 else ge[i]
        ind.append(lo - hi)
    return ind


class _Hermite1D:
    """Monotone C1 cubic (PCHIP) through (x, y); numeric (SciPy B-spline) and CasADi paths.

    The numeric path is a cubic B-spline with doubled interior knots; the CasADi path
    evaluates the same pieces in Bernstein form, selected by interval indicators (works on
    SX and MX).
    """

    def __init__(self, x: np.ndarray, y: np.ndarray, name: str) -> None:
        from scipy.interpolate import BSpline

        self.x = np.asarray(x, dtype=float)
        self.y = np.asarray(y, dtype=float)
        self.name = name
        self.slopes = _pchip_slopes(self.x, self.y)
        node, side, step = _handle_layout(self.x)
        self.knots = _hermite_knots(self.x)
        self.coeffs = self.y[node] + side * step * self.slopes[node] / 3.0
        self._spline = BSpline(self.knots, self.coeffs, 3, extrapolate=False)
        self._nets = _bezier_nets_1d(self.x, self.y, self.slopes)

        self._xs = self.x.tolist()
        self._nets_list = self._nets.tolist()

    def __call__(self, x: Any) -> Any:
        if type(x) is float:
            return self.scalar(x)
        return self._spline(np.clip(x, self.x[0], self.x[-1]))

    def scalar(self, x: float) -> float:
        """Fast pure-Python evaluation at one point (same pieces, Bernstein form)."""
        xs = self._xs
        x = min(max(x, xs[0]), xs[-1])
        i = min(max(bisect.bisect_right(xs, x) - 1, 0), len(xs) - 2)
        t = (x - xs[i]) / (xs[i + 1] - xs[i])
        u = 1.0 - t
        c = self._nets_list[i]
        return u * u * u * c[0] + 3.0 * t * u * (u * c[1] + t * c[2]) + t * t * t * c[3]

    def casadi(self, x: Any) -> Any:
        import casadi as ca

        xc = ca.fmin(ca.fmax(x, float(self.x[0])), float(self.x[-1]))
        ind = _one_hot_interval(xc, self.x)
        h = np.diff(self.x)
        base = sum(ind[i] * float(self.x[i]) for i in range(len(ind)))
        width = sum(ind[i] * float(h[i]) for i in range(len(ind)))
        b = _bernstein3((xc - base) / width)
        out = 0.0
        for k in range(4):
            out = out + b[k] * sum(ind[i] * float(self._nets[i, k]) for i in range(len(ind)))
        return out


class _Hermite2D:
    """Tensor-product bicubic Hermite (PCHIP slopes) over a grid; numeric and CasADi paths.

    Numeric: 2-D cubic B-spline with doubled interior knots (SciPy ``NdBSpline``).  CasADi:
    the same bicubic patches in Bernstein form, selected by interval indicators.
    """

    def __init__(self, x: np.ndarray, y: np.ndarray, z: np.ndarray, name: str) -> None:
        from scipy.interpolate import NdBSpline

        self.x = np.asarray(x, dtype=float)
        self.y = np.asarray(y, dtype=float)
        self.z = np.asarray(z, dtype=float)
        self.name = name
        zx = _pchip_slopes(self.x, self.z, axis=0)
        zy = _pchip_slopes(self.y, self.z, axis=1)
        zxy = _pchip_slopes(self.y, zx, axis=1)
        nx, sx, hx = _handle_layout(self.x)
        ny, sy, hy = _handle_layout(self.y)
        ix, iy = np.ix_(nx, ny)
        ox = (sx * hx)[:, None]
        oy = (sy * hy)[None, :]
        self.coeffs = (self.z[ix, iy] + ox * zx[ix, iy] / 3.0 + oy * zy[ix, iy] / 3.0
                       + ox * oy * zxy[ix, iy] / 9.0)
        self.knots_x = _hermite_knots(self.x)
        self.knots_y = _hermite_knots(self.y)
        self._spline = NdBSpline((self.knots_x, self.knots_y), self.coeffs, 3, extrapolate=False)
        # Bezier nets per patch: nets[i, j, k, l] for patch [x_i, x_i+1] x [y_j, y_j+1].
        ddx = np.diff(self.x)[:, None]
        ddy = np.diff(self.y)[None, :]
        nxp, nyp = len(self.x) - 1, len(self.y) - 1
        nets = np.empty((nxp, nyp, 4, 4))
        for a, (di, sa) in enumerate(((0, 0.0), (0, 1.0), (1, -1.0), (1, 0.0))):
            for b, (dj, sb) in enumerate(((0, 0.0), (0, 1.0), (1, -1.0), (1, 0.0))):
                sl_x = slice(di, di + nxp)
                sl_y = slice(dj, dj + nyp)
                nets[:, :, a, b] = (self.z[sl_x, sl_y] + sa * ddx * zx[sl_x, sl_y] / 3.0
                                    + sb * ddy * zy[sl_x, sl_y] / 3.0
                                    + sa * sb * ddx * ddy * zxy[sl_x, sl_y] / 9.0)
        self._nets = nets

        self._xs = self.x.tolist()
        self._ys = self.y.tolist()
        self._nets_list = self._nets.tolist()

    def scalar(self, x: float, y: float) -> float:
        """Fast pure-Python evaluation at one point (same patches, Bernstein form)."""
        xs, ys = self._xs, self._ys
        x = min(max(x, xs[0]), xs[-1])
        y = min(max(y, ys[0]), ys[-1])
        i = min(max(bisect.bisect_right(xs, x) - 1, 0), len(xs) - 2)
        j = min(max(bisect.bisect_right(ys, y) - 1, 0), len(ys) - 2)
        t = (x - xs[i]) / (xs[i + 1] - xs[i])
        w = (y - ys[j]) / (ys[j + 1] - ys[j])
        ut, uw = 1.0 - t, 1.0 - w
        bx = (ut * ut * ut, 3.0 * t * ut * ut, 3.0 * t * t * ut, t * t * t)
        by = (uw * uw * uw, 3.0 * w * uw * uw, 3.0 * w * w * uw, w * w * w)
        net = self._nets_list[i][j]
        out = 0.0
        for a in range(4):
            row = net[a]
            out += bx[a] * (by[0] * row[0] + by[1] * row[1] + by[2] * row[2] + by[3] * row[3])
        return out

    def __call__(self, x: Any, y: Any) -> Any:
        if type(x) is float and type(y) is float:
            return self.scalar(x, y)
        xc = np.clip(x, self.x[0], self.x[-1])
        yc = np.clip(y, self.y[0], self.y[-1])
        xc, yc = np.broadcast_arrays(np.asarray(xc, dtype=float), np.asarray(yc, dtype=float))
        return self._spline(np.stack([xc, yc], axis=-1))

    def casadi(self, x: Any, y: Any) -> Any:
        import casadi as ca

        xc = ca.fmin(ca.fmax(x, float(self.x[0])), float(self.x[-1]))
        yc = ca.fmin(ca.fmax(y, float(self.y[0])), float(self.y[-1]))
        ix = _one_hot_interval(xc, self.x)
        iy = _one_hot_interval(yc, self.y)
        hx, hy = np.diff(self.x), np.diff(self.y)
        tx = (xc - sum(ix[i] * float(self.x[i]) for i in range(len(ix)))) / sum(
            ix[i] * float(hx[i]) for i in range(len(ix)))
        ty = (yc - sum(iy[j] * float(self.y[j]) for j in range(len(iy)))) / sum(
            iy[j] * float(hy[j]) for j in range(len(iy)))
        bx, by = _bernstein3(tx), _bernstein3(ty)
        out = 0.0
        for j in range(len(iy)):
            # Patch row j: a 1-D piecewise function of x for each Bezier index b.
            row = 0.0
            for b in range(4):
                for a in range(4):
                    cxa = sum(ix[i] * float(self._nets[i, j, a, b]) for i in range(len(ix)))
                    row = row + bx[a] * by[b] * cxa
            out = out + iy[j] * row
        return out


# --------------------------------------------------------------------------------------
# Force law (one source; numpy functions only).
# --------------------------------------------------------------------------------------


def _force_law(
    rho: Any, speed_mps: Any, lift_coefficient: Any, throttle: Any,
    cl_alpha: Any, cd0: Any, k_induced: Any, thrust_max_n: Any,
    wing_area_m2: float, thrust_incidence_rad: float, isp_s: float | None,
) -> tuple[Any, Any, Any, Any, Any, Any]:
    qs = 0.5 * rho * speed_mps * speed_mps * wing_area_m2
    lift = qs * lift_coefficient
    drag = qs * (cd0 + k_induced * lift_coefficient * lift_coefficient)
    thrust = throttle * thrust_max_n
    alpha = lift_coefficient / cl_alpha
    eps = alpha + thrust_incidence_rad
    fuel = 0.0 * thrust if isp_s is None else thrust / (isp_s * G0_MPS2)
    return lift, drag, thrust, alpha, eps, fuel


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

    Subclasses provide :meth:`_coefficients` (numeric) and :meth:`_coefficients_casadi`
    returning ``(cl_alpha, cd0, k_induced, thrust_max_n)`` at (Mach, h).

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
    atmosphere_model : {"icao", "smooth"}
        Atmosphere of the numeric path (CasADi always uses the smooth one).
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
        if atmosphere_model not in _ATM_MODELS:
            raise UnknownNameError(
                f"atmosphere_model: unknown option {atmosphere_model!r}; valid: {', '.join(_ATM_MODELS)}"
            )
        self.beyond_table = beyond_table
        self.atmosphere_model = atmosphere_model

    # -- subclass hooks ------------------------------------------------------------------
    def _coefficients(self, mach: Any, h_m: Any) -> tuple[Any, Any, Any, Any]:
        raise NotImplementedError

    def _coefficients_casadi(self, mach: Any, h_m: Any) -> tuple[Any, Any, Any, Any]:
        raise NotImplementedError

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
        h, s1 = _numeric(h_m, "h_m")
        v, s2 = _numeric(speed_mps, "speed_mps")
        cl, s3 = _numeric(lift_coefficient, "lift_coefficient")
        thr, s4 = _numeric(throttle, "throttle")
        scalar = s1 and s2 and s3 and s4
        if self.atmosphere_model == "icao":
            rho, a, _, _ = _atm.atmosphere_icao(h)
        else:
            rho, a, _, _ = _atm.atmosphere_smooth(h)
        mach = abs(v) / a  # Mach of the airspeed magnitude (V < 0 can occur in the inertial method)
        flag = self._clip_flags(mach, h)
        cla, cd0, k, tmax = self._coefficients(mach, h)
        lift, drag, thrust, alpha, eps, fuel = _force_law(
            rho, v, cl, thr, cla, cd0, k, tmax, self.wing_area_m2, self.thrust_incidence_rad, self.isp_s
        )
        if scalar:
            return Forces(float(lift), float(drag), float(thrust), 0.0, float(fuel), float(eps), float(alpha),
                          float(mach), out_of_table=bool(flag))
        out = [lift, drag, thrust, 0.0 * lift, fuel, eps, alpha, mach + 0.0 * lift]
        shape = np.broadcast_shapes(*(np.shape(o) for o in out), np.shape(flag))
        return Forces(*(np.broadcast_to(np.asarray(o, dtype=float), shape).copy() for o in out),
                      out_of_table=np.broadcast_to(flag, shape).copy())

    def forces_casadi(self, h_m: Any, speed_mps: Any, lift_coefficient: Any, throttle: Any) -> Forces:
        """Same as :meth:`forces` on CasADi expressions (SX or MX), smooth atmosphere, clamped tables.

        Returns a :class:`Forces` whose fields are CasADi expressions (``out_of_table`` is
        False: clamping is silent here -- bound Mach and h in the problem instead).
        """
        rho, a, _, _ = _atm.atmosphere_smooth(h_m)
        mach = abs(speed_mps) / a
        cla, cd0, k, tmax = self._coefficients_casadi(mach, h_m)
        lift, drag, thrust, alpha, eps, fuel = _force_law(
            rho, speed_mps, lift_coefficient, throttle, cla, cd0, k, tmax,
            self.wing_area_m2, self.thrust_incidence_rad, self.isp_s,
        )
        return Forces(lift, drag, thrust, 0.0 * lift, fuel, eps, alpha, mach,
                      out_of_table=False)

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
    rho0 = _atm.atmosphere_icao(0.0)[0]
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
        self._cla = _Hermite1D(mach_a, self.table_cl_alpha, "f4_cl_alpha")
        self._cd0 = _Hermite1D(mach_a, self.table_cd0, "f4_cd0")
        self._eta = _Hermite1D(mach_a, self.table_eta, "f4_eta")
        th = d["thrust"]
        self.thrust_mach = np.array(th["mach"], dtype=float)
        self.thrust_altitude_m = np.array(th["altitude_kft"], dtype=float) * 1000.0 * FT_TO_M
        self.table_thrust_n = np.array(th["thrust_klbf"], dtype=float) * 1000.0 * LBF_TO_N
        self.thrust_gap_mask = np.array(th["thrust_gap_mask"], dtype=bool)
        self._thrust = _Hermite2D(self.thrust_mach, self.thrust_altitude_m, self.table_thrust_n, "f4_thrust")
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

    def _coefficients(self, mach: Any, h_m: Any) -> tuple[Any, Any, Any, Any]:
        cla = self._cla(mach)
        return cla, self._cd0(mach), self._eta(mach) / cla, self._thrust(mach, h_m)

    def _coefficients_casadi(self, mach: Any, h_m: Any) -> tuple[Any, Any, Any, Any]:
        cla = self._cla.casadi(mach)
        return cla, self._cd0.casadi(mach), self._eta.casadi(mach) / cla, self._thrust.casadi(mach, h_m)


class ConstantCoefficientAircraft(Aircraft):
    """User aircraft with constant coefficients (SI).

    Parameters
    ----------
    name : str
    mass_kg, wing_area_m2, cl_alpha_per_rad, thrust_max_n : float
        Positive.
    cd0, k_induced : float
        Non-negative; CD = cd0 + k_induced CL^2.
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
        self.mass_kg = float(mass_kg)
        self.wing_area_m2 = float(wing_area_m2)
        self.cl_alpha_per_rad = float(cl_alpha_per_rad)
        self.cd0_value = float(cd0)
        self.k_induced = float(k_induced)
        self.thrust_max_value_n = float(thrust_max_n)
        self.thrust_incidence_rad = float(thrust_incidence_rad)
        self.isp_s = None if isp_s is None else float(isp_s)
        self.limits = limits if limits is not None else _default_limits(
            self.mass_kg, self.wing_area_m2, self.cl_alpha_per_rad)

    def _coefficients(self, mach: Any, h_m: Any) -> tuple[Any, Any, Any, Any]:
        return self.cl_alpha_per_rad, self.cd0_value, self.k_induced, self.thrust_max_value_n

    _coefficients_casadi = _coefficients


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
        self.mass_kg = float(mass_kg)
        self.wing_area_m2 = float(wing_area_m2)
        self.thrust_incidence_rad = float(thrust_incidence_rad)
        self.isp_s = None if isp_s is None else float(isp_s)
        m = np.asarray(mach, dtype=float)
        self.table_mach = m
        self._cla = _Hermite1D(m, np.asarray(cl_alpha_per_rad, dtype=float), f"{name}_cl_alpha")
        self._cd0 = _Hermite1D(m, np.asarray(cd0, dtype=float), f"{name}_cd0")
        self._k = _Hermite1D(m, np.asarray(k_induced, dtype=float), f"{name}_k")
        t = np.asarray(thrust_max_n, dtype=float)
        self._thrust = None if t.ndim == 0 else _Hermite1D(m, t, f"{name}_thrust")
        self._thrust_const = float(t) if t.ndim == 0 else None
        self.mach_range = (float(m[0]), float(m[-1]))
        self.limits = limits if limits is not None else _default_limits(
            self.mass_kg, self.wing_area_m2, float(np.min(cl_alpha_per_rad)))

    def _coefficients(self, mach: Any, h_m: Any) -> tuple[Any, Any, Any, Any]:
        t = self._thrust_const if self._thrust is None else self._thrust(mach)
        return self._cla(mach), self._cd0(mach), self._k(mach), t

    def _coefficients_casadi(self, mach: Any, h_m: Any) -> tuple[Any, Any, Any, Any]:
        t = self._thrust_const if self._thrust is None else self._thrust.casadi(mach)
        return self._cla.casadi(mach), self._cd0.casadi(mach), self._k.casadi(mach), t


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


def aircraft_from_mapping(d: Mapping[str, Any], source: str) -> Aircraft:
    """Aircraft from a TOML ``[aircraft]`` table (see :mod:`allattitude.flight.scenario`).

    Raises
    ------
    ConfigError
        Unknown/missing keys, wrong types, impossible values; the message names the key
        (``aircraft.<key>``) and ``source``.
    """
    from .scenario import _aircraft_from_table  # validation lives with the scenario schema

    return _aircraft_from_table(d, source)


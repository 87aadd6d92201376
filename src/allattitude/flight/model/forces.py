"""The point-mass force law and its parameter record ``p`` (one source for NumPy, numba and CasADi).

``p`` is a :class:`FlightParams` named tuple of numbers and one table array (SI units), built
once per run by :func:`flight_params` from an aircraft.  Every formulation's
``state_derivatives(x, u, p)`` calls :func:`aero_forces` with it, so the numeric, compiled
and symbolic derivatives evaluate the same function.

Force law (all aircraft)::

    q = rho V^2 / 2,  M = |V| / a(h),  alpha = CL / CL_alpha(M),
    CD = CD0(M) + (k_num(M) / k_den(M)) CL^2
    L = q S CL,  D = q S CD,  Y = 0 (zero sideslip),
    T = throttle * T_max(M, h),  eps = alpha + eps0,
    fuel flow = T * fuel_per_thrust   (1 / (Isp g0), or 0 for constant mass).

The induced-drag factor is a ratio of two tables so that both the F-4 form of Bryson et
al. (``k = eta / CL_alpha``, each interpolated on its own) and a tabulated ``k`` (``k_den``
= 1) are the same law.  Every table clamps its argument to its range (the value is held
beyond the table); Mach and altitude themselves are not clipped in q or M.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numba.extending import register_jitable

from .atmosphere import atmosphere_from_tables, atmosphere_tables
from .tables import pack_records, table2_eval, table_eval

__all__ = ["FlightParams", "flight_params", "aero_forces", "FORCE_OUTPUTS"]

FORCE_OUTPUTS = ("thrust_n", "drag_n", "lift_n", "side_n", "thrust_aoa_rad", "fuel_flow_kgps", "alpha_rad", "mach")


class FlightParams(NamedTuple):
    """Parameters ``p`` of ``state_derivatives(x, u, p)`` (SI units).

    Every table of the model is a record in the one array ``data`` (see
    :mod:`allattitude.flight.model.tables`); the ``*_at`` fields are their offsets.  One
    array and plain numbers make ``p`` cheap to pass into compiled code (measured: passing
    a record of 15 separate table arrays cost ~160 ns per force evaluation in reference
    counting alone) and easy to embed in a CasADi function.

    Attributes
    ----------
    g : float
        Gravity (m/s^2).
    thrust_sideslip_rad : float
        nu, the thrust direction's sideslip (thesis; 0 by default).
    plane_heading_rad : float
        chi0, the heading of the vertical plane (``vertical_plane`` only; 0 elsewhere).
    wing_area_m2, thrust_incidence_rad, fuel_per_thrust_kgpns : float
        S, eps0, and 1/(Isp g0) (0 for constant mass).
    data : ndarray, float64
        The table records.
    atm_t_at, atm_lnp_at : int
        Standard atmosphere over geopotential altitude: temperature (K), ln pressure (Pa).
    cla_at, cd0_at, kn_at, kd_at : int
        CL_alpha(M) (1/rad), CD0(M), k_num(M), k_den(M).
    thrust_at : int
        T_max(M, h) (N) over Mach and geometric altitude (m), a 2-D record.
    wind_at : int
        Offset of the wind record (:meth:`allattitude.air.models.WindModel.record`) in ``data``, or
        -1 for still air: the wind terms of :mod:`allattitude.flight.eom.wind` are skipped then,
        so still-air results are those of the equations without wind, bit for bit.
    """

    g: float
    thrust_sideslip_rad: float
    plane_heading_rad: float
    wing_area_m2: float
    thrust_incidence_rad: float
    fuel_per_thrust_kgpns: float
    data: np.ndarray
    atm_t_at: int
    atm_lnp_at: int
    cla_at: int
    cd0_at: int
    kn_at: int
    kd_at: int
    thrust_at: int
    wind_at: int = -1


def flight_params(aircraft: Any, *, g: float | None = None, thrust_sideslip_rad: float = 0.0,
                  plane_heading_rad: float = 0.0, wind: Any = None) -> FlightParams:
    """The parameter record of ``aircraft`` (anything with :meth:`model_tables`).

    Parameters
    ----------
    aircraft : Aircraft
        Provides ``model_tables()`` -> dict with ``cl_alpha``, ``cd0``, ``k_num``, ``k_den``
        (:class:`Table1D` over Mach) and ``thrust_max`` (:class:`Table2D` over Mach, h_m),
        and the floats ``wing_area_m2``, ``thrust_incidence_rad``, ``isp_s`` (or None).
    g : float, optional
        Gravity; default the standard 9.80665 m/s^2.
    wind : WindModel, optional
        The air's motion (:mod:`allattitude.air.models`): its record is appended to ``data``
        (``wind_at``).  None or ``NoWind()``: still air (``wind_at = -1``).
    """
    from ...constants import G0_MPS2

    t = aircraft.model_tables()
    atm_t, atm_lnp = atmosphere_tables()
    isp = aircraft.isp_s
    data, offs = pack_records([atm_t, atm_lnp, t["cl_alpha"], t["cd0"], t["k_num"], t["k_den"], t["thrust_max"]])
    wind_at = -1
    if wind is not None and wind.name != "none":
        wind_at = data.size
        data = np.ascontiguousarray(np.concatenate([data, wind.record()]), dtype=np.float64)
    data.setflags(write=False)
    return FlightParams(
        float(G0_MPS2 if g is None else g), float(thrust_sideslip_rad), float(plane_heading_rad),
        float(aircraft.wing_area_m2), float(aircraft.thrust_incidence_rad),
        0.0 if isp is None else 1.0 / (float(isp) * G0_MPS2), data, *offs)._replace(wind_at=wind_at)


@register_jitable
def aero_forces(h_m: Any, speed_mps: Any, lift_coefficient: Any, throttle: Any, p: FlightParams) -> Any:
    """Forces at (h, V, CL, throttle): ``(T, D, L, Q, eps, fuel_flow, alpha, mach)`` (SI).

    Pure, branch-free; floats, NumPy arrays (broadcast), CasADi expressions, numba.
    """
    d = p.data
    rho, a, _, _ = atmosphere_from_tables(h_m, d, p.atm_t_at, p.atm_lnp_at)
    mach = np.abs(speed_mps) / a  # |V|: the inertial method's V may change sign at the vertical
    cla = table_eval(mach, d, p.cla_at)
    cd0 = table_eval(mach, d, p.cd0_at)
    k = table_eval(mach, d, p.kn_at) / table_eval(mach, d, p.kd_at)
    tmax = table2_eval(mach, h_m, d, p.thrust_at)
    qs = 0.5 * rho * speed_mps * speed_mps * p.wing_area_m2
    lift = qs * lift_coefficient
    drag = qs * (cd0 + k * lift_coefficient * lift_coefficient)
    thrust = throttle * tmax
    alpha = lift_coefficient / cla
    return (thrust, drag, lift, 0.0 * lift, alpha + p.thrust_incidence_rad, thrust * p.fuel_per_thrust_kgpns,
            alpha, mach)

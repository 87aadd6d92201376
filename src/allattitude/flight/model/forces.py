"""The point-mass force law and its parameter record ``p`` (one source for NumPy, numba and CasADi).

``p`` is a :class:`FlightParams` named tuple of floats and table arrays (SI units), built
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
from .tables import Table1D, Table2D, pp2_eval, pp_eval

__all__ = ["FlightParams", "flight_params", "aero_forces", "FORCE_OUTPUTS"]

FORCE_OUTPUTS = ("thrust_n", "drag_n", "lift_n", "side_n", "thrust_aoa_rad", "fuel_flow_kgps", "alpha_rad", "mach")


class FlightParams(NamedTuple):
    """Parameters ``p`` of ``state_derivatives(x, u, p)`` (SI units; arrays are table data).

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
    atm_t_breaks, atm_t_coefs, atm_lnp_breaks, atm_lnp_coefs : ndarray
        Standard atmosphere tables over geopotential altitude
        (:func:`allattitude.flight.model.atmosphere.atmosphere_tables`).
    cla_breaks, cla_coefs, cd0_breaks, cd0_coefs, kn_breaks, kn_coefs, kd_breaks, kd_coefs : ndarray
        CL_alpha(M) (1/rad), CD0(M), k_num(M), k_den(M).
    thrust_bx, thrust_by, thrust_coefs : ndarray
        T_max(M, h) (N) over Mach and geometric altitude (m).
    """

    g: float
    thrust_sideslip_rad: float
    plane_heading_rad: float
    wing_area_m2: float
    thrust_incidence_rad: float
    fuel_per_thrust_kgpns: float
    atm_t_breaks: np.ndarray
    atm_t_coefs: np.ndarray
    atm_lnp_breaks: np.ndarray
    atm_lnp_coefs: np.ndarray
    cla_breaks: np.ndarray
    cla_coefs: np.ndarray
    cd0_breaks: np.ndarray
    cd0_coefs: np.ndarray
    kn_breaks: np.ndarray
    kn_coefs: np.ndarray
    kd_breaks: np.ndarray
    kd_coefs: np.ndarray
    thrust_bx: np.ndarray
    thrust_by: np.ndarray
    thrust_coefs: np.ndarray


def flight_params(aircraft: Any, *, g: float | None = None, thrust_sideslip_rad: float = 0.0,
                  plane_heading_rad: float = 0.0) -> FlightParams:
    """The parameter record of ``aircraft`` (anything with :meth:`model_tables`).

    Parameters
    ----------
    aircraft : Aircraft
        Provides ``model_tables()`` -> dict with ``cl_alpha``, ``cd0``, ``k_num``, ``k_den``
        (:class:`Table1D` over Mach) and ``thrust_max`` (:class:`Table2D` over Mach, h_m),
        and the floats ``wing_area_m2``, ``thrust_incidence_rad``, ``isp_s`` (or None).
    g : float, optional
        Gravity; default the standard 9.80665 m/s^2.
    """
    from ...constants import G0_MPS2

    t = aircraft.model_tables()
    atm_t, atm_lnp = atmosphere_tables()
    isp = aircraft.isp_s
    arr = lambda a: np.ascontiguousarray(a, dtype=np.float64)  # noqa: E731

    def tab1(x: Table1D) -> tuple[np.ndarray, np.ndarray]:
        return arr(x.breaks), arr(x.coefs)

    thr: Table2D = t["thrust_max"]
    return FlightParams(
        float(G0_MPS2 if g is None else g), float(thrust_sideslip_rad), float(plane_heading_rad),
        float(aircraft.wing_area_m2), float(aircraft.thrust_incidence_rad),
        0.0 if isp is None else 1.0 / (float(isp) * G0_MPS2),
        *tab1(atm_t), *tab1(atm_lnp), *tab1(t["cl_alpha"]), *tab1(t["cd0"]), *tab1(t["k_num"]),
        *tab1(t["k_den"]), arr(thr.bx), arr(thr.by), arr(thr.coefs))


@register_jitable
def aero_forces(h_m: Any, speed_mps: Any, lift_coefficient: Any, throttle: Any, p: FlightParams) -> Any:
    """Forces at (h, V, CL, throttle): ``(T, D, L, Q, eps, fuel_flow, alpha, mach)`` (SI).

    Pure, branch-free; floats, NumPy arrays (broadcast), CasADi expressions, numba.
    """
    rho, a, _, _ = atmosphere_from_tables(h_m, p.atm_t_breaks, p.atm_t_coefs, p.atm_lnp_breaks, p.atm_lnp_coefs)
    mach = np.abs(speed_mps) / a  # |V|: the inertial method's V may change sign at the vertical
    cla = pp_eval(mach, p.cla_breaks, p.cla_coefs)
    cd0 = pp_eval(mach, p.cd0_breaks, p.cd0_coefs)
    k = pp_eval(mach, p.kn_breaks, p.kn_coefs) / pp_eval(mach, p.kd_breaks, p.kd_coefs)
    tmax = pp2_eval(mach, h_m, p.thrust_bx, p.thrust_by, p.thrust_coefs)
    qs = 0.5 * rho * speed_mps * speed_mps * p.wing_area_m2
    lift = qs * lift_coefficient
    drag = qs * (cd0 + k * lift_coefficient * lift_coefficient)
    thrust = throttle * tmax
    alpha = lift_coefficient / cla
    return (thrust, drag, lift, 0.0 * lift, alpha + p.thrust_incidence_rad, thrust * p.fuel_per_thrust_kgpns,
            alpha, mach)


# ----------------------------------------------------------------------------------------------
# Packed form: the same record as one float64 vector (one argument for compiled kernels)
# ----------------------------------------------------------------------------------------------

_N_SCALARS = 6
_N_TABLES_1D = 6  # atm_t, atm_lnp, cla, cd0, kn, kd


def pack_params(p: FlightParams) -> np.ndarray:
    """``p`` as one contiguous float64 vector (header of table sizes, then the data).

    Layout: the 6 scalars; the interval counts of the six 1-D tables and (nx, ny) of the
    thrust table; then each table's breaks and coefficients in field order.  A compiled
    kernel takes this one array (cheap to pass from Python) and rebuilds the record with
    :func:`unpack_params` (array views, no copies).
    """
    head = [float(v) for v in p[:_N_SCALARS]]
    sizes, data = [], []
    for k in range(_N_TABLES_1D):
        b, c = p[_N_SCALARS + 2 * k], p[_N_SCALARS + 2 * k + 1]
        sizes.append(float(c.shape[0]))
        data += [b.ravel(), c.ravel()]
    sizes += [float(p.thrust_coefs.shape[0]), float(p.thrust_coefs.shape[1])]
    data += [p.thrust_bx.ravel(), p.thrust_by.ravel(), p.thrust_coefs.ravel()]
    return np.ascontiguousarray(np.concatenate([np.array(head + sizes), *data]), dtype=np.float64)


@register_jitable
def unpack_params(pv: np.ndarray) -> FlightParams:
    """The :class:`FlightParams` record of a vector made by :func:`pack_params` (views into ``pv``)."""
    o = _N_SCALARS + _N_TABLES_1D + 2
    n0 = int(pv[6])
    b0, c0 = pv[o:o + n0 + 1], pv[o + n0 + 1:o + n0 + 1 + 4 * n0].reshape((n0, 4))
    o += n0 + 1 + 4 * n0
    n1 = int(pv[7])
    b1, c1 = pv[o:o + n1 + 1], pv[o + n1 + 1:o + n1 + 1 + 4 * n1].reshape((n1, 4))
    o += n1 + 1 + 4 * n1
    n2 = int(pv[8])
    b2, c2 = pv[o:o + n2 + 1], pv[o + n2 + 1:o + n2 + 1 + 4 * n2].reshape((n2, 4))
    o += n2 + 1 + 4 * n2
    n3 = int(pv[9])
    b3, c3 = pv[o:o + n3 + 1], pv[o + n3 + 1:o + n3 + 1 + 4 * n3].reshape((n3, 4))
    o += n3 + 1 + 4 * n3
    n4 = int(pv[10])
    b4, c4 = pv[o:o + n4 + 1], pv[o + n4 + 1:o + n4 + 1 + 4 * n4].reshape((n4, 4))
    o += n4 + 1 + 4 * n4
    n5 = int(pv[11])
    b5, c5 = pv[o:o + n5 + 1], pv[o + n5 + 1:o + n5 + 1 + 4 * n5].reshape((n5, 4))
    o += n5 + 1 + 4 * n5
    nx, ny = int(pv[12]), int(pv[13])
    bx = pv[o:o + nx + 1]
    o += nx + 1
    by = pv[o:o + ny + 1]
    o += ny + 1
    ct = pv[o:o + 16 * nx * ny].reshape((nx, ny, 4, 4))
    return FlightParams(pv[0], pv[1], pv[2], pv[3], pv[4], pv[5], b0, c0, b1, c1, b2, c2, b3, c3, b4, c4,
                        b5, c5, bx, by, ct)

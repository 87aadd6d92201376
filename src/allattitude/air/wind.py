"""Wind fields W(x, y, h, t) and the partial derivatives the wind-gradient term needs.

Every function here is pure physics over scalars (docs/air.md): ``numpy`` functions only, tuples
out, branches through :func:`allattitude.integrate.select.where`, so one source runs on Python
floats, on NumPy arrays (element-wise, any common shape), on CasADi ``SX``/``MX`` symbols and
inside numba-compiled code (``register_jitable``).  The models as data (checked dataclasses
holding the parameters) are in :mod:`allattitude.air.models`; their :meth:`record` is the flat
parameter array read by :func:`wind_field`.

Frames and signs (docs/conventions.md): reference frame x north, y east, z down, h = -z.  The
wind vector is the velocity of the air over the ground, in north, east, down components [m/s].
``from_rad`` is meteorological (the direction the wind blows *from*, 0 = from north, pi/2 = from
east), so a wind of speed s from ``from_rad`` is ``W_n = -s cos(from)``, ``W_e = -s sin(from)``.

Every evaluator returns the same nested tuple ``(w, w_t, grad)``:

* ``w = (W_n, W_e, W_d)``: the wind [m/s];
* ``w_t = (dW_n/dt, dW_e/dt, dW_d/dt)``: its partial derivative in time [m/s^2];
* ``grad``: the 3x3 gradient ``dW_i/dx_j`` row-major as a 9-tuple [1/s], rows i = (n, e, d)
  components, columns j = (north, east, down) coordinates; a profile in altitude enters the
  third column with a minus sign (``dW/dz = -dW/dh``).

so that :func:`wind_rate` forms ``Wdot = dW/dt + grad(W) . v`` with the inertial (ground) velocity
``v`` in NED, the term the equations of motion subtract (issue 21, DESIGN.md section 9).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba.extending import register_jitable

from ..flight.model.tables import table_eval, table_slope
from ..integrate.select import both, where

__all__ = [
    "MODEL_CODES",
    "wind_none",
    "wind_uniform",
    "wind_power",
    "wind_log",
    "wind_table",
    "wind_gust",
    "wind_field",
    "wind_at",
    "wind_series",
    "wind_rate",
]

#: Model name -> the code in ``record[0]`` read by :func:`wind_field`.
MODEL_CODES = {"none": 0, "uniform": 1, "power": 2, "log": 3, "table": 4, "gust": 5, "series": 6}


@register_jitable
def _zero(x_m: Any, y_m: Any, h_m: Any, t_s: Any) -> Any:
    """A zero of the arguments' common shape and kind (so constant outputs broadcast)."""
    return 0.0 * (x_m + y_m + h_m + t_s)


@register_jitable
def _horizontal(z: Any, speed_mps: Any, dspeed_dh: Any, from_rad: Any, dspeed_dt: Any) -> Any:
    """``(w, w_t, grad)`` of a horizontal wind of speed ``speed_mps(h, t)`` from a fixed direction."""
    dn = -np.cos(from_rad)  # unit vector the wind blows toward
    de = -np.sin(from_rad)
    w = (dn * speed_mps + z, de * speed_mps + z, z)
    w_t = (dn * dspeed_dt + z, de * dspeed_dt + z, z)
    # d/d(down) = -d/dh
    grad = (z, z, -dn * dspeed_dh + z,
            z, z, -de * dspeed_dh + z,
            z, z, z)
    return w, w_t, grad


@register_jitable
def wind_none(x_m: Any, y_m: Any, h_m: Any, t_s: Any) -> Any:
    """Still air: every output zero (of the arguments' shape)."""
    z = _zero(x_m, y_m, h_m, t_s)
    return (z, z, z), (z, z, z), (z, z, z, z, z, z, z, z, z)


@register_jitable
def wind_uniform(x_m: Any, y_m: Any, h_m: Any, t_s: Any, speed_mps: Any, from_rad: Any) -> Any:
    """A uniform steady horizontal wind of ``speed_mps`` from ``from_rad``; no derivatives.

    Parameters
    ----------
    x_m, y_m, h_m, t_s : float, ndarray or casadi.SX/MX
        Position north, east, altitude [m] and time [s] (broadcast together).
    speed_mps : float
        Wind speed [m/s].
    from_rad : float
        Direction it blows from [rad], meteorological (0 = from north, clockwise).

    Returns
    -------
    (w, w_t, grad) : tuple of 3-, 3- and 9-tuples
        See the module docstring.
    """
    z = _zero(x_m, y_m, h_m, t_s)
    return _horizontal(z, speed_mps, z, from_rad, z)


@register_jitable
def wind_power(x_m: Any, y_m: Any, h_m: Any, t_s: Any, speed_mps: Any, from_rad: Any, reference_h_m: Any,
               exponent: Any, min_h_m: Any) -> Any:
    """Power-law shear ``W(h) = W_ref (h / h_ref)^p`` from a fixed direction.

    Below ``min_h_m`` the profile is the straight line from zero at h = 0 to the power law's value
    at ``min_h_m``, and zero for h <= 0: continuous everywhere, with a bounded gradient (the power
    law's own ``dW/dh = p W / h`` is unbounded at h -> 0).  No cap above ``reference_h_m``.

    Parameters
    ----------
    speed_mps : float
        ``W_ref``, the speed at ``reference_h_m`` [m/s].
    reference_h_m : float
        ``h_ref`` > 0 [m].
    exponent : float
        ``p`` > 0 (1/7 over open terrain).
    min_h_m : float
        Height > 0 below which the profile is linear to zero [m].

    Returns
    -------
    (w, w_t, grad) : see the module docstring.
    """
    z = _zero(x_m, y_m, h_m, t_s)
    hc = np.maximum(h_m, min_h_m)
    ratio = np.power(hc / reference_h_m, exponent)
    taper = np.minimum(np.maximum(h_m, 0.0), min_h_m) / min_h_m  # 1 above min_h_m
    above = where(h_m > min_h_m, 1.0, 0.0)
    below = where(both(h_m > 0.0, h_m < min_h_m), 1.0, 0.0)
    speed = speed_mps * ratio * taper
    dspeed_dh = speed_mps * (exponent * ratio / hc * above * taper + ratio * below / min_h_m)
    return _horizontal(z, speed, dspeed_dh, from_rad, z)


@register_jitable
def wind_log(x_m: Any, y_m: Any, h_m: Any, t_s: Any, speed_mps: Any, from_rad: Any, reference_h_m: Any,
             roughness_m: Any) -> Any:
    """Logarithmic shear ``W(h) = W_ref ln(h / z0) / ln(h_ref / z0)`` from a fixed direction.

    At and below the roughness length ``z0`` (where the log law reaches zero) the wind is zero:
    continuous at z0, the gradient jumps there from ``W_ref / (z0 ln(h_ref/z0))`` to zero.

    Parameters
    ----------
    speed_mps : float
        ``W_ref`` at ``reference_h_m`` [m/s].
    reference_h_m : float
        ``h_ref`` > ``roughness_m`` [m].
    roughness_m : float
        ``z0`` > 0 [m] (0.03 m open grass).

    Returns
    -------
    (w, w_t, grad) : see the module docstring.
    """
    z = _zero(x_m, y_m, h_m, t_s)
    hc = np.maximum(h_m, roughness_m)  # ln(1) = 0 below z0: both where-branches stay finite
    scale = speed_mps / np.log(reference_h_m / roughness_m)
    speed = scale * np.log(hc / roughness_m)
    dspeed_dh = scale / hc * where(h_m > roughness_m, 1.0, 0.0)
    return _horizontal(z, speed, dspeed_dh, from_rad, z)


@register_jitable
def wind_table(x_m: Any, y_m: Any, h_m: Any, t_s: Any, data: np.ndarray, offset_n: int, offset_e: int) -> Any:
    """Tabulated profile: north and east components, each a 1-D table of altitude.

    The components are piecewise cubics of h (:mod:`allattitude.flight.model.tables` records at
    ``data[offset_n]`` and ``data[offset_e]``, built by :class:`allattitude.air.models.TabulatedWind`
    as monotone PCHIP fits of the tabulated components), held at their edge values outside the
    tabulated altitudes (zero gradient there).

    Returns
    -------
    (w, w_t, grad) : see the module docstring.
    """
    z = _zero(x_m, y_m, h_m, t_s)
    h = h_m + z
    w = (table_eval(h, data, offset_n) + z, table_eval(h, data, offset_e) + z, z)
    grad = (z, z, -table_slope(h, data, offset_n) + z,
            z, z, -table_slope(h, data, offset_e) + z,
            z, z, z)
    return w, (z, z, z), grad


@register_jitable
def wind_gust(x_m: Any, y_m: Any, h_m: Any, t_s: Any, speed_mps: Any, from_rad: Any, up_rad: Any,
              start_s: Any, rise_s: Any, span_s: Any, amplitude_mps: Any) -> Any:
    """A steady wind plus a discrete 1-cosine gust in time at the aircraft.

    ``W = speed_mps e(from) + g(t) e_gust`` with ``e_gust`` the unit vector blowing from
    ``from_rad`` tilted ``up_rad`` above the horizontal (pi/2 = updraft) and, with
    ``tau = clip(t - start_s, 0, span_s)``, ``g = (A/2) (1 - cos(pi tau / rise_s))``:

    * ``span_s = rise_s``: the MIL-F-8785C / MIL-HDBK-1797 form -- rises over ``rise_s`` to A and
      holds A;
    * ``span_s = 2 rise_s``: the pulse -- rises to A over ``rise_s`` and returns to zero over the
      next ``rise_s``.

    Continuous with a continuous time derivative; the clip needs no branch since
    ``sin(pi tau / rise_s)`` vanishes at both ends.

    Parameters
    ----------
    speed_mps, from_rad : float
        The steady wind (may be 0) and the direction both blow from [m/s, rad].
    up_rad : float
        The gust's angle above the horizontal [rad].
    start_s, rise_s, span_s : float
        Gust start time, build-up time (length / airspeed), support (rise_s or 2 rise_s) [s].
    amplitude_mps : float
        A [m/s] (negative reverses the gust).

    Returns
    -------
    (w, w_t, grad) : see the module docstring.
    """
    z = _zero(x_m, y_m, h_m, t_s)
    tau = np.minimum(np.maximum(t_s - start_s, 0.0), span_s)
    phase = np.pi * tau / rise_s
    g = 0.5 * amplitude_mps * (1.0 - np.cos(phase))
    g_t = 0.5 * amplitude_mps * np.pi / rise_s * np.sin(phase)
    cu = np.cos(up_rad)
    en, ee, ed = -cu * np.cos(from_rad), -cu * np.sin(from_rad), -np.sin(up_rad)
    sn, se = -speed_mps * np.cos(from_rad), -speed_mps * np.sin(from_rad)
    w = (sn + en * g + z, se + ee * g + z, ed * g + z)
    w_t = (en * g_t + z, ee * g_t + z, ed * g_t + z)
    return w, w_t, (z, z, z, z, z, z, z, z, z)


@register_jitable
def wind_field(x_m: Any, y_m: Any, h_m: Any, t_s: Any, record: np.ndarray) -> Any:
    """The wind of the model whose parameter record is ``record`` (``WindModel.record()``).

    ``record[0]`` is the model code (:data:`MODEL_CODES`); the branch is on that number, which
    is always numeric, so the same source runs on every runtime (the position and time may be
    symbolic; the parameters are constants).

    Parameters
    ----------
    x_m, y_m, h_m, t_s : float, ndarray or casadi.SX/MX
        Position north, east, altitude [m] and time [s].
    record : ndarray, float64
        ``[code, parameters...]`` as :mod:`allattitude.air.models` lays it out.

    Returns
    -------
    (w, w_t, grad) : tuple of 3-, 3- and 9-tuples
        Wind [m/s], its time derivative [m/s^2] and gradient [1/s] (module docstring).
    """
    return wind_at(x_m, y_m, h_m, t_s, record, 0)


@register_jitable
def wind_series(t_s: Any, data: np.ndarray, at: int) -> Any:
    """``(w, w_t)`` of a time series of wind vectors (the turbulence along a flown path): linear in t
    between the nodes, held at the end values outside them (``w_t`` = 0 there).

    The record at ``data[at]``: ``[6, n, base offset, t (n, increasing), W_n (n), W_e (n), W_d (n),
    base record]`` (:class:`allattitude.air.series.WindSeries`).  Floats, NumPy arrays and numba; not
    CasADi (the node search needs a numeric time).
    """
    n = int(data[at + 1])
    tg = data[at + 3:at + 3 + n]
    k = np.minimum(np.maximum(np.searchsorted(tg, t_s, side="right") - 1, 0), n - 2)
    t_lo = tg[k]
    dt = tg[k + 1] - t_lo
    inside = where(both(t_s >= tg[0], t_s <= tg[n - 1]), 1.0, 0.0)
    frac = np.minimum(np.maximum((t_s - t_lo) / dt, 0.0), 1.0)
    o = at + 3 + n
    wn0, we0, wd0 = data[o + k], data[o + n + k], data[o + 2 * n + k]
    dn, de, dd = data[o + k + 1] - wn0, data[o + n + k + 1] - we0, data[o + 2 * n + k + 1] - wd0
    w = (wn0 + frac * dn, we0 + frac * de, wd0 + frac * dd)
    w_t = (inside * dn / dt, inside * de / dt, inside * dd / dt)
    return w, w_t


@register_jitable
def wind_at(x_m: Any, y_m: Any, h_m: Any, t_s: Any, data: np.ndarray, at: int) -> Any:
    """:func:`wind_field` of the record that starts at ``data[at]`` (a record packed into a larger
    array, as the flight parameter record carries it: ``FlightParams.data`` at ``wind_at``).

    Code 6 (a :class:`~allattitude.air.series.WindSeries`: turbulence along the path) adds its time
    series to its base model's wind; the other codes are the models themselves."""
    if int(data[at]) == 6:
        w, w_t, grad = _model_at(x_m, y_m, h_m, t_s, data, at + int(data[at + 2]))
        sw, sw_t = wind_series(t_s, data, at)
        return ((w[0] + sw[0], w[1] + sw[1], w[2] + sw[2]), (w_t[0] + sw_t[0], w_t[1] + sw_t[1], w_t[2] + sw_t[2]),
                grad)
    return _model_at(x_m, y_m, h_m, t_s, data, at)


@register_jitable
def _model_at(x_m: Any, y_m: Any, h_m: Any, t_s: Any, data: np.ndarray, at: int) -> Any:
    """The wind models of codes 0-5 (:func:`wind_at` without the series)."""
    code = int(data[at])
    if code == 1:
        return wind_uniform(x_m, y_m, h_m, t_s, data[at + 1], data[at + 2])
    if code == 2:
        return wind_power(x_m, y_m, h_m, t_s, data[at + 1], data[at + 2], data[at + 3], data[at + 4], data[at + 5])
    if code == 3:
        return wind_log(x_m, y_m, h_m, t_s, data[at + 1], data[at + 2], data[at + 3], data[at + 4])
    if code == 4:
        return wind_table(x_m, y_m, h_m, t_s, data, at + 2, at + int(data[at + 1]))
    if code == 5:
        return wind_gust(x_m, y_m, h_m, t_s, data[at + 1], data[at + 2], data[at + 3], data[at + 4], data[at + 5],
                         data[at + 6], data[at + 7])
    return wind_none(x_m, y_m, h_m, t_s)


@register_jitable
def wind_rate(w_t: Any, grad: Any, v_n: Any, v_e: Any, v_d: Any) -> Any:
    """``Wdot = dW/dt + grad(W) . v``: the wind's rate of change seen along the path.

    Parameters
    ----------
    w_t : 3-tuple
        ``dW/dt`` [m/s^2] (second item of an evaluator's result).
    grad : 9-tuple
        ``dW_i/dx_j`` row-major [1/s] (third item).
    v_n, v_e, v_d : float, ndarray or casadi.SX/MX
        The inertial (ground) velocity in NED [m/s]: air-relative velocity plus the wind.

    Returns
    -------
    (wdot_n, wdot_e, wdot_d) : tuple
        [m/s^2], NED.
    """
    return (w_t[0] + grad[0] * v_n + grad[1] * v_e + grad[2] * v_d,
            w_t[1] + grad[3] * v_n + grad[4] * v_e + grad[5] * v_d,
            w_t[2] + grad[6] * v_n + grad[7] * v_e + grad[8] * v_d)

"""Wind in the equations of motion: one composition for every formulation (issue 21, docs/air.md).

The state stays **air-relative**: V, the path angles (chi, gamma; psi, theta, phi) or the
quaternion describe the velocity of the aircraft relative to the air, v_air; the positions x,
y, h are over the ground.  With the wind W(x, y, h, t) (air over ground, NED) the inertial
velocity is ``v = v_air + W`` and Newton's law ``m dv/dt = F(v_air) + m g`` gives

    d(position)/dt = v_air + W,       d(v_air)/dt = F/m + g - Wdot,
    Wdot = dW/dt + (grad W) . v       (the rate of change of the wind along the path),

so every formulation's derivatives gain W in the position rates and ``-Wdot`` projected on
its own velocity coordinates (DESIGN.md section 9).  Each formulation module gives, per
equation set, two pure functions beside ``state_derivatives``:

* ``air_velocity(x, chi0) -> (v_n, v_e, v_d)``: the air velocity of the state, NED;
* ``wind_terms(x, w, wdot, chi0) -> tuple``: what W and Wdot add to each derivative (``chi0``:
  the vertical plane's heading, ``p.plane_heading_rad``; the others ignore it);

and :func:`composed` joins them to the wind record once: ``wind_terms_at(x, t, data, at, chi0)``
evaluates the wind at the state's position and the time t, forms Wdot with
:func:`allattitude.air.wind.wind_rate` from the inertial velocity and returns the additive terms.
All of it is branch-free numpy arithmetic: floats, NumPy arrays, CasADi ``SX``/``MX`` and numba
(the compiled kernel calls the same functions).  ``data``/``at`` are the flight parameter
record's ``p.data`` / ``p.wind_at`` (or a bare ``WindModel.record()`` with ``at = 0``); with no
wind (``p.wind_at < 0``) nothing here is evaluated.
"""

from __future__ import annotations

import importlib
from functools import lru_cache
from typing import Any, Callable

import numpy as np
from numba.extending import register_jitable

from ...air.wind import wind_at, wind_rate
from ...errors import InputError

__all__ = ["wind_effect", "path_angle_terms", "wind_axis_terms", "composed", "wind_functions",
           "wind_terms_of", "derivatives_in_wind", "checked_wind", "check_wind_for"]


@register_jitable
def wind_effect(x_m: Any, y_m: Any, h_m: Any, t_s: Any, v_n: Any, v_e: Any, v_d: Any, data: np.ndarray,
                at: int) -> Any:
    """``(w, wdot)``: the wind at (x, y, h, t) and its rate along the path of air velocity v (NED) [m/s, m/s^2]."""
    w, w_t, grad = wind_at(x_m, y_m, h_m, t_s, data, at)
    return w, wind_rate(w_t, grad, v_n + w[0], v_e + w[1], v_d + w[2])


@register_jitable
def path_angle_terms(V: Any, yaw: Any, pitch: Any, a0: Any, a1: Any, a2: Any) -> Any:
    """``(dV/dt, a_yaw, dpitch/dt)`` of an extra acceleration ``a`` for a velocity
    ``V (cos pitch cos yaw, cos pitch sin yaw, -sin pitch)`` in the frame of ``a``'s components:
    ``V' = a . i``, ``a_yaw = a . e_yaw = V cos(pitch) yaw'`` (the caller divides: the yaw rate is
    singular where cos(pitch) = 0, the regularized form is not), ``V pitch' = a . e_pitch`` with
    e_yaw = (-sin yaw, cos yaw, 0) and e_pitch = d i / d pitch."""
    cy, sy = np.cos(yaw), np.sin(yaw)
    cp, sp = np.cos(pitch), np.sin(pitch)
    dv = a0 * cp * cy + a1 * cp * sy - a2 * sp
    a_yaw = a1 * cy - a0 * sy
    dpitch = -(a0 * sp * cy + a1 * sp * sy + a2 * cp) / V
    return dv, a_yaw, dpitch


@register_jitable
def wind_axis_terms(c: Any, V: Any, a0: Any, a1: Any, a2: Any) -> Any:
    """``(dV/dt, q_w, r_w)`` of an extra acceleration ``a`` (reference-frame components) on wind axes
    ``c`` = C_wind<-ref (row-major 9-tuple): ``V' = a_x``, ``V r_w = a_y``, ``V q_w = -a_z``."""
    ax = c[0] * a0 + c[1] * a1 + c[2] * a2
    ay = c[3] * a0 + c[4] * a1 + c[5] * a2
    az = c[6] * a0 + c[7] * a1 + c[8] * a2
    return ax, -az / V, ay / V


def composed(air_velocity: Callable[..., Any], wind_terms: Callable[..., Any]) -> Callable[..., Any]:
    """``wind_terms_at(x, t, data, at, chi0)`` of one equation set: the wind record evaluated at the
    state and time, Wdot formed from the inertial velocity, the set's additive terms returned."""

    @register_jitable
    def wind_terms_at(x: Any, t: Any, data: np.ndarray, at: int, chi0: Any) -> Any:
        v = air_velocity(x, chi0)
        w, wdot = wind_effect(x[0], x[1], x[2], t, v[0], v[1], v[2], data, at)
        return wind_terms(x, w, wdot, chi0)

    return wind_terms_at


#: formulation -> its module (two_system_phi shares two_system's equations)
_MODULES = {"euler": "euler", "regularized": "regularized", "inertial": "inertial", "two_system": "two_system",
            "two_system_phi": "two_system", "two_system_rpy": "two_system_rpy",
            "vertical_plane": "vertical_plane", "quaternion": "quaternion"}


@lru_cache(maxsize=None)
def wind_functions(name: str, set_index: int = 1) -> tuple[Callable[..., Any], Callable[..., Any], Callable[..., Any]]:
    """``(air_velocity, wind_terms, wind_terms_at)`` of formulation ``name``'s equation set."""
    from ..._validate import choose

    choose("formulation", name, _MODULES, "formulation")
    mod = importlib.import_module(f"{__package__}.{_MODULES[name]}")
    suffix = "" if set_index == 1 else f"_set{set_index}"
    if not hasattr(mod, f"wind_terms{suffix}"):
        raise InputError(f"formulation {name!r}: no equation set {set_index!r}")
    return (getattr(mod, f"air_velocity{suffix}"), getattr(mod, f"wind_terms{suffix}"),
            getattr(mod, f"wind_terms_at{suffix}"))


def wind_terms_of(name: str, set_index: int, x: Any, t: Any, data: np.ndarray, at: int, chi0: Any = 0.0
                  ) -> tuple[Any, ...]:
    """The additive wind terms of formulation ``name`` (set ``set_index``) at state ``x`` and time ``t``."""
    return tuple(wind_functions(name, set_index)[2](x, t, data, at, chi0))


def derivatives_in_wind(name: str, set_index: int = 1) -> Callable[..., tuple[Any, ...]]:
    """``f(x, u, p, t)``: the set's ``state_derivatives(x, u, p)`` plus the wind of ``p`` (``p.wind_at``)
    at time ``t`` (regularized: t is the state's x[7]; its derivatives are per tau).  Floats, NumPy
    and CasADi symbols; still air (``p.wind_at < 0``) returns ``state_derivatives`` unchanged."""
    terms_at = wind_functions(name, set_index)[2]  # InputError for an unknown name or set
    mod = importlib.import_module(f"{__package__}.{_MODULES[name]}")
    fn = getattr(mod, "state_derivatives" if set_index == 1 else f"state_derivatives_set{set_index}")

    def f(x: Any, u: Any, p: Any, t: Any) -> tuple[Any, ...]:
        d = fn(x, u, p)
        if p.wind_at < 0:
            return tuple(d)
        extra = terms_at(x, t, p.data, p.wind_at, p.plane_heading_rad)
        return tuple(a + b for a, b in zip(d, extra))

    return f


def checked_wind(wind: Any) -> Any:
    """``wind`` if it is None or one of :mod:`allattitude.air`'s wind models (checked on construction), else
    InputError; ``NoWind()`` becomes None (still air)."""
    from ...air.models import WIND_MODELS
    from ...air.series import WindSeries

    if wind is None:
        return None
    if isinstance(wind, WindSeries):
        return wind
    if not isinstance(wind, WIND_MODELS):
        raise InputError(f"wind: expected a wind model of allattitude.air (UniformWind, PowerLawShear, LogShear, "
                         f"TabulatedWind, DiscreteGust, NoWind) or None, got {type(wind).__name__} {wind!r:.60}")
    return None if wind.name == "none" else wind


def check_wind_for(name: str, wind: Any, chi0: float) -> None:
    """InputError where formulation ``name`` cannot fly ``wind`` (a WindModel).

    ``vertical_plane`` keeps the air velocity in the plane of heading ``chi0`` with no side force:
    a wind whose rate of change along the path has a component across the plane would need one.
    A uniform wind from any direction is flown (it only carries the plane along); every other
    model must blow along the plane (from chi0 or chi0 + 180 deg; the table at every altitude).
    """
    if wind is None or name != "vertical_plane" or wind.name in ("none", "uniform"):
        return
    if wind.name == "series":  # turbulence: its base, then the series itself across the plane
        check_wind_for(name, wind.base, chi0)
        across = np.abs(wind.w_ned_mps[:, 0] * -np.sin(chi0) + wind.w_ned_mps[:, 1] * np.cos(chi0))
        if across.size and float(np.max(across)) > 1e-9:
            raise InputError(f"turbulence: formulation 'vertical_plane' has no side force and cannot fly a "
                             f"lateral gust component (up to {float(np.max(across)):.3g} m/s across its plane); "
                             "fly a 3-D formulation (e.g. 'quaternion' or 'euler')")
        return
    cn, ce = -np.sin(chi0), np.cos(chi0)  # unit vector across the plane (horizontal)
    if wind.name == "table":
        wn, we = wind.components()
        across = np.abs(wn * cn + we * ce)
        worst = float(np.max(across))
    else:
        frm = float(wind.from_rad)
        speed = max(abs(float(getattr(wind, "speed_mps", 0.0))), abs(float(getattr(wind, "amplitude_mps", 0.0))))
        worst = speed * abs(float(-np.cos(frm) * cn - np.sin(frm) * ce))
    if worst > 1e-9:
        raise InputError(f"wind: formulation 'vertical_plane' flies in the vertical plane of heading "
                         f"{np.degrees(chi0):.6g} deg and has no side force; a {wind.name!r} wind with a component "
                         f"across it ({worst:.3g} m/s) changes along the path out of the plane. Blow it along the "
                         "plane (from_deg = heading or heading + 180), use a uniform wind, or fly a 3-D "
                         "formulation (e.g. 'quaternion')")

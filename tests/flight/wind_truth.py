"""An independent integration of flight in wind for the tests (issue 21): the inertial velocity.

State ``(x, y, z, v_n, v_e, v_d, m)`` over the ground (NED, z down) with Newton's law written
directly, ``m dv/dt = F_aero(v - W) + T + m g``: the forces come from the package's force law
(:func:`allattitude.flight.model.forces.aero_forces` at the air-relative speed), but the frames
and kinematics are built here from the air velocity ``v_air = v - W(x, y, h, t)`` (nothing of a
formulation's angles, wind terms or projections is used):

* bank control: wind axes from v_air by cross products, the lift rotated by the bank mu about
  v_air from the vertical plane that holds it (3-2-1 wind angles);
* roll-rate control (quaternion): the wind-axis j_w carried as a state, turning with
  omega = p_w i_w + i_w x (d v_air/dt) / V (the air velocity's own turn plus the roll about it);
  d v_air/dt needs dW/dt along the path, taken here by a central difference of W itself.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from allattitude.flight.model.forces import aero_forces


def _wind(model, r, t):
    w, _, _ = model.evaluate(float(r[0]), float(r[1]), float(-r[2]), float(t))
    return np.array([float(c) for c in w])


def _wind_rate_fd(model, r, v, t, d=1e-5):
    """dW/dt along the path (r moving at ground velocity v): central difference of W."""
    return (_wind(model, r + v * d, t + d) - _wind(model, r - v * d, t - d)) / (2 * d)


def _forces(p, h, va, cl, thr, g, m, i_w, k_w):
    T, D, L, Q, eps, fuel, _, _ = aero_forces(h, va, cl, thr, p)
    F = (T * np.cos(eps) - D) * i_w - (T * np.sin(eps) + L) * k_w
    return F / m + np.array([0.0, 0.0, g]), fuel


def _bank_axes(v_air, mu):
    V = np.linalg.norm(v_air)
    i_w = v_air / V
    e_chi = np.array([-i_w[1], i_w[0], 0.0])
    e_chi /= np.linalg.norm(e_chi)
    k0 = np.cross(i_w, e_chi)
    k_w = -np.sin(mu) * e_chi + np.cos(mu) * k0
    return V, i_w, k_w


def fly_truth(aircraft, initial, controls, wind, t_end, *, roll_rate=False, rtol=1e-11, atol=1e-9, t_eval=None):
    """solve_ivp (DOP853) of the inertial velocity; returns the solution (``y``: x, y, z, v_n, v_e, v_d, m
    [, j_w]) with ``airspeed(t, y)`` helper values in ``sol.airspeed``."""
    p = aircraft.params()
    g = p.g
    chi, gam, mu0 = initial.heading_rad, initial.flight_path_rad, initial.bank_rad
    V0 = initial.speed_mps
    va0 = V0 * np.array([np.cos(gam) * np.cos(chi), np.cos(gam) * np.sin(chi), -np.sin(gam)])
    r0 = np.array([initial.x_m, initial.y_m, -initial.h_m])
    v0 = va0 + _wind(wind, r0, 0.0)
    m0 = initial.mass_kg if initial.mass_kg is not None else aircraft.mass_kg
    y0 = np.r_[r0, v0, m0]
    if roll_rate:
        _, i_w, k_w = _bank_axes(va0, mu0)
        y0 = np.r_[y0, np.cross(k_w, i_w)]  # j_w = k_w x i_w

    def rhs(t, y):
        r, v, m = y[:3], y[3:6], y[6]
        v_air = v - _wind(wind, r, t)
        cl, thr = float(controls.lift_coefficient(t)), float(controls.throttle(t))
        if not roll_rate:
            V, i_w, k_w = _bank_axes(v_air, float(controls.bank_rad(t)))
            a, fuel = _forces(p, -r[2], V, cl, thr, g, m, i_w, k_w)
            return np.r_[v, a, -fuel]
        V = np.linalg.norm(v_air)
        i_w = v_air / V
        j = y[7:10] - np.dot(y[7:10], i_w) * i_w
        j_w = j / np.linalg.norm(j)
        k_w = np.cross(i_w, j_w)
        a, fuel = _forces(p, -r[2], V, cl, thr, g, m, i_w, k_w)
        a_air = a - _wind_rate_fd(wind, r, v, t)
        omega = float(controls.roll_rate_rps(t)) * i_w + np.cross(i_w, a_air) / V
        return np.r_[v, a, -fuel, np.cross(omega, j_w)]

    sol = solve_ivp(rhs, (0.0, t_end), y0, method="DOP853", rtol=rtol, atol=atol, t_eval=t_eval, dense_output=True)
    assert sol.success, sol.message
    return sol


def truth_airspeed(wind, t, Y):
    """|v - W| along a truth solution (columns of ``Y``: states at times ``t``)."""
    return np.array([np.linalg.norm(Y[3:6, k] - _wind(wind, Y[:3, k], t[k])) for k in range(len(t))])

"""What one stage of the compiled flight kernel sees: controls, derivatives and event functions.

The per-formulation dispatch of :mod:`allattitude.flight._kernel` (numba, no reference counting):
the controls from their tables at a stage time, the formulation's ``state_derivatives`` in its
current set, the monitored event functions in the Python driver's order (the formulations' own
guards are their functions in :mod:`allattitude.flight.eom`, called here), and the range check
that makes the kernel hand a step over.  The layout constants (``F_*``, ``EV_*``, ``FL_*``) are
the contract with :mod:`allattitude.flight._fast`.
"""

from __future__ import annotations

import numpy as np
from numba.extending import register_jitable

from .eom import euler as _euler
from .eom import inertial as _inertial
from .eom import quaternion as _quaternion
from .eom import regularized as _regularized
from .eom import two_system as _two
from .eom import two_system_rpy as _rpy
from .eom import vertical_plane as _vplane
from .model.forces import aero_forces
from .model.tables import table_eval

KERNEL_FORMULATIONS = ("quaternion", "euler", "vertical_plane", "regularized", "inertial", "two_system_rpy",
                       "two_system", "two_system_phi")
N_STATE = (9, 7, 6, 8, 7, 8, 7, 7)
F_QUAT, F_EULER, F_VPLANE, F_REG, F_INERTIAL, F_RPY, F_TWO, F_TWO_PHI = range(8)

# monitored events, in the Python driver's order: the common ones (ground, load factor, CL,
# alpha, speed, mass), then the formulation's own
N_EVENTS = 9  # ..., the formulation's own events (6, 7, 8) or regularized's duration (7)
# event parameter vector: ground on/off, n_max, cl_max, alpha_max, v_min (nan = off), then the
# formulation's own tolerance (euler: singular_cos_tol; vertical_plane: bank_sin_tol), then the
# atmosphere range and the raise-mode table ranges (nan = not checked).
EV_GROUND, EV_NMAX, EV_CLMAX, EV_AMAX, EV_VMIN, EV_FORM, EV_HLO, EV_HHI, EV_MLO, EV_MHI, EV_TLO, EV_THI, EV_MASS, \
    EV_TEND, EV_FORM2, EV_PHIREF, EV_MUREF, EV_APPN, EV_APPE, EV_STEPC = range(20)
# EV_MASS: the mass floor of the "mass" event (nan = off); EV_TEND: end time (regularized); EV_FORM /
# EV_FORM2: two_system_rpy's sin of the switch angles to set 2 / back to set 1
# EV_PHIREF, EV_MUREF: two_system_phi's set-2 roll reference (Mode.phi_ref_rad, mu_star_ref_rad);
# EV_APPN, EV_APPE: two_system's approach direction (Mode.approach_n, approach_e)
# EV_STEPC: inertial's step_reduction_constant
EV_SIZE = 20
# flags: normalize, positive_quaternion (quaternion); time_based (False: regularized's tau); the
# formulation's vertical handling is on (inertial "flip", regularized cross_vertical)
FL_NORMALIZE, FL_POSITIVE, FL_TIME_BASED, FL_VERTICAL = range(4)


@register_jitable
def _speed(form_id, y):
    if form_id == F_INERTIAL:
        return np.sqrt(y[3] * y[3] + y[4] * y[4] + y[5] * y[5])
    return y[3]


@register_jitable
def _mass_of(form_id, y):
    return y[6] if form_id == F_REG else y[y.shape[0] - 1]


@register_jitable
def _control_time(form_id, s, y):
    """Physical time of a stage: the independent variable, or regularized's t = y[7]."""
    return y[7] if form_id == F_REG else s


@register_jitable
def _two_frac(y, ev):
    """two_system (method 2, set 2): horizontal velocity (fraction of V) along the approach direction."""
    return _two.along_approach(y, ev[EV_APPN], ev[EV_APPE])


@register_jitable
def _controls(t, cdata, co, bank_offset, thrust_factor, u):
    """u = (CL, throttle x thrust factor, attitude control + bank offset, t, attitude control) at t.

    u[3] caches the time; u[4] is the schedule's own attitude value (mu* for two_system_phi).

    RK stages share times (c = 1/2 twice; a step's last stage is the next step's first), so a
    repeated time costs nothing.
    """
    if t == u[3]:
        return
    u[0] = table_eval(t, cdata, co[0])
    u[1] = min(max(table_eval(t, cdata, co[1]), 0.0), 1.0) * thrust_factor  # ControlSchedule.throttle clips
    u[4] = table_eval(t, cdata, co[2])
    u[2] = u[4] + bank_offset
    u[3] = t


@register_jitable
def _outside(h, v, p, ev):
    """True where a state leaves what the Python path accepts (its force evaluation would raise)."""
    if not (ev[EV_HLO] <= h <= ev[EV_HHI]):
        return True
    if ev[EV_MLO] == ev[EV_MLO]:  # raise-mode tables: Mach and altitude ranges
        mach = aero_forces(h, v, 0.0, 0.0, p)[7]
        if not (ev[EV_MLO] <= mach <= ev[EV_MHI]):
            return True
    if ev[EV_TLO] == ev[EV_TLO] and not (ev[EV_TLO] <= h <= ev[EV_THI]):
        return True
    return False


@register_jitable(_nrt=False)  # as _segment (which calls it): no reference counting
def _events(form_id, set_idx, nst, t, y, p, cdata, co, bank_offset, thrust_factor, ev, g, u):
    """The monitored event functions of the Python driver, same formulas (g > 0: not reached)."""
    h, v, m = y[2], _speed(form_id, y), _mass_of(form_id, y)
    t = _control_time(form_id, t, y)
    _controls(t, cdata, co, bank_offset, thrust_factor, u)
    cl, thr = u[0], u[1]
    f = aero_forces(h, v, cl, thr, p)
    lift, alpha = f[2], f[6]
    g[0] = h if ev[EV_GROUND] > 0.0 else 1.0
    g[1] = ev[EV_NMAX] - lift / (m * p.g) if ev[EV_NMAX] == ev[EV_NMAX] else 1.0
    g[2] = ev[EV_CLMAX] - cl if ev[EV_CLMAX] == ev[EV_CLMAX] else 1.0
    g[3] = ev[EV_AMAX] - alpha if ev[EV_AMAX] == ev[EV_AMAX] else 1.0
    g[4] = v - ev[EV_VMIN] if ev[EV_VMIN] == ev[EV_VMIN] else 1.0
    g[5] = m - ev[EV_MASS] if ev[EV_MASS] == ev[EV_MASS] else 1.0
    g[8] = 1.0
    if form_id == F_RPY or form_id == F_TWO or form_id == F_TWO_PHI:  # set switch, the set's singularity
        if set_idx == 1:
            g[6] = _two.guard_to_set2(y, ev[EV_FORM])
        else:
            g[6] = _two.guard_to_set1(y, ev[EV_FORM2])
        g[7] = _two.guard_singular(y)
        if form_id == F_TWO and set_idx == 2:  # method 2: the vertical crossing
            g[8] = _two_frac(y, ev) - ev[EV_TEND]
    elif form_id == F_EULER or form_id == F_REG:  # singularity / vertical crossing at cos(gamma) = tol
        g[6] = np.cos(y[5]) - ev[EV_FORM]
    elif form_id == F_VPLANE:  # out of the plane
        g[6] = ev[EV_FORM] - abs(np.sin(u[2]))
    elif form_id == F_INERTIAL and ev[EV_FORM] == ev[EV_FORM]:  # vertical crossing (flip handling)
        g[6] = _inertial.guard_vertical(y, ev[EV_FORM])
    else:
        g[6] = 1.0
    if form_id != F_RPY and form_id != F_TWO and form_id != F_TWO_PHI:
        g[7] = ev[EV_TEND] - y[7] if form_id == F_REG else 1.0
    for i in range(N_EVENTS):
        if not np.isfinite(g[i]):
            g[i] = -np.inf  # like the Python driver's _safe: a failed evaluation counts as beyond


@register_jitable
def _add(out, d):
    for j in range(len(d)):
        out[j] += d[j]


@register_jitable
def _wind(form_id, set_idx, y, t, p, out):
    """Add the wind's terms (:mod:`allattitude.flight.eom.wind`) at time t to the derivatives in ``out``."""
    data, at, chi0 = p.data, p.wind_at, p.plane_heading_rad
    if form_id == F_QUAT:
        _add(out, _quaternion.wind_terms_at(y, t, data, at, chi0))
    elif form_id == F_VPLANE:
        _add(out, _vplane.wind_terms_at(y, t, data, at, chi0))
    elif form_id == F_REG:
        _add(out, _regularized.wind_terms_at(y, t, data, at, chi0))
    elif form_id == F_INERTIAL:
        _add(out, _inertial.wind_terms_at(y, t, data, at, chi0))
    elif form_id == F_RPY and set_idx == 1:
        _add(out, _rpy.wind_terms_at(y, t, data, at, chi0))
    elif form_id == F_RPY:
        _add(out, _rpy.wind_terms_at_set2(y, t, data, at, chi0))
    elif set_idx == 1:  # euler, and set 1 of two_system / two_system_phi
        _add(out, _euler.wind_terms_at(y, t, data, at, chi0))
    else:
        _add(out, _two.wind_terms_at_set2(y, t, data, at, chi0))


@register_jitable
def _deriv(form_id, set_idx, y, u, p, out, ev, windy):
    """The derivatives at state y with the controls u (u[3]: their physical time) into ``out``.

    ``windy`` is None in still air: numba prunes the wind branch at compile time (a kernel variant
    of its own), so still air runs the code without wind, bit for bit and at its speed (measured:
    with the branch compiled in but never taken, the quaternion step was ~20 % slower)."""
    _deriv_still(form_id, set_idx, y, u, p, out, ev)
    if windy is not None and p.wind_at >= 0:
        _wind(form_id, set_idx, y, u[3], p, out)


@register_jitable
def _deriv_still(form_id, set_idx, y, u, p, out, ev):
    if form_id == F_QUAT:
        d = _quaternion.state_derivatives(y, u, p)
        for j in range(9):
            out[j] = d[j]
    elif form_id == F_EULER:
        d = _euler.state_derivatives(y, u, p)
        for j in range(7):
            out[j] = d[j]
    elif form_id == F_VPLANE:
        d = _vplane.state_derivatives(y, u, p)
        for j in range(6):
            out[j] = d[j]
    elif form_id == F_REG:
        d = _regularized.state_derivatives(y, u, p)
        for j in range(8):
            out[j] = d[j]
    elif form_id == F_INERTIAL:
        d = _inertial.state_derivatives(y, u, p)
        for j in range(7):
            out[j] = d[j]
    elif form_id == F_RPY and set_idx == 1:
        d = _rpy.state_derivatives(y, u, p)
        for j in range(8):
            out[j] = d[j]
    elif form_id == F_RPY:  # two_system_rpy set 2: method 3 flies p_w = 0 there (A.14)
        d = _rpy.state_derivatives_set2(y, (u[0], u[1], 0.0), p)
        for j in range(8):
            out[j] = d[j]
    elif set_idx == 1:  # two_system, two_system_phi: set 1 is the euler formulation
        d = _euler.state_derivatives(y, u, p)
        for j in range(7):
            out[j] = d[j]
    else:
        if form_id == F_TWO:  # method 2: phi from mu by the updating formula (3.34)
            phi = _two.phi_from_mu(u[2], y[4], y[5])
        else:  # method 4: phi follows the increments of mu* from the switch
            phi = ev[EV_PHIREF] + u[4] - ev[EV_MUREF]
        d = _two.state_derivatives_set2(y, (u[0], u[1], phi), p)
        for j in range(7):
            out[j] = d[j]

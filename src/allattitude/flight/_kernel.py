"""Compiled fixed-step flight driver (numba, cached): single runs and batches of runs.

The fixed-step driver of :mod:`allattitude.flight.simulate` hands the run to :func:`advance`
whenever it stands at a state with no event pending.  The kernel takes explicit Runge-Kutta
steps of the formulation's ``state_derivatives`` on the same grid as the Python loop (same
step arithmetic, same tableau order), with the controls evaluated from their tables, and
records every accepted step.  When an event function crosses from > 0 to <= 0 in a step
(ground, load factor, lift coefficient, angle of attack, minimum speed, the formulation's
own singularity / out-of-plane event) it locates the crossing by the same Illinois
iteration on the sub-step length as the Python driver and returns the located state
(``EVENT``).  It returns to Python without taking the step (``HANDOFF``) when

* the new state is not finite,
* a stage leaves the atmosphere's range (or an aircraft table with ``beyond_table="raise"``),
* the located event is bounded only by failed evaluations, or the step budget is used up;

the Python loop then takes that step itself and states the failure.  :func:`batch` runs many
trajectories with the same body in parallel (``prange``); a row of a batch is bit-identical
to the single run of the same inputs whenever neither hands off.

Formulations the kernel runs: all eight -- ``quaternion``, ``euler``, ``vertical_plane``,
``regularized`` (in tau; its near-vertical step rule is shared with the Python hook; the run ends
at the physical-time ``duration`` event), ``inertial`` and ``two_system`` (their step-rule memory is
passed in and out; where their step reduction toward the vertical would act the kernel hands the
step over), ``two_system_phi`` (without a Python ``phi_schedule``) and ``two_system_rpy`` (the set
index is passed in).  Located switch and crossing events are applied by the Python driver
(``Formulation.handle``), which then hands back.  :func:`batch` flies the formulations
whose every event ends a run (quaternion, euler, vertical_plane).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np
from numba import njit, prange
from numba.extending import register_jitable

from ..integrate.explicit import illinois_point, illinois_update, rk_combine, rk_stage_input
from .eom import euler as _euler
from .eom import inertial as _inertial
from .eom import quaternion as _quaternion
from .eom import regularized as _regularized
from .eom import two_system as _two
from .eom import two_system_rpy as _rpy
from .eom import vertical_plane as _vplane
from .eom.inertial import APPROACH_LOOKAHEAD
from .model._compiled import JIT_OPTIONS, source_tag
from .model.forces import aero_forces
from .model.tables import table_eval

__all__ = ["KERNEL_FORMULATIONS", "kernels", "EV_SIZE", "DONE", "HANDOFF", "FULL", "EVENT", "START", "N_EVENTS"]

KERNEL_FORMULATIONS = ("quaternion", "euler", "vertical_plane", "regularized", "inertial", "two_system_rpy",
                       "two_system", "two_system_phi")
N_STATE = (9, 7, 6, 8, 7, 8, 7, 7)
F_QUAT, F_EULER, F_VPLANE, F_REG, F_INERTIAL, F_RPY, F_TWO, F_TWO_PHI = range(8)

# kernel return codes (START: a batch row whose event was already reached at the start)
DONE, HANDOFF, FULL, EVENT, START = 0, 1, 2, 3, 4
# why a run was handed off (or, in a batch, failed)
WHY_NONE, WHY_NONFINITE, WHY_OUTSIDE, WHY_BUDGET, WHY_NOT_GENUINE, WHY_STEP_RULE = 0, 1, 2, 3, 4, 5
# monitored events, in the Python driver's order: the common ones (ground, load factor, CL,
# alpha, speed, mass), then the formulation's own
N_EVENTS = 9  # ..., the formulation's own events (6, 7, 8) or regularized's duration (7)
# event parameter vector: ground on/off, n_max, cl_max, alpha_max, v_min (nan = off), then the
# formulation's own tolerance (euler: singular_cos_tol; vertical_plane: bank_sin_tol), then the
# atmosphere range and the raise-mode table ranges (nan = not checked).
EV_GROUND, EV_NMAX, EV_CLMAX, EV_AMAX, EV_VMIN, EV_FORM, EV_HLO, EV_HHI, EV_MLO, EV_MHI, EV_TLO, EV_THI, EV_MASS, \
    EV_TEND, EV_FORM2, EV_PHIREF, EV_MUREF, EV_APPN, EV_APPE = range(19)
# EV_MASS: the mass floor of the "mass" event (nan = off); EV_TEND: end time (regularized); EV_FORM /
# EV_FORM2: two_system_rpy's sin of the switch angles to set 2 / back to set 1
# EV_PHIREF, EV_MUREF: two_system_phi's set-2 roll reference (Mode.phi_ref_rad, mu_star_ref_rad);
# EV_APPN, EV_APPE: two_system's approach direction (Mode.approach_n, approach_e)
EV_SIZE = 19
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
    return np.sin(y[5]) * ev[EV_APPN] + np.cos(y[5]) * np.sin(y[4]) * ev[EV_APPE]


@register_jitable
def _abs_gamma_inertial(y):
    return abs(np.arctan2(y[5], np.sqrt(y[3] * y[3] + y[4] * y[4])))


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
            g[6] = ev[EV_FORM] - abs(np.sin(y[5]))
        else:
            g[6] = abs(np.cos(y[4]) * np.cos(y[5])) - ev[EV_FORM2]
        g[7] = np.cos(y[5]) - 1e-3
        if form_id == F_TWO and set_idx == 2:  # method 2: the vertical crossing
            g[8] = _two_frac(y, ev) - ev[EV_TEND]
    elif form_id == F_EULER or form_id == F_REG:  # singularity / vertical crossing at cos(gamma) = tol
        g[6] = np.cos(y[5]) - ev[EV_FORM]
    elif form_id == F_VPLANE:  # out of the plane
        g[6] = ev[EV_FORM] - abs(np.sin(u[2]))
    elif form_id == F_INERTIAL and ev[EV_FORM] == ev[EV_FORM]:  # vertical crossing (flip handling)
        g[6] = np.sqrt(y[3] * y[3] + y[4] * y[4]) / v - ev[EV_FORM]
    else:
        g[6] = 1.0
    if form_id != F_RPY and form_id != F_TWO and form_id != F_TWO_PHI:
        g[7] = ev[EV_TEND] - y[7] if form_id == F_REG else 1.0
    for i in range(N_EVENTS):
        if not np.isfinite(g[i]):
            g[i] = -np.inf  # like the Python driver's _safe: a failed evaluation counts as beyond


@register_jitable
def _deriv(form_id, set_idx, y, u, p, out, ev):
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


@register_jitable
def _rk(form_id, set_idx, n, A, B, C, y, s, h, p, cdata, co, bank_offset, thrust_factor, ev, k, yi, u, out):
    """One explicit RK step of length h from (s, y) into ``out``; False if a stage left the model's range
    (``out`` is then NaN, as the Python driver's failed step).  The step's arithmetic is
    :mod:`allattitude.integrate.explicit`'s numba twin (bit-for-bit its generic step)."""
    for i in range(B.shape[0]):
        rk_stage_input(A, i, h, y, k, n, yi)
        if _outside(yi[2], _speed(form_id, yi), p, ev):
            for j in range(n):
                out[j] = np.nan
            return False
        _controls(_control_time(form_id, s + C[i] * h, yi), cdata, co, bank_offset, thrust_factor, u)
        _deriv(form_id, set_idx, yi, u, p, k[i], ev)
    rk_combine(B, h, y, k, n, out)
    return True


@register_jitable
def _g_one(form_id, set_idx, n, idx, t, y, p, cdata, co, bank_offset, thrust_factor, ev, g, u):
    for j in range(n):
        if not np.isfinite(y[j]):
            return -np.inf
    if _outside(y[2], _speed(form_id, y), p, ev):
        return -np.inf
    _events(form_id, set_idx, n, t, y, p, cdata, co, bank_offset, thrust_factor, ev, g, u)
    return g[idx]


@register_jitable
def _locate(form_id, set_idx, n, idx, A, B, C, y, s, h, g_a, p, cdata, co, bank_offset, thrust_factor, ev, k, yi, u,
            yc, yb, g):
    """Illinois root finding on the sub-step length (the Python driver's ``_locate`` loop around the one
    iteration :func:`allattitude.integrate.explicit.illinois_update`).

    Returns (h_e, genuine); the located state is left in ``yb``.
    """
    a, fa = 0.0, g_a
    b = h
    _rk(form_id, set_idx, n, A, B, C, y, s, h, p, cdata, co, bank_offset, thrust_factor, ev, k, yi, u, yb)
    fb = _g_one(form_id, set_idx, n, idx, s + h, yb, p, cdata, co, bank_offset, thrust_factor, ev, g, u)
    side = 0.0
    tol = 1e-12 * max(1.0, abs(s)) + 1e-10 * h
    for _ in range(80):
        if b - a <= tol:
            break
        c = illinois_point(a, fa, b, fb)
        _rk(form_id, set_idx, n, A, B, C, y, s, c, p, cdata, co, bank_offset, thrust_factor, ev, k, yi, u, yc)
        fc = _g_one(form_id, set_idx, n, idx, s + c, yc, p, cdata, co, bank_offset, thrust_factor, ev, g, u)
        a, fa, b, fb, side, moved_a = illinois_update(a, fa, b, fb, c, fc, side)
        if not moved_a:
            for j in range(n):
                yb[j] = yc[j]
        if fc == 0.0:
            break
    genuine = np.isfinite(fb)
    for j in range(n):
        if not np.isfinite(yb[j]):
            genuine = False
    return b, genuine


@register_jitable
def _scratch(S, n):
    """Work arrays of :func:`_segment` for an S-stage tableau and n states: (stages (S, n), rows (7, >= n))."""
    return np.empty((S, n)), np.empty((7, max(n, N_EVENTS)))


@register_jitable(_nrt=False)
def _segment(form_id, set_idx, A, B, C, y, s, k_grid, n_done, t0, t_end, step, max_steps, p, cdata, co,
             bank_offset, thrust_factor, ev, flags, out_s, out_y, out_eps, row0, stride, loc, memo, k, w):
    """Steps from (s, y) until the end, an event, a hand-off or a full buffer.

    Returns ``(code, s, k_grid, n_done, rows, why, event_index, h_event)``; on ``EVENT`` the
    located state is in ``loc`` and ``s`` is the start of the step that holds the event.
    Rows are written for every ``stride``-th accepted step (``stride`` <= 0: none).
    ``memo`` = (last |gamma|, previous |gamma|, previous step; nan = none) is the inertial
    formulation's step-rule memory (``Mode.memo_value`` / ``memo_prev``), updated in place.
    ``k``, ``w``: work arrays from :func:`_scratch`.

    Compiled without numba's reference counting (``_nrt=False``; so is everything it calls):
    it allocates nothing, and the counting of the arrays handed down every call (the
    parameter record, the state, the tables) cost more than half of a step (measured: atomic
    increments and decrements were 45 % of a recorded quaternion run).
    """
    time_based = flags[FL_TIME_BASED]
    n = y.shape[0]
    yi = w[0, :n]
    y_new = w[1, :n]
    yc = w[2, :n]
    u = w[3, :5]
    u[3] = np.nan  # no cached control time yet
    g_old = w[4, :N_EVENTS]
    g_new = w[5, :N_EVENTS]
    g_tmp = w[6, :N_EVENTS]
    _events(form_id, set_idx, n, s, y, p, cdata, co, bank_offset, thrust_factor, ev, g_old, u)
    rows = row0
    cap = out_s.shape[0]
    tol_end = 1e-12 * max(1.0, abs(t_end))
    while True:
        if time_based and s >= t_end - tol_end:
            return DONE, s, k_grid, n_done, rows, WHY_NONE, -1, 0.0
        if stride > 0 and rows >= cap:
            return FULL, s, k_grid, n_done, rows, WHY_NONE, -1, 0.0
        if n_done + 1 > max_steps:
            return HANDOFF, s, k_grid, n_done, rows, WHY_BUDGET, -1, 0.0
        s_next = t0 + (k_grid + 1) * step
        kg = k_grid
        if s_next - s <= 1e-9 * step:
            kg = k_grid + 1
            s_next = t0 + (kg + 1) * step
        if time_based:
            s_next = min(s_next, t_end)
        h = s_next - s
        # the formulations' step-size rules near the vertical (the regularized one is shared; the
        # inertial reduction stays the Python driver's: the step is handed over where it would act)
        if form_id == F_REG and abs(np.cos(y[5])) < 0.1:
            _controls(_control_time(form_id, s, y), cdata, co, bank_offset, thrust_factor, u)
            _deriv(form_id, set_idx, y, u, p, yc, ev)
            h = _regularized.tau_step_near_vertical(h, np.cos(y[5]), yc[5], yc[4])
        if form_id == F_TWO and set_idx == 2 and memo[1] == memo[1]:  # TwoSystemFormulation.propose_step
            f_k = _two_frac(y, ev)
            df = f_k - memo[1]
            if df < 0.0 and f_k + APPROACH_LOOKAHEAD * df * (h / memo[2]) <= 0.0:
                return HANDOFF, s, k_grid, n_done, rows, WHY_STEP_RULE, -1, 0.0
        if form_id == F_INERTIAL and flags[FL_VERTICAL]:
            if memo[0] != memo[0]:
                memo[0] = _abs_gamma_inertial(y)
            if memo[1] == memo[1]:
                g_k = _abs_gamma_inertial(y)
                dg = g_k - memo[1]
                if dg > 0.0 and g_k + APPROACH_LOOKAHEAD * dg * (h / memo[2]) >= 0.5 * np.pi:
                    return HANDOFF, s, k_grid, n_done, rows, WHY_STEP_RULE, -1, 0.0
        ok = _rk(form_id, set_idx, n, A, B, C, y, s, h, p, cdata, co, bank_offset, thrust_factor, ev, k, yi, u,
                 y_new)
        finite = ok
        for j in range(n):
            if not np.isfinite(y_new[j]):
                finite = False
        if finite and _outside(y_new[2], _speed(form_id, y_new), p, ev):
            finite = False
        if finite:
            _events(form_id, set_idx, n, s + h, y_new, p, cdata, co, bank_offset, thrust_factor, ev, g_new, u)
        else:
            for i in range(N_EVENTS):
                g_new[i] = -np.inf
        best, best_h = -1, 0.0
        for i in range(N_EVENTS):
            if g_old[i] > 0.0 and g_new[i] <= 0.0:
                h_e, genuine = _locate(form_id, set_idx, n, i, A, B, C, y, s, h, g_old[i], p, cdata, co, bank_offset,
                                       thrust_factor, ev, k, yi, u, yc, y_new, g_tmp)
                if genuine and (best < 0 or h_e < best_h):
                    best, best_h = i, h_e
                    for j in range(n):
                        loc[j] = y_new[j]
        if best >= 0:
            return EVENT, s, kg, n_done + 1, rows, WHY_NONE, best, best_h
        if not finite:
            return HANDOFF, s, k_grid, n_done, rows, (WHY_NONFINITE if ok else WHY_OUTSIDE), -1, 0.0
        eps = np.nan
        if form_id == F_QUAT:
            n2 = y_new[4] * y_new[4] + y_new[5] * y_new[5] + y_new[6] * y_new[6] + y_new[7] * y_new[7]
            eps = n2 - 1.0
            if flags[FL_NORMALIZE]:
                r = np.sqrt(n2)
                for j in range(4, 8):
                    y_new[j] = y_new[j] / r
            if flags[FL_POSITIVE] and y_new[4] < 0.0:
                for j in range(4, 8):
                    y_new[j] = -y_new[j]
        if form_id == F_INERTIAL and flags[FL_VERTICAL]:  # InertialFormulation.after_accept's memory
            if memo[0] == memo[0]:
                memo[1] = memo[0]
                memo[2] = h
            memo[0] = _abs_gamma_inertial(y_new)
        if form_id == F_TWO:  # TwoSystemFormulation.after_accept's memory
            if set_idx == 2:
                if memo[0] == memo[0]:
                    memo[1] = memo[0]
                    memo[2] = h
                else:
                    memo[1] = np.nan
                    memo[2] = np.nan
                memo[0] = _two_frac(y_new, ev)
            else:
                memo[0] = np.nan
                memo[1] = np.nan
                memo[2] = np.nan
        n_done += 1
        k_grid = kg
        s = s + h
        if abs(s - s_next) <= 1e-9 * step:
            s = s_next
            k_grid += 1
        elif s > s_next:  # a longer step (regularized near the vertical): re-join the grid after it
            k_grid = int(np.floor((s - t0) / step + 1e-9))
        for j in range(n):
            y[j] = y_new[j]
        if stride > 0 and n_done % stride == 0:
            out_s[rows] = s
            for j in range(n):
                out_y[rows, j] = y[j]
            out_eps[rows] = eps
            rows += 1
        for i in range(N_EVENTS):
            g_old[i] = g_new[i]


@lru_cache(maxsize=1)
def kernels() -> tuple[Any, Any]:
    """``(advance, batch)``, compiled on first use and cached on disk.

    ``advance(form_id, set_idx, A, B, C, y, s, k_grid, n_done, t0, t_end, step, max_steps, p, cdata,
    co, bank_offset, thrust_factor, ev, flags, out_s, out_y, out_eps, row0, loc, memo)`` is
    :func:`_segment` with one row per accepted step.

    ``batch(form_id, set_idx, A, B, C, Y0 (N, n), t0, t_end, step, max_steps, p, cdata (N, L), co,
    thrust_factor (N,), ev, flags, stride, out_s (N, M), out_y (N, M, n), out_eps (N, M),
    final_y (N, n), final (N, 6))`` flies every row to its end; ``final[r]`` = (t_end, steps,
    status code, why, event index, rows kept).  Row 0 of the outputs is the start (filled by
    the caller); with ``stride`` 1 a located event's state is the last kept row.

    ``p``: FlightParams; ``co``: offsets of the CL, throttle and attitude-control records in
    ``cdata``; ``ev``: event thresholds (``EV_*``); ``flags``: ``FL_*``.  The source tag (a hash
    of every flight-model source) is the closures' only captured value, so numba's cache key
    follows the sources.
    """
    tag = source_tag()

    def advance(form_id, set_idx, A, B, C, y, s, k_grid, n_done, t0, t_end, step, max_steps, p, cdata, co,
                bank_offset, thrust_factor, ev, flags, out_s, out_y, out_eps, row0, loc, memo):
        if tag < 0:  # never true: keeps the source tag in numba's cache key
            return -1, s, k_grid, n_done, row0, 0, -1, 0.0
        k, w = _scratch(B.shape[0], y.shape[0])
        return _segment(form_id, set_idx, A, B, C, y, s, k_grid, n_done, t0, t_end, step, max_steps, p, cdata, co,
                        bank_offset, thrust_factor, ev, flags, out_s, out_y, out_eps, row0, 1, loc, memo, k, w)

    def batch(form_id, set_idx, A, B, C, Y0, t0, t_end, step, max_steps, p, cdata, co, thrust_factor, ev, flags,
              stride,
              out_s, out_y, out_eps, final_y, final):
        if tag < 0:
            return
        N, n = Y0.shape
        for r in prange(N):
            y = Y0[r].copy()
            loc = np.empty(n)
            g0 = np.empty(N_EVENTS)
            u0 = np.empty(5)
            u0[3] = np.nan
            _events(form_id, set_idx, n, t0, y, p, cdata[r], co, 0.0, thrust_factor[r], ev, g0, u0)
            first = -1
            for i in range(N_EVENTS):
                if first < 0 and g0[i] <= 0.0:
                    first = i
            if first >= 0:  # the Python driver refuses (fail) or stops (stop) such a start
                for j in range(n):
                    final_y[r, j] = y[j]
                final[r, 0] = t0
                final[r, 1] = 0
                final[r, 2] = START
                final[r, 3] = 0
                final[r, 4] = first
                final[r, 5] = 1
                continue
            memo = np.full(3, np.nan)
            k, w = _scratch(B.shape[0], n)
            code, s, kg, nd, rows, why, ev_i, h_e = _segment(
                form_id, set_idx, A, B, C, y, t0, 0, 0, t0, t_end, step, max_steps, p, cdata[r], co, 0.0, thrust_factor[r],
                ev, flags, out_s[r, 1:], out_y[r, 1:], out_eps[r, 1:], 0, stride, loc, memo, k, w)
            rows += 1  # the start row
            if code == EVENT:
                for j in range(n):
                    final_y[r, j] = loc[j]
                final[r, 0] = s + h_e
                if stride == 1 and rows < out_s.shape[1]:
                    out_s[r, rows] = s + h_e
                    for j in range(n):
                        out_y[r, rows, j] = loc[j]
                    out_eps[r, rows] = (loc[4] * loc[4] + loc[5] * loc[5] + loc[6] * loc[6] + loc[7] * loc[7]
                                        - 1.0) if form_id == F_QUAT else np.nan
                    rows += 1
            else:
                for j in range(n):
                    final_y[r, j] = y[j]
                final[r, 0] = s
            final[r, 1] = nd
            final[r, 2] = code
            final[r, 3] = why
            final[r, 4] = ev_i
            final[r, 5] = rows

    return njit(**JIT_OPTIONS)(advance), njit(**{**JIT_OPTIONS, "parallel": True})(batch)

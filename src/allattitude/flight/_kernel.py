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

The stage's view (controls, derivatives, event functions per formulation) is
:mod:`allattitude.flight._kernel_model`; the formulations' step rules, memories and post-steps
are their own functions (:mod:`allattitude.flight.eom`), called here.

Formulations the kernel runs: all eight -- ``quaternion``, ``euler``, ``vertical_plane``,
``regularized`` (in tau; its near-vertical step rule is shared with the Python hook; the run ends
at the physical-time ``duration`` event), ``inertial`` and ``two_system`` (their step-rule memory is
passed in and out; where their step reduction toward the vertical would shorten a step the kernel
hands the step over), ``two_system_phi`` (without a Python ``phi_schedule``) and ``two_system_rpy`` (the set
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
from .eom import inertial as _inertial
from .eom import quaternion as _quaternion
from .eom import regularized as _regularized
from .eom import two_system as _two
from ._kernel_model import (  # noqa: F401  (the layout constants are the kernel's contract with _fast)
    EV_AMAX, EV_APPE, EV_APPN, EV_CLMAX, EV_FORM, EV_FORM2, EV_GROUND, EV_HHI, EV_HLO, EV_MASS, EV_MHI, EV_MLO,
    EV_MUREF, EV_NMAX, EV_PHIREF, EV_SIZE, EV_STEPC, EV_TEND, EV_THI, EV_TLO, EV_VMIN, FL_NORMALIZE,
    FL_POSITIVE, FL_TIME_BASED, FL_VERTICAL, F_EULER, F_INERTIAL, F_QUAT, F_REG, F_RPY, F_TWO, F_TWO_PHI,
    F_VPLANE, KERNEL_FORMULATIONS, N_EVENTS, N_STATE, _speed, _mass_of, _control_time, _two_frac, _controls,
    _outside, _events, _deriv,
)
from ._jit import JIT_OPTIONS, source_tag

__all__ = ["KERNEL_FORMULATIONS", "kernels", "EV_SIZE", "DONE", "HANDOFF", "FULL", "EVENT", "START", "N_EVENTS"]

# kernel return codes (START: a batch row whose event was already reached at the start)
DONE, HANDOFF, FULL, EVENT, START = 0, 1, 2, 3, 4
# why a run was handed off (or, in a batch, failed)
WHY_NONE, WHY_NONFINITE, WHY_OUTSIDE, WHY_BUDGET, WHY_NOT_GENUINE, WHY_STEP_RULE = 0, 1, 2, 3, 4, 5


@register_jitable
def _rk(form_id, set_idx, n, A, B, C, y, s, h, p, cdata, co, bank_offset, thrust_factor, ev, k, yi, u, out, windy):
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
        _deriv(form_id, set_idx, yi, u, p, k[i], ev, windy)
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
            yc, yb, g, windy):
    """Illinois root finding on the sub-step length (the Python driver's ``_locate`` loop around the one
    iteration :func:`allattitude.integrate.explicit.illinois_update`).

    Returns (h_e, genuine); the located state is left in ``yb``.
    """
    a, fa = 0.0, g_a
    b = h
    _rk(form_id, set_idx, n, A, B, C, y, s, h, p, cdata, co, bank_offset, thrust_factor, ev, k, yi, u, yb, windy)
    fb = _g_one(form_id, set_idx, n, idx, s + h, yb, p, cdata, co, bank_offset, thrust_factor, ev, g, u)
    side = 0.0
    tol = 1e-12 * max(1.0, abs(s)) + 1e-10 * h
    for _ in range(80):
        if b - a <= tol:
            break
        c = illinois_point(a, fa, b, fb)
        _rk(form_id, set_idx, n, A, B, C, y, s, c, p, cdata, co, bank_offset, thrust_factor, ev, k, yi, u, yc, windy)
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
             bank_offset, thrust_factor, ev, flags, out_s, out_y, out_eps, row0, stride, loc, memo, k, w, windy):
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
            _deriv(form_id, set_idx, y, u, p, yc, ev, windy)
            h = _regularized.tau_step_near_vertical(h, np.cos(y[5]), yc[5], yc[4])
        # the step rules toward the vertical (the formulations' own functions): where one would shorten
        # the step, the Python loop takes it (its step_reduced flag and the flip at the minimum step)
        if form_id == F_TWO and set_idx == 2 and memo[1] == memo[1]:  # TwoSystemFormulation.propose_step
            if _two.approach_step(_two_frac(y, ev), memo[1], h, memo[2]) < h:
                return HANDOFF, s, k_grid, n_done, rows, WHY_STEP_RULE, -1, 0.0
        if form_id == F_INERTIAL and flags[FL_VERTICAL]:  # InertialFormulation.propose_step
            if memo[0] != memo[0]:
                memo[0] = _inertial.abs_flight_path(y)
            if memo[1] == memo[1]:
                if _inertial.approach_step(_inertial.abs_flight_path(y), memo[1], h, memo[2], ev[EV_STEPC]) < h:
                    return HANDOFF, s, k_grid, n_done, rows, WHY_STEP_RULE, -1, 0.0
        ok = _rk(form_id, set_idx, n, A, B, C, y, s, h, p, cdata, co, bank_offset, thrust_factor, ev, k, yi, u,
                 y_new, windy)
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
                                       thrust_factor, ev, k, yi, u, yc, y_new, g_tmp, windy)
                if genuine and (best < 0 or h_e < best_h):
                    best, best_h = i, h_e
                    for j in range(n):
                        loc[j] = y_new[j]
        if best >= 0:
            return EVENT, s, kg, n_done + 1, rows, WHY_NONE, best, best_h
        if not finite:
            return HANDOFF, s, k_grid, n_done, rows, (WHY_NONFINITE if ok else WHY_OUTSIDE), -1, 0.0
        eps = np.nan
        if form_id == F_QUAT:  # QuaternionFormulation.post_step
            y_new[4], y_new[5], y_new[6], y_new[7], eps = _quaternion.renormalize(
                y_new[4], y_new[5], y_new[6], y_new[7], flags[FL_NORMALIZE], flags[FL_POSITIVE])
        if form_id == F_INERTIAL and flags[FL_VERTICAL]:  # InertialFormulation.after_accept's memory
            memo[0], memo[1], memo[2] = _inertial.shift_memory(memo[0], _inertial.abs_flight_path(y_new), h)
        if form_id == F_TWO:  # TwoSystemFormulation.after_accept's memory
            if set_idx == 2:
                memo[0], memo[1], memo[2] = _inertial.shift_memory(memo[0], _two_frac(y_new, ev), h)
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
    ``cdata``; ``ev``: event thresholds (``EV_*``); ``flags``: ``FL_*``; ``windy``: None in still air,
    else 1 (p carries a wind, ``p.wind_at``).  numba compiles one variant per type of ``windy`` (lazily,
    each cached): the still-air one has the wind branch pruned at compile time (``windy is None``),
    so it is the kernel without wind, at its speed.  The source tag (a hash
    of every flight-model source) is the closures' only captured value, so numba's cache key
    follows the sources.
    """
    tag = source_tag()

    def advance(form_id, set_idx, A, B, C, y, s, k_grid, n_done, t0, t_end, step, max_steps, p, cdata, co,
                bank_offset, thrust_factor, ev, flags, out_s, out_y, out_eps, row0, loc, memo, windy):
        if tag < 0:  # never true: keeps the source tag in numba's cache key
            return -1, s, k_grid, n_done, row0, 0, -1, 0.0
        k, w = _scratch(B.shape[0], y.shape[0])
        return _segment(form_id, set_idx, A, B, C, y, s, k_grid, n_done, t0, t_end, step, max_steps, p, cdata, co,
                        bank_offset, thrust_factor, ev, flags, out_s, out_y, out_eps, row0, 1, loc, memo, k, w, windy)

    def batch(form_id, set_idx, A, B, C, Y0, t0, t_end, step, max_steps, p, cdata, co, thrust_factor, ev, flags,
              stride,
              out_s, out_y, out_eps, final_y, final, windy):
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
                ev, flags, out_s[r, 1:], out_y[r, 1:], out_eps[r, 1:], 0, stride, loc, memo, k, w, windy)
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

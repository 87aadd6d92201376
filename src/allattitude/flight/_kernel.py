"""Compiled fixed-step flight driver (numba, cached): runs the steps in which nothing happens.

The fixed-step driver of :mod:`allattitude.flight.simulate` hands the run to
:func:`advance` whenever it stands at a state with no event pending.  The kernel takes
explicit Runge-Kutta steps of the formulation's ``state_derivatives`` on the same grid as
the Python loop (same step arithmetic, same tableau order), with the controls evaluated
from their tables, and records every accepted step.  It stops *before* a step in which
anything would need the Python machinery:

* an event function crosses from > 0 to <= 0 (ground, load factor, lift coefficient, angle
  of attack, minimum speed, the formulation's own singularity / out-of-plane event),
* the new state is not finite,
* a stage leaves the atmosphere's range (or an aircraft table with ``beyond_table="raise"``),
* the step budget is used up, or the output buffer is full.

The Python driver then takes that one step itself (locating and applying the event as
before) and hands back.  Everything the kernel does not know stays in Python, so results
agree with the Python path to rounding (tested on every library maneuver).

Formulations the kernel runs: ``quaternion``, ``euler``, ``vertical_plane`` (their steps have
no hidden state).  The others (step-size rules near the vertical, set switching) run in the
Python loop.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np
from numba import njit
from numba.extending import register_jitable

from .model._compiled import JIT_OPTIONS, source_tag
from .model.forces import aero_forces
from .model.tables import table_eval

__all__ = ["KERNEL_FORMULATIONS", "get_advance", "EV_SIZE", "HANDOFF", "DONE", "FULL"]

KERNEL_FORMULATIONS = ("quaternion", "euler", "vertical_plane")

# kernel return codes
DONE, HANDOFF, FULL = 0, 1, 2
# event parameter vector: ground on/off, n_max, cl_max, alpha_max, v_min (nan = off), then the
# formulation's own tolerance (euler: singular_cos_tol; vertical_plane: bank_sin_tol), then the
# atmosphere range and the raise-mode table ranges (nan = not checked).
EV_GROUND, EV_NMAX, EV_CLMAX, EV_AMAX, EV_VMIN, EV_FORM, EV_HLO, EV_HHI, EV_MLO, EV_MHI, EV_TLO, EV_THI = range(12)
EV_SIZE = 12


@register_jitable
def _controls(t, cdata, co, bank_offset, u):
    u[0] = table_eval(t, cdata, co[0])
    u[1] = min(max(table_eval(t, cdata, co[1]), 0.0), 1.0)  # ControlSchedule.throttle clips
    u[2] = table_eval(t, cdata, co[2]) + bank_offset


@register_jitable
def _outside(h, v, p, ev):
    """True where a stage leaves what the Python path accepts (it would raise there)."""
    if not (ev[EV_HLO] <= h <= ev[EV_HHI]):
        return True
    if ev[EV_MLO] == ev[EV_MLO]:  # raise-mode tables: Mach and altitude ranges
        mach = aero_forces(h, v, 0.0, 0.0, p)[7]
        if not (ev[EV_MLO] <= mach <= ev[EV_MHI]):
            return True
    if ev[EV_TLO] == ev[EV_TLO] and not (ev[EV_TLO] <= h <= ev[EV_THI]):
        return True
    return False


@register_jitable
def _events(form_id, nst, t, y, p, cdata, co, bank_offset, ev, g):
    """The monitored event functions of the Python driver, same formulas (g > 0: not reached)."""
    h, v, m = y[2], y[3], y[nst - 1]  # the kernel formulations keep V in slot 3, m last
    cl = table_eval(t, cdata, co[0])
    thr = min(max(table_eval(t, cdata, co[1]), 0.0), 1.0)
    f = aero_forces(h, v, cl, thr, p)
    lift, alpha = f[2], f[6]
    g[0] = h if ev[EV_GROUND] > 0.0 else 1.0
    g[1] = ev[EV_NMAX] - lift / (m * p.g) if ev[EV_NMAX] == ev[EV_NMAX] else 1.0
    g[2] = ev[EV_CLMAX] - cl if ev[EV_CLMAX] == ev[EV_CLMAX] else 1.0
    g[3] = ev[EV_AMAX] - alpha if ev[EV_AMAX] == ev[EV_AMAX] else 1.0
    g[4] = v - ev[EV_VMIN] if ev[EV_VMIN] == ev[EV_VMIN] else 1.0
    if form_id == 1:  # euler: singularity
        g[5] = np.cos(y[5]) - ev[EV_FORM]
    elif form_id == 2:  # vertical_plane: out of the plane
        g[5] = ev[EV_FORM] - abs(np.sin(table_eval(t, cdata, co[2]) + bank_offset))
    else:
        g[5] = 1.0
    for i in range(6):
        if g[i] != g[i]:
            g[i] = -np.inf  # like the Python driver's _safe: a failed evaluation counts as beyond


@lru_cache(maxsize=None)
def get_advance(formulation: str, tableau_name: str) -> Any:
    """The compiled ``advance`` kernel for one formulation and one explicit RK tableau.

    ``advance(y, s, k_grid, n_done, t0, t_end, step, max_steps, p, cdata, co, bank_offset, ev, flags,
    out_s, out_y, out_eps, row0) -> (code, s, k_grid, n_done, rows)``

    ``p`` is the FlightParams record; ``cdata`` holds the control tables (records of CL,
    throttle and the attitude control, offsets ``co`` (3,) int64).  ``y`` (n,) is updated in
    place to the last accepted state; rows ``row0 .. rows-1`` of ``out_s`` / ``out_y`` /
    ``out_eps`` receive the accepted steps.  ``flags`` = (normalize, positive_quaternion) for
    the quaternion formulation.

    The closure holds only numbers, arrays and module-level functions (pickled by reference),
    so numba's on-disk cache key is the same in every process.
    """
    from ..integrate import get_tableau
    from .eom import get_model

    fn = get_model(formulation).state_derivatives
    tab = get_tableau(tableau_name)
    A = np.ascontiguousarray(tab.A, dtype=np.float64)
    B = np.ascontiguousarray(tab.b, dtype=np.float64)
    C = np.ascontiguousarray(tab.c, dtype=np.float64)
    S = int(B.shape[0])
    FORM = KERNEL_FORMULATIONS.index(formulation)  # 0 quaternion, 1 euler, 2 vertical_plane
    NST = len(get_model(formulation).state)
    TAG = source_tag()

    def advance(y, s, k_grid, n_done, t0, t_end, step, max_steps, p, cdata, co, bank_offset, ev, flags, out_s,
                out_y, out_eps, row0):
        if TAG < 0:  # never true: keeps the source tag in numba's cache key
            return -1, s, k_grid, n_done, row0
        n = NST
        k = np.empty((S, n))
        yi = np.empty(n)
        y_new = np.empty(n)
        u = np.empty(3)
        g_old = np.empty(6)
        g_new = np.empty(6)
        _events(FORM, NST, s, y, p, cdata, co, bank_offset, ev, g_old)
        rows = row0
        cap = out_s.shape[0]
        tol_end = 1e-12 * max(1.0, abs(t_end))
        while True:
            if s >= t_end - tol_end:
                return DONE, s, k_grid, n_done, rows
            if rows >= cap:
                return FULL, s, k_grid, n_done, rows
            if n_done + 1 > max_steps:
                return HANDOFF, s, k_grid, n_done, rows
            s_next = t0 + (k_grid + 1) * step
            kg = k_grid
            if s_next - s <= 1e-9 * step:
                kg = k_grid + 1
                s_next = t0 + (kg + 1) * step
            s_next = min(s_next, t_end)
            h = s_next - s
            bad = False
            for i in range(S):
                for j in range(n):
                    yi[j] = y[j]
                for l in range(i):
                    a = A[i, l]
                    if a != 0.0:
                        for j in range(n):
                            yi[j] = yi[j] + (h * a) * k[l, j]
                if _outside(yi[2], yi[3], p, ev):
                    bad = True
                    break
                _controls(s + C[i] * h, cdata, co, bank_offset, u)
                d = fn(yi, u, p)
                for j in range(n):
                    k[i, j] = d[j]
            if bad:
                return HANDOFF, s, k_grid, n_done, rows
            finite = True
            for j in range(n):
                incr = B[0] * k[0, j]
                for i in range(1, S):
                    if B[i] != 0.0:
                        incr = incr + B[i] * k[i, j]
                y_new[j] = y[j] + h * incr
                if not np.isfinite(y_new[j]):
                    finite = False
            if not finite:
                return HANDOFF, s, k_grid, n_done, rows
            if _outside(y_new[2], y_new[3], p, ev):
                return HANDOFF, s, k_grid, n_done, rows
            _events(FORM, NST, s + h, y_new, p, cdata, co, bank_offset, ev, g_new)
            for i in range(6):
                if g_old[i] > 0.0 and g_new[i] <= 0.0:
                    return HANDOFF, s, k_grid, n_done, rows
            eps = np.nan
            if FORM == 0:
                n2 = y_new[4] * y_new[4] + y_new[5] * y_new[5] + y_new[6] * y_new[6] + y_new[7] * y_new[7]
                eps = n2 - 1.0
                if flags[0]:
                    r = np.sqrt(n2)
                    for j in range(4, 8):
                        y_new[j] = y_new[j] / r
                if flags[1] and y_new[4] < 0.0:
                    for j in range(4, 8):
                        y_new[j] = -y_new[j]
            n_done += 1
            k_grid = kg
            s = s + h
            if abs(s - s_next) <= 1e-9 * step:
                s = s_next
                k_grid += 1
            for j in range(n):
                y[j] = y_new[j]
            out_s[rows] = s
            for j in range(n):
                out_y[rows, j] = y[j]
            out_eps[rows] = eps
            rows += 1
            for i in range(6):
                g_old[i] = g_new[i]

    return njit(**JIT_OPTIONS)(advance)

"""The mu-controlled methods inside the shooting map: dummy control mu*, set switches, located events.

The thesis (III.1.3, III.2.3, Fig. 12) optimizes the inertial-acceleration and two-system
methods over a *continuous dummy control* mu*: the integration uses mu = mu* + offset, where the
offset changes by 180 deg whenever the integration reaches the vertical, and the two-system
methods change equation set at set flight-path angles.  Here those rules are part of the one
CasADi graph of the shooting map, so its gradients stay exact:

* the set switches of the two-system methods are *events*: every RK4 step is taken in the
  current set; a guard g(x) > 0 is evaluated at both ends (and at the Euler prediction from the
  start, so that an event the step's own stages blur is not missed), and when it changes sign the
  switch is located inside the step by regula falsi (Illinois, ``LOCATE_ITERATIONS`` RK4
  sub-steps from the step's start, controls from the quadratic through the step's three control
  values), applied at the located point -- on the side before it -- and the step is finished in
  the new set.  One event per step (the steps are far shorter than the time between a switch to
  set 2 and the switch back).  A step without a sign change costs one RK4 step: the located
  branch is a short-circuiting ``if_else``, evaluated only where it is taken;
* the flip of mu at the vertical (methods 1 and 2) is taken inside the RK4 stages instead (see
  below): locating it and reflecting the velocity, as the simulator does after its step
  reduction toward the vertical (thesis III.1.2), left stages of the located sub-step on the
  wrong side of the discontinuity (4e-3 rad of flight-path error for one 0.2 s step).

Mode variables ride along as extra accumulated entries ("aux"), as do the penalty states.

The rules are the formulations' own, written once beside their ``state_derivatives`` and called
here on CasADi symbols (the Python driver and the compiled kernel call the same functions on
floats): the switch angles, the singularity and miss thresholds, the guards and the set
conversions of :mod:`allattitude.flight.eom.two_system` / ``two_system_rpy``, the crossing tests of
:mod:`allattitude.flight.eom.inertial`.  The RK4 steps and the regula falsi iterations are
:mod:`allattitude.integrate.explicit`'s.

Formulations and their events:

``inertial`` (method 1)
    aux = (offset, d_n, d_e): d is the horizontal velocity direction at the start of the step.
    A stage whose horizontal velocity points against d, within ``CROSS_MAX_MISS_DEG`` of the
    vertical, is past the vertical and flies
    mu = mu* + offset + 180 deg (heading and bank flip together, so the force is continuous and
    RK4 integrates through the vertical); at the end of a step that crossed, the offset keeps
    the flip (thesis Fig. 12: mu differs from mu* by 180 deg from the vertical on).
``two_system`` (method 2)
    aux = (mode, offset, d_n, d_e), d the approach direction recorded at the switch to set 2.
    Events: set 1 -> 2 at |gamma| = 60 deg, set 2 -> 1 at 45 deg.  In set 2 phi comes from mu by
    eq. (3.34); a stage past the vertical (horizontal velocity against d, within 1 deg of the
    vertical) uses mu + 180 deg there, as the inertial method does, and a step that ends past it
    keeps the flip in the offset and reverses d (the simulator stops at the crossing instead).
``two_system_phi`` (method 4)
    aux = (mode, offset, phi_ref, mu*_ref): in set 2 phi = phi_ref + mu* - mu*_ref (phi follows
    the dummy control's increments, so a roll at the vertical is flown); at the switch back the
    offset is set so that mu stays continuous.
``two_system_rpy`` (method 3)
    aux = (mode, offset): set 2 with p_w = 0; at the switch back the offset becomes the multiple
    of 180 deg nearest to mu(set 2) - mu*.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..integrate import get_tableau
from ..flight.eom import inertial as _inertial
from ..flight.eom import two_system as _two
from ..flight.eom import two_system_rpy as _rpy
from ..flight.eom.two_system import CROSS_MAX_MISS_DEG, SWITCH_TO_SET1_DEG, SWITCH_TO_SET2_DEG
from ..integrate.explicit import explicit_rk, illinois_secant, illinois_update
from ..integrate.select import both, where

__all__ = [
    "CROSS_MAX_MISS_DEG",
    "HYBRID_FORMULATIONS",
    "LOCATE_ITERATIONS",
    "HybridSpec",
    "hybrid_spec",
    "stage_control",
]

_RK4 = get_tableau("rk4")

#: Regula falsi (Illinois) iterations locating an event inside a step.
LOCATE_ITERATIONS = 8
HYBRID_FORMULATIONS = ("inertial", "two_system", "two_system_phi", "two_system_rpy")

# the simulator's defaults (switch_to_set2_deg, switch_to_set1_deg, cross_max_miss_deg), from the formulations
_SW2 = math.sin(math.radians(SWITCH_TO_SET2_DEG))
_SW1 = math.sin(math.radians(SWITCH_TO_SET1_DEG))
_SIN_MISS2 = math.sin(math.radians(CROSS_MAX_MISS_DEG)) ** 2
_COS_MISS = math.cos(math.radians(CROSS_MAX_MISS_DEG))


@dataclass
class Event:
    name: str
    guard: Callable[..., Any]     # (x, aux, u*) -> scalar; the event fires when it falls to <= 0
    jump: Callable[..., Any]      # (x, aux, u*) -> (x, aux)


@dataclass
class HybridSpec:
    """A mu-controlled formulation as the shooting map integrates it (see module).

    ``rhs(x, aux, u*)`` is the state derivative with the dummy control u* = (CL, throttle, mu*);
    ``view(x, aux, u*)`` the set-1 quantities ``[x, y, h, V, chi, gamma, m]`` and the real bank
    mu, for terminal, interior and path conditions; ``end_step(x, aux)`` updates aux after every
    step (the inertial method's direction d); ``aux_names`` name the entries.
    """

    aux_names: tuple[str, ...]
    aux0: Callable[[np.ndarray], list[float]]
    rhs: Callable[..., Any]
    view: Callable[..., Any]
    events: list[Event]
    end_step: Callable[..., Any] | None = None


def _wrap(a: Any) -> Any:
    return np.arctan2(np.sin(a), np.cos(a))


def hybrid_spec(formulation: str, p: Any) -> HybridSpec | None:
    """The :class:`HybridSpec` of a mu-controlled formulation, None for the others."""
    if formulation not in HYBRID_FORMULATIONS:
        return None
    import casadi as ca

    from ..flight.eom import get_model

    model = get_model(formulation)
    f1 = model.casadi_function(p, 1, kind="MX")

    def vec(items: list) -> Any:
        return ca.vertcat(*items)

    if formulation == "inertial":
        # The crossing is taken inside the RK4 stages: a stage whose horizontal velocity points against
        # d (the direction at the step's start) is past the vertical, and flies mu = mu* + offset + 180
        # deg.  The heading from (x', y') and mu flip together there, so the physical force is
        # continuous and the step integrates through the vertical; at the step's end the offset keeps
        # the flip.  (Locating the crossing and reflecting the velocity, as the simulator does after
        # its step reduction, leaves RK4 stages of the located sub-step on the wrong side of a
        # discontinuity: measured 4e-3 rad of flight-path error at a 0.2 s step.)
        def past(x, aux):
            # against d and within CROSS_MAX_MISS_DEG of the vertical (a wide pass flips nothing)
            return _inertial.past_vertical(x, aux[1], aux[2], _SIN_MISS2)

        def rhs(x, aux, u):
            return f1(x, vec([u[0], u[1], u[2] + aux[0] + ca.if_else(past(x, aux), math.pi, 0.0)]))

        def view(x, aux, u):
            vn, ve, hd = x[3], x[4], x[5]
            V = np.sqrt(vn * vn + ve * ve + hd * hd)
            return [x[0], x[1], x[2], V, np.arctan2(ve, vn), np.arcsin(hd / V), x[6]], u[2] + aux[0]

        def end_step(x, aux):
            vn, ve = x[3], x[4]
            r = np.sqrt(vn * vn + ve * ve)
            return vec([ca.if_else(past(x, aux), _wrap(aux[0] + math.pi), aux[0]), vn / r, ve / r])

        def aux0(x0):
            r = math.hypot(x0[3], x0[4])
            return [0.0, x0[3] / r, x0[4] / r]

        return HybridSpec(("bank_offset_rad", "d_n", "d_e"), aux0, rhs, view, [], end_step)

    f2 = model.casadi_function(p, 2, kind="MX")
    rpy = formulation == "two_system_rpy"
    nx = len(model.state)
    sets = _rpy if rpy else _two  # the set switches' conversions
    to2, to1 = sets.set2_from_set1, sets.set1_from_set2
    phi_from_mu = _two.phi_from_mu

    def past(x, aux):
        """Method 2 in set 2: past the vertical (horizontal velocity against the approach direction d,
        within CROSS_MAX_MISS_DEG of the vertical)."""
        return both(aux[0] > 1.5, _two.past_vertical(x, aux[2], aux[3], _COS_MISS))

    def mu_of(x, aux, u):
        if formulation == "two_system":
            # mu flips with the heading where the path goes over the vertical, inside the stages
            return u[2] + aux[1] + ca.if_else(past(x, aux), math.pi, 0.0)
        return u[2] + aux[1]

    def phi_set2(x, aux, u):
        """The set-2 roll of the ypr methods (method 2: eq. 3.34 from mu; method 4: phi follows mu*)."""
        if formulation == "two_system":
            return phi_from_mu(mu_of(x, aux, u), x[4], x[5])
        return aux[2] + u[2] - aux[3]

    def set1_angles(x, aux, u):
        """(chi, gamma, mu) of a set-2 state."""
        return to1(x[4], x[5], x[6]) if rpy else to1(x[4], x[5], phi_set2(x, aux, u))

    def rhs(x, aux, u):
        in1 = aux[0] < 1.5
        u2 = vec([u[0], u[1], 0.0 if rpy else phi_set2(x, aux, u)])
        return ca.if_else(in1, f1(x, vec([u[0], u[1], mu_of(x, aux, u)])), f2(x, u2), True)

    def view(x, aux, u):
        chi, gam, mu = set1_angles(x, aux, u)
        in1 = aux[0] < 1.5
        m = x[nx - 1]
        return ([x[0], x[1], x[2], x[3], ca.if_else(in1, x[4], chi), ca.if_else(in1, x[5], gam), m],
                ca.if_else(in1, mu_of(x, aux, u), mu))

    def g_to2(x, aux, u):
        return where(aux[0] < 1.5, _two.guard_to_set2(x, _SW2), 1.0)

    def j_to2(x, aux, u):
        mu = mu_of(x, aux, u)
        a, b, c = to2(x[4], x[5], mu)
        xs = [x[i] for i in range(nx)]
        xs[4], xs[5] = a, b
        if rpy:
            xs[6] = c
            return vec(xs), vec([2.0, aux[1]])
        if formulation == "two_system":
            return vec(xs), vec([2.0, aux[1], np.cos(x[4]), np.sin(x[4])])
        return vec(xs), vec([2.0, aux[1], c, u[2]])

    def g_to1(x, aux, u):
        return where(aux[0] > 1.5, _two.guard_to_set1(x, _SW1), 1.0)

    def j_to1(x, aux, u):
        chi, gam, mu = set1_angles(x, aux, u)
        xs = [x[i] for i in range(nx)]
        xs[4], xs[5] = chi, gam
        if rpy:
            xs[6] = 0.0 * x[6]
            k = np.round(_wrap(mu - u[2]) / math.pi)
            return vec(xs), vec([1.0, _wrap(k * math.pi)])
        if formulation == "two_system":
            return vec(xs), vec([1.0, aux[1], aux[2], aux[3]])
        return vec(xs), vec([1.0, _wrap(mu - u[2]), aux[2], aux[3]])

    events = [Event("set 1 -> set 2", g_to2, j_to2), Event("set 2 -> set 1", g_to1, j_to1)]
    end_step = None
    if formulation == "two_system":

        def end_step(x, aux):
            flip = past(x, aux)
            return vec([aux[0], ca.if_else(flip, _wrap(aux[1] + math.pi), aux[1]), ca.if_else(flip, -aux[2], aux[2]),
                        ca.if_else(flip, -aux[3], aux[3])])

        names = ("mode", "bank_offset_rad", "d_n", "d_e")
    elif rpy:
        names = ("mode", "bank_offset_rad")
    else:
        names = ("mode", "bank_offset_rad", "phi_ref_rad", "mu_star_ref_rad")
    return HybridSpec(names, lambda x0: [1.0] + [0.0] * (len(names) - 1), rhs, view, events, end_step)


def stage_control(theta: Any, u0: Any, um: Any, u1: Any) -> Any:
    """The control at the fraction ``theta`` of a shooting step: the quadratic through the step's
    controls at 0, 1/2 and 1 (exact for linear nodal interpolation), and those three themselves at
    ``theta`` = 0, 1/2, 1 (the RK4 stages of a whole step)."""
    if isinstance(theta, float):
        if theta == 0.0:
            return u0
        if theta == 0.5:
            return um
        if theta == 1.0:
            return u1
    return u0 * (2 * theta - 1) * (theta - 1) + um * 4 * theta * (1 - theta) + u1 * theta * (2 * theta - 1)


def hybrid_step(spec: HybridSpec, nx: int, n_pen: int, m: int, path: Callable[..., Any] | None,
                path_bounds: tuple[Any, Any, Any] | None) -> Any:
    """``casadi.Function`` (xa, u0, um, u1, dt_dtau, dtau) -> xa' of one step with events (see module).

    ``xa`` = (state, penalty states, aux); the penalty states integrate the squared scaled
    violation of ``path(view_state, u)`` against ``path_bounds`` = (lo, hi, scale).
    """
    import casadi as ca

    na = len(spec.aux_names)
    xa = ca.MX.sym("xa", nx + n_pen + na)
    u0, um, u1 = ca.MX.sym("u0", m), ca.MX.sym("um", m), ca.MX.sym("u1", m)
    fac, dtau = ca.MX.sym("dt_dtau"), ca.MX.sym("dtau")

    xs, u, aux_s = ca.MX.sym("xs", nx + n_pen), ca.MX.sym("u", m), ca.MX.sym("aux", na)
    d = spec.rhs(xs[:nx], aux_s, u)
    if n_pen:
        qv, _ = spec.view(xs[:nx], aux_s, u)
        c = path(ca.vertcat(*qv), u)
        lo, hi, sc = (ca.DM(v) for v in path_bounds)
        viol = ca.fmax(0, (lo - c) / sc) + ca.fmax(0, (c - hi) / sc)
        d = ca.vertcat(d, viol ** 2)
    gfun = ca.Function("g", [xs, aux_s, u, fac], [d * fac])

    def rk4(x, aux, t0, t1, h, k1=None):
        """One RK4 step over the fraction [t0, t1] of the grid step (length h in tau), the controls from
        :func:`stage_control`; ``k1``: the first stage when it is already known."""
        def stage(i, ci, xi):
            if i == 0 and k1 is not None:
                return k1
            th = t0 if ci == 0.0 else t1 if ci == 1.0 else t0 + ci * (t1 - t0)
            return gfun(xi, aux, stage_control(th, u0, um, u1), fac)
        return explicit_rk(stage, x, h, _RK4)

    x0, aux = xa[:nx + n_pen], xa[nx + n_pen:]
    k1 = gfun(x0, aux, u0, fac)
    x1 = rk4(x0, aux, 0.0, 1.0, dtau, k1)
    # The step's end may not show an event whose guard is a discontinuity of the equations (at the
    # vertical the held mu reverses the pull: RK4 stages past it pull back, and the step ends short of
    # it -- the thesis's sliding line).  So an event also fires when the Euler prediction from the
    # step's start (valid: all before the event) crosses the guard; the location then finds it.
    x_pred = x0 + dtau * k1
    out, aux_out = x1, aux
    for ev in reversed(spec.events):
        def sub(th):
            return rk4(x0, aux, 0.0, th, th * dtau, k1)

        g0 = ev.guard(x0[:nx], aux, u0)
        g1 = ev.guard(x1[:nx], aux, u1)
        gp = ev.guard(x_pred[:nx], aux, u1)
        fires = ca.logic_and(g0 > 0, ca.logic_or(g1 <= 0, gp <= 0))
        # Illinois regula falsi on [a, b] (fractions of the step) with g(a) > 0 >= g(b), the package's
        # one locator iteration; the jump is taken at a (before the event)
        a, ga, b, gb, side = 0.0, g0, 1.0, ca.if_else(g1 <= 0, g1, gp), 0.0
        for _ in range(LOCATE_ITERATIONS):
            c = illinois_secant(a, ga, b, gb)
            gc = ev.guard(sub(c)[:nx], aux, stage_control(c, u0, um, u1))
            a, ga, b, gb, side, _ = illinois_update(a, ga, b, gb, c, gc, side)
        xc = sub(a)
        ua = stage_control(a, u0, um, u1)
        xj, auxj = ev.jump(xc[:nx], aux, ua)
        xc = ca.vertcat(xj, xc[nx:])
        xe = rk4(xc, auxj, a, 1.0, (1 - a) * dtau)
        merged = ca.if_else(fires, ca.vertcat(xe, auxj), ca.vertcat(out, aux_out), True)
        out, aux_out = merged[:nx + n_pen], merged[nx + n_pen:]
    if spec.end_step is not None:
        aux_out = spec.end_step(out[:nx], aux_out)
    return ca.Function("hybrid_step", [xa, u0, um, u1, fac, dtau], [ca.vertcat(out, aux_out)])

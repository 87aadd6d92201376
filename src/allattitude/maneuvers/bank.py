"""Bank-angle (μ*) control histories for μ-controlled formulations, derived from p_w maneuvers.

Every maneuver in the library is defined by the thesis's quaternion controls (C_L, throttle,
roll rate p_w).  To fly the *same* maneuver with a formulation whose roll control is the
bank angle μ, we fly a tight reference with the quaternion formulation, read μ off its
wind-axes quaternion, and turn it into the thesis's dummy control μ* (Fig. 12): μ* equals
μ until the first vertical crossing and differs from it by 180° after each crossing, so it
is continuous where μ jumps.  The μ-controlled formulations of
:mod:`allattitude.flight` add the 180° back at each crossing they detect
(``bank = μ*(t) + offset``).

At a roll *while vertical* (fourth-class trajectories) μ and χ are undefined and only their
difference is determined, so the derived μ* carries whatever the decomposition gives
there: that is the thesis's point that no μ-controlled method can fly a vertical roll.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

import numpy as np

from .library import get_maneuver, wind_angles_from_quaternion

__all__ = ["dummy_bank_from_quaternion", "reference_trajectory", "bank_schedule", "controls_for",
           "roll_control_of", "BANK_NODE_SPACING_S", "REFERENCE_STEP_DIVISOR"]

#: Spacing (s) of the nodal points of a derived bank schedule (linear interpolation; the
#: interpolation error of μ* is about μ̈·Δ²/8, below 0.03° for the library's rolls).
BANK_NODE_SPACING_S = 0.02
#: Reference runs use the maneuver's step divided by this, RK4, normalized quaternion.
REFERENCE_STEP_DIVISOR = 2

_VERTICAL_NEAR_RAD = math.radians(80.0)


def dummy_bank_from_quaternion(quat: Any) -> tuple[np.ndarray, np.ndarray]:
    """The dummy bank control μ* (rad) and the crossing count along a quaternion history.

    Parameters
    ----------
    quat : array_like, shape (N, 4)
        Wind-axes quaternions q = C_wind<-ref sampled finely enough that the heading turns by
        less than 90° per sample except where the path crosses the vertical.

    Returns
    -------
    bank_star_rad : ndarray, shape (N,)
        Continuous (unwrapped) μ − k·π, where k counts the vertical crossings so far.
    crossings : ndarray of int, shape (N,)
        k at each sample.  A crossing is a sample pair, both within 10° of the vertical, across
        which the horizontal velocity direction reverses (heading change > 90°).
    """
    chi, gamma, mu = wind_angles_from_quaternion(quat)
    near = np.abs(gamma) > _VERTICAL_NEAR_RAD
    flip = (np.cos(np.diff(chi)) < 0.0) & near[1:] & near[:-1]
    k = np.concatenate(([0], np.cumsum(flip)))
    return np.unwrap(mu - k * math.pi), k


@lru_cache(maxsize=32)
def reference_trajectory(name: str, step_s: float | None = None) -> Any:
    """Tight quaternion run of maneuver ``name`` (RK4, normalized; cached).

    ``step_s`` defaults to the maneuver's step divided by :data:`REFERENCE_STEP_DIVISOR`.
    """
    from ..flight.simulate import simulate

    m = get_maneuver(name)
    h = m.step_s / REFERENCE_STEP_DIVISOR if step_s is None else float(step_s)
    return simulate("quaternion", m.aircraft(), m.initial, m.controls, m.duration_s, h, normalize=True)


@lru_cache(maxsize=32)
def bank_schedule(name: str, node_spacing_s: float = BANK_NODE_SPACING_S, reference_step_s: float | None = None) -> Any:
    """Control schedule with both μ* and p_w for maneuver ``name`` (cached).

    Nodal points: the maneuver's own nodes plus a uniform grid of spacing ``node_spacing_s``;
    lift coefficient, throttle and p_w are the primary (linear) history evaluated there, so they
    are reproduced exactly; μ* comes from :func:`dummy_bank_from_quaternion` on
    :func:`reference_trajectory`.
    """
    from ..flight.controls import ControlSchedule

    m = get_maneuver(name)
    ref = reference_trajectory(name, reference_step_s)
    t_ref = np.asarray(ref.t_s, dtype=float)
    bank_star, _ = dummy_bank_from_quaternion(np.asarray(ref.quat, dtype=float))
    grid = np.arange(0.0, m.duration_s + 0.5 * node_spacing_s, node_spacing_s)
    nodes = np.unique(np.round(np.concatenate((grid, np.asarray(m.nodes["t_s"]), [m.duration_s])), 9))
    nodes = nodes[(nodes >= 0.0) & (nodes <= m.duration_s + 1e-9)]
    c = m.controls
    cl = np.array([float(c.lift_coefficient(t)) for t in nodes])
    thr = np.array([float(c.throttle(t)) for t in nodes])
    p = np.array([float(c.roll_rate_rps(t)) for t in nodes])
    mu_star = np.interp(nodes, t_ref, bank_star)
    return ControlSchedule(nodes, cl, thr, bank_rad=mu_star, roll_rate_rps=p, interpolation="linear")


def roll_control_of(formulation: str) -> str:
    """``"roll_rate"`` or ``"bank"``: the roll control a formulation takes (its ``control`` attribute)."""
    from ..flight.eom import formulation_class

    return str(getattr(formulation_class(formulation), "control", "bank"))


def controls_for(maneuver: Any, formulation: str, reference_step_s: float | None = None) -> Any:
    """The schedule ``formulation`` flies for ``maneuver``.

    Roll-rate formulations (the quaternion) get the maneuver's primary p_w history; bank
    formulations get :func:`bank_schedule` (μ* and p_w at the same nodes).
    """
    if roll_control_of(formulation) == "roll_rate":
        return maneuver.controls
    return bank_schedule(maneuver.name, reference_step_s=reference_step_s)

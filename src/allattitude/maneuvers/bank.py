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

from .._typing import ArrayLike
from .library import get_maneuver, wind_angles_from_quaternion

__all__ = ["dummy_bank_from_quaternion", "reference_trajectory", "bank_schedule", "controls_for",
           "roll_control_of", "BANK_NODE_SPACING_S", "REFERENCE_STEP_DIVISOR"]

#: Spacing (s) of the nodal points of a derived bank schedule (linear interpolation), refined
#: where needed (:data:`BANK_INTERPOLATION_TOL_RAD`).
BANK_NODE_SPACING_S = 0.02
#: Node intervals are bisected where linear interpolation would miss μ* by more than this
#: (rad; 0.001°): near the vertical μ* can turn by 80° in 0.3 s (vertical_climb_roll's pull-over).
BANK_INTERPOLATION_TOL_RAD = math.radians(1e-3)
#: Reference runs use the maneuver's step divided by this, RK4, normalized quaternion.
REFERENCE_STEP_DIVISOR = 2

_VERTICAL_NEAR_RAD = math.radians(80.0)


def dummy_bank_from_quaternion(quat: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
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
    :func:`reference_trajectory`, interpolated between its samples by a cubic Hermite with the
    recorded rate μ̇, and node intervals are bisected until linear interpolation of μ* is within
    :data:`BANK_INTERPOLATION_TOL_RAD` of it.
    """
    from ..flight.controls import ControlSchedule

    m = get_maneuver(name)
    ref = reference_trajectory(name, reference_step_s)
    mu_star = _bank_star_interpolant(ref)
    grid = np.arange(0.0, m.duration_s + 0.5 * node_spacing_s, node_spacing_s)
    nodes = np.unique(np.round(np.concatenate((grid, np.asarray(m.nodes["t_s"]), [m.duration_s])), 9))
    nodes = nodes[(nodes >= 0.0) & (nodes <= m.duration_s + 1e-9)]
    nodes = _refine_nodes(nodes, mu_star, BANK_INTERPOLATION_TOL_RAD)
    c = m.controls
    cl = np.array([float(c.lift_coefficient(t)) for t in nodes])
    thr = np.array([float(c.throttle(t)) for t in nodes])
    p = np.array([float(c.roll_rate_rps(t)) for t in nodes])
    return ControlSchedule(nodes, cl, thr, bank_rad=mu_star(nodes), roll_rate_rps=p, interpolation="linear")


def _bank_star_interpolant(ref: Any) -> Any:
    """μ*(t) between the reference samples: cubic Hermite with the exact rate the run recorded.

    The quaternion run records μ̇ = p_w + χ̇ sin γ from the force balance at every sample
    (``extras["implied_bank_rate_rps"]``; μ* differs from μ by constant multiples of π, so it has
    the same rate).  Where that rate is not usable (non-finite, or the near-vertical clamp) the
    slope falls back to a finite difference of the samples.
    """
    from scipy.interpolate import CubicHermiteSpline

    t = np.asarray(ref.t_s, dtype=float)
    bank_star, _ = dummy_bank_from_quaternion(np.asarray(ref.quat, dtype=float))
    keep = np.concatenate((np.diff(t) > 0.0, [True]))  # drop the first of repeated (event) times
    t, bank_star = t[keep], bank_star[keep]
    slope = np.gradient(bank_star, t)
    rate = np.asarray(ref.extras.get("implied_bank_rate_rps", np.full(keep.size, np.nan)), dtype=float)[keep]
    usable = np.isfinite(rate) & (np.abs(rate) < 1e3)
    slope = np.where(usable, rate, slope)
    return CubicHermiteSpline(t, bank_star, slope, extrapolate=True)


def _refine_nodes(nodes: np.ndarray, f: Any, tol: float, max_levels: int = 10) -> np.ndarray:
    """Bisect node intervals until linear interpolation of ``f`` misses its midpoints by at most ``tol``."""
    for _ in range(max_levels):
        a, b = nodes[:-1], nodes[1:]
        mid = 0.5 * (a + b)
        err = np.abs(f(mid) - 0.5 * (f(a) + f(b)))
        split = err > tol
        if not np.any(split):
            break
        nodes = np.sort(np.concatenate((nodes, mid[split])))
    return nodes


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

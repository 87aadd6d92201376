"""Bank angle mu <-> wind-axis roll rate p_w along a trajectory (issue 5 item 3).

The first of the angular-rate relations (2.15) of the 3-2-1 wind sequence,

    p_w = mu' - chi' sin(gamma),

links the bank history of the mu-controlled formulations to the roll-rate
history of the quaternion formulation. (Derivation: omega = chi' k_h +
gamma' j_1 + mu' i_w; the component along i_w is mu' + chi' (k_h . i_w) =
mu' - chi' sin(gamma). Checked numerically in tests/flight/test_conversions.py
against the body rate recovered from a quaternion history.)

Two levels:

* array functions :func:`bank_to_roll_rate` and :func:`roll_rate_to_bank`
  (derivatives by second-order finite differences, integrals by the
  trapezoidal rule - accuracy O(dt^2) of the sample spacing);
* trajectory functions :func:`roll_rate_schedule_from` and
  :func:`bank_schedule_from` that turn a flown :class:`FlightTrajectory` into a
  :class:`~allattitude.flight.controls.ControlSchedule` for the other kind of
  formulation (nodes at the trajectory samples, linear interpolation, lift
  coefficient and throttle copied), so the same maneuver can be flown by
  every formulation. They use the exact rates simulate() records at each
  sample (``implied_roll_rate_rps`` / ``implied_bank_rate_rps``, computed
  from the force balance), not finite differences.

Vertical crossings: heading and bank both jump by 180 deg where the path
crosses the vertical; p_w does not. The angle histories are therefore
unwrapped with period 180 deg before differencing (the jumps of exactly 180
deg disappear; genuine changes of more than 90 deg between samples would be
misread - sample densely). The bank returned by :func:`roll_rate_to_bank` and
used by :func:`bank_schedule_from` is the continuous dummy control mu* of
thesis Fig. 12, which is what the bank-controlled formulations expect.
Close to (but not through) the vertical, chi' sin(gamma) is large and the
conversion is ill-conditioned - the thesis's point that mu-controlled methods
cannot fly rolls at the vertical (fourth-class trajectories).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._validate import as_float_array
from ..errors import InputError, ShapeError

__all__ = ["bank_to_roll_rate", "roll_rate_to_bank", "unwrap_half_turns", "roll_rate_schedule_from",
           "bank_schedule_from", "set2_roll_schedule_from"]


def _same_1d(t_s: Any, **arrays: Any) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    t = as_float_array(t_s, "t_s")
    if t.ndim != 1 or t.size < 2:
        raise ShapeError(f"t_s: expected a 1-D array with at least 2 samples, got shape {t.shape}")
    if not np.all(np.diff(t) > 0.0):
        raise InputError("t_s: sample times must be strictly increasing")
    out = {}
    for name, a in arrays.items():
        arr = as_float_array(a, name)
        if arr.shape != t.shape:
            raise ShapeError(f"{name}: expected shape {t.shape} (one value per t_s), got {arr.shape}")
        out[name] = arr
    return t, out


def unwrap_half_turns(angle_rad: Any) -> np.ndarray:
    """Unwrap with period pi: removes both 2 pi wraps and the 180 deg jumps at vertical crossings."""
    return np.unwrap(np.asarray(angle_rad, dtype=float), period=np.pi)


def bank_to_roll_rate(t_s: Any, bank_rad: Any, heading_rad: Any, flight_path_rad: Any) -> np.ndarray:
    """Roll rate p_w = mu' - chi' sin(gamma) [rad/s] along sampled histories (shape (n,)).

    Parameters
    ----------
    t_s : array_like, shape (n,)
        Strictly increasing sample times [s].
    bank_rad, heading_rad, flight_path_rad : array_like, shape (n,)
        mu, chi, gamma [rad] (wrapped or not; 180 deg jumps at vertical crossings allowed).
    """
    t, a = _same_1d(t_s, bank_rad=bank_rad, heading_rad=heading_rad, flight_path_rad=flight_path_rad)
    mu = unwrap_half_turns(a["bank_rad"])
    chi = unwrap_half_turns(a["heading_rad"])
    return np.gradient(mu, t, edge_order=2) - np.gradient(chi, t, edge_order=2) * np.sin(a["flight_path_rad"])


def roll_rate_to_bank(t_s: Any, roll_rate_rps: Any, heading_rad: Any, flight_path_rad: Any,
                      bank0_rad: float) -> np.ndarray:
    """Continuous bank mu*(t) = mu0 + int (p_w + chi' sin(gamma)) dt [rad] (shape (n,), unwrapped).

    Parameters
    ----------
    t_s : array_like, shape (n,)
    roll_rate_rps : array_like, shape (n,)
        p_w [rad/s].
    heading_rad, flight_path_rad : array_like, shape (n,)
        chi, gamma of the trajectory [rad].
    bank0_rad : float
        Bank at t_s[0].
    """
    t, a = _same_1d(t_s, roll_rate_rps=roll_rate_rps, heading_rad=heading_rad, flight_path_rad=flight_path_rad)
    b0 = float(bank0_rad)
    if not np.isfinite(b0):
        raise InputError(f"bank0_rad: must be finite, got {b0}")
    chi = unwrap_half_turns(a["heading_rad"])
    rate = a["roll_rate_rps"] + np.gradient(chi, t, edge_order=2) * np.sin(a["flight_path_rad"])
    inc = 0.5 * (rate[1:] + rate[:-1]) * np.diff(t)
    return b0 + np.concatenate([[0.0], np.cumsum(inc)])


def _dedupe(t: np.ndarray) -> np.ndarray:
    """Indices keeping the last sample of each repeated time (events record before/after states)."""
    keep = np.ones(t.size, dtype=bool)
    keep[:-1] = np.diff(t) > 1e-12 * max(1.0, float(np.max(np.abs(t))))
    return np.flatnonzero(keep)


def _schedule(t, cl, thr, **kw):
    from .controls import ControlSchedule

    return ControlSchedule(t, cl, np.clip(thr, 0.0, 1.0), interpolation="linear", **kw)


def roll_rate_schedule_from(traj: Any) -> Any:
    """ControlSchedule with p_w for the quaternion formulation from a bank-controlled trajectory.

    Uses the exact p_w that :func:`~allattitude.flight.simulate.simulate` records
    (``traj.extras["implied_roll_rate_rps"]``); for a roll-rate trajectory returns its own p_w.
    """
    ex = traj.extras
    key = "implied_roll_rate_rps" if "implied_roll_rate_rps" in ex else "roll_rate_rps"
    if key not in ex:
        raise InputError("traj: no roll-rate information (not produced by simulate?)")
    i = _dedupe(np.asarray(traj.t_s))
    p = np.asarray(ex[key])[i]
    if not np.all(np.isfinite(p)):
        raise InputError("traj: the implied roll rate is not finite (the bank history passes the vertical with a "
                         "roll: a fourth-class trajectory, not representable by a bank schedule)")
    return _schedule(np.asarray(traj.t_s)[i], np.asarray(ex["lift_coefficient"])[i],
                     np.asarray(ex["throttle"])[i], roll_rate_rps=p)


def bank_schedule_from(traj: Any) -> Any:
    """ControlSchedule with the continuous dummy bank mu* for the bank-controlled formulations.

    The trajectory's true bank is unwrapped with period 180 deg (removing the
    jumps at vertical crossings), starting from its initial value.
    """
    ex = traj.extras
    i = _dedupe(np.asarray(traj.t_s))
    mu = unwrap_half_turns(np.asarray(traj.bank_rad)[i])
    mu = mu - (mu[0] - float(traj.bank_rad[0]))
    return _schedule(np.asarray(traj.t_s)[i], np.asarray(ex["lift_coefficient"])[i],
                     np.asarray(ex["throttle"])[i], bank_rad=mu)


def set2_roll_schedule_from(traj: Any) -> Any:
    """Callable phi(t) [rad]: the set-2 (yaw-pitch-roll, vertical frame) roll of a flown trajectory.

    Pass it as ``phi_schedule=`` to ``two_system_phi`` (thesis method 4) so that its set-2
    control reproduces the trajectory, including rolls at the vertical. phi is computed
    from the trajectory's quaternions (``allattitude.rotation.vertical.set2_ypr_from_quat``),
    unwrapped, and interpolated linearly; it is singular only where set 2 is (level flight
    heading north or south), where two_system_phi does not use it.
    """
    from ..rotation.vertical import set2_ypr_from_quat

    i = _dedupe(np.asarray(traj.t_s))
    t = np.asarray(traj.t_s, dtype=float)[i]
    q = np.asarray(traj.quat, dtype=float)[i]
    q = q / np.linalg.norm(q, axis=1, keepdims=True)
    _, _, phi = set2_ypr_from_quat(q)
    phi = np.unwrap(np.asarray(phi, dtype=float))

    def phi_of_t(tq: float) -> float:
        return float(np.interp(tq, t, phi))

    return phi_of_t

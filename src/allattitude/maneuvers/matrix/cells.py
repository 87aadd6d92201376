"""One cell of the capability matrix: a formulation flown through a maneuver, compared with the reference."""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from ..._typing import ArrayLike
from ...errors import AllAttitudeError
from ..bank import REFERENCE_STEP_DIVISOR, controls_for, reference_trajectory
from ..library import get_maneuver

__all__ = [
    "ATTITUDE_TOL_DEG",
    "MAX_STEPS_FACTOR",
    "POSITION_TOL_M",
    "REFERENCE_DIVISOR",
    "attitude_difference_rad",
    "compare_to_reference",
    "explain_disagreement",
    "quat_from_wind_angles",
    "run_cell",
]

#: Agreement tolerances (see the module docstring).
POSITION_TOL_M = 2.0
ATTITUDE_TOL_DEG = 0.2
#: Step budget per run, as a multiple of duration/step (the regularized formulation shrinks its
#: time step as cos γ near the vertical and would otherwise grind on for minutes).
MAX_STEPS_FACTOR = 12
#: Reference step = maneuver step / REFERENCE_DIVISOR (shared with the derived bank schedules).
REFERENCE_DIVISOR = REFERENCE_STEP_DIVISOR

_DEG = math.pi / 180.0


def quat_from_wind_angles(heading_rad: ArrayLike, flight_path_rad: ArrayLike, bank_rad: ArrayLike) -> np.ndarray:
    """Wind-axes quaternion C_wind<-ref (scalar first) of 3-2-1 angles χ, γ, μ; shape (..., 4)."""
    from ...rotation.euler import quat_parts_from_euler

    return np.stack(quat_parts_from_euler(np.asarray(heading_rad, dtype=float), np.asarray(flight_path_rad, dtype=float),
                                          np.asarray(bank_rad, dtype=float)), axis=-1)


def attitude_difference_rad(qa: ArrayLike, qb: ArrayLike) -> np.ndarray:
    """Rotation angle (rad) between attitudes ``qa`` and ``qb`` (shape (..., 4)), sign-safe.

    Uses 4·atan2(|a − b|, |a + b|) with b's sign chosen so a·b ≥ 0 (stable for small angles).
    """
    a = np.asarray(qa, float)
    b = np.asarray(qb, float)
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    b = b / np.linalg.norm(b, axis=-1, keepdims=True)
    s = np.where(np.sum(a * b, axis=-1, keepdims=True) < 0.0, -1.0, 1.0)
    b = b * s
    return 4.0 * np.arctan2(np.linalg.norm(a - b, axis=-1), np.linalg.norm(a + b, axis=-1))


def _traj_quat(traj: Any) -> np.ndarray:
    q = getattr(traj, "quat", None)
    if q is not None:
        q = np.asarray(q, float)
        if q.ndim == 2 and q.shape[1] == 4 and np.all(np.isfinite(q)):
            return q
    return quat_from_wind_angles(np.asarray(traj.heading_rad, float), np.asarray(traj.flight_path_rad, float),
                                 np.asarray(traj.bank_rad, float))


def compare_to_reference(run: Any, ref: Any) -> dict[str, float]:
    """Max position (m) and attitude (deg) difference of ``run`` from ``ref`` over their common time.

    The reference is interpolated linearly to the run's sample times (position components;
    quaternion components, then normalized; the reference step is fine enough for this).
    """
    t_run = np.asarray(run.t_s, float)
    t_ref = np.asarray(ref.t_s, float)
    keep = t_run <= t_ref[-1] + 1e-9
    t = t_run[keep]
    if t.size == 0:
        return {"max_position_m": float("nan"), "max_attitude_deg": float("nan"), "common_t_end_s": 0.0}
    pos_run = np.stack([np.asarray(getattr(run, k), float)[keep] for k in ("x_m", "y_m", "h_m")], axis=1)
    pos_ref = np.stack([np.interp(t, t_ref, np.asarray(getattr(ref, k), float)) for k in ("x_m", "y_m", "h_m")], axis=1)
    q_ref_all = _traj_quat(ref)
    q_ref = np.stack([np.interp(t, t_ref, q_ref_all[:, i]) for i in range(4)], axis=1)
    q_run = _traj_quat(run)[keep]
    dpos = np.linalg.norm(pos_run - pos_ref, axis=1)
    datt = attitude_difference_rad(q_run, q_ref)
    bad = ~(np.isfinite(dpos) & np.isfinite(datt))
    if np.any(bad):
        dpos = np.where(bad, np.inf, dpos)
        datt = np.where(bad, np.inf, datt)
    i_pos = int(np.argmax(dpos))
    i_att = int(np.argmax(datt))
    return {
        "max_position_m": float(dpos[i_pos]),
        "max_position_at_s": float(t[i_pos]),
        "max_attitude_deg": float(np.degrees(datt[i_att])),
        "max_attitude_at_s": float(t[i_att]),
        "common_t_end_s": float(t[-1]),
    }


def _simulate(formulation: str, maneuver: Any, controls: Any, step_s: float, duration_s: float | None = None,
              **options: Any) -> Any:
    from ...flight.simulate import simulate

    return simulate(formulation, maneuver.aircraft(), maneuver.initial, controls,
                    maneuver.duration_s if duration_s is None else duration_s, step_s, **options)


def _event_list(traj: Any) -> list[dict[str, Any]]:
    out = []
    for e in getattr(traj, "events", None) or []:
        out.append({"time_s": float(getattr(e, "time_s", float("nan"))), "kind": str(getattr(e, "kind", "")),
                    "detail": str(getattr(e, "detail", ""))})
    return out


def _cached_reference(name: str, step_s: float) -> Any:
    """The tight quaternion reference (shared cache with the derived bank schedules)."""
    return reference_trajectory(name, float(step_s))


def run_cell(formulation: str, maneuver_name: str, ref: Any, *, step_s: float | None = None,
             reference_step_s: float | None = None) -> dict[str, Any]:
    """Fly one formulation through one maneuver and classify the result against ``ref``.

    ``step_s`` defaults to the maneuver's step; ``reference_step_s`` is the step of the quaternion
    run the μ* history of bank formulations is derived from.
    """
    m = get_maneuver(maneuver_name)
    h = m.step_s if step_s is None else float(step_s)
    t0 = time.perf_counter()
    try:
        controls = controls_for(m, formulation, reference_step_s)
        run = _simulate(formulation, m, controls, h, max_steps=int(MAX_STEPS_FACTOR * m.duration_s / h) + 10)
    except Exception as exc:  # noqa: BLE001 - recorded in the cell, never hidden
        # AllAttitudeError: the formulation refuses this start (e.g. euler at γ = 90°).  Anything
        # else is a defect in a formulation; it is recorded as "internal error" so one broken
        # formulation cannot take the whole matrix (and the report) down with it.
        kind = "" if isinstance(exc, AllAttitudeError) else "internal error: "
        return {"maneuver": maneuver_name, "formulation": formulation, "status": "failed",
                "run_status": "error", "reason": f"{kind}{type(exc).__name__}: {exc}", "failure_time_s": 0.0,
                "t_end_s": 0.0, "seconds": time.perf_counter() - t0, "events": [], "step_s": h}
    secs = time.perf_counter() - t0
    cmp = compare_to_reference(run, ref)
    t_end = float(np.asarray(run.t_s)[-1])
    complete = (str(run.status) == "completed") and t_end >= m.duration_s - 0.5 * h
    cell: dict[str, Any] = {
        "maneuver": maneuver_name,
        "formulation": formulation,
        "run_status": str(run.status),
        "reason": str(run.reason),
        "t_end_s": t_end,
        "seconds": secs,
        "steps": int(len(run.t_s) - 1),
        "step_s": h,
        **cmp,
        "events": _event_list(run)[:20],
    }
    if not complete:
        cell["status"] = "failed"
        cell["failure_time_s"] = t_end
    elif _within_tolerance(cmp):
        cell["status"] = "agrees"
    else:
        cell["status"] = "disagrees"
        cell["explanation"], cell["explanation_data"] = explain_disagreement(formulation, m, run, ref, h,
                                                                             reference_step_s)
    return cell


def _within_tolerance(cmp: dict[str, float]) -> bool:
    return cmp["max_position_m"] <= POSITION_TOL_M and cmp["max_attitude_deg"] <= ATTITUDE_TOL_DEG


def _cmp_text(cmp: dict[str, float]) -> str:
    verdict = "agrees" if _within_tolerance(cmp) else "still disagrees"
    return f"{verdict}: {cmp['max_position_m']:.3g} m / {cmp['max_attitude_deg']:.3g}°"


def explain_disagreement(formulation: str, m: Any, run: Any, ref: Any, step_s: float,
                         reference_step_s: float | None = None) -> tuple[str, dict[str, Any]]:
    """Measured reasons why a completed run misses the reference (text, data).

    * the time the maneuver rolls (p_w ≠ 0) while the run is in set 2: ``two_system_rpy``
      (method 3) flies p_w = 0 there (A.14); ``two_system_phi`` (method 4) lets φ follow the
      increments of μ*, which at the vertical does not measure the roll (only χ − μ is defined),
      so it is re-flown with φ(t) of the reference (:func:`allattitude.flight.conversions.
      set2_roll_schedule_from`) and that comparison is reported;
    * otherwise the run is repeated at half the step (an integration error shrinks, a
      formulation/schedule limitation does not).
    """
    t = np.asarray(run.t_s, float)
    p_w = np.array([float(m.controls.roll_rate_rps(x)) for x in t])
    set2 = np.asarray(run.extras.get("set_index", np.ones_like(t)), float) == 2.0
    rolling = np.abs(p_w) > 1e-12
    dt = np.diff(t)
    roll_s = float(np.sum(dt * rolling[:-1]))
    roll_set2_s = float(np.sum(dt * (rolling & set2)[:-1]))
    data: dict[str, Any] = {"roll_time_s": roll_s, "roll_time_in_set2_s": roll_set2_s}
    texts = []
    if formulation == "two_system_rpy" and roll_set2_s > 0.0:
        texts.append(f"the maneuver rolls (p_w ≠ 0) for {roll_s:.2f} s, {roll_set2_s:.2f} s of it while the run is in "
                     "set 2, where method 3 flies p_w = 0 (A.14): that roll is not flown")
    if formulation == "two_system_phi" and roll_set2_s > 0.0:
        from ...flight.conversions import set2_roll_schedule_from

        alt = _simulate(formulation, m, controls_for(m, formulation, reference_step_s), step_s,
                        max_steps=int(MAX_STEPS_FACTOR * m.duration_s / step_s) + 10,
                        phi_schedule=set2_roll_schedule_from(ref))
        cmp = compare_to_reference(alt, ref) if str(alt.status) == "completed" else None
        data["with_reference_phi_schedule"] = {"status": str(alt.status), **(cmp or {})}
        texts.append(f"the maneuver rolls for {roll_set2_s:.2f} s while the run is in set 2, where method 4 lets φ "
                     "follow the increments of μ*; near the vertical μ* does not measure that roll (only χ − μ is "
                     "defined). Re-flown with φ(t) of the reference (conversions.set2_roll_schedule_from) it "
                     + (_cmp_text(cmp) if cmp is not None else f"ends {alt.status}: {alt.reason}"))
    if not texts:
        half = _simulate(formulation, m, controls_for(m, formulation, reference_step_s), step_s / 2,
                         max_steps=int(MAX_STEPS_FACTOR * m.duration_s / (step_s / 2)) + 10)
        cmp = compare_to_reference(half, ref) if str(half.status) == "completed" else None
        data["half_step"] = {"status": str(half.status), **(cmp or {})}
        texts.append(f"at half the step ({step_s / 2:g} s) it "
                     + (_cmp_text(cmp) if cmp is not None else f"ends {half.status}: {half.reason}"))
    return "; ".join(texts), data

"""The honesty check: fly the optimal controls again with the simulator and measure what they do.

The controls of a solution (for collocation the quadratic on each interval, sampled at
``samples_per_interval`` points per interval; for shooting the nodal-point history) are flown,
piecewise linear between samples, by the compiled fixed-step RK4 of :func:`~allattitude.flight.simulate.simulate` from the fixed
initial state, over the optimal final time.  The terminal conditions and the path constraints of
the problem are then measured on that flight, not on the NLP's own points.

The step: a flight at step h is accepted when every value the check measures (each terminal value,
each interior error, each path minimum and maximum) differs from the same flight at step 2h by at
most :data:`STEP_CHECK_FRACTION` of its tolerance (RK4's error at h is about 1/15 of that
difference; the path extremes' sampling error about 1/3); otherwise the step is halved, down to
``step_s``, whose flight is accepted as it is (the step that defines "solved").  The first step
tried is at most :data:`MAX_STEP_FACTOR` x ``step_s``, :data:`MIN_STEPS` steps over the flight and
half the shortest control segment: a 13 s maneuver is flown at ``step_s`` and 2 ``step_s``, the
321 s climb at 0.08 s and 0.16 s (6 000 steps instead of 32 100, the same verdict; its values
differ from those at 0.01 s by < 1e-4 of their tolerances).  A control bound is checked at the
schedule's own nodes as well as at the samples: a piecewise-linear control takes its extremes at
its nodes, so that check does not depend on the step.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..flight.controls import ControlSchedule
from ..flight.simulate import simulate
from .problem import Problem
from .quantities import path_quantities

__all__ = ["control_schedule", "resimulate", "path_values", "terminal_errors", "STEP_CHECK_FRACTION", "MAX_STEP_FACTOR",
           "MIN_STEPS"]

#: A step is accepted when no checked value moves by more than this fraction of its tolerance at twice the step.
STEP_CHECK_FRACTION = 0.01
#: The first step tried is at most this many times ``step_s`` (0.08 s: a solution's trajectory.csv keeps
#: its output step of at most 0.1 s) ...
MAX_STEP_FACTOR = 8
#: ... and at most the flight's duration over this many steps.
MIN_STEPS = 2000


def control_schedule(t_s: np.ndarray, controls: np.ndarray, names: tuple[str, ...],
                     samples_per_interval: int = 8,
                     bounds: dict[str, tuple[float, float]] | None = None) -> ControlSchedule:
    """Linear schedule through samples of the Hermite-Simpson quadratic controls.

    ``t_s`` (2N+1,) and ``controls`` (2N+1, m) are at the collocation points (ends and
    midpoints); ``names`` the control layout entries; ``bounds`` the SI bounds of the free
    controls by entry.  The NLP holds each control within its bounds at the collocation points
    only; a quadratic through a saturated and a free value overshoots the bound between them (a
    bang-bang roll rate at +/-180 deg/s reached 225 deg/s), so the samples are clipped to the
    bounds: what is flown is the transcription's control where it is feasible and the bound where
    the quadratic would leave it.
    """
    k = int(samples_per_interval)
    ta, tc = t_s[0:-1:2], t_s[2::2]
    ua, ub, uc = controls[0:-1:2], controls[1::2], controls[2::2]
    th = (np.arange(k) / k)[None, :, None]
    u = ua[:, None] * (2 * th - 1) * (th - 1) + ub[:, None] * 4 * th * (1 - th) + uc[:, None] * th * (2 * th - 1)
    t = (ta[:, None] + (tc - ta)[:, None] * th[..., 0]).ravel()
    u = np.concatenate([u.reshape(-1, controls.shape[1]), controls[-1:]], axis=0)
    t = np.concatenate([t, t_s[-1:]])
    cols = {n: u[:, i] for i, n in enumerate(names)}
    cols["throttle"] = np.clip(cols["throttle"], 0.0, 1.0)
    for name, (lo, hi) in (bounds or {}).items():
        cols[name] = np.clip(cols[name], lo, hi)
    return ControlSchedule(t, cols["lift_coefficient"], cols["throttle"], bank_rad=cols.get("bank_rad"),
                           roll_rate_rps=cols.get("roll_rate_rps"))


def path_values(traj: Any, aircraft: Any, controls: ControlSchedule, p: Any) -> dict[str, np.ndarray]:
    """Path quantities along a flown trajectory (arrays per sample): alpha_deg, mach, load_factor,
    dynamic_pressure_pa, h_m, speed_mps (:func:`~allattitude.optimize.quantities.path_quantities`)."""
    t = traj.t_s
    return path_quantities(traj.h_m, traj.speed_mps, traj.mass_kg, np.asarray(controls.lift_coefficient(t), dtype=float),
                           np.asarray(controls.throttle(t), dtype=float), p)


def _angle_error(a: float, lo: float, hi: float) -> float:
    """Distance (deg) of angle ``a`` from [lo, hi] on the circle (0 inside)."""
    if lo <= a <= hi:
        return 0.0
    d = min(abs((a - lo + 180.0) % 360.0 - 180.0), abs((a - hi + 180.0) % 360.0 - 180.0))
    mid = 0.5 * (lo + hi)
    return 0.0 if abs((a - mid + 180.0) % 360.0 - 180.0) <= 0.5 * (hi - lo) else d


def terminal_errors(problem: Problem, final: dict[str, float], mach: float) -> dict[str, dict[str, Any]]:
    """Each terminal condition of ``problem`` at a flown final state (``FlightTrajectory.final()``;
    ``mach`` its Mach number): ``{key: {"value", "target", "error", "tolerance"}}`` in the problem's
    units (deg for angles, measured on the circle), ``error`` 0 within the target range."""
    terminal: dict[str, Any] = {}
    for key, (lo, hi) in problem.final.items():
        if key in ("heading_deg", "flight_path_deg", "bank_deg"):
            val = math.degrees(final[{"heading_deg": "heading_rad", "flight_path_deg": "flight_path_rad",
                                      "bank_deg": "bank_rad"}[key]])
            err = _angle_error(val, lo, hi)
            tol = problem.tolerance("angle_deg")
        elif key == "mach":
            val = float(mach)
            err = max(lo - val, val - hi, 0.0)
            tol = problem.tolerance("mach")
        else:
            val = float(final[key])
            err = max(lo - val, val - hi, 0.0)
            tol = problem.tolerance({"x_m": "position_m", "y_m": "position_m"}.get(key, key))
        terminal[key] = {"value": val, "target": [lo, hi], "error": err, "tolerance": tol}
    return terminal


def resimulate(problem: Problem, formulation: str, sched: ControlSchedule, duration_s: float, p: Any,
               step_s: float = 0.01, interior_time_s: float | None = None) -> tuple[Any, dict[str, Any]]:
    """Fly the control schedule for ``duration_s`` and measure terminal, interior and path errors
    against the problem's tolerances (collocation builds ``sched`` with :func:`control_schedule`,
    shooting from its nodal controls).

    Returns
    -------
    trajectory : FlightTrajectory
    report : dict
        ``ok`` (bool), ``terminal`` {key: {"value", "target", "error", "tolerance"}},
        ``interior`` (all interior conditions at the one sample where the worst of them is
        best, with its time and the optimizer's interior time),
        ``path`` {key: {"min", "max", "bound", "excess", "tolerance"}} (path constraints and
        the flown controls, each with its absolute tolerance, ``Problem.path_tolerance``),
        ``max_path_error`` (the largest
        excess / tolerance),
        ``step_s``, ``status`` and ``reason`` of the flight, and ``step_check``: the step the
        flight was compared with (``compared_step_s``), the largest difference of a checked value
        over its tolerance (``worst_fraction``, at ``worst``), the acceptance threshold, and
        ``accepted_by`` ("step doubling", or "finest step" for a flight at ``step_s``).
    """
    tf = float(duration_s)
    n_fine = max(1, math.ceil(tf / step_s))
    segment = float(np.min(np.diff(sched.t_s))) if len(sched.t_s) > 1 else tf
    h_max = min(MAX_STEP_FACTOR * step_s, tf / MIN_STEPS, 0.5 * segment)
    level = 0  # the first step tried: step_s * 2**level
    while 2 ** (level + 1) <= MAX_STEP_FACTOR and step_s * 2 ** (level + 1) <= h_max:
        level += 1

    def steps(k: int) -> int:  # an even count above step_s, so that the flight at twice the step has half of them
        return n_fine if k == 0 else 2 * math.ceil(tf / (2 * step_s * 2 ** k))

    n = steps(level)
    coarse = _fly(problem, formulation, sched, tf, p, max(1, math.ceil(n / 2)), interior_time_s)[1]
    while True:
        traj, report = _fly(problem, formulation, sched, tf, p, n, interior_time_s)
        worst, frac = _largest_difference(report, coarse)
        if level == 0 or frac <= STEP_CHECK_FRACTION:
            report["step_check"] = {"compared_step_s": coarse["step_s"], "worst": worst, "worst_fraction": frac,
                                    "threshold": STEP_CHECK_FRACTION,
                                    "accepted_by": "step doubling" if level > 0 else "finest step"}
            return traj, report
        coarse, level = report, level - 1
        n = steps(level)


def _largest_difference(fine: dict[str, Any], coarse: dict[str, Any]) -> tuple[str, float]:
    """(key, |difference| / tolerance) of the checked value that moves most between two flights
    (terminal values, interior errors, path minima and maxima); inf when the flights ended differently."""
    if fine["status"] != "completed" or coarse["status"] != "completed":
        return "flight status", math.inf
    rows: list[tuple[str, float]] = []
    for key, row in fine["terminal"].items():
        d = abs(row["value"] - coarse["terminal"][key]["value"])
        if key in ("heading_deg", "flight_path_deg", "bank_deg"):
            d = abs((d + 180.0) % 360.0 - 180.0)
        rows.append((f"final.{key}", d / row["tolerance"]))
    for key, row in fine["interior"].items():
        rows.append((f"interior.{key}", abs(row["error"] - coarse["interior"][key]["error"]) / row["tolerance"]))
    for key, row in fine["path"].items():
        d = max(abs(row["min"] - coarse["path"][key]["min"]), abs(row["max"] - coarse["path"][key]["max"]))
        rows.append((f"path.{key}", d / row["tolerance"] if row["tolerance"] > 0 else 0.0))
    return max(rows, key=lambda kv: kv[1], default=("-", 0.0))


def _fly(problem: Problem, formulation: str, sched: ControlSchedule, tf: float, p: Any, n: int,
         interior_time_s: float | None) -> tuple[Any, dict[str, Any]]:
    """One flight in ``n`` equal steps and its measured report (see :func:`resimulate`)."""
    h = tf / n
    traj = simulate(formulation, problem.aircraft, problem.initial, sched, tf, h, events=("mass",), wind=problem.wind)
    fin = traj.final()
    pv = path_values(traj, problem.aircraft, sched, p)
    traj.extras["alpha_rad"] = np.radians(pv["alpha_deg"])  # (the path values have it: not computed again)
    terminal = terminal_errors(problem, fin, float(pv["mach"][-1]))
    ok = traj.status == "completed" and all(r["error"] <= r["tolerance"] for r in terminal.values())
    interior: dict[str, Any] = {}
    if problem.interior:
        # every interior condition at one common instant of the flight: the sample where the worst
        # of them (error / tolerance) is smallest
        cols = {}
        for key, (lo, hi) in problem.interior.items():
            if key == "flight_path_deg":
                vals, tol = np.degrees(traj.flight_path_rad), problem.tolerance("angle_deg")
            elif key in ("heading_deg", "bank_deg"):
                vals = np.degrees(traj.heading_rad if key == "heading_deg" else traj.bank_rad)
                tol = problem.tolerance("angle_deg")
            elif key == "mach":
                vals, tol = pv["mach"], problem.tolerance("mach")
            else:
                vals = {"h_m": traj.h_m, "speed_mps": traj.speed_mps, "x_m": traj.x_m, "y_m": traj.y_m}[key]
                tol = problem.tolerance({"x_m": "position_m", "y_m": "position_m"}.get(key, key))
            if key in ("heading_deg", "bank_deg"):
                errs = np.array([_angle_error(float(a), lo, hi) for a in vals])
            else:
                errs = np.maximum(np.maximum(lo - vals, vals - hi), 0.0)
            cols[key] = (vals, errs, tol, lo, hi)
        ratio = np.max(np.vstack([e / t for _, e, t, _, _ in cols.values()]), axis=0)
        k = int(np.argmin(ratio))
        for key, (vals, errs, tol, lo, hi) in cols.items():
            interior[key] = {"value": float(vals[k]), "t_s": float(traj.t_s[k]), "target": [lo, hi],
                             "error": float(errs[k]), "tolerance": tol}
            ok = ok and errs[k] <= tol
        if interior_time_s is not None:
            for row in interior.values():
                row["optimizer_t_s"] = float(interior_time_s)
    path: dict[str, Any] = {}
    # the flown controls against their bounds, at the samples and at the schedule's nodes (where a
    # piecewise-linear control has its extremes, whatever the step)
    t = np.union1d(traj.t_s, sched.t_s[(sched.t_s >= traj.t_s[0]) & (sched.t_s <= traj.t_s[-1])])
    if "lift_coefficient" in problem.bounds:
        pv["lift_coefficient"] = np.asarray(sched.lift_coefficient(t), dtype=float)
    if "roll_rate_dps" in problem.bounds and getattr(sched, "has_roll_rate", False):
        pv["roll_rate_dps"] = np.degrees(np.asarray(sched.roll_rate_rps(t), dtype=float))
    if "bank_deg" in problem.bounds and getattr(sched, "has_bank", False):
        pv["bank_deg"] = np.degrees(np.asarray(sched.bank_rad(t), dtype=float))
    worst = 0.0
    for key in ("alpha_deg", "mach", "load_factor", "dynamic_pressure_pa", "h_m", "speed_mps", "lift_coefficient",
                "roll_rate_dps", "bank_deg"):
        if key not in problem.bounds or key not in pv:
            continue
        lo, hi = problem.bounds[key]
        v = pv[key]
        excess = float(max(np.max(lo - v), np.max(v - hi), 0.0))
        tol = problem.path_tolerance(key)  # absolute: a fraction of a wide range would allow any excess
        path[key] = {"min": float(np.min(v)), "max": float(np.max(v)), "bound": [lo, hi], "excess": excess,
                     "tolerance": tol}
        worst = max(worst, excess / tol if tol > 0 else 0.0)
        ok = ok and excess <= tol
    report = {"ok": bool(ok), "status": traj.status, "reason": traj.reason, "step_s": h,
              "terminal": terminal, "interior": interior,
              "path": path,
              "max_path_error": worst}
    return traj, report

"""The study's conclusions as a registry: one function per claim, criteria fixed in advance.

Each function takes the :class:`ClaimContext` (the runs, their error series, Table 1, the
switch-over rows, the horizon) and returns the claim's record -- ``id``, ``claim``,
``criterion``, ``reproduced`` (true/false), ``evidence`` (text) and ``evidence_data`` -- or
``None`` when the runs it needs are missing.  :data:`CLAIMS` keeps them in the order they
are written to ``shin2006.json``; :func:`evaluate_claims` runs them all.  Nothing here is
tuned to make a claim hold.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .config import (
    _ANGLES,
    STUDY_INTEGRATORS,
    STUDY_METHODS,
    STUDY_STEPS_S,
    STUDY_TABLE1,
)
from .runs import _find

__all__ = ["CLAIMS", "ClaimContext", "ClaimFn", "evaluate_claims"]

M = STUDY_METHODS


@dataclass(frozen=True)
class ClaimContext:
    """What the claims are judged on."""

    runs: list[dict[str, Any]]
    series: dict[str, dict[str, np.ndarray]]
    table1: dict[str, Any]
    switch_rows: list[dict[str, Any]]
    duration_s: float
    ref_max_pitch: float


ClaimFn = Callable[[ClaimContext], "dict[str, Any] | None"]

#: claim id -> function, in the order of the study's conclusions (and of the JSON)
CLAIMS: dict[str, ClaimFn] = {}


def _claim(claim_id: str) -> Callable[[ClaimFn], ClaimFn]:
    def register(fn: ClaimFn) -> ClaimFn:
        if claim_id in CLAIMS:  # pragma: no cover - a programming error
            raise ValueError(f"claim {claim_id!r} registered twice")
        CLAIMS[claim_id] = fn
        return fn

    return register


def evaluate_claims(ctx: ClaimContext) -> list[dict[str, Any]]:
    """Every registered claim evaluated on ``ctx`` (those that return None are left out)."""
    out = []
    for claim_id, fn in CLAIMS.items():
        c = fn(ctx)
        if c is not None:
            if c["id"] != claim_id:  # pragma: no cover - a programming error
                raise ValueError(f"claim function {fn.__name__} returned id {c['id']!r}, registered as {claim_id!r}")
            out.append(c)
    return out


def _att(r: dict[str, Any]) -> float:
    """Max attitude error of a run (inf when the run produced none, so comparisons stay honest)."""
    m = r.get("max_error_rad")
    v = None if not m else m.get("attitude")
    return math.inf if v is None else float(v)


def _growth(series: dict[str, np.ndarray] | None) -> float | None:
    """Error growth: max attitude error over the second half / over the first half of the run."""
    if series is None:
        return None
    t, e = series["t"], series["attitude"]
    half = t[-1] / 2.0
    a = e[(t > 0) & (t <= half)]
    b = e[t > half]
    if a.size == 0 or b.size == 0 or a.max() == 0:
        return None
    return float(b.max() / a.max())


def _errs(runs: list[dict[str, Any]], integ: str, h: float) -> dict[str, float]:
    return {m: _att(_find(runs, m, integ, h)) for m in M}


def _fmt(d: dict[str, float]) -> str:
    return ", ".join(f"{k} {v:.3g}" for k, v in d.items())


@_claim("dual_euler_most_accurate")
def claim_dual_euler_most_accurate(ctx: ClaimContext) -> dict[str, Any] | None:
    """Dual Euler most accurate."""
    runs = ctx.runs
    per: dict[str, dict[str, Any]] = {}
    for integ in STUDY_INTEGRATORS:
        for h in STUDY_STEPS_S:
            e = _errs(runs, integ, h)
            pitch = {m: (_find(runs, m, integ, h)["max_error_rad"] or {}).get("pitch") for m in M}
            eul = {m: max((_find(runs, m, integ, h)["max_error_rad"] or {}).get(a) or math.inf for a in _ANGLES) for m in M}
            per[f"{integ}/h={h:g}"] = {"max_attitude_error_rad": e,
                                       "dual_euler_smallest": bool(e["dual_euler"] < min(e["quaternion"], e["dcm"])),
                                       "max_pitch_error_rad": pitch, "max_euler_error_rad": eul,
                                       "dual_euler_smallest_by_euler_errors":
                                           bool(eul["dual_euler"] < min(eul["quaternion"], eul["dcm"]))}
    ok = all(v["dual_euler_smallest"] for v in per.values())
    euler_start = {}
    for h in STUDY_STEPS_S:
        e = {}
        for m in M:
            r = next((r for r in runs if r["group"] == "variant" and r["method"] == m and r["integrator"] == "ab2"
                      and r["step_s"] == h and r["options"].get("startup") == "euler"), None)
            if r is not None:
                e[m] = _att(r)
        if len(e) == len(M):
            euler_start[f"ab2/h={h:g}"] = {"max_attitude_error_rad": e, "ranking": sorted(M, key=lambda m: e[m])}
    return {
        "id": "dual_euler_most_accurate",
        "claim": "The dual Euler method is the most accurate of the three methods.",
        "criterion": "max attitude error of dual_euler < quaternion and < dcm in all four study configurations "
                     "(AB-2, RK-4 x h = 0.01, 0.05 s)",
        "reproduced": ok,
        "evidence": "max attitude error: " + "; ".join(f"{k}: {_fmt(v['max_attitude_error_rad'])} rad" for k, v in per.items())
                    + ". By max Euler-angle error (the study's plotted metric) dual Euler is smallest in: "
                    + (", ".join(k for k, v in per.items() if v["dual_euler_smallest_by_euler_errors"]) or "none")
                    + (". With an Euler start-up for AB-2 (instead of RK-4) the ranking is: "
                       + "; ".join(f"{k}: {' < '.join(v['ranking'])}" for k, v in euler_start.items()) if euler_start else ""),
        "evidence_data": {**per, "ab2_euler_startup": euler_start},
    }


@_claim("dcm_fails_large_step_ab2")
def claim_dcm_fails_large_step_ab2(ctx: ClaimContext) -> dict[str, Any] | None:
    """DCM fails at h = 0.05 near theta = -pi/2 (t ~ 6 s) with AB-2, not with RK-4."""
    runs, series, duration_s = ctx.runs, ctx.series, ctx.duration_s
    ab = _find(runs, "dcm", "ab2", 0.05)
    rk = _find(runs, "dcm", "rk4", 0.05)
    ser = series.get(ab["id"])
    ev = []
    for f in ab["failures"]:
        tf = f["time_s"]
        th = None
        if ser is not None and tf is not None:
            i = int(np.argmin(np.abs(ser["t"] - tf)))
            th = float(ser["pitch_ref"][i])
        ev.append({"time_s": tf, "reason": f["reason"], "reference_pitch_rad": th,
                   "matlab_zero_pitch_error_rad": None if th is None else abs(th)})
    near = [e for e in ev if e["time_s"] is not None and 5.0 <= e["time_s"] <= 7.0
            and e["reference_pitch_rad"] is not None and abs(e["reference_pitch_rad"] + math.pi / 2) < 0.2]
    testable = duration_s >= 7.0
    ok2 = bool(testable and near and rk["n_failures"] == 0)
    # evidence only (the verdict is on the study's configuration): the same test for the
    # other orthogonalization options, as the study's own implementation of eq. (5) is unknown
    variants = {}
    for r in runs:
        if r["method"] == "dcm" and r["group"] == "variant" and r["step_s"] == 0.05:
            key = f"orthogonalize={r['options'].get('orthogonalize')}/{r['integrator']}"
            vs = series.get(r["id"])
            fl = []
            for f in r["failures"][:3]:
                item = {"time_s": f["time_s"], "reason": f["reason"][:90]}
                if vs is not None and f["time_s"] is not None and "a13" in f["reason"]:
                    th = float(vs["pitch_ref"][int(np.argmin(np.abs(vs["t"] - f["time_s"])))])
                    # what MATLAB's "assign 0 when asin fails" would have shown as the pitch error
                    item.update(reference_pitch_rad=th, matlab_zero_pitch_error_rad=abs(th))
                fl.append(item)
            variants[key] = {"status": r["status"], "failures": fl}
    asin_variants = sorted(k for k, v in variants.items() if any("a13" in f["reason"] for f in v["failures"])
                           and v["status"] == "ok")
    return {
        "id": "dcm_fails_large_step_ab2",
        "claim": "With h = 0.05 s and AB-2 the direction-cosine method fails to compute theta = asin(-a13) "
                 "(|a13| > 1) around t = 6 s, where theta = -pi/2; RK-4 does not violate the limit.",
        "criterion": "dcm/ab2/h=0.05 records >= 1 asin failure event with 5 <= t <= 7 s and reference pitch within "
                     "0.2 rad of -pi/2, and dcm/rk4/h=0.05 records none (needs a horizon >= 7 s)",
        "reproduced": ok2,
        "testable": testable,
        "evidence": (f"AB-2: {ab['n_failures']} failure event(s)"
                     + ((" at t = " + ", ".join(f"{e['time_s']:.2f}" for e in ev[:6]) + " s") if ev else "")
                     + (f" (reference pitch {ev[0]['reference_pitch_rad']:.3f} rad at the first)" if ev and ev[0]['reference_pitch_rad'] is not None else "")
                     + f"; RK-4: {rk['n_failures']} failure event(s); max attitude error AB-2 {_att(ab):.3g} rad, "
                       f"RK-4 {_att(rk):.3g} rad" + ("" if testable else f"; horizon {duration_s:g} s too short")
                     + ("; asin failures (|a13| > 1) with other orthogonalizations at h=0.05: "
                        + ", ".join(f"{k} at t = {variants[k]['failures'][0]['time_s']:.2f} s"
                                    + (f" (reference pitch {variants[k]['failures'][0]['reference_pitch_rad']:.3f} rad; "
                                       f"MATLAB's zero would show a {variants[k]['failures'][0]['matlab_zero_pitch_error_rad']:.2f} rad "
                                       "pitch error)" if "reference_pitch_rad" in variants[k]["failures"][0] else "")
                                    for k in asin_variants)
                        if asin_variants else "")),
        "evidence_data": {"ab2_failures": ev, "rk4_failures": rk["failures"], "orthogonalization_variants_h0.05": variants,
                          "ab2_norm_error_max": ab["norm_error_max"], "rk4_norm_error_max": rk["norm_error_max"],
                          "ab2_max_error_rad": ab["max_error_rad"], "rk4_max_error_rad": rk["max_error_rad"]},
    }


@_claim("quaternion_least_accurate_small_step")
def claim_quaternion_least_accurate_small_step(ctx: ClaimContext) -> dict[str, Any] | None:
    """Dual Euler and DCM more accurate than quaternion at the small step."""
    runs = ctx.runs
    e01 = _errs(runs, "ab2", 0.01)
    ok3 = bool(e01["quaternion"] > max(e01["dual_euler"], e01["dcm"]))
    e01r = _errs(runs, "rk4", 0.01)
    return {
        "id": "quaternion_least_accurate_small_step",
        "claim": "With the small step (h = 0.01 s) the dual Euler and direction-cosine methods are more accurate "
                 "than the quaternion method.",
        "criterion": "AB-2, h = 0.01 s: max attitude error of quaternion > dual_euler and > dcm (RK-4 reported)",
        "reproduced": ok3,
        "evidence": f"AB-2 h=0.01: {_fmt(e01)} rad; RK-4 h=0.01: {_fmt(e01r)} rad",
        "evidence_data": {"ab2": e01, "rk4": e01r},
    }


@_claim("quaternion_errors_diverge")
def claim_quaternion_errors_diverge(ctx: ClaimContext) -> dict[str, Any] | None:
    """Quaternion errors diverge with the small step."""
    runs, series = ctx.runs, ctx.series
    g = {m: _growth(series.get(_find(runs, m, "ab2", 0.01)["id"])) for m in M}
    qn = _find(runs, "quaternion", "ab2", 0.01)["norm_error_max"]
    gq = g["quaternion"]
    ok4 = bool(gq is not None and gq > 2.0)
    return {
        "id": "quaternion_errors_diverge",
        "claim": "The quaternion method's numerical errors diverge (grow) with the small step h = 0.01 s.",
        "criterion": "AB-2, h = 0.01 s: the quaternion's max attitude error over the second half of the horizon "
                     "exceeds twice that over the first half (growth factor > 2)",
        "reproduced": ok4,
        "evidence": "growth factor (2nd half / 1st half max attitude error): "
                    + ", ".join(f"{m} {v:.3g}" if v is not None else f"{m} n/a" for m, v in g.items())
                    + (f"; quaternion max | |q|-1 | = {qn['quaternion_norm']:.3g}"
                       if qn and qn.get("quaternion_norm") is not None else ""),
        "evidence_data": {"growth_factor": g, "quaternion_norm_error_max": qn},
    }


@_claim("dual_euler_robust_in_step")
def claim_dual_euler_robust_in_step(ctx: ClaimContext) -> dict[str, Any] | None:
    """Dual Euler more robust in step size."""
    runs = ctx.runs
    e01 = _errs(runs, "ab2", 0.01)
    e05 = _errs(runs, "ab2", 0.05)
    ratio = {m: (e05[m] / e01[m] if e01[m] > 0 and math.isfinite(e05[m]) else None) for m in M}
    de = _find(runs, "dual_euler", "ab2", 0.05)
    ok5 = bool(e05["dual_euler"] < min(e05["quaternion"], e05["dcm"]) and de["n_failures"] == 0)
    return {
        "id": "dual_euler_robust_in_step",
        "claim": "The dual Euler method is more robust in step size than the quaternion and direction-cosine methods.",
        "criterion": "AB-2, h = 0.05 s: dual_euler has no failure event and the smallest max attitude error "
                     "(error ratio h=0.05 / h=0.01 reported)",
        "reproduced": ok5,
        "evidence": f"AB-2 h=0.05: {_fmt(e05)} rad; ratio h=0.05/h=0.01: "
                    + ", ".join(f"{m} {v:.3g}" if v is not None else f"{m} n/a" for m, v in ratio.items()),
        "evidence_data": {"ab2_h0.05": e05, "ab2_h0.01": e01, "ratio": ratio, "dual_euler_failures": de["n_failures"]},
    }


@_claim("relative_cost_ordering")
def claim_relative_cost_ordering(ctx: ClaimContext) -> dict[str, Any] | None:
    """Relative cost ordering quaternion < DCM < dual Euler."""
    table1 = ctx.table1
    ours = table1["ours"]
    okc = {}
    for integ in STUDY_INTEGRATORS:
        c = ours.get(integ, {})
        vals = [c.get(m) for m in ("quaternion", "dcm", "dual_euler")]
        okc[integ] = bool(all(v is not None for v in vals) and vals[0] < vals[1] < vals[2])
    return {
        "id": "relative_cost_ordering",
        "claim": "Computational cost: quaternion < direction cosine < dual Euler (Table 1), for AB-2 and RK-4.",
        "criterion": "our relative cost at h = 0.01 s (compiled kernels via propagate, min over rounds) is ordered "
                     "quaternion < dcm < dual_euler for both AB-2 and RK-4",
        "reproduced": bool(all(okc.values())),
        "evidence": "; ".join(f"{integ.upper()}: " + ", ".join(f"{m} {ours.get(integ, {}).get(m, float('nan')):.2f}"
                                                           for m in ("quaternion", "dcm", "dual_euler"))
                              + " (study: " + ", ".join(f"{m} {STUDY_TABLE1[integ][m]:.2f}" for m in ("quaternion", "dcm", "dual_euler")) + ")"
                              for integ in STUDY_INTEGRATORS),
        "evidence_data": {"ours": ours, "study": STUDY_TABLE1, "ordered": okc},
    }


@_claim("similar_trends_other_integrators")
def claim_similar_trends_other_integrators(ctx: ClaimContext) -> dict[str, Any] | None:
    """Other integrators show similar trends (RK-4 ranks the methods as AB-2 does)."""
    runs = ctx.runs
    ranks = {}
    for h in STUDY_STEPS_S:
        for integ in STUDY_INTEGRATORS:
            e = _errs(runs, integ, h)
            ranks[f"{integ}/h={h:g}"] = sorted(M, key=lambda m: e[m])
    ok7 = all(ranks[f"rk4/h={h:g}"] == ranks[f"ab2/h={h:g}"] for h in STUDY_STEPS_S)
    return {
        "id": "similar_trends_other_integrators",
        "claim": "Other integration methods (RK-4) show trends similar to AB-2.",
        "criterion": "at each step, RK-4 ranks the three methods by max attitude error in the same order as AB-2",
        "reproduced": bool(ok7),
        "evidence": "; ".join(f"{k}: {' < '.join(v)}" for k, v in ranks.items()),
        "evidence_data": ranks,
    }


@_claim("switchover_angle_insensitive")
def claim_switchover_angle_insensitive(ctx: ClaimContext) -> dict[str, Any] | None:
    """Switch-over angle does not matter much unless close to the singular points."""
    switch_rows, ref_max_pitch = ctx.switch_rows, ctx.ref_max_pitch
    sw_ev = {}
    ok8 = True
    degr = True
    for integ in STUDY_INTEGRATORS:
        for h in STUDY_STEPS_S:
            rows = [r for r in switch_rows if r["integrator"] == integ and r["step_s"] == h]
            base = next((r["max_attitude_error_rad"] for r in rows if r["threshold_deg"] == 45.0), None)
            far = [r["max_attitude_error_rad"] for r in rows if 30.0 <= r["threshold_deg"] <= 60.0]
            high = [r["max_attitude_error_rad"] for r in rows if r["threshold_deg"] >= 85.0]
            low = [r["max_attitude_error_rad"] for r in rows if r["threshold_deg"] <= 10.0]
            farv = [math.inf if v is None else v for v in far]
            highv = [math.inf if v is None else v for v in high]
            lowv = [math.inf if v is None else v for v in low]
            spread = (max(farv) / min(farv)) if base and farv and min(farv) > 0 else None
            worst_high = (max(highv) / base) if base and highv else None
            worst_low = (max(lowv) / base) if base and lowv else None
            worst_close = max(v for v in (worst_high, worst_low, 0.0) if v is not None)
            ok_here = spread is not None and spread <= 2.0
            ok8 = ok8 and ok_here
            degr = degr and bool(worst_close > 2.0)
            sw_ev[f"{integ}/h={h:g}"] = {"error_at_45deg_rad": base, "spread_30_60deg": spread,
                                         "worst_near_singular_over_45deg": worst_close,
                                         "thresholds_ge_85deg_over_45deg": worst_high,
                                         "thresholds_le_10deg_over_45deg": worst_low,
                                         "n_switches": {r["threshold_deg"]: r.get("n_switches") for r in rows}}
    return {
        "id": "switchover_angle_insensitive",
        "claim": "The switch-over angles do not significantly affect the accuracy unless they are close to the "
                 "singular points.",
        "criterion": "dual_euler max attitude error varies by at most a factor 2 for thresholds 30-60 deg "
                     "(AB-2 and RK-4, both steps); separately reported: whether thresholds <= 10 deg or >= 85 deg "
                     "degrade it by more than 2x the 45-deg value",
        "reproduced": bool(ok8),
        "near_singular_degrades": bool(degr),
        "evidence": "; ".join(f"{k}: 45deg {v['error_at_45deg_rad']:.3g} rad, spread(30-60) "
                              + (f"{v['spread_30_60deg']:.3g}" if v['spread_30_60deg'] is not None else "n/a")
                              + ", >=85deg/45deg "
                              + (f"{v['thresholds_ge_85deg_over_45deg']:.3g}" if v['thresholds_ge_85deg_over_45deg'] is not None else "n/a")
                              + ", <=10deg/45deg "
                              + (f"{v['thresholds_le_10deg_over_45deg']:.3g}" if v['thresholds_le_10deg_over_45deg'] is not None else "n/a")
                              for k, v in sw_ev.items() if v["error_at_45deg_rad"] is not None)
                    + f"; reference max |pitch| = {math.degrees(ref_max_pitch):.1f} deg, so thresholds above it never switch",
        "evidence_data": sw_ev,
    }


@_claim("constraint_suppression_reduces_norm_error")
def claim_constraint_suppression_reduces_norm_error(ctx: ClaimContext) -> dict[str, Any] | None:
    """The suppression mechanism (constraint term) matters for the quaternion method."""
    runs = ctx.runs
    try:
        k0 = _find(runs, "quaternion", "ab2", 0.01, "variant")
    except KeyError:
        k0 = None
    if k0 is not None and k0["options"].get("k") != 0.0:
        k0 = next((r for r in runs if r["group"] == "variant" and r["method"] == "quaternion" and r["integrator"] == "ab2"
                   and r["step_s"] == 0.01 and r["options"].get("k") == 0.0), None)
    k10 = _find(runs, "quaternion", "ab2", 0.01)
    if k0 is not None:
        n0 = (k0["norm_error_max"] or {}).get("quaternion_norm")
        n10 = (k10["norm_error_max"] or {}).get("quaternion_norm")
        ok9 = bool(n0 is not None and n10 is not None and n10 < n0)
        return {
            "id": "constraint_suppression_reduces_norm_error",
            "claim": "The quaternion method needs a suppression mechanism for its algebraic constraint error "
                     "(the k*lambda term).",
            "criterion": "AB-2, h = 0.01 s: max | |q|-1 | with k = 10 is smaller than with k = 0 (attitude errors reported)",
            "reproduced": ok9,
            "evidence": f"max | |q|-1 |: k=0 {n0:.3g}, k=10 {n10:.3g}; max attitude error: k=0 {_att(k0):.3g} rad, "
                        f"k=10 {_att(k10):.3g} rad" if n0 is not None and n10 is not None else "norm errors unavailable",
            "evidence_data": {"k0": {"norm": n0, "attitude": _att(k0)}, "k10": {"norm": n10, "attitude": _att(k10)}},
        }
    return None

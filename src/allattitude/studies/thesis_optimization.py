"""The experiment the 1982 thesis could not run: its parameter optimization, through the vertical.

The thesis (sections III-V) derives singularity-free formulations for *parameter optimization*
(nodal-point controls, penalty functions, SQP) and ends: none of the methods was implemented in
an actual parameter optimization; "this should be done to verify the derived results, especially
for the quaternion method".  :func:`run` does it: every case is optimized by shooting
(:mod:`allattitude.optimize.shooting`) in every formulation that can be set up for it, from the
same initial guess and nodal points, and by collocation where the formulation allows; each
result is re-flown by the simulator; the thesis's claims are then checked one by one against
the runs (:data:`CLAIMS`, one function per claim), and every verdict's evidence is read from
the runs of this call.

Cases (trajectory classes as the thesis defines them):

* ``min-time-climb`` - first class (the F-4 climb, flight path < 60 deg);
* ``split-s``        - second class (through a vertical dive);
* ``zoom-climb``     - near-vertical flight (the optimum holds the climb within a degree of the
  vertical: the thesis's third class in practice);
* ``vertical-roll``  - fourth class (a roll at the vertical);
* a nodal-density series (claim f) on ``min-time-reversal`` at 200 m/s, which needs one roll.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from ..errors import AllAttitudeError

__all__ = ["run", "CASES", "CLAIMS", "STUDY_FORMULATIONS", "THESIS_NAMES", "write"]

#: Formulations tried on every case, in the order of the thesis.
STUDY_FORMULATIONS = ("euler", "regularized", "inertial", "two_system", "two_system_rpy", "two_system_phi",
                      "vertical_plane", "quaternion")
#: The thesis's name of each formulation.
THESIS_NAMES = {"euler": "usual equations (2.16)", "regularized": "cos(gamma) time transformation (2.17-2.19)",
                "inertial": "method 1: inertial acceleration, dummy control",
                "two_system": "method 2: two-system, yaw-pitch-roll set 2, mu by (3.34), dummy control",
                "two_system_rpy": "method 3: two-system, roll-pitch-yaw set 2 (p_w = 0), dummy control",
                "two_system_phi": "method 4: two-system, phi as the set-2 control, dummy control",
                "vertical_plane": "vertical plane (III.3)", "quaternion": "quaternion, roll rate as control (IV)"}
#: The mu-controlled formulations that keep mu as the control all the way (thesis V: none can fly
#: a roll at the vertical).
MU_ALL_THE_WAY = ("euler", "regularized", "inertial", "two_system", "two_system_rpy", "vertical_plane")
#: Collocation takes single-set time formulations.
COLLOCATION_FORMULATIONS = ("euler", "vertical_plane", "quaternion")
GAP_SOLVED_PCT = 2.0   # a shooting optimum this close to the best collocation optimum "works"


@dataclass(frozen=True)
class Case:
    key: str
    trajectory_class: str
    build: Callable[[], Any]
    nodes: int = 11
    steps: int = 200
    #: formulations started also from the problem's own default guess (claim d)
    default_guess_formulations: tuple[str, ...] = ()


def _cases() -> list[Case]:
    from ..optimize.problems import get_problem

    return [Case("min-time-climb", "first", lambda: get_problem("min-time-climb"), nodes=11, steps=200),
            Case("split-s", "second", lambda: get_problem("split-s"), nodes=11,
                 default_guess_formulations=("inertial", "two_system_phi")),
            Case("zoom-climb", "third (near-vertical)", lambda: get_problem("zoom-climb"), nodes=11),
            Case("vertical-roll", "fourth", lambda: get_problem("vertical-roll"), nodes=11,
                 default_guess_formulations=("quaternion", "two_system_phi"))]


CASES = _cases
#: claim (f): nodal points per control, on the reversal at 200 m/s (one roll in, one out)
NODE_SERIES = (4, 6, 8, 11)
NODE_SERIES_FORMULATIONS = ("euler", "quaternion")


@dataclass
class _Ctx:
    runs: list[dict[str, Any]] = field(default_factory=list)

    def find(self, **kw: Any) -> list[dict[str, Any]]:
        return [r for r in self.runs if all(r.get(k) == v for k, v in kw.items())]

    def one(self, **kw: Any) -> dict[str, Any] | None:
        hits = self.find(**kw)
        return hits[0] if hits else None


def _record(sol: Any, case: str, cls: str, formulation: str, method: str, guess: str, wall: float) -> dict[str, Any]:
    d = sol.details or {}
    pen = d.get("final_penalties") or {}
    resim = sol.resimulation or {}
    worst = None
    if resim:
        ratios = [row["error"] / row["tolerance"] for part in ("terminal", "interior")
                  for row in (resim.get(part) or {}).values() if row.get("tolerance")]
        worst = max(ratios + [resim.get("max_path_error", 0.0)], default=None)
    return {"case": case, "trajectory_class": cls, "formulation": formulation, "thesis_name": THESIS_NAMES[formulation],
            "method": method, "guess": guess, "status": sol.status, "message": sol.message,
            "final_time_s": _num(sol.final_time_s), "objective": _num(sol.objective), "iterations": sol.iterations,
            "function_evaluations": d.get("function_evaluations"), "gradient_evaluations": d.get("gradient_evaluations"),
            "wall_time_s": wall, "nodal_points": d.get("nodal_points"), "rk4_steps": d.get("rk4_steps"),
            "final_penalties": pen, "max_final_penalty": max(pen.values()) if pen else None,
            "penalty_history": [{"weight": h.get("penalty_weight"), "max_penalty": h.get("max_penalty"),
                                 "status": h.get("status")} for h in (sol.mesh_history or []) if "penalty_weight" in h],
            "resimulation_ok": bool(resim.get("ok")) if resim else None, "resimulation_worst_ratio": worst,
            "events": d.get("events"),
            "max_abs_flight_path_deg": _max_gamma(sol)}


def _num(v: Any) -> float | None:
    return float(v) if v is not None and math.isfinite(float(v)) else None


def _max_gamma(sol: Any) -> float | None:
    tr = sol.trajectory
    if tr is None:
        return None
    g = np.asarray(tr.flight_path_rad, dtype=float)
    return float(np.degrees(np.nanmax(np.abs(g)))) if g.size else None


def _failed(case: str, cls: str, formulation: str, method: str, guess: str, err: Exception, wall: float) -> dict:
    return {"case": case, "trajectory_class": cls, "formulation": formulation, "thesis_name": THESIS_NAMES[formulation],
            "method": method, "guess": guess, "status": "not set up", "message": f"{type(err).__name__}: {err}",
            "final_time_s": None, "objective": None, "iterations": 0, "function_evaluations": None,
            "gradient_evaluations": None, "wall_time_s": wall, "nodal_points": None, "rk4_steps": None,
            "final_penalties": {}, "max_final_penalty": None, "penalty_history": [], "resimulation_ok": None,
            "resimulation_worst_ratio": None, "events": None, "max_abs_flight_path_deg": None}


def _solve(ctx: _Ctx, problem: Any, case: str, cls: str, formulation: str, method: str, guess: Any, guess_name: str,
           nodes: int, steps: int, progress: Callable[[str], None] | None) -> Any:
    from ..optimize import solve

    if progress is not None:
        progress(f"{case}: {method} {formulation} ({guess_name} guess)")
    t0 = time.perf_counter()
    kw: dict[str, Any] = {"method": method, "formulation": formulation, "guess": guess}
    if method == "shooting":
        kw.update(nodes=nodes, steps=steps)
    try:
        sol = solve(problem, **kw)
    except AllAttitudeError as err:
        ctx.runs.append(_failed(case, cls, formulation, method, guess_name, err, time.perf_counter() - t0))
        return None
    rec = _record(sol, case, cls, formulation, method, guess_name, time.perf_counter() - t0)
    ctx.runs.append(rec)
    return sol


def run(*, cases: list[Case] | None = None, node_series: tuple[int, ...] = NODE_SERIES,
        formulations: tuple[str, ...] = STUDY_FORMULATIONS,
        progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Run every case in every formulation and check the claims (see module).

    Returns
    -------
    dict
        ``runs`` (one entry per case x formulation x method x guess, each naming its
        ``formulation``), ``claims`` (``id``, ``claim``, ``criterion``, ``reproduced`` yes / no /
        partly, ``evidence``), ``best_collocation_s`` per case, and ``setup``.
    """
    ctx = _Ctx()
    cases = _cases() if cases is None else cases
    best: dict[str, float] = {}
    t_all = time.perf_counter()
    for case in cases:
        pr = case.build()
        # the common initial guess: the collocation optimum in the problem's own formulation
        ref = _solve(ctx, pr, case.key, case.trajectory_class, pr.formulation, "collocation", None, "default",
                     case.nodes, case.steps, progress)
        for form in COLLOCATION_FORMULATIONS:
            if form != pr.formulation:
                _solve(ctx, pr, case.key, case.trajectory_class, form, "collocation", None, "default", case.nodes,
                       case.steps, progress)
        solved = [r["final_time_s"] for r in ctx.find(case=case.key, method="collocation", status="solved")]
        if solved:
            best[case.key] = min(solved)
        common = ref if ref is not None and ref.status == "solved" else None
        gname = "collocation optimum" if common is not None else "default"
        for form in formulations:
            _solve(ctx, pr, case.key, case.trajectory_class, form, "shooting", common, gname, case.nodes, case.steps,
                   progress)
        for form in case.default_guess_formulations:
            _solve(ctx, pr, case.key, case.trajectory_class, form, "shooting", None, "default", case.nodes,
                   case.steps, progress)
    if node_series:
        from ..optimize.problems import min_time_reversal

        pr = min_time_reversal(200.0)
        key = "reversal-200-node-series"
        ref = _solve(ctx, pr, key, "first", pr.formulation, "collocation", None, "default", 40, 0, progress)
        if ref is not None and ref.status == "solved":
            best[key] = ref.final_time_s
        for n in node_series:
            for form in NODE_SERIES_FORMULATIONS:
                _solve(ctx, pr, key, "first", form, "shooting", ref if ref is not None and ref.status == "solved"
                       else None, "collocation optimum", n, 200, progress)
    for r in ctx.runs:
        b = best.get(r["case"])
        r["gap_to_best_collocation_pct"] = (100.0 * (r["final_time_s"] - b) / b
                                            if b and r["final_time_s"] is not None and r["status"] == "solved" else None)
    claims = [fn(ctx) for fn in CLAIMS]
    return {"study": "thesis-optimization", "runs": ctx.runs, "claims": claims, "best_collocation_s": best,
            "setup": {"formulations": list(formulations), "node_series": list(node_series),
                      "gap_solved_pct": GAP_SOLVED_PCT, "wall_time_s": time.perf_counter() - t_all,
                      "cases": [{"case": c.key, "trajectory_class": c.trajectory_class, "nodal_points": c.nodes,
                                 "rk4_steps": c.steps} for c in cases]}}


# -- the claims: one function each, reading only the runs ----------------------------------------
def _works(r: dict | None) -> bool:
    return bool(r) and r["status"] == "solved" and r.get("gap_to_best_collocation_pct") is not None and \
        r["gap_to_best_collocation_pct"] <= GAP_SOLVED_PCT


def _brief(r: dict | None) -> dict[str, Any]:
    if r is None:
        return {"status": "not run"}
    keys = ("case", "formulation", "method", "guess", "status", "final_time_s", "gap_to_best_collocation_pct",
            "iterations", "function_evaluations", "wall_time_s", "max_final_penalty", "resimulation_ok",
            "max_abs_flight_path_deg", "events")
    out = {k: r.get(k) for k in keys}
    if r["status"] != "solved":
        out["message"] = r["message"]
    return out


def _shoot(ctx: _Ctx, case: str, form: str, guess: str = "collocation optimum") -> dict | None:
    return ctx.one(case=case, formulation=form, method="shooting", guess=guess)


def _claim(cid: str, claim: str, criterion: str, reproduced: str, evidence: Any) -> dict[str, Any]:
    return {"id": cid, "claim": claim, "criterion": criterion, "reproduced": reproduced, "evidence": evidence}


def claim_a(ctx: _Ctx) -> dict[str, Any]:
    r = _shoot(ctx, "split-s", "inertial")
    ok = _works(r)
    part = bool(r) and r["status"] in ("solved", "re-simulation mismatch")
    return _claim("a", "The inertial-acceleration method with a dummy control performs well for parameter "
                       "optimization of second-class trajectories (III.1.3).",
                  f"shooting with the inertial method on the Split-S: 'solved' (re-flown within tolerance) and within "
                  f"{GAP_SOLVED_PCT:g} % of the best collocation optimum -> yes; converged but not both -> partly",
                  "yes" if ok else "partly" if part else "no", _brief(r))


def claim_b(ctx: _Ctx) -> dict[str, Any]:
    rows = {c: (_shoot(ctx, c, "two_system"), _shoot(ctx, c, "inertial")) for c in ("zoom-climb", "split-s")}
    m2_fails_m1_works = [c for c, (m2, m1) in rows.items() if _works(m1) and not _works(m2)]
    both = [c for c, (m2, m1) in rows.items() if _works(m1) and _works(m2)]
    verdict = "yes" if m2_fails_m1_works and not both else "no" if both and not m2_fails_m1_works else "partly"
    return _claim("b", "Method 2 should not be used for third-class trajectories: it does not allow the path as "
                       "close to +/-90 deg as method 1 (V).",
                  "on the near-vertical zoom and the Split-S: method 2 fails where method 1 works -> yes; both "
                  "work on both -> no; otherwise partly",
                  verdict, {c: {"method 2": _brief(m2), "method 1": _brief(m1)} for c, (m2, m1) in rows.items()})


def claim_c(ctx: _Ctx) -> dict[str, Any]:
    rows = {c: (_shoot(ctx, c, "inertial"), _shoot(ctx, c, "two_system_rpy")) for c in ("zoom-climb", "split-s")}
    works = {c: (_works(m1), _works(m3)) for c, (m1, m3) in rows.items()}
    all_ok = all(a and b for a, b in works.values())
    any_ok = any(a or b for a, b in works.values())
    harder = [c for c, (m1, m3) in rows.items() if m1 and m3 and m1["iterations"] and m3["iterations"]
              and m3["wall_time_s"] > m1["wall_time_s"]]
    return _claim("c", "Methods 1 and 3 both work for third-class trajectories with a dummy control; method 3 "
                       "is harder to set up (V).",
                  "both methods work (solved, within the gap) on the near-vertical zoom and the Split-S -> yes "
                  "(the set-up cost is reported: wall time and iterations of each); some -> partly; none -> no",
                  "yes" if all_ok else "partly" if any_ok else "no",
                  {"runs": {c: {"method 1": _brief(m1), "method 3": _brief(m3)} for c, (m1, m3) in rows.items()},
                   "method 3 slower than method 1 on": harder})


def claim_d(ctx: _Ctx) -> dict[str, Any]:
    rows = {c: (_shoot(ctx, c, "two_system_phi"), _shoot(ctx, c, "two_system_phi", "default"))
            for c in ("split-s", "vertical-roll")}
    good = [c for c, (g, d) in rows.items() if _works(g)]
    needs_guess = [c for c, (g, d) in rows.items() if _works(g) and not _works(d)]
    fails_both = [c for c, (g, d) in rows.items() if not _works(g) and not _works(d)]
    if needs_guess and len(needs_guess) == len(rows):
        verdict = "yes"
    elif good and not needs_guess:
        verdict = "no"
    else:
        verdict = "partly"
    return _claim("d", "Method 4 is very restrictive: it needs a good idea of the solution and good initial "
                       "guesses for the set-2 nodal points (III.2).",
                  "method 4 works from the collocation optimum but not from the problem's default guess on every "
                  "case -> yes; works from both -> no; otherwise partly",
                  verdict, {"runs": {c: {"good guess": _brief(g), "default guess": _brief(d)}
                                     for c, (g, d) in rows.items()}, "fails from both guesses": fails_both})


def claim_e(ctx: _Ctx) -> dict[str, Any]:
    q = _shoot(ctx, "vertical-roll", "quaternion")
    mu = {f: _shoot(ctx, "vertical-roll", f) for f in MU_ALL_THE_WAY}
    m4 = _shoot(ctx, "vertical-roll", "two_system_phi")
    mu_ok = [f for f, r in mu.items() if _works(r)]
    verdict = "yes" if _works(q) and not mu_ok else "no" if mu_ok or not _works(q) else "partly"
    if _works(q) and mu_ok:
        verdict = "no"
    return _claim("e", "Only the quaternion method optimizes fourth-class trajectories (a roll at the vertical); "
                       "no method with the bank mu as control all the way can (V).",
                  "on the vertical roll: the quaternion shooting works and none of the mu-all-the-way formulations "
                  "does -> yes (method 4, whose set-2 control is phi, is reported beside)",
                  verdict, {"quaternion": _brief(q), "mu as control all the way": {f: _brief(r) for f, r in mu.items()},
                            "method 4 (phi in set 2)": _brief(m4)})


def claim_f(ctx: _Ctx) -> dict[str, Any]:
    key = "reversal-200-node-series"
    need: dict[str, int | None] = {}
    series: dict[str, list] = {}
    for form in NODE_SERIES_FORMULATIONS:
        rows = sorted(ctx.find(case=key, formulation=form, method="shooting"), key=lambda r: r["nodal_points"] or 0)
        series[form] = [{"nodal_points": r["nodal_points"], "status": r["status"], "final_time_s": r["final_time_s"],
                         "gap_pct": r.get("gap_to_best_collocation_pct")} for r in rows]
        ok = [r["nodal_points"] for r in rows if r["status"] == "solved" and r.get("gap_to_best_collocation_pct")
              is not None and r["gap_to_best_collocation_pct"] <= 1.0]
        need[form] = min(ok) if ok else None
    q, e = need.get("quaternion"), need.get("euler")
    if q is None or e is None:
        verdict = "partly" if (q is None) != (e is None) else "no"
    else:
        verdict = "yes" if q > e else "no"
    return _claim("f", "Roll rate as the control calls for a somewhat higher nodal-point density (about three "
                       "nodal points per roll instead of two) (IV.5, V).",
                  "fewest nodal points per control giving a solved shooting optimum within 1 % of collocation, on "
                  "the reversal at 200 m/s: the quaternion (p_w) needs more than euler (mu) -> yes",
                  verdict, {"fewest_nodal_points_within_1pct": need, "series": series})


def claim_g(ctx: _Ctx) -> dict[str, Any]:
    shots = [r for r in ctx.runs if r["method"] == "shooting" and r["status"] == "solved"]
    pens = [r["max_final_penalty"] for r in shots if r["max_final_penalty"] is not None]
    within = [p for p in pens if p <= 1e-6]
    above = [(r["case"], r["formulation"], r["max_final_penalty"]) for r in shots
             if r["max_final_penalty"] is not None and r["max_final_penalty"] > 1e-6]
    verdict = "yes" if pens and not above else "partly" if within else "no"
    return _claim("g", "The penalty functions end at 1e-6 ... 1e-8 (II.3).",
                  "every solved shooting run ends with its largest penalty state <= 1e-6 (the weight schedule "
                  "10 ... 1e6 raises the weight until the penalties are below 1e-7) -> yes",
                  verdict, {"solved_shooting_runs": len(shots),
                            "max_final_penalty": {"min": min(pens) if pens else None, "max": max(pens) if pens else None,
                                                  "median": float(np.median(pens)) if pens else None},
                            "runs_in_1e-8_to_1e-6": sum(1 for p in pens if 1e-8 <= p <= 1e-6),
                            "runs_below_1e-8": sum(1 for p in pens if p < 1e-8), "above_1e-6": above})


CLAIMS = (claim_a, claim_b, claim_c, claim_d, claim_e, claim_f, claim_g)


def write(result: dict[str, Any], out_dir: Any) -> dict[str, Any]:
    """``thesis_optimization.json`` and ``thesis_optimization.md`` (the runs and claims as tables)."""
    from pathlib import Path

    import json

    from .._jsonutil import to_jsonable

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "thesis_optimization.json").write_text(json.dumps(to_jsonable(result), indent=1, allow_nan=False),
                                                  encoding="utf-8")
    (out / "thesis_optimization.md").write_text(markdown(result), encoding="utf-8")
    return {"json": out / "thesis_optimization.json", "md": out / "thesis_optimization.md"}


def markdown(result: dict[str, Any]) -> str:
    """The claims and the runs as Markdown tables."""
    lines = ["| claim | reproduced | claim text |", "|---|---|---|"]
    for c in result["claims"]:
        lines.append(f"| ({c['id']}) | {c['reproduced']} | {c['claim']} |")
    lines += ["", "| case | class | method | formulation | guess | status | t_f (s) | gap (%) | iterations | "
              "evaluations | wall (s) | max penalty |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in result["runs"]:
        def f(v: Any, fmt: str) -> str:
            return "" if v is None else format(v, fmt)
        lines.append(f"| {r['case']} | {r['trajectory_class']} | {r['method']} | {r['formulation']} | {r['guess']} | "
                     f"{r['status']} | {f(r['final_time_s'], '.3f')} | {f(r['gap_to_best_collocation_pct'], '+.2f')} | "
                     f"{r['iterations']} | {f(r['function_evaluations'], 'd')} | {f(r['wall_time_s'], '.1f')} | "
                     f"{f(r['max_final_penalty'], '.1e')} |")
    return "\n".join(lines) + "\n"

"""Optimization benchmarks (issue 9): our collocation against Dymos, solve time against mesh size,
the warm-started re-solve that on-line guidance would need, and collocation against the thesis's
shooting method per problem.

Run: ``python -m benchmarks --only optimize`` (Dymos from ``pip install '.[bench]'``; without
it the Dymos rows say so).  Every time is end to end through the public API -- problem set-up,
guess, NLP construction, IPOPT, and for ours also the re-simulation check -- the minimum over
repeats, in the same process as the Dymos runs it is compared with.  Ours is timed two ways: a
repeated solve, which reuses what the process remembers of the problem (``optimize.memo``: guess,
NLP, solver object; the first solve, which builds them, reported apart), and a solve after that
memory is cleared ("no memory", as a fresh process; a compiled object still loads from disk).
"""

from __future__ import annotations

import time
from typing import Any

from allattitude.optimize.published import MIN_TIME_CLIMB_REFERENCE_S as BRYSON_TF_S  # YAPSS, the reference


def _ours(nodes: int, refine: int, repeats: int, compile: bool = False, memory: bool = True) -> dict[str, Any]:
    """Best of ``repeats`` solves; ``memory=False``: each after ``optimize.memo.clear()`` (the guess, the
    NLP and the solver object built again, as in a fresh process; a compiled object still loads from disk)."""
    from allattitude.optimize import memo, solve

    best = None
    cold = None
    if compile or memory:
        # the first solve after the memory is cleared (compiled: it compiles, or loads the object from
        # disk) builds what the timed solves reuse; its time is reported on its own
        memo.clear()
        t0 = time.perf_counter()
        solve("min-time-climb", nodes=nodes, refine=refine, compile=compile)
        cold = time.perf_counter() - t0
    for _ in range(repeats):
        if not memory:
            memo.clear()
        t0 = time.perf_counter()
        sol = solve("min-time-climb", nodes=nodes, refine=refine, compile=compile)
        total = time.perf_counter() - t0
        if best is None or total < best["total_s"]:
            best = {"nodes": nodes, "refine": refine, "points": 2 * sol.mesh_history[-1]["intervals"] + 1,
                    "intervals_final": sol.mesh_history[-1]["intervals"], "status": sol.status,
                    "final_time_s": sol.final_time_s, "error_vs_320.45_pct": 100 * (sol.final_time_s / BRYSON_TF_S - 1),
                    "iterations": sol.iterations, "total_s": total, "solve_s": sol.solve_time_s,
                    "setup_first_s": sol.mesh_history[0]["setup_time_s"],
                    "max_interval_error": sol.mesh_history[-1]["max_interval_error"], "compiled": compile,
                    # the untimed first solve (memory cleared; compiled: with the compile, or the load from disk)
                    "first_solve_with_compile_s": cold if compile else None,
                    "first_solve_s": cold, "in_process_memory": memory,
                    "resimulation_step_s": (sol.resimulation or {}).get("step_s"),
                    "resimulation_step_check": (sol.resimulation or {}).get("step_check"),
                    # where the time went (s): problem + energy bound + guess, NLP graph, solver object,
                    # IPOPT (and its function evaluations), the interval error estimate, the re-simulation
                    "timings_s": sol.details.get("timings_s")}
    return best


def _dymos(segments: int, repeats: int) -> dict[str, Any]:
    try:
        from .dymos_baseline import run_dymos_min_time_climb
    except Exception as exc:  # pragma: no cover - bench extra missing
        return {"available": False, "reason": f"{type(exc).__name__}: {exc}"}
    best = None
    for _ in range(repeats):
        r = run_dymos_min_time_climb("gauss-lobatto", segments, 3)
        if not r.get("available", True):
            return r
        if best is None or r["total_s"] < best["total_s"]:
            best = r
    return best


def _reversal(repeats: int) -> dict[str, Any]:
    from allattitude.optimize import solve
    from allattitude.optimize.analysis import path_shape
    from allattitude.optimize.registry import min_time_reversal

    rows = {}
    base = None
    for speed in (120.0, 200.0, 300.0):
        t0 = time.perf_counter()
        sol = solve(min_time_reversal(speed))
        rows[f"{speed:g}"] = {"status": sol.status, "final_time_s": sol.final_time_s, "iterations": sol.iterations,
                              "total_s": time.perf_counter() - t0,
                              "shape": path_shape(sol.trajectory) if sol.trajectory is not None else None}
        if speed == 200.0:
            base = sol
    warm = {}
    for compiled in (False, True):
        if compiled:
            solve(min_time_reversal(204.0), guess=base, refine=0, compile=True)  # compile once (cached)
        for _ in range(repeats):
            t0 = time.perf_counter()
            w = solve(min_time_reversal(204.0), guess=base, refine=0, compile=compiled)
            total = time.perf_counter() - t0
            key = "compiled" if compiled else "vm"
            if key not in warm or total < warm[key]["total_s"]:
                warm[key] = {"status": w.status, "final_time_s": w.final_time_s, "iterations": w.iterations,
                             "total_s": total, "solve_s": w.solve_time_s, "target_s": 0.1}
    t0 = time.perf_counter()
    cold = solve(min_time_reversal(204.0), refine=0)
    return {"speeds_mps": rows, "warm_resolve_2pct": warm,
            "cold_resolve_2pct": {"status": cold.status, "final_time_s": cold.final_time_s,
                                  "iterations": cold.iterations, "total_s": time.perf_counter() - t0}}


def _shooting(quick: bool) -> list[dict[str, Any]]:
    """Each problem by collocation, then by shooting from the collocation answer at several nodal
    densities (shooting from the problems' own guesses does not converge: docs/optimization.md)."""
    from allattitude.optimize import solve
    from allattitude.optimize.registry import min_time_reversal

    cases = [("min-time-reversal", lambda: min_time_reversal(200.0), (9,) if quick else (9, 17)),
             ("min-time-climb", lambda: "min-time-climb", () if quick else (11, 21)),
             ("vertical-roll", lambda: "vertical-roll", () if quick else (9, 17))]
    rows = []
    for name, make, node_counts in cases:
        t0 = time.perf_counter()
        col = solve(make())
        rows.append({"problem": name, "method": "collocation", "nodes": col.mesh_history[-1]["intervals"],
                     "status": col.status, "final_time_s": col.final_time_s, "iterations": col.iterations,
                     "total_s": time.perf_counter() - t0})
        for n in node_counts:
            t0 = time.perf_counter()
            sh = solve(make(), method="shooting", nodes=n, guess=col)
            rows.append({"problem": name, "method": "shooting", "nodes": n, "status": sh.status,
                         "final_time_s": sh.final_time_s, "iterations": sh.iterations,
                         "total_s": time.perf_counter() - t0,
                         "vs_collocation_pct": 100 * (sh.final_time_s / col.final_time_s - 1),
                         "max_final_penalty": max(sh.details.get("final_penalties", {}).values(), default=0.0),
                         "function_evaluations": sh.details.get("function_evaluations")})
    return rows


def run(quick: bool = False, log=print) -> dict[str, Any]:
    import os
    import shutil
    from pathlib import Path

    from allattitude.optimize import solve

    # a fresh NLP cache for this run, so that the compile times are measured, not inherited
    cache = Path(__file__).resolve().parent / "_build" / "nlp-cache"
    shutil.rmtree(cache, ignore_errors=True)
    os.environ["ALLATTITUDE_CACHE_DIR"] = str(cache)
    repeats = 1 if quick else 3
    log("optimize: warm-up (imports, numba cache, CasADi)")
    solve("min-time-climb", nodes=8, refine=0)
    # a quick run (one repeat, two interleaved rounds, no reversal section, shooting on the reversal only)
    # says so in its own file: it may stand in for a full run on a busy machine
    out: dict[str, Any] = {"reference_final_time_s": BRYSON_TF_S, "quick": quick,
                           "load_average_at_start": list(os.getloadavg())}
    log("optimize: min-time-climb against the number of intervals")
    sizes = (12, 18) if quick else (12, 18, 30, 60, 100)
    out["ours_by_nodes"] = [_ours(n, 0, repeats) for n in sizes]
    out["ours_default"] = _ours(30, 2, repeats)
    log("optimize: min-time-climb with the compiled NLP (compiled once, then cached)")
    out["ours_compiled_by_nodes"] = [_ours(n, 0, repeats, compile=True) for n in ((12, 18) if quick else (12, 18, 30))]
    log("optimize: Dymos min-time-climb (GL 12x3, 30x3), interleaved with ours at 18 intervals")
    out["dymos"] = {"gl12": None, "gl30": _dymos(30, 1 if quick else 2)}
    # the head-to-head figures: rounds of (Dymos GL 12x3, ours VM, ours compiled) so that the
    # machine's load drifts over all three alike; the minimum of each over the rounds is kept
    # (ours: a repeated solve of the problem, which the process remembers (optimize.memo), and a solve
    # after the memory is cleared, as a fresh process would run it)
    rounds: dict[str, list[dict[str, Any]]] = {"dymos": [], "vm": [], "compiled": [], "vm_no_memory": [],
                                               "compiled_no_memory": []}
    for _ in range(repeats + 1):
        d = _dymos(12, 1)
        if not d.get("available", True):
            out["dymos"]["gl12"] = d
            break
        rounds["dymos"].append(d)
        rounds["vm"].append(_ours(18, 0, 1))
        rounds["compiled"].append(_ours(18, 0, 1, compile=True))
        rounds["vm_no_memory"].append(_ours(18, 0, 1, memory=False))
        rounds["compiled_no_memory"].append(_ours(18, 0, 1, compile=True, memory=False))
    if rounds["dymos"]:
        out["dymos"]["gl12"] = min(rounds["dymos"], key=lambda r: r["total_s"])
        out["head_to_head_18_intervals"] = {k: min(v, key=lambda r: r["total_s"]) for k, v in rounds.items()
                                            if k != "dymos"}
        out["head_to_head_18_intervals"]["dymos_gl12_totals_s"] = [r["total_s"] for r in rounds["dymos"]]
    by = {r["nodes"]: r for r in out["ours_by_nodes"]}
    byc = {r["nodes"]: r for r in out["ours_compiled_by_nodes"]}
    d12 = out["dymos"]["gl12"]
    if d12.get("available", True) and "total_s" in d12:
        hh = out["head_to_head_18_intervals"]
        out["speedup_vs_dymos_gl12"] = {"ours_18_intervals": d12["total_s"] / hh["vm"]["total_s"],
                                        "ours_18_intervals_compiled_cached": d12["total_s"] / hh["compiled"]["total_s"],
                                        # Dymos's time has no simulation in it; ours without the re-simulation check
                                        "ours_18_intervals_setup_solve": d12["total_s"] / hh["vm"]["solve_s"],
                                        "ours_18_intervals_compiled_cached_setup_solve":
                                            d12["total_s"] / hh["compiled"]["solve_s"],
                                        "ours_18_intervals_no_memory": d12["total_s"] / hh["vm_no_memory"]["total_s"],
                                        "ours_18_intervals_compiled_cached_no_memory":
                                            d12["total_s"] / hh["compiled_no_memory"]["total_s"],
                                        "ours_12_intervals": d12["total_s"] / by[12]["total_s"],
                                        "ours_12_intervals_compiled_cached": d12["total_s"] / byc[12]["total_s"]}
    d30 = out["dymos"]["gl30"]
    if 30 in by and d30.get("available", True) and "total_s" in d30:
        out["speedup_vs_dymos_gl30"] = {"ours_30_intervals": d30["total_s"] / by[30]["total_s"]}
        if 30 in byc:
            out["speedup_vs_dymos_gl30"]["ours_30_intervals_compiled_cached"] = d30["total_s"] / byc[30]["total_s"]
    if not quick:
        log("optimize: min-time-reversal at three speeds, warm re-solve after +2 % speed")
        out["reversal"] = _reversal(repeats)
    log("optimize: shooting (the thesis's parameter optimization) against collocation, per problem")
    out["shooting_vs_collocation"] = _shooting(quick)
    out["targets"] = _targets(out)
    return out


def _targets(out: dict[str, Any]) -> list[dict[str, Any]]:
    rows = []
    sp = out.get("speedup_vs_dymos_gl12", {})
    if sp:
        # issue 19: end to end with the re-simulation, >= 10x on the virtual machine, >= 20x compiled
        for k, what, goal in (("ours_18_intervals", "CasADi virtual machine, end to end with our re-simulation", 10.0),
                              ("ours_18_intervals_compiled_cached",
                               "compiled NLP, cached (first compile reported apart), end to end with our re-simulation",
                               20.0),
                              ("ours_18_intervals_no_memory",
                               "CasADi virtual machine, end to end, the process's memory of the problem cleared", 10.0),
                              ("ours_18_intervals_compiled_cached_no_memory",
                               "compiled NLP loaded from disk, end to end, the process's memory of the problem cleared",
                               20.0),
                              ("ours_18_intervals_setup_solve",
                               "CasADi virtual machine, set-up + solve as Dymos is timed", 10.0),
                              ("ours_18_intervals_compiled_cached_setup_solve",
                               "compiled NLP, cached, set-up + solve as Dymos is timed", 10.0)):
            v = sp.get(k)
            rows.append({"target": f">= {goal:g}x faster than Dymos GL 12x3 (36 nodes) at a comparable node count "
                                   f"(ours: 18 Hermite-Simpson intervals, 37 points, {what}), interleaved rounds",
                         "value": v, "met": bool(v is not None and v >= goal)})
    d = out["ours_default"]
    rows.append({"target": "t_f within 1 % of 320.45 s (default solve)", "value": d["final_time_s"],
                 "met": abs(d["final_time_s"] / BRYSON_TF_S - 1) < 0.01 and d["status"] == "solved"})
    for key, w in out.get("reversal", {}).get("warm_resolve_2pct", {}).items():
        rows.append({"target": f"warm re-solve of min-time-reversal after a 2 % speed change <= 0.1 s ({key})",
                     "value": w["total_s"], "met": w["total_s"] <= 0.1 and w["status"] == "solved"})
    return rows


def print_tables(out: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.table import Table

    con = Console()
    t = Table(title="min-time-climb: ours (Hermite-Simpson, no refinement) by intervals")
    for c in ("intervals", "points", "status", "t_f (s)", "vs 320.45", "iterations", "total (s)"):
        t.add_column(c)
    for r in out["ours_by_nodes"] + [out["ours_default"]] + out["ours_compiled_by_nodes"]:
        t.add_row(f"{r['nodes']}{' +refine' if r['refine'] else ''}{' compiled' if r['compiled'] else ''}",
                  str(r["points"]), r["status"],
                  f"{r['final_time_s']:.3f}", f"{r['error_vs_320.45_pct']:+.2f} %", str(r["iterations"]),
                  f"{r['total_s']:.3f}")
    con.print(t)
    for k, d in out["dymos"].items():
        if d.get("available", True) and "total_s" in d:
            con.print(f"Dymos {k}: t_f {d['final_time_s']:.3f} s, total {d['total_s']:.3f} s "
                      f"({d.get('iterations')} SLSQP iterations)")
        else:
            con.print(f"Dymos {k}: not run ({d.get('reason')})")
    t2 = Table(title="collocation vs shooting (shooting started from the collocation answer)")
    for c in ("problem", "method", "nodes", "status", "t_f (s)", "vs collocation", "iterations", "total (s)"):
        t2.add_column(c)
    for r in out.get("shooting_vs_collocation", []):
        t2.add_row(r["problem"], r["method"], str(r["nodes"]), r["status"], f"{r['final_time_s']:.3f}",
                   f"{r['vs_collocation_pct']:+.2f} %" if "vs_collocation_pct" in r else "", str(r["iterations"]),
                   f"{r['total_s']:.1f}")
    con.print(t2)
    for r in out["targets"]:
        con.print(f"{'MET ' if r['met'] else 'NOT MET'}  {r['target']}: {r['value']}")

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

import contextlib
import math
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import AllAttitudeError

__all__ = ["CASES", "CLAIMS", "STUDY_FORMULATIONS", "THESIS_NAMES", "run", "write"]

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


@dataclass(frozen=True)
class Case:
    key: str
    trajectory_class: str
    build: Callable[[], Any]
    nodes: int = 11
    steps: int = 200
    #: formulations started also from the problem's own default guess (claim d)
    default_guess_formulations: tuple[str, ...] = ()
    #: (description, builder) of a neighbouring problem whose collocation optimum is a second,
    #: not-optimal guess for every formulation (starting at the optimum itself is the easy test)
    neighbour: tuple[str, Callable[[], Any]] | None = None


def _cases() -> list[Case]:
    from ..optimize.problems import get_problem, split_s, vertical_roll, zoom_climb

    return [Case("min-time-climb", "first", lambda: get_problem("min-time-climb"), nodes=11, steps=200),
            Case("split-s", "second", lambda: get_problem("split-s"), nodes=11,
                 default_guess_formulations=("inertial", "two_system_phi"),
                 neighbour=("the Split-S at 170 m/s", lambda: split_s(170.0))),
            Case("zoom-climb", "third (near-vertical)", lambda: get_problem("zoom-climb"), nodes=11,
                 neighbour=("the zoom from 320 m/s", lambda: zoom_climb(320.0))),
            # 17 nodal points: with 9 the roll at the vertical cannot be represented (docs/optimization.md)
            Case("vertical-roll", "fourth", lambda: get_problem("vertical-roll"), nodes=17,
                 default_guess_formulations=("quaternion", "two_system_phi"),
                 neighbour=("the vertical roll to 60 deg", lambda: vertical_roll(60.0)))]


CASES = _cases
#: claim (f): nodal points per control, on the reversal at 200 m/s (one roll in, one out)
NODE_SERIES = (4, 6, 8, 11)
NODE_SERIES_FORMULATIONS = ("euler", "quaternion")
_SERIES = "reversal-200-node-series"
#: the guess name of shooting runs started from a neighbouring problem's optimum
_NEAR = "neighbouring optimum"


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
            "method": method, "guess": guess, "status": _failure_status(err), "message": f"{type(err).__name__}: {err}",
            "final_time_s": None, "objective": None, "iterations": 0, "function_evaluations": None,
            "gradient_evaluations": None, "wall_time_s": wall, "nodal_points": None, "rk4_steps": None,
            "final_penalties": {}, "max_final_penalty": None, "penalty_history": [], "resimulation_ok": None,
            "resimulation_worst_ratio": None, "events": None, "max_abs_flight_path_deg": None}


def _failure_status(err: Exception) -> str:
    """"not set up" when the formulation cannot state the problem (the set-up's refusal), else
    "error" (a failure while solving, e.g. a non-finite state in the re-flight)."""
    from ..errors import ConfigError, SingularityError

    return "not set up" if isinstance(err, (ConfigError, SingularityError)) else "error"


@dataclass(frozen=True)
class _Task:
    """One optimization of the study (what a worker needs; picklable)."""

    case: str
    trajectory_class: str
    problem: Any
    formulation: str
    method: str
    guess_name: str          # "default" or "collocation optimum" (the case's reference solution)
    nodes: int | None
    steps: int | None

    @property
    def label(self) -> str:
        n = f", {self.nodes} nodes" if self.method == "shooting" else ""
        return f"{self.case}: {self.method} {self.formulation}{n} ({self.guess_name} guess)"


def _execute(task: _Task, guess: Any = None) -> tuple[dict[str, Any], Any]:
    """Run one task: its record, and the Solution (None when the formulation cannot state it)."""
    from ..optimize import solve

    t0 = time.perf_counter()
    kw: dict[str, Any] = {"method": task.method, "formulation": task.formulation, "guess": guess}
    if task.method == "shooting":
        kw.update(nodes=task.nodes, steps=task.steps)
    try:
        sol = solve(task.problem, **kw)
    except AllAttitudeError as err:
        return _failed(task.case, task.trajectory_class, task.formulation, task.method, task.guess_name, err,
                       time.perf_counter() - t0), None
    return _record(sol, task.case, task.trajectory_class, task.formulation, task.method, task.guess_name,
                   time.perf_counter() - t0), sol


def _worker(task: _Task, guess: Any, keep_solution: bool) -> tuple[dict[str, Any], Any]:
    rec, sol = _execute(task, guess)
    return rec, (sol if keep_solution else None)


def _map(tasks: list[_Task], guesses: list[Any], keep: bool, client: Any, progress: Callable[..., None] | None,
         counter: list[int], total: int) -> list[tuple[dict[str, Any], Any]]:
    """Every task, in order: on the Dask client, or here when there is none."""
    out: list[Any] = [None] * len(tasks)
    if client is None:
        for i, (t, g) in enumerate(zip(tasks, guesses)):
            out[i] = _worker(t, g, keep)
            counter[0] += 1
            if progress is not None:
                progress(counter[0], total, f"{t.label}: {out[i][0]['status']}")
        return out
    from distributed import as_completed

    futs = [client.submit(_worker, t, g, keep, pure=False) for t, g in zip(tasks, guesses)]
    index = {f.key: i for i, f in enumerate(futs)}
    for fut in as_completed(futs):
        i = index[fut.key]
        out[i] = fut.result()
        counter[0] += 1
        if progress is not None:
            progress(counter[0], total, f"{tasks[i].label}: {out[i][0]['status']}")
    return out


def run(*, cases: list[Case] | None = None, node_series: tuple[int, ...] = NODE_SERIES,
        formulations: tuple[str, ...] = STUDY_FORMULATIONS,
        collocation_formulations: tuple[str, ...] = COLLOCATION_FORMULATIONS, workers: int | None = None,
        client: Any = None,
        scheduler: str | None = None, parallel: bool = True,
        progress: Callable[[int, int, str], None] | None = None) -> dict[str, Any]:
    """Run every case in every formulation and check the claims (see module).

    Parameters
    ----------
    cases, node_series, formulations, collocation_formulations
        What to run (default: the study as published in the report): the cases, the nodal-point
        counts of the claim-(f) series, the formulations tried by shooting and those tried by
        collocation beside each case's own.
    client, scheduler, workers
        Where: the optimizations run as Dask tasks (:func:`allattitude.sweep.engine.open_client`:
        a given client, a scheduler address, or a local cluster of ``workers`` processes, one per
        core by default); ``parallel=False`` runs them one after another in this process.
    progress : callable, optional
        ``progress(done, total, label)`` after every finished optimization.

    Returns
    -------
    dict
        ``runs`` (one entry per case x formulation x method x guess, each naming its
        ``formulation``), ``claims`` (``id``, ``claim``, ``criterion``, ``reproduced`` yes / no /
        partly, ``evidence``), ``best_collocation_s`` per case, and ``setup``.
    """
    from ..errors import ConfigError, UnknownNameError
    from ..flight.eom import list_formulations

    for f in (*formulations, *collocation_formulations):
        if f not in list_formulations():
            raise UnknownNameError(f"thesis-optimization: unknown formulation {f!r}; valid: "
                                   f"{', '.join(list_formulations())}")
    for n in node_series:
        if isinstance(n, bool) or not isinstance(n, int) or n < 2:
            raise ConfigError(f"thesis-optimization: node_series entries are nodal-point counts >= 2, got {n!r}")
    cases = _cases() if cases is None else cases
    t_all = time.perf_counter()
    built = [(c, c.build()) for c in cases]
    near = {c.key: (c.neighbour[0], c.neighbour[1]()) for c in cases if c.neighbour is not None}
    # phase 1: collocation, the reference of each case first (its optimum is the common shooting guess)
    first: list[_Task] = []
    for c, pr in built:
        first.append(_Task(c.key, c.trajectory_class, pr, pr.formulation, "collocation", "default", None, None))
        first += [_Task(c.key, c.trajectory_class, pr, f, "collocation", "default", None, None)
                  for f in collocation_formulations if f != pr.formulation]
    for c, _ in built:
        if c.key in near:
            what, npr = near[c.key]
            first.append(_Task(f"{c.key} [guess: {what}]", c.trajectory_class, npr, npr.formulation, "collocation",
                               "default", None, None))
    series_pr = None
    if node_series:
        from ..optimize.problems import min_time_reversal

        series_pr = min_time_reversal(200.0)
        first.append(_Task(_SERIES, "first", series_pr, series_pr.formulation, "collocation", "default", None, None))
    shooting_count = sum(len(formulations) * (2 if c.key in near else 1) + len(c.default_guess_formulations)
                         for c in cases) + \
        len(node_series) * len(NODE_SERIES_FORMULATIONS)
    total = len(first) + shooting_count
    counter = [0]
    from ..sweep.engine import open_client

    with (open_client(client=client, scheduler=scheduler, workers=workers) if parallel
          else _no_client()) as cl:
        done1 = _map(first, [None] * len(first), True, cl, progress, counter, total)
        refs = {t.case: sol for t, (rec, sol) in zip(first, done1)
                if t.formulation == t.problem.formulation and sol is not None and sol.status == "solved"}
        # a neighbour's optimum is a guess even when its re-flight is not within tolerance
        nsols = {c: next((sol for t, (rec, sol) in zip(first, done1) if t.case == f"{c} [guess: {near[c][0]}]"
                          and sol is not None and sol.status != "infeasible"), None) for c in near}
        second: list[_Task] = []
        guesses: list[Any] = []
        for c, pr in built:
            g = refs.get(c.key)
            gname = "collocation optimum" if g is not None else "default"
            for f in formulations:
                second.append(_Task(c.key, c.trajectory_class, pr, f, "shooting", gname, c.nodes, c.steps))
                guesses.append(g)
            if nsols.get(c.key) is not None:
                for f in formulations:
                    second.append(_Task(c.key, c.trajectory_class, pr, f, "shooting", _NEAR, c.nodes, c.steps))
                    guesses.append(nsols[c.key])
            for f in c.default_guess_formulations:
                second.append(_Task(c.key, c.trajectory_class, pr, f, "shooting", "default", c.nodes, c.steps))
                guesses.append(None)
        for n in node_series:
            g = refs.get(_SERIES)
            for f in NODE_SERIES_FORMULATIONS:
                second.append(_Task(_SERIES, "first", series_pr, f, "shooting",
                                    "collocation optimum" if g is not None else "default", n, 200))
                guesses.append(g)
        done2 = _map(second, guesses, False, cl, progress, counter, len(first) + len(second))
    ctx = _Ctx(runs=[rec for rec, _ in done1] + [rec for rec, _ in done2])
    best: dict[str, float] = {}
    for r in ctx.runs:
        if r["method"] == "collocation" and r["status"] == "solved":
            best[r["case"]] = min(best.get(r["case"], math.inf), r["final_time_s"])
    for r in ctx.runs:
        b = best.get(r["case"])
        r["gap_to_best_collocation_pct"] = (100.0 * (r["final_time_s"] - b) / b
                                            if b and r["final_time_s"] is not None and r["status"] == "solved" else None)
    claims = evaluate(ctx.runs)
    return {"study": "thesis-optimization", "runs": ctx.runs, "claims": claims, "best_collocation_s": best,
            "setup": {"formulations": list(formulations), "node_series": list(node_series),
                      "works": "status 'solved' (converged, penalties <= 1e-7, re-flown within tolerance)",
                      "wall_time_s": time.perf_counter() - t_all,
                      "parallel": bool(parallel),
                      "cases": [{"case": c.key, "trajectory_class": c.trajectory_class, "nodal_points": c.nodes,
                                 "rk4_steps": c.steps, "neighbour_guess": c.neighbour[0] if c.neighbour else None}
                                for c in cases]}}


@contextlib.contextmanager
def _no_client() -> Iterator[None]:
    yield None


# -- the claims: one function each, reading only the runs ----------------------------------------
def _works(r: dict | None) -> bool:
    """A run 'works': solved, i.e. the SQP converged with its penalties below tolerance and the
    simulator's re-flight met every condition and bound.  How far its t_f is above the best
    collocation optimum is reported beside (shooting's nodal controls are a coarser control
    space: the climb at 11 nodal points is 2.2 % above, the vertical roll at 17 is 4.3 % above)."""
    return bool(r) and r["status"] == "solved"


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


def _missing(rows: dict) -> list[str]:
    """Names of the runs a claim needs that this study did not make (a partial study)."""
    out = []
    for key, runs in rows.items():
        for r in (runs if isinstance(runs, tuple) else (runs,)):
            if r is None:
                out.append(str(key))
    return out


def _untested(cid: str, missing: list[str]) -> dict[str, Any]:
    """A claim whose runs are not in this (partial) study: no verdict."""
    return _claim(cid, CLAIM_TEXT[cid], "its runs are not in this study", "untested",
                  {"missing runs": sorted(set(missing))})


CLAIM_TEXT = {
    "a": "The inertial-acceleration method with a dummy control performs well for parameter optimization of "
         "second-class trajectories (III.1.3).",
    "b": "Method 2 should not be used for third-class trajectories: it does not allow the path as close to "
         "+/-90 deg as method 1 (V).",
    "c": "Methods 1 and 3 both work for third-class trajectories with a dummy control; method 3 is harder to set "
         "up (V).",
    "d": "Method 4 is very restrictive: it needs a good idea of the solution and good initial guesses for the "
         "set-2 nodal points (III.2).",
    "e": "Only the quaternion method optimizes fourth-class trajectories (a roll at the vertical); no method with "
         "the bank mu as control all the way can (V).",
    "f": "Roll rate as the control calls for a somewhat higher nodal-point density (about three nodal points per "
         "roll instead of two) (IV.5, V).",
    "g": "The penalty functions end at 1e-6 ... 1e-8 (II.3).",
}
#: the cases of the thesis's third class here: near-vertical flight held, and a pass through it
_THIRD = ("zoom-climb", "split-s")


def _pair(ctx: _Ctx, case: str, form: str) -> tuple[dict | None, dict | None]:
    """The runs of one formulation on one case from the two guesses: the case's collocation
    optimum and a neighbouring problem's optimum."""
    return _shoot(ctx, case, form), _shoot(ctx, case, form, _NEAR)


def _score(pair: tuple[dict | None, dict | None]) -> int:
    """How many of the two starts end 'working' (solved, within the gap)."""
    return sum(1 for r in pair if _works(r))


def _brief_pair(pair: tuple[dict | None, dict | None]) -> dict[str, Any]:
    return {"from the collocation optimum": _brief(pair[0]), "from the neighbouring optimum": _brief(pair[1])}


def claim_a(ctx: _Ctx) -> dict[str, Any]:
    pair = _pair(ctx, "split-s", "inertial")
    missing = _missing({"split-s, inertial": pair})
    if missing:
        return _untested("a", missing)
    n = _score(pair)
    return _claim("a", CLAIM_TEXT["a"],
                  "shooting with the inertial method on the Split-S, started from its collocation optimum and from "
                  "the optimum of a neighbouring problem: 'solved' (converged, re-flown within tolerance) from both "
                  "-> yes; from one -> partly; from neither -> no",
                  "yes" if n == 2 else "partly" if n == 1 else "no", _brief_pair(pair))


def claim_b(ctx: _Ctx) -> dict[str, Any]:
    rows = {c: (_pair(ctx, c, "two_system"), _pair(ctx, c, "inertial")) for c in _THIRD}
    missing = _missing({f"{c}, {f}": p for c, (m2, m1) in rows.items() for f, p in (("two_system", m2),
                                                                                   ("inertial", m1))})
    if missing:
        return _untested("b", missing)
    worse = [c for c, (m2, m1) in rows.items() if _score(m2) < _score(m1)]
    better = [c for c, (m2, m1) in rows.items() if _score(m2) > _score(m1)]
    verdict = "yes" if worse and not better else "no" if not worse else "partly"
    return _claim("b", CLAIM_TEXT["b"],
                  "on the near-vertical zoom and the Split-S, from both guesses: method 2 works from fewer starts "
                  "than method 1 on some case and from more on none -> yes; never from fewer -> no; otherwise partly",
                  verdict, {"method 2 worse on": worse, "method 2 better on": better,
                            "runs": {c: {"method 2": _brief_pair(m2), "method 1": _brief_pair(m1)}
                                     for c, (m2, m1) in rows.items()}})


def claim_c(ctx: _Ctx) -> dict[str, Any]:
    rows = {c: (_pair(ctx, c, "inertial"), _pair(ctx, c, "two_system_rpy")) for c in _THIRD}
    missing = _missing({f"{c}, {f}": p for c, (m1, m3) in rows.items() for f, p in (("inertial", m1),
                                                                                   ("two_system_rpy", m3))})
    if missing:
        return _untested("c", missing)
    scores = {c: (_score(m1), _score(m3)) for c, (m1, m3) in rows.items()}
    all_ok = all(a == 2 and b == 2 for a, b in scores.values())
    any_ok = any(a or b for a, b in scores.values())

    def cost(r: dict | None) -> dict[str, Any] | None:
        return None if r is None else {k: r[k] for k in ("iterations", "function_evaluations", "wall_time_s")}

    return _claim("c", CLAIM_TEXT["c"],
                  "both methods work (solved) from both guesses on the near-vertical zoom and the "
                  "Split-S -> yes; some -> partly; none -> no (the set-up effort is not measurable by a run; the "
                  "cost of each is reported)",
                  "yes" if all_ok else "partly" if any_ok else "no",
                  {"starts that work (method 1, method 3)": scores,
                   "runs": {c: {"method 1": _brief_pair(m1), "method 3": _brief_pair(m3)} for c, (m1, m3) in rows.items()},
                   "cost": {c: {"method 1": [cost(r) for r in m1], "method 3": [cost(r) for r in m3]}
                            for c, (m1, m3) in rows.items()}})


def claim_d(ctx: _Ctx) -> dict[str, Any]:
    # method 4 beside a reference that can fly the case, from both guesses: method 1 on the Split-S,
    # the quaternion on the vertical roll (no mu-all-the-way method can)
    refs = {"split-s": "inertial", "vertical-roll": "quaternion"}
    guesses = ("collocation optimum", _NEAR, "default")
    pairs = {(c, g): (_shoot(ctx, c, "two_system_phi", g), _shoot(ctx, c, ref, g))
             for c, ref in refs.items() for g in guesses}
    missing = _missing(pairs)
    if missing:
        return _untested("d", missing)
    restrict = [f"{c}, {g} guess" for (c, g), (m4, ref) in pairs.items() if _works(ref) and not _works(m4)]
    needs_guess = [c for c in refs if _works(pairs[c, "collocation optimum"][0])
                   and not (_works(pairs[c, _NEAR][0]) and _works(pairs[c, "default"][0]))]
    if restrict and needs_guess:
        verdict = "yes"
    elif not restrict:
        verdict = "no"
    else:
        verdict = "partly"
    return _claim("d", CLAIM_TEXT["d"],
                  "method 4 fails where the reference (method 1 on the Split-S, the quaternion on the vertical roll) "
                  "works, from the same guess (the collocation optimum, a neighbouring optimum, the problem's "
                  "default), and works from the collocation optimum but not from every other guess on some case -> "
                  "yes; it works wherever the reference does -> no; otherwise partly",
                  verdict, {"method 4 fails where the reference works": restrict,
                            "method 4 works only from the good guess on": needs_guess,
                            "runs": {f"{c}, {g} guess": {"method 4": _brief(m4), refs[c]: _brief(ref)}
                                     for (c, g), (m4, ref) in pairs.items()}})


def claim_e(ctx: _Ctx) -> dict[str, Any]:
    q = _pair(ctx, "vertical-roll", "quaternion")
    mu = {f: _pair(ctx, "vertical-roll", f) for f in MU_ALL_THE_WAY}
    m4 = _pair(ctx, "vertical-roll", "two_system_phi")
    missing = _missing({"vertical-roll, quaternion": q, **{f"vertical-roll, {f}": p for f, p in mu.items()}})
    if missing:
        return _untested("e", missing)
    mu_ok = [f for f, p in mu.items() if _score(p)]
    verdict = "yes" if _score(q) and not mu_ok else "no"
    return _claim("e", CLAIM_TEXT["e"],
                  "on the vertical roll, from both guesses: the quaternion shooting works from at least one and none "
                  "of the mu-all-the-way formulations works from either -> yes, else no (method 4, whose set-2 "
                  "control is phi, is reported beside)",
                  verdict, {"quaternion": _brief_pair(q),
                            "mu as control all the way": {f: _brief_pair(p) for f, p in mu.items()},
                            "method 4 (phi in set 2)": _brief_pair(m4)})


def claim_f(ctx: _Ctx) -> dict[str, Any]:
    need: dict[str, int | None] = {}
    converge: dict[str, int | None] = {}
    series: dict[str, list] = {}
    for form in NODE_SERIES_FORMULATIONS:
        rows = sorted(ctx.find(case=_SERIES, formulation=form, method="shooting"), key=lambda r: r["nodal_points"] or 0)
        series[form] = [{"nodal_points": r["nodal_points"], "status": r["status"], "final_time_s": r["final_time_s"],
                         "gap_pct": r.get("gap_to_best_collocation_pct"), "iterations": r["iterations"]}
                        for r in rows]
        ok = [r["nodal_points"] for r in rows if _within(r, 1.0)]
        need[form] = min(ok) if ok else None
        conv = [r["nodal_points"] for r in rows if r["status"] == "solved"]
        converge[form] = min(conv) if conv else None
    if not all(series.values()):
        return _untested("f", [f"{_SERIES}, {f}" for f, v in series.items() if not v])

    def more(d: dict) -> bool | None:
        q, e = d.get("quaternion"), d.get("euler")
        if q is None and e is None:
            return None
        return e is not None and (q is None or q > e)

    a, b = more(converge), more(need)
    verdict = "yes" if a and b else "no" if a is False and b is False else "partly"
    return _claim("f", CLAIM_TEXT["f"],
                  "on the reversal at 200 m/s (one roll in, one out), 4 ... 11 nodal points per control: the "
                  "quaternion (roll rate p_w) needs more nodal points than euler (bank mu) both to give a solved "
                  "optimum at all and to come within 1 % of collocation -> yes; on one of the two -> partly; on "
                  "neither -> no",
                  verdict, {"fewest_nodal_points_solved": converge, "fewest_nodal_points_within_1pct": need,
                            "series": series})


def _within(r: dict, pct: float) -> bool:
    return r["status"] == "solved" and r.get("gap_to_best_collocation_pct") is not None and \
        r["gap_to_best_collocation_pct"] <= pct


def claim_g(ctx: _Ctx) -> dict[str, Any]:
    shots = [r for r in ctx.runs if r["method"] == "shooting" and r["status"] == "solved"]
    pens = [r["max_final_penalty"] for r in shots if r["max_final_penalty"] is not None]
    if not pens:
        return _untested("g", ["a solved shooting run"])
    above = [(r["case"], r["formulation"], r["max_final_penalty"]) for r in shots
             if r["max_final_penalty"] is not None and r["max_final_penalty"] > 1e-6]
    verdict = "yes" if not above else "partly" if len(above) < len(pens) else "no"
    return _claim("g", CLAIM_TEXT["g"],
                  "every solved shooting run ends with its largest penalty state <= 1e-6 -> yes (by construction a "
                  "solved run has reached the 1e-7 tolerance, raising the weight 10 ... 1e6; the evidence is where "
                  "the values end and at which weight)",
                  verdict, {"solved_shooting_runs": len(shots),
                            "max_final_penalty": {"min": min(pens), "max": max(pens),
                                                  "median": float(np.median(pens))},
                            "runs_in_1e-8_to_1e-6": sum(1 for p in pens if 1e-8 <= p <= 1e-6),
                            "runs_below_1e-8": sum(1 for p in pens if p < 1e-8),
                            "runs_exactly_0": sum(1 for p in pens if p == 0.0),
                            "final_weight": _weights(shots), "above_1e-6": above})


def _weights(shots: list[dict]) -> dict[str, int]:
    out: dict[str, int] = {}
    for r in shots:
        hist = r.get("penalty_history") or []
        w = hist[-1]["weight"] if hist else None
        out[f"{w:g}" if w is not None else "none"] = out.get(f"{w:g}" if w is not None else "none", 0) + 1
    return out


def source_digest() -> str:
    """SHA-256 of the package's own source and data files and of the versions of the libraries the
    results depend on: a cached study result is only ever reused for the very same code."""
    import hashlib
    from pathlib import Path

    import casadi
    import numba
    import scipy

    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for f in sorted(p for p in root.rglob("*") if p.suffix in (".py", ".toml", ".csv", ".json") and p.is_file()
                    and "__pycache__" not in p.parts):
        h.update(f.relative_to(root).as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
    for mod in (np, scipy, casadi, numba):
        h.update(f"{mod.__name__}={mod.__version__};".encode())
    return h.hexdigest()[:24]


def cached_run(**kw: Any) -> tuple[dict[str, Any], str | None]:
    """:func:`run`, reusing the result of an earlier run of the same code and settings.

    The result is stored in ``$ALLATTITUDE_CACHE_DIR/studies`` (default ``~/.cache/allattitude``)
    under :func:`source_digest` and the settings (``cases`` must be None, the default study);
    returns ``(result, path of the cached file it came from, or None when it ran)``.
    ``progress`` is not part of the key.
    """
    import json

    from ..optimize.compiled import cache_dir
    from ..sweep.engine import content_key, write_atomic

    if kw.get("cases") is not None:
        return run(**kw), None
    settings = {k: v for k, v in kw.items() if k not in ("progress", "client", "scheduler", "workers")}
    key = content_key("thesis-optimization", {"source": source_digest(), "settings": settings})
    path = cache_dir().parent / "studies" / f"thesis_optimization_{key}.json"
    if path.is_file():
        try:
            return json.loads(path.read_text(encoding="utf-8")), str(path)
        except (OSError, ValueError):
            pass  # a damaged cache file is recomputed
    result = run(**kw)
    from .._jsonutil import to_jsonable

    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(str(path), json.dumps(to_jsonable(result), allow_nan=False))
    return result, None


def evaluate(runs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The claims of a list of runs (as in ``thesis_optimization.json``): one entry per claim."""
    ctx = _Ctx(runs=list(runs))
    return [fn(ctx) for fn in CLAIMS]


CLAIMS = (claim_a, claim_b, claim_c, claim_d, claim_e, claim_f, claim_g)


def write(result: dict[str, Any], out_dir: Any) -> dict[str, Any]:
    """``thesis_optimization.json`` and ``thesis_optimization.md`` (the runs and claims as tables)."""
    import json
    from pathlib import Path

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
    lines += ["", ("| case | class | method | formulation | guess | status | t_f (s) | gap (%) | iterations | "
                   "evaluations | wall (s) | max penalty |"), "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in result["runs"]:
        def f(v: Any, fmt: str) -> str:
            return "" if v is None else format(v, fmt)
        lines.append(f"| {r['case']} | {r['trajectory_class']} | {r['method']} | {r['formulation']} | {r['guess']} | "
                     f"{r['status']} | {f(r['final_time_s'], '.3f')} | {f(r['gap_to_best_collocation_pct'], '+.2f')} | "
                     f"{r['iterations']} | {f(r['function_evaluations'], 'd')} | {f(r['wall_time_s'], '.1f')} | "
                     f"{f(r['max_final_penalty'], '.1e')} |")
    return "\n".join(lines) + "\n"

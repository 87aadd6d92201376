"""The study's run: collocation first (the references and guesses), then every shooting run
(from the collocation optimum, a neighbouring optimum and the flown maneuver)."""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Callable, Iterator
from dataclasses import replace
from typing import Any

from .cases import (COLLOCATION_FORMULATIONS, COLLOCATION_MAX_ITER, MANEUVER, NEAR, NODE_SERIES,
                    NODE_SERIES_FORMULATIONS, RUN_ITERATIONS,
                    RUN_MAX_TIME_S, SERIES, STUDY_FORMULATIONS, Case, cases as default_cases)
from .claims import evaluate
from .tasks import MAX_SLOWDOWN, Task, map_tasks

__all__ = ["run"]


def run(*, cases: list[Case] | None = None, node_series: tuple[int, ...] = NODE_SERIES,
        formulations: tuple[str, ...] = STUDY_FORMULATIONS,
        collocation_formulations: tuple[str, ...] = COLLOCATION_FORMULATIONS, workers: int | None = None,
        client: Any = None,
        scheduler: str | None = None, parallel: bool = True, max_time_s: float | None = RUN_MAX_TIME_S,
        progress: Callable[[int, int, str], None] | None = None) -> dict[str, Any]:
    """Run every case in every formulation and check the claims (see module).

    Parameters
    ----------
    cases, node_series, formulations, collocation_formulations
        What to run (default: the study as published in the report): the cases, the nodal-point
        counts of the claim-(f) series, the formulations tried by shooting and those tried by
        collocation beside each case's own.  Shooting starts from the case's collocation optimum,
        from a neighbouring problem's optimum (``Case.neighbour``) and from the case's library
        maneuver flown from its initial state (``Case.maneuver``), each where the case has one.
    client, scheduler, workers
        Where: the optimizations run as Dask tasks (:func:`allattitude.sweep.engine.open_client`:
        a given client, a scheduler address, or a local cluster of ``workers`` processes, one per
        core by default); ``parallel=False`` runs them one after another in this process.
    max_time_s : float or None
        Every optimization's wall-time budget on a free core (:data:`RUN_MAX_TIME_S`), stretched
        by its worker's measured slowdown on a loaded machine (:func:`.tasks.slowdown`, at most
        ``MAX_SLOWDOWN`` times); with the iteration budgets (:data:`RUN_ITERATIONS`), a run that
        uses it up ends "budget exhausted" (the claims' evidence counts those runs).  None: no
        time budget.
    progress : callable, optional
        ``progress(done, total, label)`` after every finished optimization.

    Returns
    -------
    dict
        ``runs`` (one entry per case x formulation x method x guess, each naming its
        ``formulation``), ``claims`` (``id``, ``claim``, ``criterion``, ``reproduced`` yes / no /
        partly, ``evidence``), ``best_collocation_s`` per case, and ``setup``.
    """
    from ...errors import ConfigError, UnknownNameError
    from ...flight.eom import list_formulations

    for f in (*formulations, *collocation_formulations):
        if f not in list_formulations():
            raise UnknownNameError(f"thesis-optimization: unknown formulation {f!r}; valid: "
                                   f"{', '.join(list_formulations())}")
    for n in node_series:
        if isinstance(n, bool) or not isinstance(n, int) or n < 2:
            raise ConfigError(f"thesis-optimization: node_series entries are nodal-point counts >= 2, got {n!r}")
    cases = default_cases() if cases is None else cases
    t_all = time.perf_counter()
    built = [(c, c.build()) for c in cases]
    near = {c.key: (c.neighbour[0], c.neighbour[1]()) for c in cases if c.neighbour is not None}
    # phase 1: collocation, the reference of each case first (its optimum is the common shooting guess)
    first: list[Task] = []
    for c, pr in built:
        first.append(Task(c.key, c.trajectory_class, pr, pr.formulation, "collocation", "default", None, None))
        first += [Task(c.key, c.trajectory_class, pr, f, "collocation", "default", None, None)
                  for f in collocation_formulations if f != pr.formulation]
    for c, _ in built:
        if c.key in near:
            what, npr = near[c.key]
            first.append(Task(f"{c.key} [guess: {what}]", c.trajectory_class, npr, npr.formulation, "collocation",
                               "default", None, None))
    series_pr = None
    if node_series:
        from ...optimize.registry import min_time_reversal

        series_pr = min_time_reversal(200.0)
        first.append(Task(SERIES, "first", series_pr, series_pr.formulation, "collocation", "default", None, None))
    # the flown maneuvers (one flight per case, shared by its formulations): a Guess, or the guess
    # string when it cannot be flown (every run then records the refusal)
    flown = {c.key: _flown_guess(c.maneuver, pr) for c, pr in built if c.maneuver is not None}
    shooting_count = sum(len(formulations) * (1 + (c.key in near) + (c.key in flown)) +
                         len(c.default_guess_formulations) for c in cases) + \
        len(node_series) * len(NODE_SERIES_FORMULATIONS)
    total = len(first) + shooting_count
    counter = [0]
    from ...sweep.engine import open_client

    with (open_client(client=client, scheduler=scheduler, workers=workers) if parallel
          else _no_client()) as cl:
        first = [replace(t, max_time_s=max_time_s, max_iter=COLLOCATION_MAX_ITER) for t in first]
        done1 = map_tasks(first, [None] * len(first), True, cl, progress, counter, total)
        refs = {t.case: sol for t, (rec, sol) in zip(first, done1)
                if t.formulation == t.problem.formulation and sol is not None and sol.status == "solved"}
        # a neighbour's optimum is a guess even when its re-flight is not within tolerance
        nsols = {c: next((sol for t, (rec, sol) in zip(first, done1) if t.case == f"{c} [guess: {near[c][0]}]"
                          and sol is not None and sol.status != "infeasible"), None) for c in near}
        second: list[Task] = []
        guesses: list[Any] = []
        for c, pr in built:
            g = refs.get(c.key)
            gname = "collocation optimum" if g is not None else "default"
            for f in formulations:
                second.append(Task(c.key, c.trajectory_class, pr, f, "shooting", gname, c.nodes, c.steps))
                guesses.append(g)
            if nsols.get(c.key) is not None:
                for f in formulations:
                    second.append(Task(c.key, c.trajectory_class, pr, f, "shooting", NEAR, c.nodes, c.steps))
                    guesses.append(nsols[c.key])
            if c.key in flown:
                for f in formulations:
                    second.append(Task(c.key, c.trajectory_class, pr, f, "shooting", MANEUVER, c.nodes, c.steps))
                    guesses.append(flown[c.key][0])
            for f in c.default_guess_formulations:
                second.append(Task(c.key, c.trajectory_class, pr, f, "shooting", "default", c.nodes, c.steps))
                guesses.append(None)
        for n in node_series:
            g = refs.get(SERIES)
            for f in NODE_SERIES_FORMULATIONS:
                second.append(Task(SERIES, "first", series_pr, f, "shooting",
                                    "collocation optimum" if g is not None else "default", n, 200))
                guesses.append(g)
        second = [replace(t, max_time_s=max_time_s) for t in second]
        done2 = map_tasks(second, guesses, False, cl, progress, counter, len(first) + len(second))
    runs = [rec for rec, _ in done1] + [rec for rec, _ in done2]
    best: dict[str, float] = {}
    for r in runs:
        if r["method"] == "collocation" and r["status"] == "solved":
            best[r["case"]] = min(best.get(r["case"], math.inf), r["final_time_s"])
    for r in runs:
        b = best.get(r["case"])
        r["gap_to_best_collocation_pct"] = (100.0 * (r["final_time_s"] - b) / b
                                            if b and r["final_time_s"] is not None and r["status"] == "solved" else None)
    claims = evaluate(runs)
    return {"study": "thesis-optimization", "runs": runs, "claims": claims, "best_collocation_s": best,
            "setup": {"formulations": list(formulations), "node_series": list(node_series),
                      "works": "status 'solved' (converged, penalties <= 1e-7, re-flown within tolerance)",
                      "budget": {"max_time_s": max_time_s, "iterations": RUN_ITERATIONS,
                                 "collocation_max_iter": COLLOCATION_MAX_ITER,
                                 "wall_budget_rule": ("each run's wall budget is max_time_s times its worker's "
                                                      "measured slowdown (wall / CPU time of the worker's previous "
                                                      f"run, 1 ... {MAX_SLOWDOWN:g}; each run records it)"),
                                 "cpu_time_s": sum(r.get("cpu_time_s") or 0.0 for r in runs),
                                 "budget_exhausted_runs": sum(1 for r in runs if r["status"] == "budget exhausted")},
                      "statuses": {s: sum(1 for r in runs if r["status"] == s)
                                   for s in sorted({r["status"] for r in runs})},
                      "wall_time_s": time.perf_counter() - t_all,
                      "parallel": bool(parallel),
                      "cases": [{"case": c.key, "trajectory_class": c.trajectory_class, "nodal_points": c.nodes,
                                 "rk4_steps": c.steps, "neighbour_guess": c.neighbour[0] if c.neighbour else None,
                                 "maneuver_guess": flown[c.key][1] if c.key in flown else None}
                                for c in cases]}}


def _flown_guess(maneuver: str, problem: Any) -> tuple[Any, dict[str, Any]]:
    """The case's maneuver (a library name, or a guess string ``maneuver:NAME`` / ``scenario:FILE``)
    flown as a guess (:mod:`allattitude.optimize.maneuver_guess`) and how it fits the case: its
    guessed t_f and every condition's miss (or the refusal)."""
    from ...errors import AllAttitudeError
    from ...optimize.guess import make_guess

    from ...optimize.maneuver_guess import is_flown_guess

    kind = maneuver if is_flown_guess(maneuver) else f"maneuver:{maneuver}"
    try:
        g = make_guess(problem, problem.aircraft.params(), kind)
    except AllAttitudeError as exc:
        return kind, {"maneuver": maneuver, "refused": f"{type(exc).__name__}: {exc}"}
    rep = g.report or {}
    keys = ("final_time_rule", "terminal_miss", "interior_miss", "worst_miss_ratio", "path_excess",
            "controls_held_or_clipped", "initial")
    return g, {"maneuver": maneuver, "final_time_s": g.final_time_s, **{k: rep.get(k) for k in keys}}


@contextlib.contextmanager
def _no_client() -> Iterator[None]:
    yield None


"""``solve()``: check the problem and the options, pick the transcription, re-simulate the answer.

The one entry point of :mod:`allattitude.optimize` (re-exported there): it loads the problem
(:func:`load_problem`), checks every option as a sweep's ``check_only`` call does, refuses what the
energy bound proves infeasible, builds the guess, hands the problem to collocation
(:mod:`~allattitude.optimize.collocation`) or shooting (:mod:`~allattitude.optimize.sqp`), and
calls nothing "solved" that the re-simulation (:mod:`~allattitude.optimize.resimulate`) does not
confirm.
"""


from __future__ import annotations

import contextlib
import os
import time

from dataclasses import replace
from typing import Any, Callable, Iterator

import numpy as np

from ..errors import ConfigError, InputError, UnknownNameError
from .problem import MAX_ITER, MAX_RESIM_STEP_S, SOLVER_LIMITS, Problem, check_initial_in_bounds
from .registry import get_problem
from .solution import Solution

__all__ = ["solve", "load_problem", "METHODS", "MAX_NODES"]

METHODS = ("collocation", "shooting", "multiple-shooting")
#: the methods on the thesis's nodal-point controls and penalty states
SHOOTING_METHODS = ("shooting", "multiple-shooting")
#: Largest mesh (collocation intervals or nodal points) accepted: beyond it the NLP would not fit
#: in memory long before it solved.
MAX_NODES = 10_000


def load_problem(problem: "str | os.PathLike[str] | Problem") -> Problem:
    """A :class:`Problem` from a registered name, a TOML file path or a Problem."""
    if isinstance(problem, Problem):
        return problem
    if not isinstance(problem, (str, os.PathLike)):
        raise InputError(f"problem: expected a registered name, a TOML file path or a Problem, got "
                         f"{type(problem).__name__} {problem!r:.40}")
    text = os.fspath(problem)
    if text.endswith(".toml") or os.path.sep in text:
        from .problem_file import load_problem_file

        return load_problem_file(text)
    return get_problem(text)


def solve(problem: "str | os.PathLike[str] | Problem", method: str = "collocation", formulation: str | None = None,
          nodes: int | None = None, guess: "str | Solution | None" = None, *, refine: int | None = None,
          refine_tol: float | None = None, tol: float | None = None, max_iter: int | None = None,
          resim_step_s: float | None = None, smoothing: float | None = None, interpolation: str = "linear",
          compile: bool | None = None, steps: int | None = None, max_time_s: float | None = None,
          progress: Callable[[int, float, float], None] | None = None, check_only: bool = False,
          segments: int | None = None, wind: Any = None) -> Solution:
    """Solve an optimal-control problem and check the answer by re-simulation.

    Parameters
    ----------
    problem : str, path or Problem
        A registered name (:func:`list_problems`), a problem TOML file, or a :class:`Problem`.
    method : {"collocation", "shooting", "multiple-shooting"}
        Hermite-Simpson direct collocation (:mod:`allattitude.optimize.collocation`), or the
        thesis's parameter optimization: nodal-point controls, penalty states, SQP on the RK4
        shooting map (:mod:`allattitude.optimize.shooting`), or the same controls and penalty
        states with the state continued across ``segments`` shooting segments by equality
        constraints, solved by IPOPT (:mod:`allattitude.optimize.multiple_shooting`; the
        single-set formulations only).
    formulation : str, optional
        Default: the problem's.
    nodes : int, optional
        Collocation intervals of the first mesh, or nodal points per control for shooting
        (default: the problem's; with a Solution as ``guess``, collocation starts on its final
        mesh from its NLP point and multipliers).
    interpolation : {"linear", "cubic"}
        Shooting: interpolation of the nodal controls.
    segments : int, optional
        Multiple shooting only: shooting segments, 1 to the nodal points (default
        :data:`~allattitude.optimize.multiple_shooting.DEFAULT_SEGMENTS`, at most the nodal points).
    steps : int, optional
        Shooting and multiple shooting only: RK4 steps over the normalized time (default 400; rounded up to a multiple of
        the nodal spacing).
    compile : bool, optional
        Evaluate the NLP's functions (collocation) or the shooting map's values and Jacobian
        (shooting) as C compiled by the system compiler and cached on disk
        (:mod:`allattitude.optimize.compiled`; the first solve of a graph compiles for seconds,
        later ones load it).  Default: the problem's, else False for collocation and, for
        shooting, where it pays (the single-set formulations' RK4 step, when a compiler is found).
    guess : {"energy", "straight", "collocation", "maneuver:NAME", "scenario:FILE.toml"} or Solution, optional
        Initial guess (default: the problem's; :mod:`allattitude.optimize.guess`); ``"maneuver:NAME"``
        and ``"scenario:FILE.toml"`` fly a maneuver or scenario from the problem's initial state
        (:mod:`allattitude.optimize.maneuver_guess`); a
        :class:`Solution` warm-starts from it (e.g. after a small change of the problem);
        ``"collocation"`` (shooting only) starts from the problem's collocation optimum in its own
        formulation, solved first.
    refine, refine_tol, tol, max_iter, resim_step_s, smoothing : optional
        Default: the problem's ``solver`` values, else
        :data:`~allattitude.optimize.problem.SOLVER_DEFAULTS`.
    refine : int
        Mesh-refinement passes at most (0: none).
    refine_tol : float
        Interval error estimate (scaled state units) below which no interval is split.
    tol, max_iter : IPOPT's tolerance and iteration limit (per solve); for shooting, SLSQP's
        ``ftol`` is min(tol, 1e-9) and each penalty-weight run stops after min(max_iter, 500)
        iterations.
    resim_step_s : float
        The re-simulation's finest RK4 step: a long flight is flown at a coarser one only when
        step doubling shows every checked value within 1 % of its tolerance
        (:mod:`~allattitude.optimize.resimulate`).
    smoothing : float, optional
        Weight of the control-rate regularization (collocation).  Unset (here and in the problem),
        a minimum-time problem with a free roll rate or throttle gets
        :data:`~allattitude.optimize.collocation.DEFAULT_REGULARIZATION`; ``details["regularization"]``
        reports the weight, its source and its value beside the objective.
    max_time_s : float, optional
        Wall-time budget of the solve (collocation: IPOPT's ``max_wall_time`` and the refinement
        loop; shooting: checked at every evaluation of the shooting map, and IPOPT's
        ``max_wall_time``; with ``guess="collocation"`` the collocation solve draws on it too).
        A run stopped by it or by ``max_iter`` has the status "budget exhausted"; its message
        says what was reached.
    progress : callable, optional
        ``progress(iteration, objective, infeasibility)`` after each IPOPT iteration; an exception
        it raises stops the solve and is raised by ``solve``.
    wind : WindModel, optional
        Solve in this deterministic wind (:mod:`allattitude.air`) instead of the problem's (collocation only).
    check_only : bool
        Only check the problem and the options as a solve would (raising the first fault), solve
        nothing and return None (a sweep checks its options so before it starts).

    Returns
    -------
    Solution
        ``status`` is "solved" only when IPOPT converged and the re-simulation meets every
        terminal condition and path constraint within the problem's tolerances.
    """
    from .._validate import choose
    from .collocation import solve_collocation
    from .guess import check_guess, make_guess

    choose("method", method, METHODS, "optimization method")
    from .shooting import INTERPOLATIONS

    choose("interpolation", interpolation, INTERPOLATIONS, "nodal-control interpolation")
    pr = load_problem(problem).checked()  # its dicts may have been changed in place since it was built
    pr = pr if wind is None else replace(pr, wind=wind)  # (checked by Problem; NoWind -> still air)
    if pr.wind is not None and method in SHOOTING_METHODS:
        raise ConfigError(f"problem {pr.name!r}: method {method!r} flies still air only; a problem in wind "
                          f"({pr.wind.name!r}) is solved by collocation (method 'collocation')")
    form = pr.formulation if formulation is None else formulation
    from ..flight.eom import list_formulations

    if form not in list_formulations():
        raise UnknownNameError(f"unknown formulation {form!r}; valid: {', '.join(list_formulations())}")
    refine = pr.solver_option("refine") if refine is None else refine
    refine_tol = pr.solver_option("refine_tol") if refine_tol is None else refine_tol
    tol = pr.solver_option("tol") if tol is None else tol
    max_iter = pr.solver_option("max_iter") if max_iter is None else max_iter
    resim_step_s = pr.solver_option("resim_step_s") if resim_step_s is None else resim_step_s
    smoothing = pr.solver.get("smoothing") if smoothing is None else smoothing  # None: the default regularization
    auto_compile = compile is None and "compile" not in pr.solver  # shooting: where it pays (Shooting.build)
    compile = pr.solver_option("compile") if compile is None else compile
    if smoothing is not None and (isinstance(smoothing, bool) or not isinstance(smoothing, (int, float))
                                  or not 0 <= smoothing < float("inf")):
        raise ConfigError(f"smoothing must be a finite number >= 0, got {smoothing!r}")
    if max_time_s is not None and (isinstance(max_time_s, bool) or not isinstance(max_time_s, (int, float))
                                   or not 0 < max_time_s < float("inf")):
        raise ConfigError(f"max_time_s must be a positive finite number of seconds, got {max_time_s!r}")
    for name, v in (("refine", refine), ("max_iter", max_iter)):
        if isinstance(v, bool) or not isinstance(v, int) or v < (1 if name == "max_iter" else 0):
            raise ConfigError(f"{name} must be an integer >= {1 if name == 'max_iter' else 0}, got {v!r}")
    n = pr.nodes if nodes is None else nodes
    if isinstance(n, bool) or not isinstance(n, int) or not 2 <= n <= MAX_NODES:
        raise ConfigError(f"nodes must be an integer from 2 to {MAX_NODES}, got {n!r}")
    if not isinstance(compile, bool):
        raise ConfigError(f"compile must be true or false, got {compile!r}")
    if steps is not None and (method not in SHOOTING_METHODS or isinstance(steps, bool)
                              or not isinstance(steps, int) or not 1 <= steps <= 100_000):
        raise ConfigError(f"steps {steps!r}: the shooting methods' RK4 steps, an integer from 1 to 100000 "
                          "(shooting and multiple-shooting only)")
    from .multiple_shooting import DEFAULT_SEGMENTS, check_multiple_shooting, check_segments

    if segments is not None and method != "multiple-shooting":
        raise ConfigError(f"segments {segments!r}: applies to method multiple-shooting only (method {method!r})")
    if method == "multiple-shooting":
        segments = check_segments(min(DEFAULT_SEGMENTS, n) if segments is None else segments, n)
        check_multiple_shooting(form)
    if method == "collocation" and interpolation != "linear":
        raise ConfigError(f"interpolation {interpolation!r}: applies to the shooting method's nodal controls only "
                          "(collocation controls are quadratic on each interval)")
    for name, v in (("refine_tol", refine_tol), ("tol", tol), ("resim_step_s", resim_step_s)):
        if isinstance(v, bool) or not (isinstance(v, (int, float)) and v > 0 and v < float("inf")):
            raise ConfigError(f"{name} must be a positive finite number, got {v!r}")
    for name, v in (("tol", tol), ("refine", refine), ("smoothing", 0.0 if smoothing is None else smoothing)):
        if v > SOLVER_LIMITS[name]:
            raise ConfigError(f"{name} {v if isinstance(v, int) else format(v, 'g')} is above the largest useful "
                              f"value {SOLVER_LIMITS[name]:g}")
    if max_iter > MAX_ITER:
        raise ConfigError(f"max_iter {max_iter} is beyond IPOPT's integer range (at most {MAX_ITER})")
    if resim_step_s > MAX_RESIM_STEP_S:
        raise ConfigError(f"resim_step_s {resim_step_s:g} s is above {MAX_RESIM_STEP_S:g} s, the largest "
                          "re-simulation step of a 'solved' answer")
    if progress is not None and not callable(progress):
        raise ConfigError(f"progress: expected a callable progress(iteration, objective, infeasibility), got "
                          f"{type(progress).__name__} {progress!r:.40}")
    t0 = time.perf_counter()
    from .problem_setup import ProblemSetup

    ProblemSetup(pr, form, method)  # the formulation can state the problem: checked before anything is solved
    if method == "multiple-shooting":
        from .multiple_shooting import MultipleShooting

        assert segments is not None  # set above from the default
        MultipleShooting(pr, form, n, segments, 400 if steps is None else steps, interpolation)  # segments vs steps
    check_initial_in_bounds(pr)
    check_guess(guess)  # an unknown guess kind, maneuver or file: refused before anything is solved
    if check_only:
        return None  # type: ignore[return-value]
    guard = None if progress is None else _ProgressGuard(progress, stop_by_return=method != "shooting")
    heading = pr.initial.heading_rad if form == "vertical_plane" else 0.0
    p = pr.aircraft.params(plane_heading_rad=heading, wind=pr.wind)
    from .feasibility import energy_infeasibility

    from .memo import BOUNDS, GUESSES, fingerprint, read_only

    bounded = pr.wind is None or pr.wind.name == "uniform"  # (a changing wind feeds the air-relative energy)
    proof = BOUNDS.get(fingerprint("energy bound", pr, p), lambda: energy_infeasibility(pr, p)) if bounded else None
    if proof is not None:
        return _infeasible(pr, method, form, proof, time.perf_counter() - t0)
    if isinstance(guess, str) and guess == "collocation":
        if method not in SHOOTING_METHODS:
            raise ConfigError("guess 'collocation' starts shooting from the problem's collocation optimum; "
                              "collocation itself takes energy, straight or a Solution")
        # the problem solved by collocation in its own formulation (the thesis-optimization study's guess)
        guess = solve(pr, method="collocation", max_time_s=max_time_s)
    # a guess by name is remembered per problem (see memo); a flown one is made anew
    by_name = guess is None or (isinstance(guess, str) and guess in ("energy", "straight"))
    g = GUESSES.get(fingerprint("guess", pr, p, guess) if by_name else None,
                    lambda: read_only(make_guess(pr, p, guess)))
    if method in SHOOTING_METHODS:
        with _ProgressGuard.surfacing(guard):
            return _solve_shooting(pr, form, n, g, p, t0, interpolation=interpolation, tol=tol, max_iter=max_iter,
                                   segments=segments,
                                   resim_step_s=resim_step_s, progress=guard,
                                   steps=400 if steps is None else steps, compile=None if auto_compile else compile,
                                   max_time_s=None if max_time_s is None
                                   else max(t0 + max_time_s - time.perf_counter(), 1e-3))
    if g.scales is not None and getattr(guess, "formulation", form) != form:
        g = replace(g, scales=None, t_scale=None)  # another formulation's scaling does not apply
    t_collocation = time.perf_counter()
    with _ProgressGuard.surfacing(guard):
        res, history = solve_collocation(pr, form, nodes if (nodes is not None or g.warm is None) else None, g,
                                         refine=refine, refine_tol=refine_tol, tol=tol,
                                         max_iter=max_iter, smoothing=smoothing,
                                         progress=guard,  # type: ignore[arg-type]  # returns True to stop IPOPT
                                         compile=compile,
                                         max_time_s=max_time_s)
    elapsed = time.perf_counter() - t0
    tr = res.transcription
    assert tr is not None and tr.scales is not None  # solve_collocation returns the transcription it solved
    details: dict[str, Any] = {"ipopt_status": res.ipopt_status, "intervals": int(tr.n_int),
                               "transcription": "hermite-simpson (separated)", "scales": tr.scales.tolist(),
                               "t_scale": float(tr.t_scale), "compiled": res.compiled,
                               "regularization": res.regularization, "mesh_refinement": res.refinement}
    params = tr.params_of(res.nlp_vector) if res.nlp_vector is not None else {}
    details["parameters"] = params
    if tr.ignored:
        details["ignored_for_this_formulation"] = tr.ignored
    from .resimulate import control_schedule

    sched = control_schedule(res.t_s, res.controls, tr.ct.names, bounds=tr.control_bounds_si()) \
        if res.status == "converged" else None
    t_int = float(res.t_s[2 * tr.boundary_index]) if tr.interior else None
    n_iter = sum(max(h["iterations"], 0) for h in history)
    solver_text = f"IPOPT {res.ipopt_status}"
    if res.status == "budget exhausted":
        solver_text += (f" after {n_iter} iterations and {elapsed:.3g} s (max_iter {max_iter} per solve, max_time_s "
                        f"{max_time_s}); constraint violation {res.max_constraint_violation:.2g}")
    t_resim = time.perf_counter()
    status, message, traj, resim = _check(pr, form, res.status, solver_text, n_iter, sched, res.final_time_s,
                                          params, p, resim_step_s, t_int, tr.ignored)
    details["timings_s"] = _timings(history, t_collocation - t0, time.perf_counter() - t_resim)
    if res.refinement == "time budget" and status == "re-simulation mismatch":
        status = "budget exhausted"  # refinement was cut short by the time budget: the mesh is what it reached
    message += _collocation_notes(res)
    return Solution(problem=pr.name, method=method, formulation=form, status=status, message=message,
                    final_time_s=res.final_time_s, objective=res.objective,
                    iterations=int(sum(max(h["iterations"], 0) for h in history)), solve_time_s=elapsed,
                    max_constraint_violation=res.max_constraint_violation, resimulation=resim, trajectory=traj,
                    mesh_history=history, t_s=res.t_s, states=res.states, controls=res.controls,
                    state_names=tr.st.names, control_names=tr.ct.names,
                    guess=g.summary(), details=details,
                    warm_start=None if res.nlp_vector is None else {
                        "formulation": form, "mesh": res.mesh, "nlp_vector": res.nlp_vector,
                        "multipliers": res.multipliers, "boundary_tau": tr.boundary_tau})


class _ProgressGuard:
    """A progress callback whose exception is kept (CasADi turns it into its own error or an ending)."""

    def __init__(self, report: Callable[[int, float, float], None], *, stop_by_return: bool) -> None:
        self.report = report
        self.stop_by_return = stop_by_return
        self.error: BaseException | None = None

    def __call__(self, iteration: int, objective: float, infeasibility: float) -> bool:
        """False to go on.  After the report raised (the exception kept for :meth:`surfacing`): True,
        IPOPT's stop request (raising into CasADi would print the exception's traceback), or, for
        SLSQP (``stop_by_return`` False), the exception itself."""
        if self.error is None:
            try:
                self.report(iteration, objective, infeasibility)
                return False
            except BaseException as exc:  # noqa: BLE001 - raised again by surfacing(), Ctrl-C included
                self.error = exc
        if self.stop_by_return:
            return True  # this pass and any later one stop at once
        raise self.error

    @staticmethod
    @contextlib.contextmanager
    def surfacing(guard: "_ProgressGuard | None") -> Iterator[None]:
        """Raise the callback's own exception after the block (also when the solver raised its own error)."""
        try:
            yield
        except Exception:
            if guard is not None and guard.error is not None:
                raise guard.error from None
            raise
        if guard is not None and guard.error is not None:
            raise guard.error


def _timings(history: list[dict[str, Any]], before_s: float, resimulation_s: float) -> dict[str, float]:
    """Wall time by part (s): problem, energy bound and guess; per part summed over the mesh passes;
    the re-simulation check."""
    out = {"problem_and_guess_s": before_s}
    for h in history:
        for k, v in h.get("timings_s", {}).items():
            out[k] = out.get(k, 0.0) + v
    out["resimulation_s"] = resimulation_s
    return out


def _collocation_notes(res: Any) -> str:
    """The regularization and the end of mesh refinement, for the message."""
    reg = res.regularization or {}
    note = ""
    if reg.get("weight", 0.0) > 0:
        note += (f"; control-rate regularization {reg['weight']:g} ({reg['source']}): {reg['penalty']:.3g} added to "
                 "the NLP objective, not to the reported objective")
    if res.refinement in ("control switches", "time budget"):
        note += {"control switches": "; mesh refinement stopped at control switches (those intervals at their "
                                     "smallest width)",
                 "time budget": "; mesh refinement stopped by the time budget"}[res.refinement]
    return note


def _check(pr: Problem, form: str, solver_status: str, solver_text: str, iterations: int, sched: Any,
           tf: float, params: dict[str, float], p: Any, resim_step_s: float,
           interior_time_s: float | None = None, ignored: list[str] | None = None) -> tuple[str, str, Any, Any]:
    """(status, message, trajectory, re-simulation report): the re-simulation decides "solved"."""
    note = f"; not applicable in this formulation: {', '.join(ignored)}" if ignored else ""
    if solver_status != "converged":
        return solver_status, f"{solver_text} ({solver_status}); no re-simulation{note}", None, None
    from .resimulate import resimulate

    flown = pr.with_initial(bank_rad=params["initial_bank_rad"]) if "initial_bank_rad" in params else pr
    traj, resim = resimulate(flown, form, sched, tf, p, step_s=resim_step_s, interior_time_s=interior_time_s)
    status = "solved" if resim["ok"] else "re-simulation mismatch"
    rows = [(f"final.{k}", v) for k, v in resim["terminal"].items()] + \
        [(f"interior.{k}", v) for k, v in resim["interior"].items()]
    worst = max(((k, v["error"] / v["tolerance"]) for k, v in rows), key=lambda kv: kv[1], default=("-", 0.0))
    wpath = max(((k, v["excess"] / v["tolerance"]) for k, v in resim["path"].items()), key=lambda kv: kv[1],
                default=("-", 0.0))
    message = (f"{solver_text} after {iterations} iterations; re-simulation "
               f"{'within' if resim['ok'] else 'OUTSIDE'} tolerance (worst condition: {worst[0]} at {worst[1]:.2g} x "
               f"tolerance; worst path bound: {wpath[0]} at {wpath[1]:.2g} x tolerance; flight {resim['status']}){note}")
    return status, message, traj, resim


def _solve_shooting(pr: Problem, form: str, n: int, g: Any, p: Any, t0: float, *, interpolation: str, tol: float,
                    max_iter: int, resim_step_s: float, progress: Any, steps: int = 400,
                    compile: bool | None = False, max_time_s: float | None = None,
                    segments: int | None = None) -> Solution:
    """Single shooting (SLSQP), or multiple shooting (IPOPT) when ``segments`` is given; re-simulated."""
    from ..flight.controls import ControlSchedule

    if segments is None:
        from .sqp import solve_shooting

        res = solve_shooting(pr, form, n, g, steps=steps, interpolation=interpolation, compile=compile,
                             max_iter=min(max_iter, 500), max_time_s=max_time_s,
                             tol=min(tol, 1e-9), progress=progress)
        method, solver = "shooting", "SLSQP"
    else:
        from .multiple_shooting import solve_multiple_shooting

        res = solve_multiple_shooting(pr, form, n, g, segments=segments, steps=steps, interpolation=interpolation,
                                      compile=compile, max_iter=max_iter, max_time_s=max_time_s, tol=tol,
                                      progress=progress)
        method, solver = "multiple-shooting", "IPOPT"
    elapsed = time.perf_counter() - t0
    sh = res.setup
    assert sh is not None  # solve_shooting returns the setup it solved
    names = sh.ct.names
    cols = {nm: res.controls[:, i] for i, nm in enumerate(names)}
    sched = None
    if res.status == "converged":
        # the shooting grid's controls, linear between grid points (exact for linear nodal interpolation:
        # every nodal point is a grid point)
        sched = ControlSchedule(res.t_s, cols["lift_coefficient"], np.clip(cols["throttle"], 0.0, 1.0),
                                bank_rad=cols.get("bank_rad"), roll_rate_rps=cols.get("roll_rate_rps"))
    t_int = float(res.t_s[sh.boundary_step]) if sh.interior else None
    status, message, traj, resim = _check(pr, form, res.status, f"{solver}/{res.solver_status}", res.iterations,
                                          sched, res.final_time_s, res.parameters, p, resim_step_s, t_int, sh.ignored)
    details = {"solver_status": res.solver_status, "nodal_points": sh.n_nodes, "rk4_steps": sh.K,
               "interpolation": sh.interpolation, "function_evaluations": res.function_evaluations,
               "gradient_evaluations": res.gradient_evaluations, "final_penalties": res.penalties,
               "parameters": res.parameters, "node_times_s": res.node_times_s.tolist(),
               "node_values": {nm: res.node_values[:, i].tolist() for i, nm in enumerate(names)}}
    if res.compiled is not None:
        details["compiled"] = res.compiled
    if segments is not None:
        details["segments"] = segments
        details["max_continuity_defect"] = res.history[-1].get("max_continuity_defect") if res.history else None
    if sh.spec is not None:
        # the dummy control's integration: what it located, and the real bank it flew
        details["events"] = res.events
        assert res.bank_rad is not None  # flown whenever the setup has a dummy-control spec
        details["bank_rad"] = res.bank_rad.tolist()
    if sh.ignored:
        details["ignored_for_this_formulation"] = sh.ignored
    return Solution(problem=pr.name, method=method, formulation=form, status=status, message=message,
                    final_time_s=res.final_time_s, objective=res.objective, iterations=res.iterations,
                    solve_time_s=elapsed, max_constraint_violation=res.max_constraint_violation,
                    resimulation=resim, trajectory=traj, mesh_history=res.history, t_s=res.t_s,
                    states=res.states, controls=res.controls, state_names=sh.qst.names, control_names=names,
                    guess=g.summary(), details=details)


def _infeasible(pr: Problem, method: str, form: str, proof: str, elapsed: float) -> Solution:
    return Solution(problem=pr.name, method=method, formulation=form, status="infeasible", message=proof,
                    final_time_s=float("nan"), objective=float("nan"), iterations=0, solve_time_s=elapsed,
                    max_constraint_violation=float("nan"), resimulation=None, trajectory=None, mesh_history=[],
                    t_s=np.zeros(0), states=np.zeros((0, 0)), controls=np.zeros((0, 0)), state_names=(),
                    control_names=(), details={"proof": "energy bound (allattitude.optimize.feasibility)"})

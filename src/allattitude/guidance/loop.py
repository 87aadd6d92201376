"""Closed-loop shrinking-horizon guidance: fly, measure, re-plan the rest, fly the new plan.

The loop (``fly_guided``), at every sample t_k = k / rate:

1. measures the plant's state x(t_k) (the simulator's, exactly: no sensor model);
2. predicts the state at t_{k+1} by flying the current plan's controls for one period on the
   planning model (the nominal aircraft in still air), and re-solves the remaining problem from that
   predicted state, starting at t_{k+1} (:class:`~allattitude.optimize.parametric.ParametricNLP`,
   warm-started from the current plan shifted in normalized time).  The solve has the whole period
   to finish while the plant flies on: the one-period delay a real computer has;
3. flies the plant (with the :class:`~allattitude.guidance.disturbance.Disturbance`) over
   [t_k, t_{k+1}] on the current plan;
4. takes the new plan for [t_{k+1}, ...) if it converged (``mode="full"``; any finite iterate in
   ``mode="rti"``, the real-time-iteration fallback with ``rti_iterations`` IPOPT iterations per
   cycle) and its computing took no longer than the period; otherwise the current plan is flown on
   and the cycle is counted as late or failed.

Re-planning stops when less than ``min_horizon_s`` would remain; the last plan is flown to its end,
where the terminal conditions are measured.  The open-loop reference is the nominal optimum's
controls flown from the same initial state in the same disturbance, for its own final time.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import replace
from typing import Any

import numpy as np

from .._validate import choose, finite_float, positive_float
from ..errors import ConfigError
from ..flight.simulate import simulate
from ..flight.state import InitialState
from ..flight.turbulence import path_of
from ..optimize.driver import load_problem, solve
from ..optimize.parametric import ParametricNLP, Plan
from ..optimize.problem import Problem
from ..optimize.resimulate import control_schedule, terminal_errors
from ..optimize.quantities import path_quantities
from .disturbance import Disturbance
from .result import Cycle, GuidedFlight, join_segments

__all__ = ["fly_guided", "MODES", "DEADLINES"]

MODES = ("full", "rti")
#: "enforce": a re-solve whose computing exceeds the period is not used (and IPOPT gets the period as
#: its wall-time limit); "count": it is counted late but used (a run that does not depend on the
#: machine's speed, for tests and for studying the guidance law apart from the computer).
DEADLINES = ("enforce", "count")
_clock = time.perf_counter  # the wall clock the period is held against (one name, so that a test can move it)
#: Largest guidance rate [Hz] (a period below a millisecond is no plan any solver meets).
MAX_RATE_HZ = 1000.0


def _state_of(final: dict[str, float]) -> InitialState:
    """The plant's state at the end of a flight as an InitialState (to fly on from it)."""
    return InitialState(x_m=final["x_m"], y_m=final["y_m"], h_m=final["h_m"], speed_mps=final["speed_mps"],
                        heading_rad=final["heading_rad"],
                        flight_path_rad=float(np.clip(final["flight_path_rad"], -math.pi / 2, math.pi / 2)),
                        bank_rad=final["bank_rad"], mass_kg=final["mass_kg"])


def _mach(traj: Any, problem: Problem) -> float:
    """Mach number at the last sample of a flight (for a terminal ``mach`` condition)."""
    p = problem.aircraft.params()
    n = len(traj) - 1
    return float(path_quantities(traj.h_m[n:], traj.speed_mps[n:], traj.mass_kg[n:], np.zeros(1), np.ones(1),
                                 p)["mach"][-1])


def fly_guided(problem: "str | os.PathLike[str] | Problem", *, rate_hz: float = 10.0,
               disturbance: Disturbance | None = None, seed: int | None = 0, mode: str = "rti",
               rti_iterations: int = 1, deadline: str = "enforce", min_horizon_s: float | None = None,
               step_s: float | None = None, compile: bool = True, tol: float | None = None,
               nominal: Any = None) -> GuidedFlight:
    """Fly ``problem`` closed loop, re-planning the remaining problem ``rate_hz`` times a second.

    Parameters
    ----------
    problem : str, path or Problem
        A registered name, a problem TOML file or a Problem (collocation, no interior point).
    rate_hz : float
        Re-planning rate (> 0); the period is 1 / rate_hz.
    disturbance : Disturbance, optional
        How the plant departs from the plan's model (default: none).
    seed : int, optional
        Seed of the disturbance's random initial error.
    mode : {"rti", "full"}
        ``rti_iterations`` IPOPT iterations per cycle (real-time iteration: the iterate is flown whatever
        IPOPT's status, if finite; the default, the one that met a 0.1 s period on a loaded 2-core
        machine), or each re-solve to convergence.
    deadline : {"enforce", "count"}
        See :data:`DEADLINES`.
    min_horizon_s : float, optional
        No re-plan with less than this left (default two periods).
    step_s : float, optional
        The plant's RK4 step (default the problem's re-simulation step, at most the period).
    compile : bool
        The NLP compiled to C (cached; the first run of a problem compiles for seconds).
    tol : float, optional
        IPOPT's tolerance of the re-solves (default the problem's).
    nominal : Solution, optional
        The still-air optimum to start from (default: ``solve(problem, compile=compile)``).

    Returns
    -------
    GuidedFlight

    Raises
    ------
    ConfigError, UnknownNameError, NonFiniteError
        A bad rate, mode, seed or option; an unknown problem; a nominal that is not solved.
    """
    rate = positive_float(rate_hz, "rate_hz", ConfigError)
    if rate > MAX_RATE_HZ:
        raise ConfigError(f"rate_hz: {rate:g} Hz is above {MAX_RATE_HZ:g} Hz")
    choose("mode", mode, MODES, "guidance mode")
    choose("deadline", deadline, DEADLINES, "deadline rule")
    if isinstance(rti_iterations, bool) or not isinstance(rti_iterations, int) or not 1 <= rti_iterations <= 1000:
        raise ConfigError(f"rti_iterations: an integer from 1 to 1000, got {rti_iterations!r}")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0):
        raise ConfigError(f"seed: a non-negative integer, got {seed!r}")
    dist = Disturbance() if disturbance is None else disturbance
    if not isinstance(dist, Disturbance):
        raise ConfigError(f"disturbance: expected a Disturbance, got {type(dist).__name__}")
    period = 1.0 / rate
    horizon = 2.0 * period if min_horizon_s is None else finite_float(min_horizon_s, "min_horizon_s", ConfigError)
    if horizon < 0:
        raise ConfigError(f"min_horizon_s: must be >= 0, got {horizon:g}")
    pr = load_problem(problem).checked()
    if pr.interior:
        raise ConfigError(f"problem {pr.name!r}: guidance does not re-plan problems with an interior point")
    step = min(float(pr.solver_option("resim_step_s")) if step_s is None
               else positive_float(step_s, "step_s", ConfigError), period)
    t_setup = time.perf_counter()
    nom = solve(pr, compile=compile) if nominal is None else nominal
    if getattr(nom, "problem", None) != pr.name:
        raise ConfigError(f"nominal: expected a Solution of problem {pr.name!r}, got "
                          f"{getattr(nom, 'problem', type(nom).__name__)!r}")
    if nom.status != "solved":
        raise ConfigError(f"problem {pr.name!r}: the still-air optimum is {nom.status!r} ({nom.message}); "
                          "guidance starts from a solved nominal")
    if tol is not None:
        tol = positive_float(tol, "tol", ConfigError)
    pn = ParametricNLP(pr, nom, compile=compile, tol=tol)
    bank0 = nom.details.get("parameters", {}).get("initial_bank_rad")
    ini_nom = pr.initial if bank0 is None else replace(pr.initial, bank_rad=float(bank0))
    ini_nom = replace(ini_nom, mass_kg=pr.mass_kg)
    plan0 = pn.solve(pn.state_vector(ini_nom), 0.0, pn.start_from_solution(nom))
    if plan0.status != "converged":
        raise ConfigError(f"problem {pr.name!r}: the parametric NLP from the nominal state did not converge "
                          f"({plan0.ipopt_status})")
    setup_s = time.perf_counter() - t_setup
    ini_true, init_error = dist.initial_state(ini_nom, None if seed is None else int(seed))
    plant_opts = dist.plant_options()
    form = pn.formulation
    ev = ("mass",)
    # turbulence is one frozen field flown piece by piece: each period continues at the air distance
    # already flown (the open loop flies the same field from its start in one piece)
    turbulence = plant_opts.pop("turbulence", None)
    flown_m = 0.0

    def plant(state: Any, sched: Any, duration: float, n: int, t0: float) -> Any:
        nonlocal flown_m
        if turbulence is None:
            return simulate(form, pr.aircraft, state, sched, duration, duration / n, t0_s=t0, events=ev,
                            **plant_opts)
        seg = simulate(form, pr.aircraft, state, sched, duration, duration / n, t0_s=t0, events=ev,
                       turbulence=turbulence, turbulence_start_m=flown_m, **plant_opts)
        flown_m += float(path_of(seg.t_s, seg.speed_mps, seg.heading_rad, float(seg.t_s[-1]))[1][-1])
        return seg

    # open loop: the still-air optimum flown in the same air
    nom_sched = control_schedule(nom.t_s, nom.controls, tuple(nom.control_names), bounds=pn.tr.control_bounds_si())
    n_ol = max(1, math.ceil(nom.final_time_s / step))
    open_loop = simulate(form, pr.aircraft, ini_true, nom_sched, nom.final_time_s, nom.final_time_s / n_ol,
                         events=ev, **plant_opts, **({} if turbulence is None else {"turbulence": turbulence}))

    current, current_index = plan0, 0
    plans: list[Plan] = [plan0]
    cycles: list[Cycle] = []
    segments = []
    state, t, k = ini_true, 0.0, 0
    max_iter = rti_iterations if mode == "rti" else None
    limit = period if deadline == "enforce" else None
    while True:
        sched = pn.schedule(current)
        t_next = (k + 1) * period  # (not a running sum: no drift of the sample times)
        if current.end_s - t_next < horizon:  # the rest of the last plan, flown to its end
            rest = current.end_s - t
            if rest > 1e-9:
                n = max(1, math.ceil(rest / step - 1e-9))
                segments.append(plant(state, sched, rest, n, t))
            break
        c_start, c_cpu = _clock(), time.process_time()
        n = max(1, round(period / step))
        pred = simulate(form, pr.aircraft, state, sched, period, period / n, t0_s=t, events=ev)
        x_pred = pn.state_vector(_state_of(pred.final()))
        w0, lam_x, lam_g = pn.shifted_start(current, t_next)
        new = pn.solve(x_pred, t_next, w0, lam_x0=lam_x, lam_g0=lam_g, max_iter=max_iter, max_wall_time_s=limit)
        cycle_s, cycle_cpu_s = _clock() - c_start, time.process_time() - c_cpu
        seg = plant(state, sched, period, n, t)
        segments.append(seg)
        good = new.status == "converged" or (mode == "rti" and new.status == "budget exhausted"
                                             and bool(np.all(np.isfinite(new.nlp_vector))))
        walltime = new.ipopt_status == "Maximum_WallTime_Exceeded"  # stopped at the period: late, not failed
        late = cycle_s > period or walltime
        used = good and not (late and deadline == "enforce")
        # deadline "count": a late plan is flown and counted late
        reason = ("late" if walltime else "failed") if not good else ("late" if late else "")
        cycles.append(Cycle(t_s=t, plan_start_s=t_next, solve_s=new.solve_s, cpu_s=new.cpu_s, cycle_s=cycle_s,
                            cycle_cpu_s=cycle_cpu_s,
                            status=new.status, ipopt_status=new.ipopt_status, iterations=new.iterations, used=used,
                            reason=reason, planned_end_s=new.end_s if used else current.end_s,
                            flown_plan=len(plans) if used else current_index))
        if used:
            current, current_index = new, len(plans)
            plans.append(new)
        if seg.status != "completed":
            break
        state, t, k = _state_of(seg.final()), t_next, k + 1
    flown = join_segments(segments)
    terminal = terminal_errors(pr, flown.final(), _mach(flown, pr))
    ol_terminal = terminal_errors(pr, open_loop.final(), _mach(open_loop, pr))

    def meets(traj: Any, rows: dict[str, Any]) -> bool:
        return traj.status == "completed" and all(r["error"] <= r["tolerance"] for r in rows.values())

    settings = {"rate_hz": rate, "mode": mode, "rti_iterations": rti_iterations if mode == "rti" else None,
                "deadline": deadline, "tol": pn.tol, "min_horizon_s": horizon, "step_s": step, "seed": seed, "compile": compile,
                "disturbance": dist.as_dict(), "setup_s": setup_s, "nlp_setup_s": pn.setup_s,
                "compiled": pn.compiled, "intervals": int(pn.tr.n_int),
                "nominal_solve": {"status": nom.status, "final_time_s": nom.final_time_s,
                                  "iterations": nom.iterations}}
    return GuidedFlight(problem=pr.name, formulation=form, mode=mode, period_s=period, trajectory=flown,
                        open_loop=open_loop, plans=plans, cycles=cycles, terminal=terminal,
                        open_loop_terminal=ol_terminal, ok=meets(flown, terminal),
                        open_loop_ok=meets(open_loop, ol_terminal), nominal_final_time_s=float(nom.final_time_s),
                        initial_error=init_error, state_names=tuple(pn.tr.st.names),
                        control_names=tuple(pn.tr.ct.names), settings=settings)

"""Dymos baseline for the minimum-time-to-climb benchmark.

``run_dymos_min_time_climb`` builds and solves Dymos's own min-time-climb example (the
problem of ``dymos/examples/min_time_climb/test/test_ex_min_time_climb.py``, function
``min_time_climb``) with the aircraft ODE shipped with Dymos
(``dymos.examples.min_time_climb.min_time_climb_ode.MinTimeClimbODE``, imported, not copied),
so that the project's own direct-collocation optimizer (CasADi + IPOPT) can be timed against
it in the same run.  The set-up follows that test line by line (states, scaling, bounds,
boundary and path constraints, initial guess), except:

- driver: OpenMDAO's ``ScipyOptimizeDriver`` with SLSQP (and total-derivative coloring,
  as the test declares), instead of ``pyOptSparseDriver`` with IPOPT/SNOPT: pyoptsparse
  cannot be installed here;
- no ``check=True``, ``check_partials`` or ``simulate``: those are the test's diagnostics, not
  part of setting up or solving the problem;
- left out what the test marks "unnecessary but included to test capability": the path
  constraints on alpha (already a bound on the control) and on time / time_phase (already
  bounded by the duration), and the extra timeseries outputs (``aero.*``, thrust, m_dot,
  the Mach rate).

Timing (``time.perf_counter``): ``setup_s`` is building the ``om.Problem`` (driver, trajectory,
phase, states, constraints), ``Problem.setup`` and setting the initial guess; ``solve_s`` is
``dymos.run_problem`` (final set-up, coloring, SLSQP iterations, recording the final case);
``total_s`` is the two together.  Importing dymos/openmdao is outside the timing.  All file
output (reports, coloring files, the ``dymos_solution.db`` recorder, ``*_out`` folders) goes
to a temporary directory that is removed afterwards; OpenMDAO reports are switched off.

BLAS threads: by default the run holds OpenBLAS (numpy's and SciPy's) to one thread with
threadpoolctl.  On this 2-core machine, with anything else running, OpenBLAS's default two
threads made the same solves slower and erratic (GL 12x3: 1.9 to 18 s; GL 30x3: 3.7 to
76 s; Radau 15x3: 3.3 to 43 s), while one thread gave GL 12x3 1.4-1.8 s, GL 30x3 3.1-3.7 s
and Radau 15x3 2.2-3.2 s (same optima; SLSQP took 35/39/37 iterations against 39/43/40).
The matrices here (a few hundred rows: DirectSolver's LU, SLSQP's dense QP) are too small
to gain from threads.  Pass ``blas_threads=None`` to leave the threads alone.

How Dymos's problem differs from Bryson's
=========================================
Bryson's problem here means the F-4 minimum-time-to-climb of Bryson, Desai & Hoffman,
J. Aircraft 6(6), 1969 (the project's ``src/allattitude/flight/data/f4_bryson1969.toml``):
tabulated CL_alpha, CD0, eta versus Mach and a tabulated maximum thrust versus (Mach,
altitude), S = 530 ft^2, Isp = 1600 s, W0 = 42,000 lb, climbing from sea level at M 0.38
(h0 = 0, V0 = 424.26 ft/s = 129.31 m/s, gamma0 = 0) to h = 65,600 ft = 19,994.88 m, M 1.0
(V = 968.15 ft/s = 295.09 m/s), gamma = 0, with the angle of attack unbounded.  Read from
the installed Dymos 1.15.1 sources (paths relative to ``site-packages/dymos/``):

1. Start and end states -- ``examples/min_time_climb/test/test_ex_min_time_climb.py``:
   h0 = 100 m (not 0), V0 = 135.964 m/s (446.08 ft/s, M 0.40 at 100 m; not M 0.38),
   m0 = 19,030.468 kg (= 41,955.0 lb, not 42,000 lb), gamma0 = 0, r0 = 0; final
   h = 20,000 m (65,616.8 ft, not 65,600 ft), Mach = 1.0 (a constraint on the ODE's Mach,
   not on V), gamma = 0.  S = 49.2386 m^2 (530 ft^2) and Isp = 1600 s are Bryson's;
   throttle is a fixed parameter 1.0 (full thrust).
2. Aerodynamics are smooth analytic fits, not Bryson's tables -- ``examples/min_time_climb/
   aero/cd0_comp.py``, ``cla_comp.py``, ``kappa_comp.py`` (tanh / sech^2 curves below
   M 1.15, straight lines above):
   CD0 = 0.013 + 0.0144 (1 + tanh((M - 0.98)/0.06)), above M 1.15 minus 0.011 (M - 1.15);
   CLa = 3.44 + sech^2((M - 1)/0.06), above M 1.15 minus (0.96/0.63)(M - 1.15);
   kappa (Bryson's eta) = 0.54 + 0.15 (1 + tanh((M - 0.9)/0.06)), above M 1.15 plus
   0.14 (M - 1.15).
   The fits pass near but not through the table points: e.g. eta(0.9) = 0.69 vs 0.75,
   eta(1.0) = 0.83 vs 0.79, CLa(1.8) = 2.48 vs 2.44.  The drag polar itself is Bryson's
   form, CD = CD0 + kappa CLa alpha^2, CL = CLa alpha (``cd_comp.py``, ``cl_comp.py``).
3. Thrust table -- ``examples/min_time_climb/prop/max_thrust_comp.py`` (``THR_DATA``,
   interpolated by ``om.MetaModelStructuredComp`` with method='cubic', extrapolate=True,
   set in ``prop/prop.py``): the same 10 x 10 grid (Mach 0..1.8 by 0.2; h = 0, 5, 10, 15,
   20, 25, 30, 40, 50, 70 kft), but its values are not Bryson's: they look like a smooth
   surface fit evaluated at the grid points (e.g. 26,880.064 lbf).  Against the project's
   Bryson table: median |difference| 1.1 % on the cells the paper prints, mostly within a
   few hundred lbf at M 0.4-1.2 below 50 kft, but 30,210 vs 24,200 lbf at M 0 / sea level,
   38,548 vs 35,200 at M 1.6 / 5 kft, 39,683 vs 45,700 at M 1.8 / 10 kft, and at 70 kft
   2,481 vs 3,100 at M 1.8 and negative thrust for M <= 0.6 (-5,277 lbf at M 0).  Bryson's
   own 70 kft row (100 ... 3,100 lbf) is left commented out in that file.  The thrust acts
   along the body axis (T cos alpha, T sin alpha) and m_dot = -T/(g0 Isp), both as in Bryson
   (``models/eom/flight_path_eom_2d.py``, ``prop/mdot_comp.py``).
4. Bounds that Bryson's problem does not have -- the test file: alpha is a control bounded
   to -8 <= alpha <= +8 deg (also repeated as a path constraint), with continuous rate
   (``rate_continuity=True``); path constraints 100 <= h <= 20,000 m and
   0.1 <= M <= 1.8; state bounds h in [0, 20,000] m, v >= 10 m/s, gamma in [-1.5, 1.5] rad,
   m in [10, 1e5] kg; duration in [50, 400] s.
5. Atmosphere and gravity -- ``models/atmosphere/atmos_1976.py`` (``USatm1976Comp``,
   ``h_def='geodetic'`` in ``examples/min_time_climb/min_time_climb_ode.py``): US Standard
   Atmosphere 1976 from a table interpolated by Akima splines, with the altitude state taken
   as geodetic and converted to geopotential (z = R0 h / (R0 + h)); speed of sound from
   gamma = 1.4, R = 1716.49 ft lbf/(slug R).  Bryson used the 1962 US Standard Atmosphere
   (the same below 20 km).  Gravity is constant g = 9.80665 m/s^2
   (``models/eom/flight_path_eom_2d.py``), flat non-rotating Earth, as in Bryson.

Dymos's own test accepts t_f = 321 s +- 2 % (with IPOPT).  Measured here with SLSQP, one BLAS
thread, total set-up + solve (dymos 1.15.1, openmdao 3.45.1): GL 12x3 (36 nodes) t_f =
325.78 s in 1.5 s; GL 30x3 (90 nodes) 324.70 s in 3.7 s; Radau 15x3 (60 nodes) 325.08 s in
2.8 s; all converged, with final h = 20,000 m, M = 1.000, gamma = 0.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
import time
import warnings
from collections.abc import Iterator
from typing import Any

_TRANSCRIPTIONS = ("gauss-lobatto", "radau-ps")


@contextlib.contextmanager
def _quiet_workdir() -> Iterator[str]:
    """Run inside a fresh temporary directory with OpenMDAO reports off; restore afterwards."""
    saved_env = {k: os.environ.get(k) for k in ("OPENMDAO_REPORTS", "OPENMDAO_WORKDIR")}
    saved_cwd = os.getcwd()
    with tempfile.TemporaryDirectory(prefix="dymos-baseline-") as tmp:
        os.environ["OPENMDAO_REPORTS"] = "0"
        os.environ["OPENMDAO_WORKDIR"] = tmp
        os.chdir(tmp)
        try:
            yield tmp
        finally:
            os.chdir(saved_cwd)
            for k, v in saved_env.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v


@contextlib.contextmanager
def _blas_limit(threads: int | None) -> Iterator[int | None]:
    """Cap BLAS/LAPACK threads (threadpoolctl) for the block; yields the cap applied or None."""
    if threads is None:
        yield None
        return
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        yield None
        return
    with threadpool_limits(limits=threads, user_api="blas"):
        yield threads


def _import_dymos() -> tuple[Any, Any, Any] | str:
    """(dymos, openmdao.api, MinTimeClimbODE), or the reason they cannot be imported."""
    try:
        with warnings.catch_warnings():
            import openmdao.utils.om_warnings  # noqa: F401  (installs OpenMDAO's own filters)

            warnings.simplefilter("ignore")  # then silence its import-time deprecation notices
            import dymos as dm
            import openmdao.api as om
            from dymos.examples.min_time_climb.min_time_climb_ode import MinTimeClimbODE
    except ImportError as exc:  # the 'bench' extra is not installed
        return f"dymos/openmdao not importable ({exc}); install the 'bench' extra"
    return dm, om, MinTimeClimbODE


def run_dymos_min_time_climb(
    transcription: str = "gauss-lobatto",
    num_segments: int = 12,
    order: int = 3,
    *,
    blas_threads: int | None = 1,
) -> dict:
    """Build and solve Dymos's min-time-climb example with SLSQP, timed end to end.

    ``transcription`` is 'gauss-lobatto' or 'radau-ps' (as in the Dymos test);
    ``num_segments`` and ``order`` set the grid.  ``blas_threads`` caps the BLAS/LAPACK
    threads during the run (threadpoolctl; None leaves them as they are).  Returns a dict
    with ``available``
    (False plus ``reason`` when dymos cannot be imported), the versions, the grid,
    ``final_time_s``, ``success``, ``setup_s``, ``solve_s``, ``total_s``, ``iterations``
    (SLSQP major iterations), ``blas_threads`` (as applied; None if not capped) and the
    final h, Mach and gamma.
    """
    if transcription not in _TRANSCRIPTIONS:
        raise ValueError(f"transcription must be one of {_TRANSCRIPTIONS}, not {transcription!r}")
    if num_segments < 1 or order < 2:
        raise ValueError(f"need num_segments >= 1 and order >= 2, got {num_segments}, {order}")
    mods = _import_dymos()
    if isinstance(mods, str):
        return {"available": False, "reason": mods}
    dm, om, MinTimeClimbODE = mods
    import openmdao

    with _quiet_workdir(), warnings.catch_warnings(), _blas_limit(blas_threads) as applied:
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        p = om.Problem(model=om.Group(), reports=False)
        p.driver = om.ScipyOptimizeDriver(optimizer="SLSQP", maxiter=500, tol=1e-6, disp=False)
        p.driver.declare_coloring(show_summary=False)

        if transcription == "gauss-lobatto":
            tx = dm.GaussLobatto(num_segments=num_segments, order=order)
        else:
            tx = dm.Radau(num_segments=num_segments, order=order)

        traj = dm.Trajectory()
        phase = dm.Phase(ode_class=MinTimeClimbODE, transcription=tx)
        traj.add_phase("phase0", phase)
        p.model.add_subsystem("traj", traj)

        phase.set_time_options(fix_initial=True, duration_bounds=(50, 400), duration_ref=100.0)
        phase.add_state("r", fix_initial=True, lower=0, upper=1.0e6, ref=1.0e3,
                        defect_ref=1.0e3, units="m", rate_source="flight_dynamics.r_dot")
        phase.add_state("h", fix_initial=True, lower=0, upper=20000.0, ref=20_000,
                        defect_ref=20_000, units="m", rate_source="flight_dynamics.h_dot",
                        targets=["h"])
        phase.add_state("v", fix_initial=True, lower=10.0, ref=1.0e2, defect_ref=1.0e2,
                        units="m/s", rate_source="flight_dynamics.v_dot", targets=["v"])
        phase.add_state("gam", fix_initial=True, lower=-1.5, upper=1.5, ref=1.0,
                        defect_ref=1.0, units="rad", rate_source="flight_dynamics.gam_dot",
                        targets=["gam"])
        phase.add_state("m", fix_initial=True, lower=10.0, upper=1.0e5, ref=10_000,
                        defect_ref=10_000, units="kg", rate_source="prop.m_dot", targets=["m"])
        phase.add_control("alpha", units="deg", lower=-8.0, upper=8.0, scaler=1.0,
                          rate_continuity=True, rate_continuity_scaler=100.0,
                          rate2_continuity=False, targets=["alpha"])
        phase.add_parameter("S", val=49.2386, units="m**2", opt=False, targets=["S"])
        phase.add_parameter("Isp", val=1600.0, units="s", opt=False, targets=["Isp"])
        phase.add_parameter("throttle", val=1.0, opt=False, targets=["throttle"])

        phase.add_boundary_constraint("h", loc="final", equals=20000, scaler=1.0e-3)
        phase.add_boundary_constraint("aero.mach", loc="final", equals=1.0)
        phase.add_boundary_constraint("gam", loc="final", equals=0.0)
        phase.add_path_constraint(name="h", lower=100.0, upper=20000, ref=20000)
        phase.add_path_constraint(name="aero.mach", lower=0.1, upper=1.8)
        phase.add_objective("time", loc="final", ref=1.0)

        p.model.linear_solver = om.DirectSolver()
        p.setup(check=False)

        phase.set_time_val(initial=0.0, duration=350.0)
        phase.set_state_val("r", [0.0, 111319.54])
        phase.set_state_val("h", [100.0, 20000.0])
        phase.set_state_val("v", [135.964, 283.159])
        phase.set_state_val("gam", [0.0, 0.0])
        phase.set_state_val("m", [19030.468, 16841.431])
        phase.set_control_val("alpha", [0.0, 0.0])
        t1 = time.perf_counter()

        failed = dm.run_problem(p, run_driver=True, simulate=False, make_plots=False)
        t2 = time.perf_counter()

        result = getattr(p.driver, "_scipy_optimize_result", None)  # scipy's OptimizeResult
        success = bool(getattr(result, "success", not failed)) and not failed
        iterations = getattr(result, "nit", None)
        num_nodes = int(tx.grid_data.num_nodes)
        ts = "traj.phase0.timeseries."
        out = {
            "available": True,
            "dymos_version": dm.__version__,
            "openmdao_version": openmdao.__version__,
            "transcription": transcription,
            "num_segments": num_segments,
            "order": order,
            "num_nodes": num_nodes,
            "optimizer": "SLSQP (OpenMDAO ScipyOptimizeDriver)",
            "final_time_s": float(p.get_val(ts + "time")[-1, 0]),
            "success": success,
            "setup_s": t1 - t0,
            "solve_s": t2 - t1,
            "total_s": t2 - t0,
            "iterations": int(iterations) if iterations is not None else None,
            "blas_threads": applied,
            "final_h_m": float(p.get_val(ts + "h", units="m")[-1, 0]),
            "final_mach": float(p.get_val(ts + "mach")[-1, 0]),
            "final_gam_rad": float(p.get_val(ts + "gam", units="rad")[-1, 0]),
        }
    return out

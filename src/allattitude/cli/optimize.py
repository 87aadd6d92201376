"""`allattitude optimize`: solve an optimal-control problem, re-simulate it, write the answer."""

from __future__ import annotations

import sys
from pathlib import Path

import typer

from ._exports import FORMAT_HELP, ORIGIN_HELP, parse_exports, write_exports_of


def register(app: typer.Typer) -> None:
    """Add the ``optimize`` command to ``app``."""

    @app.command("optimize")
    def optimize(
        problem: str = typer.Argument(None, help="A registered problem (see --list) or a problem TOML file."),
        method: str = typer.Option("collocation", "--method",
                                   help="collocation, shooting (nodal points, SQP) or multiple-shooting (nodal "
                                        "points, the state continued across segments, IPOPT)."),
        segments: int = typer.Option(None, "--segments", metavar="K",
                                     help="multiple-shooting: shooting segments, 1 to the nodal points (default 8)."),
        interpolation: str = typer.Option("linear", "--interpolation",
                                          help="shooting: linear or cubic interpolation of the nodal controls."),
        formulation: str = typer.Option(None, "--formulation", help="Formulation (default: the problem's)."),
        nodes: int = typer.Option(None, "--nodes",
                                  help="Collocation intervals of the first mesh, or nodal points per control (shooting)."),
        guess: str = typer.Option(None, "--guess",
                                  help="energy, straight, collocation (shooting: start from the problem's collocation "
                                       "optimum), maneuver:NAME (a library maneuver, fly --list) or scenario:FILE.toml "
                                       "(flown from the problem's initial state); default: the problem's."),
        refine: int = typer.Option(None, "--refine", help="Mesh-refinement passes at most (default: the problem's, else 2)."),
        max_time: float = typer.Option(None, "--max-time", metavar="S",
                                       help="Wall-time budget in seconds; a run that uses it up ends 'budget exhausted'."),
        out: Path = typer.Option(Path("optimize-out"), "--out", help="Output directory."),
        compile_: bool = typer.Option(None, "--compile/--no-compile",
                                      help="Compile the NLP (collocation) or the shooting map to C with the system compiler (cached)."),
        figures: bool = typer.Option(True, "--figures/--no-figures", help="Write states/controls/3-D path PNGs."),
        list_: bool = typer.Option(False, "--list", help="List the registered problems and exit."),
        formats: str = typer.Option("csv", "--format", help=FORMAT_HELP),
        origin: str = typer.Option(None, "--origin", metavar="LAT,LON", help=ORIGIN_HELP),
        wind: str = typer.Option(None, "--wind", metavar="FILE.toml|model=NAME,KEY=V,...",
                                 help="Solve in this deterministic wind instead of the problem's: a TOML file with a "
                                      "[wind] table, or its keys inline, e.g. model=uniform,speed_mps=20,from_deg=90 "
                                      "(collocation; docs/air.md)."),
    ) -> None:
        """Solve PROBLEM and write OUT/solution.json, OUT/trajectory.csv and figures.

        Exit status 0 when solved (IPOPT converged and the re-simulation meets every condition),
        1 when not, 2 for bad input.
        """
        from ..errors import InputError
        from ..optimize import get_problem, list_problems, solve
        from .._output import check_target, output_dir

        if list_:
            for name in list_problems():
                typer.echo(f"{name}: {get_problem(name).description}")
            return
        if problem is None:
            raise InputError("optimize: give a problem name or a TOML file (--list shows the problems)")
        if refine is not None and refine < 0:
            raise InputError(f"--refine: must be >= 0, got {refine}")
        exports, export_options = parse_exports(formats, origin)
        air = None
        if wind is not None:
            from ..optimize import load_problem
            from .guide import parse_wind

            air = parse_wind(wind, load_problem(problem).initial.speed_mps)
        check_target(out)  # an unusable --out fails now, not after the solve
        from rich.console import Console

        console = Console(stderr=True)
        with console.status(f"optimizing {problem} ...") as status:
            def progress(it: int, obj: float, inf: float) -> None:
                status.update(f"{problem}: {'SQP' if method == 'shooting' else 'IPOPT'} iteration {it:4d}  "
                              f"objective {obj:.6g}  infeasibility {inf:.2e}")

            sol = solve(problem, method=method, formulation=formulation, nodes=nodes, guess=guess, refine=refine,
                        interpolation=interpolation, compile=compile_, max_time_s=max_time, progress=progress,
                        segments=segments, wind=air)
        with output_dir(out, command=f"optimize {problem}") as tmp:  # one run's files, whole (docs/cli.md)
            paths = {k: str(out / Path(v).relative_to(tmp)) for k, v in sol.to_dir(tmp).items()}
            for name in write_exports_of(sol.sampled_trajectory(), tmp, exports, export_options,  # as trajectory.csv
                                         f"{sol.problem} - {sol.formulation}"):
                paths[name] = str(out / name)
            if figures:
                from ..report.optimize_figures import draw_solution

                paths.update({p.name: str(out / p.relative_to(tmp)) for p in draw_solution(sol, tmp)})
        if sol.details.get("proof"):
            typer.echo(f"{sol.problem}: {sol.status} (proved before any NLP was solved)")
        elif sol.resimulation is None:  # the solver did not converge: its last iterate is no answer
            typer.echo(f"{sol.problem}: {sol.status} after {sol.iterations} iterations, {sol.solve_time_s:.2f} s")
        else:
            typer.echo(f"{sol.problem}: {sol.status} - t_f = {sol.final_time_s:.3f} s, objective "
                       f"{sol.objective:.6g}, {sol.iterations} iterations, {sol.solve_time_s:.2f} s")
        typer.echo(sol.message)
        for p in paths.values():
            typer.echo(str(p))
        if not sol.solved:
            sys.stdout.flush()
            raise typer.Exit(1)

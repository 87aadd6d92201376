"""``allattitude guide``: fly a problem closed loop, re-planning the rest in flight (issue 21 item 4).

Usage::

    allattitude guide PROBLEM|FILE.toml [--rate HZ] [--seed S] [--mode rti|full] [--thrust-factor F]
                      [--initial-error KEY=V,...] [--initial-sigma KEY=V,...] [--wind FILE.toml|KEY=V,...]
                      [--turbulence light|moderate|severe]
                      [--out DIR]

Writes ``DIR/trajectory.csv`` (the guided flight), ``DIR/open_loop.csv`` (the still-air optimum flown
open loop in the same disturbance), ``DIR/plans.parquet`` (every plan's collocation points),
``DIR/guidance.json`` (per cycle: time, solve time, status, iterations; the terminal miss of both
flights, late and failed cycles) and figures.  Exit status 0 when the guided flight meets every
terminal condition within the problem's tolerance, 1 when it does not, 2 for bad input.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Optional

import typer

from ..errors import ConfigError

__all__ = ["register", "parse_pairs", "parse_wind"]


def parse_pairs(text: Optional[str], option: str) -> dict[str, float]:
    """``"speed_mps=5,heading_deg=3"`` -> ``{"speed_mps": 5.0, "heading_deg": 3.0}`` (ConfigError naming
    ``option`` otherwise; the keys are checked by :class:`~allattitude.guidance.Disturbance`)."""
    out: dict[str, float] = {}
    if not text:
        return out
    for part in text.split(","):
        key, eq, value = part.strip().partition("=")
        if not eq or not key.strip():
            raise ConfigError(f"{option}: expected KEY=VALUE[,KEY=VALUE...], got {part.strip()!r}")
        try:
            out[key.strip()] = float(value)
        except ValueError:
            raise ConfigError(f"{option}: {key.strip()}: expected a number, got {value!r}") from None
    return out


def parse_wind(text: str, default_airspeed_mps: float) -> object:
    """The wind model of ``--wind``: a TOML file with a ``[wind]`` table, or the table's keys inline
    (``model=uniform,speed_mps=20,from_deg=90``), read by :func:`allattitude.air.config.wind_from_table`
    (a gust without ``airspeed_mps`` takes ``default_airspeed_mps``)."""
    from ..air.config import wind_from_table
    from ..tomlio import loads, read_text_file

    if text.endswith(".toml"):
        doc = loads(read_text_file(text, "--wind"), text)
        if "wind" not in doc:
            raise ConfigError(f"--wind {text}: the file has no [wind] table")
        return wind_from_table(doc["wind"], where=text, default_airspeed_mps=default_airspeed_mps)
    table: dict[str, object] = {}
    for part in text.split(","):
        key, eq, value = part.strip().partition("=")
        if not eq or not key.strip():
            raise ConfigError(f"--wind: expected FILE.toml or model=NAME,KEY=VALUE..., got {part.strip()!r}")
        try:
            table[key.strip()] = float(value)
        except ValueError:
            table[key.strip()] = value.strip()  # model, shape: names
    return wind_from_table(table, where="--wind", default_airspeed_mps=default_airspeed_mps)


def register(app: typer.Typer) -> None:
    """Add the ``guide`` command to ``app``."""

    @app.command("guide")
    def guide(
        problem: str = typer.Argument(None, help="A registered problem (optimize --list) or a problem TOML file."),
        rate: float = typer.Option(10.0, "--rate", metavar="HZ", help="Re-planning rate (Hz)."),
        seed: int = typer.Option(0, "--seed", help="Seed of the random initial error (--initial-sigma)."),
        mode: str = typer.Option("rti", "--mode", help="rti (a fixed IPOPT iteration budget per cycle: real-time "
                                                       "iteration) or full (each re-solve converged)."),
        rti_iterations: int = typer.Option(1, "--rti-iterations", metavar="N", help="rti: IPOPT iterations per cycle."),
        deadline: str = typer.Option("enforce", "--deadline",
                                     help="enforce (a re-solve longer than the period is not flown) or count "
                                          "(counted late, flown all the same)."),
        thrust_factor: float = typer.Option(1.0, "--thrust-factor", metavar="F",
                                            help="The flown aircraft's thrust and fuel flow times F (the plan's model: 1)."),
        initial_error: str = typer.Option(None, "--initial-error", metavar="KEY=V,...",
                                          help="Initial-state error (h_m, speed_mps, heading_deg, flight_path_deg, "
                                               "bank_deg, x_m, y_m, mass_kg)."),
        initial_sigma: str = typer.Option(None, "--initial-sigma", metavar="KEY=V,...",
                                          help="Standard deviations of a seeded random initial error (same keys)."),
        wind: str = typer.Option(None, "--wind", metavar="FILE.toml|model=NAME,KEY=V,...",
                                 help="Wind the flown aircraft meets (the plans are made in still air): a TOML file "
                                      "with a [wind] table, or its keys inline, e.g. model=uniform,speed_mps=20,"
                                      "from_deg=90 (docs/air.md)."),
        turbulence: str = typer.Option(None, "--turbulence", metavar="light|moderate|severe",
                                       help="Dryden turbulence the flown aircraft meets (MIL-F-8785C intensities, "
                                            "seeded by --seed; docs/air.md); the open loop flies the same field."),
        tol: float = typer.Option(None, "--tol", help="IPOPT tolerance of the re-solves (default: the problem's)."),
        out: Path = typer.Option(Path("guide-out"), "--out", help="Output directory."),
        compile_: bool = typer.Option(True, "--compile/--no-compile", help="Compile the NLP to C (cached)."),
        figures: bool = typer.Option(True, "--figures/--no-figures", help="Write the figures."),
    ) -> None:
        """Fly PROBLEM closed loop in a disturbance and write OUT/guidance.json, trajectories, plans, figures.

        Exit status 0 when the guided flight meets the terminal conditions within tolerance, 1 when it
        does not, 2 for bad input.
        """
        from .._output import check_target, output_dir
        from ..errors import InputError
        from ..guidance import Disturbance, fly_guided
        from ..optimize import load_problem

        if problem is None:
            raise InputError("guide: give a problem name or a TOML file (optimize --list shows the problems)")
        options: dict[str, object] = {}
        if wind is not None:
            options["wind"] = parse_wind(wind, load_problem(problem).initial.speed_mps)
        if turbulence is not None:
            from ..air import DrydenTurbulence

            options["turbulence"] = DrydenTurbulence(intensity=turbulence, seed=seed)
        dist = Disturbance(initial_offset=parse_pairs(initial_error, "--initial-error"),
                           initial_sigma=parse_pairs(initial_sigma, "--initial-sigma"), thrust_factor=thrust_factor,
                           simulate_options=options)
        check_target(out)  # an unusable --out fails now, not after the flight
        g = fly_guided(problem, rate_hz=rate, disturbance=dist, seed=seed, mode=mode, rti_iterations=rti_iterations,
                       deadline=deadline, compile=compile_, tol=tol)
        with output_dir(out, command=f"guide {problem}") as tmp:
            paths = {k: str(out / Path(v).relative_to(tmp)) for k, v in g.to_dir(tmp).items()}
            if figures:
                from ..report.guidance_figures import draw_guidance

                paths.update({p.name: str(out / p.relative_to(tmp)) for p in draw_guidance(g, g.plan_columns(), tmp)})
        st = g.solve_time_summary()
        typer.echo(f"{g.problem}: guided {'within' if g.ok else 'OUTSIDE'} tolerance at t = "
                   f"{g.trajectory.t_s[-1]:.3f} s; open loop {'within' if g.open_loop_ok else 'OUTSIDE'}")
        for k, v in g.terminal_miss.items():
            typer.echo(f"  {k}: miss {v:.4g} (open loop {g.open_loop_terminal_miss[k]:.4g}, tolerance "
                       f"{g.terminal[k]['tolerance']:g})")
        if g.cycles:
            typer.echo(f"{len(g.cycles)} cycles at {rate:g} Hz ({g.mode}): cycle time median {st['median_cycle_s']:.3f} s, "
                       f"max {st['max_cycle_s']:.3f} s (wall; CPU median {st['median_cpu_s']:.3f} s) against the "
                       f"period {g.period_s:g} s; {g.late_cycles} late, {g.failed_cycles} failed")
        for p in paths.values():
            typer.echo(str(p))
        if not g.ok:
            sys.stdout.flush()
            raise typer.Exit(1)

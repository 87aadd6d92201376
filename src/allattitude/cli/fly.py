"""``allattitude fly``: fly a named maneuver or a scenario file, or write the capability matrix.

Usage::

    allattitude fly --list
    allattitude fly MANEUVER [--formulation F] [--out DIR] [--format csv,parquet,acmi,kml] [--origin LAT,LON]
    allattitude fly --scenario FILE.toml [--formulation F] [--out DIR] [--format ...]
    allattitude fly matrix --out DIR [--quick]

A flight writes ``DIR/trajectory.csv``, ``DIR/summary.json``, ``DIR/time_histories.png``,
``DIR/path_3d.png`` and ``DIR/path_3d.html``; ``--format`` adds ``trajectory.parquet``,
``trajectory.txt.acmi`` and ``trajectory.kml`` (:mod:`allattitude.export`).  ``matrix`` writes ``matrix.json``,
``matrix.md`` and the thesis-finding figures.  Bad input (unknown maneuver or
formulation, a malformed scenario file) is an :class:`~allattitude.errors.AllAttitudeError`:
the root CLI prints one line on stderr and exits with status 2.  A flight that fails or stops
before its duration exits with status 3 (:data:`EXIT_NOT_COMPLETED`), a completed one with 0.
The output folder is written whole or not at all (:mod:`allattitude._output`).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any, Optional

import typer

from ..errors import InputError
from ._exports import FORMAT_HELP, ORIGIN_HELP, echo_exports, parse_exports, write_exports_of

__all__ = ["register"]

MATRIX_KEYWORD = "matrix"


def register(app: typer.Typer) -> None:
    """Add the ``fly`` command to the root app."""

    @app.command("fly")
    def fly(
        maneuver: Optional[str] = typer.Argument(
            None, help="Maneuver name (see --list), or 'matrix' to write the capability matrix."),
        formulation: Optional[str] = typer.Option(
            None, "--formulation", "-f", help="Formulation (default: quaternion, or the scenario's)."),
        out: Path = typer.Option(Path("fly-out"), "--out", "-o", help="Output directory (replaced whole when the run completes)."),
        list_: bool = typer.Option(False, "--list", help="List the maneuvers and formulations, then exit."),
        scenario: Optional[Path] = typer.Option(None, "--scenario", help="Fly a scenario TOML file."),
        quick: bool = typer.Option(False, "--quick", help="matrix only: fewer maneuvers, coarser steps."),
        formats: str = typer.Option("csv", "--format", help=FORMAT_HELP),
        origin: Optional[str] = typer.Option(None, "--origin", metavar="LAT,LON", help=ORIGIN_HELP),
    ) -> None:
        """Fly a named maneuver or a scenario file; `fly matrix` writes the capability matrix.

        Exit status 0 when the flight completed its duration, 3 when it failed or stopped early
        (a formulation's singularity, ground contact, a limit, at t = 0 too; its files are
        written all the same), 2 for bad input, 130 when interrupted (see docs/cli.md).
        """
        if list_:
            from ..flight.simulate import list_formulations
            from ..maneuvers import get_maneuver, list_maneuvers

            typer.echo("maneuvers (class):")
            for n in list_maneuvers():
                m = get_maneuver(n)
                typer.echo(f"  {n:22s} ({m.trajectory_class}) {m.title}")
            typer.echo("formulations: " + ", ".join(list_formulations()))
            return
        if quick and maneuver != MATRIX_KEYWORD:
            raise InputError("fly: --quick applies to 'fly matrix' only")
        exports, export_options = parse_exports(formats, origin)
        if maneuver == MATRIX_KEYWORD and (exports or origin is not None):
            raise InputError("fly matrix: --format and --origin apply to one flight, not to the matrix")
        from .._output import check_target, output_dir

        if scenario is not None or maneuver is not None:
            check_target(out)  # fail before a run of minutes, not after it
        if scenario is not None:
            if maneuver is not None:
                raise InputError("fly: give either MANEUVER or --scenario, not both")
            from ..maneuvers.fly import fly_scenario
            from ..report.flight_outputs import write_flight_outputs

            with output_dir(out, command=f"fly --scenario {scenario}") as tmp:
                flight = fly_scenario(scenario, formulation)
                s = write_flight_outputs(flight, tmp)
                exported = write_exports_of(flight.trajectory, tmp, exports, export_options, flight.title)
            _report(s, out)
            echo_exports(out, exported)
            _exit_for_status(s)
            return
        if maneuver is None:
            raise InputError("fly: missing MANEUVER (or --list, --scenario FILE, 'matrix'); see 'allattitude fly --help'")
        if maneuver == MATRIX_KEYWORD:
            if formulation is not None:
                raise InputError("fly matrix: --formulation does not apply (the matrix flies every formulation)")
            from ..maneuvers.matrix import run_matrix
            from ..report.flight_figures import draw_figures

            with output_dir(out, command="fly matrix" + (" --quick" if quick else "")) as tmp:
                res = run_matrix(tmp, quick=quick)
                draw_figures(res["figures"], tmp)
            counts: dict[str, int] = {}
            for c in res["cells"]:
                counts[c["status"]] = counts.get(c["status"], 0) + 1
            typer.echo(f"capability matrix: {len(res['formulations'])} formulations × {len(res['maneuvers'])} maneuvers: "
                       + ", ".join(f"{v} {k}" for k, v in sorted(counts.items()))
                       + f"; {res['seconds']:.1f} s; wrote {out / 'matrix.json'} and {out / 'matrix.md'}")
            return
        from ..maneuvers.fly import fly_maneuver
        from ..report.flight_outputs import write_flight_outputs

        with output_dir(out, command=f"fly {maneuver}") as tmp:
            flight = fly_maneuver(maneuver, formulation or "quaternion")
            s = write_flight_outputs(flight, tmp)
            exported = write_exports_of(flight.trajectory, tmp, exports, export_options, flight.title)
        _report(s, out)
        echo_exports(out, exported)
        _exit_for_status(s)


#: Exit status of ``fly`` when the flight failed or stopped before its duration (its files are written).
EXIT_NOT_COMPLETED = 3


def _exit_for_status(summary: dict[str, Any]) -> None:
    """Exit 0 only for a completed flight; :data:`EXIT_NOT_COMPLETED` when it failed or stopped early."""
    if summary.get("status") != "completed":
        sys.stdout.flush()
        raise typer.Exit(EXIT_NOT_COMPLETED)


def _report(summary: dict[str, Any], out: Path) -> None:
    status = summary.get("status", "?")
    reason = summary.get("reason", "")
    line = f"{summary.get('formulation', '?')}: {status} ({reason}); t_end = {float(summary.get('t_end_s', 0.0)):.2f} s"
    if "end_conditions_met" in summary:
        line += f"; end conditions {'met' if summary['end_conditions_met'] else 'NOT met'}"
    if summary.get("epsilon_max") is not None:
        line += f"; max |ε| = {summary['epsilon_max']:.2e}"
    typer.echo(line)
    typer.echo(f"wrote {out}/trajectory.csv, summary.json, time_histories.png, path_3d.png, path_3d.html")

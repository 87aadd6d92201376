"""``allattitude study NAME --out DIR``: run a named study and write its files.

Studies: ``shin2006`` (the 2006 comparison of real-time all-attitude solutions, see
:mod:`allattitude.studies.shin2006`) and ``thesis-optimization`` (the 1982 thesis's parameter
optimization, run: :mod:`allattitude.studies.thesis_optimization`).  The library is imported inside the command so that
``allattitude --help`` stays fast.
"""

from __future__ import annotations

import sys
from pathlib import Path

import typer

STUDIES = ("shin2006", "thesis-optimization")


def register(app: typer.Typer) -> None:
    """Add the ``study`` command to the root app."""

    @app.command("study")
    def study(
        name: str = typer.Argument(..., help="Study to run: " + ", ".join(STUDIES) + "."),
        out: Path = typer.Option(..., "--out", help="Output directory (replaced whole when the run completes; see docs/cli.md)."),
        duration: float = typer.Option(10.0, "--duration", help="Horizon \\[s] (the study's: 10; a multiple of 0.05; at most 3600)."),
        quick: bool = typer.Option(False, "--quick", help="Fewer timing repeats and switch-over angles."),
        progress: bool = typer.Option(True, "--progress/--no-progress", help="Show a progress bar on stderr (only when it is a terminal)."),
    ) -> None:
        """Run a study (errors vs a high-accuracy reference, timings, figures, claims)."""
        from .._validate import choose

        choose("study", name, STUDIES, "study")
        if name == "thesis-optimization":
            _thesis_optimization(out, progress)
            return
        from .._output import output_dir
        from ..report.shin2006_figures import draw_study
        from ..studies.shin2006 import run_study

        with output_dir(out, command=f"study {name}") as tmp:
            if progress and sys.stderr.isatty():  # a bar in a log file is noise (and a stray blank line)
                from rich.console import Console
                from rich.progress import (
                    BarColumn,
                    MofNCompleteColumn,
                    Progress,
                    TextColumn,
                    TimeElapsedColumn,
                )

                with Progress(TextColumn("[bold]shin2006[/]"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                              TextColumn("{task.description}"), console=Console(stderr=True), transient=True) as bar:
                    task = bar.add_task("starting", total=None)

                    def cb(done: int, total: int, label: str) -> None:
                        bar.update(task, completed=done, total=total, description=label)

                    result = run_study(tmp, duration_s=duration, quick=quick, progress=cb)
            else:
                result = run_study(tmp, duration_s=duration, quick=quick)
            draw_study(tmp, result)
        claims = result["claims"]
        ok = sum(1 for c in claims if c["reproduced"])
        typer.echo(f"shin2006: {len(result['runs'])} runs, {ok}/{len(claims)} claims reproduced, "
                   f"{result['seconds']:.1f} s -> {Path(out) / 'shin2006.json'}")
        for c in claims:
            typer.echo(f"  [{'yes' if c['reproduced'] else 'no '}] {c['id']}")


def _thesis_optimization(out: Path, progress: bool) -> None:
    """The thesis's parameter optimization, run (:mod:`allattitude.studies.thesis_optimization`)."""
    from .._output import output_dir
    from ..studies import thesis_optimization as study

    with output_dir(out, command="study thesis-optimization") as tmp:
        if progress and sys.stderr.isatty():
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
            )

            with Progress(TextColumn("[bold]thesis-optimization[/]"), BarColumn(), MofNCompleteColumn(),
                          TimeElapsedColumn(), TextColumn("{task.description}"), console=Console(stderr=True),
                          transient=True) as bar:
                task = bar.add_task("starting", total=None)

                def cb(done: int, total: int, label: str) -> None:
                    bar.update(task, completed=done, total=total, description=label)

                result = study.run(progress=cb)
        else:
            result = study.run()
        study.write(result, tmp)
        from ..report.thesis_optimization_figures import draw_thesis_optimization

        draw_thesis_optimization(result, tmp)
    typer.echo(f"thesis-optimization: {len(result['runs'])} runs, {result['setup']['wall_time_s']:.0f} s -> "
               f"{Path(out) / 'thesis_optimization.json'}")
    for c in result["claims"]:
        typer.echo(f"  ({c['id']}) {c['reproduced']:>8}  {c['claim'][:90]}")

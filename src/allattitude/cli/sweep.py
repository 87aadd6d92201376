"""`allattitude sweep atlas|dispersions`: sweeps on Dask distributed (a local cluster by default)."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import typer

_SCHEDULER_HELP = "Address of an existing Dask scheduler (tcp://HOST:PORT); default: a local cluster."
_WORKERS_HELP = "Worker processes of the local cluster (default: one per core)."


class _RichProgress:
    """A rich progress bar on stderr: tasks done / failed / running, ETA."""

    def __init__(self, what: str) -> None:
        self.what = what
        self.bar: Any = None

    def __enter__(self) -> "_RichProgress":
        return self

    def __exit__(self, *exc: Any) -> None:
        if self.bar is not None:
            self.bar.__exit__(*exc)

    def __call__(self, p: Any) -> None:
        if self.bar is None:  # shown from the first report on (input errors come before it)
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

            self.bar = Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                                TextColumn("{task.fields[detail]}"), TimeElapsedColumn(),
                                console=Console(stderr=True))
            self.bar.__enter__()
            self.task = self.bar.add_task(self.what, total=p.total, detail="")
        eta = p.eta_s
        detail = (f"failed {p.failed}  running {p.running}  reused {p.reused}  "
                  f"ETA {'-' if math.isnan(eta) else f'{eta:.0f} s'}")
        self.bar.update(self.task, total=p.total, completed=p.done, detail=detail)


def register(app: typer.Typer) -> None:
    """Add the ``sweep`` command group (``atlas``, ``dispersions``) to ``app``."""
    sweep = typer.Typer(help="Sweeps on Dask distributed: a maneuver atlas, Monte-Carlo dispersions.",
                        no_args_is_help=True)
    app.add_typer(sweep, name="sweep")

    @sweep.command("atlas")
    def atlas_cmd(
        problem: str = typer.Argument(..., help="Registered problem (e.g. min-time-reversal) or problem TOML file."),
        grid: list[str] = typer.Option(..., "--grid", help="Axis NAME=START:STOP:COUNT or NAME=V1,V2,... (repeat)."),
        out: Path = typer.Option(Path("atlas-out"), "--out", help="Output directory (finished cases are reused)."),
        scheduler: str = typer.Option(None, "--scheduler", help=_SCHEDULER_HELP),
        workers: int = typer.Option(None, "--workers", help=_WORKERS_HELP),
        method: str = typer.Option(None, "--method", help="collocation or shooting (default: collocation)."),
        nodes: int = typer.Option(None, "--nodes", help="Collocation intervals (default: the problem's)."),
        refine: int = typer.Option(None, "--refine", help="Mesh-refinement passes (default: the problem's)."),
        warm_start: bool = typer.Option(True, "--warm-start/--no-warm-start",
                                        help="Start cases from a solved neighbour's solution."),
        figures: bool = typer.Option(True, "--figures/--no-figures", help="Write the PNG figures."),
    ) -> None:
        """Solve PROBLEM at every grid point; write OUT/atlas.parquet, OUT/cases/<key>/ and figures.

        Exit status 0 when every case is solved, 1 when some are not (their rows say why), 2 on
        a usage error.
        """
        import json

        from .._output import output_dir
        from ..sweep.atlas import atlas, parse_grid

        parse_grid(grid)  # a bad grid is an error before any cluster starts
        solver = {k: v for k, v in (("method", method), ("nodes", nodes), ("refine", refine)) if v is not None}
        with output_dir(out, command=f"sweep atlas {problem}", reuse=("cases",)) as tmp:
            with _RichProgress(f"atlas {problem}") as bar:
                table = atlas(problem, grid, out=tmp, solver=solver, warm_start=warm_start, scheduler=scheduler,
                              workers=workers, progress=bar)
            figs = []
            if figures:
                from ..report.sweep_figures import draw_atlas

                figs = [out / Path(p).relative_to(tmp) for p in draw_atlas(table, tmp)]
        rows = table.to_pylist()
        solved = [r for r in rows if r["status"] == "solved"]
        reused = sum(r["reused"] for r in rows)
        typer.echo(f"atlas {problem}: {len(solved)}/{len(rows)} solved ({reused} reused from {out})")
        if solved:
            best = min(solved, key=lambda r: r["final_time_s"])
            worst = max(solved, key=lambda r: r["final_time_s"])
            axes = json.loads(table.schema.metadata[b"allattitude.sweep"])["axes"]
            typer.echo(f"t_f {best['final_time_s']:.3f} s ({_at(best, axes)}) .. {worst['final_time_s']:.3f} s "
                       f"({_at(worst, axes)}); shapes: {', '.join(sorted({r['shape'] for r in solved}))}")
        typer.echo(str(out / "atlas.parquet"))
        for p in figs:
            typer.echo(str(p))
        if len(solved) != len(rows):
            sys.stdout.flush()
            raise typer.Exit(1)

    @sweep.command("dispersions")
    def dispersions_cmd(
        scenario: Path = typer.Argument(..., help="Scenario TOML file with a \\[dispersions] table."),
        samples: int = typer.Option(..., "--samples", help="Number of Monte-Carlo samples."),
        seed: int = typer.Option(0, "--seed", help="Seed (the same seed gives the same table)."),
        chunk_size: int = typer.Option(250, "--chunk-size", help="Samples per task."),
        out: Path = typer.Option(Path("dispersions-out"), "--out", help="Output directory."),
        scheduler: str = typer.Option(None, "--scheduler", help=_SCHEDULER_HELP),
        workers: int = typer.Option(None, "--workers", help=_WORKERS_HELP),
        figures: bool = typer.Option(True, "--figures/--no-figures", help="Write the PNG figure."),
    ) -> None:
        """Fly SCENARIO with dispersed inputs; write OUT/dispersions.parquet, quantiles.json, figures."""
        from .._output import check_target, output_dir
        from ..errors import InputError
        from ..sweep.dispersions import load_dispersion_scenario
        from ..sweep.dispersions import dispersions as run

        for name, v, lo in (("--samples", samples, 1), ("--chunk-size", chunk_size, 1), ("--seed", seed, 0)):
            if v < lo:
                raise InputError(f"{name}: must be >= {lo}, got {v}")
        check_target(out)
        ds = load_dispersion_scenario(scenario)
        with output_dir(out, command=f"sweep dispersions {scenario}", reuse=("chunks",)) as tmp:
            with _RichProgress(f"dispersions {scenario.name}") as bar:
                table = run(ds, samples, seed=seed, chunk_size=chunk_size, out=tmp, scheduler=scheduler,
                            workers=workers, progress=bar)
            figs = []
            if figures:
                from ..report.sweep_figures import draw_dispersions

                figs = [out / Path(p).relative_to(tmp) for p in draw_dispersions(table, tmp)]
        import json

        meta = json.loads(table.schema.metadata[b"allattitude.sweep"])
        qs = meta["quantiles"]
        typer.echo(f"dispersions {scenario.name}: {qs['flown']}/{qs['samples']} flown, {qs['failed']} failed "
                   f"(seed {seed})")
        typer.echo("quantity                    " + "  ".join(f"{100 * q:>10g} %" for q in qs["quantiles"]))
        for name, vals in qs["columns"].items():
            typer.echo(f"{name:<27} " + "  ".join(f"{v:12.3f}" for v in vals))
        for name in ("dispersions.parquet", "quantiles.json"):
            typer.echo(str(out / name))
        for p in figs:
            typer.echo(str(p))


def _at(row: dict[str, Any], axes: list[str]) -> str:
    return ", ".join(f"{a} {row[a]:g}" for a in axes)

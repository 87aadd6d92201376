"""`allattitude report`: run the main job and write the HTML report."""

from __future__ import annotations

from pathlib import Path

import typer

from ..errors import InputError


def register(app: typer.Typer) -> None:
    """Add the ``report`` command to ``app``."""

    @app.command("report")
    def report(
        out: Path = typer.Option(Path("report-out"), "--out", help="Output directory."),
        quick: bool = typer.Option(False, "--quick", help="Shortened horizons (smoke run)."),
        part: list[str] = typer.Option(None, "--part", metavar="PART",
                                       help="Run only this part (repeatable): shin2006, maneuvers, flight_matrix, optimization, thesis_optimization."),
        fresh: bool = typer.Option(False, "--fresh", help="Compute every part again (default: a part this very code "
                                   "computed before is reused from the cache, and the page says so)."),
    ) -> None:
        """Run the 2006 study, the maneuver gallery in 3-D, the capability matrix and the optimal paths; write OUT/index.html."""
        from .._output import check_target, output_dir
        from ..report.build import ReportError, build_report

        check_target(out)  # an unusable --out fails now, not after the parts have run
        failed = None
        with output_dir(out, command="report" + (" --quick" if quick else "")) as tmp:
            try:
                parts = build_report(tmp, quick=quick, parts=part or None, cache=not fresh)
            except ReportError as exc:  # the report (saying which parts failed) is complete: keep it
                failed = str(exc).replace(str(tmp), str(out))
        if failed is not None:
            raise ReportError(failed)
        for p in parts:
            typer.echo(f"{p.key}: {p.status} ({p.seconds:.1f} s{', reused from the cache' if p.cached_from else ''})")
        typer.echo(f"report written to {out / 'index.html'}")


def _prepare_out(out: Path) -> None:
    """Create the output directory; an unusable ``--out`` is a user error (one line, exit 2)."""
    if out.exists() and not out.is_dir():
        raise InputError(f"--out: {str(out)!r} exists and is not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"--out: cannot create {str(out)!r} ({exc.strerror or exc})") from None

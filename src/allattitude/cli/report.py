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
                                       help="Run only this part (repeatable): shin2006, maneuvers, flight_matrix, optimization."),
    ) -> None:
        """Run the 2006 study, the maneuver gallery in 3-D, the capability matrix and the optimal paths; write OUT/index.html."""
        from ..report.build import build_report

        _prepare_out(out)  # an unusable --out fails now, not after the parts have run
        parts = build_report(out, quick=quick, parts=part or None)
        for p in parts:
            typer.echo(f"{p.key}: {p.status} ({p.seconds:.1f} s)")
        typer.echo(f"report written to {out / 'index.html'}")


def _prepare_out(out: Path) -> None:
    """Create the output directory; an unusable ``--out`` is a user error (one line, exit 2)."""
    if out.exists() and not out.is_dir():
        raise InputError(f"--out: {str(out)!r} exists and is not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"--out: cannot create {str(out)!r} ({exc.strerror or exc})") from None

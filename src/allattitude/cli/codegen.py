"""`allattitude codegen`: write self-contained C code of a formulation's integration step."""

from __future__ import annotations

from pathlib import Path

import typer


def register(app: typer.Typer) -> None:
    """Add the ``codegen`` command to ``app``."""

    @app.command("codegen")
    def codegen(
        formulation: str = typer.Argument(..., help="Formulation name (e.g. quaternion, euler, vertical_plane)."),
        aircraft: str = typer.Option("f4", "--aircraft", help="Built-in aircraft whose tables are compiled in."),
        out: Path = typer.Option(Path("codegen-out"), "--out", help="Output directory."),
        name: str = typer.Option(None, "--name", help="C prefix (default aa_<formulation>)."),
        integrator: str = typer.Option("rk4", "--integrator", help="euler, rk2, heun or rk4."),
    ) -> None:
        """Write OUT/<name>.c, <name>.h and <name>_layout.h: the step x_next = step(x, u, h) and xdot = deriv(x, u)."""
        from .._validate import choose
        from ..flight.aircraft import get_aircraft
        from ..flight.codegen import generate_c
        from ..flight.eom import list_formulations
        from ..integrate.tableaus import TABLEAUS
        from .._output import output_dir

        choose("formulation", formulation, list_formulations(), "formulation")
        choose("integrator", integrator, TABLEAUS, "Runge-Kutta tableau")
        with output_dir(out, command=f"codegen {formulation}") as tmp:
            paths = generate_c(formulation, get_aircraft(aircraft), tmp, name=name, integrator=integrator)
        for key in ("c", "h", "layout"):
            typer.echo(str(out / Path(paths[key]).relative_to(tmp)))

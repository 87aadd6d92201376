"""Command-line interface: one typer app; each subcommand module registers itself.

The CLI is a thin layer over the library (the library never imports it).  Any
:class:`allattitude.errors.AllAttitudeError` becomes one line on stderr and
exit status 2, never a traceback.
"""

from __future__ import annotations

import sys
from importlib import import_module

import typer
from typer.exceptions import TyperException

from .. import __version__
from ..errors import AllAttitudeError

app = typer.Typer(
    name="allattitude",
    help="Singularity-free aircraft attitude and flight-path computation.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

# Subcommand modules, each with a `register(app)` function. Listed here so that
# adding one is a one-line change; a module that fails to import is a bug, not hidden.
_SUBCOMMAND_MODULES = ("study", "fly", "report", "codegen", "optimize", "sweep", "config")


def _version(value: bool) -> None:
    if value:
        typer.echo(f"allattitude {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True, help="Print the version and exit."),
) -> None:
    """Singularity-free aircraft attitude and flight-path computation."""


for _name in _SUBCOMMAND_MODULES:
    try:
        _mod = import_module(f"{__name__}.{_name}")
    except ModuleNotFoundError as _exc:  # module not written yet
        if _exc.name != f"{__name__}.{_name}":
            raise
        continue
    _mod.register(app)


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; return the exit status (0 ok, 2 user error)."""
    try:
        rv = app(args=argv, standalone_mode=False, prog_name="allattitude")
    except AllAttitudeError as exc:
        print(f"allattitude: error: {exc}", file=sys.stderr)
        return 2
    except typer.Exit as exc:
        return int(exc.exit_code or 0)
    except TyperException as exc:  # usage errors: bad option, unknown command
        ctx = getattr(exc, "ctx", None)
        if type(exc).__name__ == "NoArgsIsHelpError" and ctx is not None:
            # a bare command is a request for help: help on stdout, nothing on stderr
            typer.echo(ctx.get_help())
            return 0
        path = getattr(ctx, "command_path", None) or "allattitude"
        msg = " ".join(exc.format_message().split())  # one line, whatever the parser wrote
        print(f"{path}: error: {msg} (see '{path} --help')", file=sys.stderr)
        return 2
    except OSError as exc:  # unwritable output, disk full, ...: the user's environment, not a bug
        where = f" {exc.filename!r}" if getattr(exc, "filename", None) else ""
        print(f"allattitude: error: cannot use{where}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except typer.Abort:
        print("allattitude: aborted", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("allattitude: interrupted", file=sys.stderr)
        return 130
    return int(rv) if isinstance(rv, int) else 0


def entry() -> None:  # pragma: no cover - console-script shim
    sys.exit(main())

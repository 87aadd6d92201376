"""Command-line interface: one typer app; each subcommand module registers itself.

The CLI is a thin layer over the library (the library never imports it).  Any
:class:`allattitude.errors.AllAttitudeError` becomes one line on stderr and
exit status 2, never a traceback.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
from importlib import import_module
from typing import Iterator

import typer
from typer.core import TyperCommand, TyperGroup
from typer.exceptions import TyperException

from .. import __version__
from ..errors import AllAttitudeError, ConfigError
from ._config_file import add_config_option

class _Interrupted(BaseException):
    """Ctrl-C inside a command, carried past typer (which turns KeyboardInterrupt into a bare Exit(130))."""


class _NoFlagTypes:
    """Help without a ``<bool>`` beside flags (typer prints the type of every option, flags included);
    Ctrl-C reaches :func:`main` as :class:`_Interrupted`."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)  # type: ignore[misc]
        except KeyboardInterrupt as exc:
            raise _Interrupted() from exc

    def make_context(self, info_name, args, parent=None, **extra):
        # Ctrl-C while the command line is parsed: typer would return its Exit(130) as the result
        try:
            return super().make_context(info_name, args, parent=parent, **extra)  # type: ignore[misc]
        except KeyboardInterrupt as exc:
            raise _Interrupted() from exc

    def parse_args(self, ctx, args):
        _refuse_repeats(self, args)
        return super().parse_args(ctx, args)  # type: ignore[misc]

    def get_params(self, ctx):
        params = super().get_params(ctx)  # type: ignore[misc]
        for p in params:
            if getattr(p, "is_flag", False) and getattr(p, "metavar", None) is None:
                p.metavar = ""  # an empty metavar: nothing in the type column
        return params


def _refuse_repeats(command, args: list[str]) -> None:
    """ConfigError for an option that takes one value given twice (click would keep the last one
    silently: ``--format acmi --format kml`` wrote kml only); repeatable options (``--grid``) may repeat."""
    single: dict[str, object] = {}
    for p in getattr(command, "params", []):
        if getattr(p, "param_type_name", "") == "option" and not getattr(p, "multiple", False):
            for o in (*p.opts, *p.secondary_opts):
                single[o] = p
    seen: dict[object, tuple[str, str]] = {}
    i = 0
    while i < len(args):
        tok = args[i]
        if tok == "--":
            break
        name, eq, value = tok.partition("=") if tok.startswith("--") else (tok, "", "")
        p = single.get(name)
        if p is None:
            i += 1
            continue
        takes_value = not getattr(p, "is_flag", False) and getattr(p, "nargs", 1) == 1
        if takes_value and not eq:
            value = args[i + 1] if i + 1 < len(args) else ""
            i += 1
        shown = repr(value) if takes_value else name
        if p in seen:
            first_name, first = seen[p]
            raise ConfigError(f"{first_name}: given twice ({first} and {shown}); give it once"
                              + (" (a comma-separated list for several)" if "comma-separated" in (getattr(p, "help", "") or "")
                                 else ""))
        seen[p] = (name, shown)
        i += 1


class _Command(_NoFlagTypes, TyperCommand):
    """Every allattitude command (see :class:`_NoFlagTypes`); one with several options also takes
    ``--config FILE`` (:mod:`allattitude.cli._config_file`)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        add_config_option(self)


class _Group(_NoFlagTypes, TyperGroup):
    """The root app and the ``sweep`` group (see :class:`_NoFlagTypes`)."""


app = typer.Typer(
    name="allattitude",
    cls=_Group,
    help="Singularity-free aircraft attitude and flight-path computation.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

# Subcommand modules, each with a `register(app)` function. Listed here so that
# adding one is a one-line change; a module that fails to import is a bug, not hidden.
_SUBCOMMAND_MODULES = ("study", "fly", "report", "codegen", "optimize", "guide", "sweep", "config")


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


def _use_our_classes(typer_app: typer.Typer) -> None:
    """Give every registered command and group the help classes above (set once, at import)."""
    for info in typer_app.registered_commands:
        if info.cls is None or info.cls is TyperCommand:
            info.cls = _Command
    for group in typer_app.registered_groups:
        group.cls = _Group  # the group's own class wins over its Typer's default (a placeholder)
        if group.typer_instance is not None:
            _use_our_classes(group.typer_instance)


_use_our_classes(app)


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread like Ctrl-C's KeyboardInterrupt: the same clean-up runs."""


_SIGNALLED: dict[str, int] = {"signum": 0}


def _on_sigterm(signum: int, frame: object) -> None:
    if _SIGNALLED["signum"]:
        return  # a second SIGTERM during the clean-up: let the clean-up finish
    _SIGNALLED["signum"] = signum
    raise _Terminated()


@contextlib.contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """SIGTERM handled like SIGINT while a command runs (main thread only; the old handler restored)."""
    _SIGNALLED["signum"] = 0
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _interrupted(argv: list[str] | None) -> int:
    """One line on stderr for Ctrl-C or SIGTERM: what was interrupted and what was kept; exit status
    130 (SIGINT) or 143 (SIGTERM), 128 + the signal's number as shells report it."""
    from .._output import last_outcome

    args = list(sys.argv[1:] if argv is None else argv)
    words = [a for a in args[:2] if not a.startswith("-")]
    what = " ".join(["allattitude", *words[:1]]) if words else "allattitude"
    kept = last_outcome() or "no output folder had been started"
    terminated = _SIGNALLED["signum"] == signal.SIGTERM
    print(f"{what}: {'terminated (SIGTERM)' if terminated else 'interrupted'}; {kept}", file=sys.stderr)
    return 128 + (signal.SIGTERM if terminated else signal.SIGINT)


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; return the exit status.

    0 done; 1 a solve or sweep that did not succeed (``optimize``, ``sweep``); 2 bad input (one
    line on stderr); 3 ``fly``: the flight failed or stopped before its duration; 130
    interrupted (Ctrl-C: one line saying what was interrupted and what was kept); 143 the same
    for SIGTERM.  See ``docs/cli.md``.
    """
    from .._output import clear_outcome

    clear_outcome()
    try:
        with _sigterm_as_interrupt():
            rv = app(args=argv, standalone_mode=False, prog_name="allattitude")
    except AllAttitudeError as exc:
        print(f"allattitude: error: {exc}", file=sys.stderr)
        return 2
    except typer.Exit as exc:
        if isinstance(exc.__cause__, KeyboardInterrupt):  # typer turns Ctrl-C into Exit(130)
            return _interrupted(argv)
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
    except (KeyboardInterrupt, _Interrupted):
        return _interrupted(argv)
    return int(rv) if isinstance(rv, int) else 0

"""``allattitude config example KIND``: print a commented example configuration file.

Usage::

    allattitude config example scenario > my_flight.toml     # allattitude fly --scenario
    allattitude config example aircraft                      # an [aircraft] table to paste
    allattitude config example problem  > my_problem.toml    # allattitude optimize
    allattitude config example sweep    > my_sweep.toml      # allattitude sweep dispersions
    allattitude config example atlas    > atlas.toml         # allattitude sweep atlas --config

The text is the shipped file (:mod:`allattitude.examples`), printed byte for byte; each loads
through the same loader as the user's own files (``atlas``, an options file, through the
``--config`` reader of :mod:`allattitude.cli._config_file`).  An unknown KIND is an
:class:`~allattitude.errors.UnknownNameError`: one line on stderr, exit status 2.
"""

from __future__ import annotations

import sys

import typer

__all__ = ["register"]


def register(app: typer.Typer) -> None:
    """Add the ``config`` command group (``example``) to ``app``."""
    from ..examples import EXAMPLES
    from ._config_file import OPTION_EXAMPLES

    config = typer.Typer(help="Configuration files: commented examples that load as they are.",
                         no_args_is_help=True)
    kinds = ", ".join([*EXAMPLES, *OPTION_EXAMPLES])

    @config.command("example")
    def example(
        kind: str = typer.Argument(..., metavar="KIND", help=f"One of: {kinds}."),
    ) -> None:
        """Print a commented example file of KIND (scenario, aircraft, problem, sweep, atlas) on stdout."""
        from .._validate import choose
        from ..examples import example_text
        from ._config_file import option_example_text

        choose("config example", kind, [*EXAMPLES, *OPTION_EXAMPLES], "example kind")
        text = option_example_text(kind) if kind in OPTION_EXAMPLES else example_text(kind)
        sys.stdout.write(text)
        sys.stdout.flush()

    app.add_typer(config, name="config")

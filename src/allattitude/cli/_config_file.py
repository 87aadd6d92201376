"""``--config FILE``: a command's options given in a TOML file, flags on the command line winning.

Every command with at least :data:`MIN_OPTIONS` options gets a ``--config FILE`` option (added by
:func:`add_config_option`, called from the command class in :mod:`allattitude.cli`, so no command
declares it).  The file's top-level keys are the command's long option names without the leading
``--`` (dashes may be written as underscores: ``warm_start`` or ``warm-start``); a two-way flag
(``--figures/--no-figures``) takes ``true`` or ``false``, a repeatable option (``--grid``) an
array::

    # allattitude sweep atlas min-time-reversal --config atlas.toml
    grid = ["speed_mps=150:350:6", "h_m=1000:9000:4"]
    workers = 2
    warm_start = false

The values become the command's :attr:`click.Context.default_map` (typer's vendored click), so
the parser treats them as defaults: an option given on the command line replaces the file's
value (a repeated option replaces the whole array), and every value still goes through the
option's own conversion and checks.  Values mean what they would mean typed as flags (relative
paths are relative to the current folder).  Positional arguments stay on the command line.

Errors are :class:`~allattitude.errors.ConfigError` (one line on stderr, exit status 2, see
:func:`allattitude.cli.main`): an unreadable or non-UTF-8 file (the same messages as for scenario
files, :func:`allattitude.flight.scenario.read_text_file`), invalid TOML (with line and column),
an unknown key (naming it and the valid ones), a value of the wrong type (naming the key).
"""

from __future__ import annotations

import functools
import tomllib
from pathlib import Path
from typing import Any, Optional, get_args, get_origin

import typer

from ..errors import ConfigError


def _tname(v: Any) -> str:
    # the scenario loader's own type names (imported here: the CLI's start-up stays light)
    from ..tomlio import toml_type_name

    return toml_type_name(v)


__all__ = ["MIN_OPTIONS", "OPTION_EXAMPLES", "add_config_option", "option_example_text", "option_keys",
           "read_options_file"]

#: A command with at least this many options (``--help`` not counted) takes ``--config FILE``.
MIN_OPTIONS = 3

#: Example options files (``allattitude config example KIND``): kind -> (file in
#: :mod:`allattitude.examples`, the command whose ``--config`` reads it).
OPTION_EXAMPLES = {
    "atlas": ("atlas.toml", "sweep atlas"),
}

_HELP = ("TOML file of option values, keyed by option name (e.g. warm_start = false); "
         "options given on the command line win. See docs/cli.md.")


def option_example_text(kind: str) -> str:
    """The text of the shipped options example ``kind`` (a key of :data:`OPTION_EXAMPLES`)."""
    from importlib import resources

    return (resources.files("allattitude.examples") / OPTION_EXAMPLES[kind][0]).read_text(encoding="utf-8")


def _key(param: Any) -> str:
    """The file key of an option: its first long name without ``--``, dashes as underscores."""
    longs = [o for o in param.opts if o.startswith("--")]
    return (longs[0] if longs else param.opts[0]).lstrip("-").replace("-", "_")


def _options(command: Any) -> list[Any]:
    return [p for p in command.params if p.param_type_name == "option" and p.name not in ("help", "config")]


def option_keys(command: Any) -> dict[str, Any]:
    """File key -> option parameter, for every option of ``command`` but ``--help`` and ``--config``."""
    return {_key(p): p for p in _options(command)}


def _show(v: Any) -> str:
    """``v`` as TOML writes it (``true``, not ``True``)."""
    return ("true" if v else "false") if isinstance(v, bool) else repr(v)


def _scalar(annotation: Any, v: Any) -> tuple[bool, Any, str]:
    """(accepted, value for the parser, what was expected) of one TOML value for ``annotation``."""
    if annotation is bool:
        return isinstance(v, bool), v, "true or false"
    if annotation is int:
        return isinstance(v, int) and not isinstance(v, bool), v, "an integer"
    if annotation is float:
        ok = isinstance(v, (int, float)) and not isinstance(v, bool)
        return ok, float(v) if ok else v, "a number"
    if annotation is str:
        return isinstance(v, str), v, "a string"
    if annotation is Path:
        return isinstance(v, str), v, "a path (a string)"
    # any other option type: a plain TOML scalar, converted and checked by the option itself
    return isinstance(v, (str, int, float, bool)), v, "a string, number or boolean"


def _check(source: str, key: str, param: Any, v: Any) -> Any:
    ann = getattr(getattr(param, "type_descriptor", None), "annotation", None)
    if getattr(param, "multiple", False):
        args = get_args(ann) if get_origin(ann) in (list, tuple) else ()
        item = args[0] if args else str
        if not isinstance(v, list):
            flag = next((o for o in param.opts if o.startswith("--")), param.opts[0])
            raise ConfigError(f"{source}: {key}: expected an array ({_scalar(item, None)[2]} for each {flag}), "
                              f"got {_tname(v)} {_show(v)}")
        out = []
        for i, x in enumerate(v):
            ok, x, what = _scalar(item, x)
            if not ok:
                raise ConfigError(f"{source}: {key}[{i}]: expected {what}, got {_tname(x)} {_show(x)}")
            out.append(x)
        return out
    ok, value, what = _scalar(ann, v)
    if not ok:
        raise ConfigError(f"{source}: {key}: expected {what}, got {_tname(v)} {_show(v)}")
    return value


def read_options_file(path: str | Path, command: Any, command_path: str = "") -> dict[str, Any]:
    """The option values in TOML file ``path`` for click ``command``: parameter name -> value.

    ConfigError for an unreadable file, invalid TOML, an unknown key (listing the valid ones),
    a key given twice (``warm_start`` and ``warm-start``) or a value of the wrong type.
    """
    from ..tomlio import read_text_file

    source = str(path)
    text = read_text_file(path, "options file")
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:  # its message carries "(at line L, column C)"
        raise ConfigError(f"{source}: invalid TOML: {exc}") from None
    keys = option_keys(command)
    values: dict[str, Any] = {}
    seen: dict[str, str] = {}
    for raw, v in doc.items():
        key = raw.replace("-", "_")
        if key not in keys:
            where = f" of '{command_path}'" if command_path else ""
            raise ConfigError(f"{source}: {raw}: unknown key (not an option{where}); valid: {', '.join(sorted(keys))}")
        if key in seen:
            raise ConfigError(f"{source}: {raw}: given twice (also as {seen[key]})")
        seen[key] = raw
        param = keys[key]
        values[param.name] = _check(source, raw, param, v)
    return values


def _load(ctx: typer.Context, value: Optional[Path]) -> None:
    """``--config`` callback (eager: it runs before the other options are converted)."""
    if value is None or ctx.resilient_parsing:
        return
    values = read_options_file(value, ctx.command, ctx.command_path)
    ctx.default_map = {**(ctx.default_map or {}), **values}


@functools.cache
def _config_parameter() -> Any:
    """The ``--config`` parameter, built by typer from a declaration (its own conversion and help);
    one object shared by the commands (a parameter holds no per-command or per-run state)."""
    template = typer.Typer()

    @template.command()
    def _template(
        config: Optional[Path] = typer.Option(None, "--config", metavar="FILE", help=_HELP, is_eager=True,
                                              expose_value=False, callback=_load),
    ) -> None:  # pragma: no cover - never invoked
        pass

    (param,) = [p for p in typer.main.get_command(template).params if p.name == "config"]
    return param


def add_config_option(command: Any) -> None:
    """Append ``--config FILE`` to click ``command`` if it has at least :data:`MIN_OPTIONS` options."""
    if len(_options(command)) >= MIN_OPTIONS and not any(p.name == "config" for p in command.params):
        command.params.append(_config_parameter())

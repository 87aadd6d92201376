"""Strict TOML reading: a checked table, type names for messages, the text of a configuration file.

Every configuration file of the package (scenarios, aircraft, problems, dispersions, CLI options)
is read through this module, so each reports its errors alike: a
:class:`~allattitude.errors.ConfigError` whose message starts with the file and names the dotted
key, e.g. ``scenario.toml: initial.speed_mps: must be > 0, got -5.0``.

* :func:`read_text_file` -- the UTF-8 text of a file (a leading byte-order mark dropped);
* :func:`loads` -- :func:`tomllib.loads` with the decode error as a ConfigError naming the file;
* :class:`TomlTable` -- one table being checked: typed getters (numbers, arrays, strings,
  booleans) with bounds, and :meth:`TomlTable.finish`, which reports any key no getter asked for;
* :func:`toml_type_name` -- the TOML name of a parsed value's type ("number", "array", ...).

Numbers may be written as TOML integers or floats; booleans are never numbers; NaN and
infinities are rejected.  The module depends on nothing of the package but its errors.
"""

from __future__ import annotations

import math
import os
import tomllib
from typing import Any, Literal, Mapping, overload

import numpy as np

from .errors import ConfigError

__all__ = ["TomlTable", "loads", "read_text_file", "toml_type_name"]


def toml_type_name(v: Any) -> str:
    """The TOML name of a parsed value's type, for messages ("number", "string", "array", ...)."""
    if isinstance(v, bool):
        return "boolean"
    if isinstance(v, (int, float)):
        return "number"
    if isinstance(v, str):
        return "string"
    if isinstance(v, list):
        return "array"
    if isinstance(v, Mapping):
        return "table"
    return type(v).__name__


def read_text_file(path: str | os.PathLike[str], what: str) -> str:
    """The UTF-8 text of a configuration file (a leading byte-order mark, as some editors write, is
    dropped); ConfigError naming the file if unreadable or not UTF-8."""
    p = os.fspath(path)
    if os.path.exists(p) and not os.path.isfile(p):
        kind = "a directory" if os.path.isdir(p) else "a device, pipe or socket"
        raise ConfigError(f"{p}: not a regular file ({kind}); give the {what}'s path")
    try:
        with open(p, "rb") as fh:
            raw = fh.read()
    except OSError as exc:
        raise ConfigError(f"{p}: cannot read {what} ({exc.strerror or exc})") from None
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{p}: not UTF-8 text ({exc})") from None


def loads(text: str, source: str) -> dict[str, Any]:
    """Parse TOML ``text``; ConfigError ``"<source>: invalid TOML: ... (at line L, column C)"``."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:  # tomllib's message carries "(at line L, column C)"
        raise ConfigError(f"{source}: invalid TOML: {exc}") from None


class TomlTable:
    """A TOML table being checked: typed getters that raise ConfigError naming file and key.

    Every key a getter (or :meth:`value`) asks for is recorded in :attr:`used`;
    :meth:`finish` reports the first key left over as unknown, listing the allowed ones.

    Parameters
    ----------
    data : Mapping
        The parsed table (anything else is a ConfigError "expected a table").
    prefix : str
        Its dotted path in the document ("" for the top level), the start of every key named.
    source : str
        The file (or label) the document came from, the start of every message.
    """

    def __init__(self, data: Any, prefix: str, source: str) -> None:
        self.prefix = prefix
        self.source = source
        if not isinstance(data, Mapping):
            raise self.error(None, f"expected a table, got {toml_type_name(data)}")
        self.data = data
        self.used: set[str] = set()

    def key(self, k: str | None) -> str:
        """The dotted key of ``k`` in the document (the table's own for None)."""
        if k is None:
            return self.prefix or "<top level>"
        return f"{self.prefix}.{k}" if self.prefix else k

    def error(self, k: str | None, msg: str) -> ConfigError:
        """A ConfigError ``"<source>: <dotted key>: <msg>"`` (returned, for the caller to raise)."""
        return ConfigError(f"{self.source}: {self.key(k)}: {msg}")

    def has(self, k: str) -> bool:
        """Whether the table gives ``k`` (does not mark it used)."""
        return k in self.data

    def value(self, k: str, required: bool = True) -> Any:
        """The raw value of ``k`` (None if absent and not required), marked used."""
        self.used.add(k)
        if k not in self.data:
            if required:
                raise self.error(k, "missing required key")
            return None
        return self.data[k]

    # a required key, or one with a number as default, gives a float; the others float | None
    @overload
    def number(self, k: str, *, required: Literal[True] = True, default: float | None = None,
               gt: float | None = None, ge: float | None = None, le: float | None = None,
               abs_le: float | None = None) -> float: ...
    @overload
    def number(self, k: str, *, required: bool, default: float, gt: float | None = None, ge: float | None = None,
               le: float | None = None, abs_le: float | None = None) -> float: ...
    @overload
    def number(self, k: str, *, required: bool, default: None = None, gt: float | None = None,
               ge: float | None = None, le: float | None = None, abs_le: float | None = None) -> float | None: ...
    def number(self, k: str, *, required: bool = True, default: float | None = None,
               gt: float | None = None, ge: float | None = None, le: float | None = None,
               abs_le: float | None = None) -> float | None:
        """A finite number (``default`` if absent and not required) within the given bounds."""
        v = self.value(k, required)
        if v is None:
            return default
        x = self.to_float(k, v)
        self._check_bounds(k, x, gt, ge, le, abs_le)
        return x

    def to_float(self, k: str, v: Any, index: int | None = None) -> float:
        """``v`` (the value of ``k``, or its element ``index``) as a finite float, else ConfigError."""
        where = "" if index is None else f"[{index}]"
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.error(k, f"expected a number{' at index ' + where if where else ''}, "
                                f"got {toml_type_name(v)} {v!r}")
        try:
            x = float(v)
        except OverflowError:  # a TOML integer has no size limit; a float has
            raise self.error(k, f"{len(str(abs(v)))}-digit integer{' at index ' + where if where else ''} is too "
                                f"large for a floating-point number (at most about 1.8e308)") from None
        if not math.isfinite(x):
            raise self.error(k, f"must be finite, got {x}{' at index ' + where if where else ''}")
        return x

    def _check_bounds(self, k: str, x: float, gt: float | None, ge: float | None, le: float | None,
                      abs_le: float | None, index: int | None = None) -> None:
        at = "" if index is None else f" (at index {index})"
        if gt is not None and not x > gt:
            raise self.error(k, f"must be > {gt:g}, got {x:g}{at}")
        if ge is not None and not x >= ge:
            raise self.error(k, f"must be >= {ge:g}, got {x:g}{at}")
        if le is not None and not x <= le:
            raise self.error(k, f"must be <= {le:g}, got {x:g}{at}")
        if abs_le is not None and not abs(x) <= abs_le:
            raise self.error(k, f"must be within [-{abs_le:g}, {abs_le:g}], got {x:g}{at}")

    @overload
    def array(self, k: str, *, required: Literal[True] = True, gt: float | None = None, ge: float | None = None,
              le: float | None = None, length: int | None = None, min_length: int = 1,
              increasing: bool = False) -> np.ndarray: ...
    @overload
    def array(self, k: str, *, required: bool, gt: float | None = None, ge: float | None = None,
              le: float | None = None, length: int | None = None, min_length: int = 1,
              increasing: bool = False) -> np.ndarray | None: ...
    def array(self, k: str, *, required: bool = True, gt: float | None = None, ge: float | None = None,
              le: float | None = None, length: int | None = None, min_length: int = 1,
              increasing: bool = False) -> np.ndarray | None:
        """An array of finite numbers as float ndarray (None if absent and not required)."""
        v = self.value(k, required)
        if v is None:
            return None
        if not isinstance(v, list):
            raise self.error(k, f"expected an array of numbers, got {toml_type_name(v)} {v!r}")
        vals = [self.to_float(k, item, i) for i, item in enumerate(v)]
        if len(vals) < min_length:
            raise self.error(k, f"expected at least {min_length} value(s), got {len(vals)}")
        if length is not None and len(vals) != length:
            raise self.error(k, f"expected {length} values (one per node), got {len(vals)}")
        for i, x in enumerate(vals):
            self._check_bounds(k, x, gt, ge, le, None, i)
        if increasing:
            for i in range(1, len(vals)):
                if not vals[i] > vals[i - 1]:
                    raise self.error(k, f"must be strictly increasing, got {vals[i - 1]:g} then {vals[i]:g} "
                                        f"at index {i}")
        return np.array(vals, dtype=float)

    @overload
    def string(self, k: str, *, required: Literal[True] = True, default: str | None = None,
               choices: tuple[str, ...] | list[str] | None = None) -> str: ...
    @overload
    def string(self, k: str, *, required: bool, default: str,
               choices: tuple[str, ...] | list[str] | None = None) -> str: ...
    @overload
    def string(self, k: str, *, required: bool, default: None = None,
               choices: tuple[str, ...] | list[str] | None = None) -> str | None: ...
    def string(self, k: str, *, required: bool = True, default: str | None = None,
               choices: tuple[str, ...] | list[str] | None = None) -> str | None:
        """A string, one of ``choices`` when given (``default`` if absent and not required)."""
        v = self.value(k, required)
        if v is None:
            return default
        if not isinstance(v, str):
            raise self.error(k, f"expected a string, got {toml_type_name(v)} {v!r}")
        if choices is not None and v not in choices:
            raise self.error(k, f"unknown value {v!r}; valid: {', '.join(choices)}")
        return v

    def boolean(self, k: str, *, default: bool) -> bool:
        """A TOML boolean (``default`` if absent)."""
        v = self.value(k, False)
        if v is None:
            return default
        if not isinstance(v, bool):
            raise self.error(k, f"expected true or false, got {toml_type_name(v)} {v!r}")
        return v

    def finish(self) -> None:
        """ConfigError for the first key no getter asked for ("unknown key (allowed here: ...)")."""
        unknown = [k for k in self.data if k not in self.used]
        if unknown:
            raise self.error(unknown[0], f"unknown key (allowed here: {', '.join(sorted(self.used))})")

    # the names of the loader this class came from (flight.scenario._Table), kept for old callers
    _get = value
    _to_float = to_float

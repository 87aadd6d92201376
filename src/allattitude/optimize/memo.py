"""In-process memory of what a solve of the very same problem would compute again.

A second ``solve`` of a problem (the same content, not only the same name) in one process reuses
the guess, the energy bound, the model's CasADi function, the collocation NLP (graph and bounds)
and its IPOPT solver object instead of building them again: on min-time-climb at 18 intervals these were 35-60 % of a compiled
solve.  The answers are the same bit for bit (a test solves twice and compares); IPOPT starts from
the same point with the same options.

Keys are content fingerprints (:func:`fingerprint`): a SHA-256 over the type names and values of
everything given (numbers by ``repr``, arrays by dtype, shape and bytes, mappings sorted, objects
by their class and attributes), so a changed bound, table or mesh is a new key.  An object it
cannot read (no ``__dict__``, or nested too deep) gives no key, and then nothing is remembered.
Each memory holds at most :data:`MAX_ENTRIES` entries (least recently used dropped); a solver
object is taken out while it runs, so two threads never share one.  :func:`clear` empties them
all (the benchmarks time a first solve that way).
"""

from __future__ import annotations

import hashlib
import threading
import types
from collections import OrderedDict
from dataclasses import fields, is_dataclass
from typing import Any, Callable, Mapping, TypeVar

import numpy as np

__all__ = ["MAX_ENTRIES", "Memory", "fingerprint", "clear", "GUESSES", "BOUNDS", "MODELS", "GRAPHS", "SOLVERS", "read_only"]

#: Entries per memory.
MAX_ENTRIES = 16
_MAX_DEPTH = 8

T = TypeVar("T")


class _Unreadable(Exception):
    """An object :func:`fingerprint` does not read."""


def _feed(h: Any, obj: Any, depth: int) -> None:
    if depth > _MAX_DEPTH:
        raise _Unreadable("nested too deep")
    h.update(type(obj).__qualname__.encode() + b"\0")
    if obj is None or isinstance(obj, (bool, int, float, complex, str, bytes)):
        h.update(repr(obj).encode() + b"\1")
    elif isinstance(obj, np.ndarray):
        h.update(f"{obj.dtype.str}{obj.shape}".encode())
        h.update(np.ascontiguousarray(obj).tobytes())
    elif isinstance(obj, np.generic):
        h.update(repr(obj.item()).encode() + b"\1")
    elif isinstance(obj, Mapping):
        for k in sorted(obj, key=repr):
            _feed(h, k, depth + 1)
            _feed(h, obj[k], depth + 1)
    elif isinstance(obj, (list, tuple, set, frozenset)):
        items = sorted(obj, key=repr) if isinstance(obj, (set, frozenset)) else obj
        for v in items:
            _feed(h, v, depth + 1)
        h.update(b"\2")
    elif isinstance(obj, (types.FunctionType, types.BuiltinFunctionType, type)):
        # a function is known by its name only where the name says what it computes: a closure or a
        # lambda of the same name can hold other values, so it makes the key unreadable (no memory)
        if isinstance(obj, types.FunctionType) and (obj.__closure__ or "<" in obj.__qualname__):
            raise _Unreadable(f"local function {obj.__qualname__}")
        h.update(f"{obj.__module__}.{obj.__qualname__}".encode())
    elif is_dataclass(obj) and not hasattr(obj, "__dict__"):
        for f in fields(obj):
            h.update(f.name.encode())
            _feed(h, getattr(obj, f.name), depth + 1)
    elif hasattr(obj, "__dict__"):
        h.update(type(obj).__module__.encode())
        for k in sorted(vars(obj)):
            h.update(k.encode())
            _feed(h, vars(obj)[k], depth + 1)
    else:
        raise _Unreadable(type(obj).__qualname__)


def fingerprint(*parts: Any) -> str | None:
    """Content key of ``parts`` (see module), or None when some part cannot be read."""
    h = hashlib.sha256()
    try:
        for part in parts:
            _feed(h, part, 0)
    except (_Unreadable, RecursionError, TypeError, ValueError):
        return None
    return h.hexdigest()


def read_only(obj: T) -> T:
    """``obj`` with the NumPy arrays among its attributes (and in their dicts) made read-only, so
    that a remembered value shared by later solves cannot be changed in place by one of them."""
    for v in list(vars(obj).values()) if hasattr(obj, "__dict__") else []:
        for a in (v.values() if isinstance(v, dict) else [v]):
            if isinstance(a, np.ndarray):
                a.flags.writeable = False
    return obj


class Memory:
    """A small least-recently-used memory of values by key (a None key is never remembered)."""

    def __init__(self, name: str) -> None:
        self.name = name
        self._items: OrderedDict[str, Any] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: str | None, make: Callable[[], T]) -> T:
        """The remembered value of ``key``, else ``make()`` (remembered)."""
        if key is None:
            return make()
        with self._lock:
            if key in self._items:
                self._items.move_to_end(key)
                return self._items[key]
        value = make()
        self.put(key, value)
        return value

    def take(self, key: str | None) -> Any:
        """Remove and return the value of ``key`` (None if absent): the caller has it to itself
        until it :meth:`put` s it back."""
        if key is None:
            return None
        with self._lock:
            return self._items.pop(key, None)

    def put(self, key: str | None, value: Any) -> None:
        if key is None:
            return
        with self._lock:
            self._items[key] = value
            self._items.move_to_end(key)
            while len(self._items) > MAX_ENTRIES:
                self._items.popitem(last=False)

    def clear(self) -> None:
        with self._lock:
            self._items.clear()

    def __len__(self) -> int:
        return len(self._items)


#: The problems' guesses by (problem, kind, plane heading).
GUESSES = Memory("guesses")
#: The energy bound's verdicts by (problem, plane heading).
BOUNDS = Memory("energy bounds")
#: The formulations' CasADi derivative functions by (formulation, parameter record).
MODELS = Memory("model functions")
#: Collocation NLPs (graph and bounds) by transcription.
GRAPHS = Memory("collocation NLPs")
#: Their IPOPT solver objects (with the compiled-object record) by NLP and options.
SOLVERS = Memory("collocation solvers")


def clear() -> None:
    """Forget everything remembered (the next solve builds everything again)."""
    for m in (GUESSES, BOUNDS, MODELS, GRAPHS, SOLVERS):
        m.clear()

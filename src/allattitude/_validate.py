"""Small input checks shared by the whole package (raise typed errors that name the argument)."""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np

from .errors import InputError, NonFiniteError, ShapeError, UnknownNameError, WorkLimitError

#: Default limit on the steps of one run (per trajectory for the batch functions); overridden by
#: the environment variable :data:`MAX_STEPS_ENV` or, per call, by a ``max_steps`` keyword.
DEFAULT_MAX_STEPS = 10_000_000
#: Default limit on the memory the output arrays of one call would need [bytes]; overridden by the
#: environment variable :data:`MAX_OUTPUT_BYTES_ENV`.
DEFAULT_MAX_OUTPUT_BYTES = 4_000_000_000
#: Runs of at most this many steps and bytes of output always go (the environment is not read: it costs
#: ~2 us a call); the limits, and the environment variables that move them, apply above.
_ALWAYS_STEPS = 100_000
_ALWAYS_BYTES = 100_000_000
MAX_STEPS_ENV = "ALLATTITUDE_MAX_STEPS"
MAX_OUTPUT_BYTES_ENV = "ALLATTITUDE_MAX_OUTPUT_BYTES"


def as_float_array(x: Any, name: str, *, trailing: tuple[int, ...] | None = None) -> np.ndarray:
    """Convert ``x`` to a float64 array, check it is finite and (optionally) its trailing shape.

    Parameters
    ----------
    x : array_like
        The value to check.
    name : str
        Argument name used in error messages.
    trailing : tuple of int, optional
        Required trailing dimensions, e.g. ``(4,)`` for quaternions or ``(3, 3)`` for matrices.
    """
    try:
        arr = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ShapeError(f"{name}: cannot be read as a float array ({exc})") from None
    if trailing is not None:
        k = len(trailing)
        if arr.ndim < k or tuple(arr.shape[arr.ndim - k :]) != tuple(trailing):
            raise ShapeError(f"{name}: expected shape (..., {', '.join(map(str, trailing))}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        _refuse_none(x, name)  # None reads as NaN: say what was passed instead
        bad = np.argwhere(~np.isfinite(arr))
        where = tuple(int(i) for i in bad[0]) if bad.size else ()
        raise NonFiniteError(f"{name}: contains NaN or infinity (first at index {where})")
    return arr


def _refuse_none(x: Any, name: str) -> None:
    """ShapeError if ``x`` is None or a sequence holding None (which NumPy reads as NaN)."""
    if x is None:
        raise ShapeError(f"{name}: expected a number or an array of numbers, got None")
    try:
        obj = np.asarray(x, dtype=object)
    except (TypeError, ValueError):  # pragma: no cover - it was readable as float64
        return
    if not obj.size:
        return
    hits = np.argwhere(np.vectorize(lambda v: v is None, otypes=[bool])(obj))
    if len(hits):
        where = tuple(int(i) for i in hits[0])
        raise ShapeError(f"{name}: expected numbers, got None at index {where}")


def _real(x: Any, name: str, error: type, what: str) -> float:
    """``x`` as a float (any finite check is the caller's); ``error`` naming ``name`` if not a real number.

    The one rule for scalar arguments: Python and NumPy real numbers and 0-d arrays are numbers;
    strings (even ``"1.5"``), bytes, booleans, None, complex values and arrays or sequences of any
    other size are not, and integers too large for a float are refused with their size.
    """
    if isinstance(x, (bool, np.bool_, str, bytes)) or x is None:
        raise error(f"{name}: expected {what}, got {type(x).__name__} {_short_repr(x)}")
    if isinstance(x, (np.ndarray, list, tuple)):
        a = np.asarray(x, dtype=object)
        if a.size != 1 or a.ndim > 0:
            raise error(f"{name}: expected a single number, got {type(x).__name__} of shape {a.shape}")
        x = a.item()
        if isinstance(x, (bool, np.bool_, str, bytes)) or x is None:
            raise error(f"{name}: expected {what}, got {type(x).__name__} {_short_repr(x)}")
    try:
        return float(x)
    except OverflowError:
        raise error(f"{name}: {_short_repr(x)} is too large for a floating-point number") from None
    except (TypeError, ValueError):
        raise error(f"{name}: expected {what}, got {type(x).__name__} {_short_repr(x)}") from None


def finite_float(x: Any, name: str, error: type = InputError) -> float:
    """Return ``x`` as a finite float, else raise ``error`` naming ``name`` and what was passed.

    Accepts Python and NumPy real numbers and 0-d arrays; refuses strings (a string is not a
    number, even ``"1.5"``), booleans, None, complex values, arrays of any other size and integers
    too large for a float (each with its own message). A non-finite value raises
    :class:`NonFiniteError` unless ``error`` is more specific. The one scalar check of the package:
    every entry point (``propagate``, ``simulate``, ``simulate_batch``, ...) reads its numbers here.
    """
    v = _real(x, name, error, "a number")
    if not math.isfinite(v):
        raise (NonFiniteError if error is InputError else error)(f"{name}: must be finite, got {v}")
    return v


def _short_repr(x: Any, limit: int = 40) -> str:
    r = repr(x)
    if len(r) <= limit:
        return r
    if isinstance(x, int):
        return f"a {len(str(abs(x)))}-digit integer ({r[:12]}...)"
    return r[: limit - 3] + "..."


def positive_float(x: Any, name: str, error: type = InputError) -> float:
    """Return ``x`` as a finite float > 0, else raise ``error`` (InputError; StepSizeError for steps).

    The same rule as :func:`finite_float` (a string is not a number); a non-finite value raises
    :class:`NonFiniteError` unless ``error`` is more specific.
    """
    v = _real(x, name, error, "a positive number")
    if not math.isfinite(v):
        raise (NonFiniteError if error is InputError else error)(f"{name}: must be finite, got {v}")
    if v <= 0.0:
        raise error(f"{name}: must be > 0, got {v}")
    return v


def bounded_float(x: Any, name: str, *, gt: float | None = None, ge: float | None = None,
                  error: type = InputError) -> float:
    """:func:`finite_float` that is also > ``gt`` and/or >= ``ge`` (else ``error`` naming ``name``)."""
    v = finite_float(x, name, error)
    if gt is not None and not v > gt:
        raise error(f"{name}: must be > {gt:g}, got {v:g}")
    if ge is not None and not v >= ge:
        raise error(f"{name}: must be >= {ge:g}, got {v:g}")
    return v


def bounded_array(x: Any, name: str, *, gt: float | None = None, ge: float | None = None,
                  length: int | None = None, min_length: int = 1, increasing: bool = False,
                  error: type = InputError) -> np.ndarray:
    """A finite 1-D float array with bounds on its values and length (else ``error`` naming ``name``)."""
    a = as_float_array(x, name)
    if a.ndim != 1:
        raise ShapeError(f"{name}: expected a 1-D array, got shape {a.shape}")
    if a.size < min_length:
        raise error(f"{name}: expected at least {min_length} values, got {a.size}")
    if length is not None and a.size != length:
        raise error(f"{name}: expected {length} values (one per node), got {a.size}")
    for bound, bad in ((gt, None if gt is None else ~(a > gt)), (ge, None if ge is None else ~(a >= ge))):
        if bad is not None and bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise error(f"{name}: must be {'>' if bound is gt else '>='} {bound:g}, got {a[i]:g} at index {i}")
    if increasing and a.size > 1 and not np.all(np.diff(a) > 0):
        i = int(np.flatnonzero(~(np.diff(a) > 0))[0]) + 1
        raise error(f"{name}: must be strictly increasing, got {a[i - 1]:g} then {a[i]:g} at index {i}")
    return a


def choose(name: str, value: str, valid: "dict[str, Any] | list[str] | tuple[str, ...]", what: str) -> str:
    """Check that ``value`` is one of ``valid``; the error lists the valid names."""
    keys = list(valid)
    if not isinstance(value, str) or value not in keys:
        raise UnknownNameError(f"{name}: unknown {what} {value!r}; valid: {', '.join(sorted(keys))}")
    return value


def _env_limit(var: str, default: int) -> int:
    raw = os.environ.get(var)
    if raw is None or raw.strip() == "":
        return default
    try:
        v = float(raw)
    except ValueError:
        v = math.nan
    if not (math.isfinite(v) and v >= 1 and v == int(v)):
        raise InputError(f"environment variable {var}={raw!r}: expected a positive integer")
    return int(v)


def work_limits() -> tuple[int, int]:
    """(step limit, output-byte limit) in force: the defaults, or the environment's overrides.

    ``ALLATTITUDE_MAX_STEPS`` (default :data:`DEFAULT_MAX_STEPS` = 10^7) bounds the steps of one
    run (per trajectory in a batch); ``ALLATTITUDE_MAX_OUTPUT_BYTES`` (default
    :data:`DEFAULT_MAX_OUTPUT_BYTES` = 4 GB) bounds the memory its output arrays would need.
    Runs of at most 10^5 steps and 100 MB of output always go (no environment lookup).
    """
    return (_env_limit(MAX_STEPS_ENV, DEFAULT_MAX_STEPS),
            _env_limit(MAX_OUTPUT_BYTES_ENV, DEFAULT_MAX_OUTPUT_BYTES))


def check_work(what: str, steps: float, output_bytes: float, *, max_steps: int | None = None,
               count: "str | tuple[str, float, float]" = "steps") -> int:
    """Refuse, before it starts, a run of more steps or more output memory than allowed.

    Parameters
    ----------
    what : str
        The call, for the message (e.g. ``"propagate"``).
    steps : float
        Steps the run would take (may be ``inf`` for an overflowing duration / step).
    output_bytes : float
        Memory its output arrays would need [bytes] (may be ``inf``).
    max_steps : int, optional
        The caller's explicit step limit; replaces the default/environment step limit.
    count : str or (str, float, float)
        How ``steps`` was computed, for the message: text, or ``(names, duration, step)`` formatted
        only when the message is needed (e.g. ``("duration / step", 1e7, 0.01)``).

    Returns
    -------
    int
        The step limit that applied.

    Raises
    ------
    WorkLimitError
        Too many steps, or too much output memory; the message says how much and why.
    """
    if steps <= _ALWAYS_STEPS and output_bytes <= _ALWAYS_BYTES and (max_steps is None or steps <= max_steps):
        return DEFAULT_MAX_STEPS if max_steps is None else int(max_steps)  # small: no environment lookup (~2 us)
    step_limit, byte_limit = work_limits()
    if max_steps is not None:
        step_limit = int(max_steps)
    if steps <= step_limit and output_bytes <= byte_limit:  # the common case: no message to build
        return step_limit
    if isinstance(count, tuple):
        count = f"{count[0]} = {count[1]:g} / {count[2]:g}"
    override = ("raise max_steps" if max_steps is not None else
                f"pass max_steps=N or set the environment variable {MAX_STEPS_ENV}")
    if not steps <= step_limit:  # also catches NaN and inf
        amount = f"= {steps:.3g} steps" if math.isfinite(steps) else "overflows (more than 1.8e308 steps)"
        kind = ("the given max_steps" if max_steps is not None else
                "the default limit" if step_limit == DEFAULT_MAX_STEPS else f"the limit set by {MAX_STEPS_ENV}")
        mem = (f" (its output alone would need {output_bytes / 1e9:.3g} GB)"
               if math.isfinite(output_bytes) and output_bytes >= 1e8 else "")
        raise WorkLimitError(
            f"{what}: {count} {amount}, above {kind} of {step_limit:.3g} steps{mem}; refused before starting: "
            f"use a longer step or a shorter duration, or {override}")
    if not output_bytes <= byte_limit:
        amount = f"{output_bytes / 1e9:.3g} GB" if math.isfinite(output_bytes) else "more than any memory"
        raise WorkLimitError(
            f"{what}: the output of {steps:.3g} steps would need {amount} of memory, above the limit of "
            f"{byte_limit / 1e9:.3g} GB; refused before starting: use a longer step, a shorter duration or keep "
            f"fewer samples, or set the environment variable {MAX_OUTPUT_BYTES_ENV}")
    return step_limit

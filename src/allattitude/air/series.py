"""A wind time series added to a wind model: how turbulence along a flown path reaches the simulator.

A frozen Dryden field (:mod:`allattitude.air.turbulence`) is a function of the distance flown
through the air; sampled along a path it becomes a function of time at the aircraft.  A
:class:`WindSeries` holds that function as NED vectors at increasing times (linear between the
nodes, held outside them) plus a base wind model (``None`` = still air) whose field it is added
to.  Its record (code 6, :func:`allattitude.air.wind.wind_series`) rides in the flight parameter
record like any other wind model, so the compiled kernel, the Python driver and the recorder read
it with the same code.  Numeric runtimes only (NumPy, numba); not CasADi.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputError, ShapeError
from .wind import MODEL_CODES, wind_field

__all__ = ["WindSeries"]


@dataclass(frozen=True, eq=False)
class WindSeries:
    """NED wind vectors ``w_ned_mps`` (n, 3) at times ``t_s`` (n >= 2, strictly increasing), added to
    ``base`` (a wind model of :mod:`allattitude.air.models`, or None for still air).

    ``name`` is ``"series"``; ``label`` says what made it (e.g. ``"dryden"``) for the settings.
    """

    t_s: np.ndarray
    w_ned_mps: np.ndarray
    base: Any = None
    label: str = "series"
    name: str = field(default="series", init=False)

    def __post_init__(self) -> None:
        from .models import WIND_MODELS

        t = np.ascontiguousarray(np.asarray(self.t_s, dtype=float))
        w = np.ascontiguousarray(np.asarray(self.w_ned_mps, dtype=float))
        if t.ndim != 1 or t.size < 2:
            raise ShapeError(f"WindSeries.t_s: expected at least 2 times in a 1-D array, got shape {t.shape}")
        if w.shape != (t.size, 3):
            raise ShapeError(f"WindSeries.w_ned_mps: expected shape ({t.size}, 3), got {w.shape}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(w))):
            raise InputError("WindSeries: t_s and w_ned_mps must be finite")
        if np.any(np.diff(t) <= 0.0):
            raise InputError("WindSeries.t_s: must be strictly increasing")
        if self.base is not None and not isinstance(self.base, WIND_MODELS):
            raise InputError(f"WindSeries.base: expected a wind model of allattitude.air or None, got "
                             f"{type(self.base).__name__}")
        object.__setattr__(self, "t_s", t)
        object.__setattr__(self, "w_ned_mps", w)

    @property
    def base_name(self) -> str:
        """The base model's name ("none" for still air)."""
        return "none" if self.base is None else str(self.base.name)

    def record(self) -> np.ndarray:
        """``[6, n, base offset, t, W_n, W_e, W_d, base record]`` (float64, contiguous)."""
        n = self.t_s.size
        base = np.zeros(1) if self.base is None else self.base.record()  # code 0: still air
        head = np.array([float(MODEL_CODES["series"]), float(n), float(3 + 4 * n)])
        return np.ascontiguousarray(np.concatenate([head, self.t_s, self.w_ned_mps[:, 0], self.w_ned_mps[:, 1],
                                                    self.w_ned_mps[:, 2], base]), dtype=np.float64)

    def evaluate(self, x_m: Any, y_m: Any, h_m: Any, t_s: Any) -> Any:
        """``(w, w_t, grad)`` at the given position(s) and time(s) (:mod:`allattitude.air.wind`)."""
        return wind_field(x_m, y_m, h_m, t_s, self.record())

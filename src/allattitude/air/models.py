"""The wind models as data: frozen dataclasses of SI parameters, checked on construction.

Each model has ``name`` (its ``[wind] model`` value), :meth:`record` (the flat float64 parameter
array that :func:`allattitude.air.wind.wind_field` reads, the form compiled code and CasADi
graphs take) and :meth:`evaluate` (the pure evaluator of :mod:`allattitude.air.wind` called with
the model's parameters, on floats, arrays or CasADi symbols).  Bad parameters raise
:class:`~allattitude.errors.InputError` (NonFiniteError for NaN/inf) naming the class and field,
e.g. ``PowerLawShear.exponent: must be > 0, got -0.1``.

Angles are radians here (``from_rad``, ``up_rad``); degrees only in the TOML tables
(:mod:`allattitude.air.config`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, ClassVar, Union

import numpy as np

from .._validate import finite_float
from ..errors import InputError, ShapeError
from ..flight.model.tables import pchip
from .wind import (MODEL_CODES, wind_field, wind_gust, wind_log, wind_none, wind_power, wind_table,
                   wind_uniform)

__all__ = ["NoWind", "UniformWind", "PowerLawShear", "LogShear", "TabulatedWind", "DiscreteGust",
           "WindModel", "WIND_MODELS", "GUST_SHAPES"]

#: ``DiscreteGust.shape`` values: the handbook's rise-and-hold, and the rise-and-return pulse.
GUST_SHAPES = ("ramp", "pulse")


def _check(obj: Any, name: str, value: Any, *, gt: float | None = None, ge: float | None = None,
           lt: float | None = None, abs_le: float | None = None) -> float:
    """``value`` as a finite float within the bounds, else InputError naming ``Class.name``."""
    where = f"{type(obj).__name__}.{name}"
    x = finite_float(value, where)  # the package's one scalar check (a string is not a number)
    if gt is not None and not x > gt:
        raise InputError(f"{where}: must be > {gt:g}, got {x:g}")
    if ge is not None and not x >= ge:
        raise InputError(f"{where}: must be >= {ge:g}, got {x:g}")
    if lt is not None and not x < lt:
        raise InputError(f"{where}: must be < {lt:g}, got {x:g}")
    if abs_le is not None and not abs(x) <= abs_le:
        raise InputError(f"{where}: must be within [-{abs_le:g}, {abs_le:g}], got {x:g}")
    return x


def _set(obj: Any, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)  # frozen dataclass: normalize in __post_init__


class _Model:
    """Shared behaviour: the record and the evaluator on the model's own parameters."""

    name: ClassVar[str]

    def record(self) -> np.ndarray:
        """``[code, parameters...]`` (float64, contiguous) for :func:`~allattitude.air.wind.wind_field`."""
        return np.ascontiguousarray(np.concatenate([[float(MODEL_CODES[self.name])], self._params()]),
                                    dtype=np.float64)

    def _params(self) -> np.ndarray:
        return np.zeros(0)

    def evaluate(self, x_m: Any, y_m: Any, h_m: Any, t_s: Any) -> Any:
        """``(w, w_t, grad)`` at the given position(s) and time(s) (:mod:`allattitude.air.wind`)."""
        return wind_field(x_m, y_m, h_m, t_s, self.record())

    def as_dict(self) -> dict[str, Any]:
        """The parameters by field name (tuples for the table), with ``model``."""
        return {"model": self.name, **{f.name: getattr(self, f.name) for f in fields(self)}}  # type: ignore[arg-type]


@dataclass(frozen=True)
class NoWind(_Model):
    """Still air (``model = "none"``)."""

    name: ClassVar[str] = "none"

    def evaluate(self, x_m: Any, y_m: Any, h_m: Any, t_s: Any) -> Any:
        return wind_none(x_m, y_m, h_m, t_s)


@dataclass(frozen=True)
class UniformWind(_Model):
    """A steady horizontal wind, the same everywhere (``model = "uniform"``).

    Parameters
    ----------
    speed_mps : float
        >= 0 [m/s].
    from_rad : float
        Direction it blows from, meteorological (0 = from north, pi/2 = from east) [rad].
    """

    speed_mps: float
    from_rad: float = 0.0
    name: ClassVar[str] = "uniform"

    def __post_init__(self) -> None:
        _set(self, "speed_mps", _check(self, "speed_mps", self.speed_mps, ge=0.0))
        _set(self, "from_rad", _check(self, "from_rad", self.from_rad))

    def _params(self) -> np.ndarray:
        return np.array([self.speed_mps, self.from_rad])

    def evaluate(self, x_m: Any, y_m: Any, h_m: Any, t_s: Any) -> Any:
        return wind_uniform(x_m, y_m, h_m, t_s, self.speed_mps, self.from_rad)


@dataclass(frozen=True)
class PowerLawShear(_Model):
    """Power-law shear ``W(h) = speed_mps (h / reference_h_m)^exponent`` (``model = "power"``).

    Below ``min_h_m`` linear to zero at h = 0, zero below ground (:func:`~allattitude.air.wind.wind_power`).
    """

    speed_mps: float
    from_rad: float
    reference_h_m: float
    exponent: float = 1.0 / 7.0
    min_h_m: float = 1.0
    name: ClassVar[str] = "power"

    def __post_init__(self) -> None:
        _set(self, "speed_mps", _check(self, "speed_mps", self.speed_mps, ge=0.0))
        _set(self, "from_rad", _check(self, "from_rad", self.from_rad))
        _set(self, "reference_h_m", _check(self, "reference_h_m", self.reference_h_m, gt=0.0))
        _set(self, "exponent", _check(self, "exponent", self.exponent, gt=0.0, lt=10.0))
        _set(self, "min_h_m", _check(self, "min_h_m", self.min_h_m, gt=0.0))

    def _params(self) -> np.ndarray:
        return np.array([self.speed_mps, self.from_rad, self.reference_h_m, self.exponent, self.min_h_m])

    def evaluate(self, x_m: Any, y_m: Any, h_m: Any, t_s: Any) -> Any:
        return wind_power(x_m, y_m, h_m, t_s, self.speed_mps, self.from_rad, self.reference_h_m, self.exponent,
                          self.min_h_m)


@dataclass(frozen=True)
class LogShear(_Model):
    """Logarithmic shear ``W(h) = speed_mps ln(h/z0) / ln(h_ref/z0)`` (``model = "log"``); zero at h <= z0."""

    speed_mps: float
    from_rad: float
    reference_h_m: float
    roughness_m: float = 0.03
    name: ClassVar[str] = "log"

    def __post_init__(self) -> None:
        _set(self, "speed_mps", _check(self, "speed_mps", self.speed_mps, ge=0.0))
        _set(self, "from_rad", _check(self, "from_rad", self.from_rad))
        _set(self, "roughness_m", _check(self, "roughness_m", self.roughness_m, gt=0.0))
        _set(self, "reference_h_m", _check(self, "reference_h_m", self.reference_h_m, gt=self.roughness_m))

    def _params(self) -> np.ndarray:
        return np.array([self.speed_mps, self.from_rad, self.reference_h_m, self.roughness_m])

    def evaluate(self, x_m: Any, y_m: Any, h_m: Any, t_s: Any) -> Any:
        return wind_log(x_m, y_m, h_m, t_s, self.speed_mps, self.from_rad, self.reference_h_m, self.roughness_m)


@dataclass(frozen=True)
class TabulatedWind(_Model):
    """A tabulated profile (``model = "table"``): speed and direction at altitudes ``h_m``.

    The tabulated speeds and directions are turned into north/east components at the nodes and
    each component is interpolated by a monotone PCHIP cubic in h (C1; linear for two nodes; no
    overshoot; no angle wrap to handle), held at the end values outside the table.

    Parameters
    ----------
    h_m : sequence of float, shape (n,), n >= 2
        Strictly increasing altitudes [m].
    speed_mps : sequence of float, shape (n,)
        >= 0 [m/s].
    from_rad : sequence of float, shape (n,)
        Direction each blows from [rad], meteorological.
    """

    h_m: tuple[float, ...]
    speed_mps: tuple[float, ...]
    from_rad: tuple[float, ...]
    name: ClassVar[str] = "table"

    def __post_init__(self) -> None:
        cols = {}
        for k in ("h_m", "speed_mps", "from_rad"):
            v = np.asarray(getattr(self, k), dtype=object)
            if v.ndim != 1:
                raise ShapeError(f"TabulatedWind.{k}: expected a 1-D sequence, got shape {v.shape}")
            cols[k] = tuple(_check(self, f"{k}[{i}]", x, ge=0.0 if k == "speed_mps" else None)
                            for i, x in enumerate(v))
        n = len(cols["h_m"])
        if n < 2:
            raise ShapeError(f"TabulatedWind.h_m: expected at least 2 altitudes, got {n}")
        for k in ("speed_mps", "from_rad"):
            if len(cols[k]) != n:
                raise ShapeError(f"TabulatedWind.{k}: expected {n} values (one per altitude), got {len(cols[k])}")
        h = cols["h_m"]
        for i in range(1, n):
            if not h[i] > h[i - 1]:
                raise InputError(f"TabulatedWind.h_m: must be strictly increasing, got {h[i - 1]:g} then {h[i]:g} "
                                 f"at index {i}")
        for k, col in cols.items():
            _set(self, k, col)

    def components(self) -> tuple[np.ndarray, np.ndarray]:
        """The tabulated north and east components [m/s], shape (n,) each."""
        s, f = np.array(self.speed_mps), np.array(self.from_rad)
        return -s * np.cos(f), -s * np.sin(f)

    def _params(self) -> np.ndarray:
        wn, we = self.components()
        rec_n = pchip(np.array(self.h_m), wn, "wind north").record()
        rec_e = pchip(np.array(self.h_m), we, "wind east").record()
        # record = [code, offset of the east table, north table..., east table...]
        return np.concatenate([[2.0 + rec_n.size], rec_n, rec_e])

    def evaluate(self, x_m: Any, y_m: Any, h_m: Any, t_s: Any) -> Any:
        rec = self.record()
        return wind_table(x_m, y_m, h_m, t_s, rec, 2, int(rec[1]))


@dataclass(frozen=True)
class DiscreteGust(_Model):
    """A steady wind plus one discrete 1-cosine gust in time at the aircraft (``model = "gust"``).

    MIL-F-8785C (3.7.4) and MIL-HDBK-1797 define the gust in space, ``v = (v_m/2)(1 - cos(pi x/d_m))``
    for ``0 <= x <= d_m`` with x the distance flown into it (v_m beyond); simulators fly it in time
    (MATLAB's Discrete Wind Gust block integrates the airspeed from the start time; JSBSim's
    1-cosine gust is given in durations).  Here it is a function of time at the aircraft, the
    usual form for a point-mass model: ``x = airspeed_mps (t - start_s)``, i.e. the build-up time
    is ``length_m / airspeed_mps`` -- the airspeed at which the gust is flown through, a constant,
    so the wind stays a field W(t) with only a time derivative.

    Parameters
    ----------
    start_s : float
        When the gust begins [s].
    length_m : float
        ``d_m`` > 0, the distance over which it builds up [m].
    amplitude_mps : float
        ``v_m`` [m/s] (negative reverses it).
    airspeed_mps : float
        > 0 [m/s], turns ``length_m`` into the build-up time.
    speed_mps : float
        The steady wind (>= 0, default 0) [m/s].
    from_rad : float
        Direction the steady wind and the gust blow from, meteorological [rad].
    up_rad : float
        The gust's angle above the horizontal, within [-pi/2, pi/2] (pi/2 = updraft) [rad].
    shape : {"ramp", "pulse"}
        "ramp": the handbook's rise over d_m and hold; "pulse": rise over d_m, back to zero over
        the next d_m.
    """

    start_s: float
    length_m: float
    amplitude_mps: float
    airspeed_mps: float
    speed_mps: float = 0.0
    from_rad: float = 0.0
    up_rad: float = 0.0
    shape: str = "ramp"
    name: ClassVar[str] = "gust"

    def __post_init__(self) -> None:
        _set(self, "start_s", _check(self, "start_s", self.start_s))
        _set(self, "length_m", _check(self, "length_m", self.length_m, gt=0.0))
        _set(self, "amplitude_mps", _check(self, "amplitude_mps", self.amplitude_mps))
        _set(self, "airspeed_mps", _check(self, "airspeed_mps", self.airspeed_mps, gt=0.0))
        _set(self, "speed_mps", _check(self, "speed_mps", self.speed_mps, ge=0.0))
        _set(self, "from_rad", _check(self, "from_rad", self.from_rad))
        _set(self, "up_rad", _check(self, "up_rad", self.up_rad, abs_le=math.pi / 2))
        if self.shape not in GUST_SHAPES:
            raise InputError(f"DiscreteGust.shape: unknown value {self.shape!r}; valid: {', '.join(GUST_SHAPES)}")

    @property
    def rise_s(self) -> float:
        """The build-up time ``length_m / airspeed_mps`` [s]."""
        return self.length_m / self.airspeed_mps

    @property
    def span_s(self) -> float:
        """How long after ``start_s`` the gust keeps changing [s]."""
        return self.rise_s * (1.0 if self.shape == "ramp" else 2.0)

    def _params(self) -> np.ndarray:
        return np.array([self.speed_mps, self.from_rad, self.up_rad, self.start_s, self.rise_s, self.span_s,
                         self.amplitude_mps])

    def evaluate(self, x_m: Any, y_m: Any, h_m: Any, t_s: Any) -> Any:
        return wind_gust(x_m, y_m, h_m, t_s, self.speed_mps, self.from_rad, self.up_rad, self.start_s, self.rise_s,
                         self.span_s, self.amplitude_mps)


#: Any of the wind models.
WindModel = Union[NoWind, UniformWind, PowerLawShear, LogShear, TabulatedWind, DiscreteGust]
#: The wind model classes (for ``isinstance`` checks).
WIND_MODELS = (NoWind, UniformWind, PowerLawShear, LogShear, TabulatedWind, DiscreteGust)

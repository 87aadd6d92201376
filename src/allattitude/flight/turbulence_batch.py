"""``simulate_batch`` in Dryden turbulence: one independent stream per row (docs/air.md).

The reference pass (the base wind, no turbulence) flies every row in parallel; each row's field
(stream ``row``) is then sampled along its own path and the row flown again in it, ``passes``
times, one row per kernel call (the kernel reads one wind record).  Row r equals
``simulate(..., turbulence_row=r)``'s series construction on the same path.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from .eom import Env, Mode
from .turbulence import path_of, series_wind, turbulence_settings

__all__ = ["batch_in_turbulence"]


def _row_path(form: Any, env: Env, batch: Any, r: int, t_end: float) -> tuple[np.ndarray, ...]:
    ok = batch.valid[r]
    t, Y = batch.t_s[r, ok], batch.states[r, ok]
    std = form.standard_arrays(t, Y, Mode(), env)
    return path_of(t, std["speed_mps"], std["heading_rad"], t_end)


def batch_in_turbulence(simulate_batch: Callable[..., Any], flight_batch: type, form: Any, env: Env, formulation: str, aircraft: Any,
                        ini: list, ctl: list, masses: np.ndarray, tf: np.ndarray, duration_s: float, step_s: float,
                        keep: Any, wind: Any, turbulence: Any, passes: int, streams: Any, kw: dict[str, Any]
                        ) -> Any:
    """The batch of ``simulate_batch`` with row r in stream ``streams[r]`` (default r) of ``turbulence``
    (``flight_batch``: the FlightBatch class, passed in: no import cycle)."""
    from ..errors import InputError, ShapeError

    n = len(ini)
    ids = list(range(n)) if streams is None else [v for v in np.asarray(streams).ravel()]
    if len(ids) != n:
        raise ShapeError(f"turbulence_rows: expected {n} stream numbers, got {len(ids)}")
    if not all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) and v >= 0 for v in ids):
        raise InputError("turbulence_rows: every entry must be an integer >= 0")
    ref = simulate_batch(formulation, aircraft, ini, ctl, duration_s, step_s, keep="all", mass_kg=masses,
                         thrust_factor=tf, wind=wind, **kw)
    t0 = float(kw["t0_s"])
    t_end = t0 + float(duration_s)
    rows: list[Any] = []
    changes = np.zeros(n)
    for r in range(n):
        renv = Env(aircraft=aircraft, controls=ctl[r], g=env.g)
        h0 = float(ini[r].h_m)
        one, path = ref, _row_path(form, renv, ref, r, t_end)
        series = None
        for k in range(passes):
            series = series_wind(turbulence, wind, path, h0, t0, t_end, step_s, int(ids[r]), 0.0)
            one = simulate_batch(formulation, aircraft, ini[r], ctl[r], duration_s, step_s, keep="all",
                                 mass_kg=masses[r], thrust_factor=tf[r], wind=series, **kw)
            path = _row_path(form, renv, one, 0, t_end)
        assert series is not None
        again = series_wind(turbulence, wind, path, h0, t0, t_end, step_s, int(ids[r]), 0.0)
        ok = one.valid[0]
        t = one.t_s[0, ok]
        z = np.zeros_like(t)
        changes[r] = float(np.max(np.abs(np.array(again.evaluate(z, z, z, t)[0])
                                         - np.array(series.evaluate(z, z, z, t)[0]))))
        if keep != "all":
            one = simulate_batch(formulation, aircraft, ini[r], ctl[r], duration_s, step_s, keep=keep,
                                 mass_kg=masses[r], thrust_factor=tf[r], wind=series, **kw)
        rows.append(one)
    cat = lambda name: np.concatenate([getattr(b, name) for b in rows])  # noqa: E731
    settings = dict(rows[0].settings, n=n, keep=keep)
    if wind is None:
        settings.pop("wind", None)
    else:
        settings["wind"] = wind.name
    settings["turbulence"] = dict(turbulence_settings(turbulence, float(ini[0].h_m), 0, passes,
                                                      float(np.max(changes))), row="per row")
    return flight_batch(rows[0].formulation, rows[0].state_names, cat("t_s"), cat("states"),
                       None if rows[0].epsilon is None else cat("epsilon"), cat("valid"), cat("final_t_s"),
                       cat("final_states"), cat("status"), cat("reason"), cat("steps"), settings)

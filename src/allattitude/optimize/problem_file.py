"""Problem files (TOML), strictly checked: every error names the file and the dotted key.

Schema (keys other than these are errors)::

    name = "my-climb"          # optional (default: the file's stem)
    description = "..."        # optional
    aircraft = "f4"            # a built-in aircraft by name, or an [aircraft] table as in scenario files
    [initial]                  # the scenario keys: h_m, speed_mps, heading_deg, flight_path_deg
                               # (required); x_m, y_m, bank_deg, mass_kg (optional)
    [final]                    # each a number (equality) or a [min, max] pair: h_m, speed_mps, mach,
                               # heading_deg, flight_path_deg, bank_deg, x_m, y_m
    [bounds]                   # each [min, max]: lift_coefficient, throttle, roll_rate_dps, bank_deg,
                               # load_factor, h_m, mach, alpha_deg, dynamic_pressure_pa, speed_mps,
                               # duration_s (required); a control with min == max is held fixed
    [interior]                 # optional: conditions at one interior point of free time, keys as
                               # [final] (flight_path_deg = 90: pass through the vertical climb)
    [problem]                  # objective = "min_time" | "min_fuel" (default min_time),
                               # formulation (default "euler"), guess = "energy" | "straight",
                               # open_initial = ["bank_deg"] (the optimizer picks the initial bank)
    [solver]                   # method = "collocation", nodes (default 30), tol, max_iter, refine,
                               # refine_tol, resim_step_s, smoothing, compile (true: C-compiled NLP)
    [tolerances]               # re-simulation tolerances (absolute): h_m, speed_mps, angle_deg, position_m, mach,
                               # load_factor, dynamic_pressure_pa, lift_coefficient, roll_rate_dps
    [wind]                     # optional: the deterministic wind it is flown in (docs/air.md), read by
                               # allattitude.air.config.wind_from_table (a gust's airspeed defaults to
                               # the initial speed)

Example: the minimum-time climb as a file (``docs/optimization.md``).
"""

from __future__ import annotations

import math
import os
import tomllib
from pathlib import Path
from typing import Any, Mapping

from ..errors import ConfigError
from ..flight.scenario import aircraft_from_mapping, initial_from_mapping
from ..tomlio import TomlTable, read_text_file
from .problem import (BOUND_KEYS, DEFAULT_TOLERANCES, FINAL_KEYS, GUESSES, OBJECTIVES, OPEN_INITIAL_KEYS,
                      SOLVER_DEFAULTS, Problem)

__all__ = ["load_problem_file", "load_problem_text", "problem_from_mapping"]



def _range(t: TomlTable, k: str, *, pair_only: bool) -> tuple[float, float]:
    v = t.value(k, True)
    if isinstance(v, list):
        if len(v) != 2:
            raise t.error(k, f"expected [min, max], got {len(v)} values")
        lo, hi = t.to_float(k, v[0], 0), t.to_float(k, v[1], 1)
        if lo > hi:
            raise t.error(k, f"inverted bound [{lo:g}, {hi:g}] (min > max)")
        return lo, hi
    if pair_only:
        raise t.error(k, f"expected a [min, max] pair, got {v!r}")
    x = t.to_float(k, v)
    return x, x


def _ranges(top: TomlTable, name: str, keys: tuple[str, ...], *, required: bool, pair_only: bool,
            source: str) -> tuple[TomlTable, dict[str, tuple[float, float]]]:
    """The table ``name`` of ranges (each key one of ``keys``): the checked table and its ranges."""
    t = TomlTable(top.value(name, required) or {}, name, source)
    out = {}
    for k in list(t.data):
        if k not in keys:
            t.used.update(keys)
            t.finish()  # raises: unknown key, listing the allowed ones
        out[k] = _range(t, k, pair_only=pair_only)
    return t, out


def problem_from_mapping(d: Mapping[str, Any], source: str = "<mapping>", default_name: str = "problem") -> Problem:
    """A :class:`Problem` from parsed TOML (see the module docstring for the schema)."""
    from ..flight.aircraft import get_aircraft
    from ..flight.eom import list_formulations

    top = TomlTable(d, "", source)
    name = top.string("name", required=False, default=default_name)
    description = top.string("description", required=False, default="")
    ac = top.value("aircraft", False)
    if ac is None:
        aircraft = get_aircraft("f4")
    elif isinstance(ac, str):
        try:
            aircraft = get_aircraft(ac)
        except ConfigError:
            raise
        except Exception as exc:  # UnknownNameError and friends: name the key
            msg = str(exc)  # its own message may start with the key already
            raise top.error("aircraft", msg.removeprefix("aircraft: ")) from None
    else:
        aircraft = aircraft_from_mapping(ac, source)
    initial = initial_from_mapping(top.value("initial", True), source)

    fin, final = _ranges(top, "final", FINAL_KEYS, required=True, pair_only=False, source=source)
    if not final:
        raise fin.error(None, "give at least one terminal condition")
    _, interior = _ranges(top, "interior", FINAL_KEYS, required=False, pair_only=False, source=source)
    bt, bounds = _ranges(top, "bounds", BOUND_KEYS, required=True, pair_only=True, source=source)
    if "duration_s" not in bounds:
        raise bt.error("duration_s", "missing required key (the range of the free final time)")
    if bounds["duration_s"][0] <= 0:
        raise bt.error("duration_s", f"must be > 0, got {list(bounds['duration_s'])}")
    for k in ("throttle",):
        if k in bounds and not (0.0 <= bounds[k][0] and bounds[k][1] <= 1.0):
            raise bt.error(k, f"must lie within [0, 1], got {list(bounds[k])}")

    pt = TomlTable(top.value("problem", False) or {}, "problem", source)
    pt.used.update(("objective", "formulation", "guess", "open_initial"))  # listed if a key is unknown
    objective = pt.string("objective", required=False, default="min_time", choices=OBJECTIVES)
    formulation = pt.string("formulation", required=False, default="euler", choices=list_formulations())
    guess = pt.string("guess", required=False, default="straight", choices=GUESSES)
    open_initial: tuple[str, ...] = ()
    if pt.has("open_initial"):
        v = pt.value("open_initial", True)
        if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
            raise pt.error("open_initial", f"expected an array of strings, got {v!r}")
        bad = [x for x in v if x not in OPEN_INITIAL_KEYS]
        if bad:
            raise pt.error("open_initial", f"{bad[0]!r} cannot be left open (allowed: {', '.join(OPEN_INITIAL_KEYS)})")
        open_initial = tuple(v)
    pt.finish()

    st = TomlTable(top.value("solver", False) or {}, "solver", source)
    st.used.update(("method", "nodes", *SOLVER_DEFAULTS))
    st.string("method", required=False, default="collocation", choices=("collocation",))
    nodes_f = st.number("nodes", required=False, default=30.0, ge=2.0, le=10_000.0)
    if nodes_f != math.floor(nodes_f):
        raise st.error("nodes", f"must be an integer, got {nodes_f:g}")
    solver: dict[str, Any] = {}
    for k in SOLVER_DEFAULTS:
        if k == "compile":
            if st.has(k):
                solver[k] = st.boolean(k, default=False)
            continue
        if st.has(k):
            v = st.number(k, gt=0.0) if k not in ("refine", "smoothing") else st.number(k, ge=0.0)
            if k in ("max_iter", "refine"):
                if v != math.floor(v):
                    raise st.error(k, f"must be an integer, got {v:g}")
                v = int(v)
            solver[k] = v
    st.finish()

    tt = TomlTable(top.value("tolerances", False) or {}, "tolerances", source)
    tt.used.update(DEFAULT_TOLERANCES)
    tolerances = {k: tt.number(k, gt=0.0) for k in (*DEFAULT_TOLERANCES, "path") if tt.has(k)}  # path: refused, pointedly
    tt.finish()
    wind = None
    if top.has("wind"):
        from ..air.config import wind_from_table

        wind = wind_from_table(top.value("wind", True), where=source, default_airspeed_mps=initial.speed_mps)
    top.finish()
    try:
        return Problem(name=name, formulation=formulation, initial=initial, final=final, bounds=bounds,
                       aircraft=aircraft, objective=objective, nodes=int(nodes_f), guess=guess,
                       description=description, tolerances=tolerances, solver=solver, interior=interior,
                       open_initial=open_initial, wind=wind)
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}") from None


def load_problem_text(text: str, source: str = "<string>", default_name: str = "problem") -> Problem:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{source}: invalid TOML: {exc}") from None
    return problem_from_mapping(data, source, default_name)


def load_problem_file(path: str | os.PathLike[str]) -> Problem:
    """Read and check a problem file (ConfigError naming the file and key on any fault)."""
    p = Path(path)
    return load_problem_text(read_text_file(p, "problem file"), str(p), default_name=p.stem)

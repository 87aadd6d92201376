"""Commented example configuration files, shipped as package data (the single copy of each).

``allattitude config example KIND`` prints one; :func:`example_text` returns it and
:func:`load_example` reads it through the loader that reads the user's own files:

=========  ================  ==========================================================
kind       file              read by
=========  ================  ==========================================================
scenario   ``scenario.toml``  :func:`allattitude.flight.scenario.load_scenario`
aircraft   ``aircraft.toml``  :func:`allattitude.flight.scenario.aircraft_from_mapping`
                              (an ``[aircraft]`` table, for a scenario or problem file)
problem    ``problem.toml``   :func:`allattitude.optimize.problem_file.load_problem_file`
sweep      ``sweep.toml``     :func:`allattitude.sweep.dispersions.load_dispersion_scenario`
wind       ``wind.toml``      :func:`allattitude.air.config.wind_from_table` (a ``[wind]``
                              table for a scenario file)
=========  ================  ==========================================================
"""

from __future__ import annotations

import tomllib
from importlib import resources
from typing import Any

__all__ = ["EXAMPLES", "list_examples", "example_text", "load_example"]

#: Kind -> (file name, what it is).
EXAMPLES = {
    "scenario": ("scenario.toml", "a flight for `allattitude fly --scenario`"),
    "aircraft": ("aircraft.toml", "a user [aircraft] table for scenario and problem files"),
    "problem": ("problem.toml", "an optimal-control problem for `allattitude optimize`"),
    "sweep": ("sweep.toml", "a dispersion scenario for `allattitude sweep dispersions`"),
    "wind": ("wind.toml", "a [wind] table for scenario files (docs/air.md)"),
}


def list_examples() -> list[str]:
    """The example kinds, in the order of :data:`EXAMPLES`."""
    return list(EXAMPLES)


def _file(kind: str) -> str:
    from .._validate import choose

    choose("config example", kind, EXAMPLES, "example kind")
    return EXAMPLES[kind][0]


def example_text(kind: str) -> str:
    """The text of example ``kind`` (UnknownNameError listing the kinds otherwise)."""
    return (resources.files(__name__) / _file(kind)).read_text(encoding="utf-8")


def load_example(kind: str) -> Any:
    """Example ``kind`` read by its loader (table above): a Scenario, Aircraft, Problem or
    DispersionScenario.  The source named in any error is ``<kind>.toml``."""
    name = _file(kind)
    text = example_text(kind)
    if kind == "scenario":
        from ..flight.scenario import load_scenario_text

        return load_scenario_text(text, name)
    if kind == "aircraft":
        from ..errors import ConfigError
        from ..flight.scenario import aircraft_from_mapping

        doc = tomllib.loads(text)
        extra = sorted(set(doc) - {"aircraft"})
        if extra or "aircraft" not in doc:
            raise ConfigError(f"{name}: expected only an [aircraft] table, got {', '.join(extra) or 'none'}")
        return aircraft_from_mapping(doc["aircraft"], name)
    if kind == "wind":
        from ..air.config import wind_from_table

        return wind_from_table(tomllib.loads(text)["wind"], name)
    if kind == "problem":
        from ..optimize.problem_file import load_problem_text

        return load_problem_text(text, name, default_name="problem")
    from ..sweep.dispersions import load_dispersion_scenario_text

    return load_dispersion_scenario_text(text, name)

"""Fly one named maneuver or one scenario file (the computing half of ``allattitude fly``).

The results are data (:class:`FlownFlight`); :func:`allattitude.report.flight_outputs.write_flight_outputs`
writes their CSV, JSON and figures.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

from ..errors import ConfigError

__all__ = ["FlownFlight", "fly_maneuver", "fly_scenario"]


@dataclass
class FlownFlight:
    """A flown trajectory with its title and the summary entries that go with it."""

    trajectory: Any
    title: str
    extra: dict[str, Any] = field(default_factory=dict)


def fly_maneuver(name: str, formulation: str) -> FlownFlight:
    """Fly library maneuver ``name`` with ``formulation``; the end-condition checks go into ``extra``."""
    from ..flight.simulate import list_formulations, simulate
    from .library import check_end_conditions, get_maneuver
    from .matrix import controls_for
    from .._validate import choose

    m = get_maneuver(name)
    choose("--formulation", formulation, list_formulations(), "formulation")
    traj = simulate(formulation, m.aircraft(), m.initial, controls_for(m, formulation), m.duration_s, m.step_s)
    checks = [c.as_dict() for c in check_end_conditions(m, traj)]
    extra = {"maneuver": m.summary(), "end_checks": checks,
             "end_conditions_met": all(c["passed"] for c in checks) if traj.status == "completed" else False}
    return FlownFlight(traj, f"{m.title} — {formulation}", extra)


def fly_scenario(path: Path, formulation: Optional[str]) -> FlownFlight:
    """Fly a scenario TOML file (its [run] formulation unless ``formulation`` overrides it).

    A maneuver file of the library (``maneuvers/data/*.toml``: a scenario with a ``[maneuver]``
    table) is flown the same way, and its end conditions are checked as for ``fly NAME``.
    """
    from ..flight.scenario import check_controls_for_formulation, load_scenario
    from ..flight.simulate import list_formulations, simulate
    from .._validate import choose
    from .library import check_end_conditions, load_maneuver_file

    if path.is_dir():
        raise ConfigError(f"--scenario: {path} is a directory, not a scenario file")
    if not path.exists():
        raise ConfigError(f"--scenario: file not found: {path}")
    if not path.is_file():
        raise ConfigError(f"--scenario: {path} is not a regular file (a device, pipe or socket): give a scenario TOML file")
    m, sc = load_maneuver_file(path) if _is_maneuver_file(path) else (None, load_scenario(path))
    run = sc.run
    form = formulation or run.formulation
    choose("--formulation", form, list_formulations(), "formulation")
    if formulation:
        check_controls_for_formulation(sc.controls, form, str(path), key="--formulation")
    kw: dict[str, Any] = {"integrator": run.integrator, "adaptive": run.adaptive, "normalize": run.normalize,
                          "wind": sc.wind, "turbulence": sc.turbulence}
    if run.rtol is not None:
        kw["rtol"] = run.rtol
    if run.atol is not None:
        kw["atol"] = run.atol
    traj = simulate(form, sc.aircraft, sc.initial, sc.controls, run.duration_s, run.step_s, **kw)
    title = sc.title or path.stem
    extra: dict[str, Any] = {"scenario": str(path)}
    if m is not None:  # a maneuver file (library format): check its end conditions too
        checks = [c.as_dict() for c in check_end_conditions(m, traj)]
        extra.update(maneuver=m.summary(), end_checks=checks,
                     end_conditions_met=all(c["passed"] for c in checks) if traj.status == "completed" else False)
    return FlownFlight(traj, f"{title} — {form}", extra)


def _is_maneuver_file(path: Path) -> bool:
    """Whether ``path`` is a maneuver file (a scenario with a ``[maneuver]`` table).

    Unreadable or invalid files are not: :func:`~allattitude.flight.scenario.load_scenario`
    then reports the problem as for any scenario.
    """
    import tomllib

    from ..tomlio import read_text_file

    try:
        doc = tomllib.loads(read_text_file(path, "scenario file"))
    except (ConfigError, tomllib.TOMLDecodeError):
        return False
    return isinstance(doc.get("maneuver"), dict)

"""Sweeps beyond one machine: a maneuver atlas and Monte-Carlo dispersions on Dask distributed.

    >>> from allattitude.sweep import atlas
    >>> table = atlas("min-time-reversal", ["speed_mps=150:350:3", "h_m=2000:8000:2"],
    ...               out="atlas-out")                     # doctest: +SKIP

:func:`atlas` solves an optimal-control problem at every point of a grid
(:mod:`~allattitude.sweep.atlas`); :func:`dispersions` flies a scenario with dispersed
inputs in chunks of :func:`~allattitude.flight.simulate.simulate_batch`
(:mod:`~allattitude.sweep.dispersions`).  Both run on a Dask client
(:mod:`~allattitude.sweep.engine`): a local cluster by default, or an existing scheduler.
Nothing here imports the CLI or ``report/``.
"""

from __future__ import annotations

from .atlas import atlas, parse_grid
from .dispersions import dispersions, load_dispersion_scenario

__all__ = ["atlas", "parse_grid", "dispersions", "load_dispersion_scenario"]

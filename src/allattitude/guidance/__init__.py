"""Closed-loop guidance: the optimum re-planned in flight from the measured state (issue 21 item 4).

    >>> from allattitude.guidance import Disturbance, fly_guided
    >>> g = fly_guided("min-time-reversal", rate_hz=10, disturbance=Disturbance(thrust_factor=0.9))  # doctest: +SKIP
    >>> g.ok, g.terminal_miss, g.open_loop_terminal_miss                                              # doctest: +SKIP

The re-planning NLP (built and compiled once, the state as its parameter) is
:mod:`allattitude.optimize.parametric`; the loop is :mod:`~allattitude.guidance.loop`, the
disturbance source :mod:`~allattitude.guidance.disturbance`, the result and its files
:mod:`~allattitude.guidance.result`.  See docs/guidance.md.
"""

from __future__ import annotations

from .disturbance import Disturbance
from .loop import DEADLINES, MODES, fly_guided
from .result import Cycle, GuidedFlight

__all__ = ["fly_guided", "Disturbance", "GuidedFlight", "Cycle", "MODES", "DEADLINES"]

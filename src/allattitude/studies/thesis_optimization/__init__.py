"""The experiment the 1982 thesis could not run: its parameter optimization, through the vertical.

The thesis (sections III-V) derives singularity-free formulations for *parameter optimization*
(nodal-point controls, penalty functions, SQP) and ends: none of the methods was implemented in
an actual parameter optimization; "this should be done to verify the derived results, especially
for the quaternion method".  :func:`run` does it: every case is optimized by shooting
(:mod:`allattitude.optimize.shooting`) in every formulation that can be set up for it, from the
same initial guesses (the case's collocation optimum, a neighbouring problem's optimum, and the
library maneuver a pilot would fly, flown from the case's initial state) and nodal points, and by
collocation where the formulation allows; each result is re-flown by the simulator; the thesis's claims are then checked one by one against
the runs (:data:`CLAIMS`, one function per claim), and every verdict's evidence is read from
the runs of this call.

Cases (trajectory classes as the thesis defines them):

* ``min-time-climb`` - first class (the F-4 climb, flight path < 60 deg);
* ``split-s``        - second class (through a vertical dive);
* ``zoom-climb``     - near-vertical flight (the optimum holds the climb within a degree of the
  vertical: the thesis's third class in practice);
* ``vertical-roll``  - fourth class (a roll at the vertical);
* a nodal-density series (claim f) on ``min-time-reversal`` at 200 m/s, which needs one roll.
"""


from __future__ import annotations

from .cache import cached_run, source_digest
from .cases import (CASES, COLLOCATION_FORMULATIONS, COLLOCATION_MAX_ITER, MANEUVER, MU_ALL_THE_WAY, NODE_SERIES, NODE_SERIES_FORMULATIONS,
                    RUN_MAX_TIME_S, STUDY_FORMULATIONS, THESIS_NAMES, Case)
from .claims import CLAIM_TEXT, CLAIMS, claim_a, claim_b, claim_c, claim_d, claim_e, claim_f, claim_g, evaluate
from .study import run
from .writers import markdown, write

__all__ = ["CASES", "CLAIMS", "CLAIM_TEXT", "COLLOCATION_FORMULATIONS", "COLLOCATION_MAX_ITER", "Case", "MANEUVER", "MU_ALL_THE_WAY", "NODE_SERIES",
           "NODE_SERIES_FORMULATIONS", "RUN_MAX_TIME_S", "STUDY_FORMULATIONS", "THESIS_NAMES", "cached_run",
           "claim_a", "claim_b", "claim_c", "claim_d", "claim_e", "claim_f", "claim_g", "evaluate", "markdown", "run",
           "source_digest", "write"]

"""Issue 20 item 9: the energy-bound proof of infeasibility also when the final speed is free (the
reachable altitude bounded from the initial energy)."""

from __future__ import annotations

from allattitude.constants import G0_MPS2
from allattitude.flight.state import InitialState
from allattitude.optimize import Problem, solve
from allattitude.optimize.feasibility import energy_infeasibility


def _climb(h_final_m: float, t_max_s: float) -> Problem:
    return Problem(name="free-speed-climb", formulation="vertical_plane",
                   initial=InitialState(h_m=1000.0, speed_mps=200.0, heading_rad=0.0, flight_path_rad=0.0),
                   final={"h_m": h_final_m}, controls={"bank_deg": 0.0, "throttle": 1.0},
                   bounds={"alpha_deg": (-20.0, 20.0), "h_m": (0.0, 32000.0), "mach": (0.1, 1.8),
                           "duration_s": (1.0, t_max_s)})


def test_climb_30_km_in_5_s_is_proved_infeasible_without_a_final_speed():
    sol = solve(_climb(31000.0, 5.0), nodes=2, refine=0, max_iter=1)
    assert sol.status == "infeasible", (sol.status, sol.message)
    assert sol.iterations == 0 and "energy bound" in sol.message and "at most 5 s" in sol.message, sol.message
    # the energy gain the bound uses: final altitude less its tolerance, minus the initial energy
    gain = 31000.0 - 50.0 - (1000.0 + 200.0 ** 2 / (2 * G0_MPS2))
    assert f"rise by {gain:.0f} m" in sol.message, sol.message


def test_a_feasible_free_speed_climb_is_not_refused():
    pr = _climb(3000.0, 100.0)
    assert energy_infeasibility(pr, pr.aircraft.params()) is None

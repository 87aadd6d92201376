"""Multiple shooting (issue 19, item 4): the thesis's nodal-point controls and penalty states, the
state continued across segments by equality constraints, IPOPT."""

from __future__ import annotations

import numpy as np
import pytest

from allattitude.cli import main
from allattitude.errors import ConfigError
from allattitude.optimize import get_problem, solve
from allattitude.optimize.guess import make_guess
from allattitude.optimize.multiple_shooting import MultipleShooting


# -- options ------------------------------------------------------------------------------------
@pytest.mark.parametrize("segments", [0, -3, 41, True, 2.5, "4"])
def test_bad_segments_are_refused_naming_the_option(segments):
    with pytest.raises(ConfigError, match=r"segments .*multiple shooting's segments must be an integer from 1 to "
                                          r"the nodal points per control \(40\)"):
        solve("zoom-climb", method="multiple-shooting", segments=segments, check_only=True)


@pytest.mark.parametrize("method", ["collocation", "shooting"])
def test_segments_only_with_multiple_shooting(method):
    with pytest.raises(ConfigError, match=f"segments 4: applies to method multiple-shooting only \\(method '{method}'\\)"):
        solve("zoom-climb", method=method, segments=4, check_only=True)


@pytest.mark.parametrize("formulation", ["inertial", "two_system"])
def test_formulations_whose_state_jumps_are_refused(formulation):
    with pytest.raises(ConfigError, match=f"multiple shooting: formulation '{formulation}' flies the dummy control"):
        solve("split-s", method="multiple-shooting", formulation=formulation, check_only=True)


def test_more_segments_than_rk4_steps_is_refused():
    with pytest.raises(ConfigError, match=r"segments 6: more segments than RK4 steps \(5\); raise steps"):
        solve("zoom-climb", method="multiple-shooting", nodes=6, segments=6, steps=4, check_only=True)


def test_cli_bad_segments_is_one_line_exit_2(tmp_path, capsys):
    rc = main(["optimize", "zoom-climb", "--method", "shooting", "--segments", "4", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.splitlines()
    assert rc == 2 and len(err) == 1 and "segments 4: applies to method multiple-shooting only" in err[0], err


# -- the NLP ------------------------------------------------------------------------------------
def _small(segments: int, steps: int = 24) -> tuple[MultipleShooting, dict, np.ndarray]:
    pr = get_problem("min-time-reversal").checked()
    ms = MultipleShooting(pr, pr.formulation, 7, segments, steps=steps)
    z = ms.initial_vector(make_guess(pr, ms.p, "straight"))
    return ms, ms.build(), z


def test_the_constraint_jacobian_is_block_sparse_and_the_start_is_the_guess():
    ms, b, z = _small(4)
    nx = ms.n_x
    J = b["constraints"](z)[1].sparsity()
    cols = ms._state_slice()
    rows = np.array(J.row())
    colind = np.array(J.get_col())
    # continuity rows of segment j (j = 0..2) read the initial states of segments j and j+1 only
    for j in range(3):
        seg_rows = set(range(j * nx, (j + 1) * nx))
        touched = {int(c - cols.start) // nx for r, c in zip(rows, colind)
                   if r in seg_rows and cols.start <= c < cols.stop}
        assert touched <= {j - 1, j}, (j, touched)  # state variable block i is segment i+1's start
    # the segment starts are the guess's states: scaled, finite, and the time is the guess's
    assert np.all(np.isfinite(z)) and z.size == ms.n_z
    assert J.nnz() < 0.6 * J.numel()


def test_one_segment_is_single_shooting():
    """segments=1: no state variables, and the graph's trajectory is the single-shooting one."""
    from allattitude.optimize.shooting import Shooting

    ms, b, z = _small(1)
    pr = ms.problem
    sh = Shooting(pr, pr.formulation, 7, steps=24)
    zs = sh.initial_vector(make_guess(pr, sh.p, "straight"))
    assert ms.n_z == sh.n_z and np.array_equal(z, zs)
    X1 = np.asarray(b["trajectory"](z)[0])
    X2 = np.asarray(sh.build()["trajectory"](zs)[0])
    assert np.max(np.abs(X1 - X2)) == 0.0


def test_iteration_budget_is_budget_exhausted():
    sol = solve("min-time-reversal", method="multiple-shooting", nodes=5, steps=40, segments=2, max_iter=2)
    assert sol.status == "budget exhausted", sol.message
    assert "Maximum_Iterations_Exceeded" in sol.message and sol.resimulation is None
    assert sol.method == "multiple-shooting" and sol.details["segments"] == 2


def test_a_segment_reads_only_the_nodal_values_of_its_own_stretch_of_time():
    """Linear nodal controls: a segment's continuity rows read the nodal values whose hat function
    overlaps the segment's time (dense interpolation weights made every row read every nodal value)."""
    ms, b, z = _small(3)
    nx, nn = ms.n_x, ms.n_nodes
    J = b["constraints"](z)[1].sparsity()
    rows, colind = np.array(J.row()), np.array(J.get_col())
    h = ms.tau_nodes[1] - ms.tau_nodes[0]
    for j in range(ms.segments - 1):
        lo, hi = ms.tau[ms.bounds_k[j]], ms.tau[ms.bounds_k[j + 1]]
        expected = {i for i in range(nn) if ms.tau_nodes[i] - h < hi and ms.tau_nodes[i] + h > lo}
        read = {int(c) % nn for r, c in zip(rows, colind) if j * nx <= r < (j + 1) * nx and c < len(ms.free) * nn}
        assert read and read <= expected, (j, read, expected)
        assert len(expected) < nn


@pytest.mark.slow
def test_the_climb_converges_from_the_straight_guess_to_the_collocation_optimum():
    """Multiple shooting (8 segments, the compiled step's exact Hessian, penalty weights from 1e3) from
    the straight guess, where single shooting does not converge: measured 26 IPOPT iterations at
    weight 1e3, t_f 321.182 s, re-flown within tolerance; collocation's optimum is 321.078 s."""
    sol = solve("min-time-climb", method="multiple-shooting", guess="straight")
    assert sol.status == "solved", sol.message
    assert 321.078 * (1 - 1e-4) < sol.final_time_s < 321.078 * 1.002

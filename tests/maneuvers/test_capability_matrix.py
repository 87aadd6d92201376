"""Capability matrix (quick mode), its JSON, and the measured helpers behind the thesis findings."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from allattitude.errors import InputError
from allattitude.flight.simulate import list_formulations
from allattitude.maneuvers.matrix import (
    QUICK_MANEUVERS,
    attitude_difference_rad,
    finding_epsilon_vs_attitude_step,
    finding_positive_quaternion,
    quat_from_wind_angles,
    validate_matrix_result,
)


@pytest.fixture
def quick(quick_matrix):
    """The session's one quick matrix run (tests/conftest.py), shared with the CLI and report tests."""
    return quick_matrix


def test_quick_matrix_json_validates_and_covers_every_pair(quick):
    out, res = quick
    on_disk = json.loads((out / "matrix.json").read_text())
    validate_matrix_result(on_disk)
    assert on_disk["formulations"] == list_formulations()
    assert on_disk["maneuvers"] == list(QUICK_MANEUVERS)
    assert len(on_disk["cells"]) == len(list_formulations()) * len(QUICK_MANEUVERS)
    md = (out / "matrix.md").read_text()
    assert "| maneuver (class) |" in md and "Thesis findings" in md
    assert res["tolerance"]["position_m"] > 0


def test_quick_matrix_cells_make_physical_sense(quick):
    _, res = quick
    cell = {(c["maneuver"], c["formulation"]): c for c in res["cells"]}
    # the reference formulation at a coarser step agrees with its fine-step self everywhere
    for mn in QUICK_MANEUVERS:
        assert cell[(mn, "quaternion")]["status"] == "agrees"
    # the usual χ-γ-μ equations fly the first-class roll and fail at the vertical of the Split-S
    assert cell[("aileron_roll", "euler")]["status"] == "agrees"
    c = cell[("split_s", "euler")]
    assert c["status"] == "failed" and "singular" in c["reason"]
    assert 5.0 < c["failure_time_s"] < 12.0
    # the vertical-plane method cannot fly a roll but flies the Split-S
    if "vertical_plane" in res["formulations"]:
        assert cell[("aileron_roll", "vertical_plane")]["status"] == "failed"
        assert cell[("split_s", "vertical_plane")]["status"] == "agrees"


def test_validate_rejects_incomplete_results(quick):
    _, res = quick
    bad = dict(res)
    bad["cells"] = res["cells"][:-1]
    with pytest.raises(InputError):
        validate_matrix_result(bad)
    bad = dict(res)
    del bad["tolerance"]
    with pytest.raises(InputError):
        validate_matrix_result(bad)


def test_attitude_difference_is_sign_safe_and_exact_for_known_rotations():
    q = quat_from_wind_angles(0.3, 0.2, -0.4)
    assert attitude_difference_rad(q, -q) == pytest.approx(0.0, abs=1e-12)
    q2 = quat_from_wind_angles(0.3 + 0.01, 0.2, -0.4)  # a pure heading change: 0.01 rad about the vertical
    assert attitude_difference_rad(q, q2) == pytest.approx(0.01, rel=1e-9)
    # works at the vertical, where Euler angles do not
    a = quat_from_wind_angles(0.0, math.pi / 2, 0.0)
    b = quat_from_wind_angles(0.5, math.pi / 2, 0.5)  # same attitude: at γ = 90° only χ − μ matters
    assert attitude_difference_rad(a, b) == pytest.approx(0.0, abs=1e-7)


def test_epsilon_per_step_matches_rk4_amplification():
    res = finding_epsilon_vs_attitude_step(None, quick=True)
    for r in res["data"]["rows"]:
        # measured |ε| per step of the unnormalized run vs (θ/2)^6/72 − (θ/2)^8/576 for RK4 with constant ω
        assert r["epsilon_per_step"] == pytest.approx(r["rk4_theory"], rel=0.15)
        assert r["epsilon_per_step_normalized_run"] == pytest.approx(r["rk4_theory"], rel=0.15)
    assert isinstance(res["reproduced"], bool)


def test_positive_quaternion_histories():
    res = finding_positive_quaternion(None)
    d = res["data"]
    assert d["continuous_final_q"][0] < -0.99  # one full roll ends on −q
    assert len(d["positive_jump_times_s"]) == 1 and d["positive_min_q0"] >= 0.0
    assert d["max_attitude_difference_deg"] < 1e-6
    assert res["reproduced"] is True


def test_disagreeing_cells_carry_a_measured_explanation():
    from allattitude.maneuvers.bank import reference_trajectory
    from allattitude.maneuvers.matrix import run_cell

    ref = reference_trajectory("vertical_roll")
    rpy = run_cell("two_system_rpy", "vertical_roll", ref)
    assert rpy["status"] == "disagrees"
    # the 90° roll (p_w ≠ 0 for 2 s) happens in set 2, where method 3 flies p_w = 0
    assert rpy["explanation_data"]["roll_time_in_set2_s"] == pytest.approx(2.0, abs=0.05)
    assert "p_w = 0" in rpy["explanation"]
    phi = run_cell("two_system_phi", "vertical_roll", ref)
    assert phi["status"] == "disagrees"
    alt = phi["explanation_data"]["with_reference_phi_schedule"]
    # the same formulation with φ(t) from the reference flies the vertical roll
    assert alt["status"] == "completed" and alt["max_attitude_deg"] < 0.01 and alt["max_position_m"] < 0.1
    res = {"formulations": ["two_system_rpy"], "maneuvers": ["vertical_roll"], "cells": [dict(rpy)], "findings": [],
           "tolerance": {"position_m": 2.0, "attitude_deg": 0.2}, "reference": {}, "quick": False, "seconds": 0.0}
    validate_matrix_result(res)
    del res["cells"][0]["explanation"]
    with pytest.raises(InputError, match="explanation"):
        validate_matrix_result(res)
    # a formulation that refuses the start has no differences to report, only its reason and time
    refused = run_cell("euler", "vertical_roll", ref)
    assert refused["status"] == "failed" and "SingularityError" in refused["reason"]
    res["formulations"], res["cells"] = ["euler"], [refused]
    validate_matrix_result(res)


def _near(got: float, want: float, what: str) -> None:
    """A key number to 2 % (plain relative for tiny values, so 1e-9 is not 'near' 1e-7)."""
    assert got == pytest.approx(want, rel=0.02, abs=0.05 if abs(want) > 1e-3 else 0.0), what


def _same_magnitude(got: float, want: float, what: str) -> None:
    """An agreement's residual to an order of magnitude (it is roundoff-to-truncation sized, not pinned)."""
    assert abs(math.log10(max(got, 1e-12)) - math.log10(max(want, 1e-12))) <= 1.0, f"{what}: {got:.3g} vs {want:.3g}"


@pytest.mark.slow
def test_full_matrix_means_what_the_golden_snapshot_says(tmp_path):
    """Every cell's verdict, the class of each failure or disagreement and the key numbers equal the
    pre-session matrix (tests/maneuvers/data/matrix_golden.json, see matrix_meaning.py); each
    thesis finding is reproduced as before, with the same key numbers."""
    from pathlib import Path

    from allattitude.maneuvers.matrix import run_matrix
    from matrix_meaning import meaning

    golden = json.loads((Path(__file__).parent / "data" / "matrix_golden.json").read_text())
    got = meaning(run_matrix(tmp_path))
    assert got["tolerance"] == golden["tolerance"] and got["counts"] == golden["counts"]
    assert sorted(got["cells"]) == sorted(golden["cells"])
    tol = golden["tolerance"]
    for key, want in golden["cells"].items():
        c = got["cells"][key]
        assert (c["status"], c["reason_class"]) == (want["status"], want["reason_class"]), key
        if want["status"] == "failed":
            assert c["failure_time_s"] == pytest.approx(want["failure_time_s"], abs=0.02), key
        elif want["status"] == "agrees":
            assert c["max_position_m"] <= tol["position_m"] and c["max_attitude_deg"] <= tol["attitude_deg"], key
            _same_magnitude(c["max_position_m"], want["max_position_m"], f"{key} position")
            _same_magnitude(c["max_attitude_deg"], want["max_attitude_deg"], f"{key} attitude")
        else:  # a disagreement: how far off it ends up is part of what it means
            _near(c["max_position_m"], want["max_position_m"], f"{key} position")
            _near(c["max_attitude_deg"], want["max_attitude_deg"], f"{key} attitude")
        if "roll_time_in_set2_s" in want:
            assert c["roll_time_in_set2_s"] == pytest.approx(want["roll_time_in_set2_s"], abs=0.05), key
        if "with_reference_phi" in want:  # method 4 given the reference's phi(t) agrees
            alt, walt = c["with_reference_phi"], want["with_reference_phi"]
            assert alt["status"] == walt["status"] and alt["max_attitude_deg"] <= tol["attitude_deg"], key
            _same_magnitude(alt["max_attitude_deg"], walt["max_attitude_deg"], f"{key} re-flown attitude")
    assert sorted(got["findings"]) == sorted(golden["findings"])
    for name, want in golden["findings"].items():
        f = got["findings"][name]
        assert f["reproduced"] == want["reproduced"], name
        for k, v in want["numbers"].items():
            if isinstance(v, float):
                _near(f["numbers"][k], v, f"{name}.{k}")
            else:
                assert f["numbers"][k] == v, f"{name}.{k}"


def test_the_golden_snapshot_tells_the_verdicts_apart():
    """The snapshot's classes are not all one thing (a meaning() that lost them would pass vacuously)."""
    from pathlib import Path

    from matrix_meaning import meaning

    golden = json.loads((Path(__file__).parent / "data" / "matrix_golden.json").read_text())
    classes = {c["reason_class"] for c in golden["cells"].values()}
    assert classes == {None, "singularity", "out_of_plane", "refused:SingularityError", "set2_roll_not_flown",
                       "set2_phi_from_mu"}
    assert golden["cells"]["euler x split_s"]["reason_class"] == "singularity"
    assert golden["cells"]["two_system_rpy x vertical_roll"]["reason_class"] == "set2_roll_not_flown"
    # meaning() of a doctored result changes where it should
    cell = {"formulation": "euler", "maneuver": "loop", "status": "failed", "run_status": "failed",
            "reason": "ground: h reached 0", "failure_time_s": 3.0}
    res = {"cells": [cell], "findings": [], "tolerance": golden["tolerance"]}
    assert meaning(res)["cells"]["euler x loop"] == {"status": "failed", "reason_class": "ground", "failure_time_s": 3.0}


def _md_cells(row: str) -> list[str]:
    """The cells of a markdown table row (a ``\\|`` is part of a cell, not a separator)."""
    import re

    return [c.strip() for c in re.split(r"(?<!\\)\|", row.strip())[1:-1]]


def test_markdown_rows_keep_their_columns_when_a_reason_contains_a_pipe(quick):
    # aileron_roll x vertical_plane fails with "... (|sin(mu)| passed ...)": unescaped, the '|' split
    # the cell and shifted every later formulation one column to the right
    from allattitude.maneuvers.matrix import matrix_markdown

    _, res = quick
    md = matrix_markdown(res)
    tables, cur = [], []  # each table's rows must have as many cells as its header
    for ln in md.splitlines():
        if ln.startswith("|"):
            cur.append(ln)
        elif cur:
            tables.append(cur)
            cur = []
    if cur:
        tables.append(cur)
    assert tables
    for t in tables:
        width = len(_md_cells(t[0]))
        for row in t[2:]:
            assert len(_md_cells(row)) == width, row
    cell = next(c for c in res["cells"] if (c["maneuver"], c["formulation"]) == ("aileron_roll", "vertical_plane"))
    assert "|" in cell["reason"]  # the case this test is about
    # a synthetic reason with pipes and a line break, in a failed cell, an explanation and a finding
    fake = {**res, "cells": [dict(c) for c in res["cells"]], "findings": [dict(f) for f in res["findings"]]}
    fake["cells"][0].update(status="failed", failure_time_s=1.0, reason="a | b\nc |")
    fake["cells"][1].update(status="disagrees", explanation="x | y")
    fake["findings"][0]["evidence"] = "p | q"
    md = matrix_markdown(fake)
    rows = [ln for ln in md.splitlines() if ln.startswith("| ")]
    first = next(r for r in rows if "a \\| b c \\|" in r)
    assert len(_md_cells(first)) == len(res["formulations"]) + 1
    assert any("x \\| y" in r for r in rows) and any("p \\| q" in r for r in rows)

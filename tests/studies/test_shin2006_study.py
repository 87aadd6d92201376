"""The 2006 study runs end to end (shortened horizon) and its JSON validates.

One study run (through the CLI, 1 s horizon, quick timings) is shared by the module; the
checks below look at its structure and at a few physical facts that must hold whatever the
claims say (they can fail: a broken reference or error computation breaks them).
"""

from __future__ import annotations

import copy
import json
import math
import os
import time

import numpy as np
import pytest

from allattitude.cli import main
from allattitude.errors import AllAttitudeError
from allattitude.studies import shin2006 as S

DURATION_S = 1.0


def _run_cli(out) -> None:
    rc = main(["study", "shin2006", "--out", str(out), "--duration", str(DURATION_S), "--quick", "--no-progress"])
    assert rc == 0


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    """One CLI run per test session: under pytest-xdist the workers share it through the
    session's base directory (the first worker runs it, the others wait for its marker)."""
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = tmp_path_factory.getbasetemp().parent  # this session's directory, shared by its workers
        out = root / "shin2006_study"
        done = root / "shin2006_study.done"
        try:
            fd = os.open(root / "shin2006_study.lock", os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            deadline = time.monotonic() + 600
            while not done.exists():
                if time.monotonic() > deadline:
                    pytest.fail("the shared shin2006 study run did not finish (other xdist worker)")
                time.sleep(0.5)
            if done.read_text() != "ok":
                pytest.fail("the shared shin2006 study run failed in another xdist worker")
        else:
            os.close(fd)
            try:
                _run_cli(out)
            except BaseException:
                done.write_text("failed")
                raise
            done.write_text("ok")
    else:
        out = tmp_path_factory.mktemp("shin2006")
        _run_cli(out)
    text = (out / "shin2006.json").read_text()
    res = json.loads(text, parse_constant=lambda c: pytest.fail(f"non-JSON constant {c} in shin2006.json"))
    return out, res


def _run(res, method, integrator, step, group="study_matrix"):
    hits = [r for r in res["runs"] if (r["method"], r["integrator"], r["step_s"], r["group"]) == (method, integrator, step, group)]
    assert len(hits) == 1, (method, integrator, step, group)
    return hits[0]


def test_json_validates(study):
    _, res = study
    S.validate_result(res)
    assert res["config"]["duration_s"] == pytest.approx(DURATION_S)


def test_files_written(study):
    out, res = study
    for name in res["files"]["figures"] + res["files"]["tables"]:
        p = out / name
        assert p.is_file() and p.stat().st_size > 0, name
    figs = res["files"]["figures"]
    for n in range(1, 7):
        assert any(f.startswith(f"fig{n}_") for f in figs), f"study Fig. {n} missing"
    assert "Dual Euler" in (out / "table1.md").read_text()


def test_matrix_and_all_pairs_present(study):
    _, res = study
    from allattitude.attitude import available_pairs

    for m in S.STUDY_METHODS:
        for integ in S.STUDY_INTEGRATORS:
            for h in S.STUDY_STEPS_S:
                r = _run(res, m, integ, h)
                assert r["options"]["velocity_body_mps"] == [100.0, 0.0, 0.0]
    ids = {(r["method"], r["integrator"], r["step_s"]) for r in res["runs"]}
    for m, integ in available_pairs():
        for h in S.STUDY_STEPS_S:
            assert (m, integ, h) in ids, (m, integ, h)
    assert _run(res, "quaternion", "ab2", 0.01)["options"]["k"] == 10.0
    assert _run(res, "dcm", "ab2", 0.01)["options"]["orthogonalize"] == "cofactor"


def test_relative_cost_normalization(study):
    _, res = study
    base = _run(res, "quaternion", "ab2", 0.01)
    assert base["relative_cost"] == pytest.approx(1.0, rel=1e-12)
    for r in res["runs"]:
        if r["relative_cost"] is not None:
            assert r["relative_cost"] == pytest.approx(r["ns_per_step"] / base["ns_per_step"], rel=1e-9)
    t1 = res["table1"]
    assert t1["ours"]["ab2"]["quaternion"] == pytest.approx(1.0)
    assert t1["study"]["rk4"]["dual_euler"] == 2.55


def test_errors_physically_sensible(study):
    """RK-4 at h = 0.01 s is far more accurate than AB-2; AB-2 error grows with the step (order 2)."""
    _, res = study
    for m in S.STUDY_METHODS:
        rk = _run(res, m, "rk4", 0.01)["max_error_rad"]["attitude"]
        ab_small = _run(res, m, "ab2", 0.01)["max_error_rad"]["attitude"]
        ab_big = _run(res, m, "ab2", 0.05)["max_error_rad"]["attitude"]
        assert 0 < rk < 1e-5, (m, rk)
        assert rk < ab_small < ab_big, (m, rk, ab_small, ab_big)
        # second order: 5x the step gives roughly 25x the error (wide band: it is a 1 s horizon)
        assert 5 < ab_big / ab_small < 125, (m, ab_big / ab_small)
    for r in res["runs"]:
        if r["max_error_rad"]:
            for k in ("pitch", "yaw", "roll", "attitude"):
                assert 0 <= r["max_error_rad"][k] <= math.pi + 1e-12


def test_euler321_stops_or_completes_honestly(study):
    """Plain Euler 3-2-1 either completes (finite errors) or stops early with a failure event saying why."""
    _, res = study
    for integ in ("rk4", "ab2", "euler"):
        for h in S.STUDY_STEPS_S:
            r = _run(res, "euler321", integ, h, "other_pairs")
            if r["status"] == "stopped":
                assert not r["completed"] and r["t_end_s"] < DURATION_S
                assert r["n_failures"] >= 1 and "singularity" in r["failures"][-1]["reason"]
            else:
                assert r["status"] == "ok" and r["completed"] and r["t_end_s"] == pytest.approx(DURATION_S)
                assert all(math.isfinite(v) for v in r["max_error_rad"].values())


def test_claims_structure(study):
    _, res = study
    ids = {c["id"] for c in res["claims"]}
    for need in ("dual_euler_most_accurate", "dcm_fails_large_step_ab2", "quaternion_least_accurate_small_step",
                 "quaternion_errors_diverge", "dual_euler_robust_in_step", "relative_cost_ordering",
                 "switchover_angle_insensitive"):
        assert need in ids
    c = next(c for c in res["claims"] if c["id"] == "dcm_fails_large_step_ab2")
    assert c["testable"] is False and c["reproduced"] is False  # 1 s horizon never reaches t = 6 s


def test_switchover_rows(study):
    _, res = study
    rows = res["switchover"]
    degs = {r["threshold_deg"] for r in rows}
    assert 45.0 in degs and min(degs) < 30 and max(degs) > 80
    for r in rows:
        assert r["status"] in ("ok", "stopped", "refused", "error")


def test_validator_rejects_broken_documents(study):
    _, res = study
    bad = copy.deepcopy(res)
    del bad["claims"]
    with pytest.raises(AllAttitudeError, match="claims"):
        S.validate_result(bad)
    bad = copy.deepcopy(res)
    bad["claims"][0]["reproduced"] = "yes"
    with pytest.raises(AllAttitudeError, match="reproduced"):
        S.validate_result(bad)
    bad = copy.deepcopy(res)
    i = next(i for i, r in enumerate(bad["runs"]) if r["status"] == "ok")
    bad["runs"][i]["max_error_rad"]["pitch"] = float("nan")
    with pytest.raises(AllAttitudeError, match="finite"):
        S.validate_result(bad)
    bad = copy.deepcopy(res)
    del bad["runs"][i]["ns_per_step"]
    with pytest.raises(AllAttitudeError, match="ns_per_step"):
        S.validate_result(bad)


def test_wrap_range():
    x = np.linspace(-20, 20, 4001)
    w = S._wrap(x)
    assert np.all(w > -math.pi) and np.all(w <= math.pi)
    assert np.allclose(np.cos(w), np.cos(x)) and np.allclose(np.sin(w), np.sin(x))
    assert S._wrap(np.array([-math.pi]))[0] == pytest.approx(math.pi)


def test_duration_must_be_multiple_of_large_step(tmp_path):
    from allattitude.errors import StepSizeError

    with pytest.raises(StepSizeError, match="multiple"):
        S.run_study(tmp_path, duration_s=1.03)
    with pytest.raises(StepSizeError):
        S.run_study(tmp_path, duration_s=float("nan"))


def test_claims_come_from_the_registry_in_its_order(study):
    """Each claim in the JSON is produced by the one registered function of that id, in registry order."""
    _, res = study
    ids = [c["id"] for c in res["claims"]]
    assert len(ids) == len(set(ids))
    assert ids == [k for k in S.CLAIMS if k in ids]
    assert len(ids) >= len(S.CLAIMS) - 1  # only the k = 0 suppression claim may lack its runs
    for fn in S.CLAIMS.values():
        assert fn.__doc__  # one documented function per claim

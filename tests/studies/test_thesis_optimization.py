"""The thesis-optimization study: claims read their verdicts and evidence from the runs."""

from __future__ import annotations

import json

import pytest

from allattitude.studies import thesis_optimization as T
from allattitude.studies.thesis_optimization import claims as C
from allattitude.studies.thesis_optimization import study as S
from allattitude.studies.thesis_optimization import tasks as K


def _run(case, formulation, status="solved", gap=0.1, guess="collocation optimum", method="shooting", **kw):
    r = {"case": case, "trajectory_class": "x", "formulation": formulation, "method": method, "guess": guess,
         "status": status, "message": "m", "final_time_s": 10.0, "gap_to_best_collocation_pct": gap if status ==
         "solved" else None, "iterations": 10, "function_evaluations": 12, "wall_time_s": 1.0,
         "max_final_penalty": 1e-8, "resimulation_ok": status == "solved", "max_abs_flight_path_deg": 90.0,
         "events": [], "nodal_points": kw.pop("nodes", 11)}
    r.update(kw)
    return r


def _claim(fn, runs):
    return fn(C.Runs(runs=runs))


NEAR = "neighbouring optimum"


def _both(case, formulation, **kw):
    """The runs from both guesses (the case's collocation optimum, a neighbouring optimum)."""
    near = kw.pop("near", {})
    return [_run(case, formulation, **kw), _run(case, formulation, guess=NEAR, **{**kw, **near})]


FLOWN = "flown maneuver"


def _three(case, formulation, **kw):
    """The runs from the three starts (collocation optimum, neighbouring optimum, flown maneuver)."""
    flown = kw.pop("flown", {})
    return _both(case, formulation, **kw) + [_run(case, formulation, guess=FLOWN, **{**kw, **flown})]


def test_the_flown_maneuver_is_a_third_start_where_the_study_made_it():
    assert T.MANEUVER == FLOWN
    assert _claim(T.claim_a, _three("split-s", "inertial"))["reproduced"] == "yes"
    c = next(c for c in T.evaluate(_three("split-s", "inertial", flown={"status": "budget exhausted"}))
             if c["id"] == "a")
    assert c["reproduced"] == "partly" and c["evidence"]["budget_exhausted"] == ["from the flown maneuver"]
    assert c["evidence"]["from the flown maneuver"]["guess"] == FLOWN
    # works only from the flown maneuver: partly, not no
    assert _claim(T.claim_a, _three("split-s", "inertial", status="not converged",
                                    flown={"status": "solved"}))["reproduced"] == "partly"
    # a study that flew no maneuver for the case judges on its two starts
    assert "from the flown maneuver" not in _claim(T.claim_a, _both("split-s", "inertial"))["evidence"]
    # claim e: a mu-all-the-way formulation that works from the flown maneuver alone refutes it
    base = _three("vertical-roll", "quaternion") + [r for f in T.MU_ALL_THE_WAY
                                                    for r in _three("vertical-roll", f, status="not converged")]
    assert _claim(T.claim_e, base)["reproduced"] == "yes"
    base[-1] = _run("vertical-roll", T.MU_ALL_THE_WAY[-1], guess=FLOWN)
    assert _claim(T.claim_e, base)["reproduced"] == "no"
    # claim c: 'yes' needs every start of both methods
    rows = [r for c in ("zoom-climb", "split-s") for f in ("inertial", "two_system_rpy") for r in _three(c, f)]
    assert _claim(T.claim_c, rows)["reproduced"] == "yes"
    rows[-1] = _run("split-s", "two_system_rpy", guess=FLOWN, status="not converged")
    c = _claim(T.claim_c, rows)
    assert c["reproduced"] == "partly" and c["evidence"]["starts that work (method 1, method 3)"]["split-s"] == (3, 2)


def test_claim_d_counts_the_flown_maneuver_among_the_other_guesses():
    runs = [r for c, ref in (("split-s", "inertial"), ("vertical-roll", "quaternion")) for f in ("two_system_phi", ref)
            for r in _three(c, f) + [_run(c, f, guess="default")]]
    assert _claim(T.claim_d, runs)["reproduced"] == "no"  # method 4 works wherever the reference does
    runs = [r for r in runs if not (r["formulation"] == "two_system_phi" and r["guess"] == FLOWN
                                    and r["case"] == "split-s")]
    runs.append(_run("split-s", "two_system_phi", guess=FLOWN, status="not converged"))
    c = _claim(T.claim_d, runs)
    assert c["reproduced"] == "yes" and c["evidence"]["method 4 fails where the reference works"] == [
        "split-s, flown maneuver guess"] and c["evidence"]["method 4 works only from the good guess on"] == ["split-s"]


def test_a_claim_without_its_runs_is_untested():
    c = _claim(T.claim_b, _both("split-s", "inertial"))
    assert c["reproduced"] == "untested" and "zoom-climb" in str(c["evidence"])


def test_claim_a_follows_the_inertial_split_s_runs():
    assert _claim(T.claim_a, _both("split-s", "inertial"))["reproduced"] == "yes"
    assert _claim(T.claim_a, _both("split-s", "inertial", near={"status": "not converged"}))["reproduced"] == "partly"
    assert _claim(T.claim_a, _both("split-s", "inertial", status="not converged"))["reproduced"] == "no"
    # re-flown out of tolerance is not 'solved'; a t_f above collocation is (nodal controls are coarser)
    assert _claim(T.claim_a, _both("split-s", "inertial", status="re-simulation mismatch"))["reproduced"] == "no"
    assert _claim(T.claim_a, _both("split-s", "inertial", gap=5.0))["reproduced"] == "yes"
    c = _claim(T.claim_a, _both("split-s", "inertial", final_time_s=13.25))
    assert c["evidence"]["from the collocation optimum"]["final_time_s"] == 13.25  # the run's, not a constant


def test_claim_b_compares_method_2_with_method_1():
    both = [r for c in ("zoom-climb", "split-s") for f in ("inertial", "two_system") for r in _both(c, f)]
    assert _claim(T.claim_b, both)["reproduced"] == "no"
    m2_fails = [r for c in ("zoom-climb", "split-s") for r in _both(c, "inertial")] + [
        r for c in ("zoom-climb", "split-s") for r in _both(c, "two_system", near={"status": "not converged"})]
    c = _claim(T.claim_b, m2_fails)
    assert c["reproduced"] == "yes" and c["evidence"]["method 2 worse on"] == ["zoom-climb", "split-s"]


def test_claim_e_needs_the_quaternion_alone():
    base = _both("vertical-roll", "quaternion") + [r for f in T.MU_ALL_THE_WAY
                                                   for r in _both("vertical-roll", f, status="not converged")]
    assert _claim(T.claim_e, base)["reproduced"] == "yes"
    base += _both("vertical-roll", "two_system_phi")  # method 4 is reported beside, not counted
    assert _claim(T.claim_e, base)["reproduced"] == "yes"
    base[3] = _run("vertical-roll", T.MU_ALL_THE_WAY[0], guess=NEAR)
    assert _claim(T.claim_e, base)["reproduced"] == "no"


def test_claim_f_counts_nodal_points_to_one_percent():
    key = "reversal-200-node-series"
    runs = [_run(key, "euler", nodes=n, gap=g) for n, g in ((4, 3.0), (6, 0.5), (8, 0.2))] + [
        _run(key, "quaternion", nodes=n, gap=g) for n, g in ((4, 6.0), (6, 2.0), (8, 0.4))]
    c = _claim(T.claim_f, runs)
    assert c["evidence"]["fewest_nodal_points_within_1pct"] == {"euler": 6, "quaternion": 8}
    assert c["evidence"]["fewest_nodal_points_solved"] == {"euler": 4, "quaternion": 4}
    assert c["reproduced"] == "partly"  # more nodal points to 1 %, the same to a solved optimum
    runs[3] = _run(key, "quaternion", nodes=4, status="not converged")
    assert _claim(T.claim_f, runs)["reproduced"] == "yes"


def test_claim_g_reads_the_final_penalties():
    runs = [_run("split-s", "inertial", max_final_penalty=3e-8), _run("split-s", "quaternion", max_final_penalty=2e-7)]
    assert _claim(T.claim_g, runs)["reproduced"] == "yes"
    runs.append(_run("zoom-climb", "euler", max_final_penalty=1e-3))
    c = _claim(T.claim_g, runs)
    assert c["reproduced"] == "partly" and c["evidence"]["above_1e-6"][0][1] == "euler"


@pytest.mark.slow
def test_a_small_study_writes_every_run_and_claim(tmp_path):
    """One case, three formulations, one node count: the JSON names each run's formulation, every
    claim has its fields, and a formulation that cannot state the problem is a run 'not set up'."""
    from allattitude.optimize.registry import split_s

    case = T.Case("split-s", "second", split_s, nodes=6, steps=60, neighbour=("170 m/s", lambda: split_s(170.0)),
                  maneuver="split_s")
    result = T.run(cases=[case], node_series=(), formulations=("regularized", "inertial", "quaternion"),
                   collocation_formulations=("vertical_plane",), parallel=False)
    files = T.write(result, tmp_path)
    data = json.loads(files["json"].read_text())
    forms = {(r["formulation"], r["method"]) for r in data["runs"]}
    assert {("regularized", "shooting"), ("inertial", "shooting"), ("quaternion", "shooting"),
            ("quaternion", "collocation"), ("vertical_plane", "collocation")} <= forms
    assert {r["guess"] for r in data["runs"] if r["method"] == "shooting"} == {"collocation optimum", NEAR, FLOWN}
    flown = data["setup"]["cases"][0]["maneuver_guess"]  # one flight for the case, its fit recorded
    assert flown["maneuver"] == "split_s" and flown["terminal_miss"]["flight_path_deg"]["error"] < 1.0
    reg = next(r for r in data["runs"] if r["formulation"] == "regularized" and r["method"] == "shooting")
    assert reg["status"] == "not set up" and "tau" in reg["message"]
    vp = next(r for r in data["runs"] if r["formulation"] == "vertical_plane")
    assert vp["status"] == "not set up" and "heading" in vp["message"]  # the Split-S is not a vertical-plane problem
    claims = {c["id"]: c for c in data["claims"]}
    assert list(claims) == list("abcdefg")
    for c in claims.values():
        assert c["reproduced"] in ("yes", "no", "partly", "untested") and c["criterion"] and c["evidence"] is not None
    # what the partial study ran has a verdict read from its real runs; the others say which runs they lack
    inertial = [r for r in data["runs"] if r["formulation"] == "inertial" and r["method"] == "shooting"]
    assert [r["guess"] for r in inertial] == ["collocation optimum", NEAR, FLOWN]
    assert claims["a"]["reproduced"] == {3: "yes", 2: "partly", 1: "partly", 0: "no"}[
        sum(r["status"] == "solved" for r in inertial)]
    assert claims["a"]["evidence"]["budget_exhausted"] == [
        k for k, r in zip(("from the collocation optimum", "from the neighbouring optimum", "from the flown maneuver"),
                          inertial) if r["status"] == "budget exhausted"]
    assert data["setup"]["budget"]["max_time_s"] == T.RUN_MAX_TIME_S
    assert claims["e"]["reproduced"] == "untested" and claims["e"]["evidence"]["missing runs"]
    assert "| (a) |" in files["md"].read_text()


def test_the_cli_writes_the_study_and_prints_the_verdicts(tmp_path, monkeypatch):
    """``allattitude study thesis-optimization`` is wired to the study: with ``run`` replaced by a
    canned result (the real one takes minutes), the command writes the JSON, the tables and the
    figure into --out and prints one verdict per claim."""
    from allattitude.cli import main

    runs = _both("split-s", "inertial") + [_run("split-s", "quaternion", method="collocation")]
    fake = {"study": "thesis-optimization", "runs": runs, "claims": T.evaluate(runs),
            "best_collocation_s": {"split-s": 13.5},
            "setup": {"formulations": ["inertial"], "node_series": [], "wall_time_s": 1.0,
                      "parallel": False, "cases": [{"case": "split-s", "trajectory_class": "second",
                                                    "nodal_points": 11, "rk4_steps": 200}]}}
    monkeypatch.setattr(T, "run", lambda **kw: fake)
    out = tmp_path / "thesis"
    assert main(["study", "thesis-optimization", "--out", str(out), "--no-progress"]) == 0
    data = json.loads((out / "thesis_optimization.json").read_text())
    assert data["claims"][0]["reproduced"] == "yes" and data["claims"][1]["reproduced"] == "untested"
    assert (out / "thesis_optimization.md").is_file() and (out / "thesis_optimization_gaps.png").is_file()


def test_cached_run_reuses_only_the_same_code_and_settings(tmp_path, monkeypatch):
    monkeypatch.setenv("ALLATTITUDE_CACHE_DIR", str(tmp_path))
    calls = []

    def fake_run(**kw):
        calls.append(kw)
        return {"runs": [], "claims": [], "n": len(calls)}

    monkeypatch.setattr(S, "run", fake_run)
    first, hit = T.cached_run(node_series=(4,))
    assert hit is None and first["n"] == 1
    again, hit = T.cached_run(node_series=(4,), progress=print)  # progress is not part of the key
    assert hit is not None and again == first and len(calls) == 1
    T.cached_run(node_series=(6,))  # other settings: computed
    assert len(calls) == 2
    monkeypatch.setattr("allattitude.studies.thesis_optimization.cache.source_digest", lambda: "other code")
    T.cached_run(node_series=(4,))  # other code: computed
    assert len(calls) == 3


def test_source_digest_is_stable():
    from allattitude.studies.thesis_optimization import source_digest

    assert source_digest() == source_digest() and len(source_digest()) == 24


def test_a_refusal_is_not_set_up_and_a_failure_while_solving_is_an_error():
    from allattitude.errors import ConfigError, NonFiniteError

    refused = K.failed("c", "x", "euler", "shooting", "default", ConfigError("no heading"), 0.0)
    broke = K.failed("c", "x", "euler", "shooting", "default", NonFiniteError("NaN state"), 0.0)
    assert refused["status"] == "not set up" and broke["status"] == "error"


def test_bad_study_settings_are_refused_before_anything_runs():
    from allattitude.errors import ConfigError, UnknownNameError

    with pytest.raises(UnknownNameError, match="bogus"):
        T.run(formulations=("bogus",), parallel=False)
    with pytest.raises(ConfigError, match="nodal-point"):
        T.run(node_series=(1,), parallel=False)


def test_collocation_runs_get_the_iteration_budget_and_an_exhausted_run_says_so(monkeypatch):
    """The study's collocation budget is min(problem's max_iter, COLLOCATION_MAX_ITER) per solve;
    a run stopped by it is 'budget exhausted' (the real solver on a tiny budget)."""
    from allattitude.optimize.registry import get_problem

    seen = {}

    def fake_solve(problem, **kw):
        seen.update(kw)
        raise K.AllAttitudeError("stop here")

    pr = get_problem("zoom-climb")
    task = K.Task("zoom-climb", "third", pr, pr.formulation, "collocation", "default", None, None,
                  max_time_s=40.0, max_iter=T.COLLOCATION_MAX_ITER)
    monkeypatch.setattr("allattitude.optimize.solve", fake_solve)
    K.execute(task)
    assert seen["max_iter"] == min(pr.solver_option("max_iter"), T.COLLOCATION_MAX_ITER)
    assert seen["max_time_s"] == 40.0
    monkeypatch.undo()
    rec, _ = K.execute(K.Task("zoom-climb", "third", pr, pr.formulation, "collocation", "default", None, None,
                              max_iter=3))
    assert rec["status"] == "budget exhausted" and rec["iterations"] <= 3 * 3, rec["message"]


def test_the_wall_budget_is_stretched_by_the_measured_slowdown(monkeypatch):
    """A run's wall budget is max_time_s x its worker's slowdown (1 ... MAX_SLOWDOWN), recorded with its CPU time."""
    seen = []

    def fake_execute(task, guess=None):
        seen.append(task.max_time_s)
        return {"status": "solved"}, None

    monkeypatch.setattr(K, "execute", fake_execute)
    monkeypatch.setattr(K, "_LAST_SHARE", [(1.0, 3.0)])  # the previous run got a third of a core
    rec, _ = K._worker(K.Task("c", "x", None, "euler", "shooting", "default", 11, 200, max_time_s=40.0), None, False)
    assert seen == [120.0] and rec["budget"]["slowdown"] == 3.0 and rec["budget"]["nominal_max_time_s"] == 40.0
    assert rec["cpu_time_s"] >= 0.0
    monkeypatch.setattr(K, "_LAST_SHARE", [(1.0, 100.0)])
    assert K.slowdown() == K.MAX_SLOWDOWN
    monkeypatch.setattr(K, "_LAST_SHARE", [(2.0, 1.0)])  # more CPU than wall (threads): never below 1
    assert K.slowdown() == 1.0
    monkeypatch.setattr(K, "_LAST_SHARE", [])
    assert 1.0 <= K.slowdown() <= K.MAX_SLOWDOWN  # calibrated by a busy loop

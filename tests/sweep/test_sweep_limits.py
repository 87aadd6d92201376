"""Issue 20 item 2: work limits for sweeps - a grid of 10^6 cases or 10^12 samples is refused at once,
saying how big it is and how to raise the limit (no minutes of planning, no memory error)."""

from __future__ import annotations

import pytest

from allattitude.cli import main
from allattitude.errors import WorkLimitError
from allattitude.sweep import parse_grid

from .test_sweep_checks import _one_line, atlas_mod, disp_mod, no_cluster  # noqa: F401 - a fixture


@pytest.fixture()
def no_planning(monkeypatch):
    def refuse(*a, **k):
        raise AssertionError("the sweep was planned")

    monkeypatch.setattr(atlas_mod, "case_problem", refuse)
    monkeypatch.setattr(disp_mod, "draw_inputs", refuse)


def test_a_grid_of_a_million_cases_is_refused_at_once(no_cluster, no_planning):
    with pytest.raises(WorkLimitError) as exc:
        atlas_mod.atlas("min-time-reversal", ["speed_mps=150:350:1000", "h_m=1000:9000:1000"])
    msg = str(exc.value)
    for fact in ("1000 x 1000", "1e+06 cases", "100000", "ALLATTITUDE_MAX_CASES"):
        assert fact in msg, (fact, msg)


@pytest.mark.parametrize("spec", ["h_m=0:1:1000000", "h_m=0:1:1000000000000"])
def test_one_huge_axis_is_refused_before_its_values_exist(spec):
    with pytest.raises(WorkLimitError, match=r"COUNT 1e\+\d+ cases, above the limit of 100000 cases;.*ALLATTITUDE_MAX_CASES"):
        parse_grid([spec])


def test_the_case_limit_moves_with_the_environment(monkeypatch):
    monkeypatch.setenv("ALLATTITUDE_MAX_CASES", "2000000")
    assert [len(a.values) for a in parse_grid(["a=0:1:1000", "b=0:1:1000"])] == [1000, 1000]


@pytest.mark.parametrize("samples, chunk, facts", [
    (10**12, 250, ["1e+12 samples", "10000000", "ALLATTITUDE_MAX_SAMPLES"]),
    (10**6, 1, ["1e+06 tasks", "chunk", "ALLATTITUDE_MAX_CASES"]),
])
def test_huge_dispersions_are_refused_at_once(samples, chunk, facts, no_cluster, no_planning, scenario_file):
    with pytest.raises(WorkLimitError) as exc:
        disp_mod.dispersions(scenario_file, samples, chunk_size=chunk)
    for fact in facts:
        assert fact in str(exc.value), (fact, str(exc.value))


def test_huge_dispersions_on_the_command_line(no_cluster, no_planning, scenario_file, tmp_path, capsys):
    rc = main(["sweep", "dispersions", str(scenario_file), "--samples", str(10**12), "--out", str(tmp_path / "o")])
    line = _one_line(capsys)
    assert rc == 2 and "1e+12 samples" in line and "ALLATTITUDE_MAX_SAMPLES" in line, line



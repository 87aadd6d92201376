"""docs/air.md: its Python examples run as written, and the numbers it quotes are the code's."""

import re
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "air.md"
TEXT = DOC.read_text(encoding="utf-8")
BLOCKS = re.findall(r"```python\n(.*?)```", TEXT, re.DOTALL)
TOML = re.findall(r"```toml\n(.*?)```", TEXT, re.DOTALL)


def test_doc_has_examples():
    assert len(BLOCKS) >= 3 and len(TOML) == 3


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_doc_python_block_runs(index):
    exec(compile(BLOCKS[index], f"docs/air.md python block {index}", "exec"), {})


def test_doc_toml_example_reads():
    import tomllib

    from allattitude.air import turbulence_from_table, wind_from_table

    doc = tomllib.loads(TOML[0])
    w = wind_from_table(doc["wind"], "docs/air.md")
    t = turbulence_from_table(doc["turbulence"], "docs/air.md")
    assert w.name == "power" and t.intensity == "moderate" and t.seed == 42


def test_doc_scenario_example_reads_and_flies():
    from allattitude.flight.scenario import load_scenario_text
    from allattitude.flight.simulate import simulate

    sc = load_scenario_text(TOML[1], "docs/air.md")
    assert sc.wind.name == "gust" and sc.wind.rise_s == 1.0  # 210 m at the initial 210 m/s
    tr = simulate(**sc.simulate_kwargs())
    assert tr.status == "completed" and max(tr.extras["wind_up_mps"]) == 10.0


def test_doc_quotes_the_exceedance_table():
    import numpy as np

    from allattitude.air import turbulence as T

    flat = TEXT.replace("\n  ", " ")
    for name in ("light", "moderate", "severe"):
        quoted = re.search(rf"{name} ((?:[\d.]+ )+[\d.]+)", flat)
        assert quoted, name
        assert np.array_equal([float(v) for v in quoted.group(1).split()], T._POE_SIGMA_FPS[name]), name


def test_doc_turbulence_table_reads():
    import tomllib

    from allattitude.air import DrydenTurbulence, turbulence_from_table

    doc = tomllib.loads(TOML[2])
    assert turbulence_from_table(doc["turbulence"], "docs/air.md") == DrydenTurbulence(intensity="moderate", seed=42)

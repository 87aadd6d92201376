"""One quick report per test session, shared by the build test and the browser test."""

import pytest

from allattitude.report import build


@pytest.fixture(scope="session")
def quick_report(tmp_path_factory, quick_matrix_replay):
    """``(folder, parts)`` of a quick report with every part (about 20 s on the 2-core machines).

    Its flight-matrix part reads the session's one quick matrix run (tests/conftest.py) instead of
    running the matrix again."""
    import allattitude.maneuvers.matrix as matrix

    out = tmp_path_factory.mktemp("quick-report")
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(matrix, "run_matrix", quick_matrix_replay(matrix.run_matrix))
        return out, build.build_report(out, quick=True, progress=False, cache=False)


@pytest.fixture(autouse=True)
def _own_cache(tmp_path, monkeypatch):
    """Every test's report cache (and NLP cache) in its own folder: nothing read from or left in ~/.cache."""
    monkeypatch.setenv("ALLATTITUDE_CACHE_DIR", str(tmp_path / "cache"))

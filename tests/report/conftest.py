"""One quick report per test session, shared by the build test and the browser test."""

import pytest

from allattitude.report import build


@pytest.fixture(scope="session")
def quick_report(tmp_path_factory):
    """``(folder, parts)`` of a quick report with every part (about 20 s on the 2-core machines)."""
    out = tmp_path_factory.mktemp("quick-report")
    return out, build.build_report(out, quick=True, progress=False)

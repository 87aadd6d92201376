"""The main job (`make report`): every part runs, failures are reported, never hidden."""

import json
import subprocess
import sys

import pytest

from allattitude.errors import AllAttitudeError
from allattitude.report import build


@pytest.mark.slow
def test_quick_report_writes_every_part(tmp_path):
    parts = build.build_report(tmp_path, quick=True)
    assert [p.key for p in parts] == [k for k, _, _ in build._PARTS]
    assert all(p.status == "ok" for p in parts), [p.error for p in parts]
    meta = json.loads((tmp_path / "report.json").read_text())
    assert meta["quick"] is True and len(meta["parts"]) == len(parts)
    page = (tmp_path / "index.html").read_text()
    for p in parts:
        assert f"id='{p.key}'" in page
        assert p.files, f"part {p.key} wrote no files"
        for f in p.files:
            assert (tmp_path / f).is_file()
    # the optimization section shows the solved climb from its own solution.json beside the published optima
    climb = json.loads((tmp_path / "optimization" / "min_time_climb" / "solution.json").read_text())
    assert f"{climb['final_time_s']:.2f} s" in page and "320.45 s" in page and "318.81 s" in page
    # the claims and findings tables are rendered from the parts' JSON, not typed in
    study = json.loads((tmp_path / "shin2006" / "shin2006.json").read_text())
    for c in study["claims"]:
        assert c["claim"].split("(")[0][:30] in page.replace("&#x27;", "'")


def test_failing_part_is_reported_and_raises(tmp_path, monkeypatch):
    def boom(out, quick):
        raise RuntimeError("deliberate failure")

    def fine(out, quick):
        (out / "x.txt").write_text("ok")
        return "<p>fine</p>"

    monkeypatch.setattr(build, "_PARTS", [("good", "Good", fine), ("bad", "Bad", boom)])
    with pytest.raises(AllAttitudeError, match="bad"):
        build.build_report(tmp_path)
    meta = json.loads((tmp_path / "report.json").read_text())
    status = {p["key"]: p["status"] for p in meta["parts"]}
    assert status == {"good": "ok", "bad": "failed"}
    assert "deliberate failure" in (tmp_path / "index.html").read_text()


def test_cli_unknown_part_is_one_line_exit_2(tmp_path):
    p = subprocess.run(
        [sys.executable, "-m", "allattitude", "report", "--out", str(tmp_path), "--part", "nope"],
        capture_output=True, text=True,
    )
    assert p.returncode == 2
    assert "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1
    assert "nope" in p.stderr and "shin2006" in p.stderr

"""The main job (`make report`): every part runs, failures are reported, never hidden."""

import json
import re
import subprocess
import sys

import pytest

from allattitude.errors import AllAttitudeError, InputError
from allattitude.optimize.published import PUBLISHED_MIN_TIME_CLIMB
from allattitude.report import build
from allattitude.report.markdown import markdown_html


@pytest.mark.slow
def test_quick_report_writes_every_part(quick_report):
    out, parts = quick_report
    assert [p.key for p in parts] == build.part_keys()
    assert all(p.status == "ok" for p in parts), [p.error for p in parts]
    meta = json.loads((out / "report.json").read_text())
    assert meta["quick"] is True and len(meta["parts"]) == len(parts)
    page = (out / "index.html").read_text()
    for p in parts:
        assert f"id='{p.key}'" in page
        assert p.files, f"part {p.key} wrote no files"
        for f in p.files:
            assert (out / f).is_file()
    # the optimization section shows the solved climb from its own solution.json beside the published optima
    climb = json.loads((out / "optimization" / "min_time_climb" / "solution.json").read_text())
    assert f"{climb['final_time_s']:.2f} s" in page
    assert all(f"<td>{t_f:.2f} s</td>" in page for t_f in PUBLISHED_MIN_TIME_CLIMB.values())
    # the claims and findings tables are rendered from the parts' JSON, not typed in
    study = json.loads((out / "shin2006" / "shin2006.json").read_text())
    for c in study["claims"]:
        assert c["claim"].split("(")[0][:30] in page.replace("&#x27;", "'")


@pytest.mark.slow
def test_quick_report_tables_figures_and_one_plotlyjs(quick_report):
    out, parts = quick_report
    page = (out / "index.html").read_text()
    # Markdown tables are HTML tables, the .md files stay beside them as data
    assert "<pre>" not in page and "|---|" not in page
    for md in ("shin2006/switchover.md", "shin2006/table1.md", "flight_matrix/matrix.md"):
        assert (out / md).is_file() and f"href='{md}'" in page
    assert page.count("<table>") >= 6 and "<th>threshold [deg]</th>" in page
    # every figure names data files that exist and the command that reruns it
    figures = re.findall(r"<figure><img src='([^']+)'.*?</figure>", page, flags=re.DOTALL)
    assert len(figures) == sum(f.endswith(".png") for p in parts for f in p.files) > 10
    for m in re.finditer(r"<figure>(.*?)</figure>", page, flags=re.DOTALL):
        cap = m.group(1)
        assert "rerun: <code>allattitude " in cap, cap
        data = re.findall(r"href='([^']+)'", cap)
        assert data, f"figure without data: {cap}"
        assert all((out / d).is_file() for d in data)
    meta = json.loads((out / "report.json").read_text())
    assert set(meta["figures"]) <= set(figures)
    # one shared plotly.js, loaded by every 3-D page by a relative src
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("plotly*.js")) == ["plotly.min.js"]
    views = sorted(out.rglob("*_3d.html"))
    assert {v.parent.name for v in views} == {"maneuvers", "optimization"}
    for v in views:
        assert re.search(r"<script[^>]*src=\"\.\./plotly\.min\.js\"", v.read_text())
        assert f"href='{v.relative_to(out).as_posix()}'" in page
    assert (out / "maneuvers" / "loop_3d.html").is_file()


def test_failing_part_is_reported_and_the_others_still_build(tmp_path, monkeypatch):
    def boom(ctx):
        raise RuntimeError("deliberate failure")

    def fine(ctx):
        (ctx.out / "x.txt").write_text("ok")
        ctx.progress(1, 1, "done")
        return "<p>fine</p>"

    monkeypatch.setattr(build, "_PARTS", [("good", "Good", fine), ("bad", "Bad", boom), ("after", "After", fine)])
    with pytest.raises(AllAttitudeError, match="bad"):
        build.build_report(tmp_path, progress=True)
    meta = json.loads((tmp_path / "report.json").read_text())
    status = {p["key"]: p["status"] for p in meta["parts"]}
    assert status == {"good": "ok", "bad": "failed", "after": "ok"}
    page = (tmp_path / "index.html").read_text()
    assert "<b>Failed:</b> RuntimeError: deliberate failure" in page
    assert page.count("<p>fine</p>") == 2 and (tmp_path / "after" / "x.txt").is_file()


def test_markdown_html_renders_tables_and_escapes():
    text = "# Title\n\nSome **bold** <script>x</script>\n\n| a | b |\n|---|---|\n| 1 | 2 |\n"
    out = markdown_html(text)
    assert "<h3>Title</h3>" in out and "<strong>bold</strong>" in out
    assert "<table>" in out and "<td>1</td>" in out and "<th>a</th>" in out
    assert "<script>" not in out and "&lt;script&gt;" in out
    assert "<h1>Title</h1>" in markdown_html(text, heading_offset=0)
    with pytest.raises(InputError):
        markdown_html(b"x")  # type: ignore[arg-type]
    with pytest.raises(InputError):
        markdown_html("x", heading_offset=-1)


def test_cli_unknown_part_is_one_line_exit_2(tmp_path):
    p = subprocess.run(
        [sys.executable, "-m", "allattitude", "report", "--out", str(tmp_path), "--part", "nope"],
        capture_output=True, text=True,
    )
    assert p.returncode == 2
    assert "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1
    assert "nope" in p.stderr and "shin2006" in p.stderr

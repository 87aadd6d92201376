"""The report's part cache: a second report of the same code reads each part, byte for byte, and says so;
other code, --fresh or a failed part compute it again."""

import json

import pytest

from allattitude.report import build


def _parts(calls):
    def fig(ctx):
        calls.append("fig")
        (ctx.out / "data.json").write_text(json.dumps({"calls": len(calls)}))
        (ctx.out / "sub").mkdir(exist_ok=True)
        (ctx.out / "sub" / "a.png").write_bytes(b"\x89PNG fake")
        ctx.note("sub/a.png", data=["data.json"], command="allattitude x")
        return f"<p>computed on call {len(calls)}</p>"

    def other(ctx):
        calls.append("other")
        (ctx.out / "o.txt").write_text("o")
        return "<p>other</p>"

    return [("fig", "Figure part", fig), ("other", "Other", other)]


def test_second_report_reuses_parts_byte_for_byte_and_says_so(tmp_path, monkeypatch):
    calls: list[str] = []
    monkeypatch.setattr(build, "_PARTS", _parts(calls))
    first = build.build_report(tmp_path / "a", progress=False)
    assert calls == ["fig", "other"] and all(p.cached_from is None for p in first)
    again = build.build_report(tmp_path / "b", progress=False)
    assert calls == ["fig", "other"], "a cached part was computed again"
    assert all(p.cached_from for p in again)
    for rel in ("fig/data.json", "fig/sub/a.png", "other/o.txt"):
        assert (tmp_path / "b" / rel).read_bytes() == (tmp_path / "a" / rel).read_bytes()
    assert [p.files for p in again] == [p.files for p in first]
    assert again[0].summary_html == first[0].summary_html == "<p>computed on call 1</p>"
    meta = json.loads((tmp_path / "b" / "report.json").read_text())
    assert meta["figures"]["fig/sub/a.png"] == {"data": ["fig/data.json"], "command": "allattitude x"}
    p0 = meta["parts"][0]
    assert p0["cached_from"] and p0["timing"]["computed"]["wall_s"] >= 0 and "finished_utc" in p0["timing"]["computed"]
    page = (tmp_path / "b" / "index.html").read_text()
    assert page.count("reused from the cache") == 2 and "--fresh" in page


def test_other_code_fresh_or_failure_computes_again(tmp_path, monkeypatch):
    calls: list[str] = []
    monkeypatch.setattr(build, "_PARTS", _parts(calls))
    build.build_report(tmp_path / "a", progress=False)
    build.build_report(tmp_path / "b", progress=False, cache=False)  # --fresh
    assert calls == ["fig", "other"] * 2
    monkeypatch.setattr("allattitude.studies.cache.source_digest", lambda: "other code")
    parts = build.build_report(tmp_path / "c", progress=False)
    assert calls == ["fig", "other"] * 3 and all(p.cached_from is None for p in parts)

    def boom(ctx):
        calls.append("boom")
        raise RuntimeError("deliberate")

    monkeypatch.setattr(build, "_PARTS", [("boom", "Boom", boom)])
    for d in ("d", "e"):
        with pytest.raises(build.ReportError):
            build.build_report(tmp_path / d, progress=False)
    assert calls.count("boom") == 2, "a failed part must not be cached"


def test_every_part_has_its_wall_and_cpu_time_and_load(tmp_path, monkeypatch, capsys):
    calls: list[str] = []
    monkeypatch.setattr(build, "_PARTS", _parts(calls))
    build.build_report(tmp_path, progress=False, cache=False)
    meta = json.loads((tmp_path / "report.json").read_text())
    for p in meta["parts"]:
        t = p["timing"]
        assert t["wall_s"] >= 0 and t["cpu_s"] >= 0 and len(t["load_avg"]) == 3
    assert meta["timing"]["wall_s"] >= max(p["timing"]["wall_s"] for p in meta["parts"])
    err = capsys.readouterr().err
    assert err.count("s CPU, load average") == 2 and "report: 2 parts in" in err


def test_cli_fresh_turns_the_cache_off(tmp_path, monkeypatch):
    from allattitude.cli import main

    seen = []

    def fake_build(out_dir, quick=False, parts=None, cache=True, **kw):
        seen.append(cache)
        return []

    monkeypatch.setattr(build, "build_report", fake_build)
    assert main(["report", "--out", str(tmp_path / "a")]) == 0
    assert main(["report", "--fresh", "--out", str(tmp_path / "b")]) == 0
    assert seen == [True, False]

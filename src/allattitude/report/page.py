"""The report's page: ``index.html`` from the parts' results (figures with their data and rerun commands)."""

from __future__ import annotations

import html
from pathlib import Path

from .. import __version__
from .context import FigureNote, ReportPart

__all__ = ["write_html"]


_CSS = """
body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:1em 0;display:block;overflow-x:auto}td,th{border:1px solid #ccc;padding:4px 8px;vertical-align:top}
th{background:#f3f3f3}.json{white-space:pre-wrap;font-family:monospace;font-size:80%;max-height:30em;overflow:auto}.ok{color:#060}.bad{color:#a00}img{max-width:100%;border:1px solid #ddd;margin:.5em 0}
pre{background:#f7f7f7;padding:.5em;overflow-x:auto}figcaption{font-size:.85em;color:#555}
.src{font-size:.85em;color:#555;margin-bottom:0}code{background:#f3f3f3;padding:0 .2em}
"""


def _figure_html(f: str, p: ReportPart, notes: dict[str, FigureNote], files: set[str]) -> str:
    note = notes.get(f)
    if note is None:  # a figure no part described: its same-stem data, else its folder's data files
        stem = f.rsplit(".", 1)[0]
        folder = f.rsplit("/", 1)[0] + "/" if "/" in f else ""
        same = [g for g in (stem + ".json", stem + ".csv") if g in files]
        near = [g for g in sorted(files) if g.startswith(folder) and "/" not in g[len(folder):]
                and g.endswith((".json", ".csv"))]
        note = FigureNote(tuple(same or near), p.command)
    data = ", ".join(f"<a href='{html.escape(d)}'>{html.escape(d.rsplit('/', 1)[-1])}</a>" for d in note.data if d in files)
    return (f"<figure><img src='{html.escape(f)}' alt='{html.escape(f)}'><figcaption>{html.escape(f)}"
            + (f" — data: {data}" if data else "") + f" — rerun: <code>{html.escape(note.command)}</code></figcaption></figure>")


def _timing_text(p: ReportPart) -> str:
    """How long the part took (wall, CPU, load average), and for a reused part when and how long it took then."""
    t = p.timing or {}
    load = t.get("load_avg")
    here = (f"{p.seconds:.1f} s wall" + (f", {t['cpu_s']:.1f} s CPU" if "cpu_s" in t else "")
            + (f", load average {load[0]:.2f}" if load else ""))
    if not p.cached_from:
        return here
    c = t.get("computed") or {}
    cl = c.get("load_avg")
    return (f"reused from the cache ({here}): this code computed it {html.escape(str(c.get('finished_utc', '?')))} in "
            f"{c.get('wall_s', float('nan')):.1f} s wall, {c.get('cpu_s', float('nan')):.1f} s CPU"
            + (f", load average {cl[0]:.2f}" if cl else "") + " (<code>allattitude report --fresh</code> computes it again)")


def write_html(out_dir: Path, parts: list[ReportPart], quick: bool, notes: dict[str, FigureNote],
               timing: dict | None = None) -> Path:
    """Write ``out_dir/index.html``: a table of contents, then each part's status, summary, figures and files."""
    body = [f"<h1>allattitude {html.escape(__version__)} report</h1>"]
    if quick:
        body.append("<p><b>Quick mode:</b> shortened horizons; numbers are not the full study's.</p>")
    if timing:
        load = timing.get("load_avg")
        body.append(f"<p>Built in {timing['wall_s']:.1f} s wall, {timing['cpu_s']:.1f} s CPU"
                    + (f" (load average {load[0]:.2f} at the start)" if load else "") + ".</p>")
    body.append("<ul>" + "".join(
        f"<li><a href='#{p.key}'>{html.escape(p.title)}</a> — <span class='{'ok' if p.status == 'ok' else 'bad'}'>"
        f"{html.escape(p.status)}</span> ({p.seconds:.1f} s{', reused' if p.cached_from else ''})"
        + (f": {html.escape(p.error.splitlines()[0])}" if p.error else "") + "</li>" for p in parts) + "</ul>")
    for p in parts:
        files = set(p.files)
        body.append(f"<h2 id='{p.key}'>{html.escape(p.title)}</h2><p>Status: "
                    f"<b class='{'ok' if p.status == 'ok' else 'bad'}'>{html.escape(p.status)}</b>, {_timing_text(p)}. "
                    f"Rerun this part: <code>{html.escape(p.command)}</code>.</p>")
        if p.error:
            first, _, rest = p.error.partition("\n")
            body.append(f"<p class='bad'><b>Failed:</b> {html.escape(first)}</p>"
                        f"<details><summary>traceback</summary><pre>{html.escape(rest)}</pre></details>")
        body.append(p.summary_html)
        for f in p.files:
            if f.endswith(".png"):
                body.append(_figure_html(f, p, notes, files))
        links = [f for f in p.files if not f.endswith(".png")]
        if links:
            body.append("<p>Files: " + ", ".join(f"<a href='{html.escape(f)}'>{html.escape(f)}</a>" for f in links) + "</p>")
    page = ("<!doctype html><html><head><meta charset='utf-8'><link rel='icon' href='data:,'><title>allattitude report</title>"
            f"<style>{_CSS}</style></head><body>{''.join(body)}</body></html>")
    path = out_dir / "index.html"
    path.write_text(page, encoding="utf-8")
    return path

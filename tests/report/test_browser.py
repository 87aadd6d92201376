"""The report in a real browser: every page of a quick report, served on 127.0.0.1, loaded in headless
Chromium (Debian's ``chromium`` and ``chromium-driver``; ``make browser-deps`` installs them).

Asserted per page: no SEVERE console entry; every plotly figure has its traces, a WebGL scene and a
non-degenerate, equal-scale scene range containing the paths; the time slider's frames move the
highlighted glyph.  Screenshots go to the test's tmp dir.  ``ALLATTITUDE_BROWSER_REPORT=report-out``
checks an existing report folder instead of building a quick one.  Skipped only where Chromium is absent
(in CI, where ``.ci/run`` installs it, an absent Chromium is a failure).
"""

import functools
import http.server
import os
import threading
from pathlib import Path

import pytest

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")
_MISSING = [str(p) for p in (CHROMIUM, CHROMEDRIVER) if not p.is_file()]

if _MISSING and os.environ.get("CI"):
    raise RuntimeError(f"CI must run the browser test but {', '.join(_MISSING)} is missing (.ci/run installs it)")
pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(bool(_MISSING), reason=f"no Chromium ({', '.join(_MISSING)}): run make browser-deps")]

#: Each plotly figure on the page: traces (with their point counts and roles), scene ranges, frames.
_FIGURES_JS = """
return Array.from(document.querySelectorAll('.js-plotly-plot')).map(function (gd) {
  var fl = gd._fullLayout || {}, sc = fl.scene || {};
  // typed arrays arrive as {dtype, bdata}; plotly decodes only the visible traces' (into _inputArray)
  var TYPES = {f4: Float32Array, f8: Float64Array, i4: Int32Array, i2: Int16Array, u4: Uint32Array};
  function finite(a) {
    if (a && a.bdata && !a._inputArray) {
      var raw = atob(a.bdata), bytes = new Uint8Array(raw.length);
      for (var i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);
      a = new TYPES[a.dtype](bytes.buffer);
    } else {
      a = (a && a._inputArray) || a || [];
    }
    return Array.from(a).filter(function (v) { return v !== null && isFinite(v); });
  }
  return {
    traces: gd.data.map(function (t) {
      return {type: t.type, role: (t.meta || {}).role || null, n: finite(t.x).length,
              xmin: Math.min.apply(null, finite(t.x)), xmax: Math.max.apply(null, finite(t.x)),
              ymin: Math.min.apply(null, finite(t.y)), ymax: Math.max.apply(null, finite(t.y)),
              zmin: Math.min.apply(null, finite(t.z)), zmax: Math.max.apply(null, finite(t.z))};
    }),
    ranges: sc.xaxis ? [sc.xaxis.range, sc.yaxis.range, sc.zaxis.range] : null,
    webgl: !!(sc._scene && sc._scene.glplot) && !!gd.querySelector('canvas'),
    frames: (gd._transitionData && gd._transitionData._frames || []).map(function (f) { return f.name; }),
    sliders: (fl.sliders || []).length
  };
});
"""

#: Coordinates of the highlight traces, before and after an animation to the given frame.
_ANIMATE_JS = """
var frame = arguments[0], done = arguments[arguments.length - 1];
var gd = document.querySelector('.js-plotly-plot');
function glyphs() {
  return gd.data.filter(function (t) { return (t.meta || {}).role === 'highlight'; })
                .map(function (t) { return [Array.from(t.x), Array.from(t.y), Array.from(t.z)]; });
}
var before = glyphs();
Plotly.animate(gd, [frame], {mode: 'immediate', frame: {duration: 0, redraw: true}, transition: {duration: 0}})
  .then(function () { done({before: before, after: glyphs()}); }, function (e) { done({error: String(e)}); });
"""


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format, *args):
        pass

    def do_GET(self):
        # the browser asks every server for /favicon.ico; a page fragment without <link rel=icon>
        # (e.g. the study's table1.html) would log that 404 as an error the report did not make
        if self.path == "/favicon.ico":
            self.send_response(204)
            self.end_headers()
            return
        super().do_GET()


@pytest.fixture(scope="module")
def served(request):
    """The quick report (or the folder ``$ALLATTITUDE_BROWSER_REPORT`` names, e.g. a full ``make report``'s
    ``report-out``) served on 127.0.0.1, on an ephemeral port, for the module's tests."""
    given = os.environ.get("ALLATTITUDE_BROWSER_REPORT")
    out = Path(given) if given else request.getfixturevalue("quick_report")[0]
    assert (out / "index.html").is_file(), f"no report in {out}"
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=str(out)))
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield out, f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=10)


@pytest.fixture(scope="module")
def browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = str(CHROMIUM)
    for arg in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1280,900",
                "--use-angle=swiftshader", "--enable-unsafe-swiftshader"):
        opts.add_argument(arg)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(str(CHROMEDRIVER)), options=opts)
    driver.set_page_load_timeout(60)
    driver.set_script_timeout(60)
    try:
        yield driver
    finally:
        driver.quit()


def _load(driver, url):
    from selenium.webdriver.support.ui import WebDriverWait

    driver.get(url)
    WebDriverWait(driver, 60).until(lambda d: d.execute_script(
        "return document.readyState === 'complete' && Array.from(document.querySelectorAll('.js-plotly-plot'))"
        ".every(function (gd) { return gd._fullLayout && gd._fullLayout.scene && gd._fullLayout.scene._scene; })"))


def _severe(driver):
    return [e for e in driver.get_log("browser") if e.get("level") == "SEVERE"]


def test_every_page_renders_without_console_errors(served, browser, tmp_path):
    out, base = served
    pages = sorted(p.relative_to(out).as_posix() for p in out.rglob("*.html"))
    assert "index.html" in pages and "maneuvers/loop_3d.html" in pages
    views = 0
    for rel in pages:
        _load(browser, f"{base}/{rel}")
        browser.save_screenshot(str(tmp_path / (rel.replace("/", "__") + ".png")))
        assert _severe(browser) == [], rel
        for fig in browser.execute_script(_FIGURES_JS):
            views += 1
            roles = [t["role"] for t in fig["traces"]]
            assert fig["webgl"], f"{rel}: no WebGL scene"
            assert roles.count("path") >= 1 and roles.count("path") == roles.count("highlight"), (rel, roles)
            assert all(t["n"] > 1 for t in fig["traces"]), (rel, [(t["role"], t["n"]) for t in fig["traces"]])
            widths = [hi - lo for lo, hi in fig["ranges"]]
            assert min(widths) >= 100.0, (rel, fig["ranges"])  # twice the viewer's minimum half-width
            assert max(widths) - min(widths) <= 1e-6 * max(widths), (rel, fig["ranges"])  # one scale
            for t in fig["traces"]:
                for (lo, hi), k in zip(fig["ranges"], "xyz"):
                    assert lo <= t[k + "min"] and t[k + "max"] <= hi, (rel, k, t)
            assert fig["sliders"] == 1 and len(fig["frames"]) >= 2
    assert views == sum(1 for p in pages if p.endswith("_3d.html"))
    (tmp_path / "pages.txt").write_text("\n".join(pages) + "\n")


def test_slider_moves_the_glyph(served, browser, tmp_path):
    out, base = served
    for page in ("maneuvers/loop_3d.html", "optimization/reversal_200_3d.html"):
        if not (out / page).is_file():
            continue
        _load(browser, f"{base}/{page}")
        frames = browser.execute_script(_FIGURES_JS)[0]["frames"]
        res = browser.execute_async_script(_ANIMATE_JS, frames[len(frames) // 2])
        assert "error" not in res, res
        assert res["before"] and len(res["before"]) == len(res["after"])
        assert res["before"][0] != res["after"][0], f"{page}: the slider did not move the glyph"
        # the slider's read-out follows
        label = browser.execute_script(
            "var gd = document.querySelector('.js-plotly-plot'); return gd._fullLayout.sliders[0].active;")
        assert label == len(frames) // 2
        browser.save_screenshot(str(tmp_path / (page.replace("/", "__") + "-mid.png")))
        assert _severe(browser) == [], page

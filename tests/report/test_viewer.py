"""The 3-D viewer: true-scale scenes that never degenerate, glyphs at the computed attitude, a slider."""

import math
import re

import numpy as np
import pytest

from allattitude.errors import InputError, ShapeError
from allattitude.flight.sim.trajectory import FlightTrajectory
from allattitude.maneuvers.matrix import quat_from_wind_angles
from allattitude.report import viewer
from allattitude.rotation import quat_from_euler


def _traj(x, y, h, heading, gamma, bank, t=None, formulation="quaternion", load_factor=None):
    n = len(x)
    t = np.linspace(0.0, 10.0, n) if t is None else np.asarray(t, float)
    full = [np.broadcast_to(np.asarray(a, float), (n,)).copy() for a in (heading, gamma, bank)]
    extras = {} if load_factor is None else {"load_factor": np.full(n, float(load_factor))}
    return FlightTrajectory(
        formulation=formulation, status="completed", reason="", t_end_s=float(t[-1]), t_s=t,
        x_m=np.asarray(x, float), y_m=np.asarray(y, float), h_m=np.asarray(h, float),
        speed_mps=np.full(n, 200.0), heading_rad=full[0], flight_path_rad=full[1], bank_rad=full[2],
        quat=quat_from_wind_angles(*full), mass_kg=np.full(n, 1e4), epsilon=None, events=[], extras=extras)


def _planar_loop(n=200, r=1000.0):
    a = np.linspace(0.0, 2.0 * np.pi, n)  # a loop in the north-up plane: east is exactly 0
    return _traj(r * np.sin(a), np.zeros(n), 3000.0 + r * (1.0 - np.cos(a)), 0.0, a, 0.0, load_factor=4.0)


def _straight(n=50):
    x = np.linspace(0.0, 2000.0, n)
    return _traj(x, np.zeros(n), np.full(n, 5000.0), 0.0, 0.0, 0.0)


def _ranges(fig):
    sc = fig.layout.scene
    return [tuple(ax.range) for ax in (sc.xaxis, sc.yaxis, sc.zaxis)]


def _role(fig, role):
    return [tr for tr in fig.data if tr.meta and tr.meta.get("role") == role]


@pytest.mark.parametrize("make", [_planar_loop, _straight])
def test_scene_is_an_equal_scale_cube_containing_the_path(make):
    tr = make()
    fig = viewer.flight_viewer({"quaternion": tr})
    rngs = _ranges(fig)
    widths = [hi - lo for lo, hi in rngs]
    assert min(widths) >= 2 * viewer.MIN_HALF_WIDTH_M
    assert max(widths) - min(widths) < 1e-9 * max(widths)  # one scale on all three axes
    for (lo, hi), v in zip(rngs, (tr.y_m, tr.x_m, tr.h_m)):
        assert lo < v.min() and v.max() < hi
    glyph_traces = [t for t in fig.data if t.meta["role"] != "path"] + [d for f in fig.frames for d in f.data]
    for g in glyph_traces:  # every glyph, on the path and on the slider, is inside the box
        for (lo, hi), v in zip(rngs, (g.x, g.y, g.z)):
            v = np.array([np.nan if c is None else c for c in v], float)
            assert lo <= np.nanmin(v) and np.nanmax(v) <= hi
    assert fig.layout.scene.aspectmode == "cube"


def test_planar_loop_east_axis_is_as_wide_as_the_loop():
    fig = viewer.flight_viewer([("q", _planar_loop(r=1000.0))])
    (e0, e1), _, _ = _ranges(fig)
    assert e1 - e0 >= 2000.0  # the old aspectmode="data" view had an east range of ~0 here
    assert abs(0.5 * (e0 + e1)) < 1e-6


def test_cube_ranges_minimum_and_errors():
    (a, b), (c, d), (e, f) = viewer.cube_ranges([5.0], [7.0], [9.0], min_half_width_m=20.0)
    assert (a, b, c, d, e, f) == (-15.0, 25.0, -13.0, 27.0, -11.0, 29.0)
    with pytest.raises(ShapeError):
        viewer.cube_ranges([0.0, 1.0], [0.0], [0.0])
    with pytest.raises(InputError):
        viewer.cube_ranges([math.nan], [0.0], [0.0])
    with pytest.raises(InputError):
        viewer.cube_ranges([0.0], [0.0], [0.0], min_half_width_m=0.0)


def test_glyph_count_frames_and_slider():
    a, b = _planar_loop(), _straight()
    fig = viewer.flight_viewer([("loop", a), ("line", b)], glyphs=7, frames=25)
    glyphs = _role(fig, "glyphs")
    assert [g.meta["count"] for g in glyphs] == [7, 7]
    strokes = len(viewer.GLYPH_VERTICES)
    for g in glyphs:  # one NaN/None break after every stroke of every glyph
        assert sum(v is None for v in g.x) == 7 * strokes
    assert len(fig.frames) == 25 and len(fig.layout.sliders[0].steps) == 25
    hl_idx = [i for i, tr in enumerate(fig.data) if tr.meta["role"] == "highlight"]
    assert all(tuple(f.traces) == tuple(hl_idx) for f in fig.frames)
    first, mid = fig.frames[0].data[0], fig.frames[12].data[0]  # the loop: half way round
    assert first.y != mid.y and first.z != mid.z  # the slider moves the glyph
    # formulation toggle and colour dropdown (time, speed, and load factor only when every track has it)
    labels = [[b.label for b in m.buttons] for m in fig.layout.updatemenus]
    assert ["all formulations", "loop", "line"] in labels
    assert ["colour: time", "colour: speed"] in labels


def test_colour_by_load_factor_when_present():
    fig = viewer.flight_viewer([("loop", _planar_loop())])
    labels = [b.label for m in fig.layout.updatemenus for b in m.buttons]
    assert "colour: load factor" in labels and "colour: speed" in labels
    assert not any(b.label == "all formulations" for m in fig.layout.updatemenus for b in m.buttons)


def test_glyph_follows_the_attitude():
    """Level, heading north: the nose points north and the fin up; inverted, the fin points down;
    climbing vertically, the nose points up (attitudes from the package's own rotation functions)."""
    size = 10.0
    pos = np.zeros((1, 3))
    fus = viewer.GLYPH_VERTICES[0]
    level = viewer.glyph_lines(pos, quat_from_euler(0.0, 0.0, 0.0)[None, :], size)
    nose = level[0]
    assert np.allclose(nose, [0.0, fus[0, 0] * size, 0.0])  # east, north, up
    fin = level[~np.isnan(level[:, 0])][-2]  # the fin's top vertex
    assert fin[2] > 0.0  # up when upright
    inverted = viewer.glyph_lines(pos, quat_from_euler(0.0, 0.0, np.pi)[None, :], size)
    assert inverted[~np.isnan(inverted[:, 0])][-2][2] < 0.0
    climbing = viewer.glyph_lines(pos, quat_from_euler(0.0, np.pi / 2, 0.0)[None, :], size)
    assert np.allclose(climbing[0], [0.0, 0.0, fus[0, 0] * size], atol=1e-12)  # nose straight up
    with pytest.raises(ShapeError):
        viewer.glyph_lines(pos, np.zeros((2, 4)), size)
    with pytest.raises(InputError):
        viewer.glyph_lines(pos, quat_from_euler(0.0, 0.0, 0.0)[None, :], -1.0)


def test_bad_input_is_refused():
    tr = _straight()
    with pytest.raises(InputError):
        viewer.flight_viewer([])
    with pytest.raises(InputError):
        viewer.flight_viewer([("a", tr)], glyphs=0)
    with pytest.raises(InputError):
        viewer.flight_viewer([("a", tr)], frames=1)
    with pytest.raises(InputError):
        viewer.flight_viewer([("a", tr), ("a", tr)])
    with pytest.raises(InputError):
        viewer.flight_viewer([("a", tr)], show="b")


def test_pages_share_one_plotlyjs(tmp_path):
    js = viewer.write_plotlyjs(tmp_path)
    (tmp_path / "a").mkdir()
    fig = viewer.flight_viewer([("q", _straight())])
    page = viewer.write_viewer_html(fig, tmp_path / "a" / "v.html", plotlyjs=js)
    text = page.read_text()
    assert re.search(r"<script[^>]*src=\"../plotly.min.js\"", text) and len(text) < 1_000_000
    assert list(tmp_path.rglob("plotly*.js")) == [js]
    with pytest.raises(InputError):
        viewer.write_viewer_html(fig, tmp_path / "b.html", plotlyjs=tmp_path / "missing.js")

"""Interactive 3-D flight viewer: the path, an aircraft glyph at its computed attitude, a time slider.

:func:`flight_viewer` takes one or more trajectories of the same maneuver (one per formulation, say)
and returns a :class:`plotly.graph_objects.Figure`:

* each path is a line coloured by time, speed or load factor (a dropdown switches the colouring);
* an aircraft glyph (fuselage, swept wings, horizontal tail and an upright fin, all lines) is drawn
  at regular time intervals in the attitude the trajectory computed: the vertices are defined in the
  trajectory's own axes (x forward, y right, z down; the wind axes of a
  :class:`~allattitude.flight.sim.trajectory.FlightTrajectory`, whose ``quat`` is C_wind←ref) and
  taken to the reference frame by :func:`allattitude.rotation.rotate_body_to_ref`;
* a slider (plotly frames) moves a highlighted glyph along every path at once; Play/Pause animate it;
* with several trajectories a second dropdown shows one formulation or all of them;
* the axes have one scale: :func:`cube_ranges` puts a cube around the paths and glyphs whose
  half-width never falls below ``min_half_width_m``, so a planar loop (east extent 0) or a straight line is
  drawn in a true-scale box rather than a degenerate one.

Plot axes are east (x), north (y), altitude (z) — NED x north, y east, h = −z.  Nothing here
computes flight: the viewer reads trajectories (objects with ``t_s, x_m, y_m, h_m, speed_mps,
heading_rad, flight_path_rad, bank_rad, quat`` and optionally ``extras["load_factor"]``).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError, ShapeError
from ..rotation import rotate_body_to_ref

__all__ = [
    "GLYPH_VERTICES",
    "MIN_HALF_WIDTH_M",
    "PLOTLY_JS_NAME",
    "cube_ranges",
    "flight_viewer",
    "glyph_lines",
    "write_plotlyjs",
    "write_viewer_html",
]

#: Smallest half-width of the viewer's cube [m]: a straight or short path is still drawn in a box.
MIN_HALF_WIDTH_M = 50.0

#: Name of the one shared copy of plotly.js a report folder holds.
PLOTLY_JS_NAME = "plotly.min.js"

#: The glyph as polylines in the trajectory's own axes (x forward, y right, z down), unit length
#: nose to tail; each stroke is drawn separately.  The fin points to −z (up when upright), so an
#: inverted aircraft is visibly inverted.
GLYPH_VERTICES: tuple[np.ndarray, ...] = (
    np.array([[0.5, 0.0, 0.0], [-0.5, 0.0, 0.0]]),                                    # fuselage
    np.array([[0.25, 0.0, 0.0], [-0.15, 0.45, 0.0], [-0.2, 0.45, 0.0], [-0.05, 0.0, 0.0],
              [-0.2, -0.45, 0.0], [-0.15, -0.45, 0.0], [0.25, 0.0, 0.0]]),             # swept wings
    np.array([[-0.4, 0.0, 0.0], [-0.5, 0.18, 0.0], [-0.5, -0.18, 0.0], [-0.4, 0.0, 0.0]]),  # tailplane
    np.array([[-0.32, 0.0, 0.0], [-0.5, 0.0, -0.2], [-0.5, 0.0, 0.0]]),                 # fin (up = −z)
)

_COLOUR_TITLES = {"time": "t (s)", "speed": "V (m/s)", "load factor": "n (g)"}


def cube_ranges(east: Any, north: Any, up: Any, *, min_half_width_m: float = MIN_HALF_WIDTH_M,
                margin: float = 0.08) -> tuple[tuple[float, float], tuple[float, float], tuple[float, float]]:
    """Equal-length axis ranges (a cube) around the centre of the points.

    Parameters
    ----------
    east, north, up : array_like
        Point coordinates [m] (any equal number of finite values; NaNs are ignored).
    min_half_width_m : float
        The cube's half-width is at least this [m], so a point, a straight line or a planar path
        never gives a zero-width axis.
    margin : float
        Fraction of the largest extent added on every side.

    Returns
    -------
    tuple of three (low, high) pairs
        Ranges of east, north and up, all of the same length ``2 * half_width``.

    Raises
    ------
    ShapeError
        If the three inputs do not have the same number of values.
    InputError
        If there is no finite point, or ``min_half_width_m`` is not a positive finite number.
    """
    pts = [np.ravel(np.asarray(a, dtype=float)) for a in (east, north, up)]
    if not (pts[0].size == pts[1].size == pts[2].size):
        raise ShapeError(f"cube_ranges: east, north, up have {pts[0].size}, {pts[1].size}, {pts[2].size} values")
    if not (np.isfinite(min_half_width_m) and min_half_width_m > 0.0):
        raise InputError(f"cube_ranges: min_half_width_m must be positive and finite, got {min_half_width_m!r}")
    ok = np.isfinite(pts[0]) & np.isfinite(pts[1]) & np.isfinite(pts[2])
    if not ok.any():
        raise InputError("cube_ranges: no finite point to frame")
    lo = np.array([p[ok].min() for p in pts])
    hi = np.array([p[ok].max() for p in pts])
    centre = 0.5 * (lo + hi)
    half = max(0.5 * float(np.max(hi - lo)) * (1.0 + 2.0 * margin), float(min_half_width_m))
    return tuple((float(c - half), float(c + half)) for c in centre)  # type: ignore[return-value]


def _enu(traj: Any) -> np.ndarray:
    """(N, 3) east, north, up of a trajectory."""
    return np.column_stack([np.asarray(traj.y_m, float), np.asarray(traj.x_m, float), np.asarray(traj.h_m, float)])


def glyph_lines(position_ned: Any, quat: Any, size_m: float) -> np.ndarray:
    """The aircraft glyph at every given position and attitude, as one polyline with NaN breaks.

    Parameters
    ----------
    position_ned : array_like, shape (K, 3)
        Positions (north, east, down) [m].
    quat : array_like, shape (K, 4)
        Attitudes, scalar first, reference → aircraft axes (x forward, y right, z down).
    size_m : float
        Glyph length nose to tail [m].

    Returns
    -------
    numpy.ndarray, shape (M, 3)
        Plot coordinates (east, north, up); consecutive glyph strokes are separated by a NaN row.

    Raises
    ------
    ShapeError
        If the shapes do not match.
    InputError
        If ``size_m`` is not positive and finite (or a quaternion is not a unit quaternion).
    """
    p = np.asarray(position_ned, dtype=float)
    q = np.asarray(quat, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or q.shape != (p.shape[0], 4):
        raise ShapeError(f"glyph_lines: need positions (K, 3) and quaternions (K, 4), got {p.shape} and {q.shape}")
    if not (np.isfinite(size_m) and size_m > 0.0):
        raise InputError(f"glyph_lines: size_m must be positive and finite, got {size_m!r}")
    strokes = []
    for stroke in GLYPH_VERTICES:
        v = np.broadcast_to(stroke * size_m, (p.shape[0], *stroke.shape))
        ref = rotate_body_to_ref(np.broadcast_to(q[:, None, :], (p.shape[0], stroke.shape[0], 4)), v)
        ned = ref + p[:, None, :]
        strokes.append(np.stack([ned[..., 1], ned[..., 0], -ned[..., 2]], axis=-1))  # (K, V, 3) east north up
    rows = []
    for k in range(p.shape[0]):
        for s in strokes:
            rows.append(s[k])
            rows.append(np.full((1, 3), np.nan))
    return np.concatenate(rows, axis=0) if rows else np.empty((0, 3))


def _pylist(a: np.ndarray) -> list[float | None]:
    """Array to a JSON-friendly list at 1 cm: NaN becomes ``None`` (a line break for plotly)."""
    return [None if not np.isfinite(v) else round(float(v), 2) for v in a]


def _f32(a: np.ndarray) -> np.ndarray:
    """Single precision for the page (plotly sends it as a compact typed array; 1e-7 relative is ample)."""
    return np.ascontiguousarray(a, dtype=np.float32)


@dataclass
class _Track:
    label: str
    traj: Any
    t: np.ndarray
    enu: np.ndarray
    ned: np.ndarray
    quat: np.ndarray
    colours: dict[str, np.ndarray]

    def index_at(self, t: float) -> int:
        return int(np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, self.t.size - 1))


def _track(label: str, traj: Any) -> _Track:
    t = np.asarray(traj.t_s, float)
    enu = _enu(traj)
    quat = np.asarray(traj.quat, float)
    if t.ndim != 1 or t.size < 1 or enu.shape != (t.size, 3) or quat.shape != (t.size, 4):
        raise ShapeError(f"flight_viewer: trajectory {label!r} needs t_s (N,), positions (N,) and quat (N, 4) of one length")
    colours = {"time": t, "speed": np.asarray(traj.speed_mps, float)}
    n = (getattr(traj, "extras", None) or {}).get("load_factor")
    if n is not None and np.asarray(n).shape == t.shape:
        colours["load factor"] = np.asarray(n, float)
    ned = np.column_stack([enu[:, 1], enu[:, 0], -enu[:, 2]])
    return _Track(label, traj, t, enu, ned, quat, colours)


def _camera(enu: np.ndarray) -> dict[str, Any]:
    """Look from beside the path's main horizontal direction (a loop or a straight line is seen
    side-on), turned 35° from square-on and 25° above the horizon."""
    xy = enu[:, :2] - enu[:, :2].mean(axis=0)
    main = np.array([0.0, 1.0])
    if xy.shape[0] > 1 and np.ptp(xy, axis=0).max() > 0:
        w, v = np.linalg.eigh(xy.T @ xy)
        main = v[:, int(np.argmax(w))]
    side = np.array([main[1], -main[0]])  # perpendicular, to the right of the main direction
    if side[0] < 0 or (side[0] == 0 and side[1] < 0):
        side = -side
    a = np.radians(35.0)
    d = side * np.cos(a) + main * np.sin(a)
    r, el = 2.4, np.radians(25.0)
    return {"eye": {"x": float(r * np.cos(el) * d[0]), "y": float(r * np.cos(el) * d[1]), "z": float(r * np.sin(el))},
            "up": {"x": 0.0, "y": 0.0, "z": 1.0}, "center": {"x": 0.0, "y": 0.0, "z": 0.0}}


def flight_viewer(trajectories: Mapping[str, Any] | Sequence[tuple[str, Any]], *, title: str = "",
                  glyphs: int = 12, frames: int = 60, max_points: int = 800,
                  min_half_width_m: float = MIN_HALF_WIDTH_M, show: str | None = None) -> Any:
    """Build the interactive 3-D view of one or more trajectories of one maneuver.

    Parameters
    ----------
    trajectories : mapping or sequence of (label, trajectory)
        The paths to show (e.g. one per formulation); labels name them in the legend and the toggle.
    title : str
        Figure title.
    glyphs : int
        Glyphs drawn along each path, at equal time intervals from its start to its end (≥ 1).
    frames : int
        Slider positions (≥ 2), equally spaced over the longest trajectory's time.
    max_points : int
        Path samples drawn at most per trajectory (evenly thinned; the glyphs and the slider use
        the full resolution).
    min_half_width_m : float
        Smallest half-width of the equal-scale cube [m] (see :func:`cube_ranges`).
    show : str, optional
        Label shown at first (default: all).

    Returns
    -------
    plotly.graph_objects.Figure
        Traces per trajectory, in order: the path (``meta.role == "path"``), the glyphs along it
        (``"glyphs"``, ``meta.count`` of them) and the slider's glyph (``"highlight"``).  The figure
        has one frame per slider step, each moving every highlight trace.

    Raises
    ------
    InputError
        No trajectory, an unknown ``show``, or out-of-range ``glyphs``/``frames``/``max_points``.
    ShapeError
        A trajectory whose arrays do not match.
    """
    import plotly.graph_objects as go

    items = list(trajectories.items()) if isinstance(trajectories, Mapping) else list(trajectories)
    if not items:
        raise InputError("flight_viewer: no trajectory to show")
    for name, value in (("glyphs", glyphs), ("frames", frames), ("max_points", max_points)):
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < (2 if name != "glyphs" else 1):
            raise InputError(f"flight_viewer: {name} must be an integer >= {2 if name != 'glyphs' else 1}, got {value!r}")
    labels = [str(lbl) for lbl, _ in items]
    if len(set(labels)) != len(labels):
        raise InputError(f"flight_viewer: labels must be unique, got {labels}")
    if show is not None and show not in labels:
        raise InputError(f"flight_viewer: show={show!r} is not one of {labels}")
    tracks = [_track(lbl, tr) for lbl, tr in items]
    allpts = np.concatenate([tk.enu for tk in tracks])
    # the glyphs are sized from the paths' cube; the final cube also holds every glyph (trail and slider)
    (e0, e1), _, _ = cube_ranges(allpts[:, 0], allpts[:, 1], allpts[:, 2], min_half_width_m=min_half_width_m)
    size = 0.1 * (e1 - e0)
    drawn = [allpts]
    colour_keys = [k for k in _COLOUR_TITLES if all(k in tk.colours for tk in tracks)]
    limits = {k: (float(np.nanmin(np.concatenate([tk.colours[k] for tk in tracks]))),
                  float(np.nanmax(np.concatenate([tk.colours[k] for tk in tracks])))) for k in colour_keys}
    thin = [np.unique(np.linspace(0, tk.t.size - 1, min(tk.t.size, max_points)).round().astype(int)) for tk in tracks]

    fig = go.Figure()
    palette = ["#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf", "#7f7f7f"]
    for i, (tk, idx) in enumerate(zip(tracks, thin)):
        traj = tk.traj
        chi, gam, mu = (np.degrees(np.asarray(getattr(traj, k), float))[idx]
                        for k in ("heading_rad", "flight_path_rad", "bank_rad"))
        custom = np.column_stack([tk.t[idx], tk.colours["speed"][idx], chi, gam, mu]).astype(np.float32)
        lo, hi = limits["time"]
        fig.add_trace(go.Scatter3d(
            x=_f32(tk.enu[idx, 0]), y=_f32(tk.enu[idx, 1]), z=_f32(tk.enu[idx, 2]), mode="lines", name=tk.label,
            legendgroup=tk.label, showlegend=False, customdata=custom,
            hovertemplate=(f"{tk.label}<br>t = %{{customdata[0]:.2f}} s<br>V = %{{customdata[1]:.1f}} m/s<br>"
                           "χ = %{customdata[2]:.1f}°, γ = %{customdata[3]:.1f}°, μ = %{customdata[4]:.1f}°"
                           "<extra></extra>"),
            meta={"role": "path", "track": tk.label},
            line=dict(color=_f32(tk.colours["time"][idx]), colorscale="Viridis", cmin=lo, cmax=hi, width=5,
                      colorbar=dict(title=dict(text=_COLOUR_TITLES["time"]), x=1.02, len=0.8))))
        gt = np.linspace(tk.t[0], tk.t[-1], glyphs)
        gi = np.array([tk.index_at(t) for t in gt])
        gl = glyph_lines(tk.ned[gi], tk.quat[gi], size)
        drawn.append(gl)
        fig.add_trace(go.Scatter3d(
            x=_pylist(gl[:, 0]), y=_pylist(gl[:, 1]), z=_pylist(gl[:, 2]), mode="lines", name=tk.label,
            legendgroup=tk.label, showlegend=True, hoverinfo="skip", connectgaps=False,
            line=dict(color=palette[i % len(palette)] if len(tracks) > 1 else "#444", width=3),
            meta={"role": "glyphs", "track": tk.label, "count": int(glyphs)}))
        hl = glyph_lines(tk.ned[:1], tk.quat[:1], 1.4 * size)
        fig.add_trace(go.Scatter3d(
            x=_pylist(hl[:, 0]), y=_pylist(hl[:, 1]), z=_pylist(hl[:, 2]), mode="lines", name=f"{tk.label}: now",
            legendgroup=tk.label, showlegend=False, hoverinfo="skip", connectgaps=False,
            line=dict(color="#e31a1c", width=7), meta={"role": "highlight", "track": tk.label}))

    t_end = max(float(tk.t[-1]) for tk in tracks)
    t0 = min(float(tk.t[0]) for tk in tracks)
    ft = np.linspace(t0, t_end, frames)
    hi_idx = [3 * i + 2 for i in range(len(tracks))]
    fig_frames = []
    for j, t in enumerate(ft):
        data = []
        for tk in tracks:
            k = tk.index_at(t)
            hl = glyph_lines(tk.ned[k:k + 1], tk.quat[k:k + 1], 1.4 * size)
            drawn.append(hl)
            data.append(go.Scatter3d(x=_pylist(hl[:, 0]), y=_pylist(hl[:, 1]), z=_pylist(hl[:, 2])))
        fig_frames.append(go.Frame(name=f"f{j}", data=data, traces=hi_idx))
    fig.frames = fig_frames
    anim = {"mode": "immediate", "frame": {"duration": 0, "redraw": True}, "transition": {"duration": 0}}
    # the steps' labels feed the "t = ..." read-out; the tick labels under the bar would overlap
    slider = dict(active=0, x=0.05, len=0.9, y=0.0, currentvalue=dict(prefix="t = ", suffix=" s", font=dict(color="#222", size=13)),
                  font=dict(color="rgba(0,0,0,0)"), minorticklen=0,
                  pad=dict(t=10), steps=[dict(method="animate", label=f"{t:.1f}", args=[[f"f{j}"], anim])
                                         for j, t in enumerate(ft)])

    n_tr = 3 * len(tracks)
    path_idx = [3 * i for i in range(len(tracks))]
    menus = [dict(type="buttons", direction="left", x=0.0, y=1.08, xanchor="left", showactive=False,
                  buttons=[dict(label="Play", method="animate",
                                args=[None, {**anim, "frame": {"duration": 80, "redraw": True}, "fromcurrent": True}]),
                           dict(label="Pause", method="animate", args=[[None], anim])]),
             dict(type="dropdown", x=0.22, y=1.08, xanchor="left", showactive=True, active=0,
                  buttons=[dict(label=f"colour: {k}", method="restyle",
                                args=[{"line.color": [_f32(tk.colours[k][idx]) for tk, idx in zip(tracks, thin)],
                                       "line.cmin": [limits[k][0]] * len(tracks), "line.cmax": [limits[k][1]] * len(tracks),
                                       "line.colorbar.title.text": [_COLOUR_TITLES[k]] * len(tracks)}, path_idx])
                           for k in colour_keys])]
    if len(tracks) > 1:
        def vis(keep: str | None) -> list[bool]:
            return [keep is None or tracks[i // 3].label == keep for i in range(n_tr)]

        buttons = [dict(label="all formulations", method="restyle", args=[{"visible": vis(None)}])]
        buttons += [dict(label=tk.label, method="restyle", args=[{"visible": vis(tk.label)}]) for tk in tracks]
        menus.append(dict(type="dropdown", x=0.5, y=1.08, xanchor="left", showactive=True,
                          active=0 if show is None else 1 + labels.index(show), buttons=buttons))
        if show is not None:
            for i, v in enumerate(vis(show)):
                fig.data[i].visible = v
    pts = np.concatenate(drawn)
    ranges = cube_ranges(pts[:, 0], pts[:, 1], pts[:, 2], min_half_width_m=min_half_width_m, margin=0.03)
    fig.update_layout(
        title=dict(text=title, y=0.98), margin=dict(l=0, r=0, t=70, b=40), height=680, uirevision="keep",
        legend=dict(x=0.0, y=0.95),
        scene=dict(xaxis=dict(title=dict(text="east (m)"), range=list(ranges[0]), nticks=5),
                   yaxis=dict(title=dict(text="north (m)"), range=list(ranges[1]), nticks=5),
                   zaxis=dict(title=dict(text="altitude (m)"), range=list(ranges[2]), nticks=5),
                   aspectmode="cube", camera=_camera(allpts), domain=dict(x=[0.0, 1.0], y=[0.1, 1.0])),
        updatemenus=menus, sliders=[slider])
    return fig


def write_plotlyjs(folder: str | Path) -> Path:
    """Write the one shared ``plotly.min.js`` into ``folder`` (once: an existing copy is kept).

    Returns
    -------
    Path
        The file, for :func:`write_viewer_html`'s ``plotlyjs``.
    """
    from plotly.offline import get_plotlyjs

    path = Path(folder) / PLOTLY_JS_NAME
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".part")
        tmp.write_text(get_plotlyjs(), encoding="utf-8")
        os.replace(tmp, path)
    return path


def write_viewer_html(fig: Any, path: str | Path, *, plotlyjs: str | Path = "directory") -> Path:
    """Write a viewer figure as a page that works offline.

    Parameters
    ----------
    fig : plotly.graph_objects.Figure
        From :func:`flight_viewer`.
    path : str or Path
        HTML file to write.
    plotlyjs : str or Path
        ``"directory"`` (``plotly.min.js`` written beside the page, once), or the path of a shared
        copy (from :func:`write_plotlyjs`); either way the page loads it by a relative ``<script src>``.

    Returns
    -------
    Path

    Raises
    ------
    InputError
        If the shared copy named by ``plotlyjs`` does not exist.
    """
    path = Path(path)
    js = write_plotlyjs(path.parent) if str(plotlyjs) == "directory" else Path(plotlyjs)
    if not js.is_file():
        raise InputError(f"write_viewer_html: {str(js)!r} does not exist (write it with write_plotlyjs)")
    include = Path(os.path.relpath(js.resolve(), path.parent.resolve())).as_posix()
    page = fig.to_html(include_plotlyjs=include, full_html=True, auto_play=False,
                       config={"responsive": True, "displaylogo": False})
    # no favicon request (a 404 is a console error in the browser)
    page = page.replace("<head>", "<head><link rel=\"icon\" href=\"data:,\">", 1)
    path.write_text(page, encoding="utf-8")
    return path

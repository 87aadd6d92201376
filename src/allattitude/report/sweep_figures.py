"""Figures of sweeps: the atlas's t_f and maneuver shape over its grid, dispersion histograms (files only)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from .flight_figures import _plt

__all__ = ["plot_atlas", "plot_atlas_lines", "plot_dispersions", "draw_atlas", "draw_dispersions"]


def _axes_of(table: Any) -> list[str]:
    meta = table.schema.metadata or {}
    info = json.loads(meta.get(b"allattitude.sweep", b"{}"))
    return list(info.get("axes", []))


def plot_atlas(table: Any, path: str | Path, *, x: str | None = None, y: str | None = None) -> Path:
    """Heat map of t_f over two grid axes, each cell labelled with its maneuver shape.

    Cells that are not "solved" are hatched grey and labelled with their status.  With one
    axis the map is one row; with more than two, the first two axes are used and the cell
    shows the case at the first value of the others.
    """
    plt = _plt()
    axes = _axes_of(table)
    x = x or axes[0]
    y = y or (axes[1] if len(axes) > 1 else None)
    rows = table.to_pylist()
    others = [a for a in axes if a not in (x, y)]
    if others:
        first = {a: min(r[a] for r in rows) for a in others}
        rows = [r for r in rows if all(r[a] == first[a] for a in others)]
    xs = sorted({r[x] for r in rows})
    ys = sorted({r[y] for r in rows}) if y else [0.0]
    tf = np.full((len(ys), len(xs)), np.nan)
    label = [["" for _ in xs] for _ in ys]
    shapes = sorted({r["shape"] for r in rows if r["status"] == "solved" and r["shape"]})
    for r in rows:
        i, j = (ys.index(r[y]) if y else 0), xs.index(r[x])
        if r["status"] == "solved":
            tf[i, j] = r["final_time_s"]
            label[i][j] = f"{r['final_time_s']:.2f} s\n{_short(r['shape'])}"
        else:
            label[i][j] = r["status"]
    fig, ax = plt.subplots(figsize=(1.3 * len(xs) + 3, 0.9 * len(ys) + 2.2))
    ax.set_facecolor("0.85")
    im = ax.imshow(np.ma.masked_invalid(tf), origin="lower", aspect="auto", cmap="viridis",
                   extent=(-0.5, len(xs) - 0.5, -0.5, len(ys) - 0.5))
    for i in range(len(ys)):
        for j in range(len(xs)):
            light = np.isfinite(tf[i, j]) and tf[i, j] < np.nanmean(tf)
            ax.text(j, i, label[i][j], ha="center", va="center", fontsize=7, color="white" if light else "black")
    ax.set_xticks(range(len(xs)), [f"{v:g}" for v in xs])
    ax.set_xlabel(x)
    if y:
        ax.set_yticks(range(len(ys)), [f"{v:g}" for v in ys])
        ax.set_ylabel(y)
    else:
        ax.set_yticks([])
    fig.colorbar(im, ax=ax, label="t_f (s)")
    n_ok = int(np.isfinite(tf).sum())
    ax.set_title(f"optimal t_f and maneuver shape ({n_ok}/{tf.size} solved; shapes: {', '.join(shapes) or '-'})",
                 fontsize=9)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


_SHORT = {"descending oblique turn": "desc. oblique", "climbing oblique turn": "climb. oblique",
          "Split-S-like": "Split-S", "Immelmann-like": "Immelmann", "level turn": "level", "oblique loop": "obl. loop"}


def _short(shape: str) -> str:
    return _SHORT.get(shape, shape)


def plot_atlas_lines(table: Any, path: str | Path) -> Path:
    """t_f against the first axis, one line per value of the second, markers by shape."""
    plt = _plt()
    axes = _axes_of(table)
    x = axes[0]
    y = axes[1] if len(axes) > 1 else None
    rows = [r for r in table.to_pylist() if r["status"] == "solved"]
    shapes = sorted({r["shape"] for r in rows})
    markers = dict(zip(shapes, "osD^v*"))
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for k, yv in enumerate(sorted({r[y] for r in rows}) if y else [None]):
        sel = sorted((r for r in rows if y is None or r[y] == yv), key=lambda r: r[x])
        ax.plot([r[x] for r in sel], [r["final_time_s"] for r in sel], "-", color=f"C{k}", lw=1,
                label=f"{y} = {yv:g}" if y else None)
        for r in sel:
            ax.plot(r[x], r["final_time_s"], markers[r["shape"]], color=f"C{k}", ms=6)
    for s, m in markers.items():
        ax.plot([], [], m, color="k", label=s)
    ax.set_xlabel(x)
    ax.set_ylabel("t_f (s)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def draw_atlas(table: Any, out_dir: str | Path) -> list[Path]:
    """Write ``atlas_tf_shape.png`` (heat map) and ``atlas_tf_lines.png`` into ``out_dir``."""
    out_dir = Path(out_dir)
    paths = [plot_atlas(table, out_dir / "atlas_tf_shape.png")]
    if any(r["status"] == "solved" for r in table.select(["status"]).to_pylist()):
        paths.append(plot_atlas_lines(table, out_dir / "atlas_tf_lines.png"))
    return paths


def plot_dispersions(table: Any, path: str | Path) -> Path:
    """Histograms of altitude loss, final altitude, speed and ground position scatter, with the
    1/50/99 % quantiles marked."""
    plt = _plt()
    status = np.asarray(table.column("status").to_pylist(), dtype=object)
    ok = ~np.isin(status, ["failed", "error"])

    def col(name: str) -> np.ndarray:
        return np.asarray(table.column(name).to_numpy(zero_copy_only=False), float)[ok]

    fig, axs = plt.subplots(2, 2, figsize=(10, 7))
    for ax, name, unit in ((axs[0, 0], "altitude_loss_m", "m"), (axs[0, 1], "final_h_m", "m"),
                           (axs[1, 0], "final_speed_mps", "m/s")):
        v = col(name)
        ax.hist(v, bins=min(50, max(5, v.size // 10)), color="C0", alpha=0.8)
        if v.size:
            for q, ls in zip(np.quantile(v, [0.01, 0.5, 0.99]), (":", "-", ":")):
                ax.axvline(q, color="C3", ls=ls, lw=1)
        ax.set_xlabel(f"{name} ({unit})")
        ax.set_ylabel("samples")
    ax = axs[1, 1]
    ax.plot(col("final_y_m"), col("final_x_m"), ".", ms=2, alpha=0.6)
    ax.set_xlabel("final y (m, east)")
    ax.set_ylabel("final x (m, north)")
    ax.set_aspect("equal", adjustable="datalim")
    fig.suptitle(f"dispersions: {int(ok.sum())} flown, {int((~ok).sum())} failed (lines: 1/50/99 %)")
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def draw_dispersions(table: Any, out_dir: str | Path) -> list[Path]:
    """Write ``dispersions.png`` into ``out_dir``."""
    return [plot_dispersions(table, Path(out_dir) / "dispersions.png")]

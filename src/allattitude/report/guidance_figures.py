"""Figures of a guided flight (:class:`~allattitude.guidance.GuidedFlight`): files only, nothing computed."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .flight_figures import _plt, plot_path_3d

__all__ = ["plot_planned_vs_flown", "plot_solve_times", "draw_guidance"]


def plot_planned_vs_flown(flight: Any, plans: dict[str, np.ndarray], path: str | Path) -> Path:
    """Altitude, speed, heading, flight path and bank: the guided flight, the open-loop flight, and about
    ten of the plans (thin; ``plans`` is :meth:`GuidedFlight.plan_columns`)."""
    plt = _plt()
    tr, ol = flight.trajectory, flight.open_loop
    flown = {"h_m": tr.h_m, "speed_mps": tr.speed_mps, "heading_deg": np.degrees(np.unwrap(tr.heading_rad)),
             "flight_path_deg": np.degrees(tr.flight_path_rad), "bank_deg": np.degrees(tr.bank_rad)}
    open_ = {"h_m": ol.h_m, "speed_mps": ol.speed_mps, "heading_deg": np.degrees(np.unwrap(ol.heading_rad)),
             "flight_path_deg": np.degrees(ol.flight_path_rad), "bank_deg": np.degrees(ol.bank_rad)}
    keys = list(flown)
    fig, axes = plt.subplots(len(keys), 1, figsize=(8, 1.8 * len(keys)), sharex=True)
    step = max(1, len(flight.plans) // 10)
    for j, i in enumerate(range(0, len(flight.plans), step)):
        rows = plans["plan"] == i
        pv = {"h_m": plans["h_m"][rows], "speed_mps": plans["speed_mps"][rows]}
        for k in ("heading", "flight_path", "bank"):
            if f"{k}_rad" in plans:
                a = plans[f"{k}_rad"][rows]
                pv[f"{k}_deg"] = np.degrees(np.unwrap(a) if k == "heading" else a)
        for ax, k in zip(axes, keys):
            if k in pv:
                ax.plot(plans["t_s"][rows], pv[k], "-", lw=0.6, color="0.6", label="plans" if j == 0 else None)
    for ax, k in zip(axes, keys):
        ax.plot(ol.t_s, open_[k], "--", lw=1.0, color="C3", label="open loop (nominal controls)")
        ax.plot(tr.t_s, flown[k], "-", lw=1.2, color="C0", label="guided (flown)")
        ax.set_ylabel(k)
    axes[0].legend(loc="best", fontsize=7)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(f"{flight.problem}: planned vs flown ({flight.mode}, {1 / flight.period_s:g} Hz)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def plot_solve_times(flight: Any, path: str | Path) -> Path:
    """Each cycle's computing time (wall) and the re-solve's CPU time against the period; cycles whose
    plan was not flown marked."""
    plt = _plt()
    t = np.array([c.t_s for c in flight.cycles])
    wall = np.array([c.cycle_s for c in flight.cycles])
    cpu = np.array([c.cpu_s for c in flight.cycles])
    unused = np.array([not c.used for c in flight.cycles], dtype=bool)
    fig, ax = plt.subplots(figsize=(8, 3.2))
    ax.plot(t, wall, ".-", ms=3, lw=0.6, color="C0", label="cycle wall time")
    ax.plot(t, cpu, ".", ms=3, color="C2", label="re-solve CPU time")
    if unused.any():
        ax.plot(t[unused], wall[unused], "x", color="C3", label="not flown (late or failed)")
    ax.axhline(flight.period_s, color="k", lw=0.8, ls="--", label=f"period {flight.period_s:g} s")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("s")
    ax.legend(loc="best", fontsize=7)
    ax.set_title(f"{flight.problem}: re-solve time per cycle (shared machine: wall times are noisy)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def draw_guidance(flight: Any, plans: dict[str, np.ndarray], out_dir: str | Path) -> list[Path]:
    """``planned_vs_flown.png``, ``solve_times.png`` and ``path3d.png`` (guided and open loop) in ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = [plot_planned_vs_flown(flight, plans, out / "planned_vs_flown.png")]
    if flight.cycles:
        paths.append(plot_solve_times(flight, out / "solve_times.png"))
    paths.append(plot_path_3d(flight.trajectory, out / "path3d.png", title=f"{flight.problem}: guided vs open loop",
                              others=[("open loop", flight.open_loop)]))
    return paths

"""Figures of an optimal-control solution: states, controls and the 3-D path (files only)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .flight_figures import _plt, plot_path_3d, plot_time_histories

__all__ = ["plot_controls", "draw_solution"]

#: Where the re-flown trajectory keeps each control (the bank formulations record their scheduled
#: bank as ``bank_command_rad``; ``bank_rad`` is the true bank, dummy-control flips included).
_FLOWN = {"bank_rad": "bank_command_rad"}

_LABELS = {"lift_coefficient": "C_L", "throttle": "throttle", "bank_rad": "μ bank (deg)",
           "roll_rate_rps": "p_w roll rate (deg/s)"}


def plot_controls(solution: Any, path: str | Path) -> Path:
    """Every control at the collocation points (dots) and as re-flown (line), plus the angle of
    attack of the re-simulation when it has one."""
    plt = _plt()
    names = list(solution.control_names)
    traj = solution.trajectory
    extra = traj is not None and "alpha_rad" in traj.extras
    fig, axes = plt.subplots(len(names) + extra, 1, figsize=(8, 1.9 * (len(names) + extra)), sharex=True)
    axes = np.atleast_1d(axes)
    for ax, name in zip(axes, names):
        deg = name in ("bank_rad", "roll_rate_rps")
        f = np.degrees if deg else (lambda v: v)
        ax.plot(solution.t_s, f(solution.controls[:, names.index(name)]), ".", ms=3, color="C3",
                label="collocation points")
        flown = traj.extras.get(_FLOWN.get(name, name)) if traj is not None else None
        if flown is not None:
            ax.plot(traj.t_s, f(np.asarray(flown, float)), "-", lw=0.8, color="C0", label="re-flown")
        ax.set_ylabel(_LABELS.get(name, name))
    if extra:
        axes[-1].plot(traj.t_s, np.degrees(traj.extras["alpha_rad"]), color="C2")
        axes[-1].set_ylabel("α (deg)")
    axes[0].legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(f"{solution.problem}: controls ({solution.formulation}, {solution.status})")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def draw_solution(solution: Any, out_dir: str | Path) -> list[Path]:
    """``states.png``, ``controls.png`` and ``path3d.png`` of a solution in ``out_dir`` (nothing for a
    solution without controls, e.g. one proved infeasible before any NLP)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if not solution.control_names or len(solution.t_s) == 0:
        return []
    paths = [plot_controls(solution, out / "controls.png")]
    if solution.trajectory is not None:
        title = f"{solution.problem} ({solution.formulation}): re-simulated, t_f = {solution.final_time_s:.2f} s"
        paths.append(plot_time_histories(solution.trajectory, out / "states.png", title=title))
        paths.append(plot_path_3d(solution.trajectory, out / "path3d.png", title=title))
    return paths

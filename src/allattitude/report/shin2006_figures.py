"""Figures of the 2006 study reproduced (matplotlib, Agg backend, PNG).

* Figs. 1–6 of the study: errors in pitch θ, yaw ψ and roll φ [rad] against time for the
  quaternion, dual Euler and direction-cosine methods, AB-2, h = 0.01 s (Figs. 1–3) and
  h = 0.05 s (Figs. 4–6).  DCM failure events (|a13| > 1) are marked on the time axis.
* The attitude error angle (what accuracy is judged by) for the three methods, AB-2 and
  RK-4 at both steps, on a log scale.
* The switch-over-angle study: dual Euler max attitude error against the threshold.

The functions take plain arrays and dicts from :mod:`allattitude.studies.shin2006`; they do
no computation beyond plotting.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["write_all", "plot_euler_errors", "plot_attitude_errors", "plot_switchover", "plot_dcm_orthogonalization"]

_LABEL = {"quaternion": "Quaternion (k = 10)", "dual_euler": "Dual Euler", "dcm": "Direction cosine"}
_STYLE = {"quaternion": dict(color="tab:blue", ls="-"), "dual_euler": dict(color="tab:green", ls="--"),
          "dcm": dict(color="tab:red", ls="-.")}
_ANGLE_NAME = {"pitch": r"pitch angle $\theta$", "yaw": r"yaw angle $\psi$", "roll": r"roll angle $\phi$"}


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _sid(method: str, integrator: str, step_s: float) -> str:
    return f"{method}/{integrator}/h={step_s:g}"


def plot_euler_errors(path: Path, angle: str, step_s: float, series: dict[str, dict[str, np.ndarray]],
                      runs: dict[str, dict[str, Any]], methods: Sequence[str], fig_no: int,
                      integrator: str = "ab2") -> Path:
    """One of the study's Figs. 1–6: error in ``angle`` [rad] vs time, three methods.

    Parameters
    ----------
    path : Path
        Output PNG.
    angle : {"pitch", "yaw", "roll"}
    step_s : float
        Step [s] of the runs shown.
    series : dict
        Per run id, arrays ``t`` [s] and the wrapped error of each angle [rad].
    runs : dict
        Per run id, the JSON record (for failure events).
    methods : sequence of str
    fig_no : int
        The study's figure number (for the title).
    """
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.0, 3.6), dpi=110)
    for m in methods:
        sid = _sid(m, integrator, step_s)
        s = series.get(sid)
        if s is None:
            continue
        ax.plot(s["t"], s[angle], label=_LABEL.get(m, m), lw=1.2, **_STYLE.get(m, {}))
        for f in runs.get(sid, {}).get("failures", []):
            if f.get("time_s") is not None:
                ax.axvline(f["time_s"], color=_STYLE.get(m, {}).get("color", "k"), lw=0.8, alpha=0.5)
                ax.annotate("asin fails", (f["time_s"], 0), xycoords=("data", "axes fraction"), fontsize=7,
                            color=_STYLE.get(m, {}).get("color", "k"), rotation=90, va="bottom")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"error in {angle} [rad]")
    ax.set_title(f"Fig. {fig_no}: numerical errors in {_ANGLE_NAME[angle]} (h = {step_s:g} s, "
                 f"{integrator.upper()[:2]}-{integrator[2:]})", fontsize=10)
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def plot_attitude_errors(path: Path, series: dict[str, dict[str, np.ndarray]], methods: Sequence[str],
                         integrators: Sequence[str], steps_s: Sequence[float]) -> Path:
    """Attitude error angle [rad] vs time, log scale, a panel per (integrator, step)."""
    plt = _plt()
    fig, axes = plt.subplots(len(integrators), len(steps_s), figsize=(10, 6.5), dpi=110, sharex=True, squeeze=False)
    for i, integ in enumerate(integrators):
        for j, h in enumerate(steps_s):
            ax = axes[i][j]
            for m in methods:
                s = series.get(_sid(m, integ, h))
                if s is None:
                    continue
                e = np.maximum(s["attitude"], 1e-17)
                ax.semilogy(s["t"], e, label=_LABEL.get(m, m), lw=1.1, **_STYLE.get(m, {}))
            ax.set_title(f"{integ.upper()}, h = {h:g} s", fontsize=9)
            ax.grid(alpha=0.3, which="both")
            if j == 0:
                ax.set_ylabel("attitude error angle [rad]")
            if i == len(integrators) - 1:
                ax.set_xlabel("time [s]")
    axes[0][0].legend(fontsize=8)
    fig.suptitle("Attitude error angle against the DOP853 reference (2006 study profile)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def plot_switchover(path: Path, rows: list[dict[str, Any]], integrators: Sequence[str], steps_s: Sequence[float]) -> Path:
    """Dual Euler max attitude error [rad] against the switch-over threshold [deg]."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.0, 4.0), dpi=110)
    for integ in integrators:
        for h in steps_s:
            sel = sorted((r for r in rows if r["integrator"] == integ and r["step_s"] == h), key=lambda r: r["threshold_deg"])
            x = [r["threshold_deg"] for r in sel if r["max_attitude_error_rad"] is not None]
            y = [r["max_attitude_error_rad"] for r in sel if r["max_attitude_error_rad"] is not None]
            if x:
                ax.semilogy(x, y, marker="o", ms=3, label=f"{integ.upper()}, h = {h:g} s")
    ax.axvline(45.0, color="k", lw=0.8, ls=":")
    ax.annotate("study's pi/4", (45.0, 0.02), xycoords=("data", "axes fraction"), fontsize=8)
    ax.set_xlabel("switch-over threshold |theta| [deg] (ordinary <-> reversed set)")
    ax.set_ylabel("max attitude error over 10 s [rad]")
    ax.set_title("Dual Euler: accuracy against the switch-over angle", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def plot_dcm_orthogonalization(path: Path, series: dict[str, dict[str, np.ndarray]], runs: list[dict[str, Any]],
                               step_s: float = 0.05, integrator: str = "ab2") -> Path | None:
    """Pitch error [rad] of the DCM method for every orthogonalization option (AB-2, h = 0.05 s).

    The study's Fig. 4 shows the DCM pitch failing near t = 6 s (θ ≈ −π/2); this figure shows
    which orthogonalization options reproduce the asin failure (marked) and which do not.
    """
    sel = [r for r in runs if r["method"] == "dcm" and r["integrator"] == integrator and r["step_s"] == step_s
           and r["group"] in ("study_matrix", "variant") and r["id"] in series]
    omitted = sorted({r["options"].get("orthogonalize", "?") for r in sel if r["status"] != "ok"})
    sel = [r for r in sel if r["status"] == "ok"]  # diverging options would swamp the scale
    if not sel:
        return None
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.5, 4.0), dpi=110)
    for r in sel:
        s = series[r["id"]]
        lab = r["options"].get("orthogonalize", "?") + (" (study set-up)" if r["group"] == "study_matrix" else "")
        if r["options"].get("startup") not in (None, "rk4"):
            lab += f", {r['options']['startup']} start-up"
        line, = ax.plot(s["t"], s["pitch"], lw=1.1, label=lab)
        for f in r["failures"]:
            if f.get("time_s") is not None and "a13" in f.get("reason", ""):
                ax.plot([f["time_s"]], [0.0], marker="v", ms=9, color=line.get_color())
                ax.annotate(f"|a13| > 1 ({lab})", (f["time_s"], 0.0), textcoords="offset points", xytext=(5, 8),
                            fontsize=7, color=line.get_color())
    ax.set_xlabel("time [s]")
    ax.set_ylabel("error in pitch [rad]")
    ax.set_title(f"Direction-cosine method, pitch error by orthogonalization (h = {step_s:g} s, {integrator.upper()})"
                 + ("\ndiverged, not shown: " + ", ".join(omitted) if omitted else ""), fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def write_all(out: Path, series: dict[str, dict[str, np.ndarray]], runs: list[dict[str, Any]],
              switch_rows: list[dict[str, Any]], methods: Sequence[str], steps_s: Sequence[float]) -> list[str]:
    """Write every figure of the study into ``out``; return the file names."""
    out = Path(out)
    by_id = {_sid(r["method"], r["integrator"], r["step_s"]): r for r in runs if r["group"] == "study_matrix"}
    ser = {_sid(r["method"], r["integrator"], r["step_s"]): series[r["id"]] for r in runs
           if r["group"] == "study_matrix" and r["id"] in series}
    names = []
    fig_no = 1
    for h in steps_s:
        for angle in ("pitch", "yaw", "roll"):
            name = f"fig{fig_no}_{angle}_h{h:g}.png"
            plot_euler_errors(out / name, angle, h, ser, by_id, methods, fig_no)
            names.append(name)
            fig_no += 1
    plot_attitude_errors(out / "attitude_error.png", ser, methods, ("ab2", "rk4"), steps_s)
    names.append("attitude_error.png")
    if plot_dcm_orthogonalization(out / "dcm_orthogonalization.png", series, runs) is not None:
        names.append("dcm_orthogonalization.png")
    if switch_rows:
        plot_switchover(out / "switchover.png", switch_rows, ("ab2", "rk4"), steps_s)
        names.append("switchover.png")
    return names


def draw_study(out: Path, result: dict[str, Any]) -> list[str]:
    """Draw the figures of a :func:`~allattitude.studies.shin2006.run_study` result into ``out`` and record
    their names in ``result["files"]["figures"]`` and ``out/shin2006.json``."""
    from ..studies.shin2006 import write_result

    d = result["figure_data"]
    names = write_all(Path(out), d["series"], d["runs"], d["switch_rows"], d["methods"], d["steps_s"])
    result["files"]["figures"] = names
    write_result(Path(out), result)
    return names

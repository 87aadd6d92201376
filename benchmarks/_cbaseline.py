"""Compile and run the in-run C baseline (``quat_rk4_baseline.c``) with ``gcc -O3``."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
SOURCE = HERE / "quat_rk4_baseline.c"
BUILD_DIR = HERE / "_build"  # gitignored
CFLAGS = ("-O3",)


def compiler_version(cc: str = "gcc") -> str:
    """Return the first line of ``cc --version`` (or ``"unavailable"``)."""
    if shutil.which(cc) is None:
        return "unavailable"
    out = subprocess.run([cc, "--version"], capture_output=True, text=True, check=False).stdout
    return out.splitlines()[0] if out else "unknown"


def build(cc: str = "gcc", out_dir: Path | None = None) -> Path:
    """Compile the baseline into ``out_dir`` (default ``benchmarks/_build``); return the executable.

    Raises
    ------
    RuntimeError
        If the compiler is missing or compilation fails (the message carries gcc's stderr).
    """
    if shutil.which(cc) is None:
        raise RuntimeError(f"C baseline: compiler {cc!r} not found on PATH")
    d = Path(out_dir) if out_dir is not None else BUILD_DIR
    d.mkdir(parents=True, exist_ok=True)
    exe = d / "quat_rk4_baseline"
    cmd = [cc, *CFLAGS, "-o", str(exe), str(SOURCE), "-lm"]
    p = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if p.returncode != 0:
        raise RuntimeError(f"C baseline: {' '.join(cmd)} failed:\n{p.stderr}")
    return exe


def run(exe: Path, nsteps: int, step_s: float, repeats: int) -> dict[str, Any]:
    """Run the compiled baseline; return its JSON result (ns/step min and median, final quaternion)."""
    p = subprocess.run([str(exe), str(int(nsteps)), repr(float(step_s)), str(int(repeats))],
                       capture_output=True, text=True, check=False)
    if p.returncode != 0:
        raise RuntimeError(f"C baseline run failed ({p.returncode}): {p.stderr}")
    res = json.loads(p.stdout)
    res["compile_command"] = f"gcc {' '.join(CFLAGS)} {SOURCE.name} -lm"
    return res

"""Plain Euler 3-2-1 kinematics (singular at θ = ±90°), for comparison.

State x = (ψ, θ, φ) = (yaw, pitch, roll) [rad], C = R_x(φ) R_y(θ) R_z(ψ).  The study's
eq. (7), written with the yaw rate first:

    ψ' = (Q sin φ + R cos φ) / cos θ
    θ' =  Q cos φ − R sin φ
    φ' =  P + ψ' sin θ

Checked: ω_body = R_x(φ)R_y(θ)(0, 0, ψ') + R_x(φ)(0, θ', 0) + (φ', 0, 0) solved for the rates.

Singularity handling (option ``singularity_margin_rad``, default 1° = 0.01745 rad): after
every completed step, if |θ| > π/2 − margin the run stops and a failure event
("euler321 singularity: |pitch| = … > 90° − margin") is recorded at that step's time; the
trajectory holds the samples up to and including that step (never NaN).  A start closer to
the singularity than the margin raises :class:`SingularityError`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["euler321_rate", "DEFAULT_MARGIN_RAD"]

DEFAULT_MARGIN_RAD = float(np.deg2rad(1.0))


def euler321_rate(psi: Any, theta: Any, phi: Any, p: Any, q: Any, r: Any) -> tuple:
    """(ψ', θ', φ') [rad/s] of the 3-2-1 set for body rates (p, q, r) [rad/s]."""
    sphi = np.sin(phi)
    cphi = np.cos(phi)
    psi_dot = (q * sphi + r * cphi) / np.cos(theta)
    return (psi_dot, q * cphi - r * sphi, p + psi_dot * np.sin(theta))

"""Lie-group (geometric) steppers for the unit quaternion, as data plus scalar formulas.

The attitude q (Hamilton, scalar first, reference→body) obeys q' = ½ q ⊗ (0, ω_body).
Every scheme here advances ``q_{n+1} = q_n ⊗ Exp(σ)`` with

    Exp(σ) = (cos(|σ|/2), sin(|σ|/2) σ/|σ|),

a unit quaternion, so |q| = 1 is kept by construction.  The compiled kernels add a
round-off guard q ← q (3 − |q|²)/2 after each product (a Newton step of 1/√|q|², moving q by
O(1e-16)); without it the product's rounding drifts |q| by ~1e-17 per step (measured
1.2e-12 after 10⁵ Buss-2 steps on the study's profile).
With R = C(q)ᵀ the body→reference rotation, R' = R [ω×] and R(q ⊗ Exp σ) = R_n exp([σ×]);
the rotation vector σ(τ) then obeys σ' = dexp⁻¹(σ, ω) with the right-trivialised

    dexp⁻¹(σ, ω) = ω + ½ σ×ω + (1/|σ|²)(1 − (|σ|/2) cot(|σ|/2)) σ×(σ×ω).

Expanding σ(h) for smooth ω gives σ = hω + h²/2 ω' + h³/12 ω×ω' + O(h³ω''), which fixes
the sign of every commutator term below.

Schemes (``LIE_SCHEMES``; nodes ``c`` are the fractions of the step where ω is sampled):

``buss1``   σ = h ω(t_n).  Order 1 (Buss's "exponential" / JSBSim's Buss-1).
``buss2``   σ = h (ω + (h/2) ω' + (h²/12) ω×ω') at t_n with ω' ≈ (ω(t_n+h) − ω(t_n))/h.
            Order 2.  NOTE: some sources print the last term as ω'×ω; that is the sign for
            reference-frame (spatial) rates.  For body rates the expansion above requires
            ω×ω' (checked by the one-step error test in tests/integrate).  The rate derivative
            is a forward difference so that any rate input (also plain callables) works;
            for linear ω(t) it is exact and the local error is then O(h⁴).
``rkmk4``   Runge–Kutta–Munthe-Kaas: classical RK4 on σ' = dexp⁻¹(σ, ω(t)), σ(0) = 0,
            then q ⊗ Exp(σ).  Order 4 (dropping dexp⁻¹ would give order 2).
``magnus4`` Fourth-order Magnus at the Gauss nodes t_n + (½ ∓ √3/6) h:
            σ = (h/2)(ω1 + ω2) + (√3/12) h² (ω1×ω2).  Order 4.
``local_linearization``
            Exact exponential of the 4×4 matrix ½hΩ(ω*) with the rate frozen at the step
            midpoint, ω* = ω(t_n + h/2): exp(½hΩ(ω*)) q_n = q_n ⊗ Exp(hω*).  That is the
            exponential midpoint rule, order 2.  (Freezing the rate at t_n instead — JSBSim's
            choice — is exactly ``buss1``, order 1.)
"""

from __future__ import annotations

from dataclasses import dataclass

from typing import Any

import numpy as np

__all__ = [
    "LieScheme",
    "LIE_SCHEMES",
    "quat_mul_s",
    "exp_quat_s",
    "dexpinv_s",
    "magnus4_sigma_s",
    "buss2_sigma_s",
    "GAUSS_C1",
    "GAUSS_C2",
]

GAUSS_C1 = 0.5 - np.sqrt(3.0) / 6.0
GAUSS_C2 = 0.5 + np.sqrt(3.0) / 6.0


@dataclass(frozen=True)
class LieScheme:
    """A geometric quaternion stepper: name, integer id for the kernel, rate nodes, order."""

    name: str
    kernel_id: int
    c: tuple[float, ...]
    order: int
    description: str


LIE_SCHEMES: dict[str, LieScheme] = {
    "buss1": LieScheme("buss1", 0, (0.0,), 1, "q ⊗ Exp(h ω(t_n))"),
    "buss2": LieScheme("buss2", 1, (0.0, 1.0), 2, "Buss 2nd order, forward-difference ω'"),
    "rkmk4": LieScheme("rkmk4", 2, (0.0, 0.5, 0.5, 1.0), 4, "RK4 on σ' = dexp⁻¹(σ, ω)"),
    "magnus4": LieScheme("magnus4", 3, (float(GAUSS_C1), float(GAUSS_C2)), 4, "Magnus, 2 Gauss nodes"),
    "local_linearization": LieScheme(
        "local_linearization", 4, (0.5,), 2, "exact exp of frozen-rate 4×4 matrix, midpoint rate"
    ),
}


def quat_mul_s(a0: Any, a1: Any, a2: Any, a3: Any, b0: Any, b1: Any, b2: Any, b3: Any) -> tuple:
    """Hamilton product a ⊗ b of scalar-first quaternions given as scalars (or arrays)."""
    return (
        a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
        a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
        a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1,
        a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0,
    )


def exp_quat_s(sx: float, sy: float, sz: float) -> tuple:
    """Exp(σ) = (cos(s/2), sin(s/2)/s · σ), s = |σ| [rad]; series below s = 1e-4.

    Scalar code (an ``if`` on the value; this is stepper code, not physics, see docs/flight-core.md),
    fast under numba and usable from Python.
    """
    s2 = sx * sx + sy * sy + sz * sz
    s = np.sqrt(s2)
    if s < 1e-4:
        f = 0.5 - s2 / 48.0  # sin(s/2)/s series; next term s⁴/3840 < 1e-19
    else:
        f = np.sin(0.5 * s) / s
    return (np.cos(0.5 * s), f * sx, f * sy, f * sz)


def dexpinv_s(sx: float, sy: float, sz: float, wx: float, wy: float, wz: float) -> tuple:
    """dexp⁻¹(σ, ω) for the right-trivialised exponential (see module docstring).

    Coefficient g(s) = (1 − (s/2)cot(s/2))/s², from x cot x = 1 − x²/3 − x⁴/45 − 2x⁶/945
    − x⁸/4725 − 2x¹⁰/93555 …: g = 1/12 + s²/720 + s⁴/30240 + s⁶/1209600 + s⁸/47900160 + …,
    used below s = 0.1 (first omitted term < 2.1e-16 absolute, relative 2.5e-15), which
    avoids two trigonometric calls per stage for usual step sizes.
    """
    s2 = sx * sx + sy * sy + sz * sz
    if s2 < 1e-2:
        g = 1.0 / 12.0 + s2 * (1.0 / 720.0 + s2 * (1.0 / 30240.0 + s2 / 1209600.0))
    else:
        half = 0.5 * np.sqrt(s2)
        g = (1.0 - half * np.cos(half) / np.sin(half)) / s2
    # c1 = σ×ω ; c2 = σ×(σ×ω)
    c1x = sy * wz - sz * wy
    c1y = sz * wx - sx * wz
    c1z = sx * wy - sy * wx
    c2x = sy * c1z - sz * c1y
    c2y = sz * c1x - sx * c1z
    c2z = sx * c1y - sy * c1x
    return (wx + 0.5 * c1x + g * c2x, wy + 0.5 * c1y + g * c2y, wz + 0.5 * c1z + g * c2z)


def magnus4_sigma_s(h: float, w1x: float, w1y: float, w1z: float, w2x: float, w2y: float, w2z: float) -> tuple:
    """σ = (h/2)(ω1+ω2) + (√3/12) h² ω1×ω2, ω1, ω2 at the Gauss nodes (c1 < c2)."""
    k = np.sqrt(3.0) / 12.0 * h * h
    return (
        0.5 * h * (w1x + w2x) + k * (w1y * w2z - w1z * w2y),
        0.5 * h * (w1y + w2y) + k * (w1z * w2x - w1x * w2z),
        0.5 * h * (w1z + w2z) + k * (w1x * w2y - w1y * w2x),
    )


def buss2_sigma_s(h: float, wx: float, wy: float, wz: float, w1x: float, w1y: float, w1z: float) -> tuple:
    """Buss 2nd order σ from ω(t_n) = w and ω(t_n + h) = w1 (forward-difference ω')."""
    dx = (w1x - wx) / h
    dy = (w1y - wy) / h
    dz = (w1z - wz) / h
    k = h * h / 12.0
    return (
        h * (wx + 0.5 * h * dx + k * (wy * dz - wz * dy)),
        h * (wy + 0.5 * h * dy + k * (wz * dx - wx * dz)),
        h * (wz + 0.5 * h * dz + k * (wx * dy - wy * dx)),
    )

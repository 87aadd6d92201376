"""Dual Euler method of the 2006 study: ordinary 3-2-1 set and reversed 3-1-2 set.

Ordinary state (ψ, θ, φ) with C = R_x(φ) R_y(θ) R_z(ψ), rates eq. (7) (see
:mod:`.euler321`); singular where cos θ = 0.

Reversed state (ψr, θr, φr) with C = R_y(θr) R_x(φr) R_z(ψr) (study eq. 6), rates eq. (8)

    ψr' = (−P sin θr + R cos θr) / cos φr
    θr' =  Q − ψr' sin φr
    φr' =  P cos θr + R sin θr

Checked by solving ω_body = R_y(θr)R_x(φr)(0,0,ψr') + R_y(θr)(φr',0,0) + (0,θr',0);
singular where cos φr = 0.  From the matrix, C13 = −sin θr cos φr, so sin θ = sin θr cos φr,
and C23 = sin φr: φr = ±π/2 needs θ = 0 (the study's "cos φr = 0 is equivalent to θ = 0").

Switching rule (decided after every completed step, never inside a step):

* in the ordinary set, if |θ| > ``switch_to_reversed_rad`` (default π/4) → reversed;
* in the reversed set, if |sin θ| = |sin θr cos φr| < sin(``switch_to_ordinary_rad``)
  (default π/4) → ordinary.

θ here is the principal pitch in [−π/2, π/2]; the study's four thresholds ±π/4, ±3π/4 refer
to a pitch continued through the vertical (a loop), and |θ_continued| ∈ (π/4, 3π/4) is
exactly |θ_principal| > π/4, so one threshold pair reproduces them.  Requiring
0 < to_ordinary ≤ to_reversed < π/2 gives hysteresis when they differ.

The switch converts exactly through the DCM elements of the current set (no integration
error is added: the attitude is continuous across it).  For Adams–Bashforth integrators the
derivative history belongs to the old set, so it is discarded and the method restarts
with its start-up rule.  The start set is chosen by the same rule from q0.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .euler321 import euler321_rate

__all__ = [
    "euler321_rate",
    "euler312r_rate",
    "ordinary_to_reversed",
    "reversed_to_ordinary",
    "DEFAULT_SWITCH_RAD",
]

DEFAULT_SWITCH_RAD = float(np.pi / 4)


def euler312r_rate(psi_r: Any, theta_r: Any, phi_r: Any, p: Any, q: Any, r: Any) -> tuple:
    """(ψr', θr', φr') [rad/s] of the reversed set, study eq. (8)."""
    st = np.sin(theta_r)
    ct = np.cos(theta_r)
    psi_dot = (-p * st + r * ct) / np.cos(phi_r)
    return (psi_dot, q - psi_dot * np.sin(phi_r), p * ct + r * st)


def ordinary_to_reversed(psi: Any, theta: Any, phi: Any) -> tuple:
    """Exact conversion (ψ, θ, φ) → (ψr, θr, φr) via C (φr = asin C23 ∈ [−π/2, π/2])."""
    sps, cps = np.sin(psi), np.cos(psi)
    sth, cth = np.sin(theta), np.cos(theta)
    sph, cph = np.sin(phi), np.cos(phi)
    c13 = -sth
    c21 = sph * sth * cps - cph * sps
    c22 = sph * sth * sps + cph * cps
    c23 = sph * cth
    c33 = cph * cth
    c23 = np.minimum(np.maximum(c23, -1.0), 1.0)  # round-off only: |c23| ≤ 1 for this C
    return (np.arctan2(-c21, c22), np.arctan2(-c13, c33), np.arcsin(c23))


def reversed_to_ordinary(psi_r: Any, theta_r: Any, phi_r: Any) -> tuple:
    """Exact conversion (ψr, θr, φr) → (ψ, θ, φ) via C (θ = asin(−C13) ∈ [−π/2, π/2])."""
    sps, cps = np.sin(psi_r), np.cos(psi_r)
    sth, cth = np.sin(theta_r), np.cos(theta_r)
    sph, cph = np.sin(phi_r), np.cos(phi_r)
    c11 = cth * cps - sth * sph * sps
    c12 = cth * sps + sth * sph * cps
    c13 = -sth * cph
    c23 = sph
    c33 = cth * cph
    m13 = np.minimum(np.maximum(-c13, -1.0), 1.0)
    return (np.arctan2(c12, c11), np.arcsin(m13), np.arctan2(c23, c33))

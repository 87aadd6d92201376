"""Quaternion method of the 2006 study: eq. (2) with the constraint term k·λ·q.

State x = (q0, q1, q2, q3), Hamilton, scalar first, reference→body.  Kinematics

    q' = ½ q ⊗ (0, P, Q, R) + k λ q,   λ = 1 − |q|²      (study eqs. 2–3)

Checked against the product: the vector part of q ⊗ (0, ω) is q0 ω + q_v × ω, which gives
the study's four printed lines exactly.  The constraint term drives the norm-error mode
δ = |q|² − 1 as δ' = −2k δ (to first order), so a fixed-step integrator damps it iff
−2kh lies in its real stability interval; see :func:`check_constraint_gain`.

Options (``propagate(..., method="quaternion", k=..., renormalize=...)``):

``k``            constraint gain [1/s], default 10 (the study's value); 0 disables the term.
``renormalize``  ``"none"`` (default, as in the study) or ``"every_step"`` (q ← q/|q| after
                 each completed step; the AB derivative history is kept).
``check_kh``     ``True`` (default): refuse k·h > 1 with :class:`StepSizeError` (the study's
                 bound kh ≤ 1, DESIGN's 0 < kh < 1 is the forward-Euler damping bound) and
                 warn (:class:`ConstraintStabilityWarning`) when 2kh is outside the chosen
                 integrator's real stability interval, i.e. the norm error is not damped.
"""

from __future__ import annotations

import warnings

from typing import Any

import numpy as np
from numba.extending import register_jitable

from ..errors import ConfigError, ConstraintStabilityWarning, StepSizeError
from ..integrate.tableaus import real_stability_limit

__all__ = ["quat_rate", "quat_kinematics", "ConstraintStabilityWarning", "check_constraint_gain", "RENORMALIZE"]

RENORMALIZE = {"none": 0, "every_step": 1}


@register_jitable  # callable from quat_rate inside the kernels; a plain function everywhere else
def quat_kinematics(q0: Any, q1: Any, q2: Any, q3: Any, p: Any, q: Any, r: Any) -> tuple:
    """q' = ½ q ⊗ (0, ω): the kinematics of eq. (2) without the constraint term.

    Parameters
    ----------
    q0, q1, q2, q3 : float or ndarray
        Quaternion components (scalar first).
    p, q, r : float or ndarray
        Body rates [rad/s] about body x, y, z.

    Returns
    -------
    tuple of 4
        dq/dt [1/s].
    """
    return (
        -0.5 * (q1 * p + q2 * q + q3 * r),
        0.5 * (q0 * p + q2 * r - q3 * q),
        0.5 * (q0 * q + q3 * p - q1 * r),
        0.5 * (q0 * r + q1 * q - q2 * p),
    )


def quat_rate(q0: Any, q1: Any, q2: Any, q3: Any, p: Any, q: Any, r: Any, k: Any) -> tuple:
    """Right-hand side of eq. (2): q' = ½ q ⊗ (0, ω) + k (1 − |q|²) q.

    The kinematic part is :func:`quat_kinematics` (one source: the kernels run it alone when
    k = 0, which adds (0·λ)·q = ±0 to each component, i.e. nothing, for a finite state).

    Parameters
    ----------
    q0, q1, q2, q3 : float or ndarray
        Quaternion components (scalar first).
    p, q, r : float or ndarray
        Body rates [rad/s] about body x, y, z.
    k : float
        Constraint gain [1/s].

    Returns
    -------
    tuple of 4
        dq/dt [1/s].
    """
    d0, d1, d2, d3 = quat_kinematics(q0, q1, q2, q3, p, q, r)
    lam = 1.0 - (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    kl = k * lam
    return (d0 + kl * q0, d1 + kl * q1, d2 + kl * q2, d3 + kl * q3)


_limit_cache: dict[str, float] = {}


def check_constraint_gain(k: float, step_s: float, integrator: str, *, check: bool = True) -> bool:
    """Validate the constraint gain ``k`` [1/s] for step ``step_s`` [s] and ``integrator``.

    Returns True if it warned (:func:`~allattitude.attitude.propagate.propagate` does not
    memoise such a call's checks, so the warning is given on every call).

    Raises
    ------
    ConfigError
        ``k`` negative or not finite.
    StepSizeError
        ``check`` and k·h > 1 (outside the study's stability bound kh ≤ 1).

    Warns
    -----
    ConstraintStabilityWarning
        ``check`` and 2kh ≥ the integrator's real stability length (e.g. AB2: kh ≥ 0.5),
        so the constraint error is not damped (it oscillates or grows).
    """
    if not np.isfinite(k) or k < 0:
        raise ConfigError(f"k: constraint gain must be finite and >= 0, got {k!r}")
    if not check or k == 0.0:
        return False
    kh = k * step_s
    if kh > 1.0:
        raise StepSizeError(
            f"k*step = {kh:g} > 1: outside the quaternion constraint stability bound kh <= 1 "
            f"(k={k:g} 1/s, step={step_s:g} s); reduce k or the step, or pass check_kh=False"
        )
    if integrator not in _limit_cache:
        _limit_cache[integrator] = real_stability_limit(integrator)
    lim = _limit_cache[integrator]
    if 2.0 * kh >= lim - 1e-3:  # lim is found on a 1e-4 grid; 2kh = lim is marginal: warn
        warnings.warn(
            f"k*step = {kh:g}: the norm-error mode (eigenvalue -2k) is not damped by {integrator} "
            f"(needs 2kh < {lim:.4g}, i.e. kh < {lim / 2:.4g})",
            ConstraintStabilityWarning,
            stacklevel=4,  # check_constraint_gain <- _parse_options <- propagate(_batch) <- caller
        )
        return True
    return False

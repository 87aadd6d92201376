"""Integrators as data: explicit Runge–Kutta Butcher tableaux and Adams–Bashforth rows.

Every fixed-step scheme of the package is described here by numbers only; the drivers
(:mod:`allattitude.integrate.driver` for NumPy/Python right-hand sides and the compiled
attitude kernels in :mod:`allattitude.attitude._kernels`) read these arrays and contain no
per-scheme code.

Schemes
-------
``euler``
    Forward Euler, order 1.
``rk2``
    The explicit **midpoint** rule (Runge's 2-stage method), order 2:
    ``k1 = f(t, x)``, ``k2 = f(t + h/2, x + h/2 k1)``, ``x+ = x + h k2``.
``heun``
    Heun's method (explicit trapezoid), order 2 — provided for comparison with JSBSim's
    "trapezoidal" integrator; not one of the study's names.
``rk4``
    The classical 4-stage Runge–Kutta method, order 4.
``ab2`` … ``ab5``
    Adams–Bashforth n-step methods, ``x+ = x + h Σ_j β_j f_{n-j}``, order n.
    Coefficients (docs/formulations.md, Integrators): AB2 (3, −1)/2, AB3 (23, −16, 5)/12,
    AB4 (55, −59, 37, −9)/24, AB5 (1901, −2774, 2616, −1274, 251)/720.
    Start-up rule: the first n−1 steps (and every restart, e.g. after a dual-Euler set
    switch) are taken with a one-step method named by ``startup`` (default ``"rk4"``;
    ``"euler"`` reproduces the cheapest classical start and lowers the global order to 2
    for every AB method because its O(h²) local error is committed a fixed number of times).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import numpy as np

from .._validate import choose
from ..errors import InputError

__all__ = [
    "ButcherTableau",
    "AdamsBashforth",
    "TABLEAUS",
    "ADAMS_BASHFORTH",
    "ADDITIVE_INTEGRATORS",
    "STARTUP_RULES",
    "get_tableau",
    "get_adams_bashforth",
    "rk_order_conditions",
    "ab_order_conditions",
    "real_stability_limit",
]


@dataclass(frozen=True)
class ButcherTableau:
    """An explicit Runge–Kutta method ``(A, b, c)``.

    Attributes
    ----------
    name : str
    A : ndarray, shape (s, s)
        Strictly lower-triangular stage matrix.
    b : ndarray, shape (s,)
        Weights.
    c : ndarray, shape (s,)
        Nodes (fractions of the step), ``c_i = Σ_j A_ij``.
    order : int
        Nominal order of the global error.
    description : str
    """

    name: str
    A: np.ndarray
    b: np.ndarray
    c: np.ndarray
    order: int
    description: str = ""

    @property
    def stages(self) -> int:
        return int(self.b.shape[0])


@dataclass(frozen=True)
class AdamsBashforth:
    """An explicit Adams–Bashforth method ``x+ = x + h Σ_j beta[j] f_{n-j}``.

    Attributes
    ----------
    name : str
    beta : ndarray, shape (m,)
        ``beta[0]`` multiplies the newest derivative ``f_n``.
    order : int
        Nominal global order (= m).
    """

    name: str
    beta: np.ndarray
    order: int
    description: str = field(default="")

    @property
    def steps(self) -> int:
        return int(self.beta.shape[0])


def _tab(name: str, A: list, b: list, order: int, description: str) -> ButcherTableau:
    A_ = np.array(A, dtype=np.float64)
    b_ = np.array(b, dtype=np.float64)
    c_ = A_.sum(axis=1)  # row-sum condition holds by construction; tested anyway
    for arr in (A_, b_, c_):
        arr.setflags(write=False)
    return ButcherTableau(name, A_, b_, c_, order, description)


TABLEAUS: dict[str, ButcherTableau] = {
    "euler": _tab("euler", [[0.0]], [1.0], 1, "forward Euler"),
    "rk2": _tab("rk2", [[0, 0], [0.5, 0]], [0, 1], 2, "explicit midpoint rule"),
    "heun": _tab("heun", [[0, 0], [1, 0]], [0.5, 0.5], 2, "Heun / explicit trapezoid"),
    "rk4": _tab(
        "rk4",
        [[0, 0, 0, 0], [0.5, 0, 0, 0], [0, 0.5, 0, 0], [0, 0, 1, 0]],
        [1 / 6, 1 / 3, 1 / 3, 1 / 6],
        4,
        "classical Runge–Kutta",
    ),
}


def _ab(name: str, num: list, den: float) -> AdamsBashforth:
    beta = np.array(num, dtype=np.float64) / den
    beta.setflags(write=False)
    return AdamsBashforth(name, beta, len(num), f"Adams–Bashforth {len(num)}-step")


ADAMS_BASHFORTH: dict[str, AdamsBashforth] = {
    "ab2": _ab("ab2", [3, -1], 2.0),
    "ab3": _ab("ab3", [23, -16, 5], 12.0),
    "ab4": _ab("ab4", [55, -59, 37, -9], 24.0),
    "ab5": _ab("ab5", [1901, -2774, 2616, -1274, 251], 720.0),
}

#: Names usable for every (additive) method, in a stable order.
ADDITIVE_INTEGRATORS: tuple[str, ...] = ("euler", "rk2", "heun", "rk4", "ab2", "ab3", "ab4", "ab5")

#: One-step methods allowed as Adams–Bashforth start-up rule.
STARTUP_RULES: tuple[str, ...] = ("rk4", "rk2", "heun", "euler")


def get_tableau(name: str) -> ButcherTableau:
    """Return the Butcher tableau called ``name`` (raises :class:`UnknownNameError`)."""
    choose("integrator", name, TABLEAUS, "Runge–Kutta tableau")
    return TABLEAUS[name]


def get_adams_bashforth(name: str) -> AdamsBashforth:
    """Return the Adams–Bashforth coefficient row called ``name``."""
    choose("integrator", name, ADAMS_BASHFORTH, "Adams–Bashforth method")
    return ADAMS_BASHFORTH[name]


def rk_order_conditions(tab: ButcherTableau, order: int) -> dict[str, float]:
    """Residuals of the Runge–Kutta order conditions up to ``order`` (≤ 4).

    Returns a mapping from a readable condition name to ``lhs - rhs``; all vanish for a
    method of at least that order.
    """
    A, b, c = tab.A, tab.b, tab.c
    res: dict[str, float] = {}
    if order >= 1:
        res["sum b = 1"] = float(b.sum() - 1.0)
    if order >= 2:
        res["b.c = 1/2"] = float(b @ c - 0.5)
    if order >= 3:
        res["b.c^2 = 1/3"] = float(b @ c**2 - 1 / 3)
        res["b.A.c = 1/6"] = float(b @ A @ c - 1 / 6)
    if order >= 4:
        res["b.c^3 = 1/4"] = float(b @ c**3 - 0.25)
        res["b.(c*A.c) = 1/8"] = float(b @ (c * (A @ c)) - 1 / 8)
        res["b.A.c^2 = 1/12"] = float(b @ A @ c**2 - 1 / 12)
        res["b.A.A.c = 1/24"] = float(b @ A @ A @ c - 1 / 24)
    if order > 4:
        raise InputError(f"order: order conditions are implemented up to 4, got {order}")
    return res


def ab_order_conditions(ab: AdamsBashforth, order: int) -> list[float]:
    """Residuals of the Adams–Bashforth order conditions ``q = 0 … order-1``.

    The method integrates polynomials of degree ``q`` exactly over one step:
    ``Σ_j β_j (−j)^q = ∫_0^1 s^q ds = 1/(q+1)``; ``q = 0`` is ``Σ β = 1``.
    """
    j = np.arange(ab.steps, dtype=np.float64)
    return [float(ab.beta @ (-j) ** q - 1.0 / (q + 1)) for q in range(order)]


def real_stability_limit(name: str) -> float:
    """Length L of the scheme's absolute-stability interval (−L, 0] on the real axis.

    Used to judge the quaternion constraint term k·λ·q, whose norm-error mode obeys
    δ' = −2k δ: it is damped by the integrator iff 2·k·h < L.  Values: Euler 2, RK2 2,
    RK4 2.785, AB2 1, AB3 6/11, AB4 3/10, AB5 90/551 (computed numerically for RK4/AB).
    """
    if name in TABLEAUS:
        tab = TABLEAUS[name]
        # stability polynomial R(z) = 1 + z b^T (I - zA)^{-1} 1 ; scan the negative axis
        zs = -np.linspace(1e-6, 10.0, 200001)
        s = tab.stages
        # explicit: (I - zA)^{-1} 1 is a polynomial; evaluate by forward substitution
        vals = np.empty_like(zs)
        for idx in range(0, zs.size, 20000):
            zz = zs[idx : idx + 20000]
            Y = np.ones((zz.size, s))
            for i in range(s):
                Y[:, i] = 1.0 + zz * (Y[:, :i] @ tab.A[i, :i]) if i else 1.0
            vals[idx : idx + 20000] = np.abs(1.0 + zz * (Y @ tab.b))
        bad = np.nonzero(vals > 1.0)[0]
        return float(-zs[bad[0]]) if bad.size else 10.0
    choose("integrator", name, list(TABLEAUS) + list(ADAMS_BASHFORTH), "integrator")
    beta = ADAMS_BASHFORTH[name].beta
    m = beta.size
    # boundary-locus on the real axis: largest L such that all roots of
    # rho(ζ) - z sigma(ζ) lie in the unit disc for z in (-L, 0)
    zs = -np.linspace(1e-6, 3.0, 30001)
    rho = np.zeros(m + 1)
    rho[0], rho[1] = 1.0, -1.0  # ζ^m - ζ^{m-1}
    for k, z in enumerate(zs):
        poly = rho.copy()
        poly[1:] -= z * beta
        if np.max(np.abs(np.roots(poly))) > 1.0 + 1e-9:
            return float(-zs[k])
    return 3.0


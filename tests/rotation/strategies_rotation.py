"""Shared hypothesis strategies and helpers for the rotation tests (not a test file)."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

HALF_PI = 0.5 * np.pi

angle = st.floats(-np.pi, np.pi, allow_nan=False, allow_infinity=False)

# Pitch anywhere, with extra weight at and within 1e-9 rad of ±90°.
near_vertical_pitch = st.builds(
    lambda sgn, d: sgn * (HALF_PI - d),
    st.sampled_from([-1.0, 1.0]),
    st.one_of(st.just(0.0), st.floats(0.0, 1e-9), st.floats(0.0, 1e-15)),
)
pitch = st.one_of(st.floats(-HALF_PI, HALF_PI), near_vertical_pitch)


@st.composite
def unit_quat(draw: st.DrawFn) -> np.ndarray:
    """Unit quaternions: random directions plus attitudes at/near pitch ±90° and θ = 0."""
    kind = draw(st.sampled_from(["random", "euler"]))
    if kind == "random":
        v = np.array(draw(st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4)))
        n = np.linalg.norm(v)
        if n < 1e-3:
            v, n = np.array([1.0, 0.0, 0.0, 0.0]), 1.0
        sign = draw(st.sampled_from([-1.0, 1.0]))
        return sign * v / n
    y, p, r = draw(angle), draw(pitch), draw(angle)
    c = [np.cos(0.5 * a) for a in (y, p, r)]
    s = [np.sin(0.5 * a) for a in (y, p, r)]
    q = np.array(
        [
            c[2] * c[1] * c[0] + s[2] * s[1] * s[0],
            s[2] * c[1] * c[0] - c[2] * s[1] * s[0],
            c[2] * s[1] * c[0] + s[2] * c[1] * s[0],
            c[2] * c[1] * s[0] - s[2] * s[1] * c[0],
        ]
    )
    return draw(st.sampled_from([-1.0, 1.0])) * q


vector = st.lists(st.floats(-1e3, 1e3), min_size=3, max_size=3).map(np.array)


def wrap(a):
    """Wrap to (-π, π]."""
    w = np.remainder(np.asarray(a) + np.pi, 2 * np.pi) - np.pi
    return np.where(w == -np.pi, np.pi, w)


def random_unit_quats(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)

"""Oracles for the fast path of the AQP method: the batched alpha step against scipy's NNLS."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.optimize import nnls

from baloco.methods.aqp import alpha_step, build, usable
from baloco.methods.nnls import batched_nnls, looped_nnls
from builders import builtin, examples

# Millimetre-scale coordinates: no subnormal numbers, whose squares vanish, yet plenty of exact ties.
coordinate = st.integers(-2000, 2000).map(lambda i: i / 1000)


def reference_residuals(generators: np.ndarray, demand: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """min ||G w - b|| over w >= 0 for each row, by scipy's Lawson-Hanson NNLS."""
    out = np.zeros(len(demand))
    for k in range(len(demand)):
        columns = np.flatnonzero(mask[k])
        out[k] = np.linalg.norm(demand[k]) if not columns.size else nnls(generators[k, columns].T, demand[k])[1]
    return out


def residuals_of(generators: np.ndarray, demand: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    return np.asarray(np.linalg.norm(demand - np.einsum("kn,knd->kd", alpha, generators), axis=1))


@st.composite
def nnls_batches(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Random batches of 3 x n NNLS problems, with masks, repeated and coplanar columns."""
    rows = draw(st.integers(1, 6))
    n = draw(st.integers(0, 9))
    generators = draw(arrays(np.float64, (rows, n, 3), elements=coordinate))
    if n >= 2 and draw(st.booleans()):
        generators[:, 1] = generators[:, 0] * draw(st.floats(0.1, 3.0))  # parallel columns
    if n >= 4 and draw(st.booleans()):
        generators[..., 2] = -0.6  # a foot on flat ground: all columns end in one plane
    demand = draw(arrays(np.float64, (rows, 3), elements=coordinate))
    if n and draw(st.booleans()):
        weights = draw(arrays(np.float64, (rows, n), elements=st.floats(0.0, 2.0)))
        demand = np.einsum("kn,knd->kd", weights, generators)  # inside the cone
    mask = draw(arrays(np.bool_, (rows, n)))
    return generators, demand, mask


@pytest.mark.slow
@settings(max_examples=examples(300))
@given(nnls_batches())
def test_batched_nnls_reaches_the_scipy_optimum(batch: tuple[np.ndarray, np.ndarray, np.ndarray]) -> None:
    """The batched solver's residual equals scipy NNLS's on every row, with w >= 0 and zero off the mask."""
    generators, demand, mask = batch
    alpha = batched_nnls(generators, demand, mask)
    assert alpha.shape == mask.shape
    assert np.all(alpha >= 0)
    assert np.all(alpha[~mask] == 0)
    expected = reference_residuals(generators, demand, mask)
    scale = 1.0 + np.linalg.norm(demand, axis=1) + np.abs(generators).sum(axis=(1, 2))
    np.testing.assert_allclose(residuals_of(generators, demand, alpha), expected, atol=1e-9 * scale.max())


def test_batched_nnls_matches_the_loop_on_the_built_in_scenarios() -> None:
    """On walk, walk-hand and jump at the straight-line first guess, both alpha steps reach the same residuals."""
    for name in ("walk", "walk-hand", "jump"):
        problem = build(builtin(name))
        com = np.linspace(problem.x0, problem.xf, problem.num_rows + 1)
        mask = usable(problem, com, 1e-4)
        demand = problem.mass * (problem.gravity[None, :] - problem.accelerations(com))
        generators = problem.points - com[: problem.num_rows, None, :]
        fast = alpha_step(problem, com, 1e-4)
        slow = looped_nnls(generators, demand, mask)
        np.testing.assert_allclose(
            residuals_of(generators, demand, fast), residuals_of(generators, demand, slow), atol=1e-9
        )


def test_rows_with_many_points_fall_back_to_the_loop() -> None:
    """Beyond the enumeration limit the batched solver still returns the NNLS optimum."""
    rng = np.random.default_rng(3)
    generators = rng.normal(size=(4, 14, 3))
    demand = rng.normal(size=(4, 3))
    mask = np.ones((4, 14), dtype=bool)
    alpha = batched_nnls(generators, demand, mask)
    np.testing.assert_allclose(
        residuals_of(generators, demand, alpha), reference_residuals(generators, demand, mask), atol=1e-9
    )

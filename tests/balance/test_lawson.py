"""The check's compiled NNLS (balance/lawson.py) and its many-row form, against scipy's NNLS and the KKT conditions."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray
from scipy.optimize import nnls

from baloco.balance import cone_residual, cone_residuals, lawson, usable_mask
from baloco.balance.lawson import solve_rows
from builders import examples


@st.composite
def nnls_cases(draw: st.DrawFn) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A 3 x m matrix (m up to 9, some columns repeated, collinear or in the plane of two others) and a target."""
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    m = draw(st.integers(0, 9))
    matrix = rng.normal(size=(3, m)) * draw(st.sampled_from([1e-3, 1.0, 30.0]))
    if m >= 2 and draw(st.booleans()):
        matrix[:, 1] = matrix[:, 0] * rng.uniform(0.1, 2.0)
    if m >= 3 and draw(st.booleans()):
        matrix[:, 2] = matrix[:, 0] + rng.uniform(0.1, 2.0) * matrix[:, m - 1]
    if m and draw(st.booleans()):
        target = matrix @ rng.uniform(0.0, 50.0, size=m)  # inside the cone
    else:
        target = rng.normal(size=3) * draw(st.sampled_from([1.0, 300.0]))
    return matrix, target


def _solve(matrix: NDArray[np.float64], target: NDArray[np.float64]) -> tuple[NDArray[np.float64], float]:
    usable = np.ones((1, matrix.shape[1]), dtype=bool)
    weights, residuals = solve_rows(-matrix.T[None], np.zeros((1, 3)), usable, target[None])  # 0 - (-g) = g
    return weights[0], float(residuals[0])


@settings(max_examples=examples(300), deadline=None)
@given(nnls_cases())
def test_compiled_nnls_distance_is_scipys(case: tuple[NDArray[np.float64], NDArray[np.float64]]) -> None:
    """The compiled NNLS finds the distance scipy's NNLS finds, to round-off of the target's size."""
    matrix, target = case
    _, distance = _solve(matrix, target)
    expected = nnls(matrix, target)[1] if matrix.shape[1] else float(np.linalg.norm(target))
    assert abs(distance - expected) <= 1e-10 * (1.0 + float(np.linalg.norm(target)))


@settings(max_examples=examples(300), deadline=None)
@given(nnls_cases())
def test_compiled_nnls_meets_the_kkt_conditions(case: tuple[NDArray[np.float64], NDArray[np.float64]]) -> None:
    """Its weights are non-negative, give the distance it reports, and no column can shorten the residual."""
    matrix, target = case
    weights, distance = _solve(matrix, target)
    residual = target - matrix @ weights
    scale = 1e-9 * (1.0 + float(np.linalg.norm(target))) * (1.0 + float(np.abs(matrix).max(initial=0.0)))
    assert np.all(weights >= 0.0)
    assert abs(float(np.linalg.norm(residual)) - distance) <= 1e-10 * (1.0 + float(np.linalg.norm(target)))
    gradient = matrix.T @ residual
    assert np.all(gradient <= scale)
    assert np.all(np.abs(gradient[weights > 0]) <= scale)


@settings(max_examples=examples(100), deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 12))
def test_many_rows_are_each_rows_nnls_on_its_usable_points(seed: int, rows: int) -> None:
    """cone_residuals of padded rows gives, row by row, scipy's NNLS distance over the row's usable points only."""
    rng = np.random.default_rng(seed)
    n = 6
    points = rng.normal(size=(rows, n, 3)) * 0.3
    normals = np.tile([0.0, 0.0, 1.0], (rows, n, 1))
    friction = rng.choice([0.5, 1.0, np.inf], size=(rows, n))
    com = rng.normal(size=(rows, 3)) * 0.2 + [0.0, 0.0, 0.8]
    demand = rng.normal(size=(rows, 3)) * 50.0 + [0.0, 0.0, 300.0]
    valid = rng.random((rows, n)) < 0.7
    usable = usable_mask(points, normals, friction, com) & valid
    residuals, alpha, _ = cone_residuals(points, normals, friction, com, demand, usable=usable)
    for i in range(rows):
        generators = (com[i] - points[i][usable[i]]).T
        expected = nnls(generators, -demand[i])[1] if usable[i].any() else float(np.linalg.norm(demand[i]))
        assert abs(residuals[i] - expected) <= 1e-10 * (1.0 + float(np.linalg.norm(demand[i])))
        assert np.all(alpha[i][~usable[i]] == 0.0) and np.all(alpha[i] >= 0.0)


@settings(max_examples=examples(50), deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_bounded_rows_among_many_are_the_one_row_answer(seed: int) -> None:
    """With force limits on some rows, cone_residuals gives each row what cone_residual gives it alone."""
    rng = np.random.default_rng(seed)
    rows, n = 5, 4
    points = rng.normal(size=(rows, n, 3)) * 0.2
    normals = np.tile([0.0, 0.0, 1.0], (rows, n, 1))
    friction = np.full((rows, n), 0.8)
    com = np.tile([0.0, 0.0, 0.8], (rows, 1)) + rng.normal(size=(rows, 3)) * 0.05
    demand = np.tile([0.0, 0.0, 300.0], (rows, 1)) + rng.normal(size=(rows, 3)) * 30.0
    limits = np.where(rng.random((rows, 1)) < 0.5, rng.uniform(20.0, 200.0, size=(rows, n)), np.inf)
    residuals, _, _ = cone_residuals(points, normals, friction, com, demand, limits)
    for i in range(rows):
        alone, _, _ = cone_residual(points[i], normals[i], friction[i], com[i], demand[i], limits[i])
        assert abs(residuals[i] - alone) <= 1e-9 * (1.0 + float(np.linalg.norm(demand[i])))


@settings(max_examples=examples(200), deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 9),
    rows=st.integers(1, 12),
    frictionless=st.booleans(),
)
def test_shared_rows_are_the_many_row_form_exactly(seed: int, n: int, rows: int, frictionless: bool) -> None:
    """Rows sharing their points, solved in one compiled call with their cone tests, give exactly (bit for bit)
    the residuals, multipliers and usable masks of :func:`cone_residuals` on the same points tiled."""
    from baloco.balance.lawson import solve_shared_rows

    rng = np.random.default_rng(seed)
    points = rng.normal(0.0, 0.3, (n, 3))
    normals = rng.normal(0.0, 1.0, (n, 3)) + np.array([0.0, 0.0, 2.0])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    friction = np.full(n, np.inf) if frictionless else rng.choice([0.3, 1.0, np.inf], n)
    com = rng.normal(0.0, 0.4, (rows, 3)) + np.array([0.0, 0.0, 0.7])
    demand = rng.normal(0.0, 100.0, (rows, 3)) + np.array([0.0, 0.0, -300.0])
    alpha, residuals, usable = solve_shared_rows(points, normals, friction, com, -demand)
    tile = (rows, n)
    expected = cone_residuals(
        np.broadcast_to(points, (*tile, 3)),
        np.broadcast_to(normals, (*tile, 3)),
        np.broadcast_to(friction, tile),
        com,
        demand,
    )
    assert np.array_equal(residuals, expected[0])
    assert np.array_equal(alpha, expected[1])
    assert np.array_equal(usable, expected[2])
    for i in range(rows):
        columns = np.flatnonzero(usable[i])
        scipy_distance = (
            nnls((com[i] - points[columns]).T, -demand[i])[1] if len(columns) else np.linalg.norm(demand[i])
        )
        assert abs(residuals[i] - scipy_distance) <= 1e-10 * (1.0 + float(np.linalg.norm(demand[i])))


def numpy_stop_errors(t: np.ndarray, x: np.ndarray, v: np.ndarray, a: np.ndarray) -> tuple[float, float]:
    """The consistency errors of a continuation as numpy computes them (the trapezoidal rule, the distance of each
    velocity change rate to the segment between its two accelerations, times dt)."""
    steps = np.diff(t)
    miss = x[1:] - (x[:-1] + (v[:-1] + v[1:]) * steps[:, None] / 2)
    rate = np.diff(v, axis=0) / steps[:, None]
    span = a[1:] - a[:-1]
    length = np.sum(span * span, axis=1)
    s = np.divide(np.sum((rate - a[:-1]) * span, axis=1), length, out=np.zeros(len(length)), where=length > 0)
    gap = rate - (a[:-1] + np.clip(s, 0.0, 1.0)[:, None] * span)
    return float(np.linalg.norm(miss, axis=1).max()), float((np.linalg.norm(gap, axis=1) * steps).max())


@settings(max_examples=examples(100))
@given(st.integers(2, 12), st.integers(0, 2**32 - 1), st.booleans())
def test_stop_errors_match_numpy(n: int, seed: int, constant: bool) -> None:
    """The compiled consistency tests of a continuation give numpy's errors (to round-off) and its largest |a|,
    and refuse times that do not increase."""
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.01, 0.05, n))
    x, v, a = rng.normal(size=(3, n, 3))
    if constant:
        a[:] = a[0]  # zero-length segments
    increasing, position, velocity, peak = lawson.consistency(t, x, v, a)
    expected = numpy_stop_errors(t, x, v, a)
    assert increasing and peak == np.max(np.abs(a))
    np.testing.assert_allclose([position, velocity], expected, rtol=1e-12, atol=1e-15)
    assert not lawson.consistency(t[::-1].copy(), x, v, a)[0]

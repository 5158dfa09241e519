"""The check's compiled first pass (usable points, the file's multipliers as a certificate) against numpy."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

from baloco.balance import certified
from baloco.balance.certified import certify, phases_used
from baloco.balance.criterion import inside_cones, multiplier_bounds, usable_mask
from builders import builtin


def reference(
    arrays: dict[str, NDArray[Any]], bounded: bool, tolerance: float
) -> tuple[NDArray[np.bool_], NDArray[np.float64], NDArray[np.float64]]:
    """The numpy form check_balance used before the pass was compiled."""
    points, com, alpha, certified = arrays["points"], arrays["com"], arrays["alpha"], arrays["certified"]
    usable = usable_mask(points, arrays["normals"], arrays["friction"], com, arrays["grasp"]) & arrays["valid"]
    if bounded:
        low, high = multiplier_bounds(points, com, arrays["force_limits"], arrays["grasp"])
        clipped = np.clip(alpha, low, high)
    else:
        clipped = np.clip(alpha, 0.0, np.inf)
    kept = np.where(usable & certified[:, None], clipped, 0.0)
    gap = np.linalg.norm(arrays["demand"] - np.einsum("rn,rnd->rd", kept, points - com[:, None, :]), axis=1)
    return usable, kept, np.where(certified & (gap <= tolerance), gap, np.inf)


@settings(deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 12), st.integers(1, 9), st.booleans())
def test_certify_is_numpys_bit_for_bit(seed: int, rows: int, width: int, bounded: bool) -> None:
    """On random rows (points around and above the CoM, unit normals, finite and infinite friction, grasps,
    padding, negative and huge multipliers, certified or not, force limits or none) the compiled pass gives
    numpy's usable mask, kept multipliers and residuals exactly."""
    rng = np.random.default_rng(seed)
    normals = rng.normal(size=(rows, width, 3)) + np.array([0.0, 0.0, 2.0])
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    friction = np.where(rng.random((rows, width)) < 0.2, np.inf, rng.uniform(0.1, 1.5, (rows, width)))
    arrays: dict[str, NDArray[Any]] = {
        "points": rng.normal(scale=0.3, size=(rows, width, 3)),
        "normals": normals,
        "friction": friction,
        "grasp": rng.random((rows, width)) < 0.15,
        "valid": rng.random((rows, width)) < 0.85,
        "com": rng.normal(scale=0.3, size=(rows, 3)) + np.array([0.0, 0.0, 0.8]),
        "demand": rng.normal(scale=300.0, size=(rows, 3)),
        "alpha": rng.normal(scale=200.0, size=(rows, width)),
        "certified": rng.random(rows) < 0.7,
        "force_limits": np.where(rng.random((rows, width)) < 0.5, np.inf, rng.uniform(10, 500, (rows, width))),
    }
    tolerance = float(rng.choice([0.0, 1.0, np.inf]))
    bounds = None
    if bounded:
        bounds = multiplier_bounds(arrays["points"], arrays["com"], arrays["force_limits"], arrays["grasp"])
    usable, kept, residuals = certify(
        arrays["points"],
        arrays["normals"],
        arrays["friction"],
        arrays["grasp"],
        arrays["valid"],
        arrays["com"],
        arrays["demand"],
        arrays["alpha"],
        bounds,
        arrays["certified"],
        tolerance,
    )
    expected = reference(arrays, bounded, tolerance)
    np.testing.assert_array_equal(usable, expected[0])
    assert kept.tobytes() == expected[1].tobytes()  # the signs of zeros too
    assert residuals.tobytes() == expected[2].tobytes()


@settings(deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 30), st.integers(0, 60), st.integers(1, 6))
def test_phases_used_is_the_numpy_cone_test(seed: int, samples: int, pairs: int, count: int) -> None:
    """On random (sample, point) pairs of random phases (finite and infinite friction, CoM on either side) the
    compiled test marks exactly the phases whose pairs numpy's inside_cones finds usable."""
    rng = np.random.default_rng(seed)
    com = rng.normal(scale=0.4, size=(samples, 3)) + np.array([0.0, 0.0, 0.5])
    sample = rng.integers(0, samples, pairs).astype(np.int64)
    phase = rng.integers(0, count, pairs).astype(np.int64)
    points = rng.normal(scale=0.3, size=(pairs, 3))
    normals = rng.normal(size=(pairs, 3)) + np.array([0.0, 0.0, 1.5])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    friction = np.where(rng.random(pairs) < 0.25, np.inf, rng.uniform(0.1, 1.5, pairs))
    bounded = np.isfinite(friction)
    cones = (normals, np.where(bounded, friction, 0.0), ~bounded)
    usable = inside_cones(com[sample] - points, *cones)
    expected = np.bincount(phase[usable], minlength=count) > 0
    np.testing.assert_array_equal(phases_used(com, sample, points, cones, phase, count), expected)


@pytest.mark.slow
def test_load_kernels_leaves_nothing_to_load_for_a_judged_plan() -> None:
    """After load_kernels, judging plans with and without force bounds (walk, stairs-grasp) and their contact
    warnings calls only the kernels' loaded specializations: no call loads or compiles one (the first period
    of a closed loop and the first default call count no loading)."""
    from baloco import solve

    certified.load_kernels()
    before = certified.loaded()
    for name in ("walk", "stairs-grasp"):
        solve(builtin(name), robot=False)
    assert certified.loaded() == before == (2, 1, 1, 1, 1, 1)


@settings(deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 40), st.booleans(), st.booleans())
def test_discretization_errors_are_numpys_bit_for_bit(seed: int, steps: int, jerk: bool, nan: bool) -> None:
    """On random rows at a random dt (a NaN somewhere or not) the compiled departures of the rows from their
    discretization are numpy's expressions of them exactly, the NaN kept."""
    rng = np.random.default_rng(seed)
    x, v = rng.normal(size=(steps + 1, 3)), rng.normal(size=(steps + 1, 3))
    a = rng.normal(size=(steps + jerk, 3))
    dt = float(rng.uniform(1e-3, 0.2))
    if nan:
        x[rng.integers(steps + 1), rng.integers(3)] = np.nan
    if jerk:
        head, change = a[:-1], (a[1:] - a[:-1]) / dt
        first = np.abs(x[:-1] + v[:-1] * dt + head * dt**2 / 2 + change * dt**3 / 6 - x[1:]).max()
        second = np.abs(v[:-1] + head * dt + change * dt**2 / 2 - v[1:]).max()
    else:
        first = np.abs(v[1:] - (x[1:] - x[:-1]) / dt).max()
        second = np.abs(a - (v[1:] - v[:-1]) / dt).max()
    got = certified.discretization_errors(x, v, a, dt, jerk)
    np.testing.assert_array_equal(got, [first, second])


def margins_reference(
    com: NDArray[np.float64], alpha: NDArray[np.float64], pairs: tuple[NDArray[Any], ...], load: float, rows: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The numpy form achieved_margins used before its pass was compiled (forces of the multipliers)."""
    row, columns, points, normal, position, along, across, half_along, half_across, cones = pairs
    x = com[row]
    force = np.einsum("pn,pnd->pd", alpha[row] * columns, x[:, None, :] - points)
    pushing = np.einsum("pd,pd->p", force, normal)
    loaded = pushing > load
    with np.errstate(divide="ignore", invalid="ignore"):
        height = np.einsum("pd,pd->p", x - position, normal)
        offset = x - force * (height / pushing)[:, None] - position
        first = np.abs(np.einsum("pd,pd->p", offset, along)) / half_along
        second = np.abs(np.einsum("pd,pd->p", offset, across)) / half_across
        inside = cones - np.arctan2(np.linalg.norm(force - pushing[:, None] * normal, axis=1), pushing)
    cop, angle = np.full(rows, np.nan), np.full(rows, np.nan)
    np.fmin.at(cop, row, np.where(loaded, 1.0 - np.maximum(first, second), np.nan))
    np.fmin.at(angle, row, np.where(loaded, inside, np.nan))
    return cop, angle


@settings(deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 12), st.integers(1, 9))
def test_pair_margins_are_numpys_bit_for_bit(seed: int, rows: int, width: int) -> None:
    """On random (row, support) pairs (random multipliers and columns, points, unit normals, rectangles and
    points, cones and none) the compiled margins are numpy's exactly, NaN where no pair of a row is loaded."""
    rng = np.random.default_rng(seed)
    count = int(rng.integers(1, 3 * rows + 1))
    row = np.sort(rng.integers(0, rows, count)).astype(np.int64)
    normal = rng.normal(size=(count, 3)) + np.array([0.0, 0.0, 2.0])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    halves = rng.uniform(0.01, 0.2, (2, count))
    halves[:, rng.random(count) < 0.3] = np.nan  # point contacts
    cones = np.where(rng.random(count) < 0.2, np.nan, np.arctan(rng.uniform(0.2, 1.5, count)))
    pairs = (
        row,
        (rng.random((count, width)) < 0.6).astype(float),
        rng.normal(size=(count, width, 3)) * 0.2,
        normal,
        rng.normal(size=(count, 3)) * 0.2,
        rng.normal(size=(count, 3)),
        rng.normal(size=(count, 3)),
        halves[0],
        halves[1],
        cones,
    )
    com = rng.normal(size=(rows, 3)) * 0.2 + np.array([0.0, 0.0, 0.8])
    alpha = rng.uniform(-20.0, 200.0, (rows, width))
    load = float(rng.uniform(0.0, 5.0))
    got = certified.margins_of_pairs(com, alpha, None, pairs, load, rows)
    expected = margins_reference(com, alpha, pairs, load, rows)
    np.testing.assert_array_equal(got[0], expected[0])
    np.testing.assert_array_equal(got[1], expected[1])


@settings(deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 12), st.integers(1, 9))
def test_laid_out_rows_are_numpys_bit_for_bit(seed: int, rows: int, width: int) -> None:
    """Random concatenated rows (random sizes, a NaN or not) laid out in the padded layout give numpy's padded
    points and multipliers and its largest distances from the expected points, exactly."""
    rng = np.random.default_rng(seed)
    sizes = rng.integers(0, width + 1, rows).astype(np.int64)
    valid = np.arange(width)[None, :] < sizes[:, None]
    flat_points, flat_alpha = rng.normal(size=(int(sizes.sum()), 3)), rng.normal(size=int(sizes.sum()))
    if len(flat_points) and rng.random() < 0.3:
        flat_points[rng.integers(len(flat_points)), rng.integers(3)] = np.nan
    expected = np.where(valid[..., None], rng.normal(size=(rows, width, 3)), 0.0)
    points, alpha = np.zeros((rows, width, 3)), np.zeros((rows, width))
    points[valid], alpha[valid] = flat_points, flat_alpha
    gap = points - expected
    offset = np.sqrt(np.einsum("rnd,rnd->rn", gap, gap).max(axis=1, initial=0.0))
    got = certified.laid_out(flat_points, flat_alpha, sizes, expected)
    for mine, theirs in zip(got, (points, alpha, offset), strict=True):
        np.testing.assert_array_equal(mine, theirs)


@settings(deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(0, 40))
def test_compiled_cone_test_is_the_numpy_one(seed: int, count: int) -> None:
    """inside_cones of flat rows (the compiled test) equals its numpy form (the same rows with a leading axis):
    random offsets, unit normals, finite and unbounded cones, a NaN offset or not."""
    rng = np.random.default_rng(seed)
    offsets, normals = rng.normal(size=(count, 3)), rng.normal(size=(count, 3)) + np.array([0.0, 0.0, 1.0])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12)
    unbounded = rng.random(count) < 0.2
    limits = np.where(unbounded, 0.0, rng.uniform(0.0, 2.0, count))
    if count and rng.random() < 0.3:
        offsets[rng.integers(count), rng.integers(3)] = np.nan
    flat = inside_cones(offsets, normals, limits, unbounded)
    stacked = inside_cones(offsets[None], normals[None], limits[None], unbounded[None])[0]
    np.testing.assert_array_equal(flat, stacked)

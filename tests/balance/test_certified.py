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
    assert certified.loaded() == before == (2, 1)

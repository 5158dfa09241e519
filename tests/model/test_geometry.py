"""The 2-D convex hull of the facet and certificate constructions against scipy's (Qhull)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

from baloco.model.geometry import convex_hull_ccw


@settings(max_examples=200, deadline=None)
@given(count=st.integers(3, 12), seed=st.integers(0, 10**6))
def test_the_hull_is_qhulls_counter_clockwise_from_any_vertex(count: int, seed: int) -> None:
    """Of points in general position (random normal), convex_hull_ccw gives Qhull's vertices in the same
    counter-clockwise cycle (Qhull lists a 2-D hull's vertices counter-clockwise), up to where it starts."""
    points = np.random.default_rng(seed).normal(size=(count, 2))
    hull = convex_hull_ccw(points)
    expected = [int(v) for v in ConvexHull(points).vertices]
    assert len(hull) == len(expected)
    start = expected.index(hull[0])
    assert hull == expected[start:] + expected[:start]


def test_points_on_an_edge_and_repeated_points_are_left_out() -> None:
    """A square with a point in the middle of each edge, a repeated corner and its centre: the 4 corners."""
    square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    points = np.array([*square, [0.5, 0.0], [1.0, 0.5], [0.5, 1.0], [0.0, 0.5], [1.0, 1.0], [0.5, 0.5]])
    hull = convex_hull_ccw(points)
    assert sorted(points[hull].tolist()) == sorted(square) and len(hull) == 4

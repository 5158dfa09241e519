"""The 2-D convex hull of the facet and certificate constructions against scipy's (Qhull); a rectangle's support."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

from baloco.model.contacts import Contact, Phase, Shape, make_support, shape_points
from baloco.model.geometry import convex_hull_ccw, rectangle_axes
from baloco.model.sampled import phase_supports
from builders import examples


@settings(max_examples=examples(200), deadline=None)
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


@settings(max_examples=examples(100), deadline=None)
@given(
    normal=st.tuples(*[st.floats(-1.0, 1.0)] * 3).filter(lambda n: np.linalg.norm(n) > 0.1),
    yaw=st.floats(-3.2, 3.2),
    size=st.tuples(st.floats(0.01, 0.5), st.floats(0.01, 0.5)),
)
def test_a_rectangles_support_is_its_shape_placed(
    normal: tuple[float, float, float], yaw: float, size: tuple[float, float]
) -> None:
    """A rectangle's support (make_support) has the corners shape_points gives at its position and the axes
    rectangle_axes gives, exactly (one computation of the axes serves both)."""
    unit = np.array(normal) / np.linalg.norm(normal)
    position = np.array([0.3, -0.2, 0.1])
    contact = Contact("foot", Shape("rectangle", size=size), unit, 0.7, (Phase(0.0, None, position, yaw=yaw),))
    support = make_support(contact, contact.phases[0])
    assert np.array_equal(support.points, contact.phases[0].position + shape_points(contact.shape, contact.normal, yaw))
    assert support.axes is not None and np.array_equal(support.axes, rectangle_axes(contact.normal, yaw))


@settings(max_examples=examples(100), deadline=None)
@given(
    phases=st.lists(
        st.tuples(
            st.sampled_from([(0.0, 0.0, 1.0), (0.0, 0.0, -1.0), (1.0, 0.0, 0.0), (0.3, -0.2, 0.9), (-0.0, 0.0, 1.0)]),
            st.sampled_from([0.0, -0.0, 0.5, -0.5, 3.1]),
            st.sampled_from([(0.2, 0.1), (0.1, 0.2), (0.2, 0.1000001)]),
        ),
        min_size=1,
        max_size=6,
    )
)
def test_shared_rectangle_frames_are_each_supports_own(
    phases: list[tuple[tuple[float, float, float], float, tuple[float, float]]],
) -> None:
    """The supports of a scenario's phases built with one shared memo of rectangle frames (phase_supports) are,
    bit for bit, those built one at a time, whatever the repeats and near-repeats of normal (signed zeros
    included), yaw and size among the phases."""
    contacts = tuple(
        Contact(f"c{k}", Shape("rectangle", size=size), normal, 0.7, (Phase(0.0, None, (0.1 * k, 0.0, 0.0), yaw=yaw),))
        for k, (normal, yaw, size) in enumerate(phases)
    )
    shared = phase_supports(contacts)
    alone = [make_support(contact, contact.phases[0]) for contact in contacts]
    for mine, theirs in zip(shared, alone, strict=True):
        assert mine.points.tobytes() == theirs.points.tobytes()
        assert mine.axes is not None and theirs.axes is not None and mine.axes.tobytes() == theirs.axes.tobytes()

"""Oracles for the triple-product facets of the balance cone."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.optimize import nnls

from baloco.methods.fppsca import FacetCache
from baloco.methods.fppsca import facets as facets_module
from baloco.methods.fppsca.facets import (
    Facets,
    coplanar_facets,
    facet_quadratic,
    hull_facets,
    paper_facets,
    paper_points,
)
from builders import builtin, examples

GRAVITY = np.array([0.0, 0.0, -9.81])
coord = st.floats(-1.0, 1.0, allow_nan=False)


def cone_distance(generators: np.ndarray, demand: np.ndarray) -> float:
    """Distance from ``demand`` to the cone of the rows of ``generators``, relative to |demand| (NNLS)."""
    _, residual = nnls(generators.T, demand)
    return float(residual / np.linalg.norm(demand))


def facet_margin(values: np.ndarray, normals: np.ndarray, demand: np.ndarray) -> float:
    """Smallest signed distance of ``demand`` to the facet planes, relative to |demand|."""
    return float((values / np.linalg.norm(normals, axis=1)).min() / np.linalg.norm(demand))


@pytest.mark.slow
@settings(max_examples=examples(150), deadline=None)
@given(
    points=arrays(np.float64, st.tuples(st.integers(3, 9), st.just(3)), elements=coord),
    com=arrays(np.float64, 3, elements=coord),
    demand=arrays(np.float64, 3, elements=coord),
)
def test_hull_facets_agree_with_nnls_membership(points: np.ndarray, com: np.ndarray, demand: np.ndarray) -> None:
    """At the CoM they are built for, the facets hold exactly when NNLS puts g - a in the cone of c_j - x."""
    com = com + np.array([0.0, 0.0, 1.5])  # above the points most of the time, not always
    assume(np.linalg.norm(demand) > 1e-3 and np.linalg.norm(points - com, axis=1).min() > 1e-3)
    facets = hull_facets(points, com, GRAVITY)
    assume(facets.kind in ("cone", "subset"))
    margin = facet_margin(facets.values(com, demand), facets.normals(com), demand)
    distance = cone_distance(points - com, demand)
    if margin > 1e-7:
        assert distance < 1e-7
    if facets.kind == "cone" and margin < -1e-6:
        assert distance > 1e-9


@settings(max_examples=examples(60), deadline=None)
@given(
    points=arrays(np.float64, st.tuples(st.integers(3, 8), st.just(2)), elements=coord),
    first=arrays(np.float64, 3, elements=coord),
    second=arrays(np.float64, 3, elements=coord),
    demand=arrays(np.float64, 3, elements=coord),
)
def test_coplanar_facets_hold_for_any_com_above_the_plane(
    points: np.ndarray, first: np.ndarray, second: np.ndarray, demand: np.ndarray
) -> None:
    """Facets of ground points built at one CoM are exact at any other CoM above the ground (NNLS)."""
    ground = np.column_stack([points, np.zeros(len(points))])
    com_a = first + np.array([0.0, 0.0, 1.2])
    com_b = second + np.array([0.0, 0.0, 1.2])
    assume(np.linalg.norm(demand) > 1e-3)
    facets = hull_facets(ground, com_a, GRAVITY)
    assume(facets.kind == "cone")
    assert_membership_agrees(facets, ground, com_b, demand)


def assert_membership_agrees(facets: Facets, points: np.ndarray, com: np.ndarray, demand: np.ndarray) -> None:
    """The facets' margin at ``com`` and the NNLS distance of ``demand`` to the cone of ``points - com`` agree:
    inside by more than 1e-7 means distance 0, outside by more than 1e-6 a positive distance."""
    margin = facet_margin(facets.values(com, demand), facets.normals(com), demand)
    distance = cone_distance(points - com, demand)
    if margin > 1e-7:
        assert distance < 1e-7
    if margin < -1e-6:
        assert distance > 1e-9


UP = np.array([0.0, 0.0, 1.0])


@settings(max_examples=examples(40), deadline=None)
@given(
    points=arrays(np.float64, st.tuples(st.integers(3, 8), st.just(2)), elements=coord),
    first=arrays(np.float64, 3, elements=coord),
    second=arrays(np.float64, 3, elements=coord),
    demand=arrays(np.float64, 3, elements=coord),
)
def test_shared_coplanar_facets_are_exact_at_any_com_on_their_side(
    points: np.ndarray, first: np.ndarray, second: np.ndarray, demand: np.ndarray
) -> None:
    """Facets kept for ground points, asked for at two CoMs above the ground, are one object and agree with
    NNLS membership at each CoM."""
    facets_module.SHARED.clear()
    ground = np.column_stack([points, np.zeros(len(points))])
    com_a = first + np.array([0.0, 0.0, 1.2])
    com_b = second + np.array([0.0, 0.0, 1.2])
    assume(np.linalg.norm(demand) > 1e-3)
    kept = coplanar_facets(ground, UP, com_a, GRAVITY, True)
    assume(any(found is kept for found in facets_module.SHARED.values()))  # a wedge or ray at com_a is not kept
    assert coplanar_facets(ground, UP, com_b, GRAVITY, True) is kept  # no second hull
    for com in (com_a, com_b):
        assert_membership_agrees(kept, ground, com, demand)


def test_shared_coplanar_facets_do_not_depend_on_the_first_com() -> None:
    """Two feet side by side (corners on one line): the facets kept are the same rows whichever CoM asks first."""
    left = np.array([[0.1, 0.2, 0.0], [-0.1, 0.2, 0.0], [-0.1, 0.05, 0.0], [0.1, 0.05, 0.0]])
    feet = np.vstack([left, left * np.array([1.0, -1.0, 1.0])])
    rows = []
    for com in (np.array([0.03, 0.01, 0.8]), np.array([-0.07, 0.09, 0.6])):
        facets_module.SHARED.clear()
        rows.append(coplanar_facets(feet, UP, com, GRAVITY, True))
    assert rows[0].vertices == rows[1].vertices
    np.testing.assert_array_equal(rows[0].offsets, rows[1].offsets)
    np.testing.assert_array_equal(rows[0].directions, rows[1].directions)


def test_shared_coplanar_facets_are_per_side_and_keep_no_wedge() -> None:
    """The other side of the plane gets its own facets (outward there); two points (a wedge) are built at the
    CoM asked for and never kept."""
    facets_module.SHARED.clear()
    square = np.array([[0.1, 0.1, 0.0], [-0.1, 0.1, 0.0], [-0.1, -0.1, 0.0], [0.1, -0.1, 0.0]])
    above = coplanar_facets(square, UP, np.array([0.0, 0.0, 1.0]), GRAVITY, True)
    below = coplanar_facets(square, UP, np.array([0.0, 0.0, -1.0]), GRAVITY, False)
    assert above is not below
    assert above.values(np.array([0.0, 0.0, 1.0]), -GRAVITY).min() < 0  # pulling up: outside from above
    assert below.values(np.array([0.0, 0.0, -1.0]), -GRAVITY).min() > 0  # the points are above this CoM
    com = np.array([0.05, 0.3, 0.9])
    wedge = coplanar_facets(square[:2], UP, com, GRAVITY, True)
    direct = hull_facets(square[:2], com, GRAVITY)
    assert wedge.kind == "wedge"
    np.testing.assert_array_equal(wedge.offsets, direct.offsets)
    np.testing.assert_array_equal(wedge.directions, direct.directions)
    assert len(facets_module.SHARED) == 2


def test_two_points_make_a_planar_wedge() -> None:
    """With two contact points g - a must lie between them in their plane (analytic case)."""
    points = np.array([[0.2, 0.0, 0.0], [-0.2, 0.0, 0.0]])
    com = np.array([0.0, 0.0, 1.0])
    facets = hull_facets(points, com, GRAVITY)
    assert facets.kind == "wedge"
    w = points - com
    inside = 0.3 * w[0] + 0.7 * w[1]
    assert facets.values(com, inside).min() >= -1e-12
    assert facets.values(com, inside + np.array([0.0, 0.05, 0.0])).min() < 0  # off the plane
    assert facets.values(com, 1.3 * w[0] - 0.3 * w[1]).min() < 0  # in the plane, outside the wedge


def test_one_point_makes_a_ray() -> None:
    """With one contact point g - a must point at it (analytic case)."""
    points = np.array([[0.1, 0.2, 0.0]])
    com = np.array([0.0, 0.0, 0.8])
    facets = hull_facets(points, com, GRAVITY)
    assert facets.kind == "ray"
    w = points[0] - com
    assert facets.values(com, 2.0 * w).min() >= -1e-12
    assert facets.values(com, -w).min() < 0
    assert facets.values(com, w + np.array([0.01, 0.0, 0.0])).min() < 0


def test_paper_single_support_is_the_corner_cone() -> None:
    """The paper's 4-corner facets of a single foot agree with NNLS membership over its corners."""
    scenario = builtin("fpp-walk")
    t = round(0.8 / scenario.dt)
    contacts = scenario.contact_sets[t]
    assert len(contacts.supports) == 1
    rng = np.random.default_rng(1)
    com = np.array([0.3, 0.0, 0.6])
    facets = paper_facets(contacts, com, GRAVITY)
    for _ in range(300):
        demand = GRAVITY + rng.uniform(-6, 6, 3)
        margin = facet_margin(facets.values(com, demand), facets.normals(com), demand)
        distance = cone_distance(contacts.points - com, demand)
        if margin > 1e-7:
            assert distance < 1e-7
        if margin < -1e-6:
            assert distance > 1e-9


def test_paper_double_support_is_a_subset_of_the_cone() -> None:
    """Inside the paper's toe/heel facets implies inside the 8-corner cone (NNLS); exact on the 4 points."""
    scenario = builtin("fpp-walk")
    contacts = scenario.contact_sets[round(1.5 / scenario.dt)]
    assert len(contacts.supports) == 2
    rng = np.random.default_rng(2)
    com = np.array([0.35, 0.02, 0.62])
    facets = paper_facets(contacts, com, GRAVITY)
    cycle = paper_points(contacts)
    inside_count = 0
    for _ in range(300):
        demand = GRAVITY + rng.uniform(-6, 6, 3)
        margin = facet_margin(facets.values(com, demand), facets.normals(com), demand)
        if margin > 1e-7:
            inside_count += 1
            assert cone_distance(contacts.points - com, demand) < 1e-7
            assert cone_distance(cycle - com, demand) < 1e-7
        if margin < -1e-6:
            assert cone_distance(cycle - com, demand) > 1e-9
    assert inside_count > 10


@settings(max_examples=examples(50), deadline=None)
@given(
    pair=arrays(np.float64, (2, 3), elements=coord),
    com=arrays(np.float64, 3, elements=coord),
    acc=arrays(np.float64, 3, elements=st.floats(-5, 5, allow_nan=False)),
)
def test_facet_quadratic_is_the_negated_triple_product(pair: np.ndarray, com: np.ndarray, acc: np.ndarray) -> None:
    """u' A u + q' u - b equals -((c_k - x) x (c_l - x)) . (g - a) with u = (x, a)."""
    e = np.cross(pair[0], pair[1])[None, :]
    d = (pair[1] - pair[0])[None, :]
    a, q, b = facet_quadratic(e, d, GRAVITY)
    u = np.concatenate([com, acc])
    value = u @ a[0] @ u + q[0] @ u - b[0]
    expected = -np.cross(pair[0] - com, pair[1] - com) @ (GRAVITY - acc)
    assert abs(value - expected) <= 1e-9 * (1.0 + abs(expected))
    np.testing.assert_allclose(a[0], a[0].T)


def _inside_hull(points: np.ndarray, hull: list[int]) -> bool:
    """Every point on the inner side of every hull edge, to 1e-8 of the extent squared (cross products)."""
    corners = points[hull]
    edges = np.roll(corners, -1, axis=0) - corners
    offsets = points[:, None, :] - corners[None, :, :]
    turns = edges[None, :, 0] * offsets[..., 1] - edges[None, :, 1] * offsets[..., 0]
    extent = float(np.ptp(points, axis=0).max())
    return bool((turns >= -1e-8 * extent**2).all())


@settings(max_examples=examples(200), deadline=None)
@given(
    base=arrays(np.float64, st.tuples(st.integers(3, 6), st.just(2)), elements=st.floats(-1.0, 1.0)),
    steps=st.lists(st.floats(0.0, 1.0), min_size=0, max_size=3),
    shear=st.floats(-1.0, 1.0),
)
def test_convex_hull_keeps_the_extremes_of_edges_with_points_on_them(
    base: np.ndarray, steps: list[float], shear: float
) -> None:
    """With duplicate points and points on an edge (then sheared, so that rounding reorders them), the
    hull still contains every point: no extreme is lost to a point of its edge."""
    from baloco.model.geometry import convex_hull_ccw

    a, b = base[0], base[1]
    extra = [a + t * (b - a) for t in steps] + [a.copy()]  # on the segment a-b, and a duplicate of a
    points = np.vstack([base, np.array(extra).reshape(-1, 2)]) @ np.array([[1.0, shear], [0.0, 1.0]])
    assume(float(np.ptp(points, axis=0).max()) > 1e-3)
    hull = convex_hull_ccw(points)
    assume(len(hull) >= 3)
    assert _inside_hull(points, hull)


def test_convex_hull_of_a_point_first_in_the_sort_by_rounding() -> None:
    """Three points on a line x = const where the middle one's x is one ulp smaller (projected generators of
    a foot's edge): the hull keeps the two ends, not the middle point (analytic case)."""
    from baloco.model.geometry import convex_hull_ccw

    x = -0.13990794509445206
    points = np.array(
        [
            [x, 0.5114652519031795],
            [0.6387346976073565, -0.20724607827556837],
            [np.nextafter(x, -1.0), 0.17219817841838192],
            [x, -0.23203867957321564],
            [x, -0.23203867957321564],
        ]
    )
    hull = convex_hull_ccw(points)
    assert 0 in hull and 1 in hull and (3 in hull or 4 in hull) and 2 not in hull
    assert _inside_hull(points, hull)


@settings(max_examples=examples(10), deadline=None)
@given(seed=st.integers(0, 10**6))
def test_facets_of_partly_used_contacts_asked_again_equal_a_fresh_cache_sample_by_sample(seed: int) -> None:
    """On fpp-walk with random points unused at some samples (at least one used) and random CoMs above the
    feet, a cache asked twice (the second time from its caches) gives, at every sample, facets with the rows
    of a fresh cache's ``at`` for that sample alone."""
    scenario = builtin("fpp-walk")
    rng = np.random.default_rng(seed)
    k = scenario.num_intervals
    com = np.column_stack([rng.uniform(0.0, 0.9, k + 1), rng.uniform(-0.1, 0.1, k + 1), rng.uniform(0.5, 0.9, k + 1)])
    used = []
    for contacts in scenario.planner_contact_sets:
        mask = rng.random(contacts.size) < 0.7
        if contacts.size and not mask.any():
            mask[rng.integers(contacts.size)] = True
        used.append(mask)
    cache = FacetCache(scenario)
    cache.facets(com, None, used)
    again = cache.facets(com, None, used)
    fresh = FacetCache(scenario)
    for i in range(1, k + 1):
        expected = fresh.at(i, com[i], None, used[i])
        assert again[i].structure == expected.structure
        np.testing.assert_array_equal(again[i].offsets, expected.offsets)
        np.testing.assert_array_equal(again[i].directions, expected.directions)

"""Per-sample contact sets: the phase rule on the built-ins and on random phase layouts."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from baloco.model import load_scenario, parse_scenario
from baloco.model.contacts import ContactSet
from baloco.model.stacked import stack
from builders import builtin, one_phase_scenario

LEFT, RIGHT, HAND = "left_foot", "right_foot", "right_hand"


def expected_walk_supports(i: int) -> set[str]:
    """Active contacts of ``walk`` at sample i, read off walk.yaml (left: [0, 0.6), [1.3, 3.2), [3.9, end];
    right: [0, 1.9), [2.6, end]) as sample ranges."""
    left = i in range(0, 6) or i in range(13, 32) or i >= 39
    right = i in range(0, 19) or i >= 26
    return {name for name, on in ((LEFT, left), (RIGHT, right)) if on}


def test_walk_support_sequence_matches_the_paper() -> None:
    """walk: double support at 0..0.5 s, right foot 0.6..1.2, double 1.3..1.8, left 1.9..2.5,
    double 2.6..3.1, right 3.2..3.8, double 3.9..4.5 (the Section 3.3 timings)."""
    scenario = load_scenario("walk")
    layout = [
        (0, 5, {LEFT, RIGHT}),
        (6, 12, {RIGHT}),
        (13, 18, {LEFT, RIGHT}),
        (19, 25, {LEFT}),
        (26, 31, {LEFT, RIGHT}),
        (32, 38, {RIGHT}),
        (39, 45, {LEFT, RIGHT}),
    ]
    assert len(scenario.contact_sets) == 46
    for first, last, names in layout:
        for i in range(first, last + 1):
            contacts = scenario.contact_sets[i]
            assert {s.name for s in contacts.supports} == names == expected_walk_supports(i), i
            assert contacts.size == 4 * len(names)


def test_walk_feet_are_where_the_steps_put_them() -> None:
    """walk: the left foot lands at x = 0.495, the right at x = 0.85, and feet sit 0.1 m either side of y = 0."""
    scenario = load_scenario("walk")

    def position(i: int, name: str) -> np.ndarray:
        return next(s.position for s in scenario.contact_sets[i].supports if s.name == name)

    np.testing.assert_allclose(position(0, LEFT), [0.14, 0.1, 0.0])
    np.testing.assert_allclose(position(0, RIGHT), [0.14, -0.1, 0.0])
    np.testing.assert_allclose(position(20, LEFT), [0.495, 0.1, 0.0])
    np.testing.assert_allclose(position(30, RIGHT), [0.85, -0.1, 0.0])
    np.testing.assert_allclose(position(45, LEFT), [0.85, 0.1, 0.0])


def test_walk_hand_adds_the_hand_during_step_2() -> None:
    """walk-hand: the feet follow walk, and the hand (one point on a wall, normal +y) is active
    exactly at 1.9..2.5 s, while the right foot swings."""
    scenario = load_scenario("walk-hand")
    for i, contacts in enumerate(scenario.contact_sets):
        names = {s.name for s in contacts.supports}
        hand = i in range(19, 26)
        assert names == expected_walk_supports(i) | ({HAND} if hand else set()), i
        if hand:
            assert contacts.size == 5
            k = contacts.names.index(HAND)
            np.testing.assert_allclose(contacts.normals[k], [0.0, 1.0, 0.0])
            assert contacts.points[k][2] == pytest.approx(0.6)


def test_jump_has_a_flight_phase_of_0_4_s() -> None:
    """jump: both feet until 0.5 s, right foot 0.6..1.9, flight 2.0..2.3, left foot 2.4..3.7, both 3.8..4.5."""
    scenario = load_scenario("jump")
    for i, contacts in enumerate(scenario.contact_sets):
        left = i in range(0, 6) or i >= 24
        right = i in range(0, 20) or i >= 38
        assert {s.name for s in contacts.supports} == {n for n, on in ((LEFT, left), (RIGHT, right)) if on}, i
        assert contacts.is_flight is (i in range(20, 24))
    flight = [
        round(float(t), 9)
        for t, c in zip(load_scenario("jump").times, scenario.contact_sets, strict=True)
        if c.is_flight
    ]
    assert flight == [2.0, 2.1, 2.2, 2.3]


def test_contact_set_stacks_its_supports() -> None:
    """points, normals, friction, names and support_index are the per-support data stacked in order."""
    contacts = load_scenario("walk-hand").contact_sets[20]
    assert [s.name for s in contacts.supports] == [LEFT, HAND]  # scenario order
    np.testing.assert_array_equal(contacts.points, np.vstack([s.points for s in contacts.supports]))
    assert contacts.names == (LEFT,) * 4 + (HAND,)
    np.testing.assert_array_equal(contacts.support_index, [0, 0, 0, 0, 1])
    np.testing.assert_array_equal(contacts.normals, [[0, 0, 1]] * 4 + [[0, 1, 0]])
    np.testing.assert_array_equal(contacts.friction, [0.8] * 5)


def test_flight_contact_set_is_empty() -> None:
    """A sample with no active contact has an empty set with (0, 3) arrays."""
    contacts = ContactSet.from_supports(())
    assert contacts.is_flight and contacts.size == 0
    assert contacts.points.shape == (0, 3) and contacts.normals.shape == (0, 3) and contacts.friction.shape == (0,)


@pytest.mark.parametrize(
    ("t", "names"),
    [
        (0.55, {LEFT, RIGHT}),
        (0.6, {RIGHT}),
        (0.6 - 2e-9, {LEFT, RIGHT}),
        (1.25, {RIGHT}),
        (1.3 - 5e-10, {LEFT, RIGHT}),
        (4.5, {LEFT, RIGHT}),
        (10.0, {LEFT, RIGHT}),
    ],
)
def test_contact_points_at_any_time_follow_the_phase_rule(t: float, names: set[str]) -> None:
    """contact_points_at(t) applies the rule between samples too, e.g. 0.55 s is still double support."""
    assert {s.name for s in load_scenario("walk").contact_points_at(t).supports} == names


# --- random phase layouts ------------------------------------------------------------------


@st.composite
def layouts(draw: st.DrawFn) -> tuple[dict[str, Any], list[list[tuple[int, int | None]]]]:
    """A scenario whose phase boundaries are whole multiples of dt / 2, with those boundaries in half-steps.

    Boundaries in half-steps make the oracle exact: a phase [h_s dt/2, h_e dt/2) is active at
    sample i iff h_s <= 2 i < h_e (an integer test, no floating point).
    """
    dt = draw(st.sampled_from([0.1, 0.05, 0.2, 0.01, 1.0 / 3.0]))
    k = draw(st.integers(1, 30))
    contacts = []
    boundaries: list[list[tuple[int, int | None]]] = []
    for ci in range(draw(st.integers(1, 4))):
        cuts = sorted(draw(st.sets(st.integers(0, 2 * k), min_size=1, max_size=8)))
        open_end = draw(st.booleans())
        if len(cuts) % 2 == 1 and not open_end:
            cuts = cuts[:-1] if len(cuts) > 1 else [*cuts, 2 * k + 1]
        pairs: list[tuple[int, int | None]] = []
        for j in range(0, len(cuts), 2):
            pairs.append((cuts[j], cuts[j + 1] if j + 1 < len(cuts) else None))
        pairs = [pair for pair in pairs if any(active(pair, i) for i in range(k + 1))] or [(0, None)]  # format rule
        kind = draw(st.sampled_from(["point", "rectangle", "points"]))
        shape: dict[str, Any] = {
            "point": {"point": True},
            "rectangle": {"rectangle": [0.2, 0.1]},
            "points": {"points": [[0.0, 0.0, 0.0], [0.1, 0.0, 0.05]]},
        }[kind]
        phases = []
        for pi, (hs, he) in enumerate(pairs):
            phase: dict[str, Any] = {"start": hs * dt / 2, "position": [float(ci), float(pi), 0.0]}
            if he is not None:
                phase["end"] = he * dt / 2
            phases.append(phase)
        if draw(st.booleans()):
            order = draw(st.permutations(range(len(phases))))
            phases = [phases[j] for j in order]
            pairs = [pairs[j] for j in order]
        contacts.append({"name": f"c{ci}", "shape": shape, "phases": phases})
        boundaries.append(pairs)
    data = {
        "robot": {"mass": 1.0},
        "timing": {"dt": dt, "duration": k * dt},
        "com": {"initial_position": [0.0, 0.0, 1.0], "max_acceleration": 10.0},
        "contacts": contacts,
    }
    return data, boundaries


def active(pair: tuple[int, int | None], i: int) -> bool:
    start, end = pair
    return start <= 2 * i and (end is None or 2 * i < end)


@pytest.mark.slow
@given(layouts())
def test_contact_sets_match_the_phase_rule_on_random_layouts(
    layout: tuple[dict[str, Any], list[list[tuple[int, int | None]]]],
) -> None:
    """For random non-overlapping phases, sample i holds exactly the phases with h_s <= 2i < h_e
    (open phases through t_K), in contact order, each at its own position."""
    data, boundaries = layout
    scenario = parse_scenario(data)
    k = scenario.num_intervals
    assert len(scenario.contact_sets) == k + 1
    for i, contacts in enumerate(scenario.contact_sets):
        expected = [(ci, pi) for ci, pairs in enumerate(boundaries) for pi, pair in enumerate(pairs) if active(pair, i)]
        expected.sort(key=lambda cp: cp[0])
        assert [s.name for s in contacts.supports] == [f"c{ci}" for ci, _ in expected]
        for support, (ci, pi) in zip(contacts.supports, expected, strict=True):
            listed = data["contacts"][ci]["phases"][pi]["position"]
            np.testing.assert_array_equal(support.position, listed)
        same_time = scenario.contact_points_at(float(scenario.times[i]))
        np.testing.assert_array_equal(same_time.points, contacts.points)


@given(
    start=st.floats(0.0, 5.0),
    length=st.one_of(st.none(), st.floats(1e-3, 5.0)),
    t=st.floats(-1.0, 11.0),
)
def test_phase_activity_matches_a_direct_recomputation(start: float, length: float | None, t: float) -> None:
    """contact_points_at(t) is non-empty iff start - 1e-9 <= t < end - 1e-9 (no end: t >= start - 1e-9)."""
    end = None if length is None else start + length
    scenario = one_phase_scenario(start, end, dt=2.5e-4, duration=5.0)
    expected = start - 1e-9 <= t and (end is None or t < end - 1e-9)
    assert (not scenario.contact_points_at(t).is_flight) is expected


@given(
    start=st.floats(0.0, 5.0),
    length=st.one_of(st.none(), st.floats(1e-3, 8.0)),
    t=st.floats(0.0, 12.0),
)
def test_continued_contacts_hold_the_last_sample(start: float, length: float | None, t: float) -> None:
    """continued_contact_points_at(t) is the phase rule at min(t, t_K): before t_K the raw rule, after it the
    contacts of the last sample, whether the phase ends before, at or after t_K."""
    end = None if length is None else start + length
    scenario = one_phase_scenario(start, end, dt=2.5e-4, duration=5.0)
    held = min(t, 5.0)
    expected = start - 1e-9 <= held and (end is None or held < end - 1e-9)
    assert (not scenario.continued_contact_points_at(t).is_flight) is expected


@pytest.mark.parametrize("name", ["walk", "stairs-grasp", "jump", "walk-hand"])
def test_stacked_rows_are_each_samples_contact_set_padded(name: str) -> None:
    """Row i of the stacked contacts holds sample i's points, normals, friction, force limits and grasps, then
    padding (zero points, +z normals, no friction or force limit, not valid), as a per-sample copy builds it."""
    sets = load_scenario(name).contact_sets
    stacked = stack(sets)
    width = max(1, *(s.size for s in sets))
    assert stacked.points.shape == (len(sets), width, 3)
    for i, contacts in enumerate(sets):
        m = contacts.size
        assert stacked.sizes[i] == m
        np.testing.assert_array_equal(stacked.points[i, :m], contacts.points)
        np.testing.assert_array_equal(stacked.normals[i, :m], contacts.normals)
        np.testing.assert_array_equal(stacked.friction[i, :m], contacts.friction)
        np.testing.assert_array_equal(stacked.force_limits[i, :m], contacts.force_limits)
        np.testing.assert_array_equal(stacked.grasp[i, :m], contacts.grasp)
        assert stacked.valid[i].tolist() == [True] * m + [False] * (width - m)
        np.testing.assert_array_equal(stacked.points[i, m:], 0.0)
        np.testing.assert_array_equal(stacked.normals[i, m:], np.tile([0.0, 0.0, 1.0], (width - m, 1)))
        assert np.all(np.isinf(stacked.friction[i, m:])) and np.all(np.isinf(stacked.force_limits[i, m:]))
        assert not stacked.grasp[i, m:].any()
    assert stacked.has_force_bounds == any(c.has_force_bounds for c in sets)
    head = stacked.head(len(sets) // 2)
    assert head.has_force_bounds == any(c.has_force_bounds for c in sets[: len(sets) // 2])


@pytest.mark.parametrize("name", ["walk", "fpp-walk-hand", "stairs-grasp", "jump", "walk-footholds", "stairs-talos"])
def test_each_samples_set_is_the_phase_rule_at_its_time_bit_for_bit(name: str) -> None:
    """On built-in scenarios of every shape kind (rectangles, points, a grasp, a flight, regions), sample i's
    contact set (built once per scenario from the phases' supports, the rectangles' frames shared) is the set the
    phase rule gives at t_i support by support (names, kinds, positions, normals, friction, points, axes, sizes,
    limits), bit for bit."""
    fields = ("points", "normals", "friction", "support_index", "force_limits", "grasp")
    scenario = builtin(name)
    for t, contacts in zip(scenario.times, scenario.contact_sets, strict=True):
        direct = scenario.contact_points_at(float(t))
        assert contacts.names == direct.names
        for key in fields:
            assert getattr(contacts, key).tobytes() == getattr(direct, key).tobytes(), (name, t, key)
        for mine, theirs in zip(contacts.supports, direct.supports, strict=True):
            assert (mine.name, mine.kind, mine.size, mine.friction) == (
                theirs.name,
                theirs.kind,
                theirs.size,
                theirs.friction,
            )
            assert (mine.reach, mine.max_force, mine.grasp) == (theirs.reach, theirs.max_force, theirs.grasp)
            for key in ("position", "normal", "points", "axes"):
                assert np.asarray(getattr(mine, key)).tobytes() == np.asarray(getattr(theirs, key)).tobytes()

"""Contacts against the terrain: every phase rests on a box face or a rail, supported, not inside a solid."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from baloco.exceptions import ScenarioError
from baloco.model import Box, Scenario, load_scenario, parse_scenario
from baloco.model.footing import TOLERANCE
from builders import foot, phase_data, point_contact, scenario_data

FOOT = (0.2, 0.1)  # [m] length, width of the test sole
FLOOR = {"box": {"center": [0.0, 0.0, -0.05], "size": [2.0, 2.0, 0.1]}}  # top face z = 0, x and y in [-1, 1]
STEP = {"box": {"center": [0.5, 0.0, 0.1], "size": [0.4, 1.0, 0.2]}}  # top face z = 0.2, x in [0.3, 0.7]
RAIL = {"cylinder": {"from": [0.0, -0.5, 0.8], "to": [1.0, -0.5, 0.8], "radius": 0.02}}


def scenario(contacts: list[dict[str, Any]], terrain: Sequence[dict[str, Any]]) -> Scenario:
    """The scenario of ``contacts`` on ``terrain``, read from a mapping (source ``file.yaml``)."""
    data = scenario_data(contacts)
    data["terrain"] = list(terrain)
    return parse_scenario(data, source="file.yaml")


def sole(position: Sequence[float], yaw: float = 0.0, size: Sequence[float] = FOOT, **extra: Any) -> dict[str, Any]:
    """A left foot of ``size`` (length, width) made from 0 at ``position``."""
    return foot("left_foot", shape={"rectangle": list(size)}, phases=[phase_data(0.0, position, yaw=yaw)], **extra)


def refusal(contacts: list[dict[str, Any]], terrain: Sequence[dict[str, Any]]) -> ScenarioError:
    """The error reading ``contacts`` on ``terrain`` raises."""
    with pytest.raises(ScenarioError) as caught:
        scenario(contacts, terrain)
    assert caught.value.source == "file.yaml"
    return caught.value


def test_a_foot_inside_a_top_face_is_accepted() -> None:
    """A foot on the floor's top face, well inside it, and one on the step's top face are accepted."""
    scenario([sole((0.0, 0.0, 0.0))], [FLOOR, STEP])
    scenario([sole((0.5, 0.0, 0.2))], [FLOOR, STEP])


def test_a_foot_overhanging_a_top_face_is_refused_by_its_overhang() -> None:
    """A foot centred 0.04 m from the step's edge (x = 0.66, edge at 0.7, half length 0.1) overhangs it by
    0.06 m: refused at the phase's key, naming the face and the amount."""
    error = refusal([sole((0.66, 0.0, 0.2))], [FLOOR, STEP])
    assert error.key == "contacts[0].phases[0]"
    assert "left_foot's rectangle overhangs the top face of terrain[1] by 0.06 m" in error.expected


def test_an_overhang_within_the_tolerance_is_accepted() -> None:
    """An overhang of 4 mm (below the 5 mm tolerance) is accepted, one of 6 mm is not."""
    assert TOLERANCE == 0.005
    scenario([sole((0.604, 0.0, 0.2))], [FLOOR, STEP])
    refusal([sole((0.606, 0.0, 0.2))], [FLOOR, STEP])


@pytest.mark.parametrize(("z", "word"), [(0.23, "0.03 m above"), (0.17, "0.03 m below")])
def test_a_foot_off_the_plane_of_a_face_is_refused(z: float, word: str) -> None:
    """A foot 3 cm above or below the step's top face (and far from the floor's) floats or sinks: refused,
    saying how far from which face."""
    error = refusal([sole((0.5, 0.0, z))], [FLOOR, STEP])
    assert f"{word} the plane of the top face of terrain[1]" in error.expected


def test_a_foot_penetrating_a_solid_is_refused() -> None:
    """A foot on the floor whose front half lies under the step (x = 0.3 at the step's edge): its sole only touches
    the step's bottom face, but the slab 0.02 m above it is 0.02 m inside the step (the step's x from 0.3, the
    foot's to 0.4, its y well inside); a foot 0.08 m below the step's top is refused as sunk; a point on the
    floor's top face, where a box sunk into the floor is 0.1 m deep, is refused as inside that box."""
    error = refusal([sole((0.3, 0.0, 0.0))], [FLOOR, STEP])
    assert "left_foot's rectangle is 0.02 m inside terrain[1] (a box)" in error.expected
    error = refusal([sole((0.5, 0.0, 0.12))], [FLOOR, STEP])
    assert "0.08 m below the plane of the top face of terrain[1]" in error.expected
    sunk_step = {"box": {"center": [0.5, 0.0, 0.0], "size": [0.4, 1.0, 0.2]}}  # half of it below the floor's top
    error = refusal([sole((0.0, 0.0, 0.0)), point_contact("hand", (0.5, 0.3, 0.0))], [sunk_step, FLOOR])
    assert "hand's point is 0.1 m inside terrain[0] (a box)" in error.expected


def test_a_foot_touching_a_riser_is_accepted() -> None:
    """A foot on the floor whose toe touches the step's riser (x = 0.2 + 0.1 = 0.3) is accepted."""
    scenario([sole((0.2, 0.0, 0.0))], [FLOOR, STEP])


def test_a_rectangle_whose_normal_no_face_has_is_refused() -> None:
    """A foot of normal (1, 0, 1)/sqrt 2 on a terrain of axis-aligned boxes is refused: no face has that normal."""
    error = refusal([sole((0.0, 0.0, 0.0), normal=[1.0, 0.0, 1.0])], [FLOOR])
    assert "no box face of the terrain has it" in error.expected


def test_a_hand_on_a_wall_face_is_accepted_and_off_it_refused() -> None:
    """A rectangular hand of normal -x on the -x face of a wall (x = 1) is accepted; 2 cm off it, refused."""
    wall = {"box": {"center": [1.05, 0.0, 1.0], "size": [0.1, 2.0, 2.0]}}
    hand = {"name": "hand", "shape": {"rectangle": [0.1, 0.1]}, "normal": [-1.0, 0.0, 0.0]}
    scenario([sole((0.0, 0.0, 0.0)), {**hand, "phases": [phase_data(0.0, (1.0, 0.0, 1.0))]}], [FLOOR, wall])
    error = refusal([sole((0.0, 0.0, 0.0)), {**hand, "phases": [phase_data(0.0, (0.98, 0.0, 1.0))]}], [FLOOR, wall])
    assert error.key == "contacts[1].phases[0]"
    assert "0.02 m above the plane of the -x face of terrain[1]" in error.expected


def test_a_hand_on_a_rail_is_accepted_and_off_it_refused() -> None:
    """A point hand on the rail's surface (0.02 m from its axis) is accepted, also 4 mm off it; 1 cm off it, or
    beyond the rail's end, is refused naming the rail, and so is a point on its axis (0.02 m from the surface)."""
    terrain = [FLOOR, RAIL]
    for position in ((0.5, -0.48, 0.8), (0.5, -0.5, 0.82), (0.5, -0.476, 0.8)):
        scenario([sole((0.0, 0.0, 0.0)), point_contact("hand", position)], terrain)
    for position in ((0.5, -0.47, 0.8), (1.1, -0.48, 0.8)):
        error = refusal([sole((0.0, 0.0, 0.0)), point_contact("hand", position)], terrain)
        assert error.key == "contacts[1].phases[0]"
        assert "the surface of terrain[1] (a cylinder)" in error.expected
    error = refusal([sole((0.0, 0.0, 0.0)), point_contact("hand", (0.5, -0.5, 0.8))], terrain)
    assert "is 0.02 m from the terrain's nearest surface" in error.expected


def test_a_point_on_a_face_is_accepted() -> None:
    """A point contact on the step's top face is accepted (points need only be on a surface)."""
    scenario([sole((0.0, 0.0, 0.0)), point_contact("hand", (0.5, 0.3, 0.2))], [FLOOR, STEP])


def test_a_foot_on_a_yawed_box_fits_only_when_turned_with_it() -> None:
    """On a narrow box (0.22 x 0.12) turned by 45 degrees, the foot (0.2 x 0.1) turned by 45 degrees fits; unturned,
    two corners reach (0.1 + 0.05) / sqrt 2 along the box's y axis, past its half width 0.06: refused as
    overhanging by the difference."""
    narrow = {"box": {"center": [0.0, 0.0, 0.1], "size": [0.22, 0.12, 0.2], "yaw": math.pi / 4}}
    scenario([sole((0.0, 0.0, 0.2), yaw=math.pi / 4)], [narrow])
    error = refusal([sole((0.0, 0.0, 0.2))], [narrow])
    # the corners (0.1, -0.05) and (-0.1, 0.05) reach (0.1 + 0.05) / sqrt 2 along the box's y axis (half width 0.06)
    expected = (0.1 + 0.05) / math.sqrt(2) - 0.06
    assert f"overhangs the top face of terrain[0] by {expected:.3g} m" in error.expected


def test_a_region_on_a_face_is_accepted_and_one_overhanging_refused() -> None:
    """A region phase whose polygon lies on the step's top face is accepted; one reaching 0.1 m past its edge is
    refused, naming the region."""
    inside = [[0.35, -0.2, 0.2], [0.65, -0.2, 0.2], [0.65, 0.2, 0.2], [0.35, 0.2, 0.2]]
    region = {"name": "left_foot", "shape": {"rectangle": list(FOOT)}}
    scenario([{**region, "phases": [{"start": 0.0, "region": inside}]}], [FLOOR, STEP])
    past = [[0.35, -0.2, 0.2], [0.8, -0.2, 0.2], [0.8, 0.2, 0.2], [0.35, 0.2, 0.2]]
    error = refusal([{**region, "phases": [{"start": 0.0, "region": past}]}], [FLOOR, STEP])
    assert "left_foot's region overhangs the top face of terrain[1] by 0.1 m" in error.expected


def test_the_error_names_the_phase_as_listed() -> None:
    """Phases listed out of time order: the bad one (listed second, first in time) is named phases[1]."""
    phases = [phase_data(0.5, (0.0, 0.0, 0.0)), phase_data(0.0, (0.66, 0.0, 0.2), end=0.5)]
    error = refusal([foot("left_foot", shape={"rectangle": list(FOOT)}, phases=phases)], [FLOOR, STEP])
    assert error.key == "contacts[0].phases[1]"


def test_a_scenario_made_in_python_is_refused_alike() -> None:
    """A scenario replaced with a terrain its foot overhangs is refused as the file would be."""
    flat = parse_scenario(scenario_data([sole((0.66, 0.0, 0.2))]))
    with pytest.raises(ScenarioError) as caught:
        dataclasses.replace(flat, terrain=(Box((0.5, 0.0, 0.1), (0.4, 1.0, 0.2)),))
    assert caught.value.key == "contacts[0].phases[0]"
    assert "overhangs the top face of terrain[0]" in caught.value.expected


def test_without_terrain_nothing_is_checked() -> None:
    """Without terrain (the 0.2 meaning), a foot anywhere, even in mid-air, is accepted."""
    parse_scenario(scenario_data([sole((3.0, 2.0, 1.5))]))


@pytest.mark.parametrize("name", ["stairs", "stairs-grasp", "stairs-romeo"])
def test_the_climbing_builtins_have_terrain_that_holds_them(name: str) -> None:
    """The built-ins that climb carry a terrain (and load: every phase rests on it)."""
    assert load_scenario(name).terrain


size = st.floats(0.3, 2.0)
relative = st.floats(-math.pi, math.pi)


@given(
    center=st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-1, 1)),
    box_size=st.tuples(size, size, st.floats(0.05, 1.0)),
    box_yaw=st.floats(-math.pi, math.pi),
    turn=relative,
    length=st.floats(0.05, 0.25),
    width=st.floats(0.03, 0.12),
    where=st.tuples(st.floats(-1, 1), st.floats(-1, 1)),
    beyond=st.floats(0.01, 0.3),
    axis=st.integers(0, 1),
)
def test_a_rectangle_inside_a_random_top_face_passes_and_shifted_past_its_edge_fails(
    center: tuple[float, float, float],
    box_size: tuple[float, float, float],
    box_yaw: float,
    turn: float,
    length: float,
    width: float,
    where: tuple[float, float],
    beyond: float,
    axis: int,
) -> None:
    """A rectangle turned by ``turn`` against a random yawed box, placed anywhere its corners stay inside the box's
    top face, is accepted; moved along one of the box's axes until its farthest corner is ``beyond`` (> 5 mm)
    past that edge, it is refused as overhanging by ``beyond``. The corners' extent along the box's axes is
    |a cos| + |b sin| and |a sin| + |b cos| (a, b the half sides)."""
    a, b = length / 2, width / 2
    extent = (a * abs(math.cos(turn)) + b * abs(math.sin(turn)), a * abs(math.sin(turn)) + b * abs(math.cos(turn)))
    half = (box_size[0] / 2, box_size[1] / 2)
    room = [max(h - e, 0.0) for h, e in zip(half, extent, strict=True)]
    local = [w * r for w, r in zip(where, room, strict=True)]
    box = {"box": {"center": list(center), "size": list(box_size), "yaw": box_yaw}}
    top = center[2] + box_size[2] / 2
    c, s = math.cos(box_yaw), math.sin(box_yaw)

    def world(u: float, v: float) -> list[float]:
        return [center[0] + c * u - s * v, center[1] + s * u + c * v, top]

    scenario([sole(world(*local), yaw=box_yaw + turn, size=(length, width))], [box])
    local[axis] = half[axis] - extent[axis] + beyond
    error = refusal([sole(world(*local), yaw=box_yaw + turn, size=(length, width))], [box])
    assert "overhangs the top face of terrain[0] by" in error.expected
    amount = float(error.expected.split(" by ")[1].split(" m")[0])
    assert amount == pytest.approx(beyond, rel=2e-3, abs=1e-3)

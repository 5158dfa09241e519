"""The scenario's terrain: reading and writing boxes and cylinders, their geometry, and bad terrain refused."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from baloco.exceptions import ScenarioError
from baloco.model import Box, Cylinder, load_scenario, parse_scenario, save_scenario
from builders import foot, scenario_data

FLOOR = {"box": {"center": [0.0, 0.0, -0.05], "size": [2.0, 2.0, 0.1]}}
RAIL = {"cylinder": {"from": [0.0, -0.5, 0.8], "to": [1.0, -0.5, 0.8], "radius": 0.02}}


def with_terrain(terrain: list[dict[str, Any]]) -> dict[str, Any]:
    """A one-foot scenario mapping (the foot at the origin, on the floor's top face) with ``terrain``."""
    data = scenario_data([foot("left_foot", (0.0, 0.0, 0.0))])
    data["terrain"] = terrain
    return data


def test_terrain_is_read_into_boxes_and_cylinders() -> None:
    """A terrain of a yawed box and a rail reads into Box and Cylinder holding the file's values (from/to as
    start/end), in the file's order; a scenario without terrain has an empty one."""
    box = {"box": {"center": [0.0, 0.0, -0.05], "size": [2.0, 2.0, 0.1], "yaw": 0.3}}
    scenario = parse_scenario(with_terrain([box, RAIL]))
    assert scenario.terrain == (
        Box((0.0, 0.0, -0.05), (2.0, 2.0, 0.1), 0.3),
        Cylinder((0.0, -0.5, 0.8), (1.0, -0.5, 0.8), 0.02),
    )
    assert parse_scenario(scenario_data([foot("left_foot", (0.0, 0.0, 0.0))])).terrain == ()


def test_box_yaw_defaults_to_zero() -> None:
    """A box without yaw has yaw 0."""
    assert parse_scenario(with_terrain([FLOOR])).terrain[0] == Box((0.0, 0.0, -0.05), (2.0, 2.0, 0.1), 0.0)


@pytest.mark.parametrize("suffix", [".yaml", ".json"])
def test_terrain_round_trips_through_a_file(tmp_path: Path, suffix: str) -> None:
    """A scenario with terrain saved by save_scenario (YAML), or its mapping written as JSON, loads back ``==``
    to it, terrain included."""
    box = {"box": {"center": [0.1, 0.2, -0.05], "size": [2.0, 3.0, 0.1], "yaw": 0.1}}
    data = {**with_terrain([box, RAIL]), "name": "s"}
    scenario = parse_scenario(data)
    path = tmp_path / f"s{suffix}"
    if suffix == ".yaml":
        save_scenario(scenario, path)
    else:
        path.write_text(json.dumps(data))
    loaded = load_scenario(path)
    assert loaded == scenario
    assert loaded.terrain == scenario.terrain


def test_a_scenario_without_terrain_is_written_without_the_key(tmp_path: Path) -> None:
    """No terrain writes no ``terrain`` key (a 0.2 reader refuses unknown keys, and absence is the default)."""
    path = save_scenario(parse_scenario(scenario_data([foot("left_foot", (0.0, 0.0, 0.0))])), tmp_path / "s.yaml")
    assert "terrain" not in path.read_text()


coordinate = st.floats(-5.0, 5.0, allow_nan=False)
length = st.floats(0.01, 5.0, allow_nan=False)


@given(
    center=st.tuples(coordinate, coordinate, coordinate),
    size=st.tuples(length, length, length),
    yaw=st.floats(-math.pi, math.pi, allow_nan=False),
    start=st.tuples(coordinate, coordinate, coordinate),
    axis=st.tuples(length, coordinate, coordinate),
    radius=length,
)
def test_any_valid_terrain_round_trips(
    tmp_path_factory: pytest.TempPathFactory,
    center: tuple[float, float, float],
    size: tuple[float, float, float],
    yaw: float,
    start: tuple[float, float, float],
    axis: tuple[float, float, float],
    radius: float,
) -> None:
    """Any valid box and cylinder, written by save_scenario, read back bit for bit (the scenario ``==``)."""
    end = tuple(s + a for s, a in zip(start, axis, strict=True))
    terrain = [
        {"box": {"center": list(center), "size": list(size), "yaw": yaw}},
        {"cylinder": {"from": list(start), "to": list(end), "radius": radius}},
    ]
    data = scenario_data([])
    data["terrain"] = terrain
    scenario = parse_scenario(data)
    path = save_scenario(scenario, tmp_path_factory.mktemp("t") / "s.yaml")
    assert load_scenario(path) == scenario


@pytest.mark.parametrize(
    ("solid", "key", "phrase"),
    [
        ({"box": {"center": [0, 0, 0], "size": [1, 0, 1]}}, "terrain[1].box.size[1]", "> 0"),
        ({"box": {"center": [0, 0, 0], "size": [1, -1, 1]}}, "terrain[1].box.size[1]", "> 0"),
        ({"box": {"center": [0, 0], "size": [1, 1, 1]}}, "terrain[1].box.center", "3 finite numbers"),
        ({"box": {"center": [0, 0, 0], "size": [1, 1]}}, "terrain[1].box.size", "3 numbers > 0"),
        ({"box": {"center": [0, 0, "a"], "size": [1, 1, 1]}}, "terrain[1].box.center[2]", "number"),
        ({"box": {"center": [0, 0, 0], "size": [1, 1, 1], "yaw": float("nan")}}, "terrain[1].box.yaw", "finite"),
        ({"box": {"size": [1, 1, 1]}}, "terrain[1].box.center", "missing"),
        ({"box": {"center": [0, 0, 0], "size": [1, 1, 1], "pitch": 0}}, "terrain[1].box.pitch", "unknown key"),
        ({"cylinder": {"from": [0, 0, 0], "to": [0, 0, 0], "radius": 0.1}}, "terrain[1].cylinder.to", "other than"),
        ({"cylinder": {"from": [0, 0, 0], "to": [1, 0, 0], "radius": 0}}, "terrain[1].cylinder.radius", "> 0"),
        ({"cylinder": {"from": [0, 0, 0], "to": [1, 0, 0], "radius": -1}}, "terrain[1].cylinder.radius", "> 0"),
        ({"cylinder": {"from": [0, 0, 0], "radius": 0.1}}, "terrain[1].cylinder.to", "missing"),
        ({"cylinder": {"from": [0, 0, 0, 1], "to": [1, 0, 0], "radius": 0.1}}, "terrain[1].cylinder.from", "3"),
        (
            {"box": {"center": [0, 0, 0], "size": [1, 1, 1]}, "cylinder": RAIL["cylinder"]},
            "terrain[1]",
            "exactly one of: box | cylinder",
        ),
        ({}, "terrain[1]", "exactly one of: box | cylinder"),
        ({"wedge": {}}, "terrain[1].wedge", "unknown key"),
        ([1, 2], "terrain[1]", "mapping"),
    ],
)
def test_bad_terrain_is_refused_at_its_key(solid: Any, key: str, phrase: str) -> None:
    """A bad solid (non-positive size, a wrong vector length, from == to, radius <= 0, not exactly one of box and
    cylinder, an unknown key) is a ScenarioError naming the file and the solid's key path and what was expected."""
    with pytest.raises(ScenarioError) as caught:
        parse_scenario(with_terrain([FLOOR, solid]), source="file.yaml")
    assert caught.value.source == "file.yaml"
    assert caught.value.key == key
    assert phrase in caught.value.expected


def test_terrain_that_is_not_a_list_is_refused() -> None:
    """``terrain`` given as a mapping is refused at ``terrain``."""
    data = scenario_data([foot("left_foot", (0.0, 0.0, 0.0))])
    data["terrain"] = FLOOR
    with pytest.raises(ScenarioError) as caught:
        parse_scenario(data)
    assert caught.value.key == "terrain"


def test_box_corners_and_faces_follow_its_yaw() -> None:
    """A box of size (2, 1, 0.5) at (1, 2, 3) turned by 90 degrees has its corners at centre ± (0.5, 1, 0.25)
    (x and y swapped), its top face at z = 3.25 with normal +z, and its +x face's normal along world +y."""
    box = Box((1.0, 2.0, 3.0), (2.0, 1.0, 0.5), math.pi / 2)
    corners = box.corners()
    np.testing.assert_allclose(np.sort(np.abs(corners - [1.0, 2.0, 3.0]), axis=0)[0], [0.5, 1.0, 0.25], atol=1e-12)
    np.testing.assert_allclose(np.abs(corners - [1.0, 2.0, 3.0]).max(axis=0), [0.5, 1.0, 0.25], atol=1e-12)
    faces = {face.name: face for face in box.faces}
    np.testing.assert_allclose(faces["top face"].centre, [1.0, 2.0, 3.25], atol=1e-12)
    np.testing.assert_allclose(faces["top face"].normal, [0.0, 0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(faces["+x face"].normal, [0.0, 1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(faces["+x face"].centre, [1.0, 3.0, 3.0], atol=1e-12)


def test_depth_inside_a_box_and_a_cylinder_is_the_distance_to_the_nearest_surface() -> None:
    """Inside, the depth is the distance to the nearest face (box) or to the surface or caps (cylinder); outside
    it is negative."""
    box = Box((0.0, 0.0, 0.0), (2.0, 2.0, 1.0))
    np.testing.assert_allclose(
        box.depth(np.array([[0.0, 0.0, 0.0], [0.9, 0.0, 0.0], [0.0, 0.0, 0.7]])), [0.5, 0.1, -0.2]
    )
    rail = Cylinder((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), 0.1)
    points = np.array([[0.5, 0.0, 0.0], [0.5, 0.05, 0.0], [0.02, 0.0, 0.0], [0.5, 0.0, 0.3]])
    np.testing.assert_allclose(rail.depth(points), [0.1, 0.05, 0.02, -0.2])
    np.testing.assert_allclose(
        rail.surface_gap(np.array([[0.5, 0.0, 0.1], [0.5, 0.0, 0.13], [1.3, 0.0, 0.1]])), [0.0, 0.03, 0.3], atol=1e-12
    )

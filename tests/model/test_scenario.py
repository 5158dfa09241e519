"""Scenario files: the contract's bad-input classes, defaults, built-ins and geometry rules."""

from __future__ import annotations

import copy
import json
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st

from baloco.exceptions import ScenarioError
from baloco.model import Phase, Scenario, builtin_names, builtin_text, load_scenario, parse_scenario
from builders import builtin, one_phase_scenario

TIME_EPS = 1e-9  # [s] the contract's tolerance of the phase rule


def base_data() -> dict[str, Any]:
    """A small valid scenario; contacts[1] has two phases so phase errors can sit at contacts[1]."""
    return {
        "name": "tiny",
        "robot": {"mass": 30.0},
        "timing": {"dt": 0.1, "duration": 1.0},
        "com": {"initial_position": [0.0, 0.0, 0.6], "max_acceleration": 5.0},
        "contacts": [
            {
                "name": "left_foot",
                "shape": {"rectangle": [0.2, 0.1]},
                "friction": 0.8,
                "phases": [{"start": 0.0, "position": [0.0, 0.1, 0.0]}],
            },
            {
                "name": "right_foot",
                "shape": {"rectangle": [0.2, 0.1]},
                "friction": 0.8,
                "phases": [
                    {"start": 0.0, "end": 0.5, "position": [0.0, -0.1, 0.0]},
                    {"start": 0.7, "position": [0.2, -0.1, 0.0]},
                ],
            },
        ],
    }


def write(tmp_path: Path, data: Any, name: str = "bad.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def mutated(change: Callable[[dict[str, Any]], object]) -> dict[str, Any]:
    data = copy.deepcopy(base_data())
    change(data)
    return data


def expect_error(path: Path, key: str, *phrases: str) -> ScenarioError:
    """Load ``path``; check the error names the file, the exact key path and what was expected."""
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    error = info.value
    assert error.source == str(path)
    assert error.key == key
    for phrase in phrases:
        assert phrase in error.expected, (phrase, error.expected)
    assert str(path) in str(error) and key in str(error)
    return error


def rename(mapping: dict[str, Any], old: str, new: str) -> None:
    mapping[new] = mapping.pop(old)


def test_base_scenario_is_valid(tmp_path: Path) -> None:
    """The base mapping the bad-input tests start from loads, so each error comes from its mutation."""
    scenario = load_scenario(write(tmp_path, base_data(), "good.yaml"))
    assert scenario.num_intervals == 10


# --- one test per bad-input class of the scenario format ------------------------------------


@pytest.mark.parametrize(
    ("change", "key"),
    [
        (lambda d: d.update(robots={"mass": 1.0}), "robots"),
        (lambda d: rename(d["robot"], "mass", "mas"), "robot.mas"),
        (lambda d: rename(d["com"], "max_acceleration", "max_accel"), "com.max_accel"),
        (lambda d: d["timing"].update(dT=0.1), "timing.dT"),
        (lambda d: d["contacts"][1].update(frictoin=0.5), "contacts[1].frictoin"),
        (lambda d: rename(d["contacts"][1]["phases"][0], "end", "ned"), "contacts[1].phases[0].ned"),
        (lambda d: d.update(weights={"trackng": 1.0}), "weights.trackng"),
    ],
)
def test_unknown_key_is_rejected(tmp_path: Path, change: Callable[[dict[str, Any]], object], key: str) -> None:
    """A typo'd or unknown key is named, and the message lists the keys allowed there."""
    error = expect_error(write(tmp_path, mutated(change)), key, "unknown key", "one of")
    allowed = {"robots": "robot", "robot.mas": "mass", "com.max_accel": "max_acceleration"}.get(key)
    if allowed is not None:
        assert allowed in error.expected


@pytest.mark.parametrize(
    ("change", "key"),
    [
        (lambda d: d.pop("robot"), "robot"),
        (lambda d: d.pop("contacts"), "contacts"),
        (lambda d: d["robot"].pop("mass"), "robot.mass"),
        (lambda d: d["timing"].pop("dt"), "timing.dt"),
        (lambda d: d["timing"].pop("duration"), "timing.duration"),
        (lambda d: d["com"].pop("initial_position"), "com.initial_position"),
        (lambda d: d["com"].pop("max_acceleration"), "com.max_acceleration"),
        (lambda d: d["contacts"][0].pop("shape"), "contacts[0].shape"),
        (lambda d: d["contacts"][1].pop("name"), "contacts[1].name"),
        (lambda d: d["contacts"][1]["phases"][0].pop("start"), "contacts[1].phases[0].start"),
        (lambda d: d["contacts"][1]["phases"][1].pop("position"), "contacts[1].phases[1].position"),
        (
            lambda d: d.update(reference={"waypoints": [{"t": 0.0, "position": [0, 0, 0]}, {"position": [0, 0, 0]}]}),
            "reference.waypoints[1].t",
        ),
    ],
)
def test_missing_required_key_is_rejected(tmp_path: Path, change: Callable[[dict[str, Any]], object], key: str) -> None:
    """A missing required key is named by its full path."""
    expect_error(write(tmp_path, mutated(change)), key, "required", "expected a")


@pytest.mark.parametrize(
    ("change", "key", "phrase"),
    [
        (lambda d: d["robot"].update(mass="heavy"), "robot.mass", "a number"),
        (lambda d: d["robot"].update(mass=True), "robot.mass", "a number"),
        (lambda d: d["timing"].update(dt=[0.1]), "timing.dt", "a number"),
        (lambda d: d["contacts"][1].update(name=3), "contacts[1].name", "string"),
        (lambda d: d["contacts"][1].update(phases={"start": 0.0}), "contacts[1].phases", "a list"),
        (lambda d: d.update(contacts={"left_foot": {}}), "contacts", "a list"),
        (lambda d: d["contacts"][1]["phases"][0].update(end="soon"), "contacts[1].phases[0].end", "a number"),
        (
            lambda d: d["contacts"][1]["phases"][0].update(position=[0.0, "y", 0.0]),
            "contacts[1].phases[0].position[1]",
            "a number",
        ),
        (lambda d: d["contacts"][0].update(shape={"point": False}), "contacts[0].shape.point", "true"),
        (lambda d: d.update(robot=[30.0]), "robot", "a mapping"),
    ],
)
def test_wrong_type_is_rejected(
    tmp_path: Path, change: Callable[[dict[str, Any]], object], key: str, phrase: str
) -> None:
    """A value of the wrong type is named and the message says which type was expected."""
    expect_error(write(tmp_path, mutated(change)), key, phrase)


@pytest.mark.parametrize(
    ("change", "key", "phrase"),
    [
        (lambda d: d["com"].update(initial_position=[0.0, 0.6]), "com.initial_position", "3"),
        (lambda d: d["com"].update(initial_position=[0.0, 0.0, 0.6, 1.0]), "com.initial_position", "3"),
        (lambda d: d["robot"].update(gravity=[0.0, -9.81]), "robot.gravity", "3"),
        (lambda d: d["contacts"][1]["phases"][0].update(position=[0.0, 0.0]), "contacts[1].phases[0].position", "3"),
        (lambda d: d["contacts"][1].update(normal=[0.0, 1.0]), "contacts[1].normal", "3"),
        (lambda d: d["contacts"][0].update(shape={"points": [[0.0, 0.0]]}), "contacts[0].shape.points[0]", "3"),
        (lambda d: d["contacts"][0].update(shape={"rectangle": [0.2]}), "contacts[0].shape.rectangle", "2"),
        (lambda d: d["contacts"][0].update(shape={"rectangle": [0.2, 0.1, 0.3]}), "contacts[0].shape.rectangle", "2"),
    ],
)
def test_wrong_vector_length_is_rejected(
    tmp_path: Path, change: Callable[[dict[str, Any]], object], key: str, phrase: str
) -> None:
    """A vector of the wrong length is named and the message gives the expected length."""
    error = expect_error(write(tmp_path, mutated(change)), key, phrase)
    assert "at least" not in error.expected  # the length is exact, not a lower bound


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize(
    ("where", "key"),
    [
        (lambda d, v: d["robot"].update(mass=v), "robot.mass"),
        (lambda d, v: d["com"].update(initial_position=[0.0, v, 0.6]), "com.initial_position[1]"),
        (lambda d, v: d["contacts"][1]["phases"][0].update(end=v), "contacts[1].phases[0].end"),
        (lambda d, v: d["contacts"][1]["phases"][1].update(yaw=v), "contacts[1].phases[1].yaw"),
    ],
)
def test_non_finite_number_is_rejected(
    tmp_path: Path, where: Callable[[dict[str, Any], float], object], key: str, bad: float
) -> None:
    """NaN and infinite numbers (YAML ``.nan``, ``.inf``) are rejected at their key."""
    data = copy.deepcopy(base_data())
    where(data, bad)
    path = write(tmp_path, data)
    assert ".nan" in path.read_text() or ".inf" in path.read_text()
    expect_error(path, key, "finite")


@pytest.mark.parametrize(
    ("change", "key"),
    [
        (lambda d: d["robot"].update(mass=0.0), "robot.mass"),
        (lambda d: d["robot"].update(mass=-36.0), "robot.mass"),
        (lambda d: d["timing"].update(dt=0.0), "timing.dt"),
        (lambda d: d["timing"].update(dt=-0.1), "timing.dt"),
        (lambda d: d["contacts"][1].update(friction=0.0), "contacts[1].friction"),
        (lambda d: d["contacts"][1].update(friction=-0.5), "contacts[1].friction"),
        (lambda d: d["contacts"][1]["phases"][1].update(friction=0.0), "contacts[1].phases[1].friction"),
    ],
)
def test_non_positive_mass_dt_or_friction_is_rejected(
    tmp_path: Path, change: Callable[[dict[str, Any]], object], key: str
) -> None:
    """Mass, dt and friction must be > 0, and the message says so."""
    expect_error(write(tmp_path, mutated(change)), key, "> 0")


@pytest.mark.parametrize("duration", [1.05, 0.95, 1.0 + 5e-9, 0.04])
def test_duration_not_a_whole_multiple_of_dt_is_rejected(tmp_path: Path, duration: float) -> None:
    """A duration that is not K dt (beyond 1e-9) is rejected at timing.duration."""
    data = mutated(lambda d: d["timing"].update(duration=duration))
    expect_error(write(tmp_path, data), "timing.duration", "whole multiple", "0.1")


@pytest.mark.parametrize(
    ("dt", "duration", "k"), [(0.1, 0.3, 3), (0.1, 4.5, 45), (0.1, 1.0 + 5e-10, 10), (0.05, 0.7, 14)]
)
def test_duration_a_whole_multiple_of_dt_within_1e9_is_accepted(dt: float, duration: float, k: int) -> None:
    """Durations that are K dt up to floating point (and 1e-9) are accepted with K intervals."""
    data = mutated(lambda d: d["timing"].update(dt=dt, duration=duration))
    del data["contacts"][1]["phases"][1]  # starts at 0.7, after the shortest horizon here
    scenario = parse_scenario(data)
    assert scenario.num_intervals == k
    assert len(scenario.times) == k + 1
    np.testing.assert_allclose(scenario.times, np.arange(k + 1) * dt)


@pytest.mark.parametrize(
    ("change", "key"),
    [
        (lambda d: d["contacts"][1].update(normal=[0.0, 0.0, 0.0]), "contacts[1].normal"),
        (lambda d: d["contacts"][1]["phases"][1].update(normal=[0.0, 0.0, 0.0]), "contacts[1].phases[1].normal"),
    ],
)
def test_zero_normal_is_rejected(tmp_path: Path, change: Callable[[dict[str, Any]], object], key: str) -> None:
    """A zero normal (contact-level or phase override) is rejected at its key."""
    expect_error(write(tmp_path, mutated(change)), key, "non-zero")


@pytest.mark.parametrize(
    ("change", "key"),
    [
        (lambda d: d["contacts"][1]["phases"][1].update(start=0.3), "contacts[1].phases[1].start"),
        (lambda d: d["contacts"][1]["phases"][0].pop("end"), "contacts[1].phases[1].start"),
        (lambda d: d["contacts"][1]["phases"].reverse(), "contacts[1].phases[0].start"),  # listed out of order
        (
            lambda d: d["contacts"][1]["phases"][0].update(end=0.8),
            "contacts[1].phases[1].start",
        ),
    ],
)
def test_overlapping_phases_are_rejected(tmp_path: Path, change: Callable[[dict[str, Any]], object], key: str) -> None:
    """Two phases of one contact that overlap are rejected at the later phase's start."""
    data = mutated(change)
    if key.endswith("phases[0].start"):
        data["contacts"][1]["phases"][1]["end"] = 0.8  # reversed list: the first-listed phase is open
    expect_error(write(tmp_path, data), key, "overlap")


def test_touching_phases_are_accepted() -> None:
    """A phase may start exactly when the previous one ends (no overlap)."""
    scenario = parse_scenario(mutated(lambda d: d["contacts"][1]["phases"][1].update(start=0.5)))
    assert len(scenario.contacts[1].phases) == 2


@pytest.mark.parametrize("start", [1.1, 1.0 + 1e-6, 50.0])
def test_phase_starting_after_the_horizon_is_rejected(tmp_path: Path, start: float) -> None:
    """A phase starting after t_K is rejected at its start and the message gives the horizon."""
    data = mutated(lambda d: d["contacts"][1]["phases"][1].update(start=start))
    expect_error(write(tmp_path, data), "contacts[1].phases[1].start", "horizon", "1.0")


def test_phase_starting_at_the_horizon_is_accepted() -> None:
    """A phase may start exactly at t_K; it is then active at t_K only."""
    scenario = parse_scenario(mutated(lambda d: d["contacts"][1]["phases"][1].update(start=1.0)))
    assert scenario.contact_sets[-1].supports[-1].name == "right_foot"
    assert [s.name for s in scenario.contact_sets[-2].supports] == ["left_foot"]


def test_duplicate_contact_names_are_rejected(tmp_path: Path) -> None:
    """Two contacts with one name are rejected at the second one's name."""
    data = mutated(lambda d: d["contacts"][1].update(name="left_foot"))
    expect_error(write(tmp_path, data), "contacts[1].name", "unique", "left_foot")


@pytest.mark.parametrize(
    ("times", "key"),
    [
        ([0.0, 2.0, 1.0], "reference.waypoints[2].t"),
        ([0.0, 0.0], "reference.waypoints[1].t"),
        ([1.0, 0.5], "reference.waypoints[1].t"),
    ],
)
def test_reference_waypoints_out_of_order_are_rejected(tmp_path: Path, times: list[float], key: str) -> None:
    """Waypoint times must increase strictly; the first offending one is named."""
    waypoints = [{"t": t, "position": [0.0, 0.0, 0.6]} for t in times]
    data = mutated(lambda d: d.update(reference={"waypoints": waypoints}))
    expect_error(write(tmp_path, data), key, "strictly increasing")


@pytest.mark.parametrize("end", [0.0, -0.2])
def test_phase_ending_before_or_at_its_start_is_rejected(tmp_path: Path, end: float) -> None:
    """A phase's end must come after its start."""
    data = mutated(lambda d: d["contacts"][1]["phases"][0].update(end=end))
    expect_error(write(tmp_path, data), "contacts[1].phases[0].end", "after start")


@pytest.mark.parametrize(
    ("text", "phrase"),
    [
        ("robot: {mass: 30\ntiming: [\n", "valid YAML"),
        ("robot:\n  mass: 1\n bad: 2\n", "valid YAML"),
        ("- 1\n- 2\n", "mapping"),
        ("", "mapping"),
    ],
)
def test_invalid_yaml_is_rejected(tmp_path: Path, text: str, phrase: str) -> None:
    """Text that is not YAML, or not a mapping, is rejected with the file named."""
    path = tmp_path / "broken.yaml"
    path.write_text(text, encoding="utf-8")
    error = expect_error(path, "", phrase)
    if phrase == "valid YAML":
        assert "line" in error.expected


def test_missing_file_is_rejected(tmp_path: Path) -> None:
    """A path that does not exist (and is no built-in name) is reported as such."""
    path = tmp_path / "nowhere.yaml"
    error = expect_error(path, "", "no such file")
    for name in builtin_names():
        assert name in error.expected


def test_shape_with_two_forms_is_rejected(tmp_path: Path) -> None:
    """A shape must have exactly one of rectangle, point, points."""
    data = mutated(lambda d: d["contacts"][0].update(shape={"rectangle": [0.2, 0.1], "point": True}))
    expect_error(write(tmp_path, data), "contacts[0].shape", "exactly one of", "rectangle")


def test_parse_scenario_error_names_the_given_source() -> None:
    """parse_scenario reports the source it is given (for mappings that came from elsewhere)."""
    with pytest.raises(ScenarioError) as info:
        parse_scenario(mutated(lambda d: d["robot"].update(mass=-1.0)), source="from-the-api")
    assert info.value.source == "from-the-api" and info.value.key == "robot.mass"


# --- valid input ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["walk", "walk-hand", "jump"])
def test_paper_scenarios_are_built_in(name: str) -> None:
    """The three Section 3.3 scenarios ship with the paper's horizon, dt and mass."""
    assert name in builtin_names()
    scenario = load_scenario(name)
    assert scenario.name == name and scenario.source == f"builtin:{name}"
    assert scenario.dt == pytest.approx(0.1) and scenario.num_intervals == 45
    assert scenario.mass == pytest.approx(36.66)
    np.testing.assert_allclose(scenario.initial_position, [0.14, 0.0, 0.6])


@pytest.mark.parametrize("name", builtin_names())
def test_every_builtin_loads_and_matches_its_exported_file(tmp_path: Path, name: str) -> None:
    """Each built-in loads by name, and its text written to a file loads to the same scenario."""
    by_name = load_scenario(name)
    path = tmp_path / f"{name}.yaml"
    path.write_text(builtin_text(name), encoding="utf-8")
    from_file = load_scenario(path)
    assert from_file.source == str(path) and from_file.name == by_name.name
    assert len(from_file.contact_sets) == len(by_name.contact_sets) == by_name.num_intervals + 1
    for a, b in zip(from_file.contact_sets, by_name.contact_sets, strict=True):
        np.testing.assert_array_equal(a.points, b.points)


def test_jump_allows_an_acceleration_of_at_least_g() -> None:
    """The paper: for the jump, a_max must be at least |g|."""
    jump = load_scenario("jump")
    assert jump.max_acceleration >= float(np.linalg.norm(jump.gravity))


def test_defaults_are_applied() -> None:
    """Optional keys take the contract's defaults."""
    data = base_data()
    del data["name"]
    del data["contacts"][0]["friction"]
    scenario = parse_scenario(data, default_name="stem")
    assert isinstance(scenario, Scenario)
    assert scenario.name == "stem" and scenario.description == ""
    np.testing.assert_array_equal(scenario.gravity, [0.0, 0.0, -9.81])
    np.testing.assert_array_equal(scenario.initial_velocity, [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(scenario.initial_acceleration, [0.0, 0.0, 0.0])
    assert scenario.final_position is None and scenario.reference is None
    assert (scenario.weights.tracking, scenario.weights.jerk, scenario.weights.slack) == (1.0, 1.0e-4, 1.0e4)
    np.testing.assert_array_equal(scenario.contacts[0].normal, [0.0, 0.0, 1.0])
    assert scenario.contacts[0].friction is None
    assert scenario.contacts[0].phases[0].yaw == 0.0
    assert np.all(np.isinf(scenario.contact_sets[0].friction[:4]))  # no friction limit on left_foot


def test_given_optional_values_override_defaults() -> None:
    """Optional keys given in the file are used as written."""
    data = base_data()
    data["robot"]["gravity"] = [0.0, 0.0, -1.62]
    data["com"].update(initial_velocity=[0.1, 0, 0], initial_acceleration=[0, 0, 1.0], final_position=[1, 0, 0.6])
    data["weights"] = {"jerk": 0.5}
    scenario = parse_scenario(data)
    np.testing.assert_array_equal(scenario.gravity, [0.0, 0.0, -1.62])
    np.testing.assert_array_equal(scenario.initial_velocity, [0.1, 0.0, 0.0])
    np.testing.assert_array_equal(scenario.initial_acceleration, [0.0, 0.0, 1.0])
    assert scenario.final_position is not None
    np.testing.assert_array_equal(scenario.final_position, [1.0, 0.0, 0.6])
    assert (scenario.weights.tracking, scenario.weights.jerk, scenario.weights.slack) == (1.0, 0.5, 1.0e4)


def test_file_name_stem_is_the_default_name(tmp_path: Path) -> None:
    """Without ``name`` the scenario is named after the file's stem."""
    data = base_data()
    del data["name"]
    assert load_scenario(write(tmp_path, data, "my-stairs.yaml")).name == "my-stairs"


def test_json_input_is_accepted(tmp_path: Path) -> None:
    """A JSON file (JSON is YAML) loads to the same scenario as its YAML twin."""
    json_path = tmp_path / "tiny.json"
    json_path.write_text(json.dumps(base_data()), encoding="utf-8")
    from_json = load_scenario(json_path)
    from_yaml = load_scenario(write(tmp_path, base_data(), "tiny.yaml"))
    assert from_json.source == str(json_path)
    assert from_json.num_intervals == from_yaml.num_intervals
    for a, b in zip(from_json.contact_sets, from_yaml.contact_sets, strict=True):
        assert a.names == b.names
        np.testing.assert_array_equal(a.points, b.points)


def test_reference_is_piecewise_linear_and_held_outside() -> None:
    """x_r(t) interpolates linearly between waypoints and keeps the end values outside them."""
    waypoints = [{"t": 0.2, "position": [0.0, 0.0, 0.6]}, {"t": 0.6, "position": [0.4, -0.2, 0.8]}]
    reference = parse_scenario(mutated(lambda d: d.update(reference={"waypoints": waypoints}))).reference
    assert reference is not None
    np.testing.assert_allclose(reference.at(0.4), [0.2, -0.1, 0.7])
    np.testing.assert_allclose(reference.at(np.array([0.0, 1.0])), [[0.0, 0.0, 0.6], [0.4, -0.2, 0.8]])


# --- contact geometry: the rectangle rule ----------------------------------------------------


def rectangle_scenario(normal: list[float], yaw: float, size: tuple[float, float], position: list[float]) -> Scenario:
    data = base_data()
    data["contacts"] = [
        {
            "name": "pad",
            "shape": {"rectangle": list(size)},
            "normal": normal,
            "phases": [{"start": 0.0, "position": position, "yaw": yaw}],
        }
    ]
    return parse_scenario(data)


def same_points(actual: np.ndarray, expected: np.ndarray) -> None:
    """Equal as sets of rows (the contract fixes the corners, not their order)."""
    assert actual.shape == expected.shape
    for row in expected:
        assert np.min(np.linalg.norm(actual - row, axis=1)) < 1e-12, (row, actual)


def corners(position: list[float], u: np.ndarray, v: np.ndarray, length: float, width: float) -> np.ndarray:
    p = np.array(position, dtype=float)
    return np.array([p + a * length / 2 * u + b * width / 2 * v for a in (1, -1) for b in (1, -1)])


X, Y, Z = np.eye(3)
S, C = math.sin(0.3), math.cos(0.3)

RECTANGLE_CASES = {
    # name: (normal, yaw, u, v) with u, v computed by hand from the contract's rule
    "flat": ([0.0, 0.0, 1.0], 0.0, X, Y),
    "flat, non-unit normal": ([0.0, 0.0, 5.0], 0.0, X, Y),
    "flat, yaw 90 deg": ([0.0, 0.0, 1.0], math.pi / 2, Y, -X),
    "flat, yaw 30 deg": (
        [0.0, 0.0, 1.0],
        math.pi / 6,
        np.array([math.sqrt(3) / 2, 0.5, 0.0]),
        np.array([-0.5, math.sqrt(3) / 2, 0.0]),
    ),
    "wall, normal +x": ([1.0, 0.0, 0.0], 0.0, Y, Z),  # x parallel to n: u is the projected world y
    "wall, normal -x": ([-1.0, 0.0, 0.0], 0.0, Y, -Z),
    "wall, normal +y": ([0.0, 1.0, 0.0], 0.0, X, -Z),
    "tilted about y": ([S, 0.0, C], 0.0, np.array([C, 0.0, -S]), Y),
    "tilted about x": ([0.0, -S, C], 0.0, X, np.array([0.0, C, S])),
    "tilted about x, yaw 90 deg": ([0.0, -S, C], math.pi / 2, np.array([0.0, C, S]), -X),
}


@pytest.mark.parametrize("case", list(RECTANGLE_CASES))
def test_rectangle_corners_follow_the_format_rule(case: str) -> None:
    """The 4 corners are position ± (L/2) u ± (W/2) v with u, v from the contract (hand-computed)."""
    normal, yaw, u, v = RECTANGLE_CASES[case]
    position = [0.3, -0.2, 0.1]
    scenario = rectangle_scenario(normal, yaw, (0.4, 0.1), position)
    support = scenario.contact_sets[0].supports[0]
    same_points(support.points, corners(position, u, v, 0.4, 0.1))
    unit = np.array(normal) / np.linalg.norm(normal)
    np.testing.assert_allclose(support.normal, unit, atol=1e-15)
    np.testing.assert_allclose(scenario.contact_sets[0].normals, np.tile(unit, (4, 1)), atol=1e-15)


@pytest.mark.parametrize("case", list(RECTANGLE_CASES))
def test_rectangle_corners_run_counter_clockwise_about_the_normal(case: str) -> None:
    """As documented on Support: corners go counter-clockwise about n, starting at (+u, +v)."""
    normal, yaw, u, v = RECTANGLE_CASES[case]
    support = rectangle_scenario(normal, yaw, (0.4, 0.1), [0.0, 0.0, 0.0]).contact_sets[0].supports[0]
    np.testing.assert_allclose(support.points[0], 0.2 * u + 0.05 * v, atol=1e-12)
    n = np.array(normal) / np.linalg.norm(normal)
    pts = support.points
    for k in range(4):
        turn = np.cross(pts[(k + 1) % 4] - pts[k], pts[(k + 2) % 4] - pts[(k + 1) % 4])
        assert turn @ n > 0


def test_point_and_points_shapes_place_points_at_position_plus_offsets() -> None:
    """``point`` is the phase position; ``points`` is the position plus each world-frame offset."""
    data = base_data()
    data["contacts"] = [
        {
            "name": "hand",
            "shape": {"point": True},
            "normal": [0, 1, 0],
            "phases": [{"start": 0.0, "position": [1, 2, 3]}],
        },
        {
            "name": "knee",
            "shape": {"points": [[0.1, 0, 0], [0, 0, -0.2]]},
            "phases": [{"start": 0.0, "position": [0, 0, 0.5], "yaw": 1.0}],
        },
    ]
    contacts = parse_scenario(data).contact_sets[0]
    np.testing.assert_array_equal(contacts.points, [[1, 2, 3], [0.1, 0, 0.5], [0, 0, 0.3]])
    assert contacts.names == ("hand", "knee", "knee")


def test_phase_overrides_normal_and_friction() -> None:
    """A phase's own normal and friction replace its contact's."""
    data = base_data()
    data["contacts"][1]["phases"][1].update(normal=[0.0, 0.0, 2.0], friction=0.3)
    data["contacts"][1]["normal"] = [0.0, 0.6, 0.8]
    scenario = parse_scenario(data)
    first = scenario.contact_points_at(0.0).supports[1]
    second = scenario.contact_points_at(0.9).supports[1]
    np.testing.assert_allclose(first.normal, [0.0, 0.6, 0.8])
    assert first.friction == 0.8
    np.testing.assert_allclose(second.normal, [0.0, 0.0, 1.0])
    assert second.friction == 0.3


# --- the phase activity rule -----------------------------------------------------------------


@pytest.mark.parametrize(
    ("t", "active"),
    [
        (0.3 - 2e-9, False),
        (0.3 - 0.5e-9, True),
        (0.3, True),
        (0.45, True),
        (0.6 - 2e-9, True),
        (0.6 - 0.5e-9, False),
        (0.6, False),
        (0.7, False),
    ],
)
def test_phase_is_active_from_start_minus_eps_to_end_minus_eps(t: float, active: bool) -> None:
    """A phase is active at t when start - 1e-9 <= t < end - 1e-9."""
    scenario = one_phase_scenario(0.3, 0.6)
    assert (not scenario.contact_points_at(t).is_flight) is active


def test_phase_activity_of_an_array_of_times_is_the_rule_at_each() -> None:
    """``Phase.active_at`` of many times is start - 1e-9 <= t < end - 1e-9 at each (closed and open phases)."""
    from baloco.model import Phase

    times = np.array([0.0, 0.3 - 2e-9, 0.3 - 0.5e-9, 0.3, 0.45, 0.6 - 2e-9, 0.6 - 0.5e-9, 0.6, 0.7])
    closed = Phase(start=0.3, end=0.6, position=np.zeros(3))
    opened = Phase(start=0.3, end=None, position=np.zeros(3))
    expected = [False, False, True, True, True, True, False, False, False]
    assert closed.active_at(times).tolist() == expected
    assert opened.active_at(times).tolist() == [False, False, True, True, True, True, True, True, True]
    assert [closed.is_active(float(t)) for t in times] == expected


def test_phase_rule_is_robust_to_sample_rounding() -> None:
    """At t_3 = 3 * 0.1 (= 0.30000000000000004) a phase [0.3, 0.6) is active and [0.0, 0.3) is not."""
    assert 3 * 0.1 != 0.3
    starting = one_phase_scenario(0.3, 0.6).contact_sets
    ending = one_phase_scenario(0.0, 0.3).contact_sets
    assert [not c.is_flight for c in starting] == [i in range(3, 6) for i in range(11)]
    assert [not c.is_flight for c in ending] == [i in range(0, 3) for i in range(11)]


def test_open_phase_lasts_until_the_horizon_included() -> None:
    """A phase with no end is active from its start to t_K included (and after, for contact_points_at)."""
    scenario = one_phase_scenario(0.4, None)
    assert [not c.is_flight for c in scenario.contact_sets] == [i >= 4 for i in range(11)]
    assert not scenario.contact_points_at(scenario.duration).is_flight
    assert not scenario.contact_points_at(scenario.duration + 1.0).is_flight


def test_phase_ending_at_the_horizon_is_inactive_at_t_k() -> None:
    """A phase whose end is t_K is not active at t_K (the end is exclusive)."""
    scenario = one_phase_scenario(0.0, 1.0)
    assert scenario.contact_sets[-1].is_flight
    assert not scenario.contact_sets[-2].is_flight


@given(
    start=st.integers(0, 40),
    length=st.one_of(st.none(), st.integers(1, 40)),
    now=st.integers(0, 100),
)
def test_lasts_past_means_active_at_some_later_time(start: int, length: int | None, now: int) -> None:
    """Phase.lasts_past(t) holds exactly when the phase is active at some time >= t (on a 0.01 s grid)."""
    phase = Phase(start=start * 0.1, end=None if length is None else (start + length) * 0.1, position=np.zeros(3))
    t = now * 0.05
    later = [t + k * 0.01 for k in range(0, 1000)]
    assert phase.lasts_past(t) == any(phase.is_active(u) for u in later)


def test_straight_line_and_target_follow_their_definitions() -> None:
    """straight_line: x0 at 0, xf at T, the midpoint halfway, held after T; target prefers the reference."""
    walk = load_scenario("walk")
    x0, xf, duration = walk.initial_position, walk.final_position, walk.duration
    assert xf is not None
    line = walk.straight_line(np.array([0.0, duration / 2, duration, duration + 1.0]))
    assert line is not None
    np.testing.assert_allclose(line, [x0, (x0 + xf) / 2, xf, xf], atol=1e-12)
    target = walk.target(1.0)
    assert target is not None and np.allclose(target, walk.straight_line(1.0))
    tracked = load_scenario("fpp-walk")
    assert tracked.reference is not None
    np.testing.assert_allclose(tracked.target(2.0), tracked.reference.at(2.0))


def test_flight_with_max_acceleration_below_g_is_a_valid_scenario_whose_task_cannot_be_done() -> None:
    """jump with max_acceleration 5 m/s^2 parses (the format allows it: a task, not bad input), and its
    infeasibility names the first flight sample, found from the phases independently: the first t_i >= t_1
    at which no contact's phase is active."""
    data = yaml.safe_load(builtin_text("jump"))
    data["com"]["max_acceleration"] = 5.0
    scenario = parse_scenario(data, "low.yaml")
    times = np.arange(1, round(scenario.duration / scenario.dt) + 1) * scenario.dt
    active = [any(p.is_active(t) for c in scenario.contacts for p in c.phases) for t in times]
    first = float(times[active.index(False)])
    reason = scenario.infeasibility
    assert reason is not None and f"first at t = {first:g} s" in reason and "5 m/s^2" in reason
    assert load_scenario("jump").infeasibility is None  # 5 m/s^2 below g in flight is the only trigger
    data["com"]["max_acceleration"] = 9.81
    assert parse_scenario(data, "g.yaml").infeasibility is None


@pytest.mark.parametrize(
    ("edit", "key"),
    [
        (lambda d: d["contacts"][0].__setitem__("friction", None), "contacts[0].friction"),
        (lambda d: d["contacts"][1]["phases"][0].__setitem__("friction", None), "contacts[1].phases[0].friction"),
        (lambda d: d["contacts"][0].__setitem__("max_force", None), "contacts[0].max_force"),
        (lambda d: d["contacts"][0].__setitem__("reach", None), "contacts[0].reach"),
        (lambda d: d["com"].__setitem__("initial_acceleration", None), "com.initial_acceleration"),
        (lambda d: d["com"].__setitem__("final_position", None), "com.final_position"),
    ],
)
def test_null_for_a_key_is_bad_input_at_that_key(edit: Callable[[dict[str, Any]], None], key: str) -> None:
    """The format defines no null: `friction: null` (mu > 0 expected; absent means no limit), and null for
    any other key but a phase's end, is a ScenarioError at that key, not read as the key left out."""
    data = yaml.safe_load(builtin_text("walk"))
    edit(data)
    with pytest.raises(ScenarioError) as error:
        parse_scenario(data, "null.yaml")
    assert (error.value.source, error.value.key) == ("null.yaml", key)
    assert "got null" in error.value.expected


def test_a_phase_end_of_null_is_the_horizon_end() -> None:
    """`end: null` stays the horizon's end (as `contact_times` writes it), the one null the format reads."""
    data = yaml.safe_load(builtin_text("walk"))
    data["contacts"][0]["phases"][-1]["end"] = None
    assert parse_scenario(data, "end.yaml") == load_scenario("walk")


@pytest.mark.parametrize("char", ["\x00", "\n", "\x1b", "\u202e", "\u200f", "\u2028", "\ufeff"])
@pytest.mark.parametrize("where", ["start", "middle", "end"])
def test_a_contact_name_with_a_control_character_is_bad_input(char: str, where: str) -> None:
    """A contact name holding a control, format or line-separator character (NUL, ESC, a right-to-left
    override or mark, U+2028, a BOM) anywhere is a ScenarioError at contacts[j].name naming its code point;
    so is the scenario's name; printable Unicode (é, 足) is accepted."""
    name = {"start": char + "foot", "middle": "fo" + char + "ot", "end": "foot" + char}[where]
    data = yaml.safe_load(builtin_text("walk"))
    data["contacts"][1]["name"] = name
    with pytest.raises(ScenarioError) as error:
        parse_scenario(data, "names.yaml")
    assert error.value.key == "contacts[1].name" and f"U+{ord(char):04X}" in error.value.expected
    data["contacts"][1]["name"] = "walk"
    data["name"] = name
    with pytest.raises(ScenarioError) as error:
        parse_scenario(data, "names.yaml")
    assert error.value.key == "name"
    data["name"], data["contacts"][1]["name"] = "pied-é", "右足"
    assert parse_scenario(data, "names.yaml").contacts[1].name == "右足"


@pytest.mark.parametrize("name", ["walk", "fpp-walk", "jump"])
def test_the_sampled_target_is_the_target_at_the_samples_and_read_only(name: str) -> None:
    """``sampled_target`` (computed once per scenario) is ``target(times)`` bit for bit (the reference, or the
    straight line without one) and cannot be written in place."""
    scenario = builtin(name)
    expected = scenario.target(scenario.times)
    assert expected is not None
    assert scenario.sampled_target is not None
    assert scenario.sampled_target.tobytes() == expected.tobytes()
    with pytest.raises(ValueError):
        scenario.sampled_target[0, 0] = 1.0

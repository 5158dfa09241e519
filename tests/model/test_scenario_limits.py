"""The scenario reader's number rules, bounds and limits on the inputs of issue 9, and validation of
scenarios built in Python by the same rules as files."""

from __future__ import annotations

import copy
import dataclasses
from typing import Any

import numpy as np
import pytest
import yaml

from baloco.exceptions import ScenarioError
from baloco.model import (
    Contact,
    Phase,
    Reference,
    Shape,
    Weights,
    builtin_text,
    load_scenario,
    parse_scenario,
    parse_scenario_text,
)

WALK = builtin_text("walk")
ORIGIN = [0, 0, 0]


def error_of(text: str) -> ScenarioError:
    with pytest.raises(ScenarioError) as info:
        parse_scenario_text(text, source="t.yaml")
    assert info.value.source == "t.yaml"
    return info.value


@pytest.mark.parametrize(
    ("written", "value"),
    [("1e4", 1e4), ("1e-4", 1e-4), ("1.0e4", 1e4), (".5", 0.5), ("+2E3", 2e3), ("013", 13.0), ("0o13", 11.0)],
)
def test_yaml_1_2_numbers(written: str, value: float) -> None:
    """Plain scalars follow the YAML 1.2 core schema: exponents without a dot are numbers, 013 is decimal."""
    scenario = parse_scenario_text(WALK + f"weights: {{slack: {written}}}\n")
    assert scenario.weights.slack == value


@pytest.mark.parametrize("word", ["yes", "no", "on", "off", "y", "Yes"])
def test_yaml_1_1_booleans_are_strings_not_numbers(word: str) -> None:
    """A YAML 1.1 boolean word where a number is expected is an error at that key, quoting the word."""
    error = error_of(WALK.replace("mass: 36.66", f"mass: {word}"))
    assert error.key == "robot.mass" and repr(word) in error.expected


def test_paper_weights_load() -> None:
    """The paper's weights written 1e-4 and 1e4 load as those numbers."""
    weights = parse_scenario_text(WALK + "weights: {tracking: 1, jerk: 1e-4, slack: 1e4}\n").weights
    assert (weights.tracking, weights.jerk, weights.slack) == (1.0, 1e-4, 1e4)


@pytest.mark.parametrize(
    ("change", "key", "phrase"),
    [
        (("mass: 36.66", "mass: 36.66\n  mass: 2"), "robot.mass", "twice"),
        (("mass: 36.66", "mass: 1" + "0" * 400), "robot.mass", "401 digits"),
        (("mass: 36.66", "mass: 1" + "0" * 5000), "robot.mass", "5001 digits"),
        (("mass: 36.66", "mass: 1e400"), "robot.mass", "finite"),
        (("mass: 36.66", "mass: 1e-300"), "robot.mass", "1e-06"),
        (("duration: 4.5", "duration: .inf"), "timing.duration", "finite"),
        (("dt: 0.1", "dt: 1e-12"), "timing.dt", "100,000"),
        (("[0.14, 0.1, 0.0]", "[1e308, 0.1, 0.0]"), "contacts[0].phases[0].position[0]", "10000"),
        (("mass: 36.66", "mass: 36.66\n  gravity: [0, 0, 0]"), "robot.gravity", "nothing can be balanced"),
        (("start: 0.0, end: 0.6", "start: -0.1, end: 0.6"), "contacts[0].phases[0].start", ">= 0"),
        (("start: 1.3, end: 3.2", "start: 1.31, end: 1.35"), "contacts[0].phases[1].start", "contains none"),
        (("mass: 36.66", "mass: !!binary aGk="), "robot.mass", "tagged"),
    ],
)
def test_bad_numbers_and_sizes_are_input_errors(change: tuple[str, str], key: str, phrase: str) -> None:
    """Each input of issue 9's list is a ScenarioError at its key saying what was expected."""
    assert change[0] in WALK
    error = error_of(WALK.replace(*change, 1))
    assert error.key == key and phrase in error.expected, error


@pytest.mark.parametrize(
    ("text", "key", "phrase"),
    [
        (WALK + "1: x\n", "", "string keys"),
        (WALK + "~: x\n", "", "string keys"),
        ("a: &a [*a]\n" + WALK, "a[0]", "self-reference"),
        (WALK + "x: " + "[" * 10_000 + "]" * 10_000 + "\n", None, "nested levels"),
        ("\x00\x01 garbage", "", "valid YAML"),
    ],
)
def test_malformed_documents_are_input_errors(text: str, key: str | None, phrase: str) -> None:
    """Non-string keys, self-referencing aliases, deep nesting and binary garbage are ScenarioErrors."""
    error = error_of(text)
    assert phrase in error.expected and (key is None or error.key == key)


def test_alias_expansion_is_capped_before_building() -> None:
    """A 10^6-leaf alias bomb of a few hundred bytes is rejected by its expanded size."""
    lines = ["a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    lines += [f"a{k}: &a{k} [{', '.join([f'*a{k - 1}'] * 10)}]" for k in range(1, 6)]
    error = error_of("\n".join(lines) + "\n")
    assert "100,000 values" in error.expected and error.key == "a4"


def test_a_directory_is_not_a_scenario(tmp_path: Any) -> None:
    """A directory given as the scenario is named as a directory, not as a missing file."""
    with pytest.raises(ScenarioError, match="directory"):
        load_scenario(tmp_path)


def test_builtins_read_the_numbers_of_their_text() -> None:
    """Every built-in's numbers equal those PyYAML's YAML 1.1 loader reads from the text (they use no
    spelling where the two schemas differ), so the 1.2 reader changed no built-in."""
    for name in ["walk", "walk-hand", "jump", "jump-reach", "stairs", "fpp-walk", "fpp-walk-hand"]:
        raw = yaml.safe_load(builtin_text(name))
        scenario = load_scenario(name)
        assert scenario.mass == raw["robot"]["mass"] and scenario.dt == raw["timing"]["dt"]
        assert scenario.max_acceleration == raw["com"]["max_acceleration"]
        np.testing.assert_array_equal(scenario.initial_position, raw["com"]["initial_position"])
        for contact, listed in zip(scenario.contacts, raw["contacts"], strict=True):
            assert contact.friction == listed.get("friction")
            starts = sorted(phase["start"] for phase in listed["phases"])
            assert [phase.start for phase in contact.phases] == starts
            positions = {tuple(phase["position"]) for phase in listed["phases"]}
            assert {tuple(phase.position) for phase in contact.phases} == positions


# --- Python construction follows the file's rules --------------------------------------------


def test_a_python_scenario_equals_the_parsed_one_with_lists() -> None:
    """Lists and tuples where arrays are expected are coerced: a scenario rebuilt from lists has the
    contact points of the file's."""
    walk = load_scenario("walk")
    contacts = tuple(
        Contact(
            c.name,
            Shape("rectangle", size=list(c.shape.size or ())),  # type: ignore[arg-type]
            list(c.normal),  # type: ignore[arg-type]
            c.friction,
            [Phase(p.start, p.end, p.position.tolist()) for p in c.phases],  # type: ignore[arg-type]
        )
        for c in walk.contacts
    )
    rebuilt = dataclasses.replace(walk, contacts=contacts, initial_position=[0.14, 0.0, 0.6])  # type: ignore[arg-type]
    assert isinstance(rebuilt.initial_position, np.ndarray)
    for a, b in zip(rebuilt.contact_sets, walk.contact_sets, strict=True):
        np.testing.assert_array_equal(a.points, b.points)


def test_python_normal_is_normalised_like_the_parser() -> None:
    """A normal [0, 0, 2] becomes [0, 0, 1] in Python as in a file."""
    contact = Contact("foot", Shape("point"), [0, 0, 2], None, (Phase(0.0, None, [0, 0, 0]),))  # type: ignore[arg-type]
    np.testing.assert_array_equal(contact.normal, [0.0, 0.0, 1.0])


@pytest.mark.parametrize(
    ("build", "key", "phrase"),
    [
        (lambda: Phase(0.0, None, [0, 0]), "position", "3"),
        (lambda: Phase(-1.0, None, [0, 0, 0]), "start", ">= 0"),
        (lambda: Phase(0.5, 0.2, [0, 0, 0]), "end", "after start"),
        (lambda: Shape("rectangle", size=(0.2, -0.1)), "rectangle[1]", "> 0"),
        (lambda: Shape("points", offsets=[[0, 0]]), "points[0]", "3"),
        (
            lambda: Contact(
                "c", Shape("point"), [0, 0, 1], None, (Phase(0, 1, [0, 0, 0]), Phase(0.5, None, [0, 0, 0]))
            ),
            "phases[1].start",
            "overlap",
        ),
        (lambda: Contact("c", Shape("point"), [0, 0, 0], None, ()), "normal", "non-zero"),
        (lambda: Weights(slack=0.0), "weights.slack", "> 0"),
        (lambda: Reference([0.0, 0.0], [[0, 0, 0], [0, 0, 0]]), "reference.waypoints[1].t", "increasing"),
    ],
)
def test_python_parts_raise_the_parsers_errors(build: Any, key: str, phrase: str) -> None:
    """Each part built in Python raises a ScenarioError from "<memory>" at the format's key."""
    with pytest.raises(ScenarioError) as info:
        build()
    assert info.value.source == "<memory>" and info.value.key == key and phrase in info.value.expected


@pytest.mark.parametrize(
    ("field", "value", "key"),
    [("mass", -1.0, "robot.mass"), ("gravity", [0, 0, 0], "robot.gravity"), ("dt", 1e-12, "timing.dt")],
)
def test_python_scenario_messages_equal_the_files(field: str, value: Any, key: str) -> None:
    """Scenario(...) in Python and the same value in a file give the same message at the same key."""
    walk = load_scenario("walk")
    with pytest.raises(ScenarioError) as in_python:
        dataclasses.replace(walk, source="<memory>", **{field: value})
    data = yaml.safe_load(WALK)
    section = {"mass": "robot", "gravity": "robot", "dt": "timing"}[field]
    data = copy.deepcopy(data)
    data[section][field] = value
    with pytest.raises(ScenarioError) as in_file:
        parse_scenario(data, source="f.yaml")
    assert in_python.value.key == in_file.value.key == key
    assert in_python.value.expected == in_file.value.expected


def test_a_scenario_with_its_source_reports_it() -> None:
    """A Scenario built with a source names it in its errors."""
    with pytest.raises(ScenarioError) as info:
        dataclasses.replace(load_scenario("walk"), max_acceleration="fast")
    assert info.value.source == "builtin:walk" and info.value.key == "com.max_acceleration"


def test_scenario_type_checks_its_parts() -> None:
    """A contact that is not a Contact is named by its index."""
    with pytest.raises(ScenarioError) as info:
        dataclasses.replace(load_scenario("walk"), contacts=({"name": "x"},))
    assert info.value.key == "contacts[0]"

"""The compiled schema test (baloco.model.schema) against jsonschema's draft 2020-12 validator on the project's
two schemas."""

from __future__ import annotations

import copy
from functools import cache
from importlib import resources
from typing import Any

import jsonschema
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import baloco
from baloco.model import load_scenario
from baloco.model.parse import _SCHEMA as SCENARIO_SCHEMA
from baloco.model.schema import compile_schema, json_equal
from baloco.model.yaml12 import read_yaml
from baloco.trajectory.io import SCHEMA as TRAJECTORY_SCHEMA
from baloco.trajectory.io import to_dict
from builders import examples

_SPECIAL = [0, 0.0, -0.0, 1, 1.0, -1, 1e-9, True, False, None, "", "x", [], {}, [0, 0, 0], [0.0, 1.0], [1, 2, 3, 4]]
_SPECIAL += ["finite-difference", "jerk", "balanced", "not_balanced", "converged", "points", "rectangle", [[0, 0, 1]]]
_SPECIALS = st.sampled_from(_SPECIAL)
_JSON = st.recursive(
    st.one_of(_SPECIALS, _SPECIALS, _SPECIALS, st.floats(), st.integers(), st.text(max_size=6)),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner, max_size=3),
    max_leaves=8,
)


@cache
def _scenario_documents() -> list[Any]:
    """The built-in scenario files, as read from YAML."""
    folder = resources.files("baloco.model").joinpath("data/scenarios")
    files = sorted((entry for entry in folder.iterdir() if entry.name.endswith(".yaml")), key=lambda e: e.name)
    return [read_yaml(entry.read_text(), entry.name) for entry in files]


@cache
def _trajectory_document() -> Any:
    return to_dict(baloco.solve(load_scenario("walk"), "aqp", terminal=False))


def _paths(node: Any, path: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every node's path from the root, the root's included."""
    children = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    return [path, *(deeper for key, child in children for deeper in _paths(child, (*path, key)))]


def _edited(document: Any, data: st.DataObject) -> Any:
    """``document`` with one node (any of them, equally likely) replaced (by null, the value most keys refuse, or
    any JSON value), removed or added to."""
    edited = copy.deepcopy(document)
    path = data.draw(st.sampled_from(_paths(edited)))
    action = data.draw(st.sampled_from(["replace", "null", "remove", "add"]))
    if not path:
        return data.draw(_JSON) if action == "replace" else edited
    parent = edited
    for key in path[:-1]:
        parent = parent[key]
    key = path[-1]
    if action in ("replace", "null"):
        parent[key] = data.draw(_JSON) if action == "replace" else None
    elif action == "remove":
        del parent[key]
    elif isinstance(parent, dict):
        parent[data.draw(st.text(max_size=6) | st.sampled_from(sorted(parent)))] = data.draw(_JSON)
    else:
        parent.insert(data.draw(st.integers(0, len(parent))), data.draw(_JSON))
    return edited


@pytest.mark.parametrize("schema", [SCENARIO_SCHEMA, TRAJECTORY_SCHEMA], ids=["scenario", "trajectory"])
def test_the_projects_documents_are_valid(schema: dict[str, Any]) -> None:
    """Every built-in scenario, and a planned walk's trajectory file, is valid for both the compiled test and
    jsonschema."""
    documents = _scenario_documents() if schema is SCENARIO_SCHEMA else [_trajectory_document()]
    valid = compile_schema(schema)
    assert all(valid(document) and jsonschema.Draft202012Validator(schema).is_valid(document) for document in documents)


@settings(max_examples=examples(400))
@given(st.data())
def test_edited_scenarios_are_judged_as_jsonschema_judges_them(data: st.DataObject) -> None:
    """A built-in scenario with one node replaced, removed or added is valid for the compiled test exactly when it
    is valid for jsonschema."""
    document = _edited(data.draw(st.sampled_from(_scenario_documents())), data)
    expected = jsonschema.Draft202012Validator(SCENARIO_SCHEMA).is_valid(document)
    assert compile_schema(SCENARIO_SCHEMA)(document) == expected


@settings(max_examples=examples(400))
@given(st.data())
def test_edited_trajectories_are_judged_as_jsonschema_judges_them(data: st.DataObject) -> None:
    """A trajectory file with one node replaced, removed or added is valid for the compiled test exactly when it
    is valid for jsonschema."""
    document = _edited(_trajectory_document(), data)
    expected = jsonschema.Draft202012Validator(TRAJECTORY_SCHEMA).is_valid(document)
    assert compile_schema(TRAJECTORY_SCHEMA)(document) == expected


@settings(max_examples=examples(300))
@given(_JSON, _JSON)
@example(True, 1)
@example(0, False)
@example([1.0], [True])
@example({"a": 1}, {"a": 1.0})
def test_json_equal_is_jsonschemas_enum(a: Any, b: Any) -> None:
    """Two JSON values are equal for json_equal exactly when jsonschema's ``enum`` accepts one given the other
    (booleans apart from numbers)."""
    assert json_equal(a, b) == jsonschema.Draft202012Validator({"enum": [b]}).is_valid(a)


def test_a_keyword_it_does_not_know_is_refused() -> None:
    """A schema with a keyword outside the known ones (``pattern``) or a $ref outside its $defs is refused when
    compiled, not judged wrongly."""
    with pytest.raises(ValueError, match="pattern"):
        compile_schema({"type": "string", "pattern": "^a"})
    with pytest.raises(ValueError, match=r"\$ref"):
        compile_schema({"$ref": "other.json#/x"})


@pytest.mark.parametrize("path", [("t", 3), ("com", 2, 1), ("alpha", 0, 0), ("gravity", 2), ("mass",)])
@pytest.mark.parametrize("value", [True, False, "1.0", None])
def test_a_boolean_string_or_null_among_a_trajectorys_numbers_is_refused(path: tuple[Any, ...], value: Any) -> None:
    """A boolean, a numeric string or null where the trajectory format has a number is invalid for jsonschema and
    for the compiled test (JSON Schema's numbers exclude booleans)."""
    document = copy.deepcopy(_trajectory_document())
    parent = document
    for key in path[:-1]:
        parent = parent[key]
    parent[path[-1]] = value
    assert not jsonschema.Draft202012Validator(TRAJECTORY_SCHEMA).is_valid(document)
    assert not compile_schema(TRAJECTORY_SCHEMA)(document)


@pytest.mark.parametrize("key", ["mass", "dt"])
@pytest.mark.parametrize("value", [0, 0.0, -1.0, 1e-12])
def test_an_exclusive_bound_is_judged_as_jsonschema_judges_it(key: str, value: float) -> None:
    """A trajectory's mass and dt at, below and just above their exclusive minimum 0 are valid for the compiled
    test exactly when they are for jsonschema (valid only above 0)."""
    document = copy.deepcopy(_trajectory_document())
    document[key] = value
    expected = jsonschema.Draft202012Validator(TRAJECTORY_SCHEMA).is_valid(document)
    assert expected == (value > 0)
    assert compile_schema(TRAJECTORY_SCHEMA)(document) == expected

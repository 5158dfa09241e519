"""Fuzzing the scenario reader: mutated built-in scenarios only ever raise ScenarioError.

2,100 inputs in all (1,000 mappings, 1,000 texts, 100 valid respellings), about 10 s on one core:
marked slow to keep the fast loop under its 30 s budget; the full suite (CI) runs it.
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from baloco.exceptions import ScenarioError
from baloco.model import Scenario, builtin_names, builtin_text, parse_scenario, parse_scenario_text
from baloco.model.yaml12 import read_yaml
from builders import examples

TEXTS = {name: builtin_text(name) for name in builtin_names()}
DATA = {name: read_yaml(text, name) for name, text in TEXTS.items()}
FUZZ = settings(max_examples=examples(1000), deadline=None, suppress_health_check=[HealthCheck.too_slow], database=None)


def _self_list() -> list[Any]:
    loop: list[Any] = []
    loop.append(loop)
    return loop


def _deep(depth: int) -> list[Any]:
    value: list[Any] = []
    for _ in range(depth):
        value = [value]
    return value


NASTY_VALUES: list[Any] = [
    10**400, -(10**400), 2**64, 1e308, -1e308, 5e-324, 1e-300, float("inf"), float("nan"), 0, -1, 0.0,
    True, None, "yes", "1e4", "", b"\x00\xff", [], [1, 2], [0.0, 0.0, 0.0], [1e308, 0, 0], [10**400, 0, 0],
    ["x", 0, 0], [True, 0, 0], {}, {1: "x"}, {None: 1}, {"unknown": 1}, _self_list(), _deep(10_000),
    np.array([1.0, 2.0]), np.array([np.nan, 0.0, 0.0]), (0.1, 0.2, 0.3), {"t": 0.0}, object(),
]  # fmt: skip

NASTY_TEXT = [
    "1" + "0" * 400, "-1" + "0" * 5000, "1e999", "-1e999", ".inf", "-.inf", ".nan", "yes", "no", "on", "off",
    "013", "0o13", "0x1F", "~", "null", "[]", "{}", "[1, 2]", "!!binary aGk=", "2015-01-01", "&a [*a]",
    "*undefined", "'text'", "1_000", "0.", ".5", "-2E3", "1e-320", "[" * 5000 + "]" * 5000, "{1: x}", "{~: 1}",
    "\x00", "\ufffe", "- a\n- b", "@", "%", "|\n  block", "!custom 1", "? [a]\n: b",
]  # fmt: skip

NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?![\w.])")


def key_paths(data: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every path to a value in ``data`` (mappings and lists), down to the scenario format's depth."""
    out = [prefix]
    if len(prefix) >= 7:
        return out
    if isinstance(data, dict):
        for key, value in data.items():
            out += key_paths(value, (*prefix, key))
    elif isinstance(data, list):
        for index, value in enumerate(data):
            out += key_paths(value, (*prefix, index))
    return out


def copy_tree(data: Any, depth: int = 0) -> Any:
    """A copy of the mappings and lists of ``data`` down to the format's depth (deeper values shared)."""
    if depth >= 7:
        return data
    if isinstance(data, dict):
        return {key: copy_tree(value, depth + 1) for key, value in data.items()}
    if isinstance(data, list):
        return [copy_tree(value, depth + 1) for value in data]
    return data


def replace_at(data: Any, path: tuple[Any, ...], value: Any) -> Any:
    if not path:
        return value
    out = copy_tree(data)
    target = out
    for part in path[:-1]:
        target = target[part]
    target[path[-1]] = value
    return out


def only_scenario_errors(load: Any) -> Scenario | None:
    """Run ``load``; a ScenarioError is a pass, any other exception escapes and fails the test."""
    try:
        scenario = load()
    except ScenarioError as error:
        assert error.expected and isinstance(error.key, str) and isinstance(error.source, str)
        return None
    assert isinstance(scenario, Scenario)
    return scenario


@st.composite
def mutated_data(draw: st.DrawFn) -> Any:
    data = DATA[draw(st.sampled_from(sorted(DATA)))]
    for _ in range(draw(st.integers(1, 3))):
        paths = key_paths(data)
        path = draw(st.sampled_from(paths))
        action = draw(st.sampled_from(["value", "delete", "add", "scale"]))
        if action == "value" or not path:
            data = replace_at(data, path, draw(st.sampled_from(NASTY_VALUES)))
        elif action == "delete":
            data = copy_tree(data)
            parent = data
            for part in path[:-1]:
                parent = parent[part]
            del parent[path[-1]]
        elif action == "add":
            parent = data
            for part in path[:-1]:
                parent = parent[part]
            if isinstance(parent, dict):
                data = replace_at(data, (*path[:-1], draw(st.sampled_from(["extra", 7, None, path[-1]]))), 1.0)
        else:
            factor = draw(st.sampled_from([-1.0, 1e-9, 1e9, 1e300, 0.5]))
            old = data
            for part in path:
                old = old[part]
            if isinstance(old, float) or (isinstance(old, int) and not isinstance(old, bool) and old.bit_length() < 64):
                data = replace_at(data, path, old * factor)
    return data


@st.composite
def mutated_text(draw: st.DrawFn) -> str:
    text = TEXTS[draw(st.sampled_from(sorted(TEXTS)))]
    for _ in range(draw(st.integers(1, 3))):
        action = draw(st.sampled_from(["number", "insert", "bytes", "line", "truncate"]))
        numbers = list(NUMBER.finditer(text))
        if action == "number" and numbers:
            match = draw(st.sampled_from(numbers))
            text = text[: match.start()] + draw(st.sampled_from(NASTY_TEXT)) + text[match.end() :]
        elif action == "insert":
            at = draw(st.integers(0, len(text)))
            text = text[:at] + draw(st.sampled_from(NASTY_TEXT)) + text[at:]
        elif action == "bytes":
            at = draw(st.integers(0, len(text)))
            text = text[:at] + draw(st.binary(min_size=1, max_size=8)).decode("latin-1") + text[at:]
        elif action == "line":
            line = draw(
                st.sampled_from(
                    [
                        "robot: {mass: 1}",
                        "1: x",
                        "~: x",
                        "a: &a [*a]",
                        "name: twice",
                        "timing: {dt: 1e-12, duration: 1}",
                    ]
                )
            )
            text = text + "\n" + line + "\n"
        else:
            text = text[: draw(st.integers(0, len(text)))]
    return text


@pytest.mark.slow
@FUZZ
@given(mutated_data())
def test_mutated_mappings_raise_only_scenario_errors(data: Any) -> None:
    """parse_scenario on a built-in mapping with nasty values, deleted or added keys raises only ScenarioError."""
    only_scenario_errors(lambda: parse_scenario(data, source="fuzz"))


@pytest.mark.slow
@FUZZ
@given(mutated_text())
def test_mutated_texts_raise_only_scenario_errors(text: str) -> None:
    """Reading a built-in's text with nasty scalars, garbage, aliases, bad keys or cuts raises only ScenarioError."""
    only_scenario_errors(lambda: parse_scenario_text(text, source="fuzz.yaml"))


def respell(number: str, style: int) -> str:
    """The same number written another YAML 1.2 way."""
    scientific = np.format_float_scientific(float(number), unique=True)
    return [scientific, scientific.upper(), number if number.startswith("-") else f"+{number}", repr(float(number))][
        style
    ]


@pytest.mark.slow
@settings(max_examples=examples(100), deadline=None, database=None)
@given(st.sampled_from(sorted(TEXTS)), st.data())
def test_respelled_numbers_load_to_the_same_scenario(name: str, data: st.DataObject) -> None:
    """A valid mutation (numbers respelled as 1.4e-01, 1.4E-01, +0.14) loads to the scenario of the original text."""
    text = TEXTS[name]
    matches = list(NUMBER.finditer(text))
    chosen = data.draw(st.sets(st.integers(0, len(matches) - 1), min_size=1, max_size=8))
    style = data.draw(st.integers(0, 3))
    out, last = [], 0
    for k, match in enumerate(matches):
        if k in chosen:
            out += [text[last : match.start()], respell(match.group(), style)]
            last = match.end()
    respelled = parse_scenario_text("".join(out) + text[last:], source=name, default_name=name)
    original = parse_scenario_text(text, source=name, default_name=name)
    assert respelled.mass == original.mass and respelled.dt == original.dt
    assert respelled.duration == original.duration and respelled.max_acceleration == original.max_acceleration
    np.testing.assert_array_equal(respelled.initial_position, original.initial_position)
    for a, b in zip(respelled.contact_sets, original.contact_sets, strict=True):
        np.testing.assert_array_equal(a.points, b.points)
        np.testing.assert_array_equal(a.friction, b.friction)

"""The scenario builder and save_scenario: validation as the parser's, and a round trip to an equal scenario."""

from __future__ import annotations

import csv
import dataclasses
import io
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import baloco
from baloco.cli import main
from baloco.exceptions import ScenarioError
from baloco.model import builtin_names, parse_scenario_text
from builders import builtin


def _equal(a: Any, b: Any) -> bool:
    """Structural equality of model objects: dataclass fields recursively, arrays exactly."""
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        if type(a) is not type(b):
            return False
        return all(_equal(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a) if f.compare)
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return bool(np.shape(a) == np.shape(b) and np.array_equal(np.asarray(a), np.asarray(b)))
    if isinstance(a, tuple | list):
        return len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    return bool(a == b)


def _roundtrip(scenario: baloco.Scenario, folder: Path) -> baloco.Scenario:
    path = folder / "s.yaml"
    baloco.save_scenario(scenario, path)
    return baloco.load_scenario(path)


@pytest.mark.parametrize("name", builtin_names())
def test_builtin_round_trip(name: str, tmp_path: Path) -> None:
    """Every built-in scenario saved with save_scenario loads back to a scenario that is ``==`` to it (with
    the same hash), as the field-by-field comparison finds (the source aside, which is where it came from)."""
    scenario = builtin(name)
    loaded = _roundtrip(scenario, tmp_path)
    assert loaded == scenario and hash(loaded) == hash(scenario)
    if scenario.robot is not None:  # the same robot, its relative paths read from another folder
        loaded = dataclasses.replace(loaded, robot=scenario.robot)
    assert _equal(dataclasses.replace(loaded, source=scenario.source), scenario)


def test_scenarios_differing_in_one_array_value_are_not_equal() -> None:
    """``==`` compares arrays by value: moving one phase by 1 mm, or the initial CoM by 1e-12 m, makes the
    scenario unequal; an equal copy built anew is equal, and ``==`` never raises."""
    scenario = baloco.load_scenario("walk")
    phase = scenario.contact("left_foot").phases[1]
    moved = scenario.move_phase("left_foot", 1, position=phase.position + np.array([0.001, 0.0, 0.0]))
    assert moved != scenario and scenario != moved
    nudged = dataclasses.replace(scenario, initial_position=scenario.initial_position + np.array([0.0, 0.0, 1e-12]))
    assert nudged != scenario
    assert dataclasses.replace(scenario, initial_position=list(scenario.initial_position)) == scenario
    assert scenario != "walk"


coordinate = st.floats(-5.0, 5.0, allow_nan=False)
vector = st.tuples(coordinate, coordinate, coordinate)


@st.composite
def scenarios(draw: st.DrawFn) -> baloco.Scenario:
    dt = draw(st.sampled_from([0.05, 0.1, 0.2]))
    k = draw(st.integers(2, 30))
    contacts = []
    for j in range(draw(st.integers(0, 3))):
        kind = draw(st.sampled_from(["foot", "hand", "grasp"]))
        if kind == "foot":
            contact = baloco.foot(f"c{j}", size=(draw(st.floats(0.01, 1.0)), draw(st.floats(0.01, 1.0))))
        else:
            contact = baloco.hand(
                f"c{j}",
                normal=draw(vector.filter(lambda v: float(np.linalg.norm(v)) > 1e-3)),
                friction=draw(st.one_of(st.none(), st.floats(0.1, 2.0))),
                grasp=kind == "grasp",
                max_force=draw(st.floats(1.0, 1e4)) if kind == "grasp" else None,
            )
        start = 0.0
        for _ in range(draw(st.integers(1, 3))):
            end = draw(st.one_of(st.none(), st.floats(start + dt, start + 2.0)))  # covers a sample
            contact = contact.phase(start, end, position=draw(vector), yaw=draw(st.floats(-3.0, 3.0)))
            if end is None:
                break
            start = end + draw(st.floats(0.0, 1.0))
            if start > k * dt:
                break
        contacts.append(contact)
    return baloco.Scenario.build(
        mass=draw(st.floats(0.1, 500.0)),
        dt=dt,
        duration=k * dt,
        com=draw(vector),
        final_com=draw(st.one_of(st.none(), vector)),
        com_velocity=draw(vector),
        max_acceleration=draw(st.floats(10.0, 50.0)),  # at least |g|: drawn phases may leave flight samples
        contacts=contacts,
        name="random",
        description=draw(st.text(max_size=20)),
    )


@pytest.mark.slow
@given(scenarios())
def test_builder_round_trip(scenario: baloco.Scenario) -> None:
    """Any scenario the builder accepts, written by save_scenario and read by the YAML reader, is ``==`` to it
    (same hash), as the field-by-field comparison finds (README: it loads back to an equal scenario)."""
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        loaded = _roundtrip(scenario, Path(folder))
    assert loaded == scenario and hash(loaded) == hash(scenario)
    assert _equal(dataclasses.replace(loaded, source=scenario.source), scenario)


def test_builder_errors_match_the_parser() -> None:
    """A bad value gives the same key path and message from the builder as from a YAML file."""
    scenario = baloco.Scenario.build(
        mass=30.0, dt=0.1, duration=1.0, com=[0, 0, 0.6], contacts=[baloco.foot("f").phase(0.0, position=[0, 0, 0])]
    )
    with pytest.raises(ScenarioError) as built:
        scenario.with_mass(0.0)
    text = (
        "robot: {mass: 0.0}\ntiming: {dt: 0.1, duration: 1.0}\ncom: {initial_position: [0, 0, 0.6], "
        "max_acceleration: 5.0}\ncontacts: [{name: f, shape: {rectangle: [0.283, 0.1045]}, phases: "
        "[{start: 0.0, position: [0, 0, 0]}]}]\n"
    )
    with pytest.raises(ScenarioError) as parsed:
        parse_scenario_text(text)
    assert (built.value.key, built.value.expected) == (parsed.value.key, parsed.value.expected)


def test_move_phase_moves_the_contact_points() -> None:
    """move_phase changes only that phase: the contact points of a sample in it move by the offset."""
    scenario = baloco.load_scenario("walk")
    phase = scenario.contact("left_foot").phases[1]
    moved = scenario.move_phase("left_foot", 1, position=phase.position + np.array([0, 0.05, 0]))
    i = round(phase.start / scenario.dt)
    before, after = scenario.contact_sets[i], moved.contact_sets[i]
    mine = np.array([n == "left_foot" for n in before.names])
    assert np.allclose(after.points[mine] - before.points[mine], [0, 0.05, 0])
    assert np.array_equal(after.points[~mine], before.points[~mine])
    with pytest.raises(ScenarioError, match=r"contacts\[0\]\.phases\[1\]"):
        scenario.move_phase("left_foot", 1, end=-1.0)


@pytest.mark.parametrize("index", [3, -4, 10])
def test_move_phase_with_no_such_phase_is_a_scenario_error(index: int) -> None:
    """move_phase with an index outside the contact's phases raises ScenarioError (not IndexError) with the
    scenario's source, the key contacts[j].phases and the valid range; left_foot of walk has 3 phases."""
    scenario = baloco.load_scenario("walk")
    assert len(scenario.contact("left_foot").phases) == 3
    with pytest.raises(ScenarioError) as error:
        scenario.move_phase("left_foot", index, position=[0.0, 0.0, 0.0])
    assert (error.value.source, error.value.key) == ("builtin:walk", "contacts[0].phases")
    assert "[-3, 3)" in error.value.expected and repr(index) in error.value.expected


@pytest.mark.slow
@pytest.mark.parametrize("method", ["aqp", "fppsca"])
def test_export_csv_reads_back(method: str, tmp_path: Path) -> None:
    """baloco export --format csv: read back with the csv module, each column equals the trajectory's
    array (empty cells exactly where a finite-difference plan has no acceleration)."""
    out = tmp_path / "t.json"
    assert main(["solve", "walk-hand", "--method", method, "--quiet", "--out", str(out)]) == 0
    assert main(["export", str(out), "--format", "csv", "--out", str(tmp_path / "t.csv")]) == 0
    trajectory = baloco.Trajectory.load(out)
    rows = list(csv.reader(io.StringIO((tmp_path / "t.csv").read_text())))
    header, body = rows[0], rows[1:]
    assert len(body) == len(trajectory.t)
    column = {name: [float(r[k]) if r[k] else None for r in body] for k, name in enumerate(header)}
    assert column["t [s]"] == pytest.approx(trajectory.t.tolist(), abs=0)
    assert column["com_velocity_y [m/s]"] == pytest.approx(trajectory.com_velocity[:, 1].tolist(), abs=0)
    rows_a = len(trajectory.com_acceleration)
    assert column["com_acceleration_z [m/s^2]"][:rows_a] == pytest.approx(trajectory.com_acceleration[:, 2].tolist())
    assert all(v is None for v in column["com_acceleration_z [m/s^2]"][rows_a:])
    hand = np.array([[column[f"right_hand_f{axis} [N]"][i] for axis in "xyz"] for i in range(rows_a)], dtype=float)
    expected = np.zeros((rows_a, 3))
    for i, (names, points, alpha) in enumerate(
        zip(trajectory.contact_names, trajectory.contact_points, trajectory.alpha, strict=True)
    ):
        for name, c, a in zip(names, points, alpha, strict=True):
            if name == "right_hand":
                expected[i] += a * (trajectory.com[i] - c)
    assert np.allclose(hand, expected, atol=1e-9)


def test_every_option_states_default_and_unit() -> None:
    """Every option of every command states its default (or is a flag or required), and every numeric
    option of a physical quantity states a unit in brackets."""
    import argparse

    from baloco.cli import parser

    root = parser()
    commands = next(a for a in root._actions if isinstance(a, argparse._SubParsersAction)).choices
    dimensionless = {"seed", "subproblems", "max_subproblems", "repeats"}
    for name, command in commands.items():
        formatter = command._get_formatter()
        for action in command._actions:
            if not action.option_strings or action.dest == "help":
                continue
            text = formatter._expand_help(action) if action.help else ""
            flag = action.nargs == 0
            assert flag or action.required or "default" in text.lower(), (name, action.dest, text)
            if action.type in (float,) and action.dest not in dimensionless:
                assert "[" in text, (name, action.dest, text)

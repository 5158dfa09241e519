"""The trajectory file format (baloco-trajectory/1): round trip, contract keys and shapes, bad files."""

from __future__ import annotations

import copy
import dataclasses
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

from baloco.exceptions import TrajectoryFormatError
from baloco.trajectory import (
    ClosedLoopDetails,
    Details,
    Discretization,
    Iteration,
    JerkPlanDetails,
    Push,
    SolverHistory,
    Status,
    StopRows,
    Task,
    Terminal,
    Termination,
    Trajectory,
    Verdict,
)
from builders import builtin

REQUIRED = {
    "format", "scenario", "method", "discretization", "status", "mass", "gravity", "dt", "t", "com",
    "com_velocity", "com_acceleration", "contact_points", "contact_names", "alpha", "iterations",
    "solve_seconds", "balance",
}  # fmt: skip
DOCUMENTED_OPTIONAL = {"termination", "message", "contact_forces"}

finite = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)
maybe_finite = st.one_of(finite, st.just(math.nan))
names = st.text(alphabet="abcdefghij_", min_size=1, max_size=8)


def rows(draw: st.DrawFn, n: int) -> NDArray[np.float64]:
    return np.array([[draw(finite) for _ in range(3)] for _ in range(n)], dtype=float).reshape(n, 3)


@st.composite
def trajectories(draw: st.DrawFn) -> Trajectory:
    """Any trajectory the format can hold: K intervals, either discretization, contact lists of any length."""
    k = draw(st.integers(1, 5))
    discretization = draw(st.sampled_from(list(Discretization)))
    acceleration_rows = k if discretization is Discretization.FINITE_DIFFERENCE else k + 1
    counts = [draw(st.integers(0, 3)) for _ in range(acceleration_rows)]
    dt = draw(st.floats(1e-3, 1.0))
    residuals = draw(
        st.one_of(
            st.none(),
            st.lists(st.one_of(finite, st.just(math.inf)), min_size=acceleration_rows, max_size=acceleration_rows),
        )
    )
    other_keys = draw(
        st.dictionaries(
            st.sampled_from(["note", "tool", "custom_rows"]),
            st.one_of(st.lists(finite, max_size=3), st.dictionaries(names, finite, max_size=2), names),
            max_size=2,
        )
    )
    jerk_plan = None
    if draw(st.booleans()):
        jerk_plan = JerkPlanDetails(
            com_jerk=rows(draw, k),
            reference=rows(draw, k + 1),
            slacks=np.array([draw(maybe_finite) for _ in range(k + 1)]),
            objective=draw(maybe_finite),
            facets=draw(st.sampled_from(["hull", "paper"])),
            facet_counts=np.array([draw(st.integers(0, 9)) for _ in range(k + 1)], dtype=np.int64),
            initial_guess=draw(st.sampled_from(["reference", "array"])),
            solver_builds=draw(st.integers(1, 4)),
        )
    closed_loop = None
    if draw(st.booleans()):
        periods = draw(st.integers(0, 3))
        closed_loop = ClosedLoopDetails(
            method=draw(st.sampled_from(["aqp", "open-loop:fppsca"])),
            horizon=draw(st.floats(0.1, 3.0)),
            control_period=dt,
            periods=periods,
            warm_start=draw(st.booleans()),
            fell=draw(st.booleans()),
            fall_time=draw(st.one_of(st.none(), st.floats(0.0, 10.0))),
            fall_reason=draw(names),
            solve_seconds=np.array([draw(st.floats(0.0, 1.0)) for _ in range(periods)]),
            subproblems=np.array([draw(st.integers(0, 9)) for _ in range(periods)], dtype=np.int64),
            plan_balanced=tuple(draw(st.sampled_from([True, False, None])) for _ in range(periods)),
            commanded_acceleration=rows(draw, periods),
            realized_acceleration=rows(draw, periods),
            shortfall=np.array([draw(finite) for _ in range(periods)]),
            true_com=rows(draw, periods + 1),
            true_velocity=rows(draw, periods + 1),
            pushes=tuple(Push(draw(st.floats(0.0, 5.0)), rows(draw, 1)[0]) for _ in range(draw(st.integers(0, 2)))),
            mass_error=draw(st.floats(-0.5, 0.5)),
            noise=draw(st.floats(0.0, 0.1)),
            seed=draw(st.integers(0, 99)),
            row_position_offset=draw(st.one_of(st.none(), st.floats(0.0, 0.1))),
        )
    task = draw(
        st.one_of(
            st.none(),
            st.builds(Task, st.booleans(), st.tuples(names), st.lists(names, max_size=2).map(tuple)),
        )
    )
    terminal = None
    if draw(st.booleans()):
        n = draw(st.integers(1, 3))
        stop = StopRows(np.arange(n) * dt, rows(draw, n), rows(draw, n), rows(draw, n)) if draw(st.booleans()) else None
        terminal = Terminal(stop is not None, stop, draw(st.sampled_from(["", "no continuation"])))
    return Trajectory(
        scenario=draw(names),
        method=draw(st.sampled_from(["aqp", "fppsca", "mpc"])),
        discretization=discretization,
        mass=draw(st.floats(0.1, 200.0)),
        gravity=np.array([0.0, 0.0, -draw(st.floats(0.0, 20.0))]),
        dt=dt,
        t=np.arange(k + 1) * dt,
        com=rows(draw, k + 1),
        com_velocity=rows(draw, k + 1),
        com_acceleration=rows(draw, acceleration_rows),
        contact_points=[rows(draw, n) for n in counts],
        contact_names=[[draw(names) for _ in range(n)] for n in counts],
        alpha=[np.array([draw(st.floats(0.0, 1e4)) for _ in range(n)], dtype=float) for n in counts],
        verdict=Verdict(
            status=draw(st.sampled_from(list(Status))),
            max_residual=draw(maybe_finite),
            unbalanced_times=tuple(sorted(draw(st.lists(st.floats(0.0, 10.0), max_size=3)))),
            residuals=None if residuals is None else np.array(residuals, dtype=float),
            task=task,
            terminal=terminal,
        ),
        solver=SolverHistory(
            iterations=tuple(
                Iteration(
                    draw(maybe_finite),
                    draw(maybe_finite),
                    draw(st.floats(0.0, 10.0)),
                    draw(st.sampled_from(["", "alpha", "com"])),
                )
                for _ in range(draw(st.integers(0, 4)))
            ),
            termination=draw(st.sampled_from(list(Termination))),
            message=draw(st.text(max_size=20)),
            seconds=draw(st.floats(0.0, 100.0)),
        ),
        details=Details(jerk_plan=jerk_plan, closed_loop=closed_loop, other_keys=other_keys),
    )


def same_number(a: float, b: float) -> bool:
    return (math.isnan(a) and math.isnan(b)) or a == b


def assert_same(loaded: Trajectory, original: Trajectory) -> None:
    for key in (
        "scenario",
        "method",
        "discretization",
        "status",
        "mass",
        "dt",
    ):
        assert getattr(loaded, key) == getattr(original, key), key
    assert loaded.solver.seconds == original.solver.seconds
    assert loaded.solver.termination == original.solver.termination
    assert loaded.solver.message == original.solver.message
    for key in ("gravity", "t", "com", "com_velocity", "com_acceleration"):
        np.testing.assert_array_equal(getattr(loaded, key), getattr(original, key), err_msg=key)
    assert len(loaded.contact_points) == len(original.contact_points)
    for a, b in zip(loaded.contact_points, original.contact_points, strict=True):
        np.testing.assert_array_equal(a, b)
        assert a.shape == b.shape
    assert loaded.contact_names == original.contact_names
    for a, b in zip(loaded.alpha, original.alpha, strict=True):
        np.testing.assert_array_equal(a, b)
    assert len(loaded.solver.iterations) == len(original.solver.iterations)
    for a, b in zip(loaded.solver.iterations, original.solver.iterations, strict=True):
        assert same_number(a.objective, b.objective) and same_number(a.max_violation_ratio, b.max_violation_ratio)
        assert (a.seconds, a.kind) == (b.seconds, b.kind)
    assert same_number(loaded.max_residual, original.max_residual)
    assert loaded.verdict.unbalanced_times == original.verdict.unbalanced_times
    if original.verdict.residuals is None:
        assert loaded.verdict.residuals is None
    else:
        assert loaded.verdict.residuals is not None
        finite_rows = np.isfinite(original.verdict.residuals)
        np.testing.assert_array_equal(loaded.verdict.residuals[finite_rows], original.verdict.residuals[finite_rows])
        assert np.all(np.isnan(loaded.verdict.residuals[~finite_rows]))  # inf is written as null
    for key in ("jerk_plan", "closed_loop"):
        details = getattr(original.details, key)
        again = getattr(loaded.details, key)
        assert (again is None) == (details is None), key
        if details is not None:  # same file keys and numbers (non-finite ones are null in both)
            assert json.dumps(again.to_dict(), sort_keys=True) == json.dumps(details.to_dict(), sort_keys=True), key
    assert loaded.details.other_keys == original.details.other_keys
    assert loaded.task == original.task
    assert (loaded.terminal is None) == (original.terminal is None)
    if loaded.terminal is not None and original.terminal is not None:
        assert json.dumps(loaded.terminal.to_dict()) == json.dumps(original.terminal.to_dict())
    forces, again_forces = original.contact_force_table(), loaded.contact_force_table()
    assert list(again_forces) == list(forces)
    for name, force in forces.items():
        np.testing.assert_array_equal(again_forces[name], force, err_msg=name)


@pytest.mark.slow
@settings(suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(trajectories())
def test_save_load_round_trip_preserves_every_field(tmp_path: Path, trajectory: Trajectory) -> None:
    """save then load gives back every field (non-finite numbers come back as NaN)."""
    path = tmp_path / "trajectory.json"
    trajectory.save(path)
    assert_same(Trajectory.load(path), trajectory)


def strict_json(text: str) -> Any:
    def refuse(token: str) -> None:
        raise AssertionError(f"non-standard JSON token {token}")

    return json.loads(text, parse_constant=refuse)


@pytest.mark.slow
@settings(suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(trajectories())
def test_written_file_has_the_contract_keys_and_shapes(tmp_path: Path, trajectory: Trajectory) -> None:
    """The file holds exactly the contract's keys (plus termination, message, the jerk plan's and
    closed loop's keys, the task verdict and certificate when given, and any passed-through keys), K+1
    rows for t/com/com_velocity, K (finite-difference) or K+1 (jerk) acceleration rows, and one contact
    list per acceleration row."""
    path = tmp_path / "trajectory.json"
    trajectory.save(path)
    data = strict_json(path.read_text(encoding="utf-8"))
    details = set(JerkPlanDetails.KEYS) if trajectory.details.jerk_plan is not None else set()
    details |= {"closed_loop"} if trajectory.details.closed_loop is not None else set()
    details |= {key for key in ("task", "terminal") if getattr(trajectory, key) is not None}
    assert set(data) == REQUIRED | DOCUMENTED_OPTIONAL | details | set(trajectory.details.other_keys)
    assert data["format"] == "baloco-trajectory/1"
    k = len(data["t"]) - 1
    expected_rows = k if data["discretization"] == "finite-difference" else k + 1
    assert len(data["com"]) == len(data["com_velocity"]) == k + 1
    assert len(data["com_acceleration"]) == expected_rows
    for key in ("gravity",):
        assert len(data[key]) == 3
    assert all(len(row) == 3 for key in ("com", "com_velocity", "com_acceleration") for row in data[key])
    assert len(data["contact_points"]) == len(data["contact_names"]) == len(data["alpha"]) == expected_rows
    for points, point_names, alpha in zip(data["contact_points"], data["contact_names"], data["alpha"], strict=True):
        assert len(points) == len(point_names) == len(alpha)
        assert all(len(p) == 3 for p in points)
    assert {"max_residual", "unbalanced_times"} <= set(data["balance"])
    for record in data["iterations"]:
        assert {"objective", "max_violation", "seconds"} <= set(record)
    assert data["status"] in ("balanced", "not_balanced")
    assert data["termination"] in ("converged", "subproblem_limit", "solver_failed")
    if trajectory.verdict.residuals is not None:
        assert len(data["balance"]["residuals"]) == expected_rows


def small_trajectory(k: int = 3) -> Trajectory:
    return Trajectory(
        scenario="walk",
        method="aqp",
        discretization=Discretization.FINITE_DIFFERENCE,
        mass=36.66,
        gravity=np.array([0.0, 0.0, -9.81]),
        dt=0.1,
        t=np.arange(k + 1) * 0.1,
        com=np.zeros((k + 1, 3)),
        com_velocity=np.zeros((k + 1, 3)),
        com_acceleration=np.zeros((k, 3)),
        contact_points=[np.zeros((2, 3)) for _ in range(k)],
        contact_names=[["left_foot", "left_foot"] for _ in range(k)],
        alpha=[np.ones(2) for _ in range(k)],
        verdict=Verdict(status=Status.BALANCED, max_residual=0.0),
        solver=SolverHistory((Iteration(1.0, 0.5, 0.001, "alpha"),)),
    )


def test_non_finite_numbers_are_written_as_null(tmp_path: Path) -> None:
    """NaN and inf (unknown objective, residual of a failed row) are written as null: the file is
    standard JSON, and null reads back as NaN."""
    trajectory = small_trajectory().with_(
        verdict=Verdict(max_residual=math.nan, residuals=np.array([0.0, math.inf, math.nan])),
        solver=SolverHistory((Iteration(math.nan, math.inf, 0.0, "com"),)),
        details=Details(other_keys={"slacks": [1.0, math.nan]}),
    )
    path = tmp_path / "nan.json"
    trajectory.save(path)
    text = path.read_text(encoding="utf-8")
    assert "NaN" not in text and "Infinity" not in text
    data = strict_json(text)
    assert data["balance"]["max_residual"] is None
    assert data["balance"]["residuals"] == [0.0, None, None]
    assert data["iterations"][0]["objective"] is None and data["iterations"][0]["max_violation"] is None
    assert data["slacks"] == [1.0, None]
    loaded = Trajectory.load(path)
    assert math.isnan(loaded.max_residual) and math.isnan(loaded.solver.iterations[0].objective)


def test_file_without_optional_keys_loads_with_defaults(tmp_path: Path) -> None:
    """A file with only the contract's required keys (e.g. from another tool) loads; termination
    defaults to converged and message to empty."""
    data = small_trajectory().to_dict()
    for key in DOCUMENTED_OPTIONAL:
        del data[key]
    path = tmp_path / "minimal.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    loaded = Trajectory.load(path)
    assert (
        loaded.solver.termination is Termination.CONVERGED
        and loaded.solver.message == ""
        and loaded.verdict.residuals is None
    )


def bad(change: Any) -> dict[str, Any]:
    data = copy.deepcopy(small_trajectory().to_dict())
    change(data)
    return data


@pytest.mark.parametrize(
    ("change", "key", "phrase"),
    [
        (lambda d: d.pop("com"), "com", "required"),
        (lambda d: d.pop("format"), "format", "required"),
        (lambda d: d["balance"].pop("max_residual"), "balance.max_residual", "required"),
        (lambda d: d["iterations"][0].pop("seconds"), "iterations[0].seconds", "required"),
        (lambda d: d.update(format="baloco-trajectory/2"), "format", "baloco-trajectory/1"),
        (lambda d: d.update(status="ok"), "status", "balanced"),
        (lambda d: d.update(discretization="spline"), "discretization", "finite-difference"),
        (lambda d: d.update(mass="heavy"), "mass", "number"),
        (lambda d: d["com"].__setitem__(2, [0.0, 0.0]), "com[2]", "short"),
        (lambda d: d["com_acceleration"].append([0.0, 0.0, 0.0]), "com_acceleration", "3 rows"),
        (lambda d: d["com_velocity"].pop(), "com_velocity", "4 rows"),
        (lambda d: d["alpha"].pop(), "alpha", "one list per acceleration row"),
        (lambda d: d["contact_names"][1].pop(), "contact_points[1]", "equal length"),
        (lambda d: d.update(termination="tired"), "termination", "converged"),
    ],
)
def test_malformed_file_names_the_key(tmp_path: Path, change: Any, key: str, phrase: str) -> None:
    """A file that breaks the format raises TrajectoryFormatError naming the file and the key."""
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(bad(change)), encoding="utf-8")
    with pytest.raises(TrajectoryFormatError) as info:
        Trajectory.load(path)
    assert info.value.source == str(path)
    assert info.value.key == key
    assert phrase in info.value.expected
    assert key in str(info.value)


@pytest.mark.parametrize(("text", "phrase"), [("{not json", "expected JSON"), ("[1, 2]", "object")])
def test_file_that_is_not_a_trajectory_object_is_rejected(tmp_path: Path, text: str, phrase: str) -> None:
    """Text that is not JSON, or JSON that is not an object, raises TrajectoryFormatError."""
    path = tmp_path / "bad.json"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(TrajectoryFormatError, match=phrase) as info:
        Trajectory.load(path)
    assert info.value.source == str(path)


def test_missing_trajectory_file_is_reported(tmp_path: Path) -> None:
    """A missing file raises TrajectoryFormatError saying so."""
    with pytest.raises(TrajectoryFormatError, match="no such file"):
        Trajectory.load(tmp_path / "absent.json")


def test_flight_rows_are_the_rows_with_no_contact_point() -> None:
    """Trajectory.flight_rows marks exactly the jump's samples 2.0-2.3 s, where the scenario has no contact."""
    import baloco

    scenario = builtin("jump")
    rows = baloco.solve(scenario).flight_rows
    expected = [
        not any(p.is_active(float(t)) for c in scenario.contacts for p in c.phases) for t in scenario.times[:-1]
    ]
    np.testing.assert_array_equal(rows, expected)
    assert np.flatnonzero(rows).tolist() == [20, 21, 22, 23]


@given(trajectories(), st.floats(0.0, 10.0), st.text(max_size=8))
def test_with_changes_the_named_fields_as_dataclasses_replace_does(
    trajectory: Trajectory, seconds: float, message: str
) -> None:
    """with_ gives the trajectory dataclasses.replace builds: the named fields changed, every other one kept."""
    before = {f.name: getattr(trajectory, f.name) for f in dataclasses.fields(Trajectory)}
    solver = SolverHistory(message=message, seconds=seconds)
    changed = trajectory.with_(solver=solver, com=trajectory.com[::-1])
    expected = dataclasses.replace(trajectory, solver=solver, com=changed.com)
    assert type(changed) is type(expected)
    for f in dataclasses.fields(Trajectory):
        assert getattr(changed, f.name) is getattr(expected, f.name), f.name
    assert all(getattr(trajectory, name) is value for name, value in before.items())  # the original is untouched
    with pytest.raises(TypeError, match="no field"):
        trajectory.with_(colour="red")


def test_planned_contact_points_are_read_only_copies_of_the_scenarios() -> None:
    """A planned trajectory's contact points are its scenario's points of each row, in arrays of its own that
    cannot be written: writing the scenario's arrays (or trying to write the trajectory's) changes neither."""
    scenario = builtin("walk")
    rows = scenario.num_intervals
    zero = np.zeros((scenario.num_intervals + 1, 3))
    sets = scenario.contact_sets[:rows]
    plan = Trajectory.planned(
        scenario, "test", Discretization.FINITE_DIFFERENCE, zero, zero, zero[:rows], [np.zeros(s.size) for s in sets]
    )
    again = Trajectory.planned(
        scenario, "test", Discretization.FINITE_DIFFERENCE, zero, zero, zero[:rows], [np.zeros(s.size) for s in sets]
    )
    assert plan.contact_points is not again.contact_points
    for points, contact_set in zip(plan.contact_points, sets, strict=True):
        np.testing.assert_array_equal(points, contact_set.points)
        assert not np.shares_memory(points, contact_set.points)
        with pytest.raises(ValueError, match="read-only"):
            points[...] = 0.0

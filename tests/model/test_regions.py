"""Contact regions: the scenario keys ``region`` / ``region_margin``, the trajectory's ``contact_positions``
and the independent check of both."""

from __future__ import annotations

import copy
import itertools
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog, nnls

import baloco
from baloco.balance import check_balance, task_verdict
from baloco.cli import main
from baloco.exceptions import OptionError, ScenarioError, TrajectoryFormatError, UnsupportedError
from baloco.model import fixed_centres, load_scenario, parse_scenario, with_foothold_regions
from baloco.model.contacts import make_support
from baloco.model.positions import ContactPositions
from baloco.trajectory import Discretization, Trajectory
from builders import examples

SQUARE = [[0.1, 0.1, 0.0], [-0.1, 0.1, 0.0], [-0.1, -0.1, 0.0], [0.1, -0.1, 0.0]]  # 20 x 20 cm about the origin
FOOT = [0.12, 0.08]


def shifted(polygon: list[list[float]], dx: float, dy: float) -> list[list[float]]:
    return [[x + dx, y + dy, z] for x, y, z in polygon]


def region_data() -> dict[str, Any]:
    """Double support on two 20 x 20 cm regions, the CoM between them."""
    return {
        "name": "regions",
        "robot": {"mass": 30.0},
        "timing": {"dt": 0.1, "duration": 1.0},
        "com": {"initial_position": [0.0, 0.0, 0.6], "final_position": [0.05, 0.0, 0.6], "max_acceleration": 5.0},
        "contacts": [
            {
                "name": "left_foot",
                "shape": {"rectangle": FOOT},
                "friction": 0.8,
                "phases": [{"start": 0.0, "region": shifted(SQUARE, 0.0, 0.15), "region_margin": 0.01}],
            },
            {
                "name": "right_foot",
                "shape": {"rectangle": FOOT},
                "friction": 0.8,
                "phases": [{"start": 0.0, "position": [0.0, -0.15, 0.0]}],
            },
        ],
    }


def write(tmp_path: Path, data: Any) -> Path:
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def with_phase(**changes: Any) -> dict[str, Any]:
    data = copy.deepcopy(region_data())
    phase = data["contacts"][0]["phases"][0]
    for key, value in changes.items():
        if value is None:
            phase.pop(key, None)
        else:
            phase[key] = value
    return data


TILTED = [[0.1, 0.25, 0.0], [-0.1, 0.25, 0.0], [-0.1, 0.05, 0.05], [0.1, 0.05, 0.05]]  # 14 degrees off the ground
BAD_REGIONS = [
    (
        "non-planar",
        {"region": [[0.1, 0.25, 0], [-0.1, 0.25, 0], [-0.1, 0.05, 0], [0.1, 0.05, 0.01]]},
        "region[",
        "plane",
    ),
    ("non-convex", {"region": [[0.1, 0.25, 0], [0.0, 0.1, 0], [-0.1, 0.25, 0], [0.0, 0.05, 0]]}, "region", "convex"),
    (
        "self-crossing",
        {"region": [[0.1, 0.25, 0], [-0.1, 0.05, 0], [-0.1, 0.25, 0], [0.1, 0.05, 0]]},
        "region",
        "convex",
    ),
    ("collinear", {"region": [[0, 0.1, 0], [0.1, 0.1, 0], [0.2, 0.1, 0]]}, "region", "degenerate"),
    (
        "repeated vertex",
        {"region": [[0, 0.1, 0], [0, 0.1, 0], [0.2, 0.1, 0], [0.2, 0.3, 0]]},
        "region[1]",
        "degenerate",
    ),
    ("two vertices", {"region": [[0, 0.1, 0], [0.2, 0.1, 0]]}, "region", "at least 3 vertices"),
    ("normal disagrees", {"region": TILTED}, "region", "within 1 degree"),
    ("both given", {"position": [0.0, 0.15, 0.0]}, "region", "not both"),
    ("neither given", {"region": None, "region_margin": None}, "position", "required"),
    ("negative margin", {"region_margin": -0.01}, "region_margin", ">= 0"),
    ("inset empty", {"region_margin": 0.05}, "region_margin", "empty"),
    ("margin without region", {"region": None, "position": [0.0, 0.15, 0.0]}, "region_margin", "only together"),
]


@pytest.mark.parametrize(("case", "changes", "key", "phrase"), BAD_REGIONS, ids=[c[0] for c in BAD_REGIONS])
def test_bad_region_is_rejected_at_its_key(
    tmp_path: Path, case: str, changes: dict[str, Any], key: str, phrase: str
) -> None:
    """Each bad region case is a ScenarioError naming the file, the key path below the phase and the rule."""
    path = write(tmp_path, with_phase(**changes))
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    error = info.value
    assert error.source == str(path)
    assert error.key.startswith(f"contacts[0].phases[0].{key}"), error.key
    assert phrase in error.expected, error.expected


def test_region_within_a_degree_of_the_normal_is_accepted(tmp_path: Path) -> None:
    """A region tilted 0.5 degree from the phase's normal is on its surface (the contract allows 1 degree)."""
    tilt = math.tan(math.radians(0.5)) * 0.2
    polygon = [[0.1, 0.25, 0.0], [-0.1, 0.25, 0.0], [-0.1, 0.05, tilt], [0.1, 0.05, tilt]]
    scenario = parse_scenario(with_phase(region=polygon))
    assert scenario.has_regions


def test_region_phase_defaults_to_the_inset_centre() -> None:
    """With no position chosen, a rectangle region phase sits at the region's centre (a symmetric inset)."""
    scenario = parse_scenario(region_data())
    np.testing.assert_allclose(scenario.contacts[0].phases[0].position, [0.0, 0.15, 0.0], atol=1e-12)
    assert scenario.positions["left_foot"].shape == (1, 3)


def in_hull(polygon: np.ndarray, q: np.ndarray) -> bool:
    """Whether ``q`` is a convex combination of the rows of ``polygon`` (an LP feasibility test)."""
    lp = linprog(
        np.zeros(len(polygon)),
        A_eq=np.vstack([polygon.T, np.ones(len(polygon))]),
        b_eq=np.concatenate([q, [1.0]]),
        bounds=[(0, None)] * len(polygon),
    )
    return bool(lp.status == 0)


def shape_inside(
    scenario: baloco.Scenario, name: str, position: np.ndarray, polygon: np.ndarray, margin: float
) -> bool:
    """Independent test: every shape point of contact ``name`` at ``position`` is in the hull of ``polygon``
    (an LP) and at least ``margin`` from every edge line (3-D distances), within 1e-9 m."""
    contact = scenario.contact(name)
    phase = contact.phases[0]
    points = make_support(contact, type(phase)(phase.start, phase.end, position, phase.yaw)).points
    for q in points:
        if not in_hull(polygon, q):
            return False
        for k in range(len(polygon)):
            a, b = polygon[k], polygon[(k + 1) % len(polygon)]
            distance = np.linalg.norm(np.cross(b - a, q - a)) / np.linalg.norm(b - a)
            if distance < margin - 1e-9:
                return False
    return True


@pytest.mark.slow
@settings(max_examples=examples(40), deadline=None)
@given(
    st.floats(0.05, 0.4),
    st.floats(0.05, 0.4),
    st.floats(-0.6, 0.6),
    st.floats(0.0, 0.03),
    st.floats(-0.5, 0.5),
    st.floats(-0.5, 0.5),
)
def test_chosen_positions_lie_inside_the_inset_region(
    half_x: float, half_y: float, yaw: float, margin: float, u: float, v: float
) -> None:
    """Any position the foothold accepts (excess <= 0) has its whole shape inside the polygon by the margin,
    by an independent LP and edge-distance test; its centre is always accepted."""
    polygon = [
        [half_x, half_y + 0.3, 0.0],
        [-half_x, half_y + 0.3, 0.0],
        [-half_x * 0.7, 0.3 - half_y, 0.0],
        [half_x * 0.7, 0.3 - half_y, 0.0],
    ]
    data = with_phase(region=polygon, region_margin=margin, yaw=yaw)
    try:
        scenario = parse_scenario(data)
    except ScenarioError as error:
        assert error.key.endswith("region_margin") and "empty" in error.expected
        return
    hold = scenario.contacts[0].footholds[0]
    assert hold is not None
    vertices = np.array(polygon)
    assert hold.excess(hold.centre) <= 0
    assert shape_inside(scenario, "left_foot", hold.centre, vertices, margin)
    span = np.ptp(hold.inset, axis=0)
    candidate = hold.position(hold.coordinates(hold.centre) + np.array([u, v]) * span)
    if hold.excess(candidate) <= 0:
        assert shape_inside(scenario, "left_foot", candidate, vertices, margin)


def test_region_scenario_round_trips(tmp_path: Path) -> None:
    """save_scenario writes region and region_margin (no position) and they load back equal."""
    scenario = parse_scenario(region_data())
    path = tmp_path / "s.yaml"
    baloco.save_scenario(scenario, path)
    text = path.read_text()
    assert "region_margin" in text
    loaded = load_scenario(path)
    region, again = scenario.contacts[0].phases[0].region, loaded.contacts[0].phases[0].region
    assert region is not None and again is not None
    np.testing.assert_array_equal(again.vertices, region.vertices)
    assert again.margin == region.margin
    np.testing.assert_array_equal(loaded.contacts[0].phases[0].position, scenario.contacts[0].phases[0].position)


def resting(positions: ContactPositions | None = None) -> tuple[baloco.Scenario, Trajectory]:
    """The region scenario with the CoM at rest 0.6 m above the feet's midpoint (a = 0) and the plan that
    holds it, with zero multipliers (the check finds its own) and ``positions`` recorded when given."""
    base = parse_scenario(region_data())
    placed = base if positions is None else base.with_positions(positions)
    middle = np.mean([s.position for s in placed.contact_sets[0].supports], axis=0) + np.array([0.0, 0.0, 0.6])
    scenario = baloco.Scenario.build(
        mass=base.mass, dt=base.dt, duration=base.duration, com=middle, final_com=middle, contacts=base.contacts
    )
    k = scenario.num_intervals
    fields: dict[str, Any] = {} if positions is None else {"contact_positions": positions}
    plan = Trajectory.planned(
        scenario,
        "static",
        Discretization.FINITE_DIFFERENCE,
        np.tile(middle, (k + 1, 1)),
        np.zeros((k + 1, 3)),
        np.zeros((k, 3)),
        [np.zeros(s.size) for s in scenario.contact_sets[:k]],
        **fields,
    )
    return scenario, plan


def moved(dx: float, dy: float) -> ContactPositions:
    return ContactPositions({"left_foot": [[dx, 0.15 + dy, 0.0]]})


def test_check_uses_the_moved_positions_and_agrees_with_an_independent_nnls() -> None:
    """At positions moved inside the region, the check's residuals are those of an NNLS on the moved points."""
    scenario, plan = resting(moved(0.03, 0.02))
    report = check_balance(scenario, plan)
    assert not report.placement_problems
    corners = np.array([[0.06, 0.04], [-0.06, 0.04], [-0.06, -0.04], [0.06, -0.04]])
    points = np.vstack(
        [np.c_[corners + np.array([0.03, 0.17]), np.zeros(4)], np.c_[corners + np.array([0.0, -0.15]), np.zeros(4)]]
    )
    demand = scenario.mass * scenario.gravity  # M (g - a), a = 0
    for i, x in enumerate(plan.com[:-1]):
        _, distance = nnls((points - x).T, demand)
        assert abs(report.residuals[i] - distance) <= 1e-6
    assert report.balanced
    off = plan.com + np.array([0.0, 0.2, 0.0])  # the CoM far off: residuals well above zero
    shifted_plan = plan.with_(com=off)
    for i, x in enumerate(off[:-1]):
        _, distance = nnls((points - x).T, demand)
        assert abs(check_balance(scenario, shifted_plan, use_multipliers=False).residuals[i] - distance) <= 1e-6


def test_check_rejects_a_position_moved_outside_its_region() -> None:
    """A contact position 3 cm past the inset region (x <= 0.1 - 0.06 - 0.01 m) is not balanced, with a reason
    naming it and its excess, also in the task verdict."""
    scenario, plan = resting(moved(0.03, 0.0))
    outside = plan.with_(contact_positions=moved(0.06, 0.0))
    report = check_balance(scenario, outside)
    assert not report.balanced
    assert any("outside its region by 30 mm" in p for p in report.placement_problems), report.placement_problems
    task = task_verdict(scenario, outside, report, warn=False)
    assert any("outside its region" in reason for reason in task.reasons)


def test_missing_contact_positions_is_a_check_failure() -> None:
    """A trajectory for a region scenario without contact_positions fails the check with a reason, no crash."""
    scenario, plan = resting()
    report = check_balance(scenario, plan.with_(contact_positions=None))
    assert not report.balanced
    assert "no contact_positions" in report.placement_problems[0]


def test_contact_positions_round_trip_through_the_file(tmp_path: Path) -> None:
    """A trajectory's contact_positions are written and read back exactly, in the scenario's phase order."""
    _, plan = resting(moved(0.01, -0.02))
    path = tmp_path / "t.json"
    plan.save(path)
    back = Trajectory.load(path)
    assert back.contact_positions is not None
    np.testing.assert_array_equal(back.contact_positions["left_foot"], [[0.01, 0.13, 0.0]])


@pytest.mark.parametrize(
    ("value", "key"),
    [
        ([1, 2], "contact_positions"),
        ({"left_foot": [[0, 0]]}, "contact_positions.left_foot[0]"),
        ({"left_foot": []}, "contact_positions.left_foot"),
    ],
)
def test_bad_contact_positions_in_a_file_are_rejected(tmp_path: Path, value: Any, key: str) -> None:
    """A malformed contact_positions is a TrajectoryFormatError at its key."""
    _, plan = resting()
    data = plan.to_dict()
    data["contact_positions"] = value
    with pytest.raises(TrajectoryFormatError) as info:
        Trajectory.from_dict(data, "f.json")
    assert info.value.key == key


def test_fppsca_refuses_regions_with_a_clear_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """fppsca on a scenario with regions raises UnsupportedError (with its data); the CLI exits 2, no traceback."""
    data = region_data()
    data["reference"] = {"waypoints": [{"t": 0.0, "position": [0, 0, 0.6]}, {"t": 1.0, "position": [0, 0, 0.6]}]}
    scenario = parse_scenario(data)
    with pytest.raises(UnsupportedError) as info:
        baloco.solve(scenario, "fppsca")
    assert info.value.method == "fppsca" and info.value.feature == "contact regions"
    path = tmp_path / "r.yaml"
    path.write_text(yaml.safe_dump(data))
    assert main(["solve", str(path), "--method", "fppsca", "--out", str(tmp_path / "o.json"), "--quiet"]) == 2
    assert "Traceback" not in capsys.readouterr().err


@pytest.mark.slow
def test_stepping_stones_needs_the_regions() -> None:
    """aqp plans stepping-stones with regions (task done, the independent check passes on the recorded
    positions, each inside its region by the LP test) and not with the feet fixed at the stones' centres."""
    scenario = load_scenario("stepping-stones")
    plan = baloco.solve(scenario, "aqp")
    assert plan.task is not None and plan.task.done, plan.task
    assert check_balance(scenario, plan).balanced
    assert plan.contact_positions is not None
    for free in scenario.free_phases:
        phase = scenario.contacts[free.contact_index].phases[free.phase_index]
        assert phase.region is not None
        position = plan.contact_positions[free.contact][free.listed]
        contact = scenario.contacts[free.contact_index]
        points = make_support(contact, type(phase)(phase.start, phase.end, position, phase.yaw)).points
        polygon = phase.region.vertices
        for q in points:
            assert in_hull(polygon, q)
    fixed = baloco.solve(fixed_centres(scenario), "aqp")
    assert fixed.task is not None and not fixed.task.done


@pytest.mark.slow
def test_cli_solves_stepping_stones(tmp_path: Path) -> None:
    """`baloco solve stepping-stones --method aqp` exits 0 and its file passes `baloco check`."""
    out = tmp_path / "s.json"
    assert main(["solve", "stepping-stones", "--method", "aqp", "--out", str(out), "--quiet"]) == 0
    assert main(["check", "stepping-stones", str(out)]) == 0


@pytest.mark.slow
@settings(max_examples=examples(5), deadline=None)
@given(
    st.floats(0.0, 0.15),
    st.floats(-0.1, 0.1),
    st.floats(0.12, 0.3),
    st.floats(0.5, 0.8),
    st.sampled_from([0.0, 1.0, 100.0]),
    st.floats(-1.0, 1.0),
    st.floats(-1.0, 1.0),
)
def test_j1_never_increases_with_regions(
    dx: float, dy: float, side: float, height: float, weight: float, u: float, v: float
) -> None:
    """On random region scenarios (a region of random size, the CoM moving over random ground, a random position
    cost rho |p - p_ref|^2 with p_ref anywhere in the region), aqp's objective J1 + cost never increases from one
    subproblem to the next (block-coordinate descent, alpha then (CoM, positions)), and the final one is at least
    the cost of the chosen position (J1 >= 0)."""
    data = region_data()
    data["timing"]["duration"] = 1.0
    data["com"]["initial_position"] = [0.0, 0.0, height]
    data["com"]["final_position"] = [dx, dy, height]
    data["contacts"][0]["phases"][0]["region"] = shifted(
        [[side, side, 0.0], [-side, side, 0.0], [-side, -side, 0.0], [side, -side, 0.0]], dx, 0.15 + dy
    )
    data["contacts"][0]["phases"][0]["region_margin"] = 0.0
    preferred = np.array([dx + u * side, 0.15 + dy + v * side, 0.0])
    plan = baloco.solve(
        parse_scenario(data),
        "aqp",
        subproblems=12,
        position_weight=weight,
        warm_start=baloco.WarmStart(preferred_positions={("left_foot", 0): preferred}),
    )
    objectives = [i.objective for i in plan.solver.iterations]
    for before, after in itertools.pairwise(objectives):
        assert after <= before * (1 + 1e-6) + 1e-6, objectives
    assert plan.contact_positions is not None
    cost = weight * float(np.sum((plan.contact_positions["left_foot"][0] - preferred) ** 2))
    assert objectives[-1] >= cost * (1 - 1e-9) - 1e-12


def walk_with_play() -> baloco.Scenario:
    """walk, every foot phase after 0.5 s in a region giving its position 10 x 10 cm of play."""
    return with_foothold_regions(load_scenario("walk"), after=0.5, size=(0.10, 0.10), play=True)


@pytest.mark.parametrize("offset", [(0.0, 0.0), (0.02, -0.01)], ids=["centres", "moved"])
def test_positions_stay_at_the_preferred_ones_when_those_balance(offset: tuple[float, float]) -> None:
    """With a position cost (rho = 100 N^2/m^2) towards p_ref, and the walk with every foot fixed at p_ref balanced
    (an independent check of a fixed-contact plan), aqp with the regions chooses p_ref within 1 mm: the cost's
    minimiser among the balanced positions; without the cost it goes elsewhere."""
    scenario = walk_with_play()
    shift = np.array([*offset, 0.0])
    preferred = {(f.contact, f.listed): scenario.positions[f.contact][f.listed] + shift for f in scenario.free_phases}
    table = {name: rows.copy() for name, rows in scenario.positions.table.items()}
    for (name, listed), position in preferred.items():
        table[name][listed] = position
    fixed = scenario.with_positions(ContactPositions(table))
    assert not fixed.has_regions
    fixed_plan = baloco.solve(fixed, "aqp")
    assert check_balance(fixed, fixed_plan).balanced
    plan = baloco.solve(
        scenario, "aqp", position_weight=100.0, warm_start=baloco.WarmStart(preferred_positions=preferred)
    )
    assert plan.is_balanced and plan.contact_positions is not None
    for (name, listed), position in preferred.items():
        np.testing.assert_allclose(plan.contact_positions[name][listed], position, atol=1e-3)
    free = baloco.solve(scenario, "aqp")
    assert free.contact_positions is not None
    moved = [free.contact_positions[name][listed] - position for (name, listed), position in preferred.items()]
    assert max(float(np.max(np.abs(shift))) for shift in moved) > 1e-2


@pytest.mark.parametrize(
    ("option", "value"),
    [("position_weight", -1.0), ("position_weight", float("inf")), ("preferred_positions", {("a", 0): [0.0, 1.0]})],
)
def test_bad_position_cost_option_names_it(option: str, value: object) -> None:
    """A negative or infinite position_weight, or a preferred position that is not a 3-vector, raises OptionError
    naming the option."""
    with pytest.raises(OptionError) as info:
        if option == "preferred_positions":
            baloco.solve(parse_scenario(region_data()), "aqp", warm_start=baloco.WarmStart(preferred_positions=value))
        else:
            baloco.solve(parse_scenario(region_data()), "aqp", **{option: value})
    assert info.value.option == option

"""Foothold adaptation in closed loop: region phases re-planned in every MPC window, fixed as they start."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from baloco.balance import check_balance
from baloco.control import mpc
from baloco.control.plant import Disturbances, Plant, Push, State
from baloco.exceptions import UnsupportedError
from baloco.model import Scenario, with_foothold_regions
from baloco.model.generators import FOOTHOLD_REGION
from builders import builtin

NOISE = 0.0005  # [m] the push map's measurement noise
FOOT = (0.283, 0.1045)  # [m] walk's foot rectangle (length, width)


def region_walk(after: float = 1.6) -> Scenario:
    return with_foothold_regions(builtin("walk"), after)


def corners(position: NDArray[np.float64], size: tuple[float, float] = FOOT) -> NDArray[np.float64]:
    """The corners of a yaw-0 rectangle of ``size`` centred at ``position`` on flat ground."""
    half = np.array([size[0] / 2, size[1] / 2, 0.0])
    return np.array([position + half * np.array([sx, sy, 0.0]) for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))])


def inside(polygon: NDArray[np.float64], points: NDArray[np.float64], margin: float = 0.0) -> bool:
    """Whether every point is at least ``margin`` inside every edge of the convex ``polygon`` (x, y), either winding."""
    xy, pts = polygon[:, :2], points[:, :2]
    area = np.sum(xy[:, 0] * np.roll(xy[:, 1], -1) - np.roll(xy[:, 0], -1) * xy[:, 1])
    sign = 1.0 if area > 0 else -1.0
    for a, b in zip(xy, np.roll(xy, -1, axis=0), strict=True):
        edge = b - a
        # inward distance of each point from the edge's line
        distance = sign * (edge[0] * (pts[:, 1] - a[1]) - edge[1] * (pts[:, 0] - a[0])) / np.linalg.norm(edge)
        if np.any(distance < margin - 1e-9):
            return False
    return True


def at_rest(scenario: Scenario, t: float) -> State:
    return State(t, scenario.initial_position, scenario.initial_velocity, np.zeros(3))


# --- the variant ---------------------------------------------------------------------------------


# --- the window ------------------------------------------------------------------------------------


@pytest.mark.parametrize("start", [0.0, 1.7, 2.5])
def test_window_keeps_future_regions_shifted(start: float) -> None:
    """cut_window keeps the region of every phase starting within the window, its start shifted by -start."""
    variant = region_walk()
    window = mpc.cut_window(variant, start, 1.6, at_rest(variant, start), support_margin=0.01)
    seen = {(f.contact, round(f.start + start, 9)) for f in window.free_phases}
    wanted = {(f.contact, f.start) for f in variant.free_phases if f.start <= start + 1.6 + 1e-9}
    assert seen == wanted


def test_window_positions_keep_the_real_foot_inside_the_region() -> None:
    """Every position the shrunk-foot window allows keeps the real (unshrunk) foot inside the region."""
    variant = region_walk()
    window = mpc.cut_window(variant, 1.7, 1.6, at_rest(variant, 1.7), support_margin=0.01)
    regions = {
        (f.contact, f.start): variant.contact(f.contact).phases[f.phase_index].region for f in variant.free_phases
    }
    assert window.free_phases
    for free in window.free_phases:
        region = regions[(free.contact, round(free.start + 1.7, 9))]
        assert region is not None
        for w in free.foothold.inset:
            position = free.foothold.position(w)
            assert inside(region.vertices, corners(position)), (free.contact, position)


def test_fppsca_refuses_regions_in_closed_loop() -> None:
    """mpc with fppsca on a scenario with regions is an error naming the feature, not a silent fallback."""
    with pytest.raises(UnsupportedError) as info:
        mpc.run(region_walk(), mpc.MpcOptions(method="fppsca"))
    assert "region" in str(info.value)


def test_plant_counts_a_region_foot_anywhere_in_its_region() -> None:
    """A CoM just past the fixed feet's front edge but inside the next footholds' regions is not uncatchable."""
    walk, variant = builtin("walk"), region_walk()
    front = 0.85 + FOOTHOLD_REGION[0] / 2  # the regions' front edge; the fixed feet end at 0.85 + 0.1415
    com, velocity = np.array([front - 0.004, 0.0, 0.6]), np.array([0.1, 0.0, 0.0])
    assert Plant(walk).fall_check(2.0, com, velocity).startswith("uncatchable")
    assert Plant(variant).fall_check(2.0, com, velocity) == ""


# --- closed loop -----------------------------------------------------------------------------------

# A push to the right (towards -y) at 2.25 s, in single support on the left foot, 0.35 s before the right foot
# lands: measured by the push map at 0.25 N s resolution (docs/mpc.md, "Foothold adaptation"), the fixed
# footholds survive 5.4 N s and fall at 5.6, foothold adaptation survives 7.0; 6.25 is between with margin.
PUSH = Push(2.25, np.array([0.0, -6.25, 0.0]))


def run_recording(scenario: Scenario, disturbances: Disturbances, **options: Any) -> tuple[mpc.Run, dict[Any, Any]]:
    """A closed loop run to its end, with each region phase's chosen position at the period it started."""
    run = mpc.start(scenario, mpc.MpcOptions(method="aqp", **options).for_sensor(disturbances.noise), disturbances)
    at_start: dict[tuple[str, int], NDArray[np.float64]] = {}
    while not run.done:
        before = set(run.controller.started)
        run.step()
        for name, listed in run.controller.started - before:
            at_start[(name, listed)] = run.controller.positions[name][listed].copy()
    return run, at_start


@pytest.fixture(scope="module")
def pushed() -> tuple[Scenario, mpc.Run, dict[Any, Any]]:
    scenario = region_walk()
    run, at_start = run_recording(scenario, Disturbances(pushes=(PUSH,), noise=NOISE, seed=0), settle=1.0)
    return scenario, run, at_start


@pytest.mark.slow
def test_frozen_footholds_stay_inside_their_regions(pushed: tuple[Scenario, mpc.Run, dict[Any, Any]]) -> None:
    """Every foothold the closed loop fixed keeps the whole foot inside its region (half-plane test)."""
    scenario, _, at_start = pushed
    assert set(at_start) == {(f.contact, f.listed) for f in scenario.free_phases}
    for (name, listed), position in at_start.items():
        contact = scenario.contact(name)
        region = contact.phases[contact.listed.index(listed)].region
        assert region is not None
        assert inside(region.vertices, corners(position), region.margin - 1e-6), (name, position)


@pytest.mark.slow
def test_plant_feet_after_the_start_are_the_foothold_chosen_then(
    pushed: tuple[Scenario, mpc.Run, dict[Any, Any]],
) -> None:
    """After a region phase starts, the plant's feet are the position chosen at its start plus the foot's corners."""
    scenario, run, at_start = pushed
    for (name, listed), position in at_start.items():
        contact = scenario.contact(name)
        phase = contact.phases[contact.listed.index(listed)]
        contacts = run.plant.contacts_at(phase.start + 0.05)
        mine = contacts.points[np.array([s.name == name for s in contacts.supports])[contacts.support_index]]
        np.testing.assert_allclose(np.sort(mine, axis=0), np.sort(corners(position), axis=0), atol=1e-12)
        np.testing.assert_array_equal(run.controller.positions[name][listed], position)  # never changed after


@pytest.mark.slow
def test_closed_loop_file_records_the_footholds_and_the_check_accepts_them(
    pushed: tuple[Scenario, mpc.Run, dict[Any, Any]],
) -> None:
    """The closed-loop file records the fixed footholds as contact_positions, inside their regions for the check."""
    scenario, run, at_start = pushed
    trajectory = run.result().trajectory()
    assert trajectory.contact_positions is not None
    for (name, listed), position in at_start.items():
        np.testing.assert_array_equal(trajectory.contact_positions[name][listed], position)
    assert check_balance(scenario, trajectory).placement_problems == ()


@pytest.mark.slow
def test_a_push_to_the_right_moves_the_next_right_foothold_right(
    pushed: tuple[Scenario, mpc.Run, dict[Any, Any]],
) -> None:
    """After a push to the right in single support the next right foothold (2.6 s) is made right of its original."""
    _, _, at_start = pushed
    original = builtin("walk").contact("right_foot").phases[1].position
    assert at_start[("right_foot", 1)][1] < original[1] - 0.01


@pytest.mark.slow
def test_a_forward_double_support_push_moves_the_next_foothold_forward() -> None:
    """After a forward push in double support the next foothold (right foot, 2.6 s) is made ahead of its original.

    The region gives the foot 30 cm of play along the walk and none across (the issue's 30 x 20 cm region leaves
    it 1.7 cm along), so that the choice is about where the step lands, not how wide.
    """
    variant = with_foothold_regions(builtin("walk"), 1.6, (0.30, 0.002), play=True)
    disturbances = Disturbances(pushes=(Push(1.6, np.array([15.0, 0.0, 0.0])),), noise=NOISE, seed=0)
    _, at_start = run_recording(variant, disturbances, settle=1.0)
    original = builtin("walk").contact("right_foot").phases[1].position
    assert at_start[("right_foot", 1)][0] > original[0] + 0.005


@pytest.mark.slow
def test_foothold_adaptation_survives_a_push_fixed_feet_do_not(
    pushed: tuple[Scenario, mpc.Run, dict[Any, Any]],
) -> None:
    """The push the region walk survives with foothold adaptation makes the fixed-foothold walk fall (same seed)."""
    _, run, _ = pushed
    assert not run.plant.fell
    options = mpc.MpcOptions(method="aqp", settle=1.0, stop_on_fall=True).for_sensor(NOISE)
    assert mpc.run(builtin("walk"), options, Disturbances(pushes=(PUSH,), noise=NOISE, seed=0)).fell


@pytest.mark.slow
def test_without_regions_the_new_path_changes_nothing() -> None:
    """On walk (no regions) keep_footholds on and off give the same closed loop, and the plant keeps its scenario."""
    walk = builtin("walk")
    disturbances = Disturbances(pushes=(Push(1.6, np.array([10.0, 0.0, 0.0])),), noise=NOISE, seed=0)
    runs = []
    for keep in (True, False):
        run = mpc.start(walk, mpc.MpcOptions(keep_footholds=keep).for_sensor(NOISE), disturbances)
        closed = run.finish()
        assert run.plant.scenario is walk and closed.contact_positions is None
        runs.append(closed)
    np.testing.assert_array_equal(runs[0].true_com, runs[1].true_com)
    np.testing.assert_array_equal(runs[0].block().commanded_acceleration, runs[1].block().commanded_acceleration)

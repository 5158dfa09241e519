"""Oracles for the issue-11 fixes of the 2D figures: labels, falls, steady axes, ZMP rows, legends, side view."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.figure import Figure

import baloco
from baloco.model import Scenario
from baloco.plot.figures import finish_legend, new_figure, plot_trajectory, zmp_points
from baloco.trajectory import ClosedLoopDetails, Details, Push, Trajectory
from builders import builtin

FALL_TIME = 2.25  # [s]


@pytest.fixture(scope="module")
def walk() -> tuple[Scenario, Trajectory]:
    scenario = builtin("walk")
    return scenario, baloco.solve(scenario)


@pytest.fixture(scope="module")
def stairs() -> tuple[Scenario, Trajectory]:
    scenario = builtin("stairs")
    return scenario, baloco.solve(scenario, method="fppsca")


def _fallen(trajectory: Trajectory) -> Trajectory:
    """The plan as if a closed loop had fallen at FALL_TIME: the CoM then drops 1 m per sample."""
    com = trajectory.com.copy()
    after = trajectory.t > FALL_TIME
    com[after, 2] -= np.cumsum(after[after]) * 1.0
    block = closed_loop(trajectory, pushes=(Push(1.0, np.array([0.0, 9.0, 0.0])),), fall_time=FALL_TIME)
    return trajectory.with_(com=com, details=Details(closed_loop=block))


def closed_loop(
    trajectory: Trajectory, pushes: tuple[Push, ...] = (), fall_time: float | None = None
) -> ClosedLoopDetails:
    """A closed-loop block for ``trajectory``'s rows with the given pushes and fall (the rest zero)."""
    k = len(trajectory.com_acceleration)
    zeros = np.zeros((k, 3))
    return ClosedLoopDetails(
        method="aqp",
        horizon=1.6,
        control_period=trajectory.dt,
        periods=k,
        warm_start=True,
        fell=fall_time is not None,
        fall_time=fall_time,
        fall_reason="" if fall_time is None else "test",
        solve_seconds=np.zeros(k),
        subproblems=np.zeros(k, dtype=np.int64),
        plan_balanced=(True,) * k,
        commanded_acceleration=zeros,
        realized_acceleration=zeros,
        shortfall=np.zeros(k),
        true_com=trajectory.com.copy(),
        true_velocity=trajectory.com_velocity.copy(),
        pushes=pushes,
        mass_error=0.0,
        noise=0.0,
        seed=0,
    )


def _texts(figure: Figure) -> list[str]:
    return [t.get_text() for ax in figure.axes for t in ax.texts]


def test_stairs_rail_is_not_labelled_wall(stairs: tuple[Scenario, Trajectory]) -> None:
    """The hand of the stairs rests on a vertical surface (normal +y, name right_hand): no text says 'wall'."""
    texts = _texts(plot_trajectory(stairs[1], stairs[0]))
    assert not any("wall" in t for t in texts)
    assert any("vertical surface" in t for t in texts)


def test_fall_is_marked_and_z_limits_stay_sane(walk: tuple[Scenario, Trajectory]) -> None:
    """A fallen closed loop gets one fall marker at its last drawn CoM and a fall line at the fall time on each
    time axis; the z axis stays within 0.1 m of the CoM heights before the fall."""
    scenario, plan = walk
    fallen = _fallen(plan)
    figure = plot_trajectory(fallen, scenario)
    top, coords = figure.axes[0], figure.axes[1:4]
    marks = [line for line in top.get_lines() if line.get_gid() == "fall"]
    assert len(marks) == 1
    first_after = int(np.argmax(plan.t >= FALL_TIME - 1e-9))
    np.testing.assert_allclose([marks[0].get_xdata()[0], marks[0].get_ydata()[0]], fallen.com[first_after, :2])
    for ax in coords:
        lines = [line for line in ax.get_lines() if line.get_gid() == "fall_time"]
        assert len(lines) == 1 and lines[0].get_xdata()[0] == pytest.approx(FALL_TIME)
    low, high = coords[2].get_ylim()
    before = fallen.com[: first_after + 1, 2]
    assert low >= before.min() - 0.1 and high <= before.max() + 0.1


def test_constant_coordinate_has_no_offset_notation(walk: tuple[Scenario, Trajectory]) -> None:
    """A coordinate constant up to 1e-13 noise is drawn on a fixed +-5 cm span with plain tick labels."""
    scenario, plan = walk
    noisy = plan.com.copy()
    noisy[:, 2] = 0.2 + 1e-13 * np.sin(np.arange(len(noisy)))
    figure = plot_trajectory(plan.with_(com=noisy), scenario)
    z_axis: Axes = figure.axes[3]
    figure.canvas.draw()
    assert z_axis.yaxis.get_offset_text().get_text() == ""
    assert z_axis.get_ylim() == pytest.approx((0.15, 0.25))


def test_zmp_skips_push_rows_and_near_horizontal_g_minus_a(walk: tuple[Scenario, Trajectory]) -> None:
    """The push row's ZMP is not drawn, nor a row with a horizontal acceleration of 2 g (g - a tilted 63 degrees,
    past the 60 degree limit); a row with 0.5 g (27 degrees) is, at z = 0."""
    scenario, plan = walk
    acceleration = plan.com_acceleration.copy()
    acceleration[5] = [2 * 9.81, 0, 0]
    acceleration[6] = [0.5 * 9.81, 0, 0]
    pushed = plan.with_(
        com_acceleration=acceleration,
        details=Details(closed_loop=closed_loop(plan, pushes=(Push(1.05, np.array([1.0, 0.0, 0.0])),))),
    )
    zmp = zmp_points(pushed, scenario)
    assert np.isnan(zmp[10]).all() and np.isnan(zmp[5]).all()
    height = plan.com[6, 2]
    np.testing.assert_allclose(zmp[6], [plan.com[6, 0] - 0.5 * height, plan.com[6, 1], 0.0], atol=1e-9)


def test_zero_height_bars_leave_the_legend() -> None:
    """A bar series whose bars are all zero or NaN has no legend entry; one with a bar does."""
    ax = new_figure(4, 3).add_subplot()
    ax.bar([0, 1], [0.0, float("nan")], label="open-loop:aqp")
    ax.bar([0, 1], [0.0, 12.0], label="aqp")
    finish_legend(ax)
    legend = ax.get_legend()
    assert legend is not None
    assert [t.get_text() for t in legend.get_texts()] == ["aqp"]


def test_side_view_only_when_contacts_differ_in_height(
    walk: tuple[Scenario, Trajectory], stairs: tuple[Scenario, Trajectory]
) -> None:
    """Stairs get a fifth (x-z) axes whose supports sit at their phases' heights; the flat walk gets none."""
    assert len(plot_trajectory(walk[1], walk[0]).axes) == 4
    figure = plot_trajectory(stairs[1], stairs[0])
    assert len(figure.axes) == 5
    side = figure.axes[4]
    drawn = {
        round(float(np.mean(line.get_ydata())), 3)
        for line in side.get_lines()
        if str(line.get_gid()).startswith("side_support:")
    }
    phases = {round(float(p.position[2]), 3) for c in stairs[0].contacts for p in c.phases}
    assert drawn == phases
    com = next(line for line in side.get_lines() if line.get_gid() == "side_com")
    np.testing.assert_array_equal(np.asarray(com.get_ydata()), stairs[1].com[:, 2])


def test_closed_loop_title_counts_subproblems_per_period(walk: tuple[Scenario, Trajectory]) -> None:
    """A closed loop's title gives the median subproblems per period (here all 3) and whether it fell, not the
    sum over its windows (3 x rows)."""
    from baloco.plot.figures import describe

    _scenario, plan = walk
    block = closed_loop(plan, fall_time=None)
    block = dataclasses.replace(block, subproblems=np.full(len(plan.com_acceleration), 3, dtype=np.int64))
    title = describe(plan.with_(details=Details(closed_loop=block)))
    assert "median 3 subproblems per period" in title and "did not fall" in title
    assert f"{3 * len(plan.com_acceleration)} subproblems" not in title

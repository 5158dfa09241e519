"""Oracles for the trajectory figures: what is drawn is the trajectory's data, placed where geometry says."""

from __future__ import annotations

import struct
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon, Rectangle
from matplotlib.text import Annotation
from scipy.spatial import Delaunay

import baloco
from baloco.model import Scenario
from baloco.plot.figures import flight_intervals, footprints, plot_trajectory
from baloco.trajectory import ClosedLoopDetails, Details, JerkPlanDetails, Push, Trajectory
from builders import builtin


@pytest.fixture(scope="module")
def walk() -> Scenario:
    return builtin("walk")


@pytest.fixture(scope="module")
def walk_converged(walk: Scenario) -> Trajectory:
    return baloco.solve(walk)


@pytest.fixture(scope="module")
def walk_figure(walk: Scenario, walk_converged: Trajectory) -> Figure:
    return plot_trajectory(walk_converged, walk)


def _top(figure: Figure) -> Axes:
    return figure.axes[0]


def _line(ax: Axes, gid: str) -> Line2D:
    found = [line for line in ax.get_lines() if line.get_gid() == gid]
    assert len(found) == 1, f"expected one line with gid {gid!r}, found {len(found)}"
    return found[0]


def _xy(line: Line2D) -> np.ndarray:
    return np.column_stack([np.asarray(line.get_xdata(), dtype=float), np.asarray(line.get_ydata(), dtype=float)])


def test_com_line_is_the_trajectory_x_y(walk_figure: Figure, walk_converged: Trajectory) -> None:
    """The blue top-view line is exactly the CoM's x and y columns, in sample order."""
    np.testing.assert_array_equal(_xy(_line(_top(walk_figure), "com")), walk_converged.com[:, :2])


def test_coordinate_panels_are_the_trajectory_columns(walk_figure: Figure, walk_converged: Trajectory) -> None:
    """The three time panels plot x, y and z of the CoM against the sample times."""
    for d, ax in enumerate(walk_figure.axes[1:4]):
        line = _line(ax, f"com_{'xyz'[d]}")
        np.testing.assert_array_equal(np.asarray(line.get_xdata(), dtype=float), walk_converged.t)
        np.testing.assert_array_equal(np.asarray(line.get_ydata(), dtype=float), walk_converged.com[:, d])


def test_projected_zmp_lies_on_the_ground_along_g_minus_a(walk_figure: Figure, walk_converged: Trajectory) -> None:
    """Each red point is where the line from the CoM along g - a meets z = 0 (eq. 10), computed here by hand."""
    zmp = _xy(_line(_top(walk_figure), "zmp"))
    g = walk_converged.gravity
    for i, (com, acc) in enumerate(zip(walk_converged.com, walk_converged.com_acceleration, strict=False)):
        direction = g - acc
        s = -com[2] / direction[2]
        assert s > 0
        expected = com + s * direction
        assert expected[2] == pytest.approx(0.0, abs=1e-12)
        np.testing.assert_allclose(zmp[i], expected[:2], atol=1e-12)
        # and the drawn point, lifted to z = 0, is collinear with x and g - a
        lifted = np.array([*zmp[i], 0.0])
        assert np.linalg.norm(np.cross(lifted - com, direction)) == pytest.approx(0.0, abs=1e-9)


def test_balanced_flat_walk_has_its_zmp_inside_the_support_polygon(
    walk_figure: Figure, walk_converged: Trajectory, walk: Scenario
) -> None:
    """On coplanar flat contacts a balanced sample's projected ZMP is inside the convex hull of its contact points."""
    assert walk_converged.is_balanced
    zmp = _xy(_line(_top(walk_figure), "zmp"))
    for i in range(len(walk_converged.com_acceleration)):
        corners = walk.contact_sets[i].points[:, :2]
        hull = Delaunay(corners)
        centre = corners.mean(axis=0)
        # shrink the test point towards the centre by 1e-6 m to absorb the check's tolerance
        point = zmp[i] + 1e-6 * (centre - zmp[i]) / max(np.linalg.norm(centre - zmp[i]), 1e-12)
        assert hull.find_simplex(point) >= 0 or np.linalg.norm(zmp[i] - point) < 1e-5, f"sample {i}"


def test_one_grey_polygon_per_foot_phase_at_the_scenario_corners(walk_figure: Figure, walk: Scenario) -> None:
    """Each phase of each foot is one polygon whose vertices are position ± length/2 x ± width/2 y."""
    patches = [p for p in _top(walk_figure).patches if isinstance(p, Polygon)]
    expected = [(c.name, ph) for c in walk.contacts for ph in c.phases]
    assert len(patches) == len(expected)
    drawn = sorted(np.round(np.asarray(p.get_xy())[:-1], 9).tolist() for p in patches)
    for name, phase in expected:
        assert any(p.get_gid() == f"support:{name}" for p in patches)
        length, width = 0.283, 0.1045
        corners = [
            [phase.position[0] + sx * length / 2, phase.position[1] + sy * width / 2]
            for sx in (-1, 1)
            for sy in (-1, 1)
        ]
        assert any(sorted(map(tuple, np.round(corners, 9))) == sorted(map(tuple, polygon)) for polygon in drawn), (
            f"{name} at {phase.position}"
        )


def test_supports_from_the_file_alone_match_the_scenario(walk_converged: Trajectory, walk: Scenario) -> None:
    """Without the scenario the footprints read from the trajectory's contact points are the same places and times."""
    with_scenario = {(f.name, f.points.round(9).tobytes()): f.intervals for f in footprints(walk_converged, walk)}
    from_file = {(f.name, f.points.round(9).tobytes()): f.intervals for f in footprints(walk_converged)}
    assert with_scenario.keys() == from_file.keys()
    for key, intervals in with_scenario.items():
        np.testing.assert_allclose(from_file[key], intervals, atol=1e-9)
    phases = {(c.name, ph.start, walk.duration if ph.end is None else ph.end) for c in walk.contacts for ph in c.phases}
    drawn = {(f.name, round(a, 6), round(b, 6)) for f in footprints(walk_converged, walk) for a, b in f.intervals}
    # phase boundaries land on the sample grid: a phase [start, end) covers samples start..end - dt
    assert drawn == {(n, round(np.ceil(a / walk.dt - 1e-9) * walk.dt, 6), round(b, 6)) for n, a, b in phases}


def test_hand_contact_is_a_marker_at_the_hand(tmp_path: Path) -> None:
    """walk-hand's right hand is drawn as one marker at its (x, y), with a label naming it."""
    scenario = builtin("walk-hand")
    trajectory = baloco.solve(scenario, subproblems=4)
    figure = plot_trajectory(trajectory, scenario)
    marker = _line(_top(figure), "point_contact:right_hand")
    hand = scenario.contacts[2].phases[0].position
    np.testing.assert_allclose(_xy(marker), [hand[:2]])
    texts = [t.get_text() for t in _top(figure).texts]
    assert any("right hand" in text for text in texts)


def test_unbalanced_samples_are_marked_at_their_com(walk_converged: Trajectory, walk: Scenario) -> None:
    """The highlighted samples are the CoM rows of the trajectory's unbalanced times, and only those."""
    flagged = walk_converged.with_verdict(replace(walk_converged.verdict, unbalanced_times=(1.0, 2.3)))
    line = _line(_top(plot_trajectory(flagged, walk)), "unbalanced")
    np.testing.assert_allclose(_xy(line), walk_converged.com[[10, 23], :2])
    assert not [x for x in _top(plot_trajectory(walk_converged, walk)).get_lines() if x.get_gid() == "unbalanced"]


def test_flight_phase_is_shaded_where_no_contact_is_active() -> None:
    """jump's flight (right foot off at 2.0 s, left foot down at 2.4 s) is the one shaded interval."""
    scenario = builtin("jump")
    trajectory = baloco.solve(scenario, subproblems=4)
    np.testing.assert_allclose(flight_intervals(trajectory), [(2.0, 2.4)], atol=1e-9)
    figure = plot_trajectory(trajectory, scenario)
    for ax in figure.axes[1:4]:
        spans = [p for p in ax.patches if p.get_gid() == "span:flight"]
        assert len(spans) == 1
        span = spans[0]
        assert isinstance(span, Rectangle)
        assert (span.get_x(), span.get_x() + span.get_width()) == pytest.approx((2.0, 2.4))
    # no projected ZMP in flight (a = g: eq. 10 has no point)
    zmp = _xy(_line(_top(figure), "zmp"))
    assert np.isnan(zmp[20:24]).all() and np.isfinite(zmp[:20]).all()


def test_reference_is_drawn_dashed_when_the_trajectory_has_one(walk_converged: Trajectory, walk: Scenario) -> None:
    """A jerk plan's reference appears as a dashed line in each coordinate panel, with its own values."""
    reference = np.column_stack(
        [
            np.linspace(0.14, 0.85, len(walk_converged.t)),
            np.zeros(len(walk_converged.t)),
            np.full(len(walk_converged.t), 0.6),
        ]
    )
    k = len(walk_converged.t) - 1
    plan = JerkPlanDetails(
        np.zeros((k, 3)), reference, np.zeros(k + 1), 0.0, "hull", np.zeros(k + 1, np.int64), "zero", 1
    )
    figure = plot_trajectory(walk_converged.with_(details=Details(jerk_plan=plan)), walk)
    for d, ax in enumerate(figure.axes[1:4]):
        line = _line(ax, f"reference_{'xyz'[d]}")
        assert line.get_linestyle() == "--"
        np.testing.assert_array_equal(np.asarray(line.get_ydata(), dtype=float), reference[:, d])


def closed_loop_with(pushes: tuple[Push, ...]) -> ClosedLoopDetails:
    """A closed-loop block of no period that holds only ``pushes``."""
    empty = np.zeros(0)
    rows = np.zeros((0, 3))
    return ClosedLoopDetails(
        "aqp", 1.6, 0.1, 0, True, False, None, "", empty, np.zeros(0, np.int64), (), rows, rows, empty,
        np.zeros((1, 3)), np.zeros((1, 3)), pushes, 0.0, 0.0, 0,
    )  # fmt: skip


def test_closed_loop_draws_the_open_loop_plan_and_the_pushes(walk_converged: Trajectory, walk: Scenario) -> None:
    """The open-loop plan is a thin dashed line with its own data; each push is an arrow starting at the CoM then."""
    open_loop = baloco.solve(walk, subproblems=2)
    pushes = (Push(1.25, np.array([0.0, 5.0, 0.0])), Push(3.0, np.array([2.0, -1.0, 0.0])))
    closed = walk_converged.with_(details=Details(closed_loop=closed_loop_with(pushes)))
    figure = plot_trajectory(closed, walk, closed_loop_of=open_loop)
    line = _line(_top(figure), "open_loop")
    np.testing.assert_array_equal(_xy(line), open_loop.com[:, :2])
    assert line.get_linestyle() == "--" and line.get_linewidth() < _line(_top(figure), "com").get_linewidth()
    arrows = [a for a in _top(figure).texts if isinstance(a, Annotation) and a.arrow_patch is not None]
    assert len(arrows) == len(pushes)
    for arrow, push in zip(arrows, pushes, strict=True):
        at = [np.interp(push.time, closed.t, closed.com[:, d]) for d in range(2)]
        np.testing.assert_allclose(arrow.xyann, at)
        direction = np.asarray(arrow.xy) - np.asarray(arrow.xyann)
        impulse = push.impulse[:2]
        cross = direction[0] * impulse[1] - direction[1] * impulse[0]
        assert cross == pytest.approx(0.0, abs=1e-12) and direction @ impulse > 0


def test_png_written_at_150_dpi_with_equal_aspect_top_view(
    tmp_path: Path, walk_converged: Trajectory, walk: Scenario
) -> None:
    """``out`` writes a PNG whose pixel size is the figure size times 150 dpi; the top view has equal aspect."""
    out = tmp_path / "fig.png"
    figure = plot_trajectory(walk_converged, walk, out)
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", data[16:24])
    inches = figure.get_size_inches()
    assert (width, height) == (round(inches[0] * 150), round(inches[1] * 150))
    assert _top(figure).get_aspect() == 1.0


def test_plot_of_a_saved_file_draws_the_same_com(tmp_path: Path, walk_converged: Trajectory) -> None:
    """A trajectory read back from its JSON file draws the same CoM and ZMP as the one in memory."""
    path = tmp_path / "walk.json"
    walk_converged.save(path)
    loaded = plot_trajectory(Trajectory.load(path))
    direct = plot_trajectory(walk_converged)
    for gid in ("com", "zmp"):
        np.testing.assert_allclose(_xy(_line(_top(loaded), gid)), _xy(_line(_top(direct), gid)), atol=1e-12)

"""The viewer in a real browser: headless Chromium, no network, opens the page file and renders it.

Skips with the reason when Chromium is not installed (``.ci/browser`` installs Debian's package). Screenshots
stay in the test's temporary folder.
"""

from __future__ import annotations

import base64
import html
import json
import re
import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from matplotlib.image import imread
from numpy.typing import NDArray

import baloco
from baloco.cli import main
from baloco.model import Scenario, parse_scenario
from baloco.model.contacts import make_support
from baloco.trajectory import Trajectory
from baloco.view import COLORS, write_view
from baloco.view.robot import robot_scene
from baloco.view.scene import MARKER_COLORS, PATH_COLORS
from builders import builtin, foot, scenario_data

pytestmark = pytest.mark.slow

BROWSER = shutil.which("chromium") or shutil.which("chromium-headless-shell")
WIDTH, HEIGHT = 1000, 700
COLOR_TOLERANCE = 6  # [of 255] antialiasing and rounding of the flat (unlit) colours
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",  # software WebGL
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--proxy-server=127.0.0.1:9",  # no network: any request would fail
    "--host-resolver-rules=MAP * ~NOTFOUND",
    f"--window-size={WIDTH},{HEIGHT}",
]

if BROWSER is None:
    pytest.skip("chromium is not installed (run .ci/browser to install Debian's package)", allow_module_level=True)


def _chromium(tmp: Path, url: str, *mode: str) -> str:
    profile = tmp / f"profile-{len(list(tmp.glob('profile-*')))}"
    profile.mkdir()
    assert BROWSER is not None
    done = subprocess.run(
        [BROWSER, *FLAGS, f"--user-data-dir={profile}", *mode, url], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout


def screenshot(tmp: Path, page: Path, fragment: str, name: str) -> NDArray[np.float64]:
    """RGB pixels [0..255] of the page at URL fragment ``fragment``, saved as ``name`` in ``tmp``."""
    png = tmp / name
    _chromium(tmp, f"{page.as_uri()}#{fragment}", f"--screenshot={png}")
    return np.asarray(imread(png)[..., :3], dtype=float) * 255.0


def page_errors(tmp: Path, page: Path) -> tuple[bool, str]:
    """Whether the page finished drawing, and the errors its collector wrote into the DOM."""
    dom = _chromium(tmp, page.as_uri(), "--dump-dom")
    ready = re.search(r"<body[^>]*data-ready=\"1\"", dom) is not None
    errors = re.search(r'<pre id="baloco-errors">(.*?)</pre>', dom, re.S)
    return ready, "" if errors is None else errors.group(1).strip()


def page_state(tmp: Path, page: Path, fragment: str = "") -> tuple[dict[str, Any], str]:
    """The page's ``data-*`` attributes of its body after drawing (JSON-decoded where JSON), and its legend text."""
    dom = _chromium(tmp, f"{page.as_uri()}#{fragment}", "--dump-dom")
    body = re.search(r"<body([^>]*)>", dom)
    assert body is not None
    state: dict[str, Any] = {}
    for key, value in re.findall(r'data-([a-z]+)="([^"]*)"', body.group(1)):
        text = html.unescape(value)
        state[key] = json.loads(text) if text[:1] in "[{" else text
    legend = re.search(r'<div id="baloco-legend">(.*?)</div><div id="baloco-scale">', dom, re.S)
    assert legend is not None
    return state, html.unescape(re.sub(r"<[^>]+>", " ", legend.group(1)))


def assert_framed(frame: dict[str, Any], points: NDArray[np.float64]) -> None:
    """The page's framing box holds ``points`` and each of its corners projects inside the view, in front of
    the camera (normalised device coordinates within [-1, 1])."""
    low, high = (np.array(corner) for corner in frame["box"])
    assert np.all(points >= low - 1e-3) and np.all(points <= high + 1e-3), "the box misses part of the scene"
    corners = np.array(frame["corners"])
    assert corners.shape == (8, 3)
    assert np.all(np.abs(corners) < 1.0), f"a corner of the scene's box is outside the view: {corners.tolist()}"
    assert np.abs(corners[:, :2]).max() > 0.6, "the scene fills less than a small part of the view"


def mask(pixels: NDArray[np.float64], color: str) -> NDArray[np.bool_]:
    """Pixels within :data:`COLOR_TOLERANCE` of the hex ``color``."""
    rgb = np.array([int(color[k : k + 2], 16) for k in (1, 3, 5)], dtype=float)
    return np.asarray(np.all(np.abs(pixels - rgb) <= COLOR_TOLERANCE, axis=-1))


@pytest.fixture(scope="module")
def stairs_page(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Scenario, Trajectory]:
    scenario = builtin("stairs")
    trajectory = baloco.solve(scenario, method="fppsca")
    folder = tmp_path_factory.mktemp("browser")
    return write_view(folder / "stairs.html", scenario, [trajectory]), scenario, trajectory


def test_scene_renders_contacts_and_com_path(stairs_page: tuple[Path, Scenario, Trajectory]) -> None:
    """The canvas is not blank: the foot patches' colour and the CoM path's colour are both in the screenshot."""
    page = stairs_page[0]
    pixels = screenshot(page.parent, page, "t=0", "stairs-t0.png")
    canvas = pixels[: HEIGHT - 60]  # above the control bar
    assert not np.all(canvas == canvas[0, 0]), "blank canvas"
    assert mask(canvas, COLORS["foot"]).sum() > 200, "no foot patch drawn"
    assert mask(canvas, PATH_COLORS[0]).sum() > 200, "no CoM path drawn"


def test_slider_time_moves_the_com_marker(stairs_page: tuple[Path, Scenario, Trajectory]) -> None:
    """At t = 0 and t = T the CoM marker's pixels are in different places, and the rest of the picture
    (outside both markers) barely changes."""
    page, scenario, _ = stairs_page
    start = screenshot(page.parent, page, "t=0&forces=0&zmp=0&info=0", "stairs-start.png")
    end = screenshot(page.parent, page, f"t={scenario.duration}&forces=0&zmp=0&info=0", "stairs-end.png")
    first, last = mask(start, MARKER_COLORS[0]), mask(end, MARKER_COLORS[0])
    assert first.sum() > 100 and last.sum() > 100, "CoM marker not found"
    centre = [np.argwhere(m).mean(axis=0) for m in (first, last)]
    assert np.linalg.norm(centre[0] - centre[1]) > 50, "the marker did not move"
    assert not np.any(first & last)
    differ = np.any(np.abs(start - end) > COLOR_TOLERANCE, axis=-1)
    assert differ[first].mean() > 0.9 and differ[last].mean() > 0.9


@pytest.mark.parametrize("name", ["walk", "walk-hand", "jump", "jump-reach", "stairs", "fpp-walk", "fpp-walk-hand"])
def test_built_in_views_render_without_errors(name: str, tmp_path: Path) -> None:
    """The viewer of every built-in scenario with its plan draws to the end with no error logged."""
    scenario = builtin(name)
    method = "fppsca" if name.startswith("fpp") or name == "stairs" else "aqp"
    page = write_view(tmp_path / f"{name}.html", scenario, [baloco.solve(scenario, method=method)])
    ready, errors = page_errors(tmp_path, page)
    assert errors == ""
    assert ready


def test_default_camera_frames_the_stairs_and_labels_treads_as_steps(
    stairs_page: tuple[Path, Scenario, Trajectory],
) -> None:
    """The default camera shows the whole box of the supports and the CoM path; a tread's label says a step at
    its height, and no label puts a raised foot on the ground."""
    page, scenario, trajectory = stairs_page
    state, _ = page_state(page.parent, page)
    supports = [make_support(contact, phase) for contact in scenario.contacts for phase in contact.phases]
    points = np.vstack([trajectory.com, *(s.points for s in supports)])
    assert_framed(state["frame"], points)
    labels = state["labels"]
    assert any("on a step, z = 0.30 m" in text for text in labels)
    assert not any("on the ground, z = 0.15" in text or "on the ground, z = 0.30" in text for text in labels)


@pytest.fixture(scope="module")
def failed_whole_body(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any], Trajectory]:
    """``walk`` (not fitted to Romeo, only given its mass) planned by aqp and executed on Romeo: not executable
    (docs/robot.md, "The paper's scenarios on Romeo")."""
    pytest.importorskip("pinocchio")
    pytest.importorskip("pink")
    from baloco.robot.models import load_robot

    folder = tmp_path_factory.mktemp("whole-body")
    walk = str(folder / "walk.yaml")  # the paper's walk with Romeo's mass, so that only the motion fails
    baloco.save_scenario(builtin("walk").with_mass(load_robot("romeo").mass), walk)
    plan = baloco.solve(baloco.load_scenario(walk), robot=False)
    plan.save(folder / "walk.json")
    assert main(["execute", walk, str(folder / "walk.json"), "--robot", "romeo", "--out", str(folder / "wb")]) == 3
    whole_body = json.loads((folder / "wb" / "whole_body.json").read_text(encoding="utf-8"))
    page = folder / "wb.html"
    assert main(["view", walk, str(folder / "walk.json"), "--whole-body", str(folder / "wb"), "--out", str(page)]) == 0
    return page, whole_body, plan


def test_legend_gives_a_failed_whole_body_runs_verdict(
    failed_whole_body: tuple[Path, dict[str, Any], Trajectory],
) -> None:
    """Over a whole-body run whose file says ``executable: false``, the legend says NOT executable with the
    file's first reason, beside the plan's own (balanced) verdict."""
    page, whole_body, plan = failed_whole_body
    assert whole_body["executable"] is False and whole_body["reasons"]
    _, legend = page_state(page.parent, page)
    assert "robot romeo (whole body): NOT executable" in legend
    assert whole_body["reasons"][0] in legend
    assert plan.is_balanced and "balanced" in legend


def test_default_camera_frames_the_robot_in_every_pose(
    failed_whole_body: tuple[Path, dict[str, Any], Trajectory],
) -> None:
    """The default camera's box holds the CoM path and the origin of every robot mesh in every pose (its head
    and trunk included), and each corner of the box projects inside the view; a screenshot shows the robot."""
    page, _, plan = failed_whole_body
    state, _ = page_state(page.parent, page)
    robot = robot_scene(page.parent / "wb")
    poses = np.frombuffer(base64.b64decode(robot["poses"]), dtype="<f4").reshape(len(robot["t"]), -1, 7)
    origins = poses[:, :, :3].reshape(-1, 3).astype(float)
    assert origins[:, 2].max() > 1.0, "Romeo's head should be above 1 m"
    assert_framed(state["frame"], np.vstack([plan.com, origins]))
    pixels = screenshot(page.parent, page, "t=1.5", "whole-body.png")
    canvas = pixels[: HEIGHT - 60]
    assert not np.all(canvas == canvas[0, 0])


def test_the_page_draws_every_solid_of_the_terrain_where_the_scenario_puts_it(tmp_path: Path) -> None:
    """A page of a foot on a box turned by 0.5 rad beside a sloping rail has one mesh per solid, named by its key:
    the box mesh's world corners are the box's (:meth:`Box.corners`, within 0.1 mm, any order) and the rail
    mesh's axis runs between the file's ends; the stairs page draws its four solids."""
    data = scenario_data([foot("left_foot", (1.0, 2.0, 0.3))])
    data["terrain"] = [
        {"box": {"center": [1.0, 2.0, 0.15], "size": [0.8, 0.4, 0.3], "yaw": 0.5}},
        {"cylinder": {"from": [0.0, 1.5, 0.8], "to": [2.0, 1.5, 1.2], "radius": 0.03}},
    ]
    scenario = parse_scenario(data)
    page = write_view(tmp_path / "terrain.html", scenario, [])
    state, _ = page_state(tmp_path, page)
    box, rail = state["terrain"]
    assert (box["name"], rail["name"]) == ("terrain[0]", "terrain[1]")
    drawn, expected = np.array(box["corners"]), scenario.terrain[0].corners()  # type: ignore[union-attr]
    assert all(np.min(np.linalg.norm(drawn - corner, axis=1)) < 1e-4 for corner in expected)
    ends = np.array(rail["ends"])
    np.testing.assert_allclose(sorted(ends.tolist()), [[0.0, 1.5, 0.8], [2.0, 1.5, 1.2]], atol=1e-5)
    stairs = write_view(tmp_path / "stairs.html", builtin("stairs"), [])
    names = [solid["name"] for solid in page_state(tmp_path, stairs)[0]["terrain"]]
    assert names == [f"terrain[{i}]" for i in range(4)]

"""Oracles for the 3D viewer's page and scene: self-contained, small, and drawing the trajectory's physics."""

from __future__ import annotations

import html
import itertools
import json
import math
import re
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import baloco
from baloco.cli import main
from baloco.control.mpc import run
from baloco.control.plant import Disturbances, Push
from baloco.model import Scenario, parse_scenario
from baloco.model.contacts import surface_kind
from baloco.trajectory import Trajectory
from baloco.view import Overlay, build_view, scene, show, write_view
from builders import builtin, foot, scenario_data

MAX_BYTES = 5_000_000


@pytest.fixture(scope="module")
def stairs() -> tuple[Scenario, Trajectory]:
    scenario = builtin("stairs")
    return scenario, baloco.solve(scenario, method="fppsca")


@pytest.fixture(scope="module")
def pushed() -> tuple[Scenario, Trajectory, Trajectory]:
    """walk-hand planned by aqp, and its closed loop pushed hard sideways at 2.2 s (it falls)."""
    scenario = builtin("walk-hand")
    plan = baloco.solve(scenario)
    closed = run(scenario, disturbances=Disturbances(pushes=(Push(2.2, np.array([0.0, 80.0, 0.0])),))).trajectory()
    return scenario, plan, closed


class _Tags(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict[str, str | None]]] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append((tag, dict(attrs)))


def _data(page: str) -> dict[str, Any]:
    match = re.search(r'<script type="application/json" id="baloco-data">(.*?)</script>', page, re.S)
    assert match is not None
    data: dict[str, Any] = json.loads(match.group(1).replace("<\\/", "</"))
    return data


def test_page_loads_nothing_from_outside(stairs: tuple[Scenario, Trajectory]) -> None:
    """No element of the page refers to another file or address: every script is inline, no link, image or frame."""
    parser = _Tags()
    parser.feed(build_view(*stairs[:1], [stairs[1]]).html)
    tags = parser.tags
    assert [t for t, a in tags if t == "script" and "src" in a] == []
    assert [t for t, _ in tags if t in ("link", "img", "iframe", "object", "embed", "base")] == []
    assert sum(t == "script" for t, _ in tags) == 4  # error collector, data, three.js, viewer


@pytest.mark.slow
def test_page_is_at_most_5_mb_for_a_closed_loop_and_its_plan(pushed: tuple[Scenario, Trajectory, Trajectory]) -> None:
    """Two overlaid trajectories without a robot stay under the issue's 5 MB."""
    scenario, plan, closed = pushed
    assert len(build_view(scenario, [plan, closed]).html.encode()) <= MAX_BYTES


def test_forces_sum_to_the_newton_equation(stairs: tuple[Scenario, Trajectory]) -> None:
    """On every balanced row the drawn contact forces sum to M (a - g) (Newton), within the balance tolerance."""
    scenario, trajectory = stairs
    data = scene(scenario, [Overlay(trajectory, "plan")])["trajectories"][0]
    weight = scenario.mass * np.linalg.norm(scenario.gravity)
    for i, forces in enumerate(data["forces"]):
        total = np.sum(np.array(forces).reshape(-1, 6)[:, 3:], axis=0)
        expected = scenario.mass * (trajectory.com_acceleration[i] - scenario.gravity)
        assert np.linalg.norm(total - expected) <= 2e-3 * weight


def test_zmp_lies_on_the_line_along_g_minus_a(stairs: tuple[Scenario, Trajectory]) -> None:
    """Each drawn ZMP is on the line from the CoM along g - a (cross product zero), at a foot's height."""
    scenario, trajectory = stairs
    data = scene(scenario, [Overlay(trajectory, "plan")])["trajectories"][0]
    feet = {round(float(c.phases[k].position[2]), 6) for c in scenario.contacts for k in range(len(c.phases))}
    shown = 0
    for i, zmp in enumerate(data["zmp"]):
        if zmp is None:
            continue
        d = np.array(zmp) - trajectory.com[i]
        g_a = trajectory.gravity - trajectory.com_acceleration[i]
        assert np.linalg.norm(np.cross(d, g_a)) <= 1e-3 * np.linalg.norm(d) * np.linalg.norm(g_a) + 1e-9
        assert round(zmp[2], 3) in {round(z, 3) for z in feet}
        shown += 1
    assert shown > len(data["zmp"]) // 2


@pytest.mark.slow
def test_closed_loop_shows_push_and_fall_and_stops_there(pushed: tuple[Scenario, Trajectory, Trajectory]) -> None:
    """The pushed closed loop carries its push (time, impulse) and its fall; its path ends at the first sample
    at or after the fall."""
    scenario, plan, closed = pushed
    block = closed.details.closed_loop
    assert block is not None and block.fell and block.fall_time is not None
    data = scene(scenario, [Overlay(plan, "plan"), Overlay(closed, "closed")])
    drawn = data["trajectories"][1]
    assert [(p["time"], p["impulse"]) for p in drawn["pushes"]] == [(2.2, [0.0, 80.0, 0.0])]
    assert drawn["fall"]["time"] == pytest.approx(block.fall_time)
    assert drawn["t"][-1] >= block.fall_time > drawn["t"][-2]
    assert data["trajectories"][0]["fall"] is None and len(data["trajectories"][0]["t"]) == len(plan.t)


def test_stairs_scene_has_steps_at_their_heights_and_a_vertical_surface(stairs: tuple[Scenario, Trajectory]) -> None:
    """Every phase of the stairs is a support at the height of its phase; the hand is not called a wall."""
    scenario, trajectory = stairs
    supports = scene(scenario, [Overlay(trajectory, "plan")])["supports"]
    phases = [(c.name, float(p.position[2])) for c in scenario.contacts for p in c.phases]
    assert [s["name"] for s in supports] == [name for name, _ in phases]
    assert [s["position"][2] for s in supports] == pytest.approx([z for _, z in phases])
    hand = next(s for s in supports if s["name"] == "right_hand")
    assert "wall" not in hand["label"] and "vertical surface" in hand["label"]


def test_stairs_treads_are_steps_and_the_floor_is_the_ground(stairs: tuple[Scenario, Trajectory]) -> None:
    """A foot phase at z = 0 is labelled on the ground; one on a tread (0.15 m, 0.30 m) on a step at its height,
    never on the ground."""
    scenario, trajectory = stairs
    for support in scene(scenario, [Overlay(trajectory, "plan")])["supports"]:
        if support["role"] != "foot":
            continue
        z = support["position"][2]
        expected = "on the ground" if z == 0.0 else "on a step"
        assert expected in support["label"] and f"z = {z:.2f} m" in support["label"], support["label"]


def test_trajectory_carries_its_task_verdict(stairs: tuple[Scenario, Trajectory]) -> None:
    """The scene's trajectory holds the plan's own task verdict (done and reasons), for the legend."""
    scenario, trajectory = stairs
    assert trajectory.task is not None
    drawn = scene(scenario, [Overlay(trajectory, "plan")])["trajectories"][0]
    assert drawn["task"]["done"] is trajectory.task.done
    assert drawn["task"]["reasons"] == list(trajectory.task.reasons)


def test_surface_kind_reads_the_name_then_the_normal() -> None:
    """A surface word in the name wins; otherwise the normal says ground, vertical or inclined."""
    assert surface_kind("right_hand_rail", np.array([0.0, 1.0, 0.0])) == "rail"
    assert surface_kind("left_hand", np.array([0.0, 1.0, 0.0])) == "vertical surface"
    assert surface_kind("left_foot", np.array([0.0, 0.0, 1.0])) == "ground"
    assert surface_kind("knee", np.array([0.0, 0.6, 0.8])) == "inclined surface"


def test_jupyter_iframe_holds_the_same_page(stairs: tuple[Scenario, Trajectory]) -> None:
    """The inline view is an iframe whose srcdoc, unescaped, is exactly the page written to disk."""
    view = show(stairs[0], stairs[1])
    match = re.fullmatch(r'<iframe srcdoc="([^"]*)".*</iframe>', view._repr_html_(), re.S)
    assert match is not None
    assert html.unescape(match.group(1)) == view.html


def test_trajectory_repr_is_short(stairs: tuple[Scenario, Trajectory]) -> None:
    """A trajectory's repr is one short line naming its scenario, method and verdict (not 20 kB of arrays)."""
    text = repr(stairs[1])
    assert len(text) < 200 and "\n" not in text
    assert all(word in text for word in ("stairs", "fppsca", "balanced"))


def test_cli_writes_the_page_and_rejects_a_bad_file(tmp_path: Path, stairs: tuple[Scenario, Trajectory]) -> None:
    """`baloco view` writes a page that holds the trajectory's CoM; a bad trajectory file exits 2 naming it."""
    plan = tmp_path / "plan.json"
    stairs[1].save(plan)
    out = tmp_path / "view.html"
    assert main(["view", "stairs", str(plan), "--out", str(out)]) == 0
    com = _data(out.read_text(encoding="utf-8"))["trajectories"][0]["com"]
    np.testing.assert_allclose(com, stairs[1].com, atol=1e-4)
    bad = tmp_path / "bad.json"
    bad.write_text("{}", encoding="utf-8")
    assert main(["view", "stairs", str(bad), "--out", str(out)]) == 2


def test_cli_whole_body_missing_folder_is_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--whole-body on a folder without whole_body.json exits 2 with a message naming the file."""
    pytest.importorskip("pinocchio")
    assert main(["view", "walk", "--whole-body", str(tmp_path), "--out", str(tmp_path / "v.html")]) == 2
    assert "whole_body.json" in capsys.readouterr().err


def test_write_view_returns_the_written_path(tmp_path: Path, stairs: tuple[Scenario, Trajectory]) -> None:
    """write_view writes the page where asked, in a new folder if needed, and returns that path."""
    path = write_view(tmp_path / "figs" / "fig8_stairs.html", stairs[0], [stairs[1]], labels=["FPP-SCA plan"])
    assert path == tmp_path / "figs" / "fig8_stairs.html"
    assert _data(path.read_text(encoding="utf-8"))["trajectories"][0]["label"] == "FPP-SCA plan"


def yawed_terrain() -> Scenario:
    """A foot on a box turned by 0.5 rad, beside a sloping rail."""
    data = scenario_data([foot("left_foot", (1.0, 2.0, 0.3))])
    data["terrain"] = [
        {"box": {"center": [1.0, 2.0, 0.15], "size": [0.8, 0.4, 0.3], "yaw": 0.5}},
        {"cylinder": {"from": [0.0, 1.5, 0.8], "to": [2.0, 1.5, 1.2], "radius": 0.03}},
    ]
    return parse_scenario(data)


def test_scene_terrain_gives_each_box_its_corners_and_each_rail_its_ends() -> None:
    """The scene's terrain names each solid by its key; a box's corners are its centre plus (±lx/2, ±ly/2, ±lz/2)
    turned by its yaw about z (computed here with an explicit rotation matrix), a rail's ends and radius are the
    file's."""
    scenario = yawed_terrain()
    box, rail = scene(scenario, [])["terrain"]
    assert (box["name"], box["kind"], rail["name"], rail["kind"]) == ("terrain[0]", "box", "terrain[1]", "cylinder")
    c, s = math.cos(0.5), math.sin(0.5)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    half = np.array([0.4, 0.2, 0.15])
    expected = [np.array([1.0, 2.0, 0.15]) + turn @ (half * signs) for signs in itertools.product((1, -1), repeat=3)]
    got = np.array(box["corners"])
    assert got.shape == (8, 3)
    for corner in expected:
        assert np.min(np.linalg.norm(got - corner, axis=1)) < 1e-4  # rounded to 0.1 mm
    assert rail["from"] == [0.0, 1.5, 0.8] and rail["to"] == [2.0, 1.5, 1.2] and rail["radius"] == 0.03


def test_a_scene_without_terrain_has_none() -> None:
    """A scenario without terrain (the 0.2 meaning) gives an empty terrain list."""
    assert scene(builtin("walk"), [])["terrain"] == []

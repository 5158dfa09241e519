"""The viewer in a real browser: headless Chromium, no network, opens the page file and renders it.

Skips with the reason when Chromium is not installed (``.ci/browser`` installs Debian's package). Screenshots
stay in the test's temporary folder.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread
from numpy.typing import NDArray

import baloco
from baloco.model import Scenario
from baloco.trajectory import Trajectory
from baloco.view import COLORS, write_view
from baloco.view.scene import MARKER_COLORS, PATH_COLORS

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


def mask(pixels: NDArray[np.float64], color: str) -> NDArray[np.bool_]:
    """Pixels within :data:`COLOR_TOLERANCE` of the hex ``color``."""
    rgb = np.array([int(color[k : k + 2], 16) for k in (1, 3, 5)], dtype=float)
    return np.asarray(np.all(np.abs(pixels - rgb) <= COLOR_TOLERANCE, axis=-1))


@pytest.fixture(scope="module")
def stairs_page(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Scenario, Trajectory]:
    scenario = baloco.load_scenario("stairs")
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
    scenario = baloco.load_scenario(name)
    method = "fppsca" if name.startswith("fpp") or name == "stairs" else "aqp"
    page = write_view(tmp_path / f"{name}.html", scenario, [baloco.solve(scenario, method=method)])
    ready, errors = page_errors(tmp_path, page)
    assert errors == ""
    assert ready

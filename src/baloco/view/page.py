"""The viewer page: one self-contained HTML file with three.js, the scene data and the viewer's script inlined.

The page loads nothing: no network, no server, no other file. :func:`write_view`
writes it, :func:`show` returns a :class:`View` that displays it inline in
Jupyter (an ``iframe`` whose ``srcdoc`` is the same page).
"""

from __future__ import annotations

import html
import json
import re
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path
from string import Template
from typing import Any

from ..files import write_file
from ..model import Scenario
from ..trajectory import Trajectory
from .scene import Overlay, scene

THREE_VERSION = "0.170.0"  # vendor/README.md says how the file was obtained
JUPYTER_HEIGHT = 560  # [px] height of the inline view


def _text(name: str) -> str:
    return resources.files("baloco.view").joinpath(name).read_text(encoding="utf-8")


@cache
def three_script() -> str:
    """three.js (``vendor/three.module.min.js``, an ES module) as a classic script defining a global ``THREE``.

    The module's single closing ``export{a as B, ...}`` becomes the returned object of a function, so the page
    needs no module loader (ES modules cannot be imported from an inline script or a ``file://`` page).
    """
    source = _text("vendor/three.module.min.js")
    match = re.search(r"export\s*\{([^}]*)\}\s*;?\s*$", source)
    if match is None or source.count("export{") != 1:
        raise RuntimeError("vendor/three.module.min.js: expected one closing export statement")
    names = []
    for item in match.group(1).split(","):
        local, _, exported = item.strip().partition(" as ")
        names.append(f"{exported or local}:{local}")
    body = source[: match.start()]
    return 'var THREE=(function(){"use strict";\n' + body + "\nreturn{" + ",".join(names) + "};})();"


def _script_safe(text: str) -> str:
    """Text that cannot close the ``<script>`` element it is inlined into."""
    return text.replace("</", "<\\/")


def render_html(data: dict[str, Any]) -> str:
    """The page for scene ``data`` (:func:`baloco.view.scene.scene`)."""
    payload = json.dumps(data, separators=(",", ":"), allow_nan=False)
    return Template(_text("page.html")).substitute(
        title=html.escape(str(data["title"])),
        data=_script_safe(payload),
        three=_script_safe(three_script()),
        viewer=_script_safe(_text("viewer.js")),
    )


def _overlays(trajectories: Sequence[Trajectory | Overlay], labels: Sequence[str] | None) -> list[Overlay]:
    out = []
    for k, item in enumerate(trajectories):
        if isinstance(item, Overlay):
            out.append(item)
            continue
        if labels is not None and k < len(labels):
            text = labels[k]
        else:
            text = "closed loop" if item.details.closed_loop is not None else f"plan ({item.method})"
        out.append(Overlay(item, text))
    return out


@dataclass(frozen=True)
class View:
    """A viewer page, shown inline by Jupyter.

    Attributes:
        html: The whole self-contained page.
    """

    html: str

    def save(self, path: str | Path) -> Path:
        """Write the page to ``path`` and return it."""
        out = Path(path)
        out.parent.mkdir(parents=True, exist_ok=True)
        return write_file(out, self.html)

    def _repr_html_(self) -> str:
        return (
            f'<iframe srcdoc="{html.escape(self.html, quote=True)}" style="width:100%;height:{JUPYTER_HEIGHT}px;'
            'border:1px solid #ddd" sandbox="allow-scripts"></iframe>'
        )

    def __repr__(self) -> str:
        return f"View({len(self.html) / 1e6:.2f} MB page)"


def build_view(
    scenario: Scenario,
    trajectories: Sequence[Trajectory | Overlay] = (),
    *,
    labels: Sequence[str] | None = None,
    title: str = "",
    robot: dict[str, Any] | None = None,
) -> View:
    """The viewer page of ``scenario`` with ``trajectories`` overlaid (and a robot from
    :func:`baloco.view.robot.robot_scene`)."""
    data = scene(scenario, _overlays(trajectories, labels), title)
    data["robot"] = robot
    return View(render_html(data))


def show(scenario: Scenario, *trajectories: Trajectory | Overlay, title: str = "") -> View:
    """The 3D view of ``scenario`` and ``trajectories``, for Jupyter: ``baloco.view.show(scenario, plan, closed)``."""
    return build_view(scenario, trajectories, title=title)


def write_view(
    path: str | Path,
    scenario: Scenario,
    trajectories: Sequence[Trajectory | Overlay] = (),
    *,
    labels: Sequence[str] | None = None,
    title: str = "",
    robot: dict[str, Any] | None = None,
) -> Path:
    """Write the viewer page of ``scenario`` and ``trajectories`` to ``path`` (e.g. ``fig8_stairs.html``)."""
    return build_view(scenario, trajectories, labels=labels, title=title, robot=robot).save(path)

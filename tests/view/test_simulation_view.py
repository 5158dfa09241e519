"""``baloco view --simulation DIR``: the simulated robot animated with the run's own verdict, never "balanced" or
"survived" for a run that failed."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pinocchio")

from baloco.cli import EXIT_OK, main
from baloco.robot.models import load_robot
from baloco.view.robot import simulation_scene


def write_run(folder: Path, survived: bool, fell: bool, ticks: int = 101) -> Path:
    """A simulation file of Romeo standing in its reference posture, with the verdict given."""
    robot = load_robot("romeo")
    reasons = [] if survived else ["fell at t = 0.150 s: trunk tilted 31.0 deg > 30 deg"] if fell else ["slip"]
    data = {
        "format": "baloco-simulation/1",
        "robot": "romeo",
        "urdf": robot.urdf,
        "t": [0.002 * k for k in range(ticks)],
        "q": np.tile(robot.reference, (ticks, 1)).tolist(),
        "fell": fell,
        "fall_time": 0.15 if fell else None,
        "reasons": reasons,
        "survived": survived,
    }
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "simulation.json").write_text(json.dumps(data))
    return folder


@pytest.mark.parametrize(
    ("survived", "fell", "word"),
    [  # each case loads Romeo's meshes (~0.3 s): the quick loop judges one failed run, the CLI test below a fall
        pytest.param(True, False, "survived", marks=pytest.mark.slow),
        pytest.param(False, True, "FELL at t = 0.15 s", marks=pytest.mark.slow),
        (False, False, "did NOT track"),
    ],
)
def test_the_verdict_is_the_runs_own(tmp_path: Path, survived: bool, fell: bool, word: str) -> None:
    """The robot's line says survived only for a run that survived, and a failed one is never called balanced; the
    page animates every 10th tick (50 frames a second)."""
    scene = simulation_scene(write_run(tmp_path / "run", survived, fell))
    assert word in scene["verdict"] and scene["ok"] is survived
    assert "balanced" not in scene["verdict"].lower()
    assert survived or "survived" not in scene["verdict"]
    assert scene["t"] == pytest.approx([0.02 * k for k in range(11)])


def test_the_cli_writes_the_page_with_the_simulated_robot(tmp_path: Path) -> None:
    """``baloco view SCENARIO --simulation DIR`` writes a page that carries the failed run's verdict."""
    run = write_run(tmp_path / "run", survived=False, fell=True)
    out = tmp_path / "view.html"
    assert main(["view", "walk-romeo", "--simulation", str(run), "--out", str(out)]) == EXIT_OK
    assert "FELL at t = 0.15 s" in out.read_text(encoding="utf-8")

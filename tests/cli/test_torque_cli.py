"""`baloco solve` with a robot's torque limits, and `--no-torque-limits`."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

pytest.importorskip("pinocchio")

from baloco import Trajectory
from baloco.cli import main
from builders import romeo_unseen_walk


@pytest.mark.slow
def test_solve_prints_the_torque_verdict_and_the_flag_drops_the_limits(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A Romeo walk on its whole soles (builders.romeo_unseen_walk) names Romeo: `baloco solve` plans within its
    ankles' limits and says they are met (exit 0); with --no-torque-limits it prints no torque line, and its plan
    asks an ankle for more than its limit (the same multipliers' torques, computed on both files)."""
    import numpy as np

    from baloco import robot_limits
    from baloco.model import load_scenario

    limited, free, path = tmp_path / "limited.json", tmp_path / "free.json", tmp_path / "unseen.yaml"
    path.write_text(yaml.safe_dump(romeo_unseen_walk()), encoding="utf-8")
    assert main(["solve", str(path), "--out", str(limited), "--quiet"]) == 0
    assert "torque limits of romeo (ankles, wrists): met at every sample" in capsys.readouterr().out
    assert main(["solve", str(path), "--out", str(free), "--quiet", "--no-torque-limits"]) == 0
    assert "torque limits" not in capsys.readouterr().out
    scenario = load_scenario(path)
    limits = robot_limits(scenario)
    assert limits is not None and limits.torques is not None

    def worst(path: Path) -> float:
        plan = Trajectory.load(path)
        ratios = [0.0]
        for i, alpha in enumerate(plan.alpha):
            rows = limits.torques.samples[i]  # type: ignore[union-attr]
            if rows.num_rows:
                tau = rows.torques(scenario.contact_sets[i], plan.com[i], np.asarray(alpha))
                ratios.append(float(np.max(np.abs(tau) / rows.limits)))
        return max(ratios)

    assert worst(limited) <= 1.0 + 1e-6 < worst(free)

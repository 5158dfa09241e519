"""Linear CoM limits as planner data (``com_limits``), the shared conic rows and the solve path without the extra."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from baloco.cli import main
from baloco.exceptions import OptionError
from baloco.methods import rows as cone_rows
from baloco.methods import solve
from baloco.model import ComConstraint, ComLimits
from builders import builtin

LATERAL = 0.033  # [m] |y| bound on the walk's CoM; the unconstrained plans sway to 0.035-0.038 m
finite = st.floats(-10.0, 10.0, allow_nan=False)


@given(
    arrays(np.float64, (5, 3), elements=finite),
    arrays(np.float64, 5, elements=finite),
    arrays(np.float64, (4, 3), elements=finite),
)
def test_linear_rows_slack_is_the_bound_minus_the_row(normals: np.ndarray, bounds: np.ndarray, com: np.ndarray) -> None:
    """Clarabel's slack s = b - A z of each linear row is b - a . x_i, with x_i's columns placed by the caller."""
    samples = np.array([0, 3, 1, 3, 2])
    rows = cone_rows.linear_rows(samples, normals, bounds)
    columns = 3 * np.arange(4)[samples, None] + np.arange(3)
    z = com.reshape(-1)
    slack = bounds - rows.matrix(columns, 12) @ z
    expected = bounds - np.einsum("md,md->m", normals, com[samples])
    assert rows.cones()[0].__class__.__name__ == "NonnegativeConeT"
    np.testing.assert_allclose(slack, expected, atol=1e-9)


def lateral_band(num_samples: int) -> ComLimits:
    band = ComConstraint(np.array([[0.0, 1.0, 0.0], [0.0, -1.0, 0.0]]), np.array([LATERAL, LATERAL]))
    return ComLimits.of([band] * num_samples, "band")


@pytest.mark.parametrize("method", [pytest.param("aqp", marks=pytest.mark.slow), "fppsca"])
def test_both_methods_keep_the_walk_inside_a_lateral_band(method: str) -> None:
    """With |y_i| <= 0.033 m as com_limits, every planned CoM sample of the paper's walk is inside the band
    (to 1e-6 m), where the plan without limits leaves it, and the plan stays balanced."""
    scenario = builtin("walk")
    free = solve(scenario, method=method)
    assert np.max(np.abs(free.com[:, 1])) > LATERAL + 1e-3
    limited = solve(scenario, method=method, limits=lateral_band(scenario.num_intervals + 1))
    assert np.max(np.abs(limited.com[:, 1])) <= LATERAL + 1e-6
    assert limited.is_balanced


@pytest.mark.parametrize("method", ["aqp", "fppsca"])
def test_limits_for_another_grid_are_an_option_error(method: str) -> None:
    """Limits with one constraint too few for the scenario's samples are rejected, naming com_limits."""
    scenario = builtin("walk")
    with pytest.raises(OptionError, match="com_limits"):
        solve(scenario, method=method, limits=lateral_band(scenario.num_intervals))


def test_limits_of_the_wrong_type_are_an_option_error() -> None:
    """A bare list of arrays is not ComLimits: the option names com_limits and what it expects."""
    with pytest.raises(OptionError, match="ComLimits"):
        solve(builtin("walk"), limits=[np.zeros((0, 3))])


def test_a_constraint_with_mismatched_rows_is_rejected() -> None:
    """Three rows with two bounds are not a constraint."""
    with pytest.raises(OptionError, match="com_limits"):
        ComConstraint(np.zeros((3, 3)), np.zeros(2))


def test_a_robot_scenario_without_the_extra_is_bad_input(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """Without the robot extra, solving a scenario that names Romeo exits 2 with the install command, and
    --no-robot-limits plans the point mass (exit 0)."""
    monkeypatch.setitem(sys.modules, "baloco.robot.models", None)  # importing it now raises ImportError
    out = tmp_path / "plan.json"
    assert main(["solve", "walk-romeo", "--quiet", "--out", str(out)]) == 2
    assert "baloco[robot]" in capsys.readouterr().err and not out.exists()
    assert main(["solve", "walk-romeo", "--quiet", "--no-robot-limits", "--out", str(out)]) == 0
    assert out.exists()

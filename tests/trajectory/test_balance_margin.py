"""The trajectory file's ``balance_margin`` (release 0.3): written, read back, optional, refused when malformed."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from baloco.exceptions import TrajectoryFormatError
from baloco.trajectory import BalanceMargins, Discretization, Trajectory
from builders import builtin


def _plan(margins: BalanceMargins | None) -> Trajectory:
    scenario = builtin("walk")
    k = scenario.num_intervals
    plan = Trajectory.planned(
        scenario,
        "hand",
        Discretization.FINITE_DIFFERENCE,
        np.tile(scenario.initial_position, (k + 1, 1)),
        np.zeros((k + 1, 3)),
        np.zeros((k, 3)),
        [np.zeros(s.size) for s in scenario.contact_sets[:k]],
    )
    return plan.with_verdict(replace(plan.verdict, margins=margins))


def test_margins_round_trip_with_nulls(tmp_path: Path) -> None:
    """Per-row margins are written as numbers, rows without one as null, and read back as they were (NaN)."""
    k = 45
    cop = np.linspace(-0.1, 0.5, k)
    cop[3] = math.nan
    angle = np.full(k, 0.2)
    angle[:2] = math.nan
    path = tmp_path / "plan.json"
    _plan(BalanceMargins(cop, angle)).save(path)
    data = json.loads(path.read_text())
    assert data["balance_margin"]["cop"][3] is None and data["balance_margin"]["friction_angle"][0] is None
    margins = Trajectory.load(path).verdict.margins
    assert margins is not None
    assert np.array_equal(margins.cop, cop, equal_nan=True)
    assert np.array_equal(margins.friction_angle, angle, equal_nan=True)
    assert margins.smallest_cop == pytest.approx(-0.1) and margins.smallest_friction_angle == pytest.approx(0.2)


def test_a_file_without_margins_loads(tmp_path: Path) -> None:
    """The key is optional: a file without it (an older release's) loads, with no margins."""
    path = tmp_path / "plan.json"
    _plan(None).save(path)
    assert "balance_margin" not in json.loads(path.read_text())
    assert Trajectory.load(path).verdict.margins is None


@pytest.mark.parametrize(
    ("value", "key"),
    [
        ([0.1, 0.2], "balance_margin"),
        ({"cop": [0.1] * 45}, "balance_margin.friction_angle"),
        ({"cop": [0.1] * 44, "friction_angle": [0.1] * 45}, "balance_margin.cop"),
        ({"cop": ["wide"] * 45, "friction_angle": [0.1] * 45}, "balance_margin.cop"),
    ],
)
def test_malformed_margins_are_refused_at_their_key(tmp_path: Path, value: object, key: str) -> None:
    """A ``balance_margin`` that is not one number or null per acceleration row names its key."""
    path = tmp_path / "plan.json"
    _plan(None).save(path)
    data = json.loads(path.read_text())
    data["balance_margin"] = value
    path.write_text(json.dumps(data))
    with pytest.raises(TrajectoryFormatError) as raised:
        Trajectory.load(path)
    assert raised.value.key == key

"""``diagnose`` with a robot: the kinematic limits bind, and the repair is planned within them."""

from __future__ import annotations

import pytest

pytest.importorskip("pinocchio")

from baloco import check_balance, diagnose, solve
from baloco.methods.diagnose import Bound, DiagnosisStatus, RepairBounds
from builders import builtin


@pytest.mark.slow
def test_a_step_too_high_for_romeo_is_lowered_within_its_limits() -> None:
    """walk-romeo with the left foot's middle step raised 0.35 m: Romeo's CoM limits bind, and a repair is
    found whose scenario a fresh solve within Romeo's limits plans done, check_balance passing every row."""
    high = builtin("walk-romeo").move_phase("left_foot", 1, position=[0.2, 0.1, 0.35])
    assert not solve(high).task.done  # type: ignore[union-attr]
    found = diagnose(high, bounds=RepairBounds(phases=1, steps=3))
    assert found.status is DiagnosisStatus.REPAIRED
    assert Bound.COM_LIMITS in found.binding
    for repair in found.repairs:
        plan = solve(repair.scenario)
        assert plan.task is not None and plan.task.done, repair.words
        assert check_balance(repair.scenario, plan).balanced

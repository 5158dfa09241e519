"""Oracles for what fppsca keeps per scenario object (methods/fppsca/memo.py): solving one scenario again gives
exactly the plan of a first solve."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from baloco.methods import fppsca, solve
from baloco.methods.fppsca import memo, socp
from baloco.methods.fppsca.socp import Assembled
from builders import builtin

OPTION_SEQUENCE: list[dict[str, Any]] = [{}, {"initial_guess": "zero"}, {"slack_weight": 1e4}, {}]


@pytest.mark.parametrize("name", ["fpp-walk", pytest.param("stairs-grasp", marks=pytest.mark.slow)])
def test_solving_again_is_a_first_solve(name: str) -> None:
    """Each solve of one scenario object, in a sequence with other options in between, gives bit for bit the plan
    (positions, accelerations, every subproblem's J2, status) of the same options' solve of a new object."""
    again = builtin(name)
    for options in OPTION_SEQUENCE:
        kept = solve(again, "fppsca", **options)
        first = solve(builtin(name), "fppsca", **options)
        np.testing.assert_array_equal(kept.com, first.com)
        np.testing.assert_array_equal(kept.com_acceleration, first.com_acceleration)
        assert [it.objective for it in kept.solver.iterations] == [it.objective for it in first.solver.iterations]
        assert kept.status == first.status


def test_derived_by_identity_for_the_last_few() -> None:
    """What is derived is made once per scenario object (an equal but new object gets its own), and only the
    last KEPT_SCENARIOS scenarios keep theirs."""
    made: list[int] = []

    def make() -> list[int]:
        made.append(1)
        return [len(made)]

    scenario = builtin("walk")
    first = memo.derived(scenario, "test", make)
    assert memo.derived(scenario, "test", make) is first and len(made) == 1
    other = builtin("walk")
    assert memo.derived(other, "test", make) is not first and len(made) == 2
    for _ in range(memo.KEPT_SCENARIOS):
        memo.derived(builtin("walk"), "test", make)
    assert len(memo.KEPT) <= memo.KEPT_SCENARIOS
    assert memo.derived(scenario, "test", make) is not first  # pushed out, made again


def test_a_kept_subproblem_copies_as_assembled() -> None:
    """A copy of a kept subproblem has the numbers of a new assembly, and writing into the copy (as a fill does)
    leaves the kept numbers and the next copy unchanged."""
    problem = fppsca.build(builtin("fpp-walk"))
    slots = np.full(problem.num_intervals + 1, 3, dtype=np.int64)
    slots[0] = 0
    kept = Assembled.of(socp.assemble(problem, slots, 0.0, 0.0), ())
    copy = kept.copy()
    fresh = socp.assemble(problem, slots, 0.0, 0.0)
    np.testing.assert_array_equal(copy.a.toarray(), fresh.a.toarray())
    np.testing.assert_array_equal(copy.b, fresh.b)
    np.testing.assert_array_equal(copy.row_keys, fresh.row_keys)
    assert copy.solution is None and copy.dims == fresh.dims
    copy.a.data[:] = 7.0
    copy.b[:] = 7.0
    again = kept.copy()
    np.testing.assert_array_equal(again.a.toarray(), fresh.a.toarray())
    np.testing.assert_array_equal(again.b, fresh.b)

"""Oracles for what fppsca keeps between solves (methods/fppsca/memo.py per scenario object, pattern.py by
structure): solving one scenario again gives exactly the plan of a first solve."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
import pytest

from baloco.conic import compressed
from baloco.conic import solve as conic_solve
from baloco.methods import solve
from baloco.methods.fppsca import FppscaSolver, build, memo, restriction, socp
from baloco.methods.fppsca import pattern as patterns
from baloco.methods.fppsca.memo import Recent
from baloco.methods.fppsca.pattern import patterned
from baloco.methods.rows import friction_cones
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


def test_large_structures_kept_give_a_first_solve(monkeypatch: pytest.MonkeyPatch) -> None:
    """With every pattern and KKT structure counted as large (the long walks' caches), solving a new object again
    gives bit for bit the plan of a solve with nothing kept, and only the last few large ones are kept."""
    monkeypatch.setattr(patterns, "PATTERN_ENTRIES", 0)
    monkeypatch.setattr(conic_solve, "CACHED_COLUMNS", 0)
    monkeypatch.setattr(conic_solve, "LARGE_STRUCTURES", [])
    monkeypatch.setattr(patterns, "LARGE_PATTERNS", Recent(patterns.KEPT_LARGE_PATTERNS))
    plans = []
    for _ in range(2):
        plans.append(solve(builtin("fpp-walk"), "fppsca"))
        assert 0 < len(conic_solve.LARGE_STRUCTURES) <= conic_solve.CACHED_LARGE_STRUCTURES
        assert 0 < len(patterns.LARGE_PATTERNS) <= patterns.KEPT_LARGE_PATTERNS
    monkeypatch.setattr(conic_solve, "CACHED_LARGE_STRUCTURES", 0)
    monkeypatch.setattr(patterns, "LARGE_PATTERNS", Recent(0))
    plans.append(solve(builtin("fpp-walk"), "fppsca"))
    for kept in plans[1:]:
        np.testing.assert_array_equal(kept.com, plans[-1].com)
        np.testing.assert_array_equal(kept.com_acceleration, plans[-1].com_acceleration)
        assert [it.objective for it in kept.solver.iterations] == [it.objective for it in plans[-1].solver.iterations]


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


def test_a_kept_pattern_is_compressed() -> None:
    """A matrix built again on a kept pattern equals baloco.conic.compressed's of the same entries with the new
    numbers (data, indices, pointers), has data of its own, and entries at other places do not take the pattern."""
    rng = np.random.default_rng(3)
    places = rng.permutation(20 * 30)[:120]
    rows, cols = places // 30, places % 30
    first, _, known = patterned(rows, cols, rng.normal(size=120), (20, 30), "test pattern")
    values = rng.normal(size=120)
    again, pattern, known = patterned(rows, cols, values, (20, 30), "test pattern")
    expected, _ = compressed(rows, cols, values, (20, 30))
    assert known
    np.testing.assert_array_equal(again.data, expected.data)
    np.testing.assert_array_equal(again.indices, expected.indices)
    np.testing.assert_array_equal(again.indptr, expected.indptr)
    again.data[:] = 0.0
    assert first.data.any()
    assert not pattern.fits(rows, (cols + 1) % 30, (20, 30))
    assert not patterned(rows, (cols + 1) % 30, values, (20, 30), "test pattern")[2]


def test_placeholders_take_their_places_in_a_kept_pattern() -> None:
    """A pattern with placeholders after the entries is compressed's of both, the placeholders 0 (built or kept);
    writing values at the placeholders' positions gives compressed's matrix of all the values, and a kept pattern
    does not build its placeholders again."""
    rng = np.random.default_rng(4)
    places = rng.permutation(20 * 30)[:150]
    rows, cols = places // 30, places % 30
    made: list[int] = []

    def extra() -> tuple[np.ndarray, np.ndarray]:
        made.append(1)
        return rows[120:], cols[120:]

    for _ in range(2):
        values, more = rng.normal(size=120), rng.normal(size=30)
        matrix, pattern, _ = patterned(rows[:120], cols[:120], values, (20, 30), "placeholders", (30, extra))
        expected, _ = compressed(rows, cols, np.concatenate([values, np.zeros(30)]), (20, 30))
        np.testing.assert_array_equal(matrix.toarray(), expected.toarray())
        np.testing.assert_array_equal(matrix.indices, expected.indices)
        matrix.data[pattern.position[120:]] = more
        whole, _ = compressed(rows, cols, np.concatenate([values, more]), (20, 30))
        np.testing.assert_array_equal(matrix.data, whole.data)
    assert len(made) == 1


CONE_FIELDS = ("cone_samples", "cone_points", "cone_normals", "cone_friction")


def test_shared_transcriptions_are_computed_ones() -> None:
    """The friction rows and facet parts found again by their numbers or facet objects equal those computed
    afresh (friction_cones, facet_parts), for any rows in any order (a later window's), and other numbers
    (another margin) are not given the kept ones."""
    problem = build(builtin("fpp-walk"))
    whole = problem.points
    rng = np.random.default_rng(2)
    for rows in (np.arange(len(whole.cone_samples)), rng.permutation(len(whole.cone_samples))[:7], []):
        taken = np.asarray(rows, dtype=np.int64)
        pc = replace(whole, **{name: getattr(whole, name)[taken] for name in CONE_FIELDS})
        for margin in (0.0, 0.1, 0.1, 0.0):
            found = socp.shared_friction(pc, margin)
            expected = friction_cones(pc.cone_samples, pc.cone_points, pc.cone_normals, pc.cone_friction, margin)
            np.testing.assert_array_equal(found.samples, expected.samples)
            np.testing.assert_array_equal(found.coefficients, expected.coefficients)
            np.testing.assert_array_equal(found.offsets, expected.offsets)
            np.testing.assert_array_equal(found.structure, expected.structure)
    solver = FppscaSolver(problem)
    com, acc, _ = solver.initial_guess()
    facets = solver.facets(com, acc)
    slots = np.array([f.size for f in facets], dtype=np.int64)
    for gravity in (problem.gravity, 2.0 * problem.gravity):
        kept = restriction.shared_parts(slots, facets, gravity)
        assert restriction.shared_parts(slots, facets, gravity) is kept
        fresh = restriction.facet_parts(slots, facets, gravity)
        for name in ("offsets", "directions", "used", "linear", "constant", "plus", "minus"):
            np.testing.assert_array_equal(getattr(kept, name), getattr(fresh, name))

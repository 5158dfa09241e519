"""A Reference made of float arrays is accepted and refused exactly as the same waypoints given as lists."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from baloco.exceptions import ScenarioError
from baloco.model import Reference

VALUES = st.one_of(
    st.floats(-5.0, 5.0),
    st.sampled_from([float("nan"), float("inf"), -1.0, 0.0, 1e9]),
)


def _made(times: object, positions: object) -> Reference | str:
    try:
        return Reference(times, positions)  # type: ignore[arg-type]
    except ScenarioError as error:
        return error.key  # the key it names (its message quotes the value as given: an array or a list)


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 5).flatmap(lambda n: st.tuples(st.lists(VALUES, min_size=n, max_size=n),
                                                    st.lists(st.lists(VALUES, min_size=3, max_size=3),
                                                             min_size=n, max_size=n))))  # fmt: skip
def test_float_arrays_are_judged_as_lists(waypoints: tuple[list[float], list[list[float]]]) -> None:
    """Float arrays of waypoints give the same Reference, or an error at the same key, as those waypoints as lists
    (the general path, which checks each number by its key)."""
    times, positions = waypoints
    from_arrays = _made(np.array(times, dtype=float), np.array(positions, dtype=float))
    from_lists = _made(list(times), [list(p) for p in positions])
    if isinstance(from_lists, str):
        assert from_arrays == from_lists
    else:
        assert isinstance(from_arrays, Reference)
        np.testing.assert_array_equal(from_arrays.times, from_lists.times)
        np.testing.assert_array_equal(from_arrays.positions, from_lists.positions)

"""The bench's first calls solve a new scenario object each time, and get the plan a repeated call gets."""

from __future__ import annotations

from functools import partial

import numpy as np
import pytest

from baloco import solve
from baloco.model import load_scenario
from baloco.studies.bench.headline import FirstCalls


@pytest.mark.parametrize("method", ["aqp", "fppsca"])
def test_a_first_call_plans_what_a_repeated_call_plans(method: str) -> None:
    """Each call solves a scenario object no other call solved, and its plan equals, to the bit, the plan of a
    scenario object solved for the third time (what is kept on an object changes no answer)."""
    name = "walk" if method == "aqp" else "fpp-walk"
    calls = FirstCalls(partial(load_scenario, name), method, 2)
    made = list(calls.scenarios)
    firsts = [calls(), calls()]
    assert not calls.scenarios
    assert len({id(s) for s in made}) == 2
    repeated = load_scenario(name)
    for _ in range(2):
        solve(repeated, method=method)
    again = solve(repeated, method=method)
    for first in firsts:
        assert first.status == again.status
        for got, want in ((first.com, again.com), (first.com_velocity, again.com_velocity)):
            np.testing.assert_array_equal(got, want)
        np.testing.assert_array_equal(first.com_acceleration, again.com_acceleration)

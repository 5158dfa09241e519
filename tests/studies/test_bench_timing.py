"""The bench's turns: which call runs when, and how many times each is timed."""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from typing import Any

from hypothesis import given
from hypothesis import strategies as st

from baloco.studies.bench.timing import interleaved


@given(st.integers(1, 4), st.integers(0, 2), st.integers(1, 13), st.integers(1, 6))
def test_interleaved_blocks_take_turns(count: int, warmup: int, repeats: int, block: int) -> None:
    """Against the order written out by hand: the warm-up rounds call each call once in turn, then each turn
    runs every call ``block`` times in a row (the last turn what is left), every call timed ``repeats`` times
    with a CPU time per wall time, and the results are each call's last."""
    order: list[int] = []

    def call(n: int) -> int:
        order.append(n)
        return len(order)

    calls: list[Callable[[], Any]] = [partial(call, n) for n in range(count)]
    cpu: list[list[float]] = [[] for _ in calls]
    times, results = interleaved(calls, warmup, repeats, cpu, block)
    expected = list(range(count)) * warmup
    for done in range(0, repeats, block):
        for n in range(count):
            expected += [n] * min(block, repeats - done)
    assert order == expected
    assert [len(t) for t in times] == [repeats] * count == [len(c) for c in cpu]
    assert all(seconds >= 0 for t in times for seconds in t)
    assert results == [max(i + 1 for i, n in enumerate(order) if n == m) for m in range(count)]

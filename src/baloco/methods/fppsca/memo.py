"""What fppsca derives from a scenario alone, kept for the last few scenarios solved: solving one scenario again
(a bench, a study's repeats, a user's loop) repeats none of it.

By identity, as the check's per-scenario caches: a scenario does not change, and its hash is its value. The
entries hold their scenarios, so an id is never reused while its entry lasts; only the last few are kept.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Any, Generic, TypeVar

from ...model import Scenario

T = TypeVar("T")
K = TypeVar("K", bound=Hashable)
V = TypeVar("V")


class Recent(Generic[K, V]):
    """The values of the last ``size`` keys used; putting one more drops the least recently used."""

    def __init__(self, size: int) -> None:
        self.size = size
        self.entries: OrderedDict[K, V] = OrderedDict()

    def __len__(self) -> int:
        return len(self.entries)

    def get(self, key: K) -> V | None:
        """The value kept under ``key`` (now the most recently used), ``None`` when there is none."""
        found = self.entries.get(key)
        if found is not None:
            self.entries.move_to_end(key)
        return found

    def put(self, key: K, value: V) -> V:
        """Keep ``value`` under ``key``, and return it."""
        self.entries[key] = value
        while len(self.entries) > self.size:
            self.entries.popitem(last=False)
        return value


KEPT_SCENARIOS = 4
KEPT: Recent[int, tuple[Scenario, dict[Hashable, Any]]] = Recent(KEPT_SCENARIOS)
"""Per scenario (by id): the scenario and what was derived from it, by key."""


def derived(scenario: Scenario, key: Hashable, make: Callable[[], T]) -> T:
    """What ``make`` derives from ``scenario`` alone, named ``key``: made at the first call for this scenario
    object, then the same object."""
    entry = KEPT.get(id(scenario))
    if entry is None or entry[0] is not scenario:
        entry = KEPT.put(id(scenario), (scenario, {}))
    found = entry[1].get(key)
    if found is None:
        found = entry[1][key] = make()
    return found

"""What fppsca derives from a scenario alone, kept for the last few scenarios solved: solving one scenario again
(a bench, a study's repeats, a user's loop) repeats none of it.

By identity, as the check's per-scenario caches: a scenario does not change, and its hash is its value. The
entries hold their scenarios, so an id is never reused while its entry lasts; only the last few are kept.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Any, TypeVar

from ...model import Scenario

T = TypeVar("T")

KEPT: OrderedDict[int, tuple[Scenario, dict[Hashable, Any]]] = OrderedDict()
"""Per scenario (by id): the scenario and what was derived from it, by key; the most recently used last."""
KEPT_SCENARIOS = 4


def derived(scenario: Scenario, key: Hashable, make: Callable[[], T]) -> T:
    """What ``make`` derives from ``scenario`` alone, named ``key``: made at the first call for this scenario
    object, then the same object."""
    entry = KEPT.get(id(scenario))
    if entry is None or entry[0] is not scenario:
        entry = KEPT[id(scenario)] = (scenario, {})
        while len(KEPT) > KEPT_SCENARIOS:
            KEPT.popitem(last=False)
    else:
        KEPT.move_to_end(id(scenario))
    found = entry[1].get(key)
    if found is None:
        found = entry[1][key] = make()
    return found

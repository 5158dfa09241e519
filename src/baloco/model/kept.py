"""What callers derive from a scenario alone, kept per scenario object (a scenario does not change).

Kept by identity, since a scenario's hash is its value; an entry goes when its scenario does.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable, Hashable
from typing import Any, TypeVar

from .scenario import Scenario

T = TypeVar("T")

_KEPT: dict[tuple[int, Hashable], tuple[weakref.ref[Scenario], Any]] = {}


def per_scenario(scenario: Scenario, key: Hashable, build: Callable[[], T]) -> T:
    """``build()`` for ``scenario`` and ``key`` (which names what is built and from which of its parts), built
    once per scenario object."""
    name = (id(scenario), key)
    cached = _KEPT.get(name)
    if cached is not None and cached[0]() is scenario:
        return cached[1]  # type: ignore[no-any-return]
    built = build()
    _KEPT[name] = (weakref.ref(scenario), built)
    weakref.finalize(scenario, _KEPT.pop, name, None)
    return built

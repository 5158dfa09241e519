"""Oracles for what is kept per scenario object (model/kept.py)."""

from __future__ import annotations

import gc
from dataclasses import replace

from baloco.model import kept, load_scenario


def test_a_scenario_builds_once_an_equal_copy_again_and_its_entry_goes_with_it() -> None:
    """The same scenario object and key build once; an equal but distinct scenario, or another key, builds its
    own; when a scenario is collected its entries are gone."""
    calls: list[str] = []

    def build(tag: str) -> str:
        calls.append(tag)
        return tag

    scenario = load_scenario("walk")
    assert kept.per_scenario(scenario, "k", lambda: build("a")) == "a"
    assert kept.per_scenario(scenario, "k", lambda: build("b")) == "a"
    copy = replace(scenario)
    assert copy == scenario and copy is not scenario
    assert kept.per_scenario(copy, "k", lambda: build("c")) == "c"
    assert kept.per_scenario(scenario, "other", lambda: build("d")) == "d"
    assert calls == ["a", "c", "d"]
    name = (id(copy), "k")
    del copy
    gc.collect()
    assert name not in kept._KEPT

"""Contact warnings: the flattened, cached computation against a direct phase-by-phase one."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

from baloco.balance.criterion import usable_mask
from baloco.balance.usage import contact_warnings
from baloco.model import Scenario
from baloco.model.contacts import make_support
from builders import builtin, examples

SCENARIOS = ("walk", "walk-hand", "stairs-grasp", "jump", "stepping-stones")


def phase_by_phase(scenario: Scenario, plans: list[NDArray[np.float64]]) -> list[tuple[str, int, str]]:
    """The warned phases computed one phase and one plan at a time, straight from their definition."""
    out = []
    times = scenario.times
    for contact in scenario.contacts:
        for index, phase in enumerate(contact.phases):
            support = make_support(contact, phase)
            active = phase.active_at(times)
            n = len(support.points)
            normals = np.tile(support.normal, (n, 1))
            friction = np.full(n, np.inf if support.friction is None else support.friction)
            behind = all(bool(np.all((com - support.position) @ support.normal <= 0)) for com in plans)
            used = any(
                bool(usable_mask(support.points, normals, friction, com[active]).any()) for com in plans if active.any()
            )
            if behind:
                out.append((contact.name, index, "behind"))
            elif active.any() and not used:
                out.append((contact.name, index, "unused"))
    return out


@settings(max_examples=examples(40), deadline=None)
@given(
    name=st.sampled_from(SCENARIOS),
    seed=st.integers(0, 2**31),
    spread=st.sampled_from([0.05, 0.5, 3.0]),
    lift=st.sampled_from([-2.0, 0.0, 0.8]),
)
def test_warnings_match_a_phase_by_phase_computation(name: str, seed: int, spread: float, lift: float) -> None:
    """On random CoM plans (above, on and below the contacts), the same phases are warned about, for the
    same reason, as a direct phase-by-phase computation finds."""
    scenario = builtin(name)
    rng = np.random.default_rng(seed)
    rows = len(scenario.times)
    centre = np.mean([p.position for c in scenario.contacts for p in c.phases], axis=0) + np.array([0.0, 0.0, lift])
    plans = [centre + rng.normal(0.0, spread, (rows, 3)) for _ in range(rng.integers(1, 3))]
    got = [
        (w.contact, w.phase, "behind" if "normal points away" in w.reason else "unused")
        for w in contact_warnings(scenario, plans)
    ]
    assert got == phase_by_phase(scenario, plans)


@settings(max_examples=examples(30), deadline=None)
@given(
    name=st.sampled_from(SCENARIOS),
    seed=st.integers(0, 2**31),
    spread=st.sampled_from([0.05, 0.5, 3.0]),
    lift=st.sampled_from([-2.0, 0.0, 0.8]),
)
def test_the_cached_straight_line_counts_as_one_more_plan(name: str, seed: int, spread: float, lift: float) -> None:
    """With the straight-line guess (``with_line``, its part cached per scenario) the warned phases are those of
    the phase-by-phase computation over the plan and the line."""
    scenario = builtin(name)
    rng = np.random.default_rng(seed)
    centre = np.mean([p.position for c in scenario.contacts for p in c.phases], axis=0) + np.array([0.0, 0.0, lift])
    plan = centre + rng.normal(0.0, spread, (len(scenario.times), 3))
    line = scenario.straight_line(scenario.times)
    assert line is not None
    for _ in range(2):  # the second call reads the cache
        got = [
            (w.contact, w.phase, "behind" if "normal points away" in w.reason else "unused")
            for w in contact_warnings(scenario, [plan], with_line=True)
        ]
        assert got == phase_by_phase(scenario, [plan, line])

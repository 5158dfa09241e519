"""Oracles of the simulation's contact schedule (``baloco.robot.sim.reference``): which phase an early touch
makes."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

pytest.importorskip("pinocchio")

from baloco.model import Phase
from baloco.robot.sim.reference import approaching


@given(
    end=st.floats(0.1, 5.0),
    gap=st.floats(0.01, 2.0),
    fraction=st.floats(0.05, 1.0),
    s=st.floats(-0.5, 1.5),
)
def test_an_early_touch_makes_the_next_phase_only_in_the_last_fraction_of_the_gap(
    end: float, gap: float, fraction: float, s: float
) -> None:
    """Between a phase ending at ``end`` and the next starting ``gap`` later, a time ``t`` approaches the next
    phase exactly when it lies in the gap's last ``fraction``: ``start - fraction * gap <= t < start`` (and never
    while the first phase is on, nor once the next one has started)."""
    start = end + gap
    phases = [Phase(0.0, end, [0.0, 0.0, 0.0]), Phase(start, None, [0.2, 0.0, 0.0])]
    t = end + s * gap
    found = approaching(phases, t, fraction)
    if start - fraction * gap + 1e-12 <= t < start and t >= end:
        assert found is phases[1]
    elif not (start - fraction * gap - 1e-12 <= t < start):
        assert found is None


def test_the_first_phase_is_approached_from_time_zero() -> None:
    """A contact whose first phase starts at 1 s (a hand) approaches it over the last half of [0, 1] s only."""
    phases = [Phase(1.0, 2.0, [0.0, 0.0, 0.0])]
    assert approaching(phases, 0.4, 0.5) is None
    assert approaching(phases, 0.6, 0.5) is phases[0]
    assert approaching(phases, 1.0, 0.5) is None

"""Shared test settings: Hypothesis profiles, and the check that the shared built-in scenarios stayed unchanged.

``default`` keeps the suite quick and its examples the same on every run (CI
judges the code, not the draw); set ``HYPOTHESIS_PROFILE=thorough`` for a long
random search before a release. The scenario builders are in ``builders.py``
(``from builders import ...``: ``tests/`` is on pytest's ``pythonpath``).
"""

from __future__ import annotations

import os
from collections.abc import Iterator

import pytest
from hypothesis import HealthCheck, settings

from baloco.model import load_scenario
from builders import builtins_read

settings.register_profile("default", max_examples=60, deadline=None, derandomize=True)
settings.register_profile("thorough", max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


@pytest.fixture(autouse=True, scope="session")
def _builtins_unchanged() -> Iterator[None]:
    """The built-in scenarios the tests share (``builders.builtin``) are, after the session, those of a fresh read:
    no test changed one of their arrays in place, so no test saw another's edit."""
    yield
    changed = [name for name, scenario in builtins_read().items() if scenario != load_scenario(name)]
    assert not changed, f"tests changed the shared built-in scenarios {changed} in place"

"""Shared test settings: Hypothesis profiles, and the check that the shared built-in scenarios stayed unchanged.

``default`` keeps the suite quick and its examples the same on every run (CI
judges the code, not the draw); the quick loop ``pytest -m "not slow"`` loads
``quick``, a fifth of the examples (:func:`pytest_configure`); set
``HYPOTHESIS_PROFILE=thorough`` for a long random search before a release. The scenario builders are in ``builders.py``
(``from builders import ...``: ``tests/`` is on pytest's ``pythonpath``).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator

# The machines set PYTHONDONTWRITEBYTECODE=1: without the bytecode caches of src/ and of the tests (their asserts
# rewritten by pytest) every run compiles all of them again, about 5 s of the quick loop. Set before the imports.
sys.dont_write_bytecode = False

import pytest  # noqa: E402
from hypothesis import HealthCheck, settings  # noqa: E402

import builders  # noqa: E402
from baloco.model import load_scenario  # noqa: E402

settings.register_profile("default", max_examples=60, deadline=None, derandomize=True)
settings.register_profile("quick", max_examples=12, deadline=None, derandomize=True)
settings.register_profile("thorough", max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


def pytest_configure(config: pytest.Config) -> None:
    """The quick loop (``-m "not slow"``, no ``HYPOTHESIS_PROFILE``) draws a fifth of the examples of each property
    (the ``quick`` profile, and ``builders.examples`` for the counts a test sets); the whole suite draws them all."""
    if "HYPOTHESIS_PROFILE" not in os.environ and config.getoption("markexpr") == "not slow":
        builders.QUICK = True
        settings.load_profile("quick")


@pytest.fixture(autouse=True, scope="session")
def _builtins_unchanged() -> Iterator[None]:
    """The built-in scenarios the tests share (``builders.builtin``) are, after the session, those of a fresh read:
    no test changed one of their arrays in place, so no test saw another's edit."""
    yield
    changed = [name for name, scenario in builders.builtins_read().items() if scenario != load_scenario(name)]
    assert not changed, f"tests changed the shared built-in scenarios {changed} in place"

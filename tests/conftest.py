"""Shared test settings: Hypothesis profiles.

``default`` keeps the suite quick and its examples the same on every run (CI
judges the code, not the draw); set ``HYPOTHESIS_PROFILE=thorough`` for a long
random search before a release. The scenario builders are in ``builders.py``
(``from builders import ...``: ``tests/`` is on pytest's ``pythonpath``).
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

settings.register_profile("default", max_examples=60, deadline=None, derandomize=True)
settings.register_profile("thorough", max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))

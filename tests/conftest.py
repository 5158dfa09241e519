"""Shared test settings: Hypothesis profiles.

``default`` keeps the suite quick; set ``HYPOTHESIS_PROFILE=thorough`` for a
long search before a release. The scenario builders are in ``builders.py``
(``from builders import ...``: ``tests/`` is on pytest's ``pythonpath``).
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

settings.register_profile("default", max_examples=60, deadline=None)
settings.register_profile("thorough", max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))

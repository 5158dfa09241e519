"""Planning with a certificate: a method's solve, then the capturability of its final state."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from ..balance import judge
from ..model import Scenario
from ..trajectory import Trajectory
from .registry import get
from .terminal import terminal as certificate


def solve(scenario: Scenario, method: str = "aqp", *, terminal: bool = True, **options: Any) -> Trajectory:
    """Plan a CoM trajectory for ``scenario`` with ``method`` (see :data:`~baloco.methods.METHODS`).

    The returned trajectory's status and task verdict are decided by the
    independent check (:func:`baloco.balance.judge`). With ``terminal`` (the
    default) the file also carries a capturability certificate: a stopping
    continuation from the final state to rest on the last sample's contacts
    (:mod:`baloco.methods.terminal`); without one the task is not done. A
    receding-horizon window may skip it (``terminal=False``). A solve whose
    solver fails still returns its last iterate, with ``termination``
    ``solver_failed`` and the reason in ``message``. On a scenario with regions the trajectory records
    where the method made each region phase (``contact_positions``); the certificate and the check use them.

    Raises:
        OptionError: for an unknown method or option, or a bad option value.
        ScenarioError: when the scenario lacks what the method needs.
    """
    planned = get(method).solve(scenario, **options)
    if not terminal:
        return planned
    placed = scenario if planned.contact_positions is None else scenario.with_positions(planned.contact_positions)
    return judge(
        scenario, planned.with_verdict(replace(planned.verdict, terminal=certificate(placed, planned))), warn=True
    )

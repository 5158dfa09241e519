"""The planning methods behind :func:`baloco.solve`."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..exceptions import OptionError
from ..model import Scenario
from ..trajectory import Trajectory
from . import aqp, fppsca

Solver = Callable[..., Trajectory]

METHODS: dict[str, Solver] = {"aqp": aqp.solve, "fppsca": fppsca.solve}


def solve(scenario: Scenario, method: str = "aqp", **options: Any) -> Trajectory:
    """Plan a CoM trajectory for ``scenario`` with ``method`` (``aqp`` or ``fppsca``).

    The returned trajectory's status is decided by :func:`baloco.check_balance`.

    Raises:
        OptionError: for an unknown method or option.
        ScenarioError: when the scenario lacks what the method needs.
    """
    if method not in METHODS:
        raise OptionError("method", f"expected one of {', '.join(METHODS)}, got {method!r}")
    return METHODS[method](scenario, **options)

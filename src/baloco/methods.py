"""The planning methods behind :func:`baloco.solve`."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from .exceptions import OptionError
from .scenario import Scenario
from .trajectory import Trajectory

Solver = Callable[..., Trajectory]


def _aqp() -> Solver:
    from .aqp import solve

    return solve


def _fppsca() -> Solver:
    from .fppsca import solve

    return solve


METHODS: dict[str, Callable[[], Solver]] = {"aqp": _aqp, "fppsca": _fppsca}


def solve(scenario: Scenario, method: str = "aqp", **options: Any) -> Trajectory:
    """Plan a CoM trajectory for ``scenario`` with ``method`` (``aqp`` or ``fppsca``).

    The returned trajectory's status is decided by :func:`baloco.check_balance`.

    Raises:
        OptionError: for an unknown method or option.
        ScenarioError: when the scenario lacks what the method needs.
    """
    if method not in METHODS:
        raise OptionError("method", f"expected one of {', '.join(METHODS)}, got {method!r}")
    return METHODS[method]()(scenario, **options)

"""The balance margin on the command line: ``--margin COP[,ANGLE]`` and ``--no-margin`` of ``solve`` and
``mpc``, which override the scenario's ``balance.margin``, and the line that reports the margin achieved."""

from __future__ import annotations

import argparse

from ..exceptions import OptionError, ScenarioError
from ..model import Scenario
from ..model.margin import DEFAULT_MARGIN, NO_MARGIN, BalanceMargin
from ..trajectory import BalanceMargins


def add_margin(p: argparse.ArgumentParser) -> None:
    """The ``--margin`` and ``--no-margin`` options."""
    group = p.add_mutually_exclusive_group()
    group.add_argument(
        "--margin",
        metavar="COP[,ANGLE]",
        help="plan with this balance margin, overriding the scenario's balance.margin: the centre of pressure "
        "COP of each rectangle's half-sizes inside it (a fraction in [0, 1)), each force ANGLE rad inside its "
        f"friction cone (default 0); a scenario that names a robot has {DEFAULT_MARGIN.cop:g},"
        f"{DEFAULT_MARGIN.friction_angle:g} unless it says otherwise",
    )
    group.add_argument(
        "--no-margin", action="store_true", help="plan without a balance margin (as balance.margin {cop: 0, ...})"
    )


def parse_margin(text: str) -> BalanceMargin:
    """The margin of ``--margin COP[,ANGLE]``.

    Raises:
        OptionError: at ``--margin`` for anything else.
    """
    parts = text.split(",")
    try:
        values = [float(part) for part in parts]
    except ValueError:
        values = []
    if not 1 <= len(values) <= 2:
        raise OptionError("--margin", f"expected COP or COP,ANGLE (numbers, e.g. 0.15,0.05), got {text!r}")
    try:
        return BalanceMargin(*values)
    except ScenarioError as error:
        raise OptionError("--margin", f"{error.key}: {error.expected}") from None


def with_margin(scenario: Scenario, args: argparse.Namespace) -> Scenario:
    """``scenario`` with the margin the command line asks for (its own when neither option is given).

    Raises:
        OptionError: at ``--margin`` for a bad value or one the scenario's contacts cannot keep.
    """
    if args.no_margin:
        return scenario.with_margin(NO_MARGIN)
    if args.margin is None:
        return scenario
    margin = parse_margin(args.margin)
    try:
        return scenario.with_margin(margin)
    except ScenarioError as error:
        raise OptionError("--margin", error.expected) from None


def margin_text(margins: BalanceMargins | None) -> str | None:
    """``balance margin achieved: ...``: the smallest margins over the rows, ``None`` without any."""
    if margins is None:
        return None
    cop, angle = margins.smallest_cop, margins.smallest_friction_angle
    if cop is None and angle is None:
        return None
    parts = []
    if cop is not None:
        cop = 0.0 if abs(cop) < 5e-4 else cop  # round-off on an edge is not outside
        parts.append(f"centre of pressure {cop:.3f} of the half-size inside its rectangle")
    if angle is not None:
        parts.append(f"forces {angle:.3f} rad inside their friction cones")
    return "balance margin achieved (smallest over the rows): " + ", ".join(parts)

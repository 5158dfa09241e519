"""Bounds on a push-map cell: what the state the push meets allows, whichever controller recovers.

A push-map cell (:mod:`.push_sweep`) compares two closed loops that meet the
push in different states, each method's own undisturbed trajectory. These
bisections separate the state from the controller. The *state* of method S is
S's closed loop run undisturbed up to the push's control period, as the sweep
does; the *controller* (or *window*) of method W is a fresh
:class:`~baloco.control.mpc.Controller` of W, started cold.

- :func:`window_bound`: the largest push after which W's window plan from the
  plant's true state one period after the push is balanced (the first window
  that sees the push): whether a recovery plan exists at all.
- :func:`cross_bound`: the largest push W's closed loop survives from S's
  state (the plant copied at the push period, W's controller from there).

With S = W's own method the second is the sweep's cell up to the warm start. :func:`bound_lines` measures
both on the two cells docs/mpc.md ("The push map") discusses, for the MPC section of ``results.md``.
"""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...control.mpc import Controller, MpcOptions, Run, start
from ...control.plant import Disturbances, Push
from ...model import Scenario, load_scenario
from .push_sweep import DIRECTIONS, SweepOptions, bisect, without_extra_contacts

WINDOW_SUBPROBLEMS = 50  # fppsca budget of the bound's windows (the controller's default is 5)
# The push-map cells of walk-hand without the hand, pushed left, where fppsca stays below 90 % of aqp (docs/mpc.md).
BOUND_CELLS = (("single", 2.25), ("double", 1.6))
BOUND_DIRECTION = "left"
BOUND_RESOLUTION = 0.5  # [N s] asked; the bisection stops at 0.47 N s


@dataclass(frozen=True)
class Bound:
    """The result of one bisection.

    Attributes:
        state: Method whose undisturbed closed loop meets the push.
        controller: Method of the window or closed loop that then recovers.
        survived: Largest impulse with a balanced window (or survived) [N s].
        fallen: Smallest impulse without one [N s], ``None`` if ``upper`` passed.
    """

    state: str
    controller: str
    survived: float
    fallen: float | None


def _base(scenario: Scenario, method: str, t: float, options: SweepOptions) -> Run:
    run = start(scenario, _mpc_options(method, options), Disturbances(noise=options.noise, seed=options.seed))
    while len(run.periods) < min(math.floor(t / scenario.dt + 1e-9), scenario.num_intervals):
        run.step()
    return run


def _mpc_options(method: str, options: SweepOptions, solver_options: Mapping[str, Any] | None = None) -> MpcOptions:
    solver = dict(solver_options or {})
    return MpcOptions(
        method=method, horizon=options.horizon, settle=options.settle, stop_on_fall=True, solver_options=solver
    ).for_sensor(options.noise)


def window_bound(
    scenario: Scenario, state: str, window: str, t: float, direction: str, options: SweepOptions | None = None
) -> Bound:
    """The largest push at ``t`` to ``direction`` after which a ``window`` plan from ``state``'s run is balanced."""
    options = options or SweepOptions()
    base, unit = _base(scenario, state, t, options), np.array(DIRECTIONS[direction])
    budget = {"max_subproblems": WINDOW_SUBPROBLEMS} if window == "fppsca" else {}
    controller_options = _mpc_options(window, options, budget)

    def balanced(size: float) -> bool:
        branch = copy.deepcopy(base)
        branch.plant.add_pushes([Push(t, size * unit)])
        branch.step()
        return Controller(scenario, controller_options).plan(branch.plant.state).balanced

    survived, fallen, _ = bisect(balanced, options.upper, options.resolution)
    return Bound(state, window, survived, fallen)


def cross_bound(
    scenario: Scenario, state: str, controller: str, t: float, direction: str, options: SweepOptions | None = None
) -> Bound:
    """The largest push at ``t`` to ``direction`` that a ``controller`` closed loop survives from ``state``'s run."""
    options = options or SweepOptions()
    base, unit = _base(scenario, state, t, options), np.array(DIRECTIONS[direction])
    closed_options = _mpc_options(controller, options)

    def survives(size: float) -> bool:
        plant = copy.deepcopy(base.plant)
        plant.add_pushes([Push(t, size * unit)])
        run = Run(scenario, closed_options, plant, Controller(scenario, closed_options), list(base.periods))
        return not run.finish().fell

    survived, fallen, _ = bisect(survives, options.upper, options.resolution)
    return Bound(state, controller, survived, fallen)


def bound_lines(
    progress: Callable[[str], None], methods: Sequence[str] = ("aqp", "fppsca")
) -> tuple[list[str], list[dict[str, Any]]]:
    """:func:`window_bound` and :func:`cross_bound` on :data:`BOUND_CELLS` from each method's pre-push state, as
    markdown lines and JSON rows (cell, time, state, window and closed loop per controller) [N s]."""
    start_time = time.perf_counter()
    scenario = without_extra_contacts(load_scenario("walk-hand"))
    assert scenario is not None  # walk-hand has a hand
    options = SweepOptions(resolution=BOUND_RESOLUTION)
    rows: list[dict[str, Any]] = []
    lines = [
        f"Push bounds on two cells of the map of `{scenario.name}`, pushed {BOUND_DIRECTION} (docs/mpc.md, "
        f'"The push map"; bisection to {BOUND_RESOLUTION:g} N s): from the pre-push state of each method, the '
        "largest push with a balanced window plan one period after it (a fresh controller; fppsca windows with "
        f"{WINDOW_SUBPROBLEMS} subproblems), and the largest push a closed loop started cold from that state survives.",
        "",
        "| cell | from the pre-push state of | window: "
        + " / ".join(methods)
        + " | closed loop: "
        + " / ".join(methods)
        + " |",
        "|---|---|---|---|",
    ]
    for phase, t in BOUND_CELLS:
        for state in methods:
            progress(f"push bounds: {phase} support t = {t:g} s from {state}'s state")
            window = [window_bound(scenario, state, m, t, BOUND_DIRECTION, options).survived for m in methods]
            closed = [cross_bound(scenario, state, m, t, BOUND_DIRECTION, options).survived for m in methods]
            rows.append(
                {
                    "cell": phase,
                    "time": t,
                    "state": state,
                    "window": dict(zip(methods, window, strict=True)),
                    "closed_loop": dict(zip(methods, closed, strict=True)),
                }
            )
            lines.append(
                f"| {phase} {BOUND_DIRECTION} ({t:g} s) | {state} | "
                + " / ".join(f"{v:.1f}" for v in window)
                + " | "
                + " / ".join(f"{v:.1f}" for v in closed)
                + " |"
            )
    lines += ["", f"({time.perf_counter() - start_time:.1f} s for these bounds.)"]
    return lines, rows

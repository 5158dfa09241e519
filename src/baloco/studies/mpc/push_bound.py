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

With S = W's own method the second is the sweep's cell up to the warm start.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...control.mpc import Controller, MpcOptions, Run, start
from ...control.plant import Disturbances, Push
from ...model import Scenario
from .push_sweep import DIRECTIONS, SweepOptions, bisect

WINDOW_SUBPROBLEMS = 50  # fppsca budget of the bound's windows (the controller's default is 5)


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

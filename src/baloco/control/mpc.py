"""Receding-horizon control: replan every control period over a short preview window.

The controller's public names in one place:

- :mod:`baloco.control.window`: the window of one period (:func:`cut_window`,
  :func:`target`); :func:`shift` advances a plan's rows by a period (the methods' warm starts);
- :mod:`baloco.control.controller`: :class:`MpcOptions`, :class:`Controller`,
  :class:`WindowPlan`, :func:`command`, :func:`makes_contact`, :data:`WARM_UP_PERIODS`;
- :mod:`baloco.control.closed_loop`: closed-loop runs (:func:`run`,
  :func:`start`, :class:`ClosedLoop`) and the open-loop baseline
  (:func:`full_plan`, :func:`replay`, :func:`closeness`).
"""

from __future__ import annotations

from ..methods import solve as solve  # tests plan windows with mpc.solve
from ..methods.warm import shift
from .closed_loop import ClosedLoop, Period, Run, closeness, full_plan, replay, run, start
from .controller import (
    DEFAULT_HORIZON,
    MIN_SWING,
    WARM_UP_PERIODS,
    Controller,
    MpcOptions,
    WindowPlan,
    command,
    makes_contact,
)
from .window import cut_window, initial_height, target

__all__ = [
    "DEFAULT_HORIZON",
    "MIN_SWING",
    "WARM_UP_PERIODS",
    "ClosedLoop",
    "Controller",
    "MpcOptions",
    "Period",
    "Run",
    "WindowPlan",
    "closeness",
    "command",
    "cut_window",
    "full_plan",
    "initial_height",
    "makes_contact",
    "replay",
    "run",
    "shift",
    "start",
    "target",
]

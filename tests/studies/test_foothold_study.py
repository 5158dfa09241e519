"""The push map's foothold-adaptation column and its claim in results.md (:mod:`baloco.studies.mpc.footholds`)."""

from __future__ import annotations

from baloco.studies.mpc.footholds import adaptation_summary
from baloco.studies.mpc.push_sweep import ADAPTED, Cell, PushMap, SweepOptions, cell_tasks
from baloco.studies.runner.results import Results
from builders import builtin


def test_sweep_adds_a_foothold_column_per_closed_loop_cell() -> None:
    """With footholds=("aqp",) the sweep has one foothold-adaptation cell per closed-loop aqp cell, same rows."""
    options = SweepOptions(methods=("aqp",), footholds=("aqp",), directions=("forward", "left"))
    _, tasks = cell_tasks(builtin("walk"), options)
    plain = {(t.scenario.name, t.phase, t.direction) for t in tasks if not t.open_loop and not t.footholds}
    adapted = {(t.scenario.name, t.phase, t.direction) for t in tasks if t.footholds}
    assert plain == adapted and all(t.label == "aqp" + ADAPTED for t in tasks if t.footholds)


def test_reproduce_claim_holds_only_when_every_double_support_cell_a_step_can_catch_grows() -> None:
    """The issue-15 claim of results.md holds iff adaptation survives more in every double-support cell whose
    push a next step can catch: on the walk at 1.6 s the right foot steps next (to y = -0.1 m, 0.85 m ahead),
    so forward and right pushes count and a left push (away from it) does not."""

    def claim(double_gain: float, left_gain: float) -> bool | None:
        cells = []
        for phase, t, gain in (("single", 2.25, 1.0), ("double", 1.6, double_gain)):
            for direction in ("forward", "right", "left"):
                grown = left_gain if direction == "left" else gain
                cells.append(Cell("walk", "aqp", phase, t, direction, 10.0, 12.0))
                cells.append(Cell("walk", "aqp" + ADAPTED, phase, t, direction, 10.0 + grown, 12.0 + grown))
        results = Results()
        push_map = PushMap("walk", SweepOptions(), {"single": 2.25, "double": 1.6}, cells)
        lines = adaptation_summary(results, push_map, builtin("walk"))
        assert len([line for line in lines if line.startswith("| walk |")]) == 6  # one table row per cell pair
        return next(c.holds for c in results.claims if c.key == "MPC-footholds")

    assert claim(0.5, 0.0) is True
    assert claim(0.0, 0.5) is False

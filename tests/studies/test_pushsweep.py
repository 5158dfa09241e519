"""Tests of the push-recovery map (baloco.pushsweep)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from baloco.cli import main
from baloco.model import parse_scenario
from baloco.studies.mpc import push_sweep
from builders import SHORT, builtin

pytestmark = pytest.mark.slow  # the studies run whole experiments


def test_push_times_follow_the_phases() -> None:
    """On walk the single-foot push falls mid step 2 (1.9-2.6 s) and the double-foot one mid 1.3-1.9 s."""
    times = push_sweep.push_times(builtin("walk"))
    assert times == {"single": 2.25, "double": 1.6}
    assert push_sweep.push_times(builtin("walk-hand")) == times


def test_without_hand_is_walk() -> None:
    """walk-hand without its hand has walk's contact points at every sample."""
    bare = push_sweep.without_extra_contacts(builtin("walk-hand"))
    assert bare is not None
    walk = builtin("walk")
    for a, b in zip(bare.contact_sets, walk.contact_sets, strict=True):
        assert a.names == b.names
        np.testing.assert_array_equal(a.points, b.points)
    assert push_sweep.without_extra_contacts(walk) is None


def test_bisection_brackets_the_threshold() -> None:
    """For a monotone survival test the bracket holds the threshold and is no wider than the resolution."""
    low, high, probes = push_sweep.bisect(lambda size: size <= 13.3, 60.0, 0.5)
    assert high is not None and low <= 13.3 < high and high - low <= 0.5
    assert all(ok == (size <= 13.3) for size, ok in probes)
    assert push_sweep.bisect(lambda size: True, 60.0, 0.5)[:2] == (60.0, None)


def small_options(seed: int) -> push_sweep.SweepOptions:
    return push_sweep.SweepOptions(
        methods=("aqp",),
        directions=("left",),
        horizon=0.8,
        upper=20.0,
        resolution=4.0,
        settle=0.3,
        noise=0.002,
        seed=seed,
        times={"double": 0.3},
    )


def test_sweep_is_reproducible(tmp_path: Path) -> None:
    """The same seed gives the same map; the files are written and the JSON holds every cell."""
    scenario = parse_scenario(SHORT)
    first = push_sweep.sweep(scenario, small_options(7))
    second = push_sweep.sweep(scenario, small_options(7))
    assert first.cells == second.cells
    assert {c.method for c in first.cells} == {"aqp", "open-loop:aqp"}
    paths = first.write(tmp_path)
    assert all(p.exists() and p.stat().st_size > 0 for p in paths)
    data = json.loads(paths[1].read_text())
    assert len(data["cells"]) == len(first.cells)
    closed = next(c for c in first.cells if c.method == "aqp")
    opened = next(c for c in first.cells if c.method != "aqp")
    assert closed.survived > opened.survived


def test_cli_push_sweep_bad_scenario(tmp_path: Path) -> None:
    """`baloco push-sweep` on a missing scenario exits with status 2."""
    assert main(["push-sweep", str(tmp_path / "nope.yaml"), "--out", str(tmp_path)]) == 2


def test_window_bound_brackets_the_independent_check() -> None:
    """The window bound brackets the threshold of the independent balance check: the window planned
    from the plant's state one period after a push of `survived` passes check_balance, after `fallen`
    it does not (state and window rebuilt here from mpc.start, cut_window and solve)."""
    from baloco.balance import check_balance
    from baloco.control import mpc
    from baloco.control.plant import Disturbances, Push
    from baloco.studies.mpc.push_bound import window_bound

    scenario = parse_scenario(SHORT)
    options = push_sweep.SweepOptions(horizon=0.8, upper=40.0, resolution=2.0, noise=0.0)
    bound = window_bound(scenario, "aqp", "aqp", 0.3, "right", options)
    assert bound.fallen is not None and 0 < bound.survived < bound.fallen

    def balanced_after(size: float) -> bool:
        run = mpc.start(scenario, mpc.MpcOptions(method="aqp", horizon=0.8), Disturbances())
        for _ in range(3):
            run.step()
        run.plant.add_pushes([Push(0.3, np.array([0.0, -size, 0.0]))])
        run.step()
        state = run.plant.state
        window = mpc.cut_window(scenario, state.time, 0.8, state, support_margin=0.01)
        return check_balance(window, mpc.solve(window, method="aqp", terminal=False)).balanced

    assert balanced_after(bound.survived)
    assert not balanced_after(bound.fallen)

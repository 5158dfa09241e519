"""Oracles for ``baloco reproduce``: every figure is written, and results.md's numbers are this run's numbers."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import baloco
from baloco.balance import check_balance
from baloco.control import mpc
from baloco.control.mpc import DEFAULT_HORIZON
from baloco.control.plant import Disturbances, Push
from baloco.studies.bench.optimality import OptimalityOptions
from baloco.studies.feasibility.stairs import StairsGrid, stairs_edit
from baloco.studies.mpc import push_sweep
from baloco.studies.mpc.push_claims import DEMO_DIRECTION, DEMO_IMPULSE, DEMO_SCENARIO
from baloco.studies.paper.measures import STEP2, path_distance, settling_time
from baloco.studies.reproduce import reproduce
from builders import builtin

pytestmark = pytest.mark.slow  # the studies run whole experiments

SECTION3 = {"fig2_walk_aqp.png", "fig3_walk_hand_aqp.png", "fig4_jump_aqp.png", "convergence_aqp.png"}
SECTION4 = {"fig6_fpp_walk.png", "fig7_fpp_walk_hand.png", "fig8_stairs.png", "compare_methods_walk.png"}
MPC = {"mpc_push_walk_hand.png"}
PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[str]]:
    out = tmp_path_factory.mktemp("reproduce")
    lines: list[str] = []
    # the MPC section at one control period and without the 2-minute push map, to keep the suite fast
    path = reproduce(
        out,
        progress=lines.append,
        repeats=2,
        push_map=None,
        control_periods=(0.1,),
        optimality=OptimalityOptions.quick(),
        grasp=False,
        stairs=StairsGrid.quick(),
    )
    return path, lines


@pytest.fixture(scope="module")
def results(run: tuple[Path, list[str]]) -> dict[str, Any]:
    data: dict[str, Any] = json.loads((run[0].parent / "results.json").read_text())
    return data


def _row(markdown: str, key: str) -> list[str]:
    for line in markdown.splitlines():
        if line.startswith(f"| {key} |"):
            return [cell.strip() for cell in re.split(r"(?<!\\)\|", line)[1:-1]]
    raise AssertionError(f"no row {key!r} in results.md")


def test_every_expected_png_is_written(run: tuple[Path, list[str]], results: dict[str, Any]) -> None:
    """The Section 3 figures (and Section 4's when fppsca is installed) are non-trivial PNG files, all listed."""
    out = run[0].parent
    expected = SECTION3 | MPC | SECTION4
    assert expected <= set(results["figures"])
    for name in results["figures"]:
        data = (out / name).read_bytes()
        assert data[:8] == PNG, name
        assert len(data) > 20_000, name
    markdown = run[0].read_text()
    for name in expected:
        assert f"({name})" in markdown


def test_progress_reports_each_step(run: tuple[Path, list[str]]) -> None:
    """``progress`` receives one short line per step, naming the runs and ending with results.md's path."""
    lines = run[1]
    assert len(lines) >= 10 and all(isinstance(line, str) and line and "\n" not in line for line in lines)
    assert any(line.startswith("walk, aqp, 2 subproblems") for line in lines)
    assert str(run[0]) in lines[-1]


def test_j1_ratio_agrees_with_an_independent_recomputation(run: tuple[Path, list[str]]) -> None:
    """results.md's J1 ratio equals J1(1)/J1(4) of a fresh walk solve, with J1(4) recomputed from its rows."""
    walk = builtin("walk")
    trajectory = baloco.solve(walk, subproblems=4)
    eps = []
    for i, acc in enumerate(trajectory.com_acceleration):
        x = trajectory.com[i]
        pushes = trajectory.alpha[i] @ (trajectory.contact_points[i] - x) if len(trajectory.alpha[i]) else np.zeros(3)
        eps.append(walk.mass * (walk.gravity - acc) - pushes)
    j1_after_4 = float(np.sum(np.square(eps)))
    assert j1_after_4 == pytest.approx(trajectory.solver.iterations[3].objective, rel=1e-6)
    ratio = trajectory.solver.iterations[0].objective / j1_after_4
    cells = _row(run[0].read_text(), "S3-J1-ratio")
    reported = float(re.search(r"ratio ([0-9.e+-]+)", cells[2]).group(1))  # type: ignore[union-attr]
    assert reported == pytest.approx(ratio, rel=1e-2)
    assert cells[3] == ("yes" if ratio > 1000 else "**no**")


def test_sway_numbers_agree_with_the_trajectories(run: tuple[Path, list[str]]) -> None:
    """The step-2 sway in results.md is the largest CoM y in [1.9, 2.5] s of fresh 2-subproblem solves, in mm."""
    cells = _row(run[0].read_text(), "S3-hand-sway")
    numbers = [float(v) for v in re.findall(r"(-?[0-9.]+) mm without hand, (-?[0-9.]+) mm with", cells[2])[0]]
    for name, reported in zip(("walk", "walk-hand"), numbers, strict=True):
        trajectory = baloco.solve(builtin(name), subproblems=2)
        window = (trajectory.t >= STEP2[0] - 1e-9) & (trajectory.t <= STEP2[1] + 1e-9)
        assert reported == pytest.approx(1e3 * trajectory.com[window, 1].max(), abs=0.051)


def test_check_table_matches_the_independent_check(run: tuple[Path, list[str]], results: dict[str, Any]) -> None:
    """The Fig. 2 run's status and residual in results.md (in newtons, and as a fraction of M|g|) are what
    check_balance finds on a fresh solve."""
    walk = builtin("walk")
    report = check_balance(walk, baloco.solve(walk, subproblems=2))
    row = _row(run[0].read_text(), "walk, aqp, 2 subproblems (Fig. 2)")
    assert row[1] == ("balanced" if report.balanced else "not_balanced")
    mg = walk.mass * float(np.linalg.norm(walk.gravity))
    assert float(row[3]) == pytest.approx(report.max_residual, rel=1e-2)
    assert float(row[4]) == pytest.approx(report.max_residual / mg, rel=1e-2)


def test_holds_column_is_computed_and_consistent(run: tuple[Path, list[str]], results: dict[str, Any]) -> None:
    """Every claim row's verdict is yes/no/n/a and equals the machine-readable verdict of the same run."""
    markdown = run[0].read_text()
    assert results["claims"]
    for claim in results["claims"]:
        cell = _row(markdown, claim["key"])[3]
        expected = {True: "yes", False: "**no**", None: "n/a"}[claim["holds"]]
        assert cell == expected, claim["key"]


def test_timings_use_the_requested_repeats(run: tuple[Path, list[str]], results: dict[str, Any]) -> None:
    """Each paper timing is a median over the requested number of timed solves, with the paper's figure beside it."""
    paper = [t for t in results["timings"] if t["paper_ms"] is not None]
    assert sorted(t["paper_ms"] for t in paper) == [95.0, 95.0, 96.0, 176.0, 412.0]
    assert all(len(t["solver_seconds"]) == 2 for t in paper)
    assert "i7-4700MQ" in run[0].read_text()


def test_helpers_on_known_cases() -> None:
    """settling_time and path_distance on hand-made cases: a decaying error and two parallel segments."""
    t = np.arange(6.0)
    assert settling_time(t, np.array([0.2, 0.05, 0.005, 0.02, 0.001, 0.0]), 0.01) == 4.0
    assert settling_time(t, np.full(6, 0.001), 0.01) == 0.0
    assert settling_time(t, np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.5]), 0.01) is None
    first = np.array([[0.0, 0.0], [1.0, 0.0]])
    second = np.array([[0.0, 0.03], [0.5, 0.03], [1.0, 0.03]])
    assert path_distance(first, second) == pytest.approx(0.03)
    assert path_distance(first, first[::-1]) == pytest.approx(0.0)


def _mpc_row(markdown: str, dt: float, scenario: str, method: str, warm: bool) -> list[str]:
    start = f"| {dt:g} | {scenario} | {method} | {'yes' if warm else 'no'} |"
    for line in markdown.splitlines():
        if line.startswith(start):
            return [cell.strip() for cell in re.split(r"(?<!\\)\|", line)[1:-1]]
    raise AssertionError(f"no MPC row {start!r} in results.md")


def test_mpc_rows_have_one_entry_per_period(run: tuple[Path, list[str]], results: dict[str, Any]) -> None:
    """Each closed-loop run holds one solve time and subproblem count per control period, and its results.md row
    shows the median / p99 / max recomputed from them."""
    markdown = run[0].read_text()
    runs = results["numbers"]["mpc"]["runs"]
    methods = ("aqp", "fppsca")
    assert {(r["scenario"], r["method"], r["warm_start"]) for r in runs} == {
        (s, m, w) for s in ("walk", "walk-hand") for m in methods for w in (True, False)
    }
    for r in runs:
        periods = round(baloco.load_scenario(r["scenario"]).duration / r["dt"])
        assert len(r["solve_seconds"]) == len(r["subproblems"]) == periods
        ms = 1e3 * np.array(r["solve_seconds"])
        row = _mpc_row(markdown, r["dt"], r["scenario"], r["method"], r["warm_start"])
        shown = [float(v) for v in row[4].split(" / ")]
        assert shown == pytest.approx([np.median(ms), np.percentile(ms, 99), ms.max()], abs=0.051)
        assert row[5] == f"{int(np.sum(ms > 1e3 * r['dt']))}/{periods}"


def test_mpc_walk_row_agrees_with_a_fresh_closed_loop(run: tuple[Path, list[str]]) -> None:
    """The walk/aqp/warm row's subproblems, fall, check verdict and distance to the full plan are those of a fresh
    closed-loop run measured independently (check_balance, CoM distance to a fresh full plan)."""
    walk = builtin("walk")
    closed = mpc.run(walk, mpc.MpcOptions(method="aqp", horizon=DEFAULT_HORIZON))
    plan = mpc.full_plan(walk, "aqp")
    distance = float(np.max(np.linalg.norm(closed.true_com - plan.com, axis=1)))
    row = _mpc_row(run[0].read_text(), 0.1, "walk", "aqp", True)
    subproblems = closed.subproblems
    assert row[6].startswith(f"{np.median(subproblems):g} ({np.mean(subproblems):.1f}, {subproblems.max()})")
    assert closed.fell == row[7].startswith("**yes**")
    balanced = check_balance(walk, closed.trajectory()).balanced
    assert row[8].startswith("balanced" if balanced else "not balanced")
    assert float(row[10]) == pytest.approx(1e3 * distance, abs=0.051)


def test_push_demo_outcomes_are_this_runs(results: dict[str, Any]) -> None:
    """The reported open-loop outcome of the push demonstration is what replaying the full plan with that push
    gives, and the push is the documented one (mid single support, towards the wall)."""
    scenario = baloco.load_scenario(DEMO_SCENARIO)
    demo = results["numbers"]["mpc"]["push_demo"][0]
    t = push_sweep.push_times(scenario)["single"]
    impulse = DEMO_IMPULSE * np.array(push_sweep.DIRECTIONS[DEMO_DIRECTION])
    assert demo["push"]["time"] == pytest.approx(t)
    np.testing.assert_allclose(demo["push"]["impulse"], impulse)
    plan = mpc.full_plan(scenario, demo["method"])
    opened = mpc.replay(scenario, plan, Disturbances(pushes=(Push(t, impulse),)))
    assert opened.fell == demo["open_loop_fell"]
    assert opened.fall_time == demo["open_loop_fall_time"]


def test_reproduce_refuses_a_folder_of_other_files(tmp_path: Path) -> None:
    """A folder that holds other files than a previous run's (no results.md) is refused before any work."""
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(baloco.OptionError, match=r"results\.md"):
        reproduce(tmp_path, repeats=1)
    assert [p.name for p in tmp_path.iterdir()] == ["notes.txt"]


def test_optimality_section_counts_its_scenarios_verdicts(run: tuple[Path, list[str]], results: dict[str, Any]) -> None:
    """The completeness table counts the per-scenario verdicts of results.json, and walk's matches a fresh check."""
    pytest.importorskip("casadi")
    text = run[0].read_text()
    assert "## Optimality and completeness" in text
    scenarios = results["numbers"]["optimality"]["scenarios"]
    built = [s for s in scenarios if s["origin"] == "built-in"]
    count = sum(s["runs"]["aqp"]["balanced"] for s in built)
    assert f"| built-in | {len(built)} | {count} |" in text
    walk = next(s for s in built if s["name"] == "walk")
    scenario = builtin("walk")
    assert walk["runs"]["aqp"]["balanced"] == check_balance(scenario, baloco.solve(scenario, method="aqp")).balanced


def test_optimality_section_runs_fppsca_everywhere(run: tuple[Path, list[str]], results: dict[str, Any]) -> None:
    """No cell of the optimality section errors (both methods ran on every scenario), and walk's fppsca verdict
    matches a fresh check."""
    pytest.importorskip("casadi")
    scenarios = results["numbers"]["optimality"]["scenarios"]
    assert [s["error"] for s in scenarios if s["error"]] == []
    walk = next(s for s in scenarios if s["name"] == "walk")
    scenario = builtin("walk")
    fresh = check_balance(scenario, baloco.solve(scenario, method="fppsca")).balanced
    assert walk["runs"]["fppsca"]["balanced"] == fresh


def test_stairs_section_agrees_with_fresh_solves(run: tuple[Path, list[str]], results: dict[str, Any]) -> None:
    """The step-up map's largest heights in results.json follow fresh solves of the rebuilt stairs: a height is
    listed only if it and every lower height of the grid are balanced by the independent check, and the next
    height of the grid is not (or the grid ends)."""
    import yaml

    from baloco.model import builtin_text, parse_scenario

    grid = StairsGrid.quick()
    found = results["numbers"]["stairs_steps"]
    assert "## Step-up height of stairs" in run[0].read_text()
    for method in grid.methods:
        for hand in (True, False):
            length = grid.lengths[0]
            balanced = []
            for height in grid.heights:
                data = yaml.safe_load(builtin_text("stairs"))
                stairs_edit(data, {"step_length": length, "step_height": height, "hand": 1.0 if hand else 0.0})
                scenario = parse_scenario(data)
                balanced.append(check_balance(scenario, baloco.solve(scenario, method)).balanced)
            prefix = next((k for k, ok in enumerate(balanced) if not ok), len(balanced))
            expected = grid.heights[prefix - 1] if prefix else None
            assert found[method]["hand" if hand else "no hand"][f"{length:g}"] == expected


@pytest.mark.parametrize("repeats", [0, -3])
def test_reproduce_refuses_fewer_than_one_repeat_as_an_option_error(repeats: int, tmp_path: Path) -> None:
    """reproduce(repeats < 1) raises OptionError (a BalocoError) naming the option and the value given, before
    it writes anything."""
    from baloco.exceptions import OptionError
    from baloco.studies.reproduce import reproduce

    with pytest.raises(OptionError) as error:
        reproduce(tmp_path / "out", repeats=repeats)
    assert error.value.option == "repeats" and str(repeats) in error.value.expected
    assert not (tmp_path / "out").exists()

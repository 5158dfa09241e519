"""Oracles for the optimality study: its statistics, and both solvers on known cases."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import baloco
from baloco.balance import check_balance
from baloco.cli import EXIT_BAD_INPUT, EXIT_OK, main
from baloco.studies.bench.optimality import OptimalityOptions, balanced, multi_start, rises
from baloco.studies.bench.optimality_report import gap_statistics, optimality_section, relative_gap
from baloco.studies.bench.random_scenarios import random_scenarios
from baloco.studies.runner.cells import RunnerOptions
from baloco.studies.runner.results import Results
from builders import MASS, builtin, examples, foot, make_scenario

GRAVITY = 9.81


def test_gap_statistics_on_hand_made_numbers() -> None:
    """Gaps 0, 0.5, 1, -0.5 (best 1): median 0.25, quartiles -0.125 and 0.625, two within 1e-6, one below."""
    stats = gap_statistics([1.0, 1.5, 2.0, 0.5], [1.0, 1.0, 1.0, 1.0])
    assert (stats.count, stats.within, stats.below) == (4, 2, 1)
    assert stats.median == pytest.approx(0.25)
    assert (stats.lower_quartile, stats.upper_quartile) == (pytest.approx(-0.125), pytest.approx(0.625))
    assert (stats.smallest, stats.largest) == (pytest.approx(-0.5), pytest.approx(1.0))
    assert relative_gap(1e-13, 0.0) == pytest.approx(0.1)  # |best| floored at 1e-12
    assert gap_statistics([], []).count == 0 and math.isnan(gap_statistics([], []).median)


def test_rises_counts_increases_beyond_the_relative_tolerance() -> None:
    """[3, 2, 2 (1 + 1e-12), 5, 1]: only 2 -> 5 is a rise; a round-off change of 1e-12 relative is not."""
    assert rises([3.0, 2.0, 2.0 * (1 + 1e-12), 5.0, 1.0]) == 1
    assert rises([]) == 0


def test_section_is_skipped_with_a_note_without_casadi(monkeypatch: pytest.MonkeyPatch) -> None:
    """With CasADi not importable, the section says it was skipped and why, and measures nothing."""
    monkeypatch.setitem(sys.modules, "casadi", None)
    results = Results()
    optimality_section(results, lambda _line: None, OptimalityOptions.quick(), RunnerOptions(workers=1))
    ((title, body),) = results.sections
    assert title == "Optimality and completeness" and "CasADi" in body[0] and "Skipped" in body[0]
    assert "optimality" not in results.numbers


@pytest.mark.slow
@settings(max_examples=examples(8))
@given(seed=st.integers(0, 10_000))
def test_j1_never_rises_on_random_walks(seed: int) -> None:
    """On the study's random walks and double supports (any seed), J1 never rises from one subproblem to the next."""
    (drawn,) = random_scenarios(1, seed=seed)
    trajectory = baloco.solve(drawn.scenario(), method="aqp", max_subproblems=60)
    assert rises([record.objective for record in trajectory.solver.iterations]) == 0


def standing() -> baloco.Scenario:
    """Both feet flat, the CoM held 0.6 m above the middle: a = 0 and M g in the cone, so J1 = 0 is attainable."""
    feet = [foot("left_foot", (0.0, 0.1, 0.0)), foot("right_foot", (0.0, -0.1, 0.0))]
    return make_scenario(feet, duration=1.5, initial_position=(0, 0, 0.6), final_position=(0, 0, 0.6))


def wall_only() -> baloco.Scenario:
    """One hand on a vertical wall, friction 0.3, a_max 5: holding the weight needs |a| >= 16 m/s^2."""
    hand = foot("hand", (0.0, 0.4, 0.6), friction=0.3, shape={"rectangle": [0.1, 0.1]}, normal=[0, -1, 0])
    return make_scenario([hand], duration=1.5, initial_position=(0, 0, 0.6), final_position=(0.05, 0, 0.6))


@pytest.mark.slow
def test_aqp_and_ipopt_both_reach_j1_zero_on_a_standing_robot() -> None:
    """Standing above the support polygon: aqp and every IPOPT start end balanced with J1 ~ 0 (< 1e-6 (M g)^2)."""
    pytest.importorskip("casadi")
    from baloco.studies.bench.baselines import problem8

    scenario = standing()
    trajectory = baloco.solve(scenario, method="aqp")
    assert balanced(scenario, trajectory) and check_balance(scenario, trajectory).max_residual < 1e-3 * MASS * GRAVITY
    assert trajectory.solver.iterations[-1].objective < 1e-6 * (MASS * GRAVITY) ** 2
    starts = multi_start(problem8(scenario), scenario, OptimalityOptions(starts=4), seed=1)
    assert all(starts.balanced)
    assert max(starts.objectives) < 1e-6 * (MASS * GRAVITY) ** 2


@pytest.mark.slow
def test_fppsca_iterates_stay_balanced_and_match_ipopt_on_a_standing_robot() -> None:
    """Standing still tracks its reference exactly: fppsca and IPOPT both reach J2 ~ 0, every iterate balanced."""
    pytest.importorskip("casadi")
    from baloco.studies.bench.optimality import fppsca_run

    run = fppsca_run(standing(), OptimalityOptions(starts=3), seed=1)
    assert run.balanced and run.ipopt.balanced_count == 3
    assert run.objective < 1e-8 and run.ipopt.best_balanced < 1e-8
    assert run.first_balanced_iterate == 1 and run.stays_balanced


@pytest.mark.slow
def test_a_wall_alone_is_balanced_by_neither_aqp_nor_ipopt() -> None:
    """Infeasible by construction (a wall with friction 0.3): the independent check rejects aqp and every start."""
    pytest.importorskip("casadi")
    from baloco.studies.bench.baselines import problem8, problem13

    scenario = wall_only()
    trajectory = baloco.solve(scenario, method="aqp", max_subproblems=40)
    assert not check_balance(scenario, trajectory).balanced
    options = OptimalityOptions(starts=3)
    for head_on in (problem8(scenario), problem13(scenario)):
        assert multi_start(head_on, scenario, options, seed=2).balanced_count == 0


def test_cli_refuses_a_start_count_below_one(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """`baloco optimality --starts 0` exits with status 2 and names the option, before any solve."""
    assert main(["optimality", "--starts", "0", "--out", str(tmp_path / "o"), "--quiet"]) == EXIT_BAD_INPUT
    assert "starts" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_cli_quick_study_writes_its_rows_with_the_independent_verdicts(tmp_path: Path) -> None:
    """`baloco optimality --quick` writes one row per scenario; walk's aqp verdict is a fresh check's."""
    pytest.importorskip("casadi")
    assert main(["optimality", "--quick", "--workers", "1", "--out", str(tmp_path), "--quiet"]) == EXIT_OK
    data = json.loads((tmp_path / "optimality.json").read_text())
    names = [row["name"] for row in data["scenarios"]]
    assert names == ["walk", "jump"] + [r.name for r in random_scenarios(5)]
    walk = builtin("walk")
    fresh = check_balance(walk, baloco.solve(walk, method="aqp")).balanced
    assert data["scenarios"][0]["runs"]["aqp"]["balanced"] == fresh
    assert "| walk |" in (tmp_path / "optimality.md").read_text()

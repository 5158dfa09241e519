"""The paper's experiments and claims: Section 3.3 with ``aqp``, Section 4.3 with ``fppsca``.

Every verdict is computed from this run's trajectories; nothing is copied
from the paper except the paper's own numbers.
"""

from __future__ import annotations

import math
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np

from ...balance import TOLERANCE_RATIO
from ...exceptions import BalocoError
from ...methods import solve
from ...model import Scenario, load_scenario, weight
from ...trajectory import Trajectory
from ..runner.results import (
    Claim,
    Progress,
    Results,
    Timing,
    add_figure,
    mm,
    range_ms,
    residual_text,
    status_text,
)
from .figures import compare_methods, convergence_figure, fig2, fig3, fig4, fig6, fig7, fig8
from .measures import (
    HEIGHT_BAND,
    J2_SETTLED,
    METHODS_SIMILAR,
    MIN_SWAY,
    PAPER_MACHINE,
    SAME_CURVE,
    SLACK_ZERO,
    STAIRS_RMS,
    STEP2,
    SWAY_RATIO,
    converged_at,
    j1_ratio,
    max_y_between,
    path_distance,
    reference_rows,
    settling_time,
)


def run_solve(
    results: Results, progress: Progress, scenario: Scenario, label: str, method: str = "aqp", **options: Any
) -> Trajectory:
    trajectory = solve(scenario, method=method, **options)
    results.add_run(label, trajectory, scenario)
    progress(
        f"{label}: {trajectory.status.value}, {len(trajectory.solver.iterations)} subproblems, "
        f"max residual {residual_text(trajectory.max_residual, weight(scenario))}, "
        f"{trajectory.solver.seconds * 1e3:.1f} ms"
    )
    return trajectory


def time_solves(scenario: Scenario, label: str, paper_ms: float | None, repeats: int, **options: Any) -> Timing:
    solve(scenario, **options)  # warm-up: imports, caches
    solver, call, default = [], [], []
    for _ in range(repeats):  # in turns, so that both calls see the same load
        tick = time.perf_counter()
        solve(scenario, **options)
        default.append(time.perf_counter() - tick)
        tick = time.perf_counter()
        trajectory = solve(scenario, terminal=False, **options)
        call.append(time.perf_counter() - tick)
        solver.append(trajectory.solver.seconds)
    return Timing(label, paper_ms, solver, call, default)


def section3(out: Path, results: Results, progress: Progress, repeats: int) -> tuple[Trajectory, Scenario]:
    """Section 3.3: Figs. 2-4, the convergence of J1, the timings; returns the Fig. 2 walk and its scenario."""
    walk, hand, jump = (load_scenario(n) for n in ("walk", "walk-hand", "jump"))
    walk2 = run_solve(results, progress, walk, "walk, aqp, 2 subproblems (Fig. 2)", subproblems=2)
    walk4 = run_solve(results, progress, walk, "walk, aqp, 4 subproblems", subproblems=4)
    walk6 = run_solve(results, progress, walk, "walk, aqp, 6 subproblems", subproblems=6)
    walk10 = run_solve(results, progress, walk, "walk, aqp, 10 subproblems", subproblems=10)
    run_solve(results, progress, walk, "walk, aqp, to tolerance (default)")
    hand2 = run_solve(results, progress, hand, "walk-hand, aqp, 2 subproblems (Fig. 3 blue)", subproblems=2)
    hand6 = run_solve(results, progress, hand, "walk-hand, aqp, 6 subproblems (Fig. 3 purple)", subproblems=6)
    hand10 = run_solve(results, progress, hand, "walk-hand, aqp, 10 subproblems", subproblems=10)
    run_solve(results, progress, hand, "walk-hand, aqp, to tolerance (default)")
    jump2 = run_solve(results, progress, jump, "jump, aqp, 2 subproblems (Fig. 4)", subproblems=2)
    jump10 = run_solve(results, progress, jump, "jump, aqp, 10 subproblems", subproblems=10)
    jump_done = run_solve(results, progress, jump, "jump, aqp, to tolerance (default)")

    ratios = {name: j1_ratio(t) for name, t in (("walk", walk4), ("walk-hand", hand10), ("jump", jump10))}
    results.numbers["j1_ratio_after_4"] = ratios
    results.numbers["j1_walk"] = [i.objective for i in walk10.solver.iterations]
    results.claims.append(
        Claim(
            "S3-J1-ratio",
            "J1 more than 1000 times smaller than its initial value after 4 optimizations (walk)",
            f"walk: J1 {walk4.solver.iterations[0].objective:.4g} N² after the first subproblem → "
            f"{walk4.solver.iterations[3].objective:.4g} N² after 4, ratio {ratios['walk']:.3g} "
            f"(walk-hand {ratios['walk-hand']:.3g}, jump {ratios['jump']:.3g})",
            ratios["walk"] > 1000,
        )
    )
    for name, two, six, scenario in (("walk", walk2, walk6, walk), ("walk-hand", hand2, hand6, hand)):
        gap = float(np.max(np.linalg.norm(two.com - six.com, axis=1)))
        results.numbers[f"gap_2_vs_6_m:{name}"] = gap
        results.claims.append(
            Claim(
                f"S3-converged-2:{name}",
                "almost converged after the first 2 optimizations; Fig. 3: 2- and 6-step trajectories almost exactly "
                "the same",
                f"{name}: max CoM distance between the 2- and 6-subproblem trajectories {mm(gap)} "
                f"(criterion < {mm(SAME_CURVE)}); J1 {two.solver.iterations[-1].objective:.3g} N² after 2 vs "
                f"{six.solver.iterations[-1].objective:.3g} N² after 6; after 2: {status_text(two, scenario)}",
                gap < SAME_CURVE,
            )
        )
    sway_walk, sway_hand = max_y_between(walk2, STEP2), max_y_between(hand2, STEP2)
    results.numbers["max_y_step2_m"] = {"walk": sway_walk, "walk-hand": sway_hand}
    results.claims.append(
        Claim(
            "S3-hand-sway",
            "the additional hand contact lets the robot avoid the sway motion to the left (step 2)",
            f"max CoM y during step 2 (t in [{STEP2[0]}, {STEP2[1]}] s, 2 subproblems): {mm(sway_walk)} without hand, "
            f"{mm(sway_hand)} with (criterion: sway ≥ {mm(MIN_SWAY)} without, < {SWAY_RATIO:.0%} of it with)",
            sway_walk >= MIN_SWAY and sway_hand < SWAY_RATIO * sway_walk,
        )
    )
    g = jump.gravity
    for label, trajectory in (("2 subproblems (Fig. 4)", jump2), ("to tolerance", jump_done)):
        rows = trajectory.flight_rows
        error = float(np.max(np.linalg.norm(trajectory.com_acceleration[rows] - g, axis=1))) if rows.any() else math.nan
        results.claims.append(
            Claim(
                f"S3-jump:{label}",
                "jump-step with a 0.4 s flight phase: CoM acceleration = g in flight, dynamically balanced",
                f"jump, {label}: {int(rows.sum())} flight samples, max |a - g| = {error:.2g} m/s²; "
                f"{status_text(trajectory, jump)}",
                bool(rows.any()) and error <= TOLERANCE_RATIO * float(np.linalg.norm(g)) and trajectory.is_balanced,
            )
        )
    _jump_observations(results, jump2, jump)

    progress(f"timing: {repeats} repeats per configuration after a warm-up")
    configs: list[tuple[Scenario, str, float | None, int]] = [
        (walk, "walk, 2 subproblems (Fig. 2 caption)", 95.0, 2),
        (walk, "walk, 4 subproblems (Fig. 2 text: 2 alternations = 4 QPs)", 95.0, 4),
        (hand, "walk-hand, 2 subproblems (Fig. 3 blue)", 96.0, 2),
        (hand, "walk-hand, 6 subproblems (Fig. 3 purple)", 412.0, 6),
        (jump, "jump, 2 subproblems (Fig. 4)", 176.0, 2),
    ]
    for scenario, label, paper_ms, n in configs:
        timing = time_solves(scenario, label, paper_ms, repeats, subproblems=n)
        results.timings.append(timing)
        progress(f"timing {label}: median {timing.median_ms:.2f} ms")
    for timing in results.timings:
        assert timing.paper_ms is not None
        results.claims.append(
            Claim(
                f"S3-time:{timing.label}",
                f"{timing.label.split(' (')[0]}: computed in {timing.paper_ms:g} ms (on {PAPER_MACHINE})",
                f"median {timing.median_ms:.2f} ms [{range_ms(timing.solver)}] "
                f"over N = {len(timing.solver)} on this machine (solver time; whole call incl. build and check "
                f"{1e3 * statistics.median(timing.call):.2f} ms)",
                timing.median_ms <= timing.paper_ms,
            )
        )

    progress("figures 2, 3, 4 and the convergence of J1")
    medians = {t.label.split(" (")[0]: t.median_ms for t in results.timings}
    add_figure(results, "Fig. 2", fig2(out, walk2, walk, medians["walk, 2 subproblems"]), walk, [walk2])
    figure3 = fig3(
        out, hand2, hand6, hand, walk2, walk, (medians["walk-hand, 2 subproblems"], medians["walk-hand, 6 subproblems"])
    )
    add_figure(results, "Fig. 3", figure3, hand, [hand2, hand6], ["aqp, 2 subproblems", "aqp, 6 subproblems"])
    jump_reach = run_solve(results, progress, load_scenario("jump-reach"), "jump-reach, aqp, to tolerance (default)")
    _reach_observation(results, jump_reach, load_scenario("jump-reach"))
    figure4 = fig4(out, jump2, jump, medians["jump, 2 subproblems"], jump_reach)
    add_figure(results, "Fig. 4", figure4, jump, [jump2])
    convergence = [("walk", walk10, walk), ("walk-hand", hand10, hand), ("jump", jump10, jump)]
    results.figures.append(("J1 convergence", str(convergence_figure(out, convergence).name)))
    return walk2, walk


def _reach_observation(results: Results, trajectory: Trajectory, scenario: Scenario) -> None:
    """What the optional leg-reach limit changes in the jump, measured."""
    farthest = max(
        (
            float(np.linalg.norm(trajectory.com[i] - s.position))
            for i in range(len(trajectory.t))
            for s in scenario.contact_sets[i].supports
        ),
        default=math.nan,
    )
    z = trajectory.com[:, 2]
    results.numbers["jump_reach"] = {
        "status": trajectory.status.value,
        "subproblems": len(trajectory.solver.iterations),
        "solve_seconds": trajectory.solver.seconds,
        "lowest_m": float(z.min()),
        "highest_m": float(z.max()),
        "farthest_m": farthest,
    }
    results.observations.append(
        f"jump-reach (the jump with the optional contact key `reach: 0.75` on both feet): {trajectory.status.value} "
        f"after {len(trajectory.solver.iterations)} subproblems in {trajectory.solver.seconds * 1e3:.0f} ms; "
        "the CoM crouches "
        f"to {z.min():.2f} m before the push-off and peaks at {z.max():.2f} m; the farthest CoM-to-foot-centre "
        f"distance in contact is {farthest:.3f} m."
    )


def _jump_observations(results: Results, jump2: Trajectory, jump: Scenario) -> None:
    """Physically questionable features of the jump, measured."""
    z = jump2.com[:, 2]
    apex = int(np.argmax(z))
    rows = jump2.flight_rows
    first_flight = int(np.flatnonzero(rows)[0]) if rows.any() else apex
    takeoff = first_flight - 1
    stance = jump.contact_sets[takeoff]
    above = float(z[takeoff] - np.min(stance.points[:, 2])) if stance.size else math.nan
    horizontal = float(np.min(np.linalg.norm(stance.points[:, :2] - jump2.com[takeoff, :2], axis=1)))
    results.numbers["jump_apex"] = {
        "start_m": float(z[0]),
        "apex_m": float(z[apex]),
        "apex_t": float(jump2.t[apex]),
        "takeoff_above_foot_m": above,
    }
    results.observations.append(
        f"jump (2 subproblems): the CoM rises from {z[0]:.2f} m to {z[apex]:.2f} m at t = {jump2.t[apex]:.1f} s; "
        f"at t = {jump2.t[takeoff]:.1f} s, the last sample before the flight, it is {above:.2f} m above the stance "
        f"foot ({horizontal:.2f} m horizontally from its nearest corner). A Romeo leg is about 0.6 m long, so this "
        "take-off is out of reach: problem (8) has no kinematic (leg-length) limit, only balance, a_max and the "
        "boundary positions, and J1 alone is indifferent to how high the CoM goes. The flight itself (a = g) is exact."
    )


def section4(
    out: Path, results: Results, progress: Progress, repeats: int, aqp_walk: Trajectory, walk: Scenario
) -> None:
    """Section 4.3 with fppsca: Figs. 6-8 and both methods on the same walk."""
    runs: dict[str, tuple[Trajectory, Scenario]] = {}
    for name in ("fpp-walk", "fpp-walk-hand", "stairs"):
        try:
            scenario = load_scenario(name)
            runs[name] = (
                run_solve(results, progress, scenario, f"{name}, fppsca (default)", method="fppsca"),
                scenario,
            )
        except BalocoError as exc:
            results.notes.append(f"{name}: could not be solved with fppsca ({exc}); its figures are skipped.")
    for name, (trajectory, scenario) in runs.items():
        results.claims.append(
            Claim(
                f"S4-balanced:{name}",
                "the balance constraints (12) are satisfied (projected ZMP inside the supports)",
                f"{name}: {status_text(trajectory, scenario)}",
                trajectory.is_balanced,
            )
        )
        at = converged_at(trajectory)
        slacks = ", ".join(f"{i.max_violation_ratio:.2g}" for i in trajectory.solver.iterations)
        objectives = ", ".join(f"{i.objective:.5g}" for i in trajectory.solver.iterations)
        results.numbers[f"fppsca_converged_at:{name}"] = at
        results.claims.append(
            Claim(
                f"S4-converged:{name}",
                "5 successive QCQPs; convergence typically in fewer than 3 successions",
                f"{name}: converged at succession {at if at is not None else 'none'} of "
                f"{len(trajectory.solver.iterations)} "
                f"(largest slack ≤ {SLACK_ZERO:g}, i.e. within the check's tolerance, and J2 within {J2_SETTLED:g} "
                f"of its final value from then on); largest slack per succession: {slacks}; J2 per succession: "
                f"{objectives}; the method's own stop: {trajectory.solver.termination.value}",
                at is not None and at < 3,
            )
        )
    for name in ("fpp-walk", "fpp-walk-hand"):
        if name not in runs:
            continue
        trajectory, scenario = runs[name]
        ref = reference_rows(trajectory, scenario)
        if ref is None:
            continue
        error = trajectory.com[:, 2] - ref[:, 2]
        settle = settling_time(trajectory.t, error, HEIGHT_BAND)
        results.numbers[f"height_final_error_m:{name}"] = float(error[-1])
        results.claims.append(
            Claim(
                f"S4-height:{name}",
                "the CoM lowers from the initial 0.75 m to the 0.6 m reference height quickly",
                f"{name}: z from {trajectory.com[0, 2]:.3f} m to {trajectory.com[-1, 2]:.3f} m (reference "
                f"{ref[-1, 2]:.3f} m), final error {mm(abs(float(error[-1])))}; within {mm(HEIGHT_BAND)} of the "
                f"reference from t = {'never' if settle is None else f'{settle:.1f} s'} on",
                settle is not None and abs(float(error[-1])) < HEIGHT_BAND,
            )
        )
    if "stairs" in runs:
        trajectory, scenario = runs["stairs"]
        ref = reference_rows(trajectory, scenario)
        if ref is not None:
            error = trajectory.com[:, 2] - ref[:, 2]
            rms = float(np.sqrt(np.mean(error**2)))
            results.numbers["stairs_rms_m"] = rms
            results.claims.append(
                Claim(
                    "S4-stairs",
                    "the desired height 0.6 m above the stair surfaces is tracked (Fig. 8)",
                    f"stairs: RMS height error {mm(rms)}, max {mm(float(np.max(np.abs(error))))}, final "
                    f"{mm(abs(float(error[-1])))} (criterion: RMS < {mm(STAIRS_RMS)})",
                    rms < STAIRS_RMS,
                )
            )
    if "fpp-walk" in runs:
        fpp, fpp_scenario = runs["fpp-walk"]
        gap = float(np.max(np.linalg.norm(fpp.com[:, :2] - aqp_walk.com[:, :2], axis=1)))
        shape_gap = path_distance(fpp.com[:, :2], aqp_walk.com[:, :2])
        delta = fpp.com[:, :2] - aqp_walk.com[:, :2]
        results.numbers["methods_path_distance_m"] = shape_gap
        results.claims.append(
            Claim(
                "S4-similar-to-S3",
                "the FPP-SCA walk (Fig. 6) is very similar to the AQP walk (Fig. 2)",
                f"top-view CoM paths of the AQP walk (2 subproblems) and the FPP-SCA fpp-walk: Hausdorff distance "
                f"{mm(shape_gap)} (criterion < {mm(METHODS_SIMILAR)}); at equal times they are up to {mm(gap)} "
                f"apart (largest |Δx| {mm(float(np.max(np.abs(delta[:, 0]))))}, "
                f"|Δy| {mm(float(np.max(np.abs(delta[:, 1]))))})",
                shape_gap < METHODS_SIMILAR,
            )
        )
        timing = time_solves(fpp_scenario, "fpp-walk, fppsca (default)", None, max(3, repeats // 4), method="fppsca")
        results.timings.append(timing)
        progress("figures 6 and the method comparison")
        add_figure(results, "Fig. 6", fig6(out, fpp, fpp_scenario), fpp_scenario, [fpp])
        results.figures.append(
            ("Figs. 2 and 6 side by side", str(compare_methods(out, aqp_walk, walk, fpp, fpp_scenario).name))
        )
    if "fpp-walk" in runs and "fpp-walk-hand" in runs:
        progress("figure 7")
        hand_plan, hand_scenario = runs["fpp-walk-hand"]
        add_figure(results, "Fig. 7", fig7(out, *runs["fpp-walk"], *runs["fpp-walk-hand"]), hand_scenario, [hand_plan])
    if "stairs" in runs:
        progress("figure 8")
        stairs_plan, stairs_scenario = runs["stairs"]
        add_figure(results, "Fig. 8", fig8(out, stairs_plan, stairs_scenario), stairs_scenario, [stairs_plan])
    for name, (trajectory, _) in runs.items():
        z = trajectory.com[:, 2]
        if np.ptp(z) > 0.5:
            results.observations.append(f"{name}: the CoM height spans {np.ptp(z):.2f} m, more than a leg allows.")

"""``baloco reproduce``: the paper's figures as PNG files and ``results.md``, its claims beside this run's numbers.

:func:`reproduce` runs the Section 3.3 scenarios with ``aqp`` (Figs. 2-4 and
the convergence of J1) and the Section 4.3 ones with ``fppsca`` (Figs. 6-8 and
both methods side by side) (:mod:`.paper.claims`), then receding-horizon
control (:mod:`.mpc.section`), the whole-body execution (:mod:`.robot.whole_body`), what a grasp buys
(:mod:`.mpc.grasp`), the step-up map of ``stairs`` (:mod:`.feasibility.stairs`), free contact timing
(:mod:`.feasibility.timing`, with ``free_timing``) and the optimality study
(:mod:`.bench.optimality`): each room's section of ``results.md``. Every "holds?" verdict in ``results.md`` is
computed from this run; nothing is copied from the paper except the paper's
own numbers.

The run is made of sections (:mod:`.runner.sections`), each written as it finishes: ``results.md``,
``results.json`` and the state file ``reproduce.json`` are rewritten (atomically) after every section, so an
interrupted run keeps what it finished, and ``reproduce(..., resume=True)`` continues it, keeping every finished
section whose options are the same.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

from ..exceptions import OptionError
from ..files import replaced_folder, write_file
from ..methods import solve
from ..model import load_scenario
from .bench.optimality import OptimalityOptions
from .bench.optimality_report import optimality_section
from .feasibility.stairs import StairsGrid, stairs_section
from .feasibility.stepping import stepping_section
from .feasibility.timing import FULL_ONLY_SECONDS, TimingStudyOptions, case_names, timing_section
from .mpc.grasp import grasp_section
from .mpc.push_claims import COARSE_MAP, DEMO_SCENARIO, FULL_MAP
from .mpc.push_sweep import SweepOptions, cell_tasks
from .mpc.section import mpc_section
from .paper.claims import section3, section4
from .paper.report import markdown, results_json
from .robot.physics import physics_section
from .robot.whole_body import whole_body_section
from .runner.cells import default_runner
from .runner.results import Progress, Results
from .runner.sections import Finished, Section, SectionUpdate, read_state, run_sections

# Each section's time [s] in a default run on a quiet 2-core machine, for the estimate of the time left: the
# committed quiet run (docs/results.json, "sections"; the stairs and optimality cells on two local processes), mpc
# without its push map, free-timing that of the main job's cases (TimingStudyOptions.main_job); the push map's per
# cell (the coarse map took 52 s of that run's 64.2 s of mpc).
ESTIMATES = {
    "paper-3": 1.6,
    "paper-4": 1.1,
    "stepping": 11.6,
    "mpc": 12.0,
    "whole-body": 19.1,
    "grasp": 19.0,
    "stairs": 22.5,
    "optimality": 125.9,
    "free-timing": 52.0,
    "physics": 360.0,  # the 72 simulations and 20 pushes of 16 plans: 336 s of processor time (2350 s wall, shared)
}
PUSH_MAP_CELL = 1.3  # a cell of the push map at the full resolution
ADAPTED_CELL = 30.0  # a cell of its foothold-adaptation column


def reproduce(
    out_dir: str | Path,
    progress: Progress | None = None,
    repeats: int = 25,
    mpc: bool = True,
    push_map: SweepOptions | None = COARSE_MAP,
    control_periods: Sequence[float] = (0.1, 0.05),
    whole_body: bool = True,
    physics: bool = False,
    optimality: OptimalityOptions | None = OptimalityOptions(),  # noqa: B008 - frozen, never mutated
    grasp: bool = True,
    stairs: StairsGrid | None = StairsGrid(),  # noqa: B008 - frozen, never mutated
    free_timing: TimingStudyOptions | None = None,
    resume: bool = False,
    sections: Callable[[SectionUpdate], None] | None = None,
) -> Path:
    """Run the paper's experiments; write their figures (PNG), ``results.md`` and ``results.json`` to ``out_dir``,
    section by section (``results.md`` lists the sections not yet computed).

    Args:
        out_dir: Folder for the outputs (created when missing). A new run empties it first (it must be empty or
            hold a previous run's files); with ``resume`` it continues the run there.
        progress: Called with a short line per step.
        repeats: Timed solves per configuration after a warm-up (the paper's
            times are compared with their median); tests pass a small number.
        mpc: Also measure receding-horizon control (:mod:`.mpc.section`):
            closed-loop solve times and subproblems, a push demonstration.
        push_map: With ``mpc``, the options of the push map of ``walk-hand`` (:mod:`.mpc.push_sweep`):
            :data:`~.mpc.push_claims.COARSE_MAP` by default, :data:`~.mpc.push_claims.FULL_MAP` for the
            full-resolution map with the push bounds of docs/mpc.md (``baloco reproduce --full``), ``None`` for none.
        control_periods: With ``mpc``, the control periods [s] the walks are run at.
        whole_body: Also execute the plans on Romeo (:mod:`.robot.whole_body`; skipped without the robot extra).
        physics: Also simulate the fitted plans on Romeo in MuJoCo, as planned and perturbed (:mod:`.robot.physics`;
            skipped without the sim extra; minutes).
        optimality: The optimality study's options (:mod:`.bench.optimality`; skipped without CasADi), ``None``
            to leave it out; :meth:`OptimalityOptions.quick` for a small one. Its cells run on the local
            cores (or ``$DASK_SCHEDULER_ADDRESS``) when Dask is installed.
        grasp: Also measure what a grasp buys on ``stairs-grasp`` (:mod:`.mpc.grasp`; a push sweep, about 20 s).
        stairs: The grid of the ``stairs`` step-up map (:mod:`.feasibility.stairs`), ``None`` to leave it out;
            :meth:`StairsGrid.quick` for a coarse one. Its cells and figure are written beside ``results.md``.
        free_timing: The free contact timing study's options (:mod:`.feasibility.timing`; minutes), ``None``
            (the default) to leave it out; :meth:`TimingStudyOptions.quick` for a small one. ``baloco
            reproduce`` runs it.
        resume: Continue the run in ``out_dir``: keep each section its state file (``reproduce.json``) holds
            with the same options and baloco version (not computed again), compute the others.
        sections: Called as each section starts, finishes or is kept, with the estimate of the time left.

    Returns:
        The path of ``results.md``.

    Raises:
        OptionError: when ``out_dir`` holds other files than a previous run's, with ``resume`` when it holds no
            run's state file, or when ``repeats`` is below 1.
        OutputError: when a file cannot be written (a full disk); the files of the sections finished before
            are kept.
    """
    if repeats < 1:
        raise OptionError("repeats", f"expected a whole number of timed solves >= 1, got {repeats!r}")
    plan = planned_sections(repeats, mpc, push_map, control_periods, whole_body, physics, optimality, grasp, stairs)
    if free_timing is not None:
        plan.append(timing_plan(free_timing))
    final = Path(out_dir)
    earlier: dict[str, Finished] | None = None
    if resume:
        earlier = read_state(final)
    elif final.exists() and (not final.is_dir() or (any(final.iterdir()) and not (final / "results.md").exists())):
        raise OptionError(
            "out", f"expected a new or empty folder, or one written by baloco reproduce (with results.md), got {final}"
        )
    else:
        with replaced_folder(final):
            pass  # an empty folder (with the user's umask) in place of the previous run's

    def write(folder: Path, results: Results, done: Sequence[Finished], missing: Sequence[Section]) -> None:
        results.numbers["seconds"] = sum(item.seconds for item in done)
        results.numbers["seconds_without_physics"] = sum(item.seconds for item in done if item.name != "physics")
        times = [(item.name, item.seconds) for item in done]
        write_file(folder / "results.md", markdown(results, repeats, [s.title for s in missing], times))
        data = results_json(results)
        data["sections"] = [{"name": item.name, "seconds": item.seconds} for item in done]
        write_file(folder / "results.json", json.dumps(data, indent=1) + "\n")

    report: Progress = progress if progress is not None else (lambda _line: None)
    run_sections(final, plan, write, report, sections if sections is not None else (lambda _u: None), earlier)
    path = final / "results.md"
    report(f"results written to {path}")
    return path


def planned_sections(
    repeats: int,
    mpc: bool,
    push_map: SweepOptions | None,
    control_periods: Sequence[float],
    whole_body: bool,
    physics: bool,
    optimality: OptimalityOptions | None,
    grasp: bool,
    stairs: StairsGrid | None,
) -> list[Section]:
    """The sections of a run with these options, in the order of ``results.md``."""

    def paper3(out: Path, results: Results, progress: Progress) -> None:
        section3(out, results, progress, repeats)

    def paper4(out: Path, results: Results, progress: Progress) -> None:
        walk = load_scenario("walk")
        section4(out, results, progress, repeats, solve(walk, method="aqp", subproblems=2), walk)  # Fig. 2's plan

    plan = [
        Section("paper-3", "paper, Section 3 (aqp)", {"repeats": repeats}, ESTIMATES["paper-3"], paper3),
        Section("paper-4", "paper, Section 4 (fppsca)", {"repeats": repeats}, ESTIMATES["paper-4"], paper4),
        Section(
            "stepping", "optimised contact positions", {}, ESTIMATES["stepping"], lambda o, r, p: stepping_section(r, p)
        ),
    ]
    if mpc:
        periods = tuple(control_periods)
        mapped = None if push_map is None else asdict(push_map)
        options: dict[str, Any] = {"control_periods": periods, "push_map": mapped}
        cells, seconds = (0, 0.0) if push_map is None else push_map_estimate(push_map)
        plan.append(
            Section(
                "mpc",
                "receding-horizon control" + (f" and push map ({cells} cells)" if cells else ""),
                options,
                ESTIMATES["mpc"] * len(periods) / 2 + seconds,
                lambda o, r, p: mpc_section(o, r, p, periods, push_map),
            )
        )
    if whole_body:
        runs = min(repeats, 5)
        plan.append(
            Section(
                "whole-body",
                "whole-body execution on Romeo",
                {"repeats": runs},
                ESTIMATES["whole-body"],
                lambda o, r, p: whole_body_section(o, r, p, runs),
            )
        )
    if physics:
        plan.append(
            Section(
                "physics",
                "physics simulation on Romeo",
                {},
                ESTIMATES["physics"],
                lambda o, r, p: physics_section(r, p),
            )
        )
    if grasp:
        plan.append(Section("grasp", "what a grasp buys", {}, ESTIMATES["grasp"], lambda o, r, p: grasp_section(r, p)))
    if stairs is not None:
        grid = stairs
        plan.append(
            Section(
                "stairs",
                "step-up map of stairs",
                asdict(grid),
                ESTIMATES["stairs"] * grid.cells * len(grid.methods) / (StairsGrid().cells * 2),
                lambda o, r, p: stairs_section(o, r, p, grid),
            )
        )
    if optimality is not None:
        study = optimality
        plan.append(
            Section(
                "optimality",
                "optimality against IPOPT",
                asdict(study),
                ESTIMATES["optimality"] * study.case_count * study.starts / (OptimalityOptions().case_count * 20),
                lambda o, r, p: optimality_section(r, p, study, default_runner(study.case_count)),
            )
        )
    return plan


def timing_plan(options: TimingStudyOptions) -> Section:
    """The free contact timing section (:mod:`.feasibility.timing`)."""
    return Section(
        "free-timing",
        "free contact timing",
        asdict(options),
        timing_estimate(options),
        lambda o, r, p: timing_section(r, p, options),
    )


def timing_estimate(options: TimingStudyOptions) -> float:
    """The free contact timing section's time on a quiet machine [s]: the main job's cases and those ``--full``
    adds, each part in proportion to how many of its cases ``options`` plans."""
    planned = set(case_names(options))
    main = case_names(TimingStudyOptions.main_job())
    added = TimingStudyOptions.full_only()
    share = sum(name in planned for name in main) / len(main)
    return ESTIMATES["free-timing"] * share + FULL_ONLY_SECONDS * sum(name in planned for name in added) / len(added)


def push_map_estimate(options: SweepOptions) -> tuple[int, float]:
    """How many cells the push map of ``walk-hand`` has with ``options``, and its time on a quiet machine [s]."""
    tasks = cell_tasks(load_scenario(DEMO_SCENARIO), options)[1]
    probes = 1 + max(math.ceil(math.log2(options.upper / options.resolution)), 0)  # the bisection's
    full = 1 + math.ceil(math.log2(FULL_MAP.upper / FULL_MAP.resolution))
    seconds = sum(ADAPTED_CELL if task.footholds else PUSH_MAP_CELL for task in tasks) * probes / full
    return len(tasks), seconds

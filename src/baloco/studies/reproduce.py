"""``baloco reproduce``: the paper's figures as PNG files and ``results.md``, its claims beside this run's numbers.

:func:`reproduce` runs the Section 3.3 scenarios with ``aqp`` (Figs. 2-4 and
the convergence of J1) and the Section 4.3 ones with ``fppsca`` (Figs. 6-8 and
both methods side by side) (:mod:`.paper.claims`), then receding-horizon
control (:mod:`.mpc.section`), the whole-body execution (:mod:`.robot.whole_body`), what a grasp buys
(:mod:`.mpc.grasp`), the step-up map of ``stairs`` (:mod:`.feasibility.stairs`) and the optimality study
(:mod:`.bench.optimality`): each room's section of ``results.md``. Every "holds?" verdict in ``results.md`` is
computed from this run; nothing is copied from the paper except the paper's
own numbers.
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from pathlib import Path

from ..exceptions import OptionError
from ..files import replaced_folder, write_file
from .bench.optimality import OptimalityOptions
from .bench.optimality_report import optimality_section
from .feasibility.stairs import StairsGrid, stairs_section
from .feasibility.stepping import stepping_section
from .mpc.grasp import grasp_section
from .mpc.section import mpc_section
from .paper.claims import section3, section4
from .paper.report import markdown, results_json
from .robot.physics import physics_section
from .robot.whole_body import whole_body_section
from .runner.cells import default_runner
from .runner.results import Progress, Results


def reproduce(
    out_dir: str | Path,
    progress: Progress | None = None,
    repeats: int = 25,
    mpc: bool = True,
    push_map: bool = True,
    control_periods: Sequence[float] = (0.1, 0.05),
    whole_body: bool = True,
    physics: bool = False,
    optimality: OptimalityOptions | None = OptimalityOptions(),  # noqa: B008 - frozen, never mutated
    grasp: bool = True,
    stairs: StairsGrid | None = StairsGrid(),  # noqa: B008 - frozen, never mutated
) -> Path:
    """Run the paper's experiments; write their figures (PNG), ``results.md`` and ``results.json`` to ``out_dir``.

    Args:
        out_dir: Folder for the outputs, replaced as a whole at the end of the run (created when missing).
        progress: Called with a short line per step.
        repeats: Timed solves per configuration after a warm-up (the paper's
            times are compared with their median); tests pass a small number.
        mpc: Also measure receding-horizon control (:mod:`.mpc.section`):
            closed-loop solve times and subproblems, a push demonstration.
        push_map: With ``mpc``, also run the push map of ``walk-hand`` with its foothold-adaptation column and the
            push bounds of docs/mpc.md (:mod:`.mpc.push_bound`; minutes).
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

    Returns:
        The path of ``results.md``.

    Raises:
        OptionError: when ``out_dir`` holds other files than a previous run's, or ``repeats`` is below 1.
        OutputError: when a file cannot be written (a full disk); ``out_dir`` is then as it was, and the
            fresh folder is removed.
    """
    if repeats < 1:
        raise OptionError("repeats", f"expected a whole number of timed solves >= 1, got {repeats!r}")
    report: Progress = progress if progress is not None else (lambda _line: None)
    final = Path(out_dir)
    if final.exists() and (not final.is_dir() or (any(final.iterdir()) and not (final / "results.md").exists())):
        raise OptionError(
            "out", f"expected a new or empty folder, or one written by baloco reproduce (with results.md), got {final}"
        )
    start = time.perf_counter()
    # Everything is written to a fresh folder beside the target and moved into place at the end, so an
    # interrupted or failed run (a full disk) leaves the previous results as they were, and no partial folder.
    with replaced_folder(final) as out:
        results = Results()
        aqp_walk, walk = section3(out, results, report, repeats)
        section4(out, results, report, repeats, aqp_walk, walk)
        stepping_section(results, report)
        if mpc:
            mpc_section(out, results, report, control_periods, push_map)
        if whole_body:
            whole_body_section(out, results, report, min(repeats, 5))
        if physics:
            physics_section(results, report)
        if grasp:
            grasp_section(results, report)
        if stairs is not None:
            stairs_section(out, results, report, stairs)
        if optimality is not None:
            optimality_section(results, report, optimality, default_runner(optimality.case_count))
        results.numbers["seconds"] = time.perf_counter() - start
        write_file(out / "results.md", markdown(results, repeats))
        write_file(out / "results.json", json.dumps(results_json(results), indent=1) + "\n")
    path = final / "results.md"
    report(f"results written to {path} ({time.perf_counter() - start:.1f} s)")
    return path

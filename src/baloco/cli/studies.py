"""Commands that run studies: ``reproduce``, ``bench``, ``push-sweep``, ``feasibility`` and ``optimality``."""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..exceptions import BalocoError, OptionError
from ..methods import DEFAULT_METHOD, METHODS
from ..model import load_scenario
from .common import (
    EXIT_OK,
    ProgressBar,
    add_horizon,
    clock_text,
    err,
    scenario_files,
)
from .paths import output_folder, replaced_folder_path

if TYPE_CHECKING:
    from ..studies.runner.cells import RunnerOptions
    from ..studies.runner.sections import SectionUpdate


class ReproduceProgress:
    """What ``baloco reproduce`` shows: on a terminal one redrawn line (sections done, elapsed time, the estimate of
    the time left, the last step); elsewhere a line per section (and, with ``verbose``, every step)."""

    def __init__(self, quiet: bool, verbose: bool) -> None:
        self.bar = ProgressBar(None, "reproduce", quiet=quiet)
        self.bar.left = self.left
        self.verbose = verbose
        self.current: SectionUpdate | None = None

    def left(self) -> float | None:
        """The estimated time left in the run [s]."""
        return None if self.current is None else self.current.left()

    def section(self, update: SectionUpdate) -> None:
        """A section starts, finishes or is kept."""
        from ..studies.runner.sections import Event

        self.current = update
        self.bar.total = update.count
        self.bar.count = update.index - (1 if update.event is Event.STARTED else 0)
        head = f"[{update.index}/{update.count}] {update.section.title}"
        left = f"about {clock_text(update.left())} left in the run"
        if update.event is Event.STARTED:
            line = f"{head}: about {clock_text(update.expected)}; {left}"
        elif update.event is Event.KEPT:
            line = f"{head}: kept from the earlier run ({update.seconds or 0.0:.1f} s then); {left}"
        else:
            line = f"{head}: done in {update.seconds or 0.0:.1f} s; {left}"
        if self.bar.active:
            if update.event is not Event.STARTED:
                self.bar.note(line)
            self.bar.draw(update.section.title)
        elif update.event is not Event.FINISHED or self.verbose:
            self.bar.note(line)

    def step(self, text: str) -> None:
        """A step of the current section."""
        if self.bar.active:
            self.bar.draw(text)
        elif self.verbose:
            self.bar.note(text)


def cmd_reproduce(args: argparse.Namespace) -> int:
    """Regenerate the paper's figures and results.md, section by section (``--resume`` continues a run)."""
    from ..studies.bench.optimality import OptimalityOptions
    from ..studies.feasibility.stairs import StairsGrid
    from ..studies.feasibility.timing import TimingStudyOptions
    from ..studies.mpc.push_claims import FULL_MAP
    from ..studies.reproduce import reproduce
    from ..studies.runner.sections import STATE_FILE

    if args.resume is not None and args.out is not None and Path(args.out) != Path(args.resume):
        raise OptionError("out", f"expected no --out with --resume, or the same folder; got {args.out}")
    out = replaced_folder_path(args.resume or args.out or "results", "--resume" if args.resume else "--out")
    options: dict[str, Any] = {}
    if args.quick:
        options = {
            "push_map": None,
            "control_periods": (0.1,),
            "optimality": OptimalityOptions.quick(),
            "grasp": False,
            "stairs": StairsGrid.quick(),
            "free_timing": TimingStudyOptions.quick(),
        }
    elif args.full:
        options = {"push_map": FULL_MAP, "free_timing": TimingStudyOptions()}
    else:
        options = {"free_timing": TimingStudyOptions.main_job()}
    options["physics"] = args.physics
    shown = ReproduceProgress(args.quiet, args.verbose)
    try:
        with shown.bar:
            results = reproduce(
                out, progress=shown.step, sections=shown.section, resume=args.resume is not None, **options
            )
    except (KeyboardInterrupt, BalocoError):
        if (out / STATE_FILE).is_file():
            err(f"baloco: the sections finished are kept in {out}; `baloco reproduce --resume {out}` continues")
        raise
    print(f"figures and {results} written")
    return EXIT_OK


def cmd_bench(args: argparse.Namespace) -> int:
    """Time both methods, against the paper and IPOPT head-on, and write bench.md, bench.json and figures."""
    from ..studies.bench.run import run_bench

    out = output_folder(args.out, "--out", ("bench.md", "bench.json", "scaling.png", "comparison.png"))
    with ProgressBar(None, "bench", quiet=args.quiet) as bar:
        report = run_bench(out, quick=args.quick, progress=bar.report)
    print(f"benchmarks written to {report} (with bench.json and figures in {report.parent})")
    return EXIT_OK


def _named_time(text: str) -> tuple[str, float]:
    """``NAME=T`` of ``--time``, e.g. ``single=2.25``."""
    name, _, value = text.partition("=")
    try:
        return name.strip(), float(value)
    except ValueError:
        raise OptionError(
            "time", f"expected NAME=T (a label and a time in s), e.g. single=2.25; got {text!r}"
        ) from None


def _runner(args: argparse.Namespace) -> RunnerOptions:
    from ..studies.runner.cells import runner_options

    return runner_options(workers=args.workers, scheduler=args.scheduler)


def _report_unfinished(rows: Sequence[dict[str, str]], table: Path) -> None:
    for row in rows:
        err(f"  {row['cell']}: {row['status']}: {row['message']}")
    if any(row["status"] == "lost" for row in rows):
        err(f"  lost cells are re-run by the same command with --resume (finished cells are kept in {table})")


def cmd_push_sweep(args: argparse.Namespace) -> int:
    """Map the largest push each method survives, by bisection, on the study runner."""
    from ..studies.mpc.push_study import push_study
    from ..studies.mpc.push_sweep import SweepOptions

    scenario = load_scenario(args.scenario)
    stem = f"push-map-{scenario.name}"
    suffixes = (".csv", ".study.json", ".md", ".json", ".png")
    out = output_folder(args.out, "--out", [stem + s for s in suffixes], scenario_files(args.scenario))
    methods = tuple(args.method) if args.method else tuple(sorted(METHODS))
    times = dict(_named_time(text) for text in args.time) if args.time else None
    directions = tuple(args.direction) if args.direction else SweepOptions.directions
    adapting = tuple(name for name in methods if METHODS[name].regions)  # those that choose footholds
    if args.footholds and not adapting:
        choosing = ", ".join(name for name in sorted(METHODS) if METHODS[name].regions)
        raise OptionError("footholds", f"foothold adaptation needs a method that chooses footholds ({choosing})")
    options = SweepOptions(
        methods=methods,
        directions=directions,
        horizon=args.horizon,
        seed=args.seed,
        times=times,
        upper=args.upper,
        resolution=args.resolution,
        footholds=adapting if args.footholds else (),
    )
    runner = _runner(args)
    if not args.quiet:
        err(f"push-sweep {scenario.name}: {runner.describe()}")
    bar = ProgressBar(None, f"push-sweep {scenario.name}", quiet=args.quiet)

    def progress(line: str) -> None:
        (bar.note if bar.total is None else bar.report)(line)

    with bar:
        study = push_study(scenario, options, runner, out, resume=args.resume, progress=progress, started=bar.start)
    paths = study.map.write(out)
    print(study.map.table())
    print(f"written: {study.table}, {', '.join(str(p) for p in paths)}")
    if study.failed:
        err(f"{len(study.failed)} cells gave no result:")
        _report_unfinished(study.failed, study.table)
    return EXIT_OK


def cmd_feasibility(args: argparse.Namespace) -> int:
    """Plan a scenario over a grid of its parameters and map where it is balanced."""
    from ..studies.feasibility.study import feasibility_study, load_mapping, parse_axis

    axes = [parse_axis(text) for text in args.vary]
    base, source, name = load_mapping(args.scenario)
    runner = _runner(args)
    if not args.quiet:
        cells = 1
        for axis in axes:
            cells *= len(axis.values)
        err(f"feasibility {name}: {cells} cells, {args.method}, {runner.describe()}")
    suffixes = (".csv", ".study.json", ".md", ".png")
    folder = output_folder(args.out, "--out", [f"feasibility{s}" for s in suffixes], scenario_files(args.scenario))
    result = feasibility_study(
        base,
        source,
        name,
        axes,
        args.method,
        runner,
        folder,
        seed=args.seed,
        resume=args.resume,
        progress=None if args.quiet else err,
    )
    print(result.markdown())
    print(f"written: {result.table}, {folder / 'feasibility.md'}, {folder / 'feasibility.png'}")
    lost = [row for row in result.rows if row["status"] == "lost"]
    if lost:
        _report_unfinished(lost, result.table)
    return EXIT_OK


def cmd_optimality(args: argparse.Namespace) -> int:
    """Compare aqp and fppsca with the best of many IPOPT starts on built-in and random scenarios."""
    from ..studies.bench.optimality import OptimalityOptions
    from ..studies.bench.optimality_report import write_optimality

    base = OptimalityOptions.quick() if args.quick else OptimalityOptions()
    options = OptimalityOptions(
        builtins=base.builtins,
        random_count=base.random_count if args.random is None else args.random,
        seed=args.seed if args.seed is not None else base.seed,
        starts=base.starts if args.starts is None else args.starts,
    )
    if options.random_count < 0:
        raise OptionError("random", f"expected a whole number >= 0, got {options.random_count}")
    if options.starts < 1:
        raise OptionError("starts", f"expected a whole number >= 1, got {options.starts}")
    out = output_folder(args.out, "--out", ("optimality.md", "optimality.json"))
    runner = _runner(args)
    if not args.quiet:
        err(f"optimality: {len(options.builtins) + options.random_count} scenarios, {runner.describe()}")
    report = write_optimality(out, options, runner, (lambda _line: None) if args.quiet else err)
    print(f"optimality study written to {report} (with optimality.json)")
    return EXIT_OK


def _add_runner_options(p: argparse.ArgumentParser, resume: bool = True) -> None:
    p.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="local worker processes (default: one per core; 1 runs sequentially, without Dask)",
    )
    p.add_argument(
        "--scheduler",
        metavar="tcp://HOST:PORT",
        help="run on an existing Dask cluster (default: $DASK_SCHEDULER_ADDRESS when set, else a local one)",
    )
    if resume:
        p.add_argument("--resume", action="store_true", help="keep the cells already in the output table, run the rest")


def _add_reproduce(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("reproduce", help="regenerate the paper's figures and results.md")
    p.add_argument("--out", help="output folder, emptied first (default: results)")
    p.add_argument(
        "--resume",
        metavar="DIR",
        help="continue the run in DIR: keep its finished sections whose options are the same, compute the rest",
    )
    size = p.add_mutually_exclusive_group()
    size.add_argument(
        "--quick",
        action="store_true",
        help="skip the push-recovery map, the 0.05 s control period and the grasp table; a small optimality study "
        "a coarse stairs step-up map and a small free-timing study",
    )
    size.add_argument(
        "--full",
        action="store_true",
        help="the full-resolution push map (bisection to 2 N s) with its foothold-adaptation column and the push "
        "bounds (the default maps to 4 N s, without that column), and the whole free-timing study (also the pushed "
        "and far walks whose search ends not done): about 10 more minutes on a quiet 2-core machine",
    )
    p.add_argument(
        "--physics",
        action="store_true",
        help="also simulate the Romeo- and Talos-fitted plans in MuJoCo, as planned, perturbed and pushed (the sim "
        "extra; about 15 minutes on a quiet 2-core machine)",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar nor progress lines")
    p.add_argument("-v", "--verbose", action="store_true", help="also print every step (when not on a terminal)")
    p.set_defaults(func=cmd_reproduce)


def _add_push_sweep(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("push-sweep", help="map the largest survivable push by bisection")
    p.add_argument("scenario", help="scenario file or built-in name")
    p.add_argument("--method", choices=sorted(METHODS), action="append", help="method to map (repeatable; default all)")
    add_horizon(p)
    p.add_argument("--seed", type=int, default=0, help="seed of the measurement noise")
    p.add_argument(
        "--time",
        action="append",
        metavar="NAME=T",
        help="push time [s] with a label (repeatable; default: mid single support and the double support before it)",
    )
    p.add_argument(
        "--direction",
        action="append",
        choices=["forward", "backward", "left", "right"],
        help="push direction (repeatable; default forward, left, right)",
    )
    p.add_argument("--upper", type=float, default=60.0, metavar="NS", help="largest impulse probed [N s] (default 60)")
    p.add_argument("--resolution", type=float, default=2.0, metavar="NS", help="bisection resolution [N s] (default 2)")
    p.add_argument(
        "--footholds",
        action="store_true",
        help="add the column 'aqp (foothold adaptation)': the next footholds after each push get 30 x 20 cm regions "
        "and the controller may make the next step earlier (step timing)",
    )
    p.add_argument("--out", default="push-map", metavar="DIR", help="output folder (default push-map)")
    p.add_argument("--quiet", action="store_true", help="no progress bar nor progress lines")
    _add_runner_options(p)
    p.set_defaults(func=cmd_push_sweep)


def _add_feasibility(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("feasibility", help="map where a scenario can be balanced over a grid of its parameters")
    p.add_argument("scenario", help="scenario file or built-in name")
    p.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="KEY=START:STOP:N",
        help="a key path into the scenario and N grid values (repeatable), e.g. "
        "contacts.right_foot.phases.1.position.z=0:0.3:7, robot.mass=30:45:4, reference.height=0.5:0.8:4",
    )
    p.add_argument("--method", choices=sorted(METHODS), default=DEFAULT_METHOD, help="planning method of every cell")
    p.add_argument("--seed", type=int, default=0, help="seed recorded with every cell")
    p.add_argument("--out", default="feasibility", metavar="DIR", help="output folder (default feasibility)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    _add_runner_options(p)
    p.set_defaults(func=cmd_feasibility)


def _add_bench(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("bench", help="time both methods against the paper and IPOPT head-on")
    p.add_argument("--out", default="bench", help="output folder (default: bench)")
    p.add_argument("--quick", action="store_true", help="few repeats and small K (well under a minute)")
    p.add_argument("--quiet", action="store_true", help="no progress bar nor progress lines")
    p.set_defaults(func=cmd_bench)


def _add_optimality(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("optimality", help="aqp and fppsca against the best of many IPOPT starts (needs CasADi)")
    p.add_argument("--out", default="optimality", metavar="DIR", help="output folder (default optimality)")
    p.add_argument("--quick", action="store_true", help="2 built-ins, 5 random scenarios, 3 starts")
    p.add_argument("--random", type=int, metavar="N", help="random scenarios (default 50)")
    p.add_argument("--seed", type=int, help="seed of the random scenarios")
    p.add_argument("--starts", type=int, metavar="N", help="IPOPT starts per scenario and problem (default 20)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    _add_runner_options(p, resume=False)
    p.set_defaults(func=cmd_optimality)


PARSERS: list[Callable[[argparse._SubParsersAction[argparse.ArgumentParser]], None]] = [
    _add_reproduce,
    _add_push_sweep,
    _add_feasibility,
    _add_bench,
    _add_optimality,
]

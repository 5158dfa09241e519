"""How complete aqp and how optimal fppsca are, against the best of many IPOPT starts on the same problems.

The paper's Section 6 leaves open how optimal AQP and FPP-SCA are. On the built-in scenarios and on the seeded
random ones of :func:`.random_scenarios.random_scenarios` (some infeasible by construction), this study solves every
scenario with

- ``aqp`` and with IPOPT on problem (8) (:func:`.baselines.problem8`) from ``starts`` start points: the first
  guess and seeded random perturbations of it. Since J1 >= 0 with J1 = 0 exactly when the CoM is balanced, the
  question is completeness: does aqp balance every scenario some IPOPT start balances?
- ``fppsca`` and with IPOPT on problem (13) (:func:`.baselines.problem13`) from as many starts: the relative
  gap of fppsca's J2 to the best J2 of a balanced IPOPT answer, and whether every fppsca iterate after the first
  balanced one stays balanced.

*Balanced* is always the project's independent verdict (:func:`balanced`), never a solver's claim: the balance
check (:func:`baloco.balance.check_balance`) and the bounds of the task verdict (|a|_inf <= max_acceleration and
every contact's reach, :func:`baloco.balance.verdict.bound_reasons`). It needs CasADi (the ``bench`` extra).
One cell per scenario runs on the study runner (:mod:`baloco.studies.runner.cells`). The report is in
:mod:`.optimality_report`.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...balance import check_balance
from ...balance.verdict import bound_reasons
from ...methods import solve
from ...model import Scenario, load_scenario, parse_scenario
from ...trajectory import Trajectory
from .random_scenarios import COUNT, SEED, random_scenarios

BUILTINS = ("walk", "walk-hand", "stairs", "jump", "fpp-walk", "fpp-walk-hand", "jump-reach", "stairs-grasp")
START_SEED = 8  # seed of the IPOPT start perturbations (one Generator per scenario and problem, from this seed)
SPREAD = 0.05  # [m] standard deviation of the start perturbation of every CoM coordinate
IPOPT_ITERATIONS = 500  # per start; IPOPT's default tolerance otherwise
RISE = 1e-9  # an objective above the previous one by more than this (relative, plus as much in N^2) is a rise
MAX_JUDGED_ITERATES = 30  # fppsca runs with more subproblems are not re-run iterate by iterate


@dataclass(frozen=True)
class OptimalityOptions:
    """What the study solves.

    Attributes:
        builtins: Built-in scenarios.
        random_count: Random scenarios (:func:`baloco.studies.bench.random_scenarios.random_scenarios`).
        seed: Seed of the random scenarios.
        starts: IPOPT start points per scenario and problem (the first guess counts as one).
        start_seed: Seed of the start perturbations.
        spread: Standard deviation of the perturbation of the CoM positions [m].
        max_iterations: IPOPT iterations per start.
    """

    builtins: tuple[str, ...] = BUILTINS
    random_count: int = COUNT
    seed: int = SEED
    starts: int = 20
    start_seed: int = START_SEED
    spread: float = SPREAD
    max_iterations: int = IPOPT_ITERATIONS

    @property
    def case_count(self) -> int:
        """Scenarios of the study."""
        return len(self.builtins) + self.random_count

    @classmethod
    def quick(cls) -> OptimalityOptions:
        """Two built-ins, five random scenarios (one infeasible by construction), three starts."""
        return cls(builtins=("walk", "jump"), random_count=5, starts=3)


@dataclass(frozen=True)
class Case:
    """One scenario of the study.

    Attributes:
        name: Scenario name.
        origin: ``built-in`` or ``random``.
        kind: The random kind (:mod:`baloco.studies.bench.random_scenarios`), ``built-in`` for the built-ins.
        mapping: The random scenario's mapping; ``None`` for a built-in (loaded by name).
        infeasible_for: Methods whose problem has no balanced solution, by construction.
        options: The study's options.
    """

    name: str
    origin: str
    kind: str
    mapping: dict[str, Any] | None
    infeasible_for: tuple[str, ...]
    options: OptimalityOptions

    def scenario(self) -> Scenario:
        """The scenario, parsed from its mapping or loaded by name."""
        if self.mapping is None:
            return load_scenario(self.name)
        return parse_scenario(self.mapping, source=f"<{self.name}>")


def cases(options: OptimalityOptions) -> list[Case]:
    """The built-ins, then the random scenarios, of ``options``."""
    out = [Case(name, "built-in", "built-in", None, (), options) for name in options.builtins]
    for drawn in random_scenarios(options.random_count, options.seed):
        out.append(Case(drawn.name, "random", drawn.kind, drawn.mapping, drawn.infeasible_for, options))
    return out


@dataclass(frozen=True)
class MultiStart:
    """IPOPT from several start points on one problem.

    Attributes:
        objectives: J1 or J2 of each start's answer.
        balanced: Whether each answer is balanced (:func:`balanced`).
        seconds: Total IPOPT solve time [s], plus the one-off setup.
    """

    objectives: tuple[float, ...]
    balanced: tuple[bool, ...]
    seconds: float

    @property
    def balanced_count(self) -> int:
        """Starts whose answer is balanced."""
        return sum(self.balanced)

    @property
    def best_balanced(self) -> float:
        """The least objective of a balanced answer; NaN when none is."""
        values = [v for v, ok in zip(self.objectives, self.balanced, strict=True) if ok]
        return min(values) if values else math.nan

    @property
    def best(self) -> float:
        """The least objective of any answer."""
        finite = [v for v in self.objectives if math.isfinite(v)]
        return min(finite) if finite else math.nan


@dataclass(frozen=True)
class MethodRun:
    """One baloco method on one scenario, beside IPOPT's multi-start on the same problem.

    Attributes:
        method: ``aqp`` (problem 8) or ``fppsca`` (problem 13).
        balanced: The independent verdict on its result.
        objective: J1 (its own multipliers) or J2 of its result; NaN when it solved no subproblem.
        subproblems: Subproblems solved.
        rises: How often the objective rose from one subproblem to the next (by more than :data:`RISE`).
        seconds: Its wall time [s].
        ipopt: IPOPT's multi-start.
        iterates_balanced: fppsca: the verdict on every iterate, in order; empty when not judged.
    """

    method: str
    balanced: bool
    objective: float
    subproblems: int
    rises: int
    seconds: float
    ipopt: MultiStart
    iterates_balanced: tuple[bool, ...] = ()

    @property
    def first_balanced_iterate(self) -> int | None:
        """The first balanced iterate (1 = after the first subproblem), ``None`` when none is."""
        return next((k + 1 for k, ok in enumerate(self.iterates_balanced) if ok), None)

    @property
    def stays_balanced(self) -> bool | None:
        """Whether every iterate after the first balanced one is balanced; ``None`` when none is or not judged."""
        first = self.first_balanced_iterate
        return None if first is None else all(self.iterates_balanced[first - 1 :])


@dataclass(frozen=True)
class CaseResult:
    """Both methods on one scenario; ``error`` says why a method is missing, ``cpu_seconds`` is the cell's
    processor time [s] (NaN when it did not finish)."""

    name: str
    origin: str
    kind: str
    infeasible_for: tuple[str, ...]
    runs: dict[str, MethodRun] = field(default_factory=dict)
    error: str = ""
    cpu_seconds: float = math.nan


def balanced(scenario: Scenario, trajectory: Trajectory) -> bool:
    """The project's independent verdict: every row passes the balance check, within the acceleration bound and
    every contact's reach."""
    return check_balance(scenario, trajectory).balanced and not bound_reasons(scenario, trajectory)


def rises(objectives: list[float]) -> int:
    """How often ``objectives`` rises from one entry to the next by more than :data:`RISE` (relative and absolute)."""
    return sum(b > a * (1 + RISE) + RISE for a, b in itertools.pairwise(objectives))


def multi_start(head_on: Any, scenario: Scenario, options: OptimalityOptions, seed: int) -> MultiStart:
    """IPOPT on ``head_on`` from the first guess and ``options.starts - 1`` perturbations, every answer judged."""
    objectives, verdicts, seconds = [], [], head_on.setup_seconds
    for start in head_on.start_points(options.starts, seed, options.spread):
        x, elapsed, _, _ = head_on.solve(options.max_iterations, start)
        seconds += elapsed
        value = float(head_on.objective(x)) if np.all(np.isfinite(x)) else math.nan
        objectives.append(value)
        verdicts.append(bool(math.isfinite(value) and balanced(scenario, head_on.decode(x))))
    return MultiStart(tuple(objectives), tuple(verdicts), seconds)


def _objectives(trajectory: Trajectory) -> list[float]:
    return [record.objective for record in trajectory.solver.iterations]


def aqp_run(scenario: Scenario, options: OptimalityOptions, seed: int) -> MethodRun:
    """aqp against IPOPT on problem (8)."""
    from .baselines import problem8

    start = time.perf_counter()
    trajectory = solve(scenario, method="aqp")
    seconds = time.perf_counter() - start
    history = _objectives(trajectory)
    ipopt = multi_start(problem8(scenario), scenario, options, seed)
    return MethodRun(
        "aqp",
        balanced(scenario, trajectory),
        history[-1] if history else math.nan,
        len(history),
        rises(history),
        seconds,
        ipopt,
    )


SAME_SUBPROBLEM = 1e-3  # J2 of one subproblem solved to 1e-6 and to 1e-8: measured apart by at most 1.1e-4


def fppsca_run(scenario: Scenario, options: OptimalityOptions, seed: int) -> MethodRun:
    """fppsca against IPOPT on problem (13); every iterate judged by re-running exactly k subproblems.

    The loop is deterministic, so the run stopped after k subproblems solves the k-th subproblem of the full run;
    the full run solved it to :data:`~baloco.methods.fppsca.solver.INTERMEDIATE_TOLERANCE` and the stopped run,
    whose last it is, to the default tolerance, so their J2 are compared to :data:`SAME_SUBPROBLEM` (relative)
    to make sure, and the iterate judged is the one solved to the default tolerance.
    """
    from .baselines import problem13

    start = time.perf_counter()
    trajectory = solve(scenario, method="fppsca")
    seconds = time.perf_counter() - start
    history = _objectives(trajectory)
    iterates: list[bool] = []
    if len(history) <= MAX_JUDGED_ITERATES:
        for k in range(1, len(history) + 1):
            partial = solve(scenario, method="fppsca", subproblems=k)
            objective = partial.solver.iterations[-1].objective
            if not math.isclose(objective, history[k - 1], rel_tol=SAME_SUBPROBLEM, abs_tol=1e-12):
                raise RuntimeError(f"fppsca stopped after {k} subproblems differs from the full run's iterate {k}")
            iterates.append(balanced(scenario, partial))
    jerk_plan = trajectory.details.jerk_plan
    objective = jerk_plan.objective if jerk_plan is not None and history else math.nan
    ipopt = multi_start(problem13(scenario), scenario, options, seed)
    return MethodRun(
        "fppsca",
        balanced(scenario, trajectory),
        objective,
        len(history),
        rises(history),
        seconds,
        ipopt,
        tuple(iterates),
    )


def run_case(case: Case) -> CaseResult:
    """Both methods and their IPOPT multi-starts on one scenario (a cell of the study runner)."""
    cpu = time.process_time()
    scenario = case.scenario()
    seed = case.options.start_seed
    runs: dict[str, MethodRun] = {}
    errors = []
    for method, run in (("aqp", aqp_run), ("fppsca", fppsca_run)):
        try:
            runs[method] = run(scenario, case.options, seed)
        except Exception as exc:  # a failing method is reported, the other still runs
            errors.append(f"{method}: {type(exc).__name__}: {exc}")
    return CaseResult(
        case.name, case.origin, case.kind, case.infeasible_for, runs, "; ".join(errors), time.process_time() - cpu
    )

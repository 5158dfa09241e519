"""Problem (8) of the paper as the aqp method transcribes it: its options, its arrays and the usable test."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from ...balance import usable_mask
from ...exceptions import OptionError, ScenarioError
from ...model import ComLimits, Scenario
from ...model.sizes import MemoryModel, check_memory
from ...model.stacked import reach_limits
from ...trajectory import Iteration
from ..registry import check_count, check_margin
from . import fast
from .torques import AqpTorques

NAME = "aqp"
# Peak memory of a solve above the interpreter's (peak RSS, docs/formats.md "Sizes"), with margin.
MEMORY = MemoryModel(fixed=128 * 2**20, per_sample=16_000, per_point=1_500)


LIMIT_SLACK = 1e-9  # [m] round-off allowed on the linear CoM limits (the verdict's is 1e-6 m)


@dataclass(frozen=True)
class AqpOptions:
    """Options of the AQP method.

    Attributes:
        subproblems: Solve exactly this many subproblems (alpha step first)
            and stop, as in the paper's figures; ``None`` stops on ``tolerance``.
        max_subproblems: Cap on subproblems when stopping on ``tolerance``.
        tolerance: Stop once the largest residual ||eps_i|| is at most this [N];
            default 1e-5 M |g|, a hundred times inside the contract's 1e-3 M |g|.
        friction_margin: Relative tightening of the friction coefficients (and
            of the reach radii) in the CoM step, so that the result lies
            strictly inside the cones the check uses.
        position_weight: rho of the position cost rho sum_r |p_r - p_ref_r|^2 [N^2/m^2] that the CoM step
            adds to J1 with contact regions (docs/aqp.md, "Optimised contact positions"): small, so that it
            chooses among the positions that balance and hardly trades balance for it. p_ref is the warm
            start's ``preferred_positions`` (:class:`~baloco.methods.warm.WarmStart`), else each inset
            region's centre.
        extrapolate: After every alpha step that follows a CoM step, also try the CoM further along that
            step (each try with its own alpha step) and keep the first try that lowers J1
            (:func:`~.limited.extrapolated`; always on with torque limits). The plain alternation converges
            linearly, slowly near a balanced plan such as a receding-horizon window's warm start
            (``MpcOptions(solver_options={"extrapolate": True})``; docs/aqp.md, "Extrapolated alternation").
        progress: Called after every subproblem with its record.
    """

    subproblems: int | None = None
    max_subproblems: int = 200
    tolerance: float | None = None
    friction_margin: float = 1e-4
    position_weight: float = 0.0
    extrapolate: bool = False
    progress: Callable[[Iteration], None] | None = None

    def __post_init__(self) -> None:
        check_count("subproblems", self.subproblems, optional=True)
        check_count("max_subproblems", self.max_subproblems)
        if self.tolerance is not None and not self.tolerance > 0:
            raise OptionError("tolerance", f"expected a positive number of newtons, got {self.tolerance!r}")
        check_margin("friction_margin", self.friction_margin)
        weight = self.position_weight
        if isinstance(weight, bool) or not isinstance(weight, int | float) or not 0 <= weight < np.inf:
            raise OptionError("position_weight", f"expected a finite number >= 0 of N^2/m^2, got {weight!r}")
        if not isinstance(self.extrapolate, bool):
            raise OptionError("extrapolate", f"expected true or false, got {self.extrapolate!r}")


@dataclass(frozen=True)
class AqpProblem:
    """Problem (8) transcribed into arrays: one row per acceleration sample i = 0..K-1.

    Contact points are padded to ``n`` per row; ``valid`` marks the real ones.
    ``reach_*`` are the contacts' reach limits, ``limit_*`` the linear CoM
    limits a . x_i <= b of the free samples (``build``'s ``limits``).

    Attributes:
        scenario: The scenario it was built from.
        points: Contact points ``(K, n, 3)`` [m].
        normals: Their unit normals ``(K, n, 3)``.
        friction: Their friction coefficients ``(K, n)``, ``inf`` for none.
        valid: Which padded entries are real points ``(K, n)``.
        x0: Initial CoM position [m].
        v0: Initial CoM velocity [m/s].
        tail: The fixed last positions x_{K-m+1}..x_K [m], ``(m, 3)``: x_K = xf,
            and x_{K-1}, x_{K-2} when the final velocity and acceleration are required.
    """

    scenario: Scenario
    points: NDArray[np.float64]
    normals: NDArray[np.float64]
    friction: NDArray[np.float64]
    valid: NDArray[np.bool_]
    x0: NDArray[np.float64]
    v0: NDArray[np.float64]
    tail: NDArray[np.float64]
    reach_rows: NDArray[np.intp] = field(default_factory=lambda: np.zeros(0, dtype=np.intp))
    reach_centers: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))
    reach_radii: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    force_limits: NDArray[np.float64] | None = None
    grasp: NDArray[np.bool_] | None = None

    @property
    def bounded_rows(self) -> NDArray[np.bool_]:
        """Rows with a force limit or a grasp point, ``(K,)``: their alpha step is a bounded least squares."""
        if self.force_limits is None or self.grasp is None:
            return np.zeros(self.num_rows, dtype=bool)
        return np.asarray(np.any(self.valid & (np.isfinite(self.force_limits) | self.grasp), axis=1), dtype=bool)

    limit_samples: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    limit_normals: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))
    limit_bounds: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    limit_anchors: tuple[tuple[str, int] | None, ...] = ()  # the contact phase each limit row moves with
    torques: AqpTorques | None = None  # the joints' torque limits of each row (.torques)

    def with_limits(self, limits: ComLimits) -> AqpProblem:
        """This problem with ``limits`` on the free samples x_1..x_{K-m}.

        Raises:
            OptionError: when ``limits`` has not one constraint per sample.
        """
        limits.check_samples(self.num_rows + 1)
        samples, normals, bounds = limits.stacked(first=1, last=self.num_free)
        anchors = limits.stacked_anchors(first=1, last=self.num_free)
        torques = None
        if limits.torques is not None and limits.torques.any:
            sets = self.scenario.planner_contact_sets[: self.num_rows]
            torques = AqpTorques.of(limits.torques, sets, self.points.shape[1])
        return replace(
            self,
            limit_samples=samples,
            limit_normals=normals,
            limit_bounds=bounds,
            limit_anchors=anchors,
            torques=torques,
        )

    def within_limits(self, com: NDArray[np.float64]) -> bool:
        """Whether CoM positions ``com`` ``(K+1, 3)`` meet the linear CoM limits of the free samples."""
        if not len(self.limit_samples):
            return True
        rows = np.einsum("md,md->m", self.limit_normals, com[self.limit_samples])
        return bool(np.all(rows <= self.limit_bounds + LIMIT_SLACK))

    def within_acceleration(self, com: NDArray[np.float64]) -> bool:
        """Whether CoM positions ``com`` ``(K+1, 3)`` keep every |a_i| component within the scenario's a_max."""
        return self.within_bound(fast.peak_acceleration(np.ascontiguousarray(com), self.v0, self.dt))

    def within_bound(self, peak: float) -> bool:
        """Whether ``peak``, the largest |a_i| component of a plan, is within the scenario's a_max."""
        return bool(peak <= self.scenario.max_acceleration * (1 + 1e-9))

    @property
    def num_rows(self) -> int:
        """Number K of acceleration rows."""
        return int(self.points.shape[0])

    @property
    def xf(self) -> NDArray[np.float64]:
        """Final CoM position [m]."""
        return np.asarray(self.tail[-1])

    @property
    def num_free(self) -> int:
        """Number of free positions x_1..x_{K-m}."""
        return self.num_rows - len(self.tail)

    @property
    def dt(self) -> float:
        """Sampling period [s]."""
        return self.scenario.dt

    @property
    def mass(self) -> float:
        """Robot mass [kg]."""
        return self.scenario.mass

    @property
    def gravity(self) -> NDArray[np.float64]:
        """Gravity vector [m/s^2]."""
        return self.scenario.gravity

    def accelerations(self, com: NDArray[np.float64]) -> NDArray[np.float64]:
        """Accelerations a_0..a_{K-1} of CoM positions ``com`` (eqs. 6-7)."""
        dt = self.scenario.dt
        velocity = (com[1:] - com[:-1]) / dt  # v_1..v_K; the same operations as np.diff, without its overhead
        out = np.empty_like(velocity)
        out[0] = (velocity[0] - self.v0) / dt
        out[1:] = (velocity[1:] - velocity[:-1]) / dt
        return out

    @cached_property
    def fixed_accelerations(self) -> NDArray[np.float64]:
        """The part of a_0..a_{K-1} due to the fixed x_0, v_0 and tail, ``(K, 3)`` [m/s^2] (read-only)."""
        rows, dt = self.num_rows, self.dt
        fixed = np.zeros((rows, 3))
        fixed[0] = -self.x0 / dt**2 - self.v0 / dt
        fixed[1] += self.x0 / dt**2
        first = self.num_free + 1
        for q, position in enumerate(self.tail):
            sample = first + q
            fixed[sample - 1] += position / dt**2
            if sample < rows:
                fixed[sample] -= 2 * position / dt**2
            if sample + 1 < rows:
                fixed[sample + 1] += position / dt**2
        fixed.setflags(write=False)
        return fixed

    def residual_norms(self, com: NDArray[np.float64], alpha: NDArray[np.float64]) -> tuple[NDArray[np.float64], float]:
        """||eps_i|| of every row ``(K,)`` [N] and the largest |a_i| component [m/s^2]."""
        norms = np.empty(self.num_rows)
        at = np.ascontiguousarray(com)  # one compiled signature: a warm start's rows may come in Fortran order
        peak = fast.residual_norms(self.points, at, alpha, self.v0, self.dt, self.mass, self.gravity, norms)
        return norms, float(peak)

    def residuals(self, com: NDArray[np.float64], alpha: NDArray[np.float64]) -> NDArray[np.float64]:
        """eps_i of every row, ``(K, 3)`` [N]."""
        demand = self.mass * (self.gravity[None, :] - self.accelerations(com))
        generators = self.points - com[: self.num_rows, None, :]
        return np.asarray(demand - np.einsum("kn,knd->kd", alpha, generators))


def build(scenario: Scenario, limits: ComLimits | None = None) -> AqpProblem:
    """Transcribe ``scenario`` into an :class:`AqpProblem`, with linear CoM ``limits`` (e.g. a robot's
    kinematic limits; those of the fixed x_0 and x_K are left to the verdict) when given.

    Raises:
        ScenarioError: when the scenario has no final CoM position, or a final
            acceleration without a final velocity.
        OptionError: when ``limits`` has not one constraint per sample.
        ScenarioError: when the solve's estimated memory exceeds the budget (:func:`~baloco.model.sizes.check_memory`).
    """
    if scenario.final_position is None:
        raise ScenarioError(scenario.source, "com.final_position", "required by the aqp method (problem 8)")
    check_memory(scenario, MEMORY, NAME)
    tail = [scenario.final_position.copy()]
    dt = scenario.dt
    if scenario.final_velocity is not None:
        tail.insert(0, tail[0] - scenario.final_velocity * dt)
        if scenario.final_acceleration is not None:
            before = scenario.final_velocity - scenario.final_acceleration * dt  # v_{K-1}
            tail.insert(0, tail[0] - before * dt)
    elif scenario.final_acceleration is not None:
        raise ScenarioError(
            scenario.source, "com.final_acceleration", "with the aqp method, also give com.final_velocity"
        )
    if len(tail) > scenario.num_intervals:
        raise ScenarioError(
            scenario.source, "timing.duration", f"expected more than {len(tail)} intervals for the final conditions"
        )
    stacked = scenario.planner_stacked_contacts.head(scenario.num_intervals)
    reach_rows, reach_centers, reach_radii = reach_limits(scenario.contact_sets[: scenario.num_intervals], first=1)
    problem = AqpProblem(
        scenario=scenario,
        points=stacked.points,
        normals=stacked.normals,
        friction=stacked.friction,
        valid=stacked.valid,
        x0=scenario.initial_position.copy(),
        v0=scenario.initial_velocity.copy(),
        tail=np.array(tail),
        reach_rows=reach_rows,
        reach_centers=reach_centers,
        reach_radii=reach_radii,
        force_limits=stacked.force_limits if stacked.has_force_bounds else None,
        grasp=stacked.grasp if stacked.has_force_bounds else None,
    )
    return problem if limits is None else problem.with_limits(limits)


def usable(problem: AqpProblem, com: NDArray[np.float64], friction_margin: float) -> NDArray[np.bool_]:
    """Which points of each row have x_i strictly inside their (tightened) friction cone, ``(K, n)``."""
    mask = usable_mask(
        problem.points,
        problem.normals,
        problem.friction * (1.0 - friction_margin),
        com[: problem.num_rows],
        problem.grasp,
    )
    return np.asarray(problem.valid & mask, dtype=bool)

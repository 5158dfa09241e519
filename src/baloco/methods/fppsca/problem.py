"""Problem (13) of the paper transcribed for FPP-SCA: options, arrays and the point constraints.

min_j  J2 = sum_{i=1}^K Q1 |x_i - x_r(t_i)|^2 + sum_{i=0}^{K-1} Q2 |j_i|^2
s.t.   (x, v, a)_{i+1} = A (x, v, a)_i + B j_i        (exact triple integrator)
       (x, v, a)_0 = the scenario's initial state (a_0 a decision when the scenario leaves it free:
                     then |a_0|_inf <= a_max, a_0 = g in flight, and the facets at x_0, linear in a_0)
       |a_i|_inf <= a_max,  a_i = g at samples with no contact,
       x_i - c in the friction cone of every active point c, n . (x_i - c) >= d_min,
       (e_k + d_k x x_i) . (g - a_i) >= 0 for every facet k of the sample's cone (eq. 12),
       A_i x_i <= b_i (optional linear limits, e.g. a robot's kinematic limits).
"""

from __future__ import annotations

import copy
import math
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from ...exceptions import OptionError, ScenarioError, UnsupportedError
from ...model import ComLimits, ContactSet, Scenario
from ...model.geometry import convex_hull_ccw, cross
from ...model.sizes import MemoryModel, check_memory
from ...model.stacked import reach_limits
from ...trajectory import Iteration
from ...trajectory.integrator import integrate
from ..registry import check_count, check_margin
from .forces import only_held, without_grasps
from .memo import derived

NAME = "fppsca"
# Peak memory of a solve above the interpreter's (peak RSS, docs/formats.md "Sizes"), with margin.
MEMORY = MemoryModel(fixed=160 * 2**20, per_sample=80_000, per_point=5_000)
FacetConstruction = Literal["hull", "paper"]
GUESSES = ("reference", "tracking", "zero", "aqp")


@dataclass(frozen=True)
class FppscaOptions:
    """Options of the FPP-SCA method (keyword arguments of ``baloco.solve``).

    Attributes:
        subproblems: Solve exactly this many convex subproblems (no early
            stop); ``None`` stops on the convergence test.
        max_subproblems: Cap on subproblems when stopping on the convergence
            test (the paper: 5).
        facets: ``hull`` (general construction, any contacts) or ``paper``
            (4 corners / toe-heel points, one or two rectangular supports only).
        initial_guess: First iterate z0: ``reference`` (the reference
            positions at rest), ``tracking`` (the jerk minimising J2 with no
            constraint), ``zero`` (zero jerk, the paper's z0 = 0) or ``aqp`` (the
            Section 3 solution); a warm start's jerks ``(K, 3)`` [m/s^3] replace it
            (:class:`~baloco.methods.warm.WarmStart`).
        slack_tolerance: Slacks at or below this count as vanished (with
            ``scaling='facet'``: a violation of the facet by this fraction of |g|).
        objective_tolerance: Relative change of J2 counted as settled.
        min_normal_distance: Smallest distance of the CoM from each contact's
            surface along its normal [m].
        min_height: Smallest height of the CoM above each support whose normal
            is within 45 degrees of -g [m], where it exceeds
            ``min_normal_distance`` (a leg's shortest length; 0: none, the
            paper's problem). The receding-horizon controller sets it
            (:class:`~baloco.control.mpc.MpcOptions`).
        friction_margin: Relative tightening of the friction coefficients, so
            that the result lies strictly inside the cones the check uses.
        slack_weight: lambda; default the scenario's ``weights.slack``.
        scaling: ``facet`` divides each triple product by |w_k x w_l| |g| at
            the iterate, so that a slack is the violation as a fraction of |g|
            in every scenario; ``none`` keeps the paper's raw products [m^3/s^2].
        progress: Called after every subproblem with its record.
        screen: Leave the |a| <= a_max and normal-distance rows out of the
            subproblems while the iterate keeps a margin to them, and (on large
            subproblems, :mod:`.screen`) the interior-point method's facet and
            friction cones far inside at the iterate; check them on each
            solution and re-solve with them if one is violated: the same
            optimum (convexity), a smaller SOCP (docs/benchmarks.md).
        solver: The SOCP solver of the subproblems: ``ipm``, the banded
            interior-point method of :mod:`.ipm` (Clarabel when it fails), or
            ``clarabel``. Both solve the same subproblems to the same tolerances.

    A warm start (:class:`~baloco.methods.warm.WarmStart`) brings the rest: its
    ``previous_acceleration`` (for a scenario that leaves the initial
    acceleration free: J2 then includes the jerk across the period boundary,
    Q2 |(a_0 - previous) / dt|^2, and the first iterate starts from it; ignored
    when the scenario fixes a_0) and its ``dual_start`` (the interior-point
    method's first point takes the multipliers of the rows they name: a start
    only, the same subproblems and answers, to the solver's tolerance).
    """

    subproblems: int | None = None
    max_subproblems: int = 5
    facets: FacetConstruction = "hull"
    initial_guess: str = "reference"
    slack_tolerance: float = 1e-4
    objective_tolerance: float = 1e-3
    min_normal_distance: float = 0.1
    min_height: float = 0.0
    friction_margin: float = 1e-3
    slack_weight: float | None = None
    scaling: Literal["facet", "none"] = "facet"
    progress: Callable[[Iteration], None] | None = None
    screen: bool = True
    solver: Literal["ipm", "clarabel"] = "ipm"

    def __post_init__(self) -> None:
        check_count("subproblems", self.subproblems, optional=True)
        check_count("max_subproblems", self.max_subproblems)
        if self.facets not in ("hull", "paper"):
            raise OptionError("facets", f"expected 'hull' or 'paper', got {self.facets!r}")
        if not isinstance(self.initial_guess, str) or self.initial_guess not in GUESSES:
            raise OptionError(
                "initial_guess", f"expected one of {', '.join(GUESSES)} (a jerk array is a warm start's initial_guess)"
            )
        for name in ("slack_tolerance", "objective_tolerance"):
            if not getattr(self, name) > 0:
                raise OptionError(name, f"expected a positive number, got {getattr(self, name)!r}")
        if not self.min_height >= 0:
            raise OptionError("min_height", f"expected metres >= 0, got {self.min_height!r}")
        if not self.min_normal_distance >= 0:
            raise OptionError("min_normal_distance", f"expected metres >= 0, got {self.min_normal_distance!r}")
        check_margin("friction_margin", self.friction_margin)
        if self.solver not in ("ipm", "clarabel"):
            raise OptionError("solver", f"expected 'ipm' or 'clarabel', got {self.solver!r}")
        if self.scaling not in ("facet", "none"):
            raise OptionError("scaling", f"expected 'facet' or 'none', got {self.scaling!r}")
        if self.slack_weight is not None and not self.slack_weight > 0:
            raise OptionError("slack_weight", f"expected a positive number, got {self.slack_weight!r}")


@dataclass(frozen=True)
class FppscaProblem:
    """Problem (13) of a scenario transcribed into arrays, built once.

    Attributes:
        scenario: The scenario.
        initial_state: Rows x0, v0, a0 ``(3, 3)``; with ``free_start``, a0 is the
            current iterate's (the SOCP then has a_0 as columns).
        reference: Reference CoM x_r(t_i) at every sample ``(K+1, 3)`` [m].
        flight: Samples with no active contact ``(K+1,)``.
        tracking: Q1.
        jerk: Q2.
        slack: lambda (the scenario's ``weights.slack``; the option ``slack_weight`` overrides it).
        points: The point constraints of samples 1..K, implied ones left out.
        free_start: The scenario leaves a_0 free (``initial_acceleration`` is ``None``).
        previous_acceleration: With a free start, the previous period's final
            command: J2 then counts the jerk from it to a_0 (``None``: no such term).
        limits: Linear limits A_i x_i <= b_i on the CoM of every sample (one per sample t_0..t_K; that of
            the fixed x_0 is left to the verdict), e.g. a robot's kinematic limits; hard constraints.
    """

    scenario: Scenario
    initial_state: NDArray[np.float64]
    reference: NDArray[np.float64]
    flight: NDArray[np.bool_]
    tracking: float
    jerk: float
    slack: float
    points: PointConstraints
    free_start: bool = False
    previous_acceleration: NDArray[np.float64] | None = None
    limits: ComLimits | None = None

    def with_start_acceleration(self, acceleration: NDArray[np.float64]) -> FppscaProblem:
        """The same problem with a0 of ``initial_state`` replaced (the free start's current iterate)."""
        initial = self.initial_state.copy()
        initial[2] = acceleration
        changed = copy.copy(self)  # dataclasses.replace's field-by-field __init__ costs more, every subproblem
        object.__setattr__(changed, "initial_state", initial)
        return changed

    @property
    def num_intervals(self) -> int:
        """K."""
        return self.scenario.num_intervals

    @property
    def gravity(self) -> NDArray[np.float64]:
        """g [m/s^2]."""
        return self.scenario.gravity

    def objective(self, com: NDArray[np.float64], jerk: NDArray[np.float64]) -> float:
        """J2 of positions ``(K+1, 3)`` and jerks ``(K, 3)``."""
        error = com[1:] - self.reference[1:]
        value = self.tracking * (error * error).sum() + self.jerk * (jerk * jerk).sum()  # np.sum's reduction
        if self.free_start and self.previous_acceleration is not None:
            boundary = (self.initial_state[2] - self.previous_acceleration) / self.scenario.dt
            value += self.jerk * (boundary * boundary).sum()
        return float(value)

    def states(self, jerk: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Exact x, v, a ``(K+1, 3)`` from the initial state and ``jerk``."""
        return integrate(self.initial_state, jerk, self.scenario.dt)


def reference_positions(scenario: Scenario) -> NDArray[np.float64]:
    """x_r(t_i) at every sample: the scenario's reference, else the line from x0 to xf.

    Raises:
        ScenarioError: when the scenario has neither a reference nor a final position.
    """
    positions = scenario.target(scenario.times)
    if positions is None:
        raise ScenarioError(
            scenario.source, "reference", "method fppsca needs a reference (or com.final_position for a straight line)"
        )
    return positions


def build(scenario: Scenario, limits: ComLimits | None = None) -> FppscaProblem:
    """Transcribe ``scenario`` (and linear CoM ``limits``, when given) into an :class:`FppscaProblem`; without
    ``limits``, once per scenario object (:mod:`.memo`: every solve of it shares the problem, which none changes).

    Raises:
        ScenarioError: as :func:`transcribed`.
        UnsupportedError: as :func:`transcribed`.
    """
    if limits is not None:
        return transcribed(scenario, limits)
    return derived(scenario, "problem", lambda: transcribed(scenario))


def transcribed(scenario: Scenario, limits: ComLimits | None = None) -> FppscaProblem:
    """Transcribe ``scenario`` (and linear CoM ``limits``, when given) into an :class:`FppscaProblem`.

    Raises:
        ScenarioError: without a reference or final position, or when a flight
            sample needs a = g beyond ``com.max_acceleration``, or when the solve's estimated memory exceeds
            the budget (:func:`~baloco.model.sizes.check_memory`).
        UnsupportedError: for contact regions, or a sample whose every contact has ``max_force``
            (:func:`.forces.only_held`).
    """
    if scenario.has_regions:
        names = ", ".join(sorted({free.contact for free in scenario.free_phases}))
        raise UnsupportedError(
            "fppsca",
            "contact regions",
            f"the phases of {names} give regions, and fppsca's facets and cones are built from fixed contact points: "
            "moving the points would break the guarantee that its feasible set is inside the balanced one "
            "(docs/fppsca.md). Plan with aqp, which chooses the positions, or fix them first "
            "(Scenario.with_positions)",
        )
    refused = only_held(scenario)
    if refused is not None:
        raise refused
    check_memory(scenario, MEMORY, NAME)
    reference = reference_positions(scenario)
    flight = np.array([s.is_flight for s in scenario.contact_sets], dtype=bool)
    free_start = scenario.initial_acceleration is None
    if (flight[1:].any() or (free_start and flight[0])) and float(
        np.abs(scenario.gravity).max()
    ) > scenario.max_acceleration:
        raise ScenarioError(
            scenario.source,
            "com.max_acceleration",
            f"expected at least |g| component {np.abs(scenario.gravity).max():g} m/s^2: the scenario has flight "
            "samples, where a = g",
        )
    if scenario.initial_acceleration is not None:
        start = scenario.initial_acceleration
    else:
        start = scenario.gravity if flight[0] else np.zeros(3)
    initial = np.stack([scenario.initial_position, scenario.initial_velocity, start])
    return FppscaProblem(
        scenario=scenario,
        initial_state=initial,
        reference=reference,
        flight=flight,
        tracking=scenario.weights.tracking,
        jerk=scenario.weights.jerk,
        slack=scenario.weights.slack,
        points=point_constraints(scenario.planner_contact_sets),
        free_start=free_start,
        limits=limits,
    )


COPLANAR_TOLERANCE = 1e-12  # [m] spread along the normal below which points count as coplanar
HULL_TOLERANCE = 1e-12  # [m^2] a point this close inside the hull of the others is implied by them


@dataclass(frozen=True)
class _PointRows:
    """The point constraints of one contact set that are not implied by the others.

    ``distance``: one row n . x >= offset + d_min per distinct normal (the
    largest n . c over the points with that normal; the rest are implied).
    ``friction``: the points whose friction cone is kept, with their normals
    and coefficients.
    """

    distance_normals: NDArray[np.float64]
    distance_offsets: NDArray[np.float64]
    friction: NDArray[np.int64]
    cone_points: NDArray[np.float64]
    cone_normals: NDArray[np.float64]
    cone_friction: NDArray[np.float64]


def point_rows(contacts: ContactSet) -> _PointRows:
    """Normal-distance rows and friction cones of ``contacts`` with the implied ones left out.

    Points with the same normal n and coefficient mu share one cone K, and
    x - c in K for every c of a set S is the same as conv(S) in x - K (a convex
    set), so only the vertices of conv(S) need a cone: a point of S inside the
    hull of the others (the inner corners of two feet on flat ground) is
    implied. With the same normal, n . (x - c) >= d_min binds only at the
    largest n . c. Both reductions keep exactly the same feasible set.
    """
    points, normals, friction = contacts.points, contacts.normals, contacts.friction
    groups: dict[tuple[float, ...], list[int]] = {}
    for index, normal in enumerate(normals):
        groups.setdefault(tuple(normal.tolist()), []).append(index)
    distance_normals, distance_offsets, kept = [], [], []
    for key, members in groups.items():
        normal = np.array(key)
        heights = points[members] @ normal
        distance_normals.append(normal)
        distance_offsets.append(float(heights.max()))
        by_mu: dict[float, list[int]] = {}
        for index in members:
            if math.isfinite(friction[index]):
                by_mu.setdefault(float(friction[index]), []).append(index)
        for same in by_mu.values():
            kept.extend(_hull_vertices(points, normal, same))
    cones = np.array(sorted(kept), dtype=np.int64)
    return _PointRows(
        np.array(distance_normals).reshape(-1, 3),
        np.array(distance_offsets),
        cones,
        points[cones],
        normals[cones],
        friction[cones],
    )


def _hull_vertices(points: NDArray[np.float64], normal: NDArray[np.float64], members: list[int]) -> list[int]:
    """The members that are not inside the convex hull of the others (all of them unless coplanar)."""
    own = points[members]
    heights = own @ normal
    if len(members) < 3 or float(heights.max() - heights.min()) > COPLANAR_TOLERANCE:
        return members
    helper = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = helper - (helper @ normal) * normal
    t1 /= np.linalg.norm(t1)
    plane = np.stack([own @ t1, own @ cross(normal, t1)], axis=1)
    hull = convex_hull_ccw(plane)
    if len(hull) < 3:
        return members
    corners = plane[hull]
    edges = corners[[*range(1, len(hull)), 0]] - corners
    offsets = plane[:, None, :] - corners[None, :, :]  # (members, hull, 2)
    turns = edges[None, :, 0] * offsets[..., 1] - edges[None, :, 1] * offsets[..., 0]
    inside = np.asarray(np.all(turns >= -HULL_TOLERANCE, axis=1), dtype=bool)
    inside[hull] = False
    return [index for index, implied in zip(members, inside, strict=True) if not implied]


@dataclass(frozen=True)
class PointConstraints:
    """The point constraints of samples 1..K, as stacked rows.

    Attributes:
        distance_samples: Sample of each normal-distance row n . x_i >= offset + d_min.
        distance_normals: Its normal ``(m, 3)``.
        distance_offsets: Its offset [m].
        cone_samples: Sample of each friction cone.
        cone_points: Its contact point ``(m, 3)`` [m].
        cone_normals: Its normal ``(m, 3)``.
        cone_friction: Its friction coefficient.
        reach_samples: Sample of each reach limit ||x_i - p|| <= r.
        reach_centers: p ``(m, 3)`` [m].
        reach_radii: r [m].
    """

    distance_samples: NDArray[np.int64]
    distance_normals: NDArray[np.float64]
    distance_offsets: NDArray[np.float64]
    cone_samples: NDArray[np.int64]
    cone_points: NDArray[np.float64]
    cone_normals: NDArray[np.float64]
    cone_friction: NDArray[np.float64]
    reach_samples: NDArray[np.int64]
    reach_centers: NDArray[np.float64]
    reach_radii: NDArray[np.float64]


SHARED_ROWS: OrderedDict[bytes, _PointRows] = OrderedDict()
""":func:`point_rows` by the contact set's points, normals, friction and grasps: the same for every scenario
that meets the same contacts (a controller's windows), so kept across builds."""
SHARED_ROWS_SIZE = 512


def shared_point_rows(contacts: ContactSet) -> _PointRows:
    """:func:`point_rows` of ``contacts`` without its grasps, computed once per set of the same numbers."""
    key = b"".join(
        np.ascontiguousarray(a).tobytes()
        for a in (contacts.points, contacts.normals, contacts.friction, contacts.grasp)
    )
    found = SHARED_ROWS.get(key)
    if found is None:
        found = SHARED_ROWS[key] = point_rows(without_grasps(contacts))
        while len(SHARED_ROWS) > SHARED_ROWS_SIZE:
            SHARED_ROWS.popitem(last=False)
    else:
        SHARED_ROWS.move_to_end(key)
    return found


def point_constraints(sets: tuple[ContactSet, ...]) -> PointConstraints:
    """Point constraints of samples 1..K of ``sets`` (one contact set per sample), implied ones left out."""
    reach = reach_limits(sets, first=1)
    reduced: dict[int, _PointRows] = {}
    samples: list[int] = []
    rows: list[_PointRows] = []
    for i, contacts in enumerate(sets):
        if i == 0 or contacts.is_flight:
            continue
        found = reduced.get(id(contacts))
        if found is None:
            found = reduced[id(contacts)] = shared_point_rows(contacts)
        samples.append(i)
        rows.append(found)
    if not rows:
        empty, none, no_samples = np.zeros((0, 3)), np.zeros(0), np.zeros(0, dtype=np.int64)
        return PointConstraints(no_samples, empty, none, no_samples, empty, empty, none, *reach)
    index = np.array(samples, dtype=np.int64)
    return PointConstraints(
        np.repeat(index, [len(r.distance_offsets) for r in rows]),
        np.concatenate([r.distance_normals for r in rows]),
        np.concatenate([r.distance_offsets for r in rows]),
        np.repeat(index, [len(r.friction) for r in rows]),
        np.concatenate([r.cone_points for r in rows]),
        np.concatenate([r.cone_normals for r in rows]),
        np.concatenate([r.cone_friction for r in rows]),
        *reach,
    )

"""aqp with contact regions: the region phases' positions as decisions of the CoM step.

With alpha fixed, eps_i = M (g - a_i) - sum_j alpha_ij (c_ij - x_i) is linear in the CoM positions and in
the positions of the region phases jointly: a region phase's points move rigidly with its position
(yaw fixed), c_ij = c0_ij + B_r^T w_r, with w_r in R^2 the position's plane coordinates (p = origin +
B_r^T w_r, :class:`~baloco.model.regions.Foothold`). The CoM step becomes one SOCP in (x, w): the inset
polygons A_r w_r <= b_r are linear rows, and every cone, reach ball and force ball depends on
x_i - c_ij, which is linear in (x, w). So does a robot's kinematic limit row anchored to a region phase
(:class:`~baloco.model.ComConstraint`): a . (x_i - p_r) <= b_rel moves with the foothold. The alpha step
is unchanged, on the current positions.

Once a window is balanced J1 is indifferent to where the foot goes; the CoM step therefore minimises
J1 + rho sum_r |p_r - p_ref_r|^2, with p_ref each phase's preferred position (the inset centre, or the
``preferred_positions`` option, e.g. a controller's previous choice) and rho small (``position_weight``),
so that the cost picks among the balanced positions and barely moves a position that balance needs.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ...model.positions import ContactPositions, FreePhase
from ..rows import ConeRows
from .problem import AqpProblem


@dataclass(frozen=True)
class RegionTerms:
    """Which points and limits of an :class:`AqpProblem` move with which region phase.

    Attributes:
        phases: The region phases r = 0..R-1.
        bases: Each one's in-plane axes B_r ``(R, 2, 3)``.
        owner: The region phase of each padded point ``(K, n)``, -1 for a fixed point.
        reach_owner: The region phase of each reach limit (``reach_rows`` order), -1 for none.
        points: The contact points with every region phase at ``w = 0`` (its origin) ``(K, n, 3)`` [m].
        reach_centers: The reach centres likewise ``(m, 3)`` [m].
        limit_owner: The region phase each linear CoM limit row is anchored to (``limit_*`` order), -1 for none.
        limit_bounds: Those rows' bounds with every region phase at its origin ``(l,)`` [m].
        torque_owner: The region phase of each stacked torque row (:class:`~.torques.AqpTorques`), -1 for none;
            ``torque_points`` their joints' points with every region phase at its origin ``(R, 3)`` [m].
        preferred: Each phase's preferred position p_ref as plane coordinates ``(R, 2)`` (default the inset
            centre): the position cost is ``weight`` sum_r |w_r - preferred_r|^2 = sum_r |p_r - p_ref_r|^2 times
            ``weight`` (the axes B_r are orthonormal, p_ref projected on the plane).
        weight: rho of the position cost [N^2/m^2].
    """

    phases: tuple[FreePhase, ...]
    bases: NDArray[np.float64]
    owner: NDArray[np.intp]
    reach_owner: NDArray[np.intp]
    points: NDArray[np.float64]
    reach_centers: NDArray[np.float64]
    limit_owner: NDArray[np.intp] = field(default_factory=lambda: np.zeros(0, dtype=np.intp))
    limit_bounds: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    torque_owner: NDArray[np.intp] = field(default_factory=lambda: np.zeros(0, dtype=np.intp))
    torque_points: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))
    preferred: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 2)))
    weight: float = 0.0

    @property
    def num_phases(self) -> int:
        """R."""
        return len(self.phases)

    def centres(self) -> NDArray[np.float64]:
        """Plane coordinates of each phase's default position, the inset centre ``(R, 2)``."""
        return np.array([f.foothold.coordinates(f.foothold.centre) for f in self.phases]).reshape(-1, 2)

    def start(self) -> NDArray[np.float64]:
        """Plane coordinates to start from ``(R, 2)``: each phase's preferred position where it lies in the
        inset polygon, else the inset centre."""
        out = self.centres()
        for r, (free, preferred) in enumerate(zip(self.phases, self.preferred, strict=True)):
            if float(np.max(free.foothold.A @ preferred - free.foothold.b)) <= 0:
                out[r] = preferred
        return out

    def cost(self, w: NDArray[np.float64]) -> float:
        """The position cost rho sum_r |w_r - preferred_r|^2 at plane coordinates ``w`` [N^2]."""
        return self.weight * float(np.sum((w - self.preferred) ** 2))

    def preferring(self, weight: float, preferred: Mapping[tuple[str, int], NDArray[np.float64]] | None) -> RegionTerms:
        """These terms with the cost weight ``weight`` and the preferred positions [m] ``preferred``
        (``{(contact, listed phase index): position}``; a phase not in it prefers its inset centre)."""
        wanted = self.centres()
        for r, free in enumerate(self.phases):
            given = (preferred or {}).get((free.contact, free.listed))
            if given is not None:
                wanted[r] = free.foothold.coordinates(np.asarray(given, dtype=float))
        return replace(self, preferred=wanted, weight=weight)

    def shifts(self, owner: NDArray[np.intp], w: NDArray[np.float64]) -> NDArray[np.float64]:
        """The displacement B_r^T w_r of each entry of ``owner`` (zero where -1), ``(..., 3)``."""
        moved = np.einsum("rk,rkd->rd", w, self.bases) if self.num_phases else np.zeros((0, 3))
        out = np.zeros((*owner.shape, 3))
        inside = owner >= 0
        out[inside] = moved[owner[inside]]
        return out

    def positions(self, problem: AqpProblem, w: NDArray[np.float64]) -> ContactPositions:
        """The position of every phase of the region contacts at plane coordinates ``w``."""
        table = {name: rows.copy() for name, rows in problem.scenario.positions.table.items()}
        for free, coordinates in zip(self.phases, w, strict=True):
            table[free.contact][free.listed] = free.foothold.position(coordinates)
        return ContactPositions(table)


def region_terms(problem: AqpProblem) -> RegionTerms | None:
    """The region terms of ``problem`` (built on its scenario's default positions), ``None`` without regions."""
    scenario = problem.scenario
    if not scenario.has_regions:
        return None
    phases = scenario.free_phases
    rows = problem.num_rows
    owner = np.full(problem.valid.shape, -1, dtype=np.intp)
    for r, free in enumerate(phases):
        contact = scenario.contacts[free.contact_index]
        phase = contact.phases[free.phase_index]
        for i in range(rows):
            if phase.is_active(float(scenario.times[i])):
                sets = scenario.contact_sets[i]
                names = [s.name for s in sets.supports]
                owner[i, : sets.size][sets.support_index == names.index(free.contact)] = r
    bases = np.array([f.foothold.basis for f in phases])
    reach_owner = np.full(len(problem.reach_rows), -1, dtype=np.intp)
    m = 0
    for i in range(1, rows):
        for s, support in enumerate(scenario.contact_sets[i].supports):
            if support.reach is None:
                continue
            points = np.flatnonzero(scenario.contact_sets[i].support_index == s)
            reach_owner[m] = owner[i, points[0]]
            m += 1
    terms = RegionTerms(phases, bases, owner, reach_owner, problem.points, problem.reach_centers)
    start = terms.centres()
    valid = problem.valid[..., None]
    limit_owner = anchored_limits(problem, phases)
    torques = problem.torques
    torque_owner = np.zeros(0, dtype=np.intp) if torques is None else torques.owners(owner)
    return replace(
        terms,
        torque_owner=torque_owner,
        torque_points=np.zeros((0, 3)) if torques is None else torques.points - terms.shifts(torque_owner, start),
        points=np.where(valid, problem.points - terms.shifts(owner, start), problem.points),
        reach_centers=problem.reach_centers - terms.shifts(reach_owner, start),
        limit_owner=limit_owner,
        limit_bounds=problem.limit_bounds - limit_shifts(problem, terms, limit_owner, start),
        preferred=start,
    )


def anchored_limits(problem: AqpProblem, phases: tuple[FreePhase, ...]) -> NDArray[np.intp]:
    """The region phase each linear CoM limit row of ``problem`` is anchored to, -1 for none ``(l,)``."""
    index = {(free.contact, free.listed): r for r, free in enumerate(phases)}
    anchors = problem.limit_anchors or (None,) * len(problem.limit_bounds)
    return np.array([-1 if a is None else index.get(a, -1) for a in anchors], dtype=np.intp)


def limit_shifts(
    problem: AqpProblem, terms: RegionTerms, limit_owner: NDArray[np.intp], w: NDArray[np.float64]
) -> NDArray[np.float64]:
    """a . B_r^T w_r for each linear CoM limit row a anchored to region phase r (zero for the others), ``(l,)``."""
    return np.asarray(np.einsum("md,md->m", problem.limit_normals, terms.shifts(limit_owner, w)))


def moved(problem: AqpProblem, terms: RegionTerms, w: NDArray[np.float64]) -> AqpProblem:
    """``problem`` with every region phase at plane coordinates ``w`` ``(R, 2)``: its points, reach centres
    and the bounds of the CoM limit rows anchored to a region phase."""
    points = np.where(problem.valid[..., None], terms.points + terms.shifts(terms.owner, w), problem.points)
    return replace(
        problem,
        points=points,
        reach_centers=terms.reach_centers + terms.shifts(terms.reach_owner, w),
        limit_bounds=terms.limit_bounds + limit_shifts(problem, terms, terms.limit_owner, w),
        torques=None
        if problem.torques is None
        else problem.torques.at(terms.torque_points + terms.shifts(terms.torque_owner, w)),
    )


def position_columns(
    family: ConeRows, owners: NDArray[np.intp], terms: RegionTerms, first: int, total: int
) -> sp.csc_matrix:
    """The columns of the position steps dw in the rows of ``family`` whose block m moves with region phase
    ``owners[m]``: a block s = G (x_i - c) + h has A = G B_r^T there (A = -G on x_i)."""
    m, r, _ = family.coefficients.shape
    moving = np.flatnonzero(owners >= 0)
    blocks = np.einsum("mrd,mkd->mrk", family.coefficients[moving], terms.bases[owners[moving]])  # (q, r, 2)
    rows = np.broadcast_to((moving[:, None, None] * r + np.arange(r)[None, :, None]), blocks.shape)
    cols = np.broadcast_to(first + 2 * owners[moving][:, None, None] + np.arange(2)[None, None, :], blocks.shape)
    return sp.csc_matrix((blocks.ravel(), (rows.ravel(), cols.ravel())), shape=(m * r, total))


def polygon_rows(
    terms: RegionTerms, w: NDArray[np.float64], buffer: float, first: int, total: int
) -> tuple[sp.csc_matrix, NDArray[np.float64]]:
    """The inset polygons A_r (w_r + dw_r) <= b_r - buffer as rows A z <= rhs on the position steps dw."""
    blocks, bounds = [], []
    for r, free in enumerate(terms.phases):
        hold = free.foothold
        columns = np.zeros((len(hold.b), total))
        columns[:, first + 2 * r : first + 2 * r + 2] = hold.A
        blocks.append(columns)
        bounds.append(hold.b - buffer - hold.A @ w[r])
    return sp.csc_matrix(np.vstack(blocks)), np.concatenate(bounds)

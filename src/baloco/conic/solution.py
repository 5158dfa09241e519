"""How :func:`~.solve.solve_socp` starts, and what it returns."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from enum import Enum
from functools import cached_property
from typing import Any, Literal

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from . import ipm, kkt
from .problem import SocpProblem
from .screen import Screen

Backend = Literal["ipm", "clarabel"]
"""``ipm``: the banded interior-point method (:mod:`.ipm`), Clarabel where it fails; ``clarabel``: Clarabel."""


class SolveStatus(Enum):
    """How well a solution meets the termination test (Clarabel's, on the unscaled problem)."""

    SOLVED = "solved"
    ALMOST_SOLVED = "almost solved"  # to the reduced tolerances (Clarabel's AlmostSolved)


@dataclass(frozen=True)
class SocpSettings:
    """How :func:`~.solve.solve_socp` solves.

    Attributes:
        backend: The solver (:data:`Backend`).
        screen: Whether the interior-point method may leave out the cones far inside (the problem's
            :class:`~.problem.ScreenRule`, large problems only: :mod:`.screen`).
        method: The caller, named in :class:`~baloco.exceptions.SolverError`.
        what: The problem, named in the error's reason.
        tolerance: The interior-point method's termination tolerance (Clarabel's test; Clarabel's backend keeps
            its defaults): looser for a problem whose solution only leads to the next one.
    """

    backend: Backend = "ipm"
    screen: bool = True
    method: str = "conic"
    what: str = "SOCP"
    tolerance: float = ipm.TOLERANCE


@dataclass
class Workspace:
    """What a solve leaves for the next solve of a problem of the same sparsity: Clarabel's solver (the
    ``clarabel`` backend), the KKT structure, the interior-point method's data on the cones kept, its last
    point (``None`` after a failure) and the screen of the cones left out.
    Handed on from solution to solution, not copied."""

    clarabel: Any = None
    structure: kkt.KktStructure | None = None  # on every cone
    data: ipm.ConicData | None = None
    point: ipm.Point | None = None
    screen: Screen | None = None
    resumable: Resumable | None = None  # the last interior-point solve's, released by the next solve


@dataclass
class Resumable:
    """What an interior-point solve leaves to continue it (:func:`~.solve.resume_socp`): the numbers it solved as
    :mod:`.ipm` prepared them (its own copies: the problem's arrays may change in place since), its point and
    the cones it kept, until the next solve of its workspace releases them (``prepared`` then ``None``: they are
    large on a long horizon).

    Attributes:
        prepared: The numbers of the cones kept, ready for the compiled loop.
        point: The solve's point.
        screen: The cones it kept.
        source: The problem solved: its sparsity, P (which the KKT structure holds), cones, stages and screen rule.
        linear: Its q as solved.
    """

    prepared: ipm.Prepared | None
    point: ipm.Point
    screen: Screen
    source: SocpProblem
    linear: NDArray[np.float64]

    def problem(self) -> SocpProblem:
        """The problem as it was solved (``source`` with q, A's values and b as they were); not once released."""
        assert self.prepared is not None
        a = self.source.constraints
        constraints = sp.csc_matrix((self.prepared.values[:-1], a.indices, a.indptr), shape=a.shape)
        return replace(self.source, linear=self.linear, constraints=constraints, rhs=self.prepared.rhs)


@dataclass(frozen=True)
class Attempt:
    """One solve behind a solution: the backend, its iterations, the second-order cones it left out and whether
    it failed (its iterations then unknown, 0)."""

    backend: Backend
    iterations: int
    left_out: int = 0
    failed: bool = False


@dataclass(frozen=True)
class Solution:
    """An optimum of a :class:`~.problem.SocpProblem`.

    Attributes:
        status: How well it meets the termination test.
        x: The primal solution, every column.
        objective: x'Px/2 + q'x.
        iterations: Interior-point iterations: the interior-point method's over its attempts, or Clarabel's
            (its first attempt's with the ``clarabel`` backend).
        backend: The backend whose answer this is.
        history: Every attempt, in order (a failed one included).
        workspace: What the next solve of the same sparsity starts from (:attr:`Start.previous`).
        compute_duals: Computes :attr:`duals` (when first read: naming them costs a pass over the rows).
        resumable: What continues its solve (:func:`~.solve.resume_socp`); ``None`` for Clarabel's.
    """

    status: SolveStatus
    x: NDArray[np.float64]
    objective: float
    iterations: int
    backend: Backend
    history: tuple[Attempt, ...]
    workspace: Workspace = field(repr=False, compare=False)
    compute_duals: Callable[[], NDArray[np.float64]] = field(repr=False, compare=False)
    resumable: Resumable | None = field(default=None, repr=False, compare=False)

    @cached_property
    def duals(self) -> NDArray[np.float64]:
        """The multipliers (y, z), one per row of A in its order (0 on rows a screen left out), computed when
        first read."""
        return self.compute_duals()


@dataclass(frozen=True)
class Start:
    """Where a solve starts.

    Attributes:
        x: A primal guess of every column: the interior-point method's first point when there is no
            ``previous`` point, and the columns at which cones are chosen to be left out.
        duals: Multipliers, one per row of A (used with a primal guess, where ``known``).
        known: Which of ``duals`` are known.
        previous: The solution of a previous problem of the same sparsity (a warm start, its structure reused).
        near: Whether ``x`` is near this problem's solution (the columns of a related problem's solution): the
            cones are chosen as from another sparsity's solution and the first point is centred closer
            (:data:`~.ipm.NEAR_MU`).
    """

    x: NDArray[np.float64] | None = None
    duals: NDArray[np.float64] | None = None
    known: NDArray[np.bool_] | None = None
    previous: Solution | None = None
    near: bool = False

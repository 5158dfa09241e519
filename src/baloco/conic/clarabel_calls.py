"""Calling Clarabel: its cones, its settings, one solve and its status test.

Clarabel solves min z'Pz/2 + q'z subject to s = b - A z in a product of cones (listed in the rows' order);
it is :func:`~.solve.solve_socp`'s ``clarabel`` backend and the interior-point method's fallback, and solves
directly the conic programs whose cones come in any order (:func:`solve_clarabel`).
"""

from __future__ import annotations

from typing import Any

import clarabel
import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ..exceptions import SolverError
from .problem import ConeDims

SOLVED = ("Solved", "AlmostSolved")


def nonnegative(rows: int) -> list[Any]:
    """``rows`` non-negative rows as Clarabel's cones (none for no rows)."""
    return [clarabel.NonnegativeConeT(rows)] if rows else []


def zero(rows: int) -> list[Any]:
    """``rows`` equality rows as Clarabel's cones (none for no rows)."""
    return [clarabel.ZeroConeT(rows)] if rows else []


def second_order(dims: tuple[int, ...]) -> list[Any]:
    """Second-order cones of dimensions ``dims`` as Clarabel's cones."""
    return [clarabel.SecondOrderConeT(d) for d in dims]


def clarabel_cones(dims: ConeDims) -> list[Any]:
    """The cones of ``dims`` as Clarabel's, in order."""
    return zero(dims.zero) + nonnegative(dims.nonneg) + second_order(dims.soc)


def clarabel_settings(*, updatable: bool = False, fast: bool = False) -> Any:
    """Clarabel's settings, quiet.

    Args:
        updatable: Presolve off, so that the solver's data may be updated in place.
        fast: Skip iterative refinement of the KKT solves and equilibration
            (the termination tolerances stay Clarabel's defaults).
    """
    chosen = clarabel.DefaultSettings()
    chosen.verbose = False
    if updatable:
        chosen.presolve_enable = False
    if fast:
        chosen.iterative_refinement_enable = False
        chosen.equilibrate_enable = False
    return chosen


def solved(solution: Any) -> bool:
    """Whether Clarabel's ``solution`` counts as solved."""
    return str(solution.status) in SOLVED


def solution_of(solution: Any, method: str, what: str) -> NDArray[np.float64]:
    """The primal solution x of a solved Clarabel ``solution``.

    Raises:
        SolverError: when Clarabel did not solve it, with its status (naming ``method``, the caller, and
            ``what``).
    """
    if not solved(solution):
        raise SolverError(method, f"{what}: clarabel status {solution.status} after {solution.iterations} iterations")
    return np.asarray(solution.x, dtype=float)


def solve_clarabel(
    hessian: sp.csc_matrix,
    linear: NDArray[np.float64],
    constraints: sp.csc_matrix,
    rhs: NDArray[np.float64],
    cones: list[Any],
    method: str,
    what: str,
) -> NDArray[np.float64]:
    """Solve one conic program with Clarabel's default settings (``hessian``: upper triangle of P) and return x.

    Raises:
        SolverError: when Clarabel does not solve it.
    """
    solver = clarabel.DefaultSolver(hessian, linear, constraints, rhs, cones, clarabel_settings())
    return solution_of(solver.solve(), method, what)

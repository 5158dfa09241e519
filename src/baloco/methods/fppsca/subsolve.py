"""A subproblem's SOCP handed to :mod:`baloco.conic`: its stages (the samples), the columns it may eliminate
(the facet slacks), the rule by which a large subproblem leaves out the cones far inside, its start, and its
multipliers named by rows (:mod:`.rows`).

The screen of the interior-point method: a facet cone whose restricted constraint (eq. 15) holds with more
than :data:`FACET_MARGIN` |g| to spare at the iterate, and a friction cone whose CoM is more than
:data:`FRICTION_MARGIN` inside it, are left out with the facet's slack column; so is a facet slot no facet
fills (its cone only says s_k >= 0). A facet cone ((t + 1) / 2, w, (t - 1) / 2) is the quadratic constraint
|w|^2 <= t, whose spare t - |w|^2 (times the facet's units) is its margin; a friction cone's is s_0 - |s_1|
[m]; the other cones (reach) are never left out (docs/fppsca.md). At the first guess (no solution yet) only
friction cones are left out: the CoM moves little against their margin between the first guess and the
solution, while a facet's margin at the reference at rest says little about the planned accelerations (leaving
facets out there too was violated and solved again on the long walk).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ...conic import (
    Margin,
    ScreenRule,
    SocpProblem,
    SocpSettings,
    Solution,
    Start,
    may_leave_out,
    resume_socp,
    solve_socp,
)
from ...exceptions import SolverError
from ...trajectory import RowMultipliers
from .problem import NAME
from .rows import ROW_FAMILIES, matched
from .socp import Subproblem

FACET_MARGIN = 0.2  # [fraction of |g|] a facet cone further inside at the iterate is left out
FRICTION_MARGIN = 0.05  # [m] a friction cone whose CoM is further inside at the iterate is left out

_FACETS = ROW_FAMILIES.index("facets")
_FRICTION = ROW_FAMILIES.index("friction")


def guess(sub: Subproblem, com: NDArray[np.float64], acc: NDArray[np.float64]) -> NDArray[np.float64]:
    """The columns of an iterate: its positions and accelerations, zero slacks."""
    lay = sub.layout
    x = np.zeros(lay.size)
    x[lay.x[1:].ravel()] = com[1:].ravel()
    x[lay.a[0 if lay.free_start else 1 :].ravel()] = acc[0 if lay.free_start else 1 :].ravel()
    return x


def slack_columns(sub: Subproblem) -> NDArray[np.bool_]:
    """Which columns of ``sub`` are facet slacks (the columns the interior-point method may eliminate)."""
    return sub.layout.slack_columns


def screen_rule(sub: Subproblem) -> ScreenRule:
    """The rule of the cones ``sub`` may leave out (see the module), at its last fill's numbers (all but the
    facets' units kept from the layout's first call)."""
    rule = sub.screen_rule
    if rule is None:
        rule = sub.screen_rule = _fixed_rule(sub)
    if not sub.layout.num_facets:
        return rule
    scale = rule.scale.copy()
    scale[len(scale) - sub.layout.num_facets :] = sub.facet_units
    return ScreenRule(  # not replace(): it costs more, on every solve
        margin=rule.margin, threshold=rule.threshold, scale=scale, column=rule.column, first_guess=rule.first_guess
    )


def _fixed_rule(sub: Subproblem) -> ScreenRule:
    """:func:`screen_rule` with unit scales: what the layout fixes."""
    dim = np.array(sub.dims.soc, dtype=np.int64)
    start = sub.dims.zero + sub.dims.nonneg + np.cumsum(dim) - dim
    family = sub.row_keys[start, 0] if len(start) else np.zeros(0, dtype=np.int64)
    n_f = sub.layout.num_facets
    facet = np.zeros(len(dim), dtype=bool)
    facet[len(facet) - n_f :] = True
    margin = np.where(family == _FRICTION, Margin.EIGENVALUE, Margin.NEVER).astype(np.int64)
    margin[facet] = Margin.QUADRATIC
    scale = np.ones(len(dim))
    column = np.full(len(dim), -1, dtype=np.int64)
    if n_f:
        column[facet] = sub.layout.s
    threshold = np.where(family == _FACETS, FACET_MARGIN, FRICTION_MARGIN)
    return ScreenRule(margin, threshold, scale, column, first_guess=family == _FRICTION)


def conic_problem(sub: Subproblem) -> SocpProblem:
    """``sub``'s current numbers as :mod:`baloco.conic`'s problem (with its screen rule when cones may be left out
    of it)."""
    rule = screen_rule(sub) if may_leave_out(sub.dims) else None
    return SocpProblem(sub.p, sub.q, sub.a, sub.b, sub.dims, sub.layout.sample, slack_columns(sub), rule)


def solve(
    sub: Subproblem,
    first: NDArray[np.float64] | None = None,
    known: RowMultipliers | None = None,
    tolerance: float = SocpSettings.tolerance,
    near: bool = False,
) -> NDArray[np.float64]:
    """Solve the subproblem's current numbers with its backend (:func:`baloco.conic.solve_socp`) to the
    interior-point method's ``tolerance``: from its previous solution, else from the iterate's columns ``first``
    with the multipliers ``known`` of the rows they name (the previous control period's), ``near`` a solution
    or not (an iterate from another layout's subproblem: :attr:`baloco.conic.Start.near`).

    Raises:
        SolverError: when the subproblem is not solved.
    """
    duals, found = (None, None) if known is None else matched(sub.row_keys, known)
    start = Start(first, duals, found, previous=sub.solution, near=near)
    settings = SocpSettings(sub.backend, sub.screen_cones, NAME, "subproblem SOCP", tolerance)
    return _solved(sub, start, settings)


def polish(sub: Subproblem) -> NDArray[np.float64]:
    """``sub``'s last solution (to a looser tolerance) continued to the default tolerance on the numbers it solved
    (:func:`baloco.conic.resume_socp`); that solution itself when the continuation fails (it met the looser test)
    or there is nothing to continue (another backend's solution)."""
    loose = sub.solution
    assert loose is not None
    if not warm(sub):
        return loose.x
    try:
        sub.solution = resume_socp(loose, SocpSettings(sub.backend, sub.screen_cones, NAME, "subproblem SOCP"))
        return sub.solution.x
    except SolverError:
        sub.solution = loose
        return loose.x


def _solved(sub: Subproblem, start: Start, settings: SocpSettings) -> NDArray[np.float64]:
    """The solution of ``sub`` from ``start`` (kept as ``sub.solution``).

    Raises:
        SolverError: when the subproblem is not solved (``sub.solution`` is then ``None``).
    """
    try:
        sub.solution = solve_socp(conic_problem(sub), start, settings)
    except SolverError:
        sub.solution = None
        raise
    return sub.solution.x


def warm(sub: Subproblem) -> bool:
    """Whether ``sub``'s next solve starts from its last interior-point point (else from a first guess)."""
    return sub.solution is not None and sub.solution.backend == "ipm"


@dataclass(frozen=True)
class Solved:
    """An interior-point solution of a subproblem with what names its multipliers (a solution is never changed
    in place: the next solve starts from copies)."""

    row_keys: NDArray[np.int64]
    solution: Solution

    def multipliers(self) -> RowMultipliers:
        """Its multipliers named by the rows; the names as int32, since every control period's plan keeps them."""
        return RowMultipliers(self.row_keys.astype(np.int32), self.solution.duals)


def solved(sub: Subproblem) -> Solved | None:
    """``sub``'s last interior-point solution (``None`` without one)."""
    return Solved(sub.row_keys, sub.solution) if warm(sub) and sub.solution is not None else None


def last_multipliers(sub: Subproblem) -> RowMultipliers | None:
    """The multipliers of ``sub``'s last interior-point solution, named by its rows (``None`` without one)."""
    found = solved(sub)
    return None if found is None else found.multipliers()

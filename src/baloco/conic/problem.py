"""The problem :func:`~.solve.solve_socp` solves: a conic QP in Clarabel's form, with the structure its banded
interior-point method uses and the rule by which it may leave cones out.

    minimise x'Px/2 + q'x  subject to  b - A x in K,

K a product of, in this order, a zero cone (equalities), non-negative rows and second-order cones
(s_0 >= |s_1..|), as :class:`ConeDims` counts them.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from functools import cached_property

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray


@dataclass(frozen=True)
class ConeDims:
    """Row blocks of the constraints, in Clarabel's order: equalities, non-negative rows, second-order cones."""

    zero: int
    nonneg: int
    soc: tuple[int, ...]

    @property
    def degree(self) -> int:
        """The barrier degree: one per non-negative row and per second-order cone."""
        return self.nonneg + len(self.soc)

    @cached_property
    def soc_dims(self) -> NDArray[np.int64]:
        """``soc`` as a read-only array (converted once: a long horizon has some 20000 cones)."""
        out = np.array(self.soc, dtype=np.int64)
        out.flags.writeable = False
        return out

    @cached_property
    def soc_starts(self) -> NDArray[np.int64]:
        """The first row of every second-order cone, read-only."""
        dim = self.soc_dims
        out = (self.zero + self.nonneg + np.cumsum(dim) - dim).astype(np.int64)
        out.flags.writeable = False
        return out


class Margin(IntEnum):
    """How far inside its cone a second-order cone is at s = b - A x (:class:`ScreenRule`)."""

    NEVER = 0
    """Never left out (its margin is -inf)."""
    EIGENVALUE = 1
    """s_0 - |s_1..| (the cone's smallest eigenvalue)."""
    QUADRATIC = 2
    """The spare t - |w|^2 of a quadratic constraint |w|^2 <= t written as the cone ((t + 1) / 2, w, (t - 1) / 2):
    s_0 + s_last - |w|^2, times the cone's scale (a scale of 0: the cone is vacuous, +inf)."""


@dataclass(frozen=True)
class ScreenRule:
    """Which second-order cones a large problem may leave out of the interior-point method: those further inside
    than their threshold at the start's columns. Per second-order cone, in the order of ``ConeDims.soc``:

    Attributes:
        margin: How its margin is measured (:class:`Margin` values) ``(c,)``.
        threshold: The margin above which it is left out ``(c,)``.
        scale: The factor of a :attr:`Margin.QUADRATIC` margin ``(c,)`` (0: vacuous, always left out).
        column: A column only this cone holds, left out with it (its optimum is then 0) ``(c,)``; -1 for none.
        first_guess: Which cones may be left out at a first guess (a start that is no solution, without
            multipliers) ``(c,)``, with the thresholds of a new sparsity (:data:`~.screen.NEW_LAYOUT`);
            ``None``: none (the cones are chosen at solutions only).
    """

    margin: NDArray[np.int64]
    threshold: NDArray[np.float64]
    scale: NDArray[np.float64]
    column: NDArray[np.int64]
    first_guess: NDArray[np.bool_] | None = None


@dataclass(frozen=True)
class SocpProblem:
    """A conic QP in Clarabel's form (see the module), and the structure the banded interior-point method needs.

    Attributes:
        hessian: The upper triangle of P ``(n, n)``, csc.
        linear: q ``(n,)``.
        constraints: A ``(m, n)``, csc with sorted indices.
        rhs: b ``(m,)``.
        dims: The rows' cones.
        stage: The stage of every column ``(n,)``: every cone must touch the columns of one stage only (columns
            it alone holds excepted), else Clarabel solves it; an equality row spanning more than three stages
            borders the band, P should couple neighbouring stages only (the band's width grows with the spread).
            ``None``: one stage (a dense band, for small problems).
        eliminable: The columns that may be eliminated: each in one cone only, in no equality, with no
            off-diagonal entry of P ``(n,)`` (others are kept); ``None``: none.
        screen: Which cones may be left out of a large problem (``None``: none).
    """

    hessian: sp.csc_matrix
    linear: NDArray[np.float64]
    constraints: sp.csc_matrix
    rhs: NDArray[np.float64]
    dims: ConeDims
    stage: NDArray[np.int64] | None = None
    eliminable: NDArray[np.bool_] | None = None
    screen: ScreenRule | None = None

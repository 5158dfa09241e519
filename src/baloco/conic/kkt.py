"""The reduced KKT system of a conic QP whose constraints are local in a chain of stages, banded.

The interior-point method (:mod:`.ipm`) solves, at every iteration, the Newton
system of min z'Pz/2 + q'z subject to A_E z = b_E and h - G z in a product of
cones, with the cone slacks eliminated through the Nesterov-Todd scaling W:

    [ P + G' W^2 G   A_E' ] [dz]   [r_1]
    [ A_E            0    ] [dy] = [r_2].

Every column belongs to one *stage* (e.g. one time sample of a trajectory).
Every cone touches the kept columns of one stage only, P couples neighbouring
stages, and an equality row couples a few consecutive stages. A column that
appears in one cone only and nowhere else (a slack: P diagonal there) is
*eliminated*: its row of the system is a scalar equation, solved for it and
substituted (a Schur complement per cone). What remains is ordered stage by
stage (the stage's kept columns, then the equality rows assigned to it, the
middle stage they touch), which makes the matrix banded with a bandwidth of
about two stages, independent of the number of stages. It is symmetric but
indefinite (the equality multipliers); its L D L' without pivoting
(:func:`~.band.ldl`) keeps the band: O(K) work and memory. Equality rows that
touch more than :data:`BORDER_SPAN` + 1 stages (e.g. a sum over all stages)
border the band and are solved by their Schur complement.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ..exceptions import SolverError
from . import band, setup_kernels
from .arrays import BandArrays, ConeArrays, ConeBlocks, Csr, EqualityPattern, Factors
from .compiled import compile_kernels
from .problem import ConeDims

BORDER_SPAN = 2  # an equality row spanning more stages than this borders the band


class StructureError(SolverError):
    """The conic QP is not local in the stages given (a cone touches two stages): the banded solver does not apply."""


@dataclass
class ConeGroup:
    """All cones as dense per-cone blocks of M rows (a non-negative row: a cone of dimension 1), padded.

    Attributes:
        rows: Inequality rows of each cone ``(c, M)`` (0 = the first row after the equalities;
            padding: the number of inequality rows).
        entries: Positions in ``A.data`` (or the zero sentinel) of each cone's coefficients
            on its stage's kept columns ``(c, m, w)``.
        slack_entries: Positions of the coefficients on the cone's eliminated column ``(c, m)``.
        slack: The eliminated column of each cone, -1 for none ``(c,)``.
        columns: The cone's stage's kept columns ``(c, w)`` (-1: padding).
        slots: Their reduced positions ``(c, w)`` (-1: padding).
        widths: Columns with coefficients in each cone (those come first) ``(c,)``.
        dims: Each cone's dimension (rows before its padding) ``(c,)``.
        lower: The band position of each packed pair i <= j of its active columns ``(c, w (w + 1) / 2)``.
    """

    rows: NDArray[np.int64]
    entries: NDArray[np.int64]
    slack_entries: NDArray[np.int64]
    slack: NDArray[np.int64]
    columns: NDArray[np.int64]
    slots: NDArray[np.int64]
    widths: NDArray[np.int64]
    dims: NDArray[np.int64]
    lower: NDArray[np.int64]


@dataclass
class KktStructure:
    """Where every number of the reduced KKT goes, built once per sparsity pattern.

    Attributes:
        num_columns: n.
        dims: The cone blocks.
        kept: Columns kept in the reduced system (not eliminated).
        column_position: Reduced position of each kept column (-1 for eliminated ones) ``(n,)``.
        row_position: Reduced position of each banded equality row (-1: a border row) ``(m_E,)``.
        border: The border's equality rows.
        size: Order of the banded matrix.
        bandwidth: Its lower (= upper) bandwidth.
        cones: All cones, padded to the largest dimension.
        constant: Band values that do not change (P on kept columns).
        equality_entries: Positions in ``A.data`` of the banded equality entries, and their
            two band positions (the entry and its transpose).
        border_entries: Positions in ``A.data`` of the border's entries, their border row and
            reduced column position.
        slack_hessian: P's diagonal on the eliminated columns ``(n,)`` (0 elsewhere).
        hessian_csr: P in full (both triangles) as CSR arrays (:func:`symmetric`).
        equality_pattern: Where A's equality rows are as CSR arrays (:func:`equality_pattern`).
        num_inequalities: Rows after the equalities (also the padding's row index).
        envelope: The last row each column of L can reach (:func:`envelope`), ``(size,)``.
    """

    num_columns: int
    dims: ConeDims
    kept: NDArray[np.int64]
    column_position: NDArray[np.int64]
    row_position: NDArray[np.int64]
    border: NDArray[np.int64]
    size: int
    bandwidth: int
    cones: ConeGroup
    constant: NDArray[np.float64]
    equality_entries: tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]
    border_entries: tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]
    slack_hessian: NDArray[np.float64]
    hessian_csr: Csr
    equality_pattern: EqualityPattern
    num_inequalities: int = 0
    envelope: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    @property
    def rows(self) -> int:
        """Rows of the lower band storage: the diagonal and ``bandwidth`` sub-diagonals."""
        return self.bandwidth + 1

    def band_index(self, i: NDArray[np.int64], j: NDArray[np.int64]) -> NDArray[np.int64]:
        """Flat index of entries (i, j), i >= j, in the lower band storage (column j at ``j * rows``);
        entries above the diagonal go to the trash slot (the matrix is symmetric)."""
        return np.where(i >= j, (i - j) + j * self.rows, self.rows * self.size)

    def band_arrays(self) -> BandArrays:
        """Where the reduced KKT's numbers go, for the kernels."""
        e_data, e_pos, e_pos_t = self.equality_entries
        b_data, b_row, b_col = self.border_entries
        return BandArrays(
            self.constant, self.slack_hessian, e_data, e_pos, e_pos_t, b_data, b_row, b_col, self.kept,
            self.column_position, self.row_position, self.border, self.bandwidth, self.envelope,
        )  # fmt: skip

    def cone_arrays(self) -> ConeArrays:
        """Where each cone's numbers are, for the kernels."""
        c = self.cones
        return ConeArrays(c.columns, c.slack, c.slots, c.widths, c.dims, c.lower)

    @classmethod
    def of(
        cls,
        hessian: sp.csc_matrix,
        constraints: sp.csc_matrix,
        dims: ConeDims,
        stage: NDArray[np.int64],
        eliminable: NDArray[np.bool_],
        method: str,
    ) -> KktStructure:
        """The structure of the QP with upper-triangle ``hessian``, ``constraints`` (csc, sorted indices) and ``dims``.

        ``stage`` gives each column's stage; ``eliminable`` the candidates for
        elimination (kept instead where they appear outside a single cone).

        Raises:
            StructureError: when a cone touches kept columns of two stages (naming ``method``, the caller).
        """
        compile_kernels()
        n = constraints.shape[1]
        rows, cols = setup_kernels.csc_entries(constraints.indptr, constraints.indices)
        m_e = dims.zero
        num_cones = dims.nonneg + len(dims.soc)
        m_i = constraints.shape[0] - m_e
        # One group of all cones, padded to the largest dimension M: a non-negative row is a cone
        # (s_0) of dimension 1 and a padded row is fixed at 0 (coefficients, b, s and z all zero there).
        cone_of_row, cone_start, cone_dim, cone_rows = setup_kernels.cone_geometry(dims.nonneg, dims.soc_dims, m_i)

        # Eliminable columns: in one cone only, in no equality row, no off-diagonal Hessian entry.
        p_row, p_col, p_data, hessian_links = setup_kernels.upper_csc_entries(
            hessian.indptr, hessian.indices, np.asarray(hessian.data, dtype=np.float64)
        )
        eliminated, cone_slack, cone_stage, banded_row, column_position, row_position, slots, split = (
            setup_kernels.reduced_order(
                rows, cols, m_e, cone_of_row, num_cones, eliminable, hessian_links, stage, BORDER_SPAN
            )
        )
        if split:
            raise StructureError(method, "a cone touches the columns of two stages")
        kept = np.flatnonzero(~eliminated)
        size = len(kept) + int(np.count_nonzero(banded_row))
        bandwidth, constant, where, slack_hessian, *equality, b_data, b_row, b_col = setup_kernels.band_entries(
            p_row, p_col, p_data, eliminated, column_position, row_position, banded_row, rows, cols, m_e, slots,
            cone_stage, size,
        )  # fmt: skip
        band_rows = bandwidth + 1

        # The cone groups: dense per-cone coefficient blocks on the stage's kept columns.
        indptr = constraints.indptr.astype(np.int64)
        cone_slots, stage_cols = setup_kernels.stage_columns(slots, cone_stage, column_position, size)
        last = np.arange(size, dtype=np.int64)
        # Each cone's columns with coefficients first (it need not touch all its stage's): the kernels stop at widths.
        entries, slack_entries, stage_cols, cone_slots, widths, lower = setup_kernels.cone_layout(
            indptr, rows, m_e, cone_of_row, cone_start, cone_dim, stage_cols, cone_slots, cone_slack,
            band_rows, last,
        )  # fmt: skip
        return cls(
            num_columns=n,
            dims=dims,
            kept=kept,
            column_position=column_position,
            row_position=row_position,
            border=np.flatnonzero(~banded_row),
            size=size,
            bandwidth=bandwidth,
            cones=ConeGroup(
                cone_rows, entries, slack_entries, cone_slack, stage_cols, cone_slots, widths, cone_dim, lower
            ),
            constant=constant,
            equality_entries=(equality[0], equality[1], equality[2]),
            border_entries=(b_data, b_row, b_col),
            slack_hessian=slack_hessian,
            hessian_csr=_symmetric(p_row, p_col, p_data, n),
            equality_pattern=_equality_pattern(rows, cols, m_e, n),
            num_inequalities=m_i,
            envelope=envelope([where, equality[1], equality[2]], band_rows, size, last),
        )


def subset(structure: KktStructure, kept: NDArray[np.int64], dims: ConeDims) -> KktStructure:
    """``structure`` with only the cones ``kept`` (indices among its cones, in order) of ``dims``: the same band,
    columns and rows, so that a column only a cone left out holds (eliminated with it) takes no step."""
    c = structure.cones
    parts = (c.rows, c.entries, c.slack_entries, c.slack, c.columns, c.slots, c.widths, c.dims, c.lower)
    return replace(structure, dims=dims, cones=ConeGroup(*(part.take(kept, axis=0) for part in parts)))


def upper_entries(
    matrix: sp.spmatrix,
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]:
    """Rows, columns and values of the entries of ``matrix`` on and above the diagonal, in storage order."""
    if isinstance(matrix, sp.csc_matrix):
        rows = matrix.indices.astype(np.int64)
        cols = np.repeat(np.arange(matrix.shape[1], dtype=np.int64), np.diff(matrix.indptr))
        data = matrix.data
    else:
        entries = matrix.tocoo()
        rows, cols, data = entries.row.astype(np.int64), entries.col.astype(np.int64), entries.data
    upper = rows <= cols
    return rows[upper], cols[upper], np.asarray(data[upper], dtype=np.float64)


def upper_triangle(matrix: sp.spmatrix) -> sp.coo_matrix:
    """The entries of ``matrix`` on and above the diagonal (``sp.triu``'s, without its general-purpose cost)."""
    rows, cols, data = upper_entries(matrix)
    return sp.coo_matrix((data, (rows, cols)), shape=matrix.shape)


def symmetric(upper: sp.spmatrix) -> Csr:
    """The full symmetric matrix whose upper triangle is ``upper`` (which holds no entry below the diagonal) as
    CSR arrays with sorted indices."""
    compile_kernels()
    return _symmetric(*upper_entries(upper), upper.shape[0])


def _symmetric(row: NDArray[np.int64], col: NDArray[np.int64], data: NDArray[np.float64], n: int) -> Csr:
    """:func:`symmetric` of the upper entries (``row``, ``col``, ``data``) of an ``(n, n)`` matrix."""
    off = row != col
    rows = np.concatenate([row, col[off]])
    cols = np.concatenate([col, row[off]])
    indptr, order = setup_kernels.compressed_order(rows, cols, n)
    return Csr(indptr, cols[order], np.concatenate([data, data[off]])[order])


def equality_pattern(constraints: sp.csc_matrix, rows: int) -> EqualityPattern:
    """Where the first ``rows`` rows of ``constraints`` (csc, sorted indices) are as CSR arrays and as their
    transpose's, with the positions of their entries in ``constraints.data``.

    The csc entries of those rows, in column order, are the transpose's CSR;
    a stable sort by row gives the rows' own.
    """
    n = constraints.shape[1]
    columns = np.repeat(np.arange(n, dtype=np.int64), np.diff(constraints.indptr))
    return _equality_pattern(constraints.indices.astype(np.int64), columns, rows, n)


def _equality_pattern(indices: NDArray[np.int64], columns: NDArray[np.int64], rows: int, n: int) -> EqualityPattern:
    """:func:`equality_pattern` of the entries (``indices``, ``columns``) of a csc matrix of ``n`` columns."""
    entries = np.flatnonzero(indices < rows)
    row, column = indices[entries], columns[entries]
    order = np.argsort(row, kind="stable")
    return EqualityPattern(_pointers(row, rows), column[order], entries[order], _pointers(column, n), row, entries)


def _pointers(major: NDArray[np.int64], count: int) -> NDArray[np.int64]:
    """CSR/CSC pointers of entries with these major indices (0..count-1), stored in major order."""
    return np.concatenate([[0], np.cumsum(np.bincount(major, minlength=count))]).astype(np.int64)


def envelope(
    positions: Sequence[NDArray[np.int64]], rows: int, size: int, last: NDArray[np.int64] | None = None
) -> NDArray[np.int64]:
    """The last row of each column of L in the L D L' of a symmetric band matrix (lower storage, ``rows`` per
    column) whose lower entries can be nonzero at the flat ``positions`` only (any shape; the trash slot
    ``rows * size`` ignored) and at the last rows ``last`` of A's columns found so far (default: the diagonal):
    the envelope, a superset of L's pattern.

    Column j of L reaches the last row of A's column j and, through the update by any earlier column k it
    touches (L[j, k] != 0, so k's last row is >= j), k's last row: the running maximum of A's last rows.
    """
    compile_kernels()
    last = np.arange(size, dtype=np.int64) if last is None else last.copy()
    for part in positions:
        setup_kernels.last_rows(last, np.ascontiguousarray(part, dtype=np.int64).ravel(), rows)
    return np.maximum.accumulate(last)


@dataclass(frozen=True)
class Factor:
    """A factored reduced KKT: the banded L D L', the eliminated columns' pivots and the border's Schur complement."""

    structure: KktStructure
    factors: Factors

    def solve(
        self, columns: NDArray[np.float64], equalities: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Solve [H A_E'; A_E 0] [dz; dy] = [``columns``; ``equalities``] for all n columns and m_E rows."""
        st = self.structure
        return band.kkt_solve(self.factors, st.band_arrays(), st.cone_arrays(), columns, equalities)


def cone_blocks(structure: KktStructure, data: NDArray[np.float64]) -> ConeBlocks:
    """The cones' blocks of ``data`` (``A.data`` with a trailing 0)."""
    c = structure.cones
    return ConeBlocks(*band.cone_blocks(data, c.entries, c.slack_entries, c.widths, c.slack, c.dims))


def factor(
    structure: KktStructure,
    data: NDArray[np.float64],
    beta: NDArray[np.float64],
    w: NDArray[np.float64],
    method: str,
    blocks: ConeBlocks | None = None,
) -> Factor:
    """Assemble and factor (L D L', no pivoting) the reduced KKT for ``data`` (``A.data`` with a trailing 0)
    and its ``blocks`` (computed here when not given).

    Raises:
        SolverError: when a pivot vanishes (naming ``method``, the caller).
    """
    st = structure
    b = cone_blocks(st, data) if blocks is None else blocks
    work = np.empty_like(st.constant)
    arrays = st.band_arrays()
    fixed = band.fixed_band(data, arrays)
    factors, failed = band.factorization(data, fixed, b, st.cone_arrays(), arrays, beta, w, work)
    if failed >= 0:
        raise SolverError(method, f"the reduced KKT matrix has a vanishing pivot at row {failed}")
    return Factor(st, factors)

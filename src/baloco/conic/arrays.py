"""The arrays the compiled kernels (:mod:`.band`, :mod:`.newton`) share, bundled in named tuples.

Named tuples, not dataclasses: numba passes them to compiled code as they are. The cones are padded
per-cone blocks of M rows (:class:`~.kkt.ConeGroup`); the reduced KKT is stored by columns in lower
band storage, A[i, j] (i >= j) at (i - j) + j (bandwidth + 1), with a trash slot after it for the
entries that land above the diagonal or on padding.
"""

from __future__ import annotations

from typing import NamedTuple

from .compiled import Floats, Ints


class Csr(NamedTuple):
    """A sparse matrix as CSR arrays."""

    indptr: Ints
    indices: Ints
    values: Floats


class EqualityPattern(NamedTuple):
    """The equality rows of A as CSR arrays and as their transpose's, without values: fixed by the sparsity.

    Attributes:
        indptr: The rows' pointers.
        columns: Their entries' columns.
        entries: Their entries' positions in ``A.data``.
        transposed_indptr: The transpose's pointers (one per column of A).
        rows: The transpose's entries' rows.
        transposed_entries: Their positions in ``A.data``.
    """

    indptr: Ints
    columns: Ints
    entries: Ints
    transposed_indptr: Ints
    rows: Ints
    transposed_entries: Ints


class ConeBlocks(NamedTuple):
    """The cones' coefficients for one ``A.data`` and the scaling-free parts of their blocks
    (:func:`~.band.cone_blocks`): computed once per data, used by every interior-point iteration.

    Attributes:
        g: Coefficients on the kept columns ``(c, M, w)``.
        slack: Coefficients on the eliminated column ``(c, M)``.
        gjs: G'J g_s ``(c, w)``.
        jss: g_s'J g_s ``(c,)``.
        gjg: G'JG on the pairs i <= j of active columns, packed ``(c, w (w + 1) / 2)``.
    """

    g: Floats
    slack: Floats
    gjs: Floats
    jss: Floats
    gjg: Floats


class ConeArrays(NamedTuple):
    """Where each cone's numbers are, fixed by the sparsity.

    Attributes:
        columns: The cone's stage's kept columns ``(c, w)`` (-1: padding), those with coefficients first.
        slack: The eliminated column of each cone, -1 for none ``(c,)``.
        slots: The kept columns' reduced positions ``(c, w)`` (-1: padding).
        widths: Columns with coefficients in each cone ``(c,)``.
        dims: Each cone's dimension (rows before its padding) ``(c,)``.
        lower: The band position of each packed pair i <= j of its active columns ``(c, w (w + 1) / 2)``.
    """

    columns: Ints
    slack: Ints
    slots: Ints
    widths: Ints
    dims: Ints
    lower: Ints


class BandArrays(NamedTuple):
    """Where the numbers of the reduced KKT go, fixed by the sparsity (:class:`~.kkt.KktStructure`).

    Attributes:
        constant: Band values that do not change (P on kept columns), with the trash slot last.
        slack_hessian: P's diagonal on the eliminated columns ``(n,)`` (0 elsewhere).
        equality_data: Positions in ``A.data`` of the banded equality entries.
        equality_positions: Their band positions; ``equality_transposed`` their transposes'.
        border_data: Positions in ``A.data`` of the border's entries; ``border_rows`` their border row and
            ``border_columns`` their reduced column position.
        kept: Columns kept in the reduced system.
        column_position: Reduced position of each column (-1: eliminated) ``(n,)``.
        row_position: Reduced position of each banded equality row (-1: a border row) ``(m_E,)``.
        border: The border's equality rows.
        bandwidth: The band's lower (= upper) bandwidth.
        last: The last row each column of L can reach (:func:`~.kkt.envelope`) ``(size,)``.
    """

    constant: Floats
    slack_hessian: Floats
    equality_data: Ints
    equality_positions: Ints
    equality_transposed: Ints
    border_data: Ints
    border_rows: Ints
    border_columns: Ints
    kept: Ints
    column_position: Ints
    row_position: Ints
    border: Ints
    bandwidth: int
    last: Ints


class Factors(NamedTuple):
    """A factored reduced KKT (:func:`~.band.factorization`).

    Attributes:
        band: L (below the diagonal) and D (on it) in the lower band storage, flat.
        pivot: H_ss of each cone's eliminated column ``(c,)`` (1 where none).
        coupling: H_us ``(c, w)`` (zero where no eliminated column).
        border_columns: The border columns B in the reduced order ``(size, b)``.
        border_solved: K^-1 B ``(size, b)``.
        border_inverse: (B' K^-1 B)^-1 ``(b, b)``.
    """

    band: Floats
    pivot: Floats
    coupling: Floats
    border_columns: Floats
    border_solved: Floats
    border_inverse: Floats


class IpmSettings(NamedTuple):
    """The interior-point loop's limits (:func:`~.newton.iterate`).

    Attributes:
        max_iterations: Iterations at most.
        tolerance: Clarabel's termination tolerance (gap and feasibility).
        step_fraction: Of the longest step to the cones' boundary.
        correctors: Gondzio's centrality correctors at most per iteration, tried while the step is below
            ``trigger``, at a trial step ``lengthening`` longer, with the band ``spread``.
    """

    max_iterations: int
    tolerance: float
    step_fraction: float
    correctors: int
    trigger: float
    lengthening: float
    spread: float

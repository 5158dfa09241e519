"""Oracles for baloco.conic's kernels and setup: the banded L D L', the Nesterov-Todd scaling, Gondzio's
correction, the CSR/CSC helpers and compressed matrices (against dense numpy and scipy), the KKT structure's
locality test and its cone blocks (against the dense A)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from baloco.conic import ConeDims, StructureError, band, compile_kernels, compressed, cones, ipm, kkt, newton
from builders import examples

compile_kernels()  # the tests call the kernels directly, compiled as the solver runs them


@settings(max_examples=examples(60), deadline=None)
@given(
    size=st.integers(1, 40),
    bandwidth=st.integers(1, 6),
    density=st.sampled_from([1.0, 0.5, 0.2]),
    seed=st.integers(0, 10**6),
)
def test_banded_ldl_solve_equals_a_dense_solve(size: int, bandwidth: int, density: float, seed: int) -> None:
    """L D L' in lower band storage over the envelope of the nonzeros, then the solve, equals numpy's dense
    solve on random SPD banded matrices, full or with random zero entries in the band."""
    rng = np.random.default_rng(seed)
    factor = np.tril(np.triu(rng.normal(size=(size, size)), -bandwidth // 2), 0)
    matrix = factor @ factor.T + 0.5 * np.eye(size)
    matrix = np.where(np.abs(np.subtract.outer(np.arange(size), np.arange(size))) <= bandwidth, matrix, 0.0)
    keep = np.tril(rng.random((size, size)) < density, -1)
    matrix = np.where(keep | keep.T | np.eye(size, dtype=bool), matrix, 0.0)
    matrix += (np.abs(matrix).sum(axis=1).max() + 1.0) * np.eye(size)  # diagonally dominant: SPD after the cut
    rows = bandwidth + 1
    storage = np.zeros(rows * size + 1)
    for j in range(size):
        for i in range(j, min(size, j + rows)):
            storage[(i - j) + j * rows] = matrix[i, j]
    positions = np.flatnonzero(storage[:-1])
    last = kkt.envelope([positions], rows, size)
    assert (last >= np.arange(size)).all() and (last <= np.minimum(np.arange(size) + bandwidth, size - 1)).all()
    assert band.ldl(storage, bandwidth, last) == -1
    rhs = rng.normal(size=size)
    np.testing.assert_allclose(
        band.band_solve(storage, bandwidth, last, rhs), np.linalg.solve(matrix, rhs), rtol=1e-9, atol=1e-10
    )


@settings(max_examples=examples(60), deadline=None)
@given(
    values=st.lists(st.floats(allow_nan=False, allow_infinity=True, width=64), max_size=13),
    nan_at=st.one_of(st.none(), st.integers(0, 12)),
)
def test_largest_is_numpys_largest_magnitude(values: list[float], nan_at: int | None) -> None:
    """The kernels' largest |v_i| equals numpy's max of |v| (0 when empty) and is NaN when any entry is, for
    every length (the kernel runs four maxima, then the rest)."""
    v = np.array(values, dtype=float)
    if nan_at is not None and nan_at < len(v):
        v[nan_at] = np.nan
    expected = float(np.max(np.abs(v))) if len(v) else 0.0
    result = newton.largest(v)
    assert (np.isnan(result) and np.isnan(expected)) or result == expected


def test_nesterov_todd_scaling_maps_s_and_z_to_the_same_point() -> None:
    """W s = W^-1 z = lambda, for random points inside second-order cones of dimension 1, 3 and 4 (padded)."""
    rng = np.random.default_rng(7)
    s = rng.normal(size=(30, 4))
    z = rng.normal(size=(30, 4))
    s[10:20, 1:] = 0.0  # non-negative rows
    z[10:20, 1:] = 0.0
    s[20:, 3] = 0.0  # dimension 3
    z[20:, 3] = 0.0
    s[:, 0] = np.linalg.norm(s[:, 1:], axis=1) + rng.uniform(0.01, 2.0, 30)
    z[:, 0] = np.linalg.norm(z[:, 1:], axis=1) + rng.uniform(0.01, 2.0, 30)
    dims = np.repeat([4, 1, 3], 10)
    beta, w, lam, _, _ = cones.scaling(s, z, dims)
    for c in range(30):  # W = beta [[w_0, w_1'], [w_1, I + w_1 w_1' / (1 + w_0)]], dense
        w0, w1 = w[c, 0], w[c, 1:]
        corner = np.eye(3) + np.outer(w1, w1) / (1 + w0)
        scaling = beta[c] * np.block([[np.array([[w0]]), w1[None, :]], [w1[:, None], corner]])
        np.testing.assert_allclose(scaling @ s[c], lam[c], atol=1e-12)
        np.testing.assert_allclose(np.linalg.solve(scaling, z[c]), lam[c], atol=1e-12)


def _inside_cones(rng: np.random.Generator, count: int) -> np.ndarray:
    """Random points inside cones of dimension 1, 3 and 4 (padded to 4 columns)."""
    u = rng.normal(size=(count, 4))
    u[: count // 3, 1:] = 0.0
    u[count // 3 : 2 * count // 3, 3] = 0.0
    u[:, 0] = np.linalg.norm(u[:, 1:], axis=1) + rng.uniform(0.01, 2.0, count)
    return u


def _jordan(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.concatenate([[u @ v], u[0] * v[1:] + v[0] * u[1:]])


@settings(max_examples=examples(40), deadline=None)
@given(seed=st.integers(0, 10_000), step=st.floats(0.05, 1.0), target=st.floats(1e-6, 1.0))
def test_centrality_correction_moves_the_trial_complementarity_into_the_band(
    seed: int, step: float, target: float
) -> None:
    """lambda o correction = t - v per cone, against a dense computation: v = (W s~) o (W^-1 z~) at the trial
    step, t its eigenvalues (from the spectral decomposition) clipped to [target / 10, 10 target], the
    e-component of t - v at least -10 target; cones already inside the band get no correction and are not
    listed as corrected."""
    rng = np.random.default_rng(seed)
    count = 24
    s, z = _inside_cones(rng, count), _inside_cones(rng, count)
    ds, dz = rng.normal(size=(count, 4)), rng.normal(size=(count, 4))
    ds[: count // 3, 1:] = dz[: count // 3, 1:] = 0.0
    ds[count // 3 : 2 * count // 3, 3] = dz[count // 3 : 2 * count // 3, 3] = 0.0
    dims = np.repeat([1, 3, 4], [count // 3, 2 * count // 3 - count // 3, count - 2 * count // 3])
    beta, w, lam, _, _ = cones.scaling(s, z, dims)
    out, corrected = cones.centrality_correction(lam, beta, w, ds, dz, dims, step, target, 10.0)
    outside = []
    for c in range(count):
        w0, w1 = w[c, 0], w[c, 1:]
        corner = np.eye(3) + np.outer(w1, w1) / (1 + w0)
        scaling = beta[c] * np.block([[np.array([[w0]]), w1[None, :]], [w1[:, None], corner]])
        v = _jordan(lam[c] + step * scaling @ ds[c], lam[c] + step * np.linalg.solve(scaling, dz[c]))
        tail = np.linalg.norm(v[1:])
        unit = v[1:] / tail if tail > 0 else np.zeros(3)
        eigen = np.array([v[0] + tail, v[0] - tail])
        clipped = np.clip(eigen, target / 10, 10 * target)
        wanted = np.concatenate([[clipped.mean()], unit * (clipped[0] - clipped[1]) / 2]) - v
        wanted[0] = max(wanted[0], -10 * target)
        if np.all(clipped == eigen):
            wanted[:] = 0.0
        else:
            outside.append(c)
        np.testing.assert_allclose(_jordan(lam[c], out[c]), wanted, atol=1e-9 * max(1.0, np.abs(v).max()))
    assert corrected.tolist() == outside


@settings(max_examples=examples(30), deadline=None)
@given(size=st.integers(1, 30), density=st.floats(0.0, 0.5), seed=st.integers(0, 10_000))
def test_symmetric_and_upper_triangle_equal_scipys(size: int, density: float, seed: int) -> None:
    """On random sparse matrices, kkt.upper_triangle equals sp.triu and kkt.symmetric of the upper triangle
    equals U + triu(U, 1)' (as dense arrays), its indices sorted in every row."""
    matrix = sp.random(size, size, density=density, random_state=seed, format="csc")
    upper = sp.triu(matrix, format="csc")
    np.testing.assert_array_equal(kkt.upper_triangle(matrix).toarray(), upper.toarray())
    full = kkt.symmetric(upper)
    own = sp.csr_matrix((full.values, full.indices, full.indptr), shape=upper.shape)
    assert all(np.all(np.diff(full.indices[a:b]) > 0) for a, b in zip(full.indptr[:-1], full.indptr[1:], strict=True))
    np.testing.assert_array_equal(own.toarray(), (upper + sp.triu(upper, k=1).T).toarray())


@settings(max_examples=examples(30), deadline=None)
@given(rows=st.integers(1, 20), extra=st.integers(0, 10), columns=st.integers(1, 25), seed=st.integers(0, 10_000))
def test_equality_arrays_equal_scipys_row_slice(rows: int, extra: int, columns: int, seed: int) -> None:
    """ipm.equality_arrays of a random csc matrix by its kkt.equality_pattern equal scipy's CSR of its first rows
    and of their transpose."""
    matrix = sp.random(rows + extra, columns, density=0.3, random_state=seed, format="csc")
    matrix.sort_indices()
    own, transposed = ipm.equality_arrays(matrix, kkt.equality_pattern(matrix, rows))
    top = matrix[:rows].tocsr()
    top.sort_indices()
    flipped = top.T.tocsr()
    flipped.sort_indices()
    for arrays, expected in ((own, top), (transposed, flipped)):
        np.testing.assert_array_equal(arrays[0], expected.indptr)
        np.testing.assert_array_equal(arrays[1], expected.indices)
        np.testing.assert_array_equal(arrays[2], expected.data)


@settings(max_examples=examples(40), deadline=None)
@given(
    rows=st.integers(1, 40),
    cols=st.integers(1, 40),
    density=st.floats(0.0, 0.6),
    seed=st.integers(0, 10_000),
    form=st.sampled_from(["csc", "csr"]),
)
def test_compressed_equals_scipys_conversion(rows: int, cols: int, density: float, seed: int, form: str) -> None:
    """On random distinct entries given in random order, compressed() builds the matrix scipy's COO conversion
    builds (same indptr, indices and data), and its order maps the entries onto that data."""
    rng = np.random.default_rng(seed)
    places = rng.permutation(rows * cols)[: int(density * rows * cols)]
    r, c = (places // cols).astype(np.int64), (places % cols).astype(np.int64)
    values = rng.normal(size=len(places))
    values[rng.random(len(places)) < 0.1] = 0.0  # explicit zeros stay, as in scipy's conversion
    matrix, order = compressed(r, c, values, (rows, cols), form)  # type: ignore[arg-type]
    expected = sp.coo_matrix((values, (r, c)), shape=(rows, cols)).asformat(form)
    expected.sort_indices()
    assert matrix.format == form and matrix.shape == (rows, cols)
    np.testing.assert_array_equal(matrix.indptr, expected.indptr)
    np.testing.assert_array_equal(matrix.indices, expected.indices)
    np.testing.assert_array_equal(matrix.data, expected.data)
    np.testing.assert_array_equal(matrix.data, values[order])


def test_a_cone_on_two_stages_is_not_banded() -> None:
    """A second-order cone whose kept columns belong to two stages raises StructureError (the banded KKT's
    locality does not hold), and the same cone on one stage builds: its rows then reach both columns."""
    hessian = sp.csc_matrix(np.eye(3))
    constraints = sp.csc_matrix(np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]))
    dims = ConeDims(0, 0, (3,))
    no_slack = np.zeros(3, dtype=bool)
    with pytest.raises(StructureError):
        kkt.KktStructure.of(hessian, constraints, dims, np.array([0, 0, 1]), no_slack, "conic")
    structure = kkt.KktStructure.of(hessian, constraints, dims, np.array([1, 1, 1]), no_slack, "conic")
    assert structure.size == 3 and int(structure.cones.widths[0]) == 3


@settings(max_examples=examples(40), deadline=None)
@given(
    stages=st.integers(1, 6),
    width=st.integers(1, 4),
    socs=st.integers(0, 3),
    density=st.sampled_from([1.0, 0.6, 0.3]),
    slacks=st.booleans(),
    seed=st.integers(0, 10**6),
)
def test_the_cone_blocks_hold_each_cones_rows_of_a(
    stages: int, width: int, socs: int, density: float, slacks: bool, seed: int
) -> None:
    """For random staged cones touching a random subset of their stage's columns (and a private slack column
    each with ``slacks``), every cone's block in the KKT structure reads from A.data exactly the dense A's
    entries on the cone's rows: its active columns are the stage's columns with a nonzero there, in the reduced
    order, the other stage columns are zero there, the slack column's entries are its own, and the padding
    reads the zero sentinel."""
    rng = np.random.default_rng(seed)
    n_main = stages * width
    dims_soc = [int(d) for d in rng.choice([3, 4], size=stages * socs)]
    n = n_main + (len(dims_soc) if slacks else 0)
    stage = np.concatenate([np.repeat(np.arange(stages), width), np.repeat(np.arange(stages), socs)[: n - n_main]])
    rows: list[np.ndarray] = []
    cone_stage: list[int] = []
    for k in range(stages):  # one non-negative row per stage, then its second-order cones
        row = np.zeros(n)
        row[k * width : (k + 1) * width] = rng.normal(size=width)
        rows.append(row)
    for c, d in enumerate(dims_soc):
        k = c // socs
        block = np.zeros((d, n))
        block[:, k * width : (k + 1) * width] = rng.normal(size=(d, width)) * (rng.random((d, width)) < density)
        if slacks:
            block[0, n_main + c] = -1.0
        rows.extend(block)
        cone_stage.append(k)
    a = sp.csc_matrix(np.array(rows).reshape(-1, n))
    a.sort_indices()
    dense = a.toarray()
    eliminable = np.arange(n) >= n_main
    dims = ConeDims(0, stages, tuple(dims_soc))
    structure = kkt.KktStructure.of(sp.csc_matrix(np.eye(n)), a, dims, stage, eliminable, "conic")
    group, data = structure.cones, np.concatenate([a.data, [0.0]])
    cone_of = list(range(stages)) + cone_stage
    for c in range(len(cone_of)):
        d, w = int(group.dims[c]), int(group.widths[c])
        r = group.rows[c, :d]
        kept = [j for j in range(n_main) if stage[j] == cone_of[c]]
        active = [j for j in kept if np.any(dense[r, j] != 0.0)]
        assert list(group.columns[c, :w]) == sorted(active, key=lambda j: structure.column_position[j])
        np.testing.assert_array_equal(data[group.entries[c, :d, :w]], dense[np.ix_(r, group.columns[c, :w])])
        others = np.array([j for j in kept if j not in active], dtype=np.int64)
        assert np.all(dense[np.ix_(r, others)] == 0.0)
        assert np.all(group.entries[c, d:, :] == len(a.data)) and np.all(group.entries[c, :, w:] == len(a.data))
        if group.slack[c] >= 0:
            np.testing.assert_array_equal(data[group.slack_entries[c, :d]], dense[r, group.slack[c]])
        assert (group.slack[c] >= 0) == (slacks and c >= stages)

"""Per-layout setup kernels: compressed matrices (baloco.conic) against scipy's COO conversion, the KKT structure's
locality test, and fppsca's row names against a sort."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from baloco.conic import ConeDims, StructureError, compressed, kkt
from baloco.methods.fppsca.rows import ROW_FAMILIES, row_keys


@settings(max_examples=40, deadline=None)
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


@settings(max_examples=40, deadline=None)
@given(rows=st.integers(1, 60), entries=st.integers(0, 200), seed=st.integers(0, 10_000))
def test_row_keys_rank_rows_within_family_and_sample(rows: int, entries: int, seed: int) -> None:
    """On random rows and entries, row_keys names each row by its family, the largest sample of its entries
    (0 without any) and its rank among the rows of that family and sample (a lexicographic sort)."""
    rng = np.random.default_rng(seed)
    family = np.sort(rng.integers(0, len(ROW_FAMILIES), rows))
    entry_rows = rng.integers(0, rows, entries)
    entry_samples = rng.integers(0, 12, entries)
    sample = np.array([entry_samples[entry_rows == r].max(initial=0) for r in range(rows)])
    order = np.lexsort((np.arange(rows), sample, family))
    place = np.empty(rows, dtype=np.int64)
    for rank, r in enumerate(order):
        earlier = order[:rank]
        place[r] = int(np.sum((family[earlier] == family[r]) & (sample[earlier] == sample[r])))
    keys = row_keys(family, entry_rows, entry_samples)
    np.testing.assert_array_equal(keys, np.stack([family, sample, place], axis=1))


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

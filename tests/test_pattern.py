"""fppsca's direct compressed matrices against scipy's COO conversion."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from baloco.methods.fppsca.pattern import compressed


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

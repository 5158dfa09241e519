"""fppsca's row names (methods/fppsca/rows.py, a compiled kernel) against a sort."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from baloco.methods.fppsca.rows import ROW_FAMILIES, row_keys
from builders import examples


@settings(max_examples=examples(40), deadline=None)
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

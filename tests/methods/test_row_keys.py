"""fppsca's row names and their look-up (methods/fppsca/rows.py, compiled kernels) against a sort and numpy."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from baloco.conic import compile_kernels
from baloco.methods.fppsca import rows as rows_module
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


@settings(max_examples=examples(60), deadline=None)
@given(
    codes=st.lists(st.integers(-50, 50), min_size=1, max_size=30, unique=True),
    wanted=st.lists(st.integers(-60, 60), max_size=40),
    ascending=st.booleans(),
)
def test_first_not_below_is_numpys_search_clamped(codes: list[int], wanted: list[int], ascending: bool) -> None:
    """On sorted distinct codes and wanted codes in any order (or ascending, the merge's case), first_not_below
    is np.searchsorted's left index clamped to the last code."""
    compile_kernels()
    known = np.array(sorted(codes), dtype=np.int64)
    asked = np.array(sorted(wanted) if ascending else wanted, dtype=np.int64)
    expected = np.minimum(np.searchsorted(known, asked), len(known) - 1)
    np.testing.assert_array_equal(rows_module.first_not_below(known, asked), expected)

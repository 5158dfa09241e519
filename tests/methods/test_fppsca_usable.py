"""Oracles for fppsca's index of the points each sample uses (methods/fppsca/usable.py)."""

from __future__ import annotations

import numpy as np

from baloco.conic import compile_kernels
from baloco.methods.fppsca import usable


def test_point_pairs_pair_every_row_with_its_samples_points() -> None:
    """point_starts and point_pairs give, for random point counts and rows, each sample's first point, every
    point's sample and every (row, point of the row's sample) in row order: an independent listing."""
    compile_kernels()
    rng = np.random.default_rng(11)
    for _ in range(20):
        sizes = rng.integers(0, 5, rng.integers(1, 8)).astype(np.int64)
        samples = np.sort(rng.integers(0, len(sizes), rng.integers(0, 10))).astype(np.int64)
        starts, sample = usable.point_starts(sizes)
        first = [int(sizes[:i].sum()) for i in range(len(sizes) + 1)]
        np.testing.assert_array_equal(starts, first)
        np.testing.assert_array_equal(sample, [i for i, n in enumerate(sizes) for _ in range(n)])
        rows, points = usable.point_pairs(starts, samples)
        expected = [(r, j) for r, s in enumerate(samples) for j in range(first[s], first[s + 1])]
        assert list(zip(rows.tolist(), points.tolist(), strict=True)) == expected

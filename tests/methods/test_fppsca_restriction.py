"""Oracles for the iterate-free numbers of FPP-SCA's restriction (methods/fppsca/restriction.py)."""

from __future__ import annotations

import numpy as np

from baloco.methods.fppsca.facets import Facets, no_facets
from baloco.methods.fppsca.restriction import facet_parts


def test_facet_parts_put_each_samples_facets_in_its_first_slots() -> None:
    """For random facets and slots (at least as many as facets per sample), facet_parts holds sample i's facets
    in order from the first of its slots and zeros in the rest, ``used`` marking exactly those slots: an
    independent slot-by-slot listing."""
    rng = np.random.default_rng(4)
    for _ in range(10):
        sizes = rng.integers(0, 4, 6)
        facets = [
            no_facets() if n == 0 else Facets(rng.normal(size=(n, 3)), rng.normal(size=(n, 3)), "cone") for n in sizes
        ]
        slots = (sizes + rng.integers(0, 3, len(sizes))).astype(np.int64)
        parts = facet_parts(slots, facets, np.array([0.0, 0.0, -9.81]))
        offsets, directions, used = [], [], []
        for facet, count in zip(facets, slots, strict=True):
            for j in range(count):
                inside = j < facet.size
                offsets.append(facet.offsets[j] if inside else np.zeros(3))
                directions.append(facet.directions[j] if inside else np.zeros(3))
                used.append(inside)
        np.testing.assert_array_equal(parts.offsets, np.reshape(offsets, (-1, 3)))
        np.testing.assert_array_equal(parts.directions, np.reshape(directions, (-1, 3)))
        np.testing.assert_array_equal(parts.used, used)

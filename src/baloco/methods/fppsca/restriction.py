"""The numbers of FPP-SCA's restriction (eq. 15) that depend on the facets only, not on the iterate.

Each facet's block is split in closed form into its convex and concave parts
(:func:`facet_split`); with the facets' q and b (:func:`~.facets.facet_quadratic`)
they are kept (:class:`FacetParts`) while every sample's facets stay the same
objects, so that refilling a subproblem about a new iterate (:func:`.socp.fill`)
computes only what depends on the iterate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ...model.geometry import tangent_bases
from .facets import Facets, facet_quadratic


def facet_split(directions: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Factors of A = A+ + A- of every facet's block (:func:`facet_quadratic`): A+ = F'F, A- = -G'G, ``(n, 2, 6)``.

    A = 1/2 [[0, S'], [S, 0]] with S = [d]x has the eigenvalues +-|d|/2
    (twice each) and 0 (twice). With t1, t2 unit, orthogonal to d and
    t2 = d/|d| x t1, S t1 = |d| t2 and S t2 = -|d| t1, so in u = (x, a)
    F = sqrt|d|/2 [[t1, t2], [t2, -t1]] and G = sqrt|d|/2 [[t1, -t2], [t2, t1]]:
    the eigen-decomposition in closed form (each part rank 2).
    """
    length = np.linalg.norm(directions, axis=1)
    unit = np.where(length[:, None] > 0, directions / np.maximum(length, 1e-300)[:, None], np.array([0.0, 0.0, 1.0]))
    bases = tangent_bases(unit)
    t1, t2 = bases[:, 0, :], bases[:, 1, :]
    scale = (np.sqrt(length) / 2.0)[:, None, None]
    plus = np.empty((len(directions), 2, 6))
    plus[:, 0, :3], plus[:, 0, 3:], plus[:, 1, :3], plus[:, 1, 3:] = t1, t2, t2, -t1
    minus = np.empty((len(directions), 2, 6))
    minus[:, 0, :3], minus[:, 0, 3:], minus[:, 1, :3], minus[:, 1, 3:] = t1, -t2, t2, t1
    plus *= scale
    minus *= scale
    return plus, minus


@dataclass(frozen=True)
class FacetParts:
    """The numbers of a fill that depend on the facets only, not on the iterate: kept while the facets are.

    Attributes:
        facets: The facets of every sample they were computed for (compared by identity).
        offsets: e of every facet slot ``(F, 3)`` (zero in unused slots), ``directions`` d likewise.
        used: Which slots hold a facet ``(F,)``.
        linear: q of :func:`~.facets.facet_quadratic` ``(F, 6)``; ``constant`` its b ``(F,)``.
        plus: F of :func:`facet_split` ``(F, 2, 6)``; ``minus`` G.
    """

    facets: tuple[Facets, ...]
    offsets: NDArray[np.float64]
    directions: NDArray[np.float64]
    used: NDArray[np.bool_]
    linear: NDArray[np.float64]
    constant: NDArray[np.float64]
    plus: NDArray[np.float64]
    minus: NDArray[np.float64]

    def holds(self, facets: list[Facets]) -> bool:
        """Whether these parts are those of ``facets`` (the same objects, or none, sample by sample)."""
        return len(facets) == len(self.facets) and all(
            a is b or not (a.size or b.size) for a, b in zip(facets, self.facets, strict=True)
        )


def facet_parts(slots: NDArray[np.int64], facets: list[Facets], gravity: NDArray[np.float64]) -> FacetParts:
    """The iterate-free numbers of ``facets`` in ``slots`` facet slots per sample, under ``gravity``
    (``(3,)`` or one row per slot)."""
    n_f = int(slots.sum())
    e = np.zeros((n_f, 3))
    d = np.zeros((n_f, 3))
    start = np.concatenate([[0], np.cumsum(slots)[:-1]])
    sizes = np.array([fac.size for fac in facets], dtype=np.int64)
    within = np.arange(int(sizes.sum())) - np.repeat(np.cumsum(sizes) - sizes, sizes)
    slots = np.repeat(start, sizes) + within
    present = [fac for fac in facets if fac.size]
    if present:
        e[slots] = np.concatenate([fac.offsets for fac in present])
        d[slots] = np.concatenate([fac.directions for fac in present])
    used = np.zeros(n_f, dtype=bool)
    used[slots] = True
    _, lin, const = facet_quadratic(e, d, gravity)
    f_plus, g_minus = facet_split(d)
    return FacetParts(tuple(facets), e, d, used, lin, const, f_plus, g_minus)

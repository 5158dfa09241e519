"""The numbers of FPP-SCA's restriction (eq. 15) that depend on the facets only, not on the iterate.

Each facet's block is split in closed form into its convex and concave parts
(:func:`facet_split`); with the facets' q and b (:func:`~.facets.facet_quadratic`)
they are kept (:class:`FacetParts`) while every sample's facets stay the same
objects, so that refilling a subproblem about a new iterate (:func:`.socp.fill`)
computes only what depends on the iterate.
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass
from functools import cached_property, partial

import numpy as np
from numpy.typing import NDArray

from ...conic import compile_kernels, kernel
from .facets import Facets, facet_linear
from .memo import Recent

Floats = NDArray[np.float64]


def facet_split(directions: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Factors of A = A+ + A- of every facet's block (:func:`facet_quadratic`): A+ = F'F, A- = -G'G, ``(n, 2, 6)``.

    A = 1/2 [[0, S'], [S, 0]] with S = [d]x has the eigenvalues +-|d|/2
    (twice each) and 0 (twice). With t1, t2 unit, orthogonal to d and
    t2 = d/|d| x t1, S t1 = |d| t2 and S t2 = -|d| t1, so in u = (x, a)
    F = sqrt|d|/2 [[t1, t2], [t2, -t1]] and G = sqrt|d|/2 [[t1, -t2], [t2, t1]]:
    the eigen-decomposition in closed form (each part rank 2).
    """
    compile_kernels()
    return split_blocks(np.ascontiguousarray(directions, dtype=np.float64))


@kernel
def split_blocks(directions: Floats) -> tuple[Floats, Floats]:  # pragma: no cover - compiled
    """:func:`facet_split` in one pass, with the same arithmetic as numpy's (the unit direction's tangent
    basis as :func:`~baloco.model.geometry.tangent_bases` computes it), so the same rounding."""
    plus = np.empty((directions.shape[0], 2, 6))
    minus = np.empty((directions.shape[0], 2, 6))
    for f in range(directions.shape[0]):
        d0, d1, d2 = directions[f, 0], directions[f, 1], directions[f, 2]
        length = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        u0, u1, u2 = 0.0, 0.0, 1.0
        if length > 0:
            u0, u1, u2 = d0 / max(length, 1e-300), d1 / max(length, 1e-300), d2 / max(length, 1e-300)
        h0, h1 = (1.0, 0.0) if abs(u0) < 0.9 else (0.0, 1.0)
        along = h0 * u0 + h1 * u1 + 0.0 * u2
        f0, f1, f2 = h0 - along * u0, h1 - along * u1, 0.0 - along * u2
        size = math.sqrt(f0 * f0 + f1 * f1 + f2 * f2)
        t1 = (f0 / size, f1 / size, f2 / size)
        t2 = (u1 * t1[2] - u2 * t1[1], u2 * t1[0] - u0 * t1[2], u0 * t1[1] - u1 * t1[0])
        scale = math.sqrt(length) / 2.0
        for j in range(3):
            plus[f, 0, j] = t1[j] * scale
            plus[f, 0, 3 + j] = t2[j] * scale
            plus[f, 1, j] = t2[j] * scale
            plus[f, 1, 3 + j] = -t1[j] * scale
            minus[f, 0, j] = t1[j] * scale
            minus[f, 0, 3 + j] = -t2[j] * scale
            minus[f, 1, j] = t2[j] * scale
            minus[f, 1, 3 + j] = t1[j] * scale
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

    @cached_property
    def units(self) -> NDArray[np.float64]:
        """1 in the used slots, 0 in the others (a facet row's value to |g|s with facet scaling), read-only."""
        units = np.where(self.used, 1.0, 0.0)
        units.flags.writeable = False
        return units

    def holds(self, facets: list[Facets]) -> bool:
        """Whether these parts are those of ``facets`` (the same objects, or none, sample by sample)."""
        return len(facets) == len(self.facets) and (
            all(map(operator.is_, facets, self.facets))  # the usual case, at C speed
            or all(a is b or not (a.size or b.size) for a, b in zip(facets, self.facets, strict=True))
        )


KEPT_PARTS = 8
PARTS_FACETS = 5000  # the parts of more facet slots are not kept (a long walk's would stay in memory)
SHARED_PARTS: Recent[tuple[bytes, bytes, tuple[int, ...]], FacetParts] = Recent(KEPT_PARTS)
"""The last parts computed under one gravity, by slots, gravity and the facets' identities (the facets of coplanar
contact sets are shared objects, :func:`~.facets.coplanar_facets`: every solve and window that meets them)."""


def shared_parts(slots: NDArray[np.int64], facets: list[Facets], gravity: NDArray[np.float64]) -> FacetParts:
    """:func:`facet_parts` under one ``gravity`` ``(3,)``, computed once per slots and facet objects."""
    if len(slots) and int(slots.sum()) > PARTS_FACETS:  # never kept: not worth the key either
        return facet_parts(slots, facets, gravity)
    key = (slots.tobytes(), gravity.tobytes(), tuple(id(f) if f.size else -1 for f in facets))
    found = SHARED_PARTS.get(key)
    if found is not None:  # its facets hold the ids of the key (no facets, as holds() reads them: -1)
        return found
    return SHARED_PARTS.put(key, facet_parts(slots, facets, gravity))


def facet_parts(slots: NDArray[np.int64], facets: list[Facets], gravity: NDArray[np.float64]) -> FacetParts:
    """The iterate-free numbers of ``facets`` in ``slots`` facet slots per sample, under ``gravity``
    (``(3,)`` or one row per slot)."""
    sizes = np.array([fac.size for fac in facets], dtype=np.int64)
    present = [fac for fac in facets if fac.size]
    offsets = np.concatenate([fac.offsets for fac in present]) if present else np.zeros((0, 3))
    directions = np.concatenate([fac.directions for fac in present]) if present else np.zeros((0, 3))
    compile_kernels()
    e, d, used, placed = slotted(np.ascontiguousarray(slots, dtype=np.int64), sizes, offsets, directions)
    lin, const = facet_linear(e, d, gravity)
    if any(map(partial(operator.is_not, None), [fac.shifts for fac in present])):  # C speed: 4000 at K = 1995
        const[placed] += np.concatenate([np.zeros(fac.size) if fac.shifts is None else fac.shifts for fac in present])
    f_plus, g_minus = facet_split(d)
    return FacetParts(tuple(facets), e, d, used, lin, const, f_plus, g_minus)


@kernel
def slotted(
    slots: NDArray[np.int64], sizes: NDArray[np.int64], offsets: Floats, directions: Floats
) -> tuple[Floats, Floats, NDArray[np.bool_], NDArray[np.int64]]:  # pragma: no cover - compiled
    """Each sample's ``sizes`` facets (their ``offsets`` and ``directions`` end to end) in the first of its ``slots``
    slots: e and d of every slot ``(F, 3)``, 0 in the unused ones, which slots are used, and the slot of each facet."""
    n_f = 0
    for count in slots:
        n_f += count
    e = np.zeros((n_f, 3))
    d = np.zeros((n_f, 3))
    used = np.zeros(n_f, dtype=np.bool_)
    slot_of = np.empty(len(offsets), dtype=np.int64)
    first, facet = 0, 0
    for i in range(len(slots)):
        for j in range(sizes[i]):
            slot = first + j
            for axis in range(3):
                e[slot, axis] = offsets[facet, axis]
                d[slot, axis] = directions[facet, axis]
            used[slot] = True
            slot_of[facet] = slot
            facet += 1
        first += slots[i]
    return e, d, used, slot_of


@kernel
def restricted(
    parts: tuple[Floats, Floats, NDArray[np.bool_], Floats, Floats, Floats, Floats],
    x_bar: Floats,
    a_bar: Floats,
    scale_floor: float,
    gravity_norm: float,
    facet_scaling: bool,
    data: Floats,
    entries: NDArray[np.int64],
    rhs: Floats,
    facet_scale: Floats,
) -> None:  # pragma: no cover - compiled
    """Write restriction (15) of every facet about the iterate (``x_bar``, ``a_bar`` ``(F, 3)``) into its cone:
    the 26 coefficients at ``entries`` ``(F, 26)`` of ``data`` and rows 0 and 3 of its 4 in ``rhs`` ``(4 F,)``,
    with 1 / (max(|e + d x x_bar|, ``scale_floor``) |g|) into ``facet_scale``; ``parts`` are :class:`FacetParts`'
    (offsets, directions, used, linear, constant, plus, minus). Each facet's row is scaled by that factor
    (``facet_scaling``) or 1, and 0 in an unused slot."""
    e, d, used, lin, const, plus, minus = parts
    z = np.empty(6)
    gz = np.empty(2)
    for f in range(e.shape[0]):
        x0, x1, x2 = x_bar[f, 0], x_bar[f, 1], x_bar[f, 2]
        n0 = e[f, 0] + (d[f, 1] * x2 - d[f, 2] * x1)
        n1 = e[f, 1] + (d[f, 2] * x0 - d[f, 0] * x2)
        n2 = e[f, 2] + (d[f, 0] * x1 - d[f, 1] * x0)
        scale = 1.0 / (max(math.sqrt(n0 * n0 + n1 * n1 + n2 * n2), scale_floor) * gravity_norm)
        facet_scale[f] = scale
        sigma = (scale if facet_scaling else 1.0) if used[f] else 0.0
        for j in range(3):
            z[j] = x_bar[f, j]
            z[3 + j] = a_bar[f, j]
        for i in range(2):  # summed as numpy's einsum does (even and odd terms apart): the same rounding
            even = minus[f, i, 0] * z[0] + minus[f, i, 2] * z[2] + minus[f, i, 4] * z[4]
            odd = minus[f, i, 1] * z[1] + minus[f, i, 3] * z[3] + minus[f, i, 5] * z[5]
            gz[i] = even + odd
        c0 = sigma * (const[f] - (gz[0] * gz[0] + gz[1] * gz[1]))
        row = entries[f]
        for j in range(6):
            c = sigma * (2.0 * (minus[f, 0, j] * gz[0] + minus[f, 1, j] * gz[1]) - lin[f, j])
            data[row[j]] = data[row[19 + j]] = -c / 2.0
        data[row[6]] = data[row[25]] = -0.5
        root = math.sqrt(sigma)
        for i in range(2):
            for j in range(6):
                data[row[7 + 6 * i + j]] = -(root * plus[f, i, j])
        rhs[4 * f] = (c0 + 1.0) / 2.0  # rows 1 and 2 stay 0 (.socp.assemble)
        rhs[4 * f + 3] = (c0 - 1.0) / 2.0

"""The conic rows the methods share: contacts, limits and reach transcribed as cone rows for
:mod:`baloco.conic` (Clarabel's form: s = b - A z in a product of cones).

Every family of rows here is affine in one CoM position per block,
s_m = G_m x_{i_m} + h_m, so that A holds -G_m in the columns of x_{i_m} and
b holds h_m; each method only says where x_i's columns are.

- friction cones ||T (x_i - c)|| <= mu' n . (x_i - c), mu' = mu (1 - friction_margin);
- linear rows a . x_i <= b (a robot's kinematic limits on the CoM, :class:`~baloco.model.ComLimits`);
- normal rows n . x_i >= offset (points with no friction limit, or a distance from a surface);
- reach limits ||x_i - p|| <= r (1 - margin).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ..conic import nonnegative, second_order
from ..model.geometry import tangent_bases


@dataclass(frozen=True)
class ConeRows:
    """Rows s_m = G_m x_{i_m} + h_m, one block of r rows per entry m.

    Attributes:
        samples: Sample i_m of each block ``(m,)``.
        coefficients: G ``(m, r, 3)``.
        offsets: h ``(m, r)``.
        structure: Which entries of each G are stored in A ``(r, 3)``.
        second_order: Each block is one second-order cone of r rows; else
            every row is a non-negative one.
    """

    samples: NDArray[np.int64]
    coefficients: NDArray[np.float64]
    offsets: NDArray[np.float64]
    structure: NDArray[np.bool_]
    second_order: bool

    @property
    def num_blocks(self) -> int:
        """m."""
        return len(self.samples)

    @property
    def num_rows(self) -> int:
        """m r."""
        return int(self.offsets.size)

    def cones(self) -> list[Any]:
        """Clarabel's cones of these rows."""
        if self.second_order:
            return second_order((self.coefficients.shape[1],) * self.num_blocks)
        return nonnegative(self.num_rows)

    def entries(self, columns: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]:
        """Rows (from 0), columns and values of A = -G, with ``columns[m]`` the three columns of x_{i_m}."""
        rows, axis, values = self._stored
        cols = np.asarray(columns, dtype=np.int64).take(axis, axis=1).reshape(-1)  # take: faster than indexing
        return rows, cols, values

    @cached_property
    def _stored(self) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]:
        """The rows (from 0) and values of the stored entries of A = -G and the axis of each block's, read-only
        (computed once per object: a solve's layouts share one for the same points,
        :class:`~.fppsca.socp.ConeRowBank`)."""
        m, r, _ = self.coefficients.shape
        stored = np.flatnonzero(self.structure)  # block by block, in G's (row, axis) order
        row, axis = np.divmod(stored, 3)
        rows = (r * np.arange(m, dtype=np.int64)[:, None] + row).ravel()
        values = -self.coefficients.reshape(m, 3 * r).take(stored, axis=1).ravel()
        for part in (rows, axis, values):
            part.flags.writeable = False
        return rows, axis, values

    def matrix(self, columns: NDArray[np.int64], num_columns: int) -> sp.csc_matrix:
        """A = -G as a sparse ``(m r, num_columns)`` block."""
        rows, cols, values = self.entries(columns)
        return sp.csc_matrix((values, (rows, cols)), shape=(self.num_rows, num_columns))


def friction_cones(
    samples: NDArray[np.int64],
    points: NDArray[np.float64],
    normals: NDArray[np.float64],
    friction: NDArray[np.float64],
    friction_margin: float,
) -> ConeRows:
    """x_i - c in the friction cone of each point c: ||T (x_i - c)|| <= mu (1 - margin) n . (x_i - c), 3 rows each."""
    mu = friction * (1.0 - friction_margin)
    basis = np.concatenate([(mu[:, None] * normals)[:, None, :], tangent_bases(normals)], axis=1)  # (m, 3, 3)
    offsets = -np.einsum("mrd,md->mr", basis, points)
    return ConeRows(samples, basis, offsets, np.ones((3, 3), dtype=bool), second_order=True)


def linear_rows(samples: NDArray[np.int64], normals: NDArray[np.float64], bounds: NDArray[np.float64]) -> ConeRows:
    """a . x_i <= b for rows a ``(m, 3)`` and bounds b ``(m,)`` on the CoM of samples i ``(m,)``, one non-negative
    row each."""
    return ConeRows(samples, -normals[:, None, :], bounds[:, None], np.ones((1, 3), dtype=bool), second_order=False)


def normal_rows(samples: NDArray[np.int64], normals: NDArray[np.float64], offsets: NDArray[np.float64]) -> ConeRows:
    """n . x_i >= offset, one non-negative row each."""
    return linear_rows(samples, -normals, -offsets)


def reach_rows(
    samples: NDArray[np.int64],
    centers: NDArray[np.float64],
    radii: NDArray[np.float64],
    margin: float = 0.0,
    dense: bool = False,
) -> ConeRows:
    """||x_i - p|| <= r (1 - margin), 4 rows each (the first is the constant radius).

    ``dense`` stores all 12 coefficients of each block, zeros included, rather
    than the 3 ones: the stored pattern steers Clarabel's factorisation order,
    hence its round-off, and aqp's results are those of the dense pattern.
    """
    m = len(samples)
    coefficients = np.zeros((m, 4, 3))
    coefficients[:, 1:, :] = np.eye(3)
    offsets = np.concatenate([radii[:, None] * (1 - margin), -centers], axis=1).reshape(m, 4)
    structure = (
        np.ones((4, 3), dtype=bool) if dense else np.vstack([np.zeros((1, 3), dtype=bool), np.eye(3, dtype=bool)])
    )
    return ConeRows(samples, coefficients, offsets, structure, second_order=True)

"""The columns of the FPP-SCA subproblem's SOCP (:class:`Layout`) and its rows that do not change with the
iterate: the exact integrator, the objective, the final state, the CoM limits and the facets at a fixed x_0
(assembled with the facet cones by :func:`.socp.assemble`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property, lru_cache

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ...model import ComLimits
from ..rows import ConeRows, linear_rows
from .facets import Facets
from .pattern import patterned
from .problem import FppscaProblem

MIN_FACET_NORM = 1e-4  # [m^2] floor of |w_k x w_l| in the constraint scale, for a CoM near a facet's edge


@dataclass
class Layout:
    """Columns of the SOCP: positions and accelerations of samples 1..K, and the facet slacks.

    Sample 0's position and velocity are fixed by the scenario, so they have no
    columns; v and j have none either, since the exact integrator ties x and a
    directly (see :func:`.socp.assemble`). The columns are ordered sample by sample
    (x_i, a_i, the slacks of sample i's facets). ``x`` and ``a`` are ``(K+1, 3)`` column indices (-1 in
    row 0), ``s`` one per facet slot, ``sample`` the sample of every column (a slack its facet's). With a
    free start (:func:`Layout.of` with ``start_facets``) sample 0 comes first with a_0 and the slacks
    ``start_s`` of its facets, linear in a_0.
    """

    k: int
    num_facets: int
    x: NDArray[np.int64]
    a: NDArray[np.int64]
    s: NDArray[np.int64]
    start_s: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    sample: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, dtype=np.int64))  # of every column

    @classmethod
    def of(cls, slots: NDArray[np.int64], start_facets: int | None = None) -> Layout:
        """The layout of ``slots`` facet slots per sample (``(K+1,)``, none at row 0).

        ``start_facets``: ``None`` for a fixed a_0; else a_0 has columns, followed
        by that many slacks of the facets at x_0.
        """
        k = len(slots) - 1
        head = 0 if start_facets is None else 3 + start_facets
        width = np.concatenate([[head], 6 + slots[1:]])
        start = np.cumsum(width) - width  # first column of each sample
        x = np.full((k + 1, 3), -1, dtype=np.int64)
        a = np.full((k + 1, 3), -1, dtype=np.int64)
        x[1:] = start[1:, None] + np.arange(3)
        a[1:] = start[1:, None] + 3 + np.arange(3)
        start_s = np.zeros(0, dtype=np.int64)
        if start_facets is not None:
            a[0] = np.arange(3)
            start_s = 3 + np.arange(start_facets, dtype=np.int64)
        sample = np.repeat(np.arange(k + 1), slots)
        within = np.arange(len(sample)) - (np.cumsum(slots) - slots)[sample]
        stage = np.repeat(np.arange(k + 1), width)
        stage.flags.writeable = False  # shared by every solve of the layout (its KKT structure's key)
        return cls(k, len(sample), x, a, start[sample] + 6 + within, start_s, stage)

    @classmethod
    def shared(cls, slots: NDArray[np.int64], start_facets: int | None = None) -> Layout:
        """:meth:`of`, one object for the same slots among the last few (no solve changes a layout)."""
        return _shared_layout(np.asarray(slots, dtype=np.int64).tobytes(), start_facets)

    @cached_property
    def free_start(self) -> bool:
        """Whether a_0 is a decision (has columns)."""
        return bool(self.a[0, 0] >= 0)

    @cached_property
    def size(self) -> int:
        """Number of columns."""
        return 6 * self.k + self.num_facets + (3 + len(self.start_s) if self.free_start else 0)

    @cached_property
    def facet_sample(self) -> NDArray[np.int64]:
        """The sample of every facet slot, read-only."""
        sample = self.sample[self.s]
        sample.flags.writeable = False
        return sample

    @cached_property
    def slack_columns(self) -> NDArray[np.bool_]:
        """Which columns are facet slacks, read-only (shared by every solve of the layout)."""
        slack = np.zeros(self.size, dtype=bool)
        slack[self.s] = True
        slack[self.start_s] = True
        slack.flags.writeable = False
        return slack

    @cached_property
    def objective_entries(self) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        """Rows and columns of the upper triangle of P (:func:`objective_terms`), in the order of its values: the
        positions, the accelerations and the slacks on the diagonal, a_i a_{i+1} (i >= 1), then with a free
        start a_0 a_0, a_0 a_1 and the start slacks."""
        rows = [self.x[1:].ravel(), self.a[1:].ravel(), self.s]
        cols = [self.x[1:].ravel(), self.a[1:].ravel(), self.s]
        if self.k >= 2:
            first, second = self.a[1:-1].ravel(), self.a[2:].ravel()
            rows.append(np.minimum(first, second))
            cols.append(np.maximum(first, second))
        if self.free_start:
            rows += [self.a[0], self.a[0], self.start_s]
            cols += [self.a[0], self.a[1], self.start_s]
        entries = np.concatenate(rows), np.concatenate(cols)
        for part in entries:
            part.setflags(write=False)  # shared by every solve of the layout
        return entries

    def start_acceleration(self, solution: NDArray[np.float64], fixed: NDArray[np.float64]) -> NDArray[np.float64]:
        """a_0 of a solution: its columns with a free start, else ``fixed``."""
        return np.asarray(solution[self.a[0]]) if self.free_start else fixed

    def jerk(
        self, solution: NDArray[np.float64], initial_acceleration: NDArray[np.float64], dt: float
    ) -> NDArray[np.float64]:
        """The jerks ``(K, 3)`` of a solution: j_i = (a_{i+1} - a_i) / dt (a_0 from the solution if free)."""
        acc = solution[self.a]
        acc[0] = self.start_acceleration(solution, initial_acceleration)
        return np.asarray((acc[1:] - acc[:-1]) / dt)

    def slacks(self, solution: NDArray[np.float64]) -> NDArray[np.float64]:
        """The facet slacks of a solution, clipped at 0."""
        return np.maximum(solution[self.s], 0.0)

    def start_slacks(self, solution: NDArray[np.float64]) -> NDArray[np.float64]:
        """The slacks of the facets at x_0 (free start), clipped at 0."""
        return np.maximum(solution[self.start_s], 0.0)


@lru_cache(maxsize=16)
def _shared_layout(slots: bytes, start_facets: int | None) -> Layout:
    """:meth:`Layout.of` of the slots given as their int64 bytes."""
    return Layout.of(np.frombuffer(slots, dtype=np.int64).copy(), start_facets)


def limit_rows(p: FppscaProblem, com_limits: ComLimits) -> ConeRows:
    """The linear CoM limits A_i x_i <= b_i of the free samples 1..K, one non-negative row each.

    Raises:
        OptionError: when ``com_limits`` has not one constraint per sample.
    """
    com_limits.check_samples(p.num_intervals + 1)
    return linear_rows(*com_limits.stacked(first=1))


def final_state_rows(
    p: FppscaProblem, lay: Layout
) -> list[tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]]:
    """Equalities v_K = vf and a_K = af when the scenario requires them: (rows from 0, columns, values, rhs).

    With a piecewise-linear acceleration, v_K = v_0 + dt (a_0 / 2 + a_1 + ... + a_{K-1} + a_K / 2).
    """
    out = []
    k, dt = p.num_intervals, p.scenario.dt
    axes = np.arange(3)
    if p.scenario.final_velocity is not None:
        weights = np.full(k + 1, dt)
        weights[0] = weights[k] = dt / 2
        first = 0 if lay.free_start else 1
        samples = np.arange(first, k + 1)
        rows = np.repeat(axes, len(samples))
        cols = lay.a[samples].T.ravel()
        vals = np.tile(weights[samples], 3)
        target = p.scenario.final_velocity - p.initial_state[1]
        if not lay.free_start:
            target = target - weights[0] * p.initial_state[2]
        out.append((rows, cols, vals, target))
    if p.scenario.final_acceleration is not None:
        out.append((axes, lay.a[k], np.ones(3), p.scenario.final_acceleration.copy()))
    return out


def start_facet_rows(
    p: FppscaProblem, lay: Layout, start: Facets
) -> tuple[tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]], NDArray[np.float64]]:
    """Non-negative rows sigma_k n_k . (g - a_0) + s_k >= 0 of the facets at the fixed x_0 (a free start).

    With x_0 fixed the facet normals n_k = e_k + d_k x x_0 are constants, so
    the balance of sample 0 is linear in a_0 and needs no restriction; sigma_k
    = 1 / (|n_k| |g|) makes s_k a fraction of |g|, as ``scaling='facet'`` does
    for the other samples. Returns (rows from 0, columns, values) and the
    right-hand side.
    """
    normals = start.normals(p.initial_state[0])
    sigma = 1.0 / (np.maximum(np.linalg.norm(normals, axis=1), MIN_FACET_NORM) * float(np.linalg.norm(p.gravity)))
    m = start.size
    rows, cols = _start_facet_pattern(m)  # with a free start a_0 is columns 0..2, its slacks the next m
    vals = np.concatenate([(sigma[:, None] * normals).ravel(), np.full(m, -1.0)])
    return (rows, cols, vals), sigma * (normals @ p.gravity)


@lru_cache(maxsize=16)
def _start_facet_pattern(m: int) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Rows and columns of :func:`start_facet_rows`' ``m`` facets in any free-start :class:`Layout`, read-only."""
    index = np.arange(m)
    rows = np.concatenate([np.repeat(index, 3), index])
    cols = np.concatenate([np.tile(np.arange(3), m), 3 + index])
    for part in (rows, cols):
        part.setflags(write=False)  # shared by every layout's call
    return rows, cols


def dynamics_entries(
    p: FppscaProblem, lay: Layout
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
    """Rows, columns, values and right-hand side of the exact integrator's 3K equalities.

    With a piecewise-linear acceleration (jerk j_i = (a_{i+1} - a_i) / dt)
    the triple integrator is, eliminating v:
    x_1 = x_0 + dt v_0 + dt^2 (a_0/3 + a_1/6) and
    x_{i+2} - 2 x_{i+1} + x_i = dt^2 (a_i + 4 a_{i+1} + a_{i+2}) / 6 for
    i = 0..K-2; the terms of the fixed sample 0 are on the right-hand side
    (a_0's on the left with a free start).
    """
    k, dt = p.num_intervals, p.scenario.dt
    x0, v0, a0 = p.initial_state
    if lay.free_start:
        a0 = np.zeros(3)
    h = dt * dt / 6.0
    rows, places, vals = _dynamics_pattern(k, h, lay.free_start)
    rhs = [x0 + dt * v0 + 2.0 * h * a0]
    if k >= 2:
        rhs += [-x0 + h * a0, np.zeros(3 * (k - 2))]
    return rows, np.concatenate([lay.x.ravel(), lay.a.ravel()])[places], vals, np.concatenate(rhs)


@lru_cache(maxsize=16)
def _dynamics_pattern(
    k: int, h: float, free_start: bool
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]:
    """Rows, columns and values of :func:`dynamics_entries` (``h`` = dt^2 / 6), a column given as its place in
    the concatenated ``x`` and ``a`` of any :class:`Layout` of K samples: the same for every layout."""
    places = np.arange(6 * (k + 1), dtype=np.int64).reshape(2, k + 1, 3)
    x, a = places[0].copy(), places[1].copy()
    x[0] = -1
    if not free_start:
        a[0] = -1
    axes = np.arange(3)
    rows, cols, vals = [axes, axes], [x[1], a[1]], [np.ones(3), np.full(3, -h)]
    if free_start:
        rows, cols, vals = [*rows, axes], [*cols, a[0]], [*vals, np.full(3, -2.0 * h)]
    if k >= 2:
        # Equation 1 + i ties samples i, i+1, i+2 (i = 0..K-2); sample 0 has no columns (but a_0 with a free start).
        equation = np.broadcast_to((3 + 3 * np.arange(k - 1))[:, None, None] + axes, (k - 1, 3, 3))
        sample = np.arange(k - 1)[:, None] + np.arange(3)  # (K-1, 3): samples i, i+1, i+2
        x_cols, a_cols = x[sample], a[sample]  # (K-1, 3 samples, 3 axes)
        x_vals = np.broadcast_to(np.array([1.0, -2.0, 1.0])[None, :, None], x_cols.shape)
        a_vals = np.broadcast_to(np.array([-h, -4.0 * h, -h])[None, :, None], a_cols.shape)
        has_x, has_a = x_cols >= 0, a_cols >= 0
        rows += [equation[has_x], equation[has_a]]
        cols += [x_cols[has_x], a_cols[has_a]]
        vals += [x_vals[has_x], a_vals[has_a]]
    pattern = (np.concatenate(rows).astype(np.int64), np.concatenate(cols), np.concatenate(vals))
    for part in pattern:
        part.setflags(write=False)  # shared by every layout's call
    return pattern


def dynamics(p: FppscaProblem, lay: Layout) -> tuple[sp.csc_matrix, NDArray[np.float64]]:
    """The exact integrator's equalities as a sparse matrix and right-hand side."""
    rows, cols, vals, rhs = dynamics_entries(p, lay)
    return sp.csc_matrix((vals, (rows, cols)), shape=(len(rhs), lay.size)), rhs


def objective_terms(p: FppscaProblem, lay: Layout) -> tuple[sp.csc_matrix, NDArray[np.float64]]:
    """Upper triangle of P and q with J2 + lambda sum s^2 = z'Pz/2 + q'z + constant.

    Q2 |j_i|^2 = (Q2/dt^2) |a_{i+1} - a_i|^2: a tridiagonal Hessian per axis
    over a_1..a_K (a_0..a_K with a free start, plus the boundary jerk from the
    previous command when the problem has one).
    """
    k = p.num_intervals
    w = p.jerk / (p.scenario.dt * p.scenario.dt)
    # The values in the order of objective_entries: x_i, a_i (4w, the last 2w), slacks; a_i a_{i+1}; free start.
    runs = [(3 * k, 2.0 * p.tracking), (3 * (k - 1), 4.0 * w), (3, 2.0 * w), (lay.num_facets, 2.0 * p.slack)]
    if k >= 2:
        runs.append((3 * (k - 1), -2.0 * w))
    if lay.free_start:
        anchored = p.previous_acceleration is not None  # the jerk from the previous command to a_0
        runs += [(3, (4.0 if anchored else 2.0) * w), (3, -2.0 * w), (len(lay.start_s), 2.0 * p.slack)]
    rows_p, cols_p = lay.objective_entries
    values = np.empty(len(rows_p))
    first = 0
    for count, value in runs:
        values[first : first + count] = value
        first += count
    key = ("objective", lay.k, lay.num_facets, len(lay.start_s), lay.free_start)
    hessian, _, _ = patterned(rows_p, cols_p, values, (lay.size, lay.size), key)
    gradient = np.zeros(lay.size)
    gradient[lay.x[1:].ravel()] = -2.0 * p.tracking * p.reference[1:].ravel()
    if not lay.free_start:
        gradient[lay.a[1]] = -2.0 * w * p.initial_state[2]
    elif p.previous_acceleration is not None:
        gradient[lay.a[0]] = -2.0 * w * p.previous_acceleration
    return hessian, gradient

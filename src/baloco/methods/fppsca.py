"""Section 4 method: CoM jerk MPC with balance as non-convex quadratic constraints, by FPP-SCA.

Problem (13) of the paper on the samples t_i = i dt of a scenario:

    min_j  J2 = sum_{i=1}^K Q1 |x_i - x_r(t_i)|^2 + sum_{i=0}^{K-1} Q2 |j_i|^2
    s.t.   (x, v, a)_{i+1} = A (x, v, a)_i + B j_i        (exact triple integrator)
           (x, v, a)_0 = the scenario's initial state
           |a_i|_inf <= a_max,  a_i = g at samples with no contact,
           x_i - c in the friction cone of every active point c, n . (x_i - c) >= d_min,
           (e_k + d_k x x_i) . (g - a_i) >= 0 for every facet k of the sample's cone (eq. 12).

Each facet inequality is u' A_k u + q_k' u <= b_k in u = (x_i, a_i), with A_k
indefinite (rank 4: eigenvalues +-|d_k|/2). FPP-SCA (eqs. 14-15, Mehanna et
al. 2015) splits A_k = A_k+ + A_k- on that 6-entry block, keeps the convex
part, replaces the concave part by its tangent at the previous iterate z (an
upper bound, so the convex set is inside the non-convex one), adds a slack
s_k >= 0 penalised by lambda s_k^2, and repeats. Each subproblem is a sparse
SOCP solved by Clarabel; its sparsity is built once and only the numbers are
updated between subproblems. See docs/fppsca.md.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

import clarabel
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from ..balance import judge
from ..exceptions import OptionError, ScenarioError
from ..model import ContactSet, Scenario
from ..model.contacts import reach_limits
from ..model.geometry import convex_hull_ccw, tangent_bases
from ..trajectory import Discretization, Iteration, Termination, Trajectory
from ..trajectory.integrator import Prediction, integrate, prediction
from . import aqp
from .facets import Facets, PaperFacetsError, facet_quadratic, hull_facets, no_facets, paper_facets

METHOD = "fppsca"
FacetConstruction = Literal["hull", "paper"]
GUESSES = ("reference", "tracking", "zero", "aqp")
MIN_FACET_NORM = 1e-4  # [m^2] floor of |w_k x w_l| in the constraint scale, for a CoM near a facet's edge
_ROWS_PER_FACET = 4
_SOLVED = ("Solved", "AlmostSolved")


@dataclass(frozen=True)
class FppscaOptions:
    """Options of the FPP-SCA method (keyword arguments of ``baloco.solve``).

    Attributes:
        subproblems: Largest number of convex subproblems (the paper: 5).
        facets: ``hull`` (general construction, any contacts) or ``paper``
            (4 corners / toe-heel points, one or two rectangular supports only).
        initial_guess: First iterate z0: ``reference`` (the reference
            positions at rest), ``tracking`` (the jerk minimising J2 with no
            constraint), ``zero`` (zero jerk, the paper's z0 = 0), ``aqp`` (the
            Section 3 solution) or an array of jerks ``(K, 3)`` [m/s^3].
        slack_tolerance: Slacks at or below this count as vanished (scaled
            units: a violation of the facet by this fraction of |g|).
        objective_tolerance: Relative change of J2 counted as settled.
        min_normal_distance: Smallest distance of the CoM from each contact's
            surface along its normal [m].
        friction_margin: Relative tightening of the friction coefficients, so
            that the result lies strictly inside the cones the check uses.
        slack_weight: lambda; default the scenario's ``weights.slack``.
        scaling: ``facet`` divides each triple product by |w_k x w_l| |g| at
            the iterate, so that a slack is the violation as a fraction of |g|
            in every scenario; ``none`` keeps the paper's raw products [m^3/s^2].
        progress: Called after every subproblem with its record.
    """

    subproblems: int = 5
    facets: FacetConstruction = "hull"
    initial_guess: str | NDArray[np.float64] = "reference"
    slack_tolerance: float = 1e-4
    objective_tolerance: float = 1e-3
    min_normal_distance: float = 0.1
    friction_margin: float = 1e-3
    slack_weight: float | None = None
    scaling: Literal["facet", "none"] = "facet"
    progress: Callable[[Iteration], None] | None = None

    def __post_init__(self) -> None:
        if isinstance(self.subproblems, bool) or not isinstance(self.subproblems, int) or self.subproblems < 1:
            raise OptionError("subproblems", f"expected a positive integer, got {self.subproblems!r}")
        if self.facets not in ("hull", "paper"):
            raise OptionError("facets", f"expected 'hull' or 'paper', got {self.facets!r}")
        if isinstance(self.initial_guess, str) and self.initial_guess not in GUESSES:
            raise OptionError("initial_guess", f"expected one of {', '.join(GUESSES)} or a (K, 3) jerk array")
        for name in ("slack_tolerance", "objective_tolerance"):
            if not getattr(self, name) > 0:
                raise OptionError(name, f"expected a positive number, got {getattr(self, name)!r}")
        if not self.min_normal_distance >= 0:
            raise OptionError("min_normal_distance", f"expected metres >= 0, got {self.min_normal_distance!r}")
        if not 0 <= self.friction_margin < 1:
            raise OptionError("friction_margin", f"expected a number in [0, 1), got {self.friction_margin!r}")
        if self.scaling not in ("facet", "none"):
            raise OptionError("scaling", f"expected 'facet' or 'none', got {self.scaling!r}")
        if self.slack_weight is not None and not self.slack_weight > 0:
            raise OptionError("slack_weight", f"expected a positive number, got {self.slack_weight!r}")


@dataclass(frozen=True)
class FppscaProblem:
    """Problem (13) of a scenario transcribed into arrays, built once.

    Attributes:
        scenario: The scenario.
        initial_state: Rows x0, v0, a0 ``(3, 3)``.
        reference: Reference CoM x_r(t_i) at every sample ``(K+1, 3)`` [m].
        flight: Samples with no active contact ``(K+1,)``.
        tracking: Q1.
        jerk: Q2.
        slack: lambda.
    """

    scenario: Scenario
    initial_state: NDArray[np.float64]
    reference: NDArray[np.float64]
    flight: NDArray[np.bool_]
    tracking: float
    jerk: float
    slack: float

    @property
    def num_intervals(self) -> int:
        """K."""
        return self.scenario.num_intervals

    @property
    def prediction(self) -> Prediction:
        """Stacked triple-integrator matrices (dense, ``(K+1, K)`` each: built on demand, not used by the solver)."""
        return prediction(self.scenario.dt, self.num_intervals)

    @property
    def gravity(self) -> NDArray[np.float64]:
        """g [m/s^2]."""
        return self.scenario.gravity

    def objective(self, com: NDArray[np.float64], jerk: NDArray[np.float64]) -> float:
        """J2 of positions ``(K+1, 3)`` and jerks ``(K, 3)``."""
        error = com[1:] - self.reference[1:]
        return float(self.tracking * np.sum(error * error) + self.jerk * np.sum(jerk * jerk))

    def states(self, jerk: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Exact x, v, a ``(K+1, 3)`` from the initial state and ``jerk``."""
        return integrate(self.initial_state, jerk, self.scenario.dt)


def reference_positions(scenario: Scenario) -> NDArray[np.float64]:
    """x_r(t_i) at every sample: the scenario's reference, else the line from x0 to xf.

    Raises:
        ScenarioError: when the scenario has neither a reference nor a final position.
    """
    positions = scenario.target(scenario.times)
    if positions is None:
        raise ScenarioError(
            scenario.source, "reference", "method fppsca needs a reference (or com.final_position for a straight line)"
        )
    return positions


def build(scenario: Scenario, slack_weight: float | None = None) -> FppscaProblem:
    """Transcribe ``scenario`` into an :class:`FppscaProblem`.

    Raises:
        ScenarioError: without a reference or final position, or when a flight
            sample needs a = g beyond ``com.max_acceleration``.
    """
    reference = reference_positions(scenario)
    flight = np.array([s.is_flight for s in scenario.contact_sets], dtype=bool)
    if flight[1:].any() and float(np.abs(scenario.gravity).max()) > scenario.max_acceleration:
        raise ScenarioError(
            scenario.source,
            "com.max_acceleration",
            f"expected at least |g| component {np.abs(scenario.gravity).max():g} m/s^2: the scenario has flight "
            "samples, where a = g",
        )
    initial = np.stack([scenario.initial_position, scenario.initial_velocity, scenario.initial_acceleration])
    return FppscaProblem(
        scenario=scenario,
        initial_state=initial,
        reference=reference,
        flight=flight,
        tracking=scenario.weights.tracking,
        jerk=scenario.weights.jerk,
        slack=scenario.weights.slack if slack_weight is None else float(slack_weight),
    )


def _settings(fast: bool) -> Any:
    """Clarabel's settings: quiet, presolve off (so that data updates are allowed); ``fast`` see ``_solve_sub``."""
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.presolve_enable = False
    if fast:
        settings.iterative_refinement_enable = False
        settings.equilibrate_enable = False
    return settings


def split_quadratic(a: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Factors of A = A+ + A- for a stack of symmetric blocks ``(n, m, m)``: A+ = F'F, A- = -G'G.

    Eigen-decomposition of each small block; F holds the positive part and G
    the negative part, ``(n, m, m)`` each (rows of zero where an eigenvalue has
    the other sign, so that every block keeps the same shape).
    """
    values, vectors = np.linalg.eigh(a)
    positive = np.sqrt(np.clip(values, 0.0, None))
    negative = np.sqrt(np.clip(-values, 0.0, None))
    vt = np.transpose(vectors, (0, 2, 1))
    return positive[:, :, None] * vt, negative[:, :, None] * vt


@dataclass
class _Layout:
    """Columns of the SOCP: positions and accelerations of samples 1..K, and the facet slacks.

    Sample 0 is fixed by the scenario, so it has no columns; v and j have none
    either, since the exact integrator ties x and a directly (see
    :meth:`FppscaSolver._build`). The columns are ordered sample by sample
    (x_i, a_i, the slacks of sample i's facets). ``x`` and ``a`` are
    ``(K+1, 3)`` column indices (-1 in row 0), ``s`` one per facet slot.
    """

    k: int
    num_facets: int
    x: NDArray[np.int64]
    a: NDArray[np.int64]
    s: NDArray[np.int64]

    @classmethod
    def of(cls, slots: NDArray[np.int64]) -> _Layout:
        """The layout of ``slots`` facet slots per sample (``(K+1,)``, none at row 0)."""
        k = len(slots) - 1
        width = np.concatenate([[0], 6 + slots[1:]])
        start = np.cumsum(width) - width  # first column of each sample (row 0: unused)
        x = np.full((k + 1, 3), -1, dtype=np.int64)
        a = np.full((k + 1, 3), -1, dtype=np.int64)
        x[1:] = start[1:, None] + np.arange(3)
        a[1:] = start[1:, None] + 3 + np.arange(3)
        sample = np.repeat(np.arange(k + 1), slots)
        within = np.arange(len(sample)) - (np.cumsum(slots) - slots)[sample]
        return cls(k, len(sample), x, a, start[sample] + 6 + within)

    @property
    def size(self) -> int:
        """Number of columns."""
        return 6 * self.k + self.num_facets

    def jerk(
        self, solution: NDArray[np.float64], initial_acceleration: NDArray[np.float64], dt: float
    ) -> NDArray[np.float64]:
        """The jerks ``(K, 3)`` of a solution: j_i = (a_{i+1} - a_i) / dt."""
        acc = np.vstack([initial_acceleration[None, :], solution[self.a[1:]]])
        return np.asarray(np.diff(acc, axis=0) / dt)

    def slacks(self, solution: NDArray[np.float64]) -> NDArray[np.float64]:
        """The facet slacks of a solution, clipped at 0."""
        return np.clip(solution[self.s], 0.0, None)


@dataclass
class _Subproblem:
    """Clarabel data of one facet layout; only numbers change between subproblems."""

    layout: _Layout
    slots: NDArray[np.int64]  # facet slots per sample (K+1,)
    facet_sample: NDArray[np.int64]  # sample of each facet slot
    p: sp.csc_matrix
    q: NDArray[np.float64]
    a: sp.csc_matrix
    b: NDArray[np.float64]
    cones: list[Any]
    facet_entries: NDArray[np.int64]  # positions in a.data of the facet blocks, (F, 26)
    facet_row0: int
    solver: Any = None


@dataclass
class FppscaSolver:
    """Successive convex restrictions of an :class:`FppscaProblem`."""

    problem: FppscaProblem
    options: FppscaOptions = field(default_factory=FppscaOptions)
    builds: int = 0
    planes: dict[int, tuple[NDArray[np.float64], NDArray[np.float64]] | None] = field(default_factory=dict)
    coplanar_facets: dict[int, Facets] = field(default_factory=dict)

    # -- facets ------------------------------------------------------------------------------

    def facets(self, com: NDArray[np.float64]) -> list[Facets]:
        """Facets of every sample at CoM positions ``com`` ``(K+1, 3)``; row 0 (fixed) gets none."""
        p = self.problem
        out: list[Facets] = [no_facets("flight")]
        cache = self.coplanar_facets
        for i in range(1, p.num_intervals + 1):
            contacts = p.scenario.contact_sets[i]
            if contacts.is_flight:
                out.append(no_facets("flight"))
                continue
            if self.options.facets == "paper":
                try:
                    out.append(paper_facets(contacts, com[i], p.gravity))
                except PaperFacetsError as exc:
                    raise OptionError("facets", f"at t = {p.scenario.times[i]:g} s {exc}; use facets='hull'") from None
                continue
            key = id(contacts)
            if key not in self.planes:
                self.planes[key] = contact_plane(contacts)
            plane = self.planes[key]
            height = 0.0 if plane is None else float((com[i] - plane[0]) @ plane[1])
            if abs(height) > 1e-6:
                key = 2 * key + int(height > 0)
                if key not in cache:
                    cache[key] = hull_facets(contacts.points, com[i], p.gravity)
                out.append(cache[key])
            else:
                out.append(hull_facets(contacts.points, com[i], p.gravity))
        return out

    # -- SOCP assembly -----------------------------------------------------------------------

    def _build(self, slots: NDArray[np.int64]) -> _Subproblem:
        """Sparsity and constant numbers of the subproblem with ``slots`` facets per sample."""
        p, opt = self.problem, self.options
        k = p.num_intervals
        lay = _Layout.of(slots)
        rows: list[NDArray[np.int64]] = []
        cols: list[NDArray[np.int64]] = []
        vals: list[NDArray[np.float64]] = []
        rhs: list[NDArray[np.float64]] = []
        row = 0

        def add(r: NDArray[np.int64], c: NDArray[np.int64], v: NDArray[np.float64] | float) -> None:
            r, c = np.broadcast_arrays(np.asarray(r, dtype=np.int64), np.asarray(c, dtype=np.int64))
            rows.append(r.ravel())
            cols.append(c.ravel())
            vals.append(np.broadcast_to(np.asarray(v, dtype=float), r.shape).ravel())

        # Zero cone: the dynamics, then a = g in flight.
        dyn_rows, dyn_cols, dyn_vals, dyn_rhs = self._dynamics_entries(lay)
        add(dyn_rows, dyn_cols, dyn_vals)
        rhs.append(dyn_rhs)
        row += len(dyn_rhs)
        flight = np.flatnonzero(p.flight[1:]) + 1
        add(row + 3 * np.arange(len(flight))[:, None] + np.arange(3), lay.a[flight], 1.0)
        rhs.append(np.tile(p.gravity, len(flight)))
        row += 3 * len(flight)
        zero_rows = row
        # Nonnegative cone: |a| <= a_max, normal distance, slacks.
        accel = lay.a[1:].ravel()
        add(row + np.arange(3 * k), accel, 1.0)
        add(row + 3 * k + np.arange(3 * k), accel, -1.0)
        rhs.append(np.full(6 * k, p.scenario.max_acceleration))
        row += 6 * k
        distance, friction_cones = _point_constraints(p.scenario.contact_sets)
        samples, normals, offsets = distance
        n_dist = len(samples)
        add(row + np.arange(n_dist)[:, None], lay.x[samples], -normals)
        rhs.append(-offsets - opt.min_normal_distance)
        row += n_dist
        add(row + np.arange(lay.num_facets), lay.s, -1.0)
        rhs.append(np.zeros(lay.num_facets))
        row += lay.num_facets
        nonneg_rows = row - zero_rows
        # Second-order cones: friction (3 rows per point with a finite coefficient).
        samples, points, normals, friction = friction_cones
        mu = friction * (1.0 - opt.friction_margin)
        coeff = np.concatenate([(mu[:, None] * normals)[:, None, :], tangent_bases(normals)], axis=1)  # (m, 3, 3)
        n_fric = len(samples)
        r = row + 3 * np.arange(n_fric)[:, None, None] + np.arange(3)[None, :, None]
        add(r, lay.x[samples][:, None, :], -coeff)
        rhs.append(-np.einsum("mrc,mc->mr", coeff, points).ravel())
        row += 3 * n_fric
        # Second-order cones: the optional reach limits ||x_i - p|| <= reach (4 rows each).
        reach_samples, reach_centers, reach_radii = reach_limits(p.scenario.contact_sets, first=1)
        n_reach = len(reach_samples)
        add(row + 4 * np.arange(n_reach)[:, None] + 1 + np.arange(3), lay.x[reach_samples], -1.0)
        rhs.append(np.concatenate([reach_radii[:, None], -reach_centers], axis=1).ravel())
        row += 4 * n_reach
        # Second-order cones of the facets: 4 rows per facet, data filled per subproblem.
        facet_row0 = row
        facet_sample = np.repeat(np.arange(k + 1), slots)
        n_f = lay.num_facets
        block = np.concatenate([lay.x[facet_sample], lay.a[facet_sample]], axis=1)
        slack_col = lay.s[:, None]
        facet_cols = np.concatenate([block, slack_col, block, block, block, slack_col], axis=1)  # (F, 26)
        facet_rows = row + _ROWS_PER_FACET * np.arange(n_f)[:, None] + np.repeat([0, 1, 2, 3], [7, 6, 6, 7])[None, :]
        first_facet = sum(len(v) for v in vals)
        add(facet_rows, facet_cols, 1.0)
        rhs.append(np.zeros(_ROWS_PER_FACET * n_f))
        row += _ROWS_PER_FACET * n_f

        all_rows, all_cols = np.concatenate(rows), np.concatenate(cols)
        order_key = np.arange(1, len(all_rows) + 1, dtype=float)
        pattern = sp.csc_matrix((order_key, (all_rows, all_cols)), shape=(row, lay.size))
        pattern.sort_indices()
        position = np.empty(len(all_rows), dtype=np.int64)
        position[pattern.data.astype(np.int64) - 1] = np.arange(len(all_rows))
        a = pattern.copy()
        a.data = np.concatenate(vals)[pattern.data.astype(np.int64) - 1]
        facet_entries = position[first_facet : first_facet + 26 * n_f].reshape(n_f, 26)

        cones: list[Any] = [clarabel.ZeroConeT(zero_rows), clarabel.NonnegativeConeT(nonneg_rows)]
        cones += [clarabel.SecondOrderConeT(3)] * n_fric
        cones += [clarabel.SecondOrderConeT(4)] * n_reach
        cones += [clarabel.SecondOrderConeT(_ROWS_PER_FACET)] * n_f
        hessian, gradient = self._objective_terms(lay)
        self.builds += 1
        return _Subproblem(
            layout=lay,
            slots=slots.copy(),
            facet_sample=facet_sample,
            p=hessian,
            q=gradient,
            a=a,
            b=np.concatenate(rhs),
            cones=cones,
            facet_entries=facet_entries,
            facet_row0=facet_row0,
        )

    def _dynamics_entries(
        self, lay: _Layout
    ) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
        """Rows, columns, values and right-hand side of the exact integrator's 3K equalities.

        With a piecewise-linear acceleration (jerk j_i = (a_{i+1} - a_i) / dt)
        the triple integrator is, eliminating v:
        x_1 = x_0 + dt v_0 + dt^2 (a_0/3 + a_1/6) and
        x_{i+2} - 2 x_{i+1} + x_i = dt^2 (a_i + 4 a_{i+1} + a_{i+2}) / 6 for
        i = 0..K-2; the terms of the fixed sample 0 are on the right-hand side.
        """
        p = self.problem
        k, dt = p.num_intervals, p.scenario.dt
        x0, v0, a0 = p.initial_state
        h = dt * dt / 6.0
        axes = np.arange(3)
        rows, cols, vals = [axes, axes], [lay.x[1], lay.a[1]], [np.ones(3), np.full(3, -h)]
        rhs = [x0 + dt * v0 + 2.0 * h * a0]
        if k >= 2:
            equation = 3 + 3 * np.arange(k - 1)[:, None] + axes  # (K-1, 3): samples i, i+1, i+2
            for shift, (cx, ca) in enumerate(((1.0, -h), (-2.0, -4.0 * h), (1.0, -h))):
                i = np.arange(1 if shift == 0 else 0, k - 1)  # sample 0 is fixed
                rows += [equation[i].ravel(), equation[i].ravel()]
                cols += [lay.x[i + shift].ravel(), lay.a[i + shift].ravel()]
                vals += [np.full(3 * len(i), cx), np.full(3 * len(i), ca)]
            rhs += [-x0 + h * a0, np.zeros(3 * (k - 2))]
        return np.concatenate(rows), np.concatenate(cols), np.concatenate(vals), np.concatenate(rhs)

    def _dynamics(self, lay: _Layout) -> tuple[sp.csc_matrix, NDArray[np.float64]]:
        """The exact integrator's equalities as a sparse matrix and right-hand side."""
        rows, cols, vals, rhs = self._dynamics_entries(lay)
        return sp.csc_matrix((vals, (rows, cols)), shape=(len(rhs), lay.size)), rhs

    def _objective_terms(self, lay: _Layout) -> tuple[sp.csc_matrix, NDArray[np.float64]]:
        """Upper triangle of P and q with J2 + lambda sum s^2 = z'Pz/2 + q'z + constant.

        Q2 |j_i|^2 = (Q2/dt^2) |a_{i+1} - a_i|^2 with a_0 fixed: a tridiagonal
        Hessian per axis over a_1..a_K.
        """
        p = self.problem
        k = p.num_intervals
        w = p.jerk / (p.scenario.dt * p.scenario.dt)
        a_diag = np.full(k, 4.0 * w)
        a_diag[-1] = 2.0 * w
        rows = [lay.x[1:].ravel(), lay.a[1:].ravel(), lay.s]
        cols = [lay.x[1:].ravel(), lay.a[1:].ravel(), lay.s]
        vals = [
            np.full(3 * k, 2.0 * p.tracking),
            np.repeat(a_diag, 3),
            np.full(lay.num_facets, 2.0 * p.slack),
        ]
        if k >= 2:
            first, second = lay.a[1:-1].ravel(), lay.a[2:].ravel()
            rows.append(np.minimum(first, second))
            cols.append(np.maximum(first, second))
            vals.append(np.full(len(first), -2.0 * w))
        hessian = sp.csc_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(lay.size, lay.size)
        )
        gradient = np.zeros(lay.size)
        gradient[lay.x[1:].ravel()] = -2.0 * p.tracking * p.reference[1:].ravel()
        gradient[lay.a[1]] = -2.0 * w * p.initial_state[2]
        return hessian, gradient

    def _fill(self, sub: _Subproblem, facets: list[Facets], com: NDArray[np.float64], acc: NDArray[np.float64]) -> None:
        """Numbers of the facet cones: restriction (15) about the iterate (``com``, ``acc``)."""
        p = self.problem
        n_f = sub.layout.num_facets
        e = np.zeros((n_f, 3))
        d = np.zeros((n_f, 3))
        start = np.concatenate([[0], np.cumsum(sub.slots)[:-1]])
        for i, fac in enumerate(facets):
            if fac.size:
                e[start[i] : start[i] + fac.size] = fac.offsets
                d[start[i] : start[i] + fac.size] = fac.directions
        used = np.zeros(n_f, dtype=bool)
        for i, fac in enumerate(facets):
            used[start[i] : start[i] + fac.size] = True
        gnorm = float(np.linalg.norm(p.gravity))
        x_bar, a_bar = com[sub.facet_sample], acc[sub.facet_sample]
        normal_norm = np.linalg.norm(e + np.cross(d, x_bar), axis=1)
        scale = 1.0 / (np.maximum(normal_norm, MIN_FACET_NORM) * gnorm) if self.options.scaling == "facet" else 1.0
        sigma = np.where(used, scale, 0.0)
        quad, lin, const = facet_quadratic(e, d, p.gravity)
        f_plus, g_minus = split_quadratic(quad)
        # Eigenvalues are -|d|/2 (twice), 0 (twice), +|d|/2 (twice): each part has rank 2.
        f_plus, g_minus = f_plus[:, 4:, :], g_minus[:, :2, :]
        z = np.concatenate([x_bar, a_bar], axis=1)
        gz = np.einsum("fij,fj->fi", g_minus, z)
        c0 = sigma * (const - np.einsum("fi,fi->f", gz, gz))
        c = sigma[:, None] * (2.0 * np.einsum("fij,fi->fj", g_minus, gz) - lin)
        y = np.sqrt(sigma)[:, None, None] * f_plus  # (F, 2, 6)
        half = np.concatenate([-c / 2.0, np.full((n_f, 1), -0.5)], axis=1)
        values = np.concatenate([half, -y[:, 0, :], -y[:, 1, :], half], axis=1)
        sub.a.data[sub.facet_entries] = values
        rows = sub.facet_row0 + _ROWS_PER_FACET * np.arange(n_f)
        sub.b[rows] = (c0 + 1.0) / 2.0
        sub.b[rows + 1] = 0.0
        sub.b[rows + 2] = 0.0
        sub.b[rows + 3] = (c0 - 1.0) / 2.0

    def _solve_sub(self, sub: _Subproblem) -> tuple[NDArray[np.float64] | None, str]:
        """Solve the subproblem's current numbers; ``(None, why)`` when Clarabel does not solve it.

        The first attempt skips Clarabel's iterative refinement of the KKT
        solves (about 40 % of its time here: the KKT has almost no fill, so
        every pass over it costs as much as the factorisation); the
        termination tolerances are Clarabel's defaults either way. Anything
        but ``Solved`` is solved again from scratch with the default settings
        (refinement on), whose outcome then counts.
        """
        if sub.solver is None:
            sub.solver = clarabel.DefaultSolver(sub.p, sub.q, sub.a, sub.b, sub.cones, _settings(fast=True))
        else:
            sub.solver.update(A=sub.a.data, b=sub.b)
        solution = sub.solver.solve()
        if str(solution.status) != "Solved":
            solution = clarabel.DefaultSolver(sub.p, sub.q, sub.a, sub.b, sub.cones, _settings(fast=False)).solve()
        status = str(solution.status)
        if status not in _SOLVED:
            return None, f"clarabel status {status} after {solution.iterations} iterations"
        return np.asarray(solution.x, dtype=float), status

    # -- iterations --------------------------------------------------------------------------

    def initial_guess(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """First iterate: CoM positions and accelerations ``(K+1, 3)``, and a consistent jerk ``(K, 3)``."""
        p, guess = self.problem, self.options.initial_guess
        k = p.num_intervals
        zero = np.zeros((k, 3))
        if isinstance(guess, str):
            if guess == "zero":
                x, _, a = p.states(zero)
                return x, a, zero
            if guess == "tracking":
                jerk = self._tracking_jerk()
                x, _, a = p.states(jerk)
                return x, a, jerk
            if guess == "aqp":
                return self._aqp_guess()
            com = p.reference.copy()
            com[0] = p.initial_state[0]
            acc = np.where(p.flight[:, None], p.gravity[None, :], 0.0)
            acc[0] = p.initial_state[2]
            return com, acc, zero
        jerk = np.asarray(guess, dtype=float)
        if jerk.shape != (k, 3) or not np.isfinite(jerk).all():
            raise OptionError("initial_guess", f"expected a finite jerk array of shape {(k, 3)}, got {jerk.shape}")
        x, _, a = p.states(jerk)
        return x, a, jerk

    def _tracking_jerk(self) -> NDArray[np.float64]:
        """The jerk minimising J2 with no constraint but the dynamics (a sparse, banded KKT solve)."""
        p = self.problem
        lay = _Layout.of(np.zeros(p.num_intervals + 1, dtype=np.int64))
        hessian, gradient = self._objective_terms(lay)
        dynamics, rhs = self._dynamics(lay)
        hessian = hessian + sp.triu(hessian, k=1).T
        kkt = sp.bmat([[hessian, dynamics.T], [dynamics, None]], format="csc")
        solution = spla.spsolve(kkt, np.concatenate([-gradient, rhs]))
        return lay.jerk(np.asarray(solution[: lay.size]), p.initial_state[2], p.scenario.dt)

    def _aqp_guess(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        p = self.problem
        result = aqp.solve(p.scenario)
        com = result.com.copy()
        acc = np.vstack([result.com_acceleration, result.com_acceleration[-1:]])
        com[0], acc[0] = p.initial_state[0], p.initial_state[2]
        return com, acc, np.zeros((p.num_intervals, 3))

    def run(self) -> Trajectory:
        """Solve by successive convex restrictions, then judge the result with the balance check."""
        p, opt = self.problem, self.options
        clock = time.perf_counter()
        com, acc, jerk = self.initial_guess()
        history: list[Iteration] = []
        facets = self.facets(com)
        slots = np.array([f.size for f in facets], dtype=np.int64)
        sub = self._build(slots)
        termination, message = Termination.SUBPROBLEM_LIMIT, ""
        slacks = np.zeros(sub.layout.num_facets)
        best_jerk: NDArray[np.float64] | None = None
        previous_objective = math.inf
        for _ in range(opt.subproblems):
            tick = time.perf_counter()
            sizes = np.array([f.size for f in facets], dtype=np.int64)
            if (sizes > sub.slots).any():
                sub = self._build(np.maximum(sizes, sub.slots))
            self._fill(sub, facets, com, acc)
            solution, status = self._solve_sub(sub)
            if solution is None:
                termination, message = Termination.SOLVER_FAILED, status
                break
            lay = sub.layout
            jerk = lay.jerk(solution, p.initial_state[2], p.scenario.dt)
            slacks = lay.slacks(solution)
            com, _, acc = p.states(jerk)
            best_jerk = jerk
            objective = p.objective(com, jerk)
            largest = float(slacks.max()) if len(slacks) else 0.0
            new_facets = self.facets(com)
            record = Iteration(objective, largest, time.perf_counter() - tick, "qcqp")
            history.append(record)
            if opt.progress is not None:
                opt.progress(record)
            settled = abs(previous_objective - objective) <= opt.objective_tolerance * max(abs(objective), 1e-12)
            same = all(a.structure == b.structure for a, b in zip(facets, new_facets, strict=True))
            facets, previous_objective = new_facets, objective
            if largest <= opt.slack_tolerance and settled and same:
                termination = Termination.CONVERGED
                break
        if best_jerk is None:
            best_jerk = np.zeros((p.num_intervals, 3))
            if termination is Termination.SOLVER_FAILED:
                message = f"first subproblem failed ({message}); the trajectory is the zero-jerk motion"
        elif termination is Termination.SUBPROBLEM_LIMIT:
            largest = history[-1].max_violation
            message = f"{len(history)} subproblems; largest slack {largest:.3g} (tolerance {opt.slack_tolerance:g})"
        elif termination is Termination.SOLVER_FAILED:
            message = f"subproblem {len(history) + 1} failed ({message}); the trajectory is subproblem {len(history)}'s"
        return judge(p.scenario, self._trajectory(best_jerk, sub, slacks, history, clock, termination, message))

    def _trajectory(
        self,
        jerk: NDArray[np.float64],
        sub: _Subproblem,
        slacks: NDArray[np.float64],
        history: list[Iteration],
        clock: float,
        termination: Termination,
        message: str,
    ) -> Trajectory:
        p = self.problem
        scenario = p.scenario
        com, vel, acc = p.states(jerk)
        sets = scenario.contact_sets
        per_sample = np.zeros(p.num_intervals + 1)
        if len(slacks) == len(sub.facet_sample):
            np.maximum.at(per_sample, sub.facet_sample, slacks)
        return Trajectory.planned(  # multipliers left at zero: judge() fills in the check's
            scenario,
            METHOD,
            Discretization.JERK,
            com=com,
            com_velocity=vel,
            com_acceleration=acc,
            alpha=[np.zeros(s.size) for s in sets],
            iterations=history,
            solve_seconds=time.perf_counter() - clock,
            termination=termination,
            message=message,
            extra={
                "com_jerk": jerk,
                "reference": p.reference,
                "slacks": per_sample,
                "objective": p.objective(com, jerk),
                "facets": self.options.facets,
                "facet_counts": sub.slots,
                "initial_guess": self.options.initial_guess if isinstance(self.options.initial_guess, str) else "array",
                "solver_builds": self.builds,
            },
        )


def contact_plane(contacts: ContactSet) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """A point and unit normal of the plane of ``contacts``' points, or ``None`` if they are not coplanar.

    The facets of coplanar points seen from any CoM off their plane are the
    edges of their convex hull in the plane, so one facet set serves every CoM
    on the same side.
    """
    pts = contacts.points
    if len(pts) < 3:
        return None
    centre = pts.mean(axis=0)
    _, singular, vt = np.linalg.svd(pts - centre)
    if len(singular) < 3 or singular[1] <= 1e-9 * singular[0] or singular[2] > 1e-9 * singular[0]:
        return None
    return centre, vt[2]


COPLANAR_TOLERANCE = 1e-12  # [m] spread along the normal below which points count as coplanar
HULL_TOLERANCE = 1e-12  # [m^2] a point this close inside the hull of the others is implied by them


@dataclass(frozen=True)
class _PointRows:
    """The point constraints of one contact set that are not implied by the others.

    ``distance``: one row n . x >= offset + d_min per distinct normal (the
    largest n . c over the points with that normal; the rest are implied).
    ``friction``: the points whose friction cone is kept, with their normals
    and coefficients.
    """

    distance_normals: NDArray[np.float64]
    distance_offsets: NDArray[np.float64]
    friction: NDArray[np.int64]
    cone_points: NDArray[np.float64]
    cone_normals: NDArray[np.float64]
    cone_friction: NDArray[np.float64]


def point_rows(contacts: ContactSet) -> _PointRows:
    """Normal-distance rows and friction cones of ``contacts`` with the implied ones left out.

    Points with the same normal n and coefficient mu share one cone K, and
    x - c in K for every c of a set S is the same as conv(S) in x - K (a convex
    set), so only the vertices of conv(S) need a cone: a point of S inside the
    hull of the others (the inner corners of two feet on flat ground) is
    implied. With the same normal, n . (x - c) >= d_min binds only at the
    largest n . c. Both reductions keep exactly the same feasible set.
    """
    points, normals, friction = contacts.points, contacts.normals, contacts.friction
    groups: dict[tuple[float, ...], list[int]] = {}
    for index, normal in enumerate(normals):
        groups.setdefault(tuple(normal.tolist()), []).append(index)
    distance_normals, distance_offsets, kept = [], [], []
    for key, members in groups.items():
        normal = np.array(key)
        heights = points[members] @ normal
        distance_normals.append(normal)
        distance_offsets.append(float(heights.max()))
        by_mu: dict[float, list[int]] = {}
        for index in members:
            if math.isfinite(friction[index]):
                by_mu.setdefault(float(friction[index]), []).append(index)
        for same in by_mu.values():
            kept.extend(_hull_vertices(points, normal, same))
    cones = np.array(sorted(kept), dtype=np.int64)
    return _PointRows(
        np.array(distance_normals).reshape(-1, 3),
        np.array(distance_offsets),
        cones,
        points[cones],
        normals[cones],
        friction[cones],
    )


def _hull_vertices(points: NDArray[np.float64], normal: NDArray[np.float64], members: list[int]) -> list[int]:
    """The members that are not inside the convex hull of the others (all of them unless coplanar)."""
    own = points[members]
    heights = own @ normal
    if len(members) < 3 or float(heights.max() - heights.min()) > COPLANAR_TOLERANCE:
        return members
    helper = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = helper - (helper @ normal) * normal
    t1 /= np.linalg.norm(t1)
    plane = np.stack([own @ t1, own @ np.cross(normal, t1)], axis=1)
    hull = convex_hull_ccw(plane)
    if len(hull) < 3:
        return members
    corners = plane[hull]
    edges = corners[[*range(1, len(hull)), 0]] - corners
    offsets = plane[:, None, :] - corners[None, :, :]  # (members, hull, 2)
    cross = edges[None, :, 0] * offsets[..., 1] - edges[None, :, 1] * offsets[..., 0]
    inside = np.asarray(np.all(cross >= -HULL_TOLERANCE, axis=1), dtype=bool)
    inside[hull] = False
    return [index for index, implied in zip(members, inside, strict=True) if not implied]


def _point_constraints(
    sets: tuple[ContactSet, ...],
) -> tuple[
    tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]],
    tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]],
]:
    """Point constraints of samples 1..K.

    Returns (sample, normal, offset) of each normal-distance row and (sample,
    point, normal, mu) of each friction cone, implied ones left out.
    """
    reduced: dict[int, _PointRows] = {}
    samples: list[int] = []
    rows: list[_PointRows] = []
    for i, contacts in enumerate(sets):
        if i == 0 or contacts.is_flight:
            continue
        found = reduced.get(id(contacts))
        if found is None:
            found = reduced[id(contacts)] = point_rows(contacts)
        samples.append(i)
        rows.append(found)
    if not rows:
        empty, none, no_samples = np.zeros((0, 3)), np.zeros(0), np.zeros(0, dtype=np.int64)
        return (no_samples, empty, none), (no_samples, empty, empty, none)
    index = np.array(samples, dtype=np.int64)
    return (
        (
            np.repeat(index, [len(r.distance_offsets) for r in rows]),
            np.concatenate([r.distance_normals for r in rows]),
            np.concatenate([r.distance_offsets for r in rows]),
        ),
        (
            np.repeat(index, [len(r.friction) for r in rows]),
            np.concatenate([r.cone_points for r in rows]),
            np.concatenate([r.cone_normals for r in rows]),
            np.concatenate([r.cone_friction for r in rows]),
        ),
    )


def solve(scenario: Scenario, **options: Any) -> Trajectory:
    """Plan ``scenario`` with FPP-SCA; see :class:`FppscaOptions` for ``options``.

    Raises:
        OptionError: for an unknown option or a bad value.
        ScenarioError: when the scenario has neither a reference nor a final position.
    """
    known = set(FppscaOptions.__dataclass_fields__)
    for name in options:
        if name not in known:
            raise OptionError(name, f"unknown option of method fppsca; expected one of {', '.join(sorted(known))}")
    parsed = FppscaOptions(**options)
    return FppscaSolver(build(scenario, parsed.slack_weight), parsed).run()

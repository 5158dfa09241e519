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
from numpy.typing import NDArray

from .balance import balance_residual, judge
from .contacts import ContactSet
from .exceptions import OptionError, ScenarioError
from .facets import Facets, PaperFacetsError, facet_quadratic, hull_facets, no_facets, paper_facets
from .integrator import Prediction, integrate, prediction, transition
from .scenario import Scenario
from .trajectory import Discretization, Iteration, Status, Termination, Trajectory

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
        prediction: Stacked triple-integrator matrices.
        initial_state: Rows x0, v0, a0 ``(3, 3)``.
        reference: Reference CoM x_r(t_i) at every sample ``(K+1, 3)`` [m].
        flight: Samples with no active contact ``(K+1,)``.
        tracking: Q1.
        jerk: Q2.
        slack: lambda.
    """

    scenario: Scenario
    prediction: Prediction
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
    if scenario.reference is not None:
        return scenario.reference.at(scenario.times)
    if scenario.final_position is None:
        raise ScenarioError(
            scenario.source, "reference", "method fppsca needs a reference (or com.final_position for a straight line)"
        )
    s = np.linspace(0.0, 1.0, scenario.num_intervals + 1)[:, None]
    return np.asarray(scenario.initial_position + s * (scenario.final_position - scenario.initial_position))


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
        prediction=prediction(scenario.dt, scenario.num_intervals),
        initial_state=initial,
        reference=reference,
        flight=flight,
        tracking=scenario.weights.tracking,
        jerk=scenario.weights.jerk,
        slack=scenario.weights.slack if slack_weight is None else float(slack_weight),
    )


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


def _tangent_bases(normals: NDArray[np.float64]) -> NDArray[np.float64]:
    """Two unit tangents per unit normal, ``(n, 2, 3)``."""
    helper = np.where(np.abs(normals[:, :1]) < 0.9, np.array([[1.0, 0.0, 0.0]]), np.array([[0.0, 1.0, 0.0]]))
    t1 = helper - np.einsum("ij,ij->i", helper, normals)[:, None] * normals
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    return np.stack([t1, np.cross(normals, t1)], axis=1)


@dataclass
class _Layout:
    """Variable and row indices of the SOCP: z = (x, v, a, j, s)."""

    k: int
    num_facets: int

    @property
    def x(self) -> int:
        return 0

    @property
    def v(self) -> int:
        return 3 * (self.k + 1)

    @property
    def a(self) -> int:
        return 6 * (self.k + 1)

    @property
    def j(self) -> int:
        return 9 * (self.k + 1)

    @property
    def s(self) -> int:
        return 9 * (self.k + 1) + 3 * self.k

    @property
    def size(self) -> int:
        return self.s + self.num_facets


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
        lay = _Layout(k, int(slots.sum()))
        rows: list[NDArray[np.int64]] = []
        cols: list[NDArray[np.int64]] = []
        vals: list[NDArray[np.float64]] = []
        rhs: list[NDArray[np.float64]] = []
        row = 0

        def add(r: NDArray[np.int64], c: NDArray[np.int64], v: NDArray[np.float64]) -> None:
            rows.append(np.asarray(r, dtype=np.int64).ravel())
            cols.append(np.asarray(c, dtype=np.int64).ravel())
            vals.append(np.asarray(v, dtype=float).ravel())

        axes = np.arange(3)
        # Zero cone: initial state, dynamics, a = g in flight.
        for index, offset in enumerate((lay.x, lay.v, lay.a)):
            add(row + 3 * index + axes, offset + axes, np.ones(3))
        rhs.append(p.initial_state.ravel())
        row += 9
        a_step, b_step = transition(p.scenario.dt)
        i = np.arange(k)
        starts = (lay.x, lay.v, lay.a)
        for comp in range(3):
            for axis in range(3):
                r = row + 9 * i + 3 * comp + axis
                add(r, starts[comp] + 3 * (i + 1) + axis, np.ones(k))
                for src in range(3):
                    if a_step[comp, src] != 0.0:
                        add(r, starts[src] + 3 * i + axis, np.full(k, -a_step[comp, src]))
                add(r, lay.j + 3 * i + axis, np.full(k, -b_step[comp]))
        rhs.append(np.zeros(9 * k))
        row += 9 * k
        flight = np.flatnonzero(p.flight[1:]) + 1
        for axis in range(3):
            add(row + 3 * np.arange(len(flight)) + axis, lay.a + 3 * flight + axis, np.ones(len(flight)))
        rhs.append(np.tile(p.gravity, len(flight)))
        row += 3 * len(flight)
        zero_rows = row
        # Nonnegative cone: |a| <= a_max, normal distance, slacks.
        accel = lay.a + 3 + np.arange(3 * k)
        add(row + np.arange(3 * k), accel, np.ones(3 * k))
        add(row + 3 * k + np.arange(3 * k), accel, -np.ones(3 * k))
        rhs.append(np.full(6 * k, p.scenario.max_acceleration))
        row += 6 * k
        samples, points, normals, friction = _active_points(p.scenario.contact_sets)
        fixed = samples >= 1
        samples, points, normals, friction = samples[fixed], points[fixed], normals[fixed], friction[fixed]
        n_pts = len(samples)
        add(
            np.repeat(row + np.arange(n_pts), 3),
            (lay.x + 3 * samples[:, None] + axes[None, :]).ravel(),
            -normals.ravel(),
        )
        rhs.append(-np.einsum("ij,ij->i", normals, points) - opt.min_normal_distance)
        row += n_pts
        add(row + np.arange(lay.num_facets), lay.s + np.arange(lay.num_facets), -np.ones(lay.num_facets))
        rhs.append(np.zeros(lay.num_facets))
        row += lay.num_facets
        nonneg_rows = row - zero_rows
        # Second-order cones: friction (3 rows per point with a finite coefficient).
        finite = np.flatnonzero(np.isfinite(friction))
        mu = friction[finite] * (1.0 - opt.friction_margin)
        tangents = _tangent_bases(normals[finite])
        coeff = np.concatenate([(mu[:, None] * normals[finite])[:, None, :], tangents], axis=1)  # (m, 3, 3)
        com_cols = lay.x + 3 * samples[finite][:, None] + axes[None, :]
        r = row + 3 * np.arange(len(finite))[:, None, None] + np.arange(3)[None, :, None]
        add(np.broadcast_to(r, coeff.shape), np.broadcast_to(com_cols[:, None, :], coeff.shape), -coeff)
        rhs.append(-np.einsum("mrc,mc->mr", coeff, points[finite]).ravel())
        row += 3 * len(finite)
        # Second-order cones of the facets: 4 rows per facet, data filled per subproblem.
        facet_row0 = row
        facet_sample = np.repeat(np.arange(k + 1), slots)
        n_f = lay.num_facets
        block = np.concatenate([lay.x + 3 * facet_sample[:, None] + axes, lay.a + 3 * facet_sample[:, None] + axes], 1)
        slack_col = (lay.s + np.arange(n_f))[:, None]
        facet_cols = np.concatenate([block, slack_col, block, block, block, slack_col], axis=1)  # (F, 26)
        facet_rows = row + _ROWS_PER_FACET * np.arange(n_f)[:, None] + np.repeat([0, 1, 2, 3], [7, 6, 6, 7])[None, :]
        first_facet = sum(len(v) for v in vals)
        add(facet_rows, facet_cols, np.ones(facet_rows.shape))
        rhs.append(np.zeros(_ROWS_PER_FACET * n_f))
        row += _ROWS_PER_FACET * n_f

        all_rows, all_cols = np.concatenate(rows), np.concatenate(cols)
        order_key = np.arange(1, len(all_rows) + 1, dtype=float)
        shape = (row, lay.size)
        pattern = sp.csc_matrix((order_key, (all_rows, all_cols)), shape=shape)
        pattern.sort_indices()
        position = np.empty(len(all_rows), dtype=np.int64)
        position[pattern.data.astype(np.int64) - 1] = np.arange(len(all_rows))
        a = pattern.copy()
        a.data = np.concatenate(vals)[pattern.data.astype(np.int64) - 1]
        facet_entries = position[first_facet : first_facet + 26 * n_f].reshape(n_f, 26)

        diag = np.zeros(lay.size)
        diag[lay.x + 3 : lay.v] = 2.0 * p.tracking
        diag[lay.j : lay.s] = 2.0 * p.jerk
        diag[lay.s :] = 2.0 * p.slack
        q = np.zeros(lay.size)
        q[lay.x + 3 : lay.v] = -2.0 * p.tracking * p.reference[1:].ravel()
        cones: list[Any] = [clarabel.ZeroConeT(zero_rows), clarabel.NonnegativeConeT(nonneg_rows)]
        cones += [clarabel.SecondOrderConeT(3)] * len(finite)
        cones += [clarabel.SecondOrderConeT(_ROWS_PER_FACET)] * n_f
        self.builds += 1
        return _Subproblem(
            layout=lay,
            slots=slots.copy(),
            facet_sample=facet_sample,
            p=sp.diags(diag, format="csc"),
            q=q,
            a=a,
            b=np.concatenate(rhs),
            cones=cones,
            facet_entries=facet_entries,
            facet_row0=facet_row0,
        )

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
        if sub.solver is None:
            settings = clarabel.DefaultSettings()
            settings.verbose = False
            settings.presolve_enable = False
            sub.solver = clarabel.DefaultSolver(sub.p, sub.q, sub.a, sub.b, sub.cones, settings)
        else:
            sub.solver.update(A=sub.a.data, b=sub.b)
        solution = sub.solver.solve()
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
        p = self.problem
        pred = p.prediction
        pu = pred.position_jerk[1:]
        free = pred.position_state[1:] @ p.initial_state
        normal = p.tracking * pu.T @ pu + p.jerk * np.eye(p.num_intervals)
        return np.asarray(np.linalg.solve(normal, p.tracking * pu.T @ (p.reference[1:] - free)))

    def _aqp_guess(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        from .methods import solve as method_solve

        p = self.problem
        result = method_solve(p.scenario, method="aqp")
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
            jerk = solution[lay.j : lay.s].reshape(-1, 3)
            slacks = np.clip(solution[lay.s :], 0.0, None)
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
        alphas = [
            balance_residual(scenario.mass, p.gravity, com[i], acc[i], s.points, s.normals, s.friction)[1]
            for i, s in enumerate(sets)
        ]
        per_sample = np.zeros(p.num_intervals + 1)
        if len(slacks) == len(sub.facet_sample):
            np.maximum.at(per_sample, sub.facet_sample, slacks)
        return Trajectory(
            scenario=scenario.name,
            method=METHOD,
            discretization=Discretization.JERK,
            status=Status.NOT_BALANCED,
            mass=scenario.mass,
            gravity=p.gravity.copy(),
            dt=scenario.dt,
            t=scenario.times,
            com=com,
            com_velocity=vel,
            com_acceleration=acc,
            contact_points=[s.points.copy() for s in sets],
            contact_names=[list(s.names) for s in sets],
            alpha=alphas,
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


def _active_points(
    sets: tuple[ContactSet, ...],
) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Sample index, position, normal and friction of every active point of every sample."""
    samples = np.concatenate([np.full(s.size, i, dtype=np.int64) for i, s in enumerate(sets)])
    points = np.vstack([s.points for s in sets])
    normals = np.vstack([s.normals for s in sets])
    friction = np.concatenate([s.friction for s in sets])
    return samples, points, normals, friction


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

"""The baseline a user would otherwise write: the paper's non-convex problems handed to IPOPT head-on.

Optional extra: ``pip install -e .[bench]`` (CasADi, which bundles IPOPT and
MUMPS). Both problems are written once as CasADi expressions with exact
derivatives, then solved from the same first guess as the baloco method.

- **Problem (8)** (vs ``aqp``): the CoM positions x_1..x_{K-1} and the
  multipliers alpha together, min J1 s.t. |a_i|_inf <= a_max, alpha >= 0.
  The multipliers exist for the points usable at the first guess (the straight
  line from x0 to xf, where aqp's first alpha step looks), and each such point
  keeps x_i - c inside its friction cone (tightened by aqp's ``friction_margin``),
  written smoothly as mu^2 (n.d)^2 - |d - (n.d) n|^2 >= 0, n.d >= 0. This is
  aqp's "cone constraint for every point whose multiplier is used", fixed at
  the first guess because a head-on formulation cannot switch constraints on
  and off. Every contact's ``reach`` is kept, ||x_i - p|| <= r. First guess:
  the straight line, alpha = 0 (aqp's starting point).
- **Problem (13)** (vs ``fppsca``): the states (x, v, a) and jerks j of every
  sample, the exact triple-integrator dynamics as equality constraints, min J2
  s.t. the facet constraints (e_k + d_k x x_i) . (g - a_i) >= 0 with *no
  slack*, |a_i|_inf <= a_max, a = g in flight, the friction cones and the
  normal distance of :mod:`baloco.fppsca` and every contact's ``reach``. The
  facets, cones and distances are those of the points fppsca's first subproblem
  uses (found at the reference positions: the points usable there,
  :mod:`baloco.methods.fppsca.usable`; for flat-ground walking the facets are
  exact for any CoM above the ground). First guess: fppsca's default,
  x = the reference, v = 0, a = 0 (g in flight), j = 0.

Either way a solution is *balanced* when :func:`baloco.balance.check_balance`
says so (for (13) on the states integrated exactly from the jerks) and the
acceleration bound holds. The time to a balanced solution is the time of a
solve stopped after the first IPOPT iteration whose iterate is balanced (found
once with an iteration callback, then timed without it); the time to
convergence is that of a full solve at IPOPT's default tolerance (1e-8).
Times count IPOPT's solve only, not the one-off symbolic setup
(:attr:`BaselineRun.setup_seconds`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...balance import check_balance
from ...exceptions import BalocoError, ScenarioError
from ...model import Scenario
from ...model.stacked import reach_limits
from ...trajectory import Discretization, Trajectory

MAX_ITERATIONS = 3000
ACCELERATION_SLACK = 1e-6  # relative excess of |a|_inf over a_max still counted as within the bound


class BaselineUnavailableError(BalocoError):
    """CasADi (the ``bench`` extra) is not installed."""

    def __init__(self) -> None:
        super().__init__(
            "the IPOPT baselines need CasADi: install the optional extra with `pip install -e .[bench]` "
            "(or `pip install casadi`)"
        )


def _casadi() -> Any:
    try:
        import casadi
    except ImportError:
        raise BaselineUnavailableError() from None
    return casadi


@dataclass(frozen=True)
class BaselineRun:
    """One head-on IPOPT solve.

    Attributes:
        problem: ``8`` or ``13``.
        scenario: Scenario name.
        seconds: Wall time of IPOPT's solve call [s].
        iterations: IPOPT iterations.
        status: IPOPT's return status.
        balanced: Whether the result passes the balance check and the acceleration bound.
        max_residual: Largest balance residual of the result [N].
        objective: J1 or J2 of the result.
        setup_seconds: One-off time to build the CasADi problem and solver [s].
    """

    problem: int
    scenario: str
    seconds: float
    iterations: int
    status: str
    balanced: bool
    max_residual: float
    objective: float
    setup_seconds: float = 0.0


IPOPT_OPTIONS: dict[str, Any] = {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes"}
"""CasADi ``nlpsol`` options of every head-on solve (plus ``ipopt.max_iter``); everything else is IPOPT's
default: tol 1e-8, exact Hessian, MUMPS, monotone barrier update."""


@dataclass
class HeadOn:
    """A non-convex problem written for IPOPT, built once and solved many times."""

    problem: int
    scenario: Scenario
    nlp: dict[str, Any]
    x0: NDArray[np.float64]
    lbx: NDArray[np.float64]
    ubx: NDArray[np.float64]
    lbg: NDArray[np.float64]
    ubg: NDArray[np.float64]
    decode: Any  # callable: IPOPT's x -> Trajectory
    objective: Any  # callable: IPOPT's x -> float
    perturb: Any = None  # callable: (numpy Generator, spread [m]) -> a start point near the first guess
    setup_seconds: float = 0.0
    _solvers: dict[tuple[int, bool], Any] = field(default_factory=dict)
    _callback: Any = None

    def _solver(self, max_iter: int, record: list[NDArray[np.float64]] | None) -> Any:
        ca = _casadi()
        options: dict[str, Any] = {**IPOPT_OPTIONS, "ipopt.max_iter": max_iter}
        if record is not None:
            self._callback = _Recorder(len(self.x0), len(self.lbg), record)  # IPOPT holds no reference to it
            options["iteration_callback"] = self._callback
            return ca.nlpsol("headon", "ipopt", self.nlp, options)
        key = (max_iter, False)
        if key not in self._solvers:
            self._solvers[key] = ca.nlpsol("headon", "ipopt", self.nlp, options)
        return self._solvers[key]

    def _call(
        self, solver: Any, start_point: NDArray[np.float64] | None = None
    ) -> tuple[NDArray[np.float64], float, int, str]:
        x0 = self.x0 if start_point is None else start_point
        start = time.perf_counter()
        out = solver(x0=x0, lbx=self.lbx, ubx=self.ubx, lbg=self.lbg, ubg=self.ubg)
        seconds = time.perf_counter() - start
        stats = solver.stats()
        return np.asarray(out["x"]).ravel(), seconds, int(stats.get("iter_count", -1)), str(stats["return_status"])

    def judge(self, x: NDArray[np.float64]) -> tuple[bool, float]:
        """Whether IPOPT's ``x`` is balanced (check_balance and the acceleration bound), and its residual."""
        trajectory = self.decode(x)
        report = check_balance(self.scenario, trajectory)
        rows = trajectory.com_acceleration[1:] if self.problem == 13 else trajectory.com_acceleration
        within = bool(np.max(np.abs(rows), initial=0.0) <= self.scenario.max_acceleration * (1 + ACCELERATION_SLACK))
        return report.balanced and within, report.max_residual

    def solve(
        self, max_iter: int = MAX_ITERATIONS, start: NDArray[np.float64] | None = None
    ) -> tuple[NDArray[np.float64], float, int, str]:
        """IPOPT's answer from ``start`` (default the first guess): its x, wall time [s], iterations and status."""
        if start is not None and start.shape != self.x0.shape:
            raise ValueError(f"expected a start point of shape {self.x0.shape}, got {start.shape}")
        return self._call(self._solver(max_iter, None), start)

    def start_points(self, count: int, seed: int, spread: float) -> list[NDArray[np.float64]]:
        """``count`` start points: the first guess, then seeded random perturbations of it (see :attr:`perturb`)."""
        rng = np.random.default_rng(seed)
        return [self.x0.copy()] + [np.asarray(self.perturb(rng, spread)) for _ in range(count - 1)]

    def run(self, max_iter: int = MAX_ITERATIONS, start: NDArray[np.float64] | None = None) -> BaselineRun:
        """Solve from ``start`` (default the first guess), stopping after ``max_iter`` IPOPT iterations."""
        x, seconds, iterations, status = self.solve(max_iter, start)
        balanced, residual = self.judge(x)
        return BaselineRun(
            self.problem,
            self.scenario.name,
            seconds,
            iterations,
            status,
            balanced,
            residual,
            float(self.objective(x)),
            self.setup_seconds,
        )

    def first_balanced_iteration(self, objective_at_most: float | None = None) -> int | None:
        """The first IPOPT iteration whose iterate is balanced (and, if given, has objective <= the bound).

        Found from one solve with an iteration callback that copies every iterate.
        """
        record: list[NDArray[np.float64]] = []
        self._call(self._solver(MAX_ITERATIONS, record))
        for k, x in enumerate(record):
            if self.judge(x)[0] and (objective_at_most is None or self.objective(x) <= objective_at_most):
                return k
        return None

    def balanced_stop(self, objective_at_most: float | None = None) -> int | None:
        """The fewest IPOPT iterations whose *result* (not just an iterate) is balanced and within the bound.

        A solve stopped at the first balanced iterate may return a slightly
        different point, so up to four more iterations are tried.
        """
        first = self.first_balanced_iteration(objective_at_most)
        if first is None:
            return None
        for k in range(max(first, 1), first + 5):
            result = self.run(k)
            if result.balanced and (objective_at_most is None or result.objective <= objective_at_most):
                return k
        return None


def _recorder_class() -> Any:
    ca = _casadi()

    class Recorder(ca.Callback):  # type: ignore[misc,name-defined]
        """Keeps a copy of every IPOPT iterate."""

        def __init__(self, nx: int, ng: int, record: list[NDArray[np.float64]]) -> None:
            ca.Callback.__init__(self)
            self.nx, self.ng, self.record = nx, ng, record
            self.construct("recorder", {})

        def get_n_in(self) -> int:
            return int(ca.nlpsol_n_out())

        def get_n_out(self) -> int:
            return 1

        def get_name_in(self, i: int) -> str:
            return str(ca.nlpsol_out(i))

        def get_name_out(self, i: int) -> str:
            return "ret"

        def get_sparsity_in(self, i: int) -> Any:
            name = ca.nlpsol_out(i)
            if name == "f":
                return ca.Sparsity.scalar()
            if name in ("x", "lam_x"):
                return ca.Sparsity.dense(self.nx)
            if name in ("g", "lam_g"):
                return ca.Sparsity.dense(self.ng)
            return ca.Sparsity(0, 0)

        def eval(self, arg: list[Any]) -> list[Any]:
            self.record.append(np.asarray(arg[0]).ravel().copy())
            return [0]

    return Recorder


def _Recorder(nx: int, ng: int, record: list[NDArray[np.float64]]) -> Any:  # noqa: N802 - a class factory
    return _recorder_class()(nx, ng, record)


# -- problem (8) -------------------------------------------------------------------------------


def problem8(scenario: Scenario, friction_margin: float = 1e-4) -> HeadOn:
    """Problem (8) of ``scenario`` for IPOPT: x and alpha together (see the module docstring).

    Raises:
        ScenarioError: when the scenario has no final CoM position.
    """
    ca = _casadi()
    from ...methods.aqp import AqpSolver, build, usable

    start = time.perf_counter()
    p = build(scenario)
    k, dt, mass = p.num_rows, p.dt, p.mass
    guess = AqpSolver(p).initial_guess()
    mask = usable(p, guess, friction_margin)
    rows, cols = np.nonzero(mask)
    m = len(rows)
    free = ca.SX.sym("x", 3 * (k - 1))
    alpha = ca.SX.sym("alpha", m)
    com = ca.vertcat(ca.DM(p.x0).T, ca.reshape(free, 3, k - 1).T, ca.DM(p.xf).T)  # (K+1, 3)
    velocity = ca.vertcat(ca.DM(p.v0).T, (com[1:, :] - com[:-1, :]) / dt)
    acceleration = (velocity[1:, :] - velocity[:-1, :]) / dt  # (K, 3)
    demand = mass * (ca.repmat(ca.DM(p.gravity).T, k, 1) - acceleration)
    supply = [ca.SX.zeros(1, 3) for _ in range(k)]
    for q in range(m):
        i, j = int(rows[q]), int(cols[q])
        supply[i] = supply[i] + alpha[q] * (ca.DM(p.points[i, j]).T - com[i, :])
    eps = demand - ca.vertcat(*supply)
    j1 = ca.sumsqr(eps)
    constraints = [ca.reshape(acceleration.T, -1, 1)]
    lower = [np.full(3 * k, -scenario.max_acceleration)]
    upper = [np.full(3 * k, scenario.max_acceleration)]
    for q in range(m):
        i, j = int(rows[q]), int(cols[q])
        if i == 0:
            continue  # x_0 is fixed and was usable at the guess
        d = com[i, :].T - ca.DM(p.points[i, j])
        normal = ca.DM(p.normals[i, j])
        along = ca.dot(normal, d)
        constraints.append(along)
        lower.append(np.zeros(1))
        upper.append(np.full(1, np.inf))
        mu = p.friction[i, j]
        if math.isfinite(mu):
            mu_t = mu * (1 - friction_margin)
            constraints.append(mu_t**2 * along**2 - (ca.sumsqr(d) - along**2))
            lower.append(np.zeros(1))
            upper.append(np.full(1, np.inf))
    for i, center, radius in zip(*reach_limits(scenario.contact_sets[:k], first=1), strict=True):
        constraints.append(ca.sumsqr(com[int(i), :].T - ca.DM(center)))
        lower.append(np.full(1, -np.inf))
        upper.append(np.full(1, radius**2))
    g = ca.vertcat(*constraints)
    z = ca.vertcat(free, alpha)
    nlp = {"x": z, "f": j1, "g": g}
    x0 = np.concatenate([guess[1:-1].ravel(), np.zeros(m)])
    lbx = np.concatenate([np.full(3 * (k - 1), -np.inf), np.zeros(m)])
    ubx = np.full(len(x0), np.inf)
    objective = ca.Function("j1", [z], [j1])

    def decode(x: NDArray[np.float64]) -> Trajectory:
        positions = np.vstack([p.x0, x[: 3 * (k - 1)].reshape(k - 1, 3), p.xf])
        multipliers = np.zeros((k, p.points.shape[1]))
        multipliers[rows, cols] = x[3 * (k - 1) :]
        sets = scenario.contact_sets[:k]
        return Trajectory(
            scenario=scenario.name,
            method="ipopt-problem-8",
            discretization=Discretization.FINITE_DIFFERENCE,
            mass=mass,
            gravity=p.gravity.copy(),
            dt=dt,
            t=scenario.times,
            com=positions,
            com_velocity=np.vstack([p.v0, np.diff(positions, axis=0) / dt]),
            com_acceleration=p.accelerations(positions),
            contact_points=[s.points.copy() for s in sets],
            contact_names=[list(s.names) for s in sets],
            alpha=[multipliers[i, : s.size].copy() for i, s in enumerate(sets)],
        )

    def perturb(rng: np.random.Generator, spread: float) -> NDArray[np.float64]:
        # positions moved by N(0, spread^2) per coordinate; multipliers drawn around the share of the
        # weight each point of the row would carry at the moved positions
        positions = np.vstack([p.x0, guess[1:-1] + rng.normal(scale=spread, size=guess[1:-1].shape), p.xf])
        distance = np.maximum(np.linalg.norm(p.points[rows, cols] - positions[rows], axis=1), 0.05)
        share = mass * float(np.linalg.norm(p.gravity)) / np.bincount(rows, minlength=k)[rows]
        return np.concatenate([positions[1:-1].ravel(), rng.exponential(share / distance)])

    head_on = HeadOn(
        8,
        scenario,
        nlp,
        x0,
        lbx,
        ubx,
        np.concatenate(lower),
        np.concatenate(upper),
        decode,
        lambda x: float(objective(x)),
        perturb,
    )
    head_on._solver(MAX_ITERATIONS, None)
    head_on.setup_seconds = time.perf_counter() - start
    return head_on


# -- problem (13) ------------------------------------------------------------------------------


def problem13(scenario: Scenario) -> HeadOn:
    """Problem (13) of ``scenario`` for IPOPT, without slacks (see the module docstring).

    Raises:
        ScenarioError: when the scenario has neither a reference nor a final position.
        BalocoError: when :mod:`baloco.fppsca` is not available.
    """
    ca = _casadi()
    try:
        from ...methods.fppsca import FppscaOptions, FppscaSolver, build
    except ImportError as exc:
        raise BalocoError(f"problem (13) mirrors baloco.fppsca, which cannot be imported: {exc}") from None
    from ...trajectory.integrator import integrate, transition

    start = time.perf_counter()
    options = FppscaOptions()
    p = build(scenario)
    solver = FppscaSolver(p, options)
    com_guess, acc_guess, _ = solver.initial_guess()
    facets = solver.facets(com_guess)
    k, dt = p.num_intervals, scenario.dt
    gravity = p.gravity
    gnorm = float(np.linalg.norm(gravity))
    xs = ca.SX.sym("x", k + 1, 3)
    vs = ca.SX.sym("v", k + 1, 3)
    accs = ca.SX.sym("a", k + 1, 3)
    js = ca.SX.sym("j", k, 3)
    a_step, b_step = transition(dt)
    equalities = [
        (xs[0, :] - ca.DM(p.initial_state[0]).T).T,
        (vs[0, :] - ca.DM(p.initial_state[1]).T).T,
        (accs[0, :] - ca.DM(p.initial_state[2]).T).T,
    ]
    state = [xs, vs, accs]
    for comp in range(3):
        nxt = state[comp][1:, :] - b_step[comp] * js
        for src in range(3):
            if a_step[comp, src] != 0.0:
                nxt = nxt - a_step[comp, src] * state[src][:-1, :]
        equalities.append(ca.reshape(nxt, -1, 1))
    flight = np.flatnonzero(p.flight[1:]) + 1
    for sample in flight:
        equalities.append((accs[int(sample), :] - ca.DM(gravity).T).T)
    eq = ca.vertcat(*equalities)
    inequalities: list[Any] = []  # each >= 0
    assert solver.used is not None  # read by solver.facets
    for i in range(1, k + 1):
        contacts = scenario.contact_sets[i]
        for c, normal, mu, used in zip(
            contacts.points, contacts.normals, contacts.friction, solver.used.per_sample[i], strict=True
        ):
            if not used:
                continue
            d = xs[i, :].T - ca.DM(c)
            along = ca.dot(ca.DM(normal), d)
            inequalities.append(along - options.min_normal_distance)
            if math.isfinite(mu):
                mu_t = mu * (1 - options.friction_margin)
                inequalities.append(mu_t**2 * along**2 - (ca.sumsqr(d) - along**2))
        fac = facets[i]
        for e, dk in zip(fac.offsets, fac.directions, strict=True):
            normal_vec = ca.DM(e) + ca.cross(ca.DM(dk), xs[i, :].T)
            scale = 1.0 / (max(float(np.linalg.norm(e + np.cross(dk, com_guess[i]))), 1e-4) * gnorm)
            inequalities.append(scale * ca.dot(normal_vec, ca.DM(gravity) - accs[i, :].T))
    for i, center, radius in zip(*reach_limits(scenario.contact_sets, first=1), strict=True):
        inequalities.append(radius**2 - ca.sumsqr(xs[int(i), :].T - ca.DM(center)))
    ineq = ca.vertcat(*inequalities)
    accel = ca.reshape(accs[1:, :], -1, 1)
    g = ca.vertcat(eq, ineq, accel)
    a_max = scenario.max_acceleration
    lbg = np.concatenate([np.zeros(eq.shape[0]), np.zeros(ineq.shape[0]), np.full(accel.shape[0], -a_max)])
    ubg = np.concatenate([np.zeros(eq.shape[0]), np.full(ineq.shape[0], np.inf), np.full(accel.shape[0], a_max)])
    error = xs[1:, :] - ca.DM(p.reference[1:])
    j2 = p.tracking * ca.sumsqr(error) + p.jerk * ca.sumsqr(js)
    z = ca.vertcat(ca.reshape(xs, -1, 1), ca.reshape(vs, -1, 1), ca.reshape(accs, -1, 1), ca.reshape(js, -1, 1))
    nlp = {"x": z, "f": j2, "g": g}
    size = 3 * (k + 1)

    def column(matrix: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(matrix, dtype=float).reshape(-1, order="F")  # CasADi's column-major reshape

    x0 = np.concatenate([column(com_guess), np.zeros(size), column(acc_guess), np.zeros(3 * k)])
    objective = ca.Function("j2", [z], [j2])

    def decode(x: NDArray[np.float64]) -> Trajectory:
        jerk = x[3 * size :].reshape(3, k).T
        com, vel, acc = integrate(p.initial_state, jerk, dt)
        return Trajectory.planned(
            scenario,
            "ipopt-problem-13",
            Discretization.JERK,
            com=com,
            com_velocity=vel,
            com_acceleration=acc,
            alpha=[np.zeros(s.size) for s in scenario.contact_sets],
        )

    def perturb(rng: np.random.Generator, spread: float) -> NDArray[np.float64]:
        # positions x_1..x_K moved by N(0, spread^2) per coordinate; velocities, accelerations and jerks kept
        moved = com_guess.copy()
        moved[1:] += rng.normal(scale=spread, size=moved[1:].shape)
        return np.concatenate([column(moved), x0[size:]])

    head_on = HeadOn(
        13,
        scenario,
        nlp,
        x0,
        np.full(len(x0), -np.inf),
        np.full(len(x0), np.inf),
        lbg,
        ubg,
        decode,
        lambda x: float(objective(x)),
        perturb,
    )
    head_on._solver(MAX_ITERATIONS, None)
    head_on.setup_seconds = time.perf_counter() - start
    return head_on


def head_on(scenario: Scenario, method: str) -> HeadOn:
    """The head-on IPOPT counterpart of ``method`` (``aqp``: problem 8, ``fppsca``: problem 13)."""
    if method == "aqp":
        return problem8(scenario)
    if method == "fppsca":
        return problem13(scenario)
    raise ScenarioError(scenario.source, "method", f"no head-on baseline for method {method!r}")

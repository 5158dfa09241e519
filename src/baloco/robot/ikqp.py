"""The QP of one whole-body IK step: pink's problem (``pink.build_ik``), built with the same floating-point
operations in the same order, so to the bit, without its per-call overhead, and solved with DAQP as qpsolvers
calls it (``qpsolvers.solve_problem``)."""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import Any

import daqp
import numpy as np
import pinocchio as pin
import qpsolvers
from numpy.typing import NDArray
from pink.exceptions import NoSolutionFound
from pink.limits import ConfigurationLimit, Limit
from pink.tasks import ComTask, FrameTask, PostureTask, Task
from pink.utils import get_root_joint_dim

LIMIT_TOLERANCE = 1e-6  # [rad] pink's ``Configuration.check_limits`` tolerance
NO_LOWER_BOUND = -1e30  # qpsolvers' lower bound of a one-sided DAQP row


def weights(cost: Any, rows: int) -> NDArray[np.float64]:
    """The diagonal of pink's task weight matrix (``Task.compute_qp_objective``) for ``rows`` error rows."""
    if cost is None:
        return np.ones(rows)
    return np.full(rows, cost) if isinstance(cost, float) else np.asarray(cost, dtype=float)


class JointPositionLimit(ConfigurationLimit):  # type: ignore[misc]  # pink is untyped
    """pink's configuration limit, its inequality matrix (which the configuration does not change) built once."""

    def __init__(self, model: Any, config_limit_gain: float) -> None:
        super().__init__(model, config_limit_gain=config_limit_gain)
        P = self.projection_matrix
        self.G = None if P is None else np.vstack([P, -P])

    def compute_qp_inequalities(
        self, configuration: Any, dt: float
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
        if self.G is None:
            return None
        p_max = self.config_limit_gain * pin.difference(self.model, configuration.q, self.model.upperPositionLimit)
        p_min = self.config_limit_gain * pin.difference(self.model, configuration.q, self.model.lowerPositionLimit)
        return self.G, np.concatenate([p_max[self.indices], -p_min[self.indices]])


class StepQp:
    """Builds and solves the QP of one IK step for one Pinocchio model, at a pink configuration (its data after
    its update): the tasks' weighted least squares plus a Tikhonov ``damping``, under the ``limits``'
    inequalities."""

    def __init__(self, model: Any, limits: Sequence[Limit], damping: float) -> None:
        self.model = model
        self.limits = list(limits)
        self.damped = damping * np.eye(model.nv)
        self.frame_ids: dict[str, int] = {}
        root_nq, self.root_nv = get_root_joint_dim(model)
        upper, lower = np.asarray(model.upperPositionLimit), np.asarray(model.lowerPositionLimit)
        limited = upper > lower + LIMIT_TOLERANCE
        limited[:root_nq] = False
        self.low = np.where(limited, lower - LIMIT_TOLERANCE, -np.inf)
        self.high = np.where(limited, upper + LIMIT_TOLERANCE, np.inf)
        self.posture_diagonal = np.arange(self.root_nv, model.nv)
        self.G_parts: list[NDArray[np.float64]] = []
        self.G = np.zeros((0, model.nv))
        self.lower_bounds, self.senses = np.zeros(0), np.zeros(0, dtype=np.intc)

    def _frame_id(self, frame: str) -> int:
        if frame not in self.frame_ids:
            self.frame_ids[frame] = int(self.model.getFrameId(frame))
        return self.frame_ids[frame]

    def warn_outside_limits(self, q: NDArray[np.float64]) -> None:
        """Log each coordinate of ``q`` outside its position limits, as pink's ``check_limits`` does without a
        safety break."""
        outside = (q < self.low) | (q > self.high)
        if outside.any():
            upper, lower = self.model.upperPositionLimit, self.model.lowerPositionLimit
            for i in np.flatnonzero(outside):
                logging.warning("Value %f at index %d is out of limits: [%f, %f]", q[i], i, lower[i], upper[i])

    def frame_error(self, task: FrameTask, configuration: Any) -> NDArray[np.float64]:
        """``task.compute_error(configuration)``."""
        current = configuration.data.oMf[self._frame_id(task.frame)]
        return np.asarray(pin.log6(current.actInv(task.transform_target_to_world)).vector)

    def _jacobian_error(self, task: Any, configuration: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """A task's Jacobian and error, in pink's order of evaluation."""
        kind, data = type(task), configuration.data
        if kind is ComTask:
            assert task.target_com is not None
            q = configuration.q
            jacobian = pin.jacobianCenterOfMass(self.model, data, q)
            return jacobian, pin.centerOfMass(self.model, data, q) - task.target_com
        if kind is FrameTask:
            assert task.transform_target_to_world is not None
            frame_id = self._frame_id(task.frame)
            current = data.oMf[frame_id]
            target = task.transform_target_to_world
            local = pin.getFrameJacobian(self.model, data, frame_id, pin.ReferenceFrame.LOCAL)
            jacobian = -pin.Jlog6(target.actInv(current)) @ local
            return jacobian, np.asarray(pin.log6(current.actInv(target)).vector)
        return task.compute_jacobian(configuration), task.compute_error(configuration)

    def objective(self, configuration: Any, tasks: Sequence[Any]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The Hessian and linear term of pink's objective (``__compute_qp_objective``), bit for bit: each task's
        diagonal weight applied as a vector, the posture task's identity Jacobian as the diagonal it adds."""
        H = self.damped.copy()
        c = np.zeros(self.model.nv)
        for task in tasks:
            if task.lm_damping != 0.0 or type(task).compute_qp_objective is not Task.compute_qp_objective:
                H_task, c_task = task.compute_qp_objective(configuration)
                H += H_task
                c += c_task
                continue
            if type(task) is PostureTask:
                assert task.target_q is not None
                error = pin.difference(self.model, task.target_q, configuration.q)[self.root_nv :]
                weight = weights(task.cost, len(error))
                weighted_error = weight * (-task.gain * error)
                d = self.posture_diagonal
                H[d, d] += weight * weight
                c[self.root_nv :] += -weighted_error * weight
                continue
            jacobian, error = self._jacobian_error(task, configuration)
            weight = weights(task.cost, len(jacobian))
            weighted_jacobian = np.multiply(weight[:, None], jacobian, order="C")
            weighted_error = weight * (-task.gain * error)
            H += weighted_jacobian.T @ weighted_jacobian
            c += -weighted_error @ weighted_jacobian
        return H, c

    def inequalities(self, configuration: Any, dt: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The stacked inequalities ``G dq <= h`` of the limits (pink's ``__compute_qp_inequalities``)."""
        parts = [limit.compute_qp_inequalities(configuration, dt) for limit in self.limits]
        pairs = [pair for pair in parts if pair is not None]
        matrices = [G for G, _ in pairs]
        if len(matrices) != len(self.G_parts) or any(
            G is not known for G, known in zip(matrices, self.G_parts, strict=False)
        ):
            self.G_parts = matrices
            self.G = np.vstack(matrices) if matrices else np.zeros((0, self.model.nv))
            rows = len(self.G)
            self.lower_bounds, self.senses = np.full(rows, NO_LOWER_BOUND), np.zeros(rows, dtype=np.intc)
        return self.G, np.concatenate([h for _, h in pairs]) if pairs else np.zeros(0)

    def step(self, configuration: Any, tasks: Sequence[Any]) -> NDArray[np.float64]:
        """The configuration step of pink's ``solve_ik(configuration, tasks, 1.0, "daqp", damping, limits)``.

        Raises:
            NoSolutionFound: when DAQP finds no solution.
        """
        self.warn_outside_limits(configuration.q)
        H, c = self.objective(configuration, tasks)
        G, h = self.inequalities(configuration, 1.0)
        x, _, exitflag, _ = daqp.solve(H, c, G, h, self.lower_bounds, self.senses, primal_start=None)
        if exitflag <= 0:
            problem = qpsolvers.Problem(H, c, G, h)
            raise NoSolutionFound(problem, qpsolvers.Solution(problem))
        return np.asarray(x)

"""The QP of one whole-body IK step: pink's problem (``pink.build_ik``), built with the same floating-point
operations in the same order, so to the bit, without its per-call overhead, and solved with DAQP as qpsolvers
calls it (``qpsolvers.solve_problem``)."""

from __future__ import annotations

import logging
from collections.abc import Sequence
from ctypes import c_int
from typing import Any

import daqp
import numpy as np
import pinocchio as pin
import qpsolvers
from numpy.typing import NDArray
from pink.exceptions import NoSolutionFound
from pink.limits import ConfigurationLimit, Limit
from pink.tasks import ComTask, FrameTask, PostureTask
from pink.utils import get_root_joint_dim

LIMIT_TOLERANCE = 1e-6  # [rad] pink's ``Configuration.check_limits`` tolerance
NO_LOWER_BOUND = -1e30  # qpsolvers' lower bound of a one-sided DAQP row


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
        return self.G, np.hstack([p_max[self.indices], -p_min[self.indices]])


class StepQp:
    """Builds and solves the QP of one IK step for one Pinocchio model and data: the tasks' weighted least
    squares plus a Tikhonov ``damping``, under the ``limits``' inequalities."""

    def __init__(self, model: Any, data: Any, limits: Sequence[Limit], damping: float) -> None:
        self.model = model
        self.data = data
        self.limits = list(limits)
        eye = np.eye(model.nv)
        eye.setflags(write=False)
        self.eye = eye
        self.damped = damping * eye
        self.frame_ids: dict[str, int] = {}
        root_nq, self.root_nv = get_root_joint_dim(model)
        upper, lower = np.asarray(model.upperPositionLimit), np.asarray(model.lowerPositionLimit)
        self.limited = upper > lower + LIMIT_TOLERANCE
        self.limited[:root_nq] = False
        self.posture_diagonal = np.arange(self.root_nv, model.nv)
        self.G_parts: list[NDArray[np.float64]] = []
        self.G = np.zeros((0, model.nv))

    def _frame_id(self, frame: str) -> int:
        if frame not in self.frame_ids:
            self.frame_ids[frame] = int(self.model.getFrameId(frame))
        return self.frame_ids[frame]

    def warn_outside_limits(self, q: NDArray[np.float64]) -> None:
        """Log each coordinate of ``q`` outside its position limits, as pink's ``check_limits`` does without a
        safety break."""
        upper, lower = self.model.upperPositionLimit, self.model.lowerPositionLimit
        outside = self.limited & ((q < lower - LIMIT_TOLERANCE) | (q > upper + LIMIT_TOLERANCE))
        for i in np.flatnonzero(outside):
            logging.warning("Value %f at index %d is out of limits: [%f, %f]", q[i], i, lower[i], upper[i])

    def frame_error(self, task: FrameTask) -> NDArray[np.float64]:
        """``task.compute_error`` at the data's frame placements."""
        current = self.data.oMf[self._frame_id(task.frame)]
        return np.asarray(pin.log(current.actInv(task.transform_target_to_world)).vector)

    def _jacobian_error(self, task: Any, configuration: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
        """A task's Jacobian and error, in pink's order of evaluation (``None``: a task of another kind)."""
        kind = type(task)
        if kind is ComTask:
            assert task.target_com is not None
            q = configuration.q
            jacobian = pin.jacobianCenterOfMass(self.model, self.data, q)
            return jacobian, pin.centerOfMass(self.model, self.data, q) - task.target_com
        if kind is FrameTask:
            assert task.transform_target_to_world is not None
            frame_id = self._frame_id(task.frame)
            current = self.data.oMf[frame_id]
            target = task.transform_target_to_world
            local = pin.getFrameJacobian(self.model, self.data, frame_id, pin.ReferenceFrame.LOCAL)
            jacobian = -pin.Jlog6(target.actInv(current)) @ local
            return jacobian, np.asarray(pin.log(current.actInv(target)).vector)
        return None

    def objective(self, configuration: Any, tasks: Sequence[Any]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The Hessian and linear term of pink's objective (``__compute_qp_objective``), bit for bit."""
        H = self.damped.copy()
        c = np.zeros(self.model.nv)
        for task in tasks:
            cost = task.cost
            fast = task.lm_damping == 0.0 and isinstance(cost, np.ndarray)
            if fast and type(task) is PostureTask:
                assert task.target_q is not None
                error = pin.difference(self.model, task.target_q, configuration.q)[self.root_nv :]
                weighted_error = cost * (-task.gain * error)
                d = self.posture_diagonal
                H[d, d] += cost * cost
                c[self.root_nv :] += -weighted_error * cost
                continue
            pair = self._jacobian_error(task, configuration) if fast else None
            if pair is None:
                H_task, c_task = task.compute_qp_objective(configuration)
                H += H_task
                c += c_task
                continue
            jacobian, error = pair
            weighted_jacobian = np.multiply(cost[:, None], jacobian, order="C")
            weighted_error = cost * (-task.gain * error)
            H += weighted_jacobian.T @ weighted_jacobian
            c += -weighted_error.T @ weighted_jacobian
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
        return self.G, np.hstack([h for _, h in pairs]) if pairs else np.zeros(0)

    def step(self, configuration: Any, tasks: Sequence[Any]) -> NDArray[np.float64]:
        """The configuration step of pink's ``solve_ik(configuration, tasks, 1.0, "daqp", damping, limits)``.

        Raises:
            NoSolutionFound: when DAQP finds no solution.
        """
        self.warn_outside_limits(configuration.q)
        H, c = self.objective(configuration, tasks)
        G, h = self.inequalities(configuration, 1.0)
        rows = len(h)
        x, _, exitflag, _ = daqp.solve(
            H, c, G, h, np.full(rows, NO_LOWER_BOUND), np.zeros(rows, dtype=c_int), primal_start=None
        )
        if exitflag <= 0:
            problem = qpsolvers.Problem(H, c, G, h)
            raise NoSolutionFound(problem, qpsolvers.Solution(problem))
        return np.asarray(x)

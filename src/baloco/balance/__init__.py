"""The dynamic balance criterion of Section 2 and the independent balance check."""

from .check import KINEMATIC_TOLERANCE, BalanceReport, check_balance, kinematic_error
from .criterion import (
    GROUND_NORMAL_MIN_Z,
    TOLERANCE_RATIO,
    ZMP_MAX_TILT,
    balance_residual,
    bounded_least_squares,
    cone_residual,
    cone_residuals,
    contact_set_residual,
    ground_height,
    inside_cones,
    multiplier_bounds,
    projected_zmp,
    usable_mask,
)
from .verdict import judge, task_verdict

__all__ = [
    "GROUND_NORMAL_MIN_Z",
    "KINEMATIC_TOLERANCE",
    "TOLERANCE_RATIO",
    "ZMP_MAX_TILT",
    "BalanceReport",
    "balance_residual",
    "bounded_least_squares",
    "check_balance",
    "cone_residual",
    "cone_residuals",
    "contact_set_residual",
    "ground_height",
    "inside_cones",
    "judge",
    "kinematic_error",
    "multiplier_bounds",
    "projected_zmp",
    "task_verdict",
    "usable_mask",
]

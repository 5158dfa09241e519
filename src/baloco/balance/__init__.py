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
from .limits import LIMIT_TOLERANCE, LimitReport, check_limits, placed_limits
from .verdict import judge, limit_reasons, limit_reasons_of, task_verdict

__all__ = [
    "GROUND_NORMAL_MIN_Z",
    "KINEMATIC_TOLERANCE",
    "LIMIT_TOLERANCE",
    "TOLERANCE_RATIO",
    "ZMP_MAX_TILT",
    "BalanceReport",
    "LimitReport",
    "balance_residual",
    "bounded_least_squares",
    "check_balance",
    "check_limits",
    "cone_residual",
    "cone_residuals",
    "contact_set_residual",
    "ground_height",
    "inside_cones",
    "judge",
    "kinematic_error",
    "limit_reasons",
    "limit_reasons_of",
    "multiplier_bounds",
    "placed_limits",
    "projected_zmp",
    "task_verdict",
    "usable_mask",
]

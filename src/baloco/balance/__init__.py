"""The dynamic balance criterion of Section 2 and the independent balance check."""

from .check import KINEMATIC_TOLERANCE, BalanceReport, check_balance, judge, kinematic_error
from .criterion import TOLERANCE_RATIO, balance_residual, cone_residual, projected_zmp, usable_mask

__all__ = [
    "KINEMATIC_TOLERANCE",
    "TOLERANCE_RATIO",
    "BalanceReport",
    "balance_residual",
    "check_balance",
    "cone_residual",
    "judge",
    "kinematic_error",
    "projected_zmp",
    "usable_mask",
]

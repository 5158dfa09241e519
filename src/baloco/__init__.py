"""baloco: dynamically balanced CoM trajectories with multiple non-coplanar contacts.

Implements Perrin, Lau and Padois, "Effective Generation of Dynamically Balanced
Locomotion with Multiple Non-coplanar Contacts" (ISRR 2015).
"""

from .balance import BalanceReport, check_balance
from .exceptions import BalocoError, OptionError, ScenarioError, SolverError, TrajectoryFormatError
from .methods import solve
from .model import Scenario, builtin_names, foot, hand, load_scenario, save_scenario
from .trajectory import Discretization, Iteration, Status, Termination, Trajectory

__version__ = "0.1.0"

__all__ = [
    "BalanceReport",
    "BalocoError",
    "Discretization",
    "Iteration",
    "OptionError",
    "Scenario",
    "ScenarioError",
    "SolverError",
    "Status",
    "Termination",
    "Trajectory",
    "TrajectoryFormatError",
    "__version__",
    "builtin_names",
    "check_balance",
    "foot",
    "hand",
    "load_scenario",
    "save_scenario",
    "solve",
]

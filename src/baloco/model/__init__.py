"""The planning problem as written: scenarios, contacts and their geometry, and the scenario generators."""

from .builder import foot, hand
from .com_limits import ComConstraint, ComLimits
from .contacts import TIME_EPS, Contact, ContactSet, Phase, Shape, ShapeKind, Support
from .generators import (
    fixed_centres,
    long_walk,
    long_walk_data,
    stepping_stones,
    stepping_stones_data,
    with_foothold_regions,
    with_regions,
)
from .parse import builtin_names, builtin_text, key_path, load_scenario, parse_scenario, parse_scenario_text
from .reference import Reference, Weights
from .robot_spec import BUILTIN_ROBOTS, ContactFrameSpec, RobotSpec
from .scenario import Scenario
from .stacked import StackedContacts
from .terrain import Box, Cylinder, Solid
from .torque_limits import TorqueConstraint, TorqueLimits
from .values import DEFAULT_GRAVITY
from .write import save_scenario, scenario_mapping

__all__ = [
    "BUILTIN_ROBOTS",
    "DEFAULT_GRAVITY",
    "TIME_EPS",
    "Box",
    "ComConstraint",
    "ComLimits",
    "Contact",
    "ContactFrameSpec",
    "ContactSet",
    "Cylinder",
    "Phase",
    "Reference",
    "RobotSpec",
    "Scenario",
    "Shape",
    "ShapeKind",
    "Solid",
    "StackedContacts",
    "Support",
    "TorqueConstraint",
    "TorqueLimits",
    "Weights",
    "builtin_names",
    "builtin_text",
    "fixed_centres",
    "foot",
    "hand",
    "key_path",
    "load_scenario",
    "long_walk",
    "long_walk_data",
    "parse_scenario",
    "parse_scenario_text",
    "save_scenario",
    "scenario_mapping",
    "stepping_stones",
    "stepping_stones_data",
    "with_foothold_regions",
    "with_regions",
]

"""Scenario generators: scenarios built by code, for scripts, studies and benchmarks.

- :mod:`.long_walk`: the gait of ``walk`` repeated for any number of steps (:func:`long_walk`, K = 6 + 13 steps).
- :mod:`.stepping_stones`: the ``stepping-stones`` walk for any stone spacing, with regions or fixed feet, and
  region variants of any scenario (:func:`fixed_centres`, :func:`with_regions`).
- :mod:`.footholds`: the next footholds after a time turned into regions a controller chooses in
  (:func:`with_foothold_regions`).

Each returns a :class:`~baloco.model.Scenario` (or its mapping in the scenario file format, ``*_data``), validated
exactly as a file is.
"""

from .footholds import FOOTHOLD_REGION, displacements, next_footholds, with_foothold_regions
from .long_walk import long_walk, long_walk_data
from .stepping_stones import fixed_centres, stepping_stones, stepping_stones_data, with_regions

__all__ = [
    "FOOTHOLD_REGION",
    "displacements",
    "fixed_centres",
    "long_walk",
    "long_walk_data",
    "next_footholds",
    "stepping_stones",
    "stepping_stones_data",
    "with_foothold_regions",
    "with_regions",
]

"""Scenarios in code: contacts made with :func:`foot` and :func:`hand`, phases added with
:meth:`~baloco.model.Contact.phase`, the scenario made by :meth:`~baloco.model.Scenario.build`.

Conventions are those of the scenario format (and of numpy and Pinocchio): SI units
(m, s, kg, rad, N), world frame with z up, vectors as 3-sequences or arrays ``(3,)``,
several of them as arrays ``(n, 3)``. Every object validates on construction by the
rules of a scenario file, with the file's key names in its errors::

    import baloco
    scenario = baloco.Scenario.build(
        mass=36.66, dt=0.1, duration=2.0, com=[0.0, 0.0, 0.6], final_com=[0.3, 0.0, 0.6],
        contacts=[
            baloco.foot("left_foot").phase(0.0, position=[0.0, 0.1, 0.0]),
            baloco.foot("right_foot").phase(0.0, 0.8, position=[0.0, -0.1, 0.0])
                                      .phase(1.2, position=[0.3, -0.1, 0.0]),
            baloco.hand("right_hand", normal=[0, 1, 0], grasp=True, max_force=150.0)
                  .phase(0.5, 1.5, position=[0.2, -0.45, 0.8]),
        ],
    )
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from .contacts import Contact, Shape

FOOT_SIZE = (0.283, 0.1045)  # [m] length, width: the paper's HRP-2 sole, the built-in scenarios' feet
UP = (0.0, 0.0, 1.0)


def foot(
    name: str,
    size: tuple[float, float] = FOOT_SIZE,
    friction: float | None = 0.8,
    normal: ArrayLike = UP,
    max_force: float | None = None,
    reach: float | None = None,
) -> Contact:
    """A rectangular sole with no phase yet (add them with :meth:`Contact.phase`).

    Args:
        name: Unique contact name, e.g. ``left_foot``.
        size: Length (along the world x axis projected on the surface, turned by a phase's yaw) and width [m].
        friction: Coulomb coefficient mu, ``None`` for no friction limit.
        normal: Surface normal ``(3,)``, from the ground into the robot (normalised).
        max_force: Largest norm of the contact's force [N], ``None`` for none.
        reach: Largest CoM distance from the contact's position while it is made [m], ``None`` for none.
    """
    return Contact(name, Shape("rectangle", size=size), np.asarray(normal, dtype=float), friction, (), reach, max_force)


def hand(
    name: str,
    normal: ArrayLike = UP,
    friction: float | None = None,
    grasp: bool = False,
    max_force: float | None = None,
    points: Sequence[Sequence[float]] | ArrayLike | None = None,
    reach: float | None = None,
) -> Contact:
    """A hand (one contact point, or several) with no phase yet (add them with :meth:`Contact.phase`).

    Args:
        name: Unique contact name, e.g. ``right_hand``.
        normal: Surface normal ``(3,)``, from the surface into the robot (normalised).
        friction: Coulomb coefficient mu, ``None`` for no friction limit (ignored by a grasp: it grips).
        grasp: Whether the hand grips (a rail, a handle) and may pull along the line through the CoM;
            requires ``max_force``.
        max_force: Largest norm of the contact's force [N], ``None`` for none.
        points: Offsets ``(n, 3)`` [m] of several contact points from a phase's position; ``None`` for one point.
        reach: Largest CoM distance from the contact's position while it is made [m], ``None`` for none.
    """
    shape = Shape("point") if points is None else Shape("points", offsets=np.asarray(points, dtype=float))
    return Contact(name, shape, np.asarray(normal, dtype=float), friction, (), reach, max_force, grasp)

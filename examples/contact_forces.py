"""Contact forces and force limits: each contact's force in newtons, and a ``max_force`` that caps the hand.

``walk-hand`` walks with the right hand on a wall while the right foot swings. Planned as it is, the hand takes
what balance needs; with ``max_force`` on the hand, no sample asks it for more than the limit and the feet take the
rest. Forces are on the robot, world frame. Run: python examples/contact_forces.py
"""

from __future__ import annotations

import dataclasses
import sys

import numpy as np

import baloco

LIMIT = 40.0  # [N] on the hand


def peak(trajectory: baloco.Trajectory, name: str) -> float:
    """The largest norm of a contact's force [N]."""
    return float(np.max(np.linalg.norm(trajectory.forces(name), axis=1)))


def main() -> int:
    scenario = baloco.load_scenario("walk-hand")
    free = baloco.solve(scenario)
    weight = scenario.mass * float(np.linalg.norm(scenario.gravity))
    print(f"M |g| = {weight:.0f} N; contacts: {', '.join(c.name for c in scenario.contacts)}")
    for name in (c.name for c in scenario.contacts):
        print(f"  {name:11s} peak {peak(free, name):6.1f} N")
    capped = baloco.solve(scenario.with_contact(dataclasses.replace(scenario.contact("right_hand"), max_force=LIMIT)))
    hand = peak(capped, "right_hand")
    print(f"with max_force {LIMIT:g} N on the right hand: its peak {hand:.1f} N, status {capped.status.value}")
    within = hand <= LIMIT * (1 + 1e-6)
    print(f"hand force within its limit: {within}")
    return 0 if within and capped.is_balanced else 3


if __name__ == "__main__":
    sys.exit(main())

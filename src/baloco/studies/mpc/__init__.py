"""Closed-loop (MPC) studies: how the receding-horizon controller behaves when run and when pushed.

- :mod:`.runs`: undisturbed closed-loop runs of the walks (solve time per period, falls, closeness);
- :mod:`.push_sweep`: the push map, the largest push each controller survives, by bisection (one cell per
  variant, method, phase and direction); :mod:`.push_study` runs it on the study runner (``baloco push-sweep``);
  :mod:`.push_bound` separates the two closed loops of a cell;
- :mod:`.footholds`: the map's foothold-adaptation column against fixed footholds;
- :mod:`.grasp`: the largest push ``stairs-grasp`` survives with the hand grasping, pushing, or absent;
- :mod:`.push_claims` and :mod:`.section`: the MPC section of ``results.md``.
"""

"""Feasibility maps: where a scenario can be planned as its parameters vary.

- :mod:`.study`: ``baloco feasibility``, one planning solve per cell of a grid of scenario keys (:mod:`.keys`),
  written as it runs; :mod:`.maps` turns the cells into the verdict grid and its figure;
- :mod:`.stairs`: the largest step-up height of ``stairs`` against its step length, with and without the hand;
- :mod:`.stepping`: aqp choosing footholds inside regions against fixed footholds, and the largest stone
  spacing each plans;
- :mod:`.timing`: which scenarios become done when the planner chooses their touch-downs (free timing).
"""

"""Studies built on the library, one room (subpackage) per purpose; nothing in the library imports them.

- :mod:`.runner`: what every study shares: running its cells (in this process or on Dask), the incremental
  CSV table, and the claims and numbers that ``results.md`` is written from.
- :mod:`.paper`: the paper's Sections 3 and 4 (claims, figures, measures) and the ``results.md`` writer.
- :mod:`.mpc`: closed-loop studies: undisturbed runs, the push map (``baloco push-sweep``) and its bounds,
  foothold adaptation, what a grasp buys, and the MPC section of ``results.md``.
- :mod:`.feasibility`: where planning succeeds as parameters vary: ``baloco feasibility``, the ``stairs``
  step-up map, and the stepping-stones study of optimised contact positions.
- :mod:`.bench`: comparisons with IPOPT: the speed benchmarks of ``baloco bench`` (Dask scaling included) and
  the optimality study of ``baloco optimality``, which share the IPOPT baselines.
- :mod:`.robot`: whole-body execution of the plans on Romeo.
- :mod:`.reproduce`: ``baloco reproduce``, which puts every room's section into ``results.md``.

Each room imports the library and :mod:`.runner`; the exceptions, each a study that reuses another room's
measurement, are listed in ``tests/test_layers.py`` (``STUDY_ROOMS``). Only the command line imports studies.
"""

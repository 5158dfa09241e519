"""Comparisons with IPOPT, and how fast things run.

- :mod:`.run`: ``baloco bench``: the speed of both methods against the paper and IPOPT head-on
  (:mod:`.timing`, :mod:`.fppsca`), scaling with K, memory, the whole-body IK (:mod:`.whole_body_ik`) and the
  study runner's scaling on Dask (:mod:`.dask_scaling`), written by :mod:`.report`;
- :mod:`.optimality` and :mod:`.optimality_report`: ``baloco optimality``, how complete aqp and how optimal
  fppsca are against many IPOPT starts;
- :mod:`.baselines`: IPOPT (CasADi) on the paper's problems (8) and (13), which both use.
"""

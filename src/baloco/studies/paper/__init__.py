"""The paper's experiments (Perrin et al., ISRR 2015): Section 3.3 with aqp and Section 4.3 with fppsca.

:mod:`.claims` runs them and sets each claim beside this run's measurement, :mod:`.figures` draws Figs. 2-4
and 6-8, :mod:`.measures` holds the quantities read off the trajectories, and :mod:`.report` writes
``results.md`` and ``results.json`` from every section.
"""

"""Section 3 method: the bilinear objective J1 minimised by alternating convex QPs.

- :mod:`.problem`: options, problem (8) transcribed into arrays (:func:`build`) and the usable test;
- :mod:`.regions`: the contact positions of region phases as decisions of the CoM step;
- :mod:`.steps`: the alpha step (batched NNLS) and the CoM step (banded solve or SOCP);
- :mod:`.solver`: the loop, the result and the registration (:data:`METHOD`).
"""

from .problem import NAME, AqpOptions, AqpProblem, build, usable
from .solver import METHOD, AqpSolver, alpha_step, run, warm_start, window_options

__all__ = [
    "METHOD",
    "NAME",
    "AqpOptions",
    "AqpProblem",
    "AqpSolver",
    "alpha_step",
    "build",
    "run",
    "usable",
    "warm_start",
    "window_options",
]

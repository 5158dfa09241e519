"""Section 4 method: CoM jerk MPC with balance as non-convex quadratic constraints, by FPP-SCA.

- :mod:`.problem`: options, problem (13) transcribed into arrays (:func:`build`);
- :mod:`.facets`: the facets of the balance cone (eq. 12) and their cache;
- :mod:`.socp`: each convex restriction as a sparse SOCP (columns and constant rows: :mod:`.layout`; row
  names: :mod:`.rows`);
- :mod:`.subsolve`: the SOCP handed to :func:`baloco.conic.solve_socp` (its banded interior-point method, or
  Clarabel), with the rule of the cones a large subproblem leaves out;
- :mod:`.guess` and :mod:`.solver`: first guess, loop and result.
- :mod:`.memo`: what a scenario alone fixes (its transcription, point use, facet planes), kept per scenario object;
  :mod:`.pattern`: sparse patterns kept by structure.
"""

from .facet_cache import FacetCache
from .facets import Facets, PaperFacetsError
from .problem import NAME, FppscaOptions, FppscaProblem, build, reference_positions
from .solver import METHOD, FppscaSolver, run, warm_start, window_options

__all__ = [
    "METHOD",
    "NAME",
    "FacetCache",
    "Facets",
    "FppscaOptions",
    "FppscaProblem",
    "FppscaSolver",
    "PaperFacetsError",
    "build",
    "reference_positions",
    "run",
    "warm_start",
    "window_options",
]

"""The planning methods behind :func:`baloco.solve`, registered in :data:`METHODS`.

- :mod:`.registry`: the method contract (:class:`Method`, what a method is and what it can do) and
  :func:`register`;
- :mod:`.plan`: :func:`solve`, the one solve: a method's plan judged once, with the capturability
  certificate (:mod:`.terminal`);
- :mod:`.warm`: :class:`WarmStart`, a solve's start from a previous plan;
- :mod:`.loop`: the subproblem loop's shared bookkeeping;
- :mod:`.rows`: the cone rows the methods share (friction cones, normal and linear rows, reach limits), solved
  by :mod:`baloco.conic`;
- :mod:`.nnls`: batched non-negative least squares;
- :mod:`.aqp` (Section 3) and :mod:`.fppsca` (Section 4): the methods.
"""

from . import aqp, fppsca
from .registry import (
    DEFAULT_METHOD,
    METHODS,
    Formulation,
    Method,
    WindowRequest,
    get,
    parse_options,
    prepare,
    register,
    registered,
    unregister,
)
from .warm import COLD, WarmStart

register(aqp.METHOD)
register(fppsca.METHOD)

from .plan import solve  # noqa: E402  (after registration: it plans with the registered methods)

__all__ = [
    "COLD",
    "DEFAULT_METHOD",
    "METHODS",
    "Formulation",
    "Method",
    "WarmStart",
    "WindowRequest",
    "get",
    "parse_options",
    "prepare",
    "register",
    "registered",
    "solve",
    "unregister",
]

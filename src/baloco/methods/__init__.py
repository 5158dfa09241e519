"""The planning methods behind :func:`baloco.solve`, registered in :data:`METHODS`.

- :mod:`.registry`: the method contract (:class:`Method`) and :func:`register`;
- :mod:`.plan`: :func:`solve`, a method's solve with the capturability certificate (:mod:`.terminal`);
- :mod:`.loop`: the subproblem loop's shared bookkeeping;
- :mod:`.rows`: the cone rows the methods share (friction cones, normal and linear rows, reach limits), solved
  by :mod:`baloco.conic`;
- :mod:`.nnls`: batched non-negative least squares;
- :mod:`.aqp` (Section 3) and :mod:`.fppsca` (Section 4): the methods.
"""

from . import aqp, fppsca
from .registry import METHODS, Method, parse_options, register

register(aqp.METHOD)
register(fppsca.METHOD)

from .plan import solve  # noqa: E402  (after registration: it plans with the registered methods)

__all__ = ["METHODS", "Method", "parse_options", "register", "solve"]

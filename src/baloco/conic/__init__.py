"""A conic QP solver of its own: a banded interior-point method for second-order cone programs whose
constraints are local in a chain of stages (a trajectory's samples), with Clarabel as an option and fallback.

One call, :func:`solve_socp`, solves a :class:`SocpProblem` (Clarabel's form: min x'Px/2 + q'x subject to
b - A x in a product of zero, non-negative and second-order cones) from a :class:`Start` (a primal guess,
known multipliers, a previous :class:`Solution` of the same sparsity) and returns a :class:`Solution`;
a failure raises :class:`~baloco.exceptions.SolverError`; :func:`resume_socp` continues the last solve of an
interior-point solution to a tighter tolerance, on the numbers it solved. Behind it:

- :mod:`.ipm`: Mehrotra's predictor-corrector in the Nesterov-Todd scaling, Clarabel's termination test;
- :mod:`.kkt`: its reduced KKT system, banded stage by stage, with compiled kernels (:mod:`.band`,
  :mod:`.newton`, :mod:`.cones`; their arrays bundled in :mod:`.arrays`);
- :mod:`.screen`: the cones far inside left out of a large problem (a :class:`ScreenRule`);
- :mod:`.clarabel_calls`: Clarabel's cones, settings, one solve and its status test;
- :mod:`.compiled` and :mod:`.pattern`: compiled kernels (numba, loaded on first use) and compressed
  sparse matrices from their entries, which transcriptions use as well.

It imports nothing from baloco but :mod:`baloco.exceptions`.
"""

from .clarabel_calls import clarabel_cones, clarabel_settings, nonnegative, second_order, solve_clarabel, zero
from .compiled import compile_kernels, kernel
from .kkt import StructureError
from .pattern import compressed
from .problem import ConeDims, Margin, ScreenRule, SocpProblem
from .screen import may_leave_out
from .solution import Attempt, Backend, SocpSettings, Solution, SolveStatus, Start
from .solve import resume_socp, solve_socp

__all__ = [
    "Attempt",
    "Backend",
    "ConeDims",
    "Margin",
    "ScreenRule",
    "SocpProblem",
    "SocpSettings",
    "Solution",
    "SolveStatus",
    "Start",
    "StructureError",
    "clarabel_cones",
    "clarabel_settings",
    "compile_kernels",
    "compressed",
    "kernel",
    "may_leave_out",
    "nonnegative",
    "resume_socp",
    "second_order",
    "solve_clarabel",
    "solve_socp",
    "zero",
]

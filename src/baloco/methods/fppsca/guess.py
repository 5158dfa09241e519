"""The first iterate of the FPP-SCA loop (the option ``initial_guess``): the reference, a zero or tracking jerk,
aqp's plan, or a given jerk."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from ...exceptions import OptionError
from .. import aqp
from ..warm import WarmStart
from . import layout
from .problem import FppscaOptions, FppscaProblem

Iterate = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]
"""CoM positions and accelerations ``(K+1, 3)`` and a consistent jerk ``(K, 3)``."""


def initial_guess(p: FppscaProblem, options: FppscaOptions, warm: WarmStart) -> Iterate:
    """First iterate: CoM positions and accelerations ``(K+1, 3)``, and a consistent jerk ``(K, 3)`` (the warm
    start's jerks when it brings some, else the option ``initial_guess``).

    Raises:
        OptionError: when a given jerk is not a finite ``(K, 3)`` array.
    """
    guess = options.initial_guess
    k = p.num_intervals
    zero = np.zeros((k, 3))
    if warm.initial_guess is None:
        if guess == "zero":
            x, _, a = p.states(zero)
            return x, a, zero
        if guess == "tracking":
            jerk = tracking_jerk(p)
            x, _, a = p.states(jerk)
            return x, a, jerk
        if guess == "aqp":
            return aqp_guess(p)
        com = p.reference.copy()
        com[0] = p.initial_state[0]
        acc = np.where(p.flight[:, None], p.gravity[None, :], 0.0)
        acc[0] = p.initial_state[2]
        return com, acc, zero
    jerk = np.asarray(warm.initial_guess, dtype=float)
    if jerk.shape != (k, 3) or not np.isfinite(jerk).all():
        raise OptionError("initial_guess", f"expected a finite jerk array of shape {(k, 3)}, got {jerk.shape}")
    x, _, a = p.states(jerk)
    return x, a, jerk


def tracking_jerk(p: FppscaProblem) -> NDArray[np.float64]:
    """The jerk minimising J2 with no constraint but the dynamics (a sparse, banded KKT solve)."""
    lay = layout.Layout.of(np.zeros(p.num_intervals + 1, dtype=np.int64))
    hessian, gradient = layout.objective_terms(p, lay)
    dynamics, rhs = layout.dynamics(p, lay)
    hessian = hessian + sp.triu(hessian, k=1).T
    kkt = sp.bmat([[hessian, dynamics.T], [dynamics, None]], format="csc")
    solution = spla.spsolve(kkt, np.concatenate([-gradient, rhs]))
    return lay.jerk(np.asarray(solution[: lay.size]), p.initial_state[2], p.scenario.dt)


def aqp_guess(p: FppscaProblem) -> Iterate:
    """aqp's plan of the scenario (with the same CoM limits) as a first iterate, with a zero jerk."""
    result = aqp.METHOD.plan(p.scenario, p.limits)
    com = result.com.copy()
    acc = np.vstack([result.com_acceleration, result.com_acceleration[-1:]])
    com[0], acc[0] = p.initial_state[0], p.initial_state[2]
    return com, acc, np.zeros((p.num_intervals, 3))

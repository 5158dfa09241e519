"""Oracles for aqp's compiled per-subproblem arithmetic (:mod:`baloco.methods.aqp.fast`): each kernel against the
numpy form it replaces, on random rows, and the extrapolated window alternation against the plain one."""

from __future__ import annotations

import itertools

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from baloco.balance import usable_mask
from baloco.methods import WarmStart, prepare
from baloco.methods.aqp import AqpOptions, build, fast, run
from baloco.methods.nnls import batched_nnls
from baloco.trajectory import Termination
from builders import builtin, examples

coordinate = st.integers(-1500, 1500).map(lambda i: i / 1000)


@st.composite
def rows_of_points(draw: st.DrawFn) -> dict[str, np.ndarray]:
    """Random padded rows of contact points (unit normals, finite and infinite friction) with CoM positions."""
    rows, n = draw(st.integers(1, 6)), draw(st.integers(1, 8))
    points = draw(arrays(np.float64, (rows, n, 3), elements=coordinate))
    normals = draw(arrays(np.float64, (rows, n, 3), elements=coordinate)) + np.array([0.0, 0.0, 2.0])
    normals /= np.linalg.norm(normals, axis=2, keepdims=True)
    friction = draw(arrays(np.float64, (rows, n), elements=st.sampled_from([0.3, 0.7, 1.2, np.inf])))
    com = draw(arrays(np.float64, (rows + 1, 3), elements=coordinate)) + np.array([0.0, 0.0, 0.8])
    valid = draw(arrays(np.bool_, (rows, n)))
    used = draw(arrays(np.bool_, (rows, n))) & valid
    return {"points": points, "normals": normals, "friction": friction, "com": com, "valid": valid, "used": used}


def numpy_accelerations(com: np.ndarray, v0: np.ndarray, dt: float) -> np.ndarray:
    velocity = (com[1:] - com[:-1]) / dt
    out = np.empty_like(velocity)
    out[0] = (velocity[0] - v0) / dt
    out[1:] = (velocity[1:] - velocity[:-1]) / dt
    return out


@settings(max_examples=examples(150))
@given(rows_of_points(), st.sampled_from([0.0, 1e-4, 0.05]))
def test_compiled_alpha_step_is_the_numpy_one_bit_for_bit(case: dict[str, np.ndarray], margin: float) -> None:
    """The compiled alpha step's multipliers equal, bit for bit, the batched NNLS on the numpy usable mask,
    demand M (g - a_i) and generators c_ij - x_i (the alpha step's numpy form)."""
    prepare("aqp")
    points, normals, friction, com, valid = (case[k] for k in ("points", "normals", "friction", "com", "valid"))
    rows = len(points)
    v0, dt, mass, gravity = np.array([0.1, 0.0, -0.2]), 0.1, 36.0, np.array([0.0, 0.0, -9.81])
    mask = valid & usable_mask(points, normals, friction * (1.0 - margin), com[:rows])
    demand = mass * (gravity[None, :] - numpy_accelerations(com, v0, dt))
    expected = batched_nnls(points - com[:rows, None, :], demand, mask)
    alpha = np.zeros(valid.shape)
    fast.alpha_rows(points, normals, friction, valid, 1.0 - margin, com, v0, dt, mass, gravity, alpha)
    np.testing.assert_array_equal(alpha, expected)
    used = case["used"]
    assert fast.used_usable(points, normals, friction, 1.0 - margin, com, used) == bool(np.all(mask[used]))


@settings(max_examples=examples(100))
@given(rows_of_points(), arrays(np.float64, (6, 8), elements=st.floats(0.0, 50.0)))
def test_compiled_residuals_match_numpy(case: dict[str, np.ndarray], weights: np.ndarray) -> None:
    """||eps_i|| and the largest |a| component of the kernel match the numpy residuals M (g - a_i) -
    sum_j alpha_ij (c_ij - x_i) and accelerations to round-off."""
    prepare("aqp")
    points, com = case["points"], case["com"]
    rows, n = points.shape[:2]
    alpha = weights[:rows, :n].copy()
    v0, dt, mass, gravity = np.array([0.0, 0.3, 0.0]), 0.02, 50.0, np.array([0.0, 0.0, -9.81])
    a = numpy_accelerations(com, v0, dt)
    eps = mass * (gravity[None, :] - a) - np.einsum("kn,knd->kd", alpha, points - com[:rows, None, :])
    norms = np.empty(rows)
    peak = fast.residual_norms(points, com, alpha, v0, dt, mass, gravity, norms)
    np.testing.assert_allclose(norms, np.linalg.norm(eps, axis=1), rtol=1e-12, atol=1e-9)
    assert peak == np.max(np.abs(a)) == fast.peak_acceleration(com, v0, dt)


def test_extrapolated_windows_keep_j1_falling_and_end_balanced() -> None:
    """With ``extrapolate`` (what a window asks) J1 never rises from one subproblem to the next (round-off 1e-9
    relative) and the plan meets the tolerance, from the straight line and from a perturbed warm start."""
    problem = build(builtin("walk"))
    options = AqpOptions(extrapolate=True, tolerance=0.18)
    line = run(problem, options)
    shaken = line.com + 0.004 * np.sin(np.arange(len(line.com)))[:, None]
    for plan in (line, run(problem, options, WarmStart(initial_guess=shaken))):
        objectives = [i.objective for i in plan.solver.iterations]
        assert all(b <= a * (1 + 1e-9) for a, b in itertools.pairwise(objectives))
        assert plan.solver.termination is Termination.CONVERGED

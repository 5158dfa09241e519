"""Oracles for the exact triple integrator."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from baloco.trajectory.integrator import integrate, transition
from builders import examples

finite = st.floats(-5.0, 5.0, allow_nan=False)


def test_transition_is_the_matrix_exponential() -> None:
    """A and B equal the exact zero-order-hold discretisation of d/dt (x, v, a) = (v, a, j), by expm."""
    dt = 0.137
    continuous = np.zeros((4, 4))
    continuous[0, 1] = continuous[1, 2] = continuous[2, 3] = 1.0
    exact = expm(continuous * dt)
    a, b = transition(dt)
    np.testing.assert_allclose(a, exact[:3, :3], atol=1e-14)
    np.testing.assert_allclose(b, exact[:3, 3], atol=1e-14)


@settings(max_examples=examples(15), deadline=None)
@given(
    initial=arrays(np.float64, (3, 3), elements=finite),
    jerk=arrays(np.float64, (6, 3), elements=st.floats(-50.0, 50.0, allow_nan=False)),
)
def test_integrator_matches_fine_step_integration(initial: np.ndarray, jerk: np.ndarray) -> None:
    """x, v, a at the samples match an adaptive ODE integration of the piecewise-constant jerk."""
    dt = 0.1
    x, v, a = integrate(initial, jerk, dt)
    state = initial.copy()
    for i in range(len(jerk)):

        def rhs(_t: float, y: np.ndarray, j: np.ndarray = jerk[i]) -> np.ndarray:
            s = y.reshape(3, 3)
            return np.concatenate([s[1], s[2], j])

        state = solve_ivp(rhs, (0.0, dt), state.ravel(), rtol=1e-12, atol=1e-12).y[:, -1].reshape(3, 3)
        scale = 1.0 + np.abs(state).max()
        np.testing.assert_allclose(x[i + 1], state[0], atol=1e-8 * scale)
        np.testing.assert_allclose(v[i + 1], state[1], atol=1e-8 * scale)
        np.testing.assert_allclose(a[i + 1], state[2], atol=1e-8 * scale)


@settings(max_examples=examples(5), deadline=None)
@given(
    initial=arrays(np.float64, (3, 3), elements=finite),
    jerk=arrays(np.float64, (9, 3), elements=st.floats(-50.0, 50.0, allow_nan=False)),
)
def test_integrator_matches_many_tiny_steps(initial: np.ndarray, jerk: np.ndarray) -> None:
    """x, v, a at the samples match 2000 fixed small steps per interval of the jerk, to their O(h) error."""
    dt, substeps = 0.05, 2000
    x, v, a = integrate(initial, jerk, dt)
    h = dt / substeps
    steps = np.empty((len(jerk), 3, 3))  # x, v, a after each interval's small steps, axis by axis in floats:
    for axis in range(3):  # the same operations as on 3-vectors, several times faster
        px, pv, pa = (float(initial[k, axis]) for k in range(3))
        for i in range(len(jerk)):
            j = float(jerk[i, axis])
            for _ in range(substeps):
                px, pv, pa = px + h * pv + h * h / 2 * pa, pv + h * pa, pa + h * j
            steps[i, :, axis] = px, pv, pa
    for i in range(len(jerk)):
        px, pv, pa = steps[i]
        elapsed = (i + 1) * dt
        bound = h * elapsed * (1.0 + float(np.abs(jerk).max())) * (1.0 + elapsed)
        np.testing.assert_allclose(x[i + 1], px, atol=bound)
        np.testing.assert_allclose(v[i + 1], pv, atol=bound)
        np.testing.assert_allclose(a[i + 1], pa, atol=1e-9 * (1.0 + float(np.abs(pa).max())))


def test_zero_jerk_is_the_constant_acceleration_parabola() -> None:
    """With no jerk, x(t) = x0 + v0 t + a0 t^2 / 2 exactly (analytic case)."""
    initial = np.array([[0.1, 0.2, 0.3], [1.0, -1.0, 0.5], [0.0, 0.0, -9.81]])
    x, v, a = integrate(initial, np.zeros((10, 3)), 0.1)
    t = np.arange(11)[:, None] * 0.1
    np.testing.assert_allclose(x, initial[0] + initial[1] * t + initial[2] * t * t / 2, atol=1e-14)
    np.testing.assert_allclose(v, initial[1] + initial[2] * t, atol=1e-14)
    np.testing.assert_allclose(a, np.broadcast_to(initial[2], (11, 3)), atol=0)


@settings(max_examples=examples(30), deadline=None)
@given(
    initial=arrays(np.float64, (3, 3), elements=finite),
    jerk=arrays(np.float64, st.tuples(st.integers(0, 40), st.just(3)), elements=st.floats(-50.0, 50.0)),
    dt=st.floats(0.005, 0.3),
)
def test_integrator_is_the_recursion_of_the_transition(initial: np.ndarray, jerk: np.ndarray, dt: float) -> None:
    """The summed steps equal s_{i+1} = A s_i + B j_i applied one step at a time, to rounding."""
    a_step, b_step = transition(dt)
    x, v, a = integrate(initial, jerk, dt)
    state = initial.copy()
    assert x.shape == v.shape == a.shape == (len(jerk) + 1, 3)
    for i in range(len(jerk) + 1):
        scale = 1.0 + np.abs(state).max()
        np.testing.assert_allclose(np.stack([x[i], v[i], a[i]]), state, rtol=0, atol=1e-12 * scale * (i + 1))
        if i < len(jerk):
            state = a_step @ state + b_step[:, None] * jerk[i][None, :]


@settings(max_examples=examples(30), deadline=None)
@given(
    initial=arrays(np.float64, (3, 3), elements=finite),
    steps=st.integers(0, 40),
    dt=st.floats(1e-3, 0.3),
    seed=st.integers(0, 2**32 - 1),
)
def test_integrator_is_the_numpy_sum_of_its_steps_bit_for_bit(
    initial: np.ndarray, steps: int, dt: float, seed: int
) -> None:
    """The compiled integrator gives, bit for bit (signed zeros too), the numpy form: each quantity its initial
    value plus the cumulative sum of its steps, a first, then v (from a_i), then x."""
    jerk = np.random.default_rng(seed).normal(size=(steps, 3)) * 30.0
    x0, v0, a0 = initial
    step = np.zeros((steps + 1, 3))
    step[1:] = dt * jerk
    acc = a0 + np.cumsum(step, axis=0)
    step[1:] = dt * acc[:-1] + (dt * dt / 2.0) * jerk
    vel = v0 + np.cumsum(step, axis=0)
    step[1:] = dt * vel[:-1] + (dt * dt / 2.0) * acc[:-1] + (dt**3 / 6.0) * jerk
    com = x0 + np.cumsum(step, axis=0)
    for got, expected in zip(integrate(initial, jerk, dt), (com, vel, acc), strict=True):
        np.testing.assert_array_equal(got, expected)
        np.testing.assert_array_equal(np.signbit(got), np.signbit(expected))

"""Oracles for the controller's state filter and mass-ratio estimate (issue 12)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from baloco.control import mpc
from baloco.control.estimator import MassRatio, SteadyKalman, increments, steady_gain
from baloco.control.plant import Disturbances
from baloco.exceptions import OptionError
from builders import builtin


@given(st.floats(0.01, 0.2), st.floats(0.01, 5.0), st.floats(1e-4, 0.05))
def test_position_only_gain_is_the_analytic_alpha_beta_filter(dt: float, accel: float, noise: float) -> None:
    """Measuring x only, the steady gain is Kalata's alpha-beta filter: lambda = sigma_a dt^2 / sigma_x."""
    gain, _ = steady_gain(dt, accel, noise, None)
    lam = accel * dt * dt / noise
    r = (4.0 + lam - math.sqrt(8.0 * lam + lam * lam)) / 4.0
    alpha = 1.0 - r * r
    beta = 2.0 * (2.0 - alpha) - 4.0 * math.sqrt(1.0 - alpha)
    np.testing.assert_allclose(gain[:, 0], [alpha, beta / dt], rtol=1e-6)


def test_filter_error_variance_matches_the_riccati_solution() -> None:
    """On a simulated double integrator with the assumed noises, the velocity error has the Riccati posterior sigma."""
    dt, sigma, accel = 0.1, 0.005, 0.2
    kf = SteadyKalman(dt, sigma, accel, gate=1e9)
    rng = np.random.default_rng(0)
    x, v = np.zeros(3), np.zeros(3)
    errors, raw = [], []
    for _ in range(4000):
        w = rng.normal(0.0, accel, 3)
        x, v = x + v * dt + w * dt * dt / 2, v + w * dt
        kf.predict(np.zeros(3), np.zeros(3))
        measured_v = v + rng.normal(0.0, sigma / dt, 3)
        kf.update(x + rng.normal(0.0, sigma, 3), measured_v)
        assert kf.velocity is not None
        errors.append(kf.velocity - v)
        raw.append(measured_v - v)
    a = np.array([[1.0, dt], [0.0, 1.0]])
    g = np.array([[dt * dt / 2], [dt]])
    gain, innovation = steady_gain(dt, accel, sigma, sigma / dt)
    prior = innovation - np.diag([sigma**2, (sigma / dt) ** 2])  # H P H' with H = I
    posterior = (np.eye(2) - gain) @ prior
    assert np.allclose(a @ posterior @ a.T + accel**2 * g @ g.T, prior, rtol=1e-6)  # the Riccati fixed point
    measured = float(np.std(np.array(errors)[100:]))
    assert measured == pytest.approx(math.sqrt(posterior[1, 1]), rel=0.1)
    assert measured < 0.6 * float(np.std(raw))


def test_gate_resets_to_a_push() -> None:
    """A velocity jump beyond the gate is taken at once: the estimate equals the measurement."""
    kf = SteadyKalman(0.1, 0.005, 0.2, gate=3.0)
    kf.update(np.zeros(3), np.zeros(3))
    kf.predict(np.zeros(3), np.zeros(3))
    jumped = np.array([0.0, 0.3, 0.0])
    assert kf.update(np.zeros(3), jumped)
    np.testing.assert_array_equal(kf.velocity, jumped)


@given(st.floats(-2.0, 2.0), st.floats(-2.0, 2.0), st.floats(-1.0, 1.0))
def test_increments_integrate_a_linear_command_exactly(a0: float, jerk: float, v0: float) -> None:
    """For a = a0 + j tau over dt, the increments are a0 dt + j dt^2/2 and a0 dt^2/2 + j dt^3/6."""
    dt = 0.1
    dv, dx = increments(lambda tau: np.full(3, a0 + jerk * tau), dt)
    np.testing.assert_allclose(dv, a0 * dt + jerk * dt**2 / 2, atol=1e-14)
    np.testing.assert_allclose(dx, a0 * dt**2 / 2 + jerk * dt**3 / 6, atol=1e-14)


@pytest.mark.parametrize("mass_error", [-0.3, 0.1, 0.3])
def test_mass_ratio_converges_on_a_synthetic_plant(mass_error: float) -> None:
    """On a plant realising g + r (a_sent - g), noisy, the corrected command makes r_hat -> r = 1 / (1 + error)."""
    g = np.array([0.0, 0.0, -9.81])
    estimate = MassRatio(g, rate=0.1)
    ratio = 1.0 / (1.0 + mass_error)
    rng = np.random.default_rng(1)
    for _ in range(200):
        planned = rng.normal(0.0, 1.0, 3)
        sent = estimate.corrected(lambda _tau, p=planned: p)(0.0)
        realised = g + ratio * (sent - g) + rng.normal(0.0, 0.7, 3)  # 5 cm/s velocity noise over 0.1 s
        estimate.update(sent, realised)
    assert estimate.ratio == pytest.approx(ratio, abs=0.03)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "mass_error", "noise"),
    [("walk", 0.3, 0.005), ("walk-hand", -0.3, 0.005), ("walk", 0.1, 0.0)],
)
def test_fppsca_closed_loop_survives_mass_error_and_noise(name: str, mass_error: float, noise: float) -> None:
    """fppsca in closed loop does not fall (the plant's physical fall criterion) with a mass error and noise."""
    closed = mpc.run(builtin(name), mpc.MpcOptions(method="fppsca"), Disturbances(mass_error=mass_error, noise=noise))
    assert not closed.fell, closed.fall_reason


@pytest.mark.slow
def test_fppsca_closed_loop_survives_the_lateral_push() -> None:
    """fppsca catches an 8 N s lateral push at t = 1.0 s on fpp-walk (the issue-12 case)."""
    from baloco.control.plant import Push

    push = Push(1.0, np.array([0.0, -8.0, 0.0]))
    closed = mpc.run(builtin("fpp-walk"), mpc.MpcOptions(method="fppsca"), Disturbances(pushes=(push,)))
    assert not closed.fell, closed.fall_reason


@pytest.mark.slow
def test_fppsca_closed_loop_lands_the_jump() -> None:
    """fppsca in closed loop lands the jump (windows keep the CoM above 60 % of its initial height)."""
    closed = mpc.run(builtin("jump"), mpc.MpcOptions(method="fppsca"))
    assert not closed.fell, closed.fall_reason


@pytest.mark.parametrize(
    ("name", "value"),
    [("sensor_noise", -0.001), ("process_noise", 0.0), ("innovation_gate", -1.0), ("mass_adaptation", 1.5)],
)
def test_bad_estimator_option_is_an_option_error(name: str, value: float) -> None:
    """An estimator option out of range is an OptionError naming it."""
    with pytest.raises(OptionError, match=name):
        mpc.MpcOptions(**{name: value})


@given(
    st.floats(0.01, 0.2),
    st.floats(0.01, 5.0),
    st.floats(1e-4, 0.05),
    st.one_of(st.none(), st.floats(1e-3, 1.0)),
)
def test_filter_riccati_is_scipys_discrete_are(dt: float, accel: float, noise: float, velocity: float | None) -> None:
    """The doubling solution of the filter Riccati equation equals scipy's solve_discrete_are (another algorithm),
    or solves the equation where scipy finds the pencil too ill-conditioned."""
    import scipy.linalg as sla

    from baloco.control.estimator import filter_riccati

    a = np.array([[1.0, dt], [0.0, 1.0]])
    g = np.array([[dt * dt / 2.0], [dt]])
    q = accel**2 * (g @ g.T)
    h, r = (
        (np.array([[1.0, 0.0]]), np.array([[noise**2]]))
        if velocity is None
        else (np.eye(2), np.diag([noise**2, velocity**2]))
    )
    try:
        expected = sla.solve_discrete_are(a.T, h.T, q, r)
    except ValueError:  # scipy refuses ill-conditioned pencils (tiny q and r): the equation itself is the oracle
        p = filter_riccati(a, h, q, r)
        gain = a @ p @ h.T @ np.linalg.inv(h @ p @ h.T + r)
        np.testing.assert_allclose(a @ p @ a.T - gain @ h @ p @ a.T + q, p, rtol=1e-8, atol=1e-14)
        return
    np.testing.assert_allclose(filter_riccati(a, h, q, r), expected, rtol=1e-8, atol=1e-14)

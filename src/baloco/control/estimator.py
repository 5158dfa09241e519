"""State and mass-ratio estimation for the receding-horizon controller (docs/mpc.md).

The controller sees the plant through noisy measurements of the CoM position
and velocity, and through a model mass ``M`` that may differ from the plant's
``M_true``. Two estimators close that gap:

- :class:`SteadyKalman`: a steady-state Kalman filter of the CoM, the same on
  each axis. The model is the double integrator x' = v, v' = u + w, with u the
  acceleration the plan expects over the period and w a white acceleration
  disturbance, constant over a period, of standard deviation
  ``process_noise``; the measurement is (x, v) with the plant's noise
  convention (position sigma, velocity sigma / dt). Its gain solves the
  discrete algebraic Riccati equation once. A velocity innovation beyond
  ``gate`` standard deviations (a push) resets the estimate to the
  measurement, so that a push is seen at once rather than filtered out.
- :class:`MassRatio`: r = M / M_true from the plant's response. The plant
  realises a = g + r (a_sent - g) (the contact force the model asked for,
  divided by the true mass), so r is the least-squares slope of the realised
  against the sent acceleration, both relative to g: recursive least squares
  with a forgetting factor 1 - ``rate`` (a memory of about 1 / ``rate``
  periods) and a weak prior r = 1 worth :data:`PRIOR_PERIODS` periods at rest. The controller then sends
  g + (a_plan - g) / r_hat, which the plant realises as a_plan when r_hat = r:
  offset-free control of a persistent mass error.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import NDArray

from ..exceptions import OptionError
from .plant import Command, State

_GAUSS = (0.5 - 0.5 / np.sqrt(3.0), 0.5 + 0.5 / np.sqrt(3.0))  # 2-point Gauss-Legendre nodes on [0, 1]
RATIO_BOUNDS = (0.5, 2.0)  # r_hat is kept in [1/2, 2]: mass errors of -50 % .. +100 %
MAX_DOUBLINGS = 60  # of filter_riccati; each squares the convergence factor (a few suffice)
PRIOR_PERIODS = 0.5  # weight of the prior r = 1, in periods standing still


def increments(command: Callable[[float], NDArray[np.float64]], dt: float) -> tuple[NDArray[np.float64], ...]:
    """(int_0^dt a, int_0^dt (dt - tau) a) of an acceleration ``command(tau)``: the velocity change
    and the position change beyond v dt over one period (exact for a linear command)."""
    samples = [np.asarray(command(node * dt), dtype=float) for node in _GAUSS]
    dv = dt * (samples[0] + samples[1]) / 2.0
    dx = dt * dt * ((1.0 - _GAUSS[0]) * samples[0] + (1.0 - _GAUSS[1]) * samples[1]) / 2.0
    return dv, dx


def filter_riccati(
    a: NDArray[np.float64], h: NDArray[np.float64], q: NDArray[np.float64], r: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The stabilising solution P of P = A P A' - A P H' (H P H' + R)^-1 H P A' + Q (the steady prior covariance).

    By the structured doubling algorithm (quadratic convergence), in numpy only: scipy's
    ``solve_discrete_are`` wakes its BLAS's worker threads, which then spin for about 0.1 s on a
    2-core machine, slowing the first control periods of every closed-loop run by 2-3x (docs/benchmarks.md).
    """
    n = len(a)
    step, coupling, solution = a.T, h.T @ np.linalg.solve(r, h), q
    for _ in range(MAX_DOUBLINGS):
        inverse = np.linalg.inv(np.eye(n) + coupling @ solution)
        next_solution = solution + step.T @ solution @ inverse @ step
        coupling = coupling + step @ inverse @ coupling @ step.T
        step = step @ inverse @ step
        done = np.abs(next_solution - solution).max() <= 1e-15 * np.abs(next_solution).max()
        solution = (next_solution + next_solution.T) / 2.0
        if done:
            break
    return np.asarray(solution, dtype=float)


def steady_gain(
    dt: float, process_noise: float, position_noise: float, velocity_noise: float | None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Steady-state Kalman gain and innovation covariance of the double integrator (one axis).

    Process: (x, v) advance by A = [[1, dt], [0, 1]] plus G w, G = (dt^2/2, dt),
    w ~ N(0, ``process_noise``^2). Measurement: x with ``position_noise``, and v
    with ``velocity_noise`` (``None``: position only). Returns the gain
    ``(2, m)`` and the innovation covariance ``(m, m)``, m = 2 or 1.
    """
    a = np.array([[1.0, dt], [0.0, 1.0]])
    g = np.array([[dt * dt / 2.0], [dt]])
    q = process_noise**2 * (g @ g.T)
    if velocity_noise is None:
        h, r = np.array([[1.0, 0.0]]), np.array([[position_noise**2]])
    else:
        h, r = np.eye(2), np.diag([position_noise**2, velocity_noise**2])
    prior = filter_riccati(a, h, q, r)
    innovation = h @ prior @ h.T + r
    return prior @ h.T @ np.linalg.inv(innovation), innovation


@dataclass
class SteadyKalman:
    """The CoM state estimate: one steady-state Kalman filter per axis (module docstring).

    Attributes:
        dt: Control period [s].
        position_noise: Assumed position measurement sigma [m] (velocity: / dt).
        process_noise: Assumed acceleration disturbance sigma [m/s^2].
        gate: Velocity innovation, in standard deviations, beyond which the
            estimate is reset to the measurement.
    """

    dt: float
    position_noise: float
    process_noise: float
    gate: float = 4.0
    position: NDArray[np.float64] | None = None
    velocity: NDArray[np.float64] | None = None
    gain: NDArray[np.float64] = field(init=False)
    velocity_sigma: float = field(init=False)

    def __post_init__(self) -> None:
        if not (self.position_noise > 0 and self.process_noise > 0 and self.gate > 0):
            raise OptionError("estimator", "expected positive noise levels and gate")
        self.gain, innovation = steady_gain(
            self.dt, self.process_noise, self.position_noise, self.position_noise / self.dt
        )
        self.velocity_sigma = float(np.sqrt(innovation[1, 1]))

    def predict(self, dv: NDArray[np.float64], dx: NDArray[np.float64]) -> None:
        """Advance the estimate by one period under the expected increments (:func:`increments`)."""
        if self.position is None or self.velocity is None:
            return
        self.position = self.position + self.velocity * self.dt + dx
        self.velocity = self.velocity + dv

    def update(self, position: NDArray[np.float64], velocity: NDArray[np.float64]) -> bool:
        """Blend in a measurement; returns whether it was a reset (first one, or beyond the gate)."""
        if self.position is None or self.velocity is None:
            self.position, self.velocity = position.copy(), velocity.copy()
            return True
        ix, iv = position - self.position, velocity - self.velocity
        if float(np.max(np.abs(iv))) > self.gate * self.velocity_sigma:
            self.position, self.velocity = position.copy(), velocity.copy()
            return True
        (kxx, kxv), (kvx, kvv) = self.gain
        self.position = self.position + kxx * ix + kxv * iv
        self.velocity = self.velocity + kvx * ix + kvv * iv
        return False


@dataclass
class MassRatio:
    """r_hat = M / M_true by exponentially forgotten least squares (module docstring).

    Attributes:
        gravity: g [m/s^2].
        rate: Weight of each new period (1 - the forgetting factor).
    """

    gravity: NDArray[np.float64]
    rate: float
    _cross: float = field(init=False)
    _square: float = field(init=False)

    def __post_init__(self) -> None:
        if not 0 < self.rate <= 1:
            raise OptionError("mass_adaptation", f"expected a rate in (0, 1], got {self.rate!r}")
        self._square = PRIOR_PERIODS * float(self.gravity @ self.gravity)
        self._cross = self._square

    @property
    def ratio(self) -> float:
        """r_hat, kept within :data:`RATIO_BOUNDS`."""
        return float(np.clip(self._cross / self._square, *RATIO_BOUNDS))

    def update(self, sent: NDArray[np.float64], realised: NDArray[np.float64]) -> None:
        """One period's mean sent and realised accelerations [m/s^2]."""
        u, y = sent - self.gravity, realised - self.gravity
        square = float(u @ u)
        if square == 0.0:  # in flight the contacts give nothing to measure
            return
        implied = float(np.clip(float(y @ u) / square, *RATIO_BOUNDS))  # a push gives one bounded outlier
        self._cross = (1 - self.rate) * self._cross + implied * square
        self._square = (1 - self.rate) * self._square + square

    def corrected(self, command: Callable[[float], NDArray[np.float64]]) -> Callable[[float], NDArray[np.float64]]:
        """The command to send for a planned acceleration ``command``: g + (a_plan - g) / r_hat."""
        g, r = self.gravity.copy(), self.ratio
        return lambda tau: g + (command(tau) - g) / r


class Feedback:
    """What the controller puts between the plant and the plan: the state estimate and the mass ratio.

    Args:
        dt: Control period [s].
        gravity: g [m/s^2].
        sensor_noise: Position sigma of the filter [m]; 0: no filter, the raw measurement.
        process_noise: Acceleration disturbance sigma of the filter [m/s^2].
        gate: Velocity innovation [sigmas] that resets the filter.
        mass_adaptation: Rate of :class:`MassRatio`; 0: no mass correction.
    """

    def __init__(
        self,
        dt: float,
        gravity: NDArray[np.float64],
        sensor_noise: float,
        process_noise: float,
        gate: float,
        mass_adaptation: float,
    ) -> None:
        self.dt = dt
        self.filter = SteadyKalman(dt, sensor_noise, process_noise, gate) if sensor_noise > 0 else None
        self.mass = MassRatio(gravity, mass_adaptation) if mass_adaptation > 0 else None
        self._last: State | None = None  # the previous raw measurement
        self._sent: NDArray[np.float64] | None = None  # mean acceleration sent over the last period
        self._expected: tuple[NDArray[np.float64], ...] | None = None  # the plan's increments over it

    def estimate(self, measured: State) -> State:
        """The state to plan from: ``measured`` filtered; also updates the mass ratio from the last period."""
        if self.mass is not None and self._last is not None and self._sent is not None:
            self.mass.update(self._sent, (measured.velocity - self._last.velocity) / self.dt)
        self._last = measured
        if self.filter is None:
            return measured
        if self._expected is not None:
            self.filter.predict(*self._expected)
        self.filter.update(measured.position, measured.velocity)
        assert self.filter.position is not None and self.filter.velocity is not None
        return replace(measured, position=self.filter.position.copy(), velocity=self.filter.velocity.copy())

    def send(self, planned: Command) -> Command:
        """The command for the plant's period given the plan's acceleration ``planned`` (mass-corrected)."""
        self._expected = increments(planned, self.dt)
        sent = planned if self.mass is None else self.mass.corrected(planned)
        self._sent = increments(sent, self.dt)[0] / self.dt
        return sent

"""Tests of the simulated robot (baloco.plant)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from baloco.control.plant import Disturbances, FallCriterion, Plant, Push, closest_force, constant, parse_push
from baloco.exceptions import OptionError
from baloco.model.contacts import ContactSet, Support
from builders import builtin

unit = st.floats(-1.0, 1.0)


def _support(position: np.ndarray, normal: np.ndarray, friction: float | None, offsets: np.ndarray) -> Support:
    return Support("c", "points", position, normal, friction, position + offsets)


@st.composite
def contact_cases(draw: st.DrawFn) -> tuple[ContactSet, np.ndarray, np.ndarray]:
    supports = []
    for _ in range(draw(st.integers(1, 3))):
        normal = np.array([draw(unit), draw(unit), draw(st.floats(0.2, 1.0))])
        normal /= np.linalg.norm(normal)
        position = np.array([draw(st.floats(-0.4, 0.4)), draw(st.floats(-0.4, 0.4)), draw(st.floats(-0.1, 0.5))])
        offsets = np.array([[draw(st.floats(-0.15, 0.15)) for _ in range(3)] for _ in range(draw(st.integers(1, 4)))])
        friction = draw(st.one_of(st.none(), st.floats(0.1, 1.5)))
        supports.append(_support(position, normal, friction, offsets))
    com = np.array([draw(st.floats(-0.3, 0.3)), draw(st.floats(-0.3, 0.3)), draw(st.floats(0.3, 0.9))])
    demand = np.array([draw(st.floats(-800, 800)), draw(st.floats(-800, 800)), draw(st.floats(-200, 1500))])
    return ContactSet.from_supports(tuple(supports)), com, demand


@given(contact_cases())
def test_force_only_from_usable_cones(case: tuple[ContactSet, np.ndarray, np.ndarray]) -> None:
    """Every contact force alpha_j (x - c_j) has alpha_j >= 0 and lies in point j's friction cone (checked directly)."""
    contacts, com, demand = case
    applied = closest_force(contacts, com, demand)
    assert np.all(applied.alpha >= 0)
    for j in range(contacts.size):
        if applied.alpha[j] == 0:
            continue
        force = applied.alpha[j] * (com - contacts.points[j])
        normal_part = float(force @ contacts.normals[j])
        tangential = float(np.linalg.norm(force - normal_part * contacts.normals[j]))
        assert normal_part > 0
        mu = contacts.friction[j]
        assert math.isinf(mu) or tangential <= mu * normal_part * (1 + 1e-9) + 1e-9
    total = sum((applied.alpha[j] * (com - contacts.points[j]) for j in range(contacts.size)), np.zeros(3))
    np.testing.assert_allclose(applied.force, total, atol=1e-8)


@given(contact_cases())
def test_force_is_the_closest_realizable(case: tuple[ContactSet, np.ndarray, np.ndarray]) -> None:
    """The applied force is optimal (KKT): no usable generator points towards the remaining demand."""
    contacts, com, demand = case
    applied = closest_force(contacts, com, demand)
    residual = demand - applied.force
    scale = 1e-6 * (1 + float(np.linalg.norm(demand)))
    for j in np.flatnonzero(applied.usable):
        generator = com - contacts.points[j]
        assert float(generator @ residual) <= scale * (1 + float(np.linalg.norm(generator)))


@pytest.mark.parametrize("substeps", [1, 3, 10])
def test_push_in_flight_is_ballistic(substeps: int) -> None:
    """With no contact, a push changes the velocity by I / M_true and the CoM follows the parabola exactly,
    whatever the number of fine steps (odd ones included)."""
    scenario = replace(builtin("walk"), contacts=(), max_acceleration=10.0)
    impulse = np.array([3.0, -6.0, 9.0])
    plant = Plant(scenario, Disturbances(pushes=(Push(0.03, impulse),), mass_error=0.5), substeps=substeps)
    plant.advance(constant(np.zeros(3)), 0.1)
    m_true = scenario.mass * 1.5
    g = scenario.gravity
    x0 = scenario.initial_position
    t = 0.1
    expected = x0 + g * t * t / 2 + impulse / m_true * (t - 0.03)
    np.testing.assert_allclose(plant.state.position, expected, atol=1e-12)
    np.testing.assert_allclose(plant.state.velocity, g * t + impulse / m_true, atol=1e-12)


def test_mass_error_scales_the_contact_force() -> None:
    """A realizable command computed with the model mass accelerates the heavier plant by g + (M / M_true)(a - g)."""
    scenario = builtin("walk")
    plant = Plant(scenario, Disturbances(mass_error=0.25))
    command = np.array([0.1, 0.0, 0.0])
    applied = plant.force(0.0, scenario.initial_position, command)
    realized = scenario.gravity + applied.force / plant.true_mass
    np.testing.assert_allclose(realized, scenario.gravity + (command - scenario.gravity) / 1.25, atol=1e-9)


def test_standing_still_does_not_fall() -> None:
    """Standing in double support with a zero command (realizable: CoM above the feet) is not a fall."""
    scenario = builtin("walk")
    plant = Plant(scenario)
    for _ in range(5):
        plant.advance(constant(np.zeros(3)), 0.1)
    assert not plant.fell
    np.testing.assert_allclose(plant.state.position, scenario.initial_position, atol=1e-12)


def test_collapse_when_unsupported() -> None:
    """Commanding free fall (a = g, zero force) collapses at the analytic time sqrt(2 * 0.3 m / |g|)."""
    scenario = builtin("walk")
    plant = Plant(scenario, substeps=100)
    for _ in range(4):
        plant.advance(constant(scenario.gravity), 0.1)
    assert plant.fell and plant.fall_reason.startswith("collapse")
    assert plant.fall_time == pytest.approx(math.sqrt(2 * 0.3 / 9.81), abs=1e-3 + 1e-9)


def test_large_lateral_push_is_uncatchable() -> None:
    """A 60 N s sideways push at rest carries the CoM out of the hull of every remaining contact: a fall."""
    scenario = builtin("walk")
    plant = Plant(scenario, Disturbances(pushes=(Push(0.0, np.array([0.0, 60.0, 0.0])),)))
    for _ in range(10):
        plant.advance(constant(np.zeros(3)), 0.1)
    assert plant.fell and plant.fall_reason.startswith("uncatchable")
    # the outer edge of the left feet is at y = 0.1 + 0.1045 / 2; the CoM crosses it at about 0.152 / 1.64 s
    assert plant.fall_time is not None and plant.fall_time < 0.2


def test_fall_criterion_is_rigorous_outside_the_hull() -> None:
    """Outside the hull and moving away, the CoM keeps moving away whatever force the plant applies."""
    scenario = builtin("walk")
    plant = Plant(scenario, criterion=FallCriterion())
    x = np.array([0.14, 0.2, 0.6])
    assert plant.fall_check(0.0, x, np.zeros(3))
    assert not plant.fall_check(0.0, x, np.array([0.0, -0.1, 0.0]))
    for command in (np.zeros(3), np.array([0.0, -5.0, 0.0]), np.array([3.0, -9.0, 4.0])):
        applied = plant.force(0.0, x, command)
        assert applied.force[1] >= -1e-9


def test_measurement_noise_is_seeded() -> None:
    """The same seed gives the same noisy measurements, another seed others."""
    scenario = builtin("walk")
    first = [Plant(scenario, Disturbances(noise=0.01, seed=s)).measure().position for s in (3, 3, 4)]
    np.testing.assert_array_equal(first[0], first[1])
    assert not np.allclose(first[0], first[2])


@pytest.mark.parametrize("text", ["", "1.0", "1.0:1,2", "a:1,2,3", "1:1,2,x", "-1:0,0,1", "1:nan,0,0"])
def test_bad_push_text(text: str) -> None:
    """A malformed push string raises OptionError."""
    with pytest.raises(OptionError):
        parse_push(text)


def test_push_text() -> None:
    """T:IX,IY,IZ reads as time and impulse."""
    push = parse_push("2.5:0,-30,1e1")
    assert push.time == 2.5
    np.testing.assert_array_equal(push.impulse, [0.0, -30.0, 10.0])

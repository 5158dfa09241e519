"""The rules a scenario obeys as a whole, checked when a :class:`~baloco.model.Scenario` is made.

The same rules as a scenario file's (docs/formats.md), with the file's key
paths in the errors, so that a scenario built in Python and one read from a
file are refused alike. Each part (contact, phase, reference, weights) checks
itself; these are the rules across parts: names, the time grid, contacts on the terrain, phases within
the horizon and covering a sample, and a bound that leaves flight feasible.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..exceptions import ScenarioError
from .contacts import TIME_EPS, Contact, ContactSet
from .footing import check_footing
from .margin import DEFAULT_MARGIN, BalanceMargin
from .reference import Reference, Weights
from .sizes import check_grid, uncovered_phase
from .terrain import terrain_tuple
from .values import (
    ACCELERATION,
    COORDINATES,
    DT,
    DURATION,
    GRAVITY,
    IN_MEMORY,
    MASS,
    MAX_ACCELERATION,
    MIN_GRAVITY,
    VELOCITY,
    number,
    shown,
    text,
    vector,
)


def checked_fields(fields: Mapping[str, Any]) -> dict[str, Any]:
    """A scenario's fields (by name, as given) checked in the file's key order and coerced: numbers as floats,
    vectors as float arrays ``(3,)``, contacts as a tuple, the duration rounded to K dt.

    Raises:
        ScenarioError: at the first bad key, e.g. ``robot.mass`` or ``contacts[1].phases[0].start``.
    """
    text(fields["source"], "source", non_empty=True)
    out: dict[str, Any] = {
        "name": text(fields["name"], "name", non_empty=True, printable=True),
        "description": text(fields["description"], "description", non_empty=False),
        "mass": number(fields["mass"], "robot.mass", MASS),
    }
    gravity = vector(fields["gravity"], "robot.gravity", GRAVITY)
    if float(np.linalg.norm(gravity)) < MIN_GRAVITY:
        raise ScenarioError(
            IN_MEMORY,
            "robot.gravity",
            f"expected a gravity of at least {MIN_GRAVITY:g} m/s^2 (without it nothing can be balanced), "
            f"got {gravity.tolist()}",
        )
    out["gravity"] = gravity
    contacts = out["contacts"] = contact_tuple(fields["contacts"])
    out["dt"] = number(fields["dt"], "timing.dt", DT)
    out.update(_checked_grid_and_state(fields, out["dt"]))
    duration = out["duration"]
    out["max_acceleration"] = number(fields["max_acceleration"], "com.max_acceleration", MAX_ACCELERATION)
    if fields["reference"] is not None and not isinstance(fields["reference"], Reference):
        raise ScenarioError(IN_MEMORY, "reference", f"expected a Reference, got {shown(fields['reference'])}")
    if not isinstance(fields["weights"], Weights):
        raise ScenarioError(IN_MEMORY, "weights", f"expected Weights, got {shown(fields['weights'])}")
    check_contacts(contacts, out["dt"], duration)
    check_margin(fields["balance_margin"], contacts, fields["robot"] is not None)
    out["terrain"] = terrain = terrain_tuple(fields["terrain"])
    check_footing(contacts, terrain)
    return out


def checked_cut(fields: Mapping[str, Any]) -> dict[str, Any]:
    """The fields of a scenario the library cut from a valid one (:func:`~baloco.model.scenario.cut_scenario`)
    checked and coerced as :func:`checked_fields` does, in what a cut can break: the duration, the CoM state, and
    its contacts' phases (within the horizon, covering a sample, on the terrain). The rest is the valid
    scenario's: its robot, grid step, bounds, weights, margin and terrain, and contacts (names, frictions) whose
    phases are its own retimed or dropped.

    Raises:
        ScenarioError: at the first bad key, the same as :func:`checked_fields` would name.
    """
    out = _checked_grid_and_state(fields, fields["dt"])
    check_contacts(fields["contacts"], fields["dt"], out["duration"])
    check_footing(fields["contacts"], fields["terrain"])
    return out


def _checked_grid_and_state(fields: Mapping[str, Any], dt: float) -> dict[str, Any]:
    """The duration (rounded to K ``dt``) and the CoM boundary conditions of ``fields``, checked and coerced."""
    out: dict[str, Any] = {
        "duration": check_grid(dt, number(fields["duration"], "timing.duration", DURATION)),
        "initial_position": vector(fields["initial_position"], "com.initial_position"),
        "initial_velocity": vector(fields["initial_velocity"], "com.initial_velocity", VELOCITY),
    }
    for key, bound in (
        ("initial_acceleration", ACCELERATION),
        ("final_position", COORDINATES),
        ("final_velocity", VELOCITY),
        ("final_acceleration", ACCELERATION),
    ):
        if fields[key] is not None:
            out[key] = vector(fields[key], f"com.{key}", bound)
    return out


def check_margin(margin: Any, contacts: Sequence[Contact], robot: bool) -> None:
    """A ``balance.margin`` that every contact can keep: its friction angle below atan(mu) of each
    contact and phase with a friction limit (grasps have no cone); without one, the default of a scenario
    that names a ``robot``.

    Raises:
        ScenarioError: at ``balance.margin`` or ``balance.margin.friction_angle``.
    """
    default = margin is None
    if default:
        if not robot:
            return
        margin = DEFAULT_MARGIN
    if not isinstance(margin, BalanceMargin):
        raise ScenarioError(IN_MEMORY, "balance.margin", f"expected a BalanceMargin, got {shown(margin)}")
    for j, contact in enumerate(contacts):
        if contact.grasp:
            continue
        given = [
            (f"contacts[{j}].phases[{contact.listed[k]}].friction", phase.friction)
            if phase.friction is not None
            else (f"contacts[{j}].friction", contact.friction)
            for k, phase in enumerate(contact.phases)
        ]
        for key, mu in given:
            if mu is not None and margin.friction_angle >= math.atan(mu):
                raise ScenarioError(
                    IN_MEMORY,
                    "balance.margin.friction_angle",
                    f"expected an angle below atan(mu) = {math.atan(mu):.4g} rad of {key} = {mu:g} "
                    f"(the cone's half-angle), got {margin.friction_angle:g}"
                    + (" (the default of a scenario that names a robot: give balance.margin)" if default else ""),
                )


def contact_tuple(contacts: Any) -> tuple[Contact, ...]:
    """``contacts`` as a tuple, once it is a list or tuple of :class:`Contact`.

    Raises:
        ScenarioError: at ``contacts`` or ``contacts[j]``.
    """
    if not isinstance(contacts, list | tuple):
        raise ScenarioError(IN_MEMORY, "contacts", f"expected a list of contacts, got {shown(contacts)}")
    for j, contact in enumerate(contacts):
        if not isinstance(contact, Contact):
            raise ScenarioError(IN_MEMORY, f"contacts[{j}]", f"expected a Contact, got {shown(contact)}")
    return tuple(contacts)


def check_contacts(contacts: Sequence[Contact], dt: float, duration: float) -> None:
    """Unique contact names, and every phase starting within the horizon and covering a sample.

    Raises:
        ScenarioError: at ``contacts[j].name`` or ``contacts[j].phases[k].start``.
    """
    names: set[str] = set()
    for j, contact in enumerate(contacts):
        if contact.name in names:
            raise ScenarioError(
                IN_MEMORY, f"contacts[{j}].name", f"expected a unique contact name, {contact.name!r} is used twice"
            )
        names.add(contact.name)
        for k, phase in enumerate(contact.phases):
            key = f"contacts[{j}].phases[{contact.listed[k]}].start"
            if phase.start > duration + TIME_EPS:
                raise ScenarioError(
                    IN_MEMORY, key, f"expected a start within the horizon [0, {duration}], got {phase.start}"
                )
            reason = uncovered_phase(phase, dt, round(duration / dt))
            if reason:
                raise ScenarioError(IN_MEMORY, key, reason)


def flight_infeasibility(
    gravity: NDArray[np.float64],
    max_acceleration: float,
    times: NDArray[np.float64],
    contact_sets: Sequence[ContactSet],
) -> str | None:
    """Why no plan can do a task with a flight sample among ``times`` (and their ``contact_sets``), ``None``
    when nothing says so: in flight a = g exactly, so a ``max_acceleration`` below g's largest component
    cannot be met there. The format allows it (a task, not bad input): :func:`baloco.methods.solve` plans
    nothing and reports the task not done with this reason (:attr:`Scenario.infeasibility`)."""
    needed = float(np.max(np.abs(gravity)))
    if needed <= max_acceleration:
        return None
    flight = [float(t) for t, contacts in zip(times, contact_sets, strict=True) if contacts.is_flight]
    if not flight:
        return None
    return (
        f"the task cannot be done: in flight (first at t = {flight[0]:g} s) the CoM falls with a = g, and "
        f"com.max_acceleration {max_acceleration:g} m/s^2 is below g's largest component {needed:g} m/s^2"
    )

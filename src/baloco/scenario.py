"""Scenarios: the robot, the time grid, the CoM boundary conditions and the contacts.

A :class:`Scenario` is the planning problem as written in a scenario file
(``docs/formats.md``, the project's copy of the scenario contract). It is
immutable; :attr:`Scenario.contact_sets` turns its contact timing into one
:class:`~baloco.contacts.ContactSet` per sample, once.
"""

from __future__ import annotations

import itertools
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import jsonschema
import numpy as np
import yaml
from numpy.typing import NDArray

from .exceptions import ScenarioError

if TYPE_CHECKING:
    from .contacts import ContactSet, StackedContacts

TIME_EPS = 1e-9  # [s] tolerance of the phase activity rule and of duration / dt
DEFAULT_GRAVITY = (0.0, 0.0, -9.81)  # [m/s^2]

ShapeKind = Literal["rectangle", "point", "points"]


@dataclass(frozen=True)
class Shape:
    """Contact points of a contact, relative to a phase's position.

    Attributes:
        kind: ``rectangle``, ``point`` or ``points``.
        size: Length and width of a rectangle [m], else ``None``.
        offsets: Explicit world-frame offsets [m] of a ``points`` shape, ``(n, 3)``.
    """

    kind: ShapeKind
    size: tuple[float, float] | None = None
    offsets: NDArray[np.float64] | None = None


@dataclass(frozen=True)
class Phase:
    """One interval during which a contact is made at a fixed place.

    Attributes:
        start: Time the contact is made [s].
        end: Time it is broken [s]; ``None`` means the horizon's end.
        position: Contact position [m].
        yaw: Rotation of a rectangle about the normal [rad].
        normal: Surface normal override, ``None`` to use the contact's.
        friction: Friction coefficient override, ``None`` to use the contact's.
    """

    start: float
    end: float | None
    position: NDArray[np.float64]
    yaw: float = 0.0
    normal: NDArray[np.float64] | None = None
    friction: float | None = None

    def is_active(self, t: float) -> bool:
        """Whether the phase is active at time ``t`` (scenario format rule)."""
        if t < self.start - TIME_EPS:
            return False
        return self.end is None or t < self.end - TIME_EPS

    def lasts_past(self, t: float) -> bool:
        """Whether the phase is active at some time >= ``t`` or has not ended by ``t``."""
        return self.end is None or t < self.end - TIME_EPS


@dataclass(frozen=True)
class Contact:
    """A robot body (foot, hand) that touches the environment in phases.

    Attributes:
        name: Unique name, e.g. ``left_foot``.
        shape: Where its contact points are relative to a phase's position.
        normal: Unit surface normal, from the environment into the robot.
        friction: Coulomb coefficient, ``None`` for no friction limit.
        phases: Non-overlapping phases, sorted by start time.
        reach: Largest distance from the CoM to a phase's position while the
            contact is active [m] (a leg or arm length), ``None`` for no limit.
    """

    name: str
    shape: Shape
    normal: NDArray[np.float64]
    friction: float | None
    phases: tuple[Phase, ...]
    reach: float | None = None


@dataclass(frozen=True)
class Reference:
    """Piecewise-linear reference CoM trajectory x_r(t), held constant outside.

    Attributes:
        times: Strictly increasing waypoint times [s], ``(m,)``.
        positions: Waypoint positions [m], ``(m, 3)``.
    """

    times: NDArray[np.float64]
    positions: NDArray[np.float64]

    def at(self, t: NDArray[np.float64] | float) -> NDArray[np.float64]:
        """Reference positions at times ``t``, shape ``(len(t), 3)`` or ``(3,)``."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.stack([np.interp(tt, self.times, self.positions[:, k]) for k in range(3)], axis=1)
        return out[0] if np.ndim(t) == 0 else out


@dataclass(frozen=True)
class Weights:
    """Weights of the Section 4 objective J2 and of the FPP-SCA slack penalty."""

    tracking: float = 1.0  # Q1
    jerk: float = 1.0e-4  # Q2
    slack: float = 1.0e4  # lambda


@dataclass(frozen=True)
class Scenario:
    """A CoM planning problem: robot, time grid, boundary conditions, contacts.

    Attributes:
        name: Scenario name.
        description: Free text.
        mass: Robot mass M [kg].
        gravity: Gravity vector g [m/s^2].
        dt: Sampling period [s].
        duration: Horizon T = K dt [s].
        initial_position: x(t_0) [m].
        initial_velocity: v(t_0) [m/s].
        initial_acceleration: a(t_0) [m/s^2] (jerk formulation).
        final_position: x(t_K) [m], ``None`` when not given.
        max_acceleration: Bound on each component of the CoM acceleration [m/s^2].
        reference: Tracking target, ``None`` when not given.
        weights: Section 4 weights.
        contacts: The contacts and their phases.
        source: Where the scenario came from (a path or ``builtin:NAME``).
    """

    name: str
    mass: float
    gravity: NDArray[np.float64]
    dt: float
    duration: float
    initial_position: NDArray[np.float64]
    initial_velocity: NDArray[np.float64]
    initial_acceleration: NDArray[np.float64]
    final_position: NDArray[np.float64] | None
    max_acceleration: float
    contacts: tuple[Contact, ...]
    reference: Reference | None = None
    weights: Weights = field(default_factory=Weights)
    description: str = ""
    source: str = "<memory>"

    @property
    def num_intervals(self) -> int:
        """Number K of sampling intervals."""
        return round(self.duration / self.dt)

    @property
    def times(self) -> NDArray[np.float64]:
        """Sample times t_i = i dt, i = 0..K."""
        return np.arange(self.num_intervals + 1, dtype=np.float64) * self.dt

    def straight_line(self, t: NDArray[np.float64] | float) -> NDArray[np.float64] | None:
        """The line from the initial to the final position at constant speed over the duration, held
        after it, at times ``t`` (``(len(t), 3)`` or ``(3,)``); ``None`` without a final position."""
        if self.final_position is None:
            return None
        s = np.clip(np.asarray(t, dtype=float) / self.duration, 0.0, 1.0)[..., None]
        return np.asarray(self.initial_position + s * (self.final_position - self.initial_position))

    def target(self, t: NDArray[np.float64] | float) -> NDArray[np.float64] | None:
        """Where the scenario wants the CoM at times ``t``: the reference when it has one, else the
        straight line to the final position; ``None`` with neither."""
        if self.reference is not None:
            return self.reference.at(t)
        return self.straight_line(t)

    @cached_property
    def contact_sets(self) -> tuple[ContactSet, ...]:
        """Active contact points at each sample t_0..t_K."""
        from .contacts import contact_sets

        return contact_sets(self)

    @cached_property
    def stacked_contacts(self) -> StackedContacts:
        """The contact sets of all samples t_0..t_K, padded into arrays."""
        from .contacts import stack

        return stack(self.contact_sets)

    def contact_points_at(self, t: float) -> ContactSet:
        """Active contact points at any time ``t`` (not only at samples)."""
        from .contacts import contact_set_at

        return contact_set_at(self, t)


def _schema() -> dict[str, Any]:
    text = resources.files("baloco").joinpath("schemas/scenario.schema.json").read_text()
    schema: dict[str, Any] = json.loads(text)
    return schema


_VALIDATOR = jsonschema.Draft202012Validator(_schema())


def key_path(path: Sequence[str | int]) -> str:
    """Format a key path as in ``contacts[1].phases[0].end``."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += f".{part}" if out else str(part)
    return out


def _describe(schema: Mapping[str, Any]) -> str:
    if "$ref" in schema:
        ref = str(schema["$ref"]).rsplit("/", 1)[-1]
        return {
            "vector": "a list of 3 finite numbers",
            "positive": "a number > 0",
            "phase": "a phase mapping",
            "shape": "a shape mapping",
            "contact": "a contact mapping",
            "waypoint": "a waypoint mapping",
        }.get(ref, ref)
    kind = schema.get("type")
    if kind == "array":
        n = schema.get("minItems")
        if n is not None and n == schema.get("maxItems"):
            return f"a list of {n} numbers" if n != 3 else "a list of 3 finite numbers"
        return "a list"
    if kind == "object":
        return "a mapping"
    if kind == "number":
        if "exclusiveMinimum" in schema:
            return f"a number > {schema['exclusiveMinimum']}"
        if "minimum" in schema:
            return f"a number >= {schema['minimum']}"
        return "a number"
    if kind == "string":
        return "a non-empty string" if schema.get("minLength") else "a string"
    if "const" in schema:
        return f"the value {json.dumps(schema['const'])}"
    return "a valid value"


def _schema_error(error: jsonschema.ValidationError, source: str) -> ScenarioError:
    path = list(error.absolute_path)
    schema = error.schema if isinstance(error.schema, Mapping) else {}
    validator = error.validator
    instance: Any = error.instance
    if validator == "additionalProperties":
        allowed = sorted(schema.get("properties", {}))
        extra = sorted(set(instance) - set(allowed))
        return ScenarioError(
            source,
            key_path([*path, extra[0]]),
            f"unknown key; expected one of: {', '.join(allowed)}",
        )
    if validator == "required":
        missing = [k for k in schema.get("required", []) if k not in instance]
        wanted = _describe(schema.get("properties", {}).get(missing[0], {}))
        return ScenarioError(source, key_path([*path, missing[0]]), f"required key is missing; expected {wanted}")
    if validator in ("minProperties", "maxProperties"):
        options = " | ".join(sorted(schema.get("properties", {})))
        return ScenarioError(source, key_path(path), f"expected exactly one of: {options}")
    if validator in ("minItems", "maxItems") and schema.get("minItems") == schema.get("maxItems"):
        return ScenarioError(source, key_path(path), f"expected {_describe(schema)}")
    if validator in ("minItems", "maxItems"):
        return ScenarioError(source, key_path(path), f"expected a list with at least {schema.get('minItems')} item(s)")
    got = type(error.instance).__name__
    if got == "NoneType":
        got = "nothing"
    return ScenarioError(source, key_path(path), f"expected {_describe(schema)}, got {error.instance!r} ({got})")


def _check_finite(data: Any, path: list[str | int], source: str) -> None:
    if isinstance(data, float) and not math.isfinite(data):
        raise ScenarioError(source, key_path(path), f"expected a finite number, got {data}")
    if isinstance(data, Mapping):
        for key, value in data.items():
            _check_finite(value, [*path, str(key)], source)
    elif isinstance(data, list):
        for index, value in enumerate(data):
            _check_finite(value, [*path, index], source)


def _vector(value: Sequence[float] | None, default: Sequence[float]) -> NDArray[np.float64]:
    return np.array(default if value is None else value, dtype=float)


def _unit_normal(value: Sequence[float], source: str, path: str) -> NDArray[np.float64]:
    normal = np.array(value, dtype=float)
    norm = float(np.linalg.norm(normal))
    if norm < 1e-12:
        raise ScenarioError(source, path, "expected a non-zero normal vector")
    return normal / norm


def parse_scenario(data: Any, source: str = "<memory>", default_name: str = "scenario") -> Scenario:
    """Validate a scenario mapping (as read from YAML) and build a :class:`Scenario`.

    Raises:
        ScenarioError: naming ``source`` and the offending key path.
    """
    if not isinstance(data, Mapping):
        raise ScenarioError(source, "", "expected a mapping at the top level of the scenario")
    _check_finite(data, [], source)
    errors = sorted(_VALIDATOR.iter_errors(data), key=lambda e: (len(e.absolute_path), list(map(str, e.absolute_path))))
    if errors:
        best = jsonschema.exceptions.best_match(errors)
        raise _schema_error(best if best is not None else errors[0], source)

    robot, timing, com = data["robot"], data["timing"], data["com"]
    dt = float(timing["dt"])
    duration = float(timing["duration"])
    steps = duration / dt
    if abs(steps - round(steps)) * dt > TIME_EPS:
        raise ScenarioError(source, "timing.duration", f"expected a whole multiple of timing.dt = {dt}, got {duration}")
    duration = round(steps) * dt

    contacts: list[Contact] = []
    names: set[str] = set()
    for ci, raw in enumerate(data["contacts"]):
        where = f"contacts[{ci}]"
        name = str(raw["name"])
        if name in names:
            raise ScenarioError(source, f"{where}.name", f"expected a unique contact name, {name!r} is used twice")
        names.add(name)
        raw_shape = raw["shape"]
        if "rectangle" in raw_shape:
            length, width = (float(v) for v in raw_shape["rectangle"])
            shape = Shape("rectangle", size=(length, width))
        elif "points" in raw_shape:
            shape = Shape("points", offsets=np.array(raw_shape["points"], dtype=float).reshape(-1, 3))
        else:
            shape = Shape("point")
        normal = _unit_normal(raw.get("normal", [0.0, 0.0, 1.0]), source, f"{where}.normal")
        friction = None if raw.get("friction") is None else float(raw["friction"])
        phases: list[Phase] = []
        for pi, rp in enumerate(raw["phases"]):
            pwhere = f"{where}.phases[{pi}]"
            start = float(rp["start"])
            end = None if rp.get("end") is None else float(rp["end"])
            if start > duration + TIME_EPS:
                raise ScenarioError(
                    source, f"{pwhere}.start", f"expected a start within the horizon [0, {duration}], got {start}"
                )
            if end is not None and end <= start:
                raise ScenarioError(source, f"{pwhere}.end", f"expected an end after start = {start}, got {end}")
            phase_normal = None if rp.get("normal") is None else _unit_normal(rp["normal"], source, f"{pwhere}.normal")
            phases.append(
                Phase(
                    start=start,
                    end=end,
                    position=np.array(rp["position"], dtype=float),
                    yaw=float(rp.get("yaw", 0.0)),
                    normal=phase_normal,
                    friction=None if rp.get("friction") is None else float(rp["friction"]),
                )
            )
        order = sorted(range(len(phases)), key=lambda k: phases[k].start)
        for a, b in itertools.pairwise(order):
            first, second = phases[a], phases[b]
            if first.end is None or second.start < first.end - TIME_EPS:
                raise ScenarioError(
                    source,
                    f"{where}.phases[{b}].start",
                    f"expected phases of one contact not to overlap; it overlaps {where}.phases[{a}]",
                )
        reach = None if raw.get("reach") is None else float(raw["reach"])
        contacts.append(Contact(name, shape, normal, friction, tuple(phases[k] for k in order), reach))

    reference = None
    if "reference" in data:
        waypoints = data["reference"]["waypoints"]
        times = np.array([float(w["t"]) for w in waypoints])
        for k in range(1, len(times)):
            if times[k] <= times[k - 1]:
                raise ScenarioError(
                    source,
                    f"reference.waypoints[{k}].t",
                    f"expected strictly increasing times, got {times[k]} after {times[k - 1]}",
                )
        reference = Reference(times, np.array([w["position"] for w in waypoints], dtype=float))

    raw_weights = data.get("weights", {})
    defaults = Weights()
    weights = Weights(
        tracking=float(raw_weights.get("tracking", defaults.tracking)),
        jerk=float(raw_weights.get("jerk", defaults.jerk)),
        slack=float(raw_weights.get("slack", defaults.slack)),
    )
    return Scenario(
        name=str(data.get("name", default_name)),
        description=str(data.get("description", "")),
        mass=float(robot["mass"]),
        gravity=_vector(robot.get("gravity"), DEFAULT_GRAVITY),
        dt=dt,
        duration=duration,
        initial_position=_vector(com["initial_position"], (0, 0, 0)),
        initial_velocity=_vector(com.get("initial_velocity"), (0, 0, 0)),
        initial_acceleration=_vector(com.get("initial_acceleration"), (0, 0, 0)),
        final_position=None if com.get("final_position") is None else _vector(com["final_position"], (0, 0, 0)),
        max_acceleration=float(com["max_acceleration"]),
        contacts=tuple(contacts),
        reference=reference,
        weights=weights,
        source=source,
    )


def builtin_names() -> list[str]:
    """Names of the scenarios shipped with baloco."""
    folder = resources.files("baloco").joinpath("data/scenarios")
    return sorted(p.name[: -len(".yaml")] for p in folder.iterdir() if p.name.endswith(".yaml"))


def builtin_text(name: str) -> str:
    """YAML text of a built-in scenario."""
    return resources.files("baloco").joinpath(f"data/scenarios/{name}.yaml").read_text()


def load_scenario(path_or_name: str | Path) -> Scenario:
    """Load a scenario from a YAML/JSON file or by built-in name (e.g. ``walk``).

    Raises:
        ScenarioError: when the file is missing, unreadable or invalid.
    """
    text_path = str(path_or_name)
    path = Path(text_path)
    if not path.exists() and text_path in builtin_names():
        source = f"builtin:{text_path}"
        text = builtin_text(text_path)
        stem = text_path
    else:
        source = text_path
        if not path.is_file():
            known = ", ".join(builtin_names())
            raise ScenarioError(source, "", f"no such file, and not a built-in scenario (built-in: {known})")
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise ScenarioError(source, "", f"cannot read the file: {exc}") from None
        stem = path.stem
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        raise ScenarioError(source, "", f"expected valid YAML{where}: {getattr(exc, 'problem', exc)}") from None
    return parse_scenario(data, source=source, default_name=stem)

"""Reading scenarios: the YAML/JSON scenario format validated into a :class:`~baloco.model.Scenario`."""

from __future__ import annotations

import itertools
import json
import math
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import yaml
from numpy.typing import NDArray

from ..exceptions import ScenarioError
from .contacts import TIME_EPS, Contact, Phase, Shape
from .robot_spec import model_mass, parse_robot_spec
from .scenario import DEFAULT_GRAVITY, Reference, Scenario, Weights


def _schema() -> dict[str, Any]:
    text = resources.files("baloco.model").joinpath("schemas/scenario.schema.json").read_text()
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
            "contact_frame": "a mapping with frame and an optional offset",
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


def parse_scenario(
    data: Any, source: str = "<memory>", default_name: str = "scenario", base_dir: str = "."
) -> Scenario:
    """Validate a scenario mapping (as read from YAML) and build a :class:`Scenario`.

    ``base_dir`` is the folder relative robot file paths (``robot.urdf``, ...) are taken from.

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
    robot_spec = parse_robot_spec(robot, source, base_dir)
    if "mass" in robot:
        mass = float(robot["mass"])
    elif robot_spec is None:
        raise ScenarioError(source, "robot.mass", "required key is missing; expected a number > 0")
    else:
        mass = model_mass(robot_spec, source)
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
        mass=mass,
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
        robot=robot_spec,
    )


def builtin_names() -> list[str]:
    """Names of the scenarios shipped with baloco."""
    folder = resources.files("baloco.model").joinpath("data/scenarios")
    return sorted(p.name[: -len(".yaml")] for p in folder.iterdir() if p.name.endswith(".yaml"))


def builtin_text(name: str) -> str:
    """YAML text of a built-in scenario."""
    return resources.files("baloco.model").joinpath(f"data/scenarios/{name}.yaml").read_text()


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
    base_dir = "." if source.startswith("builtin:") else str(path.parent)
    return parse_scenario(data, source=source, default_name=stem, base_dir=base_dir)

"""Reading scenarios: the YAML/JSON scenario format validated into a :class:`~baloco.model.Scenario`."""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from importlib import resources
from pathlib import Path
from typing import Any, TypeVar

import jsonschema
import numpy as np

from ..exceptions import ScenarioError
from .contacts import Contact, Phase, Shape
from .margin import BalanceMargin
from .ranges import time_range
from .reference import Reference, Weights
from .regions import ContactRegion
from .robot_spec import model_mass, parse_robot_spec
from .scenario import Scenario
from .schema import compile_schema
from .terrain import Box, Cylinder, Solid
from .values import DEFAULT_GRAVITY, shown, within
from .yaml12 import MAX_DEPTH, MAX_INTEGER_DIGITS, read_yaml
from .yaml12 import key_path as key_path

T = TypeVar("T")


def _schema() -> dict[str, Any]:
    text = resources.files("baloco.model").joinpath("schemas/scenario.schema.json").read_text()
    schema: dict[str, Any] = json.loads(text)
    return schema


_SCHEMA = _schema()
_VALIDATOR = jsonschema.Draft202012Validator(_SCHEMA)
_VALID = compile_schema(_SCHEMA)


def _describe(schema: Mapping[str, Any]) -> str:
    if "description" in schema:
        return str(schema["description"])
    if "$ref" in schema:
        return f"a {str(schema['$ref']).rsplit('/', 1)[-1]} mapping"
    kind = schema.get("type")
    if kind == "array":
        return "a list"
    if kind == "object":
        return "a mapping"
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
    if validator == "not" and instance is None:  # the format defines no null; absent keys have their defaults
        return ScenarioError(
            source, key_path(path), f"expected {_describe(schema)}, got null (leave the key out for its default)"
        )
    if validator in ("minProperties", "maxProperties"):
        options = " | ".join(sorted(schema.get("properties", {})))
        return ScenarioError(source, key_path(path), f"expected exactly one of: {options}")
    if validator == "minItems":
        return ScenarioError(source, key_path(path), f"expected a list with at least {schema.get('minItems')} item(s)")
    return ScenarioError(source, key_path(path), f"expected {_describe(schema)}, got {shown(instance)}")


def _plain(data: Any, path: list[str | int], source: str) -> Any:
    """``data`` with what :func:`~baloco.model.yaml12.read_yaml` guarantees, for data from elsewhere:
    string keys, at most ``MAX_DEPTH`` levels, printable integers; tuples and arrays become lists."""
    if len(path) > MAX_DEPTH:
        raise ScenarioError(source, key_path(path), f"expected at most {MAX_DEPTH} nested levels")
    if isinstance(data, int) and data.bit_length() > MAX_INTEGER_DIGITS * 3:
        raise ScenarioError(source, key_path(path), f"expected a number, got {shown(data)}")
    if isinstance(data, np.ndarray | np.generic):
        data = data.tolist()
    if isinstance(data, Mapping):
        out: dict[str, Any] = {}
        for key, value in data.items():
            if not isinstance(key, str):
                raise ScenarioError(source, key_path(path), f"expected string keys, got {shown(key)} as a key")
            out[key] = _plain(value, [*path, key], source)
        return out
    if isinstance(data, list | tuple):
        return [_plain(value, [*path, index], source) for index, value in enumerate(data)]
    return data


class _Reader:
    """Builds the model objects of one scenario mapping, re-raising their errors at their key path."""

    def __init__(self, source: str) -> None:
        self.source = source

    def build(self, prefix: str, make: Callable[[], T]) -> T:
        try:
            return make()
        except ScenarioError as error:
            raise within(error, self.source, prefix) from None

    def shape(self, raw: Mapping[str, Any], prefix: str) -> Shape:
        if "rectangle" in raw:
            return self.build(prefix, lambda: Shape("rectangle", size=raw["rectangle"]))
        if "points" in raw:
            return self.build(prefix, lambda: Shape("points", offsets=raw["points"]))
        return Shape("point")

    def phase(self, raw: Mapping[str, Any], prefix: str) -> Phase:
        if "position" in raw and "region" in raw:
            raise ScenarioError(
                self.source,
                f"{prefix}.region",
                "expected either position or region, not both (a region leaves the position to the planner)",
            )
        if "position" not in raw and "region" not in raw:
            raise ScenarioError(
                self.source,
                f"{prefix}.position",
                "required key is missing; expected a list of 3 finite numbers [m], or a region instead",
            )
        if "region_margin" in raw and "region" not in raw:
            raise ScenarioError(self.source, f"{prefix}.region_margin", "expected only together with region")
        position: Any = raw.get("position")  # None with a region: derived from it
        region = None
        if "region" in raw:
            region = self.build(prefix, lambda: ContactRegion(raw["region"], raw.get("region_margin", 0.0)))
        start_range = self.build(f"{prefix}.start", lambda: time_range(raw["start"]))
        end_range = self.build(f"{prefix}.end", lambda: time_range(raw.get("end")))
        start = raw["start"] if start_range is None else start_range.nominal
        end = raw.get("end") if end_range is None else end_range.nominal
        return self.build(
            prefix,
            lambda: Phase(
                start=start,
                end=end,
                start_range=start_range,
                end_range=end_range,
                position=position,
                yaw=raw.get("yaw", 0.0),
                normal=raw.get("normal"),
                friction=raw.get("friction"),
                region=region,
            ),
        )

    def solid(self, raw: Mapping[str, Any], prefix: str) -> Solid:
        if "box" in raw:
            box = raw["box"]
            return self.build(f"{prefix}.box", lambda: Box(box["center"], box["size"], box.get("yaw", 0.0)))
        rail = raw["cylinder"]
        return self.build(f"{prefix}.cylinder", lambda: Cylinder(rail["from"], rail["to"], rail["radius"]))

    def contact(self, raw: Mapping[str, Any], prefix: str) -> Contact:
        shape = self.shape(raw["shape"], f"{prefix}.shape")
        phases = tuple(self.phase(rp, f"{prefix}.phases[{k}]") for k, rp in enumerate(raw["phases"]))
        return self.build(
            prefix,
            lambda: Contact(
                name=raw["name"],
                shape=shape,
                normal=raw.get("normal", (0.0, 0.0, 1.0)),
                friction=raw.get("friction"),
                phases=phases,
                reach=raw.get("reach"),
                max_force=raw.get("max_force"),
                grasp=raw.get("grasp", False),
            ),
        )


def _error_order(error: jsonschema.ValidationError) -> tuple[int, list[str]]:
    return len(error.absolute_path), list(map(str, error.absolute_path))


def parse_scenario(
    data: Any, source: str = "<memory>", default_name: str = "scenario", base_dir: str = "."
) -> Scenario:
    """Validate a scenario mapping (as read from YAML) and build a :class:`Scenario`.

    The JSON schema checks the structure (known keys, required keys, mappings
    and lists); the model types check every value on construction. ``base_dir``
    is the folder relative robot file paths (``robot.urdf``, ...) are taken from.

    Raises:
        ScenarioError: naming ``source`` and the offending key path.
    """
    if not isinstance(data, Mapping):
        raise ScenarioError(source, "", "expected a mapping at the top level of the scenario")
    data = _plain(data, [], source)
    errors = [] if _VALID(data) else sorted(_VALIDATOR.iter_errors(data), key=_error_order)
    if errors:
        best = jsonschema.exceptions.best_match(errors)
        raise _schema_error(best if best is not None else errors[0], source)
    reader = _Reader(source)
    robot, timing, com = data["robot"], data["timing"], data["com"]
    robot_spec = parse_robot_spec(robot, source, base_dir)
    if "mass" in robot:
        mass = robot["mass"]
    elif robot_spec is None:
        raise ScenarioError(source, "robot.mass", "required key is missing; expected a number > 0 [kg]")
    else:
        mass = model_mass(robot_spec, source)
    contacts = tuple(reader.contact(raw, f"contacts[{j}]") for j, raw in enumerate(data["contacts"]))
    terrain = tuple(reader.solid(raw, f"terrain[{i}]") for i, raw in enumerate(data.get("terrain", [])))
    reference = None
    if "reference" in data:
        waypoints = data["reference"]["waypoints"]
        times, positions = [w["t"] for w in waypoints], [w["position"] for w in waypoints]
        reference = reader.build("", lambda: Reference(times, positions))  # type: ignore[arg-type]
    weights = reader.build("", lambda: Weights(**data.get("weights", {})))
    margin = None
    if "margin" in data.get("balance", {}):
        given = data["balance"]["margin"]
        margin = reader.build("balance.margin", lambda: BalanceMargin(**given))
    return reader.build(
        "",
        lambda: Scenario(
            name=data.get("name", default_name),
            description=data.get("description", ""),
            mass=mass,
            gravity=robot.get("gravity", DEFAULT_GRAVITY),
            dt=timing["dt"],
            duration=timing["duration"],
            initial_position=com["initial_position"],
            initial_velocity=com.get("initial_velocity", (0.0, 0.0, 0.0)),
            initial_acceleration=com.get("initial_acceleration", (0.0, 0.0, 0.0)),
            final_position=com.get("final_position"),
            final_velocity=com.get("final_velocity"),
            final_acceleration=com.get("final_acceleration"),
            max_acceleration=com["max_acceleration"],
            contacts=contacts,
            reference=reference,
            weights=weights,
            source=source,
            robot=robot_spec,
            balance_margin=margin,
            terrain=terrain,
        ),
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
        if path.is_dir():
            raise ScenarioError(source, "", "expected a scenario file, got a directory")
        if not path.is_file():
            known = ", ".join(builtin_names())
            raise ScenarioError(source, "", f"no such file, and not a built-in scenario (built-in: {known})")
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise ScenarioError(source, "", f"cannot read the file: {exc}") from None
        stem = path.stem
    base_dir = "." if source.startswith("builtin:") else str(path.parent)
    return parse_scenario_text(text, source=source, default_name=stem, base_dir=base_dir)


def parse_scenario_text(
    text: str, source: str = "<memory>", default_name: str = "scenario", base_dir: str = "."
) -> Scenario:
    """Read the YAML (or JSON) text of a scenario file (YAML 1.2 core schema, see
    :mod:`baloco.model.yaml12`) and build a :class:`Scenario`.

    Raises:
        ScenarioError: naming ``source`` and the key path (or line) of the first problem.
    """
    return parse_scenario(read_yaml(text, source), source=source, default_name=default_name, base_dir=base_dir)

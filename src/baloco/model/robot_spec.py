"""Which robot a scenario names: the optional ``robot.model`` / ``robot.urdf`` keys of the scenario format.

This layer only reads the keys and, when ``robot.mass`` is left out, sums the link masses written in the
URDF. Building the kinematic model needs the ``robot`` extra and lives in :mod:`baloco.robot`.
"""

from __future__ import annotations

import importlib.metadata
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..exceptions import ScenarioError
from .equality import ValueEquality
from .values import TIME, Bound, is_number, number, shown, text, vector

EXTRA_HINT = "pip install 'baloco[robot]'"
LEAN = Bound(-0.5, 0.5, "rad")  # a trunk lean beyond ~29 degrees is no longer an upright walk


@dataclass(frozen=True)
class BuiltinRobot:
    """A robot shipped by example-robot-data: its URDF and SRDF, as paths under that package's ``robots/`` folder."""

    urdf: str
    srdf: str


BUILTIN_ROBOTS: dict[str, BuiltinRobot] = {
    "romeo": BuiltinRobot("romeo_description/urdf/romeo_small.urdf", "romeo_description/srdf/romeo_small.srdf"),
    "talos": BuiltinRobot("talos_data/robots/talos_reduced.urdf", "talos_data/srdf/talos.srdf"),
}


@dataclass(frozen=True, eq=False)
class ContactFrameSpec(ValueEquality):
    """Where a scenario contact sits on the robot: a frame of the URDF and an offset in that frame [m]."""

    frame: str
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True, eq=False)
class RobotSpec:
    """The robot a scenario names (``robot.model`` or ``robot.urdf``), not yet loaded.

    Attributes:
        model: Built-in robot name (a key of :data:`BUILTIN_ROBOTS`), or ``None`` for a user URDF.
        urdf: The user's URDF path as written (``None`` for a built-in robot).
        base_dir: Folder that relative ``urdf``, ``srdf`` and ``package_dirs`` are taken from (the scenario's).
        package_dirs: Folders that ``package://NAME/...`` URIs are looked up in.
        srdf: SRDF file whose ``half_sitting`` state is the reference posture, or ``None``.
        contact_frames: Contact name to frame and offset, overriding the robot's defaults.
        trunk_lean: The whole-body motion's forward trunk lean, ``(t [s], angle [rad])`` waypoints interpolated
            linearly (held before the first and after the last); empty: upright. Not part of the robot's identity.
    """

    model: str | None
    urdf: str | None = None
    base_dir: str = "."
    package_dirs: tuple[str, ...] = ()
    srdf: str | None = None
    contact_frames: Mapping[str, ContactFrameSpec] = field(default_factory=dict)
    trunk_lean: tuple[tuple[float, float], ...] = ()

    @property
    def name(self) -> str:
        """The robot's name: the built-in name, or the URDF file's stem."""
        return self.model if self.model is not None else Path(str(self.urdf)).stem

    def identity(self) -> tuple[Any, ...]:
        """What names the robot: the model, the files (relative paths taken from ``base_dir``, so the same
        robot read from two folders is the same) and the contact frames; equality and hash compare it."""

        def placed(path: str | None) -> str | None:
            if path is None or path.startswith("package://"):
                return path
            return str((Path(self.base_dir) / path).resolve())

        frames = tuple(sorted(self.contact_frames.items()))
        return self.model, placed(self.urdf), tuple(placed(p) for p in self.package_dirs), placed(self.srdf), frames

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return self.identity() == other.identity()

    def __hash__(self) -> int:
        return hash(self.identity())


def example_robot_data_dir() -> Path | None:
    """example-robot-data's ``robots/`` folder, or ``None`` when the package is not installed."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return None
    folder = Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))
    return folder if folder.is_dir() else None


def resolve_package_uri(uri: str, package_dirs: tuple[Path, ...]) -> Path | None:
    """The file a ``package://NAME/rest`` URI (or plain path) points to, or ``None`` when none exists."""
    if not uri.startswith("package://"):
        return Path(uri)
    rest = uri[len("package://") :]
    for folder in package_dirs:
        for candidate in (folder / rest, folder.parent / rest):
            if candidate.is_file():
                return candidate
    return None


def urdf_total_mass(path: Path) -> float:
    """Sum of the ``<inertial><mass value>`` of every link of a URDF file [kg]."""
    root = ET.parse(path).getroot()
    return sum(float(mass.attrib["value"]) for mass in root.iter("mass"))


def parse_robot_spec(raw: Mapping[str, Any], source: str, base_dir: str) -> RobotSpec | None:
    """The robot named by a scenario's (schema-valid) ``robot`` mapping, or ``None`` when it names none.

    Raises:
        ScenarioError: for both ``model`` and ``urdf``, or keys that need one of them.
    """
    if "model" in raw and "urdf" in raw:
        raise ScenarioError(source, "robot.urdf", "expected either robot.model or robot.urdf, not both")
    if "model" not in raw and "urdf" not in raw:
        for key in ("package_dirs", "srdf", "contact_frames", "trunk_lean"):
            if key in raw:
                raise ScenarioError(source, f"robot.{key}", "expected robot.model or robot.urdf beside it")
        return None
    for key in ("model", "urdf", "srdf"):
        if key in raw:
            text(raw[key], f"robot.{key}", True, source)
    if not isinstance(raw.get("package_dirs", []), list):
        raise ScenarioError(
            source, "robot.package_dirs", f"expected a list of folders, got {shown(raw['package_dirs'])}"
        )
    for i, folder in enumerate(raw.get("package_dirs", [])):
        text(folder, f"robot.package_dirs[{i}]", True, source)
    if not isinstance(raw.get("contact_frames", {}), Mapping):
        raise ScenarioError(source, "robot.contact_frames", "expected a mapping of contact names to frames")
    if "model" in raw and raw["model"] not in BUILTIN_ROBOTS:
        known = ", ".join(sorted(BUILTIN_ROBOTS))
        raise ScenarioError(source, "robot.model", f"expected a built-in robot ({known}), got {raw['model']!r}")
    frames = {}
    for name, value in raw.get("contact_frames", {}).items():
        where = f"robot.contact_frames.{name}"
        if not isinstance(value, Mapping) or "frame" not in value or set(value) - {"frame", "offset"}:
            raise ScenarioError(source, where, "expected a mapping with frame and an optional offset")
        frame = text(value["frame"], f"{where}.frame", True, source)
        dx, dy, dz = (float(v) for v in vector(value.get("offset", (0.0, 0.0, 0.0)), f"{where}.offset", source=source))
        frames[str(name)] = ContactFrameSpec(frame, (dx, dy, dz))
    return RobotSpec(
        trunk_lean=parse_trunk_lean(raw.get("trunk_lean", ()), source),
        model=None if raw.get("model") is None else str(raw["model"]),
        urdf=None if raw.get("urdf") is None else str(raw["urdf"]),
        base_dir=base_dir,
        package_dirs=tuple(str(p) for p in raw.get("package_dirs", ())),
        srdf=None if raw.get("srdf") is None else str(raw["srdf"]),
        contact_frames=frames,
    )


def parse_trunk_lean(value: Any, source: str) -> tuple[tuple[float, float], ...]:
    """``robot.trunk_lean``: an angle [rad] (held throughout) or a list of ``{t, angle}`` waypoints, strictly
    increasing in ``t``, as ``(t, angle)`` pairs.

    Raises:
        ScenarioError: at the key of the first value that is not.
    """
    if is_number(value):
        return ((0.0, number(value, "robot.trunk_lean", LEAN, source)),)
    if not isinstance(value, list | tuple):
        raise ScenarioError(
            source, "robot.trunk_lean", f"expected an angle [rad] or a list of {{t, angle}}, got {shown(value)}"
        )
    waypoints: list[tuple[float, float]] = []
    for i, item in enumerate(value):
        where = f"robot.trunk_lean[{i}]"
        if not isinstance(item, Mapping) or set(item) != {"t", "angle"}:
            raise ScenarioError(source, where, f"expected a mapping with t and angle, got {shown(item)}")
        t = number(item["t"], f"{where}.t", TIME, source)
        if waypoints and t <= waypoints[-1][0]:
            raise ScenarioError(source, f"{where}.t", f"expected a time after {waypoints[-1][0]:g}, got {t:g}")
        waypoints.append((t, number(item["angle"], f"{where}.angle", LEAN, source)))
    return tuple(waypoints)


def urdf_path(spec: RobotSpec) -> Path | None:
    """The URDF file of ``spec``, or ``None`` for a built-in robot without example-robot-data installed."""
    if spec.model is not None:
        robots = example_robot_data_dir()
        return None if robots is None else robots / BUILTIN_ROBOTS[spec.model].urdf
    base = Path(spec.base_dir)
    dirs = tuple(base / p for p in spec.package_dirs)
    found = resolve_package_uri(str(spec.urdf), dirs)
    if found is None:
        return None
    return found if found.is_absolute() else base / found


def model_mass(spec: RobotSpec, source: str) -> float:
    """The total mass of the robot ``spec`` names [kg], from its URDF.

    Raises:
        ScenarioError: at ``robot.mass`` when the URDF cannot be found or read.
    """
    path = urdf_path(spec)
    if path is None or not path.is_file():
        why = (
            f"robot.model {spec.model!r} needs the robot extra ({EXTRA_HINT}) to supply it"
            if spec.model is not None
            else f"the URDF {spec.urdf!r} was not found"
        )
        raise ScenarioError(source, "robot.mass", f"expected a number > 0; {why}")
    try:
        return urdf_total_mass(path)
    except (OSError, ET.ParseError, KeyError, ValueError) as exc:
        raise ScenarioError(source, "robot.urdf", f"expected a readable URDF file, got {path}: {exc}") from None

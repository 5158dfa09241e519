"""Writing scenarios: a :class:`~baloco.model.Scenario` as a scenario file that loads to an equal scenario.

Numbers are written with Python's shortest round-trip representation, so
every float reads back bit for bit; vectors are flow lists ``[x, y, z]``;
strings are double-quoted (JSON escapes are YAML escapes). Every optional key
is written explicitly, defaults included, so the file does not depend on them.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

import numpy as np

from ..files import write_file
from .contacts import Contact, Phase
from .scenario import Scenario
from .terrain import Box, Solid


def _vector(value: Any) -> list[float]:
    return [float(v) for v in np.asarray(value, dtype=float).ravel()]


def _phase(phase: Phase) -> dict[str, Any]:
    out: dict[str, Any] = {"start": phase.start if phase.start_range is None else phase.start_range.to_dict()}
    if phase.end is not None:
        out["end"] = phase.end if phase.end_range is None else phase.end_range.to_dict()
    if phase.region is None:
        out["position"] = _vector(phase.position)
    else:
        out["region"] = [_vector(vertex) for vertex in phase.region.vertices]
        out["region_margin"] = phase.region.margin
    out["yaw"] = phase.yaw
    if phase.normal is not None:
        out["normal"] = _vector(phase.normal)
    if phase.friction is not None:
        out["friction"] = phase.friction
    return out


def _contact(contact: Contact) -> dict[str, Any]:
    shape = contact.shape
    if shape.kind == "rectangle":
        assert shape.size is not None
        form: dict[str, Any] = {"rectangle": list(shape.size)}
    elif shape.kind == "points":
        assert shape.offsets is not None
        form = {"points": [_vector(row) for row in shape.offsets]}
    else:
        form = {"point": True}
    out: dict[str, Any] = {"name": contact.name, "shape": form, "normal": _vector(contact.normal)}
    for key in ("friction", "reach", "max_force"):
        if getattr(contact, key) is not None:
            out[key] = getattr(contact, key)
    if contact.grasp:
        out["grasp"] = True
    out["phases"] = [_phase(contact.phases[k]) for k in np.argsort(contact.listed, kind="stable")]
    return out


def _solid(solid: Solid) -> dict[str, Any]:
    if isinstance(solid, Box):
        return {"box": {"center": list(solid.center), "size": list(solid.size), "yaw": solid.yaw}}
    return {"cylinder": {"from": list(solid.start), "to": list(solid.end), "radius": solid.radius}}


def _robot(scenario: Scenario, folder: Path) -> dict[str, Any]:
    out: dict[str, Any] = {"mass": scenario.mass, "gravity": _vector(scenario.gravity)}
    spec = scenario.robot
    if spec is None:
        return out

    def relative(path: str) -> str:
        if path.startswith("package://"):
            return path
        absolute = Path(spec.base_dir, path).resolve()
        return os.path.relpath(absolute, folder.resolve())

    if spec.model is not None:
        out["model"] = spec.model
    else:
        out["urdf"] = relative(str(spec.urdf))
    if spec.package_dirs:
        out["package_dirs"] = [relative(p) for p in spec.package_dirs]
    if spec.srdf is not None:
        out["srdf"] = relative(spec.srdf)
    if spec.contact_frames:
        out["contact_frames"] = {
            name: {"frame": f.frame, "offset": list(f.offset)} for name, f in spec.contact_frames.items()
        }
    if spec.trunk_lean:
        out["trunk_lean"] = [{"t": t, "angle": angle} for t, angle in spec.trunk_lean]
    return out


def scenario_mapping(scenario: Scenario, folder: str | Path = ".") -> dict[str, Any]:
    """``scenario`` as a scenario-format mapping (robot file paths made relative to ``folder``)."""
    com: dict[str, Any] = {
        "initial_position": _vector(scenario.initial_position),
        "initial_velocity": _vector(scenario.initial_velocity),
        "initial_acceleration": _vector(scenario.initial_acceleration),
    }
    if scenario.final_position is not None:
        com["final_position"] = _vector(scenario.final_position)
    com["max_acceleration"] = scenario.max_acceleration
    data: dict[str, Any] = {
        "name": scenario.name,
        "description": scenario.description,
        "robot": _robot(scenario, Path(folder)),
        "timing": {"dt": scenario.dt, "duration": scenario.duration},
        "com": com,
    }
    if scenario.reference is not None:
        ref = scenario.reference
        data["reference"] = {
            "waypoints": [
                {"t": float(t), "position": _vector(x)} for t, x in zip(ref.times, ref.positions, strict=True)
            ]
        }
    w = scenario.weights
    data["weights"] = {"tracking": w.tracking, "jerk": w.jerk, "slack": w.slack}
    margin = scenario.balance_margin
    if margin is not None:
        data["balance"] = {"margin": {"cop": margin.cop, "friction_angle": margin.friction_angle}}
    data["contacts"] = [_contact(c) for c in scenario.contacts]
    if scenario.terrain:  # only when given: a 0.2 reader refuses the key, and no terrain is its meaning
        data["terrain"] = [_solid(solid) for solid in scenario.terrain]
    return data


def _scalar(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, int):
        return str(value)
    return "".join(_char(c) for c in json.dumps(str(value), ensure_ascii=False))


def _printable(code: int) -> bool:
    """YAML 1.2's printable characters (section 5.1), which may appear in a file as they are."""
    return (
        code == 0x9
        or 0x20 <= code <= 0x7E
        or 0xA0 <= code <= 0xD7FF
        or 0xE000 <= code <= 0xFFFD
        or 0x10000 <= code <= 0x10FFFF
    ) and code not in (0xFEFF, 0x2028, 0x2029)


def _char(c: str) -> str:
    code = ord(c)
    if _printable(code):
        return c
    return f"\\u{code:04x}" if code <= 0xFFFF else f"\\U{code:08x}"


def _key(key: str) -> str:
    return (
        key
        if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", key) and key not in ("true", "false", "null")
        else json.dumps(key)
    )


def _flow(value: Any) -> str:
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_key(k)}: {_flow(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ", ".join(_flow(v) for v in value) + "]"
    return _scalar(value)


def to_yaml(data: Any, indent: int = 0) -> str:
    """YAML text of plain data: block mappings and lists of mappings, flow lists of scalars and vectors."""
    pad = " " * indent
    lines: list[str] = []
    if isinstance(data, dict):
        for key, value in data.items():
            head = f"{pad}{json.dumps(key)}:"
            if (isinstance(value, dict) and value) or (
                isinstance(value, list) and value and all(isinstance(v, dict) for v in value)
            ):
                lines.append(head + "\n" + to_yaml(value, indent + 2))
            else:
                lines.append(f"{head} {_flow(value)}\n")
        return "".join(lines)
    if isinstance(data, list):
        for item in data:
            body = to_yaml(item, indent + 2)
            lines.append(f"{pad}- {body[indent + 2 :]}")
        return "".join(lines)
    return f"{pad}{_scalar(data)}\n"


def save_scenario(scenario: Scenario, path: str | Path) -> Path:
    """Write ``scenario`` as a YAML scenario file that :func:`~baloco.model.load_scenario` reads back
    to an equal scenario (the same values, bit for bit); returns the path. Written atomically
    (:func:`baloco.files.write_file`: a failed write keeps the previous file and raises ``OutputError``)."""
    target = Path(path)
    header = "# baloco scenario (docs/formats.md), written by baloco.save_scenario\n"
    return write_file(target, header + to_yaml(scenario_mapping(scenario, target.parent)))

"""Key paths into a scenario mapping, for the parameters of a feasibility map.

A key is a dotted path into the scenario *mapping* (as read from YAML), e.g.
``robot.mass``, ``com.max_acceleration``, ``contacts.left_hand.friction``,
``contacts.right_foot.phases.1.position.z`` or ``contacts.left_foot.phases.0.end``:

- a segment after ``contacts`` names a contact (by its ``name``), or is its index;
- a number indexes a list (``phases.1`` is the second phase as written in the file);
- ``x``, ``y``, ``z`` index a 3-vector;
- the last segment may name a key the mapping does not have yet (``friction`` of a
  contact without one); the scenario format then decides whether it is valid.

One derived key:

- ``reference.height`` [m]: the CoM height of the reference's first waypoint. Setting it
  moves every waypoint, ``com.initial_position`` and ``com.final_position`` (when given)
  up or down by the same amount, so the robot starts and ends on the shifted
  reference and the rises between waypoints are kept.
"""

from __future__ import annotations

from collections.abc import Mapping, MutableMapping
from typing import Any

from ...exceptions import OptionError

REFERENCE_HEIGHT = "reference.height"
_AXES = {"x": 0, "y": 1, "z": 2}


def _child(node: Any, part: str, key: str, walked: str) -> Any:
    where = walked or "the scenario"
    if isinstance(node, list):
        if part in _AXES and len(node) == 3 and not isinstance(node[0], Mapping):
            return _AXES[part]
        if part.lstrip("-").isdigit():
            index = int(part)
            if not 0 <= index < len(node):
                raise OptionError("vary", f"{key}: {where} has {len(node)} entries, no index {index}")
            return index
        names = [str(item.get("name")) for item in node if isinstance(item, Mapping) and "name" in item]
        if part in names:
            return names.index(part)
        shown = f"one of {', '.join(names)} or an index" if names else "an index"
        raise OptionError("vary", f"{key}: expected {shown} after {where}, got {part!r}")
    if isinstance(node, Mapping):
        return part
    raise OptionError("vary", f"{key}: {where} is a value, it has no {part!r}")


def _shift_height(data: MutableMapping[str, Any], height: float) -> None:
    waypoints = data.get("reference", {}).get("waypoints") if isinstance(data.get("reference"), Mapping) else None
    if not waypoints:
        raise OptionError("vary", f"{REFERENCE_HEIGHT}: the scenario has no reference waypoints")
    delta = height - float(waypoints[0]["position"][2])
    for waypoint in waypoints:
        waypoint["position"][2] = float(waypoint["position"][2]) + delta
    com = data.get("com", {})
    for name in ("initial_position", "final_position"):
        if isinstance(com, Mapping) and com.get(name) is not None:
            com[name][2] = float(com[name][2]) + delta


def set_key(data: MutableMapping[str, Any], key: str, value: float) -> None:
    """Set ``key`` of the scenario mapping ``data`` to ``value``, in place.

    Raises:
        OptionError: when the path does not lead into ``data``.
    """
    if key == REFERENCE_HEIGHT:
        _shift_height(data, value)
        return
    parts = key.split(".")
    if not all(parts):
        raise OptionError("vary", f"expected a dotted key such as robot.mass, got {key!r}")
    node: Any = data
    walked = ""
    for part in parts[:-1]:
        slot = _child(node, part, key, walked)
        if isinstance(node, Mapping) and slot not in node:
            known = ", ".join(sorted(map(str, node))) or "nothing"
            raise OptionError("vary", f"{key}: {walked or 'the scenario'} has no {part!r} (it has {known})")
        node = node[slot]
        walked = f"{walked}.{part}" if walked else part
    slot = _child(node, parts[-1], key, walked)
    node[slot] = value


def apply_keys(data: MutableMapping[str, Any], params: Mapping[str, float]) -> None:
    """Set every key of ``params`` in ``data`` (see :func:`set_key`)."""
    for key, value in params.items():
        set_key(data, key, value)

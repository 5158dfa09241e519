"""The robot of ``baloco view --whole-body DIR``: its visual meshes as triangle arrays and their poses per sample.

Reads ``DIR/whole_body.json`` (``baloco-whole-body/1``, written by ``baloco
execute``), loads the URDF and its meshes with Pinocchio, and places every
visual geometry by forward kinematics of each configuration ``q[i]``. The page
then only sets each mesh's pose: positions and indices are little-endian
``float32`` / ``uint16`` (``uint32`` when large) arrays in base64, poses
``float32`` ``[x, y, z, qx, qy, qz, qw]`` per sample and mesh.
"""

from __future__ import annotations

import base64
import json
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..exceptions import FileFormatError, OptionError

FORMAT = "baloco-whole-body/1"
FILE_NAME = "whole_body.json"
SIMULATION_FORMAT = "baloco-simulation/1"
SIMULATION_FILE = "simulation.json"
SIMULATION_FRAME = 0.02  # [s] between the simulated configurations the page animates (every 10th tick at 500 Hz)
ROUND_SEGMENTS = 24  # sides of a tessellated cylinder, meridians of a sphere

Triangles = tuple[NDArray[np.float64], NDArray[np.int64]]


def read_whole_body(folder: str | Path) -> dict[str, Any]:
    """The whole-body file of ``folder`` (or the file itself), checked for the keys the viewer needs.

    Raises:
        FileFormatError: naming the file and the key when it is missing, not JSON or not in the format.
    """
    path = Path(folder)
    if path.is_dir():
        path = path / FILE_NAME
    source = str(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise FileFormatError(source, "", f"no such file (expected the {FILE_NAME} of baloco execute)") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise FileFormatError(source, "", f"expected a JSON file: {exc}") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        got = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise FileFormatError(source, "format", f"expected {FORMAT!r}, got {got!r}")
    for key in ("urdf", "t", "q"):
        if key not in data:
            raise FileFormatError(source, key, "required key is missing")
    if not isinstance(data["t"], list) or not isinstance(data["q"], list) or len(data["t"]) != len(data["q"]):
        raise FileFormatError(source, "q", "expected one configuration per sample time t")
    data["_source"] = source
    data["_folder"] = str(path.parent)
    return data


def example_robot_data_dir() -> Path | None:
    """The ``robots`` folder of the example-robot-data package, ``None`` when it is not installed."""
    try:
        folder = Path(str(metadata.distribution("example-robot-data").locate_file("cmeel.prefix")))
    except metadata.PackageNotFoundError:
        return None
    robots = folder / "share" / "example-robot-data" / "robots"
    return robots if robots.is_dir() else None


def resolve_urdf(urdf: str, folder: Path, source: str) -> tuple[Path, list[str]]:
    """The URDF file named by the whole-body file and the package folders its meshes are found in.

    Raises:
        FileFormatError: when the URDF is found neither as given nor under example-robot-data.
    """
    robots = example_robot_data_dir()
    candidates = [Path(urdf), folder / urdf]
    if robots is not None:
        candidates.append(robots / urdf)
    for path in candidates:
        if path.is_file():
            path = path.resolve()
            packages = [str(p) for p in (path.parent, path.parent.parent, path.parent.parent.parent)]
            if robots is not None:
                packages += [str(robots.parent.parent), str(robots)]
            return path, packages
    raise FileFormatError(source, "urdf", f"no such URDF {urdf!r} (as given, beside the file or in example-robot-data)")


def box(half: NDArray[np.float64]) -> Triangles:
    """Triangles of a box of half sizes ``half`` centred at the origin."""
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float) * half
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    tris = [(a, b, c) for a, b, c, d in faces] + [(a, c, d) for a, b, c, d in faces]
    return corners, np.array(tris, dtype=np.int64)


def cylinder(radius: float, half_length: float) -> Triangles:
    """Triangles of a closed cylinder along z centred at the origin."""
    n = ROUND_SEGMENTS
    angle = 2 * np.pi * np.arange(n) / n
    ring = np.stack([radius * np.cos(angle), radius * np.sin(angle)], axis=1)
    vertices = np.vstack(
        [np.hstack([ring, np.full((n, 1), -half_length)]), np.hstack([ring, np.full((n, 1), half_length)])]
    )
    vertices = np.vstack([vertices, [[0, 0, -half_length], [0, 0, half_length]]])
    tris = []
    for i in range(n):
        j = (i + 1) % n
        tris += [(i, j, n + j), (i, n + j, n + i), (2 * n, j, i), (2 * n + 1, n + i, n + j)]
    return vertices, np.array(tris, dtype=np.int64)


def sphere(radius: float) -> Triangles:
    """Triangles of a sphere centred at the origin."""
    n, m = ROUND_SEGMENTS, ROUND_SEGMENTS // 2
    theta = np.pi * np.arange(m + 1) / m
    phi = 2 * np.pi * np.arange(n) / n
    vertices = np.array([[np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)] for t in theta for p in phi])
    tris = []
    for a in range(m):
        for b in range(n):
            i, j = a * n + b, a * n + (b + 1) % n
            tris += [(i, i + n, j + n), (i, j + n, j)]
    return radius * vertices, np.array(tris, dtype=np.int64)


def triangles(geometry: Any) -> Triangles | None:
    """Vertices and triangles of a coal geometry (mesh, box, cylinder, sphere, capsule), ``None`` for others."""
    kind = type(geometry).__name__
    if hasattr(geometry, "tri_indices") and hasattr(geometry, "num_tris"):
        vertices = np.asarray(geometry.vertices(), dtype=float).reshape(-1, 3)
        tris = [geometry.tri_indices(i) for i in range(geometry.num_tris)]
        return vertices, np.array([[t[0], t[1], t[2]] for t in tris], dtype=np.int64).reshape(-1, 3)
    if kind == "Box":
        return box(np.asarray(geometry.halfSide, dtype=float))
    if kind == "Cylinder":
        return cylinder(float(geometry.radius), float(geometry.halfLength))
    if kind == "Capsule":
        return cylinder(float(geometry.radius), float(geometry.halfLength) + float(geometry.radius))
    if kind == "Sphere":
        return sphere(float(geometry.radius))
    return None


def _b64(array: NDArray[Any]) -> str:
    return base64.b64encode(np.ascontiguousarray(array).astype(array.dtype.newbyteorder("<")).tobytes()).decode()


def simulation_verdict(data: dict[str, Any]) -> str:
    """The viewer's line for a simulation file: survived, or fell (when) or did not track, with the first reason."""
    name = data.get("robot", "robot")
    reasons = [str(r) for r in data.get("reasons") or []]
    more = f": {reasons[0]}" + (f" (+{len(reasons) - 1} more)" if len(reasons) > 1 else "") if reasons else ""
    if data.get("survived") is True:
        return f"robot {name} (simulated in MuJoCo): survived"
    if data.get("fell"):
        return f"robot {name} (simulated in MuJoCo): FELL at t = {float(data.get('fall_time') or 0.0):.2f} s{more}"
    return f"robot {name} (simulated in MuJoCo): did NOT track the plan{more}"


def simulation_scene(folder: str | Path) -> dict[str, Any]:
    """The robot part of the viewer's scene for ``baloco simulate``'s output in ``folder`` (or its
    ``simulation.json``): the simulated configurations every :data:`SIMULATION_FRAME`, and the run's verdict.

    Raises:
        OptionError: when Pinocchio is not installed.
        FileFormatError: when the file or its URDF is wrong.
    """
    path = Path(folder)
    if path.is_dir():
        path = path / SIMULATION_FILE
    source = str(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise FileFormatError(source, "", f"no such file (expected the {SIMULATION_FILE} of baloco simulate)") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise FileFormatError(source, "", f"expected a JSON file: {exc}") from None
    if not isinstance(data, dict) or data.get("format") != SIMULATION_FORMAT:
        got = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise FileFormatError(source, "format", f"expected {SIMULATION_FORMAT!r}, got {got!r}")
    for key in ("urdf", "t", "q", "survived"):
        if key not in data:
            raise FileFormatError(source, key, "required key is missing")
    t = data["t"]
    if not isinstance(t, list) or not isinstance(data["q"], list) or len(t) != len(data["q"]) or not t:
        raise FileFormatError(source, "q", "expected one configuration per tick t")
    step = max(1, round(SIMULATION_FRAME / (t[1] - t[0]))) if len(t) > 1 else 1
    sampled = {
        **data,
        "t": [float(v) - float(t[0]) for v in t[::step]],
        "q": data["q"][::step],
        "executable": None,
        "_source": source,
        "_folder": str(path.parent),
    }
    scene = _robot_scene(sampled, "simulation")
    scene["verdict"] = simulation_verdict(data)
    scene["ok"] = data["survived"] is True
    return scene


def robot_scene(folder: str | Path) -> dict[str, Any]:
    """The robot part of the viewer's scene for the whole-body output in ``folder``.

    Raises:
        OptionError: when Pinocchio is not installed.
        FileFormatError: when the file or its URDF is wrong.
    """
    return _robot_scene(read_whole_body(folder), "whole-body")


def _robot_scene(data: dict[str, Any], option: str) -> dict[str, Any]:
    """The meshes and their poses for the configurations ``data["q"]`` of the URDF ``data["urdf"]``."""
    try:
        import pinocchio as pin
    except ImportError:
        raise OptionError(option, "needs Pinocchio: pip install pin (or baloco[robot])") from None
    source = data["_source"]
    urdf, packages = resolve_urdf(str(data["urdf"]), Path(data["_folder"]), source)
    try:
        model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
        geometry = pin.buildGeomFromUrdf(model, str(urdf), pin.GeometryType.VISUAL, package_dirs=packages)
    except (ValueError, RuntimeError) as exc:
        raise FileFormatError(source, "urdf", f"Pinocchio cannot load {urdf}: {exc}") from None
    q = np.asarray(data["q"], dtype=float)
    if q.ndim != 2 or q.shape[1] != model.nq:
        raise FileFormatError(source, "q", f"expected {model.nq} numbers per configuration for {urdf.name}")
    meshes, kept = [], []
    for index, item in enumerate(geometry.geometryObjects):
        mesh = triangles(item.geometry)
        if mesh is None or len(mesh[1]) == 0:
            continue
        vertices, tris = mesh
        wide = len(vertices) > 65535
        meshes.append(
            {
                "name": item.name,
                "color": [round(float(c), 3) for c in item.meshColor],
                "positions": _b64(vertices.astype(np.float32)),
                "indices": _b64(tris.astype(np.uint32 if wide else np.uint16)),
                "wide": wide,
            }
        )
        kept.append(index)
    model_data, geometry_data = model.createData(), pin.GeometryData(geometry)
    poses = np.zeros((len(q), len(kept), 7), dtype=np.float32)
    for i, configuration in enumerate(q):
        pin.forwardKinematics(model, model_data, configuration)
        pin.updateGeometryPlacements(model, model_data, geometry, geometry_data)
        for k, index in enumerate(kept):
            placement = geometry_data.oMg[index]
            poses[i, k, :3] = placement.translation
            poses[i, k, 3:] = pin.Quaternion(placement.rotation).coeffs()  # x, y, z, w
    return {
        "name": str(data.get("robot", urdf.stem)),
        "t": [float(t) for t in data["t"]],
        "executable": data.get("executable"),
        "reasons": [str(reason) for reason in data.get("reasons") or []],
        "meshes": meshes,
        "poses": _b64(poses.reshape(-1)),
    }

"""The gallery: every script of examples/ run as a user runs it (a subprocess, this tree's package first on the
path), and what its docstring claims checked on its output.

The robot examples skip without the ``robot`` extra, the notebook without nbclient and ipykernel (the ``docs``
extra); the Dask example runs in this process without the ``studies`` extra, as it says.
"""

from __future__ import annotations

import csv
import importlib.util
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from baloco.model.robot_spec import example_robot_data_dir

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
HAS_ROBOT = importlib.util.find_spec("pinocchio") is not None and example_robot_data_dir() is not None
needs_robot = pytest.mark.skipif(not HAS_ROBOT, reason="the robot extra (pinocchio, example-robot-data) is missing")


def run(name: str, *args: str, cwd: Path) -> str:
    """The standard output of ``examples/NAME``, which must exit 0."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / name), *args], capture_output=True, text=True, cwd=cwd, env=env, timeout=600
    )
    assert done.returncode == 0, f"{name} exited {done.returncode}:\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done.stdout


TESTED = {
    "first_plan.py",
    "builder.py",
    "contact_forces.py",
    "grasp.py",
    "regions.py",
    "compare_methods.py",
    "mpc_push.py",
    "push_recovery.py",
    "push_map.py",
    "feasibility_dask.py",
    "execute_romeo.py",
    "own_urdf.py",
    "simulate_romeo.py",
    "export_csv.py",
    "plan_and_check.py",
    "example_scenarios.py",
    "viewer_notebook.ipynb",
}


def test_every_example_is_tested_and_says_what_it_shows() -> None:
    """The gallery has at least 15 examples; each is run by a test below, and each script opens with a docstring."""
    found = {p.name for p in EXAMPLES.iterdir() if p.suffix in (".py", ".ipynb")}
    assert found == TESTED and len(found) >= 15
    for name in sorted(found - {"viewer_notebook.ipynb"}):
        text = (EXAMPLES / name).read_text(encoding="utf-8")
        assert text.startswith('"""') and len(text.split('"""')[1].split()) >= 10, name


def test_first_plan(tmp_path: Path) -> None:
    """The first plan is balanced and done, and the file it writes loads back with that status."""
    out = run("first_plan.py", str(tmp_path), cwd=tmp_path)
    assert "status balanced, task done True" in out
    assert json.loads((tmp_path / "walk-aqp.json").read_text(encoding="utf-8"))["status"] == "balanced"


def test_builder(tmp_path: Path) -> None:
    """The built scenario is planned done, and its YAML file saves back to the same text."""
    out = run("builder.py", str(tmp_path), cwd=tmp_path)
    assert "balanced, task done True" in out and "loads back to the same scenario: True" in out


def test_contact_forces(tmp_path: Path) -> None:
    """With max_force on the hand, the hand's peak force is at most the limit and the plan stays balanced."""
    out = run("contact_forces.py", cwd=tmp_path)
    peak = float(re.search(r"its peak ([\d.]+) N, status balanced", out).group(1))  # type: ignore[union-attr]
    assert peak <= 40.0 + 1e-6 and "within its limit: True" in out


def test_grasp(tmp_path: Path) -> None:
    """The pressing hand cannot balance the lean; the gripping hand holds it, done, by pulling (above 1 N)."""
    out = run("grasp.py", cwd=tmp_path)
    assert "hand presses: not_balanced" in out and "only the grip holds the lean: True" in out
    pull = float(re.search(r"hand grips: balanced, task done True, largest pull ([\d.]+) N", out).group(1))  # type: ignore[union-attr]
    assert pull > 1.0


def test_regions(tmp_path: Path) -> None:
    """aqp's chosen footholds on the stepping stones are balanced by the check and the task is done."""
    out = run("regions.py", cwd=tmp_path)
    assert "balanced True" in out and "task done: True" in out


def test_compare_methods(tmp_path: Path) -> None:
    """Both methods plan walk balanced and done."""
    out = run("compare_methods.py", cwd=tmp_path)
    assert re.search(r"^aqp\s+balanced", out, re.M) and re.search(r"^fppsca\s+balanced", out, re.M)
    assert "both done: True" in out


def test_mpc_push(tmp_path: Path) -> None:
    """The pushed, heavier, noisily measured closed loop survives, and its file is a closed-loop trajectory."""
    out = run("mpc_push.py", str(tmp_path), cwd=tmp_path)
    assert "survived: yes" in out
    data = json.loads((tmp_path / "walk-hand-mpc.json").read_text(encoding="utf-8"))
    assert "closed_loop" in data and data["scenario"] == "walk-hand"


def test_push_recovery(tmp_path: Path) -> None:
    """Under the 20 N s push the closed loop recovers and the open-loop plan falls."""
    out = run("push_recovery.py", cwd=tmp_path)
    assert "closed loop: recovered" in out and re.search(r"open loop\s*: fell at", out)


def test_push_map(tmp_path: Path) -> None:
    """The small push map writes its four cells done; closed loop survives more than the open-loop plan, and with
    the hand at least what it survives without."""
    run("push_map.py", str(tmp_path), cwd=tmp_path)
    with (tmp_path / "push-map-walk-hand.csv").open(encoding="utf-8") as table:
        rows = {(row["scenario"], row["method"]): row for row in csv.DictReader(table)}
    assert len(rows) == 4 and all(row["status"] == "done" for row in rows.values())
    survived = {key: float(row["survived"]) for key, row in rows.items()}
    for scenario in ("walk-hand", "walk-hand (no hand)"):
        assert survived[(scenario, "aqp")] > survived[(scenario, "open-loop:aqp")]
    assert survived[("walk-hand", "aqp")] >= survived[("walk-hand (no hand)", "aqp")]
    assert (tmp_path / "push-map-walk-hand.md").is_file()


def test_feasibility_dask(tmp_path: Path) -> None:
    """All four cells of the small study are recorded balanced, on Dask workers when the extra is installed."""
    out = run("feasibility_dask.py", str(tmp_path), cwd=tmp_path)
    with (tmp_path / "feasibility.csv").open(encoding="utf-8") as table:
        rows = list(csv.DictReader(table))
    assert len(rows) == 4 and all(row["status"] == "balanced" for row in rows)
    on_dask = importlib.util.find_spec("distributed") is not None
    assert all(row["worker"].startswith("tcp://") == on_dask for row in rows)
    assert f"4 cells on {2 if on_dask else 1} worker(s)" in out


@needs_robot
def test_execute_romeo(tmp_path: Path) -> None:
    """walk-romeo is planned done within Romeo's limits and executed by the whole body: its file says executable,
    and the torque ratio it prints is the file's largest ``torque_ratio`` (at most 1)."""
    out = run("execute_romeo.py", str(tmp_path), cwd=tmp_path)
    assert "task done True" in out and "whole body: executable" in out
    data = json.loads((tmp_path / "whole_body.json").read_text(encoding="utf-8"))
    assert data["executable"] is True
    printed = float(re.search(r"largest joint torque: ([\d.]+) of its limit", out).group(1))  # type: ignore[union-attr]
    assert printed == pytest.approx(max(data["torque_ratio"]), abs=0.005) and printed <= 1


@needs_robot
@pytest.mark.skipif(not HAS_ROBOT or importlib.util.find_spec("mujoco") is None, reason="the sim extra is missing")
def test_simulate_romeo(tmp_path: Path) -> None:
    """Both runs survive in MuJoCo, the pushed one with the larger CoM error, and each file says it survived with
    the torques within their limits."""
    out = run("simulate_romeo.py", str(tmp_path), cwd=tmp_path)
    errors = [float(v) for v in re.findall(r": survived, CoM error max ([\d.]+) mm", out)]
    assert len(errors) == 2 and errors[0] < errors[1]
    for folder in ("as", "pushed"):
        data = json.loads((tmp_path / folder / "simulation.json").read_text(encoding="utf-8"))
        assert data["survived"] is True and data["metrics"]["torque_ratio_max"] <= 1.0


def test_own_urdf(tmp_path: Path) -> None:
    """On Go1 (not built in): the mass is the URDF's, every foot has its frame and offset, the plan is done within
    the kinematic limits and the whole body executes it."""
    out = run("own_urdf.py", str(tmp_path), cwd=tmp_path)
    scenario, urdf, model = (
        float(m) for m in re.search(r"mass: ([\d.]+) kg .*?([\d.]+) kg .*?([\d.]+) kg", out).groups()
    )  # type: ignore[union-attr]
    assert scenario == urdf == model
    assert len(re.findall(r"frame \w\w_foot, offset \[0.0, 0.0, -0.02\]", out)) == 4
    assert "kinematic limits of go1: balanced, task done: True" in out and "whole body: executable" in out
    assert json.loads((tmp_path / "whole_body.json").read_text(encoding="utf-8"))["executable"] is True


def test_export_csv(tmp_path: Path) -> None:
    """From the exported CSV alone the forces satisfy Newton's law within tolerance, and the npz holds the same."""
    out = run("export_csv.py", str(tmp_path), cwd=tmp_path)
    worst, tolerance = (float(v) for v in re.search(r"= ([\d.e+-]+) N \(tolerance ([\d.e+-]+) N\)", out).groups())  # type: ignore[union-attr]
    assert worst <= tolerance
    assert "the same table as the CSV: True" in out


def test_plan_and_check(tmp_path: Path) -> None:
    """Both methods' plans of the walk and the uneven wall are balanced, with a figure and a file each."""
    out = run("plan_and_check.py", str(tmp_path), cwd=tmp_path)
    assert len(re.findall(r"\bbalanced\b", out)) == 3
    assert len(list(tmp_path.glob("*.png"))) == 3 and len(list(tmp_path.glob("*.json"))) == 3


def test_example_scenarios(tmp_path: Path) -> None:
    """Every file of examples/scenarios/ is done with the method its first line names."""
    out = run("example_scenarios.py", cwd=tmp_path)
    assert "not done: none" in out
    assert len(re.findall(r"done True", out)) == len(list((EXAMPLES / "scenarios").glob("*.yaml")))


def test_viewer_notebook(tmp_path: Path) -> None:
    """The notebook runs headless: its view cell displays the viewer inline (an iframe carrying the page) and its
    last cell writes the same page as a file."""
    nbformat = pytest.importorskip("nbformat", reason="the docs extra (nbformat) is missing")
    nbclient = pytest.importorskip("nbclient", reason="the docs extra (nbclient) is missing")
    pytest.importorskip("ipykernel", reason="the docs extra (ipykernel) is missing")
    notebook = nbformat.read(EXAMPLES / "viewer_notebook.ipynb", as_version=4)
    os.environ["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")])
    nbclient.NotebookClient(notebook, timeout=600, resources={"metadata": {"path": str(tmp_path)}}).execute()
    shown = [
        o["data"]["text/html"] for c in notebook.cells for o in c.get("outputs", []) if "text/html" in o.get("data", {})
    ]
    assert len(shown) == 1 and "<iframe" in shown[0] and "srcdoc" in shown[0]
    assert (tmp_path / "walk-hand-view.html").stat().st_size > 100_000

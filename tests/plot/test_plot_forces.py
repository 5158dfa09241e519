"""The contact-force figure: each contact's force norm and vertical component against time."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

import baloco
from baloco.cli import EXIT_OK, main
from baloco.plot.forces import plot_forces
from baloco.trajectory import Trajectory
from builders import builtin


@pytest.fixture(scope="module")
def walk() -> Trajectory:
    return baloco.solve(builtin("walk"))


def _independent_forces(trajectory: Trajectory) -> dict[str, np.ndarray]:
    """Each contact's force per row summed point by point from alpha_j (x - c_j) [N]."""
    rows = len(trajectory.com_acceleration)
    out: dict[str, np.ndarray] = {}
    for i in range(rows):
        for name, point, alpha in zip(
            trajectory.contact_names[i], trajectory.contact_points[i], trajectory.alpha[i], strict=True
        ):
            out.setdefault(name, np.zeros((rows, 3)))[i] += alpha * (trajectory.com[i] - point)
    return out


def _lines(figure: Figure) -> dict[str, np.ndarray]:
    return {
        str(line.get_gid()): np.asarray(line.get_ydata(), dtype=float)
        for axes in figure.axes
        for line in axes.get_lines()
        if line.get_gid()
    }


def test_plotted_norms_and_vertical_components_match_alpha(walk: Trajectory) -> None:
    """The drawn norm and f_z of each contact equal those summed independently from alpha_j (x - c_j)."""
    lines = _lines(plot_forces(walk))
    expected = _independent_forces(walk)
    assert expected
    for name, force in expected.items():
        np.testing.assert_allclose(lines[f"norm:{name}"], np.linalg.norm(force, axis=1), atol=1e-9)
        np.testing.assert_allclose(lines[f"vertical:{name}"], force[:, 2], atol=1e-9)


def test_vertical_components_sum_to_mass_times_acceleration_at_a_balanced_row(walk: Trajectory) -> None:
    """At the best-balanced row, the drawn f_z of all contacts sum to M (a_z - g_z) within the check's residual."""
    assert walk.verdict.residuals is not None
    lines = _lines(plot_forces(walk))
    row = int(np.argmin(walk.verdict.residuals))
    total = sum(values[row] for gid, values in lines.items() if gid.startswith("vertical:"))
    needed = walk.mass * (walk.com_acceleration[row, 2] - walk.gravity[2])
    assert abs(total - needed) <= float(walk.verdict.residuals[row]) + 1e-6 * walk.mass * 9.81


def test_weight_line_is_m_g(walk: Trajectory) -> None:
    """The reference line of both axes sits at the weight M |g|."""
    figure = plot_forces(walk)
    weights = [line for axes in figure.axes for line in axes.get_lines() if line.get_gid() == "weight"]
    assert len(weights) == 2
    for line in weights:
        np.testing.assert_allclose(line.get_ydata(), walk.mass * np.linalg.norm(walk.gravity))


@pytest.mark.slow
def test_plot_forces_command_writes_a_png(walk: Trajectory, tmp_path: Path) -> None:
    """``baloco plot --forces`` writes a PNG file (its signature bytes) from a trajectory file."""
    source, out = tmp_path / "walk.json", tmp_path / "f.png"
    walk.save(source)
    assert main(["plot", str(source), "--forces", "--out", str(out)]) == EXIT_OK
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

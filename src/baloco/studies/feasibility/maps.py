"""The result of a feasibility map (:mod:`.study`): its cells' statuses, markdown and figure."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from enum import Enum
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ...files import write_file


class CellStatus(str, Enum):
    """How a cell of a feasibility map ended."""

    BALANCED = "balanced"
    NOT_BALANCED = "not_balanced"
    INVALID = "invalid"  # the cell's scenario does not follow the format
    FAILED = "failed"  # the cell raised; its message says why
    LOST = "lost"  # its worker died too often; re-run by resume


@dataclass(frozen=True)
class Axis:
    """One varied parameter: a key and its grid values."""

    key: str
    values: tuple[float, ...]


@dataclass(frozen=True)
class FeasibilityMap:
    """The rows of a finished (or partial) feasibility map, in grid order.

    Attributes:
        scenario: Name of the base scenario.
        method: Planning method.
        axes: The varied parameters, first one slowest.
        rows: Table rows (strings as in the CSV), one per cell found in the table.
        table: The CSV table.
    """

    scenario: str
    method: str
    axes: tuple[Axis, ...]
    rows: list[dict[str, str]]
    table: Path

    def counts(self) -> dict[str, int]:
        """Number of cells of each map verdict (:func:`verdict`)."""
        found = [verdict(row) for row in self.rows]
        return {name: found.count(name) for name in VERDICTS if name in found}

    def markdown(self) -> str:
        """Markdown: a grid of verdicts for two axes, one line per cell otherwise."""
        return markdown(self)

    def figure(self, path: Path) -> None:
        """Heat map of the verdicts (two axes), a line plot of the residual (one axis)."""
        figure(self, path)


DONE = "done"
# A cell's verdict on the map: ``done`` (balanced and the task done), else its status.
VERDICTS = (DONE, *(status.value for status in CellStatus))
SHORT = {DONE: "ok", "balanced": "bal", "not_balanced": "no", "invalid": "inv", "failed": "err", "lost": "lost"}
LEGEND = (
    "ok: balanced and the task done, bal: balanced but the task not done (the table's reasons say why), "
    "no: not balanced, inv: invalid scenario, err: the cell raised, lost: worker lost."
)
LABELS = {
    DONE: "task done",
    "balanced": "balanced, task not done",
    **{s.value: s.value for s in CellStatus if s.value != "balanced"},
}
COLOURS = {
    DONE: "#4c9a2a",
    "balanced": "#b5c22b",
    "not_balanced": "#e08a1e",
    "invalid": "#9e9e9e",
    "failed": "#b22222",
    "lost": "#5b5bd6",
}


def verdict(row: Mapping[str, str]) -> str:
    """The map's verdict of a table row: ``done`` when it is balanced and its task done, else its status."""
    if row["status"] == CellStatus.BALANCED.value and row.get("done") == "true":
        return DONE
    return row["status"]


def _residual(row: Mapping[str, str]) -> float:
    text = row["max_residual"]
    return float(text) if text not in ("", "nan") else math.nan


def markdown(result: FeasibilityMap) -> str:
    """Verdict grid (two axes: rows the first, columns the second) or one line per cell."""
    counts = ", ".join(f"{n} {status}" for status, n in result.counts().items())
    lines = [
        f"Feasibility map of `{result.scenario}` with {result.method}: {len(result.rows)} cells ({counts}).",
        "",
    ]
    if len(result.axes) == 2:
        first, second = result.axes
        lookup = {(float(r[first.key]), float(r[second.key])): verdict(r) for r in result.rows}
        lines.append(f"| {first.key} \\ {second.key} | " + " | ".join(f"{v:g}" for v in second.values) + " |")
        lines.append("|---|" + "---|" * len(second.values))
        for a in first.values:
            shown = [SHORT.get(lookup.get((a, b), ""), "") for b in second.values]
            lines.append(f"| {a:g} | " + " | ".join(shown) + " |")
        lines += ["", LEGEND]
        return "\n".join(lines)
    keys = [a.key for a in result.axes]
    lines.append("| " + " | ".join(keys) + " | status | task done | max residual [N] | subproblems | message |")
    lines.append("|" + "---|" * (len(keys) + 5))
    for row in result.rows:
        message = row["message"].replace("|", "/").replace("\n", " ")[:80]
        values = " | ".join(f"{float(row[k]):g}" for k in keys)
        done = {"true": "yes", "false": "no"}.get(row.get("done", ""), "")
        lines.append(
            f"| {values} | {row['status']} | {done} | {_residual(row):.3g} | {row['subproblems'] or ''} | {message} |"
        )
    return "\n".join(lines)


def _grid(result: FeasibilityMap) -> NDArray[np.float64]:
    """Fraction of cells with the task done per (first, second) value, over the other axes; NaN where none ran."""
    first, second = result.axes[0], result.axes[1]
    done = np.zeros((len(first.values), len(second.values)))
    total = np.zeros_like(done)
    index_a = {v: i for i, v in enumerate(first.values)}
    index_b = {v: j for j, v in enumerate(second.values)}
    for row in result.rows:
        i, j = index_a[float(row[first.key])], index_b[float(row[second.key])]
        total[i, j] += 1
        done[i, j] += verdict(row) == DONE
    with np.errstate(invalid="ignore", divide="ignore"):
        out: NDArray[np.float64] = np.where(total > 0, done / np.maximum(total, 1), np.nan)
    return out


def figure(result: FeasibilityMap, path: Path) -> None:
    """Heat map (two or more axes) of the verdicts, or the residual against the one varied value."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    fig, ax = plt.subplots(figsize=(7.0, 5.0))
    title = f"feasibility of {result.scenario} ({result.method})"
    if len(result.axes) == 1:
        axis = result.axes[0]
        for status in VERDICTS:
            rows = [r for r in result.rows if verdict(r) == status]
            if rows:
                x = [float(r[axis.key]) for r in rows]
                y = [_residual(r) if math.isfinite(_residual(r)) else 1e-9 for r in rows]
                ax.scatter(x, y, color=COLOURS[status], label=LABELS[status], zorder=3)
        ordered = sorted(result.rows, key=lambda r: float(r[axis.key]))
        ax.plot([float(r[axis.key]) for r in ordered], [_residual(r) for r in ordered], color="0.6", zorder=2)
        ax.set_yscale("log")
        ax.set_xlabel(axis.key)
        ax.set_ylabel("max balance residual [N]")
        ax.legend(fontsize=8)
    else:
        first, second = result.axes[0], result.axes[1]
        extent = (-0.5, len(second.values) - 0.5, -0.5, len(first.values) - 0.5)
        if len(result.axes) == 2:
            code = {s: k for k, s in enumerate(VERDICTS)}
            grid = np.full((len(first.values), len(second.values)), np.nan)
            index_a = {v: i for i, v in enumerate(first.values)}
            index_b = {v: j for j, v in enumerate(second.values)}
            for row in result.rows:
                grid[index_a[float(row[first.key])], index_b[float(row[second.key])]] = code[verdict(row)]
            cmap = ListedColormap([COLOURS[s] for s in VERDICTS])
            ax.imshow(
                grid, cmap=cmap, vmin=-0.5, vmax=len(VERDICTS) - 0.5, extent=extent, aspect="auto", origin="lower"
            )
            if grid.size <= 225:
                title += "; numbers: max residual [N]"
                for row in result.rows:
                    residual = _residual(row)
                    if math.isfinite(residual):
                        i, j = index_a[float(row[first.key])], index_b[float(row[second.key])]
                        ax.text(j, i, f"{residual:.1g}", ha="center", va="center", fontsize=6, color="white")
            present = [s for s in VERDICTS if any(verdict(r) == s for r in result.rows)]
            ax.legend(
                handles=[Patch(color=COLOURS[s], label=LABELS[s]) for s in present], fontsize=8, loc="upper right"
            )
        else:
            image = ax.imshow(
                _grid(result), cmap="RdYlGn", vmin=0.0, vmax=1.0, extent=extent, aspect="auto", origin="lower"
            )
            fig.colorbar(
                image, ax=ax, label=f"fraction with the task done over {', '.join(a.key for a in result.axes[2:])}"
            )
        ax.set_xticks(range(len(second.values)), [f"{v:g}" for v in second.values], fontsize=7, rotation=45)
        ax.set_yticks(range(len(first.values)), [f"{v:g}" for v in first.values], fontsize=7)
        ax.set_xlabel(second.key)
        ax.set_ylabel(first.key)
    ax.set_title(title)
    fig.tight_layout()
    write_file(path, lambda stream: fig.savefig(stream, dpi=120, format="png"))
    plt.close(fig)

"""Write docs/robot.md's tables of the fitted plans from the committed ``baloco reproduce --physics`` run.

Three generated blocks (benchmarks/doc_blocks.py), every figure a claim on docs/results.json:

- ``robot-fitted-plans`` ("Measured on the fitted plans"): each fitted built-in's whole-body execution,
  ``numbers.whole_body`` (within the limits);
- ``robot-simulation`` ("Simulation", "Measured"): each fitted plan simulated in MuJoCo as planned and under the
  perturbations, ``numbers.physics``;
- ``robot-pushes`` ("Pushes and ``--mpc``"): the walks' largest side push tracked as planned and the push with
  ``--mpc``, ``numbers.physics_pushes`` and ``numbers.physics``.

Run after copying a fresh ``baloco reproduce --physics`` run into docs/ (benchmarks/README.md):
    PYTHONPATH=src python benchmarks/robot_tables.py [--check] [--results PATH]
``--check`` writes nothing and exits 1 when a block is not what the run gives; ``--results`` reads another run.
"""

from __future__ import annotations

import sys
from typing import Any

from doc_blocks import ROOT, Block, MissingDataError, claim, main

from baloco.studies.robot.physics import FITTED, MPC_VARIANT, PUSH_UPPER, VARIANTS, WALKS

DOC = ROOT / "docs" / "robot.md"
RESULTS = ROOT / "docs" / "results.json"


def numbers(data: dict[str, Any], key: str, section: str) -> Any:
    """``data["numbers"][key]``, or :class:`MissingDataError` naming the reproduce option that writes it."""
    found = data.get("numbers", {}).get(key)
    if not found:
        raise MissingDataError(f"the run has no numbers.{key} (run baloco reproduce {section})")
    return found


def executed(data: dict[str, Any]) -> dict[tuple[str, str], dict[str, Any]]:
    """The whole-body rows within the limits, by (scenario, method)."""
    rows = numbers(data, "whole_body", "without --quick")
    return {(r["scenario"], r["method"]): r for r in rows if r["limits"]}


def fitted_plans(data: dict[str, Any], _current: list[str]) -> list[str]:
    """The fitted-plans table: worst torque ratio, rows over a limit, speed, base residual, executable."""
    rows = executed(data)
    out = [
        "| scenario | method | worst torque ratio (joint) | rows over a limit | speed ratio between samples "
        "| base residual [N m] | executable |",
        "|---|---|---|---|---|---|---|",
    ]
    for name in FITTED:
        for method in ("aqp", "fppsca"):
            r = rows.get((name, method))
            if r is None:
                raise MissingDataError(f"numbers.whole_body has no {name} {method} within the limits")
            p = f"numbers.whole_body[scenario={name}&method={method}&limits=True]"
            out.append(
                f"| {name} | {method} | {r['torque_joint']} "
                f"{claim(r['max_torque_ratio'], p + '.max_torque_ratio')} | "
                f"{claim(r['torque_rows_over'], p + '.torque_rows_over')} | "
                f"{claim(r['max_velocity_ratio_interpolated'], p + '.max_velocity_ratio_interpolated')} | "
                f"{claim(r['max_base_torque'], p + '.max_base_torque')} | {'**yes**' if r['executable'] else 'no'} |"
            )
    return out


def physics_path(r: dict[str, Any]) -> str:
    return f"numbers.physics[scenario={r['scenario']}&method={r['method']}&variant={r['variant']}]"


def outcome(r: dict[str, Any]) -> str:
    """survived, fell at (its time), or did not track (its first reason)."""
    if r["survived"]:
        return "**survived**"
    if r["fall_time"] is not None:
        return f"fell at {claim(r['fall_time'], physics_path(r) + '.fall_time')} s"
    return "did not track"


def tracking(r: dict[str, Any]) -> str:
    """The CoM error max / rms, slip / touchdown [mm] cells."""
    p = physics_path(r)
    com = f"{claim(r['com_error_max'], p + '.com_error_max', 1, 1e3)} / "
    com += claim(r["com_error_rms"], p + ".com_error_rms", 1, 1e3)
    slip = claim(r["slip_max"], p + ".slip_max", 1, 1e3)
    if "touchdown_error_max" in r:
        slip += f" / {claim(r['touchdown_error_max'], p + '.touchdown_error_max', 1, 1e3)}"
    return f"{com} | {slip}"


def simulation(data: dict[str, Any], _current: list[str]) -> list[str]:
    """The simulated runs as planned and perturbed, with their plan's execute verdict."""
    rows = numbers(data, "physics", "--physics")
    plans = executed(data)
    cases = [label for label, _ in VARIANTS]
    runs = [r for r in rows if r["variant"] in cases]
    survived = sum(r["survived"] for r in runs)
    executable = [r for r in runs if plans[(r["scenario"], r["method"])]["executable"]]
    out = [
        f"Survived: {survived} of {len(runs)} runs; {sum(r['survived'] for r in executable)} of the "
        f"{len(executable)} runs of the plans that `execute` calls executable.",
        "",
        "| scenario | method | executable | case | outcome | CoM error max / rms [mm] | slip / touchdown [mm] | "
        "max torque ratio | QP failures |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in runs:
        p = physics_path(r)
        verdict = "yes" if plans[(r["scenario"], r["method"])]["executable"] else "no"
        out.append(
            f"| {r['scenario']} | {r['method']} | {verdict} | {r['variant']} | {outcome(r)} | {tracking(r)} | "
            f"{claim(r['torque_ratio_max'], p + '.torque_ratio_max')} | {claim(r['qp_failures'], p + '.qp_failures')} |"
        )
    return out


def largest(push: dict[str, Any]) -> str:
    """The largest push not fallen with [N s], and the smallest that fell."""
    p = f"numbers.physics_pushes[scenario={push['scenario']}&method={push['method']}]"
    if push["largest"] is None:
        return "- (falls without one)"
    if push["largest"] >= PUSH_UPPER:
        return f">= {claim(push['largest'], p + '.largest', 0)}"
    falls = claim(push["falls_at"], p + ".falls_at", 0)
    return f"{claim(push['largest'], p + '.largest', 0)} (falls at {falls})"


def pushes(data: dict[str, Any], _current: list[str]) -> list[str]:
    """Per walk: as planned, the largest push tracked as planned, and the push with ``--mpc``."""
    rows = {(r["scenario"], r["method"], r["variant"]): r for r in numbers(data, "physics", "--physics")}
    found = {(r["scenario"], r["method"]): r for r in numbers(data, "physics_pushes", "--physics")}
    out = [
        "| walk | method | as planned (no push) | largest push without replanning [N s] | "
        f"{MPC_VARIANT.replace('--mpc', '`--mpc`')}: outcome | CoM error max [mm] | slip [mm] |",
        "|---|---|---|---|---|---|---|",
    ]
    for name in WALKS:
        for method in ("aqp", "fppsca"):
            nominal = rows[(name, method, VARIANTS[0][0])]
            mpc = rows[(name, method, MPC_VARIANT)]
            p = physics_path(mpc)
            out.append(
                f"| {name} | {method} | {outcome(nominal)} | {largest(found[(name, method)])} | {outcome(mpc)} | "
                f"{claim(mpc['com_error_max'], p + '.com_error_max', 1, 1e3)} | "
                f"{claim(mpc['slip_max'], p + '.slip_max', 1, 1e3)} |"
            )
    return out


BLOCKS: dict[str, Block] = {
    "robot-fitted-plans": fitted_plans,
    "robot-simulation": simulation,
    "robot-pushes": pushes,
}

if __name__ == "__main__":
    sys.exit(main(DOC, RESULTS, BLOCKS, sys.argv))

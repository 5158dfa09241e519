"""``baloco diagnose``: why a scenario's plan is not done, and the smallest verified repairs."""

from __future__ import annotations

import argparse

from .. import diagnose, load_scenario
from ..methods.diagnose import DiagnosisStatus, RepairBounds, write_diagnosis
from .common import EXIT_NOT_BALANCED, EXIT_OK, scenario_files
from .paths import output_folder


def cmd_diagnose(args: argparse.Namespace) -> int:
    """Diagnose a scenario, write ``diagnosis.json`` and the amended scenarios, print the repairs in words.
    Exit 0 when the plan is done or a verified repair exists, 3 when none is within the bounds."""
    scenario = load_scenario(args.scenario)
    out = output_folder(args.out, "--out", ("diagnosis.json",), scenario_files(args.scenario))
    bounds = RepairBounds(
        radius=args.radius, max_shift=args.max_shift, max_extension=args.max_extension, max_lowering=args.max_lowering
    )
    found = diagnose(
        scenario,
        args.method,
        robot=False if args.no_robot_limits else args.robot,
        bounds=bounds,
        mass_from_plan=args.mass_from_plan,
    )
    found = write_diagnosis(found, out)
    print(f"{scenario.name} [{found.method}]: {found.reason} ({found.solves} plans)")
    if found.status is DiagnosisStatus.DONE:
        print("  nothing to repair")
        return EXIT_OK
    for reason in found.reasons:
        print(f"  {reason}")
    for sensitivity in found.ranking[:3]:
        value = "not a scenario" if sensitivity.objective is None else f"objective {sensitivity.objective:.4g} N^2"
        print(f"  most sensitive: {sensitivity.change} {sensitivity.contact} phase {sensitivity.phase}: {value}")
    for repair in found.repairs:
        print(f"  {repair.words}: done (checked) -> {out / str(repair.file)}")
    if found.status is DiagnosisStatus.UNREPAIRED:
        print(f"  no repair within the bounds makes it done; binding: {', '.join(b.value for b in found.binding)}")
        return EXIT_NOT_BALANCED
    print(f"  wrote {out / 'diagnosis.json'}")
    return EXIT_OK


def _positive(text: str) -> float:
    value = float(text)
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``diagnose``."""
    p = sub.add_parser(
        "diagnose",
        help="say why a plan is not done and find the smallest repairs, each planned done",
    )
    p.add_argument("scenario", help="scenario file or built-in name")
    p.add_argument("--method", default=None, help="planning method (aqp or fppsca; default aqp)")
    p.add_argument("--robot", default=None, help="plan within this robot's kinematic limits (romeo, talos)")
    p.add_argument("--no-robot-limits", action="store_true", help="plan the point mass alone")
    p.add_argument("--mass-from-plan", action="store_true", help="accept the scenario's mass for the robot's")
    p.add_argument("--out", required=True, help="folder for diagnosis.json and the amended scenarios")
    p.add_argument("--radius", type=_positive, default=0.3, help="largest foothold move [m]")
    p.add_argument("--max-shift", type=_positive, default=0.5, help="largest change of a phase's times [s]")
    p.add_argument("--max-extension", type=_positive, default=1.0, help="largest lengthening of the duration [s]")
    p.add_argument("--max-lowering", type=_positive, default=0.1, help="largest lowering of the CoM heights [m]")
    p.set_defaults(func=cmd_diagnose)

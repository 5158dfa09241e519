"""``baloco export``: a trajectory file as a CSV or npz table."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..trajectory import Trajectory
from ..trajectory.export import write_csv, write_npz
from .paths import output_file


def cmd_export(args: argparse.Namespace) -> int:
    """Write one row per sample: t, CoM, velocity, acceleration and per-contact forces."""
    out = output_file(args.out or Path(args.trajectory).with_suffix(f".{args.format}"), "--out", [args.trajectory])
    trajectory = Trajectory.load(args.trajectory)
    (write_csv if args.format == "csv" else write_npz)(trajectory, out)
    print(f"{args.format} written to {out}")
    return 0


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``export``."""
    p = sub.add_parser(
        "export", help="write a trajectory as a table (CSV or npz): t, CoM, velocity, acceleration, contact forces"
    )
    p.add_argument("trajectory", help="trajectory JSON file (required)")
    p.add_argument("--format", choices=("csv", "npz"), default="csv", help="table format")
    p.add_argument("--out", help="file to write (default: beside the trajectory, with the format's suffix)")
    p.set_defaults(func=cmd_export)

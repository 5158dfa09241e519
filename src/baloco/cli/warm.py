"""``baloco warm-up``: build and cache the compiled kernels once, after an install."""

from __future__ import annotations

import argparse
import time

from .. import load_scenario, solve
from .common import EXIT_OK

WARM_UPS = (("walk", "aqp"), ("fpp-walk", "fppsca"))  # between them they call every kernel a solve needs


def cmd_warm_up(_args: argparse.Namespace) -> int:
    """Solve one built-in per method, so that numba compiles (or loads) every kernel into its disk cache."""
    start = time.perf_counter()
    for name, method in WARM_UPS:
        tick = time.perf_counter()
        solve(load_scenario(name), method=method)
        print(f"{method} on {name}: {time.perf_counter() - tick:.1f} s", flush=True)
    print(f"kernels compiled and cached in {time.perf_counter() - start:.1f} s; later processes load them")
    return EXIT_OK


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``warm-up``."""
    p = sub.add_parser(
        "warm-up",
        help="compile and cache the numba kernels now (once after an install), so that no later solve waits for it",
    )
    p.set_defaults(func=cmd_warm_up)

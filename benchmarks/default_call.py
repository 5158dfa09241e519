"""Where a default ``baloco.solve`` call's time goes: its parts timed in turns, medians and minima.

usage: python benchmarks/default_call.py [SCENARIO [METHOD [REPEATS]]]   (default: walk aqp 61)

Each repeat calls, in turn: the default call, the method alone (``terminal=False``), the method's plan, the
capturability certificate (rest position, stopping continuation and its check), the verdict with and without
the contact warnings, ``check_balance``, the contact warnings and the rest position.
"""

from __future__ import annotations

import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any

from baloco import solve
from baloco.balance import check_balance, judge
from baloco.balance.usage import contact_warnings
from baloco.methods import get, prepare
from baloco.methods.terminal import rest_position, terminal
from baloco.model import load_scenario


def main() -> None:
    """Print each part's median and minimum [ms]."""
    name = sys.argv[1] if len(sys.argv) > 1 else "walk"
    method = sys.argv[2] if len(sys.argv) > 2 else "aqp"
    repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 61
    scenario = load_scenario(name)
    prepare(method)
    planned = get(method).plan(scenario)
    certified = planned.with_verdict(replace(planned.verdict, terminal=terminal(scenario, planned)))
    contacts = scenario.contact_sets[-1]
    line = scenario.straight_line(scenario.times)
    parts: dict[str, Callable[[], Any]] = {
        "default call": lambda: solve(scenario, method=method),
        "method alone (terminal=False)": lambda: solve(scenario, method=method, terminal=False),
        "the plan": lambda: get(method).plan(scenario),
        "the certificate": lambda: terminal(scenario, planned),
        "the verdict, with warnings": lambda: judge(scenario, certified, warn=True),
        "the verdict, no warnings": lambda: judge(scenario, certified, warn=False),
        "check_balance": lambda: check_balance(scenario, certified),
        "contact warnings": lambda: contact_warnings(scenario, [planned.com], with_line=line is not None),
        "rest position": lambda: rest_position(scenario, contacts, planned.com[-1], planned.com_velocity[-1]),
    }
    times: dict[str, list[float]] = {part: [] for part in parts}
    for _ in range(repeats + 1):  # the first round warms up
        for part, call in parts.items():
            start = time.perf_counter()
            call()
            times[part].append(time.perf_counter() - start)
    for part, seconds in times.items():
        kept = seconds[1:]
        print(f"{part:32s} median {statistics.median(kept) * 1e3:7.3f} ms  min {min(kept) * 1e3:7.3f} ms")


if __name__ == "__main__":
    main()

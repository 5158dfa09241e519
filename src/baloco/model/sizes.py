"""Problem sizes checked before anything is allocated: the time grid, its memory estimate, and phases
that cover no sample."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Protocol

from ..exceptions import OptionError, ScenarioError
from .contacts import TIME_EPS, Contact, Phase
from .values import IN_MEMORY, MAX_INTERVALS, MIN_DT

MEMORY_VARIABLE = "BALOCO_MEMORY_LIMIT"  # the budget, e.g. 4G, 512M or a number of bytes
BUDGET_FRACTION = 0.8  # of the memory available when no budget is set
# Without $BALOCO_MEMORY_LIMIT, smaller estimates are not checked: reading the machine's memory costs
# about 0.3 ms, too much for every window of a closed loop, and any machine that runs baloco has this much.
UNCHECKED_BYTES = 256 * 2**20


@dataclass(frozen=True)
class MemoryModel:
    """Peak memory of one method's solve above the interpreter's: ``fixed`` + (K + 1) (``per_sample`` +
    ``per_point`` P) bytes, for K intervals and P contact points in the scenario; measured (docs/formats.md)."""

    fixed: float
    per_sample: float
    per_point: float

    def bytes(self, intervals: float, points: int) -> float:
        """Estimated peak memory [bytes] of a solve of ``intervals`` samples with ``points`` contact points."""
        return self.fixed + (intervals + 1) * (self.per_sample + self.per_point * max(points, 1))


def _meminfo(key: str) -> int | None:
    try:
        with open("/proc/meminfo", encoding="ascii") as handle:
            for line in handle:
                name, _, value = line.partition(":")
                if name == key:
                    return int(value.split()[0]) * 1024
    except (OSError, ValueError, IndexError):
        return None
    return None


def _cgroup_room() -> int | None:
    """Memory left under this process's cgroup (v2) limit, ``None`` without one."""
    try:
        with open("/proc/self/cgroup", encoding="ascii") as handle:
            path = handle.read().strip().split("::", 1)[1]
        folder = f"/sys/fs/cgroup{path}"
        with open(f"{folder}/memory.max", encoding="ascii") as handle:
            limit = handle.read().strip()
        with open(f"{folder}/memory.current", encoding="ascii") as handle:
            current = int(handle.read().strip())
    except (OSError, ValueError, IndexError):
        return None
    return None if limit == "max" else max(int(limit) - current, 0)


def _address_room() -> int | None:
    """Address space left under ``ulimit -v`` (RLIMIT_AS), ``None`` without a limit."""
    try:
        import resource
    except ImportError:
        return None
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft == resource.RLIM_INFINITY:
        return None
    try:
        with open("/proc/self/status", encoding="ascii") as handle:
            mapped = next((int(line.split()[1]) * 1024 for line in handle if line.startswith("VmSize:")), 0)
    except (OSError, ValueError, IndexError):
        mapped = 0
    return max(soft - mapped, 0)


def machine_bytes() -> int | None:
    """Memory this process may still use [bytes]: the system's available memory (else its physical memory),
    less under a cgroup or ``ulimit -v`` limit; ``None`` where the system does not say."""
    available = _meminfo("MemAvailable")
    if available is None:
        try:
            pages, size = os.sysconf("SC_PHYS_PAGES"), os.sysconf("SC_PAGE_SIZE")
            available = pages * size if pages > 0 and size > 0 else None
        except (AttributeError, ValueError, OSError):
            available = None
    rooms = [room for room in (available, _cgroup_room(), _address_room()) if room is not None]
    return min(rooms) if rooms else None


def parse_bytes(text: str) -> float:
    """``4G``, ``512M``, ``100k`` or a plain number of bytes.

    Raises:
        OptionError: for any other text.
    """
    scales = {"": 1, "K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40}
    value = text.strip().upper().removesuffix("B").removesuffix("I")
    unit = value[-1:] if value[-1:] in scales else ""
    try:
        number = float(value[: len(value) - len(unit)])
    except ValueError:
        number = math.nan
    if not (math.isfinite(number) and number > 0):
        raise OptionError(MEMORY_VARIABLE, f"expected a size such as 4G, 512M or a number of bytes, got {text!r}")
    return number * scales[unit]


def memory_budget() -> tuple[float, str] | None:
    """The memory a solve may use [bytes] and where that number comes from, ``None`` when unknown:
    ``$BALOCO_MEMORY_LIMIT`` when set, else 80 % of :func:`machine_bytes`.

    Raises:
        OptionError: when ``$BALOCO_MEMORY_LIMIT`` is not a size.
    """
    text = os.environ.get(MEMORY_VARIABLE, "").strip()
    if text:
        return parse_bytes(text), f"${MEMORY_VARIABLE}"
    have = machine_bytes()
    if have is None:
        return None
    return BUDGET_FRACTION * have, f"{BUDGET_FRACTION:.0%} of the memory available; ${MEMORY_VARIABLE} sets another"


class Sized(Protocol):
    """What the memory estimate reads of a scenario."""

    @property
    def num_intervals(self) -> int: ...
    @property
    def contacts(self) -> tuple[Contact, ...]: ...
    @property
    def source(self) -> str: ...


def check_memory(scenario: Sized, model: MemoryModel, method: str) -> None:
    """Refuse, before anything is allocated, a solve of ``scenario`` whose estimated peak memory exceeds
    the budget (:func:`memory_budget`).

    Raises:
        ScenarioError: at ``timing.dt``, stating the estimate and the budget.
        OptionError: when ``$BALOCO_MEMORY_LIMIT`` is not a size.
    """
    intervals, source = scenario.num_intervals, scenario.source
    points = sum(contact.shape.num_points for contact in scenario.contacts)
    need = model.bytes(intervals, points)
    if need <= UNCHECKED_BYTES and not os.environ.get(MEMORY_VARIABLE, "").strip():
        return
    budget = memory_budget()
    if budget is not None and need > budget[0]:
        raise ScenarioError(
            source,
            "timing.dt",
            f"expected a problem that fits the memory budget of {shown_bytes(budget[0])} ({budget[1]}); {method} "
            f"at K = {intervals:,} samples with {points} contact points would need about {shown_bytes(need)}",
        )


def shown_bytes(value: float) -> str:
    for unit, scale in (("PiB", 2**50), ("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20)):
        if value >= scale:
            return f"{value / scale:.3g} {unit}"
    return f"{value / 2**10:.3g} KiB"


def check_grid(dt: float, duration: float) -> float:
    """The duration rounded to K dt, once K = duration / dt is known to be a whole number within the
    sample cap (each method then checks its own memory estimate, :func:`check_memory`).

    Args:
        dt: Sampling period [s], > 0.
        duration: Horizon [s], > 0.

    Raises:
        ScenarioError: at ``timing.duration`` or ``timing.dt``.
    """
    steps = duration / dt
    if not steps <= MAX_INTERVALS + 0.5:
        raise ScenarioError(
            IN_MEMORY,
            "timing.dt",
            f"expected at most {MAX_INTERVALS:,} intervals K = duration / dt, got K = {steps:.4g} "
            f"({duration:g} s / {dt:g} s)",
        )
    if abs(steps - round(steps)) * dt > TIME_EPS:
        raise ScenarioError(
            IN_MEMORY, "timing.duration", f"expected a whole multiple of timing.dt = {dt}, got {duration}"
        )
    if dt < MIN_DT:
        raise ScenarioError(IN_MEMORY, "timing.dt", f"expected dt >= {MIN_DT:g} s, got {dt:g}")
    return max(round(steps), 1) * dt


def uncovered_phase(phase: Phase, dt: float, intervals: int) -> str:
    """Why ``phase`` is active at no sample t_i = i dt, i = 0..K, or ``""`` when it is active at one."""
    first = max(0, math.ceil((phase.start - TIME_EPS) / dt) - 1)
    if any(phase.is_active(i * dt) for i in range(first, min(first + 3, intervals + 1))):
        return ""
    end = "the horizon's end" if phase.end is None else f"{phase.end}"
    return (
        f"expected a phase that is active at a sample t_i = i dt (dt = {dt:g} s); [{phase.start}, {end}) contains none"
    )

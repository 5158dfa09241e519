"""Problem sizes checked before anything is allocated: the time grid, its memory estimate, and phases
that cover no sample."""

from __future__ import annotations

import math
import os

from ..exceptions import ScenarioError
from .contacts import TIME_EPS, Phase
from .values import IN_MEMORY, MAX_INTERVALS, MIN_DT

# Peak memory of a solve per sample, measured on the walk with fppsca (the larger of the two methods)
# at K = 4500: about 52 kB for 8 contact points.
BYTES_PER_SAMPLE = 4_000
BYTES_PER_SAMPLE_POINT = 6_500


def estimated_bytes(intervals: float, points: int) -> float:
    """Peak memory [bytes] a method needs for ``intervals`` samples with up to ``points`` contact points each."""
    return (intervals + 1) * (BYTES_PER_SAMPLE + BYTES_PER_SAMPLE_POINT * max(points, 1))


def machine_bytes() -> int | None:
    """Physical memory of this machine [bytes], ``None`` where the system does not say."""
    try:
        pages, size = os.sysconf("SC_PHYS_PAGES"), os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        return None
    return pages * size if pages > 0 and size > 0 else None


def _bytes(value: float) -> str:
    for unit, scale in (("PiB", 2**50), ("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20)):
        if value >= scale:
            return f"{value / scale:.3g} {unit}"
    return f"{value / 2**10:.3g} KiB"


def check_grid(dt: float, duration: float, points: int) -> float:
    """The duration rounded to K dt, once K = duration / dt is known to be a whole number within the
    sample cap and the estimated memory fits the machine.

    Args:
        dt: Sampling period [s], > 0.
        duration: Horizon [s], > 0.
        points: Most contact points a sample can have.

    Raises:
        ScenarioError: at ``timing.duration`` or ``timing.dt``.
    """
    steps = duration / dt
    if not steps <= MAX_INTERVALS + 0.5:
        need = estimated_bytes(steps, points) if math.isfinite(steps) else math.inf
        raise ScenarioError(
            IN_MEMORY,
            "timing.dt",
            f"expected at most {MAX_INTERVALS:,} intervals K = duration / dt, got K = {steps:.4g} "
            f"({duration:g} s / {dt:g} s; a solve would need about {_bytes(need)})",
        )
    if abs(steps - round(steps)) * dt > TIME_EPS:
        raise ScenarioError(
            IN_MEMORY, "timing.duration", f"expected a whole multiple of timing.dt = {dt}, got {duration}"
        )
    if dt < MIN_DT:
        raise ScenarioError(IN_MEMORY, "timing.dt", f"expected dt >= {MIN_DT:g} s, got {dt:g}")
    intervals = max(round(steps), 1)
    need, have = estimated_bytes(intervals, points), machine_bytes()
    if have is not None and need > have:
        raise ScenarioError(
            IN_MEMORY,
            "timing.dt",
            f"expected a problem that fits in this machine's memory ({_bytes(have)}); K = {intervals:,} samples "
            f"with up to {points} contact points each would need about {_bytes(need)}",
        )
    return intervals * dt


def uncovered_phase(phase: Phase, dt: float, intervals: int) -> str:
    """Why ``phase`` is active at no sample t_i = i dt, i = 0..K, or ``""`` when it is active at one."""
    first = max(0, math.ceil((phase.start - TIME_EPS) / dt) - 1)
    if any(phase.is_active(i * dt) for i in range(first, min(first + 3, intervals + 1))):
        return ""
    end = "the horizon's end" if phase.end is None else f"{phase.end}"
    return (
        f"expected a phase that is active at a sample t_i = i dt (dt = {dt:g} s); [{phase.start}, {end}) contains none"
    )

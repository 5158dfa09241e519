"""Warnings for contacts a plan can never use: the usual sign of a wrong normal or a misplaced contact."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from ..model import Scenario
from ..model.kept import per_scenario
from .certified import phases_used


@dataclass(frozen=True)
class ContactWarning:
    """A contact phase that no CoM position of the plan can use.

    Attributes:
        contact: The contact's name.
        phase: Index of the phase in the contact's (time-sorted) phases.
        start: The phase's start [s].
        end: The phase's end [s], ``None`` for the horizon's end.
        reason: What is wrong, in words.
    """

    contact: str
    phase: int
    start: float
    end: float | None
    reason: str

    def __str__(self) -> str:
        end = "the end" if self.end is None else f"{self.end:g} s"
        return f"contact {self.contact!r}, phase {self.phase} ({self.start:g} s to {end}): {self.reason}"


def contact_warnings(
    scenario: Scenario, plans: Sequence[NDArray[np.float64]], with_line: bool = False
) -> list[ContactWarning]:
    """The contact phases of ``scenario`` that none of ``plans`` (and, ``with_line``, the scenario's straight-line
    guess, when it has one) can use.

    Each plan is CoM positions at the samples t_0..t_K, ``(K+1, 3)`` [m] (for
    instance the straight-line guess and a result). A phase is reported when
    none of its points is usable (the CoM inside its friction cone) at any
    sample where it is active, in any plan; or when its normal points away
    from every CoM position of every plan (n . (x - c) <= 0: the robot is
    behind the surface, usually a sign error). The straight line's part is
    computed once per scenario.
    """
    phases = _phase_points(scenario)
    behind, used = phases.line if with_line else _usage(phases, [])
    for com in plans:
        here_behind, here_used = _usage(phases, [com])
        behind, used = behind & here_behind, used | here_used
    out: list[ContactWarning] = []
    for f, (name, index, start, end) in enumerate(phases.labels):
        if behind[f]:
            reason = "its normal points away from every CoM position of the plan (is its sign wrong?)"
        elif phases.ever_active[f] and not used[f]:
            reason = "its friction cone never contains the CoM, so it never carries force"
        else:
            continue
        out.append(ContactWarning(name, index, start, end, reason))
    return out


def _usage(phases: _PhasePoints, plans: Sequence[NDArray[np.float64]]) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
    """Per phase, whether its normal points away from every CoM position of ``plans``, and whether some plan
    can use one of its points."""
    count = len(phases.labels)
    behind = np.ones(count, dtype=bool)
    used = np.zeros(count, dtype=bool)
    for com in plans:
        behind &= _behind(phases, com)
        used |= phases_used(com, phases.pair_sample, phases.pair_points, phases.pair_cones, phases.pair_phase, count)
    return behind, used


BEHIND_SCREEN = 1e-6  # [m] a phase whose CoM height, computed at once for all phases, exceeds this is not behind


@dataclass(frozen=True)
class _PhasePoints:
    """Every contact phase of a scenario with its points and the samples where it is active, flattened.

    ``labels``, ``positions``, ``normals`` and ``ever_active`` have one row per phase (contact by contact,
    phase by phase); ``pair_*`` one per (active sample, point of the phase) pair: the sample, the phase, the
    point's position and its cone (:func:`_cones`); ``distinct`` the distinct normals and each phase's among them."""

    labels: list[tuple[str, int, float, float | None]]
    positions: NDArray[np.float64]
    normals: NDArray[np.float64]
    ever_active: NDArray[np.bool_]
    pair_sample: NDArray[np.int64]
    pair_phase: NDArray[np.int64]
    pair_points: NDArray[np.float64]
    pair_cones: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]
    distinct: tuple[NDArray[np.float64], NDArray[np.int64]]
    line: tuple[NDArray[np.bool_], NDArray[np.bool_]] = (np.zeros(0, dtype=bool), np.zeros(0, dtype=bool))
    """:func:`_usage` of the scenario's straight-line guess (of no plan without one)."""


def _cones(
    normals: NDArray[np.float64], friction: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """Points' normals, finite friction limits (0 where infinite) and unbounded flags, as
    :func:`~baloco.balance.criterion.inside_cones` takes them."""
    bounded = np.isfinite(friction)
    return normals, np.where(bounded, friction, 0.0), ~bounded


def _phase_points(scenario: Scenario) -> _PhasePoints:
    """The flattened phases of ``scenario``, built once per scenario (a scenario does not change)."""
    return per_scenario(scenario, "phase points", lambda: _built_phase_points(scenario))


def _built_phase_points(scenario: Scenario) -> _PhasePoints:
    """The flattened phases of :func:`_phase_points`, built."""
    supports, activity = scenario.phase_supports, scenario.phase_activity
    labels = [
        (contact.name, index, phase.start, phase.end)
        for contact in scenario.contacts
        for index, phase in enumerate(contact.phases)
    ]
    counts = np.array([len(support.points) for support in supports], dtype=np.int64)
    first = np.cumsum(counts) - counts
    normals = np.reshape([support.normal for support in supports], (-1, 3))
    mu = np.array([np.inf if support.friction is None else support.friction for support in supports], dtype=float)
    flat = np.concatenate([support.points for support in supports]) if supports else np.zeros((0, 3))
    phase, sample = np.nonzero(activity)  # phase by phase, its active samples in order
    size = counts[phase]
    pair_phase = np.repeat(phase, size)
    start = np.cumsum(size) - size  # each (phase, sample) pair's first point pair
    pair_point = np.repeat(first[phase] - start, size) + np.arange(len(pair_phase))
    built = _PhasePoints(
        labels,
        np.reshape([support.position for support in supports], (-1, 3)),
        normals,
        np.any(activity, axis=1),
        np.repeat(sample, size).astype(np.int64),
        pair_phase.astype(np.int64),
        flat[pair_point],
        _cones(np.repeat(normals, counts, axis=0)[pair_point], np.repeat(mu, counts)[pair_point]),
        _distinct(normals),
    )
    line = scenario.straight_line(scenario.times)
    built = replace(built, line=_usage(built, [] if line is None else [line]))
    return built


def _distinct(normals: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """The distinct rows of ``normals`` ``(u, 3)`` and each row's among them ``(n,)``."""
    if not len(normals):
        return np.zeros((0, 3)), np.zeros(0, dtype=np.int64)
    distinct, index = np.unique(normals, axis=0, return_inverse=True)
    return distinct, index.ravel().astype(np.int64)


def _behind(phases: _PhasePoints, com: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Whether each phase's normal points away from every CoM position of ``com``: n . (x - c) <= 0.

    The highest CoM of all phases at once (max x . n - c . n, per distinct normal: phases share a few) screens
    out the phases the CoM is clearly in front of; the others are decided by the exact expression,
    (x - c) . n, one phase at a time."""
    behind = np.zeros(len(phases.labels), dtype=bool)
    if not len(phases.labels) or not len(com):
        return ~behind if not len(com) else behind
    normals, index = phases.distinct
    highest = (com[:, :1] * normals[:, 0] + com[:, 1:2] * normals[:, 1] + com[:, 2:] * normals[:, 2]).max(axis=0)
    screened = highest[index] - np.sum(phases.positions * phases.normals, axis=1)
    for f in np.flatnonzero(screened <= BEHIND_SCREEN):
        behind[f] = bool(np.all((com - phases.positions[f]) @ phases.normals[f] <= 0))
    return behind

"""Foothold adaptation: scenario variants whose next footholds are regions a controller chooses in.

:func:`with_foothold_regions` turns the foot phases that start after a given time into region phases
(``phases[k].region``, docs/formats.md): a rectangle of ``size`` (length along the foot, width across)
centred on the phase's position, at its yaw, on its plane. The closed loop (docs/mpc.md, "Foothold
adaptation") then re-optimises those positions at every period and fixes each one as its phase starts.
The push map's "with foothold adaptation" column runs on this variant (:mod:`baloco.studies.mpc.push_sweep`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..contacts import TIME_EPS, Contact, Phase, Shape, shape_points
from ..positions import ContactPositions
from ..regions import ContactRegion
from ..scenario import Scenario

FOOTHOLD_REGION = (0.30, 0.20)  # [m] length x width of each next foothold's region (issue 15)
FOOTHOLD_SUFFIX = " (footholds)"


def next_footholds(scenario: Scenario, after: float) -> list[tuple[str, int]]:
    """The foot phases (rectangle contacts) that start after ``after`` [s], as ``(contact, listed index)``."""
    return [
        (contact.name, contact.listed[k])
        for contact in scenario.contacts
        if contact.shape.kind == "rectangle"
        for k, phase in enumerate(contact.phases)
        if phase.start > after + TIME_EPS
    ]


def _region_phase(contact: Contact, phase: Phase, size: tuple[float, float], margin: float, play: bool) -> Phase:
    normal = contact.normal if phase.normal is None else phase.normal
    if play:
        assert contact.shape.size is not None
        size = (size[0] + contact.shape.size[0] + 2 * margin, size[1] + contact.shape.size[1] + 2 * margin)
    corners = phase.position + shape_points(Shape("rectangle", size=size), normal, phase.yaw)
    return replace(phase, region=ContactRegion(corners, margin))


def with_foothold_regions(
    scenario: Scenario,
    after: float,
    size: tuple[float, float] = FOOTHOLD_REGION,
    margin: float = 0.0,
    play: bool = False,
) -> Scenario:
    """``scenario`` with every foot phase starting after ``after`` [s] given a region: a ``size`` (length,
    width) [m] rectangle centred on its position, aligned with the foot (its yaw), on its plane, with
    ``region_margin`` ``margin`` [m]; named ``NAME (footholds)``. The default position of each such phase
    (the centre of its inset region) is its original position.

    The foot must fit inside the region (the format's rule), so a 30 x 20 cm region leaves a 28.3 x 10.45 cm
    foot 1.7 x 9.55 cm of play. With ``play`` ``size`` is the play instead: the range of the foot's position,
    the region being the foot (and the margin) larger."""
    chosen = set(next_footholds(scenario, after))
    contacts = []
    for contact in scenario.contacts:
        listed = list(contact.phases)  # rebuilt in the file's order, so that listed indices survive
        for k, phase in enumerate(contact.phases):
            row = contact.listed[k]
            listed[row] = _region_phase(contact, phase, size, margin, play) if (contact.name, row) in chosen else phase
        contacts.append(replace(contact, phases=tuple(listed)))
    return replace(scenario, name=scenario.name + FOOTHOLD_SUFFIX, contacts=tuple(contacts))


def displacements(scenario: Scenario, positions: ContactPositions) -> dict[tuple[str, int], np.ndarray]:
    """How far each region phase of ``scenario`` was moved from its default position by ``positions``
    [m], ``{(contact, listed index): (3,)}``."""
    default = scenario.positions
    return {
        (free.contact, free.listed): positions[free.contact][free.listed] - default[free.contact][free.listed]
        for free in scenario.free_phases
    }

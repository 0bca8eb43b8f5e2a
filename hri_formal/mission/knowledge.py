"""What the robots know of the map: sensing, sharing within range, and their maps.

Each robot senses the true obstacles within its ``sensor_range`` (each new one is an
``obstacle_detected`` event and counts for trust, eq. 4.4); robots within ``comm_range``
of each other merge what they know (:math:`\\pi^c`).
"""

from __future__ import annotations

import numpy as np

from hri_formal.core.workspace import Workspace
from hri_formal.mission.maps import Known
from hri_formal.mission.sensing import sensed
from hri_formal.mission.state import MissionState, RobotState

__all__ = ["in_range", "sense", "sense_and_share", "known_of", "known_map", "team_known"]


def in_range(m: MissionState, a: str, b: str) -> bool:
    """Return True when robots ``a`` and ``b`` can communicate (the shorter range counts)."""
    ra, rb = m.robots[a], m.robots[b]
    reach = min(ra.spec.comm_range, rb.spec.comm_range)
    return float(np.linalg.norm(ra.motion.pos - rb.motion.pos)) <= reach + 1e-9


def sense(m: MissionState, rb: RobotState) -> None:
    """Add the true obstacles within ``rb``'s sensing range to its map."""
    for o in sensed(m.index, tuple(rb.motion.pos), rb.spec.sensor_range):
        if o.index not in rb.knowledge.known:
            rb.knowledge.known.add(o.index)
            rb.counters.obstacles_detected += 1
            first = o.cell if o.cell is not None else min(o.cells)
            m.event(rb.id, "obstacle_detected", obstacle=o.index, cell=list(first))


def sense_and_share(m: MissionState) -> None:
    """Every robot senses; then robots within range merge their maps (pairwise, in order)."""
    for rid in m.order:
        sense(m, m.robots[rid])
    for n, a in enumerate(m.order):
        for b in m.order[n + 1 :]:
            ra, rb = m.robots[a], m.robots[b]
            if in_range(m, a, b):
                union = ra.knowledge.known | rb.knowledge.known
                ra.knowledge.known, rb.knowledge.known = set(union), set(union)


def team_known(m: MissionState) -> Known:
    """Return every obstacle some robot knows (what the team has reported)."""
    return frozenset().union(*(r.knowledge.known for r in m.robots.values()))


def known_of(m: MissionState, rb: RobotState | None = None) -> Known:
    """Return the obstacles ``rb`` knows, or the team's when ``rb`` is None."""
    return rb.knowledge.key if rb is not None else team_known(m)


def known_map(m: MissionState, rb: RobotState | None = None) -> Workspace:
    """Return the workspace as ``rb`` (or the team, when None) knows it."""
    return m.maps.workspace(known_of(m, rb))

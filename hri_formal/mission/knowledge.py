"""What the robots know of the map: sensing, sharing within range, and their maps.

Each robot senses the true obstacles within its ``sensor_range`` (each new one is an
``obstacle_detected`` event and counts for trust, eq. 4.4); robots within ``comm_range``
of each other merge what they know (:math:`\\pi^c`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from hri_formal.core.workspace import Workspace
from hri_formal.mission.maps import Known
from hri_formal.mission.sensing import sensed
from hri_formal.mission.state import MissionState, RobotState

__all__ = [
    "in_range",
    "partners",
    "sense",
    "sense_and_share",
    "known_of",
    "known_map",
    "team_known",
]


def _ranges(m: MissionState) -> dict[str, Any]:
    """Return who can communicate with whom now (computed once per simulation step)."""
    cache = m.ranges
    if cache.get("step") != m.step or cache.get("order") is not m.order:
        robots = [m.robots[r] for r in m.order]
        pos = np.array([r.motion.pos for r in robots], dtype=float).reshape(-1, 2)
        reach = np.array([r.spec.comm_range for r in robots], dtype=float)
        dx = pos[:, None, 0] - pos[None, :, 0]
        dy = pos[:, None, 1] - pos[None, :, 1]
        dist = np.sqrt(dx * dx + dy * dy)
        ok = dist <= np.minimum(reach[:, None], reach[None, :]) + 1e-9
        cache.clear()
        cache.update(
            step=m.step, order=m.order, index={r: i for i, r in enumerate(m.order)}, ok=ok
        )
    return cache


def in_range(m: MissionState, a: str, b: str) -> bool:
    """Return True when robots ``a`` and ``b`` can communicate (the shorter range counts)."""
    cache = _ranges(m)
    index = cache["index"]
    return bool(cache["ok"][index[a], index[b]])


def partners(m: MissionState, a: str) -> list[str]:
    """Return the robots that ``a`` can communicate with, in the mission's order."""
    cache = _ranges(m)
    row = cache["ok"][cache["index"][a]]
    return [m.order[j] for j in np.flatnonzero(row) if m.order[j] != a]


def sense(m: MissionState, rb: RobotState) -> None:
    """Add the true obstacles within ``rb``'s sensing range to its map."""
    if len(rb.knowledge.known) == len(m.truth):
        return  # it knows every obstacle already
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
    ok = _ranges(m)["ok"]
    for n, a in enumerate(m.order):
        ra = m.robots[a]
        for j in np.flatnonzero(ok[n, n + 1 :]):
            rb = m.robots[m.order[n + 1 + int(j)]]
            ka, kb = ra.knowledge.known, rb.knowledge.known
            if len(ka) == len(kb) and (len(ka) == len(m.truth) or ka == kb):
                continue  # nothing to merge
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

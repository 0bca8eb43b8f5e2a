"""What the console page shows, as plain JSON data built from the mission's state.

:func:`scenario_view` is sent once (the grid, the robots' ranges and colours, the goals);
:func:`mission_view` on every change (robots, plans, trails, trust, workload, pairing,
obstacles known to the team and not yet sensed, events).
"""

from __future__ import annotations

from typing import Any

from shapely.geometry.base import BaseGeometry

from hri_formal.core.workspace import Workspace
from hri_formal.mission.explain import event_sentence
from hri_formal.mission.knowledge import team_known
from hri_formal.mission.state import MissionState
from hri_formal.scenario.model import Scenario

__all__ = [
    "COLORS",
    "EVENTS_SHOWN",
    "scenario_view",
    "mission_view",
    "event_text",
]

#: Robot colours (matplotlib's tab10, as in the figures).
COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
          "#bcbd22", "#17becf", "#d62728")
#: How many of the latest events the view carries.
EVENTS_SHOWN = 200


def _r(x: float) -> float:
    return round(float(x), 3)


def _outline(geom: BaseGeometry) -> list[list[float]]:
    hull = geom if geom.geom_type == "Polygon" else geom.convex_hull
    return [[_r(x), _r(y)] for x, y in list(hull.exterior.coords)[:-1]]


def scenario_view(sc: Scenario, hide_unsensed: bool = False) -> dict[str, Any]:
    """Return what the page needs once: grid, robots, goals and the console's settings."""
    goals = [
        {"prop": g.prop, "cells": [list(c) for c in sorted(g.cells)], "final": False}
        for g in list(sc.goals) + [g for r in sc.robots for g in r.goals]
    ] + [
        {"prop": g.prop, "cells": [list(c) for c in sorted(g.cells)], "final": True}
        for g in list(sc.final_goals) + [g for r in sc.robots for g in r.final_goals]
    ]
    return {
        "name": sc.name,
        "cols": sc.workspace.cols,
        "rows": sc.workspace.rows,
        "cell_size": sc.workspace.cell_size,
        "dt": sc.dt,
        "steps_per_move": sc.protocol.steps_per_move,
        "response_budget": sc.operator.response_budget,
        "consent_threshold": sc.operator.consent_threshold,
        "hide_unsensed": hide_unsensed,
        "robots": [
            {
                "id": r.id,
                "color": COLORS[i % len(COLORS)],
                "sensor_range": r.sensor_range,
                "comm_range": r.comm_range,
            }
            for i, r in enumerate(sc.robots)
        ],
        "goals": goals,
    }


def event_text(ev: dict[str, Any]) -> str:
    """Return one line describing a mission event for the feed.

    The wording is :func:`hri_formal.mission.explain.event_sentence`'s, the one the
    snapshots' captions use.
    """
    return event_sentence(ev)


def _known_map(ws: Workspace, geoms: list[BaseGeometry]) -> Workspace:
    return ws.with_obstacles(cells=[], polygons=geoms)


def mission_view(m: MissionState, hide_unsensed: bool = False,
                 cache: dict[frozenset[int], Workspace] | None = None) -> dict[str, Any]:
    """Return the live view of a mission (see :mod:`hri_formal.console.server`)."""
    ws = m.ws
    known = team_known(m)
    cache = {} if cache is None else cache
    kmap = cache.get(known)
    if kmap is None:
        kmap = _known_map(ws, [m.truth[i].geometry for i in sorted(known)])
        cache[known] = kmap
    robots: dict[str, Any] = {}
    reached = dict(m.reached)
    for rid in m.order:
        rb = m.robots[rid]
        log = m.log.robots[rid]
        every = max(1, len(log.trajectory) // 400)
        trail = [[_r(p[1]), _r(p[2])] for p in log.trajectory[::every]]
        if log.trajectory:
            last = log.trajectory[-1]
            trail.append([_r(last[1]), _r(last[2])])
        goals = [g.prop for g in list(rb.spec.goals) + rb.goals.team_goals if g.prop not in reached]
        human = rb.motion.human
        robots[rid] = {
            "cell": list(rb.motion.cell),
            "position": [_r(rb.motion.pos[0]), _r(rb.motion.pos[1])],
            "mode": rb.motion.mode,
            "plan": [list(c) for c in rb.plan.cells],
            "human_path": (
                [[_r(x), _r(y)] for x, y in human.points]
                if human is not None and rb.motion.mode in ("human", "returning")
                else None
            ),
            "trail": trail,
            "trust": round(m.trust.trust(rid), 4),
            "goals": goals,
            "faults": rb.counters.faults,
        }
    obstacles = [
        {"id": o.index, "known": o.index in known, "polygon": _outline(o.geometry)}
        for o in m.truth
        if o.index in known or not hide_unsensed
    ]
    events = m.log.events[-EVENTS_SHOWN:]
    first = len(m.log.events) - len(events)
    return {
        "step": m.step,
        "decision": m.k,
        "time": round(m.step * m.scenario.dt, 3),
        "robots": robots,
        "trust_history": {rid: m.log.robots[rid].trust for rid in m.order},
        "workload": round(m.gamma, 4),
        "pairing": m.operator_with,
        "obstacles": obstacles,
        "known_cells": [list(c) for c in sorted(kmap.obstacles - kmap.risky)],
        "risky": [list(c) for c in sorted(kmap.risky)],
        "goals_reached": reached,
        "events": [
            {"index": first + i, "step": ev.get("step"), "type": ev.get("type"),
             "robot": ev.get("robot"), "text": event_text(ev)}
            for i, ev in enumerate(events)
        ],
    }

"""The server's check of a path a person drew for a robot (thesis section 4.4).

A drawn path is accepted when it starts at the robot, ends in the robot's next goal cell,
stays in the workspace, keeps the requested clearance from every obstacle the team has
reported, and crosses no obstacle cell of the team's map other than ``risky`` ones (cells an
obstacle covers only in part, with free space through them: the gaps a person may plan
through). The check is the server's alone; nothing the page says is trusted.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from shapely.geometry import LineString, Point
from shapely.geometry.base import BaseGeometry

from hri_formal.core.workspace import Workspace
from hri_formal.mission.human import path_cells

__all__ = ["START_TOLERANCE", "check_drawn_path"]

#: How far (in cells) the first point may lie from the robot's position.
START_TOLERANCE = 0.15


def _fmt(p: Sequence[float]) -> str:
    return f"[{p[0]:.2f}, {p[1]:.2f}]"


def check_drawn_path(
    ws: Workspace,
    reported: Sequence[BaseGeometry],
    details: Mapping[str, Any],
    points: Sequence[tuple[float, float]],
) -> str | None:
    """Return why a drawn path is refused, or None when it is acceptable.

    Parameters
    ----------
    ws : Workspace
        The workspace (its bounds and cells; its own obstacles are not used).
    reported : sequence of shapely geometries
        The obstacles the team has reported: the person's knowledge.
    details : mapping
        The path request's details: ``start`` [x, y] m, ``goal_cell`` [x, y],
        ``clearance`` m.
    points : sequence of (float, float)
        The drawn polyline, metres.

    Returns
    -------
    str or None
        A sentence naming the first fault found (the point, segment or cell), or None.
    """
    if len(points) < 2:
        return "a path needs at least two points: the robot's position and the goal"
    for i, p in enumerate(points):
        if not all(math.isfinite(v) for v in p):
            return f"point {i} is not a finite number"
        if not ws.bounds.buffer(1e-9).contains(Point(p)):
            return f"point {i} {_fmt(p)} lies outside the workspace"
    start = (float(details["start"][0]), float(details["start"][1]))
    tol = START_TOLERANCE * ws.cell_size
    if math.dist(points[0], start) > tol:
        return (
            f"the path must start at the robot, at {_fmt(start)}; it starts at "
            f"{_fmt(points[0])}, {math.dist(points[0], start):.2f} m away"
        )
    goal = (int(details["goal_cell"][0]), int(details["goal_cell"][1]))
    end = ws.cell_at(points[-1])
    if end != goal:
        return (
            f"the path must end in the goal cell [{goal[0]}, {goal[1]}]; "
            f"it ends in [{end[0]}, {end[1]}]"
        )
    clearance = float(details["clearance"])
    for i in range(len(points) - 1):
        a, b = points[i], points[i + 1]
        seg = LineString([a, b]) if a != b else Point(a)
        for geom in reported:
            d = float(seg.distance(geom))
            if d < clearance - 1e-6:
                return (
                    f"segment {i} from {_fmt(a)} to {_fmt(b)} comes within {d:.2f} m of a known "
                    f"obstacle; keep at least {clearance:.2f} m"
                )
    known = ws.with_obstacles(cells=[], polygons=list(reported))
    blocked = known.obstacles - known.risky
    for c in path_cells(ws, list(points)):
        if c in blocked:
            return f"the path crosses obstacle cell [{c[0]}, {c[1]}], which has no gap through it"
    return None

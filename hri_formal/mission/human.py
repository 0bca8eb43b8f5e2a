"""The simulated human operator: continuous-space path planning between obstacles.

The operator plans a robot's path in the plane, from the robot's position to its next goal,
keeping a clearance ``c`` from every obstacle the robot knows: the shortest path in the free
space ``workspace - buffer(known obstacles, c)``, found on the visibility graph of the
buffered obstacles' corners (shapely for the geometry, networkx for the search). Such a
path may run through ``risky`` cells, between obstacles that the grid over-approximates.

The clearance is ``clearance * P_H``: an operator at full performance keeps the scenario's
``operator.clearance``; a tired one cuts closer, and when the path comes within the robot's
``release_distance`` of a true obstacle the robot drops it (a fault, section 4.4).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import networkx as nx
from shapely.geometry import LineString, Point, box
from shapely.geometry.base import BaseGeometry
from shapely.ops import unary_union
from shapely.prepared import prep

from hri_formal.core.workspace import Cell, Workspace

__all__ = ["HumanPath", "plan_human_path", "path_cells", "crossed_cells", "human_path"]


@dataclass(frozen=True)
class HumanPath:
    """A path planned by the operator.

    Attributes
    ----------
    points : tuple of (float, float)
        Polyline vertices in metres, from the robot's position to the goal.
    length : float
        Metres.
    clearance : float
        The clearance it was planned with.
    cells : tuple of Cell
        The cells it crosses, in order (what the robot may enter while following it).
    """

    points: tuple[tuple[float, float], ...]
    length: float
    clearance: float
    cells: tuple[Cell, ...]

    def point_at(self, s: float) -> tuple[float, float]:
        """Return the point at arc length ``s`` (clipped to the path)."""
        line = LineString(self.points)
        p = line.interpolate(min(max(s, 0.0), self.length))
        return (p.x, p.y)


def path_cells(ws: Workspace, points: Sequence[tuple[float, float]]) -> tuple[Cell, ...]:
    """Return the cells a polyline crosses, in order, sampled every 1/20 of a cell."""
    line = LineString(points)
    n = max(2, int(math.ceil(line.length / (ws.cell_size / 20.0))) + 1)
    out: list[Cell] = []
    for i in range(n):
        p = line.interpolate(line.length * i / (n - 1))
        c = ws.cell_at((p.x, p.y))
        if not out or out[-1] != c:
            out.append(c)
    return tuple(out)


def crossed_cells(ws: Workspace, points: Sequence[tuple[float, float]]) -> tuple[Cell, ...]:
    """Return every cell a polyline runs through, in the order it enters them.

    Exact, unlike :func:`path_cells`: a cell whose corner the line clips by less than the
    sampling step is listed too (a robot tracking the line may be in it; a random mission
    found one). Each cell the line runs through over some length is taken, in the order of
    the arc length where the line enters it; the sampled cells of :func:`path_cells` are
    all kept too (a line through a grid vertex: the cell the sampling put it in).
    """
    line = LineString(points)
    size = ws.cell_size
    sampled = path_cells(ws, points)
    entries: list[tuple[float, Cell]] = []
    x0, y0, x1, y1 = line.bounds
    for cx in range(max(0, int(x0 // size)), min(ws.cols - 1, int(x1 // size)) + 1):
        for cy in range(max(0, int(y0 // size)), min(ws.rows - 1, int(y1 // size)) + 1):
            cut = line.intersection(box(cx * size, cy * size, (cx + 1) * size, (cy + 1) * size))
            for part in getattr(cut, "geoms", [cut]):
                if not part.is_empty and part.length > 1e-9 * size:
                    entries.append((line.project(Point(part.coords[0])), (cx, cy)))
    out: list[Cell] = [sampled[0]]
    for _, c in sorted(entries):
        if out[-1] != c:
            out.append(c)
    for c in sampled:
        if c not in out:  # next to a side neighbour it touches
            k = next(
                (i for i, o in enumerate(out) if abs(o[0] - c[0]) + abs(o[1] - c[1]) == 1),
                len(out) - 1,
            )
            out.insert(k + 1, c)
    if out[-1] != sampled[-1]:
        out.append(sampled[-1])
    return tuple(out)


def human_path(ws: Workspace, points: Sequence[tuple[float, float]], clearance: float) -> HumanPath:
    """Return the :class:`HumanPath` of a polyline (its length and the cells it crosses).

    Parameters
    ----------
    ws : Workspace
        For the cells.
    points : sequence of (float, float)
        At least two vertices, metres.
    clearance : float
        The clearance it was planned (or asked) with.
    """
    pts = [(float(x), float(y)) for x, y in points]
    if len(pts) < 2:
        raise ValueError(f"a path needs at least two points, got {len(pts)}")
    length = sum(math.dist(a, b) for a, b in zip(pts, pts[1:], strict=False))
    return HumanPath(tuple(pts), length, clearance, crossed_cells(ws, pts))


def plan_human_path(
    ws: Workspace,
    known_obstacles: list[BaseGeometry],
    start: tuple[float, float],
    goal: tuple[float, float],
    clearance: float,
) -> HumanPath | None:
    """Return the shortest path from ``start`` to ``goal`` keeping ``clearance``, or None.

    Parameters
    ----------
    ws : Workspace
        For the bounds and the cells.
    known_obstacles : list of shapely geometries
        Obstacles the operator knows of (those the robot sensed).
    start, goal : (float, float)
        Metres.
    clearance : float
        Least distance to keep from every known obstacle and from the workspace's edge.

    Returns
    -------
    HumanPath or None
        None when no such path exists (e.g. a gap narrower than twice the clearance).
    """
    bounds = ws.bounds
    margin = min(clearance, 0.49 * ws.cell_size)
    area = bounds.buffer(-margin, join_style=2) if margin > 0 else bounds
    blocked = (
        unary_union([o.buffer(clearance, join_style=2) for o in known_obstacles])
        if known_obstacles
        else None
    )
    free = area.difference(blocked) if blocked is not None else area
    free_ok = prep(free.buffer(1e-7))
    if not free_ok.contains(Point(start)) or not free_ok.contains(Point(goal)):
        return None
    nodes: list[tuple[float, float]] = [start, goal]
    geoms = getattr(free, "geoms", [free])
    for g in geoms:
        for ring in [g.exterior, *g.interiors]:
            nodes.extend((float(x), float(y)) for x, y in list(ring.coords)[:-1])
    graph = nx.Graph()
    graph.add_nodes_from(range(len(nodes)))
    for i in range(len(nodes)):
        for j in range(i + 1, len(nodes)):
            seg = LineString([nodes[i], nodes[j]])
            if free_ok.contains(seg):
                graph.add_edge(i, j, weight=seg.length)
    try:
        idx = nx.dijkstra_path(graph, 0, 1, weight="weight")
    except nx.NetworkXNoPath:
        return None
    return human_path(ws, [nodes[i] for i in idx], clearance)

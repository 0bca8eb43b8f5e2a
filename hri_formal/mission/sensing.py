"""Obstacles as the robots meet them: sensing, maps, and what each map makes of the grid.

Every obstacle of a scenario (a cell or a polygon) is one obstacle :math:`o` with its true
geometry. A robot senses :math:`o` once the distance from its position to :math:`o` is at
most its sensing range; it then knows :math:`o`'s geometry, hence the cells it covers.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Point
from shapely.geometry.base import BaseGeometry
from shapely.prepared import prep

from hri_formal.core.workspace import Cell, Workspace

__all__ = ["Obstacle", "ObstacleIndex", "obstacles_of", "sensed", "touching", "known_workspace"]


@dataclass(frozen=True, eq=False)
class Obstacle:
    """One true obstacle.

    Attributes
    ----------
    index : int
        Position in the scenario's obstacle list (cells first, then polygons).
    geometry : shapely geometry
        Its shape in metres.
    cell : Cell or None
        The cell, for an obstacle given as a cell.
    cells : frozenset of Cell
        Cells it covers (over-approximation).
    """

    index: int
    geometry: BaseGeometry
    cell: Cell | None
    cells: frozenset[Cell]

    def __post_init__(self) -> None:
        object.__setattr__(self, "_prepared", prep(self.geometry))

    def distance(self, point: tuple[float, float]) -> float:
        """Distance in metres from a point to the obstacle (0 inside)."""
        return float(self.geometry.distance(Point(point)))

    def contains(self, point: tuple[float, float]) -> bool:
        """Return True when the point touches or lies inside the obstacle."""
        return bool(self._prepared.intersects(Point(point)))  # type: ignore[attr-defined]


def obstacles_of(ws: Workspace) -> tuple[Obstacle, ...]:
    """Return the workspace's obstacles, cells (sorted) then polygons."""
    out: list[Obstacle] = []
    for c in sorted(ws.obstacle_cells):
        out.append(Obstacle(len(out), ws.cell_box(c), c, frozenset({c})))
    for poly in ws.obstacle_polygons:
        out.append(Obstacle(len(out), poly, None, ws.cells_covered(poly)))
    return tuple(out)


class ObstacleIndex:
    """A spatial index (shapely's STRtree) of obstacles, for range queries.

    Parameters
    ----------
    obstacles : sequence of Obstacle
    """

    def __init__(self, obstacles: Sequence[Obstacle]):
        self.obstacles = tuple(obstacles)
        self._tree = shapely.STRtree([o.geometry for o in self.obstacles])

    def within(self, point: tuple[float, float], distance: float) -> list[Obstacle]:
        """Return the obstacles within ``distance`` of ``point``, in index order."""
        if not self.obstacles:
            return []
        hits = self._tree.query(Point(point), predicate="dwithin", distance=distance)
        return [self.obstacles[i] for i in sorted(int(h) for h in hits)]


    def counts_within(self, points: np.ndarray, distances: np.ndarray) -> np.ndarray:
        """Return, for each point, how many obstacles lie within its distance.

        The same answer as ``len(self.within(point, distance))`` point by point, in one
        query of the tree.

        Parameters
        ----------
        points : ndarray, shape (n, 2)
        distances : ndarray, shape (n,)
        """
        n = len(points)
        if not self.obstacles or n == 0:
            return np.zeros(n, dtype=int)
        geoms = shapely.points(np.asarray(points, dtype=float).reshape(-1, 2))
        hits = self._tree.query(geoms, predicate="dwithin", distance=np.asarray(distances))
        return np.bincount(hits[0], minlength=n)


def sensed(
    obstacles: Sequence[Obstacle] | ObstacleIndex, point: tuple[float, float], sensor_range: float
) -> list[Obstacle]:
    """Return the obstacles within ``sensor_range`` of ``point``, in index order.

    Pass an :class:`ObstacleIndex` when asking many times about the same obstacles.
    """
    index = obstacles if isinstance(obstacles, ObstacleIndex) else ObstacleIndex(obstacles)
    return index.within(point, sensor_range)


def touching(obstacles: Sequence[Obstacle], xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Return, for every point, whether it touches or lies inside some obstacle."""
    hit = np.zeros(len(xs), dtype=bool)
    for o in obstacles:
        hit |= shapely.intersects_xy(o.geometry, xs, ys)
    return hit


def known_workspace(ws: Workspace, known: Iterable[Obstacle]) -> Workspace:
    """Return the workspace as a robot knows it: only the obstacles it has sensed or heard of."""
    known = list(known)
    return ws.with_obstacles(
        cells=[o.cell for o in known if o.cell is not None],
        polygons=[o.geometry for o in known if o.cell is None],
    )

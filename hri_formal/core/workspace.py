"""Grid workspaces: cells, obstacles (cells or shapely polygons), labels and regions.

A workspace is a rectangle of ``cols`` x ``rows`` square cells of side ``cell_size``
metres. Cell ``(x, y)`` is column ``x`` from 0 at the left and row ``y`` from 0 at the
bottom; it covers ``[x*s, (x+1)*s] x [y*s, (y+1)*s]``.

Labels (the set :math:`\\Pi` of Definition 1 in the thesis):

- one proposition per cell, ``x{X}y{Y}`` (e.g. ``x3y4``);
- ``obstacle`` on every cell an obstacle covers, even in part (over-approximation);
- ``risky`` on an obstacle cell that an obstacle covers only in part, with free space left
  through it (the free part of the cell touches two or more of its sides), so a careful path
  could pass through it;
- one proposition per named region.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from functools import cached_property

from shapely.geometry import LineString, Polygon, box
from shapely.geometry.base import BaseGeometry
from shapely.ops import unary_union

from hri_formal.core.names import name_problem

__all__ = [
    "Cell",
    "Workspace",
    "cell_prop",
    "parse_cell_prop",
    "OBSTACLE",
    "RISKY",
    "RESERVED_LABELS",
]

Cell = tuple[int, int]

OBSTACLE = "obstacle"
RISKY = "risky"
RESERVED_LABELS = frozenset({OBSTACLE, RISKY})

# Areas below this fraction of a cell's area are treated as touching, not covering.
_AREA_TOL = 1e-9
_EDGE_TOL = 1e-9


def cell_prop(cell: Cell) -> str:
    """Return the proposition name of a cell, e.g. ``x3y4`` for ``(3, 4)``."""
    return f"x{cell[0]}y{cell[1]}"


def parse_cell_prop(name: str) -> Cell | None:
    """Return the cell named by ``x{X}y{Y}``, or None if ``name`` is not a cell proposition."""
    if not name.startswith("x") or "y" not in name:
        return None
    xs, _, ys = name[1:].partition("y")
    if xs.isdigit() and ys.isdigit() and str(int(xs)) == xs and str(int(ys)) == ys:
        return (int(xs), int(ys))
    return None


@dataclass(frozen=True)
class Workspace:
    """A labelled grid workspace.

    Parameters
    ----------
    cols, rows : int
        Number of cells along x and y.
    cell_size : float
        Side of a cell in metres.
    obstacle_cells : frozenset of Cell
        Cells fully taken by an obstacle.
    obstacle_polygons : tuple of shapely Polygon
        Obstacles in metres.
    regions : mapping of str to frozenset of Cell
        Named regions (each becomes a proposition).

    Examples
    --------
    >>> from shapely.geometry import box
    >>> ws = Workspace(4, 3, obstacle_polygons=(box(1.2, 1.0, 1.8, 2.0),))
    >>> sorted(ws.labels((1, 1)))
    ['obstacle', 'risky', 'x1y1']
    """

    cols: int
    rows: int
    cell_size: float = 1.0
    obstacle_cells: frozenset[Cell] = frozenset()
    obstacle_polygons: tuple[Polygon, ...] = ()
    regions: Mapping[str, frozenset[Cell]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.cols < 1 or self.rows < 1:
            raise ValueError(f"a workspace needs at least one cell, got {self.cols}x{self.rows}")
        if not self.cell_size > 0:
            raise ValueError(f"cell_size must be positive, got {self.cell_size}")
        for c in self.obstacle_cells:
            if not self.contains(c):
                raise ValueError(f"obstacle cell {list(c)} is off the {self.cols}x{self.rows} grid")
        for name, cells in self.regions.items():
            problem = name_problem(name)
            if problem is not None:
                raise ValueError(f"bad region name: {problem}")
            for c in cells:
                if not self.contains(c):
                    raise ValueError(f"region {name!r} has cell {list(c)} off the grid")
        object.__setattr__(self, "obstacle_cells", frozenset(self.obstacle_cells))
        object.__setattr__(self, "obstacle_polygons", tuple(self.obstacle_polygons))
        object.__setattr__(self, "regions", {k: frozenset(v) for k, v in self.regions.items()})

    # -- geometry -------------------------------------------------------------------------
    def contains(self, cell: Cell) -> bool:
        """Return True when ``cell`` lies on the grid."""
        return 0 <= cell[0] < self.cols and 0 <= cell[1] < self.rows

    def cells(self) -> Iterable[Cell]:
        """Yield every cell, row by row from the bottom."""
        for y in range(self.rows):
            for x in range(self.cols):
                yield (x, y)

    def cell_box(self, cell: Cell) -> Polygon:
        """Return the square of ``cell`` in metres."""
        s = self.cell_size
        return box(cell[0] * s, cell[1] * s, (cell[0] + 1) * s, (cell[1] + 1) * s)

    def center(self, cell: Cell) -> tuple[float, float]:
        """Return the midpoint of ``cell`` in metres."""
        s = self.cell_size
        return ((cell[0] + 0.5) * s, (cell[1] + 0.5) * s)

    def cell_at(self, point: tuple[float, float]) -> Cell:
        """Return the cell containing a point in metres (clipped to the grid)."""
        s = self.cell_size
        x = min(max(int(point[0] // s), 0), self.cols - 1)
        y = min(max(int(point[1] // s), 0), self.rows - 1)
        return (x, y)

    @property
    def bounds(self) -> Polygon:
        """The whole workspace rectangle in metres."""
        return box(0.0, 0.0, self.cols * self.cell_size, self.rows * self.cell_size)

    @cached_property
    def obstacle_geometry(self) -> BaseGeometry:
        """Union of every obstacle (cells and polygons) in metres."""
        parts = [self.cell_box(c) for c in self.obstacle_cells] + list(self.obstacle_polygons)
        return unary_union(parts) if parts else Polygon()

    def cells_covered(self, geom: BaseGeometry) -> frozenset[Cell]:
        """Return the cells whose interior meets ``geom`` with positive area."""
        if geom.is_empty:
            return frozenset()
        s = self.cell_size
        minx, miny, maxx, maxy = geom.bounds
        x0, y0 = max(int(minx // s), 0), max(int(miny // s), 0)
        x1, y1 = min(int(maxx // s), self.cols - 1), min(int(maxy // s), self.rows - 1)
        tol = _AREA_TOL * s * s
        out = set()
        for y in range(y0, y1 + 1):
            for x in range(x0, x1 + 1):
                if geom.intersection(self.cell_box((x, y))).area > tol:
                    out.add((x, y))
        return frozenset(out)

    # -- labels ---------------------------------------------------------------------------
    @cached_property
    def obstacles(self) -> frozenset[Cell]:
        """Cells labelled ``obstacle``: those an obstacle covers, even partly."""
        covered = set(self.obstacle_cells)
        for poly in self.obstacle_polygons:
            covered |= self.cells_covered(poly)
        return frozenset(covered)

    @cached_property
    def risky(self) -> frozenset[Cell]:
        """Obstacle cells with free space left through them (labelled ``risky``)."""
        out = set()
        geom = self.obstacle_geometry
        for c in self.obstacles - self.obstacle_cells:
            if _passable(self.cell_box(c), geom, self.cell_size):
                out.add(c)
        return frozenset(out)

    @cached_property
    def free_cells(self) -> frozenset[Cell]:
        """Cells not labelled ``obstacle``."""
        return frozenset(c for c in self.cells() if c not in self.obstacles)

    def labels(self, cell: Cell) -> frozenset[str]:
        """Return the propositions true in ``cell`` (the labelling function L)."""
        out = {cell_prop(cell)}
        if cell in self.obstacles:
            out.add(OBSTACLE)
        if cell in self.risky:
            out.add(RISKY)
        for name, cells in self.regions.items():
            if cell in cells:
                out.add(name)
        return frozenset(out)

    def label_cells(self, label: str) -> frozenset[Cell]:
        """Return the cells where proposition ``label`` is true (empty if it is unknown)."""
        if label == OBSTACLE:
            return self.obstacles
        if label == RISKY:
            return self.risky
        if label in self.regions:
            return self.regions[label]
        cell = parse_cell_prop(label)
        if cell is not None and self.contains(cell):
            return frozenset({cell})
        return frozenset()

    def known_label(self, label: str) -> bool:
        """Return True when ``label`` is a proposition of this workspace."""
        if label in RESERVED_LABELS or label in self.regions:
            return True
        cell = parse_cell_prop(label)
        return cell is not None and self.contains(cell)

    def with_obstacles(
        self, cells: Iterable[Cell] = (), polygons: Iterable[Polygon] = ()
    ) -> Workspace:
        """Return a copy of the workspace with only the given obstacles (regions kept)."""
        return Workspace(
            self.cols, self.rows, self.cell_size, frozenset(cells), tuple(polygons), self.regions
        )


def _passable(cell_box: Polygon, obstacles: BaseGeometry, size: float) -> bool:
    """Return True when the free part of a cell touches at least two of its sides."""
    free = cell_box.difference(obstacles)
    if free.area <= _AREA_TOL * size * size:
        return False
    x0, y0, x1, y1 = cell_box.bounds
    sides = [
        LineString([(x0, y0), (x1, y0)]),
        LineString([(x1, y0), (x1, y1)]),
        LineString([(x1, y1), (x0, y1)]),
        LineString([(x0, y1), (x0, y0)]),
    ]
    parts = getattr(free, "geoms", [free])
    for part in parts:
        if part.area <= _AREA_TOL * size * size:
            continue
        touching = sum(1 for s in sides if part.intersection(s).length > _EDGE_TOL * size)
        if touching >= 2:
            return True
    return False
